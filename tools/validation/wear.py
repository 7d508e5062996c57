"""Validation case 8. `wear_pi` vs `pi_creep`, dry ↔ FM (Fig. 58–69)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from loco_env.params import WearParams
from loco_env.physics.wear import grinding_interval_ratio, regrinding_cost_ratio
from .common import (BY_CONSTRUCTION, DERIVED, MODEL_DEFECT, NOT_PRINTED, QUICK_SECONDS, THESIS_INCONSISTENCY, Case,
                     Claim, _history_plot, _mean, _rel, controlled, window)

PD_BOUNDARY = WearParams().type3_power_density  # W/mm², the Type II/III boundary (§3.4)
GRINDING_THESIS = {"dry": (2.36, 0.424), "fm": (2.77, 0.36)}  # Ch. VI: interval × and regrinding cost vs creep ctrl


THESIS_LOW = {"dry": (-0.04, -0.456, 1.94, 0.18), "fm": (-0.11, -0.50, 2.2, 0.13)}
"""§4.3.2 / Ch. VI: force change (line 1073), axle-1 creep change (line 1102), P/A ratio creep / wear ctrl (line 1111),
mass-loss-rate ratio wear / creep ctrl (line 1120)."""
PAPER_E_LOW = {"dry": (-0.037, 0.20), "fm": (-0.11, 0.16)}
"""Paper E's statements of the same run: force change (line 2381), mass-loss-rate ratio (line 2426)."""


def _low_speed_claims(cond: str, f: float, s: float, pd: float, ml: float, why: str) -> list[Claim]:
    """The four low-speed comparisons of one rail.  Creep and P/A are linked — P/A = (Tγ/A) V ∝ F s, so the P/A
    ratio ≈ (force ratio) / (1 + creep change) — and pass or fail together: the creep band is the one that ±15 % on
    the P/A ratio allows (issue 42: ±10 points on the creep passed while the P/A ratio failed)."""
    t, e = THESIS_LOW[cond], PAPER_E_LOW[cond]
    ok_f = abs(f - t[0]) <= 0.01
    lo_s, hi_s = (1 + t[1]) / 1.15 - 1, (1 + t[1]) / 0.85 - 1
    linked = lo_s <= s <= hi_s and abs(pd - t[2]) / t[2] <= 0.15
    ml_lo, ml_hi = 0.85 * min(t[3], e[1]), 1.15 * max(t[3], e[1])
    ok_ml = ml_lo <= ml <= ml_hi
    miss = why or ("Vuong's per-regime k0, the units of eq. 3.28's wear gain and the contact area behind the thesis' "
                   "P/A are not printed (ours: interpretations 17, 24); our wear loop settles at a different creep")
    link = (f"P/A ratio ≈ force ratio / (1 + creep change) = {1 / ((1 + f) * (1 + s)):.2f} for ours, "
            f"{1 / ((1 + t[0]) * (1 + t[1])):.2f} for the thesis' numbers")
    rows = (("force loss", f"{t[0] * 100:+.0f} % (§4.3.2, line 1073; Paper E {e[0] * 100:+.1f} %, line 2381)",
             f"{f * 100:+.1f} %", ok_f, miss, "±1 point: the thesis and Paper E print this change as 4 and 3.7 % (dry), "
             "11 and 11 % (FM) for the same run; 1 point is 3× that spread"),
            ("axle-1 creep", f"{t[1] * 100:+.1f} % (§4.3.2, line 1102)", f"{s * 100:+.1f} %", linked,
             f"{miss}; linked with the P/A row: {link}", f"{lo_s * 100:+.1f} % to {hi_s * 100:+.1f} %: the band that ±15 % on the linked P/A "
             "ratio allows (P/A ∝ F s), so that the two pass or fail together"),
            ("axle-1 P/A ratio (creep / wear ctrl)", f"× {t[2]} (§4.3.2, line 1111)", f"× {pd:.2f}", linked,
             f"{miss}; linked with the creep row: {link}", "±15 % relative, the project's tolerance for ratios; linked with the creep row"),
            ("axle-1 mass-loss rate ratio (wear / creep ctrl)", f"{t[3] * 100:.0f} % (Ch. VI, line 1120; Paper E "
             f"{e[1] * 100:.0f} %, line 2426)", f"{ml * 100:.0f} %", ok_ml, miss,
             f"{ml_lo * 100:.1f}–{ml_hi * 100:.1f} %: ±15 % relative (ratios) about the thesis' and Paper E's two "
             "statements of this ratio"))
    return [Claim(f"wear_pi vs pi_creep, {cond} rail, low speed: {what}", th, ours, ok, "" if ok else why_,
                  "" if ok else NOT_PRINTED, tol) for what, th, ours, ok, why_, tol in rows]


