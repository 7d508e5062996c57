"""Held-out operating points of issue 41's goal that suite v2 has no family for: standstill starts on low
adhesion.  Every policy runs the same episodes; each episode is scored as suite v2 scores (agents/scores_v2.py:
0 = ``pi_creep_thesis``, the stall rule, the span floor), with the best return of the **oracle and
``wear_pi_retuned``** on that episode as its best known value (``REFERENCE_POLICIES``: no frozen planner reference
exists off the suite, and the oracle alone is no upper bound from rest: on 2 of the first 32 standstill episodes
on mixed rail it spins, mean reward −6.8, and on another ``wear_pi_retuned`` beats it); then ``tools.paired``'s comparison of two
policy groups (two-level bootstrap, paired on the same episodes, the seeds whose own CI lies below).

    python -m tools.heldout --agents ppo_teacher ppo_teacher_seed1000 ... --x ppo_teacher ... \\
        --y wear_pi_retuned --episodes 32 -o runs/heldout          # writes runs/heldout/episodes.csv
    python -m tools.paired runs/heldout/episodes.csv --families --x ... --y distilled_v2 ...
    python -m tools.heldout --summary runs/heldout/episodes.csv --x ppo_fresh ...   # mean spin, wear, reward

A case is a suite v2 family's rail, train and sensors with reset options changed (``CASES``); its episodes'
seeds come from a block no suite split uses (``HELDOUT_SEED`` + 1000 × the case's place + k), so nothing was
tuned or trained on them.  ``REFERENCE_POLICIES`` and ``pi_creep_thesis`` always run (the score needs them).  A standstill
start has no stall rule (suite v2's reads the episode's lowest speed, 0 at the start): its score is the return's
alone, and the wheel spin at standstill (``spin_time_s``) is in the episode rows.
"""
from __future__ import annotations

import argparse
import csv
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from agents.benchmark_core import ENGINEER_METRICS, METRICS, run_scenario
from agents.scores import LOW_POLICY
from agents.scores_v2 import add_scores
from agents.suite_env import STANDSTILL
from loco_env.suite import family
from loco_env.versions import version_kwargs

HELDOUT_SEED = 900_000  # above every suite split's seeds (suite v2's benchmark block starts at 350 000)
CASE_STRIDE = 1_000     # seeds per case
REFERENCE_POLICIES = ("oracle", "wear_pi_retuned")  # an off-suite episode's best known value: the best of these


@dataclass(frozen=True)
class Case:
    """A held-out case: suite v2 family ``base``'s scenario, rail, train and sensors, reset ``options`` changed."""

    name: str
    base: str
    options: dict
    description: str


CASES: tuple[Case, ...] = (  # order fixes each case's seed block: append, never reorder
    Case("standstill_very_low_adhesion", "very_low_adhesion", STANDSTILL,
         "very_low_adhesion's wet and leaf-like rail (μ0 0.02–0.05), starting from standstill"),
    Case("standstill_low_adhesion_mixed", "low_adhesion_mixed", STANDSTILL,
         "low_adhesion_mixed's rail, starting from standstill"),
)


def case(name: str) -> Case:
    """The case called ``name``; ``ValueError`` naming the valid ones otherwise."""
    for c in CASES:
        if c.name == name:
            return c
    raise ValueError(f"unknown held-out case {name!r}; valid: {[c.name for c in CASES]}")


def seeds(c: Case, n: int) -> list[int]:
    """The first ``n`` seeds of case ``c``'s block."""
    if not 1 <= n <= CASE_STRIDE:
        raise ValueError(f"episodes {n}: must lie in [1, {CASE_STRIDE}]")
    return [HELDOUT_SEED + CASE_STRIDE * CASES.index(c) + k for k in range(n)]


