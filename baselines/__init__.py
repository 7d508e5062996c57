"""Baseline controllers as policies (stable-baselines3 predictor protocol).

    import baselines
    policy = baselines.make("pi_creep", env, threshold=0.04)
    action, _ = policy.predict(obs, episode_start=...)

| name | controller | source |
|---|---|---|
| notch | no compensation | — |
| pi_creep | axle PI creep threshold, 4 %, P 1.5e7, I 2e5 | §3.3.1, §3.4 eq. 3.27; Paper D eq. 9 |
| pi_creep_bogie | one PI per bogie on its largest creep, engaged above 4 %, target 3.5 %, output low-pass 2 ms | Paper A §2, Paper F §2.5 |
| fuzzy | fuzzy torque increments from ds/dt, dμ/dt | §3.3.2 Table 3, eq. 3.18; Paper B |
| fuzzy_smc | fuzzy creep reference + sliding mode | §3.3.3 eq. 3.19–3.25, Table 4; Paper C |
| wear_pi | creep PI + P/A PI, smaller wins | §3.4 eq. 3.28; Paper E |
| wear_pi_retuned | wear_pi with both thresholds × 0.6875 (2.75 %, 23.4 W/mm²), retuned for the env's reward | ours |
| mat_pno | max-adhesion tracking, perturb & observe | classical (not in thesis) |
| mat_sg | max-adhesion tracking, steepest gradient | classical (not in thesis) |
| oracle | privileged reward-optimal quasi-static creep | reference (ours) |
| oracle_force | the oracle with wear_weight 0: the force-maximising reference | reference (ours) |
| planner | privileged receding-horizon search on simulator copies | upper bound (ours) |
"""
from __future__ import annotations

from .base import Controller, NotchOnly
from .fuzzy import Fuzzy, FuzzySMC
from .mat import MATPerturbObserve, MATSteepestGradient
from .oracle import Oracle
from .pi import RETUNED_THRESHOLD_SCALE, PICreep, PICreepBogie, WearPI
from .planner import Planner

BASELINES: dict[str, type[Controller]] = {c.name: c for c in (
    NotchOnly, PICreep, PICreepBogie, Fuzzy, FuzzySMC, WearPI, MATPerturbObserve, MATSteepestGradient, Oracle)}
# Named variants: (baseline, fixed parameters) — the benchmark's extra rows: the thesis' printed
# gains, and wear_pi with its thresholds retuned for the env's reward.
VARIANTS: dict[str, tuple[str, dict]] = {"pi_creep_thesis": ("pi_creep", {"gains": "thesis"}),
                                         "wear_pi_retuned": ("wear_pi", {"threshold_scale": RETUNED_THRESHOLD_SCALE}),
                                         "oracle_force": ("oracle", {"wear_weight": 0.0})}
# Variants that are references, not competitors: built by ``make``, outside NAMES (suite v1's default
# run stays as it was); suite v2's benchmark runs them for its engineer figures.
REFERENCE_VARIANTS = ("oracle_force",)
NAMES = (*BASELINES, *(v for v in VARIANTS if v not in REFERENCE_VARIANTS))
# Privileged references far slower than real time, outside NAMES: built by ``make`` and run by
# the benchmark only when named (``python -m agents.benchmark --baselines planner ...``).
PLANNERS: dict[str, type] = {Planner.name: Planner}


def controller_of(name: str) -> str:
    """The baseline a name builds: itself, or the baseline a variant fixes parameters of."""
    return VARIANTS[name][0] if name in VARIANTS else name


def has_gain_sets(name: str) -> bool:
    """Whether baseline ``name`` takes ``gains="designed" | "thesis"`` (the feedback baselines)."""
    import inspect
    return name in BASELINES and "gains" in inspect.signature(BASELINES[name]).parameters


def make(name: str, env, tuning: str | None = None, **params) -> Controller:
    """Build baseline ``name`` for ``env`` (single, vector or SB3 adapter); unknown names
    raise ``ValueError`` listing the valid ones, unknown parameters ``TypeError``.

    With the default ``gains="designed"`` the parameters tuned by ``python -m baselines.tune``
    are the defaults and ``params`` override them: ``tuning=None`` reads the set tuned on the v0
    evaluation suite (``baselines/tuned/NAME.json``), ``tuning="v1"`` the set tuned on suite v1's
    tuning seeds (``baselines/tuned/v1/``; a variant's own file there overrides its fixed
    parameters).  With ``gains="thesis"`` the code defaults (the thesis' printed gains) apply."""
    from .tuned_params import load_tuned
    variant = name if name in VARIANTS else None
    fixed: dict = {}
    if variant:
        name, fixed = VARIANTS[variant]
    if name in PLANNERS:
        return PLANNERS[name](env, **{**fixed, **params})
    try:
        cls = BASELINES[name]
    except KeyError:
        raise ValueError(f"unknown baseline {name!r}; valid: {[*NAMES, *PLANNERS]}") from None
    if {**fixed, **params}.get("gains", "designed") == "designed":
        own = load_tuned(variant, tuning) if variant else {}
        params = {**load_tuned(name, tuning), **fixed, **own, **params}
    else:
        params = {**fixed, **params}
    return cls(env, **params)


__all__ = ["BASELINES", "NAMES", "PLANNERS", "REFERENCE_VARIANTS", "VARIANTS", "Controller", "has_gain_sets", "make"]
