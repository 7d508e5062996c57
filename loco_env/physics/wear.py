"""Wear quantities per wheel (thesis §3.4, §4.3.1; Paper E eq. 1–3; RD §6).

    frictional power        P   = |F · w|            W      (F creep force, w slip velocity)
    power density           P/A = P / (π a b)        W/mm²
    wear index              Tγ/A = |F · s| / (π a b) N/mm²
    mass-loss rate          dm/dt = k0 μ N s V = k0 P (PE eq. 3), with the
        piecewise k0 of docs/model.md: k0_mild below q_c = 34 W/mm², the
        power above q_c at k0_severe; divided by 4.7 under friction modifier.
    regrinding (Ch. VI)     grinding interval ∝ (wear growth rate)^−e, regrinding cost
                            per tonne-km ∝ 1 / interval; relative to a reference policy.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..params import WearParams


@njit(cache=True)
def mass_loss_rate(power, area_mm2, qc, k_mild, k_severe, scale):
    """Mass-loss rate of one wheel–rail contact, kg/s (power in W, area in mm²)."""
    p_c = qc * area_mm2
    if power <= p_c:
        return scale * k_mild * power
    return scale * (k_mild * p_c + k_severe * (power - p_c))


def mass_loss_rate_numpy(power, area_mm2, w: WearParams | None = None, scale=1.0):
    """NumPy twin of ``mass_loss_rate``, kg/s."""
    w = w or WearParams()
    power = np.asarray(power, dtype=float)
    p_c = w.type3_power_density * np.asarray(area_mm2, dtype=float)
    return scale * np.where(power <= p_c, w.k0_mild * power,
                            w.k0_mild * p_c + w.k0_severe * (power - p_c))


def wear_regime(wear_index, w: WearParams | None = None) -> np.ndarray:
    """Lewis–Olofsson regime 1, 2 or 3 from Tγ/A (N/mm²)."""
    w = w or WearParams()
    wi = np.asarray(wear_index, dtype=float)
    return 1 + (wi >= w.index_mild_limit).astype(int) + (wi >= w.index_severe_limit).astype(int)


def grinding_interval_ratio(mass_loss, reference_mass_loss, w: WearParams | None = None):
    """Rail grinding interval of a policy relative to a reference policy run on the same
    traffic, - (thesis Ch. VI): (reference wear growth / this policy's)^e, the wear growth
    rate taken as the mass-loss rate (any unit, the same for both)."""
    w = w or WearParams()
    m = np.asarray(mass_loss, dtype=float)
    ref = np.asarray(reference_mass_loss, dtype=float)
    if np.any(m <= 0) or np.any(ref <= 0):
        raise ValueError(f"mass losses must be > 0, got {m!r} and reference {ref!r}")
    return (ref / m) ** w.grinding_exponent


def regrinding_cost_ratio(mass_loss, reference_mass_loss, w: WearParams | None = None):
    """Regrinding cost of a policy relative to the reference, - (Ch. VI: cost ∝ 1 / interval)."""
    return 1.0 / grinding_interval_ratio(mass_loss, reference_mass_loss, w)
