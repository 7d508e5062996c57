"""Validation case 10. Dry → oil transients (§4.1.3 Fig. 39, Paper A)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from loco_env.track import FrictionMap
from .common import (DISAGREES, KMH, NOT_PRINTED, OIL_CREEP_LIMIT, OIL_PI_THRESHOLD, OIL_SWITCH_KMH, PAPER_A, Case,
                     Claim, _fig, _oscillation, _save, controlled, gt46mac_params, parameter_set_name)


def _single_axle_pi(threshold: float, dt: float):
    """The thesis PI (eq. 3.27 gains, active while creep > threshold) as a 1/6-model controller."""
    from baselines.base import ThresholdPI
    from baselines.pi import I_CREEP, P_CREEP
    pi = ThresholdPI(P_CREEP, I_CREEP, dt)
    pi.allocate((1,))

    def control(t, v, s, f, torque):
        return float(pi(np.array([threshold - s]))[0])
    return control


def case_oil_transients(out: Path, quick: bool) -> Case:
    from baselines import make

    from loco_env.physics.reference.single_axle import simulate_single_axle
    notches = (2, 5, 8) if quick else tuple(range(1, 9))
    fmap = FrictionMap.from_list([(OIL_SWITCH_KMH * KMH, "oil")], before="dry_tian", trigger="speed")
    peaks, runs = {}, {}
    for n in notches:  # §4.1.3: the 1/6 model, from just below 20 km/h, PI at 7 %
        r = simulate_single_axle(gt46mac_params(), fmap, (OIL_SWITCH_KMH - 0.5) * KMH, n, 2.0 if quick else 3.0,
                                 controller=_single_axle_pi(OIL_PI_THRESHOLD, 1e-3))
        oil = np.array([c == "oil" for c in r.condition])
        peaks[n], runs[n] = float(r.creep[oil].max()) if oil.any() else float("nan"), r
    worst = max(peaks.values())
    order = [peaks[n] for n in notches]
    monotone = all(b >= a - 1e-4 for a, b in zip(order, order[1:]))
    below = worst < OIL_CREEP_LIMIT
    claims = [Claim("dry → oil at 20 km/h, PI at 7 %, every notch: creep stays below 10 % (1/6 model)",
                    "< 10 % for all notches, no full sliding (§4.1.3, Fig. 39a, line 833)",
                    f"peak creep {worst * 100:.1f} % (notches {notches[0]}–{notches[-1]})", below,
                    "" if below else "the 1/6 model's creep overshoots past the limit after the oil change",
                    "" if below else DISAGREES, "the stated side of the printed limit: the PI acts only from 7 %, so "
                    "the claim tests that it holds the overshoot within 3 points of its threshold"),
              Claim("higher notches give higher peak creep after the oil change (1/6 model)",
                    "“under higher notches, the peak creeps are higher” (§4.1.3, Fig. 39a, line 833)",
                    ", ".join(f"n{n}: {peaks[n] * 100:.1f} %" for n in notches), monotone,
                    "" if monotone else "a higher notch gives a lower peak creep in ours", "" if monotone else DISAGREES,
                    "the stated order: non-decreasing with the notch (0.01-point slack)")]
    # Paper A: full model, one PI per bogie at 6 %, notch 8 from 10 km/h, dry → oil on all axles
    sec = 3.0 if quick else 6.0
    amap = FrictionMap.from_list([(PAPER_A["switch_s"], "oil")], before="dry_tian", trigger="time")
    h = controlled({"pi_creep_bogie": lambda env: make("pi_creep_bogie", env, gains="thesis", threshold=PAPER_A["threshold"],
                                                       target_offset=0.0, filter_tau=0.0)},
                   {"friction": amap, "initial_speed": 10.0 * KMH, "notch": 8}, sec)["pi_creep_bogie"]
    t = h["time"]
    after = t > PAPER_A["switch_s"]
    steady = t > sec - 1.0
    over = {}
    for j, label in ((1, "middle"), (2, "rear")):
        for key in ("creep", "tractive_force"):
            ss = float(h[key][steady, j].mean())
            over[label, key] = float(h[key][after, j].max()) / ss - 1.0
    dt = t[1] - t[0]
    _, f_body = _oscillation(t[after], h["body_pitch"][after], dt)
    _, f_bogie = _oscillation(t[after], h["bogie_pitch"][after, 0], dt)
    thesis_over = {("middle", "creep"): 0.33, ("rear", "creep"): 0.50, ("middle", "tractive_force"): 0.47,
                   ("rear", "tractive_force"): 0.58}
    # Paper A prints no parameter table for its full model (only its modal Table 1, which differs from Table 1:
    # case 4): whatever ours gives, these are comparisons with an unknown model, never a reproduction.
    paper_a = ("Paper A prints no parameter table of its model (its modal Table 1 differs from thesis Table 1, case 4), "
               f"nor its Polach set for oil, the switch instant or its PI gains; ours: the {parameter_set_name()!r} "
               "locomotive, Table 2 dry → oil, all axles at 0.5 s, thesis gains")
    for (label, key), th in thesis_over.items():
        ours = over[label, key]
        ok = abs(ours - th) <= 0.10
        claims.append(Claim(f"Paper A dry → oil, bogie PI at 6 %: {label}-axle {key.replace('_', ' ')} overshoot over "
                            "its oily steady state", f"≈ {th * 100:.0f} % (Paper A, Fig. 4)", f"{ours * 100:.0f} %", ok,
                            paper_a, NOT_PRINTED))
    for what, th, ours in (("car-body pitch", 1.5, f_body), ("bogie pitch", 12.0, f_bogie)):
        ok = abs(ours - th) / th <= 0.15
        claims.append(Claim(f"Paper A dry → oil: {what} response frequency", f"≈ {th:g} Hz (Paper A)", f"{ours:.1f} Hz",
                            ok, paper_a, NOT_PRINTED))
    plt, path = _fig(out, "oil_transients.png")
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for n, r in runs.items():
        axes[0].plot(r.speed * 3.6, r.creep * 100, label=f"notch {n}", lw=1)
    axes[0].axhline(OIL_CREEP_LIMIT * 100, color="k", ls=":")
    axes[0].set(xlabel="speed (km/h)", ylabel="creep (%)", title="1/6 model, dry → oil at 20 km/h, PI 7 %")
    for j in range(6):
        axes[1].plot(t, h["creep"][:, j] * 100, label=f"axle {j + 1}", lw=1)
    axes[1].set(xlabel="time (s)", ylabel="creep (%)", title="Paper A: full model, bogie PI 6 %, dry → oil")
    _save(fig, axes, path)
    text = ("§4.1.3: the 1/6 model (case 3's GT46MAC data), dry (Table 2) → oil when the axle reaches 20 km/h, the "
            "thesis PI (eq. 3.27 gains) active above 7 % creep, every notch. Paper A: the full model, notch 8 from "
            "10 km/h, `pi_creep_bogie` at 6 % (no target offset, no filter: Paper A describes neither), all axles "
            "dry → oil at 0.5 s (not printed). The DC drive's runs are in case 11.\n\n"
            "![oil transients](validation/oil_transients.png)\n")
    return Case("10. Dry → oil transients (§4.1.3 Fig. 39, Paper A)", claims, text)
