"""Detailed traction drives: induction motors under averaged or switching DTC, and DC motors.

One motor per axle.  Each motor owns ``N_MOTOR_STATE`` floats of the state vector and advances
over one mechanical substep h with its shaft speed frozen (the mechanics sees the substep's mean
torque).  Parameters are packed into ``N_MOTOR_PARAMS`` floats (``pack_motor``).

Induction machine, stationary αβ frame, amplitude-invariant space vectors, flux linkages as state
(eq. 3.14–3.15 solved for the currents):
    dψs/dt = vs − Rs is,        dψr/dt = −Rr ir + j p ωm ψr
    is = (Lr ψs − Lm ψr) / D,   ir = (Ls ψr − Lm ψs) / D,   D = σ Ls Lr
    Te = 3/2 p Im(ψs* is) = 3/2 p Lm / (σ Ls Lr) |ψs| |ψr| sin(ρs − ρr)          (eq. 3.13)
Averaged DTC (kind 1; DTC-SVM with amplitude and angle control of the stator flux, the scheme of
Paper F's ref. [17]): once per substep (the control sample Ts = h) the controller reads ψs, ψr
(ideal estimator) and the last sample's mean torque T̄e, predicts ψs one sample ahead under the
voltage already commanded (one-sample computational delay), and commands the voltage that moves
ψs to its reference two samples ahead:
    ψs* = ψ* exp(j(ρr + 2 ωψr Ts + δ*)),   ψ* = min(ψrated, kv Vmax / |p ωm|)   (field weakening)
    δ* = asin(T* σ Ls Lr / (3/2 p Lm ψ* |ψr|)) + PI(T* − T̄e)                      (load angle)
    ωψr = p ωm + 2 Rr T* / (3 p |ψr|²)                                          (rotation + slip)
    v* = (ψs* − ψs,pred) / Ts + Rs is,   |v*| ≤ Vmax = Vdc / √3                (linear SVM limit)
The inverter current limit scales T* down where |is| exceeds it.
Switching DTC (kind 2): every ``switching_sample`` a two-level flux comparator and a three-level
torque comparator pick one of the inverter's eight vectors (2/3 Vdc at k·60°, or a zero vector
chosen to switch one leg) from the optimum switching table (Fig. 22) by the sector of ψs.
DC machine (kind 3), separately excited:  La dIa/dt = Va − Ra Ia − Km If ωm,  Lf dIf/dt = Vf − Rf If,
Te = Km If Ia; PI armature-current and field-current loops (sample h), field weakened ∝ 1/ω above
the base speed, armature current limited by |Ia| ≤ Imax and |Ia ωm| ≤ commutation limit.

Numerics: the electrical part is linear in the state for a frozen shaft speed, so every
electrical substep is the trapezoidal rule (implicit, A-stable, second order), solved in closed
form (2×2 complex for the induction machine, triangular for the DC machine).  Evaluated at the
midpoint state it closes the energy balance exactly: input = Δ(magnetic energy) + copper losses
+ shaft work (accumulated per motor in ``N_MOTOR_ENERGY`` slots).  Iron and inverter losses are
not modelled (docs/model.md §8).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

DRIVE_ENVELOPE, DRIVE_INDUCTION, DRIVE_INDUCTION_DTC, DRIVE_DC = range(4)

# Per-motor state slots.  Induction: flux linkages, torque-loop integral, commanded voltage
# (applied next sample), comparator outputs and inverter switch state (switching DTC).
(M_PSA, M_PSB, M_PRA, M_PRB, M_INT, M_VA, M_VB, M_SW) = range(8)
M_CPSI, M_CT = M_INT, M_VA  # switching DTC reuses the averaged loop's slots for its comparators
M_TMEAN = M_SW  # averaged DTC: mean torque over the last sample (synchronously sampled currents)
M_TOFF = M_VB  # switching DTC: offset of the torque comparator's centre (mean-torque correction)
MEAN_TORQUE_TIME = 0.02  # s: time constant of the switching DTC's mean-torque correction
# DC: armature current, field current, armature and field PI integrals (same 8 slots).
(M_IA, M_IF, M_IA_INT, M_IF_INT) = range(4)
N_MOTOR_STATE = 8
# Per-motor energy accumulators, J: electrical input, copper losses, shaft work.
ME_INPUT, ME_COPPER, ME_SHAFT = range(3)
N_MOTOR_ENERGY = 3

# Packed motor parameters.  Induction:
(D_RS, D_RR, D_LS, D_LR, D_LM, D_P, D_VDC, D_PSI, D_KV, D_KP, D_TI, D_IMAX, D_NSUB, D_FBAND,
 D_TBAND) = range(15)
# DC (same vector, other meaning):
(D_RA, D_LA, D_RF, D_LF, D_KM, D_IFR, D_IFMIN, D_VA, D_VF, D_DC_WBASE, D_DC_IMAX, D_COMM, D_WCA, D_WCF,
 D_DC_NSUB) = range(15)
N_MOTOR_PARAMS = 15
SQRT3 = math.sqrt(3.0)
DELTA_MAX = 1.2  # rad: bound of the averaged DTC's load-angle reference (pull-out at π/2)
SIN_DELTA_MAX = math.sin(DELTA_MAX)


# -- induction machine --------------------------------------------------------------------------
@njit(cache=True, inline="always", error_model="numpy")
def _im_currents(ps, pr, D):
    """(is, ir), A, from the flux linkages ψs, ψr (complex, V·s)."""
    ls, lr, lm = D[D_LS], D[D_LR], D[D_LM]
    det = ls * lr - lm * lm
    return (lr * ps - lm * pr) / det, (ls * pr - lm * ps) / det


@njit(cache=True, inline="always", error_model="numpy")
def _im_torque(ps, i_s, D):
    """Te = 3/2 p Im(ψs* is), N·m."""
    return 1.5 * D[D_P] * (ps.real * i_s.imag - ps.imag * i_s.real)


@njit(cache=True, inline="always", error_model="numpy")
def _im_matrices(wm, he, D):
    """Coefficients of one trapezoidal step of length ``he`` at shaft speed ``wm``: A of
    dy/dt = A y + b, y = (ψs, ψr), and (I − he/2 A)⁻¹ (both 2 × 2 complex, row-major)."""
    rs, rr, ls, lr, lm = D[D_RS], D[D_RR], D[D_LS], D[D_LR], D[D_LM]
    det = ls * lr - lm * lm
    a11 = complex(-rs * lr / det, 0.0)
    a12 = complex(rs * lm / det, 0.0)
    a21 = complex(rr * lm / det, 0.0)
    a22 = complex(-rr * ls / det, D[D_P] * wm)
    k = 0.5 * he
    m11 = 1.0 - k * a11
    m12 = -k * a12
    m21 = -k * a21
    m22 = 1.0 - k * a22
    dm = m11 * m22 - m12 * m21
    return a11, a12, a21, a22, m22 / dm, -m12 / dm, -m21 / dm, m11 / dm


@njit(cache=True, inline="always", error_model="numpy")
def _im_step(xm, vs, wm, he, D, em, a11, a12, a21, a22, n11, n12, n21, n22):
    """One trapezoidal electrical step under voltage ``vs`` (complex, V) with the coefficients of
    ``_im_matrices``; returns the midpoint torque, N·m, and accumulates the energies."""
    ps = complex(xm[M_PSA], xm[M_PSB])
    pr = complex(xm[M_PRA], xm[M_PRB])
    k = 0.5 * he
    r1 = ps + k * (a11 * ps + a12 * pr) + he * vs
    r2 = pr + k * (a21 * ps + a22 * pr)
    ps_new = n11 * r1 + n12 * r2
    pr_new = n21 * r1 + n22 * r2
    ps_mid = 0.5 * (ps + ps_new)
    pr_mid = 0.5 * (pr + pr_new)
    i_s, i_r = _im_currents(ps_mid, pr_mid, D)
    te = _im_torque(ps_mid, i_s, D)
    em[ME_INPUT] += 1.5 * (vs.real * i_s.real + vs.imag * i_s.imag) * he
    em[ME_COPPER] += 1.5 * (D[D_RS] * abs(i_s) ** 2 + D[D_RR] * abs(i_r) ** 2) * he
    em[ME_SHAFT] += te * wm * he
    xm[M_PSA], xm[M_PSB] = ps_new.real, ps_new.imag
    xm[M_PRA], xm[M_PRB] = pr_new.real, pr_new.imag
    return te


@njit(cache=True, error_model="numpy")
def _im_advance(xm, vs, wm, he, D, em):
    """One trapezoidal electrical step of length ``he`` under voltage ``vs`` (complex, V) at shaft
    speed ``wm`` (rad/s); returns the midpoint torque, N·m, and accumulates the energies."""
    a11, a12, a21, a22, n11, n12, n21, n22 = _im_matrices(wm, he, D)
    return _im_step(xm, vs, wm, he, D, em, a11, a12, a21, a22, n11, n12, n21, n22)


@njit(cache=True, inline="always", error_model="numpy")
def _flux_reference(wm, D):
    """ψ* (V·s): rated flux, weakened ∝ 1/ω where the voltage limit binds."""
    we = abs(D[D_P] * wm)
    vmax = D[D_VDC] / SQRT3
    return min(D[D_PSI], D[D_KV] * vmax / max(we, 1e-9))


@njit(cache=True, inline="always", error_model="numpy")
def _limited_torque(t_ref, i_s, D):
    """Torque reference reduced in proportion where the stator current exceeds the inverter limit."""
    ia = abs(i_s)
    return t_ref * min(1.0, D[D_IMAX] / ia) if ia > D[D_IMAX] else t_ref


@njit(cache=True, error_model="numpy")
def _im_averaged(xm, t_ref, wm, h, D, em):
    """Averaged DTC over one substep h (= the control sample); returns the mean torque, N·m."""
    ps = complex(xm[M_PSA], xm[M_PSB])
    pr = complex(xm[M_PRA], xm[M_PRB])
    i_s, _ = _im_currents(ps, pr, D)
    t_ref = _limited_torque(t_ref, i_s, D)
    v_applied = complex(xm[M_VA], xm[M_VB])
    # PI on the torque error -> load angle δ* between the stator flux reference and the rotor
    # flux.  The error is taken on the last sample's mean torque: synchronous sampling of the PWM
    # currents gives their average (with ~17 samples per period at top speed the instantaneous
    # value is biased).
    err = t_ref - xm[M_TMEAN]
    kp = D[D_KP]
    integ = xm[M_INT] + kp * h / D[D_TI] * err
    integ = min(max(integ, -DELTA_MAX), DELTA_MAX)
    psi_ref = _flux_reference(wm, D)
    # feed-forward from eq. 3.13: sin δ = T* σ Ls Lr / (3/2 p Lm ψ* |ψr|), then the PI's correction
    ls, lr, lm = D[D_LS], D[D_LR], D[D_LM]
    gain = 1.5 * D[D_P] * lm / (ls * lr - lm * lm) * psi_ref * max(abs(pr), 1e-3)
    ff = math.asin(min(max(t_ref / gain, -SIN_DELTA_MAX), SIN_DELTA_MAX))
    delta = min(max(ff + kp * err + integ, -DELTA_MAX), DELTA_MAX)
    # The voltage commanded now acts over the next sample (computational delay): predict the stator
    # flux under the voltage already applied, and the rotor flux angle two samples ahead.
    ps_pred = ps + (v_applied - D[D_RS] * i_s) * h
    pr2 = max(abs(pr) ** 2, 1e-6)
    w_rotor_flux = D[D_P] * wm + 2.0 * D[D_RR] * t_ref / (3.0 * D[D_P] * pr2)  # rotation + slip
    rho = math.atan2(pr.imag, pr.real) + 2.0 * w_rotor_flux * h + delta
    target = psi_ref * complex(math.cos(rho), math.sin(rho))
    v_cmd = (target - ps_pred) / h + D[D_RS] * i_s
    vmax = D[D_VDC] / SQRT3
    vm = abs(v_cmd)
    if vm > vmax:
        v_cmd *= vmax / vm
        integ = xm[M_INT]  # anti-windup: hold the integral while the voltage saturates
    xm[M_INT] = integ
    n_sub = int(D[D_NSUB])
    he = h / n_sub
    a11, a12, a21, a22, n11, n12, n21, n22 = _im_matrices(wm, he, D)  # shaft speed frozen over h
    acc = 0.0
    for _ in range(n_sub):
        acc += _im_step(xm, v_applied, wm, he, D, em, a11, a12, a21, a22, n11, n12, n21, n22)
    xm[M_VA], xm[M_VB] = v_cmd.real, v_cmd.imag
    xm[M_TMEAN] = acc / n_sub
    return acc / n_sub


@njit(cache=True, inline="always", error_model="numpy")
def _sector(ps):
    """Sector 0…5 of the stator flux (sector k centred on k·60°)."""
    ang = math.atan2(ps.imag, ps.real)
    k = int(math.floor((ang + math.pi / 6.0) / (math.pi / 3.0)))
    return k % 6


# Inverter switch states (a, b, c legs as bits a=4, b=2, c=1) of the active vectors V0…V5 at k·60°.
ACTIVE_STATES = np.array([4, 6, 2, 3, 1, 5], np.int64)  # 100, 110, 010, 011, 001, 101


@njit(cache=True, inline="always", error_model="numpy")
def _inverter_voltage(state, vdc):
    """Phase-to-neutral space vector of switch state ``state`` (bits a, b, c), V."""
    sa = float((state >> 2) & 1)
    sb = float((state >> 1) & 1)
    sc = float(state & 1)
    c = 2.0 / 3.0 * vdc
    return complex(c * (sa - 0.5 * sb - 0.5 * sc), c * (SQRT3 / 2.0) * (sb - sc))


@njit(cache=True, error_model="numpy")
def _im_switching(xm, t_ref, wm, h, D, em):
    """Switching-level DTC over one substep h; returns the mean torque, N·m.

    Flux comparator c_ψ ∈ {0, 1} (1 = raise the flux), band ±Δψ/2 around ψ*; torque comparator
    c_T ∈ {−1, 0, 1}: an active vector until the torque is ΔT/2 past the reference, then a zero
    vector until it is ΔT/2 short of it (so the torque swings ±ΔT/2 about the reference), the
    reverse vector only for errors beyond ΔT; the band's centre is shifted by a slow integral of the
    mean torque error (``MEAN_TORQUE_TIME``, bounded by ±2 ΔT).  The optimum switching table picks V_{k+1}, V_{k+2} (raise torque), V_{k−1}, V_{k−2} (lower it) or a zero vector."""
    n_sub = int(D[D_NSUB])
    he = h / n_sub
    a11, a12, a21, a22, n11, n12, n21, n22 = _im_matrices(wm, he, D)  # shaft speed frozen over h
    band_psi = D[D_FBAND]
    band_t = D[D_TBAND]
    acc = 0.0
    for _ in range(n_sub):
        ps = complex(xm[M_PSA], xm[M_PSB])
        pr = complex(xm[M_PRA], xm[M_PRB])
        i_s, _ = _im_currents(ps, pr, D)
        te = _im_torque(ps, i_s, D)
        tr = _limited_torque(t_ref, i_s, D)
        psi_ref = _flux_reference(wm, D)
        mag = abs(ps)
        c_psi = xm[M_CPSI]
        if mag < psi_ref * (1.0 - 0.5 * band_psi):
            c_psi = 1.0
        elif mag > psi_ref * (1.0 + 0.5 * band_psi):
            c_psi = 0.0
        c_t = xm[M_CT]
        err = tr + xm[M_TOFF] - te
        if err >= band_t:
            c_t = 1.0
        elif err <= -band_t:
            c_t = -1.0
        elif c_t > 0.0 and err <= -0.5 * band_t:
            c_t = 0.0
        elif c_t < 0.0 and err >= 0.5 * band_t:
            c_t = 0.0
        elif c_t == 0.0 and abs(err) >= 0.5 * band_t:
            c_t = 1.0 if err > 0.0 else -1.0
        xm[M_CPSI] = c_psi
        xm[M_CT] = c_t
        state = int(xm[M_SW])
        if c_t == 0.0:
            # zero vector reached by switching one leg: 000 from states with one bit set, else 111
            ones = ((state >> 2) & 1) + ((state >> 1) & 1) + (state & 1)
            state = 0 if ones <= 1 else 7
        else:
            k = _sector(ps)
            step = (1 if c_psi > 0.0 else 2) * (1 if c_t > 0.0 else -1)
            state = ACTIVE_STATES[(k + step) % 6]
        xm[M_SW] = float(state)
        acc += _im_step(xm, _inverter_voltage(state, D[D_VDC]), wm, he, D, em, a11, a12, a21, a22, n11, n12, n21, n22)
    # A comparator sampled at a few tens of kHz leaves a mean-torque bias of a few % (the torque
    # overshoots the band by a sample's rise, and rises and falls at different rates): shift the
    # band's centre by the integral of the mean error (time constant MEAN_TORQUE_TIME).
    mean = acc / n_sub
    off = xm[M_TOFF] + h / MEAN_TORQUE_TIME * (t_ref - mean)
    lim = 2.0 * band_t
    xm[M_TOFF] = min(max(off, -lim), lim)
    return mean


# -- DC machine ---------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def _dc_advance(xm, va, vf, wm, he, D, em):
    """One trapezoidal electrical step of the DC machine; returns the midpoint torque, N·m."""
    ra, la, rf, lf, km = D[D_RA], D[D_LA], D[D_RF], D[D_LF], D[D_KM]
    ia, i_f = xm[M_IA], xm[M_IF]
    kf = 0.5 * he * rf / lf
    if_new = (i_f * (1.0 - kf) + he * vf / lf) / (1.0 + kf)
    if_mid = 0.5 * (i_f + if_new)
    ka = 0.5 * he * ra / la
    ia_new = (ia * (1.0 - ka) + he * (va - km * if_mid * wm) / la) / (1.0 + ka)
    ia_mid = 0.5 * (ia + ia_new)
    te = km * if_mid * ia_mid
    em[ME_INPUT] += (va * ia_mid + vf * if_mid) * he
    em[ME_COPPER] += (ra * ia_mid * ia_mid + rf * if_mid * if_mid) * he
    em[ME_SHAFT] += te * wm * he
    xm[M_IA], xm[M_IF] = ia_new, if_new
    return te


@njit(cache=True, error_model="numpy")
def _dc_drive(xm, t_ref, wm, h, D, em):
    """Armature- and field-current loops over one substep h; returns the mean torque, N·m."""
    wa = abs(wm)
    wbase = D[D_DC_WBASE]
    if_ref = D[D_IFR] * max(D[D_IFMIN], min(1.0, wbase / max(wa, 1e-9)))
    i_f = xm[M_IF]
    # field loop (PI, bandwidth ω_cf): Vf = Lf ω_cf (e + ∫ e / τf)
    ef = if_ref - i_f
    fint = xm[M_IF_INT] + D[D_WCF] * D[D_RF] * ef * h
    vf = D[D_WCF] * D[D_LF] * ef + fint
    if vf > D[D_VF] or vf < 0.0:
        vf = min(max(vf, 0.0), D[D_VF])
        fint = xm[M_IF_INT]
    xm[M_IF_INT] = fint
    flux = D[D_KM] * max(i_f, 1e-3 * D[D_IFR])
    imax = min(D[D_DC_IMAX], D[D_COMM] / max(wa, 1e-9))
    ia_ref = min(max(t_ref / flux, -imax), imax)
    ea = ia_ref - xm[M_IA]
    aint = xm[M_IA_INT] + D[D_WCA] * D[D_RA] * ea * h
    va = D[D_WCA] * D[D_LA] * ea + aint + D[D_KM] * i_f * wm  # back-EMF feed-forward
    if va > D[D_VA] or va < -D[D_VA]:
        va = min(max(va, -D[D_VA]), D[D_VA])
        aint = xm[M_IA_INT]
    xm[M_IA_INT] = aint
    n_sub = int(D[D_DC_NSUB])
    he = h / n_sub
    acc = 0.0
    for _ in range(n_sub):
        acc += _dc_advance(xm, va, vf, wm, he, D, em)
    return acc / n_sub


# -- packing and initial state ----------------------------------------------------------------------
def pack_motor(params) -> np.ndarray:
    """The packed motor parameters of ``params.drive`` (``params.ModelParams``), for its substep."""
    from ..params import DRIVE_KINDS

    drive, substep = params.drive, params.substep
    kind = DRIVE_KINDS.index(drive.kind)
    D = np.zeros(N_MOTOR_PARAMS)
    if kind in (DRIVE_INDUCTION, DRIVE_INDUCTION_DTC):
        m = drive.induction
        D[D_RS], D[D_RR] = m.stator_resistance, m.rotor_resistance
        D[D_LS], D[D_LR], D[D_LM] = m.stator_inductance, m.rotor_inductance, m.magnetising_inductance
        D[D_P], D[D_VDC], D[D_KV] = m.pole_pairs, m.dc_link_voltage, m.voltage_margin
        D[D_PSI] = m.voltage_margin * m.dc_link_voltage / SQRT3 / (m.pole_pairs * params.motor_speed(m.base_speed))
        D[D_KP], D[D_TI], D[D_IMAX] = m.torque_gain, m.torque_integral_time, m.current_limit
        if kind == DRIVE_INDUCTION:
            D[D_NSUB] = m.averaged_substeps
        else:
            n = substep / m.switching_sample
            if abs(n - round(n)) > 1e-9 or round(n) < 1:
                raise ValueError(f"InductionMotorParams.switching_sample={m.switching_sample!r} must divide "
                                 f"the substep {substep!r} s")
            D[D_NSUB] = round(n)
        D[D_FBAND] = m.flux_band
        D[D_TBAND] = m.torque_band * starting_motor_torque(params)
    elif kind == DRIVE_DC:
        m = drive.dc
        D[D_RA], D[D_LA], D[D_RF], D[D_LF], D[D_KM] = (m.armature_resistance, m.armature_inductance,
                                                      m.field_resistance, m.field_inductance, m.field_constant)
        D[D_IFR], D[D_IFMIN] = m.rated_field_current, m.min_field_fraction
        D[D_VA], D[D_VF], D[D_DC_WBASE] = m.armature_voltage, m.field_voltage, params.motor_speed(m.base_speed)
        D[D_DC_IMAX], D[D_COMM] = m.current_limit, m.commutation_limit
        D[D_WCA], D[D_WCF], D[D_DC_NSUB] = m.current_bandwidth, m.field_bandwidth, m.substeps
    return D


def starting_motor_torque(params) -> float:
    """Motor shaft torque at the starting tractive effort (one of six axles), N·m."""
    d = params.drive
    return d.starting_tractive_effort * params.loco.wheel_radius / 6.0 * d.gear_ratio


@njit(cache=True, error_model="numpy")
def motor_initial_state(kind, xm, wm, D):
    """A magnetised motor at zero torque and shaft speed ``wm`` (rad/s): the induction machine's
    fluxes at the flux reference rotating with the rotor (ir = 0), the DC field at its reference."""
    xm[:] = 0.0
    if kind == DRIVE_DC:
        i_f = D[D_IFR] * max(D[D_IFMIN], min(1.0, D[D_DC_WBASE] / max(abs(wm), 1e-9)))
        xm[M_IF] = i_f
        xm[M_IF_INT] = D[D_RF] * i_f
        return
    psi = _flux_reference(wm, D)
    i_s = psi / D[D_LS]
    xm[M_PSA] = psi
    xm[M_PRA] = D[D_LM] * i_s
    if kind == DRIVE_INDUCTION:
        v = complex(D[D_RS] * i_s, D[D_P] * wm * psi)
        xm[M_VA], xm[M_VB] = v.real, v.imag
    else:
        xm[M_CPSI] = 1.0


# -- dispatch -----------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def motor_substep(kind, xm, t_ref, wm, h, D, em):
    """Advance one motor by a mechanical substep h (s) at shaft speed ``wm`` (rad/s) towards the
    shaft-torque reference ``t_ref`` (N·m); returns the mean shaft torque over h, N·m."""
    if kind == DRIVE_INDUCTION:
        return _im_averaged(xm, t_ref, wm, h, D, em)
    if kind == DRIVE_INDUCTION_DTC:
        return _im_switching(xm, t_ref, wm, h, D, em)
    return _dc_drive(xm, t_ref, wm, h, D, em)


@njit(cache=True, error_model="numpy")
def motor_readings(kind, xm, D):
    """(current A, flux V·s, magnetic energy J) of one motor: |is|, |ψs| for the induction machine;
    I_a, K_m I_f for the DC machine."""
    if kind == DRIVE_DC:
        ia, i_f = xm[M_IA], xm[M_IF]
        return ia, D[D_KM] * i_f, 0.5 * D[D_LA] * ia * ia + 0.5 * D[D_LF] * i_f * i_f
    ps = complex(xm[M_PSA], xm[M_PSB])
    pr = complex(xm[M_PRA], xm[M_PRB])
    i_s, i_r = _im_currents(ps, pr, D)
    w = 0.75 * ((ps.real * i_s.real + ps.imag * i_s.imag) + (pr.real * i_r.real + pr.imag * i_r.imag))
    return abs(i_s), abs(ps), w


@njit(cache=True, error_model="numpy")
def run_motor(kind, xm, t_ref, wm, h, D, em, torque):
    """Bench test of one motor: ``len(torque)`` substeps at fixed speed ``wm`` (rad/s) with the
    torque reference ``t_ref[i]`` (N·m); writes the mean torque of each substep into ``torque``."""
    for i in range(torque.size):
        torque[i] = motor_substep(kind, xm, t_ref[i], wm, h, D, em)
