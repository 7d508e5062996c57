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
from loco_env.physics.reference.multibody import simulate_reference
from loco_env.simulator import Simulator
from loco_env.tools.order import (BOUND, FRICTION_CASES, KMH, REFERENCE_TOLERANCES, SECONDS, SUP, kernel_errors,
                                  params_for)
from loco_env.track import FrictionMap

BALANCED = "trbdf2_balanced"
H = DEFAULT_SUBSTEP[BALANCED]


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
    """The substep is the largest ≤ the integrator's default that divides the period (issue 39 item 2)."""
    env = gym.make("LocoTraction-v3", control_period=period_ms / 1000, friction_events="located",
                   scenario="thesis_low_speed")
    env.reset(seed=0)
    for _ in range(3):
        env.step(env.action_space.sample())
    cfg = env.unwrapped.config
    n = cfg.control_period / cfg.params.substep
    assert cfg.params.substep <= H * (1 + 1e-12) and abs(n - round(n)) < 1e-9
    assert cfg.params.substep == max(cfg.control_period / k for k in range(1, 50)
                                     if cfg.control_period / k <= H * (1 + 1e-12))
    env.close()


def test_bad_friction_events_raise_with_the_value():
    with pytest.raises(ValueError, match="'sometimes'"):
        resolve("LocoTraction-v3", friction_events="sometimes")
    with pytest.raises(ValueError, match="implicit_euler"):
        resolve("LocoTraction-v1", friction_events="located")
    assert resolve("LocoTraction-v3", friction_events="located").friction_events == "located"
    assert resolve("LocoTraction-v3").friction_events == "per_impulse"
