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
b (radar biases) and ε (wheel-diameter errors, plus a faulty tachometer's scale error on one axle
with probability ``tacho_fault_probability``) are drawn once per episode.  The
observed ``speed`` is the mean of the two radars.  ``measure`` below is that code, compiled (the
task step in ``loco_env/task_kernel.py`` calls it); ``SensorParams`` holds its parameters,
``pack`` puts them in the slots ``SP_*`` it reads, ``SensorState`` is its state for B copies.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from .physics.blocks import Blocks
from .physics.layout import AFTER_TORQUE
from .physics.multibody import AXLE_STRIDE, BOGIE_X_DOFS, SPIN0

# Sensor-parameter slots of the packed array ``measure`` reads (``pack``).
SENSOR_PARAMS = Blocks(
    ("enabled", 1, "0/1"), ("noise_rel", 1, "-"), ("noise_abs", 1, "m/s"), ("tacho", 1, "m/s"), ("tau", 1, "s"),
    ("vmin", 1, "m/s"), ("control_period", 1, "s"), ("r", 1, "m"), ("j", 1, "kg·m²"), ("area", 1, "mm²"))
(SP_ENABLED, SP_NOISE_REL, SP_NOISE_ABS, SP_TACHO, SP_TAU, SP_VMIN, SP_CONTROL_PERIOD, SP_R, SP_J,
 SP_AREA) = SENSOR_PARAMS.offsets()
N_SP = SENSOR_PARAMS.size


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
    tacho_fault_probability: float = 0.0
    """Probability per episode that one axle's tachometer is faulty, -: a wrong wheel diameter set
    after re-profiling, or a damaged tone wheel, reads that axle's speed with a scale error of
    ± ``tacho_fault_error`` on top of its diameter error (axle and sign drawn per episode; assumed)."""
    tacho_fault_error: float = 0.03
    """Scale error of a faulty tachometer, - (assumed; a 3 % diameter error is ≈ 33 mm on a 1.1 m wheel)."""
    observer_time_constant: float = 0.02
    """Filter time constant τ of the adhesion observer (eq. 3.24), s (assumed)."""
    min_speed: float = 0.1
    """Speed floor of the creep denominator, m/s (as the contact model)."""

    def __post_init__(self) -> None:
        for name in ("radar_noise_rel", "radar_noise_abs", "radar_bias_max", "tacho_resolution",
                     "wheel_diameter_error_max", "observer_time_constant", "min_speed", "tacho_fault_probability",
                     "tacho_fault_error"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"SensorParams.{name} must be finite and >= 0, got {v!r}")
        if self.radar_bias_max >= 0.1 or self.wheel_diameter_error_max >= 0.1:
            raise ValueError("SensorParams bias / diameter errors must be < 0.1 (10 %)")
        if not (isinstance(self.latency_steps, (int, np.integer)) and 0 <= self.latency_steps <= 100):
            raise ValueError(f"SensorParams.latency_steps must be an integer in [0, 100], got "
                             f"{self.latency_steps!r}")
        if self.tacho_fault_probability > 1.0 or self.tacho_fault_error >= 0.1:
            raise ValueError(f"SensorParams.tacho_fault_probability must lie in [0, 1] and tacho_fault_error below "
                             f"0.1, got {self.tacho_fault_probability!r}, {self.tacho_fault_error!r}")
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


def pack(s: SensorParams, control_period: float, wheel_radius: float, axle_inertia: float,
         contact_area: float) -> np.ndarray:
    """The parameters ``measure`` reads, in the slots ``SP_*``: ``s``, the control period (s), the
    wheel radius (m), the axle's rotational inertia (kg·m²) and the nominal contact area (mm²)."""
    sp = np.zeros(N_SP)
    sp[[SP_ENABLED, SP_NOISE_REL, SP_NOISE_ABS, SP_TACHO, SP_TAU, SP_VMIN]] = (
        float(s.enabled), s.radar_noise_rel, s.radar_noise_abs, s.tacho_resolution, s.observer_time_constant,
        s.min_speed)
    sp[[SP_CONTROL_PERIOD, SP_R, SP_J, SP_AREA]] = (control_period, wheel_radius, axle_inertia, contact_area)
    return sp


class SensorState(NamedTuple):
    """Sensor and observer state of B copies."""

    bias: np.ndarray        # (B, 2) radar scale biases, -
    diam: np.ndarray        # (B, 6) wheel-diameter errors, -
    v_wheel: np.ndarray     # (B, 6) measured wheel surface speeds, m/s
    accel: np.ndarray       # (B, 6) filtered wheel angular accelerations, rad/s²
    radar: np.ndarray       # (B, 2) measured bogie speeds, m/s
    creep: np.ndarray       # (B, 6) measured creep, -
    mu: np.ndarray          # (B, 6) observer adhesion estimate, -
    prev_creep: np.ndarray  # (B, 6) measured creep one period earlier
    prev_mu: np.ndarray     # (B, 6)
    z: np.ndarray           # (B, NZ) standard normals drawn ahead for the radar noise
    z_used: np.ndarray      # (B,) int64 normals consumed


@njit(cache=True)
def measure(i, first, x, n, ss, sp, q_static):
    """New measurements of copy i from its state x (the equations above; thesis eq. 3.24); ``first``:
    the reset, where the wheel acceleration filter does not update."""
    r = sp[SP_R]
    dt = sp[SP_CONTROL_PERIOD]
    for k in range(2):
        v = x[n + BOGIE_X_DOFS[k]]
        if sp[SP_ENABLED] > 0.0:
            sd = sp[SP_NOISE_REL] * abs(v) + sp[SP_NOISE_ABS]
            noise = 0.0 + sd * ss.z[i, ss.z_used[i]]
            ss.z_used[i] += 1
            ss.radar[i, k] = v * (1.0 + ss.bias[i, k]) + noise
        else:
            ss.radar[i, k] = v
    gain = dt / (sp[SP_TAU] + dt)
    q = sp[SP_TACHO]
    for j in range(6):
        om = x[n + SPIN0 + AXLE_STRIDE * j]
        if sp[SP_ENABLED] > 0.0:
            vw = om * r * (1.0 + ss.diam[i, j])
            if q > 0.0:
                vw = q * np.rint(vw / q)
        else:
            vw = om * r
        if not first:
            raw = (vw - ss.v_wheel[i, j]) / (r * dt)
            ss.accel[i, j] += gain * (raw - ss.accel[i, j])
        ss.v_wheel[i, j] = vw
        va = ss.radar[i, j // 3]
        ss.creep[i, j] = (vw - va) / max(abs(va), sp[SP_VMIN])
        ss.mu[i, j] = (x[2 * n + AFTER_TORQUE + j] - sp[SP_J] * ss.accel[i, j]) / r / q_static[j]
