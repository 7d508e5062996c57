"""Adapter from the native batched env to stable-baselines3's ``VecEnv`` (needs the
``train`` extra): same-step reset, ``terminal_observation`` and ``TimeLimit.truncated``
in the per-copy infos, as SB3's own ``DummyVecEnv`` reports them."""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env import VecEnv

from .task import SCALAR_INFO
from .vector import LocoTractionVectorEnv

SB3_INFO_KEYS = tuple(k for k in SCALAR_INFO if k != "scenario") + ("creep", "power_density")


class SB3VecEnv(VecEnv):
    """``SB3VecEnv(num_envs, **env_kwargs)``: PPO & co. train on ``num_envs`` batched copies.

    ``info_keys``: the info entries each per-copy dict carries (building them costs time
    at hundreds of copies).  Seeds set by ``seed(s)`` give copy i the seed s + i.
    ``fixed_seed``: every ``reset()`` re-seeds copy i with fixed_seed + i (or with
    fixed_seed[i], a sequence of ``num_envs`` seeds), so repeated evaluations
    (``EvalCallback``) meet the same held-out scenarios.
    """

    def __init__(self, num_envs: int = 1, info_keys: Sequence[str] = SB3_INFO_KEYS,
                 fixed_seed: int | Sequence[int] | None = None, **env_kwargs: Any) -> None:
        env_kwargs["autoreset_mode"] = AutoresetMode.SAME_STEP
        self.venv = LocoTractionVectorEnv(num_envs=num_envs, **env_kwargs)
        self.info_keys = tuple(info_keys)
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self._actions: np.ndarray | None = None
        if fixed_seed is not None and not isinstance(fixed_seed, (int, np.integer)):
            fixed_seed = [int(s) for s in fixed_seed]
            if len(fixed_seed) != num_envs:
                raise ValueError(f"fixed_seed: {len(fixed_seed)} seeds for {num_envs} copies")
        self.fixed_seed = fixed_seed

    def reset(self):
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        if isinstance(self.fixed_seed, list):
            seeds = list(self.fixed_seed)
        elif self.fixed_seed is not None:
            seeds = [self.fixed_seed + i for i in range(self.num_envs)]
        opts = self._options[0] if self._options and self._options[0] else None
        obs, _ = self.venv.reset(seed=seeds, options=opts)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        obs, rew, term, trunc, info = self.venv.step(self._actions)
        done = term | trunc
        final = info.get("final_info", info)
        # Python scalars and lists per key once per step: far cheaper than .item() per entry.
        keys = self.info_keys
        infos: list[dict[str, Any]] = ([dict(zip(keys, row)) for row in zip(*(info[k].tolist() for k in keys))]
                                       if keys else [{} for _ in range(self.num_envs)])
        if done.any():
            fcols = {k: final[k].tolist() for k in keys}
            for i in np.flatnonzero(done):
                d = infos[i] = {k: fcols[k][i] for k in keys}
                d["terminal_observation"] = info["final_obs"][i]
                d["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
        return obs, rew.astype(np.float32), done, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self.venv, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        method = getattr(self.venv, method_name)
        return [method(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self):
        return [None for _ in range(self.num_envs)]
