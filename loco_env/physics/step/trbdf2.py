"""TR-BDF2 (``integrator`` 'trbdf2', code ``integrators.TRBDF2``; LocoTraction-v2): the second-order
split step, with the stiff slip stage outside,
    B(h/2) · [Φ(h) · B(h)]^(n−1) · Φ(h) · B(h/2)            (``advance``)
The creep relaxes within a fraction of a substep, so its state must end on its slow manifold: with
the flow last, Φ(h/2)'s spring impulse on the bogie moves the slip off it by O(h), a first-order error
in the reported creep and force (order reduction of splitting with a stiff part; measured on dry rail
at 10 km/h, notch 8: 6 % axle-force error at 2.5 ms with Φ outside, python -m loco_env.tools.order).

B (``_impulse_trbdf2``) is the implicit-Euler impulse step's (``implicit_euler._impulse``) with the
slip stage TR-BDF2 (γ = 2 − √2; Bank et al. 1985, Hosea & Shampine 1996; ``_trbdf2_slips``): a
trapezoidal stage to t + γh, then a BDF2 stage to t + h, each solved by the same Newton iteration
(``toolkit._stage_newton``),
    w_γ = w + (γh/2)(f(w) + f(w_γ)),
    w⁺ = (w_γ − (1−γ)² w)/(γ(2−γ)) + h (1−γ)/(2−γ) f(w⁺),
i.e. w⁺ = w + h f̄ with the mean force F̄ = (F(w) + F(w_γ))/(2(2−γ)) + (1−γ)/(2−γ) F(w⁺), which the
bogie and spin impulses then apply (so they reproduce w⁺ exactly); wear integrates with the same
weights.  Second order and L-stable: with the exact flow Φ around it, the whole step is second order.
The balanced split (``balanced.py``) runs the same B in the same loop (``_b_stage``).
"""
from __future__ import annotations

import math

from numba import njit

from ..integrators import LOCATED
from ..layout import (AFTER_ENERGY, AFTER_TIME, AFTER_TORQUE, P_DRIVE, P_EVENTS, P_H, P_IB, P_IW, P_LBH, P_MBX,
                      P_N_DOF, P_PHI, P_RHO, P_RW, P_TAU, P_VMIN)
from ..motors import DRIVE_ENVELOPE
from ..multibody import AXLE_STRIDE, SPIN0
from .events import close_interval, crossings, piece_reading, report_rail_at_end
from .toolkit import (S_ACC, S_AR, S_CC, S_DACC, S_DZ, S_EV, S_F0, S_FB, S_FG, S_FZ, S_LAM, S_QW, S_RT, S_ST, S_TENV,
                      S_W0, S_WG, S_WN, _apply_impulses, _axle_force, _bogie_contacts, _contact_speed, _drive_torques,
                      _envelope_command, _resistance_and_grade, _stage_newton, _tracked_flow, _trigger_coordinate,
                      _wheel_lift, _wheel_wear_rate)

TRBDF2_NEWTON_ITERATIONS = 3  # at most, per TR-BDF2 stage (each starts near its root: the step start, the extrapolated stage)
TRBDF2_GAMMA = 2.0 - math.sqrt(2.0)  # the stage fraction that makes TR-BDF2 L-stable with one Jacobian form


