"""The benchmark's reference: a privileged optimiser warm-started from the oracle, with its convergence.

    python -m agents.reference                          # every family of suite v1, its benchmark seeds
    python -m agents.reference --families crawling --episodes 4 --output runs/reference.csv
    python -m agents.reference --summary                # per-family summary of the stored file
    python -m agents.reference --oracle-check           # rerun the oracle alone: how far its stored returns moved

Per family and benchmark episode (``loco_env.suite.FAMILIES``, the benchmark's seeds and length):

1. the ``oracle`` runs and its actions are recorded;
2. the ``planner`` (``baselines/planner.py``: cross-entropy search on simulator copies) runs with
   the oracle's actions as its prior — it plans an offset on them, replaying them where no
   sampled change earns more — at the budget ``--samples`` × ``--iterations``;
3. on the first ``--convergence-episodes`` episodes of the family, the planner runs again at twice
   the samples (double the compute): the convergence check.

Each row of the output CSV (default ``agents/references/<env id>.csv``, which the benchmark
reads) holds the three returns (mean reward per step), the budgets and the wall time.  The
benchmark's reference for an episode is the best known value: the maximum over these stored
returns and every policy it runs on the episode (``agents.benchmark``).  The convergence of a
family is |mean(2×) − mean(1×)| / |mean(2×)| over its episodes with both; the bar is 0.5 %.  The
2× run costs twice the 1× one, so it covers a subset (``--convergence-episodes``, default 2).
"""
from __future__ import annotations

import argparse
import csv
import platform
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from loco_env.rollout import ACTION, rollout, steps_for
from loco_env.suite import FAMILIES, FAMILY_NAMES, SUITE_ENV_ID, family
from loco_env.versions import add_env_id_argument, version_kwargs

REFERENCE_DIR = Path(__file__).with_name("references")
COLUMNS = ("env_id", "family", "scenario", "seed", "seconds", "oracle", "planner", "planner_2x",
           "samples", "iterations", "wall_s")
DEFAULT_EPISODES = 8  # the benchmark's default episodes per family
CONVERGENCE_EPISODES = 2  # episodes per family where the planner also runs at 2× samples


def reference_path(env_id: str = SUITE_ENV_ID) -> Path:
    """Where the stored reference of ``env_id`` lives."""
    return REFERENCE_DIR / f"{env_id}.csv"


def load_reference(path: Path | str | None = None, env_id: str = SUITE_ENV_ID) -> dict[tuple[str, str, int, float], dict]:
    """Stored reference rows by (family, scenario, seed, seconds); empty when there is none."""
    path = Path(path) if path is not None else reference_path(env_id)
    if not path.exists():
        return {}
    with path.open() as fh:
        rows = [r for r in csv.DictReader(fh) if r["env_id"] == env_id]
    return {(r["family"], r["scenario"], int(r["seed"]), float(r["seconds"])):
            {k: float(r[k]) if r[k] != "" else float("nan") for k in ("oracle", "planner", "planner_2x", "wall_s")}
            for r in rows}


