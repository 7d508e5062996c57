"""PI creep-threshold controllers (thesis §3.3.1, §3.4 eq. 3.27–3.28; Papers A, D, E, F).

Two gain sets (``gains=``):

* ``"designed"`` (default): the thesis' structure — threshold, error signals, the smaller
  compensation wins — with gains derived for the env's control period from the creep-loop
  model (``baselines/design.py``: pole placement on the sampled wheel dynamics, scheduled
  on the measured speed), a measurement low-pass on the regulated signal, engagement on the
  raw measurement (no filter lag in the slip detection), and a threshold PI with anti-windup
  that holds its reduction until it is used up (``EngagedPI``).
* ``"thesis"``: the printed continuous-time gains P_CREEP, I_CREEP (P_WEAR, I_WEAR), active
  only while the error is negative (eq. 3.27 as printed, ``ThresholdPI``), raw measurements:
  what the thesis simulated at 1 ms; at 10 ms the loop gain is ≈ 22 per period at 10 km/h
  and it chatters.

Gains are in N·m of axle-torque compensation per unit creep (creep loop) and per unit
relative P/A error (wear loop) (docs/model.md: the thesis does not say whether T_comp is at
the axle or the rotor; we apply it at the axle).
"""
from __future__ import annotations

import numpy as np

from .base import Controller, EngagedPI, LowPass, ThresholdPI, axle_speed, check_gains, envelope_torque
from .design import CREEP_LOOP_TAU, FILTER_FRACTION, creep_pi_gains, loop_tau, pi_gains, wear_plant_gain

CREEP_THRESHOLD = 0.04   # §3.4: 4 %
P_CREEP = 1.5e7          # §3.4, eq. 3.27, N·m per unit creep
I_CREEP = 2e5            # §3.4, eq. 3.27, N·m per unit creep·s
P_WEAR = 1.25e7          # §3.4, eq. 3.28 (printed without units; see docs/model.md)
I_WEAR = 8e3             # §3.4, eq. 3.28
BOGIE_TARGET_OFFSET = 0.005  # Paper F §2.5: target = threshold − 0.5 %
BOGIE_FILTER_TAU = 0.002     # s, output low-pass "within the limitation of the motor" (Paper F §2.5; τ ours, 80 Hz)
WEAR_LOOP_TAU = 0.1          # s, designed wear loop (slower than the creep loop and the 20 ms observer; ours)
# wear_pi_retuned: both thresholds × this (2.75 %, 23.4 W/mm²), the best of a scan over 0.5–1 on the
# evaluation seeds (docs/training.md, "The thresholds"); the thesis' values are not reward-optimal here
RETUNED_THRESHOLD_SCALE = 0.6875


def per_bogie(a: np.ndarray, reduce) -> np.ndarray:
    """(B, 6) -> (B, 6): ``reduce`` (np.max, np.min) over each bogie's three axles, repeated to them."""
    return np.repeat(reduce(a.reshape(-1, 2, 3), axis=2), 3, axis=1)


class _CreepLoop(Controller):
    """Shared set-up: threshold, gain set, the designed loop's filter and PI."""

    def __init__(self, env, threshold: float, kp: float | None, ki: float | None, gains: str, tau: float,
                 filter_fraction: float) -> None:
        super().__init__(env)
        self.gains = check_gains(self.name, gains)
        thesis = gains == "thesis"
        if not thesis and (kp is not None or ki is not None):
            raise ValueError(f"{self.name}: kp/ki set the thesis gains (gains='thesis'); the designed gains "
                             f"follow from tau (closed-loop time constant, s)")
        kp, ki = (P_CREEP if kp is None else kp), (I_CREEP if ki is None else ki)
        if not (0 < threshold < 1 and kp >= 0 and ki >= 0 and tau > 0 and filter_fraction >= 0):
            raise ValueError(f"{self.name}: need 0 < threshold < 1, gains >= 0, tau > 0 and filter_fraction >= 0, "
                             f"got threshold={threshold}, kp={kp}, ki={ki}, tau={tau}, "
                             f"filter_fraction={filter_fraction}")
        self.filter_fraction = filter_fraction
        self.threshold, self.tau = threshold, loop_tau(tau, self.ctx.control_period)
        self.pi = ThresholdPI(kp, ki, self.ctx.control_period) if thesis else EngagedPI(self.ctx.control_period)
        self.filter = LowPass(0.0 if thesis else filter_fraction * self.tau, self.ctx.control_period)

    def _allocate(self, b):
        self.pi.allocate((b, 6))
        self.filter.allocate((b, 6))

    def _reset(self, mask):
        self.pi.reset(mask)
        self.filter.reset(mask)

    def excess(self, x):
        """Observer estimate of the cut that balances the wheel, r F̂ − T_env (eq. 3.24: F̂ = μ̂ Q), N·m."""
        c = self.ctx
        return x["adhesion"] * c.static_load * c.wheel_radius - envelope_torque(c, x)

    def creep_gains(self, x):
        """Designed (kp, ki) per copy and axle at the measured speed."""
        c = self.ctx
        return creep_pi_gains(axle_speed(x), c.control_period, c.wheel_radius, c.inertia, c.static_load, self.tau)