@njit(cache=True, inline="always", error_model="numpy")
def _trbdf2_slips(x, n, k, comp, notch, P, fpar, sc, isc, midpoint_torque):
    """TR-BDF2 slip stage of bogie k over h (module docstring), on the scratch blocks of ``sc``: end
    slips in wn, end forces F(w⁺) in fz, the mean force F̄ in fb and the mean wear rate in rt; with
    ``midpoint_torque`` (the envelope drive without lag) the axle torques of the substep in the
    state's torque block (and their envelopes in tenv).  The creep's speed V_b moves with the bogie's
    impulse, dV_b/dt = b ΣF + ρ L ΣT / I_b (b = 1/m_b + L²/I_b); each stage takes it at its own time
    from the forces already known (an O(h²) predictor, enough for second order).  Blocks acc, dacc:
    acc[k] (m/s²), the linear flow's acceleration a of V_b at the step's start, which the slips take
    as a forcing in the balanced split (else 0); within the step it moves with the bogie's own
    impulse through its damper terms, a = acc + dacc_x Δẋ_b + dacc_t Δθ̇_b (the same predictor).
    Returns the stage-weighted mean of that forcing over h (m/s²), which the spin impulse applies."""
    h = P[P_H]
    rw = P[P_RW]
    g = TRBDF2_GAMMA
    it0 = 2 * n + AFTER_TORQUE
    vb = _contact_speed(x, n, k, P)
    acc = sc[S_ACC + k]
    dacc_x = sc[S_DACC + 2 * k]
    dacc_t = sc[S_DACC + 2 * k + 1]
    a1 = rw * rw / P[P_IW]
    b1 = 1.0 / P[P_MBX] + P[P_LBH] * P[P_LBH] / P[P_IB]
    sum_t = x[it0 + 3 * k] + x[it0 + 3 * k + 1] + x[it0 + 3 * k + 2]
    reaction = P[P_RHO] * P[P_LBH] * sum_t / P[P_IB]
    vmin = P[P_VMIN]
    ve = max(abs(vb), vmin)
    sum_f0 = 0.0
    for i in range(3):
        sc[S_F0 + i], sc[S_DZ + i] = _axle_force(sc[S_W0 + i], ve, sc[S_QW + i], sc[S_ST + i], fpar, isc[i],
                                                 isc[3 + i], sc[S_LAM + i])
        sum_f0 += sc[S_F0 + i]
    if midpoint_torque:
        # the envelope drive at the substep's mid spin ω + (h/2)(T − r F)/I (an O(h²) predictor): the
        # envelope falls with the wheel's speed (constant power), so a start-of-step torque is first order
        sum_t = 0.0
        for i in range(3):
            j = 3 * k + i
            om = x[n + SPIN0 + AXLE_STRIDE * j]
            om_mid = om + 0.5 * h * (x[it0 + j] - rw * sc[S_F0 + i]) / P[P_IW] - 0.5 * h * acc / rw
            sc[S_TENV + j], x[it0 + j] = _envelope_command(om_mid, comp[j], notch, P, P[P_PHI:P_PHI + 9])
            sum_t += x[it0 + j]
        reaction = P[P_RHO] * P[P_LBH] * sum_t / P[P_IB]
    ve = max(abs(vb + g * h * (b1 * sum_f0 + reaction)), vmin)
    s1 = 0.5 * g * h
    acc_g = acc + g * h * (dacc_x * sum_f0 / P[P_MBX] + dacc_t * (P[P_LBH] * sum_f0 + P[P_RHO] * sum_t) / P[P_IB])
    for i in range(3):
        drive = rw * x[it0 + 3 * k + i] / P[P_IW] - P[P_RHO] * P[P_LBH] * sum_t / P[P_IB]  # r T/I − ρ L ΣT/I_b
        sc[S_CC + i] = (sc[S_W0 + i] + g * h * drive - s1 * (a1 * sc[S_F0 + i] + b1 * sum_f0)
                        - s1 * (acc + acc_g))
        sc[S_WN + i] = sc[S_W0 + i]
    _stage_newton(sc, isc, fpar, s1 * a1, s1 * b1, ve, TRBDF2_NEWTON_ITERATIONS)
    d = (1.0 - g) / (2.0 - g)
    s2 = d * h
    sum_fg = sc[S_FZ] + sc[S_FZ + 1] + sc[S_FZ + 2]
    ve = max(abs(vb + h * (b1 * sum_fg + reaction)), vmin)
    acc_1 = acc + h * (dacc_x * sum_fg / P[P_MBX] + dacc_t * (P[P_LBH] * sum_fg + P[P_RHO] * sum_t) / P[P_IB])
    for i in range(3):
        j = 3 * k + i
        drive = rw * x[it0 + j] / P[P_IW] - P[P_RHO] * P[P_LBH] * sum_t / P[P_IB]
        w0 = sc[S_W0 + i]
        wg = sc[S_WG + i] = sc[S_WN + i]
        sc[S_FG + i] = sc[S_FZ + i]
        sc[S_CC + i] = (wg - (1.0 - g) * (1.0 - g) * w0) / (g * (2.0 - g)) + s2 * drive - s2 * acc_1
        sc[S_WN + i] = w0 + (wg - w0) / g  # linear extrapolation of the first stage
    _stage_newton(sc, isc, fpar, s2 * a1, s2 * b1, ve, TRBDF2_NEWTON_ITERATIONS)
    bw = 0.5 / (2.0 - g)
    for i in range(3):
        sc[S_FB + i] = bw * (sc[S_F0 + i] + sc[S_FG + i]) + d * sc[S_FZ + i]
        lam = sc[S_LAM + i]
        scale = (1.0 - lam) * fpar[isc[i], 5] + lam * fpar[isc[3 + i], 5]
        ar = sc[S_AR + i]
        sc[S_RT + i] = (bw * (_wheel_wear_rate(sc[S_F0 + i], sc[S_W0 + i], ar, P, scale)
                              + _wheel_wear_rate(sc[S_FG + i], sc[S_WG + i], ar, P, scale))
                        + d * _wheel_wear_rate(sc[S_FZ + i], sc[S_WN + i], ar, P, scale))
    return bw * (acc + acc_g) + d * acc_1


