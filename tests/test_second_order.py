"""The second-order split steps (``integrator='trbdf2'`` and ``'trbdf2_balanced'``, issue 31): order,
accuracy bound, stability, energy balance, and LocoTraction-v2 / -v3, the versions that use them."""
import math

import gymnasium as gym
import numpy as np
import pytest

import loco_env as le
from loco_env.params import DEFAULT_SUBSTEP, INTEGRATORS
from loco_env.physics.reference.multibody import simulate_reference
from loco_env.task import TaskConfig
from loco_env.physics.multibody import BOGIE_THETA_DOFS, BOGIE_X_DOFS, WHEEL_Z0, assemble, contact_speed_rows
from loco_env.tools.order import BOUND, KMH, REFERENCE_TOLERANCES, SETTLE, kernel_errors, params_for
from loco_env.track import FrictionMap


@pytest.mark.slow
@pytest.mark.parametrize("cond, speed_kmh, min_order", [("fm", 120.0, 1.9), ("wet", 5.0, 1.4)])
def test_trbdf2_converges_second_order_and_implicit_euler_first(cond, speed_kmh, min_order):
    """Errors against the SciPy reference at h, h/2, h/4: their ratio approaches 4 for TR-BDF2 (2 for
    implicit Euler) in creep, axle force and speed.  At high speed (fm, 120 km/h) the order is 2; at
    low speed the stiff creep reduces it (order reduction of splitting with a stiff part: wet at
    5 km/h, gross slip, 1.5–1.8; docs/model.md §6, docs/validation/order.md)."""
    fmap = FrictionMap.uniform(cond)
    ref = simulate_reference(params_for("realistic", "implicit_euler", 5e-4), fmap, speed_kmh * KMH, 8, 1.0)
    for integ, lo, hi in (("trbdf2", min_order, 2.6), ("implicit_euler", 0.7, 1.3)):
        errs = [kernel_errors(params_for("realistic", integ, h), fmap, speed_kmh * KMH, 8, ref)
                for h in (2.5e-3, 1.25e-3, 0.625e-3)]
        for key in ("creep", "force", "speed"):
            order = math.log2(errs[1][key] / errs[2][key])
            assert lo < order < hi, (integ, key, [e[key] for e in errs])


@pytest.mark.slow
@pytest.mark.parametrize("version, cond, speed_kmh", [("realistic", "fm", 120.0), (None, "dry", 10.0),
                                                      (None, "oil", 1.0), ("realistic", "wet", 5.0)])
def test_balanced_split_converges_second_order(version, cond, speed_kmh):
    """The balanced split at h, h/2, h/4 (0.625, 0.3125, 0.156 ms), restarted from the reference's state
    past the notch's initial layer (t = SETTLE): the error ratio of each halving approaches 4 in
    creep, axle force and speed together (docs/validation/order.md has the runs from rest too)."""
    fmap = FrictionMap.uniform(cond)
    ref = simulate_reference(params_for(version, "implicit_euler", 5e-4), fmap, speed_kmh * KMH, 8, 1.0,
                             **REFERENCE_TOLERANCES)
    worst = [max(kernel_errors(params_for(version, "trbdf2_balanced", h), fmap, speed_kmh * KMH, 8, ref, SETTLE).values())
             for h in (0.625e-3, 0.3125e-3, 0.15625e-3)]
    for coarse, fine in zip(worst, worst[1:]):
        assert 1.9 < math.log2(coarse / fine) < 2.3, worst


@pytest.mark.slow
@pytest.mark.parametrize("integrator", ["trbdf2", "trbdf2_balanced"])
@pytest.mark.parametrize("version, cond, speed_kmh, notch", [("realistic", "oil", 1.0, 8), (None, "wet", 5.0, 8),
                                                             ("realistic", "dry", 80.0, -8), (None, "fm", 120.0, 8),
                                                             (None, "dry", 10.0, 8)])
