"""The traction task over B copies: scenarios, actions, observations, reward, info.

One ``TractionTask`` serves the single env (B = 1) and the native vector env; the
physics is the kernel of ``physics/kernel.py``, stepped for all copies in one call.
Per-copy random streams keep copy i bit-identical to a single env with the same seed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from gymnasium import spaces

from .params import ModelParams
from .physics import kernel
from .physics.drive import check_notch
from .physics.layout import (N_OUT, OUT_CREEP, OUT_ENVELOPE, OUT_FORCE, OUT_MASS_LOSS_RATE, OUT_MU0, OUT_NORMAL,
                             OUT_POSITION, OUT_POWER_DENSITY, OUT_SEGMENT, OUT_SLIP, OUT_TORQUE, OUT_WEAR_INDEX,
                             P_AREA, P_N0, initial_state, pack_model)
from .reward import DEFAULT_WEAR_WEIGHT, envelope_force, threshold_cost, traction_term, wear_term
from .scenarios import CoreScenario, check_scenario_name, random_scenario, thesis_scenario
from .sensors import SensorBank, SensorParams
from .track import FrictionMap

OBS_BOUND = 5.0
SERIAL_BELOW = 8  # batches smaller than this step copy by copy (advance_inplace), larger ones in parallel
# Per-axle observation groups: (name, physical unit, scale).  Observation = clip(value / scale, ±5).
AXLE_FEATURES: tuple[tuple[str, str, float], ...] = (
    ("creep", "-", 0.1),
    ("creep_rate", "1/s", 1.0),
    ("adhesion", "-", 0.5),
    ("adhesion_rate", "1/s", 1.0),
    ("torque_ratio", "-", 1.0),
    ("previous_action", "-", 1.0),
    ("power_density", "W/mm²", 34.0),
)
PRIVILEGED_FEATURE = ("true_mu0", "-", 0.5)
# Scalars: measured speed / max speed, envelope torque / max torque, notch / 8.
SCALAR_FEATURES: tuple[tuple[str, str, float], ...] = (
    ("speed", "m/s", 35.5556), ("envelope_ratio", "-", 1.0), ("notch", "-", 8.0))
OPTION_KEYS = ("scenario", "friction", "initial_speed", "notch", "transition_length")


@dataclass(frozen=True)
class TaskConfig:
    """Arguments shared by the single and the vector env (validated)."""

    params: ModelParams
    control_period: float = 0.01
    wear_weight: float = DEFAULT_WEAR_WEIGHT
    reward_mode: str = "scalar"
    sensors: SensorParams = SensorParams()
    privileged: bool = False
    power_density_estimate: bool = True
    scenario: str = "random"
    episode_duration: float = 20.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.wear_weight) and self.wear_weight >= 0):
            raise ValueError(f"wear_weight must be finite and >= 0, got {self.wear_weight!r}")
        if not (math.isfinite(self.episode_duration) and self.episode_duration > 0):
            raise ValueError(f"episode_duration must be finite and > 0 s, got {self.episode_duration!r}")
        if self.reward_mode not in ("scalar", "vector"):
            raise ValueError(f"reward_mode must be 'scalar' or 'vector', got {self.reward_mode!r}")
        check_scenario_name(self.scenario)
        if not (math.isfinite(self.control_period) and self.control_period > 0):
            raise ValueError(f"control_period must be > 0 s, got {self.control_period!r}")


def observation_names(privileged: bool, power_density_estimate: bool = True) -> list[str]:
    names = [f"{f}_{j + 1}" for f, _, _ in _axle_features(privileged, power_density_estimate) for j in range(6)]
    return names + [f for f, _, _ in SCALAR_FEATURES]


def _axle_features(privileged: bool, power_density_estimate: bool):
    feats = [f for f in AXLE_FEATURES if power_density_estimate or f[0] != "power_density"]
    return feats + ([PRIVILEGED_FEATURE] if privileged else [])


def _pad(fpos: np.ndarray, fpar: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    pos = np.full(k, 1e30)
    par = np.repeat(fpar[-1:], k, axis=0)
    pos[:fpos.size], par[:fpos.size] = fpos, fpar
    return pos, par


class TractionTask:
    """B copies of the locomotive task (arrays indexed by copy first)."""

    def __init__(self, n: int, config: TaskConfig) -> None:
        self.n = n
        self.cfg = config
        p = config.params
        n_sub = config.control_period / p.substep
        if abs(n_sub - round(n_sub)) > 1e-9 or round(n_sub) < 1:
            raise ValueError(f"control_period={config.control_period!r} must be a positive multiple of the "
                             f"substep {p.substep} s")
        self.n_sub = int(round(n_sub))
        self.dt = config.control_period
        self.model = pack_model(p)
        self.P = self.model.P
        self.layout = self.model.layout
        self.max_torque = p.drive.starting_tractive_effort * p.loco.wheel_radius / 6.0
        self.features = _axle_features(config.privileged, config.power_density_estimate)
        self.names = observation_names(config.privileged, config.power_density_estimate)
        scales = [s for _, _, s in self.features for _ in range(6)] + [s for _, _, s in SCALAR_FEATURES]
        self.scales = np.array(scales)
        self.observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND, (len(self.names),), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (6,), np.float32)
        self.X = np.zeros((n, self.layout.size))
        self.out = np.zeros((n, N_OUT, 6))
        self.notch = np.zeros(n, np.int64)
        self.K = 8
        self.fpos = np.full((n, self.K), 1e30)
        self.fpar = np.zeros((n, self.K, 6))
        self.ftrans = np.zeros(n)
        self.maps: list[FrictionMap | None] = [None] * n
        self.map_names: list[list[str]] = [[] for _ in range(n)]
        self.scenario_names = [""] * n
        self.prev_action = np.zeros((n, 6))
        self.prev_creep = np.zeros((n, 6))
        self.prev_mu = np.zeros((n, 6))
        self.steps = np.zeros(n, np.int64)
        self.sensors = SensorBank(n, config.sensors, self.dt, p.loco.wheel_radius, p.loco.axle_inertia,
                                  self.P[P_N0:P_N0 + 6], self.P[P_AREA])
        self.history = np.zeros((config.sensors.latency_steps + 1, n, len(self.names)))

    # -- scenarios ------------------------------------------------------------
    def scenario_for(self, rng: np.random.Generator, options: dict | None) -> CoreScenario:
        """Scenario from reset options (see the env docstring), drawn from ``rng`` when random."""
        options = dict(options or {})
        unknown = set(options) - set(OPTION_KEYS)
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}; valid: {list(OPTION_KEYS)}")
        name = options.get("scenario", self.cfg.scenario if "friction" not in options else "custom")
        if name == "custom":
            base = CoreScenario("custom", 0.0, 8, self.cfg.episode_duration, FrictionMap.uniform("dry"))
        elif check_scenario_name(name) == "random":
            base = random_scenario(rng, self.cfg.episode_duration)
        else:
            base = thesis_scenario(name, self.cfg.params, self.cfg.episode_duration)
        fmap = base.friction
        if "friction" in options:
            fr = options["friction"]
            if isinstance(fr, FrictionMap):
                fmap = fr
            elif isinstance(fr, str):
                fmap = FrictionMap.uniform(fr)
            else:
                fmap = FrictionMap.from_list(fr, transition_length=float(options.get("transition_length", 0.0)))
        v0 = float(options.get("initial_speed", base.initial_speed))
        if not (math.isfinite(v0) and 0.0 <= v0 <= self.cfg.params.drive.max_speed):
            raise ValueError(f"initial_speed must lie in [0, {self.cfg.params.drive.max_speed:.2f}] m/s, got {v0!r}")
        notch = check_notch(options.get("notch", base.notch))
        return CoreScenario(base.name if name != "custom" else "custom", v0, notch, base.duration, fmap)

    def reset(self, idx: list[int], rngs: list[np.random.Generator], options: list[dict | None]) -> None:
        """Reset copies ``idx`` (scenario, state, sensors, filters, latency buffer)."""
        for i, opt in zip(idx, options):
            sc = self.scenario_for(rngs[i], opt)
            fpos, fpar = sc.friction.packed(self.cfg.params.wear)
            if fpos.size > self.K:
                self._grow(fpos.size)
            self.fpos[i], self.fpar[i] = _pad(fpos, fpar, self.K)
            self.ftrans[i] = sc.friction.transition_length
            self.maps[i] = sc.friction
            self.map_names[i] = list(sc.friction.names())
            self.scenario_names[i] = sc.name
            self.notch[i] = sc.notch
            self.X[i] = initial_state(self.model, sc.initial_speed)
            kernel.observe(self.X[i], np.zeros(6), sc.notch, self.P, self.model.mdiag, self.fpos[i], self.fpar[i],
                           self.ftrans[i], self.out[i])
            self.steps[i] = 0
            self.prev_action[i] = 0.0
        idx_a = np.asarray(idx, dtype=np.int64)
        self.sensors.reset(idx_a, rngs, self.bogie_speed, self.wheel_speed, self.X[:, self.layout.torque])
        self.prev_creep[idx_a] = self.sensors.creep[idx_a]
        self.prev_mu[idx_a] = self.sensors.mu[idx_a]
        measured = self._measured_features()
        self.history[:, idx_a] = measured[idx_a]

    def _grow(self, k: int) -> None:
        k = max(k, 2 * self.K)
        pos = np.full((self.n, k), 1e30)
        par = np.repeat(self.fpar[:, -1:], k, axis=1)
        pos[:, :self.K], par[:, :self.K] = self.fpos, self.fpar
        self.fpos, self.fpar, self.K = pos, par, k

    # -- stepping -------------------------------------------------------------
    def check_actions(self, actions) -> np.ndarray:
        a = np.asarray(actions, dtype=np.float64)
        want = (6,) if self.n == 1 and a.ndim == 1 else (self.n, 6)
        if a.shape != want:
            raise ValueError(f"action must have shape {want}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action contains NaN or inf: {a.tolist()}")
        return np.clip(a.reshape(self.n, 6), -1.0, 1.0)

    def step(self, actions: np.ndarray, rngs: list[np.random.Generator], active: np.ndarray | None = None) -> None:
        """Advance every copy one control period with clipped actions (n, 6) in [-1, 1].

        Only copies in ``active`` (default all) draw sensor noise: the others are about to
        be reset, and must not consume their random streams."""
        comp = actions * self.max_torque
        if self.n < SERIAL_BELOW:
            # a few copies: serial calls beat the thread launch of the parallel kernel (same arithmetic)
            for i in range(self.n):
                kernel.advance_inplace(self.X[i], comp[i], int(self.notch[i]), self.n_sub, self.P, self.model.mats,
                                       self.model.mdiag, self.model.iflex, self.fpos[i], self.fpar[i],
                                       float(self.ftrans[i]), self.out[i])
        else:
            kernel.advance_batch(self.X, comp, self.notch, self.n_sub, self.P, self.model.mats, self.model.mdiag,
                                 self.model.iflex, self.fpos, self.fpar, self.ftrans, self.out)
        self.steps += 1
        self.prev_creep = self.sensors.creep.copy()
        self.prev_mu = self.sensors.mu.copy()
        idx = np.arange(self.n) if active is None else np.asarray(active, dtype=np.int64)
        self.sensors.update(idx, rngs, self.bogie_speed, self.wheel_speed, self.X[:, self.layout.torque])
        self.prev_action = actions.copy()
        self.history = np.roll(self.history, 1, axis=0)
        self.history[0] = self._measured_features()

    # -- observation ----------------------------------------------------------
    def _measured_features(self) -> np.ndarray:
        """Physical values of every observation entry, before scaling (n, n_obs)."""
        s = self.sensors
        cols = {
            "creep": s.creep,
            "creep_rate": (s.creep - self.prev_creep) / self.dt,
            "adhesion": s.mu,
            "adhesion_rate": (s.mu - self.prev_mu) / self.dt,
            "torque_ratio": self.X[:, self.layout.torque] / self.max_torque,
            "previous_action": self.prev_action,
            "power_density": s.power_density,
            "true_mu0": self.out[:, OUT_MU0],
        }
        per_axle = [cols[f] for f, _, _ in self.features]
        env_ratio = self.out[:, OUT_ENVELOPE].mean(axis=1) / self.max_torque
        scal = [s.radar.mean(axis=1), env_ratio, self.notch.astype(np.float64)]
        return np.concatenate(per_axle + [np.stack(scal, axis=1)], axis=1)

    def observation(self) -> np.ndarray:
        """Scaled observations (n, n_obs) float32; the previous action is never delayed."""
        raw = self.history[-1].copy()
        j = [f for f, _, _ in self.features].index("previous_action")
        raw[:, 6 * j:6 * j + 6] = self.prev_action
        return np.clip(raw / self.scales, -OBS_BOUND, OBS_BOUND).astype(np.float32)

    def decode(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        """Physical values by feature name from (…, n_obs) observations (clipped ones stay clipped)."""
        obs = np.asarray(obs, dtype=np.float64)
        phys = obs * self.scales
        out = {f: phys[..., 6 * k:6 * k + 6] for k, (f, _, _) in enumerate(self.features)}
        base = 6 * len(self.features)
        for k, (f, _, _) in enumerate(SCALAR_FEATURES):
            out[f] = phys[..., base + k]
        return out

    # -- reward and info -------------------------------------------------------
    def reward_terms(self) -> dict[str, np.ndarray]:
        f_env = envelope_force(self.speed, self.notch, self.cfg.params)
        thr = self.cfg.params.wear.type3_power_density
        pd = self.out[:, OUT_POWER_DENSITY]
        traction = traction_term(self.out[:, OUT_FORCE], f_env)
        wear = wear_term(pd, thr)
        return {"reward_traction": traction, "reward_wear": -self.cfg.wear_weight * wear, "wear": wear,
                "cost": threshold_cost(pd, thr), "envelope_force": f_env}

    def rewards(self, terms: dict[str, np.ndarray]) -> np.ndarray:
        if self.cfg.reward_mode == "vector":
            return np.stack([terms["reward_traction"], -terms["wear"]], axis=1)
        return terms["reward_traction"] + terms["reward_wear"]

    def info(self, terms: dict[str, np.ndarray] | None = None) -> dict[str, np.ndarray]:
        """Per-copy info arrays (first axis: copy)."""
        terms = terms if terms is not None else self.reward_terms()
        o = self.out
        ml = self.X[:, self.layout.mass_loss]
        seg = o[:, OUT_SEGMENT].astype(np.int64)
        cond = np.array([[names[k] for k in seg[i]] for i, names in enumerate(self.map_names)], dtype=object)
        info = {
            "tractive_force": o[:, OUT_FORCE].copy(), "creep": o[:, OUT_CREEP].copy(),
            "normal_force": o[:, OUT_NORMAL].copy(), "power_density": o[:, OUT_POWER_DENSITY].copy(),
            "wear_index": o[:, OUT_WEAR_INDEX].copy(), "mass_loss_rate": o[:, OUT_MASS_LOSS_RATE].copy(),
            "slip_velocity": o[:, OUT_SLIP].copy(), "axle_torque": o[:, OUT_TORQUE].copy(),
            "mu0": o[:, OUT_MU0].copy(), "axle_position": o[:, OUT_POSITION].copy(), "condition": cond,
            "mass_loss": ml.copy(), "total_mass_loss": ml.sum(axis=1),
            "total_tractive_force": o[:, OUT_FORCE].sum(axis=1), "speed": self.speed.copy(),
            "position": self.X[:, 0].copy(), "time": self.X[:, self.layout.time].copy(),
            "notch": self.notch.copy(), "scenario": np.array(self.scenario_names, dtype=object),
            "body_pitch": self.X[:, 2].copy(), "bogie_pitch": self.X[:, [5, 8]].copy(),
        }
        info.update({k: v.copy() for k, v in terms.items()})
        return info

    # -- named state ----------------------------------------------------------
    @property
    def speed(self) -> np.ndarray:
        """Car-body speed of each copy, m/s."""
        return self.X[:, self.layout.n_dof]

    @property
    def bogie_speed(self) -> np.ndarray:
        """Longitudinal speeds of the two bogie frames (n, 2), m/s."""
        n = self.layout.n_dof
        return self.X[:, [n + 3, n + 6]]

    @property
    def wheel_speed(self) -> np.ndarray:
        """Wheel angular speeds (n, 6), rad/s."""
        n = self.layout.n_dof
        return self.X[:, n + 10:n + 22:2]

