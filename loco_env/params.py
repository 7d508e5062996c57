"""Parameter tables of the locomotive, contact, drive, train and wear models.

All values are SI (m, kg, s, N, W) unless a field name says otherwise.  Every
default is the thesis value where the thesis gives one; the ``source`` of each
field is in its docstring ("T1" = thesis Table 1, "T2" = thesis Table 2,
"PD" = Paper D, "PE" = Paper E, "RD" = ``shared/reference/rail-data.md``).
Interpretations the thesis leaves open are listed in ``docs/model.md``.

The dataclasses are frozen; invalid values raise ``ValueError`` naming the
field.  ``dataclasses.replace(obj, field=value)`` makes a modified copy.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import InitVar, dataclass, field, fields, replace
from typing import Any

from .parameter_sets import PARAMETER_SETS, ParameterSet, parameter_set  # noqa: F401 (re-exported)
from .physics.integrators import REGISTRY, check_friction_events

GRAVITY = 9.81
"""Gravitational acceleration, m/s²."""


def _check_positive(obj: Any, *, allow_zero: tuple[str, ...] = (), allow_negative: tuple[str, ...] = ()) -> None:
    """Raise ``ValueError`` naming the first non-finite or out-of-range float field."""
    for f in fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        if not math.isfinite(v):
            raise ValueError(f"{type(obj).__name__}.{f.name} must be finite, got {v!r}")
        if f.name in allow_negative:
            continue
        if v < 0 or (v == 0 and f.name not in allow_zero):
            raise ValueError(f"{type(obj).__name__}.{f.name} must be "
                             f"{'non-negative' if f.name in allow_zero else 'positive'}, got {v!r}")


RAIL_FORCE_LEVER_FORMS: tuple[str, ...] = ("app_a", "app_b")
"""``LocomotiveParams.rail_force_lever_form``: Paper D App. A's lever L_bh or App. B's r_w + L_bh."""


@dataclass(frozen=True)
class LocomotiveParams:
    """Co-Co locomotive multibody parameters (thesis Table 1 / Paper D Table 1).

    Geometry follows the 2-D model of thesis Fig. 19: x forward, z up, pitch
    positive nose-up; bogie 1 and axle 1 lead.
    """

    total_mass: float = 134_000.0
    """Total locomotive mass, kg (T1: 134 t)."""
    bogie_mass: float = 12_121.0
    """Mass of each bogie frame, kg (T1)."""
    wheelset_mass: float = 2_850.0
    """Mass of each wheelset, kg (T1)."""
    body_pitch_inertia: float = 3_610_410.0
    """Car body pitch moment of inertia, kg·m² (T1)."""
    bogie_pitch_inertia: float = 37_007.0
    """Bogie pitch moment of inertia, kg·m² (T1)."""
    axle_inertia: float = 1_200.0
    """Equivalent rotational inertia of wheelset + drive referred to the axle,
    kg·m² (T1 "wheelset pitch moment of inertia"; J_eq of eq. 3.17)."""
    wheel_radius: float = 0.508
    """Wheel radius, m (T1: diameter 1.016 m)."""
    primary_stiffness: float = 89e6
    """Primary vertical spring per axle, N/m (T1 "primary suspension springs"; other readings: ``PARAMETER_SETS``)."""
    primary_damping: float = 10e3
    """Primary vertical damping per axle, N·s/m (T1; other readings: ``PARAMETER_SETS``)."""
    secondary_vertical_stiffness: float = 5.2e6
    """Secondary vertical spring per bogie, N/m (T1 "secondary suspension springs")."""
    secondary_vertical_damping: float = 2e4
    """Secondary vertical damping per bogie, N·s/m (T1)."""
    secondary_longitudinal_stiffness: float = 5.188e6
    """Body–bogie longitudinal stiffness per bogie, N/m: central pivot 5e6 +
    longitudinal shear 0.188e6 (T1); this sum reproduces Table 5 mode 3."""
    secondary_longitudinal_damping: float = 4.09e4
    """Body–bogie longitudinal damping per bogie, N·s/m.  Not in T1; from thesis Table 5 mode 3
    (out-of-phase bogie longitudinal, λ = −1.6874 ± 20.644i, seed line 697) on one bogie of mass
    m_b: c = 2 σ m_b = 2 · 1.6874 · 12 121 = 4.09e4 (k = m_b (ω² + σ²) = 5.2e6, T1's pivot + shear)."""
    contact_stiffness: float = 2.4e9
    """Wheel–rail vertical contact stiffness per axle, N/m (T1)."""
    contact_damping: float = 1e6
    """Wheel–rail vertical damping per axle, N·s/m (T1 "rail damping")."""
    bogie_centre_distance: float = 13.7
    """Horizontal distance between bogie centres, m (T1); L1 = half of it."""
    axle_spacing: float = 1.3
    """Horizontal distance between adjacent axles of a bogie, m (T1) = L2.  As printed it is consistent with
    T1's 3.7 m bogie length (2 × 1.3 + 1.016 = 3.62 m) but leaves 0.28 m between treads; six-axle freight
    trucks are ≈ 4.1 m between end axles (``PARAMETER_SETS["htc_truck"]``)."""
    body_pivot_drop: float = 0.3605
    """L_ch: vertical lever from the body centre of mass to the body–bogie
    longitudinal connection, m (T1 "vertical distance between body bottom and
    bogie top"; see docs/model.md)."""
    bogie_rail_drop: float = 0.127
    """L_bh: vertical lever of the rail force about the bogie centre of mass, m
    (T1 "vertical distance between bogie bottom and wheel top"; PD App. A)."""
    motor_reaction: float = 1.0
    """ρ ∈ [0, 1], the fraction of the motor reaction torque −T that pitches the bogie, -.  1 (default):
    the thesis states the motors are fixed on the bogie (§3.2.1, seed line 338; Papers B, D), and
    quasi-statically (T = F r_w) this gives PD App. B's bogie-pitch lever r_w + L_bh (lines 2207, 2213).
    0: no reaction on the bogie (the motor torque acts on the wheelset only; docs/model.md interpretation 6).
    ``True``/``False`` are read as 1/0."""
    rail_force_lever_form: str = "app_a"
    """How the rail force pitches the bogie (``RAIL_FORCE_LEVER_FORMS``): 'app_a' with lever L_bh (PD
    App. A's B_m, line 2171; with ρ = 1 the motor reaction adds r_w), 'app_b' with lever r_w + L_bh (PD
    App. B as printed, lines 2207, 2213), meant with ρ = 0 — App. B's lever already holds what ρ = 1 adds.
    App. A with ρ = 0 has about a quarter of App. B's weight transfer (docs/model.md interpretation 6)."""
    motor_reaction_on_bogie: InitVar[bool | None] = None
    """Deprecated (the boolean before issue 28): ``True``/``False`` set ``motor_reaction`` to 1/0."""

    def __post_init__(self, motor_reaction_on_bogie: bool | None = None) -> None:
        if motor_reaction_on_bogie is not None:
            warnings.warn("LocomotiveParams(motor_reaction_on_bogie=...) is deprecated; use motor_reaction=1.0 or 0.0",
                          DeprecationWarning, stacklevel=3)
            object.__setattr__(self, "motor_reaction", 1.0 if motor_reaction_on_bogie else 0.0)
        _check_positive(self, allow_zero=("primary_damping", "secondary_vertical_damping",
                                          "secondary_longitudinal_damping", "contact_damping",
                                          "body_pivot_drop", "bogie_rail_drop", "motor_reaction"))
        object.__setattr__(self, "motor_reaction", float(self.motor_reaction))
        if not 0.0 <= self.motor_reaction <= 1.0:
            raise ValueError(f"LocomotiveParams.motor_reaction must lie in [0, 1], got {self.motor_reaction!r}")
        if self.rail_force_lever_form not in RAIL_FORCE_LEVER_FORMS:
            raise ValueError(f"LocomotiveParams.rail_force_lever_form={self.rail_force_lever_form!r}; choose one of "
                             f"{RAIL_FORCE_LEVER_FORMS}")
        if self.body_mass <= 0:
            raise ValueError(f"LocomotiveParams.total_mass={self.total_mass!r} is not larger than "
                             f"2 bogies + 6 wheelsets ({2 * self.bogie_mass + 6 * self.wheelset_mass} kg)")

    @property
    def body_mass(self) -> float:
        """Car body mass, kg: total − 2 bogies − 6 wheelsets (92 658 kg by default)."""
        return self.total_mass - 2 * self.bogie_mass - 6 * self.wheelset_mass

    @property
    def rail_force_lever(self) -> float:
        """Lever of the rail force about the bogie centre of mass, m: L_bh ('app_a') or r_w + L_bh ('app_b')."""
        if self.rail_force_lever_form == "app_b":
            return self.bogie_rail_drop + self.wheel_radius
        return self.bogie_rail_drop

    @classmethod
    def preset(cls, name: str) -> "LocomotiveParams":
        """The named parameter set ``PARAMETER_SETS[name]``; unknown names raise ``ValueError`` listing them."""
        return replace(cls(), **parameter_set(name).overrides)

    @property
    def half_bogie_distance(self) -> float:
        """L1, m."""
        return 0.5 * self.bogie_centre_distance

    @property
    def weight(self) -> float:
        """Locomotive weight, N."""
        return self.total_mass * GRAVITY

    def axle_offsets(self) -> tuple[float, ...]:
        """Distance of each axle behind the leading axle, m."""
        s, d = self.axle_spacing, self.bogie_centre_distance
        return (0.0, s, 2 * s, d, d + s, d + 2 * s)


@dataclass(frozen=True)
class ContactCondition:
    """One rail condition: its Polach parameters (eq. 3.6–3.10) and every property code reads of it.

    A condition describes itself: the simulator, the wear model, the oracle and the tables read its
    fields, never look it up by ``name`` or ``mu0`` (adding a condition is one row of ``CONDITIONS``).
    """

    k_A: float
    """Reduction factor in the area of adhesion, -."""
    k_S: float
    """Reduction factor in the area of slip, -."""
    mu0: float
    """Friction coefficient at zero slip velocity, -."""
    A: float
    """Ratio μ∞/μ0, -."""
    B: float
    """Coefficient of exponential friction decrease, s/m (may be negative: oil)."""
    name: str = "custom"
    """Its id (info's ``condition``, the goldens' friction names); not a key to its properties."""
    lubricated: bool = False
    """A third-body layer (friction modifier, oil) on the rail: wear coefficients divided by
    ``WearParams.fm_ratio`` (Paper E §2.3; docs/model.md, "Oil wear")."""
    label: str = ""
    """Where the parameters come from, for tables and plots (``describe``)."""

    def __post_init__(self) -> None:
        _check_positive(self, allow_negative=("B",))
        if self.A > 1.5:
            raise ValueError(f"ContactCondition.A must be a ratio μ∞/μ0 ≤ 1.5, got {self.A!r}")
        if not isinstance(self.lubricated, bool):
            raise ValueError(f"ContactCondition.lubricated must be a bool, got {self.lubricated!r}")

    def as_tuple(self) -> tuple[float, float, float, float, float]:
        return (self.k_A, self.k_S, self.mu0, self.A, self.B)

    def wear_scale(self, wear: "WearParams") -> float:
        """Factor on the dry wear coefficients k0 under this condition, - (1/fm_ratio when lubricated)."""
        return 1.0 / wear.fm_ratio if self.lubricated else 1.0

    def describe(self) -> str:
        """``name`` with its label (tables, plots)."""
        return f"{self.name} ({self.label})" if self.label else self.name

    @classmethod
    def preset(cls, name: str) -> "ContactCondition":
        """A named condition; unknown names raise ``ValueError`` listing the valid ones."""
        if name.startswith("mu0="):
            return cls.from_mu0(float(name[4:]))
        try:
            return CONDITIONS[name]
        except KeyError:
            raise ValueError(f"unknown contact condition {name!r}; valid: {sorted(CONDITIONS)} "
                             "or 'mu0=<value>'") from None

    @classmethod
    def from_mu0(cls, mu0: float) -> "ContactCondition":
        """Continuous family through the two Polach-2005 sets (RD §2):
        A = 0.4, B = max(0.2, 1.6 μ0 − 0.28), k_A = max(0.3, 2.8 μ0 − 0.54),
        k_S = max(0.1, 1.2 μ0 − 0.26)."""
        if not (math.isfinite(mu0) and 0.005 <= mu0 <= 1.0):
            raise ValueError(f"mu0 must lie in [0.005, 1.0], got {mu0!r}")
        return cls(k_A=max(0.3, 2.8 * mu0 - 0.54), k_S=max(0.1, 1.2 * mu0 - 0.26), mu0=mu0,
                   A=0.4, B=max(0.2, 1.6 * mu0 - 0.28), name=f"mu0={mu0:g}",
                   label="μ0 family through Polach 2005's dry and wet sets (RD §2)")


CONDITIONS: dict[str, ContactCondition] = {
    # Polach 2005 Table 2, as printed in Paper C Table 2 / Paper D Table 3 / Paper E Table 1.
    "dry": ContactCondition(1.00, 0.40, 0.55, 0.40, 0.60, "dry", label="Polach 2005 Table 2"),
    "wet": ContactCondition(0.30, 0.10, 0.30, 0.40, 0.20, "wet", label="Polach 2005 Table 2"),
    # Thesis Table 2 (and Paper F Table 2).
    "dry_tian": ContactCondition(1.00, 0.30, 0.55, 0.40, 0.25, "dry_tian", label="thesis Table 2"),
    "wet_tian": ContactCondition(0.30, 0.75, 0.30, 0.40, 0.09, "wet_tian", label="thesis Table 2"),
    # Friction modifier, Paper E Table 1.
    "fm": ContactCondition(0.60, 0.20, 0.23, 0.50, 0.30, "fm", lubricated=True, label="Paper E Table 1"),
    # Oil, thesis §4.1.2 (fitted to 0–10 % creep).
    "oil": ContactCondition(1000.0, 0.025, 0.22, 0.505, -0.003, "oil", lubricated=True,
                            label="thesis §4.1.2, fitted to 0–10 % creep"),
}
"""The named rail conditions (``ContactCondition.preset``); a new one is a new row here."""

OIL_MONOTONE = ContactCondition(0.0162, 0.00857, 0.22, 0.505, -0.003, "oil", lubricated=True,
                                label="thesis §4.1.2's oil curve refitted within k_S ≤ k_A ≤ 1: monotone from zero creep")
"""The thesis' oil (``CONDITIONS['oil']``: k_A = 1000, a micro-slip spike F/Q = 0.070 at creep 1.9·10⁻⁶
falling to 0.0014 at 3.8·10⁻⁴) refitted to that curve on 0.5–10 % creep at 20 km/h, the range the
thesis fitted (seed l. 743–745), with Polach's constraint k_S ≤ k_A ≤ 1: within 0.00045 in F/Q
(1.5 %) there, rising monotonically from zero creep at 0.5–120 km/h (``python -m loco_env.tools.oil_fit``)."""

CONDITION_SETS: dict[str, dict[str, ContactCondition]] = {"thesis": CONDITIONS,
                                                          "monotone_oil": {**CONDITIONS, "oil": OIL_MONOTONE}}
"""A version's reading of the named conditions (``ModelParams.condition_set``): a friction map's presets
of ``CONDITIONS`` are replaced by the set's condition of the same id where the map is installed
(``LocoPhysics.set_friction``, ``track.FrictionMap.in_condition_set``); custom conditions stay."""


@dataclass(frozen=True)
class ContactParams:
    """Wheel–rail contact patch and material (thesis §3.2.2, RD §3–4)."""

    semi_axis_a: float = 8.6e-3
    """Contact semi-axis in the rolling direction at the reference load, m (§3.2.2)."""
    semi_axis_b: float = 4.4e-3
    """Lateral contact semi-axis at the reference load, m (§3.2.2)."""
    youngs_modulus: float = 210e9
    """Young's modulus of wheel and rail steel, Pa (RD §4)."""
    poisson_ratio: float = 0.3
    """Poisson's ratio, - (RD §4)."""
    hertz_scaling: bool = False
    """If True, a and b scale as (Q/Q_ref)^(1/3) with the instantaneous wheel load."""
    reference_wheel_load: float = LocomotiveParams.total_mass * GRAVITY / 12
    """Wheel load at which a and b hold, N (static wheel load of the default locomotive, T1 134 t)."""
    min_speed: float = 0.1
    """v_min in s = (ωr − V)/max(|V|, v_min), m/s (see docs/model.md)."""

    def __post_init__(self) -> None:
        _check_positive(self)
        if not self.poisson_ratio < 0.5:
            raise ValueError(f"ContactParams.poisson_ratio must be < 0.5, got {self.poisson_ratio!r}")

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + ν)), Pa."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def nominal_area_mm2(self) -> float:
        """Contact-patch area π a b at the reference load, mm² (the A of P/A, §3.2.2)."""
        return math.pi * self.semi_axis_a * self.semi_axis_b * 1e6


