"""The benchmark's reference: a privileged optimiser warm-started from the oracle, with its convergence.

    python -m agents.reference                          # every family of suite v1, its benchmark seeds
    python -m agents.reference --suite v2 --resume      # suite v2 (frozen, one file per family), what is missing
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
from loco_env.suite import SUITE_ENV_ID, SUITES, family, suite_spec
from loco_env.versions import add_env_id_argument, version_kwargs

REFERENCE_DIR = Path(__file__).with_name("references")
PLANNER_RUNS = ("planner", "planner_2x", "planner_2iter", "planner_2horizon")  # returns stored per episode
COLUMNS = ("env_id", "family", "scenario", "seed", "seconds", "oracle", *PLANNER_RUNS,
           "samples", "iterations", "horizon", "wall_s")
DEFAULT_EPISODES = 8  # the benchmark's default episodes per family (suite v1)
SUITE_V2_EPISODES = 32  # suite v2: benchmark episodes per family with a frozen reference (issue 40: >= 32)
CONVERGENCE_EPISODES = 2  # episodes per family where the planner also runs at 2× samples (iterations, horizon)
HORIZON = 20  # control periods: the planner's default horizon (baselines.planner), doubled by the check


def reference_path(env_id: str = SUITE_ENV_ID, suite: str | None = None) -> Path:
    """Where the stored reference lives: suite v1's one file per env id, suite v2's folder (one file a family)."""
    if suite is not None and suite != "v1":
        return REFERENCE_DIR / f"suite_{suite}"
    return REFERENCE_DIR / f"{env_id}.csv"


def _read_rows(path: Path) -> list[dict]:
    files = sorted(path.glob("*.csv")) if path.is_dir() else [path] if path.exists() else []
    rows = []
    for f in files:
        with f.open() as fh:
            rows += list(csv.DictReader(fh))
    return rows


def best_known(row: dict) -> float:
    """The best known return of a stored episode: the maximum over the oracle and every planner run."""
    vals = [row[k] for k in ("oracle", *PLANNER_RUNS) if k in row and np.isfinite(row[k])]
    return float(max(vals))


def load_reference(path: Path | str | None = None, env_id: str = SUITE_ENV_ID) -> dict[tuple[str, str, int, float], dict]:
    """Stored reference rows (a CSV file or a suite's folder of them) by (family, scenario, seed,
    seconds); empty when there is none.  Each row holds the returns (NaN where not run) and ``best``."""
    path = Path(path) if path is not None else reference_path(env_id)
    out = {}
    for r in _read_rows(path):
        if r["env_id"] != env_id:
            continue
        row = {k: float(r[k]) if r.get(k, "") != "" else float("nan") for k in ("oracle", *PLANNER_RUNS, "wall_s")}
        row["best"] = best_known(row)
        out[(r["family"], r["scenario"], int(r["seed"]), float(r["seconds"]))] = row
    return out


def oracle_returns(scenario: str, seeds: list[int], seconds: float, env_kwargs: dict,
                   record: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """The oracle's rollout on ``seeds`` (``rollout``'s record; ``reward`` (steps, 1, episodes))."""
    import baselines
    return rollout([lambda env: baselines.make("oracle", env)], seeds, steps_for(seconds, env_kwargs),
                   options={"scenario": scenario}, env_kwargs=env_kwargs, record=record)


def oracle_check(rows: list[dict], env_id: str, suite: str = "v1") -> str:
    """Markdown table: per family, the stored oracle returns against a rerun of today's oracle on the
    same episodes (mean and largest change of the mean reward per step)."""
    lines = ["| family | episodes | stored oracle | today's oracle | mean change | largest change |",
             "|---|---|---|---|---|---|"]
    for name in dict.fromkeys(r["family"] for r in rows):
        fam = family(name, suite)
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
                    iterations: int, prior: np.ndarray, horizon: int = HORIZON) -> np.ndarray:
    """Mean reward per step of the planner warm-started from ``prior`` (episodes, steps, 6)."""
    import baselines
    rec = rollout([lambda env: baselines.make("planner", env, samples=samples, iterations=iterations, prior=prior,
                                              horizon=horizon)],
                  seeds, steps_for(seconds, env_kwargs), options={"scenario": scenario}, env_kwargs=env_kwargs)
    return rec["reward"][:, 0].mean(axis=0)


def family_reference(name: str, episodes: int, env_id: str, samples: int, iterations: int,
                     convergence_episodes: int, suite: str = "v1") -> list[dict]:
    """Reference rows of the first ``episodes`` benchmark episodes of family ``name`` of ``suite``
    (suite v1: the 2×-samples check; later suites also 2× iterations and 2× horizon)."""
    fam = family(name, suite)
    kw = fam.env_kwargs({**version_kwargs(env_id), "privileged": True})
    rows = []
    checked = {s for _, s in fam.episodes("benchmark", convergence_episodes)}
    variants = {"planner_2x": (2 * samples, iterations, HORIZON)}
    if suite != "v1":
        variants.update(planner_2iter=(samples, 2 * iterations, HORIZON), planner_2horizon=(samples, iterations,
                                                                                            2 * HORIZON))
    for scenario, seeds in fam.by_scenario("benchmark", episodes):
        t0 = time.perf_counter()
        rec = oracle_returns(scenario, seeds, fam.seconds, kw, record=(ACTION,))
        oracle = rec["reward"][:, 0].mean(axis=0)
        prior = np.moveaxis(rec[ACTION][:, 0], 0, 1)  # (episodes, steps, 6)
        runs = {"planner": planner_returns(scenario, seeds, fam.seconds, kw, samples, iterations, prior)}
        wall = (time.perf_counter() - t0) / len(seeds)  # oracle + planner at 1×, per episode
        check = [e for e, seed in enumerate(seeds) if seed in checked]
        for col, (n_s, n_it, hor) in variants.items():
            runs[col] = np.full(len(seeds), np.nan)
            if check:
                runs[col][check] = planner_returns(scenario, [seeds[e] for e in check], fam.seconds, kw, n_s, n_it,
                                                   prior[check], horizon=hor)
        for e, seed in enumerate(seeds):
            row = {"env_id": env_id, "family": name, "scenario": scenario, "seed": seed, "seconds": fam.seconds,
                   "oracle": f"{oracle[e]:.6f}", "samples": samples, "iterations": iterations, "horizon": HORIZON,
                   "wall_s": f"{wall:.1f}"}
            row.update({c: f"{v[e]:.6f}" if np.isfinite(v[e]) else "" for c, v in runs.items()})
            rows.append(row)
    return rows


def convergence(rows: list[dict], column: str = "planner_2x") -> dict[str, tuple[float, int]]:
    """Per family, (mean(column) − mean(planner)) / |mean(column)| over its episodes with both and
    their count: what the doubled budget (``column`` of ``PLANNER_RUNS``) gained (negative: lost)."""
    out = {}
    for name in dict.fromkeys(r["family"] for r in rows):
        both = [r for r in rows if r["family"] == name and r.get(column) not in ("", None)]
        if not both:
            continue
        one = np.mean([float(r["planner"]) for r in both])
        two = np.mean([float(r[column]) for r in both])
        out[name] = (float((two - one) / max(abs(two), 1e-12)), len(both))
    return out


CONVERGENCE_BAR = 0.005  # relative change of the planner's return with a doubled budget: converged below it


def needed_setting(rows: list[dict], name: str) -> str:
    """Which budget family ``name`` needed: the 1× planner when no doubling gained more than
    ``CONVERGENCE_BAR``, else the doublings that did (their returns count in the best known value)."""
    gains = [c for c in PLANNER_RUNS[1:] if (g := convergence(rows, c).get(name)) and g[0] > CONVERGENCE_BAR]
    return "1×" if not gains else ", ".join(gains)


def summary(rows: list[dict]) -> str:
    """Per family: episodes, mean oracle, planner and best known returns, the planner's gain, on how
    many episodes it beat the oracle, what each doubling of the budget changed (``convergence``), the
    setting the family needed and the summed wall time (a markdown table)."""
    checks = [c for c in PLANNER_RUNS[1:] if any(r.get(c) not in ("", None) for r in rows)]
    lines = ["| family | episodes | oracle | planner | best known | planner gain | planner > oracle | "
             + " | ".join(f"{c} vs 1×" for c in checks) + " | needed | wall (min) |",
             "|---|---|---|---|---|---|---|" + "---|" * len(checks) + "---|---|"]
    for name in dict.fromkeys(r["family"] for r in rows):
        sel = [r for r in rows if r["family"] == name]
        o = np.array([float(r["oracle"]) for r in sel])
        p = np.array([float(r["planner"]) for r in sel])
        best = np.mean([best_known({k: float(r[k]) if r.get(k, "") != "" else float("nan")
                                    for k in ("oracle", *PLANNER_RUNS)}) for r in sel])
        cells = []
        for c in checks:
            g = convergence(rows, c).get(name)
            cells.append(f"{100 * g[0]:+.3f} % ({g[1]} ep.)" if g else "–")
        lines.append(f"| {name} | {len(sel)} | {o.mean():.4f} | {p.mean():.4f} | {best:.4f} | "
                     f"{100 * (p.mean() - o.mean()) / abs(o.mean()):+.2f} % | {int((p > o).sum())}/{len(sel)} | "
                     + " | ".join(cells) + f" | {needed_setting(rows, name)} | "
                     f"{sum(float(r['wall_s']) for r in sel) / 60:.1f} |")
    return "\n".join(lines)


def _write(path: Path, rows: list[dict], order: dict[str, int]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS, extrasaction="ignore")
        w.writeheader()
        w.writerows(sorted(rows, key=lambda r: (r["env_id"], order[r["family"]], int(r["seed"]))))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_env_id_argument(ap)
    ap.add_argument("--suite", choices=sorted(SUITES), default="v1",
                    help="v1: one CSV per env id (default); v2: the frozen reference on its env (LocoTraction-v4), "
                         "one CSV per family under agents/references/suite_v2/")
    ap.add_argument("--families", nargs="+", default=None, help="families of the suite (default all)")
    ap.add_argument("--episodes", type=int, default=None,
                    help=f"benchmark episodes per family (default {DEFAULT_EPISODES}; suite v2 {SUITE_V2_EPISODES})")
    ap.add_argument("--samples", type=int, default=24, help="planner samples per iteration (the 2× run doubles it)")
    ap.add_argument("--iterations", type=int, default=3, help="planner cross-entropy iterations")
    ap.add_argument("--convergence-episodes", type=int, default=CONVERGENCE_EPISODES,
                    help="episodes per family on which the planner also runs at twice the samples "
                         "(suite v2: also twice the iterations, twice the horizon)")
    ap.add_argument("--output", type=Path, default=None, help="CSV (default agents/references/<env id>.csv; "
                    "suite v2: its folder); rows of the families run replace the stored rows of the same families")
    ap.add_argument("--resume", action="store_true", help="suite v2: run only the families whose file is missing or "
                    "holds fewer than --episodes episodes")
    ap.add_argument("--summary", action="store_true", help="print the stored file's per-family summary and exit")
    ap.add_argument("--oracle-check", action="store_true", help="rerun the oracle alone on the stored episodes "
                    "of --families and print how far its returns moved, then exit")
    args = ap.parse_args(argv)
    spec = suite_spec(args.suite)
    env_id = args.env_id if args.suite == "v1" else spec.env_id
    names = args.families or list(spec.names)
    for n in names:
        family(n, args.suite)  # an unknown family raises, naming the valid ones
    episodes = args.episodes or (DEFAULT_EPISODES if args.suite == "v1" else SUITE_V2_EPISODES)
    out = args.output or reference_path(env_id, args.suite)
    if args.summary or args.oracle_check:
        stored = [r for r in _read_rows(out) if r["env_id"] == env_id]
        print(oracle_check([r for r in stored if r["family"] in names], env_id, args.suite) if args.oracle_check
              else summary(stored))
        return
    per_family = out.suffix != ".csv"  # a folder: one file a family
    order = {n: i for i, n in enumerate(spec.names)}
    if per_family and args.resume:
        names = [n for n in names if len(_read_rows(out / f"{n}.csv")) < episodes]
        print(f"to run: {names or 'nothing'}")
    kept = [] if per_family else [r for r in _read_rows(out) if not (r["family"] in names and r["env_id"] == env_id)]
    rows: list[dict] = []
    t0 = time.perf_counter()
    for name in tqdm(names, desc="reference", unit="family"):
        new = family_reference(name, episodes, env_id, args.samples, args.iterations, args.convergence_episodes,
                               args.suite)
        rows += new
        # after every family: an interrupted run keeps what it did
        _write(out / f"{name}.csv", new, order) if per_family else _write(out, kept + rows, order)
    print(summary(rows))
    print(f"wrote {out} ({len(rows)} episodes, {time.perf_counter() - t0:.0f} s, {platform.machine()}, "
          f"{platform.processor() or 'cpu'})")


if __name__ == "__main__":
    main()
