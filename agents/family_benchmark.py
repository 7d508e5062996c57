"""Suite v1 of the benchmark: the families of ``loco_env.suite.FAMILIES``, normalized scores, headroom.

``python -m agents.benchmark`` runs this on LocoTraction-v1 (``--suite v0`` runs the earlier
thesis + random suite).  Per family, every policy meets the same episodes (the family's
benchmark seeds, or its tuning seeds with ``--eval-seeds``) side by side in one batched env
(``agents.benchmark_core.run_scenario``), the baselines with their parameters tuned on the suite's
tuning seeds (``python -m baselines.tune NAME --suite v1``); the scores, the reference and the
aggregates are ``agents/scores.py``'s, the stored reference ``agents/reference.py``'s.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from loco_env.rollout import steps_for
from loco_env.suite import Family

from . import scores as sc
from .benchmark_core import (ENGINEER_METRICS, GRINDING_REFERENCE, METRICS, SuiteResult, add_grinding_columns,
                             rate_note, run_scenario, summarise, write_csv)
from .noise import Figures, NoiseFloor

PROFILE_TAUS = np.linspace(-0.5, 1.0, 61)
FORCE_REFERENCE = "oracle_force"  # the force-maximising reference (the oracle with wear_weight 0; suite v2)
TUNING = "v1"  # the baselines run with the parameters tuned on suite v1's tuning seeds (baselines/tuned/v1/)


def run_families(policies: list[str], fams: list[Family], episodes: int, env_kwargs: dict | None = None,
                 split: str = "benchmark", progress: bool = True, seconds: float | None = None,
                 after_reset=None, desc: str = "benchmark", tuning: str = TUNING,
                 one_batch: bool = False) -> SuiteResult:
    """Every policy on ``episodes`` episodes of each family (``seconds`` overrides the families' lengths;
    ``after_reset``: ``loco_env.rollout``'s hook, e.g. ``agents.noise.perturbation``; ``tuning``: the
    baselines' tuned sets, ``baselines.make``).  ``one_batch``: a family's episodes of all its scenarios in
    one batched rollout (suite v2: each policy's per-step Python is paid once per family, not per scenario;
    every copy's trajectory is its own, so the baselines' results are the same to the bit), else one per
    scenario (suite v1, as published)."""
    res = SuiteResult()
    t0 = time.perf_counter()
    n_batches = [len(f.by_scenario(split, episodes)) for f in fams]
    total = sum(steps_for(seconds or f.seconds, env_kwargs) * (min(n, 1) if one_batch else n)
                for f, n in zip(fams, n_batches))
    with tqdm(total=total, desc=desc, unit="step", disable=not progress) as bar:
        for fam in fams:
            kw = fam.env_kwargs(env_kwargs)
            batches = [([sc] * len(seeds), seeds) for sc, seeds in fam.by_scenario(split, episodes)]
            if one_batch and batches:  # in the same order: the episodes' rows come out as with one batch per scenario
                batches = [([sc for scs, _ in batches for sc in scs], [seed for _, seeds in batches for seed in seeds])]
            for scenarios, seeds in batches:
                bar.set_postfix_str(f"{fam.name}: {', '.join(dict.fromkeys(scenarios))}" + rate_note(res, t0))
                metrics, hist = run_scenario(policies, scenarios, seeds, seconds or fam.seconds, kw, bar, tuning,
                                             timing=res.timing, after_reset=after_reset)
                res.histories.setdefault(fam.name, hist)
                ref = metrics.get("oracle", {}).get("mean_force_kN")
                force_max = metrics.get(FORCE_REFERENCE, {}).get("mean_force_kN")
                for pol in policies:
                    m = metrics[pol]
                    m["utilisation"] = m["mean_force_kN"] / ref if ref is not None else np.full(len(seeds), np.nan)
                    if force_max is not None:
                        m["force_vs_max"] = m["mean_force_kN"] / force_max
                # rows scenario by scenario, then policy, then episode: one batch gives one batch per scenario's order
                for scenario in dict.fromkeys(scenarios):
                    for pol in policies:
                        m = metrics[pol]
                        res.episodes += [{"policy": pol, "family": fam.name, "scenario": scenario, "seed": seed,
                                          **{k: float(m[k][e]) for k in (*METRICS, *ENGINEER_METRICS)},
                                          **({"force_vs_max": float(m["force_vs_max"][e])} if "force_vs_max" in m
                                             else {})}
                                         for e, (sc, seed) in enumerate(zip(scenarios, seeds)) if sc == scenario]
    res.wall_s = time.perf_counter() - t0
    return res


def family_rows(episodes: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """``benchmark_core.summarise`` per (family, policy) (the family in the "scenario" column)."""
    return summarise([{**r, "scenario": r["family"]} for r in episodes])


def physical(rows: list[dict[str, Any]], families: list[str]) -> dict[str, dict[str, Any]]:
    """Per policy over ``families``: mean reward and force / oracle (means of the family means), ∫F dx,
    mass loss, slips, slip time and stalls (sums of the per-episode means over the families), and the
    regrinding cost against ``GRINDING_REFERENCE``'s mass loss (thesis Ch. VI, ``physics.wear.regrinding_cost_ratio``)."""
    out: dict[str, dict[str, Any]] = {}
    for pol in dict.fromkeys(r["policy"] for r in rows):
        sel = [r for r in rows if r["policy"] == pol and r["scenario"] in families]
        if sel:
            out[pol] = {"policy": pol, "mean_reward": float(np.mean([r["mean_reward"] for r in sel])),
                        "utilisation": float(np.mean([r["utilisation"] for r in sel])),
                        "work_MJ": float(np.sum([r["work_MJ"] for r in sel])),
                        "mass_loss_g": float(np.sum([r["mass_loss_g"] for r in sel])),
                        "slip_events": float(np.sum([r["slip_events"] for r in sel])),
                        "slip_time_s": float(np.sum([r["slip_time_s"] for r in sel])),
                        "stalled": float(np.sum([r["stalled"] for r in sel]))}
    add_grinding_columns(list(out.values()))
    return out


def improvement_lines(episodes, aggregates, families, groups, fig: Figures | None = None,
                      reps: int = sc.BOOTSTRAP_REPS) -> list[str]:
    """P(X > Y) of each agent (seed group or single) and of the privileged oracle against the best
    non-privileged baseline by IQM (``reps`` bootstrap resamples)."""
    import baselines
    fig = fig or Figures()
    base = [a for a in aggregates if a["policy"] in baselines.NAMES and a["policy"] not in sc.PRIVILEGED]
    if not base:
        return []
    best = fig.label("improvement", "", "best baseline", base[0]["policy"])
    y = sc.score_matrix(episodes, groups[best], families)
    lines = ["", f"### Probability of improvement over the best baseline ({best})", "",
             "P(X > Y): the probability that a run of X scores above a run of Y on a family, averaged over the "
             "headline families (rliable), with its 95 % bootstrap CI.", "", "| X | P(X > " + best + ") |", "|---|---|"]
    for a in aggregates:
        if a["policy"] == best:
            continue
        x = sc.score_matrix(episodes, groups[a["policy"]], families)
        if x is None or x.shape != y.shape:  # rliable pairs runs: equal run counts only
            continue
        poi = sc.probability_of_improvement(x, y, reps)
        lines.append(f"| {a['policy']} | {fig.ci('improvement', a['policy'], f'P(X > {best})', poi)} |")
    return lines


CLOSURE_GOAL = 0.5  # issue 30: a learned agent closes >= half the gap from the best baseline to the reference


def gap_closure_lines(aggregates: list[dict[str, Any]], families: list[str], groups: dict[str, list[str]],
                      fig: Figures | None = None) -> list[str]:
    """Per learned agent (seed groups first, else single agents) and family: the best non-privileged
    baseline's IQM [CI], the agent's, the share of the gap to the reference (score 1) it closes, and
    whether it meets issue 30's goal (closes ≥ ``CLOSURE_GOAL`` with its CI's lower end above the
    baseline's upper end; on ``thesis``: no worse than the baseline's IQM)."""
    import baselines
    fig = fig or Figures()
    base = [a for a in aggregates if a["policy"] in baselines.NAMES and a["policy"] not in sc.PRIVILEGED]
    learned = [a for a in aggregates if a["policy"] not in baselines.NAMES and a["policy"] not in sc.PRIVILEGED]
    grouped = [a for a in learned if len(groups.get(a["policy"], [])) > 1]
    if not base or not learned:
        return []
    lines = ["", "### Gap closure: each learned agent against the best baseline, per family", "",
             f"Per family: the best non-privileged baseline by IQM, the agent's IQM, the share of the gap from that "
             f"baseline to the reference (score 1) the agent closes, and whether it meets issue 30's goal (closes ≥ "
             f"{CLOSURE_GOAL:.0%}, its CI's lower end above the baseline's upper end; `thesis`: no worse than the "
             "baseline).", "", "| agent | family | best baseline | its IQM [CI] | agent IQM [CI] | gap closed | goal |",
             "|---|---|---|---|---|---|---|"]
    for a in grouped or learned:
        for f in families:
            b = max(base, key=lambda r: r[f][0])
            gap = 1.0 - b[f][0]
            closed = (a[f][0] - b[f][0]) / gap if gap > 1e-9 else float("nan")
            met = a[f][0] >= b[f][0] if f == "thesis" else (closed >= CLOSURE_GOAL and a[f][1] > b[f][2])
            row = f"{a['policy']} / {f}"
            shown = fig("gap_closure", row, "gap_closed_pct", 100 * closed, ".0f")
            best = fig.label("gap_closure", row, "best baseline", b["policy"])
            lines.append(f"| {a['policy']} | {f} | {best} | {fig.ci('gap_closure', row, 'baseline_iqm', b[f])} | "
                         f"{fig.ci('gap_closure', row, 'agent_iqm', a[f])} | {'–' if np.isnan(closed) else shown + ' %'} | "
                         f"{fig.label('gap_closure', row, 'goal', 'met' if met else 'not met')} |")
    return lines


HEADLINE_PHYSICAL = ("mean_reward", "utilisation", "work_MJ", "mass_loss_g", "regrinding_cost", "slip_events",
                     "slip_time_s", "stalled")


def headline_lines(res: SuiteResult, head_fams: list[str], aggregates: list[dict[str, Any]],
                   groups: dict[str, list[str]], rows: list[dict[str, Any]], fig: Figures) -> list[str]:
    """The headline: IQM [CI] and mean score over the headline families, then the physical metrics."""
    phys = physical(rows, head_fams)
    lines = ["", "### Headline: normalized score over the headline families", "",
             f"Families: {', '.join(head_fams)}.  Score per episode (R − R_low) / (R_ref − R_low): 0 = "
             f"`{sc.LOW_POLICY}`, 1 = the best known (reference below); IQM over episodes × training seeds with its "
             "95 % stratified bootstrap CI (rliable).  Physical metrics: mean reward and force / oracle are means "
             "of the family means; mass loss, slips (onsets of creep > 15 % on an axle), slip time (time with creep > "
             "15 %, mean over the axles) and stalls are summed over the families (per-episode means).",
             f"Regrinding cost: relative to `{GRINDING_REFERENCE}` from the mass loss (thesis Ch. VI).",
             "", "| policy | IQM score [95 % CI] | mean score | mean reward | force / oracle | ∫F dx (MJ) | mass loss (g) "
             f"| regrinding cost vs {GRINDING_REFERENCE} | slips | slip time (s) | stalls | mean regret |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for rank, a in enumerate(aggregates, 1):
        pol, members = a["policy"], groups[a["policy"]]
        p = {k: float(np.mean([phys[m][k] for m in members if m in phys])) for k in HEADLINE_PHYSICAL}
        regret = np.mean([r["regret"] for r in res.episodes if r["policy"] in members and r["family"] in head_fams])
        fig.label("headline", pol, "rank", str(rank))

        def h(col, value, fmt, pol=pol):
            return fig("headline", pol, col, value, fmt)
        lines.append(f"| {pol} | {fig.ci('headline', pol, 'iqm', (a['iqm'], a['ci_low'], a['ci_high']))} "
                     f"| {h('mean_score', a['mean_score'], '.3f')} | {h('mean_reward', p['mean_reward'], '.4f')} "
                     f"| {h('utilisation', p['utilisation'], '.3f')} | {h('work_MJ', p['work_MJ'], '.1f')} "
                     f"| {h('mass_loss_g', p['mass_loss_g'], '.3f')} "
                     f"| {h('regrinding_cost_pct', 100 * p['regrinding_cost'], '.0f')} % "
                     f"| {h('slip_events', p['slip_events'], '.1f')} | {h('slip_time_s', p['slip_time_s'], '.2f')} "
                     f"| {h('stalled', p['stalled'], '.2f')} "
                     f"| {h('regret', regret, '.4f')} |")
    return lines


def headroom_lines(fams: list[Family], heads: list[dict[str, Any]], fig: Figures) -> list[str]:
    """The headroom table: per family the best non-privileged policy, the reference, the gap."""
    lines = ["", "### Headroom per family", "",
             "Best non-privileged policy by mean reward per step, the reference (the per-episode best known: "
             "stored planner warm-started from the oracle, the oracle, every policy run) and the gap "
             "(reference − best) / |reference|.  Planner 2× vs 1×: the change of its mean return when its "
             "samples double, on the episodes where it ran at both budgets (convergence bar 0.5 %); planner s / "
             "episode: the oracle and the 1× planner, one episode, on the machine that stored them; beaten: episodes "
             "where a non-privileged policy beat the stored planner; who: which run set the reference, per episode.", "",
             "| family | best non-privileged | its reward | reference | oracle | gap | planner 2× vs 1× "
             "| planner s / episode | beaten | who | note |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    labels = {f.name: f.label or ("not scored (envelope check)" if not f.headline else "") for f in fams}
    for h in heads:
        fam = h["family"]

        def r(col, value, fmt, fam=fam):
            return fig("headroom", fam, col, value, fmt)
        conv = (f"{r('convergence_pct', 100 * h['convergence'], '.2f')} % ({h['convergence_episodes']} ep.)"
                if "convergence" in h else "not stored")
        secs = r("planner_s", h["planner_s"], ".0f") if "planner_s" in h else "–"
        who = fig.label("headroom", fam, "who", ", ".join(f"{k} {v}" for k, v in sorted(h["by"].items(),
                                                                                          key=lambda kv: -kv[1])))
        gap_pct = r("gap_pct", 100 * h["gap"], ".1f")
        gap = "no headroom" if h["gap"] <= 0.0 else f"{gap_pct} %"
        best = fig.label("headroom", fam, "best non-privileged", str(h["best_policy"]))
        beaten = fig.label("headroom", fam, "beaten", f"{h['beats_planner']}/{h['stored']}")
        lines.append(f"| {fam} | {best} | {r('best', h['best'], '.4f')} | {r('reference', h['reference'], '.4f')} "
                     f"| {r('oracle', h['oracle'], '.4f')} | {gap} | {conv} | {secs} | {beaten} | {who} | {labels[fam]} |")
    return lines


def markdown(res: SuiteResult, fams: list[Family], header: str, details: dict, aggregates: list[dict[str, Any]],
             groups: dict[str, list[str]], heads: list[dict[str, Any]], fig: Figures | None = None,
             reps: int = sc.BOOTSTRAP_REPS) -> str:
    """The tables of a family run; every figure passes through ``fig`` (which records it and, with a
    noise floor, rounds it to the digits above its spread: ``agents.noise``); ``reps``: the
    probability of improvement's bootstrap resamples."""
    fig = fig or Figures()
    rows = family_rows(res.episodes)
    head_fams = [f.name for f in fams if f.headline]
    lines = [header, *headline_lines(res, head_fams, aggregates, groups, rows, fig), *headroom_lines(fams, heads, fig)]
    lines += ["", "### IQM score per family [95 % CI]", "", "| policy | " + " | ".join(head_fams) + " |",
              "|---|" + "---|" * len(head_fams)]
    for a in aggregates:
        lines.append(f"| {a['policy']} | " + " | ".join(fig.ci("family_iqm", a["policy"], f, a[f]) for f in head_fams)
                     + " |")
    lines += improvement_lines(res.episodes, aggregates, head_fams, groups, fig, reps)
    lines += gap_closure_lines(aggregates, head_fams, groups, fig)
    lines += ["", "### Mean reward per step, by family", "", "| policy | " + " | ".join(f.name for f in fams) + " |",
              "|---|" + "---|" * len(fams)]
    for pol in dict.fromkeys(r["policy"] for r in rows):
        cells = [next((fig("reward_by_family", pol, f.name, r["mean_reward"], ".4f") for r in rows
                       if r["policy"] == pol and r["scenario"] == f.name), "–") for f in fams]
        lines.append(f"| {pol} | " + " | ".join(cells) + " |")
    for fam in fams:
        sel = [r for r in rows if r["scenario"] == fam.name]
        if not sel:
            continue
        lines += ["", f"### {fam.name} ({sel[0]['episodes']} episodes, {fam.seconds:g} s)", "", fam.description
                  + (f" — {fam.label}" if fam.label else ""), "",
                  "| policy | " + " | ".join(h for h, _ in METRICS.values()) + " |", "|---|" + "---|" * len(METRICS)]
        table = f"family:{fam.name}"
        for r in sel:
            pol = r["policy"]
            cells = [" ± ".join(fig.group(table, pol, [(k, r[k]), (k + "_std", r[k + "_std"])], f))
                     if r["episodes"] > 1 else fig(table, pol, k, r[k], f) for k, (_, f) in METRICS.items()]
            lines.append(f"| {pol} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def tables(res: SuiteResult, fams: list[Family], reference: dict, seed_groups: dict[str, list[str]],
           reps: int = sc.BOOTSTRAP_REPS, seconds: float | None = None) -> tuple[dict, list, dict, list]:
    """What the tables are computed from: the per-episode reference details (and the scores added to
    ``res.episodes``), the aggregates, the policy groups and the headroom rows."""
    details = sc.add_scores(res.episodes, reference, {f.name: seconds or f.seconds for f in fams})
    head_fams = [f.name for f in fams if f.headline]
    groups = sc.policy_groups(res.episodes, seed_groups)
    aggregates = sc.aggregate(res.episodes, head_fams, seed_groups, reps) if head_fams else []
    heads = sc.headroom(res.episodes, details, [f.name for f in fams])
    return details, aggregates, groups, heads


def figures(res: SuiteResult, fams: list[Family], reference: dict, seed_groups: dict[str, list[str]],
            reps: int = sc.BOOTSTRAP_REPS, seconds: float | None = None) -> Figures:
    """Every figure of the tables of ``res`` (``tables`` and ``markdown``, nothing written)."""
    fig = Figures()
    details, aggregates, groups, heads = tables(res, fams, reference, seed_groups, reps, seconds)
    markdown(res, fams, "", details, aggregates, groups, heads, fig, reps)
    return fig


def report(res: SuiteResult, fams: list[Family], out: Path, header: str, reference: dict,
           seed_groups: dict[str, list[str]], plots: bool = True, reps: int = sc.BOOTSTRAP_REPS,
           seconds: float | None = None, floor: NoiseFloor | None = None) -> str:
    """Scores, aggregates and tables of a family run (episodes of ``seconds``, default each family's
    own length: stored reference rows of another length are not used), written to ``out``; returns
    the markdown.  ``floor``: a measured noise floor (``agents.noise``): every figure of
    ``benchmark.md`` is rounded to the digits above its spread (the CSV files keep every digit)."""
    details, aggregates, groups, heads = tables(res, fams, reference, seed_groups, reps, seconds)
    head_fams = [f.name for f in fams if f.headline]
    text = markdown(res, fams, header, details, aggregates, groups, heads, Figures(floor), reps)
    (out / "benchmark.md").write_text(text)
    write_csv(out / "episodes.csv", res.episodes)
    write_csv(out / "summary.csv", family_rows(res.episodes))
    if aggregates:
        write_csv(out / "scores.csv", [{"policy": a["policy"], "runs": a["runs"], "iqm": a["iqm"], "ci_low": a["ci_low"],
                                        "ci_high": a["ci_high"], "mean_score": a["mean_score"],
                                        **{f"{f}_iqm": a[f][0] for f in head_fams}} for a in aggregates])
    write_csv(out / "headroom.csv", [{k: v for k, v in h.items() if k != "by"} for h in heads])
    if plots:
        from .plots import history_figure, pareto_figure, scores_figure
        if aggregates:
            profiles = sc.performance_profile(res.episodes, head_fams, {a["policy"]: groups[a["policy"]]
                                                                       for a in aggregates}, PROFILE_TAUS, reps)
            scores_figure(aggregates, profiles, PROFILE_TAUS, out / "scores.png",
                          f"suite v1, {len(head_fams)} headline families")
        pareto_figure(family_rows(res.episodes), out / "pareto.png")
        for name, hist in res.histories.items():
            history_figure(hist, name, out / f"history_{name}.png")
    return text


def noise_runs(base: SuiteResult, policies: list[str], fams: list[Family], episodes: int, env_kwargs: dict | None,
               split: str, reference: dict, seed_groups: dict[str, list[str]], draws: int, scale: float,
               reps: int = sc.BOOTSTRAP_REPS, seconds: float | None = None, progress: bool = True) -> list[Figures]:
    """The figures of the unperturbed run ``base`` and of ``draws`` reruns of the same episodes with the
    state perturbed after every reset (``agents.noise.perturbation(scale, draw)``, draw = 1..K)."""
    from .noise import perturbation
    runs = [figures(base, fams, reference, seed_groups, reps, seconds)]
    for d in range(1, draws + 1):
        res = run_families(policies, fams, episodes, env_kwargs, split, progress, seconds,
                           after_reset=perturbation(scale, d), desc=f"noise draw {d}/{draws}")
        runs.append(figures(res, fams, reference, seed_groups, reps, seconds))
    return runs
