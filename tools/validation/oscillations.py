"""Validation case 9. Force oscillations after a friction change (Paper F)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from loco_env.physics.multibody import modal_analysis
from loco_env.track import FrictionMap
from .common import (KMH, NOT_PRINTED, OTHER_MODEL, PAPER_F_SET, THESIS_INCONSISTENCY, TOL_FREQUENCY, Case, Claim,
                     _mode_of, _oscillation, controlled, is_paper_f_model, model_params, parameter_set_name, under)

PAPER_F_SWITCH_S = 5.0  # Paper F §2.1 (seed line 2648): "a change from dry to wet conditions after 5s during acceleration"
PAPER_F_START_KMH = 10.0  # not printed: ours, the thesis' low-speed case
PAPER_F_FREQUENCY, PAPER_F_FAMILY, PAPER_F_SHARE = 3.7, "bogie vertical", 0.01  # line 2708: 3.7 Hz, bogie vertical 3.72 Hz, ~1 %
PAPER_F_CASE = {"friction": FrictionMap.from_list([(PAPER_F_SWITCH_S, "wet")], before="dry", trigger="time"),
                "initial_speed": PAPER_F_START_KMH * KMH, "notch": 8}


TABLE3 = ("Paper F's Table 3 (lines 2612–2640) prints Table 1's values field for field (the `paper_f` set = `table1`, "
          "v0)")


def _why(pset: str, fam_txt: str, f_dom: float, explain: str) -> dict[str, str]:
    """The reason of each claim that misses: on Paper F's own parameters traced to the lines that show it, on any
    other set the model it follows instead (issue 42)."""
    trace = ("Paper F's 3.72 Hz “bogie vertical” (line 2708, “as listed in Table 1”) is neither its own Table 1's bogie "
             "vertical, 7.2 Hz (lines 2540–2541), nor a mode of its Table 3's parameters (bogie 12 121 kg on 3 × 89 MN/m, "
             "lines 2615, 2620: √(3 k_p / m_b) / 2π = 23.6 Hz); it is Table 5's mode-4 eigenvalue −2.201 ± 23.333i = "
             "3.71 Hz (line 698, printed there as 3.31 Hz), the in-phase body pitch and bogie longitudinal mode of Ch. 4's "
             "model (line 708), whose counterpart in ours is the bogie-longitudinal mode at 2.5 Hz (the wheelsets move "
             "with the bogie longitudinally, m_b + 3 m_w; Table 5's mode 3 is the bogie frame alone on this spring: "
             "interpretation 3)")
    if not is_paper_f_model():
        other = (f"the {pset!r} set is not Paper F's model: {TABLE3}; it follows Ch. 4's ≈ 3.4-Hz model "
                 f"(docs/parameter_sets.md), so this compares it with another model's result; ours ({pset!r}): ")
        return {"amp": f"{other}{explain}", "f": f"{other}rings at {_mode_of(f_dom)}; {trace}",
                "fam": f"{other}bogie vertical at {fam_txt} Hz; Paper F's 3.72 Hz: the frequency row"}
    return {"amp": (f"Paper F does not print its PI gains nor its filter (§2.5, lines 2594–2596: “tuned”, “includes a "
                    f"filter”; ours: the thesis' eq. 3.27 gains at 1 ms); with Table 3's own primary damping (10 kN·s/m "
                    f"per axle, line 2627) the bogie pitch has ζ = 0.005 and {explain}"),
            "f": f"{TABLE3}, and they leave no mode within 15 % of 3.7 Hz; {trace}; ours rings at {_mode_of(f_dom)}",
            "fam": (f"{TABLE3}: their bogie vertical is at {fam_txt} Hz, while Paper F's own Table 1 prints 7.2 Hz "
                    "(lines 2540–2541) and its text 3.72 Hz (line 2708) — three values for one mode; the frequency row "
                    "traces the 3.72")}


def _modal_trace(quick: bool) -> str:
    """The same run on the 'modal' set (Table 1 with Paper A's bogie-pitch decay rate, line 1332): how much of the
    miss on Paper F's parameters is the ζ = 0.005 bogie pitch."""
    with under(parameter_set="modal"):
        h = controlled({"pi_creep_bogie": "pi_creep_bogie"}, PAPER_F_CASE,
                       PAPER_F_SWITCH_S + (3.0 if quick else 5.0))["pi_creep_bogie"]
    t = h["time"]
    after = (t >= PAPER_F_SWITCH_S) & (t < PAPER_F_SWITCH_S + 3.0)
    amp, f = _oscillation(t[after], h["normal_force"][after, 0], t[1] - t[0])
    return (f" Trace: the same run on the `modal` set (Table 3 with the primary damping fitted to Paper A's bogie-pitch "
            f"decay, −4.9 ± 75.7i, line 1332; Paper F's Table 1 is Paper A's in Hz) swings ±{amp / 1e3:.1f} kN = "
            f"{amp / float(h['normal_force'][after, 0].mean()) * 100:.1f} % at {f:.1f} Hz: the damped bogie pitch no longer "
            "rings, and what is left sits at the bogie-longitudinal mode, ours' counterpart of Table 5's mode 4.")


def case_oscillations(out: Path, quick: bool) -> Case:
    sec = PAPER_F_SWITCH_S + (3.0 if quick else 5.0)
    runs = controlled({"pi_creep_bogie": "pi_creep_bogie", "pi_creep": "pi_creep", "notch": "notch"}, PAPER_F_CASE, sec)
    h = runs["pi_creep_bogie"]
    t = h["time"]
    dt = t[1] - t[0]
    after = (t >= PAPER_F_SWITCH_S) & (t < PAPER_F_SWITCH_S + 3.0)
    n = h["normal_force"][after, 0]
    amp, f_dom = _oscillation(t[after], n, dt)
    before = (t >= 1.0) & (t < PAPER_F_SWITCH_S)  # dry, after the start transient
    amp_dry, f_dry = _oscillation(t[before], h["normal_force"][before, 0], dt)
    ring = {k: _oscillation(t[before], r["normal_force"][before, 0], dt)[0] for k, r in runs.items()}
    tq_amp, tq_f = _oscillation(t[after], h["axle_torque"][after, 0], dt)
    modes = modal_analysis(model_params())
    k_near = int(np.argmin(np.abs(modes.frequency_hz - f_dom)))
    near, family = float(modes.frequency_hz[k_near]), modes.family(k_near)
    ours_family = [float(f) for k, f in enumerate(modes.frequency_hz) if modes.family(k) == PAPER_F_FAMILY]
    mean = float(n.mean())
    share = amp / mean
    pset = parameter_set_name()
    explain = (f"on wet the bogie PI modulates the axle-1 torque by ±{tq_amp / 1e3:.0f} kN·m at {tq_f:.1f} Hz "
               f"(nearest mode: {_mode_of(tq_f)}); on dry before the change the axle-1 load rings by "
               f"±{amp_dry / 1e3:.1f} kN at {f_dry:.1f} Hz ({_mode_of(f_dry)}), by ±{ring['pi_creep'] / 1e3:.1f} kN with the "
               f"per-axle `pi_creep` and ±{ring['notch'] / 1e3:.1f} kN with the notch alone")
    ok_amp = 0.3 * PAPER_F_SHARE < share < 3 * PAPER_F_SHARE
    ok_f = abs(f_dom - PAPER_F_FREQUENCY) / PAPER_F_FREQUENCY <= 0.15
    ok_fam = family == PAPER_F_FAMILY and abs(f_dom - near) / near <= 0.15
    fam_txt = "/".join(f"{f:.1f}" for f in sorted(set(np.round(ours_family, 1)))) or "—"
    why = _why(pset, fam_txt, f_dom, explain)
    # on Paper F's own parameters a miss is classed by its cause; on another set every row, match or miss, compares
    # that set with another model's result
    kinds = ({k: "" if ok else (NOT_PRINTED if k == "amp" else THESIS_INCONSISTENCY)
              for k, ok in (("amp", ok_amp), ("f", ok_f), ("fam", ok_fam))}
             if is_paper_f_model() else dict.fromkeys(("amp", "f", "fam"), OTHER_MODEL))
    claims = [Claim("normal-load oscillation after the dry → wet change", "≈ 1 % of ≈ 220 kN (Paper F §2.3, line 2708)",
                    f"{amp / 1e3:.2f} kN = {share * 100:.2f} % of {mean / 1e3:.0f} kN", ok_amp,
                    why["amp"] if kinds["amp"] else "", kinds["amp"], "0.3×–3× of 1 %: an amplitude of a transient read "
                    "off a figure (“approximately 2 kN”); a factor 3 either way separates it from the next orders"),
              Claim("oscillation frequency", "≈ 3.7 Hz (Paper F §2.3, line 2708)", f"{f_dom:.1f} Hz", ok_f,
                    why["f"] if kinds["f"] else "", kinds["f"], TOL_FREQUENCY),
              Claim("the oscillation is the bogie vertical mode of the model", "bogie vertical mode, 3.72 Hz (Paper F, "
                    "line 2708)", f"nearest mode of ours {near:.1f} Hz ({family})", ok_fam,
                    why["fam"] if kinds["fam"] else "", kinds["fam"], "the nearest mode, within ±15 %, is of that family")]
    trace = _modal_trace(quick) if pset == PAPER_F_SET else ""
    return Case("9. Force oscillations after a friction change (Paper F)", claims,
                f"`pi_creep_bogie` (Paper F §2.5: engaged above 4 %, target 3.5 %, output low-pass), notch 8 from "
                f"{PAPER_F_START_KMH:g} km/h (not printed), dry → wet at {PAPER_F_SWITCH_S:g} s for all axles (Paper F's time "
                "trigger, line 2648), axle 1, 3 s after the change; detrended with a 0.5-s moving mean; amplitude = half "
                f"peak-to-peak; frequency = FFT peak above 1 Hz; family = the nearest mode's largest kinetic-energy share. "
                f"Our bogie vertical mode: {fam_txt} Hz. Why: {explain}.{trace}\n")
