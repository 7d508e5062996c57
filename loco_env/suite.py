"""The episodes everyone draws: disjoint seed ranges and the evaluation and benchmark suites.

A copy reset with seed s draws its first random scenario, and every autoreset scenario after
it, from its own ``np_random(s)`` stream; disjoint seeds therefore mean disjoint scenario
streams.  Training (``train.py``), evaluation during training and the baselines' parameter
search (``baselines.tune``), and the benchmark (``agents.benchmark``) each take their own range:

| range | seeds | used by |
|---|---|---|
| training | 0 … ``TRAIN_SEED_LIMIT`` − 1 | ``train.py`` copies (seed + i) |
| evaluation | ``EVAL_SEED`` + k | ``EvalCallback``, ``baselines.tune``, ``--eval-seeds`` |
| benchmark | ``BENCHMARK_SEED`` + k (thesis), + ``RANDOM_SEED_OFFSET`` + k (random) | ``agents.benchmark`` |

Suite v1 (``FAMILIES``, the benchmark of ``LocoTraction-v1``) is a table of named scenario
families, each with its own disjoint seed ranges (``Family.seeds``):

| split | seeds of family number f (its place in ``FAMILIES``), episode k |
|---|---|
| ``train`` | f · ``FAMILY_TRAIN_BLOCK`` + k (inside the training range) |
| ``tune`` | ``V1_TUNE_SEED`` + f · ``FAMILY_STRIDE`` + k (baselines' tuning, evaluation during training) |
| ``benchmark`` | ``V1_BENCHMARK_SEED`` + f · ``FAMILY_STRIDE`` + k |

Episode k of a family with several scenarios runs scenario k mod (number of scenarios).

The library holds the definition so that baselines (core install) and agents (training
extras) read one home; nothing here imports either of them.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

from .scenarios import THESIS_CASES, THESIS_SUITE
from .versions import BENCHMARK_ENV_ID

TRAIN_SEED_LIMIT = 100_000   # training copies use seeds seed .. seed + n_envs - 1 < this
EVAL_SEED = 100_000          # evaluation episodes: 100_000 + k
BENCHMARK_SEED = 200_000     # benchmark episodes: 200_000 + k (thesis) and 201_000 + k (random)
RANDOM_SEED_OFFSET = 1000    # random scenarios of a suite: its base seed + 1000 + k
RANDOM = "random"            # the suite's name for the randomised scenario family

Suite = list[tuple[str, list[int]]]  # (scenario name or RANDOM, seeds) pairs


def check_train_seeds(seed: int, n_envs: int) -> None:
    """Raise ``ValueError`` if training copies would use held-out seeds."""
    if seed < 0 or seed + n_envs > TRAIN_SEED_LIMIT:
        raise ValueError(f"seed={seed} with n_envs={n_envs} uses seeds outside [0, {TRAIN_SEED_LIMIT}); "
                         f"seeds from {EVAL_SEED} on are held out for evaluation and the benchmark")


def suite(episodes: int, n_random: int, scenarios: list[str] | None = None, seed: int = BENCHMARK_SEED) -> Suite:
    """(scenario, seeds) pairs: ``episodes`` seeds ``seed + k`` per thesis scenario and
    ``n_random`` random scenarios with seeds ``seed + RANDOM_SEED_OFFSET + k``.  ``scenarios``
    picks a subset of the thesis scenarios and ``RANDOM`` (default all, in suite order)."""
    names = scenarios or [*THESIS_SUITE, RANDOM]
    out: Suite = []
    for name in names:
        if name == RANDOM:
            if n_random > 0:
                out.append((RANDOM, [seed + RANDOM_SEED_OFFSET + k for k in range(n_random)]))
        elif name in THESIS_CASES:
            out.append((name, [seed + k for k in range(episodes)]))
        else:
            raise ValueError(f"unknown scenario {name!r}; valid: {[*THESIS_CASES, RANDOM]}")
    return out


# -- suite v1: scenario families where adhesion limits (issue 29) ------------------------------------
FAMILY_TRAIN_BLOCK = 5000     # training seeds of family f: f·5000 … f·5000 + 4999
FAMILY_STRIDE = 1000          # tuning / benchmark seeds of family f: base + f·1000 + k
V1_TUNE_SEED = 150_000        # tuning and evaluation seeds of suite v1
V1_BENCHMARK_SEED = 250_000   # benchmark seeds of suite v1
SPLITS = ("train", "tune", "benchmark")
SUITE_ENV_ID = "LocoTraction-v1"  # the version suite v1 is measured on (its tuning, reference and benchmark)


@dataclass(frozen=True)
class Family:
    """A named family of episodes: its scenarios, the env arguments it changes, its length.

    ``sensors`` and ``train`` override fields of ``SensorParams`` and ``TrainParams``;
    ``headline``: whether it counts in the headline score (envelope-bound families are a check
    that nothing breaks there, with no weight)."""

    name: str
    scenarios: tuple[str, ...]
    description: str
    headline: bool = True
    sensors: dict = field(default_factory=dict)
    train: dict = field(default_factory=dict)
    seconds: float = 20.0
    label: str = ""
    """A caveat shown beside the family's results (e.g. a model-dependent condition)."""
    suite: str = "v1"
    """The suite the family belongs to (``SUITES``): it fixes the family's seed blocks."""
    group: str = ""
    """Suite v2's aggregate (``GROUPS``): ``headline``, ``sensor``, ``model`` or ``check``; empty in
    suite v1, whose ``headline`` flag alone splits the families."""

    def env_kwargs(self, base: dict | None = None) -> dict:
        """``base`` env arguments (e.g. a version's) with this family's sensor and train changes."""
        from .params import ModelParams
        from .sensors import SensorParams
        kw = dict(base or {})
        if self.sensors:
            sensors = SensorParams.coerce(kw.get("sensors"))
            kw["sensors"] = replace(sensors, **self.sensors)
        if self.train:
            params = kw.get("params") or ModelParams()
            kw["params"] = replace(params, train=replace(params.train, **self.train))
        return kw

    def episodes(self, split: str, n: int) -> list[tuple[str, int]]:
        """(scenario, seed) of the first ``n`` episodes of ``split`` (``SPLITS``)."""
        spec = SUITES[self.suite]
        f = family_index(self.name, self.suite)
        if split == "train":
            if n > FAMILY_TRAIN_BLOCK:
                raise ValueError(f"family {self.name!r} has {FAMILY_TRAIN_BLOCK} training seeds, asked for {n}")
            base = spec.train_seed + f * FAMILY_TRAIN_BLOCK
        elif split in ("tune", "benchmark"):
            if n > FAMILY_STRIDE:
                raise ValueError(f"family {self.name!r} has {FAMILY_STRIDE} {split} seeds, asked for {n}")
            base = (spec.tune_seed if split == "tune" else spec.benchmark_seed) + f * FAMILY_STRIDE
        else:
            raise ValueError(f"unknown split {split!r}; valid: {list(SPLITS)}")
        return [(self.scenarios[k % len(self.scenarios)], base + k) for k in range(n)]

    def by_scenario(self, split: str, n: int) -> list[tuple[str, list[int]]]:
        """``episodes(split, n)`` grouped per scenario, in order: one batched rollout each."""
        eps = self.episodes(split, n)
        return [(sc, [s for c, s in eps if c == sc]) for sc in dict.fromkeys(c for c, _ in eps)]


