"""Suite v2 of the benchmark (issue 40): the families of ``loco_env.suite.FAMILIES_V2`` on
LocoTraction-v4, scored against the frozen reference, with two-level CIs, paired comparisons and the
figures a traction engineer reads.

    python -m agents.benchmark --suite v2                      # every family, 32 episodes each
    python -m agents.benchmark --suite v2 --episodes 8 --family thesis part_throttle

Per family every policy meets the same benchmark episodes side by side (``family_benchmark.run_families``),
the baselines with the parameters tuned on suite v2's tuning seeds (``baselines/tuned/v2/``), plus
``oracle_force`` (the oracle with wear_weight 0) for the force column.  Scores, the stall and span
rules and the statistics: ``agents/scores_v2.py``; the reference: ``agents/reference.py --suite v2``.
Aggregates (``loco_env.suite.GROUPS``): the **headline** over the families whose best known return a
measuring controller could reach; **sensor** (measurement faults) and **model** (model-dependent)
apart; **all scored** the three together ("with the labelled families").
"""
from __future__ import annotations

import os
import platform
import time
from pathlib import Path
from typing import Any

import numpy as np

from loco_env.suite import GROUPS, Family

from . import scores_v2 as sv
from .benchmark_core import ENGINEER_METRICS, write_csv
from .family_benchmark import FORCE_REFERENCE, family_rows, run_families
from .noise import Figures, NoiseFloor
from .scores import LOW_POLICY, PRIVILEGED

TUNING = "v2"  # the baselines' parameters tuned on suite v2's tuning seeds (baselines/tuned/v2/)
AGGREGATES = {"headline": ("headline",), "sensor": ("sensor",), "model": ("model",),
              "all scored": ("headline", "sensor", "model")}
# the engineer's columns of the family tables: (key, header, format); force_vs_max: mean force / oracle_force's
ENGINEER_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("score", "score (mean)", ".3f"), ("mean_reward", "mean reward", ".4f"),
    ("force_vs_max", f"force / {FORCE_REFERENCE}", ".3f"),
    *((k, h, f) for k, (h, f) in ENGINEER_METRICS.items()),
    ("time_above_s", "time P/A > Type II/III (s)", ".2f"), ("slip_events", "slip onsets", ".1f"),
    ("slip_time_s", "time creep>15 % (s)", ".2f"), ("stalled", "stalls", ".2f"),
    ("beats_reference", "beats best known", ".2f"),
)


def family_groups(fams: list[Family]) -> dict[str, list[str]]:
    """Aggregate name → the scored families of ``fams`` in it."""
    return {name: [f.name for f in fams if f.group in groups] for name, groups in AGGREGATES.items()}


def comparisons(episodes: list[dict], groups: dict[str, list[str]], aggregates: list[dict], families: list[str],
                reps: int) -> dict[str, dict]:
    """Each policy group against the best non-privileged baseline (by IQM): paired IQM difference and
    probability of improvement on the same episodes; {} without a baseline."""
    import baselines
    base = [a["policy"] for a in aggregates if a["policy"] in baselines.NAMES and a["policy"] not in PRIVILEGED]
    if not base:
        return {}
    best = base[0]
    out = {"_best": best}
    for a in aggregates:
        if a["policy"] == best:
            continue
        pair = sv.common_episodes(sv.score_tensors(episodes, groups[a["policy"]], families),
                                  sv.score_tensors(episodes, groups[best], families), episodes,
                                  groups[a["policy"]], groups[best], families)
        if pair is not None:
            out[a["policy"]] = sv.paired(*pair, reps=reps)
    return out


