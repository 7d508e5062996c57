"""The control-period design of the feedback baselines (baselines/design.py, issue 16)."""
from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import baselines
from loco_env.suite import BENCHMARK_SEED
from baselines import design
from baselines.base import EngagedPI
from baselines.rollout import side_by_side
from baselines.tune import BASELINES_TUNED_ON_V0, SPACES, TUNINGS, load_tuned, tuned_path

PERIODS = (1e-3, 5e-3, 1e-2, 2e-2)
R, J, Q = 0.508, 1200.0, 219_090.0  # wheel radius, axle inertia, static axle load of the default model


def test_pole_placement_on_the_sampled_wheel():
    """Without the measurement filter the closed loop has the double pole exp(−dt/τ) it was designed for."""
    for dt in PERIODS:
        for slope in (design.DESIGN_SLOPE, 0.0, 2.0):
            r = design.closed_loop_radius(3.0, dt, R, J, Q, slope, tau=0.05, design_slope=slope, filter_fraction=0.0)
            assert r == pytest.approx(np.exp(-dt / design.loop_tau(0.05, dt)), rel=1e-3)


def test_gains_scale_with_speed_and_period():
    """kp ∝ V (the wheel's gain r/(J V) is scheduled out); the thesis' 1.5e7 is ~50× the 10 ms design at 10 km/h."""
    kp1, ki1 = design.creep_pi_gains(2.78, 0.01, R, J, Q, slope=0.0)
    kp2, ki2 = design.creep_pi_gains(5.56, 0.01, R, J, Q, slope=0.0)
    assert kp2 / kp1 == pytest.approx(2.0) and ki2 / ki1 == pytest.approx(2.0)
    assert 1.5e7 / kp1 > 20
    # the per-period loop gain γ kp is what the period sets: 1 − p², p = exp(−dt/τ)
    for dt in PERIODS:
        kp, _ = design.creep_pi_gains(2.78, dt, R, J, Q, tau=0.05, slope=0.0)
        p = np.exp(-dt / design.loop_tau(0.05, dt))
        assert kp * R * dt / (J * 2.78) == pytest.approx(1 - p * p)


@pytest.mark.parametrize("dt", PERIODS)
@pytest.mark.parametrize("name", ["pi_creep", "pi_creep_bogie", "wear_pi"])
def test_shipped_creep_loops_are_stable_over_the_creep_curve(name, dt):
    """With the shipped (tuned) τ and filter, the sampled loop is stable from the falling side of the
    creep curve to the steep micro-slip side (+60): down to dμ/ds = −1 (the design point) from 10 km/h
    (−2 at 120 km/h), −0.5 at 2 m/s, −0.25 at 1 m/s — while the open-loop wheel's unstable rate
    r²Q|μ'|/(J V) stays below ≈ 12–17 /s; faster, the slow loop cannot hold the wheel (docs/model.md 41)."""
    p = {"tau": design.CREEP_LOOP_TAU, "filter_fraction": design.FILTER_FRACTION, **load_tuned(name)}
    rising = (0.0, 1.0, 5.0, 60.0)
    cases = [(v, s) for v in (2.78, 10.0, 33.0) for s in (-1.0, -0.5, *rising)]
    cases += [(33.0, -2.0)] + [(2.0, s) for s in (-0.5, *rising)] + [(1.0, s) for s in (-0.25, *rising)]
    worst = max(design.closed_loop_radius(v, dt, R, J, Q, slope, p["tau"], filter_fraction=p["filter_fraction"])
                for v, slope in cases)
    assert worst < 1.0, worst


def test_engaged_pi_holds_and_releases_its_reduction():
    pi = EngagedPI(0.01)
    pi.allocate((1, 6))
    kp, ki, floor = np.full((1, 6), 1e5), np.full((1, 6), 1e6), np.full((1, 6), -5e4)
    never = np.zeros((1, 6), bool)
    assert np.all(pi(np.full((1, 6), 0.01), kp, ki, never, floor) == 0.0)   # idle below the threshold
    for _ in range(10):                                                      # creep 1 % above it
        u = pi(np.full((1, 6), -0.01), kp, ki, np.ones((1, 6), bool), floor)
    assert u[0, 0] == pytest.approx(-1e3 - 1e6 * 0.01 * 0.01 * 10)
    held = pi(np.zeros((1, 6)), kp, ki, never, floor)
    assert np.all(held == pytest.approx(-1e3))                               # at the threshold: the integral holds it
    w = pi.integral.copy()
    assert np.all(pi(np.full((1, 6), -1.0), kp, ki, never, floor) == floor)  # full cut: integration stops
    assert np.array_equal(pi.integral, w)
    for _ in range(1000):
        out = pi(np.full((1, 6), 0.01), kp, ki, never, floor)
    assert np.all(out == 0.0) and not pi.engaged.any()                       # below it: released, then idle


def test_gain_switch_and_bad_parameters():
    env = gym.make("LocoTraction-v0", privileged=True)
    for name in ("pi_creep", "pi_creep_bogie", "wear_pi", "fuzzy", "fuzzy_smc", "mat_pno", "mat_sg"):
        assert baselines.make(name, env, gains="thesis").name == name
        with pytest.raises(ValueError, match="'pid'"):
            baselines.make(name, env, gains="pid")
    with pytest.raises(ValueError, match="kp/ki"):
        baselines.make("pi_creep", env, kp=1e6)
    with pytest.raises(ValueError, match="tau=-1"):
        baselines.make("pi_creep", env, tau=-1)
    assert baselines.make("pi_creep", env, gains="thesis", kp=1e6).pi.kp == 1e6
    assert baselines.make("pi_creep_thesis", env).gains == "thesis"