NOTCH_POWER_FRACTIONS: tuple[float, ...] = (0.0, 0.033, 0.096, 0.200, 0.324, 0.488, 0.641, 0.830, 1.000)
"""Fraction of rated power per notch 0–8 (GE B36-7 table, RD §5)."""


DRIVE_KINDS: tuple[str, ...] = ("envelope", "induction", "induction_dtc", "dc")
"""Traction drive models (``DriveParams.kind``; docs/model.md §8):
'envelope' the thesis' simplified drive (the torque follows the notch command, eq. 3.17), 'induction'
six induction motors under an averaged DTC loop (stator-flux amplitude and angle control with space-vector
modulation, Paper F ref. [17]), 'induction_dtc' the same motors under switching-level DTC (hysteresis
comparators, optimum switching table Fig. 22, two-level inverter), 'dc' six separately excited DC motors
with armature and field choppers."""


@dataclass(frozen=True)
class InductionMotorParams:
    """One traction induction motor, its inverter and its DTC loop (eq. 3.13–3.15).

    The thesis does not print the motor (Paper F cites Kumsuwan et al. [17], whose parameters were not
    found).  Sized here for the GT46C-ACe class (six motors, 3.2 MW at the rail at notch 8, 600 kN
    starting effort, gear and wheel of ``DriveParams`` / ``LocomotiveParams``): rated flux at the
    voltage limit at 40 km/h, then field weakening to the top speed with ≥ 1.4× torque margin;
    leakage-to-magnetising ratio of the 2250-hp machine of Krause et al., *Analysis of Electric
    Machinery* (Xls/Xm = 0.017); resistances for ≈ 96 % efficiency at the continuous rating
    (docs/model.md §8; the sizing table is in docs/drives.md, from ``python -m loco_env.tools.drive_report``).
    Values are per motor, peak (amplitude-invariant) space-vector quantities."""

    pole_pairs: int = 2
    """p, pole pairs (4-pole machine, assumed)."""
    stator_resistance: float = 0.03
    """R_s, Ω (assumed, ≈ 96 % efficiency)."""
    rotor_resistance: float = 0.025
    """R_r, referred to the stator, Ω (assumed)."""
    stator_leakage: float = 1.6e-3
    """L_ls, H (sized: pull-out torque ≈ 2.1× the starting torque at rated flux)."""
    rotor_leakage: float = 1.6e-3
    """L_lr, H (= L_ls, assumed)."""
    magnetising_inductance: float = 95e-3
    """L_m, H (L_ls / L_m of Krause's 2250-hp machine)."""
    dc_link_voltage: float = 2800.0
    """V_dc of the voltage-source inverter, V (assumed; diesel-electric AC locomotives run 2.6–3 kV links)."""
    voltage_margin: float = 0.95
    """Fraction of the linear-modulation limit V_dc/√3 the flux reference leaves to the controller, -."""
    base_speed: float = 40.0 / 3.6
    """Train speed at which rated flux meets the voltage limit (field weakening above), m/s (sized)."""
    current_limit: float = 800.0
    """Inverter peak phase-current limit, A (≈ 1.5× the starting current, assumed)."""
    torque_gain: float = 2.0e-6
    """K_p of the torque loop: load-angle increment per N·m of torque error, rad/(N·m) (tuned, averaged DTC)."""
    torque_integral_time: float = 0.002
    """T_i of the torque loop's PI, s (tuned)."""
    flux_band: float = 0.02
    """Switching DTC: width of the flux hysteresis band, fraction of the flux reference (assumed)."""
    torque_band: float = 0.02
    """Switching DTC: width of the torque hysteresis band, fraction of the starting torque (assumed)."""
    switching_sample: float = 25e-6
    """Switching DTC: sampling period of the comparators and of the electrical integration, s (40 kHz)."""
    averaged_substeps: int = 4
    """Averaged DTC: electrical substeps per mechanical substep (trapezoidal), -."""

    def __post_init__(self) -> None:
        _check_positive(self)
        if not 0 < self.voltage_margin <= 1:
            raise ValueError(f"InductionMotorParams.voltage_margin must lie in (0, 1], got {self.voltage_margin!r}")
        for name in ("pole_pairs", "averaged_substeps"):
            if not isinstance(getattr(self, name), int):
                raise ValueError(f"InductionMotorParams.{name} must be an integer, got {getattr(self, name)!r}")

    @property
    def stator_inductance(self) -> float:
        """L_s = L_ls + L_m, H."""
        return self.stator_leakage + self.magnetising_inductance

    @property
    def rotor_inductance(self) -> float:
        """L_r = L_lr + L_m, H."""
        return self.rotor_leakage + self.magnetising_inductance


