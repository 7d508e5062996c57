"""PI creep-threshold controllers (thesis §3.3.1, §3.4 eq. 3.27–3.28; Papers A, D, E, F).

Gains are in N·m of axle-torque compensation per unit creep (creep loop) and per W/mm²
(wear loop), as the thesis prints them (docs/model.md: the thesis does not say whether
T_comp is at the axle or the rotor; we apply it at the axle).
"""
from __future__ import annotations

import numpy as np

from .base import Controller, ThresholdPI

CREEP_THRESHOLD = 0.04   # §3.4: 4 %
P_CREEP = 1.5e7          # §3.4, eq. 3.27, N·m per unit creep
I_CREEP = 2e5            # §3.4, eq. 3.27, N·m per unit creep·s
P_WEAR = 1.25e7          # §3.4, eq. 3.28 (printed without units; see docs/model.md)
I_WEAR = 8e3             # §3.4, eq. 3.28
BOGIE_TARGET_OFFSET = 0.005  # Paper F §2.5: target = threshold − 0.5 %
BOGIE_FILTER_TAU = 0.002     # s, output low-pass "within the limitation of the motor" (Paper F §2.5; τ ours, 80 Hz)


class PICreep(Controller):
    """``pi_creep``: one PI per axle, e = threshold − creep, compensation only while e < 0."""

    name = "pi_creep"

    def __init__(self, env, threshold: float = CREEP_THRESHOLD, kp: float = P_CREEP, ki: float = I_CREEP) -> None:
        super().__init__(env)
        if not (0 < threshold < 1 and kp >= 0 and ki >= 0):
            raise ValueError(f"pi_creep: need 0 < threshold < 1 and gains >= 0, got {threshold}, {kp}, {ki}")
        self.threshold = threshold
        self.pi = ThresholdPI(kp, ki, self.ctx.dt)

    def _allocate(self, b):
        self.pi.allocate((b, 6))

    def _reset(self, mask):
        self.pi.reset(mask)

    def _control(self, x):
        return self.pi(self.threshold - x["creep"])


class PICreepBogie(PICreep):
    """``pi_creep_bogie`` (Paper F §2.5, Paper A §2): one PI per bogie on the largest creep of
    its three axles, reducing all three.  It engages when that creep exceeds the threshold and
    then regulates it to the target threshold − 0.5 %: e = target − creep, u = min(0, kp e + ki ∫e),
    until u would turn positive (the reduction is used up), when it goes idle and its integral
    restarts.  Its output passes a first-order low-pass (time constant ``filter_tau``, s) that keeps
    the torque excitation within the motor's bandwidth."""

    name = "pi_creep_bogie"

    def __init__(self, env, threshold: float = CREEP_THRESHOLD, kp: float = P_CREEP, ki: float = I_CREEP,
                 target_offset: float = BOGIE_TARGET_OFFSET, filter_tau: float = BOGIE_FILTER_TAU) -> None:
        super().__init__(env, threshold, kp, ki)
        if not (0 <= target_offset < threshold and filter_tau >= 0):
            raise ValueError(f"pi_creep_bogie: need 0 <= target_offset < threshold and filter_tau >= 0, got "
                             f"{target_offset}, {filter_tau}")
        self.target = threshold - target_offset
        self.alpha = 1.0 - np.exp(-self.ctx.dt / filter_tau) if filter_tau > 0 else 1.0  # exact first-order step
        self.engaged = np.zeros((0, 6), bool)
        self.output = np.zeros((0, 6))

    # the PI's gains and integral live in PICreep's ThresholdPI (``self.pi``); its own
    # engage/idle logic replaces ThresholdPI's "active while e < 0"
    def _allocate(self, b):
        super()._allocate(b)
        self.engaged = np.zeros((b, 6), bool)
        self.output = np.zeros((b, 6))

    def _reset(self, mask):
        super()._reset(mask)
        self.engaged[mask] = False
        self.output[mask] = 0.0

    def _control(self, x):
        s = x["creep"]
        worst = np.repeat(np.stack([s[:, :3].max(axis=1), s[:, 3:].max(axis=1)], axis=1), 3, axis=1)
        self.engaged |= worst > self.threshold
        e = self.target - worst
        pi = self.pi
        pi.integral = np.where(self.engaged, pi.integral + e * pi.dt, 0.0)
        u = pi.kp * e + pi.ki * pi.integral
        self.engaged &= u < 0  # the reduction is used up: idle, integral restarts at the next engagement
        pi.integral[~self.engaged] = 0.0
        self.output += self.alpha * (np.where(self.engaged, u, 0.0) - self.output)
        return self.output


class WearPI(Controller):
    """``wear_pi``: creep PI as ``pi_creep`` plus a PI on the estimated frictional power
    density, e_w = threshold − P/A; the smaller (more negative) compensation wins (eq. 3.28)."""

    name = "wear_pi"

    def __init__(self, env, threshold: float = CREEP_THRESHOLD, kp: float = P_CREEP, ki: float = I_CREEP,
                 wear_threshold: float | None = None, kp_wear: float = P_WEAR, ki_wear: float = I_WEAR) -> None:
        super().__init__(env)
        if wear_threshold is None:  # the env's Type II/III boundary (WearParams.type3_power_density, §3.4)
            wear_threshold = self.ctx.params.wear.type3_power_density
        if not (wear_threshold > 0 and kp_wear >= 0 and ki_wear >= 0):
            raise ValueError(f"wear_pi: need wear_threshold > 0 and gains >= 0, got {wear_threshold}, "
                             f"{kp_wear}, {ki_wear}")
        self.threshold, self.wear_threshold = threshold, wear_threshold
        self.creep_pi = ThresholdPI(kp, ki, self.ctx.dt)
        # the wear loop's error is in W/mm²; the gains act on it relative to the threshold
        self.wear_pi = ThresholdPI(kp_wear, ki_wear, self.ctx.dt)

    def _allocate(self, b):
        self.creep_pi.allocate((b, 6))
        self.wear_pi.allocate((b, 6))

    def _reset(self, mask):
        self.creep_pi.reset(mask)
        self.wear_pi.reset(mask)

    def _control(self, x):
        creep = self.creep_pi(self.threshold - x["creep"])
        wear = self.wear_pi((self.wear_threshold - x["power_density"]) / self.wear_threshold)
        return np.minimum(creep, wear)
