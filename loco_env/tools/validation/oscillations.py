"""Validation case 9. Force oscillations after a friction change (Paper F)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...physics.multibody import modal_analysis
from .common import (FAMILY_DOFS, THESIS_INCONSISTENCY, Case, Claim, _mode_of, _oscillation, controlled,
                     dominant_dofs)


def case_oscillations(out: Path, quick: bool) -> Case:
    sec = 10.0 if quick else 14.0  # the all-axle wet change comes at 11 km/h: ≈ 8 s in with this controller
    runs = controlled({"pi_creep_bogie": "pi_creep_bogie", "pi_creep": "pi_creep", "notch": "notch"},
                      "thesis_low_speed", sec)
    h = runs["pi_creep_bogie"]
    wet = np.array([c == "wet" for c in h["condition"][:, 0]])
    t = h["time"]
    dt = t[1] - t[0]
    t0 = t[wet][0]
    sel = (t >= t0) & (t < t0 + 3.0)
    n = h["normal_force"][sel, 0]
    amp, f_dom = _oscillation(t[sel], n, dt)
    before = (t >= 1.0) & (t < t0)  # dry, after the start transient
    amp_dry, f_dry = _oscillation(t[before], h["normal_force"][before, 0], dt)
    ring = {n: _oscillation(t[before], r["normal_force"][before, 0], dt)[0] for n, r in runs.items()}
    tq_amp, tq_f = _oscillation(t[sel], h["axle_torque"][sel, 0], dt)
    modes = modal_analysis()
    k_near = int(np.argmin(np.abs(modes.frequency_hz - f_dom)))
    near = float(modes.frequency_hz[k_near])
    dominant = dominant_dofs(modes)
    family = next((n for n, dofs in FAMILY_DOFS.items() if dominant[k_near] in dofs), dominant[k_near])
    mode_of = _mode_of
    bounce = float(min(f for f, d in zip(modes.frequency_hz, dominant) if d in FAMILY_DOFS["bogie vertical"]))
    mean = float(n.mean())
    explain = (f"on wet the bogie PI modulates the axle-1 torque by ±{tq_amp / 1e3:.0f} kN·m at {tq_f:.1f} Hz "
               f"(nearest mode: {mode_of(tq_f)}), and already on dry before the change the axle-1 load rings by "
               f"±{amp_dry / 1e3:.1f} kN at {f_dry:.1f} Hz ({mode_of(f_dry)}); over the same dry stretch it rings by "
               f"±{ring['pi_creep'] / 1e3:.1f} kN with the per-axle `pi_creep` and ±{ring['notch'] / 1e3:.1f} kN with the "
               "notch alone: the bogie controller's common torque cut on all three axles, reacting on the bogie frame "
               "(interpretation 6), drives the bogie-pitch resonance that Table 1's primary damping hardly damps")
    ok_amp = 0.3 < amp / mean * 100 < 3
    claims = [Claim("normal-load oscillation after the dry → wet change", "≈ 1 % of ≈ 220 kN (Paper F §2.3)",
                    f"{amp / 1e3:.2f} kN = {amp / mean * 100:.2f} % of {mean / 1e3:.0f} kN", ok_amp,
                    "" if ok_amp else f"Table 1's primary suspension (ζ = 0.005 in bogie pitch) against Paper F's own model, "
                    f"which differs from Table 1 (line 2708: \"the specification of this model is slightly different\"; "
                    f"its bogie mode is a damped 3.7 Hz): {explain}",
                    "" if ok_amp else THESIS_INCONSISTENCY),
              Claim("oscillation frequency", "≈ 3.7 Hz (Paper F §2.3)", f"{f_dom:.1f} Hz", abs(f_dom - 3.7) / 3.7 <= 0.15,
                    "" if abs(f_dom - 3.7) / 3.7 <= 0.15 else "our bogie modes follow Table 1's primary suspension "
                    f"(89 MN/m per axle): bogie pitch 14.1 Hz, bounce {bounce:.1f} Hz (case 4), not Paper F's 3.72 Hz, "
                    "whose model differs from Table 1 (line 2708)", "" if abs(f_dom - 3.7) / 3.7 <= 0.15 else THESIS_INCONSISTENCY),
              Claim("the oscillation sits at a bogie suspension mode of the model", "bogie vertical mode (Paper F)",
                    f"nearest mode of ours {near:.1f} Hz ({family})", abs(f_dom - near) / near <= 0.15 and
                    family.startswith("bogie"), "" if family.startswith("bogie") else "a forced response")]
    return Case("9. Force oscillations after a friction change (Paper F)", claims,
                "`pi_creep_bogie` (Paper F §2.5: engaged above 4 %, target 3.5 %, output low-pass), `thesis_low_speed`, "
                "axle 1, 3 s after the wet change; detrended with a 0.5-s moving mean; amplitude = half peak-to-peak; "
                f"frequency = FFT peak above 1 Hz. Our bogie vertical mode: {bounce:.1f} Hz (case 4). Why: {explain}.\n")