@dataclass(frozen=True)
class DCMotorParams:
    """One separately excited DC traction motor with armature and field choppers (Paper A's DC
    locomotive; the paper models only the notch look-up, so the machine is sized here for the same
    envelope as the AC drive: docs/model.md §8).  E = K_m I_f ω, T = K_m I_f I_a."""

    armature_resistance: float = 0.025
    """R_a (armature, interpoles, compensating winding), Ω (≈ 96 % efficiency at the corner, assumed)."""
    armature_inductance: float = 2e-3
    """L_a, H (armature time constant 80 ms, assumed)."""
    field_resistance: float = 2.0
    """R_f, Ω (assumed)."""
    field_inductance: float = 1.0
    """L_f, H (field time constant 0.5 s, assumed)."""
    field_constant: float = 0.1067
    """K_m, back-EMF per field ampere and rad/s, V·s/A (sized: 1 235 V at 40 km/h at rated field)."""
    rated_field_current: float = 100.0
    """I_f at full field, A (assumed)."""
    min_field_fraction: float = 0.3
    """Deepest field weakening I_f / I_f,rated, - (field weakening 3.3:1 to the top speed)."""
    armature_voltage: float = 1300.0
    """Armature chopper supply (DC link), V (assumed)."""
    field_voltage: float = 400.0
    """Field chopper supply, V (2× forcing of the rated 200 V, assumed)."""
    base_speed: float = 40.0 / 3.6
    """Train speed above which the field is weakened ∝ 1/ω, m/s (sized)."""
    current_limit: float = 1100.0
    """Armature current limit, A (≈ 1.2× the starting current, assumed)."""
    commutation_limit: float = 2.0e5
    """Commutation limit on |I_a| · |ω_motor|, A·rad/s (reactance voltage ∝ I n; ≈ 1.25× the envelope's
    need at the top speed, assumed)."""
    current_bandwidth: float = 200.0
    """Armature current loop bandwidth, rad/s (PI: K_p = L_a ω_c, K_i = R_a ω_c, tuned)."""
    field_bandwidth: float = 20.0
    """Field current loop bandwidth, rad/s (tuned)."""
    substeps: int = 2
    """Electrical substeps per mechanical substep (trapezoidal), -."""

    def __post_init__(self) -> None:
        _check_positive(self)
        if not 0 < self.min_field_fraction <= 1:
            raise ValueError(f"DCMotorParams.min_field_fraction must lie in (0, 1], got {self.min_field_fraction!r}")
        if not isinstance(self.substeps, int):
            raise ValueError(f"DCMotorParams.substeps must be an integer, got {self.substeps!r}")


