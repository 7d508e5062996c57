"""Check the test net: apply one-line changes ("mutations") to a copy of the tree and report
which tests catch each (issue 17).  A mutation that no test catches is a hole in the net.

    python -m loco_env.tools.mutations               # every mutation, the fast net of tests
    python -m loco_env.tools.mutations --list
    python -m loco_env.tools.mutations kappa creep_scale --tests tests/test_env.py
    python -m loco_env.tools.mutations --golden      # the golden deviation each mutation causes

``--golden`` replays the golden cases in each mutated copy and reports the largest deviation
(relative to each signal's peak, ``golden.compare``) that the mutation causes: the figure the
golden tolerance must stay far below (tests/test_golden.py, docs/testing.md).

Each mutation runs in a fresh copy (``git ls-files``, no numba cache: a cached kernel would hide
changes of the modules it inlines), so the working tree is never touched.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FAST_NET = ["tests/test_golden.py", "tests/test_task_checks.py",
            "tests/test_agents.py::test_shipped_agent_observation_layout_matches_env"]


@dataclass(frozen=True)
class Mutation:
    name: str
    path: str
    old: str
    new: str
    what: str


MUTATIONS: tuple[Mutation, ...] = (
    Mutation("kappa", "loco_env/reward.py", "EXCESS_FACTOR = 3.0", "EXCESS_FACTOR = 2.0",
             "reward: excess-wear factor κ 3 → 2"),
    Mutation("radar_bias", "loco_env/sensors.py", "radar_bias_max: float = 2e-3", "radar_bias_max: float = 0.0",
             "sensors: radar bias bound → 0"),
    Mutation("creep_scale", "loco_env/task.py", '("creep", "-", 0.1,', '("creep", "-", 0.2,',
             "observation: creep scale 0.1 → 0.2"),
    Mutation("pd_scale", "loco_env/task.py", '("power_density", "W/mm²", 34.0,', '("power_density", "W/mm²", 30.0,',
             "observation: power-density scale 34 → 30"),
    Mutation("observer_tau", "loco_env/sensors.py", "observer_time_constant: float = 0.02",
             "observer_time_constant: float = 0.03", "sensors: adhesion-observer filter 20 → 30 ms"),
    Mutation("tacho", "loco_env/sensors.py", "tacho_resolution: float = 1e-3", "tacho_resolution: float = 2e-3",
             "sensors: tachometer resolution 1 → 2 mm/s"),
    Mutation("drive_fade", "loco_env/physics/drive.py", "f *= max(0.0, (vmax - va) / fade)",
             "f *= max(0.0, (vmax - va) / (2.0 * fade))", "drive: top-speed fade twice as wide (kernel)"),
    Mutation("drive_lag", "loco_env/physics/step/toolkit.py", "1.0 - math.exp(-h / P[P_TAU])", "h / P[P_TAU]",
             "drive: first-order torque lag discretised by Euler instead of exactly"),
    Mutation("wear_severe", "loco_env/physics/wear.py", "return scale * (k_mild * p_c + k_severe * (power - p_c))",
             "return scale * (k_mild * p_c + k_mild * (power - p_c))", "wear: severe-regime coefficient → mild"),
    Mutation("wear_end_slip", "loco_env/physics/step/toolkit.py",
             "_report_axle(x, n, j, P, out, sc[S_FZ + i], sc[S_NL + i], w_new,",
             "_report_axle(x, n, j, P, out, sc[S_FZ + i], sc[S_NL + i], w_mid,",
             "wear: reported P/A (and creep, slip) from mid-step instead of end-of-step slip"),
    Mutation("thesis_switch", "loco_env/scenarios.py", '_LOW, _MEDIUM, _HIGH = ((11.0, "wet")',
             '_LOW, _MEDIUM, _HIGH = ((11.05, "wet")', "scenario: thesis_low_speed wet at 11.05 km/h"),
    Mutation("thesis_trigger", "loco_env/scenarios.py", '"thesis_medium_speed": (50.0, 8, _MEDIUM, "speed")',
             '"thesis_medium_speed": (50.0, 8, _MEDIUM, "position")', "scenario: medium-speed case spatial again"),
    Mutation("motor_reaction", "loco_env/params.py", "motor_reaction: float = 1.0",
             "motor_reaction: float = 0.0", "dynamics: motor reaction torque off the bogie"),
    Mutation("random_patch", "loco_env/scenarios.py", "RANDOM_PATCH_LENGTH_M = (5.0, 300.0)",
             "RANDOM_PATCH_LENGTH_M = (5.0, 250.0)", "scenario: random patches up to 250 m"),
    Mutation("observer_gain", "loco_env/sensors.py", "gain = dt / (sp[SP_TAU] + dt)", "gain = dt / sp[SP_TAU]",
             "sensors (compiled): observer filter gain dt/τ instead of dt/(τ + dt)"),
    Mutation("radar_noise_half", "loco_env/sensors.py", "noise = 0.0 + sd * ss.z[i, ss.z_used[i]]",
             "noise = 0.5 * sd * ss.z[i, ss.z_used[i]]", "sensors (compiled): radar noise halved"),
    Mutation("cost_ge", "loco_env/reward.py", "if power_density[j] > thr:",
             "if power_density[j] >= 0.9 * thr:", "reward (compiled): cost counts axles above 0.9 × threshold"),
    Mutation("latency_off_by_one", "loco_env/task_kernel.py", "oldest = (head + 1) % hist.shape[0]",
             "oldest = head", "observation (compiled): latency buffer read at the newest slot"),
    Mutation("fm_ratio", "loco_env/params.py", '"fm", lubricated=True,', '"fm", lubricated=False,',
             "wear: FM no longer lubricated for the wear scale"),
)


def copy_tree(dest: Path) -> None:
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, capture_output=True,
                           text=True, check=True).stdout.split()
    for f in files:
        src = ROOT / f
        if src.is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / f)


def mutant_tree(m: Mutation, dest: Path) -> None:
    """A copy of the tree in ``dest`` with mutation ``m`` applied."""
    copy_tree(dest)
    target = dest / m.path
    text = target.read_text()
    if text.count(m.old) != 1:
        raise RuntimeError(f"mutation {m.name}: {m.old!r} must occur once in {m.path}")
    target.write_text(text.replace(m.old, m.new))


def run(m: Mutation, tests: list[str]) -> list[str]:
    """Names of the failing tests with mutation ``m`` applied (empty: not caught)."""
    with tempfile.TemporaryDirectory(prefix=f"mutant_{m.name}_") as tmp:
        d = Path(tmp)
        mutant_tree(m, d)
        out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--tb=no", "-rf",
                              *tests], cwd=d, capture_output=True, text=True)
        return sorted(set(re.findall(r"^FAILED (\S+)", out.stdout, re.M)))


def golden_deviation(m: Mutation) -> dict[str, dict[str, float]]:
    """{golden case: {key: deviation}} of the stored goldens against a replay with ``m`` applied."""
    with tempfile.TemporaryDirectory(prefix=f"mutant_{m.name}_") as tmp:
        d = Path(tmp)
        mutant_tree(m, d)
        out = d / "deviation.json"
        subprocess.run([sys.executable, "-m", "loco_env.tools.golden", "--check", "--json", str(out)], cwd=d,
                       capture_output=True, text=True)
        if not out.is_file():
            return {"(replay failed)": {"(all)": math.inf}}
        return json.loads(out.read_text())


def largest_finite(table: dict[str, dict[str, float]]) -> tuple[float, str]:
    """(largest finite deviation, "case: key" where it occurs) — an infinite deviation (a string,
    flag or shape that changed) fails any tolerance, so the finite ones decide the margin."""
    best, where = 0.0, "-"
    for case, dev in table.items():
        for key, d in dev.items():
            if math.isfinite(d) and d > best:
                best, where = d, f"{case}: {key}"
    return best, where


def golden_report(chosen: tuple[Mutation, ...] | list[Mutation]) -> int:
    """Print each mutation's golden deviation (markdown) and the margin of the replay tolerance
    below the smallest one the goldens catch; 1 if a mutation stays within the tolerance."""
    from loco_env.tools.golden import REPLAY_TOLERANCE, beyond_tolerance
    print(f"Replay tolerance {REPLAY_TOLERANCE:g} (relative to each signal's peak).\n\n"
          "| mutation | change | largest finite deviation | where | cases beyond tolerance | exact mismatches |\n"
          "|---|---|---|---|---|---|")
    caught: list[float] = []
    missed: list[str] = []
    for m in chosen:
        table = golden_deviation(m)
        dev, where = largest_finite(table)
        beyond = sum(bool(beyond_tolerance(v)) for v in table.values())
        exact = sum(1 for v in table.values() for d in v.values() if math.isinf(d))
        if beyond:
            caught.append(dev)
        else:
            missed.append(m.name)
        print(f"| {m.name} | {m.what} | {dev:.3g} | {where} | {beyond} of {len(table)} | {exact} |", flush=True)
    if caught:
        print(f"\nsmallest largest-deviation of a caught mutation: {min(caught):.3g} "
              f"({min(caught) / REPLAY_TOLERANCE:.3g} x the tolerance)")
    print(f"not caught by the goldens (other tests must catch them): {', '.join(missed) or 'none'}")
    return 1 if missed else 0


def by_module(failed: list[str]) -> dict[str, set[str]]:
    """{test file: {test function (parameters dropped)}}."""
    out: dict[str, set[str]] = {}
    for t in failed:
        path, _, fn = t.partition("::")
        out.setdefault(Path(path).name, set()).add(fn.split("[")[0])
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help="mutations to run (default all)")
    ap.add_argument("--tests", nargs="+", default=FAST_NET)
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--golden", action="store_true", help="report each mutation's golden deviation instead")
    args = ap.parse_args(argv)
    chosen = [m for m in MUTATIONS if not args.names or m.name in args.names]
    if args.list:
        for m in chosen:
            print(f"{m.name:15s} {m.path:28s} {m.what}")
        return 0
    if args.golden:
        return golden_report(chosen)
    print("| mutation | file | change | caught by |\n|---|---|---|---|")
    missed = 0
    for m in chosen:
        failed = run(m, args.tests)
        missed += not failed
        shown = "; ".join(f"{f}: {', '.join(sorted(t))}" for f, t in by_module(failed).items())
        print(f"| {m.name} | {m.path} | {m.what} | {shown or '**NOT CAUGHT**'} |", flush=True)
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
