"""Validation case 7. Creep-threshold sweep (Table 8, Fig. 54–57)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from loco_env.params import ContactParams
from .common import (DERIVED, DISAGREES, NOT_PRINTED, QUICK_SECONDS, WHEEL_LOAD, Case, Claim, _fig, controlled,
                     window)

AREA_MM2 = ContactParams().nominal_area_mm2  # at the static wheel load, mm² (§3.2.2)
MU0_DRY = 0.55  # Paper D Table 3 (seed line 2051): μ0 of the dry Polach set, the most any creep force can reach


def _peak(v: np.ndarray) -> float:
    return float(v.max()) if v.size else float("nan")


def _fig55_claims(peaks: dict[float, float]) -> list[Claim]:
    """Fig. 55 (line 1038): Tγ/A "mostly proportional" to the threshold, and the 60 N/mm² Type III boundary between
    the 4 % and 6 % thresholds — one scale K = Tγ/A / threshold in (60 / 0.06, 60 / 0.04) = (1000, 1500) N/mm², so
    the four one-sided limits of the figure pass or fail together (issue 42: "< 60" alone held with a 5× margin)."""
    k = {t: v / t for t, v in peaks.items()}
    k_mean = float(np.mean(list(k.values())))
    spread = max(abs(v / k_mean - 1) for v in k.values())
    below = [t for t in peaks if t <= 0.04]
    above = [t for t in peaks if t >= 0.06]
    ok_b = all(peaks[t] < 60.0 for t in below) and all(peaks[t] > 60.0 for t in above)
    thr_txt = ", ".join(f"{t * 100:.0f} %: {v:.1f}" for t, v in sorted(peaks.items()))
    return [Claim("Tγ/A of the front wheel on dry rail is proportional to the creep threshold",
                  "“mostly proportional to the value of the creep threshold” (Fig. 55, line 1038)",
                  f"peak / threshold {min(k.values()):.0f}–{max(k.values()):.0f} N/mm² (±{spread * 100:.0f} % about the "
                  "mean)", spread <= 0.15, "" if spread <= 0.15 else "ours is not proportional", "" if spread <= 0.15
                  else DISAGREES, "±15 % relative about the mean ratio: the project's tolerance for ratios; "
                  "“mostly proportional” is read off a figure"),
            Claim("the 60 N/mm² Type III boundary lies between the 4 % and 6 % thresholds (dry rail)",
                  "< 60 at 3–4 %, > 60 at 6–8 % (Fig. 55, line 1038): peak / threshold in (1000, 1500) N/mm²",
                  f"peaks {thr_txt} N/mm²; peak / threshold ≈ {k_mean:.0f} N/mm²", ok_b,
                  "" if ok_b else f"ours is ≈ {1000 / k_mean:.1f}–{1500 / k_mean:.1f}× below the scale the figure implies, "
                  f"at every threshold alike (the proportionality above holds): Tγ/A = F s / A with A = π a b = "
                  f"{AREA_MM2:.0f} mm² (a = 8.6, b = 4.4 mm, §3.2.2), at 6 % creep and F/Q ≈ 0.45 ≈ "
                  f"{0.45 * WHEEL_LOAD * 0.06 / AREA_MM2:.0f} N/mm²; 60 N/mm² at 6 % needs a smaller area — the area "
                  "behind the thesis' Tγ/A is not stated", "" if ok_b else NOT_PRINTED,
                  "the stated sides of the printed limit at each threshold, i.e. the scale between 60 / 0.06 and 60 / 0.04")]


def case_threshold_sweep(out: Path, quick: bool) -> Case:
    from baselines import make
    thresholds = (0.03, 0.08) if quick else (0.03, 0.04, 0.06, 0.08)
    sec = QUICK_SECONDS if quick else 12.0
    pols = {f"{t * 100:.0f} %": (lambda env, t=t: make("pi_creep", env, threshold=t, gains="thesis")) for t in thresholds}
    low = controlled(pols, "thesis_low_speed", sec)
    med = controlled({"3 %": pols[f"{3:.0f} %"]}, "thesis_medium_speed", sec)
    rows = ["| threshold | peak Tγ/A, axle 1, dry after the wet patch (N/mm²) | peak on wet (N/mm²) | peak / threshold "
            "(N/mm² per unit creep) |", "|---|---|---|---|"]
    peaks = {}
    for name, h in low.items():
        wet = window(h, "wet")
        dry2 = window(h, "dry", skip=1.0) & (h["time"] > h["time"][wet].min()) if wet.any() else wet
        if not dry2.any():  # short (quick) runs: the dry stretch before the patch
            dry2 = window(h, "dry", skip=1.0)
        pk_dry, pk_wet = _peak(h["wear_index"][dry2, 0]), _peak(h["wear_index"][wet, 0])
        thr = float(name.split()[0]) / 100
        peaks[thr] = pk_dry
        rows.append(f"| {name} | {pk_dry:.1f} | {pk_wet:.1f} | {pk_dry / thr:.0f} |")
    claims = _fig55_claims(peaks)
    h = med["3 %"]
    s_max = float(h["creep"].max())
    ti_max = float(h["wear_index"][:, 0].max())
    claims.append(Claim("medium speed: creep below 2 %, controller idle", "< 0.02 (Fig. 56, line 1049)",
                        f"max {s_max * 100:.2f} %", s_max < 0.02,
                        "" if s_max < 0.02 else "ours exceeds the printed limit (the 3 % PI acts)", "" if s_max < 0.02
                        else NOT_PRINTED, "the stated side of the printed limit: a one-sided statement, and ours "
                        "comes within 0.1 point of it, so it could have failed"))
    bound = MU0_DRY * WHEEL_LOAD * 0.02 / AREA_MM2
    claims.append(Claim("medium speed: Tγ/A below 20 N/mm²", "< 20 N/mm² (Fig. 57, line 1056)", f"max {ti_max:.1f} N/mm²",
                        ti_max < 20.0, f"follows from the creep row above: Tγ/A = F s / A ≤ μ0 Q s / A = {bound:.1f} "
                        f"N/mm² at s < 2 % (μ0 = {MU0_DRY} dry, Paper D Table 3, line 2051; A = {AREA_MM2:.0f} mm²), so "
                        "20 N/mm² cannot be reached while the creep stays below 2 %", DERIVED))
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