class PICreep(_CreepLoop):
    """``pi_creep``: one PI per axle, e = threshold − creep, compensation only after the creep
    has crossed the threshold (eq. 3.27)."""

    name = "pi_creep"

    def __init__(self, env, threshold: float = CREEP_THRESHOLD, kp: float | None = None, ki: float | None = None,
                 gains: str = "designed", tau: float = CREEP_LOOP_TAU,
                 filter_fraction: float = FILTER_FRACTION) -> None:
        super().__init__(env, threshold, kp, ki, gains, tau, filter_fraction)

    def _control(self, x):
        e = self.threshold - self.filter(x["creep"])
        if self.gains == "thesis":
            return self.pi(e)
        kp, ki = self.creep_gains(x)
        return self.pi(e, kp, ki, x["creep"] > self.threshold, -envelope_torque(self.ctx, x), self.excess(x))


class PICreepBogie(_CreepLoop):
    """``pi_creep_bogie`` (Paper F §2.5, Paper A §2): one PI per bogie on the largest creep of
    its three axles, reducing all three.  It engages when that creep exceeds the threshold and
    then regulates it to the target threshold − 0.5 %: e = target − creep, u = min(0, kp e + ki ∫e),
    until u would turn positive (the reduction is used up), when it goes idle and its integral
    restarts.  Its output passes a first-order low-pass (time constant ``filter_tau``, s) that keeps
    the torque excitation within the motor's bandwidth.  Designed gains: as ``pi_creep`` (the worst
    axle's creep answers its own torque cut), with the design's anti-windup."""

    name = "pi_creep_bogie"

    def __init__(self, env, threshold: float = CREEP_THRESHOLD, kp: float | None = None, ki: float | None = None,
                 target_offset: float = BOGIE_TARGET_OFFSET, filter_tau: float = BOGIE_FILTER_TAU,
                 gains: str = "designed", tau: float = CREEP_LOOP_TAU,
                 filter_fraction: float = FILTER_FRACTION) -> None:
        super().__init__(env, threshold, kp, ki, gains, tau, filter_fraction)
        if not (0 <= target_offset < threshold and filter_tau >= 0):
            raise ValueError(f"pi_creep_bogie: need 0 <= target_offset < threshold and filter_tau >= 0, got "
                             f"target_offset={target_offset}, filter_tau={filter_tau}")
        self.target = threshold - target_offset
        self.output_filter = LowPass(filter_tau, self.ctx.control_period, initial=0.0)
        self.engaged = np.zeros((0, 6), bool)

    def _allocate(self, b):
        super()._allocate(b)
        self.output_filter.allocate((b, 6))
        self.engaged = np.zeros((b, 6), bool)

    def _reset(self, mask):
        super()._reset(mask)
        self.output_filter.reset(mask)
        self.engaged[mask] = False

    def _control(self, x):
        worst = per_bogie(self.filter(x["creep"]), np.max)
        e = self.target - worst
        if self.gains == "designed":
            kp, ki = self.creep_gains(x)
            engage = per_bogie(x["creep"], np.max) > self.threshold
            u = self.pi(e, kp, ki, engage, -envelope_torque(self.ctx, x), per_bogie(self.excess(x), np.min))
        else:  # the printed gains, engage/idle logic on ThresholdPI's gains and integral
            self.engaged |= worst > self.threshold
            pi = self.pi
            pi.integral = np.where(self.engaged, pi.integral + e * pi.dt, 0.0)
            u = pi.kp * e + pi.ki * pi.integral
            self.engaged &= u < 0  # the reduction is used up: idle, integral restarts at the next engagement
            pi.integral[~self.engaged] = 0.0
            u = np.where(self.engaged, u, 0.0)
        return self.output_filter(u)


