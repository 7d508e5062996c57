"""Validation case 5. `pi_creep` (3 %) vs `fuzzy`, low speed, Tian friction sets (Fig. 41–45, Paper B)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


from loco_env.physics.contact import adhesion_coefficient
from loco_env.track import FrictionMap
from .common import (KMH, MODEL_DEFECT, QUICK_SECONDS, WHEEL_LOAD, Case, Claim, _history_plot, _mean, _rel,
                     controlled, model_params, window)

FUZZY_PI_THRESHOLD = 0.03  # Fig. 45 / Paper B Fig. 8: "the creep values have been limited at 0.03" (PI threshold)


# §4.2 / Paper B: the Tian sets of Table 2 (Paper B Table 1), all axles dry → wet at 11 km/h, → dry at 12.5 km/h
TIAN_LOW_SPEED = {"scenario": "thesis_low_speed", "friction": FrictionMap.from_list(
    [(11.0 * KMH, "wet_tian"), (12.5 * KMH, "dry_tian")], before="dry_tian", trigger="speed")}


def case_pi_fuzzy(out: Path, quick: bool) -> Case:
    from baselines import make
    sec = QUICK_SECONDS if quick else 12.0
    thr = FUZZY_PI_THRESHOLD
    hist = controlled({"pi_creep": lambda env: make("pi_creep", env, threshold=thr, gains="thesis"), "fuzzy": "fuzzy"},
                      TIAN_LOW_SPEED, sec)
    pi, fz = hist["pi_creep"], hist["fuzzy"]
    devs = []
    for j in range(6):  # as tests/test_baselines.py: from 1 s after the controller first acts on the wet patch
        wet_j = pi["condition"][:, j] == "wet_tian"
        active = wet_j & (pi["creep"][:, j] > thr)
        if active.any():
            settled = wet_j & (pi["time"] > pi["time"][np.argmax(active)] + 1.0)
            if settled.sum() > 100:
                devs.append(float(np.max(np.abs(pi["creep"][settled, j] - thr))))
    dev = max(devs) if devs else float("nan")
    w_pi, w_fz = window(pi, "wet_tian"), window(fz, "wet_tian")
    f_pi, f_fz = _mean(pi, "total_tractive_force", w_pi), _mean(fz, "total_tractive_force", w_fz)
    s_fz = float(np.mean(_mean(fz, "creep", w_fz, 0)))
    grid = np.linspace(1e-4, 0.3, 3000)
    curve = adhesion_coefficient(grid, 11.5 * KMH, WHEEL_LOAD, "wet_tian", model_params().contact)
    s_peak = float(grid[np.argmax(curve)])  # of the wet_tian curve at 11.5 km/h, static wheel load
    claims = [Claim(f"pi_creep holds creep at its {thr * 100:.0f} % threshold on wet rail (Tian set)",
                    f"creep limited at {thr:.2f} (Fig. 45a, line 911; Paper B Fig. 8, line 1532)",
                    f"max deviation from {thr * 100:.0f} %, from 1 s after activation: {dev * 100:.2f} % ({len(devs)} "
                    "axles with a settled stretch)" if devs else "no axle reaches the threshold on wet",
                    bool(devs) and dev <= 0.005,
                    "" if devs and dev <= 0.005 else f"3 % lies beyond the wet_tian peak ({s_peak * 100:.1f} %), on the "
                    "falling side of the curve, where the creep loop is open-loop unstable; the thesis' continuous-time "
                    "gains at 1 ms hold it only this closely (our PI, interpretation 25)",
                    "" if devs and dev <= 0.005 else MODEL_DEFECT,
                    "±0.5 point about the threshold: “limited at 0.03” is read off Fig. 45a, whose creep axis resolves "
                    "about half a point; the PI's own steady error is far smaller"),
              Claim("fuzzy gives slightly more force than PI on wet rail (Tian set, PI at 3 %)",
                    "slightly higher (Fig. 44, line 898; Paper B)",
                    f"fuzzy {f_fz / 1e3:.1f} kN vs PI {f_pi / 1e3:.1f} kN ({_rel(f_fz, f_pi) * 100:+.1f} %); fuzzy mean "
                    f"creep {s_fz * 100:.2f} %, wet_tian peak at {s_peak * 100:.2f} %", f_fz >= f_pi,
                    "" if f_fz >= f_pi else f"our fuzzy controller is not sound on the Tian sets: it settles at "
                    f"{s_fz * 100:.2f} % creep, left of the wet_tian peak at {s_peak * 100:.1f} %, where a sound one "
                    "would sit (the 3 % PI is right of it); its membership ranges are ours (Fig. 27 is not printed, "
                    "interpretation 26) and were tuned on the Polach sets", "" if f_fz >= f_pi else MODEL_DEFECT,
                    "the stated side: fuzzy ≥ PI (“slightly higher” gives a sign, no size)")]
    _history_plot(out / "pi_vs_fuzzy.png", hist, "thesis_low_speed on the Tian sets (all axles at 11 / 12.5 km/h), "
                  "PI at 3 %, 1 ms, exact sensors")
    return Case("5. `pi_creep` (3 %) vs `fuzzy`, low speed, Tian friction sets (Fig. 41–45, Paper B)", claims,
                "Thesis setting: PI threshold 3 % (Fig. 45 \"limited at 0.03\"), the Tian dry/wet sets of Table 2 "
                "(Paper B Table 1), all axles switched at 11 / 12.5 km/h.\n\n![PI vs fuzzy](validation/pi_vs_fuzzy.png)\n")
