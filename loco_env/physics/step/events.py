"""Friction changes located where they happen (``ModelParams.friction_events = 'located'``,
``integrators.LOCATED``; LocoTraction-v4): the impulse steps B of the TR-BDF2 loops (``trbdf2._b_stage``).

In the split B(h/2)·[Φ(h)·B(h)]^(n−1)·Φ(h)·B(h/2) the impulse at the state's time t stands for the
non-spring forces over [t − b, t + a] (b, a = 0 or h/2: ``_b_stage``).  Per-impulse reading
(v0–v3) takes one friction segment for that whole interval, so a change of rail lands up to a substep
off: a first-order error however accurate the rest of the step.  Here the interval is cut at every
crossing of a map edge (a boundary, or the two edges of a blend, where the force's slope in the
coordinate jumps), each crossing predicted from the trigger coordinate's value and rate at t:
  * time: t itself (rate 1);
  * position: each axle's position x_b − offset, rate the bogie's ẋ_b (B moves no position);
  * speed: the car body's speed, rate its acceleration (the flow's row ``multibody.body_acceleration_row``
    and the resistance and grade on the body), latched above the peak so far.
The prediction is off by O(h²) in the coordinate, so the crossing time by O(h²); the balanced split's
forcing (``balanced.py``) stays the interval's start value across the pieces, an O(h²) error once per
event: the global error stays second order (measured: docs/validation/order.md).  Every piece is an impulse step of its own length (``trbdf2._located_impulse``)
reading the map at the piece's midpoint — the midpoint rule, second order inside a blend; the drive's lag and
motor models act once over the whole interval (the switching DTC keeps its sample; the envelope drive
without lag takes each piece's midpoint torque, as every TR-BDF2 stage does).  Without a crossing the interval is one
piece read at its midpoint (for a time trigger t + (a − b)/2: per-impulse reading takes t − b).
"""
from __future__ import annotations

from numba import njit

from ..layout import (AFTER_PEAK_SPEED, OUT_BLEND, OUT_ENVELOPE, OUT_POSITION, OUT_SEGMENT_HI, OUT_SEGMENT_LO, OUT_SLIP,
                      OUT_TORQUE, P_OFFSET, P_VMIN)
from ..multibody import BODY_X, BOGIE_STRIDE, BOGIE_X0
from .toolkit import (MAX_EVENTS, S_DPOS, S_EV, _axle_force, _contact_speed, _normal_load, _patch, _report_axle,
                      _resistance, _segment)

_BELOW_ALL = -1e300  # no latch


@njit(cache=True, inline="always", error_model="numpy")
def _edges_crossed(c0, rate, lo, hi, fpos, ftrans, floor, sc, m):
    """Add to the scratch block ev (from slot m) each s in (lo, hi), s from the state's time, where
    the coordinate c0 + rate·s crosses a map edge above ``floor``: the boundaries fpos[1:], or the
    blends' edges fpos[i] ± ftrans/2 (sorted: a blend is no longer than the shortest segment, so the scan
    stops at the first edge beyond reach, the padding's 1e30 included).  Returns the new count (at most
    ``MAX_EVENTS``: later crossings of the same interval are then read at their pieces' midpoints only)."""
    if rate == 0.0:
        return m
    half = 0.5 * ftrans
    reach = max(c0 + rate * lo, c0 + rate * hi)  # the edges rise with (i, side): none beyond reach can cross
    reach += 1e-9 * (1.0 + abs(reach))  # a margin: the test below decides, as without the early exit
    for i in range(1, fpos.size):
        if fpos[i] - half > reach:
            break
        for side in range(2 if half > 0.0 else 1):
            edge = fpos[i] + half if side else fpos[i] - half
            if edge > floor:
                s = (edge - c0) / rate
                if lo < s < hi and m < MAX_EVENTS:
                    sc[S_EV + m] = s
                    m += 1
    return m


@njit(cache=True, inline="always", error_model="numpy")
def _body_acceleration(x, n, model):
    """The car body's surge acceleration at state x, m/s²: the flow's (spring and damper) part and the
    resistance and grade that the impulse step applies to the body's DOF."""
    P = model.P
    row = model.mats[3, 4]
    iflex = model.iflex
    nf = iflex.size
    acc = 0.0
    for c in range(nf):
        acc += row[c] * x[iflex[c]] + row[nf + c] * x[n + iflex[c]]
    for grp in range(2):
        ix, res, g = _resistance(x, n, P, grp)
        if ix == BODY_X:
            acc -= (res + g) / model.mdiag[BODY_X]
    return acc


