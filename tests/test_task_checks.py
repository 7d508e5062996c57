"""Independent checks of the task layer: reward, observation and sensor model recomputed from
``info``, the physical state and the *documented* formulas and constants (README tables, env
docstring), never from the code under test.  A change of a constant in reward.py, sensors.py
or the observation scales therefore fails here unless the documentation changes with it."""
import math
import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import loco_env  # noqa: F401  (registers the env)
from loco_env.params import NOTCH_POWER_FRACTIONS, ModelParams

# the env page of the documentation (docs/environment.md) states the formulas and constants
README = (Path(__file__).resolve().parents[1] / "docs" / "environment.md").read_text()
P = ModelParams()


# -- the documented constants, read from the README ------------------------------------------
def _readme_reward() -> tuple[float, float]:
    """(κ, P/A threshold W/mm²) from the README's reward table."""
    m = re.search(r"mean_j \[p_j \+ ([\d.]+) max\(0, p_j − 1\)\], p_j = \(P/A\)_j / ([\d.]+) W/mm²", README)
    assert m, "README reward table not found"
    return float(m.group(1)), float(m.group(2))


def _readme_scales() -> dict[str, float]:
    """Observation scale per feature from the README's observation table."""
    scales = {m.group(1): float(m.group(2))
              for m in re.finditer(r"^\| `(\w+)_j` \|[^\n]*\| ([\d.]+) \|$", README, re.M)}
    row = re.search(r"^\| \*\*scalars\*\* \|(.*)$", README, re.M).group(1)
    scales["speed"] = float(re.search(r"`speed` \(radar, m/s, scale ([\d.]+)\)", row).group(1))
    t_max = float(re.search(r"`envelope_ratio` \(envelope torque / ([\d.]+) kN·m\)", row).group(1)) * 1e3
    scales["envelope_ratio"] = 1.0  # a ratio to T_max (checked below)
    scales["notch"] = float(re.search(r"`notch` \(/(\d+)\)", row).group(1))
    scales["_t_max"] = t_max
    return scales


def _readme_sensors() -> dict[str, float]:
    """Sensor parameters as the README's sensor paragraph states them, SI units."""
    text = " ".join(README[README.index("Sensor model ("):].split("\n\n")[0].split())
    pat = (r"radar noise ([\d.]+) % \+ ([\d.]+) mm/s, bias ±([\d.]+) % per episode, tachometer resolution "
           r"([\d.]+) mm/s, wheel-diameter error ±([\d.]+) % per axle per episode, latency (\d+) periods, "
           r"observer filter ([\d.]+) ms")
    g = [float(x) for x in re.search(pat, text).groups()]
    return {"radar_noise_rel": g[0] / 100, "radar_noise_abs": g[1] / 1e3, "radar_bias_max": g[2] / 100,
            "tacho_resolution": g[3] / 1e3, "wheel_diameter_error_max": g[4] / 100, "latency_steps": int(g[5]),
            "observer_time_constant": g[6] / 1e3}


def envelope(v: float, notch: int) -> float:
    """Notch envelope of docs/model.md / loco_env/physics/drive.py's docstring, written out here, N."""
    d = P.drive
    va = abs(v)
    if notch <= 0:
        raise NotImplementedError  # the checks below run traction notches only
    f = min(d.starting_tractive_effort * notch / 8, d.rated_power * NOTCH_POWER_FRACTIONS[notch] /
            max(va, d.envelope_min_speed))
    return f * min(max((d.max_speed - va) / d.fade_width, 0.0), 1.0)


def physical_state(env) -> tuple[np.ndarray, np.ndarray]:
    """(bogie frame speeds (2,) m/s, wheel angular speeds (6,) rad/s) of a single env."""
    ph = env.unwrapped.physics
    return ph.bogie_speed[0], ph.wheel_speed[0]