@dataclass(frozen=True)
class DriveParams:
    """Traction drive: notch envelopes, the simplified AC drive (eq. 3.16–3.17) and the detailed
    drives (``kind``, ``DRIVE_KINDS``), which track the envelope torque as their torque reference."""

    kind: str = "envelope"
    """Drive model, one of ``DRIVE_KINDS`` ('envelope' = the thesis' simplified drive)."""
    induction: InductionMotorParams = field(default_factory=InductionMotorParams)
    """Motor, inverter and DTC loop of the 'induction' and 'induction_dtc' kinds."""
    dc: DCMotorParams = field(default_factory=DCMotorParams)
    """Motor and choppers of the 'dc' kind."""

    gear_ratio: float = 17.0 / 90.0
    """R_g, axle-to-rotor gear ratio (T1: 17/90)."""
    starting_tractive_effort: float = 600e3
    """Locomotive starting tractive effort at notch 8, N (GT46C-ACe, RD §5)."""
    rated_power: float = 3.2e6
    """Power at the rail at notch 8, W (4300 hp traction, RD §5)."""
    max_speed: float = 128.0 / 3.6
    """Speed above which traction fades to zero, m/s (thesis §4.2.3 "about 128 km/h")."""
    fade_width: float = 3.0 / 3.6
    """Width of the linear fade of the envelope below ``max_speed``, m/s."""
    brake_effort: float = 270e3
    """Maximum dynamic-braking effort at notch −8, N (GT46MAC, RD §5; GT46C-ACe not found)."""
    brake_power: float = 3.2e6
    """Dynamic-braking power limit at notch −8, W (assumed equal to the traction power)."""
    brake_ramp_speed: float = 10.0 / 3.6
    """Below this speed the braking effort falls linearly to zero, m/s (thesis Fig. 38)."""
    torque_time_constant: float = 0.0
    """First-order torque response time constant, s (0 = the thesis' simplified drive)."""
    envelope_min_speed: float = 0.5
    """Speed floor in the constant-power formula P/v, m/s (keeps P/v finite)."""

    def __post_init__(self) -> None:
        if self.kind not in DRIVE_KINDS:
            raise ValueError(f"DriveParams.kind={self.kind!r} is not a drive; choose one of {DRIVE_KINDS}")
        _check_positive(self, allow_zero=("torque_time_constant",))
        if self.kind != "envelope" and self.torque_time_constant > 0:
            raise ValueError(f"DriveParams.torque_time_constant={self.torque_time_constant!r} applies to the "
                             f"'envelope' drive only; the {self.kind!r} drive has its own dynamics")
        if self.fade_width >= self.max_speed:
            raise ValueError(f"DriveParams.fade_width={self.fade_width!r} must be below max_speed")


