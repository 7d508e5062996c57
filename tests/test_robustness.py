"""Robustness: soak (CI size), property-based tests, one simulated hour, bad inputs by class,
determinism across processes."""
import hashlib
import subprocess
import sys
import textwrap

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import loco_env as le
from loco_env.params import DRIVE_KINDS
from loco_env.params import CONDITIONS
from loco_env.scenarios import SCENARIO_NAMES
from loco_env.tools.soak import PATTERNS, SoakFailure, pattern_actions, soak
from loco_env.track import FrictionMap


# -- soak ---------------------------------------------------------------------------
def test_soak_ci_size():
    """CI size of `python -m loco_env.tools.soak` (full size: 1 024 000 steps, 1024 scenarios)."""
    rep = soak(copies=36, steps=400, episode_steps=100, seed=11, progress=False)
    assert rep.steps == 14_400 and rep.episodes >= 36 * 4
    assert 0 < rep.max_creep < 20 and rep.max_vertical < 0.05


@pytest.mark.parametrize("drive", DRIVE_KINDS[1:])  # every kind but the envelope
def test_soak_on_the_detailed_drives(drive):
    """The adversarial action patterns (bang-bang, all ±1, alternating) on every detailed drive:
    every value finite and within the soak's physical bounds."""
    rep = soak(copies=12, steps=150, episode_steps=50, seed=5, progress=False, drive=drive)
    assert rep.steps == 1800 and 0 < rep.max_creep < 20 and rep.max_vertical < 0.05


def test_soak_patterns_cover_the_adversarial_cases():
    a = pattern_actions(0, 12, np.random.default_rng(0))
    assert set(PATTERNS) == {"random", "extreme", "bang_bang", "all_max", "all_min", "alternating"}
    assert np.all(a[3] == 1) and np.all(a[4] == -1) and np.all(np.abs(a[1]) == 1)
    assert np.all(a[5] == -pattern_actions(1, 12, np.random.default_rng(0))[5])


def test_soak_reports_a_blow_up(monkeypatch):
    import loco_env.tools.soak as soak_mod
    monkeypatch.setattr(soak_mod, "MAX_CREEP", 1e-9)
    with pytest.raises(SoakFailure, match="creep"):
        soak(copies=6, steps=3, episode_steps=10, progress=False)


# -- property-based ------------------------------------------------------------------
@settings(max_examples=300, deadline=None)
@given(creep=st.floats(-1.0, 1.0), speed=st.floats(0.0, 40.0), load=st.floats(1e3, 2.5e5),
       cond=st.sampled_from(sorted(CONDITIONS)))
def test_contact_force_finite_and_bounded(creep, speed, load, cond):
    c = CONDITIONS[cond]
    mu = float(le.adhesion_coefficient(creep, speed, load, cond))
    assert np.isfinite(mu)
    # |F| <= μ(w) Q sup_ε (2/π)[k_A ε/(1 + (k_A ε)²) + atan(k_S ε)] (eq. 3.6), μ(w) = μ0[(1 − A)e^(−Bw) + A]
    # (eq. 3.7, w = |s| V); the sup exceeds 1 when k_S > k_A (wet_tian: 1.13, the law overshoots μ at moderate ε).
    eps = np.geomspace(1e-4, 1e12, 40001)
    shape = (2 / np.pi) * np.max(c.k_A * eps / (1 + (c.k_A * eps) ** 2) + np.arctan(c.k_S * eps))
    w = abs(creep) * max(speed, le.ContactParams().min_speed)
    assert abs(mu) <= c.mu0 * ((1 - c.A) * np.exp(-c.B * w) + c.A) * max(shape, 1.0) * (1 + 1e-9)
    assert mu * creep >= 0                                     # the force opposes the slip
    assert float(le.adhesion_coefficient(-creep, speed, load, cond)) == pytest.approx(-mu, abs=1e-15)


_ENV = {}


def _env():
    if not _ENV:
        _ENV["env"] = gym.make("LocoTraction-v0")
    return _ENV["env"]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(actions=st.lists(st.lists(st.floats(-1.0, 1.0, width=32), min_size=6, max_size=6), min_size=1, max_size=60),
       scenario=st.sampled_from(SCENARIO_NAMES), seed=st.integers(0, 2**31 - 1))
def test_env_state_stays_finite_for_any_action_sequence(actions, scenario, seed):
    env = _env()
    obs, _ = env.reset(seed=seed, options={"scenario": scenario})
    for a in actions:
        obs, r, _, _, info = env.step(np.array(a, np.float32))
        assert np.all(np.isfinite(obs)) and np.isfinite(r) and env.observation_space.contains(obs)
    assert np.all(np.isfinite(env.unwrapped.physics.X))


