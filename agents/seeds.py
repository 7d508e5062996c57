"""Disjoint seed ranges: what training, evaluation during training and the benchmark draw.

A copy reset with seed s draws its first random scenario, and every autoreset scenario
after it, from its own ``np_random(s)`` stream; disjoint seeds therefore mean disjoint
scenario streams.  ``train.py`` refuses seeds that would reach into the held-out ranges.
"""
TRAIN_SEED_LIMIT = 100_000   # training copies use seeds seed .. seed + n_envs - 1 < this
EVAL_SEED = 100_000          # EvalCallback copies: 100_000 + i
BENCHMARK_SEED = 200_000     # benchmark episodes: 200_000 + k (thesis) and 201_000 + k (random)


def check_train_seeds(seed: int, n_envs: int) -> None:
    """Raise ``ValueError`` if training copies would use held-out seeds."""
    if seed < 0 or seed + n_envs > TRAIN_SEED_LIMIT:
        raise ValueError(f"seed={seed} with n_envs={n_envs} uses seeds outside [0, {TRAIN_SEED_LIMIT}); "
                         f"seeds from {EVAL_SEED} on are held out for evaluation and the benchmark")
