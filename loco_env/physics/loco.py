"""``LocoPhysics(n)``: n copies of the locomotive model, the only Python caller of the kernel.

    phys = LocoPhysics(4, ModelParams(), control_period=0.01)
    phys.reset(range(4), speeds=[2.8] * 4, notches=[8] * 4, frictions=[FrictionMap.uniform("wet")] * 4)
    phys.step(np.zeros((4, 6)))                 # compensation, N·m per axle
    phys.creep, phys.tractive_force, phys.normal_load, phys.speed ...   # arrays, copy axis first

It owns the packed model (``layout.Model``), the state array (n, S), the per-axle outputs
(n, N_OUT, 6), the friction tables (``layout.Track``, padded, grown when a map has more
segments) and the notch of each copy.  Accessors are built from the DOF constants of
``multibody.py`` and the slots of ``layout.py``; they return copies.  The task's compiled step
(``loco_env/task_kernel.py``) advances the same arrays inside numba.
"""
from __future__ import annotations

import math
from typing import Iterable, Sequence

import numpy as np

from ..params import DEFAULT_CONTROL_PERIOD, ModelParams
from ..track import FrictionMap, RailUnderAxle
from . import kernel
from .drive import check_notch
from .layout import (N_OUT, OUT_CREEP, OUT_ENVELOPE, OUT_FORCE, OUT_MASS_LOSS_RATE, OUT_MU0, OUT_NORMAL,
                     OUT_BLEND, OUT_POSITION, OUT_POWER_DENSITY, OUT_SEGMENT, OUT_SEGMENT_HI, OUT_SEGMENT_LO, OUT_SLIP,
                     OUT_WEAR_INDEX, PackedModel, Track,
                     initial_state, pack_model)
from .multibody import (BODY_THETA, BODY_X, BODY_Z, BOGIE_THETA_DOFS, BOGIE_X_DOFS, BOGIE_Z_DOFS, SPIN_DOFS,
                        WHEEL_Z_DOFS)
from .wear import wear_regime
from ..threads import ThreadChooser

ENERGY_NAMES = ("motor", "creep", "damper", "resistance", "grade", "lift")
SERIAL_BELOW = 8  # batches smaller than this step copy by copy; larger ones in parallel (same arithmetic)
PAD_POSITION = 1e30  # start of an unused friction segment, m


def substeps_per_period(params: ModelParams, control_period: float) -> int:
    """Number of kernel substeps in one control period (which must be a multiple of the substep)."""
    n_sub = control_period / params.substep
    if not (math.isfinite(n_sub) and abs(n_sub - round(n_sub)) <= 1e-9 and round(n_sub) >= 1):
        fits = control_period / math.ceil(n_sub) if math.isfinite(n_sub) and n_sub > 0 else None
        raise ValueError(f"control_period={control_period!r} must be a positive multiple of the substep "
                         f"{params.substep} s; substep={fits!r} s would divide it (or leave the substep at "
                         "its integrator's default: the config then picks one)")
    return int(round(n_sub))