# -- reward ----------------------------------------------------------------------------------
@pytest.mark.parametrize("wear_weight", [0.2, 0.7])
def test_reward_terms_from_info_and_documented_formula(wear_weight):
    kappa, threshold = _readme_reward()
    assert (kappa, threshold) == (3.0, 34.0)
    env = gym.make("LocoTraction-v0", wear_weight=wear_weight)
    _, info = env.reset(seed=4, options={"scenario": "thesis_low_speed"})
    above = 0
    for k in range(450):  # the notch alone slips on the wet patch: P/A far above the threshold
        _, r, _, _, info = env.step(np.zeros(6, np.float32))
        f_env = envelope(info["speed"], info["notch"])
        assert info["envelope_force"] == pytest.approx(f_env, rel=1e-12)
        traction = info["tractive_force"].sum() / f_env if abs(f_env) >= 1e3 else 0.0
        p = info["power_density"] / threshold
        wear = np.mean(p + kappa * np.maximum(p - 1.0, 0.0))
        assert info["reward_traction"] == pytest.approx(traction, rel=1e-12)
        assert info["wear"] == pytest.approx(wear, rel=1e-12)
        assert info["reward_wear"] == pytest.approx(-wear_weight * wear, rel=1e-12)
        assert r == pytest.approx(traction - wear_weight * wear, rel=1e-12, abs=1e-12)
        assert info["cost"] == np.mean(info["power_density"] > threshold)
        above += int(np.any(p > 1.0))
    assert above > 50  # the excess-wear branch is exercised, not only the linear one
    venv = gym.make("LocoTraction-v0", reward_mode="vector", wear_weight=wear_weight, disable_env_checker=True)
    venv.reset(seed=4, options={"scenario": "thesis_low_speed"})
    _, r, *_, info = venv.step(np.full(6, -0.1, np.float32))
    assert r[0] == info["reward_traction"] and r[1] == -info["wear"]


def test_traction_term_is_zero_when_coasting():
    env = gym.make("LocoTraction-v0")
    env.reset(seed=0, options={"scenario": "thesis_medium_speed", "notch": 0})
    for _ in range(5):
        _, r, *_, info = env.step(np.zeros(6, np.float32))
    assert info["envelope_force"] == 0.0 and info["reward_traction"] == 0.0


# -- observation -------------------------------------------------------------------------------
def test_observation_scales_match_the_readme_table():
    doc = _readme_scales()
    env = gym.make("LocoTraction-v0", privileged=True).unwrapped
    t_max = P.drive.starting_tractive_effort * P.loco.wheel_radius / 6
    assert doc["_t_max"] == pytest.approx(t_max, rel=1e-3)
    assert doc["speed"] == pytest.approx(P.drive.max_speed, rel=1e-3)  # the README prints 4 digits
    decoded = env.decode_observation(np.ones(len(env.observation_names)))
    for name in env.observation_names:
        feature, _, axle = name.rpartition("_")
        if axle.isdigit():
            assert decoded[feature][int(axle) - 1] == doc[feature], name
        elif name == "speed":
            assert decoded[name] == pytest.approx(doc[name], rel=2e-4)
        else:
            assert decoded[name] == doc[name], name
    assert {n.rpartition("_")[0] for n in env.observation_names if n[-1].isdigit()} == \
        {k for k in doc if k not in ("speed", "envelope_ratio", "notch", "_t_max")}


def test_decode_observation_round_trip():
    env = gym.make("LocoTraction-v0").unwrapped
    obs, _ = env.reset(seed=3)
    for _ in range(30):
        obs, *_ = env.step(env.action_space.sample())
    d = env.decode_observation(obs)
    names = env.observation_names
    re_encoded = np.array([d[n.rpartition("_")[0]][int(n.rpartition("_")[2]) - 1] if n[-1].isdigit() else d[n]
                           for n in names]) / np.array(env.observation_scales)
    np.testing.assert_allclose(re_encoded, obs, rtol=1e-6, atol=0)


