"""Validation case 12. Dynamic response to a friction change (§4.1.1 Fig. 32–33, Paper F Fig. 7–8):
which reading of the suspension reproduces the frequencies the thesis' time histories show."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from loco_env.physics.multibody import modal_analysis
from loco_env.tools.suspension_fit import FITS
from .common import (BY_CONSTRUCTION, OTHER_MODEL, REPRODUCED, THESIS_INCONSISTENCY, TOL_FREQUENCY, Case, Claim, _fig, _mode_of,
                     _save, controlled, is_paper_f_model, model_params, parameter_set_name, under, window)
from .oscillations import PAPER_F_CASE, PAPER_F_SWITCH_S, TABLE3

FIG32_HZ = 3.4  # §4.1.1 (seed line 726): "the dynamic response of the axles has a frequency component of about 3.4 Hz"
FIG33_HZ = 3.3  # §4.1.1 (seed line 733): body pitch and bogie 1 vertical "in phase with similar frequency of about 3.3"
PAPER_F_BODY_HZ, PAPER_F_BOGIE_HZ = 1.5, 13.0  # Paper F §2.1: body pitching "about 1.5 Hz", bogie pitching "roughly 13Hz"
TOLERANCE = 0.15
LOOK = 3.0  # s after the change


def _peak(t: np.ndarray, y: np.ndarray, lo: float, hi: float) -> float:
    """Frequency of the strongest spectral peak of y(t) in (lo, hi) Hz after removing its linear trend (Hann window,
    zero-padded 8× so that the peak of a 3-s record is located to ≈ 0.04 Hz rather than its 0.33-Hz bins); NaN when
    the band holds no peak above 5 % of the strongest one."""
    dt = float(t[1] - t[0])
    y = y - np.polyval(np.polyfit(t, y, 1), t)
    n = 8 * y.size
    spec = np.abs(np.fft.rfft(y * np.hanning(y.size), n))
    freq = np.fft.rfftfreq(n, dt)
    # the strongest local maximum inside the band that stands above the Hann window's sidelobes (−31.5 dB,
    # 0.027 of a peak) of the strongest component anywhere: a mode below ``lo`` leaking in is no peak
    floor = 0.05 * spec[freq > 0.2].max()
    inner = np.flatnonzero((freq > lo) & (freq < hi))
    peaks = [i for i in inner if spec[i] > spec[i - 1] and spec[i] >= spec[i + 1] and spec[i] >= floor]
    return float(freq[max(peaks, key=lambda i: spec[i])]) if peaks else float("nan")


def _nearest(f: float) -> tuple[str, float]:
    """(family, frequency) of the active set's mode nearest to f Hz."""
    m = modal_analysis(model_params())
    k = int(np.argmin(np.abs(m.frequency_hz - f)))
    return m.family(k), float(m.frequency_hz[k])


def _claim(what: str, thesis: str, f: float, target: float, paper_f: bool, reason: str) -> Claim:
    """One frequency claim: ``paper_f`` claims are about Paper F's model (a test only of a set that is its Table 3), the
    others about Ch. 4's (§4.1.1); a match at the mode a set is fitted to holds by construction (issue 42)."""
    ok = abs(f - target) / target <= TOLERANCE
    pset = parameter_set_name()
    shown = "no peak" if np.isnan(f) else f"{f:.2f} Hz"
    ours = (f"ours ({pset!r} set) shows no spectral peak in the band above 5 % of its strongest" if np.isnan(f) else
            f"ours ({pset!r} set) responds at {f:.2f} Hz, nearest mode {_mode_of(f)}")
    if paper_f and not is_paper_f_model():
        return Claim(what, thesis, shown, ok, f"{ours}; the {pset!r} set is not Paper F's model: {TABLE3}, whose run "
                     "is the `paper_f` column; this set follows Ch. 4's ≈ 3.4-Hz model, so the row compares it with "
                     "another model's result", OTHER_MODEL, TOL_FREQUENCY)
    if ok and FITS.get(pset) is not None and not paper_f and _nearest(f)[0] == "bogie pitch":
        return Claim(what, thesis, shown, ok, f"{ours}: the mode the {pset!r} set's primary is fitted to (Papers C/D's "
                     "−1.7 ± 20.8i, `loco_env/tools/suspension_fit.py`), so the match is the fit", BY_CONSTRUCTION,
                     TOL_FREQUENCY)
    if ok:
        return Claim(what, thesis, shown, True, tolerance=TOL_FREQUENCY)
    return Claim(what, thesis, shown, False, f"{ours}; {reason}", THESIS_INCONSISTENCY, TOL_FREQUENCY)


