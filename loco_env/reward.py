"""Reward: traction against frictional power density (rail wear), batched over copies.

    traction = Σ_j F_j / F_env(V, notch)                   (0 when |F_env| < 1 kN, i.e. coasting)
    wear     = mean_j [ p_j + κ · max(0, p_j − 1) ],  p_j = (P/A)_j / 34 W/mm²
    reward   = traction − wear_weight · wear
    cost     = (number of axles with P/A > 34 W/mm²) / 6          (constrained RL)

F_j: true creep force of axle j (N); F_env: the notch envelope at the car-body speed
(what the drive offers); (P/A)_j: true per-wheel frictional power density; 34 W/mm²:
the thesis' Type II/III boundary (§3.4).  κ = 3 makes wear beyond the boundary four
times as costly per W/mm² (heavier above it).

The same formula as named terms (``REWARD_TERMS``, weights ``term_weights``), each term's value
an ``info`` entry: reward = 1 · traction − wear_weight · mean_j p_j − κ wear_weight ·
mean_j max(0, p_j − 1) + 0 · cost (``info``: ``reward_traction``, ``wear_base``, ``wear_excess``,
``cost``).  The env computes its reward as traction + reward_wear with reward_wear =
−wear_weight · wear and wear = wear_base + κ · wear_excess (the arithmetic the published
versions were recorded with); the weighted sum of the terms equals it to rounding.

Default wear_weight = 0.2: with it the reward-optimal creep on the quasi-static Polach
curve at 10 km/h, notch 8, gives up 4.4 % of the feasible force on dry rail and 11.6 %
on FM rail (the thesis' wear controller: 4 % and 11 %, §4.3.2), while at 50 and 120 km/h
on dry and wet rail the envelope binds first and the optimum is full traction (the
thesis finds neither controller active there).  ``python -m loco_env.reward`` prints the
table behind this choice.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, NamedTuple

import numpy as np
from numba import njit

from .params import ModelParams
from .physics.blocks import Blocks
from .physics.drive import tractive_envelope_numpy

DEFAULT_WEAR_WEIGHT = 0.2
EXCESS_FACTOR = 3.0
MIN_ENVELOPE_FORCE = 1e3  # N

# Reward-parameter slots of the packed array the compiled step reads (``pack``).
REWARD_PARAMS = Blocks(("wear_weight", 1, "-"), ("threshold", 1, "W/mm²"), ("excess", 1, "-"),
                       ("min_envelope", 1, "N"))
RP_WEAR_WEIGHT, RP_THRESHOLD, RP_EXCESS, RP_MIN_ENVELOPE = REWARD_PARAMS.offsets()
N_RP = REWARD_PARAMS.size


def pack(wear_weight: float, threshold: float) -> np.ndarray:
    """The reward parameters as the compiled step reads them (slots ``RP_*``); threshold W/mm²."""
    rp = np.zeros(N_RP)
    rp[[RP_WEAR_WEIGHT, RP_THRESHOLD, RP_EXCESS, RP_MIN_ENVELOPE]] = (wear_weight, threshold, EXCESS_FACTOR,
                                                                      MIN_ENVELOPE_FORCE)
    return rp


# -- the terms: one table of names, weights, units and meanings --------------------------------------
@dataclass(frozen=True)
class RewardTerm:
    """One named term of the reward: its value is ``info[info_key]`` (per copy), its weight in the
    reward ``fixed + per_wear_weight · wear_weight`` (``weight``)."""

    name: str
    info_key: str
    fixed: float
    per_wear_weight: float
    unit: str
    meaning: str

    def weight(self, wear_weight: float) -> float:
        return self.fixed + self.per_wear_weight * wear_weight

    @property
    def weight_text(self) -> str:
        """The weight as the documentation writes it ("1", "−wear_weight", "−3 · wear_weight", "0")."""
        if self.per_wear_weight == 0.0:
            return f"{self.fixed:g}"
        k = abs(self.per_wear_weight)
        text = ("−" if self.per_wear_weight < 0 else "") + ("" if k == 1.0 else f"{k:g} · ") + "wear_weight"
        return text if self.fixed == 0.0 else f"{self.fixed:g} {text}"


REWARD_TERMS: tuple[RewardTerm, ...] = (
    RewardTerm("traction", "reward_traction", 1.0, 0.0, "-",
               "Σ_j F_j / F_env(V, notch): creep force over the notch envelope (0 while coasting)"),
    RewardTerm("wear", "wear_base", 0.0, -1.0, "-",
               "mean_j p_j, p_j = (P/A)_j / {threshold:g} W/mm² (the Type II/III boundary)"),
    RewardTerm("excess", "wear_excess", 0.0, -EXCESS_FACTOR, "-",
               "mean_j max(0, p_j − 1): power density beyond the boundary"),
    RewardTerm("cost", "cost", 0.0, 0.0, "-",
               "share of axles with P/A > {threshold:g} W/mm² (the constrained-RL cost, not in the reward)"),
)


def term_weights(wear_weight: float = DEFAULT_WEAR_WEIGHT) -> dict[str, float]:
    """Each term's weight in the reward at ``wear_weight``, by term name."""
    return {t.name: t.weight(wear_weight) for t in REWARD_TERMS}


