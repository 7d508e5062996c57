"""NumPy/SciPy references of the detailed drives (``physics/motors/``), for the tests.

* ``integrate_open_loop``: the machine ODEs (induction: eq. 3.13–3.15 in flux-linkage form; DC:
  armature and field circuits) with a piecewise-constant voltage sequence and a fixed shaft speed,
  integrated by ``scipy.integrate.solve_ivp`` (DOP853, tight tolerances) — against which the
  kernel's closed-form trapezoidal steps are compared.
* ``averaged_dtc_reference`` / ``dc_loop_reference``: the averaged DTC and the DC current loops
  re-implemented in NumPy around the exactly integrated machine (closed-loop references).
* ``induction_steady_torque``: steady-state torque capability from the phasor equations (the sizing
  table of docs/drives.md).
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ...params import DCMotorParams, InductionMotorParams


def induction_rhs(y: np.ndarray, v: complex, wm: float, m: InductionMotorParams) -> np.ndarray:
    """d/dt of (ψsα, ψsβ, ψrα, ψrβ), V, at stator voltage ``v`` and shaft speed ``wm``."""
    ps, pr = complex(y[0], y[1]), complex(y[2], y[3])
    ls, lr, lm = m.stator_inductance, m.rotor_inductance, m.magnetising_inductance
    det = ls * lr - lm * lm
    i_s = (lr * ps - lm * pr) / det
    i_r = (ls * pr - lm * ps) / det
    dps = v - m.stator_resistance * i_s
    dpr = -m.rotor_resistance * i_r + 1j * m.pole_pairs * wm * pr
    return np.array([dps.real, dps.imag, dpr.real, dpr.imag])


def induction_torque(y: np.ndarray, m: InductionMotorParams) -> float:
    """Te = 3/2 p Lm / (σ Ls Lr) Im(ψs conj(ψr)) (eq. 3.13), N·m."""
    ls, lr, lm = m.stator_inductance, m.rotor_inductance, m.magnetising_inductance
    ps, pr = complex(y[0], y[1]), complex(y[2], y[3])
    return 1.5 * m.pole_pairs * lm / (ls * lr - lm * lm) * (ps * np.conj(pr)).imag


def dc_rhs(y: np.ndarray, va: float, vf: float, wm: float, m: DCMotorParams) -> np.ndarray:
    """d/dt of (I_a, I_f), A/s."""
    ia, i_f = y
    return np.array([(va - m.armature_resistance * ia - m.field_constant * i_f * wm) / m.armature_inductance,
                     (vf - m.field_resistance * i_f) / m.field_inductance])


def integrate_open_loop(kind: str, y0: np.ndarray, voltages: np.ndarray, dt: float, wm: float, motor) -> np.ndarray:
    """States after each interval of ``dt`` s under the piecewise-constant ``voltages`` (complex
    stator voltages for 'induction', rows (V_a, V_f) for 'dc'), at fixed shaft speed ``wm`` rad/s."""
    y = np.asarray(y0, dtype=float).copy()
    out = []
    for v in voltages:
        if kind == "dc":
            f = lambda t, s, v=v: dc_rhs(s, v[0], v[1], wm, motor)  # noqa: E731
        else:
            f = lambda t, s, v=v: induction_rhs(s, complex(v), wm, motor)  # noqa: E731
        y = solve_ivp(f, (0.0, dt), y, method="DOP853", rtol=1e-11, atol=1e-11).y[:, -1]
        out.append(y.copy())
    return np.array(out)


def induction_steady_torque(m: InductionMotorParams, wm: float, psi_s: float, slip: np.ndarray):
    """Steady torque (N·m), stator current (A) and voltage (V) magnitudes at stator-flux magnitude
    ``psi_s`` and slip frequencies ``slip`` (rad/s), from the phasor equations in the synchronous
    frame:  vs = Rs is + j ωs ψs,  0 = Rr ir + j ωslip ψr."""
    ls, lr, lm = m.stator_inductance, m.rotor_inductance, m.magnetising_inductance
    slip = np.asarray(slip, dtype=float)
    tau_r = lr / m.rotor_resistance
    z = ls - 1j * slip * lm ** 2 / (m.rotor_resistance * (1 + 1j * slip * tau_r))  # ψs / is
    i_s = psi_s / z
    torque = 1.5 * m.pole_pairs * np.imag(np.conj(z * i_s) * i_s)
    ws = m.pole_pairs * wm + slip
    v = m.stator_resistance * i_s + 1j * ws * psi_s
    return torque, np.abs(i_s), np.abs(v)


def _hold(rhs, y: np.ndarray, dt: float, extra: int = 1) -> np.ndarray:
    """Integrate ``rhs(y) -> (dy, dtorque)`` over dt with solve_ivp; the last state is ∫Te dt."""
    def f(t, s):
        dy, te = rhs(s[:-extra])
        return np.append(dy, te)
    return solve_ivp(f, (0.0, dt), np.append(y, 0.0), method="DOP853", rtol=1e-10, atol=1e-9).y[:, -1]


def averaged_dtc_reference(params, t_ref: np.ndarray, wm: float) -> np.ndarray:
    """The averaged DTC loop of ``motors._im_averaged`` in plain NumPy, the machine integrated
    exactly (solve_ivp) under the held voltage of each sample (h = ``params.substep``); returns the
    mean torque per sample.  ``params``: a ``ModelParams``."""
    m, h = params.drive.induction, params.substep
    ls, lr, lm = m.stator_inductance, m.rotor_inductance, m.magnetising_inductance
    det = ls * lr - lm * lm
    p, rs, rr = m.pole_pairs, m.stator_resistance, m.rotor_resistance
    vmax = m.dc_link_voltage / np.sqrt(3)
    psi_rated = m.voltage_margin * vmax / (p * params.motor_speed(m.base_speed))
    psi_ref = min(psi_rated, m.voltage_margin * vmax / max(abs(p * wm), 1e-9))
    delta_max = 1.2
    # magnetised at zero torque: ψs = ψ*, ψr = (Lm/Ls) ψ*, voltage Rs is + j p ωm ψs
    ps, pr = complex(psi_ref), complex(lm / ls * psi_ref)
    v_applied = rs * psi_ref / ls + 1j * p * wm * psi_ref
    integ, t_mean = 0.0, 0.0
    out = np.empty(len(t_ref))
    for k, tr in enumerate(t_ref):
        i_s = (lr * ps - lm * pr) / det
        if abs(i_s) > m.current_limit:
            tr = tr * m.current_limit / abs(i_s)
        err = tr - t_mean
        integ_old = integ
        integ = float(np.clip(integ + m.torque_gain * h / m.torque_integral_time * err, -delta_max, delta_max))
        gain = 1.5 * p * lm / det * psi_ref * max(abs(pr), 1e-3)
        ff = np.arcsin(np.clip(tr / gain, -np.sin(delta_max), np.sin(delta_max)))
        delta = float(np.clip(ff + m.torque_gain * err + integ, -delta_max, delta_max))
        ps_pred = ps + (v_applied - rs * i_s) * h
        w_flux = p * wm + 2.0 * rr * tr / (3.0 * p * max(abs(pr) ** 2, 1e-6))
        target = psi_ref * np.exp(1j * (np.angle(pr) + 2.0 * w_flux * h + delta))
        v_cmd = (target - ps_pred) / h + rs * i_s
        if abs(v_cmd) > vmax:
            v_cmd *= vmax / abs(v_cmd)
            integ = integ_old
        y = np.array([ps.real, ps.imag, pr.real, pr.imag])
        s = _hold(lambda z, v=v_applied: (induction_rhs(z, v, wm, m), induction_torque(z, m)), y, h)
        ps, pr = complex(s[0], s[1]), complex(s[2], s[3])
        t_mean = s[4] / h
        out[k] = t_mean
        v_applied = v_cmd
    return out


def dc_loop_reference(params, t_ref: np.ndarray, wm: float) -> np.ndarray:
    """The DC drive's current loops of ``motors._dc_drive`` in plain NumPy, the machine integrated
    exactly under the held voltages of each sample; returns the mean torque per sample."""
    m, h = params.drive.dc, params.substep
    w_base = params.motor_speed(m.base_speed)
    if_ref = m.rated_field_current * np.clip(w_base / max(abs(wm), 1e-9), m.min_field_fraction, 1.0)
    ia, i_f = 0.0, if_ref
    aint, fint = 0.0, m.field_resistance * if_ref
    out = np.empty(len(t_ref))
    for k, tr in enumerate(t_ref):
        ef = if_ref - i_f
        fint_new = fint + m.field_bandwidth * m.field_resistance * ef * h
        vf = m.field_bandwidth * m.field_inductance * ef + fint_new
        if not 0.0 <= vf <= m.field_voltage:
            vf = float(np.clip(vf, 0.0, m.field_voltage))
        else:
            fint = fint_new
        flux = m.field_constant * max(i_f, 1e-3 * m.rated_field_current)
        imax = min(m.current_limit, m.commutation_limit / max(abs(wm), 1e-9))
        ea = float(np.clip(tr / flux, -imax, imax)) - ia
        aint_new = aint + m.current_bandwidth * m.armature_resistance * ea * h
        va = m.current_bandwidth * m.armature_inductance * ea + aint_new + m.field_constant * i_f * wm
        if abs(va) > m.armature_voltage:
            va = float(np.clip(va, -m.armature_voltage, m.armature_voltage))
        else:
            aint = aint_new
        s = _hold(lambda z: (dc_rhs(z, va, vf, wm, m), m.field_constant * z[1] * z[0]), np.array([ia, i_f]), h)
        ia, i_f = s[0], s[1]
        out[k] = s[2] / h
    return out