@dataclass(frozen=True)
class TrainParams:
    """Trailing load hauled by the locomotive (T1: 50 wagons × 90 t)."""

    wagon_mass: float = 90_000.0
    """Mass of one wagon, kg (T1)."""
    n_wagons: int = 50
    """Number of wagons (T1)."""
    coupler: str = "rigid"
    """'rigid' (train mass moves with the car body, thesis) or 'spring' (spring–damper)."""
    coupler_stiffness: float = 20e6
    """Equivalent coupler stiffness for coupler='spring', N/m (assumed)."""
    coupler_damping: float = 0.5e6
    """Equivalent coupler damping for coupler='spring', N·s/m (assumed)."""
    coupler_drop: float = 0.0
    """Vertical lever of the coupler below the body centre of mass, m (spring coupler only; 0 = thesis)."""
    resistance: str = "none"
    """'none' (thesis §4.2.3: no train resistance) or 'davis' (modified Davis, RD §5)."""
    grade: float = 0.0
    """Track grade, rise over run (positive uphill), -."""

    def __post_init__(self) -> None:
        _check_positive(self, allow_zero=("n_wagons", "coupler_damping", "coupler_drop"), allow_negative=("grade",))
        if self.coupler not in ("rigid", "spring"):
            raise ValueError(f"TrainParams.coupler must be 'rigid' or 'spring', got {self.coupler!r}")
        if self.resistance not in ("none", "davis"):
            raise ValueError(f"TrainParams.resistance must be 'none' or 'davis', got {self.resistance!r}")
        if abs(self.grade) > 0.1:
            raise ValueError(f"TrainParams.grade must lie in [-0.1, 0.1], got {self.grade!r}")

    @property
    def mass(self) -> float:
        """Trailing mass, kg."""
        return self.wagon_mass * self.n_wagons


