"""Cost of each part of the kernel's substep, ns, and its floor estimate (issue 31, docs/performance.md).

    python -m loco_env.tools.kernel_parts              # prints the markdown table

Each part runs alone in a compiled loop (no Python between calls) on the state of
``thesis_low_speed`` after 1 s (dry rail, notch 8, creep below the peak): the exact linear flow
Φ x on the flexible DOFs, the contact stage of both bogies (normal loads, patches, friction
segments), six Polach evaluations with their derivatives, the drive torques (envelope), six wear
rates, the whole impulse step B (implicit Euler / TR-BDF2 slip stage, with the Newton iterations it
needs there), and a whole control period divided by its substeps.  Best of 5 repeats of 20 000
calls each.  Floors: the arithmetic each part cannot avoid, at one fused multiply-add per cycle and
~20 ns per transcendental call (exp, atan, pow) on the 2-core x86_64 machine; estimates, not
measurements.
"""
from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
from numba import njit

from ..params import DEFAULT_SUBSTEP, ModelParams
from ..physics.integrators import IMPLICIT_EULER, integrator as integrator_row
from ..physics.layout import P_AREA, P_INTEGRATOR, P_N_DOF, P_STIFF
from ..physics.multibody import BOGIE_STRIDE, BOGIE_X0
from ..physics.step import toolkit as K
from ..physics.step.implicit_euler import _impulse
from ..physics.step.trbdf2 import _impulse_trbdf2
from ..physics.loco import LocoPhysics
from ..scenarios import thesis_low_speed

REPS = 20_000


@njit(cache=True)
def _loop_flow(x, n, phi, iflex, buf, reps):
    for _ in range(reps):
        K._flow(x, n, phi, iflex, buf)


@njit(cache=True)
def _loop_contacts(x, n, P, fpos, ftrans, ftrig, out, sc, isc, reps):
    for _ in range(reps):
        for k in range(2):
            vb = x[n + BOGIE_X0 + BOGIE_STRIDE * k]
            K._bogie_contacts(x, n, k, P, fpos, ftrans, ftrig, 0.0, vb, out, sc, isc)


@njit(cache=True)
def _loop_polach(w, ve, qw, st, fpar, reps):
    acc = 0.0
    for r in range(reps):
        for j in range(6):
            f, d = K._axle_force(w[j] * (1.0 + 1e-9 * r), ve, qw[j], st[j], fpar, 0, 0, 0.0)
            acc += f + d
    return acc


@njit(cache=True)
def _loop_drive(x, n, comp, notch, P, tq, tenv, reps):
    for _ in range(reps):
        K._drive_torques(x, n, comp, notch, P, tq, tenv)


@njit(cache=True)
def _loop_wear(f, w, area, P, reps):
    acc = 0.0
    for r in range(reps):
        for j in range(6):
            acc += K._wheel_wear_rate(f[j], w[j] * (1.0 + 1e-9 * r), area[j], P, 1.0)
    return acc


@njit(cache=True)
def _loop_impulse(x0, x, n, comp, notch, P, mdiag, fpos, fpar, ftrans, ftrig, sc, isc, out, reps):
    for _ in range(reps):
        x[:] = x0
        if int(P[P_INTEGRATOR]) == IMPLICIT_EULER:
            _impulse(x, n, comp, notch, P, mdiag, fpos, fpar, ftrans, ftrig, 0.0, sc, isc, out, False)
        else:  # the TR-BDF2 impulse of 'trbdf2' and 'trbdf2_balanced'
            _impulse_trbdf2(x, n, comp, notch, P, mdiag, fpos, fpar, ftrans, ftrig, 0.0, sc, isc, out, False)


def _best_ns(f, reps: int, repeats: int = 5, per: int = 1) -> float:
    f(1)  # compile or load
    best = min(_time(f, reps) for _ in range(repeats))
    return best / reps / per * 1e9


def _time(f, reps: int) -> float:
    t0 = time.perf_counter()
    f(reps)
    return time.perf_counter() - t0


COLUMNS = {name: (name, "per_impulse") for name in DEFAULT_SUBSTEP}
COLUMNS["v4: trbdf2_balanced/located"] = ("trbdf2_balanced", "located")  # LocoTraction-v4's step


