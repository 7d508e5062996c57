"""``oracle``: privileged upper bound.  It reads the true μ0 under each axle (the env's
``privileged=True`` observation), identifies the contact condition from it, and holds
each axle at the creep that maximises the env's reward on the quasi-static Polach curve
within the drive envelope:

    s*_j = argmax_{s: F(s) ≤ F_env/6}  F(s)/F_env − (wear_weight/6) · g(P/A(s))

(g as in ``loco_env/reward.py``, ``quasi_static_optimum``; speed = measured speed; axle load N_j = the quasi-static
weight transfer ``quasi_static_axle_loads`` at the observer's force estimates μ̂ Q_static,
which unloads each bogie's leading axle by up to ≈ 78 kN at 600 kN), tracked by
``CreepTracker`` with the model force r F(s*) as feed-forward.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from loco_env.params import CONDITIONS, ContactCondition
from loco_env.physics.multibody import quasi_static_axle_loads
from loco_env.reward import quasi_static_optimum

from .base import Controller, CreepTracker

SPEED_GRID = np.linspace(0.0, 36.0, 145)  # m/s
CREEP_GRID = np.concatenate([np.linspace(0.0, 0.05, 251)[1:], np.linspace(0.05, 0.3, 126)[1:]])
LOAD_GRID = np.linspace(0.5, 1.5, 21)  # axle load / static axle load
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
        # the earlier, period-unaware tracking rule: the oracle is not one of the period-designed
        # baselines (issue 16); with the designed tracker at its untuned τ it scored 1.3 % lower
        # (a development benchmark run: 0.8151 against 0.8262)
        self.tracker = CreepTracker(self.ctx, tau, designed=False)
        self._tables: dict[tuple[float, int], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def _allocate(self, b):
        self.tracker.allocate((b, 6))

    def _reset(self, mask):
        self.tracker.reset(mask)

    def creep_targets(self, x) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s* (B, 6), its force N, whether the envelope binds) for decoded privileged observations ``x``."""
        notch = np.rint(x["notch"]).astype(int)
        v = x["speed"]
        p = self.ctx.params
        load = quasi_static_axle_loads(p, x["adhesion"] * self.ctx.static_load,
                                       static_loads=self.ctx.static_load) / (p.loco.weight / 6)
        s_star = np.zeros_like(x["creep"])
        force = np.zeros_like(s_star)
        bound = np.zeros(s_star.shape, bool)
        for i in range(s_star.shape[0]):
            for j in range(6):
                s_tab, f_tab, b_tab = self._table(round(float(x["true_mu0"][i, j]), 6), int(notch[i]))
                s_star[i, j], force[i, j], b = (_bilinear(t, load[i, j], v[i]) for t in (s_tab, f_tab, b_tab))
                bound[i, j] = b > 0.5
        return s_star, force, bound

    def _control(self, x):
        s_star, force, bound = self.creep_targets(x)
        comp = self.tracker(x, s_star, feedforward=force * self.ctx.wheel_radius)
        # where the envelope is the optimum, pass the notch demand through unchanged
        self.tracker.reset(bound)
        return np.where(bound, 0.0, comp)

    def _table(self, mu0: float, notch: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Reward-optimal creep, its force (N, per axle) and whether the envelope binds (1/0),
        over LOAD_GRID × SPEED_GRID (``loco_env.reward.quasi_static_optimum``)."""
        key = (mu0, notch)
        if key not in self._tables:  # the instance's dict in front of the shared cache (hashing params is slow)
            self._tables[key] = _optimum_table(self.ctx.params, self.wear_weight, mu0, notch)
        return self._tables[key]


@lru_cache(maxsize=1024)
def _optimum_table(params, wear_weight: float, mu0: float, notch: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``Oracle._table`` for ``params``, shared by every oracle (one table costs ≈ 0.3 s)."""
    opt = quasi_static_optimum(CREEP_GRID, SPEED_GRID[None, :, None], params.loco.weight / 6 * LOAD_GRID[:, None, None],
                               identify(mu0), notch, wear_weight, params)
    return opt.creep, opt.force, opt.binds


def _bilinear(table: np.ndarray, load: float, speed: float) -> float:
    """``table`` (LOAD_GRID × SPEED_GRID) at (load fraction, speed m/s), clamped to the grids."""
    k = float(np.clip(np.interp(load, LOAD_GRID, np.arange(LOAD_GRID.size)), 0, LOAD_GRID.size - 1))
    lo = min(int(k), LOAD_GRID.size - 2)
    w = k - lo
    return ((1 - w) * np.interp(speed, SPEED_GRID, table[lo]) + w * np.interp(speed, SPEED_GRID, table[lo + 1]))
