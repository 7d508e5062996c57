"""One rollout engine: several policies side by side on slices of one batched env.

    from loco_env.rollout import rollout
    rec = rollout([lambda env: baselines.make("pi_creep", env), lambda env: agents.load("ppo").bind(env)],
                  seeds=[200_000, 200_001], steps=2000, options={"scenario": "thesis_low_speed"},
                  env_kwargs={"privileged": True}, record=("creep", "tractive_force"))
    rec["reward"]          # (steps, policies, episodes)
    rec["creep"]           # (steps, policies, episodes, 6)

Policy k drives copies k·E … (k+1)·E − 1 of one ``LocoTractionVectorEnv`` (E = len(seeds)); every
slice is reset with the same seeds and options, so all policies meet identical friction, sensor
errors and initial states.  A policy is built from the env by its builder (``env -> policy``
with the SB3 predictor protocol ``predict(obs, episode_start=..., deterministic=...)``); one that
reads the simulator (the planner) is told its copies through ``use_copies``.  The benchmark,
the baselines' tuner and report, the learning curves and the validation cases all run here.
"""
from __future__ import annotations

import time
from typing import Any, Callable, Sequence

import numpy as np

from .config import resolve
from .vector import LocoTractionVectorEnv
from .versions import FIRST

ROLLOUT_VERSION = FIRST
"""The version of ``env_kwargs`` that name none: the base config the tools, the thesis-claim tests and
the v0 tuning were written against (an env class built directly is the newest version instead)."""
ACTION = "action"  # a record key beside the info keys: the actions the policies sent, (steps, P, E, 6)
PolicyBuilder = Callable[[Any], Any]  # env -> object with predict(obs, episode_start=, deterministic=)


def with_version(env_kwargs: dict | None = None) -> dict:
    """``env_kwargs`` with their version named (``ROLLOUT_VERSION`` where they name none)."""
    return {"version": ROLLOUT_VERSION, **(env_kwargs or {})}


def control_period_of(env_kwargs: dict | None = None) -> float:
    """The control period (s) of an env built with ``env_kwargs``."""
    return resolve(**with_version(env_kwargs)).control_period


def steps_for(seconds: float, env_kwargs: dict | None = None) -> int:
    """Control periods in ``seconds`` for an env built with ``env_kwargs``."""
    return int(round(seconds / control_period_of(env_kwargs)))


def rollout(builders: Sequence[PolicyBuilder], seeds: Sequence[int], steps: int, *,
            options: dict | Sequence[dict | None] | None = None,
            env_kwargs: dict | None = None, record: Sequence[str] = (), deterministic: bool = True,
            progress: Callable[[int], None] | None = None, timing: dict | None = None,
            after_reset: Callable[[Any, list[int]], None] | None = None) -> dict[str, np.ndarray]:
    """Run every policy on every seed for ``steps`` control periods (no truncation inside).

    ``options``: the reset options of every copy, or one entry per seed (episodes of several scenarios side by
    side in one batch: each group of equal options is reset with its ``reset_mask``).
    Returns ``reward`` (steps, P, E) and each ``record`` info key (steps, P, E, ...) or ``ACTION``;
    string keys (``condition``) as object arrays.  ``progress(step)`` is called after every step.
    ``timing`` (a dict) receives the wall time: ``predict_s`` (P,) in each policy's ``predict``,
    ``step_s`` in the batched ``env.step`` (all P × E copies), and ``steps``.  ``after_reset(env, seeds)``
    (seeds: one per copy) is called once right after the reset, before the first action: a hook that
    may change the env's state (``agents.noise`` perturbs its last bits); the reset's observation is
    the one the policies see first.  Without it the rollout is unchanged."""
    n_pol, n_ep = len(builders), len(seeds)
    venv = LocoTractionVectorEnv(num_envs=n_pol * n_ep, max_episode_steps=steps + 1, **with_version(env_kwargs))
    policies = [build(venv) for build in builders]
    for k, pol in enumerate(policies):
        if hasattr(pol, "use_copies"):  # a policy that reads the simulator: its slice
            pol.use_copies(np.arange(k * n_ep, (k + 1) * n_ep))
    copy_seeds = [s for _ in policies for s in seeds]
    obs = _reset(venv, copy_seeds, options, n_ep)
    if after_reset is not None:
        after_reset(venv, copy_seeds)
    out: dict[str, np.ndarray] = {"reward": np.empty((steps, venv.num_envs))}
    start = np.ones(n_ep, bool)
    actions = np.empty((venv.num_envs, 6), np.float32)
    info: dict[str, Any] = {}
    clock, predict_s, step_s = time.perf_counter, np.zeros(n_pol), 0.0
    for t in range(steps):
        for k, pol in enumerate(policies):
            sl = slice(k * n_ep, (k + 1) * n_ep)
            t0 = clock()
            actions[sl] = pol.predict(obs[sl], episode_start=start if t == 0 else None,
                                      deterministic=deterministic)[0]
            predict_s[k] += clock() - t0
        t0 = clock()
        obs, reward, _, _, info = venv.step(actions)
        step_s += clock() - t0
        out["reward"][t] = reward
        for key in record:
            value = actions.copy() if key == ACTION else np.asarray(info[key])
            if key not in out:  # strings as objects: a fixed width would cut a longer later name
                out[key] = np.empty((steps, *value.shape), dtype=object if value.dtype.kind in "USO" else value.dtype)
            out[key][t] = value
        if progress is not None:
            progress(t)
    venv.close()
    if timing is not None:
        timing.update(predict_s=predict_s, step_s=step_s, steps=steps)
    return {k: v.reshape(steps, n_pol, n_ep, *v.shape[2:]) for k, v in out.items()}


def _reset(venv, copy_seeds: list[int], options: dict | Sequence[dict | None] | None, n_ep: int) -> np.ndarray:
    """Reset every copy (seeds one per copy) with ``rollout``'s ``options``; the observations."""
    if options is None or isinstance(options, dict):
        return venv.reset(seed=copy_seeds, options=options)[0]
    per_episode = list(options)
    if len(per_episode) != n_ep:
        raise ValueError(f"rollout options: one entry per seed ({n_ep}), got {len(per_episode)}")
    per_copy = per_episode * (venv.num_envs // n_ep)
    groups: list[dict | None] = []
    for opt in per_copy:
        if opt not in groups:
            groups.append(opt)
    for opt in groups:
        mask = np.array([o == opt for o in per_copy])
        obs, _ = venv.reset(seed=copy_seeds, options={**(opt or {}), "reset_mask": mask})
    return obs
