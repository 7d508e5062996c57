"""Validation case 12. Dynamic response to a friction change (§4.1.1 Fig. 32–33, Paper F Fig. 7–8):
which reading of the suspension reproduces the frequencies the thesis' time histories show."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .common import (NOT_PRINTED, THESIS_INCONSISTENCY, Case, Claim, _fig, _mode_of, _save, controlled,
                     parameter_set_name, under, window)
from .oscillations import PAPER_F_CASE, PAPER_F_SWITCH_S

FIG32_HZ = 3.4  # §4.1.1 (seed line 725): "the dynamic response of the axles has a frequency component of about 3.4 Hz"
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


def _claim(what: str, thesis: str, f: float, target: float, table1_reason: str) -> Claim:
    ok = abs(f - target) / target <= TOLERANCE
    pset = parameter_set_name()
    if ok:
        return Claim(what, thesis, f"{f:.2f} Hz", True)
    shown = "no peak" if np.isnan(f) else f"{f:.2f} Hz"
    # Table 1 as printed against a response the thesis shows from its own model; a fitted set against a model
    # (Paper F's) whose parameters are not printed
    kind = THESIS_INCONSISTENCY if pset == "table1" and table1_reason else NOT_PRINTED
    ours = (f"ours ({pset!r} set) shows no spectral peak in the band above 5 % of its strongest" if np.isnan(f) else
            f"ours ({pset!r} set) responds at {f:.2f} Hz, nearest mode {_mode_of(f)}")
    why = (f"{ours}; "
           + (table1_reason if kind == THESIS_INCONSISTENCY else
              "the model behind this figure differs from Table 1 and its parameters are not printed"))
    return Claim(what, thesis, shown, False, why, kind)


def case_response(out: Path, quick: bool) -> Case:
    table1 = ("Table 1's primary as printed (89 MN/m, 10 kN·s/m per axle) puts the bogie modes at 14 and 23 Hz, "
              "while the thesis' own time history of the same model shows this frequency: the printed values and "
              "the printed response disagree (docs/model.md interpretation 50)")
    # Fig. 32: notch 8, all axles dry → wet at 11 km/h, no creep control (the model validation of §4.1.1)
    sec = 9.0 if quick else 10.0
    h = controlled({"notch": "notch"}, "thesis_low_speed", sec)["notch"]
    wet = window(h, "wet", skip=0.0)
    t0 = float(h["time"][wet][0]) if wet.any() else float("nan")
    sel = (h["time"] >= t0) & (h["time"] < t0 + LOOK)
    # above 2 Hz: the thesis' body modes are at 0.4-0.45 Hz (Table 5), ours at 1.4-1.8 Hz (case 4)
    f32 = _peak(h["time"][sel], h["normal_force"][sel, 0], 2.0, 30.0) if sel.sum() > 50 else float("nan")
    claims = [_claim("axle response after the simultaneous dry → wet change at 11 km/h (notch 8, no controller)",
                     f"≈ {FIG32_HZ} Hz (§4.1.1 Fig. 32, seed line 725)", f32, FIG32_HZ, table1)]
    # Paper F Fig. 7-8: notch 8, bogie PI, dry → wet at 5 s
    hf = controlled({"pi_creep_bogie": "pi_creep_bogie"}, PAPER_F_CASE, PAPER_F_SWITCH_S + LOOK)["pi_creep_bogie"]
    after = hf["time"] >= PAPER_F_SWITCH_S
    f_body = _peak(hf["time"][after], hf["body_pitch"][after], 0.5, 5.0)
    f_bogie = _peak(hf["time"][after], hf["bogie_pitch"][after, 1], 5.0, 40.0)
    claims += [_claim("car-body pitching after the dry → wet change (Paper F's run)",
                      f"≈ {PAPER_F_BODY_HZ} Hz (Paper F Fig. 8; its Table 1: 1.4 Hz)", f_body, PAPER_F_BODY_HZ, ""),
               _claim("rear-bogie pitching after the dry → wet change (Paper F's run)",
                      f"≈ {PAPER_F_BOGIE_HZ:g} Hz (Paper F Fig. 7; its Table 1: 12 Hz)", f_bogie, PAPER_F_BOGIE_HZ, "")]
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
    text = (f"Strongest spectral peak (a local maximum, not a band edge) of the detrended signal over the {LOOK:g} s after the change: axle-1 normal force (which follows "
            "the wheelset's vertical displacement through the contact spring) in 2–30 Hz for Fig. 32 (above the body modes: "
            "the thesis' are at 0.4–0.45 Hz, Table 5, ours at 1.4–1.8 Hz, case 4); body pitch in "
            "0.5–5 Hz and rear-bogie pitch in 5–40 Hz for Paper F. Paper F's start speed is not printed (ours "
            "10 km/h, case 9).\n\n![response](validation/response.png)\n")
    return Case("12. Dynamic response to a friction change (Fig. 32–33, Paper F Fig. 7–8)", claims, text)


def bogie_pi_on_dry() -> tuple[float, float]:
    """(mean total force, kN; axle-1 load range, kN) of the thesis-gain ``pi_creep_bogie`` on ``thesis_low_speed``'s
    dry stretch (1 s after the start to the wet change, 1 ms, exact sensors) on the active parameter set."""
    h = controlled({"pi_creep_bogie": "pi_creep_bogie"}, "thesis_low_speed", 9.0)["pi_creep_bogie"]
    dry = window(h, "dry", skip=1.0)
    n = h["normal_force"][dry, 0]
    return float(h["total_tractive_force"][dry].mean() / 1e3), float((n.max() - n.min()) / 1e3)


def set_table(out: Path) -> str:
    """Markdown: this case's three frequencies and the bogie PI on dry rail for every parameter set (``python -m
    tools.validation.response``; docs/model.md interpretation 50)."""
    from loco_env.params import PARAMETER_SETS
    rows = ["| set | Fig. 32 axle response (≈ 3.4 Hz) | Paper F body pitching (≈ 1.5 Hz) | Paper F rear-bogie "
            "pitching (≈ 13 Hz) | `pi_creep_bogie` (thesis gains, 1 ms) on `thesis_low_speed`'s dry stretch: mean force, "
            "axle-1 load range |", "|---|---|---|---|---|"]
    for name in PARAMETER_SETS:
        with under(parameter_set=name):
            case = case_response(out, True)
            force, swing = bogie_pi_on_dry()
        rows.append(f"| `{name}` | " + " | ".join(f"{c.ours}{' ✓' if c.agrees else ''}" for c in case.claims)
                    + f" | {force:.0f} kN, {swing:.0f} kN |")
    return "\n".join(rows)


if __name__ == "__main__":
    import tempfile
    print(set_table(Path(tempfile.mkdtemp())))