_LOW_MIXED = ("low_adhesion_mixed",)
# Order fixes each family's seed block: append new families, never reorder.
FAMILIES: tuple[Family, ...] = (
    Family("thesis", ("thesis_low_speed", "thesis_wear_low_speed"),
           "the thesis' low-speed cases (§4.2, Paper E): notch 8 from 10 km/h, dry → wet / FM → dry"),
    Family("low_adhesion_mixed", _LOW_MIXED,
           "heavy haul at 15–35 km/h over 20–150 m stretches of wet, FM, leaf-like and dry rail, Davis resistance",
           train={"resistance": "davis"}),
    Family("frequent_changes", ("frequent_changes",),
           "5–30 km/h, the condition changing every 3–20 m, Davis resistance", train={"resistance": "davis"}),
    Family("mu0_field", ("mu0_field",),
           "5–35 km/h over a correlated random μ0 field (2 m cells, 25 m correlation, μ0 0.05–0.45)",
           train={"resistance": "davis"}),
    Family("crawling", ("crawling_low_adhesion",),
           "starting and crawling at 0.5–10 km/h on wet, FM and leaf-like rail", train={"resistance": "davis"}),
    Family("crawling_oil", ("crawling_oil",), "crawling at 0.5–10 km/h with oil stretches",
           train={"resistance": "davis"},
           label="model-dependent: the oil preset is fitted to 0–10 % creep, the optimum here lies beyond it"),
    Family("ruling_grade", ("crawling_low_adhesion",),
           "the crawling conditions on a 0.5 % ruling grade with the full train; 40 s; a stall fails the episode",
           train={"resistance": "davis", "grade": 0.005}, seconds=40.0),
    Family("latency", _LOW_MIXED, "low_adhesion_mixed with measurements 3 control periods late",
           sensors={"latency_steps": 3}, train={"resistance": "davis"}),
    Family("radar_bias", _LOW_MIXED,
           "low_adhesion_mixed with radar bias ±2 % and wheel-diameter errors ±0.5 %",
           sensors={"radar_bias_max": 0.02, "wheel_diameter_error_max": 0.005}, train={"resistance": "davis"}),
    Family("tacho_fault", _LOW_MIXED, "low_adhesion_mixed with one axle's tachometer 3 % off in every episode",
           sensors={"tacho_fault_probability": 1.0}, train={"resistance": "davis"}),
    Family("envelope_check", ("thesis_medium_speed", "thesis_high_speed", "thesis_wear_high_speed", RANDOM),
           "where the notch envelope binds (thesis medium / high speed, random): a check, not scored",
           headline=False),
)