@pytest.mark.parametrize("scenario", ["thesis_low_speed", "random"])
def test_observation_entries_from_physical_quantities(scenario):
    """Exact sensors: every observation entry recomputed from the physical state, info and the
    documented sensor / observer equations (README, loco_env/sensors.py docstring)."""
    doc = _readme_scales()
    tau = _readme_sensors()["observer_time_constant"]
    r, J, dt = P.loco.wheel_radius, P.loco.axle_inertia, 0.01
    area = math.pi * P.contact.semi_axis_a * P.contact.semi_axis_b * 1e6
    t_max = P.drive.starting_tractive_effort * r / 6
    env = gym.make("LocoTraction-v0", sensors=False)
    obs, info = env.reset(seed=21, options={"scenario": scenario})
    q_static = info["normal_force"].copy()  # static equilibrium at reset
    assert q_static.sum() == pytest.approx(P.loco.weight, rel=1e-9)
    rng = np.random.default_rng(0)
    prev = None
    accel = np.zeros(6)
    action = np.zeros(6)
    for k in range(300):
        vb, om = physical_state(env)
        v_axle = np.repeat(vb, 3)
        vw = om * r
        creep = (vw - v_axle) / np.maximum(np.abs(v_axle), 0.1)
        if prev is not None:
            accel += dt / (tau + dt) * ((vw - prev["vw"]) / (r * dt) - accel)
        # at reset the drive state is zero (info already shows the first substep's torque)
        torque = np.zeros(6) if prev is None else info["axle_torque"]
        mu = (torque - J * accel) / r / q_static
        want = {
            "creep": creep, "creep_rate": np.zeros(6) if prev is None else (creep - prev["creep"]) / dt,
            "adhesion": mu, "adhesion_rate": np.zeros(6) if prev is None else (mu - prev["mu"]) / dt,
            "torque_ratio": torque / t_max, "previous_action": action,
            "power_density": np.abs(mu * q_static / 2 * (vw - v_axle)) / area,
        }
        expected = np.concatenate([want[f] / doc[f] for f in want] + [
            [vb.mean() / doc["speed"], np.mean([envelope(v, info["notch"]) for v in vw]) * r / 6 / t_max,
             info["notch"] / doc["notch"]]])
        expected = np.clip(expected, -5, 5)
        # float32 observations; the README's speed scale has 4 digits
        np.testing.assert_allclose(obs[:-3], expected[:-3], rtol=2e-6, atol=2e-6, err_msg=f"step {k}")
        np.testing.assert_allclose(obs[-3:], expected[-3:], rtol=2e-4, atol=1e-6, err_msg=f"step {k}")
        prev = {"vw": vw, "creep": creep, "mu": mu}
        action = np.clip(rng.uniform(-1.2, 0.6, 6), -1, 1)
        obs, _, _, _, info = env.step(action.astype(np.float32))
        action = action.astype(np.float32).astype(np.float64)


# -- sensor statistics -------------------------------------------------------------------------
ALL_OFF = {"radar_noise_rel": 0.0, "radar_noise_abs": 0.0, "radar_bias_max": 0.0, "tacho_resolution": 0.0,
           "wheel_diameter_error_max": 0.0}


def _sensor_run(only: tuple[str, ...], copies: int = 48, steps: int = 40):
    """Measured creep obs and the true state of ``copies`` episodes with only the named error
    sources at their *default* values (the others off).  Returns (creep (E, T, 6), V (E, T, 2),
    ω r (E, T, 6))."""
    defaults = loco_env.SensorParams()
    sensors = {**ALL_OFF, **{k: getattr(defaults, k) for k in only}}
    venv = gym.make_vec("LocoTraction-v0", num_envs=copies, sensors=sensors, scenario="thesis_medium_speed")
    u = venv.unwrapped
    src = u.physics
    scale = np.array(u.observation_scales[:6])
    obs, _ = venv.reset(seed=500)
    c, v, w = [], [], []
    for _ in range(steps):
        c.append(obs[:, :6] * scale)
        v.append(np.array(src.bogie_speed))
        w.append(np.array(src.wheel_speed) * P.loco.wheel_radius)
        obs, *_ = venv.step(np.zeros((copies, 6), np.float32))
    return tuple(np.array(x).transpose(1, 0, 2).astype(np.float64) for x in (c, v, w))