def _reasons() -> dict[str, str]:
    """Why each claim misses where it does, from the lines that show it."""
    lo = model_params().loco
    body = math.sqrt(2 * lo.secondary_vertical_stiffness * lo.half_bogie_distance ** 2 / lo.body_pitch_inertia)
    return {
        "fig32": ("Table 1's primary as printed (89 MN/m, 10 kN·s/m per axle, lines 379, 386) puts the bogie modes at 14 "
                  "and 23 Hz, while the thesis' own time history of the model whose parameters Table 1 lists shows this "
                  "frequency: the printed values and the printed response disagree (docs/model.md interpretation 50)"),
        "fig33": ("our body pitch mode rests on Table 1's secondary (5.2 MN/m, 20 kN·s/m per bogie, lines 382, 387) and "
                  "dominates, lightly damped; Table 5's body modes are at 0.4–0.45 Hz with ζ 0.72–0.78 (lines 694–695), "
                  "so the thesis' body pitch shows its mode 4, “in phase locomotive body pitch, bogies' longitudinal” "
                  "(line 708; 3.31 Hz printed, 3.71 Hz from its eigenvalue, line 698), whose counterpart in ours is the "
                  "bogie-longitudinal mode at 2.5 Hz (m_b + 3 m_w, interpretation 3)"),
        "body": (f"{TABLE3}, but not the body pitch inertia: with Table 1's (line 400) and the secondary at ±L1 (lines "
                 f"2623, 2634) the body pitch is √(2 k_s L1² / I_c) / 2π = {body / (2 * math.pi):.2f} Hz on rigid "
                 "bogies — the 1.8 Hz Papers C/D print for the same parameters (lines 1629, 2012) — while Paper F's own "
                 "Table 1 prints 1.4 Hz (line 2536) and its Fig. 8 shows 1.5 Hz (line 2655)"),
        "bogie": (f"{TABLE3}: its bogie pitch is √(2 k_p L2² / I_b) / 2π = 14.3 Hz (lines 2620, 2635; I_b from Table 1, "
                  "line 401) against Paper F's “roughly 13 Hz” (line 2648) and its Table 1's 12 Hz (line 2542)"),
    }


