"""The balanced split (``integrator`` 'trbdf2_balanced', code ``integrators.BALANCED``; LocoTraction-v3):
the TR-BDF2 step of ``trbdf2.py``, B(h/2)·[Φ(h)·B(h)]^(n−1)·Φ(h)·B(h/2), with the model's field split
differently between Φ and B.

  * Φ moves each wheelset's spin with its bogie's contact speed (ω += ΔV_b/r, so the flow leaves every
    slip w = ωr − V_b unchanged): ``_transported_flow``;
  * B's slip equation takes the flow's acceleration a_k of V_b as a known forcing (ω̇ −= a_k/r;
    a_k = row_k·(q, v), ``multibody.contact_speed_rows``, the fourth slice of ``Model.mats``, moving
    within B with the bogie's damper terms): ``_contact_forcing`` fills the scratch blocks acc, dacc
    that ``trbdf2._trbdf2_slips`` reads.

The two fields still sum to the model's, but the stiff slip is no longer pulled off its slow manifold
by every flow — the O(1)-stiff term of the splitting error (its commutator) is gone (balanced
splitting: Speth, Green, MacNamara & Strang, SIAM J. Numer. Anal. 51, 2013).  The spin transport and
the slip forcing are booked as no work, so the discrete energy balance closes to O(h²).
"""
from __future__ import annotations

from numba import njit

from ..layout import AFTER_ENERGY, AFTER_TIME, P_H, P_N_DOF, P_RW
from ..multibody import AXLE_STRIDE, SPIN0
from .toolkit import S_ACC, S_DACC, _contact_speed, _tracked_flow
from .trbdf2 import _b_stage, _half_step


@njit(cache=True, inline="always", error_model="numpy")
def _flex_dot(x, n, row, iflex):
    """row · (q, v) over the flexible DOFs."""
    nf = iflex.size
    acc = 0.0
    for a in range(nf):
        acc += row[a] * x[iflex[a]] + row[nf + a] * x[n + iflex[a]]
    return acc


@njit(cache=True, inline="always", error_model="numpy")
def _transported_flow(x, n, P, model, buf, sc, energy, track):
    """Φ(h) (``toolkit._tracked_flow``), then the spin transport: the flow carries the spins with their
    bogie, ω += ΔV_b/r, so it leaves the slips to B (the contact speeds before the flow wait in acc)."""
    for k in range(2):
        sc[S_ACC + k] = _contact_speed(x, n, k, P)
    _tracked_flow(x, n, model.mats[0], model, buf, energy, track)
    for k in range(2):
        dv = (_contact_speed(x, n, k, P) - sc[S_ACC + k]) / P[P_RW]
        for i in range(3):
            x[n + SPIN0 + AXLE_STRIDE * (3 * k + i)] += dv


@njit(cache=True, inline="always", error_model="numpy")
def _contact_forcing(x, n, model, sc):
    """B's forcing: the flow's acceleration of each bogie's contact speed at B's start, into acc."""
    for k in range(2):
        sc[S_ACC + k] = _flex_dot(x, n, model.mats[3, k], model.iflex)


@njit(cache=True, error_model="numpy")
def advance(x, comp, notch, n_sub, model, fpos, fpar, ftrans, ftrig, out, buf, sc, isc, track):
    """One control period of the balanced split (module docstring) of ``n_sub`` substeps (arguments
    as ``advance_row``; ``buf``, ``sc``, ``isc`` scratch; with ``track`` the dampers' work is booked)."""
    P = model.P
    n = int(P[P_N_DOF])
    half = _half_step(P)
    energy = x[2 * n + AFTER_ENERGY:2 * n + AFTER_ENERGY + 6]
    t0 = x[2 * n + AFTER_TIME]
    for k in range(2):  # the forcing's derivatives by bogie k's ẋ_b, θ̇_b (its damper terms)
        sc[S_DACC + 2 * k] = model.mats[3, 2 + k, 0]
        sc[S_DACC + 2 * k + 1] = model.mats[3, 2 + k, 1]
    for it in range(n_sub + 1):
        if it > 0:
            _transported_flow(x, n, P, model, buf, sc, energy, track)
        _contact_forcing(x, n, model, sc)
        _b_stage(x, n, it, n_sub, t0, comp, notch, model, half, fpos, fpar, ftrans, ftrig, out, sc, isc)
    x[2 * n + AFTER_TIME] += n_sub * P[P_H]
