"""Action parameterisations of the learned agents (applied identically in training and in
``agents.load``), as SB3 ``VecEnvWrapper`` and as a plain function.

``envelope_relative``: the policy's output u ∈ [-1, 1] is a fraction of the torque the drive
offers now, env action = u · envelope_ratio (the observed envelope torque / T_max), so
u = −1 still cuts the full torque and u = −0.1 cuts 10 % at any speed.  With the env's
absolute scale (T_max = 50.8 kN·m) the envelope above ~20 km/h is only 0.17–0.6 T_max, and
a policy needs 2–6× finer outputs there to avoid giving force away.
``absolute``: env action = u.
"""
from __future__ import annotations

import numpy as np
from stable_baselines3.common.vec_env import VecEnvWrapper

from loco_env.task import observation_names

ACTION_MODES = ("absolute", "envelope_relative")


def check_action_mode(mode: str) -> str:
    if mode not in ACTION_MODES:
        raise ValueError(f"unknown action_mode {mode!r}; valid: {list(ACTION_MODES)}")
    return mode


def envelope_column(names: list[str]) -> int:
    return list(names).index("envelope_ratio")


def to_env_action(u: np.ndarray, raw_obs: np.ndarray, mode: str, column: int) -> np.ndarray:
    """Env actions from policy outputs ``u`` (…, 6) and the raw (unnormalised) observations."""
    u = np.clip(np.asarray(u, dtype=np.float32), -1.0, 1.0)
    if mode == "absolute":
        return u
    ratio = np.clip(np.asarray(raw_obs, dtype=np.float32)[..., column:column + 1], 0.0, 1.0)
    return (u * ratio).astype(np.float32)


class ActionModeWrapper(VecEnvWrapper):
    """Applies ``to_env_action`` between the policy and an SB3 VecEnv of LocoTraction-v0."""

    def __init__(self, venv, mode: str, privileged: bool = False, power_density_estimate: bool = True) -> None:
        super().__init__(venv)
        self.mode = check_action_mode(mode)
        self.column = envelope_column(observation_names(privileged, power_density_estimate))
        self._obs: np.ndarray | None = None

    def reset(self):
        self._obs = self.venv.reset()
        return self._obs

    def step_async(self, actions: np.ndarray) -> None:
        self.venv.step_async(to_env_action(actions, self._obs, self.mode, self.column))

    def step_wait(self):
        obs, rew, done, infos = self.venv.step_wait()
        self._obs = obs
        return obs, rew, done, infos
