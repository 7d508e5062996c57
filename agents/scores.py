"""Normalized scores of the benchmark suite v1, aggregated with rliable, and the headroom table.

Per episode e of family f (the same seeds for every policy):

    R_ref(e)  = max(stored planner returns, oracle, every policy run on e)     best known (agents/reference.py)
    R_low(e)  = return of ``LOW_POLICY`` (``pi_creep`` with the thesis' printed gains) on e
    score     = (R − R_low) / (R_ref − R_low),   1 = the best known, 0 = the thesis' controller

R is the mean reward per step.  An episode whose span R_ref − R_low is below ``MIN_SPAN`` (every
controller ties: the envelope binds) has no score; a policy whose train stalls (stops or rolls
back) scores min(score, 0) on that episode.  Aggregates follow Agarwal et al. (2021, "Deep RL at the
edge of the statistical precipice", the rliable library): interquartile mean (IQM) over the
episodes × training seeds of the headline families, 95 % stratified bootstrap confidence intervals
(episodes resampled within each family), performance profiles and the probability of improvement.
"""
from __future__ import annotations

from typing import Any

import numpy as np

LOW_POLICY = "pi_creep_thesis"   # R_low: the thesis' creep controller with its printed gains
PRIVILEGED = ("oracle", "oracle_force", "planner")  # read the true friction or the simulator: references, not competitors
MIN_SPAN = 1e-3                  # mean reward per step; below it an episode cannot tell controllers apart
BOOTSTRAP_REPS = 2000
BOOTSTRAP_SEED = 0
CONFIDENCE = 0.95


def episode_key(r: dict[str, Any]) -> tuple[str, str, int]:
    return r["family"], r["scenario"], int(r["seed"])


def add_scores(episodes: list[dict[str, Any]], reference: dict | None = None, seconds: dict | None = None) -> dict:
    """Add ``reference`` (R_ref), ``regret`` (R_ref − R) and ``score`` to every episode row; returns the
    per-episode reference details {key: {"best": R_ref, "by": policy or 'planner', "planner": ...}}.

    ``reference``: ``agents.reference.load_reference`` rows by (family, scenario, seed, seconds);
    ``seconds``: episode length per family (to find the stored row)."""
    reference = reference or {}
    by_key: dict[tuple, list[dict]] = {}
    for r in episodes:
        by_key.setdefault(episode_key(r), []).append(r)
    details = {}
    for key, rows in by_key.items():
        stored = reference.get((*key, float((seconds or {}).get(key[0], np.nan))))
        cands = {r["policy"]: r["mean_reward"] for r in rows}
        if stored:
            cands["planner (stored)"] = float(np.nanmax([stored["planner"], stored["planner_2x"]]))
        by = max(cands, key=cands.get)
        best = cands[by]
        low = cands.get(LOW_POLICY)
        details[key] = {"best": best, "by": by, "stored": stored, "low": low}
        for r in rows:
            r["reference"] = best
            r["regret"] = best - r["mean_reward"]
            if low is None or best - low < MIN_SPAN:
                r["score"] = float("nan")
            else:
                s = (r["mean_reward"] - low) / (best - low)
                r["score"] = min(s, 0.0) if r.get("stalled", 0.0) > 0 else s
    return details


def score_matrix(episodes: list[dict[str, Any]], members: list[str], families: list[str]) -> np.ndarray | None:
    """(runs, families) normalized scores of ``members`` (training seeds of one config, or one
    baseline): runs = episodes × members.  Episodes without a score (no span: the same episodes for
    every policy) are left out, and every family is cut to the smallest count left, so that the matrix
    is rectangular as rliable needs; ``None`` when a family has no scored episode or a member lacks one."""
    cols = []
    for fam in families:
        per = [[r["score"] for r in episodes if r["policy"] == m and r["family"] == fam] for m in members]
        if not all(per) or len({len(p) for p in per}) != 1:
            return None
        keep = np.all(np.isfinite(np.array(per)), axis=0)  # an episode every member has a score on
        cols.append([v for p in per for v, k in zip(p, keep) if k])
    n = min(len(c) for c in cols)
    if n == 0:
        return None
    per_member = [len(c) // len(members) for c in cols]
    m_n = min(per_member)
    cols = [[v for i in range(len(members)) for v in c[i * k:i * k + m_n]] for c, k in zip(cols, per_member)]
    return np.array(cols).T


def _quiet(fn, *args, seed: int = BOOTSTRAP_SEED, **kwargs):
    """rliable's call, reproducible: its stratified bootstrap draws from NumPy's global stream
    (``np.random.choice``), so that stream is seeded for the call and restored after; arch's
    FutureWarning about the RandomState we also pass is silenced."""
    import warnings
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="random_state is deprecated", category=FutureWarning)
            return fn(*args, **kwargs)
    finally:
        np.random.set_state(state)


def iqm(scores: np.ndarray) -> float:
    """Interquartile mean of every entry: rliable's ``metrics.aggregate_iqm``
    (``scipy.stats.trim_mean(x, 0.25, axis=None)``), vectorised: SciPy's wrapper costs ≈ 0.6 ms a
    call, and the bootstrap calls it thousands of times (tests/test_suite_v1.py compares the two)."""
    x = np.sort(np.asarray(scores, dtype=np.float64), axis=None)
    k = int(0.25 * x.size)
    return float(x[k:x.size - k].mean())


