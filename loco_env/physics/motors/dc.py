"""Separately excited DC traction motor with armature and field current loops (§3.2.3);
the equations: ``loco_env/physics/motors/__init__.py`` and docs/model.md §8."""
from __future__ import annotations

from numba import njit

from .slots import (D_COMM, D_DC_IMAX, D_DC_NSUB, D_DC_WBASE, D_IFMIN, D_IFR, D_KM, D_LA, D_LF, D_RA, D_RF, D_VA,
                    D_VF, D_WCA, D_WCF, ME_COPPER, ME_INPUT, ME_SHAFT, M_IA, M_IA_INT, M_IF, M_IF_INT)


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
