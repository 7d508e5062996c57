import numpy as np
import pytest

import loco_env as le
from loco_env.physics.drive import POWER_FRACTIONS, check_notch, tractive_envelope, tractive_envelope_numpy
from loco_env.physics.wear import mass_loss_rate, mass_loss_rate_numpy, wear_regime
from loco_env.track import FrictionMap

D = le.DriveParams()


@pytest.mark.parametrize("notch", range(-8, 9))
def test_envelope_numba_matches_numpy(notch):
    v = np.linspace(0, 40, 801)
    got = np.array([tractive_envelope(x, notch, D.starting_tractive_effort, D.rated_power, D.max_speed,
                                      D.fade_width, D.brake_effort, D.brake_power, D.brake_ramp_speed,
                                      D.envelope_min_speed, POWER_FRACTIONS) for x in v])
    np.testing.assert_allclose(got, tractive_envelope_numpy(v, notch, D), rtol=1e-14)


def test_envelope_shape_gt46c_ace():
    v = np.array([0.0, 10 / 3.6, 19 / 3.6, 40 / 3.6, 100 / 3.6, 128 / 3.6])
    f = tractive_envelope_numpy(v, 8, D)
    assert f[0] == f[1] == pytest.approx(600e3)  # constant effort below the corner
    assert f[3] * v[3] == pytest.approx(3.2e6)  # constant power above it
    assert f[-1] == 0.0
    assert np.all(np.diff(tractive_envelope_numpy(np.linspace(0, 35, 100), 8, D)) <= 1e-9)
    assert np.all(tractive_envelope_numpy(v[1:], -8, D) < 0)
    # notch fractions grow monotonically
    levels = [tractive_envelope_numpy(15.0, n, D) for n in range(9)]
    assert np.all(np.diff(levels) > 0)


def test_check_notch():
    assert check_notch(8) == 8
    for bad in (9, -9, 2.5, True, np.nan):
        with pytest.raises(ValueError, match="notch"):
            check_notch(bad)


def test_wear_numba_matches_numpy_and_is_continuous():
    w = le.WearParams()
    area = np.pi * 8.6 * 4.4
    powers = np.linspace(0, 200 * area, 301)
    got = np.array([mass_loss_rate(p, area, w.type3_power_density, w.k0_mild, w.k0_severe, 1.0) for p in powers])
    np.testing.assert_allclose(got, mass_loss_rate_numpy(powers, area, w), rtol=1e-14)
    pc = w.type3_power_density * area
    below = mass_loss_rate(pc * (1 - 1e-9), area, 34.0, w.k0_mild, w.k0_severe, 1.0)
    above = mass_loss_rate(pc * (1 + 1e-9), area, 34.0, w.k0_mild, w.k0_severe, 1.0)
    assert above == pytest.approx(below, rel=1e-6)
    # heavier above the Type II/III boundary
    assert (mass_loss_rate(2 * pc, area, 34.0, w.k0_mild, w.k0_severe, 1.0) - above) / pc > w.k0_mild
    np.testing.assert_array_equal(wear_regime([5.0, 10.4, 60.0, 80.0]), [1, 2, 2, 3])


def test_friction_map_lookup_and_validation():
    fmap = FrictionMap.from_list([(10.0, "wet"), (20.0, "dry")])
    assert [fmap.condition_at(x).name for x in (-5, 10, 15, 25)] == ["dry", "wet", "wet", "dry"]
    with pytest.raises(ValueError, match="increase"):
        FrictionMap.from_list([(10.0, "wet"), (5.0, "dry")])
    with pytest.raises(ValueError, match="unknown contact condition"):
        FrictionMap.from_list([(10.0, "slush")])
    with pytest.raises(ValueError, match="transition_length"):
        FrictionMap.from_list([(10.0, "wet"), (12.0, "dry")], transition_length=5.0)
    with pytest.raises(ValueError, match="pairs"):
        FrictionMap.from_list([10.0])
    pos, table = fmap.packed(le.WearParams())
    assert pos[0] == -1e30 and table.shape == (3, 6)
    fm = FrictionMap.from_list([(0.0, "fm")]).packed(le.WearParams())[1]
    assert fm[1, 5] == pytest.approx(1 / 4.7)