def oracle_returns(scenario: str, seeds: list[int], seconds: float, env_kwargs: dict,
                   record: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """The oracle's rollout on ``seeds`` (``rollout``'s record; ``reward`` (steps, 1, episodes))."""
    import baselines
    return rollout([lambda env: baselines.make("oracle", env)], seeds, steps_for(seconds, env_kwargs),
                   options={"scenario": scenario}, env_kwargs=env_kwargs, record=record)


def oracle_check(rows: list[dict], env_id: str) -> str:
    """Markdown table: per family, the stored oracle returns against a rerun of today's oracle on the
    same episodes (mean and largest change of the mean reward per step)."""
    lines = ["| family | episodes | stored oracle | today's oracle | mean change | largest change |",
             "|---|---|---|---|---|---|"]
    for name in dict.fromkeys(r["family"] for r in rows):
        fam = family(name)
        kw = fam.env_kwargs({**version_kwargs(env_id), "privileged": True})
        mine = [r for r in rows if r["family"] == name]
        stored, now = [], []
        for scenario in dict.fromkeys(r["scenario"] for r in mine):
            sel = [r for r in mine if r["scenario"] == scenario]
            rec = oracle_returns(scenario, [int(r["seed"]) for r in sel], float(sel[0]["seconds"]), kw)
            stored += [float(r["oracle"]) for r in sel]
            now += list(rec["reward"][:, 0].mean(axis=0))
        d = np.array(now) - np.array(stored)
        lines.append(f"| {name} | {len(d)} | {np.mean(stored):.6f} | {np.mean(now):.6f} | {d.mean():+.6f} "
                     f"| {d[np.argmax(np.abs(d))]:+.6f} |")
    return "\n".join(lines)


def planner_returns(scenario: str, seeds: list[int], seconds: float, env_kwargs: dict, samples: int,
                    iterations: int, prior: np.ndarray) -> np.ndarray:
    """Mean reward per step of the planner warm-started from ``prior`` (episodes, steps, 6)."""
    import baselines
    rec = rollout([lambda env: baselines.make("planner", env, samples=samples, iterations=iterations, prior=prior)],
                  seeds, steps_for(seconds, env_kwargs), options={"scenario": scenario}, env_kwargs=env_kwargs)
    return rec["reward"][:, 0].mean(axis=0)


def family_reference(name: str, episodes: int, env_id: str, samples: int, iterations: int,
                     convergence_episodes: int) -> list[dict]:
    """Reference rows of the first ``episodes`` benchmark episodes of family ``name``."""
    fam = family(name)
    kw = fam.env_kwargs({**version_kwargs(env_id), "privileged": True})
    rows = []
    checked = {s for _, s in fam.episodes("benchmark", convergence_episodes)}
    for scenario, seeds in fam.by_scenario("benchmark", episodes):
        t0 = time.perf_counter()
        rec = oracle_returns(scenario, seeds, fam.seconds, kw, record=(ACTION,))
        oracle = rec["reward"][:, 0].mean(axis=0)
        prior = np.moveaxis(rec[ACTION][:, 0], 0, 1)  # (episodes, steps, 6)
        plan1 = planner_returns(scenario, seeds, fam.seconds, kw, samples, iterations, prior)
        wall = (time.perf_counter() - t0) / len(seeds)  # oracle + planner at 1×, per episode
        check = [e for e, seed in enumerate(seeds) if seed in checked]
        plan2 = np.full(len(seeds), np.nan)
        if check:
            plan2[check] = planner_returns(scenario, [seeds[e] for e in check], fam.seconds, kw, 2 * samples,
                                           iterations, prior[check])
        for e, seed in enumerate(seeds):
            rows.append({"env_id": env_id, "family": name, "scenario": scenario, "seed": seed,
                         "seconds": fam.seconds, "oracle": f"{oracle[e]:.6f}", "planner": f"{plan1[e]:.6f}",
                         "planner_2x": f"{plan2[e]:.6f}" if np.isfinite(plan2[e]) else "",
                         "samples": samples, "iterations": iterations,
                         "wall_s": f"{wall:.1f}"})
    return rows


def convergence(rows: list[dict]) -> dict[str, float]:
    """Per family, |mean(planner_2x) − mean(planner)| / |mean(planner_2x)| over its episodes with both."""
    out = {}
    for name in dict.fromkeys(r["family"] for r in rows):
        both = [r for r in rows if r["family"] == name and r["planner_2x"] not in ("", None)]
        if not both:
            continue
        one = np.mean([float(r["planner"]) for r in both])
        two = np.mean([float(r["planner_2x"]) for r in both])
        out[name] = float(abs(two - one) / max(abs(two), 1e-12))
    return out


def summary(rows: list[dict]) -> str:
    """Per family: episodes, mean oracle and planner returns, the planner's gain, on how many episodes
    it beat the oracle, the 2×-vs-1× change (``convergence``) and the summed wall time (a markdown table)."""
    conv = convergence(rows)
    lines = ["| family | episodes | oracle | planner | planner gain | planner > oracle | 2× vs 1× | wall (min) |",
             "|---|---|---|---|---|---|---|---|"]
    for name in dict.fromkeys(r["family"] for r in rows):
        sel = [r for r in rows if r["family"] == name]
        o = np.array([float(r["oracle"]) for r in sel])
        p = np.array([float(r["planner"]) for r in sel])
        n2 = sum(r["planner_2x"] not in ("", None) for r in sel)
        c = f"{100 * conv[name]:.3f} % ({n2} ep.)" if name in conv else "–"
        lines.append(f"| {name} | {len(sel)} | {o.mean():.4f} | {p.mean():.4f} | "
                     f"{100 * (p.mean() - o.mean()) / abs(o.mean()):+.2f} % | {int((p > o).sum())}/{len(sel)} | {c} | "
                     f"{sum(float(r['wall_s']) for r in sel) / 60:.1f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_env_id_argument(ap)
    ap.add_argument("--families", nargs="+", choices=FAMILY_NAMES, default=list(FAMILY_NAMES))
    ap.add_argument("--episodes", type=int, default=DEFAULT_EPISODES, help="benchmark episodes per family")
    ap.add_argument("--samples", type=int, default=24, help="planner samples per iteration (the 2× run doubles it)")
    ap.add_argument("--iterations", type=int, default=3, help="planner cross-entropy iterations")
    ap.add_argument("--convergence-episodes", type=int, default=CONVERGENCE_EPISODES,
                    help="episodes per family on which the planner also runs at twice the samples")
    ap.add_argument("--output", type=Path, default=None, help="CSV (default agents/references/<env id>.csv); "
                    "rows of the families run replace the file's rows of the same families")
    ap.add_argument("--summary", action="store_true", help="print the stored file's per-family summary and exit")
    ap.add_argument("--oracle-check", action="store_true", help="rerun the oracle alone on the stored episodes "
                    "of --families and print how far its returns moved, then exit")
    args = ap.parse_args(argv)
    out = args.output or reference_path(args.env_id)
    if args.summary or args.oracle_check:
        with out.open() as fh:
            stored = [r for r in csv.DictReader(fh) if r["env_id"] == args.env_id]
        print(oracle_check([r for r in stored if r["family"] in args.families], args.env_id) if args.oracle_check
              else summary(stored))
        return
    kept: list[dict] = []
    if out.exists():
        with out.open() as fh:
            kept = [r for r in csv.DictReader(fh) if not (r["family"] in args.families and r["env_id"] == args.env_id)]
    rows: list[dict] = []
    t0 = time.perf_counter()
    for name in tqdm(args.families, desc="reference", unit="family"):
        rows += family_reference(name, args.episodes, args.env_id, args.samples, args.iterations,
                                 args.convergence_episodes)
        out.parent.mkdir(parents=True, exist_ok=True)
        order = {n: i for i, n in enumerate(f.name for f in FAMILIES)}
        with out.open("w", newline="") as fh:  # after every family: an interrupted run keeps what it did
            w = csv.DictWriter(fh, fieldnames=COLUMNS)
            w.writeheader()
            w.writerows(sorted(kept + rows, key=lambda r: (r["env_id"], order[r["family"]], int(r["seed"]))))
    print(summary(rows))
    print(f"wrote {out} ({len(rows)} episodes, {time.perf_counter() - t0:.0f} s, {platform.machine()}, "
          f"{platform.processor() or 'cpu'})")


if __name__ == "__main__":
    main()
