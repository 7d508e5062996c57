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

from loco_env.task import DEFAULTS
from loco_env.vector import LocoTractionVectorEnv

RECORD = ("time", "speed", "creep", "tractive_force", "normal_force", "power_density", "wear_index",
          "mass_loss", "axle_torque", "total_tractive_force", "total_mass_loss", "reward_traction",
          "reward_wear", "cost", "condition")


def side_by_side(policies: dict[str, Any], scenario: str | dict, seconds: float, seed: int = 0,
                 env_kwargs: dict | None = None, record: tuple[str, ...] = RECORD,
                 progress: Callable[[int], None] | None = None) -> dict[str, dict[str, np.ndarray]]:
    """Run each policy (a baseline name, or an object with ``predict`` built from the env by
    a callable ``env -> policy``) for ``seconds`` on ``scenario`` (a name or reset options);
    returns per-policy time histories of the ``record`` info keys plus ``reward``."""
    from . import make
    kw = {"privileged": True, **(env_kwargs or {})}
    names = list(policies)
    n_steps = int(round(seconds / kw.get("control_period", DEFAULTS.control_period)))
    venv = LocoTractionVectorEnv(num_envs=len(names), max_episode_steps=n_steps + 1, **kw)
    built = []
    for spec in policies.values():
        if isinstance(spec, str):
            built.append(make(spec, venv))
        elif callable(spec) and not hasattr(spec, "predict"):
            built.append(spec(venv))
        else:
            built.append(spec)
    for k, p in enumerate(built):
        if hasattr(p, "use_copies"):  # a policy that reads the simulator (the planner): its copy
            p.use_copies([k])
    options = {"scenario": scenario} if isinstance(scenario, str) else dict(scenario)
    obs, info = venv.reset(seed=[seed] * len(names), options=options)
    hist: dict[str, dict[str, list]] = {n: {k: [] for k in (*record, "reward")} for n in names}
    start = np.ones(1, bool)
    for step in range(n_steps):
        acts = np.concatenate([p.predict(obs[k:k + 1], episode_start=start if step == 0 else None)[0]
                               for k, p in enumerate(built)])
        obs, rew, _, _, info = venv.step(acts)
        for k, n in enumerate(names):
            for key in record:
                hist[n][key].append(info[key][k])
            hist[n]["reward"].append(rew[k])
        if progress is not None:
            progress(step)
    return {n: {k: np.array(v) for k, v in h.items()} for n, h in hist.items()}
