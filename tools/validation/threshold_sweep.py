"""Validation case 7. Creep-threshold sweep (Table 8, Fig. 54–57)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from loco_env.params import ContactParams
from .common import NOT_PRINTED, QUICK_SECONDS, WHEEL_LOAD, Case, Claim, _fig, controlled, window

AREA_MM2 = ContactParams().nominal_area_mm2  # at the static wheel load, mm² (§3.2.2)


def _peak(v: np.ndarray) -> float:
    return float(v.max()) if v.size else float("nan")


def case_threshold_sweep(out: Path, quick: bool) -> Case:
    from baselines import make
    thresholds = (0.03, 0.08) if quick else (0.03, 0.04, 0.06, 0.08)
    sec = QUICK_SECONDS if quick else 12.0
    pols = {f"{t * 100:.0f} %": (lambda env, t=t: make("pi_creep", env, threshold=t, gains="thesis")) for t in thresholds}
    low = controlled(pols, "thesis_low_speed", sec)
    med = controlled({"3 %": pols[f"{3:.0f} %"]}, "thesis_medium_speed", sec)
    rows = ["| threshold | peak Tγ/A, axle 1, dry after the wet patch (N/mm²) | peak on wet (N/mm²) |", "|---|---|---|"]
    claims = []
    for name, h in low.items():
        wet = window(h, "wet")
        dry2 = window(h, "dry", skip=1.0) & (h["time"] > h["time"][wet].min()) if wet.any() else wet
        if not dry2.any():  # short (quick) runs: the dry stretch before the patch
            dry2 = window(h, "dry", skip=1.0)
        pk_dry, pk_wet = _peak(h["wear_index"][dry2, 0]), _peak(h["wear_index"][wet, 0])
        rows.append(f"| {name} | {pk_dry:.1f} | {pk_wet:.1f} |")
        thr = float(name.split()[0]) / 100
        want_below = thr <= 0.04
        ok = (pk_dry < 60.0) == want_below
        claims.append(Claim(f"threshold {name}: Tγ/A of the front wheel {'below' if want_below else 'above'} 60 N/mm² "
                            "on dry rail", f"{'< 60' if want_below else '> 60 (Type III)'} N/mm² (Fig. 55)",
                            f"peak {pk_dry:.1f} N/mm²", ok,
                            "" if ok else f"Tγ/A = F s / A with A = π a b = {AREA_MM2:.0f} mm² (a = 8.6, b = 4.4 mm, "
                            f"§3.2.2): at {thr * 100:.0f} % creep and F/Q ≈ 0.45 it is ≈ "
                            f"{0.45 * WHEEL_LOAD * thr / AREA_MM2:.0f} N/mm²; 60 N/mm² needs a smaller area or more "
                            "creep than the threshold (the thesis' area for Tγ/A is not stated)", "" if ok else NOT_PRINTED))
    h = med["3 %"]
    s_max = float(h["creep"].max())
    ti_max = float(h["wear_index"][:, 0].max())
    claims.append(Claim("medium speed: creep below 2 %, controller idle", "< 2 % (Fig. 56)", f"max {s_max * 100:.2f} %",
                        s_max < 0.02))
    claims.append(Claim("medium speed: Tγ/A below 20 N/mm²", "< 20 N/mm² (Fig. 57)", f"max {ti_max:.1f} N/mm²",
                        ti_max < 20.0))
    plt, path = _fig(out, "threshold_sweep.png")
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for name, hh in low.items():
        axes[0].plot(hh["time"], hh["tractive_force"][:, 0] / 1e3, label=name, lw=1)
        axes[1].plot(hh["time"], hh["wear_index"][:, 0], label=name, lw=1)
    axes[1].axhline(60, color="k", ls=":")
    axes[0].set(xlabel="time (s)", ylabel="front wheelset force (kN)")
    axes[1].set(xlabel="time (s)", ylabel="front axle Tγ/A (N/mm²)", yscale="symlog")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return Case("7. Creep-threshold sweep (Table 8, Fig. 54–57)", claims,
                "\n".join(rows) + "\n\n![Threshold sweep](validation/threshold_sweep.png)\n")
