"""Baselines: protocol, fuzzy inference against scikit-fuzzy, and the thesis' claims on the env.

The thesis' PI gains are continuous-time gains (its Simulink model); with the env's 10 ms
default period they chatter (loop gain ≈ 22 per period at 10 km/h, docs/model.md), so the
thesis-claim tests run them as the thesis did: 1 ms control period, exact measurements.
"""
import gymnasium as gym
import numpy as np
import pytest

import baselines
import loco_env  # registers the env
from baselines.fuzzy import LABELS4, LABELS5, Mamdani, membership, table3_rules, triangles
from baselines.rollout import side_by_side
from loco_env.params import THESIS_CONTROL_PERIOD
from loco_env.scenarios import KMH

THESIS = {"control_period": THESIS_CONTROL_PERIOD, "sensors": False}


def thesis_gains(name: str):
    """Builder of ``name`` with the thesis' printed gains (what the thesis' claims are about)."""
    return lambda env: baselines.make(name, env, gains="thesis")


def test_make_and_unknown_names():
    env = gym.make("LocoTraction-v0", privileged=True)
    for name in baselines.NAMES:
        assert baselines.make(name, env).name == baselines.controller_of(name)
    with pytest.raises(ValueError, match="pi_creep"):
        baselines.make("pid", env)
    with pytest.raises(ValueError, match="privileged"):
        baselines.make("oracle", gym.make("LocoTraction-v0"))
    with pytest.raises(ValueError, match="threshold"):
        baselines.make("pi_creep", env, threshold=-0.1)


def test_wear_pi_retuned_scales_both_thresholds():
    """``wear_pi_retuned`` is ``wear_pi`` with both thresholds × RETUNED_THRESHOLD_SCALE; a bad
    scale raises naming it."""
    from baselines.pi import RETUNED_THRESHOLD_SCALE
    env = gym.make("LocoTraction-v0")
    ref, tuned = baselines.make("wear_pi", env), baselines.make("wear_pi_retuned", env)
    assert tuned.threshold == pytest.approx(RETUNED_THRESHOLD_SCALE * ref.threshold)
    assert tuned.wear_threshold == pytest.approx(RETUNED_THRESHOLD_SCALE * ref.wear_threshold)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="threshold_scale"):
            baselines.make("wear_pi", env, threshold_scale=bad)


@pytest.mark.parametrize("name", baselines.NAMES)
def test_predict_protocol_batched_and_episode_start(name):
    venv = gym.make_vec("LocoTraction-v0", num_envs=3, privileged=True)
    policy = baselines.make(name, venv)
    obs, _ = venv.reset(seed=1)
    first = None
    for k in range(30):
        act, state = policy.predict(obs, episode_start=np.array([k == 0] * 3))
        assert act.shape == (3, 6) and act.dtype == np.float32 and state is None
        assert np.all(np.abs(act) <= 1)
        first = act if k == 0 else first
        obs, *_ = venv.step(act)
    # resetting every copy's memory reproduces the first decision on the first observation
    obs0, _ = venv.reset(seed=1)
    again, _ = policy.predict(obs0, episode_start=np.ones(3, bool))
    assert np.array_equal(again, first)
    single = gym.make("LocoTraction-v0", privileged=True)
    o, _ = single.reset(seed=1)
    a, _ = baselines.make(name, single).predict(o)
    assert a.shape == (6,)


def test_sb3_evaluate_policy_runs_a_baseline():
    from stable_baselines3.common.evaluation import evaluate_policy

    from loco_env.sb3 import SB3VecEnv
    venv = SB3VecEnv(num_envs=2, max_episode_steps=50)
    mean, std = evaluate_policy(baselines.make("pi_creep", venv), venv, n_eval_episodes=2)
    assert np.isfinite(mean) and np.isfinite(std)


