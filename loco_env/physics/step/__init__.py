"""The simulator kernel: advance the coupled system by one control period (docs/model.md §6).

Pure function of arrays (state and parameters in, new state and per-axle outputs out), shared by
the simulator, the batched env and the tests.  Every integrator is a split step of substep h between
  * Φ: exact discretisation exp(A h) of the linear spring–damper flow of the 15 (16) flexible DOFs —
    stable for any h, including the ~150 Hz wheel–rail vertical modes;
  * B: impulse step of the non-spring forces over h: motor torques, Polach creep forces, train
    resistance and grade, wheel-lift correction, with the stiff creep implicit (Newton per bogie);
and differs from the others only in its slip stage and how it orders Φ and B.  One module each, over
the shared parts of ``toolkit.py``; the registry of names, codes and default substeps is
``physics/integrators.py``:

| integrator | code | module | step |
|---|---|---|---|
| 'implicit_euler' | ``IMPLICIT_EULER`` | ``implicit_euler.py`` | Φ(h/2)·[B(h)·Φ(h)]^(n−1)·B(h)·Φ(h/2), implicit-Euler slips: first order |
| 'trbdf2' | ``TRBDF2`` | ``trbdf2.py`` | B(h/2)·[Φ(h)·B(h)]^(n−1)·Φ(h)·B(h/2), TR-BDF2 slips: second order |
| 'trbdf2_balanced' | ``BALANCED`` | ``balanced.py`` | the same with the spin transport in Φ and the contact-acceleration forcing in B |

``advance_row`` dispatches on the code that ``layout.pack_model`` packs into ``P[P_INTEGRATOR]``.
Adding an integrator: its module here, its row in the registry, its line in ``advance_row``.
Work accumulators use mid-step velocities, so the discrete energy balance closes (to O(h²) in the
balanced split, whose spin transport and slip forcing are booked as no work).
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..integrators import BALANCED, IMPLICIT_EULER, TRBDF2
from ..layout import AFTER_MOTOR_ENERGY, AFTER_TIME, P_DRIVE, P_ENERGY, P_H, P_INTEGRATOR, P_N_DOF
from ..motors import N_MOTOR_ENERGY
from . import balanced, implicit_euler, trbdf2
from .implicit_euler import _impulse
from .toolkit import N_SCRATCH, SCRATCH, _motor_report, _trigger_coordinate

__all__ = ["N_SCRATCH", "SCRATCH", "advance", "advance_parallel", "advance_row", "observe_row"]


@njit(cache=True, error_model="numpy")
def advance_row(x, comp, notch, n_sub, model, fpos, fpar, ftrans, ftrig, out):
    """Advance one copy's state ``x`` in place by ``n_sub`` substeps of P[P_H] (one control period).

    comp: per-axle torque compensation, N·m; notch: integer −8…8; model: ``layout.Model``;
    fpos (K,), fpar (K, 6), ftrans, ftrig: this copy's row of the ``layout.Track``.
    Writes the per-axle quantities of the last substep into ``out`` (N_OUT, 6).
    """
    P = model.P
    n = int(P[P_N_DOF])
    buf = np.empty(2 * model.iflex.size)
    sc = np.zeros(N_SCRATCH)
    isc = np.empty(6, np.int64)
    track = P[P_ENERGY] > 0.0
    kind = int(P[P_DRIVE])
    me = x[2 * n + AFTER_MOTOR_ENERGY:2 * n + AFTER_MOTOR_ENERGY + 6 * N_MOTOR_ENERGY]
    me0 = me.copy() if kind else me[:0]
    code = int(P[P_INTEGRATOR])
    if code == IMPLICIT_EULER:
        implicit_euler.advance(x, comp, notch, n_sub, model, fpos, fpar, ftrans, ftrig, out, buf, sc, isc, track)
    elif code == TRBDF2:
        trbdf2.advance(x, comp, notch, n_sub, model, fpos, fpar, ftrans, ftrig, out, buf, sc, isc, track)
    elif code == BALANCED:
        balanced.advance(x, comp, notch, n_sub, model, fpos, fpar, ftrans, ftrig, out, buf, sc, isc, track)
    else:
        raise ValueError("advance_row: P[P_INTEGRATOR] is no integrator code of physics/integrators.py")
    if kind:
        _motor_report(me, me0, n_sub * P[P_H], out)


@njit(cache=True, error_model="numpy")
def advance(X, comp, notch, n_sub, model, track, out):
    """Advance every row of X (B, state) in place, one after the other.

    comp (B, 6) N·m, notch (B,) int, track: ``layout.Track`` of B rows, out (B, N_OUT, 6).
    """
    for b in range(X.shape[0]):
        advance_row(X[b], comp[b], notch[b], n_sub, model, track.pos[b], track.par[b], track.trans[b],
                    track.trigger[b], out[b])


@njit(cache=True, parallel=True, error_model="numpy")
def advance_parallel(X, comp, notch, n_sub, model, track, out):
    """``advance`` in parallel over rows (same arithmetic, bit-identical results)."""
    for b in prange(X.shape[0]):
        advance_row(X[b], comp[b], notch[b], n_sub, model, track.pos[b], track.par[b], track.trans[b],
                    track.trigger[b], out[b])


@njit(cache=True, error_model="numpy")
def _report_at(x, n, comp, notch, model, fpos, fpar, ftrans, ftrig, out):
    """Per-axle outputs at state ``x`` without moving it (an impulse of negligible length on a copy;
    the implicit-Euler impulse for every integrator)."""
    y = x.copy()
    Q = model.P.copy()
    Q[P_H] = 1e-12
    coord = _trigger_coordinate(y, n, ftrig, y[2 * n + AFTER_TIME])
    _impulse(y, n, comp, notch, Q, model.mdiag, fpos, fpar, ftrans, ftrig, coord, np.zeros(N_SCRATCH),
             np.empty(6, np.int64), out, True)


@njit(cache=True, error_model="numpy")
def observe_row(x, notch, model, fpos, fpar, ftrans, ftrig, out):
    """Per-axle outputs at state ``x`` without moving it (an impulse of negligible length)."""
    _report_at(x, int(model.P[P_N_DOF]), np.zeros(6), notch, model, fpos, fpar, ftrans, ftrig, out)
