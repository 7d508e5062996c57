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

The library holds the definition so that baselines (core install) and agents (training
extras) read one home; nothing here imports either of them.
"""
from __future__ import annotations

from .scenarios import THESIS_CASES, THESIS_SUITE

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
