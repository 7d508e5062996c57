"""Validation case 11. The detailed drives (Paper F, Paper A, §4.1.3 Fig. 39b)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from baselines import make
from loco_env.tools.drive_report import ripple, step_metrics
from loco_env.track import FrictionMap
from .common import (DISAGREES, KMH, NOT_PRINTED, OIL_PI_THRESHOLD, OIL_SWITCH_KMH, PAPER_A, TOL_FREQUENCY, Case, Claim,
                     _fig, _mode_of, _oscillation, _save, controlled, model_params, parameter_set_name)
from .oscillations import PAPER_F_CASE, PAPER_F_SWITCH_S

PAPER_F = {"rise_s": {"envelope": 0.02, "induction": 0.13}, "delay_s": 0.3, "force_var": 0.006, "force_hz": 3.7,
           "settle_s": 30.0}


TOL_TIME = "±15 % relative: the project's tolerance for times, read off a figure's time axis"
SETTLE_BAND = 0.002  # creep: "settled" once every axle stays within 0.2 points of its final value
LONG_RUN_S = 50.0  # Paper F: settled after ≈ 30 s; the run must be well longer for the measure to mean anything


DRIVE_DIFFERENCE = ("Paper F prints neither the motor parameters (it cites [17]) nor the DTC tuning; ours tracks its "
                    "torque reference within 1–6 ms (docs/drives.md), so the creep after the change is set by the "
                    "mechanics and the controller, as with the envelope drive (figure)")
PAPER_F_MODEL = ("Paper F's mechanical parameters are printed — its Table 3 (lines 2612–2640) is Table 1 field for field, "
                 "the `paper_f` set = `table1` — but its motor parameters (it cites [17], line 2588), its PI gains and "
                 "filter (lines 2594–2596) are not, and its “3.72 Hz bogie vertical” (line 2708) is no mode of its own "
                 "parameters (case 9)")


def _after_change(h: dict, axle: int = 0) -> tuple[np.ndarray, float]:
    """(mask of samples after the first change of axle's condition, time of the change)."""
    cond = h["condition"][:, axle]
    i = int(np.argmax(cond != cond[0]))
    t = h["time"]
    return t >= t[i], float(t[i])


def _rise_to_peak(h: dict, window_s: float = 1.0) -> float:
    """Time from the friction change to axle 1's creep peak within ``window_s``, s."""
    after, t0 = _after_change(h)
    sel = after & (h["time"] < t0 + window_s)
    return float(h["time"][sel][np.argmax(h["creep"][sel, 0])] - t0)


def _settling_time(h: dict) -> float:
    """Time after the change until every axle's creep stays within SETTLE_BAND of its mean over the
    last 2 s (the run's end if it never settles), s."""
    after, t0 = _after_change(h)
    t = h["time"]
    final = h["creep"][t > t[-1] - 2.0].mean(axis=0)
    off = np.abs(h["creep"] - final).max(axis=1) > SETTLE_BAND
    late = np.flatnonzero(after & off)
    return float(t[late[-1]] - t0) if late.size else 0.0


def _bogie_pi() -> dict:
    """The designed-gain bogie PI: with the thesis' gains at 1 ms it chatters between zero and full torque
    on this model (a limit cycle, case 9), which leaves no transient to time."""
    return {"pi_creep_bogie": lambda env: make("pi_creep_bogie", env)}


def _paper_f_transient(quick: bool) -> tuple[dict[str, dict], list[Claim]]:
    """Paper F's dry → wet change on each drive (case 9's run): the creep rise, the drive's lag, the torque
    ripple and the force variation 1–3 s after the change; returns (the runs by drive, the claims)."""
    # Paper F switches all axles dry → wet 5 s into the run (line 2648): case 9's scenario
    sec = (6.0 if quick else 10.0) + PAPER_F_SWITCH_S
    runs = {k: controlled(_bogie_pi(), PAPER_F_CASE, sec, model_params().with_drive(k))["pi_creep_bogie"]
            for k in ("envelope", "induction", "induction_dtc")}
    rise = {k: _rise_to_peak(h) for k, h in runs.items()}
    claims = []
    for k in ("induction", "induction_dtc"):
        ok = abs(rise[k] - PAPER_F["rise_s"]["induction"]) / PAPER_F["rise_s"]["induction"] <= 0.15
        claims.append(Claim(f"creep rise to its peak after dry → wet, detailed drive ({k}), bogie PI",
                            "≈ 0.13 s, against 0.02 s with the simplified drive (Paper F §2.2, Fig. 9, line 2676)",
                            f"{rise[k]:.3f} s (envelope drive {rise['envelope']:.3f} s)", ok,
                            "" if ok else DRIVE_DIFFERENCE, "" if ok else NOT_PRINTED, TOL_TIME))
    lag = {k: step_metrics(k, 10.0 * KMH)[0] / 1e3 for k in ("induction", "induction_dtc")}
    ok = abs(lag["induction"] - PAPER_F["delay_s"]) / PAPER_F["delay_s"] <= 0.15
    claims.append(Claim("the detailed drive delays the creep controller's effect (drive response to a torque command)",
                        "≈ 0.3 s (Paper F §2.2, line 2676)", f"10–90 % torque rise {lag['induction'] * 1e3:.1f} ms (averaged DTC), "
                        f"{lag['induction_dtc'] * 1e3:.1f} ms (switching), bench at 10 km/h", ok,
                        "" if ok else DRIVE_DIFFERENCE, "" if ok else NOT_PRINTED, TOL_TIME))
    share, std, _, _ = ripple()
    claims.append(Claim("traction-force (torque) ripple of the AC drive lies above 1 kHz",
                        "“the frequency is over 1 KHz” (Paper F §2.3, Fig. 15, line 2717)",
                        f"{share * 100:.0f} % of the switching drive's torque-ripple power above 1 kHz "
                        f"(std {std:.1f} % of the mean, bench at 20 km/h)", share > 0.5,
                        "" if share > 0.5 else "our switching drive's ripple sits below 1 kHz", "" if share > 0.5 else
                        DISAGREES, "more than half the ripple power above 1 kHz: the printed statement is about the "
                        "dominant frequency"))
    h = runs["induction"]
    after, t0 = _after_change(h)
    sel = after & (h["time"] > t0 + 1.0) & (h["time"] < t0 + 3.0)  # past the controller's first correction
    dt = h["time"][1] - h["time"][0]
    amp, f_dom = _oscillation(h["time"][sel], h["tractive_force"][sel, 0], dt)
    var = amp / float(h["tractive_force"][sel, 0].mean())
    ok_var, ok_f = abs(var - PAPER_F["force_var"]) <= 0.003, abs(f_dom - PAPER_F["force_hz"]) / PAPER_F["force_hz"] <= 0.15
    claims.append(Claim("traction-force variation 1–3 s after the change, detailed drive", "≈ 0.6 % at 3.7 Hz "
                        "(Paper F §2.3, Fig. 16, line 2731)", f"{var * 100:.2f} % at {f_dom:.1f} Hz", ok_var and ok_f,
                        "" if ok_var and ok_f else f"ours swings by {var * 100:.2f} % at {f_dom:.1f} Hz (nearest mode of "
                        f"the {parameter_set_name()!r} set: {_mode_of(f_dom)}); {PAPER_F_MODEL}",
                        "" if ok_var and ok_f else NOT_PRINTED, "±0.3 point on the share (half the printed 0.6 %, read "
                        f"as 0.4 kN of 60 kN) and {TOL_FREQUENCY}"))
    return runs, claims


def _paper_f_settling() -> tuple[dict[str, dict], list[Claim]]:
    """Paper F's long run (``LONG_RUN_S``) on the envelope and the averaged induction drive: the settling
    time and the later force variation; returns (the runs by drive, the claims)."""
    long = {k: controlled(_bogie_pi(), PAPER_F_CASE, LONG_RUN_S, model_params().with_drive(k))["pi_creep_bogie"]
            for k in ("envelope", "induction")}
    settle = {k: _settling_time(v) for k, v in long.items()}
    horizon = LONG_RUN_S - _after_change(long["induction"])[1] - 3.0  # a later "settling" is the run ending
    said = {k: f"{v:.1f} s" if v < horizon else f"not within the run (last excursion {v:.1f} s after)"
            for k, v in settle.items()}
    ok = settle["induction"] < horizon and abs(settle["induction"] - PAPER_F["settle_s"]) / PAPER_F["settle_s"] <= 0.15
    hl = long["induction"]
    after, t0 = _after_change(hl)
    dt = hl["time"][1] - hl["time"][0]
    late = after & (hl["time"] > t0 + 5.0)
    c_amp, c_f = _oscillation(hl["time"][late], hl["creep"][late, 0], dt)
    claims = [Claim("creep settles after the dry → wet change, detailed drive", "≈ 30 s (Paper F §2.2, line 2697)",
                    f"{said['induction']} (envelope {said['envelope']}; band ±{SETTLE_BAND * 100:.1f} "
                    f"points, {LONG_RUN_S:.0f}-s run)", ok,
                    "" if ok else f"5 s after the change and later, axle-1 creep still swings by ±{c_amp * 100:.2f} "
                    f"points at {c_f:.1f} Hz (nearest mode: {_mode_of(c_f)}) while the train accelerates (figure); "
                    "Paper F's long run accelerates from its own initial state towards top speed "
                    "(“after 45 s the locomotive reached its maximum velocity”) on its own model; neither the initial "
                    f"speed nor the train load of that run is printed (ours: case 9's run); {PAPER_F_MODEL}",
                    "" if ok else NOT_PRINTED, TOL_TIME)]
    sel = after & (hl["time"] > t0 + 5.0) & (hl["time"] < t0 + 25.0)
    amp_l, f_l = _oscillation(hl["time"][sel], hl["tractive_force"][sel, 0], dt)
    var_l = amp_l / float(hl["tractive_force"][sel, 0].mean())
    ok = abs(var_l - 0.05) <= 0.02
    claims.append(Claim("later traction-force variation (5–25 s after the change), detailed drive",
                        "up to ≈ 5 %, from the creep variations (Paper F §2.3, line 2731)", f"{var_l * 100:.1f} % at "
                        f"{f_l:.1f} Hz", ok,
                        "" if ok else f"the bogie PI keeps the force swinging at {f_l:.1f} Hz (nearest mode: "
                        f"{_mode_of(f_l)}); {PAPER_F_MODEL}", "" if ok else NOT_PRINTED,
                        "±2 points: “a maximum variation ... of 3 kN or 5%” of a force read off a figure (line 2731)"))
    return long, claims


def _paper_a_dc(quick: bool) -> list[Claim]:
    """Paper A on the DC drive: bogie PI at 6 %, notch 8 from 10 km/h, dry → oil on all axles; the middle and
    rear axles' overshoots and the body and bogie pitch frequencies."""
    sec_a = 3.0 if quick else 6.0
    amap = FrictionMap.from_list([(PAPER_A["switch_s"], "oil")], before="dry_tian", trigger="time")
    ha = controlled({"pi_creep_bogie": lambda env: make("pi_creep_bogie", env, gains="thesis", threshold=PAPER_A["threshold"],
                                                        target_offset=0.0, filter_tau=0.0)},
                    {"friction": amap, "initial_speed": 10.0 * KMH, "notch": 8}, sec_a, model_params().with_drive("dc"))["pi_creep_bogie"]
    t = ha["time"]
    after = t > PAPER_A["switch_s"]
    steady = t > sec_a - 1.0
    thesis_over = {("middle", "creep"): 0.33, ("rear", "creep"): 0.50, ("middle", "tractive_force"): 0.47,
                   ("rear", "tractive_force"): 0.58}
    claims = []
    for (label, key), th in thesis_over.items():
        j = 1 if label == "middle" else 2
        ours = float(ha[key][after, j].max()) / float(ha[key][steady, j].mean()) - 1.0
        ok = abs(ours - th) <= 0.10
        claims.append(Claim(f"Paper A on the DC drive: {label}-axle {key.replace('_', ' ')} overshoot after dry → oil",
                            f"≈ {th * 100:.0f} % (Paper A Fig. 4)", f"{ours * 100:.0f} %", ok,
                            "as case 10: Paper A prints no parameter table of its model, nor its oil set, the switch "
                            "instant or its gains; its DC drive is a notch look-up (eq. 7), ours a current-controlled DC "
                            "machine", NOT_PRINTED))
    dt_a = t[1] - t[0]
    for what, th, y in (("car-body pitch", 1.5, ha["body_pitch"]), ("bogie pitch", 12.0, ha["bogie_pitch"][:, 0])):
        f = _oscillation(t[after], y[after], dt_a)[1]
        ok = abs(f - th) / th <= 0.15
        claims.append(Claim(f"Paper A on the DC drive: {what} response frequency", f"≈ {th:g} Hz (Paper A)", f"{f:.1f} Hz",
                            ok, f"as case 10: Paper A prints no parameter table of its model (ours: nearest mode "
                            f"{_mode_of(f)}, {parameter_set_name()!r} set)", NOT_PRINTED))
    return claims


def _fig39b_dc_notches(quick: bool) -> Claim:
    """§4.1.3 Fig. 39b: the DC drive, dry → oil at 20 km/h, PI at 7 %: peak creep rises with the notch."""
    notches = (2, 5, 8) if quick else tuple(range(1, 9))
    fmap = FrictionMap.from_list([(0.5, "oil")], before="dry_tian", trigger="time")  # low notches barely accelerate
    peaks = {}
    for n in notches:
        hn = controlled({"pi_creep": lambda env: make("pi_creep", env, gains="thesis", threshold=OIL_PI_THRESHOLD)},
                        {"friction": fmap, "initial_speed": OIL_SWITCH_KMH * KMH, "notch": n}, 2.0,
                        model_params().with_drive("dc"))["pi_creep"]
        oil = np.array([c == "oil" for c in hn["condition"][:, 0]])
        peaks[n] = float(hn["creep"][oil, 0].max()) if oil.any() else float("nan")
    order = [peaks[n] for n in notches]
    ok = all(b >= a - 1e-4 for a, b in zip(order, order[1:]))
    return Claim("DC drive: higher notches give higher peak creep after dry → oil (full model, PI at 7 %)",
                 "the same order as Fig. 39a on the DC drive (§4.1.3, Fig. 39b, lines 833–835)",
                 ", ".join(f"n{n}: {peaks[n] * 100:.1f} %" for n in notches), ok,
                 "" if ok else "a higher notch gives a lower peak creep in ours", "" if ok else DISAGREES,
                 "the stated order: non-decreasing with the notch (0.01-point slack)")


def _drives_figure(out: Path, runs: dict[str, dict], long: dict[str, dict]) -> None:
    """drives.png: axle-1 creep around Paper F's change on each drive, and the long run's settling."""
    plt, path = _fig(out, "drives.png")
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for k, hk in runs.items():
        _, t0 = _after_change(hk)
        w = (hk["time"] > t0 - 0.2) & (hk["time"] < t0 + 1.0)
        axes[0].plot(hk["time"][w] - t0, hk["creep"][w, 0] * 100, label=k, lw=1)
    axes[0].set(xlabel="time after the wet change (s)", ylabel="axle-1 creep (%)", title="Paper F's case, bogie PI")
    for k, hk in long.items():
        axes[1].plot(hk["time"], hk["creep"][:, 0] * 100, label=k, lw=0.8)
    axes[1].set(xlabel="time (s)", ylabel="axle-1 creep (%)", title=f"{LONG_RUN_S:.0f}-s run: settling")
    _save(fig, axes, path)


def case_drives(out: Path, quick: bool) -> Case:
    runs, claims = _paper_f_transient(quick)
    long, settling = _paper_f_settling()
    claims += settling + _paper_a_dc(quick) + [_fig39b_dc_notches(quick)]
    _drives_figure(out, runs, long)
    text = ("Paper F: `pi_creep_bogie` (Paper F §2.5; its designed gains, as the thesis gains chatter at 1 ms on "
            "this model) on case 9's run (notch 8 from 10 km/h, all axles dry → wet at 5 s: Paper F's time trigger), the "
            "same run on the `envelope`, "
            "`induction` (averaged DTC) and `induction_dtc` (switching DTC) drives; the ripple claim uses the switching "
            "drive on the bench (docs/drives.md). Paper A: case 10's run on the `dc` drive. Fig. 39b: the full model "
            "with the `dc` drive, `pi_creep` at 7 %, dry → oil 0.5 s after starting at 20 km/h, per notch (the thesis "
            "used its 1/6 model and switched at 20 km/h, which the low notches take long to reach with the full train). "
            "Drive equations and parameters: docs/model.md §8.\n\n![drives](validation/drives.png)\n")
    return Case("11. The detailed drives (Paper F, Paper A, §4.1.3 Fig. 39b)", claims, text)