class LocoPhysics:
    """n copies of the 21-DOF locomotive advanced in control periods of ``control_period`` s."""

    def __init__(self, n: int = 1, params: ModelParams | None = None, control_period: float | None = None,
                 track_energy: bool = False) -> None:
        if not (isinstance(n, (int, np.integer)) and n >= 1):
            raise ValueError(f"LocoPhysics needs n >= 1 copies, got {n!r}")
        self.n = int(n)
        self._threads = ThreadChooser()  # used from SERIAL_BELOW copies on
        self.params = params or ModelParams()
        control_period = DEFAULT_CONTROL_PERIOD if control_period is None else control_period
        self.n_sub = substeps_per_period(self.params, control_period)
        self.control_period = float(control_period)
        self.packed: PackedModel = pack_model(self.params)
        self.model = self.packed.record(track_energy)
        self.layout = self.packed.layout
        self.X = np.zeros((self.n, self.layout.size))
        self.out = np.zeros((self.n, N_OUT, 6))
        self.notch = np.zeros(self.n, np.int64)
        self.track = Track(np.full((self.n, 8), PAD_POSITION), np.zeros((self.n, 8, 6)), np.zeros(self.n),
                           np.zeros(self.n, np.int64))
        self.maps: list[FrictionMap | None] = [None] * self.n
        for i in range(self.n):
            self.reset_copy(i, 0.0, 0, FrictionMap.uniform("dry"))

    # -- reset and step ------------------------------------------------------
    def reset_copy(self, i: int, speed: float, notch: int, friction: FrictionMap) -> None:
        """Copy i at static equilibrium at ``speed`` (m/s), wheels rolling freely, time 0."""
        if not (math.isfinite(speed) and abs(speed) <= 50.0):
            raise ValueError(f"speed must be finite and within ±50 m/s, got {speed!r}")
        self.notch[i] = check_notch(notch)
        self.set_friction(i, friction)
        self.X[i] = initial_state(self.packed, float(speed))
        self.observe(i)

    def reset(self, idx: Iterable[int], speeds: Sequence[float], notches: Sequence[int],
              frictions: Sequence[FrictionMap]) -> None:
        for i, v, nt, f in zip(idx, speeds, notches, frictions):
            self.reset_copy(int(i), v, nt, f)

    def set_friction(self, i: int, friction: FrictionMap) -> None:
        """Give copy i the friction map ``friction`` (the table grows if it needs more segments), its
        presets read in the model's condition set (``ModelParams.condition_set``)."""
        friction = friction.in_condition_set(self.params.condition_set)
        pos, par = friction.packed(self.params.wear)
        k = self.track.pos.shape[1]
        if pos.size > k:
            self._grow(max(pos.size, 2 * k))
            k = self.track.pos.shape[1]
        self.track.pos[i] = PAD_POSITION
        self.track.pos[i, :pos.size] = pos
        self.track.par[i] = par[-1]
        self.track.par[i, :pos.size] = par
        self.track.trans[i] = friction.transition_length
        self.track.trigger[i] = friction.trigger_code
        self.maps[i] = friction

    def _grow(self, k: int) -> None:
        old = self.track
        pos = np.full((self.n, k), PAD_POSITION)
        par = np.repeat(old.par[:, -1:], k, axis=1)
        pos[:, :old.pos.shape[1]], par[:, :old.pos.shape[1]] = old.pos, old.par
        self.track = Track(pos, par, old.trans, old.trigger)

    def observe(self, i: int) -> None:
        """Refresh copy i's per-axle outputs at its current state without moving it."""
        kernel.observe_row(self.X[i], int(self.notch[i]), self.model, self.track.pos[i], self.track.par[i],
                           float(self.track.trans[i]), int(self.track.trigger[i]), self.out[i])

    def step(self, compensation: np.ndarray) -> None:
        """Advance every copy one control period; compensation (n, 6) N·m per axle (finite)."""
        comp = np.ascontiguousarray(compensation, dtype=np.float64).reshape(self.n, 6)
        if not np.all(np.isfinite(comp)):
            raise ValueError(f"compensation contains non-finite values: {comp.tolist()}")
        args = (self.X, comp, self.notch, self.n_sub, self.model, self.track, self.out)
        if self.n < SERIAL_BELOW:
            kernel.advance(*args)
        else:  # the thread count measured fastest on this machine now (loco_env/threads.py)
            self._threads.run(kernel.advance_parallel, *args)

    # -- named accessors (copy axis first) ------------------------------------
    def _velocity(self, dofs) -> np.ndarray:
        return self.X[:, [self.layout.velocity(d) for d in dofs]]

    @property
    def time(self) -> np.ndarray:
        """Simulated time, s (n,)."""
        return self.X[:, self.layout.time].copy()

    @property
    def position(self) -> np.ndarray:
        """Car-body displacement since reset, m (n,)."""
        return self.X[:, BODY_X].copy()

    @property
    def speed(self) -> np.ndarray:
        """Car-body longitudinal speed, m/s (n,)."""
        return self.X[:, self.layout.velocity(BODY_X)].copy()

    @property
    def bogie_speed(self) -> np.ndarray:
        """Longitudinal speeds of the two bogie frames, m/s (n, 2)."""
        return self._velocity(BOGIE_X_DOFS)

    @property
    def wheel_speed(self) -> np.ndarray:
        """Wheel angular speeds, rad/s (n, 6)."""
        return self._velocity(SPIN_DOFS)

    @property
    def body_pitch(self) -> np.ndarray:
        """Car-body pitch, rad, positive nose-up (n,)."""
        return self.X[:, BODY_THETA].copy()

    @property
    def bogie_pitch(self) -> np.ndarray:
        """Bogie pitch angles, rad, positive nose-up (n, 2)."""
        return self.X[:, list(BOGIE_THETA_DOFS)].copy()

    @property
    def vertical_displacement(self) -> dict[str, np.ndarray]:
        """Vertical displacements from static equilibrium, m: body (n, 1), bogies (n, 2), wheelsets (n, 6)."""
        return {"body": self.X[:, [BODY_Z]].copy(), "bogies": self.X[:, list(BOGIE_Z_DOFS)].copy(),
                "wheelsets": self.X[:, list(WHEEL_Z_DOFS)].copy()}

    @property
    def axle_torque(self) -> np.ndarray:
        """Drive torque at each axle, N·m (n, 6) (motor torque = this × gear ratio)."""
        return self.X[:, self.layout.torque].copy()

    @property
    def motor_torque(self) -> np.ndarray:
        """Motor (rotor) torque per axle, N·m (n, 6): axle torque × gear ratio R_g (eq. 3.17)."""
        return self.axle_torque * self.params.drive.gear_ratio

    @property
    def mass_loss(self) -> np.ndarray:
        """Cumulative mass loss per axle (both wheels) since reset, kg (n, 6)."""
        return self.X[:, self.layout.mass_loss].copy()

    @property
    def energy(self) -> dict[str, np.ndarray]:
        """Work accumulators, J (n,) each; damper and lift only with ``track_energy=True``."""
        e = self.X[:, self.layout.energy]
        return {name: e[:, i].copy() for i, name in enumerate(ENERGY_NAMES)}

    def mechanical_energy(self) -> np.ndarray:
        """Kinetic + elastic energy of all DOFs (potential from static equilibrium), J (n,)."""
        nd = self.layout.n_dof
        q, v = self.X[:, :nd], self.X[:, nd:2 * nd]
        m = self.packed.matrices
        return 0.5 * np.sum(m.mass * v * v, axis=1) + 0.5 * np.einsum("bi,ij,bj->b", q, m.K, q)

    def _out(self, row: int) -> np.ndarray:
        return self.out[:, row].copy()

    @property
    def creep(self) -> np.ndarray:
        """Per-axle creep s = (ωr − V)/max(|V|, v_min), - (n, 6)."""
        return self._out(OUT_CREEP)

    @property
    def tractive_force(self) -> np.ndarray:
        """Per-axle longitudinal creep force (both wheels), N (n, 6)."""
        return self._out(OUT_FORCE)

    @property
    def normal_load(self) -> np.ndarray:
        """Per-axle wheel–rail normal load, N (n, 6)."""
        return self._out(OUT_NORMAL)

    @property
    def slip_velocity(self) -> np.ndarray:
        """Per-axle slip velocity ωr − V, m/s (n, 6)."""
        return self._out(OUT_SLIP)

    @property
    def power_density(self) -> np.ndarray:
        """Per-wheel frictional power density P/A, W/mm² (n, 6)."""
        return self._out(OUT_POWER_DENSITY)

    @property
    def wear_index(self) -> np.ndarray:
        """Per-wheel wear index Tγ/A, N/mm² (n, 6)."""
        return self._out(OUT_WEAR_INDEX)

    @property
    def mass_loss_rate(self) -> np.ndarray:
        """Per-axle (both wheels) mass-loss rate, kg/s (n, 6)."""
        return self._out(OUT_MASS_LOSS_RATE)

    @property
    def wear_regime(self) -> np.ndarray:
        """Lewis–Olofsson wear regime per axle (1 mild, 2 severe, 3 catastrophic) from Tγ/A (n, 6)."""
        return wear_regime(self.out[:, OUT_WEAR_INDEX], self.params.wear)

    @property
    def envelope_torque(self) -> np.ndarray:
        """Notch-envelope torque at each wheel's speed, N·m (n, 6)."""
        return self._out(OUT_ENVELOPE)

    @property
    def axle_position(self) -> np.ndarray:
        """Track position of each axle, m (leading axle at 0 at reset) (n, 6)."""
        return self._out(OUT_POSITION)

    @property
    def mu0_under_axle(self) -> np.ndarray:
        """μ0 of the condition under each axle (blended in transitions), - (n, 6)."""
        return self._out(OUT_MU0)

    @property
    def segment_under_axle(self) -> np.ndarray:
        """Index of the friction-map segment under each axle (n, 6) int."""
        return self.out[:, OUT_SEGMENT].astype(np.int64)

    def rail_under_axle(self, i: int) -> list[RailUnderAxle]:
        """Copy i's true rail under each axle at the last substep (privileged: the oracle's input):
        the conditions of the segments the kernel blended and the weight of the one entered."""
        conds = self.maps[i].conditions
        lo = self.out[i, OUT_SEGMENT_LO].astype(np.int64)
        hi = self.out[i, OUT_SEGMENT_HI].astype(np.int64)
        return [RailUnderAxle(conds[a], conds[b], float(w)) for a, b, w in zip(lo, hi, self.out[i, OUT_BLEND])]

    @property
    def condition_under_axle(self) -> list[list[str]]:
        """Name of the condition under each axle, per copy."""
        return [[m.names()[k] for k in seg] for m, seg in zip(self.maps, self.segment_under_axle)]

    @property
    def static_loads(self) -> np.ndarray:
        """Static axle loads (both wheels), N (6,)."""
        return self.packed.static_loads.copy()

    @property
    def starting_axle_torque(self) -> float:
        """Notch-8 starting torque of one axle, F0 r_w / 6, N·m (the env's unit of action)."""
        return self.params.drive.starting_tractive_effort * self.params.loco.wheel_radius / 6.0
