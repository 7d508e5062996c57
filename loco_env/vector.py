"""Native batched LocoTraction env: one numba call steps every copy, parallel over copies.

    venv = gymnasium.make_vec("LocoTraction-v0", num_envs=64)       # NEXT_STEP autoreset
    from loco_env.sb3 import SB3VecEnv
    sb3_env = SB3VecEnv(num_envs=64, wear_weight=0.2)                # same-step reset for SB3

Copy i reset with seed s draws from its own ``np_random(s)`` stream exactly as a single
``LocoTractionEnv`` reset with seed s, so the two match step for step (tests).
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from gymnasium.utils.seeding import np_random
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .env import DEFAULT_CONTROL_PERIOD, DEFAULT_EPISODE_STEPS, reward_space, single_info
from .params import ModelParams
from .reward import DEFAULT_WEAR_WEIGHT
from .sensors import SensorParams
from .task import TaskConfig, TractionTask


class LocoTractionVectorEnv(VectorEnv):
    """``num_envs`` copies of LocoTraction-v0 in one batched kernel (see ``LocoTractionEnv``
    for the task).  Episodes truncate after ``max_episode_steps``; ``autoreset_mode`` is
    NEXT_STEP (Gymnasium default) or SAME_STEP (final observation and info in
    ``info["final_obs"]`` / ``info["final_info"]``).  Rendering is not supported."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, max_episode_steps: int = DEFAULT_EPISODE_STEPS,
                 control_period: float = DEFAULT_CONTROL_PERIOD, wear_weight: float = DEFAULT_WEAR_WEIGHT,
                 reward_mode: str = "scalar", scenario: str = "random",
                 sensors: SensorParams | dict | bool | None = None, privileged: bool = False,
                 power_density_estimate: bool = True, params: ModelParams | None = None,
                 episode_duration: float = 20.0, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 render_mode: str | None = None) -> None:
        if not (isinstance(num_envs, (int, np.integer)) and num_envs >= 1):
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if not (isinstance(max_episode_steps, (int, np.integer)) and max_episode_steps >= 1):
            raise ValueError(f"max_episode_steps must be a positive integer, got {max_episode_steps!r}")
        if render_mode is not None:
            raise ValueError(f"render_mode={render_mode!r}: LocoTractionVectorEnv does not render; render a single LocoTractionEnv")
        mode = AutoresetMode(autoreset_mode)
        if mode == AutoresetMode.DISABLED:
            raise ValueError("autoreset_mode DISABLED is not supported; use NEXT_STEP or SAME_STEP")
        self.num_envs = int(num_envs)
        self.max_episode_steps = int(max_episode_steps)
        self.config = TaskConfig(params or ModelParams(), float(control_period), float(wear_weight), reward_mode,
                                 SensorParams.coerce(sensors), bool(privileged), bool(power_density_estimate),
                                 scenario, float(episode_duration))
        self.task = TractionTask(self.num_envs, self.config)
        self.single_observation_space = self.task.observation_space
        self.single_action_space = self.task.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_names = self.task.names
        self.observation_scales = self.task.scales.tolist()
        self.reward_space = reward_space(reward_mode)
        self.metadata = {**self.metadata, "autoreset_mode": mode,
                         "render_fps": int(round(1.0 / control_period))}
        self.render_mode = None
        self.rngs: list[np.random.Generator] = [np_random()[0] for _ in range(self.num_envs)]
        self._autoreset = np.zeros(self.num_envs, bool)
        self._started = False

    def decode_observation(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        return self.task.decode(obs)

    @property
    def friction_maps(self) -> list:
        """The ``FrictionMap`` of each copy's current episode."""
        return list(self.task.maps)

    # -- reset ----------------------------------------------------------------
    def reset(self, *, seed: int | Sequence[int | None] | None = None, options: dict | None = None):
        """Reset all copies (or those in ``options["reset_mask"]``).  ``seed``: an int s seeds
        copy i with s + i; a sequence gives one seed per copy.  Other options as the single env."""
        options = dict(options or {})
        mask = np.asarray(options.pop("reset_mask", np.ones(self.num_envs, bool)), dtype=bool)
        if mask.shape != (self.num_envs,):
            raise ValueError(f"reset_mask must have shape ({self.num_envs},), got {mask.shape}")
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed sequence must have {self.num_envs} entries, got {len(seeds)}")
        idx = np.flatnonzero(mask)
        for i in idx:
            if seeds[i] is not None or not self._started:
                self.rngs[i], _ = np_random(seeds[i])
        if seed is not None:
            self._np_random, self._np_random_seed = np_random(seeds[0])
        self._started = True
        self.task.reset(list(idx), self.rngs, [options] * len(idx))
        self._autoreset[idx] = False
        return self.task.observation(), self._infos(self.task.info())

    # -- step -----------------------------------------------------------------
    def step(self, actions):
        if not self._started:
            raise RuntimeError("LocoTractionVectorEnv.step() called before reset()")
        a = self.task.check_actions(actions)
        redo = np.flatnonzero(self._autoreset)
        if self.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP and redo.size:
            a[redo] = 0.0
            self.task.step(a, self.rngs, active=np.flatnonzero(~self._autoreset))
            self.task.reset(list(redo), self.rngs, [None] * redo.size)
        else:
            self.task.step(a, self.rngs)
        terms = self.task.reward_terms()
        rewards = self.task.rewards(terms)
        info = self.task.info(terms)
        terminated = np.zeros(self.num_envs, bool)
        truncated = self.task.steps >= self.max_episode_steps
        if redo.size:
            rewards[redo] = 0.0
            truncated[redo] = False
        obs = self.task.observation()
        infos = self._infos(info)
        done = np.flatnonzero(truncated | terminated)
        if self.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP and done.size:
            mask = np.zeros(self.num_envs, bool)
            mask[done] = True
            final_obs = np.empty(self.num_envs, dtype=object)
            for i in done:
                final_obs[i] = obs[i]
            infos["final_obs"] = final_obs
            infos["final_info"] = self._infos(info)
            infos["_final_obs"] = infos["_final_info"] = mask
            self.task.reset(list(done), self.rngs, [None] * done.size)
            obs = self.task.observation()
            # reset copies report their new state (reward terms stay those of the final step)
            infos.update(self._infos(self.task.info(terms)))
        else:
            self._autoreset = truncated | terminated
        return obs, rewards, terminated, truncated, infos

    def _infos(self, info: dict[str, np.ndarray]) -> dict[str, Any]:
        """Gymnasium vector info: each key an array over copies, with a ``_key`` mask."""
        out = {}
        for k, v in info.items():
            out[k] = v
            out["_" + k] = np.ones(self.num_envs, bool)
        return out

    def single_info(self, info: dict[str, Any], i: int) -> dict[str, Any]:
        """Copy i's entries of a vector info dict, in the single env's format."""
        return single_info({k: v for k, v in info.items() if not k.startswith("_") and not k.startswith("final")}, i)
