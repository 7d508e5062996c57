"""RL Baselines3 Zoo hyperparameters for ``agents/ppo.yml``'s version (LocoTraction-v1), derived from ``agents/ppo.yml`` (their
one home) in rl_zoo3's python-config format (a ``hyperparams`` dict keyed by env id):

    python -m rl_zoo3.train --algo ppo --env LocoTraction-v1 --gym-packages loco_env \\
        --conf-file agents.zoo_config -f logs/
    python -m rl_zoo3.enjoy --algo ppo --env LocoTraction-v1 --gym-packages loco_env -f logs/ --no-render

The PPO settings, the VecNormalize settings (``normalize``) and the action parameterisation
(``action_mode`` → ``agents.wrappers.ActionModeEnvWrapper``, or ``agents.residual.ResidualEnvWrapper``
for the residual mode, as rl_zoo3's ``env_wrapper``) are train.py's.  rl_zoo3 steps single envs,
so with ``residual: {shared_axles: true}`` it trains the joint residual policy (one network for
the six axles, from the total reward): the per-axle agents need train.py's ``AxleVecEnv``.  rl_zoo3 builds ``n_envs`` single envs in a DummyVecEnv, not the native batched env,
so it steps slower than ``python train.py``; its seeds are rl_zoo3's, not ``loco_env/suite.py``'s.
"""
from __future__ import annotations

from pathlib import Path

import yaml


def zoo_hyperparams(ppo_yml: Path = Path(__file__).with_name("ppo.yml")) -> dict:
    """rl_zoo3's hyperparameter entry from a train.py hyperparameter file."""
    cfg = yaml.safe_load(ppo_yml.read_text())
    cfg.pop("env_id", None)  # rl_zoo3 takes the env id on its command line (--env)
    if cfg.pop("env_kwargs", None):
        raise ValueError(f"{ppo_yml}: rl_zoo3 takes env kwargs on its command line (--env-kwargs), not here")
    mode = cfg.pop("action_mode", "absolute")
    residual = cfg.pop("residual", None)
    cfg.pop("critic_warmup", None)  # a train.py callback, not an rl_zoo3 setting
    from agents.algorithms import DEFAULT_ALGORITHM, DEFAULT_FRAME_STACK, settings
    algo, stack = settings(cfg)
    cfg.pop("algo", None)
    cfg.pop("frame_stack", None)
    if algo != DEFAULT_ALGORITHM:  # rl_zoo3 takes the algorithm on its command line (--algo)
        raise ValueError(f"{ppo_yml}: algo {algo!r}; this entry is for rl_zoo3's --algo ppo")
    if stack != DEFAULT_FRAME_STACK:
        cfg["frame_stack"] = stack  # rl_zoo3's own VecFrameStack key
    if mode == "residual":
        from agents.residual import check_residual, residual_args
        res = check_residual(residual)
        cfg["env_wrapper"] = [{"agents.residual.ResidualEnvWrapper": residual_args(res)}]
    else:
        cfg["env_wrapper"] = [{"agents.wrappers.ActionModeEnvWrapper": {"mode": mode}}]
    return cfg


ENV_ID = yaml.safe_load(Path(__file__).with_name("ppo.yml").read_text())["env_id"]  # the version ppo.yml is for
hyperparams = {ENV_ID: zoo_hyperparams()}
