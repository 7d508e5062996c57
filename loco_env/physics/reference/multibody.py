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


def _axle_forces(pm: PackedModel, friction: FrictionMap, t: float, q, qd):
    """Per-axle rows (force N, slip velocity m/s, creep, linear normal load N) for one state at time t."""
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
        pos = q[xb] - lo.axle_offsets()[j]
        conds, weights = _blend(friction, _coordinate(friction, t, qd, pos))
        f = sum(wt * 2.0 * float(polach_force_numpy(s, ve, 0.5 * max(nl, 0.0), c, p.contact))
                for c, wt in zip(conds, weights))
        out[j] = (f, w, s, nl)
    return out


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
        ax = _axle_forces(pm, friction, t, q, qd)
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
                conds, weights = _blend(friction, _coordinate(friction, t, qd, q[xb] - lo.axle_offsets()[j]))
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
    sol = solve_ivp(rhs, (0.0, duration), y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"reference integration failed: {sol.message}")
    Y = sol.y.T
    creep = np.empty((Y.shape[0], 6))
    force = np.empty((Y.shape[0], 6))
    normal = np.empty((Y.shape[0], 6))
    mech = np.empty(Y.shape[0])
    for i, y in enumerate(Y):
        ax = _axle_forces(pm, friction, sol.t[i], y[:n], y[n:2 * n])
        force[i], creep[i], normal[i] = ax[:, 0], ax[:, 2], np.maximum(ax[:, 3], 0.0)
        mech[i] = 0.5 * np.sum(m.mass * y[n:2 * n] ** 2) + 0.5 * y[:n] @ m.K @ y[:n]
    names = ("motor", "creep", "damper", "resistance", "grade", "lift")
    energy = {nm: Y[:, 2 * n + 6 + i] for i, nm in enumerate(names)}
    return ReferenceResult(sol.t, Y[:, n + BODY_X], creep, force, normal, Y[:, 2 * n:2 * n + 6], energy, mech, sol.nfev,
                           Y[:, :2 * n].copy())


def _area(params: ModelParams, wheel_load: float) -> tuple[float, float]:
    """(scale, contact area π a b in mm²) at ``wheel_load``."""
    c = params.contact
    scale = (max(wheel_load, 0.0) / c.reference_wheel_load) ** (2 / 3) if c.hertz_scaling else 1.0
    return scale, c.nominal_area_mm2 * scale