@pytest.mark.parametrize("tuning", TUNINGS)
def test_tuned_data_is_complete_and_used(tuning):
    """Every tuned file records its command and machine, lies inside its search space, and is what
    ``make`` builds with; the tuning episodes are never the benchmark's (v0: below the benchmark's
    seeds; a suite's: its tuning range, below its benchmark range).  The sets of the published suites
    (v0, v1 and the default suite) hold every tuned baseline; a later suite's set fills baseline by
    baseline before it is published (suite v2: docs/suite_v2.md)."""
    from loco_env.suite import DEFAULT_SUITE, suite_spec
    spec = suite_spec(tuning) if tuning is not None else None
    env = gym.make("LocoTraction-v0" if tuning is None else spec.env_id, privileged=True)
    directory = tuned_path("x", tuning).parent
    files = sorted(directory.glob("*.json"))
    stems = {f.stem for f in files}
    if tuning in (None, "v1", DEFAULT_SUITE):
        assert stems == (set(BASELINES_TUNED_ON_V0) if tuning is None else set(SPACES))
    else:
        assert stems <= set(SPACES) and "wear_pi_retuned" in stems
    for f in files:
        data = json.loads(f.read_text())
        assert data["command"].startswith(f"python -m baselines.tune {f.stem}")
        assert data["objective"] >= data["design_default_objective"]
        if tuning is None:
            assert all(seed < BENCHMARK_SEED for _, seed in data["episodes"])
        else:
            assert f"--suite {tuning}" in data["command"]
            assert all(spec.tune_seed <= seed < spec.benchmark_seed for _, seed in data["episodes"])
        for k, v in data["params"].items():
            lo, hi, _ = SPACES[f.stem][k]
            assert lo <= v <= hi, (f.stem, k, v)
        pol = baselines.make(f.stem, env, tuning=tuning)
        if "tau" in data["params"] and hasattr(pol, "tau"):
            assert pol.tau == pytest.approx(design.loop_tau(data["params"]["tau"], pol.ctx.control_period))
        if "threshold_scale" in data["params"]:
            unscaled = baselines.make("wear_pi", env, gains="thesis").threshold
            assert pol.threshold == pytest.approx(unscaled * data["params"]["threshold_scale"])


# Creep tracking on the thesis' wet case at every period (issue 16 item 4), from SETTLE s after the
# change to wet rail: the threshold controllers hold the creep of their worst axle within
# BAND of their threshold (median), no feedback baseline lets an axle slip (creep > SLIP), and none
# chatters (share of periods whose torque step exceeds half the maximum torque < CHATTER).
BAND = 0.01
SLIP = 0.15
CHATTER = 0.01
SETTLE = 1.0  # s
TARGETS = {"pi_creep": 0.04, "wear_pi": 0.04, "pi_creep_bogie": 0.035}
FEEDBACK = ("pi_creep", "pi_creep_bogie", "wear_pi", "fuzzy", "fuzzy_smc", "mat_pno", "mat_sg")


@pytest.fixture(scope="module", params=PERIODS, ids=lambda dt: f"{dt * 1e3:g}ms")
def wet_case(request):
    dt = request.param
    return dt, side_by_side({n: n for n in FEEDBACK}, "thesis_low_speed", 6.0, seed=100_000,
                            env_kwargs={"control_period": dt})


@pytest.mark.parametrize("name", FEEDBACK)
def test_designed_baselines_track_without_chatter_at_every_period(wet_case, name):
    dt, hist = wet_case
    h = hist[name]
    wet = (h["condition"] == "wet").all(axis=1)
    assert (wet & (h["creep"].max(axis=1) > 0.04)).any(), name  # the wet rail does challenge the controller
    settled = wet & (h["time"] > h["time"][np.argmax(wet)] + SETTLE)
    assert settled.sum() * dt > 1.0, name
    creep = h["creep"][settled]
    assert creep.max() < SLIP, (name, creep.max())
    step = np.abs(np.diff(h["axle_torque"][settled], axis=0))
    max_torque = gym.make("LocoTraction-v0").unwrapped.task.max_torque
    assert (step > 0.5 * max_torque).mean() < CHATTER, name
    if name in TARGETS:
        assert abs(np.median(creep.max(axis=1)) - TARGETS[name]) < BAND, (name, np.median(creep.max(axis=1)))


def test_thesis_gains_chatter_at_the_env_period():
    """The check above can fail: the thesis' printed gains at 10 ms do chatter."""
    h = side_by_side({"t": lambda env: baselines.make("pi_creep", env, gains="thesis")}, "thesis_low_speed", 6.0,
                     seed=100_000)["t"]
    wet = (h["condition"] == "wet").all(axis=1)
    step = np.abs(np.diff(h["axle_torque"][wet], axis=0))
    assert (step > 0.5 * gym.make("LocoTraction-v0").unwrapped.task.max_torque).mean() > CHATTER
