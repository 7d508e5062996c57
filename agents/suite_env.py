"""Training on the families of a benchmark suite (``loco_env.suite.SUITES``): one SB3 VecEnv of many.

Suite v1 (``FAMILIES``) runs on ``LocoTraction-v1``, suite v2 (``FAMILIES_V2``, issue 40) on
``LocoTraction-v4`` (``SUITE_VERSIONS``); each family draws its own suite's seed blocks.

A family changes env arguments (sensors, train, episode length) and its scenarios, so each
(family, scenario) pair gets its own batched env (``loco_env.sb3.SB3VecEnv``, wrapped by the
config's action mode); ``ConcatVecEnv`` puts them side by side behind one SB3 ``VecEnv``.
The copies draw the family's **training** seeds (``Family.episodes("train", …)``): copy k of
family f (its place in its suite) starts from seed f · ``FAMILY_TRAIN_BLOCK`` + offset + k (both
suites' training base is 0: the training range is shared), ``offset`` the run's
``--seed``, and autoresets continue its own scenario stream.  The evaluation env draws the
families' **tuning** seeds, the same ones at every evaluation.

Config (``agents/ppo.yml``)::

    suite: {version: v1, families: all, weights: {}}

``version``: a suite of ``SUITE_VERSIONS`` (the env id follows it); ``families``: ``all`` or a list
of that suite's names; ``weights``: relative share of the copies per family (default 1 each); the
copies of a family are split over its scenarios as its episodes are (episode k runs scenario k mod m).
``standstill`` (optional): ``{family: share}``, the share (0, 1] of that family's copies of each scenario (at
least one) whose every episode starts from rest (reset option ``initial_speed: 0``, kept over autoresets by
``LocoTractionVectorEnv(reset_options=)``); the rest start as the family does.  Absent, the config resolves as
before the key existed.
"""
from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np
from stable_baselines3.common.vec_env import VecEnv

from loco_env.rollout import steps_for
from loco_env.suite import FAMILY_TRAIN_BLOCK, SUITES, Family, family, suite_spec

SUITE_VERSIONS = {name: spec.env_id for name, spec in SUITES.items()}  # suite name -> the env version it is measured on


def check_suite(cfg: dict[str, Any] | str | None) -> dict[str, Any] | None:
    """``{"version": "v1" | "v2", "families": [names], "weights": {name: w}}`` with defaults (the
    version's families), or None; ``ValueError`` names a bad entry."""
    if cfg is None:
        return None
    cfg = {"version": cfg} if isinstance(cfg, str) else dict(cfg)
    unknown = set(cfg) - {"version", "families", "weights", "standstill"}
    if unknown:
        raise ValueError(f"suite: unknown keys {sorted(unknown)}; valid: ['families', 'standstill', 'version', 'weights']")
    version = cfg.get("version", "v1")
    if version not in SUITE_VERSIONS:
        raise ValueError(f"suite version {version!r}: must be one of {list(SUITE_VERSIONS)}")
    names = cfg.get("families", "all")
    names = list(suite_spec(version).names) if names == "all" else [family(n, version).name for n in names]
    if not names:
        raise ValueError("suite families: empty")
    weights = {n: 1.0 for n in names}
    for name, w in (cfg.get("weights") or {}).items():
        if name not in weights:
            raise ValueError(f"suite weights: {name!r} is not one of the families {names}")
        if not (np.isfinite(w) and w > 0):
            raise ValueError(f"suite weights[{name!r}] = {w!r}: must be > 0")
        weights[name] = float(w)
    out = {"version": version, "families": names, "weights": weights}
    if "standstill" in cfg:
        out["standstill"] = {}
        for name, share in (cfg["standstill"] or {}).items():
            if name not in weights:
                raise ValueError(f"suite standstill: {name!r} is not one of the families {names}")
            if not (isinstance(share, (int, float)) and 0 < share <= 1):
                raise ValueError(f"suite standstill[{name!r}] = {share!r}: must be a share in (0, 1]")
            out["standstill"][name] = float(share)
    return out


STANDSTILL = {"initial_speed": 0.0}  # the reset option of a standstill start (as tools/heldout.py's cases)


def allocate(n_envs: int, weights: dict[str, float]) -> dict[str, int]:
    """Copies per family, proportional to ``weights`` (largest remainders), at least 1 each."""
    if n_envs < len(weights):
        raise ValueError(f"n_envs={n_envs}: the suite needs at least one copy per family ({len(weights)})")
    total = sum(weights.values())
    exact = {n: n_envs * w / total for n, w in weights.items()}
    out = {n: max(1, int(np.floor(x))) for n, x in exact.items()}
    for n in sorted(exact, key=lambda n: exact[n] - np.floor(exact[n]), reverse=True):
        if sum(out.values()) >= n_envs:
            break
        out[n] += 1
    while sum(out.values()) > n_envs:  # the at-least-one rule overshot: take from the largest
        out[max(out, key=out.get)] -= 1
    return out


