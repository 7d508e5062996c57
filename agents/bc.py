"""Behaviour-cloning warm start (train.py config key ``bc``): before PPO learns, the policy's mean is
fitted to a teacher baseline's actions on the teacher's own rollouts (issue 13, "Learning from the
controllers"; BC as a warm start for policy-gradient fine-tuning: Rajeswaran et al., "Learning
Complex Dexterous Manipulation with Deep RL and Demonstrations", RSS 2018).

    bc: {teacher: oracle, epochs: 20}     # python train.py -p action_mode=lowpass "bc={teacher: oracle}"
    bc: {teacher: oracle, rounds: 4}      # DAgger: the teacher labels the student's own rollouts

The teacher drives ``n_envs`` privileged copies of the training env (``privileged=True``, seeds
seed + i as the training copies, one episode each); the student sees only its own observation
columns.  The targets are the policy outputs that the action mode maps to the teacher's env action
(``agents.wrappers.from_env_action``).  The rollouts' observations seed the ``VecNormalize``
statistics, so the fit and PPO see one normalisation; only the actor is fitted (mean squared
error of the Gaussian mean), the critic then learns during ``critic_warmup``.  Only for the
stateless action modes: in the residual mode u = 0 is its base exactly, so cloning the base is the
identity, and a teacher's torque has no unique threshold scaling.
"""
from __future__ import annotations

from typing import Any

import numpy as np

DEFAULTS = {"teacher": "oracle", "epochs": 20, "batch_size": 4096, "learning_rate": 1e-3, "rounds": 1}


def check_bc(cfg: dict[str, Any] | None, action_mode: str) -> dict[str, Any]:
    """The ``bc`` config with defaults; ``ValueError`` naming a bad entry."""
    import baselines
    cfg = dict(cfg or {})
    unknown = set(cfg) - set(DEFAULTS)
    if unknown:
        raise ValueError(f"bc: unknown keys {sorted(unknown)}; valid: {sorted(DEFAULTS)}")
    out = {**DEFAULTS, **cfg}
    if action_mode == "residual":
        raise ValueError("bc with action_mode 'residual': the residual starts at its base (u = 0); "
                         "clone into a stateless mode (absolute, envelope_relative, lowpass)")
    if out["teacher"] not in baselines.NAMES:
        raise ValueError(f"bc teacher {out['teacher']!r}: must be a baseline of {list(baselines.NAMES)}")
    for key in ("epochs", "batch_size", "rounds"):
        if isinstance(out[key], bool) or not isinstance(out[key], int) or out[key] < 1:
            raise ValueError(f"bc {key} {out[key]!r}: must be a positive integer")
    lr = float(out["learning_rate"])
    if not (np.isfinite(lr) and lr > 0):
        raise ValueError(f"bc learning_rate {out['learning_rate']!r}: must be finite and > 0")
    return out


def teacher_rollouts(teacher: str, env_kwargs: dict[str, Any], seed: int, n_envs: int, student_names: list[str],
                     action_mode: str, student=None) -> tuple[np.ndarray, np.ndarray]:
    """(student observations (N, n), target policy outputs (N, 6)) from one episode per copy on
    privileged copies seeded seed + i.  The teacher labels every step; it also acts, unless
    ``student`` (raw student observations (B, n) -> env actions) is given (DAgger's rollouts: the
    teacher then labels the states the student visits, its own memories following them)."""
    import baselines
    from loco_env.vector import LocoTractionVectorEnv

    from .wrappers import from_env_action, mode_columns
    venv = LocoTractionVectorEnv(num_envs=n_envs, **{**env_kwargs, "privileged": True})
    cols = np.array([list(venv.observation_names).index(n) for n in student_names])
    mode_cols = mode_columns(student_names, action_mode)
    policy = baselines.make(teacher, venv)
    obs, _ = venv.reset(seed=[seed + i for i in range(n_envs)])
    xs, us = [], []
    for t in range(venv.max_episode_steps):
        act = np.asarray(policy.predict(obs, episode_start=np.ones(n_envs, bool) if t == 0 else None)[0], np.float32)
        mine = obs[:, cols]
        xs.append(mine)
        us.append(from_env_action(act, mine, action_mode, mode_cols))
        obs, *_ = venv.step(act if student is None else student(mine))
    return np.concatenate(xs), np.concatenate(us)


def _fit(policy, x, u, bc: dict[str, Any], rng: np.random.Generator) -> list[float]:
    """Adam on the mean squared error of the actor's Gaussian mean; per-epoch mean losses."""
    import torch

    from .callbacks import actor_parameters
    params = [p for p in actor_parameters(policy) if p is not getattr(policy, "log_std", None)]
    opt = torch.optim.Adam(params, lr=float(bc["learning_rate"]))
    xt, ut = torch.as_tensor(x, dtype=torch.float32), torch.as_tensor(u, dtype=torch.float32)
    losses = []
    policy.set_training_mode(True)
    for _ in range(bc["epochs"]):
        order = torch.as_tensor(rng.permutation(len(xt)))
        total = 0.0
        for i in range(0, len(xt), bc["batch_size"]):
            idx = order[i:i + bc["batch_size"]]
            mean = policy.get_distribution(xt[idx]).distribution.mean
            loss = torch.mean((mean - ut[idx]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss.detach()) * len(idx)
        losses.append(total / len(xt))
    policy.set_training_mode(False)
    return losses


def warm_start(model, venv, cfg: dict[str, Any], action_mode: str, seed: int, n_envs: int,
               env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """Fit ``model``'s actor to the teacher (``venv``: the training VecNormalize, whose observation
    statistics the rollouts seed).  With ``rounds`` > 1, DAgger (Ross et al., "A Reduction of
    Imitation Learning and Structured Prediction to No-Regret Online Learning", AISTATS 2011):
    each further round rolls the fitted student out, the teacher labels the states it visits, and
    the actor is refitted on all data so far.  Returns what to record."""
    import torch

    from .wrappers import mode_columns, to_env_action
    bc = check_bc(cfg, action_mode)
    names = list(venv.get_attr("observation_names")[0])
    mode_cols = mode_columns(names, action_mode)
    policy = model.policy

    def student(raw: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            obs = torch.as_tensor(venv.normalize_obs(raw), dtype=torch.float32)
            mean = policy.get_distribution(obs).distribution.mean.numpy()
        return to_env_action(mean, raw, action_mode, mode_cols)

    rng = np.random.default_rng(seed)
    xs, us, last = [], [], []
    for r in range(bc["rounds"]):
        x, u = teacher_rollouts(bc["teacher"], env_kwargs, seed, n_envs, names, action_mode,
                                student=None if r == 0 else student)
        xs.append(x)
        us.append(u)
        if venv.norm_obs:
            venv.obs_rms.update(x)
        losses = _fit(policy, venv.normalize_obs(np.concatenate(xs)), np.concatenate(us), bc, rng)
        last.append(round(losses[-1], 6))
    return {"teacher": bc["teacher"], "rounds": bc["rounds"], "samples": int(sum(len(x) for x in xs)),
            "epochs": bc["epochs"], "last_epoch_mse_per_round": last}