class WearPI(_CreepLoop):
    """``wear_pi``: creep PI as ``pi_creep`` plus a PI on the estimated frictional power
    density, e_w = (threshold − P/A)/threshold; the smaller (more negative) compensation wins
    (eq. 3.28).  Designed wear loop: the P/A plant is an integrator of the axle torque
    (``design.wear_plant_gain``), poles at exp(−dt/``wear_tau``)."""

    name = "wear_pi"

    def __init__(self, env, threshold: float = CREEP_THRESHOLD, kp: float | None = None, ki: float | None = None,
                 wear_threshold: float | None = None, kp_wear: float | None = None, ki_wear: float | None = None,
                 gains: str = "designed", tau: float = CREEP_LOOP_TAU, filter_fraction: float = FILTER_FRACTION,
                 wear_tau: float = WEAR_LOOP_TAU, threshold_scale: float = 1.0) -> None:
        # threshold_scale multiplies both thresholds (the wear_pi_retuned variant, baselines/__init__.py)
        if not (np.isfinite(threshold_scale) and threshold_scale > 0):
            raise ValueError(f"wear_pi: threshold_scale must be > 0, got {threshold_scale!r}")
        super().__init__(env, threshold * threshold_scale, kp, ki, gains, tau, filter_fraction)
        if gains == "designed" and (kp_wear is not None or ki_wear is not None):
            raise ValueError("wear_pi: kp_wear/ki_wear set the thesis gains (gains='thesis'); the designed "
                             "wear loop follows from wear_tau (s)")
        kp_wear, ki_wear = (P_WEAR if kp_wear is None else kp_wear), (I_WEAR if ki_wear is None else ki_wear)
        if wear_threshold is None:  # the env's Type II/III boundary (WearParams.type3_power_density, §3.4)
            wear_threshold = self.ctx.params.wear.type3_power_density
        wear_threshold = wear_threshold * threshold_scale
        if not (wear_threshold > 0 and kp_wear >= 0 and ki_wear >= 0 and wear_tau > 0):
            raise ValueError(f"wear_pi: need wear_threshold > 0, gains >= 0 and wear_tau > 0, got wear_threshold="
                             f"{wear_threshold}, kp_wear={kp_wear}, ki_wear={ki_wear}, wear_tau={wear_tau}")
        self.wear_threshold, self.wear_tau = wear_threshold, loop_tau(wear_tau, self.ctx.control_period)
        thesis = gains == "thesis"
        # the wear loop's error is in W/mm²; the gains act on it relative to the threshold
        self.wear_pi = ThresholdPI(kp_wear, ki_wear, self.ctx.control_period) if thesis else EngagedPI(self.ctx.control_period)
        self.wear_filter = LowPass(0.0 if thesis else filter_fraction * self.wear_tau, self.ctx.control_period)

    def _allocate(self, b):
        super()._allocate(b)
        self.wear_pi.allocate((b, 6))
        self.wear_filter.allocate((b, 6))

    def _reset(self, mask):
        super()._reset(mask)
        self.wear_pi.reset(mask)
        self.wear_filter.reset(mask)

    def _control(self, x):
        e = self.threshold - self.filter(x["creep"])
        e_w = (self.wear_threshold - self.wear_filter(x["power_density"])) / self.wear_threshold
        if self.gains == "thesis":
            return np.minimum(self.pi(e), self.wear_pi(e_w))
        c = self.ctx
        floor = -envelope_torque(c, x)
        kp, ki = self.creep_gains(x)
        gamma = wear_plant_gain(x["adhesion"], c.control_period, c.wheel_radius, c.inertia, c.static_load, c.contact_area,
                                self.wear_threshold)
        kp_w, ki_w = pi_gains(1.0, gamma, c.control_period, self.wear_tau)
        return np.minimum(self.pi(e, kp, ki, x["creep"] > self.threshold, floor, self.excess(x)),
                          self.wear_pi(e_w, kp_w, ki_w, e_w < 0, floor))