def test_default_second_order_substep_keeps_the_accuracy_bound(integrator, version, cond, speed_kmh, notch):
    fmap = FrictionMap.uniform(cond)
    ref = simulate_reference(params_for(version, "implicit_euler", 5e-4), fmap, speed_kmh * KMH, notch, 1.0)
    e = kernel_errors(params_for(version, integrator, DEFAULT_SUBSTEP[integrator]), fmap, speed_kmh * KMH, notch, ref)
    assert max(e.values()) <= BOUND, e
    if integrator == "trbdf2_balanced" and (version, cond, speed_kmh) == (None, "dry", 10.0):
        # the default is the largest divisor of the 10 ms period that keeps the bound: 5 ms does not here
        e5 = kernel_errors(params_for(version, integrator, 5e-3), fmap, speed_kmh * KMH, notch, ref)
        assert max(e5.values()) > BOUND, e5


def test_contact_speed_rows_give_the_flows_bogie_acceleration():
    """Row k · (q, v) = d/dt (ẋ_b + L θ̇_b) of bogie k under the spring–damper forces alone, M⁻¹(−K q − C v)."""
    p = le.ModelParams.preset("realistic")
    m = assemble(p)
    rows = contact_speed_rows(m, p.loco.rail_force_lever)
    f = m.flex_dofs
    rng = np.random.default_rng(0)
    q, v = np.zeros(m.n_dof), np.zeros(m.n_dof)
    q[f], v[f] = rng.normal(0, 1e-3, f.size), rng.normal(0, 1e-2, f.size)
    acc = (-m.K @ q - m.C @ v) / m.mass
    for k in range(2):
        expect = acc[BOGIE_X_DOFS[k]] + p.loco.rail_force_lever * acc[BOGIE_THETA_DOFS[k]]
        assert rows[k] @ np.concatenate([q[f], v[f]]) == pytest.approx(expect, rel=1e-12)
        i_x, i_t = f.size + list(f).index(BOGIE_X_DOFS[k]), f.size + list(f).index(BOGIE_THETA_DOFS[k])
        assert tuple(rows[2 + k, :2]) == (rows[k, i_x], rows[k, i_t])


def test_trbdf2_is_stable_at_its_largest_substep_in_gross_slip_on_oil():
    """L-stability: slip runaway on oil at notch 8 from 1 km/h at the largest allowed substep (5 ms)
    stays finite and bounded, as does the implicit Euler step at the same h."""
    for integ in INTEGRATORS:
        sim = le.Simulator(params_for("realistic", integ, 5e-3), FrictionMap.uniform("oil"))
        sim.reset(1 * KMH, 8)
        for _ in range(300):
            sim.step()
        assert np.all(np.isfinite(sim.state))
        assert np.all(np.abs(sim.vertical_displacement["wheelsets"]) < 0.01)
        assert np.all(sim.creep > 0.5)  # the wheels spin (gross slip), as in the reference


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_wheel_lift_is_stable_at_the_largest_substep(integrator):
    """The other stiff case of issue 31: the leading wheelset thrown off the rail (3× its static
    compression up, moving up at 0.5 m/s) in gross slip on oil at notch 8, 5 ms substeps.  The wheel
    lifts (the lift correction does work), lands, and the axle loads sum to the weight again."""
    sim = le.Simulator(params_for("realistic", integrator, 5e-3), FrictionMap.uniform("oil"), track_energy=True)
    sim.reset(1 * KMH, 8)
    n = sim.layout.n_dof
    sim.state[WHEEL_Z0] = 3 * sim.model.static_loads[0] / sim.params.loco.contact_stiffness
    sim.state[n + WHEEL_Z0] = 0.5
    for _ in range(100):
        sim.step()
    assert np.all(np.isfinite(sim.state))
    assert sim.energy["lift"] != 0.0
    assert np.all(np.abs(sim.vertical_displacement["wheelsets"]) < 1e-3)
    assert sim.normal_load.sum() == pytest.approx(sim.params.loco.weight, rel=1e-3)


