"""``oracle``: privileged upper bound.  It reads the true rail under each axle from the
simulator (``LocoPhysics.rail_under_axle``: the condition with all its Polach parameters, or the two
conditions and the weight of a blend within a transition — never guessed from μ0) and holds each axle
at the creep that maximises the env's reward on the quasi-static Polach curve within the drive
envelope:

    s*_j = argmax_{s: F(s) ≤ F_env/6}  F(s)/F_env − (wear_weight/6) · g(P/A(s))

(g as in ``loco_env/reward.py``, ``quasi_static_optimum``; speed = measured speed; axle load N_j = the quasi-static
weight transfer ``quasi_static_axle_loads`` at the observer's force estimates μ̂ Q_static,
which unloads each bogie's leading axle by up to ≈ 78 kN at 600 kN), tracked by
``CreepTracker`` with the model force r F(s*) as feed-forward.  The optimum is tabulated per
condition and notch over LOAD_GRID × SPEED_GRID and interpolated bilinearly; on a blend it is
computed on the blended curve at the four grid nodes around the axle's (load, speed) and
interpolated the same way (what that blend's own table would give).
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from loco_env.params import ContactCondition
from loco_env.physics.multibody import quasi_static_axle_loads
from loco_env.reward import quasi_static_optimum
from loco_env.track import RailUnderAxle

from .base import Controller, CreepTracker

SPEED_GRID = np.linspace(0.0, 36.0, 145)  # m/s
CREEP_GRID = np.concatenate([np.linspace(0.0, 0.05, 251)[1:], np.linspace(0.05, 0.3, 126)[1:]])
LOAD_GRID = np.linspace(0.5, 1.5, 21)  # axle load / static axle load
LOAD_INDEX = np.arange(LOAD_GRID.size, dtype=np.float64)
Targets = tuple[np.ndarray, np.ndarray, np.ndarray]  # reward-optimal creep, its force N, envelope binds 1/0


class Oracle(Controller):
    """``oracle``: reward-optimal quasi-static creep per axle, from the true rail (privileged)."""

    name = "oracle"

    def __init__(self, env, tau: float = 0.05, wear_weight: float | None = None) -> None:
        """``wear_weight``: the weight of the wear term it optimises (default the env's reward's;
        0: the force-maximising reference of suite v2's engineer figures, ``oracle_force``)."""
        super().__init__(env)
        if not self.ctx.privileged:
            raise ValueError("oracle needs the privileged observation: make the env with privileged=True")
        task = getattr(getattr(env, "venv", env), "unwrapped", env).task
        self.physics = task.physics  # the privileged source: the rail under each axle
        self.wear_weight = task.cfg.wear_weight if wear_weight is None else float(wear_weight)
        if not (np.isfinite(self.wear_weight) and self.wear_weight >= 0.0):
            raise ValueError(f"oracle wear_weight must be finite and >= 0, got {wear_weight!r}")
        # the earlier, period-unaware tracking rule: the oracle is not one of the period-designed
        # baselines (issue 16); with the designed tracker at its untuned τ it scored 1.3 % lower
        # (a development benchmark run: 0.8151 against 0.8262)
        self.tracker = CreepTracker(self.ctx, tau, designed=False)
        self._tables: dict[tuple[ContactCondition, int], Targets] = {}
        self._stacked: dict[tuple[ContactCondition, int], np.ndarray] = {}
        self.copies: np.ndarray | None = None  # the env copies its observations come from (None: all)

    def use_copies(self, rows) -> None:
        """Drive env copies ``rows`` (the benchmark gives each policy a slice of one batched env)."""
        self.copies = np.asarray(rows, dtype=np.int64)

    def _allocate(self, b):
        self.tracker.allocate((b, 6))

    def _reset(self, mask):
        self.tracker.reset(mask)

    def rails(self, b: int) -> list[list[RailUnderAxle]]:
        """The true rail under each axle of the ``b`` copies the observations come from."""
        rows = np.arange(self.physics.n) if self.copies is None else self.copies
        if b != rows.size:
            raise ValueError(f"oracle: {b} observations for {rows.size} env copies; it reads the rail under each "
                             "axle from the simulator, so it must drive the env it was made on (a slice: use_copies)")
        return [self.physics.rail_under_axle(int(i)) for i in rows]

    def creep_targets(self, x) -> Targets:
        """(s* (B, 6), its force N, whether the envelope binds) for decoded privileged observations ``x``.
        The axles outside a blend are interpolated together, each on its (condition, notch) table (``interp_rows``:
        bit for bit the per-axle ``np.interp`` it replaces, tested); a blend's axles one by one (``_blend_targets``)."""
        notch = np.rint(x["notch"]).astype(int)
        v = x["speed"]
        p = self.ctx.params
        load = quasi_static_axle_loads(p, x["adhesion"] * self.ctx.static_load,
                                       static_loads=self.ctx.static_load) / (p.loco.weight / 6)
        s_star = np.zeros_like(x["creep"])
        force = np.zeros_like(s_star)
        binds = np.zeros_like(s_star)
        groups: dict[tuple[ContactCondition, int], list[tuple[int, int]]] = {}
        for i, rails in enumerate(self.rails(s_star.shape[0])):
            for j, rail in enumerate(rails):
                if rail.blended:
                    s_star[i, j], force[i, j], binds[i, j] = _blend_targets(p, self.wear_weight, rail,
                                                                            int(notch[i]), load[i, j], v[i])
                else:
                    groups.setdefault((rail.condition, int(notch[i])), []).append((i, j))
        if groups:  # every table's axles at once: rows gathered table by table, one interpolation per side
            i, j = np.array([axle for axles in groups.values() for axle in axles]).T
            lo, w = load_cells(load[i, j])
            below, above, start = [], [], 0
            for key, axles in groups.items():
                stacked = self._stacked_table(*key)  # (3 targets, LOAD_GRID, SPEED_GRID)
                rows = lo[start:start + len(axles)]
                below.append(stacked[:, rows])
                above.append(stacked[:, rows + 1])
                start += len(axles)
            speed = np.tile(v[i], 3)
            lower, upper = ((interp_rows(speed, SPEED_GRID, np.concatenate(side, axis=1).reshape(-1, SPEED_GRID.size))
                             .reshape(3, -1)) for side in (below, above))
            for out, lo_k, up_k in zip((s_star, force, binds), lower, upper):
                out[i, j] = (1 - w) * lo_k + w * up_k
        return s_star, force, binds > 0.5

    def _control(self, x):
        s_star, force, bound = self.creep_targets(x)
        comp = self.tracker(x, s_star, feedforward=force * self.ctx.wheel_radius)
        # where the envelope is the optimum, pass the notch demand through unchanged
        self.tracker.reset(bound)
        return np.where(bound, 0.0, comp)

    def _table(self, condition: ContactCondition, notch: int) -> Targets:
        """Reward-optimal creep, its force (N, per axle) and whether the envelope binds (1/0),
        over LOAD_GRID × SPEED_GRID (``loco_env.reward.quasi_static_optimum``)."""
        key = (condition, notch)
        if key not in self._tables:  # the instance's dict in front of the shared cache (hashing params is slow)
            self._tables[key] = _optimum_table(self.ctx.params, self.wear_weight, condition, notch)
        return self._tables[key]

    def _stacked_table(self, condition: ContactCondition, notch: int) -> np.ndarray:
        """``_table``'s three targets as one (3, LOAD_GRID, SPEED_GRID) array (one interpolation for all three)."""
        key = (condition, notch)
        if key not in self._stacked:
            self._stacked[key] = np.stack(self._table(condition, notch)).astype(np.float64)
        return self._stacked[key]


@lru_cache(maxsize=1024)
def _optimum_table(params, wear_weight: float, condition: ContactCondition, notch: int) -> Targets:
    """``Oracle._table`` for ``params``, shared by every oracle (one table costs ≈ 0.3 s)."""
    return _optimum(params, wear_weight, condition, notch, LOAD_GRID, SPEED_GRID)


def _optimum(params, wear_weight: float, rail, notch: int, loads: np.ndarray, speeds: np.ndarray) -> Targets:
    """The optimum on ``rail``'s curve over loads (fractions of the static axle load) × speeds (m/s)."""
    opt = quasi_static_optimum(CREEP_GRID, speeds[None, :, None], params.loco.weight / 6 * loads[:, None, None],
                               rail, notch, wear_weight, params)
    return opt.creep, opt.force, opt.binds


def load_cells(load: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(row below, weight of the row above) of load fractions on LOAD_GRID, clamped (±inf to the ends)."""
    load = np.asarray(load, dtype=np.float64)
    if np.isnan(load).any():
        raise ValueError(f"oracle: NaN axle load fraction in {load.tolist()}")
    k = np.minimum(np.maximum(np.interp(load, LOAD_GRID, LOAD_INDEX), 0.0), LOAD_GRID.size - 1.0)
    lo = np.minimum(k.astype(np.int64), LOAD_GRID.size - 2)
    return lo, k - lo


def _load_cell(load: float) -> tuple[int, float]:
    """``load_cells`` of one load fraction."""
    lo, w = load_cells(np.array([load], dtype=np.float64))
    return int(lo[0]), float(w[0])


def interp_rows(x: np.ndarray, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    """``np.interp(x[n], xp, fp[n])`` for every n at once (x (N,), xp (M ≥ 2,) increasing, fp (N, M)), bit for bit
    where NumPy's C loop is compiled without fused multiply-adds (x86-64 wheels; tested):
    NumPy's compiled loop (``arr_interp``, numpy/_core/src/multiarray/compiled_base.c) — fp's end values
    outside xp, the node's value on a node, otherwise slope (x − xp[j]) + fp[j] with
    slope = (fp[j+1] − fp[j]) / (xp[j+1] − xp[j]), retried from the right node where that is NaN."""
    x = np.asarray(x, dtype=np.float64)
    if xp.size < 2:
        raise ValueError(f"interp_rows needs at least two nodes, got {xp.size}")
    n = np.arange(x.size)
    j = np.searchsorted(xp, x, side="right") - 1  # xp[j] <= x < xp[j+1]
    jc = np.minimum(np.maximum(j, 0), xp.size - 2)
    x0, x1, y0, y1 = xp[jc], xp[jc + 1], fp[n, jc], fp[n, jc + 1]
    with np.errstate(invalid="ignore", over="ignore"):
        slope = (y1 - y0) / (x1 - x0)
        out = slope * (x - x0) + y0
        retry = np.isnan(out)
        if retry.any():
            out[retry] = (slope * (x - x1) + y1)[retry]
            out[np.isnan(out) & (y0 == y1)] = y0[np.isnan(out) & (y0 == y1)]
    out = np.where(x == x0, y0, out)
    out = np.where(j < 0, fp[:, 0], np.where(j >= xp.size - 1, fp[:, -1], out))
    return np.where(np.isnan(x), x, out)


def _bilinear(table: np.ndarray, cell: tuple[int, float], speed: float, speeds: np.ndarray = SPEED_GRID) -> float:
    """``table`` (two or all LOAD_GRID rows × ``speeds``) at (``_load_cell`` of the load, speed m/s),
    clamped to the grids."""
    lo, w = cell
    r = 0 if table.shape[0] == 2 else lo
    return ((1 - w) * np.interp(speed, speeds, table[r]) + w * np.interp(speed, speeds, table[r + 1]))


def _blend_targets(params, wear_weight: float, rail: RailUnderAxle, notch: int, load: float,
                   speed: float) -> tuple[float, float, float]:
    """The optimum on a blend's own curve at (load, speed): computed at the four grid nodes around it
    and interpolated as ``_bilinear`` interpolates a table."""
    cell = _load_cell(load)
    k = int(np.clip(np.searchsorted(SPEED_GRID, speed, side="right") - 1, 0, SPEED_GRID.size - 2))
    speeds = SPEED_GRID[k:k + 2]
    corners = _optimum(params, wear_weight, rail, notch, LOAD_GRID[cell[0]:cell[0] + 2], speeds)
    s, f, b = (_bilinear(t, cell, speed, speeds) for t in corners)
    return s, f, b
