"""Validation case 6. `fuzzy_smc` vs `pi_creep` at 10 and 120 km/h (Fig. 46–53)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from loco_env.physics.contact import kalker_c11
from loco_env.physics.multibody import quasi_static_axle_loads
from .common import (BY_CONSTRUCTION, DERIVED, DISAGREES, NOT_PRINTED, QUICK_SECONDS, Case, Claim,
                     _history_plot, _mean, _rel, controlled, model_params, window)

PAPER_C_PATCH = 6e-3  # Paper C: contact patch a = b = 6 mm (c11 ≈ 4.30)


def case_smc(out: Path, quick: bool) -> Case:
    from dataclasses import replace
    claims = []
    base = model_params()
    params = replace(base, contact=replace(base.contact, semi_axis_a=PAPER_C_PATCH, semi_axis_b=PAPER_C_PATCH))
    text = (f"Paper C's contact patch a = b = {PAPER_C_PATCH * 1e3:.0f} mm (c11 = {kalker_c11(PAPER_C_PATCH, PAPER_C_PATCH, params.contact.poisson_ratio):.2f}); "
            "all axles switched by speed.\n\n")
    for sc, label in (("thesis_low_speed", "10 km/h"), ("thesis_high_speed", "120 km/h")):
        sec = (QUICK_SECONDS if sc == "thesis_low_speed" else 8.0) if quick else 12.0  # high: wet after ≈ 6 s
        hist = controlled({"pi_creep": "pi_creep", "fuzzy_smc": "fuzzy_smc"}, sc, sec, params)
        pi, smc = hist["pi_creep"], hist["fuzzy_smc"]
        wet_pi, wet_smc = window(pi, "wet"), window(smc, "wet")
        f_pi, f_smc = _mean(pi, "total_tractive_force", wet_pi), _mean(smc, "total_tractive_force", wet_smc)
        s_pi, s_smc = _mean(pi, "creep", wet_pi, 0)[0], _mean(smc, "creep", wet_smc, 0)[0]
        pitch = float(np.max(np.abs(smc["bogie_pitch"] - pi["bogie_pitch"])))
        # time-mean loads after the start transient (the claim is about loads, not their out-of-phase ringing)
        late = pi["time"] >= 0.5
        mean_n = {k: h["normal_force"][late].mean(axis=0) for k, h in (("pi", pi), ("smc", smc))}
        load = float(np.max(np.abs(mean_n["smc"] - mean_n["pi"])))
        mean_f = {k: h["tractive_force"][late].mean(axis=0) for k, h in (("pi", pi), ("smc", smc))}
        implied = float(np.max(np.abs(quasi_static_axle_loads(params, mean_f["smc"]) - quasi_static_axle_loads(params, mean_f["pi"]))))
        f_all = _rel(float(mean_f["smc"].sum()), float(mean_f["pi"].sum()))
        idle = bool(np.array_equal(smc["axle_torque"], pi["axle_torque"]))  # neither controller ever acts
        same = ("neither controller acts (identical torques): the claim cannot fail", BY_CONSTRUCTION) if idle else ("", "")
        if sc == "thesis_low_speed":
            ok_low = bool(s_smc > s_pi and abs(_rel(f_smc, f_pi)) <= 0.02)
            claims.append(Claim("fuzzy SMC runs a higher creep than PI at low speed, ~same force",
                                "creep ≈ 4.5 % vs 4 %, force within ≈ 1 % (Fig. 46/47, line 945; Paper C)",
                                f"wet: creep {s_smc * 100:.2f} % vs {s_pi * 100:.2f} %, force {_rel(f_smc, f_pi) * 100:+.1f} %",
                                ok_low, "" if ok_low else
                                "Table 4's membership ranges and the SMC gains γ, D_c, K_s are not printed (ours: "
                                "interpretation 27); our reference generator settles elsewhere",
                                "" if ok_low else NOT_PRINTED, "the stated side for the creep (SMC above PI); force within "
                                "±2 %: the printed “about 1%” (line 945) is a whole percent read off Fig. 36b"))
        else:
            claims.append(Claim("fuzzy SMC and PI give the same force and creep at high speed",
                                "almost the same (Fig. 50/51, line 968)", f"force {_rel(f_smc, f_pi) * 100:+.2f} %, creep "
                                f"{s_smc * 100:.2f} % vs {s_pi * 100:.2f} %", abs(_rel(f_smc, f_pi)) < 0.01,
                                *(same if idle or abs(_rel(f_smc, f_pi)) < 0.01 else (
                                    "fuzzy_smc acts where the envelope binds (its reference generator and gains are "
                                    "ours: Table 4's ranges, γ, D_c, K_s are not printed, interpretation 27)", NOT_PRINTED)),
                                "force within ±1 %: “almost the same”, the drive's envelope binding both (line 968)"))
        ok_load = load < 0.02 * 219e3
        miss = ((f"our two controllers' mean forces differ by {f_all * 100:+.1f} % (thesis: about the same), and the model's "
                 f"weight transfer turns that into up to {implied / 1e3:.1f} kN of quasi-static load difference "
                 "(docs/model.md §2a); the SMC's reference generator and gains are ours (Table 4's ranges, γ, D_c, K_s "
                 "are not printed, interpretation 27)", NOT_PRINTED) if abs(f_all) > 0.01 else
                (f"mean forces agree within {abs(f_all) * 100:.1f} % yet the time-mean loads differ by {load / 1e3:.1f} kN "
                 f"(quasi-static transfer from the force difference: {implied / 1e3:.1f} kN)", DISAGREES))
        if idle:
            verdict = same
        elif sc != "thesis_low_speed" and abs(f_all) <= 0.01:  # the thesis' own argument, lines 952, 961
            verdict = (f"follows from the force row: with mean forces within {abs(f_all) * 100:.2f} % the weight "
                       f"transfer differs by at most {implied / 1e3:.2f} kN (the thesis draws the same inference, lines "
                       "952, 961)", DERIVED)
        else:
            verdict = ("", "") if ok_load else miss
        claims.append(Claim(f"time-mean axle loads similar with both controllers, {label}",
                            "similar, “mostly overlapped” (Fig. 49, line 961; Fig. 53)", f"time-mean axle-load difference "
                            f"up to {load / 1e3:.2f} kN (max bogie-pitch difference {pitch * 1e3:.2f} mrad, not judged)",
                            bool(ok_load), *verdict, "< 2 % of the ≈ 219 kN static axle load (4.4 kN): “similar” gives "
                            "no size, and the time mean leaves out the out-of-phase ringing the two runs differ by"))
        name = f"smc_vs_pi_{sc}.png"
        _history_plot(out / name, hist, f"{sc}, 1 ms, exact sensors", pitch=True)
        text += f"![{sc}](validation/{name})\n\n"
    return Case("6. `fuzzy_smc` vs `pi_creep` at 10 and 120 km/h (Fig. 46–53)", claims, text)
