"""One policy shared by the six axles: each axle is an agent with its own observation and its own
share of the reward (``residual: {shared_axles: true}``).

The env's reward is a sum over axles (``loco_env.reward.axle_rewards``: r_j = F_j / F_env −
(wear_weight / 6) · wear_j), and an axle's creep force depends on the others only through the car
body and the weight transfer.  A policy that outputs all six corrections from the total reward
must find out which axle earned it; here one small network maps an axle's own features to its
own correction and learns from its own r_j, with six times the samples per env step (parameter
sharing across homogeneous agents: Gupta et al., "Cooperative Multi-agent Control Using Deep
Reinforcement Learning", AAMAS 2017; Terry et al., arXiv:2005.13625).

Axle j's observation: every per-axle entry of the (residual-augmented) observation for axle j
(creep_j, adhesion_j, …, base_action_j, residual_j), the scalars (speed, envelope ratio, notch)
and a one-hot of j (weight transfer and the order in which axles meet a patch differ by axle).
``AxleVecEnv`` presents N env copies as 6 N one-dimensional agents to SB3: SB3's timesteps count
axle-steps (six per env step; ``train.py`` converts), and its episode returns are per-axle
returns, which sum to the env's return over the six axles of a copy.
"""
from __future__ import annotations

import re
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnv

from loco_env.reward import axle_rewards

from .residual import Residual, extra_names
from .wrappers import LOWPASS_ALPHA

N_AXLES = 6
_AXLE_NAME = re.compile(r"^(.*)_([1-6])$")


class AxleLayout:
    """Columns of an observation (by name) that form each axle's observation."""

    def __init__(self, names: list[str]) -> None:
        groups: dict[str, list[int]] = {}
        scalars: list[int] = []
        for col, name in enumerate(names):
            m = _AXLE_NAME.match(name)
            if m:
                groups.setdefault(m.group(1), [0] * N_AXLES)[int(m.group(2)) - 1] = col
            else:
                scalars.append(col)
        self.features = list(groups)
        self.axle_cols = np.array([groups[f] for f in self.features])   # (n_features, 6)
        self.scalar_cols = np.array(scalars, dtype=np.int64)
        self.names = [*self.features, *(names[c] for c in scalars), *(f"axle_is_{j + 1}" for j in range(N_AXLES))]
        self.size = len(self.names)

    def split(self, obs: np.ndarray) -> np.ndarray:
        """(B, n) observations -> (6 B, size) per-axle observations, copy-major (copy i, axle j → 6 i + j)."""
        obs = np.asarray(obs, dtype=np.float32)
        b = obs.shape[0]
        per = obs[:, self.axle_cols].transpose(0, 2, 1)                    # (B, 6, n_features)
        sc = np.broadcast_to(obs[:, None, self.scalar_cols], (b, N_AXLES, self.scalar_cols.size))
        onehot = np.broadcast_to(np.eye(N_AXLES, dtype=np.float32), (b, N_AXLES, N_AXLES))
        return np.concatenate([per, sc, onehot], axis=2).reshape(b * N_AXLES, self.size)


def layout_for(env_names: list[str]) -> AxleLayout:
    """The per-axle layout of an env's observation names with the residual entries appended."""
    return AxleLayout([*env_names, *extra_names()])


class AxleVecEnv(VecEnv):
    """SB3 VecEnv of 6 N axle agents over an SB3 VecEnv of N LocoTraction-v0 copies (residual mode)."""

    INFO_KEYS = ("tractive_force", "power_density", "envelope_force")  # the info entries its rewards read, in order

    def __init__(self, venv, base: str, scale: float, target: str = "torque", alpha: float = LOWPASS_ALPHA,
                 tuning: str | None = None) -> None:
        self.venv = venv
        self.n = venv.num_envs
        self.residual = Residual(venv, base, scale, target, alpha, tuning)
        self.layout = layout_for(list(venv.get_attr("observation_names")[0]))
        task = venv.venv.task
        self.wear_weight, self.threshold = task.cfg.wear_weight, task.cfg.params.wear.type3_power_density
        space = gym.spaces.Box(-np.inf, np.inf, (self.layout.size,), np.float32)
        super().__init__(N_AXLES * self.n, space, gym.spaces.Box(-1.0, 1.0, (1,), np.float32))

    def reset(self):
        self.residual.r = None
        return self.layout.split(self.residual.observe(self.venv.reset(), None))

    def step_async(self, actions: np.ndarray) -> None:
        self.venv.step_async(self.residual.act(np.asarray(actions).reshape(self.n, N_AXLES)))

    def step_wait(self):
        obs, _, done, infos = self.venv.step_wait()
        rew = axle_rewards(*(np.array([d[k] for d in infos]) for k in self.INFO_KEYS), self.wear_weight, self.threshold)
        terminal = {}
        for i in np.flatnonzero(done):
            t = infos[i].get("terminal_observation")
            if t is not None:
                terminal[i] = self.layout.split(self.residual.augment_terminal(t, i)[None])
        out_obs = self.layout.split(self.residual.observe(obs, done))
        out_infos: list[dict[str, Any]] = []
        for i, d in enumerate(infos):
            if i in terminal:
                out_infos.extend({**d, "terminal_observation": terminal[i][j]} for j in range(N_AXLES))
            else:
                out_infos.extend(dict(d) if done[i] else d for _ in range(N_AXLES))
        return out_obs, rew.astype(np.float32).reshape(-1), np.repeat(done, N_AXLES), out_infos

    # -- the rest of the VecEnv interface, delegated per copy --------------------------------
    def close(self) -> None:
        self.venv.close()

    def seed(self, seed: int | None = None):
        return self.venv.seed(seed)

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [self.venv.get_attr(attr_name)[0] for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        self.venv.set_attr(attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        return self.venv.env_method(method_name, *method_args, **method_kwargs)

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]
