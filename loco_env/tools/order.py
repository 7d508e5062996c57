"""Convergence order of the kernel's split step against the SciPy reference (issues 31, 39, 42).

    python -m loco_env.tools.order                       # every case and integrator, DEFAULT_SUBSTEPS
    python -m loco_env.tools.order --integrator trbdf2 --substeps 2e-3 1e-3 5e-4 2.5e-4
    python -m loco_env.tools.order --cases friction      # the changes of rail only (v4's plant)
    python -m loco_env.tools.order --output docs/validation/order.md

Two kinds of accuracy case: uniform friction (``CASES``: preset, start speed, notch; on the v0, v1 and
v4 models of ``LOCOMOTIVES``) and changes of rail (``FRICTION_CASES`` on v4's plant: a switch by time,
by speed, by position under one and two axles, dry → wet, wet → oil, and two blends).  The SciPy
``solve_ivp`` reference (``physics.reference.multibody``, LSODA, ``REFERENCE_TOLERANCES``, restarted at
every crossing of a friction edge) runs once per case; the kernel runs at each substep h with each
integrator, and with each one that can locate friction events also as ``<name>/located``.  Per run, of
the creep, the axle forces (each normalised by the reference's largest magnitude) and the body speed
(by its change over the run, since the speed itself hides small errors), sampled every control period:
  * **sup-norm** errors: the largest deviation over the samples (columns creep, force, speed; their
    largest, "max", is what the 1 % ``BOUND`` applies to) and its observed order log2(e(2h)/e(h));
  * **final-time** error: the largest of the three at the last sample (t = 1 s), and its order;
  * **first-sample** error: the largest of the three at the first sample (t = 10 ms);
  * **restarted** error: the sup-norm max of a run started from the reference's state at t = ``SETTLE``.
Every case switches its notch on at t = 0 from zero slip: an initial layer in which the creep relaxes
at the rate 2 (r²/I)(∂F/∂s)/V of the micro-slip slope (at 1 km/h: 0.2 ms on wet rail, 58 µs on dry,
0.08 µs on the thesis' oil, whose k_A = 1000 makes the slope 1000× steeper), which no step h ≫ that
resolves.  The layer's error is largest at the first sample and decays with the creep's relaxation:
the final-time error converges at the method's order (≈ 2 on wet rail for the TR-BDF2 steps) while the
sup-norm from rest is dominated by the first samples, whose order drops (order reduction in an initial
layer); the restarted runs, past the layer, show the order of the step itself.  A substep is "within
the bound" when every sup-norm error is ≤ 1 %.
"""
from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..params import DEFAULT_SUBSTEP, INTEGRATORS, LocomotiveParams, ModelParams
from ..physics.integrators import integrator as integrator_row
from ..track import FrictionMap

KMH = 1 / 3.6
BOUND = 0.01  # the accuracy bound on creep, axle force and speed (issue 31)
SECONDS = 1.0
SAMPLE = 0.01  # s: the reference's sample interval (simulate_reference's sample_dt) and the control period
# the finest substeps' errors reach 1e-6: the reference must sit well below (at rtol 1e-8 it was the
# floor: v0 oil at 1 km/h restarted, order 0.42 at 0.156 → 0.078 ms against 1.99 at rtol 1e-10)
REFERENCE_TOLERANCES = {"rtol": 1e-10, "atol": 1e-12}
SETTLE = 0.1  # s: the "restart" runs start here from the reference's state, past the notch's initial layer
# (friction preset, speed km/h, notch): the cases the accuracy tests cover (tests/test_kernel.py), the
# stiffest first (gross slip on oil at 1 km/h, notch 8)
CASES: tuple[tuple[str, float, int], ...] = (("oil", 1.0, 8), ("wet", 5.0, 8), ("wet_tian", 60.0, 8),
                                             ("fm", 120.0, 8), ("dry", 80.0, -8), ("dry", 10.0, 8))
# the versions' models (loco_env/versions.py): (parameter set, condition set); v4: v1's locomotive, monotone oil
LOCOMOTIVES = {"v0": (None, "thesis"), "v1": ("realistic", "thesis"), "v4": ("realistic", "monotone_oil")}
LOCATED = "/located"  # an integrator name with this suffix runs friction_events='located' (v4)


