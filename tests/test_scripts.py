import numpy as np

import loco_env as le
from loco_env import demo


def test_demo_main_job_prints_a_summary(capsys):
    demo.main(["--duration", "0.5"])
    out = capsys.readouterr().out
    assert "thesis_low_speed" in out and "mean total tractive force" in out and "mass loss g" in out


def test_accessors_units():
    sim = le.Simulator()
    sim.reset(20 / 3.6, 8)
    for _ in range(50):
        sim.step()
    np.testing.assert_allclose(sim.motor_torque, sim.axle_torque * 17 / 90)
    assert set(sim.wear_regime) <= {1, 2, 3}
    assert np.all(sim.power_density >= 0) and np.all(sim.mass_loss > 0)
    # P/A = (Tγ/A) · V on every axle (RD §6)
    np.testing.assert_allclose(sim.power_density, sim.wear_index * np.abs(sim.slip_velocity / sim.creep), rtol=1e-9)
