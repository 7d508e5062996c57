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

from .env import reward_space
from .config import DEFAULTS, resolve
from .scenarios import check_option_keys
from .task import TERM_COLUMNS, TractionTask


class LocoTractionVectorEnv(VectorEnv):
    """``num_envs`` copies of LocoTraction-v0 in one batched kernel (see ``LocoTractionEnv``
    for the task).  Episodes truncate after ``max_episode_steps``; ``autoreset_mode`` is
    NEXT_STEP (Gymnasium default) or SAME_STEP (final observation and info in
    ``info["final_obs"]`` / ``info["final_info"]``).  ``reset_options``: reset options (as the single env's,
    e.g. ``{"initial_speed": 0.0}`` for standstill starts) that every reset of every copy applies, autoresets
    included; an explicit ``reset(options=)`` overrides them key by key.  Rendering is not supported."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = None,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP, render_mode: str | None = None,
                 reset_options: dict | None = None, **kwargs: Any) -> None:
        if not (isinstance(num_envs, (int, np.integer)) and num_envs >= 1):
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if render_mode is not None:
            raise ValueError(f"render_mode={render_mode!r}: LocoTractionVectorEnv does not render; render a single LocoTractionEnv")
        self.config = resolve(**kwargs)
        self.reset_options = check_option_keys(dict(reset_options or {}), "reset_options")
        # default: the registered TimeLimit of the single env (DEFAULTS' episode, whatever the period)
        max_episode_steps = DEFAULTS.episode_steps if max_episode_steps is None else max_episode_steps
        if not (isinstance(max_episode_steps, (int, np.integer)) and max_episode_steps >= 1):
            raise ValueError(f"max_episode_steps must be a positive integer, got {max_episode_steps!r}")
        mode = AutoresetMode(autoreset_mode)
        if mode == AutoresetMode.DISABLED:
            raise ValueError("autoreset_mode DISABLED is not supported; use NEXT_STEP or SAME_STEP")
        self.num_envs = int(num_envs)
        self.max_episode_steps = int(max_episode_steps)
        self.task = TractionTask(self.num_envs, self.config)
        self.physics = self.task.physics
        self.single_observation_space = self.task.observation_space
        self.single_action_space = self.task.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_names = self.task.names
        self.observation_scales = self.task.scales.tolist()
        self.reward_space = reward_space(self.config.reward_mode)
        self.metadata = {**self.metadata, "autoreset_mode": mode,
                         "render_fps": int(round(1.0 / self.config.control_period))}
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
        options = {**self.reset_options, **(options or {})}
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
        self.task.reset(idx, self.rngs, [options] * len(idx))
        self._autoreset[idx] = False
        return self.task.obs.copy(), self._infos(self.task.info())

    # -- step -----------------------------------------------------------------
    def step(self, actions):
        if not self._started:
            raise RuntimeError("LocoTractionVectorEnv.step() called before reset()")
        task = self.task
        a = task.check_actions(actions)
        redo = np.flatnonzero(self._autoreset)
        next_step = self.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
        if next_step and redo.size:
            a = a.copy()
            a[redo] = 0.0
            task.step(a, self.rngs, active=~self._autoreset)
            task.reset(redo, self.rngs, [self.reset_options or None] * redo.size)
        else:
            task.step(a, self.rngs)
        rewards = task.rewards().copy()
        terminated = np.zeros(self.num_envs, bool)
        truncated = task.steps >= self.max_episode_steps
        if redo.size:
            rewards[redo] = 0.0
            truncated[redo] = False
        infos = self._infos(task.info())
        done = np.flatnonzero(truncated | terminated)
        if not next_step and done.size:
            mask = np.zeros(self.num_envs, bool)
            mask[done] = True
            final_obs = np.empty(self.num_envs, dtype=object)
            for i in done:
                final_obs[i] = task.obs[i]
            infos["final_info"] = dict(infos)
            infos["final_obs"] = final_obs
            infos["_final_obs"] = infos["_final_info"] = mask
            step_block = task.block
            task.reset(done, self.rngs, [self.reset_options or None] * done.size)
            # reset copies report their new state; the reward terms stay those of the final step
            block = task.block
            cols = [c for _, c in TERM_COLUMNS]
            block[np.ix_(done, cols)] = step_block[np.ix_(done, cols)]
            infos.update(self._infos(task.info()))
        else:
            self._autoreset = truncated | terminated
        return task.obs, rewards, terminated, truncated, infos

    def _infos(self, info: dict[str, np.ndarray]) -> dict[str, Any]:
        """Gymnasium vector info: each key an array over copies, with a ``_key`` mask (all true)."""
        mask = np.ones(self.num_envs, bool)
        out = {}
        for k, v in info.items():
            out[k] = v
            out["_" + k] = mask
        return out
