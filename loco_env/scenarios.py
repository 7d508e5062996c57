"""Thesis scenarios expressed as friction maps, and the random scenario generator.

The thesis switches the contact condition when the locomotive reaches a given
speed.  §4.2 and Papers B, C and F switch **all axles at once** ("the change of
contact conditions is considered to be triggered by speed", dry → wet at 11 km/h,
→ dry at 12.5 km/h; Fig. 32 "simultaneous change"): those cases use a
speed-triggered ``FrictionMap`` (``trigger="speed"``), so every policy meets the
change at the thesis' speed.  §4.3.2 (Paper E, the wear cases) switches "the first
axle at a certain speed and sequentially the rest of axles": those use spatial
patches placed by ``adhesion_limited_map`` — a quasi-static run in which every axle
delivers min(its share of the notch envelope, the peak of its Polach curve under the
condition at its own position), i.e. what an ideal adhesion controller achieves; the
first patch starts where the leading axle is when the body reaches the first speed,
and each axle then meets it at its own position.  The same spatial placement of the
§4.2 cases is kept as ``thesis_*_speed_spatial``.  ``scenario_from_options`` turns the
env's reset options into a scenario.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from .params import CONDITIONS, ContactCondition, ModelParams
from .physics.drive import check_notch
from .stretches import STRETCH_SCENARIOS, notch_schedule, stretch_scenario_parts
from .track import FrictionMap

KMH = 1.0 / 3.6


@dataclass(frozen=True)
class CoreScenario:
    """Initial speed (m/s), notch, duration (s), friction map and the driver's notch changes
    (``notch_schedule``: (time s, notch) pairs, applied from the first control period that starts
    at or after the time; empty: the notch stays)."""

    name: str
    initial_speed: float
    notch: int
    duration: float
    friction: FrictionMap
    notch_schedule: tuple[tuple[float, int], ...] = ()


def adhesion_limited_map(params: ModelParams, initial_speed: float, notch: int,
                         switches: list[tuple[float, str]], first: str = "dry",
                         max_time: float = 300.0, dt: float = 0.01) -> FrictionMap:
    """Friction map whose patches start where an adhesion-limited quasi-static run reaches
    each speed (m/s): M_eff dV/dt = Σ_j min(F_env(V)/6, max_s F_j(s, V)), M_eff including
    the wheelset inertia, F_j the two-wheel Polach force at the static axle load."""
    from .physics.contact import polach_force_numpy
    from .physics.drive import tractive_envelope_numpy
    lo = params.loco
    m_eff = lo.total_mass + params.train.mass + 6 * lo.axle_inertia / lo.wheel_radius ** 2
    q = lo.weight / 6
    offsets = np.asarray(lo.axle_offsets())
    creep = np.concatenate([np.linspace(0, 0.1, 401)[1:], np.linspace(0.1, 1.0, 91)[1:]])
    conds = [ContactCondition.preset(first)] + [ContactCondition.preset(c) for _, c in switches]
    items: list[tuple[float, str]] = []
    v, x, t = initial_speed, 0.0, 0.0
    for target, cond in switches:
        while v < target:
            if t > max_time:
                raise ValueError(f"notch {notch} from {initial_speed * 3.6:.1f} km/h does not reach "
                                 f"{target * 3.6:.2f} km/h within {max_time} s")
            fmap = FrictionMap.from_list(items, before=first)
            share = float(tractive_envelope_numpy(v, notch, params.drive)) / 6
            peak = {c: float(np.max(2 * polach_force_numpy(creep, v, q / 2, c, params.contact))) for c in conds}
            force = sum(min(share, peak[fmap.condition_at(x - off)]) for off in offsets)
            v += force / m_eff * dt
            x += v * dt
            t += dt
        items.append((x, cond))
    return FrictionMap.from_list(items, before=first)


def thesis_low_speed(params: ModelParams | None = None, duration: float = 10.0) -> CoreScenario:
    """Notch 8 from 10 km/h; all axles dry → wet when the body reaches 11 km/h, → dry at 12.5 km/h (§4.2)."""
    return thesis_scenario("thesis_low_speed", params, duration)


# Thesis cases: (initial speed km/h, notch, [(switch speed km/h, condition), ...], trigger).
# Speeds: §4.2 / Papers B, C, F (dry → wet, all axles at once: trigger "speed"); Paper E / §4.3.2
# (dry → FM, axle after axle: "position", patches placed by adhesion_limited_map).  Initial speeds
# of the medium and high cases are not printed; 50 and 119 km/h reach the first switch after
# ≈ 6–7 s (docs/model.md, interpretation list).
_LOW, _MEDIUM, _HIGH = ((11.0, "wet"), (12.5, "dry")), ((51.0, "wet"), (52.5, "dry")), ((119.5, "wet"), (120.0, "dry"))
THESIS_CASES: dict[str, tuple[float, int, tuple[tuple[float, str], ...], str]] = {
    "thesis_low_speed": (10.0, 8, _LOW, "speed"),
    "thesis_medium_speed": (50.0, 8, _MEDIUM, "speed"),
    "thesis_high_speed": (119.0, 8, _HIGH, "speed"),
    "thesis_wear_low_speed": (10.0, 8, ((11.0, "fm"), (12.5, "dry")), "position"),
    "thesis_wear_high_speed": (119.0, 8, ((119.5, "fm"), (120.0, "dry")), "position"),
    # the §4.2 cases with spatial patches (each axle meets the wet patch at its own position)
    "thesis_low_speed_spatial": (10.0, 8, _LOW, "position"),
    "thesis_medium_speed_spatial": (50.0, 8, _MEDIUM, "position"),
    "thesis_high_speed_spatial": (119.0, 8, _HIGH, "position"),
}
# The thesis' cases as the thesis ran them (the benchmark suite); the *_spatial variants are extra.
THESIS_SUITE: tuple[str, ...] = tuple(n for n in THESIS_CASES if not n.endswith("_spatial"))
# "random": the env default; "random_low_speed_mix": the same generator, but half the draws start at
# 1–30 km/h, where the creep controllers work (a training distribution, see random_scenario)
RANDOM_FAMILIES: tuple[str, ...] = ("random", "random_low_speed_mix")
# the benchmark suite v1's stretch generators (loco_env/stretches.py), drawn from the copy's stream as "random"
SCENARIO_NAMES: tuple[str, ...] = tuple(THESIS_CASES) + RANDOM_FAMILIES + tuple(STRETCH_SCENARIOS)


def check_scenario_name(name: str) -> str:
    if name not in SCENARIO_NAMES:
        raise ValueError(f"unknown scenario {name!r}; valid: {list(SCENARIO_NAMES)}")
    return name


@lru_cache(maxsize=32)
def thesis_scenario(name: str, params: ModelParams | None, duration: float) -> CoreScenario:
    """A named thesis case: all-axle speed-triggered changes, or spatial patches placed by
    ``adhesion_limited_map`` (cached per params)."""
    if name not in THESIS_CASES:
        raise ValueError(f"unknown thesis scenario {name!r}; valid: {list(THESIS_CASES)}")
    params = params or ModelParams()
    v0, notch, switches, trigger = THESIS_CASES[name]
    changes = [(v * KMH, c) for v, c in switches]
    fmap = (FrictionMap.from_list(changes, trigger="speed") if trigger == "speed"
            else adhesion_limited_map(params, v0 * KMH, notch, changes))
    return CoreScenario(name, v0 * KMH, notch, duration, fmap)


# Random scenario generator (env default): ranges of issue #3 §5.
RANDOM_SPEED_KMH = (5.0, 110.0)
RANDOM_LOW_SPEED_KMH = (1.0, 30.0)  # "random_low_speed_mix": half the initial speeds from here
RANDOM_NOTCHES = (5, 6, 7, 8)
RANDOM_PATCH_LENGTH_M = (5.0, 300.0)
RANDOM_MAX_PATCHES = 3
RANDOM_DRY_MU0_SPREAD = 0.2
RANDOM_LEAF_MU0 = (0.05, 0.12)
RANDOM_PATCH_KINDS = ("wet", "fm", "oil", "leaf")


def random_scenario(rng: np.random.Generator, duration: float, low_speed_mix: bool = False) -> CoreScenario:
    """Initial speed 5–110 km/h, notch 5–8, dry rail with μ0 × U(0.8, 1.2) and 1–3
    low-adhesion patches (wet, FM, oil or leaf-like μ0 0.05–0.12) of 5–300 m, starting
    where the locomotive will be within the first 80 % of the episode.  ``low_speed_mix``
    (scenario ``random_low_speed_mix``): with probability 1/2 the initial speed is drawn from
    1–30 km/h instead (one extra draw first; the rest of the generator is the same)."""
    low = low_speed_mix and rng.uniform() < 0.5
    v0 = rng.uniform(*(RANDOM_LOW_SPEED_KMH if low else RANDOM_SPEED_KMH)) * KMH
    notch = int(rng.choice(RANDOM_NOTCHES))
    dry = CONDITIONS["dry"]
    base = replace(dry, mu0=dry.mu0 * rng.uniform(1 - RANDOM_DRY_MU0_SPREAD, 1 + RANDOM_DRY_MU0_SPREAD))
    reach = max(v0 * duration * 0.8, 20.0)
    n_patch = int(rng.integers(1, RANDOM_MAX_PATCHES + 1))
    starts = np.sort(rng.uniform(1.0, reach, n_patch))
    items: list[tuple[float, ContactCondition]] = []
    end = -np.inf
    for start in starts:
        start = max(start, end + 1.0)
        kind = RANDOM_PATCH_KINDS[int(rng.integers(len(RANDOM_PATCH_KINDS)))]
        cond = (ContactCondition.from_mu0(round(float(rng.uniform(*RANDOM_LEAF_MU0)), 4)) if kind == "leaf"
                else CONDITIONS[kind])
        length = rng.uniform(*RANDOM_PATCH_LENGTH_M)
        items += [(float(start), cond), (float(start + length), base)]
        end = start + length
    name = "random_low_speed_mix" if low_speed_mix else "random"
    return CoreScenario(name, v0, notch, duration, FrictionMap.from_list(items, before=base))


OPTION_KEYS = ("scenario", "friction", "initial_speed", "notch", "transition_length")


def check_option_keys(options: dict, what: str = "reset options") -> dict:
    """``options`` unchanged; ``ValueError`` naming any key not in ``OPTION_KEYS`` (the values are checked where a
    reset reads them)."""
    unknown = set(options) - set(OPTION_KEYS)
    if unknown:
        raise ValueError(f"unknown {what} {sorted(unknown)}; valid: {list(OPTION_KEYS)}")
    return options


def scenario_from_options(options: dict | None, rng: np.random.Generator, default: str, params: ModelParams,
                          duration: float) -> CoreScenario:
    """The scenario of a reset: ``options`` as the env docstring describes them, a random one
    drawn from ``rng`` when the name is ``random``, ``default`` when no name is given."""
    options = check_option_keys(dict(options or {}))
    name = options.get("scenario", default if "friction" not in options else "custom")
    if name == "custom":
        base = CoreScenario("custom", 0.0, 8, duration, FrictionMap.uniform("dry"))
    elif check_scenario_name(name) in RANDOM_FAMILIES:
        base = random_scenario(rng, duration, low_speed_mix=name == "random_low_speed_mix")
    elif name in STRETCH_SCENARIOS:
        spec = STRETCH_SCENARIOS[name]
        v0, notch, fmap = stretch_scenario_parts(rng, spec, duration)
        base = CoreScenario(name, v0, notch, duration, fmap, notch_schedule(rng, spec, duration, notch))
    else:
        base = thesis_scenario(name, params, duration)
    fmap = base.friction
    if "friction" in options:
        fr = options["friction"]
        if isinstance(fr, FrictionMap):
            fmap = fr
        elif isinstance(fr, str):
            fmap = FrictionMap.uniform(fr)
        else:
            fmap = FrictionMap.from_list(fr, transition_length=float(options.get("transition_length", 0.0)))
    v0 = float(options.get("initial_speed", base.initial_speed))
    if not (math.isfinite(v0) and 0.0 <= v0 <= params.drive.max_speed):
        raise ValueError(f"initial_speed must lie in [0, {params.drive.max_speed:.2f}] m/s, got {v0!r}")
    notch = check_notch(options.get("notch", base.notch))
    schedule = () if "notch" in options else base.notch_schedule  # a notch given by the user holds
    return CoreScenario(base.name, v0, notch, base.duration, fmap, schedule)