# -- one simulated hour -----------------------------------------------------------------
@pytest.mark.slow
def test_one_simulated_hour_without_drift():
    p = le.ModelParams(train=le.TrainParams(resistance="davis"))
    sim = le.Simulator(p, FrictionMap.uniform("dry"), control_period=0.1, track_energy=True)
    sim.reset(20 / 3.6, 4)
    weight = le.LocomotiveParams().weight
    e0 = sim.mechanical_energy()
    sums = []
    for k in range(36_000):
        sim.step()
        if k % 6000 == 5999:
            sums.append(sim.normal_load.sum())
    assert sim.time == pytest.approx(3600.0)
    assert np.all(np.isfinite(sim.state))
    # static loads: the axle loads keep summing to the weight, from minute 10 to minute 60
    np.testing.assert_allclose(sums, weight, rtol=1e-4)
    e = sim.energy
    balance = e["motor"] - e["creep"] - e["damper"] - e["resistance"] + e["grade"] + e["lift"]
    assert sim.mechanical_energy() - e0 == pytest.approx(balance, rel=0.01)
    assert 40 / 3.6 < sim.speed < 130 / 3.6  # accelerated, and balanced by resistance / the drive


# -- determinism across processes ----------------------------------------------------------
TRAJECTORY = textwrap.dedent("""
    import hashlib, sys
    import numpy as np, gymnasium as gym
    import loco_env
    mode, seed = sys.argv[1], int(sys.argv[2])
    acts = np.random.default_rng(123).uniform(-1, 1, (300, 6)).astype(np.float32)
    h = hashlib.sha256()
    if mode == "single":
        env = gym.make("LocoTraction-v0")
        obs, _ = env.reset(seed=seed)
        h.update(obs.tobytes())
        for a in acts:
            obs, r, *_ = env.step(a)
            h.update(obs.tobytes()); h.update(np.float32(r).tobytes())
    elif mode == "vector":
        venv = gym.make_vec("LocoTraction-v0", num_envs=3)
        obs, _ = venv.reset(seed=[seed, seed + 1, seed + 2])
        h.update(obs[0].tobytes())
        for a in acts:
            obs, r, *_ = venv.step(np.stack([a, -a, a * 0]))
            h.update(obs[0].tobytes()); h.update(np.float32(r[0]).tobytes())
    else:
        from functools import partial
        from stable_baselines3.common.vec_env import SubprocVecEnv
        venv = SubprocVecEnv([partial(gym.make, "loco_env:LocoTraction-v0")] * 2, start_method="spawn")
        venv.seed(seed)
        obs = venv.reset()
        h.update(obs[0].tobytes())
        for a in acts:
            obs, r, _, _ = venv.step(np.stack([a, -a]))
            h.update(obs[0].tobytes()); h.update(np.float32(r[0]).tobytes())
        venv.close()
    print(h.hexdigest())
""")


@pytest.fixture(scope="module")
def trajectory_script(tmp_path_factory):
    path = tmp_path_factory.mktemp("det") / "trajectory.py"
    # a file with a __main__ guard: SubprocVecEnv's spawned workers re-import the main module
    body = TRAJECTORY.replace("\n", "\n    ")
    path.write_text("if __name__ == '__main__':" + body)
    return path


def _fresh(script, mode: str, seed: int) -> str:
    r = subprocess.run([sys.executable, str(script), mode, str(seed)], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    return r.stdout.strip().splitlines()[-1]


@pytest.mark.slow
def test_same_seed_same_trajectory_across_processes(trajectory_script):
    pytest.importorskip("stable_baselines3")
    single = _fresh(trajectory_script, "single", 42)
    assert _fresh(trajectory_script, "single", 42) == single    # two fresh interpreters
    assert _fresh(trajectory_script, "vector", 42) == single    # vector copy 0, fresh interpreter
    assert _fresh(trajectory_script, "subproc", 42) == single   # SubprocVecEnv worker 0 (spawned process)
    assert _fresh(trajectory_script, "single", 43) != single
    # and in this process
    env = gym.make("LocoTraction-v0")
    acts = np.random.default_rng(123).uniform(-1, 1, (300, 6)).astype(np.float32)
    h = hashlib.sha256()
    obs, _ = env.reset(seed=42)
    h.update(obs.tobytes())
    for a in acts:
        obs, r, *_ = env.step(a)
        h.update(obs.tobytes())
        h.update(np.float32(r).tobytes())
    assert h.hexdigest() == single
