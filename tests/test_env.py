"""LocoTraction-v0: API conformance, determinism, vector ≡ single, reward, scenarios, bad input."""
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import loco_env  # registers the env
from loco_env.scenarios import KMH, THESIS_CASES
from loco_env.vector import LocoTractionVectorEnv

SCENARIOS = list(THESIS_CASES) + ["random"]


def rollout(env, actions, seed, options=None):
    obs, _ = env.reset(seed=seed, options=options)
    out = [obs]
    rewards = []
    for a in actions:
        obs, r, *_ = env.step(a)
        out.append(obs)
        rewards.append(r)
    return np.array(out), np.array(rewards)


def test_registration():
    spec = gym.spec("LocoTraction-v0")
    assert spec.entry_point == "loco_env.env:LocoTractionEnv"
    assert spec.vector_entry_point == "loco_env.vector:LocoTractionVectorEnv"
    assert spec.max_episode_steps == 2000
    env = gym.make("LocoTraction-v0")
    assert env.unwrapped.metadata["render_fps"] == 100
    assert gym.make("LocoTraction-v0", control_period=0.02).unwrapped.metadata["render_fps"] == 50


def test_gymnasium_and_sb3_checkers_pass_without_warnings():
    from stable_baselines3.common.env_checker import check_env as sb3_check_env
    env = gym.make("LocoTraction-v0").unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # whitelist: none
        check_env(env)
        sb3_check_env(env)


def test_reward_is_sum_of_terms_and_vector_mode():
    env = gym.make("LocoTraction-v0")
    env.reset(seed=3, options={"scenario": "thesis_low_speed"})
    rewards = []
    for _ in range(200):
        _, r, term, trunc, info = env.step(np.full(6, -0.3, np.float32))
        assert isinstance(r, float) and type(term) is bool and type(trunc) is bool
        assert r == pytest.approx(info["reward_traction"] + info["reward_wear"], rel=0, abs=1e-12)
        assert 0.0 <= info["cost"] <= 1.0
        assert info["reward_wear"] == pytest.approx(-0.2 * info["wear"])
        rewards.append(r)
    assert np.ptp(rewards) > 0
    venv = gym.make("LocoTraction-v0", reward_mode="vector", disable_env_checker=True)
    venv.reset(seed=3, options={"scenario": "thesis_low_speed"})
    _, r, *_, info = venv.step(np.zeros(6, np.float32))
    assert r.shape == (2,) and venv.unwrapped.reward_space.contains(r)
    assert r[0] == pytest.approx(info["reward_traction"]) and r[1] == pytest.approx(-info["wear"])


