"""NumPy/SciPy references of the detailed drives (``motors.py``), for the tests.

* ``integrate_open_loop``: the machine ODEs (induction: eq. 3.13–3.15 in flux-linkage form; DC:
  armature and field circuits) with a piecewise-constant voltage sequence and a fixed shaft speed,
  integrated by ``scipy.integrate.solve_ivp`` (DOP853, tight tolerances) — against which the
  kernel's closed-form trapezoidal steps are compared.
* ``induction_steady_torque`` / ``dc_steady_torque``: steady-state torque capability from the
  machines' phasor / DC equations (the sizing check of docs/model.md §Drives).
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ..params import DCMotorParams, InductionMotorParams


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
