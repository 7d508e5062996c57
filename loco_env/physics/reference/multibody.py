"""SciPy ``solve_ivp`` reference of the same equations (tests and perf only).

Integrates M q̈ + C q̇ + K q = f(q, q̇) as one continuous ODE with tight
tolerances, reusing the NumPy twins of the contact, drive and wear laws, so it
shares the physics but none of the kernel's numerics (no splitting, no
linearised Newton, no matrix exponential).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ...params import ContactCondition, ModelParams
from ...track import FrictionMap
from ..contact import polach_force_numpy
from ..drive import tractive_envelope_numpy
from ..layout import (P_GRADE_LOCO, P_GRADE_TRAIN, P_IXRES_LOCO, P_IXRES_TRAIN, P_RL0, PackedModel,
                     initial_state, pack_model)
from ..wear import mass_loss_rate_numpy
from ..multibody import BODY_X, BOGIE_THETA_DOFS, BOGIE_X_DOFS, SPIN_DOFS, WHEEL_Z_DOFS


@dataclass
class ReferenceResult:
    t: np.ndarray  # (T,) s
    speed: np.ndarray  # (T,) body speed, m/s
    creep: np.ndarray  # (T, 6)
    tractive_force: np.ndarray  # (T, 6) N
    normal_load: np.ndarray  # (T, 6) N
    mass_loss: np.ndarray  # (T, 6) kg
    energy: dict[str, np.ndarray]  # cumulative works, J
    mechanical_energy: np.ndarray  # (T,) J
    nfev: int
    state: np.ndarray  # (T, 2 n_dof): positions (m, rad) and velocities (m/s, rad/s), the kernel's order


def _coordinate(friction: FrictionMap, t: float, qd, pos: float) -> float:
    """Where the friction map is read: the axle's track position, the time (s) or the car-body
    speed (m/s; the kernel latches its peak, the same while the body accelerates)."""
    return {"position": pos, "time": t, "speed": qd[BODY_X]}[friction.trigger]


def _axle_forces(pm: PackedModel, friction: FrictionMap, t: float, q, qd, segments=None):
    """Per-axle rows (force N, slip velocity m/s, creep, linear normal load N) for one state at time t
    (``segments``: each axle's segment index, where the integration tracks them; ``_rail``)."""
    p = pm.params
    lo = p.loco
    r = lo.wheel_radius
    out = np.zeros((6, 4))
    for j in range(6):
        k = j // 3
        xb, tb = BOGIE_X_DOFS[k], BOGIE_THETA_DOFS[k]
        vb = qd[xb] + lo.rail_force_lever * qd[tb]
        ve = max(abs(vb), p.contact.min_speed)
        iz = WHEEL_Z_DOFS[j]
        nl = pm.static_loads[j] - lo.contact_stiffness * q[iz] - lo.contact_damping * qd[iz]
        w = qd[SPIN_DOFS[j]] * r - vb
        s = w / ve
        conds, weights = _rail(friction, t, q, qd, lo, j, segments)
        f = sum(wt * 2.0 * float(polach_force_numpy(s, ve, 0.5 * max(nl, 0.0), c, p.contact))
                for c, wt in zip(conds, weights))
        out[j] = (f, w, s, nl)
    return out


def _rail(friction: FrictionMap, t: float, q, qd, lo, j: int, segments=None):
    """Conditions and weights under axle j: the blend at its coordinate, or (``segments``) the segment
    the piecewise integration holds it on."""
    if segments is not None:
        return [friction.conditions[segments[j]]], [1.0]
    return _blend(friction, _coordinate(friction, t, qd, q[BOGIE_X_DOFS[j // 3]] - lo.axle_offsets()[j]))


def _blend(friction: FrictionMap, pos: float) -> tuple[list[ContactCondition], list[float]]:
    """Conditions and weights at ``pos`` (linear blend over the transition length)."""
    positions = friction.positions
    i = max(int(np.searchsorted(np.asarray(positions), pos, side="right")) - 1, 0)
    half = 0.5 * friction.transition_length
    if half > 0:
        if i + 1 < len(positions) and pos > positions[i + 1] - half:
            lam = (pos - (positions[i + 1] - half)) / friction.transition_length
            return [friction.conditions[i], friction.conditions[i + 1]], [1 - lam, lam]
        if i > 0 and pos < positions[i] + half:
            lam = (pos - (positions[i] - half)) / friction.transition_length
            return [friction.conditions[i - 1], friction.conditions[i]], [1 - lam, lam]
    return [friction.conditions[i]], [1.0]


def simulate_reference(params: ModelParams, friction: FrictionMap, speed: float, notch: int, duration: float,
                       sample_dt: float = 0.01, rtol: float = 1e-8, atol: float = 1e-9,
                       method: str = "LSODA") -> ReferenceResult:
    """Integrate the model from static equilibrium at ``speed`` with constant notch, no compensation."""
    if params.drive.kind != "envelope":
        raise ValueError(f"the reference implements the 'envelope' drive only, got drive {params.drive.kind!r}")
    if params.drive.torque_time_constant > 0:
        raise ValueError("the reference implements the thesis drive (torque_time_constant = 0) only")
    friction = friction.in_condition_set(params.condition_set)  # as the simulator installs it
    pm = pack_model(params)
    m = pm.matrices
    n = m.n_dof
    lo = params.loco
    r = lo.wheel_radius
    rho = lo.motor_reaction
    P = pm.P

    def rhs(t, y):
        q, qd = y[:n], y[n:2 * n]
        f = np.zeros(n)
        ax = _axle_forces(pm, friction, t, q, qd, held)
        # No compensation: the axle torque is the notch envelope at the wheel's surface speed.
        torque = np.array([float(tractive_envelope_numpy(qd[SPIN_DOFS[j]] * r, notch, params.drive)) * r / 6.0
                           for j in range(6)])
        dml = np.zeros(6)
        e_motor = e_creep = e_lift = 0.0
        for k in range(2):
            xb, tb = BOGIE_X_DOFS[k], BOGIE_THETA_DOFS[k]
            fk = ax[3 * k:3 * k + 3, 0]
            tk = torque[3 * k:3 * k + 3]
            f[xb] += fk.sum()
            f[tb] += lo.rail_force_lever * fk.sum() + rho * tk.sum()
            for i in range(3):
                j = 3 * k + i
                f[SPIN_DOFS[j]] += tk[i] - r * fk[i]
                e_motor += tk[i] * (qd[SPIN_DOFS[j]] + rho * qd[tb])
                e_creep += fk[i] * ax[j, 1]
                # k0 scale blended like the force (as the kernel does in transitions)
                conds, weights = _rail(friction, t, q, qd, lo, j, held)
                scale = sum(wt * c.wear_scale(params.wear) for c, wt in zip(conds, weights))
                pw = abs(0.5 * fk[i] * ax[j, 1])
                _, area = _area(params, 0.5 * max(ax[j, 3], 0.0))
                dml[j] = 2.0 * float(mass_loss_rate_numpy(pw, area, params.wear, scale))
                if ax[j, 3] < 0:
                    f[WHEEL_Z_DOFS[j]] += -ax[j, 3]
                    e_lift += -ax[j, 3] * qd[WHEEL_Z_DOFS[j]]
        e_res = e_grade = 0.0
        for grp, ix_slot, g_slot in ((0, P_IXRES_LOCO, P_GRADE_LOCO), (1, P_IXRES_TRAIN, P_GRADE_TRAIN)):
            ix = int(P[ix_slot])
            c0, c1, c2 = P[P_RL0 + 3 * grp:P_RL0 + 3 * grp + 3]
            v = qd[ix]
            res = (c0 + c1 * abs(v) + c2 * v * v) * np.tanh(v / 0.05)
            f[ix] -= res + P[g_slot]
            e_res += res * v
            e_grade -= P[g_slot] * v
        qdd = (f - m.K @ q - m.C @ qd) / m.mass
        e_damp = qd @ m.C @ qd
        return np.concatenate([qd, qdd, dml, [e_motor, e_creep, e_damp, e_res, e_grade, e_lift]])

    x0 = initial_state(pm, speed)
    y0 = np.concatenate([x0[:2 * n], np.zeros(12)])
    t_eval = np.arange(0.0, duration + 1e-12, sample_dt)
    held = _start_segments(friction, x0[:n], x0[n:2 * n], lo) if _discontinuous(friction) else None
    ts, Y, seg_at, nfev = _integrate_pieces(rhs, friction, held, lo, n, y0, duration, t_eval, method, rtol, atol)
    creep = np.empty((Y.shape[0], 6))
    force = np.empty((Y.shape[0], 6))
    normal = np.empty((Y.shape[0], 6))
    mech = np.empty(Y.shape[0])
    for i, y in enumerate(Y):
        ax = _axle_forces(pm, friction, ts[i], y[:n], y[n:2 * n], seg_at[i])
        force[i], creep[i], normal[i] = ax[:, 0], ax[:, 2], np.maximum(ax[:, 3], 0.0)
        mech[i] = 0.5 * np.sum(m.mass * y[n:2 * n] ** 2) + 0.5 * y[:n] @ m.K @ y[:n]
    names = ("motor", "creep", "damper", "resistance", "grade", "lift")
    energy = {nm: Y[:, 2 * n + 6 + i] for i, nm in enumerate(names)}
    return ReferenceResult(ts, Y[:, n + BODY_X], creep, force, normal, Y[:, 2 * n:2 * n + 6], energy, mech,
                           nfev, Y[:, :2 * n].copy())


def _discontinuous(friction: FrictionMap) -> bool:
    """Whether the map's force jumps (several segments, no blend): then the integration runs piecewise."""
    return len(friction.positions) > 1 and friction.transition_length == 0.0


def _start_segments(friction: FrictionMap, q, qd, lo) -> list[int]:
    positions = np.asarray(friction.positions)
    return [max(int(np.searchsorted(positions, _coordinate(friction, 0.0, qd, q[BOGIE_X_DOFS[j // 3]]
                                                           - lo.axle_offsets()[j]), side="right")) - 1, 0)
            for j in range(6)]


def _crossing_events(friction: FrictionMap, held: list[int], lo, n: int) -> list:
    """solve_ivp events, one per (axle, next edge) the trigger coordinate can cross from its segment:
    up for every trigger, down for a position (the speed trigger is latched, time only grows)."""
    events = []
    axles = range(6) if friction.trigger == "position" else range(1)
    for j in axles:
        for step, direction in ((1, 1.0), (-1, -1.0)):
            i = held[j] + (1 if step > 0 else 0)  # the boundary above / the segment's own start below
            if not 0 < i < len(friction.positions) or (direction < 0 and friction.trigger != "position"):
                continue
            edge = friction.positions[i]
            def event(t, y, j=j, edge=edge):
                pos = y[BOGIE_X_DOFS[j // 3]] - lo.axle_offsets()[j]
                return _coordinate(friction, t, y[n:2 * n], pos) - edge
            event.terminal, event.direction = True, direction
            events.append((event, j, step))
    return events


def _integrate_pieces(rhs, friction, held, lo, n, y0, duration, t_eval, method, rtol, atol):
    """solve_ivp over [0, duration], restarted at every crossing of a friction edge (``held`` the
    axles' segments, mutated; None: one smooth run).  Returns (t, Y, the segments at each sample, nfev)."""
    t, y, ts, ys, segs, nfev = 0.0, y0, [], [], [], 0
    while True:
        events = _crossing_events(friction, held, lo, n) if held is not None else []
        te = t_eval[(t_eval >= t) if not ts else (t_eval > t)]
        sol = solve_ivp(rhs, (t, duration), y, method=method, t_eval=te, rtol=rtol, atol=atol,
                        events=[e for e, _, _ in events] or None)
        if not sol.success:
            raise RuntimeError(f"reference integration failed: {sol.message}")
        nfev += sol.nfev
        ts.extend(sol.t)
        ys.extend(sol.y.T)
        segs.extend([None if held is None else list(held)] * sol.t.size)
        if sol.status != 1:
            return np.array(ts), np.array(ys), segs, nfev
        fired = min((k for k in range(len(events)) if sol.t_events[k].size), key=lambda k: sol.t_events[k][0])
        _, j, step = events[fired]
        t, y = float(sol.t_events[fired][0]), sol.y_events[fired][0]
        if friction.trigger != "position":
            for a in range(6):
                held[a] += step
            continue
        held[j] += step
        # the other axles from where they stand now: one that crossed at the same instant (the axles of a
        # bogie share x_b) would start past its edge, where solve_ivp never reports the crossing
        positions = np.asarray(friction.positions)
        for a in range(6):
            if a != j:
                pos = y[BOGIE_X_DOFS[a // 3]] - lo.axle_offsets()[a]
                held[a] = max(int(np.searchsorted(positions, pos, side="right")) - 1, 0)


def _area(params: ModelParams, wheel_load: float) -> tuple[float, float]:
    """(scale, contact area π a b in mm²) at ``wheel_load``."""
    c = params.contact
    scale = (max(wheel_load, 0.0) / c.reference_wheel_load) ** (2 / 3) if c.hertz_scaling else 1.0
    return scale, c.nominal_area_mm2 * scale
