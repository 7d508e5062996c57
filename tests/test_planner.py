"""The receding-horizon planner (baselines/planner.py): its model of the reward and the state is
the env's, and it bounds the baselines from above."""
import numpy as np
import pytest

import baselines
from baselines.planner import Planner, axle_rewards
from baselines.rollout import side_by_side
from loco_env.vector import LocoTractionVectorEnv


def test_axle_rewards_sum_to_the_env_reward():
    venv = LocoTractionVectorEnv(num_envs=4)
    venv.reset(seed=[1, 2, 3, 4], options={"scenario": "thesis_wear_low_speed"})
    rng = np.random.default_rng(0)
    for _ in range(50):
        _, reward, *_ = venv.step(rng.uniform(-0.6, 0.1, (4, 6)))
        np.testing.assert_allclose(axle_rewards(venv.task.physics, venv.task.cfg.wear_weight).sum(axis=1), reward,
                                   rtol=1e-9, atol=1e-9)


def test_planning_copies_predict_the_env_exactly():
    """A plan rolled out on the clones earns what the env pays for it (sensors on: the noise
    enters only the observations)."""
    venv = LocoTractionVectorEnv(num_envs=2)
    venv.reset(seed=[10, 11], options={"scenario": "thesis_low_speed"})
    for _ in range(30):
        venv.step(np.full((2, 6), -0.2))
    planner = Planner(venv, horizon=12, knots=3, samples=3, replan=4)
    planner._allocate(2)
    seqs = np.random.default_rng(1).uniform(-0.8, 0.0, (2, 3, 3, 6))
    predicted = planner._rollout(np.array([0, 1]), seqs)  # (2 copies, 3 samples, 6 axles)
    for k in range(3):
        sub = LocoTractionVectorEnv(num_envs=2)
        sub.reset(seed=[10, 11], options={"scenario": "thesis_low_speed"})
        for _ in range(30):
            sub.step(np.full((2, 6), -0.2))
        total = np.zeros((2, 6))
        for h in range(12):
            sub.step(seqs[:, k, h // 4])
            total += axle_rewards(sub.task.physics, sub.task.cfg.wear_weight)
        np.testing.assert_allclose(predicted[:, k], total, rtol=1e-12, atol=1e-12)


def test_bad_planner_settings_raise():
    venv = LocoTractionVectorEnv(num_envs=1)
    for kw, match in (({"horizon": 10, "knots": 3}, "multiple"), ({"samples": 2}, "samples"),
                      ({"replan": 0}, "replan"), ({"elite": 0.0}, "elite")):
        with pytest.raises(ValueError, match=match):
            Planner(venv, **kw)
    with pytest.raises(ValueError, match="planner"):
        baselines.make("planner", venv, horizon=0)


@pytest.mark.slow
def test_planner_is_above_every_baseline_and_the_agent_on_a_quick_case():
    """2 s of the low-speed case (FM rail from 11 km/h): the planner earns more than every
    baseline, the oracle included, and the shipped agent (same seed, friction and sensors)."""
    import agents
    names = [n for n in baselines.NAMES if n != "pi_creep_thesis"]
    h = side_by_side({"planner": "planner", **{n: n for n in names},
                      "ppo": lambda env: agents.load("ppo").bind(env)}, "thesis_low_speed", 2.0, seed=200_000)
    score = {n: v["reward"].mean() for n, v in h.items()}
    best = max((s, n) for n, s in score.items() if n != "planner")
    assert score["planner"] > best[0], (score["planner"], best)
