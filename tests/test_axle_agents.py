"""A trained shared-axle residual (one policy for the six axles, agents/axle_policy.py) deploys on a batch:
each copy acts as it would alone, episode starts given per copy or as one flag."""
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import agents
import train
from agents.training import ROOT
from loco_env.vector import LocoTractionVectorEnv
from loco_env.versions import version_kwargs


@pytest.fixture(scope="module")
def axle_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("axle") / "run"
    train.main(["--hyperparams", str(ROOT / "agents" / "ppo_v4.yml"), "-n", "256", "--n-envs", "2",
                "-p", "residual={shared_axles: true}", "suite={version: v2, families: [thesis]}", "n_steps=64",
                "batch_size=256", "n_epochs=1", "critic_warmup=0", "--eval-freq", "0", "--checkpoint-freq", "0",
                "--no-progress", "-v", "0", "-o", str(out)])
    return out


RESTART = 12  # copy 1 (seed 6) starts a new episode here: its residual memory is cleared, the others' kept


def _actions(run, seeds, steps=25, flag_per_copy=True):
    venv = LocoTractionVectorEnv(num_envs=len(seeds), **version_kwargs("LocoTraction-v4"))
    agent = agents.load(run).bind(venv)
    obs, _ = venv.reset(seed=seeds, options={"scenario": "thesis_low_speed"})
    out = []
    for t in range(steps):
        start = (np.full(len(seeds), True) if flag_per_copy else True) if t == 0 else None
        if t == RESTART and flag_per_copy:
            start = np.array([s == 6 for s in seeds])
        act, _ = agent.predict(obs, episode_start=start)
        out.append(act)
        obs, *_ = venv.step(act)
    return np.array(out)


def test_a_batch_of_copies_acts_as_each_copy_alone(axle_run):
    batch = _actions(axle_run, [5, 6, 7])
    assert batch.shape == (25, 3, 6) and np.ptp(batch) > 0
    for k, seed in enumerate((5, 6, 7)):
        np.testing.assert_array_equal(batch[:, k], _actions(axle_run, [seed])[:, 0])
    one_flag = _actions(axle_run, [5, 6, 7], flag_per_copy=False)  # episode_start=True for all, no restart
    np.testing.assert_array_equal(one_flag[:RESTART], batch[:RESTART])
    np.testing.assert_array_equal(one_flag[:, [0, 2]], batch[:, [0, 2]])
    assert not np.array_equal(one_flag[RESTART:, 1], batch[RESTART:, 1])  # the restart reached copy 1 alone
