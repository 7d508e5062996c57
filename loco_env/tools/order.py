"""Convergence order of the kernel's split step against the SciPy reference (issue 31).

    python -m loco_env.tools.order                       # every case and integrator, DEFAULT_SUBSTEPS
    python -m loco_env.tools.order --integrator trbdf2 --substeps 2e-3 1e-3 5e-4 2.5e-4
    python -m loco_env.tools.order --output docs/validation/order.md

Per accuracy case (friction preset, start speed, notch; on the v0 and v1 locomotives) the SciPy
``solve_ivp`` reference (``physics.reference.multibody``, LSODA, ``REFERENCE_TOLERANCES``) runs once; the kernel runs
at each substep h with each integrator.  The error is the largest relative deviation over 1 s, sampled
every control period, of the creep, the axle forces and the body speed (each normalised by the
reference's largest magnitude; the speed by its change over the run, since the speed itself hides
small errors), the largest of the three, and the observed order log2(e(2h) / e(h)) of that largest.  A substep is "within the bound" when every
error is ≤ 1 % (``BOUND``).  Every case switches its notch on at t = 0 from zero slip: an initial
layer in which the creep relaxes at the rate 2 (r²/I)(∂F/∂s)/V of the micro-slip slope (at 1 km/h:
0.2 ms on wet rail, 58 µs on dry, 0.08 µs on oil, whose k_A = 1000 makes the slope 1000× steeper),
which no step of h ≫ that resolves; its impulse error then stays in the trajectory and the
observed order of any fixed-step method drops (order reduction in an initial layer).  The "restart" columns therefore measure the same errors from the
reference's own state at t = ``SETTLE`` (on the slow manifold, past the layer) to the end.
"""
from __future__ import annotations

import argparse
import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..params import DEFAULT_SUBSTEP, INTEGRATORS, LocomotiveParams, ModelParams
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
LOCOMOTIVES = {"v0": None, "v1": "realistic"}  # the versions' parameter sets (loco_env/versions.py)
# each a divisor of SAMPLE; the halvings 5 → 0.15625 ms give the order, the others the bound's candidates
DEFAULT_SUBSTEPS = (5e-3, SAMPLE / 3, 2.5e-3, 2e-3, 1.25e-3, 1e-3, 0.625e-3, 0.5e-3, 0.3125e-3, 0.15625e-3)


def params_for(loco: str | None, integrator: str, substep: float) -> ModelParams:
    base = ModelParams() if loco is None else ModelParams(loco=LocomotiveParams.preset(loco))
    return replace(base, integrator=integrator, substep=substep)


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
    def err(run, peak):
        return float(np.max(np.abs(run - peak[k0 + 1:])) / np.max(np.abs(peak[1:])))
    return {"creep": err(creep, ref.creep), "force": err(force, ref.tractive_force),
            "speed": float(np.max(np.abs(v - ref.speed[k0 + 1:])) / span)}


def measure(integrators, substeps, cases=CASES, locos=LOCOMOTIVES, progress: bool = True) -> list[dict]:
    """One row per (locomotive, case, integrator, substep): the three errors, their max and the order."""
    from ..physics.reference.multibody import simulate_reference
    rows = []
    for vname, loco in locos.items():
        for cond, kmh, notch in cases:
            fmap = FrictionMap.uniform(cond)
            t0 = time.perf_counter()
            ref = simulate_reference(params_for(loco, "implicit_euler", DEFAULT_SUBSTEP["implicit_euler"]), fmap,
                                     kmh * KMH, notch, SECONDS, **REFERENCE_TOLERANCES)
            if progress:
                print(f"{vname} {cond} {kmh:g} km/h notch {notch}: reference {time.perf_counter() - t0:.0f} s", flush=True)
            for integ in integrators:
                worst_at: dict[float, tuple[float, float]] = {}
                for h in sorted(substeps, reverse=True):
                    e = kernel_errors(params_for(loco, integ, h), fmap, kmh * KMH, notch, ref)
                    restart = max(kernel_errors(params_for(loco, integ, h), fmap, kmh * KMH, notch, ref, SETTLE).values())
                    worst = max(e.values())
                    worst_at[h] = (worst, restart)
                    coarse = worst_at.get(2 * h)  # the order from e(2h) / e(h), where 2h was run
                    order, restart_order = ((math.log2(coarse[0] / worst), math.log2(coarse[1] / restart)) if coarse
                                         else (float("nan"), float("nan")))
                    rows.append({"version": vname, "case": f"{cond} {kmh:g} km/h notch {notch}", "integrator": integ,
                                 "substep_ms": h * 1e3, **e, "max": worst, "order": order, "restart_max": restart,
                                 "restart_order": restart_order})
    return rows