def test_sensor_defaults_are_the_documented_ones():
    doc = _readme_sensors()
    defaults = loco_env.SensorParams()
    for k, v in doc.items():
        assert getattr(defaults, k) == pytest.approx(v, rel=1e-12), k


def test_radar_bias_statistics():
    bound = _readme_sensors()["radar_bias_max"]
    c, v, w = _sensor_run(("radar_bias_max",))
    v_meas = w / (1 + c)  # creep = (ω r − V_m) / V_m, exact tachometer
    b = v_meas / np.repeat(v, 3, axis=2) - 1  # (E, T, 6): axles 1-3 see radar 1, 4-6 radar 2
    np.testing.assert_allclose(b, np.broadcast_to(b[:, :1, :], b.shape), rtol=0, atol=1e-7)  # drawn once per episode
    per_radar = b[:, 0, [0, 3]].ravel()
    np.testing.assert_allclose(b[:, 0, :3], b[:, 0, :1].repeat(3, 1), atol=1e-7)
    assert np.all(np.abs(per_radar) <= bound * (1 + 1e-4))
    assert np.abs(per_radar).max() > 0.9 * bound  # 96 draws of U(-b, b)
    assert np.std(per_radar) == pytest.approx(bound / math.sqrt(3), rel=0.2)


def test_radar_noise_statistics():
    doc = _readme_sensors()
    c, v, w = _sensor_run(("radar_noise_rel", "radar_noise_abs"))
    v_meas = (w / (1 + c))[:, :, [0, 3]]
    noise = v_meas - v
    sd = doc["radar_noise_rel"] * np.abs(v) + doc["radar_noise_abs"]
    z = (noise / sd).ravel()
    assert abs(z.mean()) < 4 / math.sqrt(z.size)
    assert z.std() == pytest.approx(1.0, rel=0.05)
    zz = noise / sd
    lag1 = np.mean(zz[:, 1:] * zz[:, :-1])
    assert abs(lag1) < 0.1  # white: a new draw every period


def test_tachometer_resolution():
    q = _readme_sensors()["tacho_resolution"]
    c, v, w = _sensor_run(("tacho_resolution",))
    vw_meas = np.repeat(v, 3, axis=2) * (1 + c)
    k = vw_meas / q
    assert np.max(np.abs(k - np.round(k))) < 2e-3  # multiples of the resolution
    err = vw_meas - w
    assert np.max(np.abs(err)) <= q / 2 * (1 + 1e-3)
    assert err.std() == pytest.approx(q / math.sqrt(12), rel=0.1)  # uniform quantisation error


def test_wheel_diameter_error_statistics():
    bound = _readme_sensors()["wheel_diameter_error_max"]
    c, v, w = _sensor_run(("wheel_diameter_error_max",))
    eps = np.repeat(v, 3, axis=2) * (1 + c) / w - 1
    np.testing.assert_allclose(eps, np.broadcast_to(eps[:, :1, :], eps.shape), rtol=0, atol=1e-7)  # drawn once per episode, per axle
    e = eps[:, 0, :].ravel()
    assert np.all(np.abs(e) <= bound * (1 + 1e-4)) and np.abs(e).max() > 0.9 * bound
    assert np.std(e) == pytest.approx(bound / math.sqrt(3), rel=0.2)
    assert np.ptp(eps[:, 0, :], axis=1).min() > 0  # independent per axle


@pytest.mark.parametrize("latency", [1, 3])
def test_latency_delays_every_measured_entry(latency):
    late = gym.make("LocoTraction-v0", sensors={"enabled": False, "latency_steps": latency})
    now = gym.make("LocoTraction-v0", sensors=False)
    names = now.unwrapped.observation_names
    pa = [i for i, n in enumerate(names) if n.startswith("previous_action")]
    rest = [i for i in range(len(names)) if i not in pa]
    acts = np.random.default_rng(3).uniform(-1, 1, (30, 6)).astype(np.float32)
    o_late, o_now = [late.reset(seed=1)[0]], [now.reset(seed=1)[0]]
    for a in acts:
        o_late.append(late.step(a)[0])
        o_now.append(now.step(a)[0])
    o_late, o_now = np.array(o_late), np.array(o_now)
    np.testing.assert_array_equal(o_late[latency:, rest], o_now[:-latency, rest])
    np.testing.assert_array_equal(o_late[:, pa], o_now[:, pa])  # the previous action is never delayed