def case_response(out: Path, quick: bool) -> Case:
    why = _reasons()
    # Fig. 32: notch 8, all axles dry → wet at 11 km/h, no creep control (the model validation of §4.1.1)
    sec = 9.0 if quick else 10.0
    h = controlled({"notch": "notch"}, "thesis_low_speed", sec)["notch"]
    wet = window(h, "wet", skip=0.0)
    t0 = float(h["time"][wet][0]) if wet.any() else float("nan")
    sel = (h["time"] >= t0) & (h["time"] < t0 + LOOK)
    enough = sel.sum() > 50
    # above 2 Hz: the thesis' body modes are at 0.4-0.45 Hz (Table 5), ours at 1.4-1.8 Hz (case 4)
    f32 = _peak(h["time"][sel], h["normal_force"][sel, 0], 2.0, 30.0) if enough else float("nan")
    # Fig. 33: the body pitch's strongest component above 0.5 Hz (the thesis': its mode 4, ≈ 3.3 Hz)
    f33 = _peak(h["time"][sel], h["body_pitch"][sel], 0.5, 30.0) if enough else float("nan")
    f33_hi = _peak(h["time"][sel], h["body_pitch"][sel], 2.0, 30.0) if enough else float("nan")
    claims = [_claim("axle response after the simultaneous dry → wet change at 11 km/h (notch 8, no controller)",
                     f"≈ {FIG32_HZ} Hz (§4.1.1 Fig. 32, line 726)", f32, FIG32_HZ, False, why["fig32"]),
              _claim("car-body pitch after the same change (Fig. 32's run)", f"≈ {FIG33_HZ} Hz, in phase with bogie 1 "
                     "vertical (§4.1.1 Fig. 33, line 733)", f33, FIG33_HZ, False,
                     f"{why['fig33']}; ours' strongest body-pitch peak above 2 Hz: "
                     + ("none" if np.isnan(f33_hi) else f"{f33_hi:.2f} Hz"))]
    # Paper F Fig. 7-8: notch 8, bogie PI, dry → wet at 5 s
    hf = controlled({"pi_creep_bogie": "pi_creep_bogie"}, PAPER_F_CASE, PAPER_F_SWITCH_S + LOOK)["pi_creep_bogie"]
    after = hf["time"] >= PAPER_F_SWITCH_S
    f_body = _peak(hf["time"][after], hf["body_pitch"][after], 0.5, 5.0)
    f_bogie = _peak(hf["time"][after], hf["bogie_pitch"][after, 1], 5.0, 40.0)
    claims += [_claim("car-body pitching after the dry → wet change (Paper F's run)",
                      f"≈ {PAPER_F_BODY_HZ} Hz (Paper F Fig. 8, lines 2648, 2655; its Table 1: 1.4 Hz, line 2536)",
                      f_body, PAPER_F_BODY_HZ, True, why["body"]),
               _claim("rear-bogie pitching after the dry → wet change (Paper F's run)",
                      f"≈ {PAPER_F_BOGIE_HZ:g} Hz (Paper F Fig. 7, line 2648; its Table 1: 12 Hz, line 2542)", f_bogie,
                      PAPER_F_BOGIE_HZ, True, why["bogie"])]
    plt, path = _fig(out, "response.png")
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    axes[0].plot(h["time"], h["normal_force"][:, 0] / 1e3, lw=0.8, label="axle 1")
    axes[0].plot(h["time"], h["normal_force"][:, 2] / 1e3, lw=0.8, label="axle 3")
    axes[0].axvline(t0, color="k", ls=":")
    axes[0].set(xlabel="time (s)", ylabel="normal force (kN)", title="Fig. 32's case: notch 8, dry → wet at 11 km/h")
    axes[1].plot(hf["time"], hf["body_pitch"] * 1e3, lw=0.8, label="body pitch")
    axes[1].plot(hf["time"], hf["bogie_pitch"][:, 1] * 1e3, lw=0.8, label="rear bogie pitch")
    axes[1].set(xlabel="time (s)", ylabel="pitch (mrad)", title="Paper F's case: bogie PI, dry → wet at 5 s")
    _save(fig, axes, path)
    text = (f"Strongest spectral peak (a local maximum, not a band edge) of the detrended signal over the {LOOK:g} s "
            "after the change: axle-1 normal force (which follows the wheelset's vertical displacement through the "
            "contact spring) in 2–30 Hz for Fig. 32 (above the body modes: the thesis' are at 0.4–0.45 Hz, Table 5, ours "
            "at 1.4–1.8 Hz, case 4) — on a set fitted to Papers C/D's bogie pitch that band holds the fitted mode, so a "
            "match there is the fit; body pitch in 0.5–30 Hz for Fig. 33 (the thesis' body modes are too damped to show: "
            "its body pitch is its mode 4); body pitch in 0.5–5 Hz and rear-bogie pitch in 5–40 Hz for Paper F. The "
            "Paper F rows test only a set that is Paper F's Table 3 (`table1` = `paper_f`); on any other set they compare "
            "it with another model's result. Paper F's start speed is not printed (ours 10 km/h, case 9).\n\n"
            "![response](validation/response.png)\n")
    return Case("12. Dynamic response to a friction change (Fig. 32–33, Paper F Fig. 7–8)", claims, text)


def bogie_pi_on_dry() -> tuple[float, float]:
    """(mean total force, kN; axle-1 load range, kN) of the thesis-gain ``pi_creep_bogie`` on ``thesis_low_speed``'s
    dry stretch (1 s after the start to the wet change, 1 ms, exact sensors) on the active parameter set."""
    h = controlled({"pi_creep_bogie": "pi_creep_bogie"}, "thesis_low_speed", 9.0)["pi_creep_bogie"]
    dry = window(h, "dry", skip=1.0)
    n = h["normal_force"][dry, 0]
    return float(h["total_tractive_force"][dry].mean() / 1e3), float((n.max() - n.min()) / 1e3)


def set_table(out: Path) -> str:
    """Markdown: this case's four frequencies and the bogie PI on dry rail for every parameter set (``python -m
    tools.validation.response``; docs/model.md interpretation 50)."""
    from loco_env.params import PARAMETER_SETS
    rows = ["| set | Fig. 32 axle response (≈ 3.4 Hz) | Fig. 33 body pitch (≈ 3.3 Hz) | Paper F body pitching (≈ 1.5 Hz) "
            "| Paper F rear-bogie pitching (≈ 13 Hz) | `pi_creep_bogie` (thesis gains, 1 ms) on `thesis_low_speed`'s dry "
            "stretch: mean force, axle-1 load range |", "|---|---|---|---|---|---|"]
    for name in PARAMETER_SETS:
        with under(parameter_set=name):
            case = case_response(out, True)
            force, swing = bogie_pi_on_dry()
        marks = {REPRODUCED: " ✓", BY_CONSTRUCTION: " ✓ (the fit)", OTHER_MODEL: " (another model's result)"}
        rows.append(f"| `{name}` | " + " | ".join(f"{c.ours}{marks.get(c.kind, '')}" for c in case.claims)
                    + f" | {force:.0f} kN, {swing:.0f} kN |")
    return "\n".join(rows)


if __name__ == "__main__":
    import tempfile
    print(set_table(Path(tempfile.mkdtemp())))
