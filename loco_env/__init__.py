"""LocoTraction: heavy-haul locomotive traction and rail-wear simulation (Tian 2015 thesis model).

``import loco_env`` registers every version of ``loco_env.versions.VERSIONS`` (v0 … v4;
single env ``loco_env.env``, native batched env ``loco_env.vector``).
"""
from ._cache_guard import clear_stale_caches

clear_stale_caches()  # before any numba function is compiled or loaded from its cache

from . import threads  # noqa: E402,F401  (sets OMP_WAIT_POLICY before numba's thread pool starts)

from gymnasium.envs.registration import register, registry  # noqa: E402

from .params import (CONDITIONS, PARAMETER_SETS, ContactCondition, ContactParams, DriveParams, LocomotiveParams,
                     ModelParams, TrainParams, WearParams)
from .physics.contact import adhesion_coefficient
from .physics.loco import LocoPhysics
from .physics.multibody import modal_analysis
from .sensors import SensorParams
from .simulator import Simulator
from .task import DEFAULTS as _DEFAULTS
from .track import FrictionMap

from .versions import BENCHMARK_ENV_ID as ENV_ID  # noqa: E402
from .versions import VERSIONS  # noqa: E402

for _id, _kwargs in VERSIONS.items():
    if _id not in registry:
        register(id=_id, entry_point="loco_env.env:LocoTractionEnv", vector_entry_point="loco_env.vector:LocoTractionVectorEnv",
                 max_episode_steps=_DEFAULTS.episode_steps, kwargs=dict(_kwargs))

__all__ = ["CONDITIONS", "PARAMETER_SETS", "VERSIONS", "ContactCondition", "ContactParams", "DriveParams", "LocomotiveParams", "ModelParams",
           "TrainParams", "WearParams", "SensorParams", "adhesion_coefficient", "modal_analysis", "LocoPhysics", "Simulator",
           "FrictionMap", "ENV_ID"]
__version__ = "0.1.0"
