"""Common machinery of the baseline controllers: SB3's predictor protocol over a batch.

A controller sees only the observation (decoded to physical units through the env's
documented scales), keeps per-copy memories (integrators, previous values) that reset
where ``episode_start`` is true, and returns per-axle torque compensations in N·m at the
axle, converted to actions by the env's action scale (``max_torque``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class EnvContext:
    """What a controller needs to know about the env (all from its documented API)."""

    decode: Any                # obs (B, n) -> dict of physical arrays
    max_torque: float          # N·m at the axle per unit action
    dt: float                  # control period, s
    wheel_radius: float        # m
    inertia: float             # wheelset + reflected drive inertia J, kg·m²
    static_load: np.ndarray    # (6,) N, static axle loads
    train_mass: float          # locomotive + trailing mass, kg
    privileged: bool
    params: Any                # ModelParams (the oracle's contact model)

    @classmethod
    def of(cls, env) -> "EnvContext":
        """From a single env, a Gymnasium vector env, an SB3 adapter or any wrapper of them."""
        base = getattr(env, "venv", None)
        if base is not None and hasattr(base, "task"):
            env = base
        env = getattr(env, "unwrapped", env)
        task = getattr(env, "task", None)
        if task is None:
            raise ValueError(f"{env!r} is not a LocoTraction env (no task)")
        p = task.cfg.params
        return cls(task.decode, task.max_torque, task.dt, p.loco.wheel_radius, p.loco.axle_inertia,
                   task.physics.static_loads, p.loco.total_mass + p.train.mass, task.cfg.privileged, p)


class Controller:
    """Base class: subclasses implement ``_reset(mask)`` and ``_control(x) -> comp (B, 6) N·m``."""

    name = "controller"

    def __init__(self, env) -> None:
        self.ctx = EnvContext.of(env)
        self.n = 0

    # -- SB3 predictor protocol ------------------------------------------------
    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        obs = obs[None] if single else obs
        b = obs.shape[0]
        if b != self.n:
            self.n = b
            self._allocate(b)
            self._reset(np.ones(b, bool))
        elif episode_start is not None:
            start = np.asarray(episode_start, dtype=bool).reshape(b)
            if start.any():
                self._reset(start)
        comp = self._control(self.ctx.decode(obs))
        action = np.clip(comp / self.ctx.max_torque, -1.0, 1.0).astype(np.float32)
        return (action[0] if single else action), state

    def reset(self) -> None:
        """Forget all memories (the next call re-initialises)."""
        self.n = 0

    # -- to implement ----------------------------------------------------------
    def _allocate(self, b: int) -> None:
        pass

    def _reset(self, mask: np.ndarray) -> None:
        pass

    def _control(self, x: dict[str, np.ndarray]) -> np.ndarray:
        raise NotImplementedError


class NotchOnly(Controller):
    """``notch``: no compensation, the driver's notch alone."""

    name = "notch"

    def _control(self, x):
        return np.zeros_like(x["creep"])


class ThresholdPI:
    """PI on e = reference − measurement, active only while e < 0 (eq. 3.27): the integral
    runs from the threshold crossing t1 and restarts at the next crossing."""

    def __init__(self, kp: float, ki: float, dt: float) -> None:
        self.kp, self.ki, self.dt = kp, ki, dt
        self.integral = np.zeros((0, 6))

    def allocate(self, shape) -> None:
        self.integral = np.zeros(shape)

    def reset(self, mask) -> None:
        self.integral[mask] = 0.0

    def __call__(self, e: np.ndarray) -> np.ndarray:
        active = e < 0
        self.integral = np.where(active, self.integral + e * self.dt, 0.0)
        return np.where(active, self.kp * e + self.ki * self.integral, 0.0)


class CreepTracker:
    """Holds each axle at a creep reference: observer feed-forward r F̂ plus a PI whose
    gains are scheduled with speed so that the closed creep loop has time constant
    ``tau`` at any speed and control period (wheel dynamics ds/dt ≈ r ΔT / (J V)):
        T = r F̂ + (J V / (r τ)) (e + ∫e dt / τ_i),   e = s_ref − s.
    Not from the thesis: the classical tracking loop of the MAT and oracle baselines."""

    def __init__(self, ctx: EnvContext, tau: float = 0.05, tau_i: float = 0.5) -> None:
        if tau < 2 * ctx.dt:
            tau = 2 * ctx.dt  # a discrete loop cannot be faster than a few periods
        self.ctx, self.tau, self.tau_i = ctx, tau, tau_i
        self.integral = np.zeros((0, 6))

    def allocate(self, shape) -> None:
        self.integral = np.zeros(shape)

    def reset(self, mask) -> None:
        self.integral[mask] = 0.0

    def __call__(self, x: dict[str, np.ndarray], s_ref: np.ndarray, feedforward: np.ndarray | None = None):
        c = self.ctx
        e = s_ref - x["creep"]
        v = np.maximum(np.repeat(x["speed"][:, None], 6, axis=1), 0.5)
        gain = c.inertia * v / (c.wheel_radius * self.tau)
        ff = x["adhesion"] * c.static_load * c.wheel_radius if feedforward is None else feedforward
        env_torque = np.repeat(x["envelope_ratio"][:, None], 6, axis=1) * c.max_torque
        torque = ff + gain * (e + self.integral / self.tau_i)
        # integrate only while the drive is not saturated (anti-windup)
        free = (torque > 0) & (torque < env_torque)
        self.integral = np.clip(self.integral + np.where(free, e * c.dt, 0.0), -0.05, 0.05)
        return np.clip(torque, 0.0, env_torque) - env_torque