@dataclass(frozen=True)
class FrictionCase:
    """A change of rail within the accuracy run (issue 39): ``smooth`` where the force is continuous in
    time (a blend), so the split step's order should hold."""

    label: str
    friction: FrictionMap
    kmh: float
    notch: int
    smooth: bool


_SWITCH = 0.4053  # s: a time off every substep's grid
FRICTION_CASES: tuple[FrictionCase, ...] = (
    FrictionCase("time dry→wet at 0.4053 s, 10 km/h", FrictionMap.from_list([(_SWITCH, "wet")], before="dry",
                                                                             trigger="time"), 10.0, 8, False),
    FrictionCase("time wet→oil at 0.4053 s, 10 km/h", FrictionMap.from_list([(_SWITCH, "oil")], before="wet",
                                                                             trigger="time"), 10.0, 8, False),
    FrictionCase("speed dry→wet at 10.15 km/h, from 10", FrictionMap.from_list([(10.15 * KMH, "wet")], before="dry",
                                                                                trigger="speed"), 10.0, 8, False),
    FrictionCase("position, one axle: wet from 2 m, 10 km/h", FrictionMap.from_list([(2.0, "wet")], before="dry"),
                 10.0, 8, False),
    FrictionCase("position, two axles: wet from 0.5 m, 10 km/h", FrictionMap.from_list([(0.5, "wet")], before="dry"),
                 10.0, 8, False),
    FrictionCase("position blend dry→wet over 1 m at 1.5 m, 10 km/h",
                 FrictionMap.from_list([(1.5, "wet")], before="dry", transition_length=1.0), 10.0, 8, True),
    FrictionCase("time blend wet→dry over 0.2 s at 0.5 s, 10 km/h",
                 FrictionMap.from_list([(0.5, "dry")], before="wet", transition_length=0.2, trigger="time"),
                 10.0, 8, True),
)
"""On v4's plant (``LOCOMOTIVES['v4']``): times, speeds and positions off the substeps' grid."""
# each a divisor of SAMPLE; the halvings 5 → 0.15625 ms give the order, the others the bound's candidates
DEFAULT_SUBSTEPS = (5e-3, SAMPLE / 3, 2.5e-3, 2e-3, 1.25e-3, 1e-3, 0.625e-3, 0.5e-3, 0.3125e-3, 0.15625e-3)


def params_for(loco: str | None | tuple, integrator: str, substep: float) -> ModelParams:
    """The model of ``loco`` (a parameter set, None: Table 1; or a ``LOCOMOTIVES`` value, with its condition
    set) with ``integrator`` (with ``LOCATED``: located friction events) at ``substep`` s."""
    loco, conditions = loco if isinstance(loco, tuple) else (loco, "thesis")
    base = ModelParams() if loco is None else ModelParams(loco=LocomotiveParams.preset(loco))
    name, located = (integrator[:-len(LOCATED)], True) if integrator.endswith(LOCATED) else (integrator, False)
    return replace(base, integrator=name, substep=substep, friction_events="located" if located else "per_impulse",
                   condition_set=conditions)


def variants(integrators) -> list[str]:
    """Each integrator, and those that can locate events also with ``LOCATED``."""
    out = []
    for name in integrators:
        out.append(name)
        if integrator_row(name).locates_events:
            out.append(name + LOCATED)
    return out