def test_fuzzy_inference_matches_scikit_fuzzy():
    skfuzzy = pytest.importorskip("skfuzzy")
    from skfuzzy import control as ctrl
    r_s, r_m = 0.5, 2.0
    ours = Mamdani([triangles(5, r_s), triangles(5, r_m)], triangles(5, 1.0), table3_rules(), 1.0, resolution=401)
    z = ours.z
    s_u, m_u = np.linspace(-r_s, r_s, 401), np.linspace(-r_m, r_m, 401)
    ds = ctrl.Antecedent(s_u, "ds")
    dm = ctrl.Antecedent(m_u, "dmu")
    out = ctrl.Consequent(z, "out", defuzzify_method="centroid")

    def add_sets(var, universe, half):
        sets = triangles(5, half)
        for lab, (a, b, c) in zip(LABELS5, sets):
            a = universe[0] if np.isinf(a) else a
            c = universe[-1] if np.isinf(c) else c
            if lab == "Nb":
                var[lab] = skfuzzy.trapmf(universe, [universe[0], universe[0], b, c])
            elif lab == "Pb":
                var[lab] = skfuzzy.trapmf(universe, [a, b, universe[-1], universe[-1]])
            else:
                var[lab] = skfuzzy.trimf(universe, [a, b, c])

    add_sets(ds, s_u, r_s)
    add_sets(dm, m_u, r_m)
    add_sets(out, z, 1.0)
    grid = table3_rules()
    rules = [ctrl.Rule(ds[LABELS5[i]] & dm[LABELS5[j]], out[LABELS5[grid[i, j]]])
             for i in range(5) for j in range(5)]
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))
    rng = np.random.default_rng(0)
    pts = np.column_stack([rng.uniform(-r_s, r_s, 40), rng.uniform(-r_m, r_m, 40)])
    pts = np.vstack([pts, [[0, 0], [r_s, r_m], [-r_s, r_m], [0.1, -0.3]]])
    for s_val, m_val in pts:
        sim.input["ds"], sim.input["dmu"] = s_val, m_val
        sim.compute()
        assert ours(np.array(s_val), np.array(m_val)) == pytest.approx(sim.output["out"], abs=2e-3)
    assert len(LABELS4) == 4


def test_table3_quadrants():
    """Right of the peak (creep up, adhesion down) cuts torque; left of it raises torque."""
    f = Mamdani([triangles(5, 1.0), triangles(5, 1.0)], triangles(5, 1.0), table3_rules(), 1.0)
    assert f(np.array(1.0), np.array(-1.0)) < -0.5
    assert f(np.array(1.0), np.array(1.0)) > 0.5
    assert f(np.array(0.0), np.array(0.0)) == pytest.approx(0.0, abs=1e-12)


@pytest.fixture(scope="module")
def low_speed_pi():
    return side_by_side({"pi_creep": thesis_gains("pi_creep")}, "thesis_low_speed", 10.0,
                        env_kwargs=THESIS)["pi_creep"]


def test_pi_creep_holds_threshold_on_wet_rail(low_speed_pi):
    """Fig. 42/45: once active on the wet patch, creep stays within ±0.5 % of 4 %."""
    h = low_speed_pi
    t = h["time"]
    checked = 0
    for j in range(6):
        wet = h["condition"][:, j] == "wet"
        active = wet & (h["creep"][:, j] > 0.04)
        assert active.any(), f"axle {j + 1}: controller never active on wet rail"
        t_on = t[np.argmax(active)]
        settled = wet & (t > t_on + 1.0)
        if settled.sum() > 100:
            dev = np.abs(h["creep"][settled, j] - 0.04)
            assert dev.max() < 0.005, f"axle {j + 1}: max deviation {dev.max():.4f}"
            checked += 1
    assert checked >= 3


def test_pi_creep_meets_thesis_switch_speeds(low_speed_pi):
    """A creep-controlled run meets the low-speed patch near 11 km/h and leaves it near 12.5."""
    h = low_speed_pi
    wet = h["condition"][:, 0] == "wet"
    v_in, v_out = h["speed"][np.argmax(wet)], h["speed"][len(wet) - np.argmax(wet[::-1])]
    assert v_in == pytest.approx(11 * KMH, abs=0.3 * KMH)
    assert v_out == pytest.approx(12.5 * KMH, abs=0.3 * KMH)


def test_medium_speed_creep_below_two_percent_and_pi_idle():
    """Fig. 56: at medium speed creep stays below 2 % and pi_creep never acts."""
    h = side_by_side({"pi_creep": "pi_creep", "notch": "notch"}, "thesis_medium_speed", 20.0)
    assert h["pi_creep"]["creep"].max() < 0.02
    assert np.array_equal(h["pi_creep"]["total_tractive_force"], h["notch"]["total_tractive_force"])


def test_wear_pi_against_pi_creep_low_speed():
    """Paper E / Fig. 58–63: wear_pi keeps P/A near its threshold and cuts axle-1 mass loss
    by ≥ 60 % for ≤ 15 % less total tractive force."""
    h = side_by_side({"pi_creep": thesis_gains("pi_creep"), "wear_pi": thesis_gains("wear_pi")},
                     "thesis_wear_low_speed", 12.0, env_kwargs=THESIS)
    creep, wear = h["pi_creep"], h["wear_pi"]
    cut = 1 - wear["mass_loss"][-1, 0] / creep["mass_loss"][-1, 0]
    force_loss = 1 - wear["total_tractive_force"].mean() / creep["total_tractive_force"].mean()
    assert cut >= 0.6, cut
    assert force_loss <= 0.15, force_loss
    late = wear["time"] > 1.0
    assert np.percentile(wear["power_density"][late, 0], 95) < 1.25 * 34.0
    assert np.percentile(creep["power_density"][late, 0], 95) > 34.0


