"""Induction machine (eq. 3.13–3.15) under averaged and switching direct torque control (§3.2.3);
the equations: ``loco_env/physics/motors/__init__.py`` and docs/model.md §8."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .slots import (D_FBAND, D_IMAX, D_KP, D_KV, D_LM, D_LR, D_LS, D_NSUB, D_P, D_PSI, D_RR, D_RS, D_TBAND, D_TI,
                    D_VDC, MEAN_TORQUE_TIME, ME_COPPER, ME_INPUT, ME_SHAFT, M_CPSI, M_CT, M_INT, M_PRA, M_PRB,
                    M_PSA, M_PSB, M_SW, M_TMEAN, M_TOFF, M_VA, M_VB)

SQRT3 = math.sqrt(3.0)
DELTA_MAX = 1.2  # rad: bound of the averaged DTC's load-angle reference (pull-out at π/2)
SIN_DELTA_MAX = math.sin(DELTA_MAX)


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