@njit(cache=True, error_model="numpy")
def _impulse_trbdf2(x, n, comp, notch, P, mdiag, fpos, fpar, ftrans, ftrig, coord, sc, isc, out, report, drive=True):
    """Impulse step B(h) with the TR-BDF2 slip stage (``integrator`` 'trbdf2' and 'trbdf2_balanced';
    ``_impulse`` is the implicit-Euler one): the same contact, Newton and impulse helpers around
    the two-stage slip solve ``_trbdf2_slips``.

    The friction segment under axle j is looked up at its track position when ``ftrig`` is 0
    (``track.TRIGGERS``), else at ``coord`` for all axles at once (time, s, or peak body speed, m/s).
    ``sc`` (N_SCRATCH,) and ``isc`` (6,) are scratch; with ``report`` the per-axle contact
    quantities of this step go to ``out`` (N_OUT, 6) (the kernel reports the last substep's).  Without
    ``drive`` the axle torques already in the state act (``_located_impulse`` drives once per interval and
    cuts the rest into pieces; the envelope drive without lag still takes each piece's midpoint torque).
    """
    h = P[P_H]
    tq = x[2 * n + AFTER_TORQUE:2 * n + AFTER_TORQUE + 6]
    energy = x[2 * n + AFTER_ENERGY:2 * n + AFTER_ENERGY + 6]
    if drive:
        _drive_torques(x, n, comp, notch, P, tq, sc[S_TENV:S_TENV + 6])
    midpoint_torque = int(P[P_DRIVE]) == DRIVE_ENVELOPE and P[P_TAU] <= 0.0
    for k in range(2):
        vb = _contact_speed(x, n, k, P)
        ve = max(abs(vb), P[P_VMIN])
        _bogie_contacts(x, n, k, P, fpos, ftrans, ftrig, coord, vb, out, sc, isc)
        acc = _trbdf2_slips(x, n, k, comp, notch, P, fpar, sc, isc, midpoint_torque)
        sum_t = tq[3 * k] + tq[3 * k + 1] + tq[3 * k + 2]
        # the impulses of the stages' mean force F̄; wear from the stages' mean rate
        _apply_impulses(x, n, k, P, h, sc, isc, fpar, out, S_FB, sum_t, acc, True, report, ve)
    _resistance_and_grade(x, n, P, mdiag, h, energy)
    _wheel_lift(x, n, P, h, energy)