def weighted_sum(values: Mapping[str, np.ndarray], wear_weight: float) -> np.ndarray:
    """Σ_k weight_k · term_k from term values keyed by their ``info`` keys (an env's ``info``, or
    ``reward_terms_numpy``'s dict): the reward, to rounding."""
    return sum(t.weight(wear_weight) * np.asarray(values[t.info_key], dtype=np.float64) for t in REWARD_TERMS)


def terms_markdown(threshold: float | None = None) -> str:
    """``REWARD_TERMS`` as the markdown table of docs/environment.md (tests/test_reward.py checks it);
    threshold W/mm² (default: ``WearParams.type3_power_density``)."""
    threshold = ModelParams().wear.type3_power_density if threshold is None else threshold
    rows = ["| term | `info` key | weight | unit | meaning |", "|---|---|---|---|---|"]
    rows += [f"| {t.name} | `{t.info_key}` | {t.weight_text} | {t.unit} | {t.meaning.format(threshold=threshold)} |"
             for t in REWARD_TERMS]
    return "\n".join(rows)


# -- the formula, twice: compiled for the env step, NumPy for scripts and tests (tested equal) ----------
# The compiled step's outputs, in order: info keys (task_kernel.INFO); the reward is the first plus the third.
REWARD_OUTPUTS = ("reward_traction", "wear", "reward_wear", "cost", "wear_base", "wear_excess")


@njit(cache=True)
def reward_terms(force, power_density, f_env, rp):
    """``REWARD_OUTPUTS`` of one copy: force (6,) N, power_density (6,) W/mm², f_env the notch
    envelope N, rp from ``pack``.  The env's reward is traction + reward_wear."""
    total_f = 0.0
    for j in range(6):
        total_f += force[j]
    traction = total_f / f_env if abs(f_env) >= rp[RP_MIN_ENVELOPE] else 0.0
    wear = 0.0
    base = 0.0
    excess = 0.0
    above = 0.0
    thr = rp[RP_THRESHOLD]
    for j in range(6):
        p = power_density[j] / thr
        e = max(p - 1.0, 0.0)
        wear += p + rp[RP_EXCESS] * e
        base += p
        excess += e
        if power_density[j] > thr:
            above += 1.0
    wear = wear / 6.0
    return traction, wear, -rp[RP_WEAR_WEIGHT] * wear, above / 6.0, base / 6.0, excess / 6.0


def reward_terms_numpy(force: np.ndarray, power_density: np.ndarray, envelope: np.ndarray, wear_weight: float,
                       threshold: float) -> dict[str, np.ndarray]:
    """``reward_terms`` for B copies: force (B, 6) N, power_density (B, 6) W/mm², envelope (B,) N →
    each of ``REWARD_OUTPUTS`` and ``reward`` (B,)."""
    traction = traction_shares(np.asarray(force).sum(axis=-1, keepdims=True), envelope)[:, 0]  # Σ F / F_env
    p, excess = axle_terms(power_density, threshold)
    wear = wear_term(power_density, threshold)
    return {"reward_traction": traction, "wear": wear, "reward_wear": -wear_weight * wear,
            "cost": cost_term(power_density, threshold), "wear_base": p.mean(axis=-1),
            "wear_excess": excess.mean(axis=-1), "reward": traction - wear_weight * wear}


