"""Core smoke set: what a user with only ``pip install -e .`` (no extras) can run.

CI runs this file alone in a second, fresh virtualenv holding the core dependencies and the test
runner only (``.ci/run``); in the dev venv it runs with the rest of the suite.  Nothing here may
import torch, stable-baselines3, ``agents`` or ``train.py``: ``test_training_stack_not_loaded``
checks it at the end of the module in either venv.
"""
import os
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import baselines
import loco_env  # noqa: F401  (registers the env)
from loco_env import ENV_ID
from loco_env.params import DRIVE_KINDS
from loco_env.scenarios import SCENARIO_NAMES
from loco_env.vector import LocoTractionVectorEnv

SMOKE_STEPS = 100
TRAINING_STACK = ("torch", "stable_baselines3", "sb3_contrib", "agents", "train")


def test_the_benchmarks_version_is_the_newest_and_gymnasium_says_nothing_about_it():
    """Issue 39: no gymnasium notice tells a README user to upgrade (an older id still gets one)."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        gym.make(ENV_ID)
    assert not [w for w in seen if "out of date" in str(w.message)], [str(w.message) for w in seen]
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        gym.make("LocoTraction-v1")
    assert any("out of date" in str(w.message) for w in seen)  # the check can see a notice


def test_gymnasium_checker_passes():
    env = gym.make(ENV_ID).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)


@pytest.mark.parametrize("autoreset_mode", ["NextStep", "SameStep"])
def test_vector_env_follows_the_gymnasium_vector_api(autoreset_mode):
    """Gymnasium has no checker for native vector envs: the parts of its contract a user meets
    (spaces, reset/step shapes and dtypes, seeding, autoreset metadata)."""
    venv = gym.make_vec(ENV_ID, num_envs=3, autoreset_mode=autoreset_mode, max_episode_steps=4)
    n = venv.num_envs
    assert venv.observation_space.shape == (n, *venv.single_observation_space.shape)
    assert venv.action_space.shape == (n, *venv.single_action_space.shape)
    obs, info = venv.reset(seed=7)
    assert obs in venv.observation_space and isinstance(info, dict)
    again, _ = venv.reset(seed=7)
    np.testing.assert_array_equal(obs, again)  # same seed, same first observation
    venv.action_space.seed(0)
    for _ in range(6):  # across the truncation at step 4
        obs, reward, term, trunc, info = venv.step(venv.action_space.sample())
        assert obs in venv.observation_space
        assert reward.shape == (n,) and term.shape == (n,) and trunc.shape == (n,)
        assert term.dtype == bool and trunc.dtype == bool and np.isfinite(reward).all()
    assert str(venv.metadata["autoreset_mode"].value) == autoreset_mode
    venv.close()


@pytest.mark.parametrize("scenario", SCENARIO_NAMES)
def test_every_baseline_runs_on_every_scenario(scenario):
    """Each baseline on its own slice of one vector env for SMOKE_STEPS steps: finite actions in
    the action space, finite rewards."""
    names = list(baselines.NAMES)
    venv = LocoTractionVectorEnv(num_envs=len(names), privileged=True, max_episode_steps=SMOKE_STEPS + 1)
    policies = [baselines.make(name, venv) for name in names]
    for k, p in enumerate(policies):
        if hasattr(p, "use_copies"):  # a policy that reads the simulator (the oracle): its slice
            p.use_copies([k])
    obs, _ = venv.reset(seed=[11] * len(names), options={"scenario": scenario})
    start = np.ones(1, bool)
    for t in range(SMOKE_STEPS):
        act = np.concatenate([p.predict(obs[k:k + 1], episode_start=start if t == 0 else None)[0]
                              for k, p in enumerate(policies)])
        assert np.isfinite(act).all() and np.abs(act).max() <= 1.0, scenario
        obs, reward, *_ = venv.step(act)
        assert np.isfinite(reward).all(), {n: r for n, r in zip(names, reward)}
    venv.close()


@pytest.mark.parametrize("drive", DRIVE_KINDS)
def test_every_drive_runs(drive):
    env = gym.make(ENV_ID, drive=drive)
    env.reset(seed=3, options={"scenario": "thesis_low_speed"})
    for _ in range(SMOKE_STEPS):
        _, reward, term, trunc, info = env.step(np.full(6, -0.2, np.float32))
        assert np.isfinite(reward) and not term
    assert info["total_tractive_force"] > 0
    env.close()


def test_baselines_report_command_runs():
    out = subprocess.run([sys.executable, "-m", "baselines", "--seconds", "0.2"], capture_output=True, text=True,
                         check=True).stdout
    assert out.count("| thesis_") == len(loco_env.scenarios.THESIS_SUITE) * len(baselines.NAMES)


@pytest.mark.skipif(not os.environ.get("LOCO_CORE_ONLY"), reason="in the dev venv other modules import the stack")
def test_training_stack_not_loaded():
    """In CI's core venv (``LOCO_CORE_ONLY=1``; torch and SB3 are not installed there, so an import
    of them fails loudly anyway): nothing above imported ``agents`` or ``train`` either."""
    assert not sorted({m.split(".")[0] for m in sys.modules} & set(TRAINING_STACK))
