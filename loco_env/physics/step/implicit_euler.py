"""Implicit Euler (``integrator`` 'implicit_euler', code ``integrators.IMPLICIT_EULER``; LocoTraction-v0,
v1): Strang splitting with substep h,
    Φ(h/2) · [B(h) · Φ(h)]^(n−1) · B(h) · Φ(h/2)
with Φ the exact flow of the linear spring–damper system (``toolkit._flow``) and B the impulse step
of the non-spring forces (``_impulse``): motor torques, Polach creep forces, train resistance and
grade, wheel-lift correction.  The creep forces are implicit: per bogie the three new slip
velocities w_j = ω_j r − V_b solve
    w_j⁺ = w_j + h r T_j / I − h ρ L_bh ΣT / I_b − h (r²/I) F_j(w_j⁺) − h β Σ_k F_k(w_k⁺),
β = 1/m_bx + L_bh²/I_b (L_bh: the rail-force lever, ``LocomotiveParams.rail_force_lever``; ρ:
``motor_reaction``), by Newton's method (``toolkit._stage_newton``), which removes the stiff
spin/creep time scale (up to ~10⁴ s⁻¹ at 1 km/h).  Creep uses the bogie contact speed V_b frozen over
h.  First order.  ``_impulse`` also gives every integrator's outputs at a state without moving it
(``observe_row``).
"""
from __future__ import annotations

from numba import njit

from ..layout import AFTER_ENERGY, AFTER_TIME, AFTER_TORQUE, P_H, P_IB, P_IW, P_LBH, P_MBX, P_N_DOF, P_RHO, P_RW, P_VMIN
from .toolkit import (S_CC, S_FZ, S_TENV, S_W0, _apply_impulses, _bogie_contacts, _contact_speed, _drive_torques,
                      _resistance_and_grade, _stage_newton, _tracked_flow, _trigger_coordinate, _wheel_lift)

NEWTON_ITERATIONS = 4  # at most; fewer once an iteration moves no slip (same result, bit for bit)


@njit(cache=True, error_model="numpy")
def _impulse(x, n, comp, notch, P, mdiag, fpos, fpar, ftrans, ftrig, coord, sc, isc, out, report):
    """Impulse step B(h): drive, implicit creep, resistance, grade, wheel lift.

    The friction segment under axle j is looked up at its track position when ``ftrig`` is 0
    (``track.TRIGGERS``), else at ``coord`` for all axles at once (time, s, or peak body speed, m/s).
    ``sc`` (N_SCRATCH,) and ``isc`` (6,) are scratch; with ``report`` the per-axle contact
    quantities of this step go to ``out`` (N_OUT, 6) (the kernel reports the last substep's).
    """
    h = P[P_H]
    rw = P[P_RW]
    iw = P[P_IW]
    ib = P[P_IB]
    lbh = P[P_LBH]
    rho = P[P_RHO]
    mbx = P[P_MBX]
    beta = h * (1.0 / mbx + lbh * lbh / ib)
    a_spin = h * rw * rw / iw
    tq = x[2 * n + AFTER_TORQUE:2 * n + AFTER_TORQUE + 6]
    energy = x[2 * n + AFTER_ENERGY:2 * n + AFTER_ENERGY + 6]
    _drive_torques(x, n, comp, notch, P, tq, sc[S_TENV:S_TENV + 6])
    for k in range(2):
        vb = _contact_speed(x, n, k, P)
        ve = max(abs(vb), P[P_VMIN])
        sum_t = tq[3 * k] + tq[3 * k + 1] + tq[3 * k + 2]
        _bogie_contacts(x, n, k, P, fpos, ftrans, ftrig, coord, vb, out, sc, isc)
        # implicit Euler: w⁺ = w + h r T/I − h ρ L ΣT/I_b − h (r²/I) F(w⁺) − h β ΣF(w⁺)
        for i in range(3):
            sc[S_CC + i] = sc[S_W0 + i] + h * rw * tq[3 * k + i] / iw - h * rho * lbh * sum_t / ib
        _stage_newton(sc, isc, fpar, a_spin, beta, ve, NEWTON_ITERATIONS)
        _apply_impulses(x, n, k, P, h, sc, isc, fpar, out, S_FZ, sum_t, 0.0, False, report, ve)
    _resistance_and_grade(x, n, P, mdiag, h, energy)
    _wheel_lift(x, n, P, h, energy)


@njit(cache=True, error_model="numpy")
def advance(x, comp, notch, n_sub, model, fpos, fpar, ftrans, ftrig, out, buf, sc, isc, track):
    """One control period Φ(h/2)·[B(h)·Φ(h)]^(n−1)·B(h)·Φ(h/2) of ``n_sub`` substeps (arguments as
    ``advance_row``; ``buf``, ``sc``, ``isc`` scratch; with ``track`` the dampers' work is booked)."""
    P = model.P
    mats = model.mats
    n = int(P[P_N_DOF])
    energy = x[2 * n + AFTER_ENERGY:2 * n + AFTER_ENERGY + 6]
    _tracked_flow(x, n, mats[1], model, buf, energy, track)
    for it in range(n_sub):
        coord = _trigger_coordinate(x, n, ftrig, x[2 * n + AFTER_TIME] + it * P[P_H])
        _impulse(x, n, comp, notch, P, model.mdiag, fpos, fpar, ftrans, ftrig, coord, sc, isc, out, it == n_sub - 1)
        _tracked_flow(x, n, mats[1] if it == n_sub - 1 else mats[0], model, buf, energy, track)
    x[2 * n + AFTER_TIME] += n_sub * P[P_H]