def run(policies: list[str], cases: list[Case], episodes: int) -> list[dict]:
    """Episode rows (the benchmark's columns plus ``score``) of every policy on every case."""
    fams = {c.name: family(c.base, "v2") for c in cases}
    policies = list(dict.fromkeys([*policies, *REFERENCE_POLICIES, LOW_POLICY]))
    rows: list[dict] = []
    for c in cases:
        fam = fams[c.name]
        kw = fam.env_kwargs(version_kwargs("LocoTraction-v4"))
        sds = seeds(c, episodes)
        (scenario,) = fam.scenarios
        metrics, _ = run_scenario(policies, scenario, sds, fam.seconds, kw, tuning="v2", options=c.options)
        for pol in policies:
            m = metrics[pol]
            rows += [{"policy": pol, "family": c.name, "scenario": scenario, "seed": s,
                      **{k: float(m[k][e]) for k in (*METRICS, *ENGINEER_METRICS) if k in m}}
                     for e, s in enumerate(sds)]
            if c.options.get("initial_speed") == 0.0:  # the stall rule reads the lowest speed: 0 at the start
                for r in rows[-len(sds):]:
                    r["stalled"] = 0.0
    best: dict[tuple, float] = {}
    for r in rows:
        if r["policy"] in REFERENCE_POLICIES:
            key = (r["family"], r["scenario"], int(r["seed"]))
            best[key] = max(best.get(key, -np.inf), r["mean_reward"])
    reference = {(*k, fams[k[0]].seconds): {"best": v} for k, v in best.items()}
    add_scores(rows, reference, {n: f.seconds for n, f in fams.items()})
    return rows


def write(rows: list[dict], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


SUMMARY_COLUMNS = ("spin_time_s", "mass_loss_g", "mean_reward")  # --summary: the engineer's view of a start


def column_means(rows: list[dict], policies: list[str], columns: tuple[str, ...] = SUMMARY_COLUMNS) -> list[str]:
    """Markdown: per case, each column's mean over the episodes of ``policies`` (a group's seeds pooled; every
    seed runs the same episodes); ``ValueError`` naming a policy the rows lack."""
    missing = [p for p in policies if p not in {r["policy"] for r in rows}]
    if missing:
        raise ValueError(f"policies {missing} are not in the episodes")
    lines = ["| case | " + " | ".join(columns) + " |", "|---|" + "---|" * len(columns)]
    for fam in dict.fromkeys(r["family"] for r in rows):
        sel = [r for r in rows if r["family"] == fam and r["policy"] in policies]
        if sel:
            lines.append(f"| {fam} | " + " | ".join(f"{np.mean([float(r[c]) for r in sel]):.4g}" for c in columns) + " |")
    return lines


def main(argv: list[str] | None = None) -> Path:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agents", nargs="*", default=[], help="shipped agent names or train.py run directories")
    ap.add_argument("--baselines", nargs="*", default=["wear_pi_retuned"], help="baselines (suite v2's tuning)")
    ap.add_argument("--cases", nargs="*", default=[c.name for c in CASES], help="held-out cases (default all)")
    ap.add_argument("--episodes", type=int, default=32, help="episodes per case")
    ap.add_argument("--x", nargs="*", default=None, help="print tools.paired's table for this group ...")
    ap.add_argument("--y", nargs="*", default=None, help="... against this group")
    ap.add_argument("-o", "--output", type=Path, default=Path("runs/heldout"))
    ap.add_argument("--summary", nargs="+", type=Path, default=None, help="print the means of SUMMARY_COLUMNS over "
                    "--x's episodes per case from these episodes.csv files (no run)")
    args = ap.parse_args(argv)
    if args.summary:
        rows = [r for path in args.summary for r in csv.DictReader(open(path, newline=""))]
        print("\n".join(column_means(rows, args.x or [])))
        return args.summary[0]
    cases = [case(n) for n in args.cases]
    t0 = time.perf_counter()
    rows = run([*args.agents, *args.baselines], cases, args.episodes)
    write(rows, args.output / "episodes.csv")
    print(f"{len(rows)} episodes in {time.perf_counter() - t0:.0f} s -> {args.output / 'episodes.csv'}")
    if args.x and args.y:
        from tools.paired import compare
        print("\n".join(compare(rows, args.x, args.y, families=[c.name for c in cases])))
    return args.output / "episodes.csv"


if __name__ == "__main__":
    main()