@njit(cache=True, error_model="numpy")
def _located_impulse(x, n, comp, notch, Q, model, fpos, fpar, ftrans, ftrig, t, before, after, sc, isc, out, report):
    """The impulse step over [t − before, t + after] (Q[P_H] = before + after, s) cut at the friction
    map's crossings into pieces of their own length, each reading the map at its midpoint
    (``events.py``); the drive acts once over the whole interval.  Arguments as ``_impulse_trbdf2``."""
    m, c0, rate, floor = crossings(x, n, model, fpos, ftrans, ftrig, t, before, after, sc)
    _drive_torques(x, n, comp, notch, Q, x[2 * n + AFTER_TORQUE:2 * n + AFTER_TORQUE + 6], sc[S_TENV:S_TENV + 6])
    R = Q.copy() if m else Q  # one piece: its length is Q's (before + after = Q[P_H] exactly), no copy
    lo = -before
    for e in range(m + 1):
        hi = sc[S_EV + e] if e < m else after
        if hi > lo:
            if m:  # without a crossing R is Q itself, of the interval's length already
                R[P_H] = hi - lo
            coord = piece_reading(x, n, ftrig, c0, rate, floor, 0.5 * (lo + hi), sc)
            _impulse_trbdf2(x, n, comp, notch, R, model.mdiag, fpos, fpar, ftrans, ftrig, coord, sc, isc, out,
                            report and e == m, False)
        lo = hi
    close_interval(x, n, ftrig, c0, rate, floor, after, sc)
    if report:
        report_rail_at_end(x, n, Q, fpos, fpar, ftrans, ftrig, max(floor, c0 + rate * after), out)


@njit(cache=True, inline="always", error_model="numpy")
def _b_stage(x, n, it, n_sub, t0, comp, notch, model, half, fpos, fpar, ftrans, ftrig, out, sc, isc):
    """Impulse ``it`` (0 … n_sub) of the loop B(h/2)·[Φ(h)·B(h)]^(n−1)·Φ(h)·B(h/2): ``half`` (P with
    h/2) first and last, P between; the last one reports to ``out``.  The impulse at the state's time
    t0 + it·h stands for [t0 + it·h − b, t0 + it·h + a] (b = 0 first, a = 0 last, else h/2): per-impulse
    friction reads the map once (a time trigger at the interval's start), located friction
    (``P[P_EVENTS]``, ``events.py``) cuts the interval at the map's crossings."""
    P = model.P
    h = P[P_H]
    Q = half if it == 0 or it == n_sub else P
    if P[P_EVENTS] == LOCATED:
        _located_impulse(x, n, comp, notch, Q, model, fpos, fpar, ftrans, ftrig, t0 + it * h,
                        0.0 if it == 0 else 0.5 * h, 0.0 if it == n_sub else 0.5 * h, sc, isc, out, it == n_sub)
        return
    coord = _trigger_coordinate(x, n, ftrig, t0 + max(it * h - 0.5 * h, 0.0))
    _impulse_trbdf2(x, n, comp, notch, Q, model.mdiag, fpos, fpar, ftrans, ftrig, coord, sc, isc, out, it == n_sub)


@njit(cache=True, inline="always", error_model="numpy")
def _half_step(P):
    """A copy of the packed parameters with the substep halved (the first and last impulse)."""
    half = P.copy()
    half[P_H] = 0.5 * P[P_H]
    return half


@njit(cache=True, error_model="numpy")
def advance(x, comp, notch, n_sub, model, fpos, fpar, ftrans, ftrig, out, buf, sc, isc, track):
    """One control period B(h/2)·[Φ(h)·B(h)]^(n−1)·Φ(h)·B(h/2) of ``n_sub`` substeps (arguments as
    ``advance_row``; ``buf``, ``sc``, ``isc`` scratch; with ``track`` the dampers' work is booked).
    The slips take no forcing: the scratch blocks acc, dacc are zero."""
    P = model.P
    n = int(P[P_N_DOF])
    half = _half_step(P)
    energy = x[2 * n + AFTER_ENERGY:2 * n + AFTER_ENERGY + 6]
    t0 = x[2 * n + AFTER_TIME]
    sc[S_ACC:S_ACC + 2] = 0.0
    sc[S_DACC:S_DACC + 4] = 0.0
    for it in range(n_sub + 1):
        if it > 0:
            _tracked_flow(x, n, model.mats[0], model, buf, energy, track)
        _b_stage(x, n, it, n_sub, t0, comp, notch, model, half, fpos, fpar, ftrans, ftrig, out, sc, isc)
    x[2 * n + AFTER_TIME] += n_sub * P[P_H]