@dataclass(frozen=True)
class WearParams:
    """Wear model (thesis §3.4, Paper E eq. 1–3, RD §6); the k0 values are a
    calibration (see docs/model.md): Vuong's per-regime k0 were not found."""

    type3_power_density: float = 34.0
    """Type II/III boundary of the frictional power density, W/mm² (§3.4; 35.7 in PE)."""
    k0_mild: float = 0.25e-9
    """Dry wear coefficient below the Type III boundary, kg/J (= 0.25 µg/J, the
    Lewis–Olofsson regime-I slope, RD §6)."""
    k0_severe: float = 1.19e-9
    """Dry wear coefficient of the power above the boundary, kg/J (= 1.19 µg/J,
    the Lewis–Olofsson regime-III slope, RD §6)."""
    fm_ratio: float = 4.7
    """k0(dry) / k0(friction modifier) (PE §2.3)."""
    index_mild_limit: float = 10.4
    """Lewis–Olofsson regime I/II boundary of Tγ/A, N/mm² (RD §6)."""
    index_severe_limit: float = 77.2
    """Lewis–Olofsson regime II/III boundary of Tγ/A, N/mm² (RD §6)."""
    grinding_exponent: float = 0.5
    """e in "optimum grinding interval ∝ (wear growth rate)^−e", - (Ch. VI: its text says inversely
    proportional, e = 1, but its 2.36× / 2.77× from mass-loss rates of 18 % / 13 % are e = 0.5;
    docs/model.md interpretation 38)."""

    def __post_init__(self) -> None:
        _check_positive(self)


