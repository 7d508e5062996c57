"""Validation case 9. Force oscillations after a friction change (Paper F)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from loco_env.physics.multibody import modal_analysis
from loco_env.track import FrictionMap
from .common import (DISAGREES, KMH, NOT_PRINTED, Case, Claim, _mode_of, _oscillation, controlled,
                     model_params, parameter_set_name)

PAPER_F_SWITCH_S = 5.0  # Paper F §2.1 (seed line 2648): "a change from dry to wet conditions after 5s during acceleration"
PAPER_F_START_KMH = 10.0  # not printed: ours, the thesis' low-speed case
PAPER_F_FREQUENCY, PAPER_F_FAMILY, PAPER_F_SHARE = 3.7, "bogie vertical", 0.01  # line 2708: 3.7 Hz, bogie vertical 3.72 Hz, ~1 %
PAPER_F_CASE = {"friction": FrictionMap.from_list([(PAPER_F_SWITCH_S, "wet")], before="dry", trigger="time"),
                "initial_speed": PAPER_F_START_KMH * KMH, "notch": 8}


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
    # Paper F §3's model "is slightly different" from Table 1 (line 2708) and prints no table of its own:
    # a miss is its unprinted parameters unless the set in use has a bogie vertical mode near 3.7 Hz too.
    miss_kind = NOT_PRINTED if not any(abs(f - PAPER_F_FREQUENCY) / PAPER_F_FREQUENCY <= 0.15 for f in ours_family) \
        else DISAGREES
    miss_why = (f"Paper F's model differs from Table 1 (line 2708: \"the specification of this model is slightly "
                f"different\") and its parameters are not printed; its bogie vertical mode is at 3.72 Hz, ours "
                f"({pset!r}) at {fam_txt} Hz")
    claims = [Claim("normal-load oscillation after the dry → wet change", "≈ 1 % of ≈ 220 kN (Paper F §2.3)",
                    f"{amp / 1e3:.2f} kN = {share * 100:.2f} % of {mean / 1e3:.0f} kN", ok_amp,
                    "" if ok_amp else f"{miss_why}; {explain}", "" if ok_amp else miss_kind),
              Claim("oscillation frequency", "≈ 3.7 Hz (Paper F §2.3)", f"{f_dom:.1f} Hz", ok_f,
                    "" if ok_f else f"{miss_why}; ours rings at the nearest mode {_mode_of(f_dom)}",
                    "" if ok_f else miss_kind),
              Claim("the oscillation is the bogie vertical mode of the model", "bogie vertical mode, 3.72 Hz (Paper F)",
                    f"nearest mode of ours {near:.1f} Hz ({family})", ok_fam,
                    "" if ok_fam else f"the oscillation sits at our {family} mode ({near:.1f} Hz), not the bogie vertical "
                    f"({fam_txt} Hz); {miss_why}", "" if ok_fam else miss_kind)]
    return Case("9. Force oscillations after a friction change (Paper F)", claims,
                f"`pi_creep_bogie` (Paper F §2.5: engaged above 4 %, target 3.5 %, output low-pass), notch 8 from "
                f"{PAPER_F_START_KMH:g} km/h (not printed), dry → wet at {PAPER_F_SWITCH_S:g} s for all axles (Paper F's time "
                "trigger, line 2648), axle 1, 3 s after the change; detrended with a 0.5-s moving mean; amplitude = half "
                f"peak-to-peak; frequency = FFT peak above 1 Hz; family = the nearest mode's largest kinetic-energy share. "
                f"Our bogie vertical mode: {fam_txt} Hz. Why: {explain}.\n")
