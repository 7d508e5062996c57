"""Common machinery of the baseline controllers: SB3's predictor protocol over a batch.

A controller sees only the observation (decoded to physical units through the env's
documented scales), keeps per-copy memories (integrators, previous values) that reset
where ``episode_start`` is true, and returns per-axle torque compensations in N·m at the
axle, converted to actions by the env's action scale (``max_torque``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from loco_env.sensors import SP_AREA

from .design import FILTER_FRACTION, creep_pi_gains, loop_tau, lowpass_alpha


@dataclass(frozen=True)
class EnvContext:
    """What a controller needs to know about the env (all from its documented API)."""

    decode: Any                # obs (B, n) -> dict of physical arrays
    max_torque: float          # N·m at the axle per unit action
    control_period: float      # s
    wheel_radius: float        # m
    inertia: float             # wheelset + reflected drive inertia J, kg·m²
    static_load: np.ndarray    # (6,) N, static axle loads
    train_mass: float          # locomotive + trailing mass, kg
    privileged: bool
    params: Any                # ModelParams (the oracle's contact model)
    contact_area: float        # mm², nominal wheel–rail contact area π a b (the P/A estimate's A)

    @classmethod
    def of(cls, env) -> "EnvContext":
        """From a single env, a Gymnasium vector env, an SB3 adapter or any wrapper of them."""
        base = getattr(env, "venv", None)
        if base is not None and hasattr(base, "task"):
            env = base
        env = getattr(env, "unwrapped", env)
        task = getattr(env, "task", None)
        if task is None:
            raise ValueError(f"{env!r} is not a LocoTraction env (no task)")
        p = task.cfg.params
        return cls(task.decode, task.max_torque, task.control_period, p.loco.wheel_radius, p.loco.axle_inertia,
                   task.physics.static_loads, p.loco.total_mass + p.train.mass, task.cfg.privileged, p,
                   float(task.sp[SP_AREA]))


class Controller:
    """Base class: subclasses implement ``_reset(mask)`` and ``_control(x) -> comp (B, 6) N·m``."""

    name = "controller"

    def __init__(self, env) -> None:
        self.ctx = EnvContext.of(env)
        self.n = 0

    # -- SB3 predictor protocol ------------------------------------------------
    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        obs = obs[None] if single else obs
        b = obs.shape[0]
        if b != self.n:
            self.n = b
            self._allocate(b)
            self._reset(np.ones(b, bool))
        elif episode_start is not None:
            start = np.asarray(episode_start, dtype=bool).reshape(b)
            if start.any():
                self._reset(start)
        comp = self._control(self.ctx.decode(obs))
        action = np.clip(comp / self.ctx.max_torque, -1.0, 1.0).astype(np.float32)
        return (action[0] if single else action), state

    def reset(self) -> None:
        """Forget all memories (the next call re-initialises)."""
        self.n = 0

    # -- to implement ----------------------------------------------------------
    def _allocate(self, b: int) -> None:
        pass

    def _reset(self, mask: np.ndarray) -> None:
        pass

    def _control(self, x: dict[str, np.ndarray]) -> np.ndarray:
        raise NotImplementedError


class NotchOnly(Controller):
    """``notch``: no compensation, the driver's notch alone."""

    name = "notch"

    def _control(self, x):
        return np.zeros_like(x["creep"])


class ThresholdPI:
    """PI on e = reference − measurement, active only while e < 0 (eq. 3.27): the integral
    runs from the threshold crossing t1 and restarts at the next crossing."""

    def __init__(self, kp: float, ki: float, dt: float) -> None:
        self.kp, self.ki, self.dt = kp, ki, dt
        self.integral = np.zeros((0, 6))

    def allocate(self, shape) -> None:
        self.integral = np.zeros(shape)

    def reset(self, mask) -> None:
        self.integral[mask] = 0.0

    def __call__(self, e: np.ndarray) -> np.ndarray:
        active = e < 0
        self.integral = np.where(active, self.integral + e * self.dt, 0.0)
        return np.where(active, self.kp * e + self.ki * self.integral, 0.0)


GAIN_SETS = ("designed", "thesis")


def check_gains(name: str, gains: str) -> str:
    """``gains`` is "designed" (the control-period design, default) or "thesis" (printed gains)."""
    if gains not in GAIN_SETS:
        raise ValueError(f"{name}: unknown gains {gains!r}; valid: {list(GAIN_SETS)}")
    return gains


class LowPass:
    """First-order filter y += α (x − y), α = 1 − exp(−dt/τ), per copy and axle; after a reset
    it starts at ``initial`` (NaN: at the first sample, as a sensor filter)."""

    def __init__(self, tau: float, dt: float, initial: float = np.nan) -> None:
        self.alpha = lowpass_alpha(tau, dt)
        self.initial = initial
        self.y = np.zeros((0, 6))

    def allocate(self, shape) -> None:
        self.y = np.full(shape, self.initial)

    def reset(self, mask) -> None:
        self.y[mask] = self.initial

    def __call__(self, x: np.ndarray) -> np.ndarray:
        if self.alpha == 1.0:  # no filter: the measurement itself, bit for bit
            return x
        self.y = np.where(np.isnan(self.y), x, self.y + self.alpha * (x - self.y))
        return self.y


