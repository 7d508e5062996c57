"""Validation case 1. Polach creep curves."""
from __future__ import annotations

from pathlib import Path

import numpy as np


from loco_env.physics.contact import adhesion_coefficient
from .common import BY_CONSTRUCTION, KMH, NOT_PRINTED, WHEEL_LOAD, Case, Claim, model_params


LOSS_TOLERANCE = 0.015
LOSS_TOLERANCE_WHY = ("±1.5 points: the printed loss is a whole percent (“approximately 7% and 5%”, ±0.5) at a speed "
                      "printed as “≈ 50 km/h” (line 2088); near 50 km/h our loss moves by 0.24 points per km/h, so "
                      "±4 km/h is ±1 point (issue 42: ±3 points passed 7.2 % against 5 %)")


def case_polach(out: Path, quick: bool) -> Case:
    import matplotlib
    matplotlib.use("Agg")
    from loco_env.tools.figures import ADHESION_CONDITIONS as conds
    from loco_env.tools.figures import ADHESION_SPEEDS_KMH as speeds
    from loco_env.tools.figures import adhesion_figure
    p = model_params()
    q = WHEEL_LOAD
    peaks = adhesion_figure(out / "polach_curves.png", np.linspace(1e-4, 0.4, 2000 if quick else 8000),
                            log_creep=True, dpi=80)
    moves = all(peaks[c, 10.0][0] > peaks[c, 50.0][0] > peaks[c, 120.0][0] for c in ("dry", "wet", "dry_tian", "fm"))
    claims = [Claim("adhesion peak moves to lower creep as speed rises (dry, wet, FM)", "Fig. 34–36, Paper D Fig. 4",
                    ", ".join(f"{c}: " + " → ".join(f"{peaks[c, v][0] * 100:.1f}" for v in speeds) + " %"
                              for c in ("dry", "wet", "fm")), moves,
                    "implied by the printed law: μ falls with the slip velocity w = s V (B > 0), eq. 3.7",
                    BY_CONSTRUCTION if moves else "")]
    # constant creep reference at the low-speed peak, used at 50 and 120 km/h (Paper D §2.2, Polach 2005 sets)
    deg = {}
    for c in ("dry", "wet"):
        s_ref = peaks[c, 10.0][0]
        for v in (50.0, 120.0):
            at_ref = float(adhesion_coefficient(s_ref, v * KMH, q, c, p.contact))
            deg[c, v] = 1 - at_ref / peaks[c, v][1]
    thesis_deg = {("dry", 50.0): 0.07, ("wet", 50.0): 0.05, ("dry", 120.0): 0.16, ("wet", 120.0): 0.11}
    def loss_at(c: str, kmh: float) -> float:
        """Adhesion lost at ``kmh`` by holding the 10 km/h peak creep of condition c, -."""
        s_ref = peaks[c, 10.0][0]
        s_grid = np.linspace(1e-4, 0.4, 2000)
        best = float(np.max(adhesion_coefficient(s_grid, kmh * KMH, q, c, p.contact)))
        return 1 - float(adhesion_coefficient(s_ref, kmh * KMH, q, c, p.contact)) / best

    for (c, v), d in deg.items():
        ok = abs(d - thesis_deg[c, v]) <= LOSS_TOLERANCE
        why = ""
        if not ok:  # at which speed does the Polach law with the printed parameters lose the thesis' share?
            grid = np.arange(20.0, 130.5, 2.5)
            losses = np.array([loss_at(c, k) for k in grid])
            k_match = float(np.interp(thesis_deg[c, v], losses, grid)) if losses[-1] > thesis_deg[c, v] else None
            why = (f"the Polach law with the printed {c} parameters (Polach 2005 set) loses "
                   f"{thesis_deg[c, v] * 100:.0f} % near {k_match:.0f} km/h" if k_match is not None else
                   "the printed parameters never lose that much") + \
                  ("; Paper D never states the speed of its 'high speed' figure (data not printed)" if v > 100 else
                   "; Paper D gives its medium speed only as ≈ 50 km/h (line 2088) and does not print the constant "
                   "reference creep it holds (ours: each condition's 10-km/h peak)")
        claims.append(Claim(f"constant creep reference (10 km/h peak) loses adhesion at {v:.0f} km/h, {c}",
                            f"≈ {thesis_deg[c, v] * 100:.0f} % (Paper D §2.2, line 2055)", f"{d * 100:.1f} %", ok, why,
                            "" if ok else NOT_PRINTED, LOSS_TOLERANCE_WHY))
    rows = ["| condition | " + " | ".join(f"peak at {v:.0f} km/h (creep %, μ)" for v in speeds) + " |",
            "|---|---|---|---|"]
    for c in conds:
        rows.append(f"| {c} | " + " | ".join(f"{peaks[c, v][0] * 100:.2f}, {peaks[c, v][1]:.3f}" for v in speeds) + " |")
    text = ("Static wheel load Q = 134 t·g/12; curves of `adhesion_coefficient` (the kernel's code path).\n\n"
            + "\n".join(rows) + "\n\n![Polach curves](validation/polach_curves.png)\n")
    return Case("1. Polach creep curves", claims, text)
