"""Search the parameters a baseline's design rule leaves open, on the evaluation seeds.

    python -m baselines.tune pi_creep [--trials 32] [--batch 8] [--seconds 20] [--write]
    python -m baselines.tune pi_creep --suite v1 --write     # suite v1's tuning seeds -> tuned/v1/
    python -m baselines.tune pi_creep --suite v2 --write     # suite v2's (LocoTraction-v4) -> tuned/v2/

``--suite v1``: the objective is the mean over suite v1's headline families
(``loco_env.suite.FAMILIES``, on LocoTraction-v1) of the family's mean reward per step, over
``--family-episodes`` episodes of each family's **tuning** seeds (never its benchmark seeds), with
the family's env arguments and length; the result goes to ``baselines/tuned/v1/NAME.json``, which
``baselines.make(NAME, env, tuning="v1")`` (the suite v1 benchmark) reads.  ``wear_pi_retuned`` is
tuned there as a variant: its threshold scale joins wear_pi's parameters.  ``--suite v2`` does the
same on suite v2's headline families and tuning seeds on its env (LocoTraction-v4), starting from
the set tuned on suite v1, into ``baselines/tuned/v2/``.

Objective: mean reward per step over an evaluation suite — every thesis scenario with seeds
100 000 … (``--thesis-episodes``) and random scenarios with seeds 100 000 … (``--random-episodes``),
env defaults (control period, sensors) — never the benchmark's seeds (200 000+).  Optuna's TPE
sampler (seeded) proposes ``--batch`` trials at a time, evaluated side by side in one batched
env.  ``--write`` stores the best parameters, the objective, the command and the machine in
``baselines/tuned/NAME.json``, which ``baselines.make(NAME, env)`` (``gains="designed"``) reads
as its defaults.  The design rule itself (``baselines/design.py``) turns the tuned time constants
into gains for whatever control period the env has.
"""
from __future__ import annotations

import argparse
import datetime
import json
import platform
import sys
import time

import numpy as np
from tqdm import tqdm

from loco_env.suite import EVAL_SEED, suite_spec  # EVAL_SEED: the evaluation range; the benchmark seeds stay unseen
from loco_env.scenarios import THESIS_SUITE
from loco_env.rollout import rollout, steps_for
from loco_env.task import DEFAULTS

from .tuned_params import EARLIER, TUNED_DIR, TUNINGS, load_tuned, tuned_path  # noqa: F401  (their old home)

# Parameters searched per baseline: name -> (low, high, log scale).  Time constants in s.
SPACES: dict[str, dict[str, tuple[float, float, bool]]] = {
    "pi_creep": {"tau": (0.02, 0.1, True), "filter_fraction": (0.0, 1.0, False)},
    "pi_creep_bogie": {"tau": (0.02, 0.1, True), "filter_fraction": (0.0, 1.0, False)},
    "wear_pi": {"tau": (0.02, 0.1, True), "filter_fraction": (0.0, 1.0, False), "wear_tau": (0.05, 1.0, True)},
    "fuzzy": {"creep_rate_range": (0.1, 5.0, True), "adhesion_rate_range": (0.5, 20.0, True),
              "torque_rate": (0.05, 2.0, True), "slip_gain": (10.0, 1000.0, True),
              "restore_rate": (0.05, 2.0, True), "tau": (0.01, 0.3, True)},
    "fuzzy_smc": {"slope_range": (0.5, 20.0, True), "ref_step": (0.02, 1.0, True), "gamma": (0.5, 50.0, True),
                  "ks": (0.005, 0.5, True), "tau": (0.01, 0.3, True)},
    "mat_pno": {"period": (0.05, 0.5, True), "step": (0.0005, 0.01, True), "tau": (0.01, 0.3, True)},
    "mat_sg": {"period": (0.05, 0.5, True), "rate": (0.001, 0.1, True), "tau": (0.01, 0.3, True)},
}
SPACES["wear_pi_retuned"] = {**SPACES["wear_pi"], "threshold_scale": (0.3, 1.2, False)}
BASELINES_TUNED_ON_V0 = ("pi_creep", "pi_creep_bogie", "wear_pi", "fuzzy", "fuzzy_smc", "mat_pno", "mat_sg")


def suite(thesis_episodes: int, random_episodes: int) -> list[tuple[str | None, int]]:
    """(scenario or None for random, seed) of every evaluation episode."""
    return ([(sc, EVAL_SEED + k) for sc in THESIS_SUITE for k in range(thesis_episodes)]
            + [(None, EVAL_SEED + k) for k in range(random_episodes)])


def evaluate(name: str, param_sets: list[dict], episodes: list[tuple[str | None, int]], seconds: float,
             env_kwargs: dict | None = None) -> np.ndarray:
    """Mean reward per step over ``episodes`` of baseline ``name`` with each parameter set (side by
    side per scenario, ``loco_env.rollout``)."""
    from . import make
    kw = {"privileged": True, **(env_kwargs or {})}
    n_steps = steps_for(seconds, kw)
    scores = np.zeros(len(param_sets))
    for scenario in dict.fromkeys(sc for sc, _ in episodes):
        seeds = [s for sc, s in episodes if sc == scenario]
        rec = rollout([lambda env, p=p: make(name, env, **p) for p in param_sets], seeds, n_steps,
                      options=None if scenario is None else {"scenario": scenario}, env_kwargs=kw)
        scores += rec["reward"].sum(axis=0).sum(axis=1) / n_steps  # (policies, episodes) -> per parameter set
    return scores / len(episodes)




