"""Friction changes located where they happen (``friction_events='located'``, issue 39; the plant of
LocoTraction-v4 to be): accuracy against the SciPy reference across a change of rail, what stays
bit for bit, any control period, and the clear errors."""
import math

import gymnasium as gym
import numpy as np
import pytest

import loco_env  # noqa: F401  (registers the ids)
from loco_env.config import resolve
from loco_env.params import DEFAULT_SUBSTEP, ModelParams
from loco_env.physics.integrators import integrator
from loco_env.physics.reference.multibody import simulate_reference
from loco_env.simulator import Simulator
from loco_env.tools.order import (BOUND, FRICTION_CASES, KMH, REFERENCE_TOLERANCES, SECONDS, SUP, kernel_errors,
                                  params_for)
from loco_env.track import FrictionMap

BALANCED = "trbdf2_balanced"
H = DEFAULT_SUBSTEP[BALANCED]  # v3's substep (10/3 ms)
H_LOCATED = integrator(BALANCED).located_substep  # the default with located events (5 ms)


def _case(label_start: str):
    return next(c for c in FRICTION_CASES if c.label.startswith(label_start))


def _reference(case):
    return simulate_reference(params_for("realistic", "implicit_euler", 5e-4), case.friction, case.kmh * KMH,
                              case.notch, SECONDS, **REFERENCE_TOLERANCES)


@pytest.mark.slow
@pytest.mark.parametrize("label", ["time dry→wet", "speed dry→wet"])
def test_located_switch_keeps_the_bound_and_second_order_where_per_impulse_does_not(label):
    """A switch by time or speed off the substeps' grid: per-impulse reading lands it up to a substep late
    (at 10/3 ms a 6.5 % axle-force error after a dry → wet switch by time); located events keep every
    error within 1 % at the default substep and converge at about second order (measured 2.06 / 1.84)."""
    case = _case(label)
    ref = _reference(case)
    per_impulse = kernel_errors(params_for("realistic", BALANCED, H), case.friction, case.kmh * KMH, case.notch, ref)
    located = [kernel_errors(params_for("realistic", BALANCED + "/located", h), case.friction, case.kmh * KMH,
                             case.notch, ref) for h in (H, H / 2)]
    assert max(located[0][k] for k in SUP) <= BOUND, located[0]
    assert max(located[0][k] for k in SUP) < max(per_impulse[k] for k in SUP), (located[0], per_impulse)
    order = math.log2(max(located[0][k] for k in SUP) / max(located[1][k] for k in SUP))
    assert order > 1.6, (order, located)
    if label.startswith("time"):
        assert per_impulse["force"] > BOUND, per_impulse  # what the located events fix


@pytest.mark.slow
def test_located_blend_in_time_converges_second_order():
    """A blend over 0.2 s in time is smooth in time: per-impulse reading (the map read at each interval's
    start) is first order there; located reading at each piece's midpoint is second order in creep and speed."""
    case = _case("time blend")
    ref = _reference(case)
    runs = {ev: [kernel_errors(params_for("realistic", BALANCED + ev, h), case.friction, case.kmh * KMH, case.notch,
                               ref, 0.3) for h in (H, H / 2)] for ev in ("", "/located")}
    for key in ("creep", "speed"):
        assert math.log2(runs["/located"][0][key] / runs["/located"][1][key]) > 1.8, runs
    assert math.log2(runs[""][0]["speed"] / runs[""][1]["speed"]) < 1.3, runs  # the first order it replaces


def test_uniform_friction_located_is_per_impulse_bit_for_bit():
    """Without a crossing the located path runs the same arithmetic (one piece, the drive once)."""
    p = params_for("realistic", BALANCED, H)
    outs = []
    for ev in ("per_impulse", "located"):
        sim = Simulator(ModelParams(**{**p.__dict__, "friction_events": ev}), FrictionMap.uniform("wet"),
                        control_period=0.01)
        sim.reset(5 * KMH, 8)
        for _ in range(30):
            sim.step()
        outs.append(sim.state.copy())
    assert np.array_equal(outs[0], outs[1])


def test_speed_trigger_is_latched_and_located():
    """A speed-triggered map fires once, when the body first reaches the speed, and stays switched."""
    fmap = FrictionMap.from_list([(10.05 * KMH, "wet")], before="dry", trigger="speed")
    sim = Simulator(params_for("realistic", BALANCED + "/located", H), fmap, control_period=0.01)
    sim.reset(10 * KMH, 8)
    mu = []
    for k in range(300):
        sim.step(notch=8 if k < 40 else -8)  # accelerate past 10.05 km/h, then brake below it
        mu.append(sim.physics.rail_under_axle(0)[0].condition.name)
    first_wet = mu.index("wet")
    assert 0 < first_wet < 40 and set(mu[first_wet:]) == {"wet"}, mu
    assert sim.speed < 10.05 * KMH