def measure(integrator: str, events: str = "per_impulse") -> dict[str, float]:
    """ns per substep of each part for ``integrator`` at its default substep with friction-event mode ``events``."""
    p = replace(ModelParams.preset("realistic"), integrator=integrator, friction_events=events,
                substep=integrator_row(integrator).default_for(events))
    sc_ = thesis_low_speed(p)
    phys = LocoPhysics(1, p)
    phys.reset_copy(0, sc_.initial_speed, sc_.notch, sc_.friction)
    for _ in range(100):
        phys.step(np.zeros((1, 6)))
    m, tr = phys.model, phys.track
    x0 = phys.X[0].copy()
    n = int(m.P[P_N_DOF])
    buf = np.empty(2 * m.iflex.size)
    sc = np.zeros(K.N_SCRATCH)
    isc = np.empty(6, np.int64)
    out = np.zeros_like(phys.out[0])
    notch = int(phys.notch[0])
    comp = np.zeros(6)
    fpos, fpar, ftrans, ftrig = tr.pos[0], tr.par[0], float(tr.trans[0]), int(tr.trigger[0])
    w = phys.slip_velocity[0].copy() if hasattr(phys, "slip_velocity") else np.full(6, 0.01)
    ve = max(float(phys.speed[0]), 0.1)
    qw = 0.5 * phys.normal_load[0].copy()
    st = np.full(6, m.P[P_STIFF])
    area = np.full(6, m.P[P_AREA])
    f = phys.tractive_force[0].copy()
    x = x0.copy()
    out_ns = {
        "linear flow Φ x": _best_ns(lambda r: _loop_flow(x, n, m.mats[0], m.iflex, buf, r), REPS),
        "contact stage (2 bogies)": _best_ns(lambda r: _loop_contacts(x, n, m.P, fpos, ftrans, ftrig, out, sc, isc, r),
                                             REPS),
        "6 Polach evaluations": _best_ns(lambda r: _loop_polach(w, ve, qw, st, fpar, r), REPS),
        "drive torques (envelope)": _best_ns(lambda r: _loop_drive(x, n, comp, notch, m.P, np.zeros(6), np.zeros(6), r),
                                             REPS),
        "6 wear rates": _best_ns(lambda r: _loop_wear(f, w, area, m.P, r), REPS),
        "impulse step B (all of the above but Φ)": _best_ns(
            lambda r: _loop_impulse(x0, x, n, comp, notch, m.P, m.mdiag, fpos, fpar, ftrans, ftrig, sc, isc, out, r),
            REPS),
    }
    steps = 2000

    def period(r):
        for _ in range(r):
            phys.step(comp[None])
    out_ns["whole substep (a control period / substeps, with the Python call)"] = _best_ns(period, steps,
                                                                                            per=phys.n_sub)
    out_ns["_substeps"] = float(phys.n_sub)
    out_ns["_substep_ms"] = p.substep * 1e3
    return out_ns


FLOORS = {  # ns per substep, the arithmetic each part cannot avoid (module docstring)
    "linear flow Φ x": "(2·15)² = 900 multiply-adds ≈ 300 ns scalar, ≈ 80 ns at 4-wide SIMD",
    "contact stage (2 bogies)": "6 loads, 6 Hertz scalings, 6 segment lookups ≈ 50 ns",
    "6 Polach evaluations": "6 × (exp + atan + a division) ≈ 6 × 40 ns = 240 ns",
    "drive torques (envelope)": "6 envelope lookups ≈ 30 ns",
    "6 wear rates": "6 piecewise-linear rates ≈ 20 ns",
    "impulse step B (all of the above but Φ)": "Euler: ≈ 2 Newton iterations × 6 Polach ≈ 500 ns; TR-BDF2: 1 + 2 × 2 × 6 ≈ 1.2 µs",
}


def markdown() -> str:
    cols = {label: measure(*args) for label, args in COLUMNS.items()}
    lines = ["| part | " + " | ".join(f"{i} ({cols[i]['_substep_ms']:g} ms, {cols[i]['_substeps']:.0f} substeps) ns"
                                      for i in cols) + " | floor estimate |",
             "|---|" + "---|" * len(cols) + "---|"]
    for part in cols["implicit_euler"]:
        if part.startswith("_"):
            continue
        lines.append(f"| {part} | " + " | ".join(f"{cols[i][part]:,.0f}" for i in cols)
                     + f" | {FLOORS.get(part, '–')} |")
    per_period = {i: cols[i]["whole substep (a control period / substeps, with the Python call)"] * cols[i]["_substeps"]
                  for i in cols}
    lines.append("| **one control period (10 ms)** | " + " | ".join(f"**{per_period[i]:,.0f}**" for i in cols) + " | – |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(markdown())
