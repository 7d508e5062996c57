"""Suite v2's scores (issue 40): a frozen reference, a stall rule, a small-span rule, and statistics
that count what is independent.

Per episode e of family f (the same seeds for every policy):

    R_ref(e)  = the stored best known return (agents/references/suite_v2/, agents.reference): the maximum
                over the oracle and every planner run stored for e — never a policy of the run
    R_low(e)  = the return of ``LOW_POLICY`` (``pi_creep_thesis``) on e (deterministic: the same on every run)
    span(e)   = max(R_ref − R_low, SPAN_FLOOR_SHARE × median over f's episodes of R_ref − R_low, MIN_SPAN)
    raw       = (R − R_low) / span(e)

A score above 1 (a policy beating the best known value) is kept and counted (``beats_reference``).
The span floor is the stated rule for small spans: an episode where every controller nearly ties
(R_ref − R_low far below the family's typical span) no longer blows small return differences up to
scores of ±3; on an ordinary episode it changes nothing.

Stall rule: an episode that did not stall scores max(raw, ``SCORE_FLOOR``); a stalled one scores
``STALL_SCORE`` − ``STALL_SPIN_PENALTY`` × (its wheel spin at standstill / its length) — below every
episode that did not stall, and among stalled ones the more spinning the lower.

Statistics: the point estimate is the interquartile mean (IQM) over every (training seed, episode)
score of a policy group over the families of an aggregate (Agarwal et al. 2021); its 95 % CI comes
from a **two-level bootstrap** — training seeds resampled with replacement, and within each family
the episodes resampled with replacement, the same episodes for every seed (they share them).  Two
policies compare **paired** on the same episodes: per bootstrap resample both are evaluated on the
same resampled episodes (seeds resampled per policy), giving the IQM difference and the probability
of improvement P(X > Y) = mean over families and episodes of P(a seed of X beats a seed of Y on that
episode), ties ½, each with its CI.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from .scores import BOOTSTRAP_REPS, BOOTSTRAP_SEED, CONFIDENCE, LOW_POLICY, MIN_SPAN, episode_key, iqm

SPAN_FLOOR_SHARE = 0.25   # an episode's span is at least this share of its family's median span
SCORE_FLOOR = -1.0        # a non-stalled episode scores at least this (one span below the thesis' controller)
STALL_SCORE = -1.5        # a stalled episode scores at most this ...
STALL_SPIN_PENALTY = 0.5  # ... minus this × its share of the episode spinning at standstill


def add_scores(episodes: list[dict[str, Any]], reference: dict, seconds: dict[str, float]) -> dict:
    """Add ``reference`` (R_ref), ``regret``, ``span``, ``score`` and ``beats_reference`` to every
    episode row (``score`` NaN where the reference or ``LOW_POLICY`` is missing); returns per episode
    key {"best", "low", "span", "stored"}.  ``reference``: ``agents.reference.load_reference`` rows;
    ``seconds``: episode length per family (to find the stored row)."""
    by_key: dict[tuple, list[dict]] = {}
    for r in episodes:
        by_key.setdefault(episode_key(r), []).append(r)
    details: dict[tuple, dict] = {}
    for key, rows in by_key.items():
        stored = reference.get((*key, float(seconds.get(key[0], np.nan))))
        low = next((r["mean_reward"] for r in rows if r["policy"] == LOW_POLICY), None)
        best = stored["best"] if stored else float("nan")
        details[key] = {"best": best, "low": float("nan") if low is None else low, "stored": stored}
    for fam in dict.fromkeys(k[0] for k in details):
        spans = [d["best"] - d["low"] for k, d in details.items() if k[0] == fam]
        finite = [s for s in spans if np.isfinite(s)]
        floor = max(SPAN_FLOOR_SHARE * float(np.median(finite)), MIN_SPAN) if finite else MIN_SPAN
        for k, d in details.items():
            if k[0] == fam:
                d["span"] = max(d["best"] - d["low"], floor)
                d["span_floored"] = bool(d["best"] - d["low"] < floor)
    for key, rows in by_key.items():
        d = details[key]
        for r in rows:
            r["reference"] = d["best"]
            r["regret"] = d["best"] - r["mean_reward"]
            r["beats_reference"] = float(r["mean_reward"] > d["best"])
            r["span"] = d["span"]
            r["score"] = episode_score(r["mean_reward"], d["low"], d["span"], r.get("stalled", 0.0) > 0,
                                       r.get("spin_time_s", 0.0) / max(float(seconds.get(key[0], 1.0)), 1e-9))
    return details


def episode_score(ret: float, low: float, span: float, stalled: bool, spin_share: float) -> float:
    """The score of one episode (module docstring): NaN without R_low or R_ref."""
    if not (np.isfinite(low) and np.isfinite(span)):
        return float("nan")
    if stalled:
        return STALL_SCORE - STALL_SPIN_PENALTY * min(max(spin_share, 0.0), 1.0)
    return max((ret - low) / span, SCORE_FLOOR)


# -- the tensors the statistics resample ---------------------------------------------------------------
def score_tensors(episodes: list[dict[str, Any]], members: list[str], families: list[str]
                  ) -> list[np.ndarray] | None:
    """Per family a (members, episodes) array of scores, episodes in seed order and common to every
    member (those where every member has a finite score); ``None`` if a member lacks a family."""
    out = []
    for fam in families:
        per = []
        for m in members:
            rows = sorted((r for r in episodes if r["policy"] == m and r["family"] == fam), key=lambda r: int(r["seed"]))
            per.append({int(r["seed"]): r["score"] for r in rows})
        if not all(per):
            return None
        seeds = sorted(set.intersection(*(set(p) for p in per)))
        arr = np.array([[p[s] for s in seeds] for p in per], dtype=np.float64)
        keep = np.all(np.isfinite(arr), axis=0)
        if not keep.any():
            return None
        out.append(arr[:, keep])
    return out


def _seed_draws(rng: np.random.Generator, n_seeds: int, reps: int) -> np.ndarray:
    return rng.integers(0, n_seeds, (reps, n_seeds)) if n_seeds > 1 else np.zeros((reps, 1), np.int64)


def _batched_iqm(x: np.ndarray) -> np.ndarray:
    """IQM of each row of (reps, n) — ``scores.iqm`` row by row."""
    x = np.sort(x, axis=1)
    k = int(0.25 * x.shape[1])
    return x[:, k:x.shape[1] - k].mean(axis=1)


def _resampled(tensors: list[np.ndarray], seed_idx: np.ndarray, ep_idx: list[np.ndarray]) -> np.ndarray:
    """(reps, seeds × episodes summed over families) scores of each bootstrap resample."""
    parts = []
    for t, e in zip(tensors, ep_idx):
        # t[seed_idx] (reps, S, E); then the episodes of each rep: (reps, S, E)
        sel = t[seed_idx]
        parts.append(np.take_along_axis(sel, e[:, None, :].repeat(sel.shape[1], axis=1), axis=2)
                     .reshape(len(seed_idx), -1))
    return np.concatenate(parts, axis=1)


def _episode_draws(rng: np.random.Generator, tensors: list[np.ndarray], reps: int) -> list[np.ndarray]:
    return [rng.integers(0, t.shape[1], (reps, t.shape[1])) for t in tensors]


def _ci(values: np.ndarray) -> tuple[float, float]:
    a = 100 * (1 - CONFIDENCE) / 2
    return float(np.percentile(values, a)), float(np.percentile(values, 100 - a))


def interval(tensors: list[np.ndarray], reps: int = BOOTSTRAP_REPS, seed: int = BOOTSTRAP_SEED
             ) -> tuple[float, float, float]:
    """(IQM, CI low, CI high) over every score of ``tensors``, two-level bootstrap (module docstring)."""
    rng = np.random.default_rng(seed)
    point = iqm(np.concatenate([t.ravel() for t in tensors]))
    boot = _batched_iqm(_resampled(tensors, _seed_draws(rng, tensors[0].shape[0], reps),
                                   _episode_draws(rng, tensors, reps)))
    return (point, *_ci(boot))


def _poi(x: list[np.ndarray], y: list[np.ndarray]) -> np.ndarray:
    """P(X > Y) per bootstrap row from resampled (reps, Sx, E) / (reps, Sy, E) arrays per family."""
    per_family = []
    for a, b in zip(x, y):
        gt = (a[:, :, None, :] > b[:, None, :, :]).mean(axis=(1, 2))
        eq = (a[:, :, None, :] == b[:, None, :, :]).mean(axis=(1, 2))
        per_family.append((gt + 0.5 * eq).mean(axis=1))
    return np.mean(per_family, axis=0)


def paired(x: list[np.ndarray], y: list[np.ndarray], reps: int = BOOTSTRAP_REPS, seed: int = BOOTSTRAP_SEED,
           pair_seeds: bool = False) -> dict[str, tuple[float, float, float]]:
    """X against Y on the same episodes (per family the same episode columns): ``iqm_difference``
    IQM(X) − IQM(Y) and ``poi`` P(X > Y), each (point, CI low, CI high) from a paired two-level
    bootstrap: each resample draws one set of episodes for both, the seeds of each policy apart —
    or, ``pair_seeds``, one draw of seed rows for both (row i of X was trained from row i of Y, e.g. a
    PPO seed warm-started from that seed's student: the students' spread then cancels as the episodes' does in the
    IQM difference; ``poi`` still compares every resampled X seed with every Y seed)."""
    if [t.shape[1] for t in x] != [t.shape[1] for t in y]:
        raise ValueError("paired comparison needs the same episodes per family")
    if pair_seeds and x[0].shape[0] != y[0].shape[0]:
        raise ValueError(f"pair_seeds needs as many X seeds as Y seeds, got {x[0].shape[0]} and {y[0].shape[0]}")
    rng = np.random.default_rng(seed)
    ep = _episode_draws(rng, x, reps)
    sx = _seed_draws(rng, x[0].shape[0], reps)
    sy = sx if pair_seeds else _seed_draws(rng, y[0].shape[0], reps)
    diff = _batched_iqm(_resampled(x, sx, ep)) - _batched_iqm(_resampled(y, sy, ep))
    rx = [np.take_along_axis(t[sx], e[:, None, :].repeat(sx.shape[1], axis=1), axis=2) for t, e in zip(x, ep)]
    ry = [np.take_along_axis(t[sy], e[:, None, :].repeat(sy.shape[1], axis=1), axis=2) for t, e in zip(y, ep)]
    poi = _poi(rx, ry)
    point_diff = iqm(np.concatenate([t.ravel() for t in x])) - iqm(np.concatenate([t.ravel() for t in y]))
    point_poi = float(_poi([t[None] for t in x], [t[None] for t in y])[0])
    return {"iqm_difference": (float(point_diff), *_ci(diff)), "poi": (point_poi, *_ci(poi))}


def common_episodes(a: list[np.ndarray] | None, b: list[np.ndarray] | None, episodes: list[dict], ma: list[str],
                    mb: list[str], families: list[str]) -> tuple[list[np.ndarray], list[np.ndarray]] | None:
    """The tensors of two groups cut to the episodes both have (``score_tensors`` of the union)."""
    both = score_tensors(episodes, [*ma, *mb], families)
    if a is None or b is None or both is None:
        return None
    return [t[:len(ma)] for t in both], [t[len(ma):] for t in both]


def aggregate(episodes: list[dict[str, Any]], families: list[str], groups: dict[str, list[str]],
              reps: int = BOOTSTRAP_REPS) -> list[dict[str, Any]]:
    """Per policy group: seeds, runs, IQM and CI over ``families``, mean score, episodes beating the
    reference; sorted by IQM."""
    out = []
    for name, members in groups.items():
        t = score_tensors(episodes, members, families)
        if t is None:
            continue
        row: dict[str, Any] = {"policy": name, "seeds": len(members), "runs": int(sum(x.size for x in t))}
        row["iqm"], row["ci_low"], row["ci_high"] = interval(t, reps)
        row["mean_score"] = float(np.mean(np.concatenate([x.ravel() for x in t])))
        row["beats_reference"] = int(sum(r["beats_reference"] for r in episodes
                                         if r["policy"] in members and r["family"] in families))
        out.append(row)
    return sorted(out, key=lambda r: -r["iqm"])
