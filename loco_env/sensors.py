"""What the locomotive can measure: ground-speed radars, axle tachometers and an
adhesion observer (thesis §3.3.2, eq. 3.24), batched over B copies.

One Doppler radar on each bogie frame (k = 1, 2; the bogies oscillate against the car
body on their traction links, so a body-mounted radar would see that motion as creep).
Per control period k (dt s), for axle j on bogie k:
    V_mk     = V_k (1 + b_k) + n_k,     n_k ~ N(0, σ_rel |V_k| + σ_abs)     radar
    v_wj     = q · round(ω_j r (1 + ε_j) / q)                               tachometer
    s_j      = (v_wj − V_mk) / max(|V_mk|, v_min)                           measured creep
    ω̇_f      = ω̇_f + dt/(τ + dt) · ((v_wj,k − v_wj,k−1)/(r dt) − ω̇_f)      filtered wheel accel.
    F̂_j      = (T_j − J ω̇_f) / r ,   μ̂_j = F̂_j / Q_j,static                 eq. 3.24
    (P/A)_j  = |F̂_j / 2 · (v_wj − V_m)| / A_nominal                         per wheel, W/mm²
b (radar biases) and ε (wheel-diameter errors) are drawn once per episode.  The
observed ``speed`` is the mean of the two radars.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SensorParams:
    """Sensor model; ``enabled=False`` gives exact measurements (no noise, bias,
    quantisation or diameter error; latency still applies)."""

    enabled: bool = True
    radar_noise_rel: float = 1e-3
    """Radar speed noise, standard deviation relative to |V|, - (Doppler radar ~0.1 %, assumed)."""
    radar_noise_abs: float = 0.005
    """Radar speed noise floor, standard deviation, m/s (assumed)."""
    radar_bias_max: float = 2e-3
    """Radar scale bias drawn U(−b, b) per episode, - (assumed)."""
    tacho_resolution: float = 1e-3
    """Wheel-surface-speed quantisation of the tachometer, m/s (interpolating encoder, assumed)."""
    wheel_diameter_error_max: float = 1e-3
    """Per-axle wheel-diameter error drawn U(−e, e) per episode, - (assumed)."""
    latency_steps: int = 0
    """Measurement delay in control periods, -."""
    observer_time_constant: float = 0.02
    """Filter time constant τ of the adhesion observer (eq. 3.24), s (assumed)."""
    min_speed: float = 0.1
    """Speed floor of the creep denominator, m/s (as the contact model)."""

    def __post_init__(self) -> None:
        for name in ("radar_noise_rel", "radar_noise_abs", "radar_bias_max", "tacho_resolution",
                     "wheel_diameter_error_max", "observer_time_constant", "min_speed"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"SensorParams.{name} must be finite and >= 0, got {v!r}")
        if self.radar_bias_max >= 0.1 or self.wheel_diameter_error_max >= 0.1:
            raise ValueError("SensorParams bias / diameter errors must be < 0.1 (10 %)")
        if not (isinstance(self.latency_steps, (int, np.integer)) and 0 <= self.latency_steps <= 100):
            raise ValueError(f"SensorParams.latency_steps must be an integer in [0, 100], got "
                             f"{self.latency_steps!r}")
        if self.min_speed <= 0:
            raise ValueError(f"SensorParams.min_speed must be > 0, got {self.min_speed!r}")

    @classmethod
    def coerce(cls, value: "SensorParams | dict | bool | None") -> "SensorParams":
        """From an instance, a dict of fields, a bool (enabled) or None (defaults)."""
        if value is None:
            return cls()
        if isinstance(value, cls):
            return value
        if isinstance(value, (bool, np.bool_)):
            return cls(enabled=bool(value))
        if isinstance(value, dict):
            unknown = set(value) - set(cls.__dataclass_fields__)
            if unknown:
                raise ValueError(f"unknown SensorParams fields {sorted(unknown)}; valid: "
                                 f"{sorted(cls.__dataclass_fields__)}")
            return cls(**value)
        raise ValueError(f"sensors must be SensorParams, dict, bool or None, got {value!r}")


class SensorBank:
    """Sensor and observer state of B copies: arrays (B, 6) per axle, (B,) per copy."""

    def __init__(self, n: int, params: SensorParams, dt: float, wheel_radius: float, inertia: float,
                 static_loads: np.ndarray, contact_area_mm2: float) -> None:
        self.p = params
        self.dt = dt
        self.r = wheel_radius
        self.J = inertia
        self.q_static = np.asarray(static_loads, dtype=np.float64)
        self.area = contact_area_mm2
        self.bias = np.zeros((n, 2))
        self.diam = np.zeros((n, 6))
        self.v_wheel = np.zeros((n, 6))
        self.accel = np.zeros((n, 6))
        self.radar = np.zeros((n, 2))
        self.creep = np.zeros((n, 6))
        self.mu = np.zeros((n, 6))

    def reset(self, idx: np.ndarray, rngs: list[np.random.Generator], speed: np.ndarray,
              wheel_speed: np.ndarray, torque: np.ndarray) -> None:
        """Draw the episode errors of copies ``idx`` and start their filters at rest.
        speed: bogie speeds (B, 2), m/s; wheel_speed (B, 6), rad/s; torque (B, 6), N·m."""
        p = self.p
        for i in idx:
            if p.enabled:
                self.bias[i] = rngs[i].uniform(-p.radar_bias_max, p.radar_bias_max, 2)
                self.diam[i] = rngs[i].uniform(-p.wheel_diameter_error_max, p.wheel_diameter_error_max, 6)
            else:
                self.bias[i], self.diam[i] = 0.0, 0.0
        self.accel[idx] = 0.0
        self._measure(idx, rngs, speed[idx], wheel_speed[idx], torque[idx], first=True)

    def update(self, idx: np.ndarray, rngs: list[np.random.Generator], speed: np.ndarray,
               wheel_speed: np.ndarray, torque: np.ndarray) -> None:
        """New measurements of copies ``idx`` after one control period."""
        self._measure(idx, rngs, speed[idx], wheel_speed[idx], torque[idx], first=False)

    def _measure(self, idx, rngs, speed, wheel_speed, torque, first):
        p = self.p
        if p.enabled:
            sd = p.radar_noise_rel * np.abs(speed) + p.radar_noise_abs
            noise = np.array([rngs[i].normal(0.0, sd[k]) for k, i in enumerate(idx)]).reshape(-1, 2)
            v_m = speed * (1.0 + self.bias[idx]) + noise
            vw = wheel_speed * self.r * (1.0 + self.diam[idx])
            if p.tacho_resolution > 0:
                vw = p.tacho_resolution * np.round(vw / p.tacho_resolution)
        else:
            v_m = np.asarray(speed, dtype=np.float64)
            vw = wheel_speed * self.r
        if not first:
            raw = (vw - self.v_wheel[idx]) / (self.r * self.dt)
            self.accel[idx] += self.dt / (p.observer_time_constant + self.dt) * (raw - self.accel[idx])
        self.v_wheel[idx] = vw
        self.radar[idx] = v_m
        v_axle = np.repeat(v_m, 3, axis=1)
        self.creep[idx] = (vw - v_axle) / np.maximum(np.abs(v_axle), p.min_speed)
        self.mu[idx] = (torque - self.J * self.accel[idx]) / self.r / self.q_static

    @property
    def power_density(self) -> np.ndarray:
        """Estimated per-wheel frictional power density, W/mm² (B, 6)."""
        slip = self.v_wheel - np.repeat(self.radar, 3, axis=1)
        return np.abs(0.5 * self.mu * self.q_static * slip) / self.area