def cost_term(power_density: np.ndarray, threshold: float) -> np.ndarray:
    """Share of axles with P/A > threshold (the last axis): the constrained-RL cost."""
    return (np.asarray(power_density) > threshold).mean(axis=-1)


def wear_term(power_density: np.ndarray, threshold: float) -> np.ndarray:
    """mean_j [p + κ max(0, p − 1)], p = (P/A)/threshold; power_density (..., 6) W/mm²."""
    return (axle_wear(power_density, threshold)).mean(axis=-1)


def axle_terms(power_density: np.ndarray, threshold: float) -> tuple[np.ndarray, np.ndarray]:
    """Each axle's p = (P/A)/threshold and its excess max(0, p − 1) (the terms wear and excess before the mean)."""
    p = np.asarray(power_density) / threshold
    return p, np.maximum(p - 1.0, 0.0)


def axle_wear(power_density: np.ndarray, threshold: float) -> np.ndarray:
    """Each axle's p + κ max(0, p − 1), p = (P/A)/threshold (the wear term before the mean)."""
    p, excess = axle_terms(power_density, threshold)
    return p + EXCESS_FACTOR * excess


def traction_shares(force: np.ndarray, envelope: np.ndarray) -> np.ndarray:
    """Each axle's F_j / F_env, (B, 6) (0 where |F_env| < ``MIN_ENVELOPE_FORCE``: coasting)."""
    envelope = np.asarray(envelope, dtype=np.float64)
    ok = np.abs(envelope) >= MIN_ENVELOPE_FORCE
    return np.where(ok[:, None], np.asarray(force) / np.where(ok, envelope, 1.0)[:, None], 0.0)


def axle_reward_shares(traction: np.ndarray, power_density: np.ndarray, wear_weight: float,
                       threshold: float) -> np.ndarray:
    """traction_j − (wear_weight / 6)(p_j + κ max(0, p_j − 1)): axle j's share of the reward from its
    traction share F_j / F_env and its P/A (W/mm²)."""
    return traction - wear_weight / 6.0 * axle_wear(power_density, threshold)


def axle_rewards(force: np.ndarray, power_density: np.ndarray, envelope: np.ndarray, wear_weight: float,
                 threshold: float) -> np.ndarray:
    """Each axle's share of the reward, (B, 6): F_j / F_env − (wear_weight / 6)(p_j + κ max(0, p_j − 1));
    the row sums are the env's reward.  force (B, 6) N, power_density (B, 6) W/mm², envelope (B,) N."""
    return axle_reward_shares(traction_shares(force, envelope), power_density, wear_weight, threshold)


def quasi_static_power_density(force: np.ndarray, creep: np.ndarray, speed: np.ndarray, contact) -> np.ndarray:
    """P/A (W/mm²) of one wheel of an axle with creep force ``force`` (N, both wheels) at ``creep`` and
    ``speed`` (m/s) on the quasi-static curve: |F/2 · s · max(V, v_min)| / A (``contact``: ContactParams)."""
    return np.abs(0.5 * force * creep * np.maximum(speed, contact.min_speed)) / contact.nominal_area_mm2


def envelope_force(speed: np.ndarray, notch: np.ndarray, params: ModelParams) -> np.ndarray:
    """Locomotive notch envelope (N) at each copy's speed (m/s) and notch."""
    out = np.empty(len(speed))
    for n in np.unique(notch):
        m = notch == n
        out[m] = tractive_envelope_numpy(speed[m], int(n), params.drive)
    return out


class QuasiStaticOptimum(NamedTuple):
    """The reward-optimal operating point of one axle on the quasi-static Polach curve."""

    creep: np.ndarray     # -, the optimal creep (just above the crossing where the envelope binds)
    force: np.ndarray     # N per axle, its creep force (the axle's envelope share where that binds)
    binds: np.ndarray     # 1.0 where the envelope, not the reward, sets the optimum, else 0.0
    feasible: np.ndarray  # N per axle, the largest force the curve gives within the share


