"""The traction task over B copies: actions, observations, reward and info on top of
``LocoPhysics`` (the single env is B = 1).

The Python side draws scenarios and per-episode sensor errors from each copy's own
``numpy.random.Generator`` and hands everything else to one compiled step
(``loco_env/task_kernel.py``).  Per-copy streams keep copy i of a vector env bit-identical
to a single env seeded s + i.
"""
from __future__ import annotations

import numpy as np
from gymnasium import spaces

from .config import DEFAULTS, TaskConfig  # noqa: F401  (re-exported: the config's old home)
from .physics.layout import (N_OUT, OUT_CREEP, OUT_FORCE, OUT_MASS_LOSS_RATE, OUT_MU0, OUT_NORMAL, OUT_POSITION,
                             OUT_MOTOR_CURRENT, OUT_MOTOR_EFFICIENCY, OUT_MOTOR_FLUX, OUT_MOTOR_POWER,
                             OUT_POWER_DENSITY, OUT_SEGMENT, OUT_SLIP, OUT_TORQUE, OUT_WEAR_INDEX, P_AREA)
from .physics.loco import SERIAL_BELOW, LocoPhysics
from .reward import DEFAULT_WEAR_WEIGHT
from .reward import pack as pack_reward_params
from .scenarios import check_scenario_name, scenario_from_options
from .threads import ThreadChooser
from .sensors import SensorParams, SensorState
from .sensors import pack as pack_sensor_params
from . import task_kernel as tk

OBS_BOUND = 5.0
NOISE_BLOCK = 4096  # radar-noise normals drawn ahead per copy (two per control period)
# Per-axle observation groups: (name, physical unit, scale, feature code).  Observation = clip(value / scale, ±5).
AXLE_FEATURES: tuple[tuple[str, str, float, int], ...] = (
    ("creep", "-", 0.1, tk.F_CREEP),
    ("creep_rate", "1/s", 1.0, tk.F_CREEP_RATE),
    ("adhesion", "-", 0.5, tk.F_ADHESION),
    ("adhesion_rate", "1/s", 1.0, tk.F_ADHESION_RATE),
    ("torque_ratio", "-", 1.0, tk.F_TORQUE_RATIO),
    ("previous_action", "-", 1.0, tk.F_PREVIOUS_ACTION),
    ("power_density", "W/mm²", 34.0, tk.F_POWER_DENSITY),
)
PRIVILEGED_FEATURE = ("true_mu0", "-", 0.5, tk.F_TRUE_MU0)
# Per-axle info entries and the kernel output row each one is.
AXLE_INFO: tuple[tuple[str, int], ...] = (
    ("tractive_force", OUT_FORCE), ("creep", OUT_CREEP), ("normal_force", OUT_NORMAL),
    ("power_density", OUT_POWER_DENSITY), ("wear_index", OUT_WEAR_INDEX), ("mass_loss_rate", OUT_MASS_LOSS_RATE),
    ("slip_velocity", OUT_SLIP), ("axle_torque", OUT_TORQUE), ("mu0", OUT_MU0), ("axle_position", OUT_POSITION))
# Per-axle info entries of the detailed drives (DriveParams.kind != 'envelope').
MOTOR_INFO: tuple[tuple[str, int], ...] = (
    ("motor_current", OUT_MOTOR_CURRENT), ("motor_flux", OUT_MOTOR_FLUX), ("electrical_power", OUT_MOTOR_POWER),
    ("motor_efficiency", OUT_MOTOR_EFFICIENCY))
# Per-copy scalar info entries and their column of the info block (tk.INFO, the one table).
SCALAR_INFO_COLUMNS: tuple[tuple[str, int], ...] = tk.INFO.named("state")
TERM_COLUMNS: tuple[tuple[str, int], ...] = tk.INFO.named("term")
# Every per-copy scalar info key, in the order of the info block ("notch" from the physics, "scenario" by name).
SCALAR_INFO: tuple[str, ...] = (*(k for k, _ in SCALAR_INFO_COLUMNS), "notch", "scenario",
                                *(k for k, _ in TERM_COLUMNS))
# single_info's gather from the info block: copy 0's friction-segment index per axle (6, what `condition` names),
# the state scalars, the reward terms
_STATE_KEYS = tuple(k for k, _ in SCALAR_INFO_COLUMNS)
_TERM_KEYS = tuple(k for k, _ in TERM_COLUMNS)
_N_STATE_END = 6 + len(SCALAR_INFO_COLUMNS)
_SINGLE_COLUMNS = np.array([tk.I_OUT + 6 * OUT_SEGMENT + j for j in range(6)] + [c for _, c in SCALAR_INFO_COLUMNS]
                           + [c for _, c in TERM_COLUMNS], np.intp)