@pytest.mark.parametrize("period_ms", [1, 2, 5, 10, 20])
def test_any_control_period_runs(period_ms):
    """The substep is the largest ≤ the located default (5 ms) that divides the period (issue 39 item 2):
    1, 2, 5, 5, 5 ms."""
    env = gym.make("LocoTraction-v3", control_period=period_ms / 1000, friction_events="located",
                   scenario="thesis_low_speed")
    env.reset(seed=0)
    for _ in range(3):
        env.step(env.action_space.sample())
    cfg = env.unwrapped.config
    n = cfg.control_period / cfg.params.substep
    assert cfg.params.substep <= H_LOCATED * (1 + 1e-12) and abs(n - round(n)) < 1e-9
    assert cfg.params.substep == max(cfg.control_period / k for k in range(1, 50)
                                     if cfg.control_period / k <= H_LOCATED * (1 + 1e-12))
    env.close()


def test_bad_friction_events_raise_with_the_value():
    with pytest.raises(ValueError, match="'sometimes'"):
        resolve("LocoTraction-v3", friction_events="sometimes")
    with pytest.raises(ValueError, match="implicit_euler"):
        resolve("LocoTraction-v1", friction_events="located")
    assert resolve("LocoTraction-v3", friction_events="located").friction_events == "located"
    assert resolve("LocoTraction-v3").friction_events == "per_impulse"


def test_monotone_oil_rises_from_zero_creep_and_keeps_the_printed_curve():
    """The printed oil (k_A = 1000) falls by 0.069 in F/Q after a micro-slip spike; the refit (issue 42)
    rises monotonically at every speed and stays within 0.0005 of the printed curve on 0.5–10 % creep."""
    from loco_env.params import CONDITIONS, OIL_MONOTONE
    from loco_env.tools.oil_fit import FIT_CREEP, adhesion, fit, largest_fall
    assert largest_fall(CONDITIONS["oil"]) > 0.05
    assert largest_fall(OIL_MONOTONE) == 0.0
    assert np.max(np.abs(adhesion(OIL_MONOTONE, FIT_CREEP) - adhesion(CONDITIONS["oil"], FIT_CREEP))) < 5e-4
    k_a, k_s = fit()
    assert OIL_MONOTONE.k_S <= OIL_MONOTONE.k_A <= 1.0
    assert (k_a, k_s) == pytest.approx((OIL_MONOTONE.k_A, OIL_MONOTONE.k_S), rel=2e-3)  # the stored values, rounded


def test_condition_set_replaces_presets_by_id_and_keeps_custom_conditions():
    from loco_env.params import CONDITIONS, OIL_MONOTONE, ContactCondition
    custom = ContactCondition(2.0, 0.1, 0.2, 0.5, 0.1, "oil")  # named like a preset, but not one
    fmap = FrictionMap.from_list([(1.0, "oil"), (2.0, custom)], before="dry")
    mono = fmap.in_condition_set("monotone_oil")
    assert mono.conditions == (CONDITIONS["dry"], OIL_MONOTONE, custom)
    assert fmap.in_condition_set("thesis") is fmap
    sim = Simulator(ModelParams(condition_set="monotone_oil"), fmap, control_period=0.01)
    sim.reset(10 * KMH, 8)
    assert sim.physics.maps[0].conditions[1] == OIL_MONOTONE
    with pytest.raises(ValueError, match="'greasy'"):
        ModelParams(condition_set="greasy")


@pytest.mark.slow
@pytest.mark.parametrize("label", ["time dry→wet", "position, two axles", "time blend", "wet 5 km/h"])
def test_v4_default_substep_keeps_the_bound(label):
    """LocoTraction-v4's 5 ms (``located_substep``): every error ≤ 1 % (measured ≤ 0.68 %, worst the uniform
    wet case at 5 km/h; docs/validation/order.md)."""
    from loco_env.tools.order import LOCOMOTIVES
    if label == "wet 5 km/h":
        fmap, kmh, notch = FrictionMap.uniform("wet"), 5.0, 8
    else:
        case = _case(label)
        fmap, kmh, notch = case.friction, case.kmh, case.notch
    ref = simulate_reference(params_for(LOCOMOTIVES["v4"], "implicit_euler", 5e-4), fmap, kmh * KMH, notch, SECONDS,
                             **REFERENCE_TOLERANCES)
    cfg = resolve("LocoTraction-v4")
    e = kernel_errors(params_for(LOCOMOTIVES["v4"], BALANCED + "/located", cfg.substep), fmap, kmh * KMH, notch, ref)
    assert cfg.substep == H_LOCATED and max(e[k] for k in SUP) <= BOUND, e
