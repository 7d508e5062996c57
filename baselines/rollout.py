"""Side-by-side rollouts: several policies on copies of one scenario, in one batched env.

    hist = side_by_side({"pi_creep": "pi_creep", "wear_pi": "wear_pi"}, "thesis_low_speed",
                        seconds=10.0, env_kwargs={"control_period": 1e-3, "sensors": False})
    hist["pi_creep"]["creep"]        # (steps, 6) true creep of every axle

Copy k of a ``LocoTractionVectorEnv`` runs policy k; every copy is reset with the same
seed and scenario, so the policies meet identical friction, sensors and initial state.
"""
from __future__ import annotations

from typing import Any, Callable

import numpy as np

from loco_env.rollout import rollout, steps_for

RECORD = ("time", "speed", "creep", "tractive_force", "normal_force", "power_density", "wear_index",
          "mass_loss", "axle_torque", "total_tractive_force", "total_mass_loss", "reward_traction",
          "reward_wear", "cost", "condition", "mu0")


def builder(spec: Any) -> Callable[[Any], Any]:
    """``env -> policy`` for a baseline spec: a name (``baselines.make``), a callable ``env ->
    policy``, or a built policy (an object with ``predict``)."""
    from . import make
    if isinstance(spec, str):
        return lambda env: make(spec, env)
    if callable(spec) and not hasattr(spec, "predict"):
        return spec
    return lambda env: spec


def side_by_side(policies: dict[str, Any], scenario: str | dict, seconds: float, seed: int = 0,
                 env_kwargs: dict | None = None, record: tuple[str, ...] = RECORD,
                 progress: Callable[[int], None] | None = None) -> dict[str, dict[str, np.ndarray]]:
    """Run each policy (see ``builder``) for ``seconds`` on ``scenario`` (a name or reset options),
    one copy each (``loco_env.rollout``); returns per-policy time histories of the ``record``
    info keys plus ``reward``."""
    kw = {"privileged": True, **(env_kwargs or {})}
    options = {"scenario": scenario} if isinstance(scenario, str) else dict(scenario)
    rec = rollout([builder(p) for p in policies.values()], [seed], steps_for(seconds, kw), options=options,
                  env_kwargs=kw, record=record, progress=progress)
    return {n: {k: v[:, i, 0] for k, v in rec.items()} for i, n in enumerate(policies)}