def family_groups(suite: dict[str, Any], n_envs: int, split: str) -> list[tuple[Family, str, list[int], dict]]:
    """(family, scenario, seeds relative to the run's offset, reset options) of every batched group: the family's
    first episodes of ``split`` (its suite's seeds), grouped per scenario; a ``standstill`` family's scenario
    group split in two, its first seeds (the share, at least one) starting from rest (``STANDSTILL``)."""
    fams = {f.name: f for f in suite_spec(suite["version"]).families}
    rest = suite.get("standstill") or {}
    groups = []
    for name, n in allocate(n_envs, suite["weights"]).items():
        for scenario, seeds in fams[name].by_scenario(split, n):
            k = min(len(seeds), max(1, round(rest[name] * len(seeds)))) if name in rest else 0
            groups += [(fams[name], scenario, part, opts) for part, opts in ((seeds[:k], STANDSTILL), (seeds[k:], {}))
                       if part]
    return groups


class ConcatVecEnv(VecEnv):
    """Several SB3 VecEnvs (same spaces) side by side as one; ``seed(s)`` seeds group g's copies with
    ``seeds[g] + s`` (through ``seed_envs[g]``, the group's innermost ``SB3VecEnv``)."""

    def __init__(self, envs: Sequence[VecEnv], seed_envs: Sequence[Any], seeds: Sequence[Sequence[int]],
                 limit: int | None = None) -> None:
        self.envs = list(envs)
        self.seed_envs = list(seed_envs)
        self.base_seeds = [list(s) for s in seeds]
        self.limit = limit
        space = self.envs[0].observation_space
        for e in self.envs[1:]:
            if e.observation_space.shape != space.shape or e.action_space.shape != self.envs[0].action_space.shape:
                raise ValueError("ConcatVecEnv: every group needs the same observation and action spaces")
        self.sizes = [e.num_envs for e in self.envs]
        self.bounds = np.cumsum([0, *self.sizes])
        super().__init__(int(self.bounds[-1]), space, self.envs[0].action_space)
        self.seed(0)

    def seed(self, seed: int | None = None) -> list[int]:
        offset = int(seed or 0)
        out = []
        for env, base in zip(self.seed_envs, self.base_seeds):
            seeds = [b + offset for b in base]
            if self.limit is not None and (offset < 0 or any(b % self.limit + offset >= self.limit for b in base)):
                raise ValueError(f"seed {offset}: the copies' seeds leave a family's training block of {self.limit} "
                                 f"seeds (offset + copies per family must stay below {self.limit})")
            env._seeds = seeds  # SB3VecEnv.reset reads them (SB3's VecEnv.seed protocol)
            out += seeds
        return out

    def reset(self):
        return np.concatenate([e.reset() for e in self.envs])

    def step_async(self, actions: np.ndarray) -> None:
        for e, lo, hi in zip(self.envs, self.bounds[:-1], self.bounds[1:]):
            e.step_async(actions[lo:hi])

    def step_wait(self):
        parts = [e.step_wait() for e in self.envs]
        infos = [d for p in parts for d in p[3]]
        return (np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]),
                np.concatenate([p[2] for p in parts]), infos)

    def close(self) -> None:
        for e in self.envs:
            e.close()

    def _where(self, indices) -> list[tuple[VecEnv, int]]:
        idx = self._get_indices(indices)
        return [(self.envs[g], i - int(self.bounds[g])) for i in idx
                for g in [int(np.searchsorted(self.bounds, i, side="right") - 1)]]

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [e.get_attr(attr_name, [j])[0] for e, j in self._where(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        for e, j in self._where(indices):
            e.set_attr(attr_name, value, [j])

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        return [e.env_method(method_name, *method_args, indices=[j], **method_kwargs)[0]
                for e, j in self._where(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [e.env_is_wrapped(wrapper_class, [j])[0] for e, j in self._where(indices)]

    def get_images(self):
        return [img for e in self.envs for img in e.get_images()]


def suite_vec_env(suite: dict[str, Any], n_envs: int, split: str, env_kwargs: dict, info_keys: Sequence[str],
                  action_map: Callable[[VecEnv], VecEnv], fixed: bool) -> ConcatVecEnv:
    """The suite's families as one VecEnv of about ``n_envs`` copies (at least one per family, and each
    family's copies split over its scenarios); ``fixed``: every reset re-seeds the same ``split`` seeds
    (evaluation), else ``seed(s)`` offsets the training seeds by s."""
    from loco_env.sb3 import SB3VecEnv
    envs, raw, seeds = [], [], []
    for fam, scenario, group_seeds, options in family_groups(suite, n_envs, split):
        kw = {**fam.env_kwargs(env_kwargs), "scenario": scenario}
        v = SB3VecEnv(len(group_seeds), info_keys=info_keys, fixed_seed=group_seeds if fixed else None,
                      max_episode_steps=steps_for(fam.seconds, kw), reset_options=options, **kw)
        raw.append(v)
        envs.append(action_map(v))
        seeds.append(group_seeds)
    return ConcatVecEnv(envs, raw, seeds, limit=None if fixed else FAMILY_TRAIN_BLOCK)
