"""Flat layouts are declared once (physics/blocks.Blocks): offsets, sizes and the info keys follow."""
import gymnasium as gym
import numpy as np
import pytest

import loco_env  # noqa: F401  (registers the env)
from loco_env import task_kernel as tk
from loco_env.physics import layout
from loco_env.physics.blocks import Blocks
from loco_env.sb3 import SB3_INFO_KEYS
from loco_env.task import SCALAR_INFO, TERM_COLUMNS


def test_blocks_lay_named_blocks_end_to_end():
    b = Blocks(("a", 2, "m"), ("b", 1, "s", "state"), ("c", 3, "-", "state"))
    assert b.offsets() == (0, 2, 3) and b.size == 6
    assert b.named("state") == (("b", 2), ("c", 3))
    with pytest.raises(ValueError, match="distinct"):
        Blocks(("a", 1, "m"), ("a", 2, "m"))
    with pytest.raises(ValueError, match="widths"):
        Blocks(("a", 0, "m"))


def test_every_packed_array_has_its_declared_size():
    from loco_env.physics.loco import LocoPhysics
    phys = LocoPhysics(2, loco_env.ModelParams(), 0.01)
    assert phys.model.P.shape == (layout.N_PARAMS,) and phys.out.shape == (2, layout.N_OUT, 6)
    assert phys.X.shape[1] == layout.StateLayout(int(phys.model.P[layout.P_N_DOF])).size
    assert layout.STATE_TAIL.size == layout.N_AFTER and tk.INFO.size == tk.N_INFO


def test_info_keys_come_from_the_info_table():
    env = gym.make("LocoTraction-v0")
    _, info = env.reset(seed=0)
    assert set(SCALAR_INFO) <= set(info)
    assert all(np.isscalar(info[k]) or isinstance(info[k], str) for k in SCALAR_INFO)
    assert [k for k, _ in TERM_COLUMNS] == ["reward_traction", "reward_wear", "wear", "cost", "envelope_force",
                                            "wear_base", "wear_excess"]
    assert set(SB3_INFO_KEYS) == (set(SCALAR_INFO) - {"scenario"}) | {"creep", "power_density"}


def test_every_slot_vector_is_sized_by_its_table():
    from loco_env import reward, sensors
    from loco_env.physics import kernel
    from loco_env.physics.blocks import union_size
    from loco_env.physics.motors import slots
    assert kernel.N_SCRATCH == kernel.SCRATCH.size and sensors.N_SP == sensors.SENSOR_PARAMS.size
    assert reward.N_RP == reward.REWARD_PARAMS.size == reward.pack(0.2, 34.0).size
    assert slots.N_MOTOR_STATE == union_size(slots.INDUCTION_STATE, slots.DC_STATE) == 8
    assert slots.N_MOTOR_PARAMS == max(slots.INDUCTION_PARAMS.size, slots.DC_PARAMS.size)
