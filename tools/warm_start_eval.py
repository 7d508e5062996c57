"""A residual run's warm start, exactly, on train.py's evaluation episodes: the run's model with its output
layer zeroed (residual r = 0: the base or student itself), evaluated as ``EvalCallback`` does (deterministic,
one episode per evaluation copy).  The level the run's ``evaluations.npz`` is to be read against: the first
evaluation of a run is its fresh policy, whose small outputs already move the return (issue 41).

    python -m tools.warm_start_eval runs/ppo_anchored_s0 [--eval-envs 16]
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np


def warm_start_return(run: Path, eval_envs: int = 16) -> tuple[float, int]:
    """(mean env return over the evaluation episodes, number of env episodes) of ``run``'s warm start."""
    returns, _ = warm_start_episodes(run, eval_envs)
    return float(returns.mean()), len(returns)


def warm_start_episodes(run: Path, eval_envs: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """(env return, env steps) of the evaluation episodes of ``run``'s warm start (with shared axles, per six
    axle episodes: their means are the copies')."""
    import torch as th
    from stable_baselines3.common.evaluation import evaluate_policy

    import train
    from agents.algorithms import PPO_VARIANTS, algorithm_class, stack_frames
    from agents.training import build_envs, resolve_config
    cfg = resolve_config(train.make_parser().parse_args(["--hyperparams", str(run / "config.yaml")]))
    if cfg.get("action_mode") != "residual":
        raise ValueError(f"{run}: action_mode {cfg.get('action_mode')!r}, not a residual run (no warm start)")
    if cfg["algo"] not in PPO_VARIANTS:  # the zeroed output layer is a Gaussian actor's action_net
        raise ValueError(f"{run}: algo {cfg['algo']!r}; the warm start is read for {list(PPO_VARIANTS)}")
    with tempfile.TemporaryDirectory() as tmp:
        _, eval_env = build_envs(cfg, Path(tmp), eval_envs)
        eval_env = stack_frames(eval_env, cfg["frame_stack"])  # as train.py's evaluation env
        model = algorithm_class(cfg["algo"]).load(str(run / "model.zip"), device="cpu")
        with th.no_grad():
            model.policy.action_net.weight.zero_()
            model.policy.action_net.bias.zero_()
        returns, lengths = evaluate_policy(model, eval_env, n_eval_episodes=eval_env.num_envs, deterministic=True,
                                           return_episode_rewards=True)
        eval_env.close()
    from agents.axle_policy import N_AXLES
    per = N_AXLES if cfg["residual"].get("shared_axles") else 1  # per-axle returns sum to the env's over the axles
    returns, lengths = np.asarray(returns, float), np.asarray(lengths, float)
    if per > 1:  # one SB3 episode per axle agent: taken in sixes, their sums and mean lengths keep the copies' means
        returns, lengths = returns.reshape(-1, per).sum(axis=1), lengths.reshape(-1, per).mean(axis=1)
    return returns, lengths


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="a train.py output directory of a residual run")
    ap.add_argument("--eval-envs", type=int, default=16, help="as train.py's --eval-envs")
    args = ap.parse_args(argv)
    ret, n = warm_start_return(args.run, args.eval_envs)
    print(f"{args.run}: warm start (residual 0) mean return {ret:.2f} over {n} evaluation episodes")


if __name__ == "__main__":
    main()