# -- drive envelope and scenarios -------------------------------------------------------------
def test_envelope_force_over_the_whole_speed_range():
    """info["envelope_force"] against the documented envelope at speeds up to the top-speed fade."""
    env = gym.make("LocoTraction-v0", sensors=False)
    fade_zone = 0
    for notch in (1, 4, 8):
        for v in np.linspace(0.0, P.drive.max_speed, 40):
            _, info = env.reset(seed=0, options={"scenario": "thesis_medium_speed", "initial_speed": float(v),
                                                 "notch": notch})
            *_, info = env.step(np.zeros(6, np.float32))
            assert info["envelope_force"] == pytest.approx(envelope(info["speed"], notch), rel=1e-12, abs=1e-9)
            # the drive follows the envelope at each wheel's speed (zero compensation, ideal drive)
            _, om = physical_state(env)
            want = [envelope(w * P.loco.wheel_radius, notch) * P.loco.wheel_radius / 6 for w in om]
            np.testing.assert_allclose(info["axle_torque"], want, rtol=1e-3, atol=1e-6)  # speed moves in a substep
            fade_zone += info["speed"] > P.drive.max_speed - P.drive.fade_width
    assert fade_zone >= 3


def _readme_random() -> dict[str, tuple[float, float]]:
    text = " ".join(README.split())
    m = re.search(r"`random` \(the default: ([\d.]+)–([\d.]+) km/h, notch (\d)–(\d), dry μ0 ±(\d+) %, (\d)–(\d) "
                  r"patches of wet / FM / oil / leaf-like μ0 ([\d.]+)–([\d.]+) rail of ([\d.]+)–([\d.]+) m\)", text)
    g = [float(x) for x in m.groups()]
    return {"kmh": (g[0], g[1]), "notch": (g[2], g[3]), "dry_spread": (g[4] / 100, g[4] / 100),
            "patches": (g[5], g[6]), "leaf_mu0": (g[7], g[8]), "length": (g[9], g[10])}


def test_random_scenarios_follow_the_documented_ranges():
    doc = _readme_random()
    env = gym.make("LocoTraction-v0").unwrapped
    dry_mu0 = loco_env.CONDITIONS["dry"].mu0
    kmh, notches, n_patch, lengths, spreads, leaf, kinds = [], set(), [], [], [], [], set()
    for seed in range(400):
        _, info = env.reset(seed=10_000 + seed)
        fmap = env.friction
        kmh.append(info["speed"] * 3.6)
        notches.add(info["notch"])
        base = fmap.conditions[0]
        spreads.append(base.mu0 / dry_mu0 - 1)
        pos, conds = fmap.positions[1:], fmap.conditions[1:]
        patches = [(pos[i + 1] - pos[i], conds[i]) for i in range(0, len(pos) - 1, 2)]
        n_patch.append(len(patches))
        for length, c in patches:
            lengths.append(length)
            kinds.add(c.name if c.name in ("wet", "fm", "oil") else "leaf")
            if c.name not in ("wet", "fm", "oil"):
                leaf.append(c.mu0)
    for name, values in (("kmh", kmh), ("patches", n_patch), ("length", lengths), ("leaf_mu0", leaf)):
        lo, hi = doc[name]
        span = hi - lo
        assert lo - 1e-9 <= min(values) and max(values) <= hi + 1e-9, name
        assert min(values) < lo + 0.1 * span and max(values) > hi - 0.1 * span, name  # the whole range is used
    assert notches == set(range(int(doc["notch"][0]), int(doc["notch"][1]) + 1))
    s = doc["dry_spread"][0]
    assert max(np.abs(spreads)) <= s + 1e-9 and max(np.abs(spreads)) > 0.9 * s
    assert kinds == {"wet", "fm", "oil", "leaf"}