def case_wear(out: Path, quick: bool) -> Case:
    sec = QUICK_SECONDS if quick else 20.0
    claims = []
    text = ""
    low = controlled({"pi_creep": "pi_creep", "wear_pi": "wear_pi"}, "thesis_wear_low_speed", sec)
    pi, wr = low["pi_creep"], low["wear_pi"]
    thesis = THESIS_LOW
    rows = ["| rail | total force | axle-1 creep | axle-1 P/A, creep / wear ctrl | axle-1 mass-loss rate, wear / creep |",
            "|---|---|---|---|---|"]
    for cond in ("dry", "fm"):
        m_pi, m_wr = window(pi, cond, skip=1.0), window(wr, cond, skip=1.0)
        if not (m_pi.any() and m_wr.any()):
            continue
        f = _rel(_mean(wr, "total_tractive_force", m_wr), _mean(pi, "total_tractive_force", m_pi))
        s = _rel(_mean(wr, "creep", m_wr, 0)[0], _mean(pi, "creep", m_pi, 0)[0])
        pd = _mean(pi, "power_density", m_pi, 0)[0] / _mean(wr, "power_density", m_wr, 0)[0]
        ml = _mean(wr, "mass_loss_rate", m_wr, 0)[0] / _mean(pi, "mass_loss_rate", m_pi, 0)[0]
        t = thesis[cond]
        rows.append(f"| {cond} | {f * 100:+.1f} % (thesis {t[0] * 100:+.0f} %) | {s * 100:+.1f} % (thesis "
                    f"{t[1] * 100:+.1f} %) | × {pd:.2f} (thesis × {t[2]}) | {ml * 100:.0f} % (thesis {t[3] * 100:.0f} %) |")
        pd_pi = float(_mean(pi, "power_density", m_pi, 0)[0])
        why = ("" if pd_pi > PD_BOUNDARY else f"with pi_creep at 4 % creep the axle-1 P/A on {cond} rail is only "
               f"{pd_pi:.0f} W/mm² < {PD_BOUNDARY:g}, so the wear loop hardly acts; the thesis' P/A under FM must be larger "
               "(its contact area and P/A scaling are not printed)")
        claims += _low_speed_claims(cond, f, s, pd, ml, why)
        # Ch. VI regrinding model on our mass-loss ratio: interval (creep / wear)^e, cost its inverse
        gi, gc = float(grinding_interval_ratio(ml, 1.0)), float(regrinding_cost_ratio(ml, 1.0))
        t_gi, t_gc = GRINDING_THESIS[cond]
        for what, th, ours, ok in (
                ("grinding interval, wear / creep ctrl", f"× {t_gi} (Ch. VI)", f"× {gi:.2f}",
                 abs(gi - t_gi) / t_gi <= 0.15),
                ("regrinding cost, wear / creep ctrl", f"{t_gc * 100:.1f} % (Ch. VI)", f"{gc * 100:.1f} %",
                 abs(gc - t_gc) / t_gc <= 0.15)):
            claims.append(Claim(f"wear_pi vs pi_creep, {cond} rail, low speed: {what}", th, ours, bool(ok),
                                f"computed from the mass-loss-rate ratio above ({ml * 100:.0f} %, thesis "
                                f"{t[3] * 100:.0f} %) through an exponent fitted to the thesis' own numbers "
                                "(WearParams.grinding_exponent, interpretation 38): not a separate reproduction", DERIVED))
    e1 = {c: 1.0 / thesis[c][3] for c in thesis}
    claims.append(Claim("regrinding model: optimum grinding interval ∝ 1 / wear growth rate (Ch. VI text)",
                        f"× {GRINDING_THESIS['dry'][0]} / × {GRINDING_THESIS['fm'][0]} from mass-loss rates "
                        f"{thesis['dry'][3] * 100:.0f} % / {thesis['fm'][3] * 100:.0f} %",
                        f"1 / rate gives × {e1['dry']:.2f} / × {e1['fm']:.2f}; the printed figures are "
                        f"(1 / rate)^0.5 = × {grinding_interval_ratio(thesis['dry'][3], 1.0):.2f} / "
                        f"× {grinding_interval_ratio(thesis['fm'][3], 1.0):.2f}", False,
                        "thesis inconsistency: its text says inversely proportional, its numbers are the square "
                        "root; we follow the numbers (WearParams.grinding_exponent = 0.5, interpretation 38)",
                        THESIS_INCONSISTENCY))
    text += "\n".join(rows) + "\n\n"
    _history_plot(out / "wear_low_speed.png", low, "thesis_wear_low_speed, 1 ms, exact sensors")
    high = controlled({"pi_creep": "pi_creep", "wear_pi": "wear_pi"}, "thesis_wear_high_speed", sec)
    d = float(np.max(np.abs(high["wear_pi"]["total_tractive_force"] - high["pi_creep"]["total_tractive_force"]))
              / np.mean(high["pi_creep"]["total_tractive_force"]))
    idle = bool(np.array_equal(high["wear_pi"]["axle_torque"], high["pi_creep"]["axle_torque"]))
    claims.append(Claim("high speed: wear_pi and pi_creep respond identically", "very similar (Fig. 64–69, line 1131)",
                        f"max force difference {d * 100:.3f} % of the mean", d < 0.01,
                        "neither controller acts (identical torques): the claim cannot fail" if idle else
                        ("" if d < 0.01 else "the wear loop acts at high speed in ours"),
                        BY_CONSTRUCTION if idle else ("" if d < 0.01 else MODEL_DEFECT),
                        "< 1 % of the mean force: “no difference” (line 1131) read as within the force ripple"))
    text += "![wear low speed](validation/wear_low_speed.png)\n"
    return Case("8. `wear_pi` vs `pi_creep`, dry ↔ FM (Fig. 58–69)", claims, text)
