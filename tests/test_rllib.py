"""RLlib integration (agents/rllib.py): the registered creator and one PPO training iteration."""
from __future__ import annotations

import time

import numpy as np
import pytest

pytest.importorskip("ray.rllib")

from agents.rllib import env_creator, ppo_config  # noqa: E402
from loco_env.vector import LocoTractionVectorEnv  # noqa: E402


def test_creator_builds_single_and_native_vector_env():
    single = env_creator({"scenario": "thesis_low_speed", "wear_weight": 0.3})
    assert single.unwrapped.config.wear_weight == 0.3
    assert single.spec.max_episode_steps is not None  # the registered TimeLimit
    venv = env_creator({"scenario": "random", "num_envs": 3})
    assert isinstance(venv, LocoTractionVectorEnv) and venv.num_envs == 3
    obs, _ = venv.reset(seed=1)
    assert obs.shape == (3,) + single.observation_space.shape
    with pytest.raises(ValueError, match="vectorize"):
        ppo_config(vectorize="async")
    with pytest.raises(ValueError, match="minibatch"):
        ppo_config(train_batch=64, minibatch=128)


@pytest.mark.slow
def test_one_ppo_iteration_on_the_native_vector_env():
    import ray

    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False, ignore_reinit_error=True)
    try:
        algo = ppo_config(num_envs=4, train_batch=256, minibatch=128, epochs=1, seed=3).build_algo()
        env = algo.env_runner.env.unwrapped
        assert isinstance(env, LocoTractionVectorEnv) and env.num_envs == 4
        weights = {k: np.asarray(v).copy() for k, v in algo.get_module().state_dict().items()}
        start = time.perf_counter()
        result = algo.train()
        print(f"RLlib PPO iteration (256 env steps): {time.perf_counter() - start:.1f} s")
        assert result["num_env_steps_sampled_lifetime"] >= 256
        after = algo.get_module().state_dict()
        changed = [k for k in weights if not np.array_equal(weights[k], np.asarray(after[k]))]
        assert changed, "one PPO iteration changed no weight"
        algo.stop()
    finally:
        ray.shutdown()