DEFAULT_CONTROL_PERIOD = 0.01
"""Default control period of the env and the physics layer, s (docs/model.md, interpretation list)."""
THESIS_CONTROL_PERIOD = 1e-3
"""The period at which the thesis ran its controllers and its 1/6 single-axle model (its Simulink
models sample at 1 ms; §4.1.3), s: the ``--thesis-timing`` runs and the thesis-claim tests."""


INTEGRATORS = tuple(row.name for row in REGISTRY)
"""The kernel's integrators (docs/model.md §6), from their one home ``physics.integrators.REGISTRY``."""
DEFAULT_SUBSTEP = {row.name: row.default_substep for row in REGISTRY}
"""Each integrator's default substep, s (the registry's ``Integrator.default_substep``; docs/model.md §6,
``python -m loco_env.tools.order``)."""


@dataclass(frozen=True)
class ModelParams:
    """Everything the simulator needs, grouped."""

    loco: LocomotiveParams = field(default_factory=LocomotiveParams)
    contact: ContactParams = field(default_factory=ContactParams)
    drive: DriveParams = field(default_factory=DriveParams)
    train: TrainParams = field(default_factory=TrainParams)
    wear: WearParams = field(default_factory=WearParams)
    substep: float = DEFAULT_SUBSTEP["implicit_euler"]
    """Internal integration step, s (see docs/model.md for the error study)."""
    integrator: str = "implicit_euler"
    """Slip stage of the split step (``INTEGRATORS``)."""
    friction_events: str = "per_impulse"
    """Where in time a change of rail acts (``FRICTION_EVENTS``): 'per_impulse' (v0–v3) or 'located'
    (v4: split at the crossing; a TR-BDF2 slip stage only)."""
    condition_set: str = "thesis"
    """The named rail conditions a friction map's presets mean (``CONDITION_SETS``): 'thesis' (v0–v3)
    or 'monotone_oil' (v4: ``OIL_MONOTONE``)."""

    def __post_init__(self) -> None:
        check_friction_events(self.integrator, self.friction_events)  # ValueErrors naming the valid names
        if not isinstance(self.condition_set, str) or self.condition_set not in CONDITION_SETS:
            raise ValueError(f"condition_set must be one of {sorted(CONDITION_SETS)}, got {self.condition_set!r}")
        if not (math.isfinite(self.substep) and 1e-5 <= self.substep <= 5e-3):
            raise ValueError(f"ModelParams.substep must lie in [1e-5, 5e-3] s, got {self.substep!r}")

    @classmethod
    def preset(cls, name: str) -> "ModelParams":
        """Default parameters with the locomotive of parameter set ``name`` (``PARAMETER_SETS``)."""
        return cls(loco=LocomotiveParams.preset(name))

    def with_drive(self, kind: str) -> "ModelParams":
        """A copy with ``drive.kind = kind`` (one of ``DRIVE_KINDS``; ``ValueError`` otherwise)."""
        return replace(self, drive=replace(self.drive, kind=kind))

    def motor_speed(self, v: float) -> float:
        """Motor shaft speed of a rolling wheelset at train speed v (m/s): v / r_w / R_g, rad/s."""
        return v / self.loco.wheel_radius / self.drive.gear_ratio
