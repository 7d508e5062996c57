"""RLlib integration (``pip install -e ".[rllib]"``; in ``dev``): the env registered for RLlib,
the native batched env through RLlib's vector-env hook, and a working ``PPOConfig``.

    python -m agents.rllib --iterations 20                    # RLlib PPO on this machine
    python -m agents.rllib --iterations 1 --num-envs 8 --batch 256 --env-kwargs wear_weight=0.4

In your own code::

    from agents.rllib import ppo_config
    algo = ppo_config(num_envs=64).build_algo()     # registers the env
    for _ in range(10):
        result = algo.train()

``register()`` calls ``ray.tune.register_env(RLLIB_ENV, env_creator)``.  RLlib's
``SingleAgentEnvRunner`` calls the creator with ``num_envs`` added to the env config when
``gym_env_vectorize_mode="vector_entry_point"`` (the default of ``ppo_config``): the creator then
returns one ``LocoTractionVectorEnv`` that steps all copies in one numba call, instead of RLlib
stepping ``num_envs`` single envs (``vectorize="sync"``).  Observations are already scaled by the
env (``observation_scales``), so no normalisation connector is needed.
"""
from __future__ import annotations

import argparse
import json
import time
from typing import Any

import gymnasium as gym

from loco_env import ENV_ID, VERSIONS
from loco_env.vector import LocoTractionVectorEnv

RLLIB_ENV = "LocoTraction-rllib"
VECTORIZE_MODES = ("vector_entry_point", "sync")


def env_creator(config: dict[str, Any]) -> gym.Env | gym.vector.VectorEnv:
    """RLlib env creator: ``ENV_ID`` (with its TimeLimit) from the env config, or the
    native vector env of ``config["num_envs"]`` copies when RLlib asks for one."""
    kwargs = dict(config)  # an EnvContext is a dict of the env config
    num_envs = kwargs.pop("num_envs", None)
    if num_envs is None:
        return gym.make(ENV_ID, **kwargs)
    return LocoTractionVectorEnv(num_envs=int(num_envs), **{**VERSIONS[ENV_ID], **kwargs})


def register() -> str:
    """Register the env with RLlib (``ray.tune.register_env``); returns its name."""
    from ray.tune.registry import register_env

    register_env(RLLIB_ENV, env_creator)
    return RLLIB_ENV


def ppo_config(num_envs: int = 64, env_config: dict[str, Any] | None = None, vectorize: str = "vector_entry_point",
               num_env_runners: int = 0, train_batch: int = 8192, minibatch: int = 1024, epochs: int = 5,
               lr: float = 3e-4, gamma: float = 0.99, seed: int | None = 0):
    """A ``PPOConfig`` for LocoTraction-v0 (new API stack).  ``num_env_runners=0`` samples in the
    driver process; raise it (and ``num_envs``) on a machine or cluster with more cores."""
    from ray.rllib.algorithms.ppo import PPOConfig

    if vectorize not in VECTORIZE_MODES:
        raise ValueError(f"vectorize={vectorize!r}: choose one of {VECTORIZE_MODES}")
    for name, value in (("num_envs", num_envs), ("train_batch", train_batch), ("minibatch", minibatch),
                        ("epochs", epochs)):
        if not (isinstance(value, int) and value >= 1):
            raise ValueError(f"{name} must be a positive integer, got {value!r}")
    if minibatch > train_batch:
        raise ValueError(f"minibatch={minibatch} exceeds train_batch={train_batch}")
    env = register()
    return (PPOConfig()
            .environment(env, env_config=dict(env_config or {}))
            .env_runners(num_env_runners=num_env_runners, num_envs_per_env_runner=num_envs,
                         gym_env_vectorize_mode=vectorize)
            .training(train_batch_size_per_learner=train_batch, minibatch_size=minibatch, num_epochs=epochs,
                      lr=lr, gamma=gamma)
            .debugging(seed=seed))


def _episode_return(result: dict[str, Any]) -> float | None:
    runners = result.get("env_runners", {})
    value = runners.get("episode_return_mean")
    return None if value is None else float(value)


def main(argv: list[str] | None = None) -> None:
    from agents.training import parse_kv  # one parser for KEY=VALUE lists (train.py --env-kwargs)

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0], formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--iterations", type=int, default=20, help="algo.train() calls")
    ap.add_argument("--num-envs", type=int, default=64, help="copies in the batched env")
    ap.add_argument("--batch", type=int, default=8192, help="train_batch_size_per_learner (env steps)")
    ap.add_argument("--minibatch", type=int, default=1024)
    ap.add_argument("--epochs", type=int, default=5)
    ap.add_argument("--vectorize", choices=VECTORIZE_MODES, default="vector_entry_point")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--env-kwargs", nargs="*", default=[], metavar="KEY=VALUE")
    ap.add_argument("--checkpoint", default=None, help="save the algorithm here at the end")
    args = ap.parse_args(argv)
    import ray

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, ignore_reinit_error=True)
    config = ppo_config(args.num_envs, parse_kv(args.env_kwargs, "--env-kwargs"), args.vectorize, train_batch=args.batch,
                        minibatch=min(args.minibatch, args.batch), epochs=args.epochs, seed=args.seed)
    algo = config.build_algo()
    start = time.perf_counter()
    for i in range(args.iterations):
        t0 = time.perf_counter()
        result = algo.train()
        print(json.dumps({"iteration": i + 1, "seconds": round(time.perf_counter() - t0, 2),
                          "env_steps": result.get("num_env_steps_sampled_lifetime"),
                          "episode_return_mean": _episode_return(result)}), flush=True)
    print(f"{args.iterations} iterations in {time.perf_counter() - start:.1f} s")
    if args.checkpoint:
        print("checkpoint:", algo.save_to_path(args.checkpoint))
    algo.stop()
    ray.shutdown()


if __name__ == "__main__":
    main()