def quasi_static_optimum(creep: np.ndarray, speed: np.ndarray, axle_load: np.ndarray, condition, notch: int,
                         wear_weight: float, params: ModelParams) -> QuasiStaticOptimum:
    """argmax over the creep grid (last axis) of F(s)/F_env − (wear_weight/6) g(P/A(s)) subject to
    F(s) ≤ F_env/6: the env's reward per axle, on the quasi-static two-wheel Polach force F(s) at
    ``axle_load`` (N) and ``speed`` (m/s), P/A = |F/2 · s · max(V, v_min)| / A.  ``speed`` and
    ``axle_load`` broadcast against each other with a trailing axis of length 1 (the creep's);
    copies with no tractive envelope get zeros.  ``condition``: a ``ContactCondition`` or the blend
    ``track.RailUnderAxle`` the simulator holds under an axle.  Used by the oracle (its lookup tables)
    and by ``quasi_static_table``."""
    from .track import wheel_force_numpy
    c = params.contact
    speed, axle_load = np.asarray(speed, dtype=np.float64), np.asarray(axle_load, dtype=np.float64)
    f_env = tractive_envelope_numpy(np.ravel(speed), notch, params.drive).reshape(speed.shape) * np.ones_like(axle_load)
    f = 2 * wheel_force_numpy(creep, speed, axle_load / 2, condition, c)
    pd = quasi_static_power_density(f, creep, speed, c)
    over = f > f_env / 6
    stop = np.where(over.any(axis=-1), np.argmax(over, axis=-1), f.shape[-1])  # first creep above the share
    stop = np.maximum(stop, 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = axle_reward_shares(f / np.where(f_env > 0, f_env, np.inf), pd, wear_weight, params.wear.type3_power_density)
    inside = np.arange(f.shape[-1]) < stop[..., None]
    r = np.where(inside, r, -np.inf)
    best = np.argmax(r, axis=-1)
    binds = (best == stop - 1) & (stop < f.shape[-1])
    # the envelope binds: ask for the creep just above the crossing, i.e. full envelope
    s_opt = np.where(binds, creep[np.minimum(stop, f.shape[-1] - 1)], creep[best])
    f_opt = np.where(binds, f_env[..., 0] / 6, np.take_along_axis(f, best[..., None], axis=-1)[..., 0])
    feasible = np.where(over.any(axis=-1), f_env[..., 0] / 6, f.max(axis=-1))
    live = f_env[..., 0] > 0
    return QuasiStaticOptimum(np.where(live, s_opt, 0.0), np.where(live, f_opt, 0.0),
                              np.where(live & binds, 1.0, 0.0), np.where(live, feasible, 0.0))


def quasi_static_table(wear_weight: float = DEFAULT_WEAR_WEIGHT, params: ModelParams | None = None):
    """Rows (condition, km/h, optimal creep, force / best feasible force, p at optimum), notch 8,
    static axle load (``quasi_static_optimum`` on a 5e-5 creep grid)."""
    from .params import CONDITIONS
    from .physics.contact import polach_force_numpy
    params = params or ModelParams()
    q = np.array([params.loco.weight / 6])
    s = np.linspace(0.0, 0.3, 6001)
    rows = []
    for cond in ("dry", "wet", "fm", "oil"):
        for kmh in (10.0, 50.0, 120.0):
            v = np.array([kmh / 3.6])
            opt = quasi_static_optimum(s, v[:, None], q[:, None], CONDITIONS[cond], 8, wear_weight, params)
            f = 2 * polach_force_numpy(opt.creep, v, q / 2, CONDITIONS[cond], params.contact)
            p = quasi_static_power_density(f, opt.creep, v, params.contact)
            rows.append((cond, kmh, float(opt.creep[0]), float(opt.force[0] / opt.feasible[0]), float(p[0])))
    return rows


if __name__ == "__main__":
    print(f"wear_weight = {DEFAULT_WEAR_WEIGHT}, κ = {EXCESS_FACTOR}, notch 8, static axle load")
    print("| condition | km/h | reward-optimal creep | force / best feasible | P/A (W/mm²) |")
    print("|---|---|---|---|---|")
    for cond, kmh, s, frac, p in quasi_static_table():
        print(f"| {cond} | {kmh:.0f} | {s:.4f} | {frac:.3f} | {p:.1f} |")
