"""LocoTraction: heavy-haul locomotive traction and rail-wear simulation (Tian 2015 thesis model).

``import loco_env`` registers ``LocoTraction-v0`` (single env ``loco_env.env``,
native batched env ``loco_env.vector``).
"""
from ._cache_guard import clear_stale_caches

clear_stale_caches()  # before any numba function is compiled or loaded from its cache

from gymnasium.envs.registration import register, registry  # noqa: E402

from .params import (CONDITIONS, ContactCondition, ContactParams, DriveParams, LocomotiveParams, ModelParams,
                     TrainParams, WearParams)
from .physics.contact import adhesion_coefficient
from .physics.loco import LocoPhysics
from .physics.multibody import modal_analysis
from .sensors import SensorParams
from .simulator import Simulator
from .task import DEFAULTS as _DEFAULTS
from .track import FrictionMap

ENV_ID = "LocoTraction-v0"
if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="loco_env.env:LocoTractionEnv",
             vector_entry_point="loco_env.vector:LocoTractionVectorEnv", max_episode_steps=_DEFAULTS.episode_steps)

__all__ = ["CONDITIONS", "ContactCondition", "ContactParams", "DriveParams", "LocomotiveParams", "ModelParams",
           "TrainParams", "WearParams", "SensorParams", "adhesion_coefficient", "modal_analysis", "LocoPhysics", "Simulator",
           "FrictionMap", "ENV_ID"]
__version__ = "0.1.0"