def kernel_errors(params: ModelParams, fmap: FrictionMap, speed: float, notch: int, ref,
                  restart: float = 0.0) -> dict[str, float]:
    """Largest relative errors of the kernel against the reference ``ref`` over ``SECONDS``; with
    ``restart`` (s, a multiple of ``SAMPLE``) the kernel starts there from the reference's state
    instead of at t = 0 (the normalisations stay those of the whole reference run)."""
    from ..simulator import Simulator
    sim = Simulator(params, fmap, control_period=SAMPLE)  # the reference's samples; h must divide it
    sim.reset(speed, notch)
    k0 = int(round(restart / SAMPLE))
    if k0:
        n = sim.layout.n_dof
        sim.state[:2 * n] = ref.state[k0]
        sim.state[sim.layout.time] = ref.t[k0]
        sim.state[sim.layout.peak_speed] = np.max(ref.speed[:k0 + 1])
    creep, force, v = [], [], []
    for _ in range(int(round(SECONDS / SAMPLE)) - k0):
        sim.step()
        creep.append(sim.creep.copy())
        force.append(sim.tractive_force.copy())
        v.append(sim.speed)
    creep, force, v = np.array(creep), np.array(force), np.array(v)
    span = max(np.ptp(ref.speed), 1e-9)
    scaled = {"creep": np.abs(creep - ref.creep[k0 + 1:]) / np.max(np.abs(ref.creep[1:])),
              "force": np.abs(force - ref.tractive_force[k0 + 1:]) / np.max(np.abs(ref.tractive_force[1:])),
              "speed": np.abs(v - ref.speed[k0 + 1:]) / span}
    worst = {k: np.max(e.reshape(e.shape[0], -1), axis=1) for k, e in scaled.items()}  # per sample
    out = {k: float(np.max(w)) for k, w in worst.items()}  # the sup-norm over the samples
    out["final"] = max(float(w[-1]) for w in worst.values())  # at the last sample, the largest of the three
    out["first"] = max(float(w[0]) for w in worst.values())  # at the first sample
    return out


SUP = ("creep", "force", "speed")  # the sup-norm errors the bound applies to


def _runs(cases, locos, friction_cases):
    """(version, parameter set, label, friction map, km/h, notch, smooth in time) of every accuracy run."""
    runs = [(vname, loco, f"{cond} {kmh:g} km/h notch {notch}", FrictionMap.uniform(cond), kmh, notch, True)
            for vname, loco in locos.items() for cond, kmh, notch in cases]
    return runs + [("v4", LOCOMOTIVES["v4"], fc.label, fc.friction, fc.kmh, fc.notch, fc.smooth) for fc in friction_cases]


def _order(coarse: float | None, fine: float) -> float:
    return math.log2(coarse / fine) if coarse and fine > 0 else float("nan")


def measure(integrators, substeps, cases=CASES, locos=LOCOMOTIVES, friction_cases=FRICTION_CASES,
            progress: bool = True) -> list[dict]:
    """One row per (run, integrator variant, substep): the sup-norm errors, their max and its order, the
    final-time and first-sample errors, the restarted max and their orders (``variants``: each
    integrator that can, also with located friction events)."""
    from ..physics.reference.multibody import simulate_reference
    rows = []
    for vname, loco, label, fmap, kmh, notch, smooth in _runs(cases, locos, friction_cases):
        t0 = time.perf_counter()
        ref = simulate_reference(params_for(loco, "implicit_euler", DEFAULT_SUBSTEP["implicit_euler"]), fmap,
                                 kmh * KMH, notch, SECONDS, **REFERENCE_TOLERANCES)
        if progress:
            print(f"{vname} {label}: reference {time.perf_counter() - t0:.0f} s", flush=True)
        for integ in variants(integrators):
            prev: dict[float, dict] = {}
            for h in sorted(substeps, reverse=True):
                e = kernel_errors(params_for(loco, integ, h), fmap, kmh * KMH, notch, ref)
                restart = max(kernel_errors(params_for(loco, integ, h), fmap, kmh * KMH, notch, ref, SETTLE)[k]
                              for k in SUP)
                row = {"version": vname, "case": label, "integrator": integ, "smooth": smooth, "substep_ms": h * 1e3,
                       **e, "max": max(e[k] for k in SUP), "restart_max": restart}
                coarse = prev.get(2 * h, {})  # the orders from e(2h) / e(h), where 2h was run
                for key in ("max", "final", "restart_max"):
                    row[{"max": "order", "final": "final_order", "restart_max": "restart_order"}[key]] = (
                        _order(coarse.get(key), row[key]))
                prev[h] = row
                rows.append(row)
    return rows


def largest_within_bound(rows: list[dict], integrator: str, version: str | None = None) -> float | None:
    """The largest substep (ms) whose every case (of ``version``; None: all) keeps every error ≤ ``BOUND``
    (and so do all smaller ones)."""
    rows = [r for r in rows if r["integrator"] == integrator and version in (None, r["version"])]
    sub = sorted({r["substep_ms"] for r in rows})
    best = None
    for h in sub:
        if all(r["max"] <= BOUND for r in rows if r["substep_ms"] == h):
            best = h
        else:
            break
    return best


