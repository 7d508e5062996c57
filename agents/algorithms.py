"""The learning algorithms ``train.py`` can run (config key ``algo``) and the observation memory
(config key ``frame_stack``); ``agents.load`` reads both back from a run's metadata.

    algo: ppo            # stable-baselines3 PPO (the default)
    algo: anchored_ppo   # PPO with a pull of the policy's mean to its warm start (anchor_coef; agents/anchored_ppo.py)
    algo: recurrent_ppo  # sb3-contrib RecurrentPPO (an LSTM before the policy and value heads)
    algo: tqc            # sb3-contrib TQC (off-policy, distributional critics)
    frame_stack: 4       # the policy sees the last 4 normalised observations (SB3 VecFrameStack)

The friction under each axle is not observed: a policy must infer it from the history of creep and
adhesion.  ``frame_stack`` and ``recurrent_ppo`` give the policy that history (issue 13, "Memory");
the low-passed residual (``agents/residual.py``) carries only its own output.
"""
from __future__ import annotations

import importlib
from typing import Any

import numpy as np
from gymnasium import spaces

# name -> (module, class, default policy, on-policy?)
ALGORITHMS: dict[str, tuple[str, str, str, bool]] = {
    "ppo": ("stable_baselines3", "PPO", "MlpPolicy", True),
    "anchored_ppo": ("agents.anchored_ppo", "AnchoredPPO", "MlpPolicy", True),
    "recurrent_ppo": ("sb3_contrib", "RecurrentPPO", "MlpLstmPolicy", True),
    "tqc": ("sb3_contrib", "TQC", "MlpPolicy", False),
}
DEFAULT_ALGORITHM = "ppo"
PPO_VARIANTS = ("ppo", "anchored_ppo")  # the algorithms whose policy is PPO's (asymmetric_critic takes these)
DEFAULT_FRAME_STACK = 1  # no stack
MAX_FRAME_STACK = 64


def settings(cfg: dict[str, Any]) -> tuple[str, int]:
    """A config's (algo, frame_stack), with the defaults for a config that names neither."""
    return cfg.get("algo", DEFAULT_ALGORITHM), cfg.get("frame_stack", DEFAULT_FRAME_STACK)


def check_algorithm(name: Any) -> str:
    """``name`` if it is a known algorithm, else ``ValueError`` naming it and the valid ones."""
    if name not in ALGORITHMS:
        raise ValueError(f"unknown algo {name!r}; valid: {list(ALGORITHMS)}")
    return name


def check_frame_stack(k: Any) -> int:
    """The number of stacked observations, an integer in [1, MAX_FRAME_STACK] (1: no stack)."""
    if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= MAX_FRAME_STACK:
        raise ValueError(f"frame_stack {k!r}: must be an integer in [1, {MAX_FRAME_STACK}]")
    return k


def algorithm_class(name: str):
    """The SB3 / sb3-contrib class of algorithm ``name``."""
    module, cls, _, _ = ALGORITHMS[check_algorithm(name)]
    try:
        return getattr(importlib.import_module(module), cls)
    except ImportError as exc:  # sb3-contrib is in the train extra, but a user may lack it
        raise ImportError(f"algo {name!r} needs {module} (pip install -e '.[train]')") from exc


def default_policy(name: str) -> str:
    return ALGORITHMS[check_algorithm(name)][2]


def is_recurrent(name: str) -> bool:
    return check_algorithm(name) == "recurrent_ppo"


def is_on_policy(name: str) -> bool:
    return ALGORITHMS[check_algorithm(name)][3]


def stack_frames(venv, k: int):
    """``venv`` behind SB3's ``VecFrameStack`` of ``k`` observations (``venv`` itself for k = 1)."""
    if check_frame_stack(k) == 1:
        return venv
    from stable_baselines3.common.vec_env import VecFrameStack
    return VecFrameStack(venv, k)


class FrameStacker:
    """The stack of a deployed agent, as ``VecFrameStack`` builds it in training (oldest first;
    a copy starting an episode is zeroed, then gets the new observation last)."""

    def __init__(self, k: int) -> None:
        self.k = check_frame_stack(k)
        self._stack = None

    def __call__(self, obs, episode_start=None):
        from stable_baselines3.common.vec_env.stacked_observations import StackedObservations
        obs = np.asarray(obs, np.float32)
        n = obs.shape[0]
        if self.k == 1:
            return obs
        if self._stack is None or self._stack.stacked_obs.shape[0] != n:
            box = spaces.Box(-np.inf, np.inf, (obs.shape[1],), np.float32)
            self._stack = StackedObservations(n, self.k, box)
            return self._stack.reset(obs).copy()
        done = np.zeros(n, bool) if episode_start is None else np.asarray(episode_start, bool).reshape(n)
        # VecFrameStack reads the terminal observation of a finished copy; a deployed agent has none
        infos = [{"terminal_observation": obs[i]} if done[i] else {} for i in range(n)]
        return self._stack.update(obs, done, infos)[0].copy()

    def reset(self) -> None:
        self._stack = None


def deterministic_actor(model):
    """``x (B, n) -> actions (B, ...)``: ``model.predict(x, deterministic=True)`` bit for bit, without its
    per-call overhead (switching every module's training mode, building a distribution and validating
    its arguments: ≈ 0.5 ms a call, most of an agent's time in the benchmark, issue 39), or ``None``
    where the policy is not a plain ``ActorCriticPolicy`` with a Gaussian head on a Box (then predict).
    The Gaussian's mode is its mean, the action net's output (SB3 ``get_distribution``)."""
    import torch as th
    from stable_baselines3.common.distributions import DiagGaussianDistribution
    from stable_baselines3.common.policies import ActorCriticPolicy, BaseModel
    pol = model.policy
    if (type(pol) is not ActorCriticPolicy or not isinstance(pol.action_dist, DiagGaussianDistribution)
            or not isinstance(model.action_space, spaces.Box) or pol.squash_output):
        return None
    pol.set_training_mode(False)
    low, high, shape = model.action_space.low, model.action_space.high, model.action_space.shape
    obs_shape = model.observation_space.shape

    def act(x: np.ndarray) -> np.ndarray:
        with th.no_grad():
            obs = th.as_tensor(np.asarray(x).reshape((-1, *obs_shape)), device=pol.device)
            features = BaseModel.extract_features(pol, obs, pol.pi_features_extractor)
            mean = pol.action_net(pol.mlp_extractor.forward_actor(features))
        return np.clip(mean.cpu().numpy().reshape((-1, *shape)), low, high)
    return act
