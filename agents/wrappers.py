"""Action parameterisations of the learned agents (applied identically in training and in
``agents.load``), as SB3 ``VecEnvWrapper`` and as a plain function.

``envelope_relative``: the policy's output u ∈ [-1, 1] is a fraction of the torque the drive
offers now, env action = u · envelope_ratio (the observed envelope torque / T_max), so
u = −1 still cuts the full torque and u = −0.1 cuts 10 % at any speed.  With the env's
absolute scale (T_max = 50.8 kN·m) the envelope above ~20 km/h is only 0.17–0.6 T_max, and
a policy needs 2–6× finer outputs there to avoid giving force away.
``absolute``: env action = u.
``ActionModeWrapper`` applies a mode to an SB3 VecEnv (train.py), ``ActionModeEnvWrapper`` to a
single env (rl_zoo3's ``env_wrapper``, ``agents/zoo_config.py``).
``residual``: a low-passed correction added to a designed baseline's action (stateful:
``agents/residual.py``, not ``to_env_action``).
``lowpass``: env action = a_prev + α (u − a_prev), α = 0.5, with a_prev the previous env action
read from the observation (``previous_action_j``), so the map stays a function of the
observation.  A memoryless Gaussian policy trained with ``absolute`` actions settles on
bang-bang outputs (±1 within a few steps at < 3 % creep, torque-rate RMS ≈ 2 000 kN·m/s);
the filter turns such outputs into a smooth torque and gives the policy integral action.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnvWrapper

from loco_env.task import observation_names

ACTION_MODES = ("absolute", "envelope_relative", "lowpass", "residual")
LOWPASS_ALPHA = 0.5


def check_action_mode(mode: str) -> str:
    if mode not in ACTION_MODES:
        raise ValueError(f"unknown action_mode {mode!r}; valid: {list(ACTION_MODES)}")
    return mode


def mode_columns(names: list[str], mode: str) -> np.ndarray:
    """Observation columns a mode reads: the envelope ratio, or the six previous actions."""
    names = list(names)
    if mode == "lowpass":
        return np.array([names.index(f"previous_action_{j}") for j in range(1, 7)])
    return np.array([names.index("envelope_ratio")])


def to_env_action(u: np.ndarray, raw_obs: np.ndarray, mode: str, columns: np.ndarray) -> np.ndarray:
    """Env actions from policy outputs ``u`` (…, 6) and the raw (unnormalised) observations."""
    if mode == "residual":
        raise ValueError("action_mode 'residual' is stateful: use agents.residual.Residual")
    u = np.clip(np.asarray(u, dtype=np.float32), -1.0, 1.0)
    if mode == "absolute":
        return u
    x = np.asarray(raw_obs, dtype=np.float32)[..., columns]
    if mode == "lowpass":
        return (x + LOWPASS_ALPHA * (u - x)).astype(np.float32)
    return (u * np.clip(x, 0.0, 1.0)).astype(np.float32)


def from_env_action(a: np.ndarray, raw_obs: np.ndarray, mode: str, columns: np.ndarray) -> np.ndarray:
    """The policy outputs u ∈ [−1, 1] that ``to_env_action`` maps to env actions ``a`` (…, 6), the
    nearest in range where none does (behaviour cloning's targets, ``agents/bc.py``)."""
    if mode == "residual":
        raise ValueError("action_mode 'residual' is stateful: its policy output has no inverse of one env action")
    a = np.asarray(a, dtype=np.float64)
    if mode == "absolute":
        return np.clip(a, -1.0, 1.0).astype(np.float32)
    x = np.asarray(raw_obs, dtype=np.float64)[..., columns]
    if mode == "lowpass":  # a = x + α (u − x)
        u = x + (a - x) / LOWPASS_ALPHA
    else:  # a = u · ratio; where the drive offers nothing any u gives 0
        ratio = np.clip(x, 0.0, 1.0)
        u = np.divide(a, ratio, out=np.zeros(np.broadcast(a, ratio).shape), where=ratio > 1e-9)
    return np.clip(u, -1.0, 1.0).astype(np.float32)


class ActionModeWrapper(VecEnvWrapper):
    """Applies ``to_env_action`` between the policy and an SB3 VecEnv of LocoTraction-v0."""

    def __init__(self, venv, mode: str, privileged: bool = False, power_density_estimate: bool = True) -> None:
        super().__init__(venv)
        self.mode = check_action_mode(mode)
        if self.mode == "residual":
            raise ValueError("action_mode 'residual': use agents.residual.ResidualVecWrapper")
        self.columns = mode_columns(observation_names(privileged, power_density_estimate), self.mode)
        self._obs: np.ndarray | None = None

    def reset(self):
        self._obs = self.venv.reset()
        return self._obs

    def step_async(self, actions: np.ndarray) -> None:
        self.venv.step_async(to_env_action(actions, self._obs, self.mode, self.columns))

    def step_wait(self):
        obs, rew, done, infos = self.venv.step_wait()
        self._obs = obs
        return obs, rew, done, infos


class ActionModeEnvWrapper(gym.Wrapper):
    """``to_env_action`` around a single LocoTraction-v0 env (a ``gym.Wrapper``, for tools that
    wrap single envs, such as rl_zoo3's ``env_wrapper``); reads the raw observation it last returned."""

    def __init__(self, env: gym.Env, mode: str = "absolute") -> None:
        super().__init__(env)
        cfg = env.unwrapped.task.cfg
        self.mode = check_action_mode(mode)
        if self.mode == "residual":
            raise ValueError("action_mode 'residual': use agents.residual.ResidualEnvWrapper")
        self.columns = mode_columns(observation_names(cfg.privileged, cfg.power_density_estimate), self.mode)
        self._obs: np.ndarray | None = None

    def reset(self, **kwargs):
        self._obs, info = self.env.reset(**kwargs)
        return self._obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(to_env_action(action, self._obs, self.mode,
                                                                               self.columns))
        self._obs = obs
        return obs, reward, terminated, truncated, info
