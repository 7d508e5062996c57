"""Maximum-adhesion tracking (MAT): not in the thesis; the classical methods an RL agent
has to beat.  Both move a creep reference towards dμ/ds = 0 and hold it with
``CreepTracker`` (observer feed-forward + speed-scheduled PI).

``mat_pno``: perturb and observe — every ``period`` s compare the mean μ̂ of the last
window with the one before; keep the direction of the creep step if μ̂ rose, reverse it
otherwise.
``mat_sg``: steepest gradient — every ``period`` s move the reference by
``rate`` × (Δμ̂/Δs) of the last two windows, limited to ``max_step``.
"""
from __future__ import annotations

import numpy as np

from .base import Controller, CreepTracker, check_gains

MAT_PERIOD = 0.1          # s, search update interval
MAT_STEP = 0.002          # creep step of P&O, -
MAT_SG_RATE = 0.01        # creep change per unit dμ/ds, -
MAT_SG_MAX_STEP = 0.005   # -
MAT_BOUNDS = (0.002, 0.15)
MAT_INITIAL = 0.01


class _MAT(Controller):
    def __init__(self, env, period: float = MAT_PERIOD, tau: float = 0.05, gains: str = "designed") -> None:
        super().__init__(env)
        check_gains(self.name, gains)
        if not (period > 0 and tau > 0):
            raise ValueError(f"{self.name}: period and tau must be > 0, got period={period!r}, tau={tau!r}")
        self.every = max(1, int(round(period / self.ctx.control_period)))
        self.tracker = CreepTracker(self.ctx, tau, designed=gains == "designed")

    def _allocate(self, b):
        z = np.zeros((b, 6))
        self.s_ref, self.mu_sum, self.s_sum, self.prev_mu, self.prev_s, self.direction = (
            z.copy() for _ in range(6))
        self.count = np.zeros(b, np.int64)
        self.tracker.allocate((b, 6))

    def _reset(self, mask):
        self.s_ref[mask] = MAT_INITIAL
        self.mu_sum[mask] = self.s_sum[mask] = 0.0
        self.prev_mu[mask] = np.nan
        self.prev_s[mask] = np.nan
        self.direction[mask] = 1.0
        self.count[mask] = 0
        self.tracker.reset(mask)

    def _control(self, x):
        self.mu_sum += x["adhesion"]
        self.s_sum += x["creep"]
        self.count += 1
        due = self.count >= self.every
        if due.any():
            mu = self.mu_sum[due] / self.count[due, None]
            s = self.s_sum[due] / self.count[due, None]
            self.s_ref[due] = np.clip(self._update(due, mu, s), *MAT_BOUNDS)
            self.prev_mu[due], self.prev_s[due] = mu, s
            self.mu_sum[due] = self.s_sum[due] = 0.0
            self.count[due] = 0
        return self.tracker(x, self.s_ref)

    def _update(self, due, mu, s):
        raise NotImplementedError


class MATPerturbObserve(_MAT):
    """``mat_pno``: perturb-and-observe search of the adhesion peak (creep step ``step``)."""

    name = "mat_pno"

    def __init__(self, env, period: float = MAT_PERIOD, tau: float = 0.05, gains: str = "designed",
                 step: float = MAT_STEP) -> None:
        super().__init__(env, period, tau, gains)
        if not step > 0:
            raise ValueError(f"mat_pno: step must be > 0, got {step!r}")
        self.step = step

    def _update(self, due, mu, s):
        rose = ~(mu < self.prev_mu[due])  # NaN on the first window counts as "rose"
        self.direction[due] = np.where(rose, self.direction[due], -self.direction[due])
        return self.s_ref[due] + self.step * self.direction[due]


class MATSteepestGradient(_MAT):
    """``mat_sg``: steepest-gradient search of dμ/ds = 0."""

    name = "mat_sg"

    def __init__(self, env, period: float = MAT_PERIOD, tau: float = 0.05, gains: str = "designed",
                 rate: float = MAT_SG_RATE) -> None:
        super().__init__(env, period, tau, gains)
        if not rate > 0:
            raise ValueError(f"mat_sg: rate must be > 0, got {rate!r}")
        self.rate = rate

    def _update(self, due, mu, s):
        ds = s - self.prev_s[due]
        ok = np.isfinite(ds) & (np.abs(ds) > 1e-4)
        slope = np.where(ok, (mu - self.prev_mu[due]) / np.where(ok, ds, 1.0), 1.0)
        return self.s_ref[due] + np.clip(self.rate * slope, -MAT_SG_MAX_STEP, MAT_SG_MAX_STEP)