def _iqm(scores: np.ndarray) -> np.ndarray:
    return np.array([iqm(scores)])


def interval(matrix: np.ndarray, reps: int = BOOTSTRAP_REPS, seed: int = BOOTSTRAP_SEED) -> tuple[float, float, float]:
    """(IQM, CI low, CI high) of a (runs, tasks) score matrix, stratified bootstrap (rliable)."""
    from rliable import library as rly
    point, ci = _quiet(rly.get_interval_estimates, {"x": matrix}, _iqm, reps=reps, seed=seed, confidence_interval_size=CONFIDENCE,
                                           random_state=np.random.RandomState(seed))
    return float(point["x"][0]), float(ci["x"][0, 0]), float(ci["x"][1, 0])


def probability_of_improvement(x: np.ndarray, y: np.ndarray, reps: int = BOOTSTRAP_REPS,
                               seed: int = BOOTSTRAP_SEED) -> tuple[float, float, float]:
    """P(X > Y) over (runs, tasks) matrices (rliable's Mann–Whitney form), with its 95 % CI."""
    from rliable import library as rly
    from rliable import metrics
    point, ci = _quiet(rly.get_interval_estimates, {"xy": (x, y)}, metrics.probability_of_improvement, reps=reps,
                       seed=seed,
                                           confidence_interval_size=CONFIDENCE,
                                           random_state=np.random.RandomState(seed))
    lo, hi = np.ravel(ci["xy"])
    return float(np.ravel(point["xy"])[0]), float(lo), float(hi)


def policy_groups(episodes: list[dict[str, Any]], seed_groups: dict[str, list[str]]) -> dict[str, list[str]]:
    """Every policy alone, then each group of training seeds as one entry."""
    pols = list(dict.fromkeys(r["policy"] for r in episodes))
    return {**{p: [p] for p in pols}, **seed_groups}


def aggregate(episodes: list[dict[str, Any]], families: list[str], seed_groups: dict[str, list[str]],
              reps: int = BOOTSTRAP_REPS) -> list[dict[str, Any]]:
    """Per policy (and seed group): IQM and CI over ``families``, and per family; sorted by IQM."""
    out = []
    for name, members in policy_groups(episodes, seed_groups).items():
        m = score_matrix(episodes, members, families)
        if m is None:
            continue
        row: dict[str, Any] = {"policy": name, "runs": m.shape[0]}
        row["iqm"], row["ci_low"], row["ci_high"] = interval(m, reps)
        row["mean_score"] = float(m.mean())
        for j, fam in enumerate(families):
            row[fam] = interval(m[:, j:j + 1], reps)
        out.append(row)
    return sorted(out, key=lambda r: -r["iqm"])


def headroom(episodes: list[dict[str, Any]], details: dict, family_names: list[str]) -> list[dict[str, Any]]:
    """Per family: best non-privileged policy by mean reward, the reference's mean, the gap."""
    out = []
    for fam in family_names:
        sel = [r for r in episodes if r["family"] == fam]
        if not sel:
            continue
        pols = [p for p in dict.fromkeys(r["policy"] for r in sel) if p not in PRIVILEGED]
        means = {p: float(np.mean([r["mean_reward"] for r in sel if r["policy"] == p])) for p in pols}
        best = max(means, key=means.get) if means else None
        keys = [k for k in details if k[0] == fam]
        ref = float(np.mean([details[k]["best"] for k in keys]))
        oracle = [r["mean_reward"] for r in sel if r["policy"] == "oracle"]
        stored = [details[k]["stored"] for k in keys if details[k]["stored"]]
        row = {"family": fam, "best_policy": best, "best": means.get(best, float("nan")), "reference": ref,
               "oracle": float(np.mean(oracle)) if oracle else float("nan"),
               "gap": (ref - means[best]) / abs(ref) if best and ref else float("nan"),
               "episodes": len(keys), "stored": len(stored),
               "beats_planner": sum(1 for k in keys if details[k]["stored"] and details[k]["by"] not in
                                    ("planner (stored)", *PRIVILEGED)),
               "by": {b: sum(1 for k in keys if details[k]["by"] == b) for b in {details[k]["by"] for k in keys}}}
        both = [s for s in stored if np.isfinite(s["planner_2x"])]
        if both:
            one = np.mean([s["planner"] for s in both])
            two = np.mean([s["planner_2x"] for s in both])
            row["convergence"] = float(abs(two - one) / max(abs(two), 1e-12))
            row["convergence_episodes"] = len(both)
        if stored:
            row["planner_s"] = float(np.mean([s["wall_s"] for s in stored]))
        out.append(row)
    return out


def performance_profile(episodes: list[dict[str, Any]], families: list[str], groups: dict[str, list[str]],
                        taus: np.ndarray, reps: int = BOOTSTRAP_REPS) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Fraction of runs with score > τ (rliable's run-score profile) and its 95 % CI, per policy."""
    from rliable import library as rly
    mats = {n: m for n, mem in groups.items() if (m := score_matrix(episodes, mem, families)) is not None}
    prof, cis = _quiet(rly.create_performance_profile, mats, taus, reps=reps)
    return {n: (prof[n], cis[n]) for n in mats}