class EngagedPI:
    """Discrete threshold PI with anti-windup (the designed form of eq. 3.27).

    Engages where ``engage`` is true (the measurement has crossed its threshold) and then
    acts on e = reference − measurement with u = min(0, kp e + ki w), w[k] = w[k−1] + dt e[k]:
    a reduction, held by the integral (w ≤ 0) after the creep is back at the reference.  It
    disengages (integral reset) once the measurement is below the reference and the integral
    has returned to zero — the held reduction is released at the rate ki e, not dropped by the
    proportional term.  Anti-windup: while the output is at ``floor`` (the full cut,
    −envelope torque) the integral stops.  Gains may differ per copy and axle (scheduled)."""

    def __init__(self, dt: float) -> None:
        self.dt = dt
        self.integral = np.zeros((0, 6))
        self.engaged = np.zeros((0, 6), bool)

    def allocate(self, shape) -> None:
        self.integral = np.zeros(shape)
        self.engaged = np.zeros(shape, bool)

    def reset(self, mask) -> None:
        self.integral[mask] = 0.0
        self.engaged[mask] = False

    def __call__(self, e, kp, ki, engage, floor, start=None) -> np.ndarray:
        new = engage & ~self.engaged
        self.engaged |= engage
        prev = np.where(new, 0.0, self.integral)
        if start is not None:  # bumpless start: the first output is ``start`` (an estimate of the cut needed)
            prev = np.where(new, (np.minimum(start, 0.0) - kp * e) / ki - e * self.dt, prev)
        w = prev + e * self.dt
        u = kp * e + ki * w
        w = np.where((u < floor) & (e < 0), prev, w)  # saturated at the full cut: stop integrating
        w = np.minimum(w, 0.0)                        # the integral holds a reduction, never a boost
        u = np.clip(kp * e + ki * w, floor, 0.0)
        self.engaged &= (w < 0) | (e < 0)  # released once back below the reference with the reduction used up
        self.integral = np.where(self.engaged, w, 0.0)
        return np.where(self.engaged, u, 0.0)


def envelope_torque(ctx: "EnvContext", x: dict[str, np.ndarray]) -> np.ndarray:
    """(B, 6) notch-envelope axle torque, N·m (the full cut is its negative)."""
    return np.repeat(x["envelope_ratio"][:, None], 6, axis=1) * ctx.max_torque


def axle_speed(x: dict[str, np.ndarray]) -> np.ndarray:
    """(B, 6) measured ground speed for each axle's gain schedule, m/s."""
    return np.repeat(x["speed"][:, None], 6, axis=1)


class CreepTracker:
    """Holds each axle at a creep reference: observer feed-forward r F̂ plus a PI on
    e = s_ref − s, with integration only while the drive is not saturated (anti-windup).
    Not from the thesis: the classical tracking loop of the MAT and oracle baselines.

    ``designed=True``: the gains come from the creep-loop design (``baselines/design.py``,
    poles at exp(−dt/τ), scheduled on speed) and the creep passes the design's measurement
    low-pass.  ``designed=False`` (the earlier, period-unaware rule): proportional gain
    J V/(r τ) with τ ≥ 2 dt, integral time ``tau_i``, raw creep."""

    def __init__(self, ctx: EnvContext, tau: float = 0.05, tau_i: float = 0.5, designed: bool = True) -> None:
        self.ctx, self.tau, self.tau_i, self.designed = ctx, loop_tau(tau, ctx.control_period), tau_i, designed
        self.filter = LowPass(FILTER_FRACTION * self.tau if designed else 0.0, ctx.control_period)
        self.integral = np.zeros((0, 6))

    def allocate(self, shape) -> None:
        self.integral = np.zeros(shape)
        self.filter.allocate(shape)

    def reset(self, mask) -> None:
        self.integral[mask] = 0.0
        self.filter.reset(mask)

    def __call__(self, x: dict[str, np.ndarray], s_ref: np.ndarray, feedforward: np.ndarray | None = None):
        c = self.ctx
        e = s_ref - self.filter(x["creep"])
        v = axle_speed(x)
        if self.designed:
            kp, ki = creep_pi_gains(v, c.control_period, c.wheel_radius, c.inertia, c.static_load, self.tau)
        else:
            kp = c.inertia * np.maximum(v, 0.5) / (c.wheel_radius * self.tau)
            ki = kp / self.tau_i
        ff = x["adhesion"] * c.static_load * c.wheel_radius if feedforward is None else feedforward
        env_torque = envelope_torque(c, x)
        torque = ff + kp * e + ki * self.integral
        free = (torque > 0) & (torque < env_torque)
        self.integral = np.clip(self.integral + np.where(free, e * c.control_period, 0.0), -0.05, 0.05)
        return np.clip(torque, 0.0, env_torque) - env_torque
