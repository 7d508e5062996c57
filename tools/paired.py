"""Two policy groups of a suite v2 benchmark run compared on the same episodes: per aggregate and per family
the IQM of each (two-level CI), the paired IQM difference X − Y and P(X > Y) with their CIs, the lowest X seed's
IQM, and the X seeds whose own paired difference to Y has its whole CI below 0 (issue 41's goal check: "no seed
below Y by more than its CI").

    python -m tools.paired runs/bench/episodes.csv --x ppo_anchored_s0 ... --y distilled_v2 ...
    python -m tools.paired runs/a/episodes.csv runs/b/episodes.csv --x ... --y ...   # runs joined
    python -m tools.paired ... --x ppo_s0 ppo_s1000 --y student_s0 student_s1000 --pair-seeds  # X[i] from Y[i]
                                                  # (a warning names a pair whose two start from different students)
    python -m tools.paired docs/benchmark_v2/episodes.csv --x distilled_v2 distilled_v2_seed1000 --y wear_pi_retuned

A group is a list of the CSV's ``policy`` names (training seeds of one config); the statistics are
agents/scores_v2.py's (``interval``, ``paired``), the aggregates agents/benchmark_v2.py's.  Several runs of the
same suite (the benchmark's episodes are deterministic and every copy is independent of the others in its
batch) join into one table; an episode that two of them hold must have the same score in both.  Prints markdown.
"""
from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np

from agents import benchmark_v2 as bv
from agents import scores_v2 as sv
from loco_env.suite import SUITES

NUMERIC = ("seed", "score", "beats_reference")


def _same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))  # an unscored family's episodes score NaN in every run


def read_episodes(*paths: Path) -> list[dict]:
    """The rows of one or more ``episodes.csv``, the columns the scores need as numbers; an episode (policy,
    family, seed) in several files once, ``ValueError`` where its scores differ."""
    seen: dict[tuple, dict] = {}
    for path in paths:
        with open(path, newline="") as fh:
            for r in csv.DictReader(fh):
                for k in NUMERIC:
                    r[k] = float(r[k])
                key = (r["policy"], r["family"], r["seed"])
                if key in seen and not _same(seen[key]["score"], r["score"]):
                    raise ValueError(f"{path}: episode {key} scores {r['score']!r}, another run {seen[key]['score']!r}")
                seen.setdefault(key, r)
    return list(seen.values())


def _ci(t: tuple[float, float, float], d: int = 3) -> str:
    return f"{t[0]:.{d}f} [{t[1]:.{d}f}, {t[2]:.{d}f}]"


