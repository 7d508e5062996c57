"""``oracle``: privileged upper bound.  It reads the true μ0 under each axle (the env's
``privileged=True`` observation), identifies the contact condition from it, and holds
each axle at the creep that maximises the env's reward on the quasi-static Polach curve
within the drive envelope:

    s*_j = argmax_{s: F(s) ≤ F_env/6}  F(s)/F_env − (wear_weight/6) · g(P/A(s))

(g as in ``loco_env/reward.py``; static axle load; speed = measured speed), tracked by
``CreepTracker`` with the model force r F(s*) as feed-forward.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from loco_env.params import CONDITIONS, ContactCondition
from loco_env.physics.contact import polach_force_numpy
from loco_env.physics.drive import tractive_envelope_numpy
from loco_env.reward import wear_term

from .base import Controller, CreepTracker

SPEED_GRID = np.linspace(0.0, 36.0, 145)  # m/s
CREEP_GRID = np.concatenate([np.linspace(0.0, 0.05, 251)[1:], np.linspace(0.05, 0.3, 126)[1:]])
KNOWN = [c for c in CONDITIONS.values()]


def identify(mu0: float) -> ContactCondition:
    """The contact condition with this μ0: a preset, a scaled dry rail (random scenarios vary
    the dry μ0 by ±20 %), or the μ0 family (leaf-like rail)."""
    for c in KNOWN:
        if abs(c.mu0 - mu0) < 1e-6:
            return c
    if mu0 >= 0.8 * CONDITIONS["dry"].mu0 - 1e-9:
        dry = CONDITIONS["dry"]
        return ContactCondition(dry.k_A, dry.k_S, float(mu0), dry.A, dry.B, "dry")
    return ContactCondition.from_mu0(float(mu0))


class Oracle(Controller):
    """``oracle``: reward-optimal quasi-static creep per axle, from the true friction (privileged)."""

    name = "oracle"

    def __init__(self, env, tau: float = 0.05) -> None:
        super().__init__(env)
        if not self.ctx.privileged:
            raise ValueError("oracle needs the privileged observation: make the env with privileged=True")
        task = getattr(getattr(env, "venv", env), "unwrapped", env).task
        self.wear_weight = task.cfg.wear_weight
        self.tracker = CreepTracker(self.ctx, tau)

    def _allocate(self, b):
        self.tracker.allocate((b, 6))

    def _reset(self, mask):
        self.tracker.reset(mask)

    def _control(self, x):
        notch = np.rint(x["notch"]).astype(int)
        v = x["speed"]
        s_star = np.zeros_like(x["creep"])
        force = np.zeros_like(s_star)
        bound = np.zeros(s_star.shape, bool)
        for i in range(s_star.shape[0]):
            for j in range(6):
                s_tab, f_tab, b_tab = self._table(round(float(x["true_mu0"][i, j]), 6), int(notch[i]))
                s_star[i, j] = np.interp(v[i], SPEED_GRID, s_tab)
                force[i, j] = np.interp(v[i], SPEED_GRID, f_tab)
                bound[i, j] = np.interp(v[i], SPEED_GRID, b_tab) > 0.5
        comp = self.tracker(x, s_star, feedforward=force * self.ctx.wheel_radius)
        # where the envelope is the optimum, pass the notch demand through unchanged
        self.tracker.reset(bound)
        return np.where(bound, 0.0, comp)

    @lru_cache(maxsize=256)
    def _table(self, mu0: float, notch: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Reward-optimal creep, its force (N, per axle) and whether the envelope binds
        (1/0), over SPEED_GRID."""
        p = self.ctx.params
        cond = identify(mu0)
        q = p.loco.weight / 6
        area = np.pi * p.contact.semi_axis_a * p.contact.semi_axis_b * 1e6
        s_opt = np.zeros(SPEED_GRID.size)
        f_opt = np.zeros(SPEED_GRID.size)
        b_opt = np.zeros(SPEED_GRID.size)
        for k, v in enumerate(SPEED_GRID):
            f_env = float(tractive_envelope_numpy(v, notch, p.drive))
            if f_env <= 0:
                continue
            f = 2 * polach_force_numpy(CREEP_GRID, v, q / 2, cond, p.contact)
            stop = int(np.argmax(f > f_env / 6)) if np.any(f > f_env / 6) else f.size
            stop = max(stop, 1)
            pd = np.abs(0.5 * f[:stop] * CREEP_GRID[:stop] * max(v, p.contact.min_speed)) / area
            r = f[:stop] / f_env - self.wear_weight / 6 * wear_term(pd[:, None], p.wear.type3_power_density)
            best = int(np.argmax(r))
            if best == stop - 1 and stop < f.size:
                # the envelope binds: ask for the creep just above the crossing, i.e. full envelope
                s_opt[k], f_opt[k], b_opt[k] = CREEP_GRID[stop], f_env / 6, 1.0
            else:
                s_opt[k], f_opt[k] = CREEP_GRID[best], f[best]
        return s_opt, f_opt, b_opt
