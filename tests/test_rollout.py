"""The rollout engine (loco_env/rollout.py): slices, seeds, records, and the single env it stands for."""
import gymnasium as gym
import numpy as np

import loco_env  # noqa: F401  (registers the env)
from loco_env.rollout import ROLLOUT_VERSION, rollout, steps_for


class Constant:
    """A policy that always cuts torque by ``a`` (records how it was called)."""

    def __init__(self, env, a: float):
        self.a, self.starts = a, []

    def predict(self, obs, episode_start=None, deterministic=True):
        self.starts.append(episode_start)
        return np.full((len(obs), 6), self.a, np.float32), None


def test_slices_meet_the_same_episodes_and_record_every_key():
    built = []

    def make(a):
        return lambda env: built.append(Constant(env, a)) or built[-1]

    rec = rollout([make(-0.2), make(0.0), make(-0.2)], seeds=[4, 9], steps=12,
                  options={"scenario": "thesis_low_speed"}, record=("creep", "condition", "speed"))
    assert rec["reward"].shape == (12, 3, 2) and rec["creep"].shape == (12, 3, 2, 6)
    assert rec["condition"].dtype == object and rec["condition"][0, 0, 0, 0] == "dry"
    np.testing.assert_array_equal(rec["creep"][:, 0], rec["creep"][:, 2])  # same policy, same seeds: same run
    assert not np.array_equal(rec["creep"][:, 0], rec["creep"][:, 1])
    assert all(p.starts[0].all() and p.starts[0].shape == (2,) and p.starts[1] is None for p in built)


def test_a_slice_is_the_single_env_with_that_seed():
    rec = rollout([lambda env: Constant(env, -0.3)], seeds=[21], steps=15, record=("tractive_force",))
    env = gym.make(ROLLOUT_VERSION)  # env_kwargs that name no version: rollout's base version
    env.reset(seed=21)
    for t in range(15):
        _, r, *_, info = env.step(np.full(6, -0.3, np.float32))
        assert r == rec["reward"][t, 0, 0]
        np.testing.assert_array_equal(info["tractive_force"], rec["tractive_force"][t, 0, 0])


def test_steps_follow_the_control_period():
    assert steps_for(20.0) == 2000 and steps_for(1.0, {"control_period": 0.05}) == 20


def test_timing_reports_each_policys_predict_and_the_env_step():
    clock: dict = {}
    rollout([lambda env: Constant(env, 0.0), lambda env: Constant(env, -0.1)], seeds=[1, 2], steps=5, timing=clock)
    assert clock["steps"] == 5 and clock["predict_s"].shape == (2,)
    assert (clock["predict_s"] > 0).all() and clock["step_s"] > 0


def test_episodes_of_several_scenarios_in_one_batch_are_their_own_runs():
    """Per-seed options (suite v2 batches a family's scenarios together): each copy's run is the run of its
    scenario and seed alone, to the bit, whatever shares the batch; a wrong count is refused."""
    import pytest
    make = [lambda env: Constant(env, -0.1), lambda env: Constant(env, 0.0)]
    scen = [{"scenario": "thesis_low_speed"}, None, {"scenario": "thesis_wear_low_speed"}, {"scenario": "thesis_low_speed"}]
    both = rollout(make, seeds=[3, 5, 7, 9], steps=20, options=scen, record=("creep",))
    for e, (opt, seed) in enumerate(zip(scen, [3, 5, 7, 9])):
        alone = rollout(make, seeds=[seed], steps=20, options=opt, record=("creep",))
        for key in ("reward", "creep"):
            np.testing.assert_array_equal(both[key][:, :, e], alone[key][:, :, 0])
    with pytest.raises(ValueError, match="one entry per seed"):
        rollout(make, seeds=[3, 5, 7], steps=2, options=scen)


def test_a_family_in_one_batch_gives_the_rows_of_one_batch_per_scenario():
    """Suite v2's one-batch families: the same episode rows, in the same order, as one rollout per scenario."""
    from agents.family_benchmark import run_families
    from loco_env.suite import family
    fams = [family("thesis", "v2")]
    kw = {"version": "LocoTraction-v4"}
    runs = [run_families(["pi_creep_thesis", "oracle"], fams, 2, kw, progress=False, seconds=0.3, tuning="v2",
                         one_batch=b).episodes for b in (False, True)]
    assert len({r["scenario"] for r in runs[0]}) == 2 and runs[0] == runs[1]
    assert run_families(["notch"], fams, 0, kw, progress=False, seconds=0.3, one_batch=True).episodes == []
