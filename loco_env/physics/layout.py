"""Flat-array layout shared by the kernel, the simulator and the reference.

State vector (float64), for n generalised coordinates (21, or 22 with the
spring coupler):
    [0, n)          q      generalised coordinates (multibody.py order)
    [n, 2n)         q̇
    TORQUE          6 axle torques, N·m (drive state; = command when τ = 0)
    MASS_LOSS       6 cumulative mass loss per axle (both wheels), kg
    ENERGY          6 work accumulators, J: motor, creep, damper, resistance, grade, lift correction
    TIME            1 simulated time, s
    PEAK_SPEED      1 highest car-body speed since reset, m/s
    MOTOR           6 × N_MOTOR_STATE electrical states of the detailed drives (physics/motors/; zero for 'envelope')
    MOTOR_ENERGY    6 × N_MOTOR_ENERGY per-motor accumulators, J: electrical input, copper losses, shaft work
Offsets after 2n are relative: use ``StateLayout``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..params import DRIVE_KINDS, GRAVITY, ModelParams
from .blocks import Blocks
from .integrators import FRICTION_EVENTS, integrator
from .contact import contact_stiffness
from .drive import POWER_FRACTIONS
from .motors import N_MOTOR_ENERGY, N_MOTOR_PARAMS, N_MOTOR_STATE, motor_initial_state, pack_motor
from .multibody import (BODY_X, TRAIN_DOF, Matrices, assemble, body_acceleration_row, contact_speed_rows,
                        static_wheel_loads, transition_matrices)

# The drive and bookkeeping blocks after the 2n coordinates and velocities of the state vector.
STATE_TAIL = Blocks(
    ("torque", 6, "N·m"), ("mass_loss", 6, "kg"), ("energy", 6, "J (E_* slots)"), ("time", 1, "s"),
    ("peak_speed", 1, "m/s"), ("motor", 6 * N_MOTOR_STATE, "physics/motors state"),
    ("motor_energy", 6 * N_MOTOR_ENERGY, "J (motors.ME_* slots)"))
(AFTER_TORQUE, AFTER_MASS_LOSS, AFTER_ENERGY, AFTER_TIME, AFTER_PEAK_SPEED, AFTER_MOTOR,
 AFTER_MOTOR_ENERGY) = STATE_TAIL.offsets()
N_AFTER = STATE_TAIL.size
# Energy accumulator slots.
E_MOTOR, E_CREEP, E_DAMPER, E_RESIST, E_GRADE, E_LIFT = range(6)
# Per-axle outputs written by the kernel: the rows of the (N_OUT, 6) output array.
OUTPUTS = Blocks(
    ("creep", 1, "-"), ("force", 1, "N"), ("normal", 1, "N"), ("power_density", 1, "W/mm²"), ("wear_index", 1, "N"),
    ("mass_loss_rate", 1, "kg/s"), ("slip", 1, "m/s"), ("torque", 1, "N·m"), ("mu0", 1, "-"), ("position", 1, "m"),
    ("segment", 1, "friction segment index"), ("envelope", 1, "N·m"), ("motor_current", 1, "A"),
    ("motor_flux", 1, "Wb"), ("motor_power", 1, "W"), ("motor_efficiency", 1, "-"),
    ("segment_lo", 1, "friction segment a blend leaves (= segment_hi outside a transition)"),
    ("segment_hi", 1, "friction segment a blend enters"), ("blend", 1, "-: weight of segment_hi in the blend"))
(OUT_CREEP, OUT_FORCE, OUT_NORMAL, OUT_POWER_DENSITY, OUT_WEAR_INDEX, OUT_MASS_LOSS_RATE,
 OUT_SLIP, OUT_TORQUE, OUT_MU0, OUT_POSITION, OUT_SEGMENT, OUT_ENVELOPE,
 OUT_MOTOR_CURRENT, OUT_MOTOR_FLUX, OUT_MOTOR_POWER, OUT_MOTOR_EFFICIENCY,
 OUT_SEGMENT_LO, OUT_SEGMENT_HI, OUT_BLEND) = OUTPUTS.offsets()
N_OUT = OUTPUTS.size

# The packed parameter vector (``pack``): scalars, then the per-axle and per-notch blocks.
PARAMS = Blocks(
    ("rw", 1, "m"), ("iw", 1, "kg·m²"), ("mbx", 1, "kg"), ("ib", 1, "kg·m²"), ("lbh", 1, "m"), ("rho", 1, "-"),
    ("kr", 1, "N/m"), ("cr", 1, "N·s/m"), ("mw", 1, "kg"), ("stiff", 1, "contact"), ("hertz", 1, "0/1"),
    ("qref", 1, "N"), ("area", 1, "mm²"), ("vmin", 1, "m/s"), ("f0", 1, "N"), ("pmax", 1, "W"), ("vmax", 1, "m/s"),
    ("fade", 1, "m/s"), ("fb", 1, "N"), ("pb", 1, "W"), ("vramp", 1, "m/s"), ("vfloor", 1, "m/s"), ("tau", 1, "s"),
    ("ixres_loco", 1, "DOF index"), ("ixres_train", 1, "DOF index"), ("rl0", 1, "N"), ("rl1", 1, "N·s/m"),
    ("rl2", 1, "N·s²/m²"), ("rt0", 1, "N"), ("rt1", 1, "N·s/m"), ("rt2", 1, "N·s²/m²"), ("grade_loco", 1, "N"),
    ("grade_train", 1, "N"), ("qc", 1, "W/mm²"), ("kmild", 1, "wear"), ("ksev", 1, "wear"), ("h", 1, "s"),
    ("integrator", 1, "physics.integrators code"), ("energy", 1, "0/1"), ("n_dof", 1, "-"),
    ("n0", 6, "N: static axle loads"), ("offset", 6, "m: axle distances behind the leading axle"),
    ("phi", 9, "-: notch power fractions"), ("drive", 1, "motors.DRIVE_*"), ("gear", 1, "axle-to-rotor ratio"),
    ("motor", N_MOTOR_PARAMS, "motors.pack_motor"), ("events", 1, "physics.integrators FRICTION_EVENTS index"))
(P_RW, P_IW, P_MBX, P_IB, P_LBH, P_RHO, P_KR, P_CR, P_MW, P_STIFF, P_HERTZ, P_QREF, P_AREA,
 P_VMIN, P_F0, P_PMAX, P_VMAX, P_FADE, P_FB, P_PB, P_VRAMP, P_VFLOOR, P_TAU,
 P_IXRES_LOCO, P_IXRES_TRAIN, P_RL0, P_RL1, P_RL2, P_RT0, P_RT1, P_RT2, P_GRADE_LOCO, P_GRADE_TRAIN,
 P_QC, P_KMILD, P_KSEV, P_H, P_INTEGRATOR, P_ENERGY, P_N_DOF, P_N0, P_OFFSET, P_PHI, P_DRIVE, P_GEAR, P_MOTOR,
 P_EVENTS) = PARAMS.offsets()
N_PARAMS = PARAMS.size


@dataclass(frozen=True)
class StateLayout:
    n_dof: int

    def velocity(self, dof: int) -> int:
        """State index of the velocity of generalised coordinate ``dof``."""
        return self.n_dof + dof

    @property
    def torque(self) -> slice:
        return slice(2 * self.n_dof + AFTER_TORQUE, 2 * self.n_dof + AFTER_TORQUE + 6)

    @property
    def mass_loss(self) -> slice:
        return slice(2 * self.n_dof + AFTER_MASS_LOSS, 2 * self.n_dof + AFTER_MASS_LOSS + 6)

    @property
    def energy(self) -> slice:
        return slice(2 * self.n_dof + AFTER_ENERGY, 2 * self.n_dof + AFTER_ENERGY + 6)

    @property
    def time(self) -> int:
        return 2 * self.n_dof + AFTER_TIME

    @property
    def peak_speed(self) -> int:
        """Highest car-body speed since reset, m/s (the latch of speed-triggered friction changes)."""
        return 2 * self.n_dof + AFTER_PEAK_SPEED

    def motor(self, axle: int) -> slice:
        """Electrical state of the motor of ``axle`` (0–5), ``motors.N_MOTOR_STATE`` floats."""
        start = 2 * self.n_dof + AFTER_MOTOR + N_MOTOR_STATE * axle
        return slice(start, start + N_MOTOR_STATE)

    @property
    def motor_energy(self) -> slice:
        """(6 × N_MOTOR_ENERGY) per-motor energy accumulators, J (``motors.ME_*``)."""
        return slice(2 * self.n_dof + AFTER_MOTOR_ENERGY, 2 * self.n_dof + AFTER_MOTOR_ENERGY + 6 * N_MOTOR_ENERGY)

    @property
    def size(self) -> int:
        return 2 * self.n_dof + N_AFTER


class Model(NamedTuple):
    """The kernel's model record (numba reads it as a tuple of arrays)."""

    P: np.ndarray      # (N_PARAMS,) scalar parameters, slots P_*
    mats: np.ndarray   # (4, 2nf, 2nf): Φ(h), Φ(h/2), K on the flexible DOFs (padded), contact-speed rows and
    #                    the body-acceleration row (padded)
    mdiag: np.ndarray  # (n_dof,) diagonal mass matrix, kg or kg·m²
    iflex: np.ndarray  # (nf,) int64 indices of the flexible DOFs


