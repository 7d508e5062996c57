"""Discrete-time design of the creep loop: the one home of the rule that turns the control
period into the feedback baselines' gains (``gains="designed"``, the default).

Creep loop model (one wheelset, linearised about an operating creep s0 at speed V):
    J dω/dt = T − r Q μ(s),   s = (ω r − V)/V
    ds/dt  ≈ −a δs + b δT,    b = r / (J V),   a = r² Q μ'(s0) / (J V)
(``J`` the wheelset + reflected drive inertia at the axle, kg·m²; ``r`` the wheel radius, m;
``Q`` the static axle load, N; μ' = dμ/ds the slope of the creep curve: > 0 left of the
adhesion peak, < 0 beyond it, where the wheel is open-loop unstable).  The gain b and the
pole a both scale with 1/V, so the design is scheduled on the measured speed.

Zero-order hold over the control period dt (the env holds each action for one period and
observes at its end, no extra delay):
    δs[k+1] = φ δs[k] + γ δT[k],   φ = exp(−a dt),   γ = b (1 − φ)/a   (γ = b dt at a = 0).

PI on e = s_ref − s with the integral w[k] = w[k−1] + dt e[k], u = kp e + ki w: the closed
loop's characteristic polynomial is z² − (1 + φ − γ kp − γ ki dt) z + (φ − γ kp); both poles
at z = p = exp(−dt/τ) (critically damped, time constant τ) give
    kp = (φ − p²)/γ,   ki = (1 − p)²/(γ dt)                       (``pi_gains``)
The design point is the creep curve's falling side, μ' = ``DESIGN_SLOPE`` (wet and dry Polach
sets at the 4 % threshold: −0.5 … −1.9), and ``closed_loop_radius`` checks the loop —
plant, measurement low-pass and PI — over the slopes the contact model produces; the tests
do it at 1, 5, 10 and 20 ms.  τ (default ``CREEP_LOOP_TAU``; the shipped values are tuned,
``baselines/tuned/``) is never below two periods.
"""
from __future__ import annotations

import numpy as np

CREEP_LOOP_TAU = 0.03        # s, closed creep loop time constant (double pole); our choice, tunable
DESIGN_SLOPE = -1.0          # dμ/ds at the design point (falling side of the creep curve), -
FILTER_FRACTION = 0.25       # measurement low-pass time constant as a fraction of the loop's τ, -
MIN_PERIODS = 2.0            # a sampled loop is never asked to be faster than two periods
MIN_SCHEDULE_SPEED = 0.5     # m/s, speed floor of the schedule (the drive envelope's floor, DriveParams)


def loop_tau(tau: float, dt: float) -> float:
    """Closed-loop time constant actually designed for, s: ``tau`` but at least two periods."""
    return max(tau, MIN_PERIODS * dt)


def lowpass_alpha(tau: float, dt: float) -> float:
    """Exact first-order low-pass step y += α (x − y) with α = 1 − exp(−dt/τ) (α = 1: no filter)."""
    return 1.0 - np.exp(-dt / tau) if tau > 0 else 1.0


def creep_plant(speed, dt: float, radius: float, inertia: float, axle_load, slope: float = DESIGN_SLOPE):
    """ZOH creep plant (φ, γ) per unit axle torque (N·m) at ``speed`` m/s; arrays broadcast."""
    v = np.maximum(np.asarray(speed, dtype=np.float64), MIN_SCHEDULE_SPEED)
    b = radius / (inertia * v)
    a = radius ** 2 * np.asarray(axle_load, dtype=np.float64) * slope / (inertia * v)
    phi = np.exp(-a * dt)
    small = np.abs(a * dt) < 1e-9
    gamma = np.where(small, b * dt, b * (1.0 - phi) / np.where(small, 1.0, a))
    return phi, gamma


def pi_gains(phi, gamma, dt: float, tau: float):
    """(kp, ki) placing both closed-loop poles at exp(−dt/τ) for the plant (φ, γ)."""
    p = np.exp(-dt / loop_tau(tau, dt))
    return (phi - p * p) / gamma, (1.0 - p) ** 2 / (gamma * dt)


def creep_pi_gains(speed, dt: float, radius: float, inertia: float, axle_load, tau: float = CREEP_LOOP_TAU,
                   slope: float = DESIGN_SLOPE):
    """Speed-scheduled creep-loop gains: kp in N·m per unit creep, ki in N·m per unit creep·s."""
    return pi_gains(*creep_plant(speed, dt, radius, inertia, axle_load, slope), dt, tau)


def closed_loop_radius(speed: float, dt: float, radius: float, inertia: float, axle_load: float,
                       slope: float, tau: float = CREEP_LOOP_TAU, design_slope: float = DESIGN_SLOPE,
                       filter_fraction: float = FILTER_FRACTION) -> float:
    """Spectral radius of the sampled loop (plant at ``slope``, measurement low-pass, PI designed
    at ``design_slope``): < 1 is stable.  States: creep deviation x, filtered creep y, integral w."""
    kp, ki = creep_pi_gains(speed, dt, radius, inertia, axle_load, tau, design_slope)
    phi, gamma = creep_plant(speed, dt, radius, inertia, axle_load, slope)
    alpha = lowpass_alpha(filter_fraction * loop_tau(tau, dt), dt)
    a = np.zeros((3, 3))
    for i, (x, y, w) in enumerate(np.eye(3)):
        x1 = phi * x + gamma * (-kp * y - ki * w)   # u = kp e + ki w with e = −y
        y1 = y + alpha * (x1 - y)
        a[:, i] = (x1, y1, w + dt * y1)
    return float(np.max(np.abs(np.linalg.eigvals(a))))


def wear_plant_gain(adhesion, dt: float, radius: float, inertia: float, axle_load, area: float,
                    threshold: float):
    """γ of the frictional-power-density loop on the relative error (threshold − P/A)/threshold.

    Per wheel P/A = μ Q s V / (2 A) (the env's estimate, W/mm² with A in mm²); with
    ds/dt = r δT/(J V):  d(P/A)/dt ≈ Q V μ/(2 A) · ds/dt = Q r μ /(2 A J) · δT (speed cancels;
    s μ' ≪ μ dropped), a pure integrator: γ = Q r μ dt / (2 A J threshold) per N·m."""
    mu = np.maximum(np.abs(np.asarray(adhesion, dtype=np.float64)), 0.05)
    return np.asarray(axle_load, dtype=np.float64) * radius * mu * dt / (2.0 * area * inertia * threshold)
