"""The monotone oil condition (``params.OIL_MONOTONE``, issue 42): refit of the thesis' oil curve.

    python -m loco_env.tools.oil_fit

The thesis tuned Polach's k_A, k_S for oil "particularly in the region of creep ... from 0 to 0.1"
at 20 km/h (seed l. 743–745, Fig. 34) and printed k_A = 1000, k_S = 0.025 (``CONDITIONS['oil']``).
k_A = 1000 breaks Polach's k_S ≤ k_A ≤ 1 (l. 743) and puts an adhesion peak at creep ≈ 1.9·10⁻⁶
(F/Q 0.070) that falls to 0.0014 at 3.8·10⁻⁴ before the slip term rises: a micro-slip spike no
measurement shows.  This fit keeps μ0, A, B and refits (k_A, k_S) to the printed curve on
``FIT_CREEP`` (least squares in F/Q, Nelder–Mead on log k) with k_S ≤ k_A, and checks that F rises
monotonically from zero creep at every speed of ``MONOTONE_SPEEDS_KMH``.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..params import CONDITIONS, OIL_MONOTONE, ContactCondition, LocomotiveParams
from ..physics.contact import polach_force_numpy

FIT_SPEED = 20 / 3.6  # m/s: Fig. 34's speed
FIT_CREEP = np.linspace(0.005, 0.10, 96)  # the thesis' fitting range, past the spike (< 1e-3)
MONOTONE_SPEEDS_KMH = (0.5, 1.0, 5.0, 10.0, 20.0, 40.0, 80.0, 120.0)
WHEEL_LOAD = LocomotiveParams().weight / 12  # N


def adhesion(cond: ContactCondition, creep: np.ndarray, speed: float = FIT_SPEED) -> np.ndarray:
    """F/Q of one wheel at its static load, -."""
    return polach_force_numpy(creep, speed, WHEEL_LOAD, cond) / WHEEL_LOAD


def fit(printed: ContactCondition = CONDITIONS["oil"]) -> tuple[float, float]:
    """(k_A, k_S) of the least-squares fit to ``printed``'s curve on ``FIT_CREEP`` with k_S ≤ k_A."""
    from scipy.optimize import minimize
    target = adhesion(printed, FIT_CREEP)

    def loss(p):  # k_S = e^p0, k_A = k_S (1 + e^p1) ≥ k_S
        k_s = np.exp(p[0])
        return np.mean((adhesion(replace(printed, k_A=k_s * (1 + np.exp(p[1])), k_S=k_s), FIT_CREEP) - target) ** 2)

    p = minimize(loss, [np.log(0.02), 0.0], method="Nelder-Mead",
                 options={"xatol": 1e-9, "fatol": 1e-15, "maxiter": 4000}).x
    return float(np.exp(p[0]) * (1 + np.exp(p[1]))), float(np.exp(p[0]))


def largest_fall(cond: ContactCondition) -> float:
    """The largest fall of F/Q below its running maximum as the creep grows over 10⁻⁹ … 1 (log grid), at any
    of ``MONOTONE_SPEEDS_KMH``: 0 where the force rises monotonically from zero creep."""
    creep = np.logspace(-9, 0, 4000)
    falls = []
    for kmh in MONOTONE_SPEEDS_KMH:
        f = adhesion(cond, creep, kmh / 3.6)
        falls.append(np.max(np.maximum.accumulate(f) - f))
    return float(max(falls))


def main() -> None:
    k_a, k_s = fit()
    printed = CONDITIONS["oil"]
    dev = np.abs(adhesion(OIL_MONOTONE, FIT_CREEP) - adhesion(printed, FIT_CREEP))
    print(f"fit: k_A = {k_a:.5g}, k_S = {k_s:.5g} (stored: {OIL_MONOTONE.k_A}, {OIL_MONOTONE.k_S}); "
          f"stored vs printed curve on {FIT_CREEP[0]:g}–{FIT_CREEP[-1]:g} creep: max |ΔF/Q| {dev.max():.5f} "
          f"({(dev / adhesion(printed, FIT_CREEP)).max():.1%})")
    print(f"largest fall of F/Q below its running maximum from zero creep: printed {largest_fall(printed):.4f}, "
          f"stored {largest_fall(OIL_MONOTONE):.4f}")
    creep = np.logspace(-7, -3, 400)
    f = adhesion(printed, creep)
    k = int(np.argmax(f))
    low = k + int(np.argmin(f[k:]))
    print(f"printed curve at 20 km/h: peak F/Q {f[k]:.3f} at creep {creep[k]:.2g}, falling to {f[low]:.4f} at "
          f"{creep[low]:.2g}; at 30 % creep the refit is {1 - adhesion(OIL_MONOTONE, np.array([0.3]))[0] / adhesion(printed, np.array([0.3]))[0]:.1%} lower")


if __name__ == "__main__":
    main()
