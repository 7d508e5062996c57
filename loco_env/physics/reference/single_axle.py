"""The thesis' simplified 1/6 locomotive model (§4.1.3): one axle carrying 1/6 of the mass.

    m v̇ = F(w, v),   J ω̇ = T − r F(w, v),   w = ω r − v,   s = w / max(v, v_min)

with m = M/6 (the locomotive alone, or with 1/6 of the train), the axle load m g on two
identical Polach contacts (``contact.polach_force_numpy``), J the axle-referred inertia and
T the axle's share of the notch envelope (``drive.tractive_envelope_numpy`` / 6) plus an
optional compensation from a controller called every ``control_period``.  "In order to
verify the drive model's traction/braking performance without considering the vehicle
structural dynamics, the dynamic model was simplified to a single mass of 1/6 of the
total mass of the locomotive on an axle" (seed line 780).  Used by the validation report
for Table 7 and the dry → oil transients of §4.1.3; plain NumPy (it is not a kernel), with
the same implicit-slip step as the full kernel: per step h the new slip velocity solves
w⁺ = w + h r T / J − h (r²/J + 1/m) F(w⁺) by Newton's method, the speed in s frozen over h.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ...params import GRAVITY, THESIS_CONTROL_PERIOD, ModelParams
from ...track import FrictionMap
from ..contact import polach_force_numpy
from ..drive import tractive_envelope_numpy
from .multibody import _blend

# (time s, speed m/s, creep, axle force N, torque N·m) -> torque compensation N·m
Controller = Callable[[float, float, float, float, float], float]


@dataclass
class SingleAxleResult:
    time: np.ndarray    # (T,) s
    speed: np.ndarray   # (T,) m/s
    creep: np.ndarray   # (T,) -
    force: np.ndarray   # (T,) axle force (two wheels), N
    torque: np.ndarray  # (T,) applied axle torque, N·m
    notch: np.ndarray   # (T,) int
    condition: list[str]


def _force(params: ModelParams, friction: FrictionMap, coord: float, w: np.ndarray, v: float, q: float) -> np.ndarray:
    """Axle force (two wheels), N, at slip velocities ``w`` (m/s) and speed v."""
    ve = max(abs(v), params.contact.min_speed)
    conds, weights = _blend(friction, coord)
    return sum(wt * 2.0 * polach_force_numpy(w / ve, ve, 0.5 * q, c, params.contact) for c, wt in zip(conds, weights))


def simulate_single_axle(params: ModelParams, friction: FrictionMap, speed: float,
                         notch: int | Callable[[float], int], duration: float, *, mass: float | None = None,
                         controller: Controller | None = None, control_period: float = THESIS_CONTROL_PERIOD,
                         step: float = THESIS_CONTROL_PERIOD) -> SingleAxleResult:
    """Run the 1/6 model from ``speed`` (m/s, wheel rolling freely) for ``duration`` s.

    ``notch``: a notch or a function of time; ``mass``: the 1/6 mass, kg (default the
    locomotive's total mass / 6); ``friction``: read at the position (m), time or peak speed
    as its trigger says; ``controller`` (optional) returns a compensation added to the
    envelope torque, clipped to [0, envelope].  Samples every ``control_period``."""
    friction = friction.in_condition_set(params.condition_set)  # as the simulator installs it
    lo, d = params.loco, params.drive
    m = lo.total_mass / 6 if mass is None else float(mass)
    q = m * GRAVITY
    r, J = lo.wheel_radius, lo.axle_inertia
    n_sub = max(1, int(round(control_period / step)))
    h = control_period / n_sub
    notch_of = notch if callable(notch) else (lambda t, n=int(notch): n)
    v, w, x, t, peak = float(speed), 0.0, 0.0, 0.0, float(speed)
    comp = 0.0
    rows = []
    conds = []
    for _ in range(int(round(duration / control_period))):
        n = int(notch_of(t))
        for _ in range(n_sub):
            env = float(tractive_envelope_numpy(w + v, n, d)) * r / 6.0
            lo_t, hi_t = (0.0, env) if env >= 0 else (env, 0.0)
            torque = min(max(env + comp, lo_t), hi_t)
            peak = max(peak, v)
            coord = {"position": x, "time": t, "speed": peak}[friction.trigger]
            w_star = w + h * r * torque / J
            a = h * (r * r / J + 1.0 / m)
            wn = w
            for _ in range(8):  # Newton on g(w) = w − w* + a F(w), derivative by central difference
                dw = 1e-7 * max(1.0, abs(wn))
                fm, f, fp = _force(params, friction, coord, np.array([wn - dw, wn, wn + dw]), v, q)
                delta = (wn - w_star + a * f) / (1.0 + a * (fp - fm) / (2 * dw))
                wn -= delta
                if abs(delta) < 1e-12:
                    break
            f = float(_force(params, friction, coord, np.array([wn]), v, q)[0])
            v_new = v + h * f / m
            x += 0.5 * h * (v + v_new)
            v, w, t = v_new, wn, t + h
        s = w / max(abs(v), params.contact.min_speed)
        rows.append((t, v, s, f, torque, n))
        conds.append(friction.condition_at(coord).name)
        if controller is not None:
            comp = float(controller(t, v, s, f, torque))
    a = np.array(rows)
    return SingleAxleResult(a[:, 0], a[:, 1], a[:, 2], a[:, 3], a[:, 4], a[:, 5].astype(int), conds)