# -- suite v2: on LocoTraction-v4 (issue 40) ----------------------------------------------------------
V2_TRAIN_SEED = 0             # training seeds of v2 family f: f·5000 + k (v1's blocks: the training range is shared)
V2_TUNE_SEED = 300_000        # tuning and evaluation seeds of suite v2
V2_BENCHMARK_SEED = 350_000   # benchmark seeds of suite v2
SUITE_V2_ENV_ID = "LocoTraction-v4"
GROUPS: dict[str, str] = {
    "headline": "the headline: families whose best known return a measuring controller could reach",
    "sensor": "measurement faults (late, biased or faulty sensors): the reference acts on the true state",
    "model": "model-dependent (a friction preset used outside its fitted creep range): shown, not in the headline",
    "check": "where the notch envelope binds: a check that nothing breaks there, not scored",
}
_DAVIS = {"resistance": "davis"}


def _v2(fam: Family, group: str, **changes) -> Family:
    """A family of suite v2 (``group`` of ``GROUPS``), from a v1 family or a new one."""
    if group not in GROUPS:
        raise ValueError(f"unknown group {group!r}; valid: {list(GROUPS)}")
    return replace(fam, suite="v2", group=group, headline=group == "headline", **changes)


def _v1(name: str) -> Family:
    return next(f for f in FAMILIES if f.name == name)


# Order fixes each family's seed block: append new families, never reorder.
FAMILIES_V2: tuple[Family, ...] = (
    *(_v2(_v1(n), "headline") for n in ("thesis", "low_adhesion_mixed", "frequent_changes", "mu0_field", "crawling",
                                        "ruling_grade")),
    *(_v2(_v1(n), "sensor") for n in ("latency", "radar_bias", "tacho_fault")),
    _v2(_v1("crawling_oil"), "model"),
    _v2(Family("part_throttle", ("part_throttle",),
               "low_adhesion_mixed's rail at 10–35 km/h at notches 3–7, Davis resistance", train=_DAVIS), "headline"),
    _v2(Family("notch_changes", ("notch_changes",),
               "5–30 km/h on mixed low-adhesion rail, the driver moving the notch (2–8) every 2–6 s, Davis resistance",
               train=_DAVIS), "headline"),
    _v2(Family("very_low_adhesion", ("very_low_adhesion",),
               "0.5–25 km/h on wet rail and leaf-like rail of μ0 0.02–0.05 (below suite v1's 0.05), Davis resistance",
               train=_DAVIS), "headline"),
    _v2(Family("blends", ("blends",),
               "10–35 km/h, every change of rail blended over 20 m (a gradual change, not a step), Davis resistance",
               train=_DAVIS), "headline"),
    _v2(Family("long_grade", ("long_grade",),
               "3–15 km/h on mixed low-adhesion rail up a 0.8 % grade with the full train; 60 s; a stall shows",
               train={"resistance": "davis", "grade": 0.008}, seconds=60.0), "headline"),
    _v2(_v1("envelope_check"), "check"),
)


@dataclass(frozen=True)
class SuiteSpec:
    """A benchmark suite: its families, the version it is measured on and its seed bases."""

    version: str
    env_id: str
    families: tuple[Family, ...]
    train_seed: int
    tune_seed: int
    benchmark_seed: int

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.families)

    def group(self, group: str) -> tuple[str, ...]:
        """Names of the families of aggregate ``group`` (suite v1: ``headline`` or ``check``)."""
        return tuple(f.name for f in self.families if (f.group or ("headline" if f.headline else "check")) == group)


SUITES: dict[str, SuiteSpec] = {
    "v1": SuiteSpec("v1", SUITE_ENV_ID, FAMILIES, 0, V1_TUNE_SEED, V1_BENCHMARK_SEED),
    "v2": SuiteSpec("v2", SUITE_V2_ENV_ID, FAMILIES_V2, V2_TRAIN_SEED, V2_TUNE_SEED, V2_BENCHMARK_SEED),
}
DEFAULT_SUITE = next(s.version for s in SUITES.values() if s.env_id == BENCHMARK_ENV_ID)
"""The suite of the benchmark's version (``versions.BENCHMARK_ENV_ID``): its tuned baselines and published tables."""


def suite_spec(version: str = DEFAULT_SUITE) -> SuiteSpec:
    """The suite called ``version``; ``ValueError`` names the valid ones."""
    try:
        return SUITES[version]
    except KeyError:
        raise ValueError(f"unknown suite {version!r}; valid: {list(SUITES)}") from None


FAMILY_NAMES: tuple[str, ...] = tuple(f.name for f in FAMILIES)
HEADLINE_FAMILIES: tuple[str, ...] = tuple(f.name for f in FAMILIES if f.headline)


def family_index(name: str, suite: str = "v1") -> int:
    """Place of family ``name`` in its suite's families (its seed block); ``ValueError`` names the valid ones."""
    names = suite_spec(suite).names
    try:
        return names.index(name)
    except ValueError:
        raise ValueError(f"unknown family {name!r} in suite {suite}; valid: {list(names)}") from None


def family(name: str, suite: str = "v1") -> Family:
    """The family called ``name`` of suite ``suite``."""
    return suite_spec(suite).families[family_index(name, suite)]