class Track(NamedTuple):
    """The kernel's track record for B copies: friction segments padded to K entries."""

    pos: np.ndarray    # (B, K) segment start positions, m (unused entries +1e30)
    par: np.ndarray    # (B, K, 6) Polach parameters k_A, k_S, μ0, A, B and wear scale
    trans: np.ndarray  # (B,) transition lengths, in the trigger's unit (m, s or m/s)
    trigger: np.ndarray  # (B,) int64: what the segment starts are (track.TRIGGERS: position, time, speed)


def davis_coefficients(mass_t: float, n_vehicles: int) -> tuple[float, float, float]:
    """Modified Davis (RD §5) as R = c0 + c1 v + c2 v² in N with v in m/s, for
    ``n_vehicles`` vehicles of ``mass_t`` tonnes each:
    R'[N/t] = 6.5 + 320/m + 0.046 v_kmh + 0.096 v_kmh²/m."""
    return (n_vehicles * (6.5 * mass_t + 320.0), n_vehicles * 0.046 * mass_t * 3.6,
            n_vehicles * 0.096 * 3.6 ** 2)


@dataclass(frozen=True)
class PackedModel:
    """Everything the kernel reads, as arrays (built once per parameter set)."""

    params: ModelParams
    matrices: Matrices
    P: np.ndarray  # (N_PARAMS,)
    mats: np.ndarray  # (4, 2nf, 2nf): Φ(h), Φ(h/2), K_flex padded, contact-speed and body-acceleration rows padded
    mdiag: np.ndarray  # (n_dof,)
    iflex: np.ndarray  # (nf,) int64
    layout: StateLayout
    static_loads: np.ndarray  # (6,) N

    def record(self, track_energy: bool = False) -> Model:
        """The kernel's model record; ``track_energy`` turns on the damper / lift work accounting."""
        P = self.P.copy()
        P[P_ENERGY] = float(track_energy)
        return Model(P, self.mats, self.mdiag, self.iflex)