def finest_orders(rows: list[dict], integrator: str, key: str = "order", smooth_only: bool = False) -> dict[str, float]:
    """Per (version, case): the observed order (``key``: 'order', 'final_order' or 'restart_order') of its
    smallest substep that has one (the asymptotic order); with ``smooth_only`` the cases whose friction is
    smooth in time only."""
    out: dict[str, float] = {}
    for r in sorted((r for r in rows if r["integrator"] == integrator and not math.isnan(r[key])
                     and (r["smooth"] or not smooth_only)),
                    key=lambda r: -r["substep_ms"]):
        out[f"{r['version']} {r['case']}"] = r[key]
    return out


def _ms(h: float | None) -> str:
    return "none" if h is None else f"{h:.4g}"


def markdown(rows: list[dict]) -> str:
    lines = ["| version | case | integrator | substep (ms) | creep err | force err | speed err | order "
             "| final-time err | final order | first-sample err "
             f"| restart max err (from t = {SETTLE:g} s) | restart order |", "|---" * 13 + "|"]
    for r in rows:
        order, fo, rs = ("" if math.isnan(r[k]) else f"{r[k]:.2f}" for k in ("order", "final_order", "restart_order"))
        lines.append(f"| {r['version']} | {r['case']} | {r['integrator']} | {r['substep_ms']:.4g} | {r['creep']:.2e} "
                     f"| {r['force']:.2e} | {r['speed']:.2e} | {order} | {r['final']:.2e} | {fo} | {r['first']:.2e} "
                     f"| {r['restart_max']:.2e} | {rs} |")
    for integ in dict.fromkeys(r["integrator"] for r in rows):
        lines.append("")
        for key, what in (("order", "sup-norm from rest"), ("final_order", "final time"),
                          ("restart_order", f"restarted at t = {SETTLE:g} s")):
            fine = finest_orders(rows, integ, key)
            if fine:
                lines.append(f"{integ}: observed order at the finest halving of each case ({what}): median "
                             f"{np.median(list(fine.values())):.2f}, min {min(fine.values()):.2f} ({min(fine, key=fine.get)}), "
                             f"max {max(fine.values()):.2f}.")
        smooth = finest_orders(rows, integ, "order", smooth_only=True)
        if smooth:
            by_version = {v: min(o for c, o in smooth.items() if c.split()[0] == v)
                          for v in dict.fromkeys(c.split()[0] for c in smooth)}
            lines.append(f"{integ}: sup-norm order at the finest halving where the friction is smooth in time: min "
                         f"{min(smooth.values()):.2f} ({min(smooth, key=smooth.get)}); per version: "
                         + ", ".join(f"{v} {o:.2f}" for v, o in by_version.items()) + ".")
        per_version = ", ".join(f"{v} {_ms(largest_within_bound(rows, integ, v))} ms"
                                for v in dict.fromkeys(r["version"] for r in rows))
        lines.append(f"{integ}: largest substep with every error ≤ {BOUND:.0%}: {_ms(largest_within_bound(rows, integ))} ms "
                     f"over all cases; per version: {per_version}.")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--integrator", nargs="*", choices=INTEGRATORS, default=list(INTEGRATORS))
    ap.add_argument("--substeps", nargs="*", type=float, default=list(DEFAULT_SUBSTEPS), help="s")
    ap.add_argument("--version", nargs="*", choices=sorted(LOCOMOTIVES), default=sorted(LOCOMOTIVES),
                    help="the locomotives of the uniform-friction cases")
    ap.add_argument("--cases", choices=("all", "uniform", "friction"), default="all",
                    help="uniform friction (CASES), changes of rail (FRICTION_CASES, v4's plant) or both")
    ap.add_argument("--output", type=Path, default=None, help="markdown table (default: print)")
    args = ap.parse_args(argv)
    rows = measure(args.integrator, args.substeps,
                   locos={k: LOCOMOTIVES[k] for k in args.version} if args.cases != "friction" else {},
                   friction_cases=FRICTION_CASES if args.cases != "uniform" else ())
    text = markdown(rows)
    if args.output:
        import json
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(text)
        args.output.with_suffix(".json").write_text(json.dumps(rows, indent=0) + "\n")  # the rows, for re-summaries
    print(text)
    return rows


if __name__ == "__main__":
    main()