def test_regrinding_model_reproduces_the_thesis_figures():
    """Ch. VI: wear control cuts the mass-loss rate to 18 % (dry) / 13 % (FM) of creep control →
    grinding intervals 2.36× / 2.77× and regrinding cost 42.4 % / 36 % (interpretation 38)."""
    from loco_env.physics.wear import grinding_interval_ratio, regrinding_cost_ratio
    np.testing.assert_allclose(grinding_interval_ratio([0.18, 0.13], 1.0), [2.36, 2.77], atol=0.005)
    np.testing.assert_allclose(regrinding_cost_ratio([0.18, 0.13], 1.0), [0.424, 0.36], atol=0.0015)
    assert grinding_interval_ratio(2.0, 2.0) == 1.0
    # the thesis' text ("inversely proportional", e = 1) would give 5.56× / 7.69× instead
    e1 = le.WearParams(grinding_exponent=1.0)
    np.testing.assert_allclose(grinding_interval_ratio([0.18, 0.13], 1.0, e1), [1 / 0.18, 1 / 0.13])
    with pytest.raises(ValueError, match="mass losses"):
        grinding_interval_ratio(0.0, 1.0)


def test_friction_trigger_validation_and_lookup():
    fmap = FrictionMap.from_list([(2.0, "wet"), (3.0, "dry")], trigger="speed")
    assert fmap.trigger == "speed" and fmap.trigger_code == 2
    assert fmap.condition_at(2.5).name == "wet"
    with pytest.raises(ValueError, match="unknown friction trigger 'distance'"):
        FrictionMap.from_list([(2.0, "wet")], trigger="distance")
    with pytest.raises(ValueError, match=r"shortest segment \(1.000 m/s\)"):
        FrictionMap.from_list([(2.0, "wet"), (3.0, "dry")], trigger="speed", transition_length=1.5)


def test_time_trigger_switches_every_axle_in_the_same_substep():
    """A time-triggered change reaches all six axles at once, at the substep the time passes it."""
    sim = le.Simulator(le.ModelParams(), FrictionMap.from_list([(0.123, "oil")], trigger="time"))
    sim.reset(5.0, 8)
    seen = []
    for _ in range(30):
        sim.step()
        seen.append((sim.time, set(sim.condition_under_axle)))
    before = [c for t, c in seen if t < 0.123 - 1e-9]
    after = [c for t, c in seen if t >= 0.125]
    assert all(c == {"dry"} for c in before) and all(c == {"oil"} for c in after)


def test_speed_trigger_latches_on_the_peak_body_speed():
    """Dry → wet at 5.2 m/s and back to dry at 1e3 m/s: once reached, wet stays even when the
    body slows below 5.2 m/s again (braking with notch −8)."""
    sim = le.Simulator(le.ModelParams(), FrictionMap.from_list([(5.2, "wet"), (1e3, "dry")], trigger="speed"))
    sim.reset(5.0, 8)
    while sim.speed < 5.2:
        sim.step()
    sim.step()
    assert set(sim.condition_under_axle) == {"wet"}
    for _ in range(800):  # 270 kN of dynamic braking on 4 634 t: −0.06 m/s²
        sim.step(notch=-8)
    assert sim.speed < 5.0 and set(sim.condition_under_axle) == {"wet"}


def test_single_axle_model_matches_f_equals_ma_without_slip():
    """The 1/6 model at a constant notch on dry rail (creep well below the peak): v(t) follows
    m dv/dt = F, F the axle's envelope share, within 0.1 %."""
    from loco_env.physics.drive import tractive_envelope_numpy
    from loco_env.physics.reference.single_axle import simulate_single_axle
    p = le.ModelParams()
    r = simulate_single_axle(p, FrictionMap.uniform("dry"), 10 / 3.6, 2, 2.0)
    m = p.loco.total_mass / 6
    v, t = 10 / 3.6, 0.0
    for t_next in r.time:  # integrate the envelope share with the model's own wheel speed (≈ v)
        v += (t_next - t) * float(tractive_envelope_numpy(v, 2, p.drive)) / 6 / (m + p.loco.axle_inertia / p.loco.wheel_radius ** 2)
        t = t_next
    assert np.max(r.creep) < 0.01
    assert r.speed[-1] == pytest.approx(v, rel=1e-3)
    coast = simulate_single_axle(p, FrictionMap.uniform("dry"), 10 / 3.6, 0, 0.5)
    assert np.max(np.abs(coast.creep)) < 1e-12 and coast.speed[-1] == pytest.approx(10 / 3.6, rel=1e-12)