def _energy_residual(integrator: str, substep: float) -> float:
    """(ΔE_mech − Σ work buckets) / Σ work buckets over 10 s of traction on a grade, wet then dry."""
    p = le.ModelParams(train=le.TrainParams(resistance="davis", grade=0.004), integrator=integrator, substep=substep)
    sim = le.Simulator(p, FrictionMap.from_list([(40.0, "wet"), (80.0, "dry")]), track_energy=True)
    sim.reset(10 * KMH, 8)
    e0 = sim.mechanical_energy()
    for _ in range(1000):
        sim.step()
    e = sim.energy
    balance = e["motor"] - e["creep"] - e["damper"] - e["resistance"] + e["grade"] + e["lift"]
    assert min(e["creep"], e["damper"], e["resistance"], e["motor"]) > 0
    assert sim.mass_loss.sum() > 0
    return (sim.mechanical_energy() - e0) / balance - 1.0


def test_trbdf2_energy_balance_closes():
    assert abs(_energy_residual("trbdf2", 2.5e-3)) < 1e-9


def test_balanced_energy_balance_closes_to_second_order():
    """The balanced split's spin transport (flow) and slip forcing (B) cancel in the continuum, not in
    the work sums: the balance closes to O(h²) (docs/model.md §6)."""
    coarse, fine = abs(_energy_residual("trbdf2_balanced", 2.5e-3)), abs(_energy_residual("trbdf2_balanced", 1.25e-3))
    assert coarse < 0.005 and 3.0 < coarse / fine < 5.0, (coarse, fine)


@pytest.mark.parametrize("integrator", ["trbdf2", "trbdf2_balanced"])
def test_zero_creep_when_coasting_with_second_order_steps(integrator):
    sim = le.Simulator(le.ModelParams(integrator=integrator, substep=2.5e-3), FrictionMap.uniform("dry"))
    sim.reset(40 * KMH, 0)
    for _ in range(50):
        sim.step()
    np.testing.assert_allclose(sim.creep, 0.0, atol=1e-9)
    np.testing.assert_allclose(sim.tractive_force, 0.0, atol=1e-3)


def test_integrator_settings_are_checked_and_v2_registers_trbdf2():
    with pytest.raises(ValueError, match="rk4"):
        le.ModelParams(integrator="rk4")
    with pytest.raises(ValueError, match="rk4"):
        TaskConfig(integrator="rk4")
    cfg = TaskConfig(integrator="trbdf2")
    assert cfg.params.integrator == "trbdf2" and cfg.params.substep == DEFAULT_SUBSTEP["trbdf2"]
    # a substep the user chose is kept
    assert TaskConfig(params=le.ModelParams(substep=1e-3), integrator="trbdf2").params.substep == 1e-3
    env = gym.make("LocoTraction-v2")
    p = env.unwrapped.task.cfg.params
    assert p.integrator == "trbdf2" and p.substep == DEFAULT_SUBSTEP["trbdf2"] and p.loco == le.LocomotiveParams.preset("realistic")
    obs, _ = env.reset(seed=3)
    for _ in range(20):
        obs, r, *_ = env.step(env.action_space.sample())
    assert np.all(np.isfinite(obs)) and np.isfinite(r)
    # v1 keeps the first-order step at 0.5 ms
    assert gym.make("LocoTraction-v1").unwrapped.task.cfg.params.integrator == "implicit_euler"


def test_v3_registers_the_balanced_split_at_a_third_of_the_control_period():
    env = gym.make("LocoTraction-v3")
    cfg = env.unwrapped.task.cfg
    assert cfg.params.integrator == "trbdf2_balanced" and cfg.params.loco == le.LocomotiveParams.preset("realistic")
    assert cfg.params.substep == DEFAULT_SUBSTEP["trbdf2_balanced"] == cfg.control_period / 3
    assert env.unwrapped.physics.n_sub == 3
    obs, _ = env.reset(seed=3)
    for _ in range(20):
        obs, r, *_ = env.step(env.action_space.sample())
    assert np.all(np.isfinite(obs)) and np.isfinite(r)