def compare(episodes: list[dict], x: list[str], y: list[str], reps: int = sv.BOOTSTRAP_REPS,
            families: list[str] | None = None, pair_seeds: bool = False) -> list[str]:
    """Markdown lines: one table row per aggregate and per family (X's IQM, Y's IQM, paired difference, P(X > Y),
    the lowest X seed's IQM), rows where a group lacks the family left out.  ``families``: the episodes' own
    families instead of suite v2's (one aggregate ``all`` over them, then each; ``tools/heldout.py``).
    ``pair_seeds``: X's i-th seed was trained from Y's i-th (``scores_v2.paired``); the per-seed column
    then sets each X seed against its own Y seed."""
    if pair_seeds and len(x) != len(y):
        raise ValueError(f"--pair-seeds needs as many X policies as Y policies, got {len(x)} and {len(y)}")
    known = {r["policy"] for r in episodes}
    missing = [p for p in (*x, *y) if p not in known]
    if missing:
        raise ValueError(f"policies {missing} are not in the episodes; there: {sorted(known)}")
    if families is None:
        fams = [f for f in SUITES["v2"].families if f.group is not None]
        rows = [(name, members) for name, members in bv.family_groups(fams).items() if members]
        rows += [(f.name, [f.name]) for f in fams]
    else:
        there = {r["family"] for r in episodes}
        absent = [f for f in families if f not in there]
        if absent:
            raise ValueError(f"families {absent} are not in the episodes; there: {sorted(there)}")
        rows = [("all", list(families)), *((f, [f]) for f in families)]
    lines = ["| families | X IQM | Y IQM | X − Y (paired) | P(X > Y) | lowest X seed (name) | X seeds below Y (paired CI < 0) |",
             "|---|---|---|---|---|---|---|"]
    for name, members in rows:
        tx, ty = sv.score_tensors(episodes, x, members), sv.score_tensors(episodes, y, members)
        pair = sv.common_episodes(tx, ty, episodes, x, y, members)
        if pair is None:
            continue
        ix, iy = sv.interval(pair[0], reps), sv.interval(pair[1], reps)
        p = sv.paired(*pair, reps=reps, pair_seeds=pair_seeds)
        one = [[t[k:k + 1] for t in pair[0]] for k in range(len(x))]  # each X seed on its own
        low = min((sv.iqm(np.concatenate([t.ravel() for t in o])), m) for o, m in zip(one, x))
        # a seed is below Y where its paired difference's whole CI is below 0 (the same episodes for both)
        own = [[t[k:k + 1] for t in pair[1]] for k in range(len(y))] if pair_seeds else [pair[1]] * len(x)
        below = [m for o, w, m in zip(one, own, x) if sv.paired(o, w, reps=reps)["iqm_difference"][2] < 0]
        lines.append(f"| {name} | {_ci(ix)} | {_ci(iy)} | {_ci(p['iqm_difference'])} | {_ci(p['poi'], 2)} | "
                     f"{low[0]:.3f} ({low[1]}) | {', '.join(below) or '–'} |")
    return lines


def student_of(name: str) -> Path | None:
    """The directory of the distilled student that policy ``name`` starts from (its residual's base
    ``student:<agent>``), or its own if it is a student; None for a policy that is neither or does not load
    (a baseline, a name only the CSV holds)."""
    import yaml

    import agents
    from agents.residual import run_student
    try:
        return agents.student_directory(name).resolve()
    except ValueError:
        pass
    try:
        directory = run_student(yaml.safe_load((agents.load(name).directory / "config.yaml").read_text()) or {})
    except (ValueError, OSError):
        return None
    return None if directory is None else directory.resolve()


def pairing_mismatches(x: list[str], y: list[str]) -> list[str]:
    """``--pair-seeds``' pairs whose two policies start from different students (both known), one line each: the
    pairing is by the order given, so a reordered list pairs a seed with another seed's student."""
    out = []
    for a, b in zip(x, y):
        sa, sb = student_of(a), student_of(b)
        if sa is not None and sb is not None and sa != sb:
            out.append(f"--pair-seeds pairs {a} (from the student {sa.name}) with {b} (from {sb.name})")
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("episodes", type=Path, nargs="+", help="suite v2 benchmark episodes.csv files (joined)")
    ap.add_argument("--x", nargs="+", required=True, help="policy names of group X (its training seeds)")
    ap.add_argument("--y", nargs="+", required=True, help="policy names of group Y")
    ap.add_argument("--reps", type=int, default=sv.BOOTSTRAP_REPS, help="bootstrap resamples")
    ap.add_argument("--pair-seeds", action="store_true", help="X's i-th policy was trained from Y's i-th (a PPO "
                    "seed from that seed's student): resample seed rows together, each X seed against its own Y seed")
    ap.add_argument("--families", nargs="*", default=None, help="the episodes' families instead of suite v2's "
                    "(e.g. tools.heldout's cases; none given: every family in the episodes)")
    args = ap.parse_args(argv)
    episodes = read_episodes(*args.episodes)
    families = args.families
    if families is not None and not families:
        families = list(dict.fromkeys(r["family"] for r in episodes))
    for line in pairing_mismatches(args.x, args.y) if args.pair_seeds else []:
        print(f"warning: {line}", file=sys.stderr)
    print(f"X = {', '.join(args.x)}; Y = {', '.join(args.y)}; {' '.join(map(str, args.episodes))}\n")
    print("\n".join(compare(episodes, args.x, args.y, args.reps, families, args.pair_seeds)))


if __name__ == "__main__":
    main()
