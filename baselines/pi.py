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
    """``pi_creep_bogie``: the largest creep of each bogie's three axles drives one PI that
    reduces all three (Paper A §2, Paper F §2.5)."""

    name = "pi_creep_bogie"

    def _control(self, x):
        s = x["creep"]
        worst = np.concatenate([np.repeat(s[:, :3].max(axis=1, keepdims=True), 3, axis=1),
                                np.repeat(s[:, 3:].max(axis=1, keepdims=True), 3, axis=1)], axis=1)
        return self.pi(self.threshold - worst)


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
