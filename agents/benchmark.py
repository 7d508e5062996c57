"""Benchmark: agents against the baselines on a fixed scenario suite.

    python -m agents.benchmark                       # suite v2 on LocoTraction-v4, 8 episodes a family -> runs/benchmark/
    python -m agents.benchmark --episodes 32 --noise-draws 3 --output docs/benchmark_v2   # the published tables (docs/suite_v2.md: in parallel)
    python -m agents.benchmark --family part_throttle long_grade # two families
    python -m agents.benchmark --quick               # CI size: 5 s, 1 episode per family
    python -m agents.benchmark --suite v1            # suite v1 on LocoTraction-v1 (docs/benchmark/)
    python -m agents.benchmark --suite v0            # the earlier suite: thesis scenarios + random ones
    python -m agents.benchmark --agents ppo runs/ppo --baselines pi_creep wear_pi oracle

**Suite v2** (the default, on LocoTraction-v4; docs/suite_v2.md, ``agents/benchmark_v2.py``): the
families of ``loco_env.suite.FAMILIES_V2``, scored against the frozen reference of
``agents/references/suite_v2/`` (32 episodes a family; the main job runs the first ``--episodes``, 8),
two-level bootstrap CIs, paired comparisons, the engineer's figures.  Its default agents are the shipped ones that
nothing supersedes (``agents.current()``: the students retrained on v4 replace the suite v1 ones); suites v0 and v1
run every shipped agent, as their published tables did.

**Suite v1** (``--suite v1``, on LocoTraction-v1; docs/suite.md): the families of
``loco_env.suite.FAMILIES``, ``--episodes`` (8) episodes each from the family's benchmark seeds,
each family with its own env arguments and length; baselines with their parameters tuned on the
suite's tuning seeds; normalized scores against ``pi_creep_thesis`` and the best known return (the
stored reference of ``agents/reference.py`` and every policy run), aggregated with rliable
(``agents/scores.py``), and the headroom table (``agents/family_benchmark.py``).

**Suite v0** (``--suite v0``, the default on LocoTraction-v0): the five thesis scenarios,
``--episodes`` (4) episodes each (seeds 200 000 + k: the friction is the thesis', the sensor noise
differs), and ``--random`` randomised scenarios (seeds 201 000 + k, never used by training or by the
evaluation during training, see ``loco_env/suite.py``).

Every policy meets the same episodes: one batched env per scenario holds policies × episodes
copies, reset with the same seeds for every policy.  The env is ``--env-id`` (default the suite's version:
suite v2 LocoTraction-v4, v1 LocoTraction-v1, v0 LocoTraction-v0) with ``privileged=True`` so that the oracle can run; agents
read their own observation columns by name and baselines decode theirs, so nobody else sees the
privileged entries.

Outputs (``--output``, default the git-ignored ``runs/benchmark/``, so the main job leaves the
tree clean; the published copy in ``docs/benchmark/`` changes only when asked): ``benchmark.md`` (tables), ``episodes.csv`` (one row per policy,
scenario and episode), ``summary.csv`` (mean and standard deviation over episodes),
``pareto.png`` (mean tractive force against mass loss, one point per policy and scenario
panel) and ``history_<scenario or family>.png`` (axle-1 creep, force and P/A against time, total
force against speed, first episode, every policy — as thesis Fig. 58–63); suite v1 adds
``scores.csv``, ``headroom.csv`` and ``scores.png`` (IQM with CIs, performance profiles).  Agents
trained with the same config except the seed also get a "NAME (k seeds)" row whose spread is the
standard deviation over training seeds (suite v1: their runs are pooled in the scores).

The job reports its own throughput at the end (printed, and ``timing.json`` beside the tables, which
hold no timings): env steps (control periods × copies), wall time, env steps per second, and per
policy the mean ms per control period in its ``predict`` and its share of the batched ``env.step``;
the progress bar shows the env steps per second so far.  Agents infer on one torch thread
(``agents.INFERENCE_TORCH_THREADS``; ``--torch-threads N`` for another count).

**Noise floor** (suite v1, issue 43, docs/noise.md; off by default, the default run is unchanged):
``--noise-draws K`` reruns the same episodes K times with the physics state's last bits perturbed
after every reset (relative ``--noise-scale``, default 1e-12; ``agents/noise.py``), writes
``noise.csv`` (every table entry: value, spread = max − min over the K + 1 runs, robust scale) and
``noise.md``, prints the floor per column, and rounds ``benchmark.md``'s figures to the digits above
their spread; ``--noise-floor PATH`` rounds them to an earlier run's ``noise.csv`` instead.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from loco_env.params import DRIVE_KINDS, PARAMETER_SETS
from loco_env.rollout import steps_for
from loco_env.scenarios import THESIS_CASES
from loco_env.suite import BENCHMARK_SEED, EVAL_SEED, FAMILY_NAMES, RANDOM, SUITES, suite
from loco_env.task import DEFAULTS
from loco_env.versions import FIRST, add_env_id_argument, version_kwargs

# the building blocks both suites share (build_policy and parse_baseline_spec stay importable from here)
from .noise import DEFAULT_SCALE as NOISE_SCALE
from .reference import SUITE_V2_EPISODES
from .benchmark_core import (GRINDING_REFERENCE, METRICS, PD_THRESHOLD, SuiteResult, add_grinding_columns,  # noqa: F401
                             build_policy, parse_baseline_spec, rate_note, run_scenario, summarise, throughput,
                             throughput_lines, write_csv, write_timing)

# git-ignored (runs/): the main job leaves the tree clean; --output docs/benchmark publishes
DEFAULT_OUTPUT, QUICK_OUTPUT = "runs/benchmark", "runs/benchmark_quick"


def run_suite(policies: list[str], pairs: list[tuple[str, list[int]]], seconds: float,
              env_kwargs: dict | None = None, progress: bool = True) -> SuiteResult:
    """Run every policy on every (scenario, seeds) pair; utilisation against ``oracle``."""
    res = SuiteResult()
    t0 = time.perf_counter()
    n_steps = steps_for(seconds, env_kwargs)
    with tqdm(total=n_steps * len(pairs), desc="benchmark", unit="step", disable=not progress) as bar:
        for scenario, seeds in pairs:
            bar.set_postfix_str(scenario + rate_note(res, t0))
            metrics, hist = run_scenario(policies, scenario, seeds, seconds, env_kwargs, bar, timing=res.timing)
            res.histories[scenario] = hist
            ref = metrics.get("oracle", {}).get("mean_force_kN")
            for pol in policies:
                m = metrics[pol]
                m["utilisation"] = m["mean_force_kN"] / ref if ref is not None else np.full(len(seeds), np.nan)
                for e, s in enumerate(seeds):
                    res.episodes.append({"policy": pol, "scenario": scenario, "seed": s,
                                         **{k: float(m[k][e]) for k in METRICS}})
    res.wall_s = time.perf_counter() - t0
    return res


def _run_config(directory: Path) -> tuple[dict[str, Any], Any]:
    """(a run's resolved config less its seed and machine path, its seed) from ``directory/config.yaml``."""
    import yaml
    cfg = yaml.safe_load((directory / "config.yaml").read_text())
    cfg.pop("hyperparams_file", None)
    return cfg, cfg.pop("seed", None)


def _key(cfg: dict[str, Any]) -> str:
    """A config's grouping key: the same for equal configs whatever their keys' order, at every level."""
    return json.dumps(cfg, sort_keys=True, default=repr)


def _own_student_key(cfg: dict[str, Any], seed: Any) -> str | None:
    """The grouping key of a residual on a student trained with the run's own seed (``student_per_seed``): the
    base replaced by the student's own config less its seed, so seeds each from their own student of one config
    group together; None for any other run (no student base, or a student of another seed)."""
    from agents.residual import run_student
    try:
        directory = run_student(cfg)
        if directory is None:
            return None
        student, student_seed = _run_config(directory)
    except (ValueError, OSError):
        return None
    if student_seed != seed:
        return None
    return _key({**cfg, "residual": {**cfg["residual"], "base": ["own student", student]}})


def seed_groups(specs: list[str]) -> dict[str, list[str]]:
    """Agents trained with the same resolved config except the seed: {group name: members} (groups of two or more
    distinct seeds; the name is the first member's plus the seed count).  A residual on a student
    (``base: "student:<agent>"``) groups in both designs: one student for every seed (the same base), and each
    seed from the student trained with that seed (``student_per_seed``: the students' configs equal but for the
    seed, read from their config.yaml).  A run whose student has its own seed (seed 0 of either) can join both;
    the second group's name then says "own students".  A group that would hold one seed twice (two runs of one
    config and seed) is not formed, with a warning."""
    import agents
    same: dict[str, list[tuple[str, Any]]] = {}
    own: dict[str, list[tuple[str, Any]]] = {}
    for spec in specs:
        try:
            cfg, seed = _run_config(agents.load(spec).directory)
        except (ValueError, OSError):
            continue
        same.setdefault(_key(cfg), []).append((spec, seed))
        if (key := _own_student_key(cfg, seed)) is not None:
            own.setdefault(key, []).append((spec, seed))
    groups: dict[str, list[str]] = {}
    for members in [*same.values(), *own.values()]:
        names, seeds = [m for m, _ in members], [s for _, s in members]
        if len(members) < 2 or names in groups.values():
            continue
        if len(set(seeds)) < len(seeds):
            warnings.warn(f"seed groups: {names} share a config and repeat a seed ({seeds}); not grouped")
            continue
        name = f"{names[0]} ({len(names)} seeds)"
        groups[name if name not in groups else f"{names[0]} ({len(names)} seeds, own students)"] = names
    return groups


def add_seed_rows(rows: list[dict[str, Any]], groups: dict[str, list[str]]) -> list[dict[str, Any]]:
    """Rows for each seed group and scenario: the mean over seeds of the per-seed means, with
    the standard deviation over seeds (not over episodes) as the spread."""
    out = list(rows)
    for name, members in groups.items():
        for sc in dict.fromkeys(r["scenario"] for r in rows):
            sel = [r for r in rows if r["scenario"] == sc and r["policy"] in members]
            if len(sel) < 2:
                continue
            row: dict[str, Any] = {"scenario": sc, "policy": name, "episodes": sum(r["episodes"] for r in sel)}
            for k in METRICS:
                v = np.array([r[k] for r in sel])
                row[k], row[k + "_std"] = float(v.mean()), float(v.std())
            out.append(row)
    order = {sc: i for i, sc in enumerate(dict.fromkeys(r["scenario"] for r in rows))}
    return sorted(out, key=lambda r: order[r["scenario"]])


def reward_matrix(rows: list[dict[str, Any]]) -> list[str]:
    """Mean reward per step: one row per policy, one column per scenario."""
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    lines = ["| policy | " + " | ".join(scenarios) + " |", "|---|" + "---|" * len(scenarios)]
    for pol in dict.fromkeys(r["policy"] for r in rows):
        cells = []
        for sc in scenarios:
            r = next((r for r in rows if r["policy"] == pol and r["scenario"] == sc), None)
            cells.append("–" if r is None else f"{r['mean_reward']:.3f}")
        lines.append(f"| {pol} | " + " | ".join(cells) + " |")
    return lines


UPPER_BOUND = "planner"  # baselines.planner: the "share of upper bound" column when it ran


def overall(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per policy over the suite: mean of the per-scenario mean rewards and utilisations,
    total mass loss per suite pass (sum over scenarios of the per-episode mean), and the rail
    grinding interval and regrinding cost relative to ``pi_creep`` from that mass loss (thesis
    Ch. VI, ``loco_env.physics.wear.grinding_interval_ratio``; NaN without a pi_creep row)."""
    out = []
    for pol in dict.fromkeys(r["policy"] for r in rows):
        sel = [r for r in rows if r["policy"] == pol]
        out.append({"policy": pol, "mean_reward": float(np.mean([r["mean_reward"] for r in sel])),
                    "utilisation": float(np.mean([r["utilisation"] for r in sel])),
                    "mass_loss_g": float(np.sum([r["mass_loss_g"] for r in sel])),
                    "slip_events": float(np.sum([r["slip_events"] for r in sel])),
                    "time_above_s": float(np.sum([r["time_above_s"] for r in sel]))})
    bound = next((r["mean_reward"] for r in out if r["policy"] == UPPER_BOUND), None)
    for r in out:  # share of the receding-horizon planner's reward (NaN without a planner row)
        r["share_of_bound"] = r["mean_reward"] / bound if bound else float("nan")
    add_grinding_columns(out)
    return sorted(out, key=lambda r: -r["mean_reward"])


def families(rows: list[dict[str, Any]]) -> dict[str, list[str]]:
    """Scenario families of the suite: the thesis scenarios and the random ones."""
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    out = {"thesis": [s for s in scenarios if s != RANDOM], "random": [s for s in scenarios if s == RANDOM]}
    return {k: v for k, v in out.items() if v}


def pareto_lines(rows: list[dict[str, Any]]) -> list[str]:
    """Per family, each policy's mean force and total mass loss relative to ``wear_pi`` and
    ``pi_creep`` (issue 13's Pareto goals: ≥ 1.05 × wear_pi's force at its mass loss, or
    pi_creep's force at ≤ 0.5 × its mass loss); empty without both reference rows."""
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    if not {"wear_pi", "pi_creep"} <= set(policies):
        return []
    lines = ["", "### Pareto against wear_pi and pi_creep, by scenario family", "",
             "Force: mean over the family's scenarios of the mean total force; mass loss: summed over its scenarios.",
             "", "| family | policy | force / wear_pi | mass loss / wear_pi | force / pi_creep | mass loss / pi_creep |",
             "|---|---|---|---|---|---|"]
    for fam, scs in families(rows).items():
        def agg(pol):
            sel = [r for r in rows if r["policy"] == pol and r["scenario"] in scs]
            return np.mean([r["mean_force_kN"] for r in sel]), np.sum([r["mass_loss_g"] for r in sel])
        fw, mw = agg("wear_pi")
        fp, mp = agg("pi_creep")
        for pol in policies:
            f, m = agg(pol)
            lines.append(f"| {fam} | {pol} | {f / fw:.3f} | {m / mw:.3f} | {f / fp:.3f} | {m / mp:.3f} |")
    return lines


def markdown(rows: list[dict[str, Any]], header: str) -> str:
    """The overall ranking, then one table per scenario (mean ± std over episodes)."""
    ranked = overall(rows)
    bound = any(r["policy"] == UPPER_BOUND for r in ranked)
    lines = [header, "", "### Over the suite (ranked by mean reward)", "",
             f"| policy | mean reward | {'share of ' + UPPER_BOUND + ' | ' if bound else ''}force / oracle | mass loss (g) "
             f"| slips | time P/A>{PD_THRESHOLD:g} (s) "
             f"| grinding interval vs {GRINDING_REFERENCE} | regrinding cost vs {GRINDING_REFERENCE} |",
             "|---|---|---|---|---|---|---|---|" + ("---|" if bound else "")]
    for r in ranked:
        share = f"{r['share_of_bound'] * 100:.1f} % | " if bound else ""
        lines.append(f"| {r['policy']} | {r['mean_reward']:.4f} | {share}{r['utilisation']:.3f} | {r['mass_loss_g']:.3f} "
                     f"| {r['slip_events']:.1f} | {r['time_above_s']:.2f} | {r['grinding_interval']:.2f}× "
                     f"| {r['regrinding_cost'] * 100:.0f} % |")
    lines += ["", "### Mean reward per step, by scenario", "", *reward_matrix(rows)]
    lines += pareto_lines(rows)
    for sc in dict.fromkeys(r["scenario"] for r in rows):
        sel = [r for r in rows if r["scenario"] == sc]
        lines += ["", f"### {sc} ({sel[0]['episodes']} episodes)", "",
                  "| policy | " + " | ".join(h for h, _ in METRICS.values()) + " |",
                  "|---|" + "---|" * len(METRICS)]
        for r in sel:
            cells = [f"{r[k]:{f}} ± {r[k + '_std']:{f}}" if r["episodes"] > 1 else f"{r[k]:{f}}"
                     for k, (_, f) in METRICS.items()]
            lines.append(f"| {r['policy']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def make_parser() -> argparse.ArgumentParser:
    """The benchmark's command line (``main``)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--agents", nargs="*", default=None, help="agents (shipped names or train.py dirs); default: shipped (suite v2: agents.current())")
    ap.add_argument("--baselines", nargs="*", default=None, help="baseline names, or NAME:KEY=VALUE,... with numeric parameters (e.g. "
                         "wear_pi:threshold=0.03,wear_threshold=25.5); default: all")
    ap.add_argument("--scenarios", nargs="*", default=None, help=f"subset of {[*THESIS_CASES, RANDOM]}")
    ap.add_argument("--suite", choices=("v0", "v1", "v2"), default=None,
                    help="v2 (the default, on LocoTraction-v4): frozen reference, two-level CIs, engineer figures "
                         "(agents/benchmark_v2.py); v1: the families of loco_env.suite.FAMILIES on LocoTraction-v1; "
                         "v0: the five thesis scenarios and random ones.  Without --env-id a suite runs on its own "
                         "version (v0 and v1: LocoTraction-v1); without --suite, the suite of --env-id's version")
    ap.add_argument("--family", nargs="+", default=None, choices=sorted({*FAMILY_NAMES, *SUITES["v2"].names}),
                    help="suite v1 / v2: run only these families")
    ap.add_argument("--reference", type=Path, default=None,
                    help="suite v1: stored reference CSV (default agents/references/<env id>.csv; agents.reference)")
    ap.add_argument("--bootstrap-reps", type=int, default=None, help="suite v1: bootstrap resamples of the CIs")
    ap.add_argument("--episodes", type=int, default=None,
                    help=f"episodes per family (suite v2, default {V2_EPISODES}, published {V2_PUBLISHED_EPISODES}; suite v1, default "
                         f"{V1_EPISODES}) or per thesis scenario (v0, default 4)")
    ap.add_argument("--random", type=int, default=16, help="randomised scenarios (one episode each)")
    ap.add_argument("--seconds", type=float, default=DEFAULTS.episode_duration, help="episode length, s")
    ap.add_argument("--quick", action="store_true", help="CI size: 5 s, 1 episode (per family, or per thesis "
                    "scenario with 2 random scenarios)")
    ap.add_argument("--eval-seeds", action="store_true",
                    help=f"draw the episodes from the evaluation seeds ({EVAL_SEED} + k) instead of the benchmark's "
                         f"({BENCHMARK_SEED} + k): for choosing between training variants without seeing the benchmark")
    ap.add_argument("--output", default=None, help="output directory (default runs/benchmark, quick: runs/benchmark_quick; "
                                                    "docs/benchmark_v2: the published suite v2 tables, docs/benchmark: suite v1's)")
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--torch-threads", type=int, default=None,
                    help="torch threads of the agents' inference (default agents.INFERENCE_TORCH_THREADS, 1: their "
                         "networks are tiny, more threads only contend with the env's)")
    add_env_id_argument(ap)
    ap.add_argument("--parameter-set", default=None, choices=sorted(PARAMETER_SETS),
                    help="locomotive parameter set instead of the version's (params.PARAMETER_SETS)")
    ap.add_argument("--drive", default=None, choices=DRIVE_KINDS,
                    help="traction drive model of the env (default: the env's, 'envelope'; docs/model.md §8)")
    ap.add_argument("--noise-draws", type=int, default=0,
                    help="suite v1 / v2: rerun the episodes K times with the initial state perturbed in its last bits, "
                         "write noise.csv and noise.md (the spread of every table entry) and round the tables to it "
                         "(default 0: off; docs/noise.md)")
    ap.add_argument("--noise-scale", type=float, default=NOISE_SCALE,
                    help=f"relative size of the perturbation of --noise-draws (default {NOISE_SCALE:g}, agents.noise.DEFAULT_SCALE)")
    ap.add_argument("--noise-draw", type=int, default=0, metavar="D",
                    help="suite v2: run as perturbed draw D only (writes figures.csv and noise_draw.json for a later "
                         "--noise-runs): the draws of a noise floor in parallel processes")
    ap.add_argument("--noise-runs", type=Path, nargs="+", default=None, metavar="DIR",
                    help="suite v2: --noise-draw runs of the same command whose figures join this run's noise floor "
                         "(as --noise-draws, with the draws run beforehand)")
    ap.add_argument("--noise-floor", type=Path, default=None,
                    help="suite v1 / v2: round every figure of benchmark.md to the digits above its spread in this "
                         "noise.csv (from an earlier --noise-draws run)")
    return ap


def main(argv: list[str] | None = None) -> SuiteResult:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = make_parser().parse_args(argv)
    import agents
    import baselines
    threads = agents.limit_torch_threads(agents.INFERENCE_TORCH_THREADS if args.torch_threads is None
                                         else args.torch_threads)
    suite_name, args.env_id = suite_and_env(args.suite, args.env_id, any(a.startswith("--env-id") for a in argv))
    if args.episodes is None:
        args.episodes = {"v1": V1_EPISODES, "v2": V2_EPISODES}.get(suite_name, 4)
    if args.quick:
        args.seconds, args.episodes, args.random = 5.0, 1, 2
    base_names = args.baselines if args.baselines is not None else list(baselines.NAMES)
    n_baselines = len(base_names)
    names = (args.agents if args.agents is not None else default_agents(suite_name)) + base_names
    if not names:
        raise ValueError("no policies to benchmark")
    out = Path(args.output or (QUICK_OUTPUT if args.quick else DEFAULT_OUTPUT))
    out.mkdir(parents=True, exist_ok=True)
    env_kwargs = {**version_kwargs(args.env_id), **({"drive": args.drive} if args.drive else {}),
                  **({"parameter_set": args.parameter_set} if args.parameter_set else {})}
    check_suite_args(args, suite_name)
    if suite_name == "v2":
        from .benchmark_v2 import main_v2
        return report_throughput(main_v2(args, argv, names, n_baselines, env_kwargs, out, seed_groups), out, threads)
    if suite_name == "v1":
        return report_throughput(_main_v1(args, argv, names, n_baselines, env_kwargs, out), out, threads)
    pairs = suite(args.episodes, args.random, args.scenarios, seed=EVAL_SEED if args.eval_seeds else BENCHMARK_SEED)
    res = run_suite(names, pairs, args.seconds, env_kwargs=env_kwargs, progress=not args.no_progress)
    rows = add_seed_rows(summarise(res.episodes), seed_groups(names[:len(names) - n_baselines]))
    header = (f"Benchmark: {args.seconds:g} s episodes, {args.episodes} per thesis scenario, {args.random} random "
              f"scenarios; {args.env_id} defaults (10 ms, sensors on"
              f"{', drive ' + args.drive if args.drive else ''}"
              f"{', parameter set ' + args.parameter_set if args.parameter_set else ''}); {platform.machine()} "
              f"{os.cpu_count()} cores, {time.strftime('%Y-%m-%d', time.gmtime())}; "
              + (f"evaluation seeds {EVAL_SEED}+ (not the benchmark's); " if args.eval_seeds else "") +
              f"wall time {res.wall_s:.0f} s.  Command: `" + " ".join(["python -m agents.benchmark", *argv]) + "`"
              + ("\n\nBaselines run with their gains designed for the control period (README, Baselines); "
                 "`pi_creep_thesis` is `pi_creep` with the thesis' printed gains, which chatter at this period."
                 if "pi_creep_thesis" in base_names else ""))
    (out / "benchmark.md").write_text(markdown(rows, header))
    write_csv(out / "episodes.csv", res.episodes)
    write_csv(out / "summary.csv", rows)
    if not args.no_plots:
        from agents.plots import history_figure, pareto_figure
        pareto_figure(rows, out / "pareto.png")
        for sc, hist in res.histories.items():
            history_figure(hist, sc, out / f"history_{sc}.png")
    print(markdown(rows, header))
    print(f"wrote {out}/")
    return report_throughput(res, out, threads)


def check_suite_args(args, suite_name: str) -> None:
    """``ValueError`` (``FileNotFoundError``) naming an option the suite does not take or a bad value."""
    if args.noise_draws < 0 or not 0.0 <= args.noise_scale < float("inf"):
        raise ValueError(f"--noise-draws must be >= 0 and --noise-scale finite and >= 0, got {args.noise_draws}, "
                         f"{args.noise_scale}")
    if args.noise_floor is not None and not args.noise_floor.is_file():
        raise FileNotFoundError(f"--noise-floor {args.noise_floor}: no such file")
    if suite_name == "v2" and (args.parameter_set or args.drive or args.scenarios):
        raise ValueError("suite v2 takes no --parameter-set, --drive or --scenarios: its frozen reference is for "
                         "LocoTraction-v4 as published")
    if suite_name == "v0" and (args.noise_draws or args.noise_floor):
        raise ValueError("--noise-draws and --noise-floor belong to suite v1 and v2")
    if (args.noise_draw or args.noise_runs) and suite_name != "v2":
        raise ValueError("--noise-draw and --noise-runs belong to suite v2")
    if args.noise_draw < 0 or (args.noise_draw and (args.noise_draws or args.noise_runs)):
        raise ValueError(f"--noise-draw D (>= 1, got {args.noise_draw}) runs one perturbed draw alone: without "
                         "--noise-draws or --noise-runs")


def report_throughput(res: SuiteResult, out: Path, threads: int) -> SuiteResult:
    """Print the job's throughput and write it to ``out/timing.json`` (not into the tables: they are
    compared across runs, timings differ with every machine and load)."""
    tp = throughput(res, threads)
    write_timing(out / "timing.json", tp)
    print("\n".join(throughput_lines(tp)))
    return res


V1_EPISODES = 8  # episodes per family of suite v1 (agents.reference stores the same ones)
V2_EPISODES = 8  # suite v2's main job: the first 8 of each family's frozen-reference episodes (fast: issue 40 item 5)
V2_PUBLISHED_EPISODES = SUITE_V2_EPISODES  # suite v2's published tables: every stored episode (--episodes 32)


def default_agents(suite_name: str) -> list[str]:
    """The shipped agents a suite runs without ``--agents``: suite v2 those nothing supersedes
    (``agents.current()``), v0 / v1 every shipped one, as their published tables did."""
    import agents
    return agents.current() if suite_name == "v2" else agents.available()


def suite_and_env(suite_arg: str | None, env_id: str, env_given: bool) -> tuple[str, str]:
    """(suite, env id) of a run: ``--suite`` without ``--env-id`` runs on the suite's own version (suite v0,
    like v1, on LocoTraction-v1, as its published tables); without ``--suite``, the suite of the version
    (v0 on LocoTraction-v0, v2 on v4, else v1)."""
    if suite_arg is not None:
        own = SUITES["v1" if suite_arg == "v0" else suite_arg].env_id
        return suite_arg, (env_id if env_given else own)
    if env_id == FIRST:
        return "v0", env_id
    return next((name for name, spec in SUITES.items() if spec.env_id == env_id), "v1"), env_id


def _main_v1(args, argv: list[str], names: list[str], n_baselines: int, env_kwargs: dict, out: Path) -> SuiteResult:
    """Suite v1: the families, normalized scores with CIs, the headroom table (agents/family_benchmark.py)."""
    from loco_env.suite import FAMILIES, V1_BENCHMARK_SEED, V1_TUNE_SEED, family

    from .family_benchmark import report, run_families
    from .reference import load_reference, reference_path
    from .scores import BOOTSTRAP_REPS, LOW_POLICY
    if args.scenarios:
        raise ValueError("--scenarios belongs to suite v0; suite v1 picks families with --family")
    fams = [family(n) for n in args.family] if args.family else list(FAMILIES)
    if LOW_POLICY not in names:
        print(f"note: without {LOW_POLICY} (R_low) there are no normalized scores")
    split = "tune" if args.eval_seeds else "benchmark"
    seconds = args.seconds if (args.quick or args.seconds != DEFAULTS.episode_duration) else None
    res = run_families(names, fams, args.episodes, env_kwargs, split, progress=not args.no_progress, seconds=seconds)
    ref_file = args.reference or reference_path(args.env_id)
    shown = os.path.relpath(ref_file) if Path(ref_file).is_absolute() else str(ref_file)  # no machine paths in reports
    reference = load_reference(ref_file, args.env_id) if split == "benchmark" and not args.parameter_set \
        and not args.drive else {}
    seeds = (f"tuning seeds {V1_TUNE_SEED}+ (not the benchmark's)" if args.eval_seeds
             else f"benchmark seeds {V1_BENCHMARK_SEED}+")
    header = (f"Benchmark suite v1 on {args.env_id} ({len(fams)} families, {args.episodes} episodes each, {seeds}"
              f"{', drive ' + args.drive if args.drive else ''}"
              f"{', parameter set ' + args.parameter_set if args.parameter_set else ''}); stored reference "
              f"{shown + ' where an episode matches (headroom table: stored)' if reference else 'none (the oracle and the policies run set it)'}; {platform.machine()} "
              f"{os.cpu_count()} cores, {time.strftime('%Y-%m-%d', time.gmtime())}; wall time {res.wall_s:.0f} s.  "
              "Command: `" + " ".join(["python -m agents.benchmark", *argv]) + "`")
    groups, reps = seed_groups(names[:len(names) - n_baselines]), args.bootstrap_reps or BOOTSTRAP_REPS
    floor = _noise_floor(args, argv, res, names, fams, env_kwargs, split, reference, groups, reps, seconds, out)
    if floor is not None:
        source = (os.path.relpath(args.noise_floor) if args.noise_floor.is_absolute() else str(args.noise_floor)) \
            if args.noise_floor else "noise.csv"
        header += (f"\n\nFigures rounded to the digits above their noise floor ({source}: {floor.draws} reruns with the "
                   f"initial state perturbed by a relative {floor.scale:g}; docs/noise.md).")
    text = report(res, fams, out, header, reference, groups, plots=not args.no_plots, reps=reps, seconds=seconds,
                  floor=floor)
    print(text)
    print(f"wrote {out}/")
    return res


def _noise_floor(args, argv, res, names, fams, env_kwargs, split, reference, groups, reps, seconds, out):
    """Suite v1's noise floor: measured (``--noise-draws``: noise.csv, noise.md, printed floors) and/or
    read (``--noise-floor``, which the tables are then rounded to); None when neither is asked."""
    from . import noise
    from .family_benchmark import noise_runs
    floor = noise.NoiseFloor.load(args.noise_floor) if args.noise_floor else None
    if not args.noise_draws:
        return floor
    scale = args.noise_scale
    runs = noise_runs(res, names, fams, args.episodes, env_kwargs, split, reference, groups, args.noise_draws, scale,
                      reps, seconds, progress=not args.no_progress)
    measured = noise.measure(runs, scale)
    noise.write(out, measured, runs[0])
    command = " ".join(["python -m agents.benchmark", *argv])
    (out / "noise.md").write_text(noise.summary(measured, runs, command))
    print("\n".join(noise.floor_lines(measured)))
    return floor or measured


if __name__ == "__main__":
    main()