def observation_names(privileged: bool, power_density_estimate: bool = True) -> list[str]:
    names = [f"{f[0]}_{j + 1}" for f in _axle_features(privileged, power_density_estimate) for j in range(6)]
    return names + ["speed", "envelope_ratio", "notch"]


def _axle_features(privileged: bool, power_density_estimate: bool):
    feats = [f for f in AXLE_FEATURES if power_density_estimate or f[0] != "power_density"]
    return feats + ([PRIVILEGED_FEATURE] if privileged else [])


class TractionTask:
    """B copies of the locomotive task (arrays indexed by copy first)."""

    def __init__(self, n: int, config: TaskConfig) -> None:
        self.n = n
        self.cfg = config
        p = config.params
        self.physics = LocoPhysics(n, p, config.control_period)
        self.control_period = config.control_period
        self.max_torque = self.physics.starting_axle_torque
        self.axle_info = AXLE_INFO + (MOTOR_INFO if p.drive.kind != "envelope" else ())
        self.features = _axle_features(config.privileged, config.power_density_estimate)
        self.names = observation_names(config.privileged, config.power_density_estimate)
        # scalar scales: radar speed / the drive's maximum speed, envelope torque / T_max, notch / 8
        scalar_scales = [p.drive.max_speed, 1.0, 8.0]
        self.scales = np.array([f[2] for f in self.features for _ in range(6)] + scalar_scales)
        self.codes = np.array([f[3] for f in self.features], np.int64)
        pa = [f[0] for f in self.features].index("previous_action")
        self.pa_col = 6 * pa
        self.observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND, (len(self.names),), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (6,), np.float32)
        s = config.sensors
        self.sp = pack_sensor_params(s, self.control_period, p.loco.wheel_radius, p.loco.axle_inertia,
                                     self.physics.model.P[P_AREA])
        self.rp = pack_reward_params(config.wear_weight, p.wear.type3_power_density)
        z = lambda *shape: np.zeros((n, *shape))  # noqa: E731
        self.sensors = SensorState(z(2), z(6), z(6), z(6), z(2), z(6), z(6), z(6), z(6),
                                   np.zeros((n, NOISE_BLOCK if s.enabled else 2)), np.zeros(n, np.int64))
        self._rng_saved: list[tuple[np.random.Generator, dict] | None] = [None] * n
        self.hist = np.zeros((s.latency_steps + 1, n, len(self.names)))
        self.head = 0
        self.prev_action = np.zeros((n, 6))
        self._act = np.zeros((n, 6))
        self._comp = np.zeros((n, 6))
        self._all = np.ones(n, bool)
        self.steps = np.zeros(n, np.int64)
        # the driver's notch changes per copy (CoreScenario.notch_schedule): control step -> notch
        self._notch_plans: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self.obs = np.zeros((n, len(self.names)), np.float32)
        self.block = np.zeros((n, tk.N_INFO))
        self.reward = np.zeros(n)
        self.scenario_names = np.array([""] * n, dtype=object)
        self._names_table = np.full((n, 8), "", dtype=object)
        self._step_fn = tk.task_step if n < SERIAL_BELOW else tk.task_step_parallel
        self._step_entry = None  # the compiled overload for this task's argument types (skips dispatch)
        self._threads = ThreadChooser() if self._step_fn is tk.task_step_parallel else None
        self._names_list: list[list[str]] = [[] for _ in range(n)]

    @property
    def maps(self):
        return self.physics.maps

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_step_entry"] = None  # a compiled entry point does not pickle; found again on the first step
        return state

    # -- radar-noise blocks ----------------------------------------------------
    def _sync_stream(self, i: int, rng: np.random.Generator) -> None:
        """Put ``rng`` where drawing the used normals one at a time would have left it."""
        saved = self._rng_saved[i]
        if saved is not None and saved[0] is rng:
            rng.bit_generator.state = saved[1]
            used = int(self.sensors.z_used[i])
            if used:
                rng.standard_normal(used)
        self._rng_saved[i] = None

    def _draw_block(self, i: int, rng: np.random.Generator) -> None:
        self._rng_saved[i] = (rng, rng.bit_generator.state)
        self.sensors.z[i] = rng.standard_normal(NOISE_BLOCK)
        self.sensors.z_used[i] = 0

    # -- reset -----------------------------------------------------------------
    def reset(self, idx, rngs: list[np.random.Generator], options: list[dict | None]) -> None:
        """Reset copies ``idx``: scenario, physics, sensor errors, filters, latency buffer; writes
        their rows of ``obs``, ``block`` (info) and ``reward``."""
        s = self.cfg.sensors
        ss = self.sensors
        # arrays handed out by the last step stay as they were
        self.obs, self.block, self.reward = self.obs.copy(), self.block.copy(), self.reward.copy()
        for i, opt in zip(idx, options):
            i = int(i)
            rng = rngs[i]
            if s.enabled:
                self._sync_stream(i, rng)
            sc = scenario_from_options(opt, rng, self.cfg.scenario, self.cfg.params, self.cfg.episode_duration)
            self.physics.reset_copy(i, sc.initial_speed, sc.notch, sc.friction)
            self._set_notch_plan(i, sc.notch_schedule)
            names = list(sc.friction.names())
            if len(names) > self._names_table.shape[1]:
                grown = np.full((self.n, max(len(names), 2 * self._names_table.shape[1])), "", dtype=object)
                grown[:, :self._names_table.shape[1]] = self._names_table
                self._names_table = grown
            self._names_table[i, :len(names)] = names
            self._names_list[i] = names
            self.scenario_names[i] = sc.name
            if s.enabled:
                ss.bias[i] = rng.uniform(-s.radar_bias_max, s.radar_bias_max, 2)
                ss.diam[i] = rng.uniform(-s.wheel_diameter_error_max, s.wheel_diameter_error_max, 6)
                if s.tacho_fault_probability > 0.0 and rng.uniform() < s.tacho_fault_probability:
                    # no draw when faults are off: the default streams stay as they were
                    ss.diam[i, int(rng.integers(6))] += s.tacho_fault_error * (1.0 if rng.uniform() < 0.5 else -1.0)
                self._draw_block(i, rng)
            else:
                ss.bias[i], ss.diam[i] = 0.0, 0.0
            ph = self.physics
            self.reward[i] = tk.task_reset_copy(i, ph.model, ph.X, ph.out, ph.notch, ss, self.sp, self.rp,
                                                self.codes, self.scales, self.pa_col, self.hist, self.prev_action,
                                                self.max_torque, self.obs, self.block)
            self.steps[i] = 0

    def _set_notch_plan(self, i: int, schedule: tuple[tuple[float, int], ...]) -> None:
        """Copy ``i``'s notch changes as (first control step of each change, notch): a change at time
        t applies from the first control period starting at or after t."""
        if not schedule:
            self._notch_plans.pop(i, None)
            return
        times = np.array([t for t, _ in schedule], dtype=np.float64)
        first = np.ceil(times / self.control_period - 1e-9).astype(np.int64)
        self._notch_plans[i] = (first, np.array([n for _, n in schedule], dtype=np.int64))

    def _apply_notch_plans(self) -> None:
        """Set the notch of every copy with a schedule for the control period about to run."""
        for i, (first, notches) in self._notch_plans.items():
            k = int(np.searchsorted(first, self.steps[i], side="right")) - 1
            if k >= 0:
                self.physics.notch[i] = notches[k]

    # -- step --------------------------------------------------------------------
    def check_actions(self, actions) -> np.ndarray:
        """Actions as a C-contiguous float64 (n, 6) array (shape checked; values checked in the step)."""
        a = np.asarray(actions, dtype=np.float64)
        want = (6,) if self.n == 1 and a.ndim == 1 else (self.n, 6)
        if a.shape != want:
            raise ValueError(f"action must have shape {want}, got {a.shape}")
        return np.ascontiguousarray(a.reshape(self.n, 6))

    def _run_step(self, *args) -> int:
        """The compiled step; after the first call through numba's dispatcher, its compiled
        overload for these argument types is called directly (every argument is an array this
        task owns, or C-contiguous float64 actions, so the types never change)."""
        if self._step_entry is not None:
            return self._threads.run(self._step_entry, *args) if self._threads else self._step_entry(*args)
        rc = self._step_fn(*args)
        overloads = getattr(self._step_fn, "overloads", None)  # None under NUMBA_DISABLE_JIT
        if overloads is not None:
            from numba import typeof
            overload = overloads.get(tuple(typeof(a) for a in args))
            self._step_entry = overload.entry_point if overload is not None else None
        return rc

    def step(self, actions: np.ndarray, rngs: list[np.random.Generator], active: np.ndarray | None = None) -> None:
        """Advance every copy one control period; actions (n, 6) are clipped to [-1, 1], NaN or inf
        raise ``ValueError`` before anything moves.  Only copies in the boolean mask ``active``
        (default all) draw sensor noise: the others are about to be reset.  Writes fresh
        ``obs``, ``block`` and ``reward`` arrays."""
        ph = self.physics
        if self._notch_plans:
            self._apply_notch_plans()
        head = (self.head + 1) % self.hist.shape[0]
        obs = np.empty_like(self.obs)
        block = np.empty_like(self.block)
        reward = np.empty(self.n)
        rc = self._run_step(actions, self._act, self._all if active is None else active, ph.n_sub, ph.model,
                           ph.track, ph.X, ph.out, ph.notch, self._comp, self.sensors, self.sp, self.rp, self.codes,
                           self.scales, self.pa_col, self.hist, head, self.prev_action, self.max_torque, obs, block,
                           reward)
        if rc < 0:
            raise ValueError(f"action contains NaN or inf: {np.asarray(actions).tolist()}")
        self.head = head
        self.obs, self.block, self.reward = obs, block, reward
        self.steps += 1
        if rc > 0:
            for i in np.flatnonzero(self.sensors.z_used + 2 > self.sensors.z.shape[1]):
                self._sync_stream(int(i), rngs[i])
                self._draw_block(int(i), rngs[i])

    # -- observation and info ------------------------------------------------------
    def decode(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        """Physical values by feature name from (…, n_obs) observations (clipped ones stay clipped)."""
        phys = np.asarray(obs, dtype=np.float64) * self.scales
        out = {f[0]: phys[..., 6 * k:6 * k + 6] for k, f in enumerate(self.features)}
        base = 6 * len(self.features)
        for k, name in enumerate(("speed", "envelope_ratio", "notch")):
            out[name] = phys[..., base + k]
        return out

    def info(self) -> dict[str, np.ndarray]:
        """Per-copy info arrays (first axis: copy), views of the info block (fresh every step)."""
        b = self.block
        o = tk.I_OUT
        info = {k: b[:, o + 6 * row:o + 6 * row + 6] for k, row in self.axle_info}
        seg = b[:, o + 6 * OUT_SEGMENT:o + 6 * OUT_SEGMENT + 6].astype(np.int64)
        info["condition"] = self._names_table[np.arange(self.n)[:, None], seg]
        info["mass_loss"] = b[:, tk.I_MASS_LOSS:tk.I_MASS_LOSS + 6]
        info.update({k: b[:, c] for k, c in SCALAR_INFO_COLUMNS})
        info["notch"] = self.physics.notch.copy()
        info["scenario"] = self.scenario_names.copy()
        info["bogie_pitch"] = b[:, tk.I_BOGIE_PITCH:tk.I_BOGIE_PITCH + 2]
        info.update({k: b[:, c] for k, c in TERM_COLUMNS})
        return info

    def single_info(self) -> dict:
        """Copy 0's info in the single env's format: per-axle arrays (views of this step's block),
        Python scalars, the condition list."""
        row = self.block[0]
        axles = row[tk.I_OUT:tk.I_OUT + 6 * N_OUT].reshape(N_OUT, 6)
        vals = row[_SINGLE_COLUMNS].tolist()  # the segments, then the scalars: one gather, one conversion
        info = {k: axles[r] for k, r in self.axle_info}
        names = self._names_list[0]
        info["condition"] = [names[int(v)] for v in vals[:6]]
        info["mass_loss"] = row[tk.I_MASS_LOSS:tk.I_MASS_LOSS + 6]
        info.update(zip(_STATE_KEYS, vals[6:_N_STATE_END]))
        info["notch"] = int(self.physics.notch[0])
        info["scenario"] = self.scenario_names[0]
        info["bogie_pitch"] = row[tk.I_BOGIE_PITCH:tk.I_BOGIE_PITCH + 2]
        info.update(zip(_TERM_KEYS, vals[_N_STATE_END:]))
        return info

    def rewards(self) -> np.ndarray:
        """This step's rewards: (n,) scalar, or (n, 2) [traction, −wear] in vector mode."""
        if self.cfg.reward_mode == "vector":
            return np.stack([self.block[:, tk.I_REWARD_TRACTION], -self.block[:, tk.I_WEAR]], axis=1)
        return self.reward