def markdown(episodes: list[dict], fams: list[Family], header: str, results: dict, fig: Figures,
             reference_summary: str) -> str:
    """The tables of a suite v2 run; every figure passes through ``fig`` (noise rounding, agents.noise)."""
    fam_groups, groups = results["family_groups"], results["groups"]
    head = results["aggregates"]["headline"]
    cmp = results["comparisons"]
    best = cmp.get("_best", "")
    lines = [header, "", "### Headline: normalized score over the headline families", "",
             f"Families: {', '.join(fam_groups['headline'])}.  Score per episode (R − R_low) / span: 0 = `{LOW_POLICY}`, "
             "1 = the frozen best known value (agents/references/suite_v2/; above 1: the policy beat it); span, "
             "stall and floor rules in agents/scores_v2.py (docs/suite_v2.md).  IQM over training seeds × episodes "
             "with its 95 % two-level bootstrap CI (seeds, and the episodes they share); against "
             f"`{best}` (the best baseline): the paired IQM difference and P(X > {best}) on the same episodes.", "",
             f"| policy | seeds | IQM [95 % CI] | mean score | beats best known | IQM − {best} [CI] | "
             f"P(X > {best}) [CI] |", "|---|---|---|---|---|---|---|"]
    for a in head:
        pol = a["policy"]
        c = cmp.get(pol)
        diff = fig.ci("headline", pol, "iqm_difference", c["iqm_difference"]) if c else "–"
        poi = fig.ci("headline", pol, "poi", c["poi"]) if c else "–"
        lines.append(f"| {pol} | {a['seeds']} | {fig.ci('headline', pol, 'iqm', (a['iqm'], a['ci_low'], a['ci_high']))} "
                     f"| {fig('headline', pol, 'mean_score', a['mean_score'], '.3f')} | "
                     f"{fig('headline', pol, 'beats_reference', a['beats_reference'], '.0f')} | {diff} | {poi} |")
    names = [n for n in AGGREGATES if fam_groups[n]]
    lines += ["", "### Aggregates: with and without the labelled families", "",
              *(f"- **{n}**: {', '.join(fam_groups[n])}" + (f" — {GROUPS[n]}" if n in GROUPS else "") for n in names),
              "", "| policy | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for a in head:
        pol = a["policy"]
        cells = []
        for n in names:
            r = next((x for x in results["aggregates"][n] if x["policy"] == pol), None)
            cells.append(fig.ci("aggregates", pol, n, (r["iqm"], r["ci_low"], r["ci_high"])) if r else "–")
        lines.append(f"| {pol} | " + " | ".join(cells) + " |")
    scored = fam_groups["all scored"]
    lines += ["", "### IQM score per family [95 % CI]", "", "| policy | " + " | ".join(scored) + " |",
              "|---|" + "---|" * len(scored)]
    for a in head:
        pol = a["policy"]
        cells = [fig.ci("family_iqm", pol, f, results["per_family"][f][pol]) if pol in results["per_family"][f]
                 else "–" for f in scored]
        lines.append(f"| {pol} | " + " | ".join(cells) + " |")
    lines += ["", "### The best known reference per family", "", "`python -m agents.reference --suite v2 --summary`:",
              "", reference_summary]
    lines += engineer_lines(episodes, fams, fig)
    return "\n".join(lines) + "\n"


def engineer_lines(episodes: list[dict], fams: list[Family], fig: Figures) -> list[str]:
    """Per family, per policy: the mean over episodes of each ``ENGINEER_COLUMNS`` figure."""
    lines = []
    for fam in fams:
        sel = [r for r in episodes if r["family"] == fam.name]
        if not sel:
            continue
        n_ep = len({r["seed"] for r in sel})
        cols = [c for c in ENGINEER_COLUMNS if c[0] in sel[0]]
        lines += ["", f"### {fam.name} ({n_ep} episodes, {fam.seconds:g} s; {fam.group})", "",
                  fam.description + (f" — {fam.label}" if fam.label else ""), "",
                  "| policy | " + " | ".join(h for _, h, _ in cols) + " |", "|---|" + "---|" * len(cols)]
        for pol in dict.fromkeys(r["policy"] for r in sel):
            mine = [r for r in sel if r["policy"] == pol]
            cells = [fig(f"family:{fam.name}", pol, k, float(np.nanmean([r[k] for r in mine])), f)
                     if np.isfinite([r[k] for r in mine]).any() else "–" for k, _, f in cols]
            lines.append(f"| {pol} | " + " | ".join(cells) + " |")
    return lines


def tables(episodes: list[dict], fams: list[Family], reference: dict, groups: dict[str, list[str]],
           reps: int, seconds: float | None = None) -> dict[str, Any]:
    """Scores (added to ``episodes``) and every aggregate the tables show (``seconds``: the run's
    episode length when not each family's own; stored rows of another length are not used)."""
    sv.add_scores(episodes, reference, {f.name: seconds or f.seconds for f in fams})
    scored = {r["family"] for r in episodes if np.isfinite(r["score"])}  # families with a stored reference
    fam_groups = family_groups([f for f in fams if f.name in scored])
    aggregates = {n: sv.aggregate(episodes, fs, groups, reps) if fs else [] for n, fs in fam_groups.items()}
    per_family = {}
    for f in fam_groups["all scored"]:
        per_family[f] = {a["policy"]: (a["iqm"], a["ci_low"], a["ci_high"]) for a in sv.aggregate(episodes, [f], groups, reps)}
    cmp = comparisons(episodes, groups, aggregates["headline"], fam_groups["headline"], reps) if fam_groups["headline"] \
        else {}
    return {"family_groups": fam_groups, "groups": groups, "aggregates": aggregates, "per_family": per_family,
            "comparisons": cmp}


def figures(res, fams: list[Family], reference: dict, groups: dict[str, list[str]], reps: int,
            seconds: float | None) -> Figures:
    """Every figure of the tables of ``res`` (nothing written): what the noise floor compares."""
    fig = Figures()
    markdown(res.episodes, fams, "", tables(res.episodes, fams, reference, groups, reps, seconds), fig, "")
    return fig


def noise_floor(args, argv: list[str], res, policies: list[str], fams: list[Family], env_kwargs: dict, split: str,
                reference: dict, groups: dict[str, list[str]], reps: int, seconds: float | None,
                out: Path) -> NoiseFloor | None:
    """As suite v1's (``agents.noise``): ``--noise-draws K`` reruns the episodes K times with the state's
    last bits perturbed after every reset and writes noise.csv / noise.md; ``--noise-runs DIR ...`` joins
    the figures of draws run beforehand in other processes (``--noise-draw D``: the same floor, in
    parallel); ``--noise-floor PATH`` reads an earlier floor.  The floor the tables are rounded to, or None."""
    from . import noise
    floor = noise.NoiseFloor.load(args.noise_floor) if args.noise_floor else None
    if not (args.noise_draws or args.noise_runs) or args.noise_draw:
        return floor
    scale = args.noise_scale
    runs = [figures(res, fams, reference, groups, reps, seconds)]
    runs += noise.load_draws(args.noise_runs or [], scale, " ".join(["python -m agents.benchmark", *argv]))
    for d in range(len(runs), len(runs) + args.noise_draws):
        rerun = run_families(policies, fams, args.episodes, env_kwargs, split, not args.no_progress, seconds,
                             after_reset=noise.perturbation(scale, d),
                             desc=f"noise draw {d}/{len(runs) - 1 + args.noise_draws}",
                             tuning=TUNING, one_batch=True)
        runs.append(figures(rerun, fams, reference, groups, reps, seconds))
    measured = noise.measure(runs, scale)
    noise.write(out, measured, runs[0])
    (out / "noise.md").write_text(noise.summary(measured, runs, " ".join(["python -m agents.benchmark", *argv])))
    print("\n".join(noise.floor_lines(measured)))
    return floor or measured


def report(res, fams: list[Family], out: Path, header: str, reference: dict, groups: dict[str, list[str]],
           reference_summary: str, plots: bool = True, reps: int = sv.BOOTSTRAP_REPS,
           floor: NoiseFloor | None = None, seconds: float | None = None) -> str:
    """Write benchmark.md, figures.csv (each figure of it unrounded), episodes.csv, summary.csv, scores.csv
    (and the plots) of a suite v2 run;
    ``floor``: every figure of benchmark.md rounded to the digits above its spread."""
    results = tables(res.episodes, fams, reference, groups, reps, seconds)
    fig = Figures(floor)
    text = markdown(res.episodes, fams, header, results, fig, reference_summary)
    (out / "benchmark.md").write_text(text)
    write_csv(out / "figures.csv", [{"table": t, "row": r, "column": c, "value": repr(v)}  # every figure, full precision
                                    for (t, r, c), v in fig.values.items()])
    write_csv(out / "episodes.csv", res.episodes)
    write_csv(out / "summary.csv", family_rows(res.episodes))
    rows = [{"aggregate": n, "policy": a["policy"], "seeds": a["seeds"], "runs": a["runs"], "iqm": a["iqm"],
             "ci_low": a["ci_low"], "ci_high": a["ci_high"], "mean_score": a["mean_score"],
             "beats_reference": a["beats_reference"]} for n, aggs in results["aggregates"].items() for a in aggs]
    if rows:
        write_csv(out / "scores.csv", rows)
    if plots:
        from .plots import history_figure
        for name, hist in res.histories.items():
            history_figure(hist, name, out / f"history_{name}.png")
    return text


def main_v2(args, argv: list[str], names: list[str], n_baselines: int, env_kwargs: dict, out: Path, seed_groups):
    """``python -m agents.benchmark --suite v2``: run, score, write; returns the ``SuiteResult``."""
    from loco_env.suite import suite_spec

    from .reference import load_reference, reference_path, summary
    spec = suite_spec("v2")
    if args.env_id != spec.env_id:
        raise ValueError(f"suite v2 is measured on {spec.env_id}, got --env-id {args.env_id}")
    fams = [f for f in spec.families if not args.family or f.name in args.family]
    unknown = set(args.family or ()) - set(spec.names)
    if unknown:
        raise ValueError(f"unknown suite v2 families {sorted(unknown)}; valid: {list(spec.names)}")
    policies = names + [p for p in (FORCE_REFERENCE,) if p not in names]
    if LOW_POLICY not in policies:
        raise ValueError(f"suite v2 scores need {LOW_POLICY} (R_low) among the baselines")
    split = "tune" if args.eval_seeds else "benchmark"
    seconds = args.seconds if args.quick else None  # --quick: 5 s episodes (no stored reference matches them)
    from . import noise
    scale = args.noise_scale
    res = run_families(policies, fams, args.episodes, env_kwargs, split, progress=not args.no_progress,
                       tuning=TUNING, seconds=seconds, one_batch=True,
                       after_reset=noise.perturbation(scale, args.noise_draw) if args.noise_draw else None)
    ref_dir = args.reference or reference_path(spec.env_id, "v2")
    reference = load_reference(ref_dir, spec.env_id) if split == "benchmark" else {}
    from .reference import _read_rows
    ref_rows = [r for r in _read_rows(ref_dir) if r["family"] in {f.name for f in fams}]
    length = {f.name: seconds or f.seconds for f in fams}
    missing = sum(1 for r in res.episodes if r["policy"] == LOW_POLICY and
                  (r["family"], r["scenario"], int(r["seed"]), length[r["family"]]) not in reference)
    groups = {**{p: [p] for p in policies}, **seed_groups(names[:len(names) - n_baselines])}
    header = (f"Benchmark suite v2 on {spec.env_id} ({len(fams)} families, {args.episodes} episodes each, "
              f"{'tuning' if args.eval_seeds else 'benchmark'} seeds; frozen reference "
              f"{os.path.relpath(ref_dir)}: {len(reference)} episodes stored, {missing} of this run's without one "
              f"(no score)); {platform.machine()} {os.cpu_count()} cores, {time.strftime('%Y-%m-%d', time.gmtime())}; "
              f"wall time {res.wall_s:.0f} s.  Command: `" + " ".join(["python -m agents.benchmark", *argv]) + "`")
    if args.noise_draw:
        noise.write_draw(out, args.noise_draw, scale, " ".join(["python -m agents.benchmark", *argv]))
        header += (f"\n\n**Perturbed draw {args.noise_draw}** (initial state perturbed by a relative {scale:g}): not "
                   "the benchmark's tables; joins a later run's noise floor (--noise-runs).")
    reps = args.bootstrap_reps or sv.BOOTSTRAP_REPS
    floor = noise_floor(args, argv, res, policies, fams, env_kwargs, split, reference, groups, reps, seconds, out)
    if floor is not None:
        header += (f"\n\nFigures rounded to the digits above their noise floor ({floor.draws} reruns with the initial "
                   f"state perturbed by a relative {floor.scale:g}; docs/noise.md).")
    text = report(res, fams, out, header, reference, groups, summary(ref_rows) if ref_rows else "(none stored)",
                  plots=not args.no_plots, reps=reps, seconds=seconds, floor=floor)
    print(text)
    print(f"wrote {out}/")
    return res