def evaluate_v1(name: str, param_sets: list[dict], family_episodes: int, tuning: str | None = "v1") -> np.ndarray:
    """Mean over the suite ``tuning``'s headline families (v1 or v2) of each parameter set's mean reward
    per step on ``family_episodes`` tuning episodes per family (the suite's env, the family's arguments)."""
    from loco_env.versions import version_kwargs

    from . import make
    spec = suite_spec(tuning or "v1")
    scores = np.zeros(len(param_sets))
    fams = [f for f in spec.families if f.headline]
    for fam in fams:
        kw = fam.env_kwargs({**version_kwargs(spec.env_id), "privileged": True})
        rewards = []
        for scenario, seeds in fam.by_scenario("tune", family_episodes):
            rec = rollout([lambda env, p=p: make(name, env, tuning=tuning, **p) for p in param_sets], seeds,
                          steps_for(fam.seconds, kw), options={"scenario": scenario}, env_kwargs=kw)
            rewards.append(rec["reward"].mean(axis=0))  # (policies, episodes)
        scores += np.concatenate(rewards, axis=1).mean(axis=1)
    return scores / len(fams)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("name", choices=sorted(SPACES))
    ap.add_argument("--trials", type=int, default=32)
    ap.add_argument("--batch", type=int, default=8, help="trials evaluated side by side")
    ap.add_argument("--seconds", type=float, default=DEFAULTS.episode_duration)
    ap.add_argument("--thesis-episodes", type=int, default=2)
    ap.add_argument("--random-episodes", type=int, default=8)
    ap.add_argument("--seed", type=int, default=0, help="sampler seed")
    ap.add_argument("--suite", choices=("v0", "v1", "v2"), default="v0",
                    help="v0: the thesis + random evaluation episodes (tuned/NAME.json); v1 / v2: that suite's tuning "
                         "seeds (tuned/v1/NAME.json, tuned/v2/NAME.json)")
    ap.add_argument("--family-episodes", type=int, default=3, help="suite v1 / v2: tuning episodes per family")
    ap.add_argument("--write", action="store_true", help=f"store the result in {TUNED_DIR.name}/NAME.json")
    args = ap.parse_args(argv)
    tuning = None if args.suite == "v0" else args.suite
    if args.suite == "v0" and args.name not in BASELINES_TUNED_ON_V0:
        raise SystemExit(f"{args.name} is tuned on suite v1 only (--suite v1)")
    import optuna
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    space = SPACES[args.name]
    episodes = suite(args.thesis_episodes, args.random_episodes)
    if tuning is not None:
        episodes = [(f"{f.name}:{sc}", seed) for f in suite_spec(tuning).families if f.headline for sc, seed in
                    f.episodes("tune", args.family_episodes)]

    def objective(params: list[dict]) -> np.ndarray:
        if tuning is not None:
            return evaluate_v1(args.name, params, args.family_episodes, tuning)
        return evaluate(args.name, params, episodes, args.seconds)

    study = optuna.create_study(direction="maximize", sampler=optuna.samplers.TPESampler(seed=args.seed))
    from . import make  # noqa: F401  (fail early on an unknown name)
    # the design defaults first, so the search can only improve on them
    study.enqueue_trial({k: min(max(v, space[k][0]), space[k][1]) for k, v in _defaults(args.name, tuning).items()
                         if k in space})
    t0 = time.perf_counter()
    with tqdm(total=args.trials, desc=f"tune {args.name}", unit="trial") as bar:
        while len(study.trials) < args.trials:
            trials = [study.ask() for _ in range(min(args.batch, args.trials - len(study.trials)))]
            params = [{k: t.suggest_float(k, lo, hi, log=log) for k, (lo, hi, log) in space.items()} for t in trials]
            for t, v in zip(trials, objective(params)):
                study.tell(t, float(v))
            bar.update(len(trials))
            bar.set_postfix(best=f"{study.best_value:.4f}")
    default = study.trials[0].value
    result = {
        "params": study.best_params, "objective": study.best_value, "design_default_objective": default,
        "objective_definition": (f"mean over suite {tuning}'s headline families of the mean reward per step, "
                                 f"{suite_spec(tuning).env_id} with each family's env arguments and length, episodes "
                                 "below" if tuning is not None else "mean reward per step, env defaults, episodes below"),
        "episodes": [[sc or "random", s] for sc, s in episodes],
        "seconds": "each family's" if tuning is not None else args.seconds,
        "trials": args.trials, "sampler": f"optuna TPESampler(seed={args.seed}) {optuna.__version__}",
        "command": "python -m baselines.tune " + " ".join(sys.argv[1:] if argv is None else argv),
        "machine": f"{platform.machine()}, {platform.processor() or 'cpu'}, Python {platform.python_version()}",
        "date": datetime.date.today().isoformat(), "wall_s": round(time.perf_counter() - t0, 1),
    }
    print(json.dumps(result, indent=1))
    if args.write:
        path = tuned_path(args.name, tuning)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(result, indent=1) + "\n")


def _defaults(name: str, tuning: str | None = None) -> dict:
    """The starting point of the search: the constructor defaults of ``name`` (its design defaults)
    with, for a variant, its fixed parameters, and under ``tuning`` the earlier tuned set (v0's)."""
    import inspect

    from . import BASELINES, VARIANTS, controller_of
    sig = inspect.signature(BASELINES[controller_of(name)].__init__)
    out = {k: p.default for k, p in sig.parameters.items() if p.default is not inspect.Parameter.empty}
    out.update(VARIANTS.get(name, (None, {}))[1])
    if tuning is not None:
        out.update(load_tuned(controller_of(name), EARLIER[tuning]))
        if EARLIER[tuning] is not None and name in VARIANTS:
            out.update(load_tuned(name, EARLIER[tuning]))
    return out


if __name__ == "__main__":
    main()