def test_traction_term_is_force_over_envelope():
    from loco_env.physics.drive import tractive_envelope_numpy
    env = gym.make("LocoTraction-v0")
    env.reset(seed=0, options={"scenario": "thesis_medium_speed"})
    _, _, _, _, info = env.step(np.zeros(6, np.float32))
    f_env = float(tractive_envelope_numpy(info["speed"], 8))
    assert info["envelope_force"] == pytest.approx(f_env)
    assert info["reward_traction"] == pytest.approx(info["tractive_force"].sum() / f_env)


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_observations_stay_in_space_under_extreme_actions(scenario):
    env = gym.make("LocoTraction-v0", privileged=True)
    rng = np.random.default_rng(5)
    patterns = {"random": lambda k: rng.uniform(-1, 1, 6), "all_max": lambda k: np.ones(6),
                "all_min": lambda k: -np.ones(6), "bang_bang": lambda k: np.full(6, 1.0 if (k // 25) % 2 else -1.0),
                "alternating": lambda k: np.array([1, -1, 1, -1, 1, -1]) * (-1) ** k * 3.0}
    for name, pattern in patterns.items():
        obs, info = env.reset(seed=2, options={"scenario": scenario})
        assert env.observation_space.contains(obs)
        for k in range(120):
            obs, r, _, _, info = env.step(pattern(k).astype(np.float32))
            assert env.observation_space.contains(obs), (scenario, name, k)
            assert np.isfinite(r)
            assert all(np.all(np.isfinite(v)) for v in info.values() if isinstance(v, (float, np.ndarray)))


def test_action_scale_and_clipping():
    env = gym.make("LocoTraction-v0", sensors=False)
    u = env.unwrapped
    assert u.max_torque == pytest.approx(600e3 * 0.508 / 6)
    env.reset(seed=0, options={"scenario": "thesis_low_speed"})
    _, _, _, _, info = env.step(-np.ones(6, np.float32))
    assert np.all(info["axle_torque"] == 0.0)
    o1, r1 = rollout(env, [np.full(6, 1.0)] * 20, seed=4)
    o2, r2 = rollout(env, [np.full(6, 7.0)] * 20, seed=4)
    _, r3 = rollout(env, [np.zeros(6)] * 20, seed=4)
    assert np.array_equal(r1, r2)
    assert np.array_equal(o1[:, :-3][:, 6 * 6:], o2[:, :-3][:, 6 * 6:])
    # positive compensation never raises torque above the envelope: same physics as zero action
    assert np.array_equal(r1, r3)
    env.reset(seed=0, options={"scenario": "thesis_low_speed"})
    _, _, _, _, info = env.step(np.full(6, -0.5, np.float32))
    env_torque = info["envelope_force"] * 0.508 / 6
    assert np.allclose(info["axle_torque"], np.maximum(env_torque - 0.5 * u.max_torque, 0), rtol=0.02)


def test_info_contents():
    env = gym.make("LocoTraction-v0")
    _, info = env.reset(seed=1)
    per_axle = ("tractive_force", "creep", "normal_force", "power_density", "wear_index", "mass_loss_rate")
    for k in per_axle:
        assert info[k].shape == (6,)
    assert len(info["condition"]) == 6 and all(isinstance(c, str) for c in info["condition"])
    for k in ("speed", "position", "time", "total_tractive_force", "total_mass_loss"):
        assert isinstance(info[k], float)
    assert sum(info["normal_force"]) == pytest.approx(env.unwrapped.config.params.loco.weight, rel=1e-9)
    for _ in range(50):
        *_, info = env.step(np.zeros(6, np.float32))
    assert info["total_tractive_force"] == pytest.approx(info["tractive_force"].sum())
    assert info["total_mass_loss"] > 0 and info["time"] == pytest.approx(0.5)


def _condition_changes(name: str, steps: int = 2000, **kwargs):
    """(axle, new condition, speed before, speed after) at every change under any axle, notch alone."""
    env = gym.make("LocoTraction-v0", **kwargs)
    _, info = env.reset(seed=0, options={"scenario": name})
    assert info["speed"] == pytest.approx(THESIS_CASES[name][0] * KMH)
    changes = []
    last, v_last = list(info["condition"]), info["speed"]
    for _ in range(steps):
        *_, info = env.step(np.zeros(6, np.float32))
        changes += [(j, info["condition"][j], v_last, info["speed"]) for j in range(6)
                    if info["condition"][j] != last[j]]
        last, v_last = list(info["condition"]), info["speed"]
    return changes, info


@pytest.mark.parametrize("name", [n for n in THESIS_CASES if THESIS_CASES[n][3] == "position" and "low" not in n])
def test_spatial_thesis_scenarios_meet_patches_at_thesis_speeds(name):
    """Envelope-limited cases with spatial patches: the notch alone meets them at the thesis speeds
    with the leading axle and later with the last (low-speed cases need a creep controller:
    tests/test_baselines.py)."""
    changes, info = _condition_changes(name)
    (v1, c1), (v2, _) = THESIS_CASES[name][2]
    lead = [(c, v) for j, c, _, v in changes if j == 0]
    assert [c for c, _ in lead] == [c1, "dry"]
    assert lead[0][1] == pytest.approx(v1 * KMH, abs=0.02 * KMH)
    assert lead[1][1] == pytest.approx(v2 * KMH, abs=0.05 * KMH)
    last = [(c, v) for j, c, _, v in changes if j == 5]
    assert [c for c, _ in last] == [c1, "dry"] and last[0][1] > lead[0][1]  # the last axle meets it later
    assert info["condition"] == ["dry"] * 6


@pytest.mark.parametrize("name", [n for n in THESIS_CASES if THESIS_CASES[n][3] == "speed"])
def test_speed_triggered_thesis_scenarios_switch_all_axles_at_the_thesis_speeds(name):
    """§4.2 / Papers B, C, F: all six axles change together, in the control period in which the
    car body first reaches each switch speed (the notch alone, even in gross slip)."""
    changes, info = _condition_changes(name, steps=1500, control_period=0.01)
    switches = THESIS_CASES[name][2]
    assert [c for _, c, _, _ in changes] == [c for _, c in switches for _ in range(6)]
    for k, (v, _) in enumerate(switches):
        group = changes[6 * k:6 * k + 6]
        assert sorted(j for j, *_ in group) == list(range(6))
        assert len({(vb, va) for *_, vb, va in group}) == 1  # one and the same period
        _, _, v_before, v_after = group[0]  # body speeds at the ends of that period bracket the switch speed
        assert v_before < v * KMH < v_after + 1e-3  # (1 mm/s: the latch is the peak within the period)
    assert info["condition"] == ["dry"] * 6


def test_custom_friction_option():
    env = gym.make("LocoTraction-v0")
    _, info = env.reset(seed=0, options={"friction": [(2.0, "oil"), (30.0, "dry")], "initial_speed": 5.0,
                                         "notch": 6})
    assert info["scenario"] == "custom" and info["notch"] == 6 and info["speed"] == 5.0
    conds = set()
    for _ in range(300):
        *_, info = env.step(np.zeros(6, np.float32))
        conds.add(info["condition"][0])
    assert {"dry", "oil"} <= conds
    # a named scenario with an overridden speed
    _, info = env.reset(seed=0, options={"scenario": "thesis_low_speed", "initial_speed": 3.0})
    assert info["speed"] == 3.0 and info["scenario"] == "thesis_low_speed"


def test_random_scenarios_vary_with_seed():
    env = gym.make("LocoTraction-v0")
    infos = [env.reset(seed=s)[1] for s in range(20)]
    speeds = [i["speed"] / KMH for i in infos]
    assert 5 <= min(speeds) and max(speeds) <= 110 and np.ptp(speeds) > 30
    assert {i["notch"] for i in infos} <= {5, 6, 7, 8} and len({i["notch"] for i in infos}) > 1


def test_exact_sensors_privileged_and_latency():
    env = gym.make("LocoTraction-v0", sensors=False, privileged=True)
    u = env.unwrapped
    env.reset(seed=0, options={"scenario": "thesis_medium_speed"})
    for _ in range(300):
        obs, *_, info = env.step(np.zeros(6, np.float32))
    d = u.decode_observation(obs)
    # one radar per bogie frame; info["creep"] also has the bogie pitch lever at the contact
    v, w = np.repeat(u.physics.bogie_speed[0], 3), u.physics.wheel_speed[0]
    assert np.allclose(d["creep"], (w * 0.508 - v) / v, rtol=1e-5, atol=1e-8)
    assert np.allclose(d["creep"], info["creep"], atol=2e-4)
    assert np.allclose(d["true_mu0"], info["mu0"], rtol=1e-6)
    assert d["speed"] == pytest.approx(u.physics.bogie_speed[0].mean(), rel=1e-6)
    assert d["speed"] == pytest.approx(info["speed"], rel=1e-3)
    assert "true_mu0_1" in u.observation_names and len(u.observation_names) == obs.size
    # the adhesion observer sees the creep force in steady state (eq. 3.24)
    q = u.physics.static_loads
    assert np.allclose(d["adhesion"] * q, info["tractive_force"], rtol=0.02)
    late = gym.make("LocoTraction-v0", sensors={"enabled": False, "latency_steps": 2})
    now = gym.make("LocoTraction-v0", sensors=False)
    acts = np.random.default_rng(3).uniform(-1, 1, (40, 6))
    o_late, _ = rollout(late, acts, seed=1)
    o_now, _ = rollout(now, acts, seed=1)
    pa = slice(30, 36)  # previous_action is never delayed
    assert np.array_equal(o_late[:, pa], o_now[:, pa])
    rest = np.r_[0:30, 36:o_now.shape[1]]
    assert np.array_equal(o_late[3:][:, rest], o_now[1:-2][:, rest])


def test_sensor_noise_changes_measurements_not_physics():
    noisy = gym.make("LocoTraction-v0")
    exact = gym.make("LocoTraction-v0", sensors=False)
    acts = np.zeros((50, 6))
    on, rn = rollout(noisy, acts, seed=9, options={"scenario": "thesis_low_speed"})
    oe, re = rollout(exact, acts, seed=9, options={"scenario": "thesis_low_speed"})
    assert np.array_equal(rn, re) and not np.array_equal(on, oe)


def test_pickle_roundtrip_continues_identically():
    env = gym.make("LocoTraction-v0").unwrapped
    env.reset(seed=5)
    for _ in range(10):
        env.step(np.zeros(6))
    clone = pickle.loads(pickle.dumps(env))
    a = np.full(6, -0.2)
    for _ in range(20):
        o1, r1, *_ = env.step(a)
        o2, r2, *_ = clone.step(a)
    assert np.array_equal(o1, o2) and r1 == r2


def test_rgb_array_render():
    env = gym.make("LocoTraction-v0", render_mode="rgb_array")
    env.reset(seed=0, options={"scenario": "thesis_low_speed"})
    for _ in range(5):
        env.step(np.zeros(6, np.float32))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 0
    env.close()


def test_sb3_adapter_same_step_reset():
    from loco_env.sb3 import SB3VecEnv
    venv = SB3VecEnv(num_envs=2, max_episode_steps=5)
    venv.seed(3)
    obs = venv.reset()
    assert obs.shape == (2, 45)
    for k in range(5):
        obs, rew, done, infos = venv.step(np.zeros((2, 6), np.float32))
    assert done.all() and rew.dtype == np.float32
    for i in range(2):
        assert infos[i]["TimeLimit.truncated"] is True
        assert infos[i]["terminal_observation"].shape == (45,)
        assert not np.array_equal(infos[i]["terminal_observation"], obs[i])
    # copy i of the adapter follows the single env seeded 3 + i
    single = gym.make("LocoTraction-v0", max_episode_steps=5)
    o, _ = single.reset(seed=4)
    venv.seed(3)
    assert np.array_equal(venv.reset()[1], o)


def test_sb3_adapter_infos_of_staggered_episodes():
    """A copy that ends while the others run gets its final step's info and terminal observation;
    the others their current step's, without the done keys."""
    from loco_env.sb3 import SB3VecEnv
    venv = SB3VecEnv(num_envs=3, max_episode_steps=4)
    venv.seed(7)
    venv.reset()
    venv.step(np.zeros((3, 6), np.float32))
    venv.venv.reset(options={"reset_mask": [True, False, True]})  # copy 1 is now one step ahead
    for _ in range(2):
        venv.step(np.zeros((3, 6), np.float32))
    obs, _, done, infos = venv.step(np.zeros((3, 6), np.float32))
    assert done.tolist() == [False, True, False]
    assert infos[1]["time"] == pytest.approx(0.04) and infos[1]["TimeLimit.truncated"] is True
    assert infos[1]["terminal_observation"].shape == obs[1].shape
    now = venv.venv.task.info()
    for i in (0, 2):  # each running copy reports its own step (not another copy's)
        assert infos[i]["time"] == pytest.approx(0.03)
        assert infos[i]["creep"] == now["creep"][i].tolist() and infos[i]["position"] == now["position"][i]
        assert "terminal_observation" not in infos[i] and "TimeLimit.truncated" not in infos[i]
    assert infos[0]["position"] != infos[2]["position"]
    assert set(infos[0]) == set(venv.info_keys) and isinstance(infos[0]["creep"], list)


def test_same_step_autoreset_reports_final_and_reset_state():
    venv = LocoTractionVectorEnv(num_envs=3, max_episode_steps=4, autoreset_mode="SameStep")
    venv.reset(seed=5)
    for _ in range(4):
        obs, rew, term, trunc, info = venv.step(np.full((3, 6), -0.2))
    assert trunc.all() and info["_final_info"].all() and "final_obs" not in info["final_info"]
    final = info["final_info"]
    assert np.all(final["time"] == pytest.approx(0.04)) and np.all(info["time"] == 0.0)
    for i in range(3):  # the final observation is the 4th step's, the returned one the next episode's
        assert not np.array_equal(info["final_obs"][i], obs[i])
    # the reward terms of reset copies stay those of the final step
    np.testing.assert_array_equal(info["reward_traction"], final["reward_traction"])
    np.testing.assert_array_equal(rew, final["reward_traction"] + final["reward_wear"])


def test_random_low_speed_mix_draws_half_its_starts_at_low_speed():
    """``random_low_speed_mix``: the random generator with half the initial speeds in 1–30 km/h;
    ``random`` (the default) draws exactly as before (no extra draw)."""
    from gymnasium.utils.seeding import np_random

    from loco_env.scenarios import RANDOM_LOW_SPEED_KMH, RANDOM_SPEED_KMH, random_scenario
    speeds = np.array([random_scenario(np_random(s)[0], 20.0, low_speed_mix=True).initial_speed * 3.6
                       for s in range(2000)])
    low = speeds < RANDOM_SPEED_KMH[0]
    assert 0.05 < low.mean() < 0.09  # below 5 km/h only from the low draws: 1/2 · 4/29 ≈ 6.9 %
    assert speeds.min() >= RANDOM_LOW_SPEED_KMH[0] and speeds.max() <= RANDOM_SPEED_KMH[1]
    assert 0.58 < (speeds < RANDOM_LOW_SPEED_KMH[1]).mean() < 0.66  # 1/2 + 1/2 · 25/105 ≈ 0.62
    # the default family's first draw is still its initial speed
    assert random_scenario(np_random(7)[0], 20.0).initial_speed == np_random(7)[0].uniform(*RANDOM_SPEED_KMH) * KMH
    env = gym.make("LocoTraction-v0", scenario="random_low_speed_mix")
    _, info = env.reset(seed=3)
    assert info["scenario"] == "random_low_speed_mix"