@njit(cache=True, inline="always", error_model="numpy")
def _sort(sc, m):
    """Insertion sort of ev[0:m] (a handful of events)."""
    for i in range(1, m):
        v = sc[S_EV + i]
        j = i - 1
        while j >= 0 and sc[S_EV + j] > v:
            sc[S_EV + j + 1] = sc[S_EV + j]
            j -= 1
        sc[S_EV + j + 1] = v


@njit(cache=True, inline="always", error_model="numpy")
def crossings(x, n, model, fpos, ftrans, ftrig, t, before, after, sc):
    """The map's crossings in [t − before, t + after] (module docstring), sorted into the scratch block
    ev as times from t; returns (count, c0, rate, floor): the coordinate c0 + rate·s the pieces read,
    latched at ``floor`` (a speed trigger's peak so far; else no latch)."""
    P = model.P
    floor = _BELOW_ALL
    m = 0
    c0 = t
    rate = 1.0
    if ftrig == 0:
        for j in range(6):
            ixb = BOGIE_X0 + BOGIE_STRIDE * (j // 3)
            m = _edges_crossed(x[ixb] - P[P_OFFSET + j], x[n + ixb], -before, after, fpos, ftrans, floor, sc, m)
    else:
        if ftrig == 2:
            floor = x[2 * n + AFTER_PEAK_SPEED]
            c0 = x[n + BODY_X]
            rate = max(_body_acceleration(x, n, model), 0.0)
        m = _edges_crossed(c0, rate, -before, after, fpos, ftrans, floor, sc, m)
    _sort(sc, m)
    return m, c0, rate, floor


@njit(cache=True, inline="always", error_model="numpy")
def piece_reading(x, n, ftrig, c0, rate, floor, mid, sc):
    """Where a piece centred at ``mid`` (s from the state's time) reads the map: returns the time or
    speed coordinate; a position trigger's axle shifts (ẋ_b·mid) go to the scratch block dpos."""
    if ftrig == 0:
        for k in range(2):
            sc[S_DPOS + k] = x[n + BOGIE_X0 + BOGIE_STRIDE * k] * mid
    return max(floor, c0 + rate * mid)


@njit(cache=True, inline="always", error_model="numpy")
def close_interval(x, n, ftrig, c0, rate, floor, after, sc):
    """After the pieces: the position shifts back to 0; a speed trigger latches what the interval
    reached (the next interval starts from it)."""
    sc[S_DPOS] = 0.0
    sc[S_DPOS + 1] = 0.0
    if ftrig == 2:
        x[2 * n + AFTER_PEAK_SPEED] = max(floor, c0 + rate * after)


@njit(cache=True, error_model="numpy")
def report_rail_at_end(x, n, P, fpos, fpar, ftrans, ftrig, coord, out):
    """Re-report the axles whose rail at the interval's end (``coord``: the time or speed there; a position
    trigger reads the state's positions) differs from the last piece's midpoint reading: the force
    F(w⁺) and what follows from it at the end's blend, as the samples of a blend must be (a midpoint
    reading is h/4 early: a first-order error in the reported force, none in the trajectory)."""
    for j in range(6):
        lo, hi, lam = _segment(out[OUT_POSITION, j] if ftrig == 0 else coord, fpos, ftrans)
        if lo == out[OUT_SEGMENT_LO, j] and hi == out[OUT_SEGMENT_HI, j] and lam == out[OUT_BLEND, j]:
            continue
        nl = _normal_load(x, n, j, P)
        qw = 0.5 * max(nl, 0.0)
        stiff, area = _patch(qw, P)
        ve = max(abs(_contact_speed(x, n, j // 3, P)), P[P_VMIN])
        w = out[OUT_SLIP, j]
        f, _ = _axle_force(w, ve, qw, stiff, fpar, lo, hi, lam)
        scale = (1.0 - lam) * fpar[lo, 5] + lam * fpar[hi, 5]
        _report_axle(x, n, j, P, out, f, nl, w, ve, area, scale, out[OUT_TORQUE, j], out[OUT_ENVELOPE, j], fpar, lo,
                     hi, lam)
