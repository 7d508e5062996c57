"""Reward: traction against frictional power density (rail wear), batched over copies.

    traction = Σ_j F_j / F_env(V, notch)                   (0 when |F_env| < 1 kN, i.e. coasting)
    wear     = mean_j [ p_j + κ · max(0, p_j − 1) ],  p_j = (P/A)_j / 34 W/mm²
    reward   = traction − wear_weight · wear
    cost     = (number of axles with P/A > 34 W/mm²) / 6          (constrained RL)

F_j: true creep force of axle j (N); F_env: the notch envelope at the car-body speed
(what the drive offers); (P/A)_j: true per-wheel frictional power density; 34 W/mm²:
the thesis' Type II/III boundary (§3.4).  κ = 3 makes wear beyond the boundary four
times as costly per W/mm² (heavier above it).

Default wear_weight = 0.2: with it the reward-optimal creep on the quasi-static Polach
curve at 10 km/h, notch 8, gives up 4.4 % of the feasible force on dry rail and 11.6 %
on FM rail (the thesis' wear controller: 4 % and 11 %, §4.3.2), while at 50 and 120 km/h
on dry and wet rail the envelope binds first and the optimum is full traction (the
thesis finds neither controller active there).  ``python -m loco_env.reward`` prints the
table behind this choice.
"""
from __future__ import annotations

import numpy as np

from .params import ModelParams
from .physics.drive import tractive_envelope_numpy

DEFAULT_WEAR_WEIGHT = 0.2
EXCESS_FACTOR = 3.0
MIN_ENVELOPE_FORCE = 1e3  # N


def traction_term(force: np.ndarray, envelope: np.ndarray) -> np.ndarray:
    """Σ_j F_j / F_env per copy; force (B, 6) N, envelope (B,) N."""
    total = force.sum(axis=-1)
    ok = np.abs(envelope) >= MIN_ENVELOPE_FORCE
    return np.where(ok, total / np.where(ok, envelope, 1.0), 0.0)


def wear_term(power_density: np.ndarray, threshold: float) -> np.ndarray:
    """mean_j [p + κ max(0, p − 1)], p = (P/A)/threshold; power_density (B, 6) W/mm²."""
    p = power_density / threshold
    return (p + EXCESS_FACTOR * np.maximum(p - 1.0, 0.0)).mean(axis=-1)


def axle_rewards(force: np.ndarray, power_density: np.ndarray, envelope: np.ndarray, wear_weight: float,
                 threshold: float) -> np.ndarray:
    """Each axle's share of the reward, (B, 6): F_j / F_env − (wear_weight / 6)(p_j + κ max(0, p_j − 1));
    the row sums are the env's reward.  force (B, 6) N, power_density (B, 6) W/mm², envelope (B,) N."""
    envelope = np.asarray(envelope, dtype=np.float64)
    ok = np.abs(envelope) >= MIN_ENVELOPE_FORCE
    traction = np.where(ok[:, None], np.asarray(force) / np.where(ok, envelope, 1.0)[:, None], 0.0)
    p = np.asarray(power_density) / threshold
    return traction - wear_weight / 6.0 * (p + EXCESS_FACTOR * np.maximum(p - 1.0, 0.0))


def threshold_cost(power_density: np.ndarray, threshold: float) -> np.ndarray:
    """Fraction of axles above the P/A threshold, per copy."""
    return (power_density > threshold).mean(axis=-1)


def envelope_force(speed: np.ndarray, notch: np.ndarray, params: ModelParams) -> np.ndarray:
    """Locomotive notch envelope (N) at each copy's speed (m/s) and notch."""
    out = np.empty(len(speed))
    for n in np.unique(notch):
        m = notch == n
        out[m] = tractive_envelope_numpy(speed[m], int(n), params.drive)
    return out


def quasi_static_table(wear_weight: float = DEFAULT_WEAR_WEIGHT, params: ModelParams | None = None):
    """Rows (condition, km/h, optimal creep, force / best feasible force, p at optimum)."""
    from .params import CONDITIONS
    from .physics.contact import polach_force_numpy
    params = params or ModelParams()
    c = params.contact
    area = np.pi * c.semi_axis_a * c.semi_axis_b * 1e6
    q = params.loco.weight / 6
    s = np.linspace(0.0, 0.3, 6001)
    rows = []
    for cond in ("dry", "wet", "fm", "oil"):
        for kmh in (10.0, 50.0, 120.0):
            v = kmh / 3.6
            f_env = float(tractive_envelope_numpy(v, 8, params.drive))
            f = 2 * polach_force_numpy(s, v, q / 2, CONDITIONS[cond], c)
            p = np.abs(0.5 * f * s * v) / area
            over = f > f_env / 6
            stop = int(np.argmax(over)) if over.any() else s.size
            r = f[:stop] / f_env - wear_weight / 6 * wear_term(p[:stop, None], params.wear.type3_power_density)
            j = int(np.argmax(r))
            rows.append((cond, kmh, float(s[j]), float(f[j] / f[:stop].max()), float(p[j])))
    return rows


if __name__ == "__main__":
    print(f"wear_weight = {DEFAULT_WEAR_WEIGHT}, κ = {EXCESS_FACTOR}, notch 8, static axle load")
    print("| condition | km/h | reward-optimal creep | force / best feasible | P/A (W/mm²) |")
    print("|---|---|---|---|---|")
    for cond, kmh, s, frac, p in quasi_static_table():
        print(f"| {cond} | {kmh:.0f} | {s:.4f} | {frac:.3f} | {p:.1f} |")