def pack_model(p: ModelParams) -> PackedModel:
    lo, co, dr, tr, we = p.loco, p.contact, p.drive, p.train, p.wear
    m = assemble(p)
    n = m.n_dof
    iflex = m.flex_dofs
    nf = iflex.size
    phi_h, phi_half = transition_matrices(m, p.substep)
    mats = np.zeros((4, 2 * nf, 2 * nf))
    mats[0], mats[1] = phi_h, phi_half
    mats[2, :nf, :nf] = m.K[np.ix_(iflex, iflex)]
    mats[3, :4] = contact_speed_rows(m, lo.rail_force_lever)
    mats[3, 4] = body_acceleration_row(m)  # read by the located friction events only (step/events.py)
    n0 = static_wheel_loads(p, m)

    P = np.zeros(N_PARAMS)
    P[P_RW], P[P_IW] = lo.wheel_radius, lo.axle_inertia
    P[P_MBX], P[P_IB] = m.mass[3], lo.bogie_pitch_inertia
    P[P_LBH], P[P_RHO] = lo.rail_force_lever, lo.motor_reaction
    P[P_KR], P[P_CR], P[P_MW] = lo.contact_stiffness, lo.contact_damping, lo.wheelset_mass
    P[P_STIFF] = float(contact_stiffness(co, co.reference_wheel_load))
    P[P_HERTZ], P[P_QREF] = float(co.hertz_scaling), co.reference_wheel_load
    P[P_AREA] = co.nominal_area_mm2  # mm² at Q_ref
    P[P_VMIN] = co.min_speed
    P[P_F0], P[P_PMAX], P[P_VMAX], P[P_FADE] = dr.starting_tractive_effort, dr.rated_power, dr.max_speed, dr.fade_width
    P[P_FB], P[P_PB], P[P_VRAMP], P[P_VFLOOR] = dr.brake_effort, dr.brake_power, dr.brake_ramp_speed, dr.envelope_min_speed
    P[P_TAU] = dr.torque_time_constant
    rigid = tr.coupler == "rigid"
    P[P_IXRES_LOCO] = BODY_X
    P[P_IXRES_TRAIN] = BODY_X if rigid else TRAIN_DOF
    if tr.resistance == "davis":
        P[P_RL0:P_RL2 + 1] = davis_coefficients(lo.total_mass / 1000.0, 1)
        P[P_RT0:P_RT2 + 1] = davis_coefficients(tr.wagon_mass / 1000.0, tr.n_wagons)
    sin_g = tr.grade / np.sqrt(1.0 + tr.grade ** 2)
    P[P_GRADE_LOCO] = lo.total_mass * GRAVITY * sin_g
    P[P_GRADE_TRAIN] = tr.mass * GRAVITY * sin_g
    P[P_QC], P[P_KMILD], P[P_KSEV] = we.type3_power_density, we.k0_mild, we.k0_severe
    P[P_H] = p.substep
    P[P_INTEGRATOR] = integrator(p.integrator).code
    P[P_N_DOF] = n
    P[P_N0:P_N0 + 6] = n0
    P[P_OFFSET:P_OFFSET + 6] = lo.axle_offsets()
    P[P_PHI:P_PHI + 9] = POWER_FRACTIONS
    P[P_DRIVE] = DRIVE_KINDS.index(dr.kind)
    P[P_GEAR] = dr.gear_ratio
    P[P_MOTOR:P_MOTOR + N_MOTOR_PARAMS] = pack_motor(p)
    P[P_EVENTS] = FRICTION_EVENTS.index(p.friction_events)
    return PackedModel(p, m, P, mats, m.mass.copy(), iflex, StateLayout(n), n0)


def initial_state(pm: PackedModel, speed: float) -> np.ndarray:
    """Static equilibrium, every body at ``speed`` (m/s), wheels rolling freely, zero torque; the
    motors of a detailed drive magnetised at zero torque (``motors.motor_initial_state``)."""
    x = np.zeros(pm.layout.size)
    n = pm.layout.n_dof
    m = pm.matrices
    for i, name in enumerate(m.dof_names):
        if name.startswith("x_"):
            x[n + i] = speed
        elif name.startswith("phi_w"):
            x[n + i] = speed / pm.params.loco.wheel_radius
    x[pm.layout.peak_speed] = speed
    kind = int(pm.P[P_DRIVE])
    if kind:
        wm = pm.params.motor_speed(speed)
        for j in range(6):
            motor_initial_state(kind, x[pm.layout.motor(j)], wm, pm.P[P_MOTOR:P_MOTOR + N_MOTOR_PARAMS])
    return x
