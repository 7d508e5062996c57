"""What the reward pays for, regime by regime, on the quasi-static Polach curve.

    python -m loco_env.tools.reward_regimes            # markdown table (docs/environment.md, "What the reward pays for")

Per condition and speed (notch 8, static axle load, the default wear weight): the reward-optimal
creep and the force there (``loco_env.reward.quasi_static_optimum``), the force-optimal creep
(the largest force within the axle's envelope share) and the share of that force the reward
optimum gives up, the frictional power density at the reward optimum, and the reward of six
identical axles (= the env's reward per step) held at fixed creeps — which shows where the reward
is flat in creep (crawl speed) and where it has a sharp optimum.
"""
from __future__ import annotations

import numpy as np

from ..params import CONDITIONS, ContactCondition, ModelParams
from ..physics.contact import polach_force_numpy
from ..physics.drive import tractive_envelope_numpy
from ..reward import DEFAULT_WEAR_WEIGHT, axle_rewards, quasi_static_optimum, quasi_static_power_density

CONDITION_ROWS: tuple[tuple[str, ContactCondition], ...] = (
    ("dry", CONDITIONS["dry"]), ("wet", CONDITIONS["wet"]), ("fm", CONDITIONS["fm"]), ("oil", CONDITIONS["oil"]),
    ("leaf μ0 0.08", ContactCondition.from_mu0(0.08)))
SPEEDS_KMH = (1.0, 3.0, 10.0, 20.0, 30.0, 50.0)
FIXED_CREEPS = (0.0275, 0.12, 0.20)  # wear_pi_retuned's threshold, and two gross creeps
CREEP_GRID = np.linspace(0.0, 0.3, 6001)


def regimes(wear_weight: float = DEFAULT_WEAR_WEIGHT, params: ModelParams | None = None, notch: int = 8) -> list[dict]:
    """One row per (condition, speed): the quantities of the module docstring."""
    params = params or ModelParams()
    c = params.contact
    q = params.loco.weight / 6
    rows = []
    for name, cond in CONDITION_ROWS:
        for kmh in SPEEDS_KMH:
            v = kmh / 3.6
            f_env = float(tractive_envelope_numpy(np.array([v]), notch, params.drive)[0])
            share = f_env / 6
            opt = quasi_static_optimum(CREEP_GRID, np.array([[v]]), np.array([[q]]), cond, notch, wear_weight, params)
            f = 2 * polach_force_numpy(CREEP_GRID, np.array([v]), np.array([q / 2]), cond, c)
            inside = f <= share
            k_force = int(np.argmax(np.where(inside, f, -np.inf)))
            f_force = min(float(f.max()), share)

            def reward(s: float) -> float:
                """The env's reward (``reward.axle_rewards``) with six axles at creep s, force capped at the share."""
                fs = min(float(2 * polach_force_numpy(np.array([s]), np.array([v]), np.array([q / 2]), cond, c)[0]),
                         share)
                pd = quasi_static_power_density(fs, s, v, c)
                return float(axle_rewards(np.full((1, 6), fs), np.full((1, 6), pd), np.array([f_env]), wear_weight,
                                          params.wear.type3_power_density).sum())
            s_r = float(opt.creep.flat[0])
            f_r = float(opt.force.flat[0])
            rows.append({"condition": name, "kmh": kmh, "reward_creep": s_r, "reward_force_kN": f_r / 1e3,
                         "force_creep": float(CREEP_GRID[k_force]) if f.max() <= share else float("nan"),
                         "force_kN": f_force / 1e3, "given_up": 1.0 - f_r / f_force if f_force > 0 else 0.0,
                         "binds": bool(opt.binds.flat[0]),
                         "pd": float(quasi_static_power_density(f_r, s_r, v, c)),
                         "reward_opt": reward(s_r), **{f"reward_{s:g}": reward(s) for s in FIXED_CREEPS}})
    return rows


def markdown(rows: list[dict]) -> str:
    head = ("| condition | km/h | reward-optimal creep | force there (kN/axle) | force-optimal creep | its force "
            "| force given up | P/A at optimum (W/mm²) | reward at optimum | "
            + " | ".join(f"reward at {100 * s:g} %" for s in FIXED_CREEPS) + " |")
    lines = [head, "|---|" + "---|" * (8 + len(FIXED_CREEPS))]
    for r in rows:
        fc = ("envelope binds" if r["binds"] or not np.isfinite(r["force_creep"]) else
              f"≥ {100 * CREEP_GRID[-1]:g} % (still rising)" if r["force_creep"] >= CREEP_GRID[-1]
              else f"{100 * r['force_creep']:.2f} %")
        lines.append(f"| {r['condition']} | {r['kmh']:g} | {100 * r['reward_creep']:.2f} % | {r['reward_force_kN']:.1f} "
                     f"| {fc} | {r['force_kN']:.1f} | {100 * r['given_up']:.1f} % | {r['pd']:.1f} | {r['reward_opt']:.3f} | "
                     + " | ".join(f"{r[f'reward_{s:g}']:.3f}" for s in FIXED_CREEPS) + " |")
    return "\n".join(lines)


def main() -> None:
    print(f"wear_weight = {DEFAULT_WEAR_WEIGHT}, notch 8, static axle load, quasi-static Polach curve\n")
    print(markdown(regimes()))


if __name__ == "__main__":
    main()
