"""``Simulator``: one copy of ``LocoPhysics`` with scalar and (6,) accessors.

    sim = Simulator(ModelParams(), FrictionMap.uniform("dry"))
    sim.reset(speed=10 / 3.6, notch=8)
    sim.step(np.zeros(6))              # one control period, compensation in N·m per axle
    sim.creep, sim.tractive_force, sim.normal_load, sim.speed ...

Every accessor is ``LocoPhysics``'s, for copy 0 (see ``loco_env/physics/loco.py``).
"""
from __future__ import annotations

import numpy as np

from .params import ModelParams
from .physics.drive import check_notch
from .physics.loco import ENERGY_NAMES, LocoPhysics
from .track import FrictionMap

__all__ = ["Simulator", "ENERGY_NAMES"]


def _copy0(name: str) -> property:
    """Copy 0 of the batched accessor ``name`` (a float for per-copy scalars)."""

    def get(self):
        v = getattr(self.physics, name)
        if isinstance(v, dict):
            return {k: (float(a[0]) if a.ndim == 1 else a[0]) for k, a in v.items()}
        if isinstance(v, list):
            return v[0]
        return float(v[0]) if v.ndim == 1 else v[0]

    return property(get, doc=getattr(LocoPhysics, name).__doc__)


class Simulator:
    """The coupled locomotive model (one copy) advanced in control periods of ``control_period`` s
    (None: the env's default)."""

    def __init__(self, params: ModelParams | None = None, friction: FrictionMap | None = None,
                 control_period: float | None = None, track_energy: bool = False) -> None:
        self.physics = LocoPhysics(1, params, control_period, track_energy)
        self.params = self.physics.params
        self.control_period, self.n_sub = self.physics.control_period, self.physics.n_sub
        self.model, self.layout = self.physics.packed, self.physics.layout
        self.friction = friction or FrictionMap.uniform("dry")
        self.physics.reset_copy(0, 0.0, 0, self.friction)

    @property
    def state(self) -> np.ndarray:
        """The state vector (a view: writes move the model)."""
        return self.physics.X[0]

    @state.setter
    def state(self, value: np.ndarray) -> None:
        self.physics.X[0] = value

    @property
    def outputs(self) -> np.ndarray:
        """Per-axle outputs (N_OUT, 6) of the last substep (a view)."""
        return self.physics.out[0]

    @property
    def notch(self) -> int:
        return int(self.physics.notch[0])

    def set_friction(self, friction: FrictionMap) -> None:
        self.friction = friction
        self.physics.set_friction(0, friction)

    def reset(self, speed: float = 0.0, notch: int = 0, friction: FrictionMap | None = None) -> None:
        """Static equilibrium at ``speed`` (m/s), wheels rolling freely, time 0."""
        if friction is not None:
            self.friction = friction
        self.physics.reset_copy(0, speed, notch, self.friction)

    def step(self, compensation=None, notch: int | None = None) -> None:
        """Advance one control period with per-axle torque compensation (N·m)."""
        if notch is not None:
            self.physics.notch[0] = check_notch(notch)
        comp = np.zeros(6) if compensation is None else np.asarray(compensation, dtype=np.float64)
        if comp.shape != (6,):
            raise ValueError(f"compensation must have shape (6,), got {comp.shape}")
        self.physics.step(comp[None])

    def mechanical_energy(self) -> float:
        return float(self.physics.mechanical_energy()[0])

    n_dof = property(lambda self: self.layout.n_dof)
    time = _copy0("time")
    position = _copy0("position")
    speed = _copy0("speed")
    bogie_speed = _copy0("bogie_speed")
    wheel_speed = _copy0("wheel_speed")
    body_pitch = _copy0("body_pitch")
    bogie_pitch = _copy0("bogie_pitch")
    vertical_displacement = _copy0("vertical_displacement")
    axle_torque = _copy0("axle_torque")
    motor_torque = _copy0("motor_torque")
    mass_loss = _copy0("mass_loss")
    energy = _copy0("energy")
    creep = _copy0("creep")
    tractive_force = _copy0("tractive_force")
    normal_load = _copy0("normal_load")
    slip_velocity = _copy0("slip_velocity")
    power_density = _copy0("power_density")
    wear_index = _copy0("wear_index")
    mass_loss_rate = _copy0("mass_loss_rate")
    wear_regime = _copy0("wear_regime")
    envelope_torque = _copy0("envelope_torque")
    axle_position = _copy0("axle_position")
    mu0_under_axle = _copy0("mu0_under_axle")
    condition_under_axle = _copy0("condition_under_axle")
