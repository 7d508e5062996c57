"""Shared fixtures: the numba kernels compile (or load from cache) once per session."""
import numpy as np
import pytest

import loco_env as le
from loco_env.scenarios import thesis_low_speed


@pytest.fixture(scope="session")
def low_speed():
    return thesis_low_speed(le.ModelParams())


@pytest.fixture(scope="session")
def low_speed_kernel_run(low_speed):
    """10 s of the thesis low-speed scenario with the kernel, sampled every 10 ms."""
    sim = le.Simulator(le.ModelParams(), low_speed.friction, track_energy=True)
    sim.reset(low_speed.initial_speed, low_speed.notch)
    rows = {"creep": [], "force": [], "speed": [], "normal": []}
    for _ in range(int(round(low_speed.duration / sim.control_period))):
        sim.step()
        rows["creep"].append(sim.creep)
        rows["force"].append(sim.tractive_force)
        rows["speed"].append(sim.speed)
        rows["normal"].append(sim.normal_load)
    return {k: np.array(v) for k, v in rows.items()}