def largest_within_bound(rows: list[dict], integrator: str) -> float | None:
    """The largest substep (ms) whose every case keeps every error ≤ ``BOUND`` (and so do all smaller ones)."""
    sub = sorted({r["substep_ms"] for r in rows if r["integrator"] == integrator})
    best = None
    for h in sub:
        if all(r["max"] <= BOUND for r in rows if r["integrator"] == integrator and r["substep_ms"] == h):
            best = h
        else:
            break
    return best


def finest_orders(rows: list[dict], integrator: str, key: str = "order") -> dict[str, float]:
    """Per (version, case): the observed order (``key``: 'order' or 'restart_order') of its smallest substep
    that has one (the asymptotic order)."""
    out: dict[str, float] = {}
    for r in sorted((r for r in rows if r["integrator"] == integrator and not math.isnan(r[key])),
                    key=lambda r: -r["substep_ms"]):
        out[f"{r['version']} {r['case']}"] = r[key]
    return out


def _ms(h: float | None) -> str:
    return "none" if h is None else f"{h:.4g}"


def markdown(rows: list[dict]) -> str:
    lines = ["| version | case | integrator | substep (ms) | creep err | force err | speed err | order "
             f"| restart max err (from t = {SETTLE:g} s) | restart order |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        order, rs = ("" if math.isnan(r[k]) else f"{r[k]:.2f}" for k in ("order", "restart_order"))
        lines.append(f"| {r['version']} | {r['case']} | {r['integrator']} | {r['substep_ms']:.4g} | {r['creep']:.2e} "
                     f"| {r['force']:.2e} | {r['speed']:.2e} | {order} | {r['restart_max']:.2e} | {rs} |")
    for integ in dict.fromkeys(r["integrator"] for r in rows):
        lines.append("")
        for key, what in (("order", "from rest"), ("restart_order", f"restarted at t = {SETTLE:g} s")):
            fine = finest_orders(rows, integ, key)
            if fine:
                lines.append(f"{integ}: observed order at the finest halving of each case ({what}): median "
                             f"{np.median(list(fine.values())):.2f}, min {min(fine.values()):.2f} ({min(fine, key=fine.get)}), "
                             f"max {max(fine.values()):.2f}.")
        lines.append(f"{integ}: largest substep with every error ≤ {BOUND:.0%}: {_ms(largest_within_bound(rows, integ))} ms.")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--integrator", nargs="*", choices=INTEGRATORS, default=list(INTEGRATORS))
    ap.add_argument("--substeps", nargs="*", type=float, default=list(DEFAULT_SUBSTEPS), help="s")
    ap.add_argument("--version", nargs="*", choices=sorted(LOCOMOTIVES), default=sorted(LOCOMOTIVES))
    ap.add_argument("--output", type=Path, default=None, help="markdown table (default: print)")
    args = ap.parse_args(argv)
    rows = measure(args.integrator, args.substeps, locos={k: LOCOMOTIVES[k] for k in args.version})
    text = markdown(rows)
    if args.output:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(text)
    print(text)
    return rows


if __name__ == "__main__":
    main()
