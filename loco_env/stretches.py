"""Randomised rail-condition stretches where adhesion, not the notch envelope, limits traction.

The generators of the benchmark suite v1's families (``loco_env/suite.py``).  Each draws, from
the episode's own ``numpy.random.Generator``:

* the initial speed U(``speed_kmh``) km/h and the notch from ``notches``;
* the track ahead as consecutive stretches: lengths U(``stretch_m``) m, each stretch's condition
  drawn from ``kinds`` with ``weights`` — the Polach presets (``wet``, ``fm``, ``oil``, ``dry``
  with μ0 × U(0.8, 1.2) per episode) or ``leaf`` (the μ0 family of ``ContactCondition.from_mu0``
  with μ0 U(``leaf_mu0``) to 0.01, Polach 2005's interpolation); a change between two stretches
  is blended over ``transition_m`` m (a mixed patch; 0, a sharp change, by default);
* or, with ``field_cell_m`` > 0, a **correlated random μ0 field** along the track instead: one
  condition per cell of ``field_cell_m`` m from the μ0 family, with log μ0 a stationary AR(1)
  sequence (an Ornstein–Uhlenbeck process sampled at the cells) of mean log(``field_mu0``),
  standard deviation ``field_sigma`` and correlation exp(−Δx / ``field_correlation_m``), clipped
  to ``field_clip`` and rounded to 0.01.

The stretches cover the distance the locomotive can travel in the episode (the initial speed
plus ``MAX_ACCELERATION`` over the whole duration), so no axle runs past the last one.  Every
number below is a choice of ours, not the thesis' (docs/model.md, interpretation 51); the
thesis' own cases stay in ``scenarios.THESIS_CASES``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .params import CONDITIONS, ContactCondition
from .track import FrictionMap

KMH = 1.0 / 3.6
MAX_ACCELERATION = 0.15  # m/s², above the locomotive's notch-8 acceleration with its train on dry rail
DRY_MU0_SPREAD = 0.2     # dry μ0 × U(1 − s, 1 + s) per episode (as the env's random scenarios)
MU0_DECIMALS = 2         # leaf and field μ0 to 0.01: a finite set of curves (the oracle tabulates each one)


@dataclass(frozen=True)
class StretchSpec:
    """Parameters of one stretch generator (units in the names: km/h, m)."""

    speed_kmh: tuple[float, float]
    notches: tuple[int, ...] = (8,)
    kinds: tuple[str, ...] = ("dry", "wet", "fm", "leaf")
    weights: tuple[float, ...] = (0.25, 0.25, 0.25, 0.25)
    stretch_m: tuple[float, float] = (20.0, 150.0)
    leaf_mu0: tuple[float, float] = (0.05, 0.12)
    transition_m: float = 0.0
    field_cell_m: float = 0.0
    field_mu0: float = 0.2
    field_sigma: float = 0.45
    field_correlation_m: float = 25.0
    field_clip: tuple[float, float] = (0.05, 0.45)
    notch_change_s: tuple[float, float] = (0.0, 0.0)
    """With a positive range: the driver moves the notch every U(range) s to another of ``notches``
    (``notch_schedule``); (0, 0), the default, keeps the initial notch and draws nothing more."""

    def __post_init__(self) -> None:
        if len(self.kinds) != len(self.weights) or not math.isclose(sum(self.weights), 1.0):
            raise ValueError(f"StretchSpec weights {self.weights} must be one per kind {self.kinds} and sum to 1")
        unknown = [k for k in self.kinds if k != "leaf" and k not in CONDITIONS]
        if unknown:
            raise ValueError(f"StretchSpec kinds {unknown} are not conditions; valid: {[*CONDITIONS, 'leaf']}")
        if not (0.0 <= self.speed_kmh[0] <= self.speed_kmh[1]):
            raise ValueError(f"StretchSpec speed_kmh must be an ordered non-negative range, got {self.speed_kmh}")
        lo, hi = self.notch_change_s
        if not (lo == hi == 0.0 or 0.0 < lo <= hi) or (hi > 0.0 and len(self.notches) < 2):
            raise ValueError(f"StretchSpec notch_change_s must be (0, 0) or an ordered positive range with two or "
                             f"more notches, got {self.notch_change_s} with notches {self.notches}")
        if not (0.0 < self.stretch_m[0] <= self.stretch_m[1]) or self.transition_m > self.stretch_m[0]:
            raise ValueError(f"StretchSpec stretch_m {self.stretch_m} must be positive, ordered and "
                             f"longer than transition_m {self.transition_m}")


def _condition(kind: str, rng: np.random.Generator, spec: StretchSpec, dry: ContactCondition) -> ContactCondition:
    if kind == "leaf":
        return ContactCondition.from_mu0(round(float(rng.uniform(*spec.leaf_mu0)), MU0_DECIMALS))
    return dry if kind == "dry" else CONDITIONS[kind]


def stretch_map(rng: np.random.Generator, spec: StretchSpec, reach: float) -> FrictionMap:
    """Friction map over [0, ``reach``] m drawn as the module docstring says."""
    if spec.field_cell_m > 0.0:
        n = int(math.ceil(reach / spec.field_cell_m)) + 1
        rho = math.exp(-spec.field_cell_m / spec.field_correlation_m)
        z = np.empty(n)
        z[0] = rng.standard_normal()
        for i in range(1, n):  # stationary AR(1): unit variance at every cell
            z[i] = rho * z[i - 1] + math.sqrt(1.0 - rho * rho) * rng.standard_normal()
        mu0 = np.clip(spec.field_mu0 * np.exp(spec.field_sigma * z), *spec.field_clip)
        conds = [ContactCondition.from_mu0(round(float(m), MU0_DECIMALS)) for m in mu0]
        items = [(i * spec.field_cell_m, c) for i, c in enumerate(conds[1:], start=1) if c != conds[i - 1]]
        return FrictionMap.from_list(items, before=conds[0], transition_length=min(spec.transition_m,
                                                                                   spec.field_cell_m))
    dry = CONDITIONS["dry"]
    dry = replace(dry, mu0=dry.mu0 * rng.uniform(1 - DRY_MU0_SPREAD, 1 + DRY_MU0_SPREAD))
    p = np.asarray(spec.weights)
    first = _condition(spec.kinds[int(rng.choice(len(p), p=p))], rng, spec, dry)
    items: list[tuple[float, ContactCondition]] = []
    x = float(rng.uniform(0.0, spec.stretch_m[1]))  # where the locomotive stands in the first stretch
    prev = first
    while x < reach:
        cond = _condition(spec.kinds[int(rng.choice(len(p), p=p))], rng, spec, dry)
        if cond != prev:  # a change of condition starts a new stretch; the same one extends it
            items.append((x, cond))
            prev = cond
        x += float(rng.uniform(*spec.stretch_m))
    return FrictionMap.from_list(items, before=first, transition_length=spec.transition_m)


def stretch_scenario_parts(rng: np.random.Generator, spec: StretchSpec, duration: float
                           ) -> tuple[float, int, FrictionMap]:
    """(initial speed m/s, notch, friction map) of one episode of ``duration`` s."""
    v0 = float(rng.uniform(*spec.speed_kmh)) * KMH
    notch = int(rng.choice(spec.notches))
    reach = v0 * duration + 0.5 * MAX_ACCELERATION * duration ** 2 + 20.0
    return v0, notch, stretch_map(rng, spec, reach)


def notch_schedule(rng: np.random.Generator, spec: StretchSpec, duration: float, notch: int
                   ) -> tuple[tuple[float, int], ...]:
    """(time s, notch) changes of one episode: every U(``notch_change_s``) s the notch moves to
    another of ``notches``, uniformly; empty (and no draw) when the spec keeps its notch."""
    if spec.notch_change_s[1] <= 0.0:
        return ()
    out, t = [], 0.0
    while True:
        t += float(rng.uniform(*spec.notch_change_s))
        if t >= duration:
            return tuple(out)
        notch = int(rng.choice([n for n in spec.notches if n != notch]))
        out.append((t, notch))


# The v1 suite's generators (scenario names for reset(options={"scenario": NAME})).  Speeds: heavy-haul
# running where adhesion limits at notch 8 (docs/model.md, interpretation 51).
STRETCH_SCENARIOS: dict[str, StretchSpec] = {
    # 15–35 km/h on stretches of 20–150 m: wet, friction modifier, leaf-like, dry
    "low_adhesion_mixed": StretchSpec(speed_kmh=(15.0, 35.0)),
    # 5–30 km/h, the condition changing every 3–20 m
    "frequent_changes": StretchSpec(speed_kmh=(5.0, 30.0), stretch_m=(3.0, 20.0)),
    # 5–35 km/h over a correlated μ0 field (2 m cells, 25 m correlation length, μ0 0.05–0.45)
    "mu0_field": StretchSpec(speed_kmh=(5.0, 35.0), field_cell_m=2.0),
    # starting and crawling, 0.5–10 km/h, on low adhesion (no oil)
    "crawling_low_adhesion": StretchSpec(speed_kmh=(0.5, 10.0), kinds=("wet", "fm", "leaf"),
                                         weights=(0.4, 0.3, 0.3), stretch_m=(5.0, 40.0)),
    # the same with oil: the oil preset is fitted to 0–10 % creep (thesis §4.1.2), the reward-optimal
    # creep at crawl speed lies beyond it, so this family is model-dependent and labelled so
    "crawling_oil": StretchSpec(speed_kmh=(0.5, 10.0), kinds=("wet", "oil", "leaf"),
                                weights=(0.3, 0.4, 0.3), stretch_m=(5.0, 40.0)),
    # suite v2 (issue 40): part throttle, notch changes, adhesion below v1's range, blends, a long grade
    "part_throttle": StretchSpec(speed_kmh=(10.0, 35.0), notches=(3, 4, 5, 6, 7)),
    "notch_changes": StretchSpec(speed_kmh=(5.0, 30.0), notches=(2, 3, 4, 5, 6, 7, 8), notch_change_s=(2.0, 6.0)),
    "very_low_adhesion": StretchSpec(speed_kmh=(0.5, 25.0), kinds=("wet", "leaf"), weights=(0.3, 0.7),
                                     stretch_m=(10.0, 80.0), leaf_mu0=(0.02, 0.05)),
    "blends": StretchSpec(speed_kmh=(10.0, 35.0), stretch_m=(20.0, 150.0), transition_m=20.0),
    "long_grade": StretchSpec(speed_kmh=(3.0, 15.0)),
}