# Every baseline side by side, once per (scenario, seconds) for the whole module.
ALL_SECONDS = 10.0  # the thesis' low-speed run length (scenarios.thesis_low_speed)


@pytest.fixture(scope="module")
def all_baselines():
    cache: dict[tuple[str, float], dict] = {}

    def run(scenario: str, seconds: float = ALL_SECONDS) -> dict:
        if (scenario, seconds) not in cache:
            cache[scenario, seconds] = side_by_side({n: n for n in baselines.NAMES}, scenario, seconds)
        return cache[scenario, seconds]
    return run


def test_high_speed_all_baselines_same_force(all_baselines):
    """§4.3.2 Case II: the power limit binds, every baseline gives the same force (±1 %)."""
    forces = {n: v["total_tractive_force"].mean() for n, v in all_baselines("thesis_high_speed").items()}
    ref = forces["notch"]
    assert all(abs(f / ref - 1) < 0.01 for f in forces.values()), forces


# one case per regime: speed-triggered wet patch at low speed (where the controllers differ), the
# axle-by-axle FM patches of the wear cases, and the envelope-bound high speed (where they tie)
ORACLE_CASES = ("thesis_low_speed", "thesis_wear_low_speed", "thesis_high_speed")


@pytest.mark.parametrize("scenario", ORACLE_CASES)
def test_oracle_scores_highest_reward(scenario, all_baselines):
    """The quasi-static oracle is not a strict bound (docs/model.md interpretation 30): where the
    envelope binds, a policy that holds the wheels a little slower gets a little more of the
    constant-power envelope, which is evaluated at the wheel speed (fuzzy_smc: +0.015 % of the
    reward on thesis_high_speed over 20 s).  It must stay within 0.1 % of the best over the
    thesis' 10 s run from each scenario's start.  Over a window that starts just before a
    condition change it need not: from 10.9 km/h, 8 s, thesis_low_speed, pi_creep_bogie is
    0.45 % ahead (the oracle is quasi-static, the change a transient)."""
    total = {n: v["reward"].sum() for n, v in all_baselines(scenario).items()}
    best_other = max(v for n, v in total.items() if n != "oracle")
    assert total["oracle"] >= best_other - 1e-3 * abs(best_other), total


def _plain_mamdani(engine: Mamdani, *inputs: np.ndarray) -> np.ndarray:
    """The plain formulation: strengths max over each output's rules, aggregate max over (sets, resolution),
    centroid eq. 3.21."""
    degs = [membership(x, s) for x, s in zip(inputs, engine.input_sets)]
    fire = degs[0]
    for d in degs[1:]:
        fire = np.minimum(fire[..., :, None], d[..., None, :]).reshape(*fire.shape[:-1], -1)
    rules = engine.rules.reshape(-1)
    strength = np.stack([fire[..., rules == k].max(axis=-1) if (rules == k).any() else np.zeros(fire.shape[:-1])
                         for k in range(engine.out_mf.shape[0])], axis=-1)
    agg = np.max(np.minimum(strength[..., :, None], engine.out_mf), axis=-2)
    m0, m1, z0, z1 = agg[..., :-1], agg[..., 1:], engine.z[:-1], engine.z[1:]
    h = z1 - z0
    area = (h * (m0 + m1) / 2).sum(axis=-1)
    moment = (h / 6 * (z0 * (2 * m0 + m1) + z1 * (m0 + 2 * m1))).sum(axis=-1)
    return np.where(area > 0, moment / np.where(area > 0, area, 1.0), 0.0)


def test_mamdani_aggregate_equals_the_single_reduction():
    """The set-by-set aggregation and the grouped rule strengths give the plain formulation's bits, for both
    engines (``fuzzy``'s Table 3, ``fuzzy_smc``'s four sets) and a rule table that leaves an output unused;
    rules naming a set that does not exist are refused."""
    rng = np.random.default_rng(2)
    a, b = rng.normal(0, 0.4, (16, 6)), rng.normal(0, 4.0, (16, 6))
    table3 = Mamdani([triangles(5, 0.5), triangles(5, 5.0)], triangles(5, 1.0), table3_rules(), 1.0)
    assert np.array_equal(table3(a, b), _plain_mamdani(table3, a, b))
    smc = Mamdani([triangles(4, 5.0)], triangles(4, 1.0), np.arange(4), 1.0)
    assert np.array_equal(smc(b), _plain_mamdani(smc, b))
    unused = Mamdani([triangles(4, 5.0)], triangles(4, 1.0), np.array([0, 0, 3, 3]), 1.0)
    assert np.array_equal(unused(b), _plain_mamdani(unused, b))
    with pytest.raises(ValueError, match="output sets"):
        Mamdani([triangles(4, 5.0)], triangles(4, 1.0), np.array([0, 1, 2, 4]), 1.0)
