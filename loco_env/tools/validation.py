"""Validation against the thesis, claim by claim: regenerates docs/validation.md and its figures.

    python -m loco_env.tools.validation             # full (a few minutes) -> docs/validation.md, docs/validation/*.png
    python -m loco_env.tools.validation --quick     # CI size: shorter runs, fewer thresholds, same claims

Controller cases run the env at the thesis' timing (1 ms control period, exact
measurements), as the thesis simulated its controllers (docs/model.md interpretation 25).
Each case returns claims (claim, thesis value, ours, agrees?, why not) and a section of the
report; ``agrees`` is decided by the stated tolerance, never edited by hand.
"""
from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..params import ContactParams, LocomotiveParams, ModelParams, TrainParams
from ..physics.contact import adhesion_coefficient
from ..physics.drive import tractive_envelope_numpy
from ..physics.multibody import modal_analysis
from ..physics.wear import grinding_interval_ratio, regrinding_cost_ratio
from ..simulator import Simulator
from ..track import FrictionMap

KMH = 1 / 3.6
EXACT_1MS = {"control_period": 1e-3, "sensors": False}
AREA_MM2 = np.pi * ContactParams().semi_axis_a * ContactParams().semi_axis_b * 1e6  # at the static wheel load, mm² (§3.2.2)
WHEEL_LOAD = LocomotiveParams().weight / 12  # static wheel load, N
GRINDING_THESIS = {"dry": (2.36, 0.424), "fm": (2.77, 0.36)}  # Ch. VI: interval × and regrinding cost vs creep ctrl
QUICK_SECONDS = 4.0  # --quick: every controller case runs 4 s (the first friction change and a little after)


@dataclass
class Claim:
    claim: str
    thesis: str
    ours: str
    agrees: bool
    why: str = ""


@dataclass
class Case:
    title: str
    claims: list[Claim]
    text: str


def _fig(out: Path, name: str):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt, out / name


def _rel(a: float, b: float) -> float:
    return (a - b) / b


# -- rollouts ------------------------------------------------------------------------
RECORD = ("time", "speed", "creep", "tractive_force", "normal_force", "power_density", "wear_index",
          "mass_loss_rate", "mass_loss", "total_tractive_force", "condition", "body_pitch", "bogie_pitch")


def controlled(policies: dict, scenario: str, seconds: float) -> dict[str, dict[str, np.ndarray]]:
    """Side-by-side rollouts at thesis timing (1 ms, exact sensors)."""
    from baselines.rollout import side_by_side
    return side_by_side(policies, scenario, seconds, env_kwargs=EXACT_1MS, record=RECORD)


def window(h: dict[str, np.ndarray], condition: str, axle: int = 0, skip: float = 0.5) -> np.ndarray:
    """Mask of samples with ``condition`` under ``axle``, without the first ``skip`` s of each stretch
    (the transient)."""
    on = np.array([c == condition for c in h["condition"][:, axle]])
    t = h["time"]
    start = np.full(t.shape, -np.inf)
    last = -np.inf
    for i in range(t.size):
        if on[i] and (i == 0 or not on[i - 1]):
            last = t[i]
        start[i] = last
    return on & (t - start >= skip)


# -- case 1: Polach curves -------------------------------------------------------------
def case_polach(out: Path, quick: bool) -> Case:
    import matplotlib
    matplotlib.use("Agg")
    from .figures import ADHESION_CONDITIONS as conds
    from .figures import ADHESION_SPEEDS_KMH as speeds
    from .figures import adhesion_figure
    p = ModelParams()
    q = WHEEL_LOAD
    peaks = adhesion_figure(out / "polach_curves.png", np.linspace(1e-4, 0.4, 2000 if quick else 8000),
                            log_creep=True, dpi=80)
    moves = all(peaks[c, 10.0][0] > peaks[c, 50.0][0] > peaks[c, 120.0][0] for c in ("dry", "wet", "dry_tian", "fm"))
    claims = [Claim("adhesion peak moves to lower creep as speed rises (dry, wet, FM)", "Fig. 34–36, Paper D Fig. 4",
                    ", ".join(f"{c}: " + " → ".join(f"{peaks[c, v][0] * 100:.1f}" for v in speeds) + " %"
                              for c in ("dry", "wet", "fm")), moves)]
    # constant creep reference at the low-speed peak, used at 50 and 120 km/h (Paper D §2.2, Polach 2005 sets)
    deg = {}
    for c in ("dry", "wet"):
        s_ref = peaks[c, 10.0][0]
        for v in (50.0, 120.0):
            at_ref = float(adhesion_coefficient(s_ref, v * KMH, q, c, p.contact))
            deg[c, v] = 1 - at_ref / peaks[c, v][1]
    thesis_deg = {("dry", 50.0): 0.07, ("wet", 50.0): 0.05, ("dry", 120.0): 0.16, ("wet", 120.0): 0.11}
    def loss_at(c: str, kmh: float) -> float:
        """Adhesion lost at ``kmh`` by holding the 10 km/h peak creep of condition c, -."""
        s_ref = peaks[c, 10.0][0]
        s_grid = np.linspace(1e-4, 0.4, 2000)
        best = float(np.max(adhesion_coefficient(s_grid, kmh * KMH, q, c, p.contact)))
        return 1 - float(adhesion_coefficient(s_ref, kmh * KMH, q, c, p.contact)) / best

    for (c, v), d in deg.items():
        ok = abs(d - thesis_deg[c, v]) <= 0.03
        why = ""
        if not ok:  # at which speed does the Polach law with the printed parameters lose the thesis' share?
            grid = np.arange(50.0, 130.5, 2.5)
            losses = np.array([loss_at(c, k) for k in grid])
            k_match = float(np.interp(thesis_deg[c, v], losses, grid)) if losses[-1] > thesis_deg[c, v] else None
            why = (f"the Polach law with the printed {c} parameters (Polach 2005 set) loses "
                   f"{thesis_deg[c, v] * 100:.0f} % near {k_match:.0f} km/h" if k_match is not None else
                   "the printed parameters never lose that much") + \
                  (f"; Paper D never states the speed of its 'high speed' figure (data not printed)")
        claims.append(Claim(f"constant creep reference (10 km/h peak) loses adhesion at {v:.0f} km/h, {c}",
                            f"≈ {thesis_deg[c, v] * 100:.0f} % (Paper D §2.2)", f"{d * 100:.1f} %", ok, why))
    rows = ["| condition | " + " | ".join(f"peak at {v:.0f} km/h (creep %, μ)" for v in speeds) + " |",
            "|---|---|---|---|"]
    for c in conds:
        rows.append(f"| {c} | " + " | ".join(f"{peaks[c, v][0] * 100:.2f}, {peaks[c, v][1]:.3f}" for v in speeds) + " |")
    text = ("Static wheel load Q = 134 t·g/12; curves of `adhesion_coefficient` (the kernel's code path).\n\n"
            + "\n".join(rows) + "\n\n![Polach curves](validation/polach_curves.png)\n")
    return Case("1. Polach creep curves", claims, text)


# -- case 2: envelopes -----------------------------------------------------------------------
def case_envelopes(out: Path, quick: bool) -> Case:
    from .figures import envelope_figure
    d = ModelParams().drive
    envelope_figure(out / "envelopes.png")
    v = np.linspace(0.1, 128, 2000) * KMH
    f8 = tractive_envelope_numpy(v, 8, d)
    start = float(tractive_envelope_numpy(np.array([0.0]), 8, d)[0])
    band = (v > 40 * KMH) & (v < 100 * KMH)
    power = f8[band] * v[band]
    brake = float(np.min(tractive_envelope_numpy(v, -8, d)))
    claims = [
        Claim("notch-8 starting tractive effort", "600 kN (GT46C-ACe, §4.1.3 Fig. 37)", f"{start / 1e3:.0f} kN",
              abs(start - 600e3) < 15e3),
        Claim("constant-power region of notch 8 (40–100 km/h)", "≈ 3.2 MW traction (GT46C-ACe 4300 hp)",
              f"{power.min() / 1e6:.2f}–{power.max() / 1e6:.2f} MW", bool(np.all(np.abs(power - 3.2e6) < 0.2e6))),
        Claim("peak dynamic-braking effort", "≈ 270 kN (GT46MAC; Fig. 38 shape)", f"{-brake / 1e3:.0f} kN",
              abs(-brake - 270e3) < 20e3),
    ]
    text = "![Envelopes](validation/envelopes.png)\n"
    return Case("2. Notch traction and dynamic-braking envelopes", claims, text)


# -- case 3: acceleration test -----------------------------------------------------------------
NOTCH_SCHEDULE = ((0.0, 1), (4.0, 2), (8.0, 3))  # (time s, notch): thesis silent; raised every 4 s


def acceleration_times(n_wagons: int, limit: float = 120.0) -> tuple[dict[float, float], dict[str, np.ndarray]]:
    p = ModelParams(train=TrainParams(n_wagons=n_wagons))
    sim = Simulator(p, FrictionMap.uniform("dry"))
    sim.reset(0.0, 1)
    times: dict[float, float] = {}
    hist = {"t": [], "v": [], "f": []}
    while sim.time < limit and len(times) < 3:
        notch = [n for t0, n in NOTCH_SCHEDULE if sim.time >= t0 - 1e-9][-1]
        sim.step(notch=notch)
        hist["t"].append(sim.time)
        hist["v"].append(sim.speed)
        hist["f"].append(sim.tractive_force.sum())
        for target in (10.0, 20.0, 30.0):
            if target not in times and sim.speed >= target * KMH:
                times[target] = sim.time
    return times, {k: np.array(x) for k, x in hist.items()}


def case_acceleration(out: Path, quick: bool) -> Case:
    thesis_data = {10.0: 6.52, 20.0: 11.54, 30.0: 17.54}
    thesis_model = {10.0: 6.96, 20.0: 12.08, 30.0: 18.0}
    light, hist = acceleration_times(0)
    train, _ = acceleration_times(TrainParams().n_wagons, limit=60.0 if quick else 300.0)
    plt, path = _fig(out, "acceleration.png")
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(hist["t"], hist["v"] * 3.6, label="speed (km/h), light engine")
    ax2 = ax.twinx()
    ax2.plot(hist["t"], hist["f"] / 1e3, "tab:orange", label="total tractive force (kN)")
    ax.set(xlabel="time (s)", ylabel="speed (km/h)")
    ax2.set_ylabel("total tractive force (kN)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    rows = ["| speed range | [106] data (s) | thesis model (s) | ours, light engine (s) | ours, with 4 500 t train (s) |",
            "|---|---|---|---|---|"]
    claims = []
    for v in (10.0, 20.0, 30.0):
        ours = light.get(v, float("nan"))
        tr = train.get(v)
        rows.append(f"| 0→{v:.0f} km/h | {thesis_data[v]} | {thesis_model[v]} | {ours:.2f} | "
                    f"{'%.1f' % tr if tr else 'not reached'} |")
        ok = bool(np.isfinite(ours) and abs(ours - thesis_data[v]) / thesis_data[v] < 0.15)
        claims.append(Claim(f"acceleration time 0→{v:.0f} km/h, notch 1→3", f"{thesis_data[v]} s data, "
                            f"{thesis_model[v]} s model (Table 7)", f"{ours:.2f} s (light engine)", ok,
                            "" if ok else f"ours is {abs(ours / thesis_data[v] - 1) * 100:.0f} % "
                            f"{'faster' if ours < thesis_data[v] else 'slower'}; load case and notch timing are not "
                            "given (inferred: light engine, notch up every 4 s, interpretation 31) and a later notch-up "
                            "or a heavier consist lengthens the times"))
    text = ("Load case inferred: the locomotive alone (no trailing train). With the 4 500 t train, "
            "notches 1–3 give 0.03–0.2 m/s² at best, and the times run to minutes, far from Table 7. Notch "
            f"schedule (thesis silent): {', '.join(f'notch {n} from {t:g} s' for t, n in NOTCH_SCHEDULE)}; "
            "dry rail, start from rest.\n\n" + "\n".join(rows) + "\n\n![Acceleration](validation/acceleration.png)\n")
    return Case("3. Acceleration test (Table 7)", claims, text)


# -- case 4: eigenmodes ---------------------------------------------------------------------
THESIS_MODES = {  # family: (Table 5, Paper A/F Table 1, Paper C Table 1, Paper D Table 2), Hz
    "body vertical": ("0.4", "0.8", "0.3", "0.4"),
    "body pitch": ("0.45", "1.4", "1.8", "1.8"),
    "bogie longitudinal": ("3.29 / 3.31", "2.8 / 2.9", "—", "—"),
    "bogie pitch": ("—", "12", "3.3", "3.3"),
    "bogie vertical": ("3.85 / 3.94", "7.2", "3.1 / 3.3", "3.6 / 3.8"),
    "wheelset vertical": ("137.6", "216", "137.5", "137.5"),
}
FAMILY_DOFS = {"body vertical": ("z_c",), "body pitch": ("theta_c",), "bogie longitudinal": ("x_b1", "x_b2"),
               "bogie pitch": ("theta_b1", "theta_b2"), "bogie vertical": ("z_b1", "z_b2"),
               "wheelset vertical": tuple(f"z_w{j}" for j in range(1, 7))}


def dominant_dofs(m) -> list[str]:
    """The coordinate with the largest amplitude in each mode shape."""
    return [m.dof_names[int(np.argmax(np.abs(m.mode_shapes[:, k])))] for k in range(m.frequency_hz.size)]


def case_modes(out: Path, quick: bool) -> Case:
    m = modal_analysis()
    fam: dict[str, list[float]] = {k: [] for k in FAMILY_DOFS}
    for k, dom in enumerate(dominant_dofs(m)):
        for name, dofs in FAMILY_DOFS.items():
            if dom in dofs:
                fam[name].append(float(m.frequency_hz[k]))
    rows = ["| family | ours (Hz) | Table 5 | Paper A/F | Paper C | Paper D |", "|---|---|---|---|---|---|"]
    claims = []
    for name, th in THESIS_MODES.items():
        ours = fam[name]
        txt = "/".join(f"{f:.2f}" for f in sorted(set(np.round(ours, 2)))) if ours else "—"
        rows.append(f"| {name} | {txt} | " + " | ".join(th) + " |")
        vals = [float(x) for t in th for x in t.replace("—", "").split("/") if x.strip()]
        ok = bool(ours) and any(abs(min(ours) - v) / v < 0.15 for v in vals)
        claims.append(Claim(f"{name} mode frequency", " / ".join(th) + " Hz (Table 5 / A,F / C / D)", f"{txt} Hz", ok,
                            "" if ok else "no single parameter set reproduces the four thesis tables; ours follows "
                            "Table 1 (docs/model.md §7 explains each family)"))
    stable = bool(np.all(m.eigenvalues.real < 0))
    claims.append(Claim("all vertical/pitch modes stable, one longitudinal rigid-body mode", "§4.1.1",
                        f"max Re λ = {m.eigenvalues.real.max():.3g} 1/s, {m.rigid_body_modes} rigid mode(s)",
                        stable and m.rigid_body_modes == 1))
    text = "\n".join(rows) + "\n\nWhy the families differ: docs/model.md §7.\n"
    return Case("4. Eigenmodes", claims, text)


# -- controller cases ------------------------------------------------------------------------
def _peak(v: np.ndarray) -> float:
    return float(v.max()) if v.size else float("nan")


def _mean(h, key, mask, axis=None):
    """Mean of ``h[key]`` over the masked samples (all entries, or per column with ``axis=0``); NaN if none."""
    v = h[key][mask]
    if not v.shape[0]:
        return float("nan") if axis is None else np.full(v.shape[1:], np.nan)
    return float(v.mean()) if axis is None else v.mean(axis=axis)


def case_pi_fuzzy(out: Path, quick: bool) -> Case:
    sec = QUICK_SECONDS if quick else 12.0
    hist = controlled({"pi_creep": "pi_creep", "fuzzy": "fuzzy"}, "thesis_low_speed", sec)
    pi, fz = hist["pi_creep"], hist["fuzzy"]
    devs = []
    for j in range(6):  # as tests/test_baselines.py: from 1 s after the controller first acts on the wet patch
        wet_j = pi["condition"][:, j] == "wet"
        active = wet_j & (pi["creep"][:, j] > 0.04)
        if active.any():
            settled = wet_j & (pi["time"] > pi["time"][np.argmax(active)] + 1.0)
            if settled.sum() > 100:
                devs.append(float(np.max(np.abs(pi["creep"][settled, j] - 0.04))))
    dev = max(devs) if devs else float("nan")
    f_pi, f_fz = _mean(pi, "total_tractive_force", window(pi, "wet")), _mean(fz, "total_tractive_force", window(fz, "wet"))
    claims = [Claim("pi_creep holds creep at the 4 % threshold on wet rail", "creep limited at threshold (Fig. 42/45)",
                    f"max deviation from 4 %, from 1 s after activation: {dev * 100:.2f} % ({len(devs)} axles "
                    "with a settled stretch)", bool(dev <= 0.005)),
              Claim("fuzzy gives slightly more force than PI on wet rail", "slightly higher (Fig. 43/44)",
                    f"fuzzy {f_fz / 1e3:.1f} kN vs PI {f_pi / 1e3:.1f} kN ({_rel(f_fz, f_pi) * 100:+.1f} %)",
                    f_fz >= f_pi,
                    "" if f_fz >= f_pi else "the thesis' membership functions are not printed (our ranges, "
                    "interpretation 26); our fuzzy cuts torque earlier and restores it slower than the PI")]
    _history_plot(out / "pi_vs_fuzzy.png", hist, "thesis_low_speed, 1 ms, exact sensors")
    return Case("5. `pi_creep` vs `fuzzy`, low speed (Fig. 41–45)", claims,
                "![PI vs fuzzy](validation/pi_vs_fuzzy.png)\n")


def _history_plot(path: Path, hist: dict, title: str, pitch: bool = False) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = 4 if pitch else 3
    fig, axes = plt.subplots(1, n, figsize=(4.6 * n, 3.8))
    for name, h in hist.items():
        axes[0].plot(h["time"], h["creep"][:, 0] * 100, label=name, lw=1)
        axes[1].plot(h["time"], h["total_tractive_force"] / 1e3, label=name, lw=1)
        axes[2].plot(h["time"], h["normal_force"][:, 0] / 1e3, label=name, lw=1)
        if pitch:
            axes[3].plot(h["time"], h["bogie_pitch"][:, 0] * 1e3, label=name, lw=1)
    axes[0].set(xlabel="time (s)", ylabel="axle-1 creep (%)", yscale="symlog")
    axes[1].set(xlabel="time (s)", ylabel="total tractive force (kN)")
    axes[2].set(xlabel="time (s)", ylabel="axle-1 normal force (kN)")
    if pitch:
        axes[3].set(xlabel="time (s)", ylabel="front bogie pitch (mrad)")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def case_smc(out: Path, quick: bool) -> Case:
    claims = []
    text = ""
    for sc, label in (("thesis_low_speed", "10 km/h"), ("thesis_high_speed", "120 km/h")):
        sec = QUICK_SECONDS if quick else 12.0
        hist = controlled({"pi_creep": "pi_creep", "fuzzy_smc": "fuzzy_smc"}, sc, sec)
        pi, smc = hist["pi_creep"], hist["fuzzy_smc"]
        wet_pi, wet_smc = window(pi, "wet"), window(smc, "wet")
        f_pi, f_smc = _mean(pi, "total_tractive_force", wet_pi), _mean(smc, "total_tractive_force", wet_smc)
        s_pi, s_smc = _mean(pi, "creep", wet_pi, 0)[0], _mean(smc, "creep", wet_smc, 0)[0]
        pitch = float(np.max(np.abs(smc["bogie_pitch"] - pi["bogie_pitch"])))
        load = float(np.max(np.abs(smc["normal_force"] - pi["normal_force"]).mean(axis=0)))
        if sc == "thesis_low_speed":
            claims.append(Claim("fuzzy SMC runs a higher creep than PI at low speed, ~same force",
                                "creep ≈ 4.5 % vs 4 %, force within ≈ 1 % (Fig. 46/47, Paper C)",
                                f"wet: creep {s_smc * 100:.2f} % vs {s_pi * 100:.2f} %, force {_rel(f_smc, f_pi) * 100:+.1f} %",
                                bool(s_smc > s_pi and abs(_rel(f_smc, f_pi)) <= 0.03),
                                "" if s_smc > s_pi and abs(_rel(f_smc, f_pi)) <= 0.03 else
                                "our fuzzy reference generator (Table 4 ranges chosen by us) settles elsewhere"))
        else:
            claims.append(Claim("fuzzy SMC and PI give the same force and creep at high speed",
                                "almost the same (Fig. 50/51)", f"force {_rel(f_smc, f_pi) * 100:+.2f} %, creep "
                                f"{s_smc * 100:.2f} % vs {s_pi * 100:.2f} %", abs(_rel(f_smc, f_pi)) < 0.01))
        claims.append(Claim(f"bogie pitch and axle loads similar with both controllers, {label}",
                            "similar (Fig. 48/49, 52/53)", f"max pitch difference {pitch * 1e3:.2f} mrad, mean "
                            f"axle-load difference {load / 1e3:.2f} kN", bool(load < 0.02 * 219e3)))
        name = f"smc_vs_pi_{sc}.png"
        _history_plot(out / name, hist, f"{sc}, 1 ms, exact sensors", pitch=True)
        text += f"![{sc}](validation/{name})\n\n"
    return Case("6. `fuzzy_smc` vs `pi_creep` at 10 and 120 km/h (Fig. 46–53)", claims, text)


def case_threshold_sweep(out: Path, quick: bool) -> Case:
    from baselines import make
    thresholds = (0.03, 0.08) if quick else (0.03, 0.04, 0.06, 0.08)
    sec = QUICK_SECONDS if quick else 12.0
    pols = {f"{t * 100:.0f} %": (lambda env, t=t: make("pi_creep", env, threshold=t)) for t in thresholds}
    low = controlled(pols, "thesis_low_speed", sec)
    med = controlled({"3 %": pols[f"{3:.0f} %"]}, "thesis_medium_speed", sec)
    rows = ["| threshold | peak Tγ/A, axle 1, dry after the wet patch (N/mm²) | peak on wet (N/mm²) |", "|---|---|---|"]
    claims = []
    for name, h in low.items():
        wet = window(h, "wet")
        dry2 = window(h, "dry", skip=1.0) & (h["time"] > h["time"][wet].min()) if wet.any() else wet
        if not dry2.any():  # short (quick) runs: the dry stretch before the patch
            dry2 = window(h, "dry", skip=1.0)
        pk_dry, pk_wet = _peak(h["wear_index"][dry2, 0]), _peak(h["wear_index"][wet, 0])
        rows.append(f"| {name} | {pk_dry:.1f} | {pk_wet:.1f} |")
        thr = float(name.split()[0]) / 100
        want_below = thr <= 0.04
        ok = (pk_dry < 60.0) == want_below
        claims.append(Claim(f"threshold {name}: Tγ/A of the front wheel {'below' if want_below else 'above'} 60 N/mm² "
                            "on dry rail", f"{'< 60' if want_below else '> 60 (Type III)'} N/mm² (Fig. 55)",
                            f"peak {pk_dry:.1f} N/mm²", ok,
                            "" if ok else f"Tγ/A = F s / A with A = π a b = {AREA_MM2:.0f} mm² (a = 8.6, b = 4.4 mm, "
                            f"§3.2.2): at {thr * 100:.0f} % creep and F/Q ≈ 0.45 it is ≈ "
                            f"{0.45 * WHEEL_LOAD * thr / AREA_MM2:.0f} N/mm²; 60 N/mm² needs a smaller area or more "
                            "creep than the threshold (the thesis' area for Tγ/A is not stated)"))
    h = med["3 %"]
    s_max = float(h["creep"].max())
    ti_max = float(h["wear_index"][:, 0].max())
    claims.append(Claim("medium speed: creep below 2 %, controller idle", "< 2 % (Fig. 56)", f"max {s_max * 100:.2f} %",
                        s_max < 0.02))
    claims.append(Claim("medium speed: Tγ/A below 20 N/mm²", "< 20 N/mm² (Fig. 57)", f"max {ti_max:.1f} N/mm²",
                        ti_max < 20.0))
    plt, path = _fig(out, "threshold_sweep.png")
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for name, hh in low.items():
        axes[0].plot(hh["time"], hh["tractive_force"][:, 0] / 1e3, label=name, lw=1)
        axes[1].plot(hh["time"], hh["wear_index"][:, 0], label=name, lw=1)
    axes[1].axhline(60, color="k", ls=":")
    axes[0].set(xlabel="time (s)", ylabel="front wheelset force (kN)")
    axes[1].set(xlabel="time (s)", ylabel="front axle Tγ/A (N/mm²)", yscale="symlog")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return Case("7. Creep-threshold sweep (Table 8, Fig. 54–57)", claims,
                "\n".join(rows) + "\n\n![Threshold sweep](validation/threshold_sweep.png)\n")


def case_wear(out: Path, quick: bool) -> Case:
    sec = QUICK_SECONDS if quick else 20.0
    claims = []
    text = ""
    low = controlled({"pi_creep": "pi_creep", "wear_pi": "wear_pi"}, "thesis_wear_low_speed", sec)
    pi, wr = low["pi_creep"], low["wear_pi"]
    thesis = {"dry": (-0.04, -0.456, 1.94, 0.18), "fm": (-0.11, -0.50, 2.2, 0.13)}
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
        why = ("" if pd_pi > 34.0 else f"with pi_creep at 4 % creep the axle-1 P/A on {cond} rail is only "
               f"{pd_pi:.0f} W/mm² < 34, so the wear loop hardly acts; the thesis' P/A under FM must be larger "
               "(its contact area and P/A scaling are not printed)")
        checks = (("force loss", f"{t[0] * 100:+.0f} % (§4.3.2)", f"{f * 100:+.1f} %", abs(f - t[0]) <= 0.03),
                  ("axle-1 creep", f"{t[1] * 100:+.1f} % (§4.3.2)", f"{s * 100:+.1f} %", abs(s - t[1]) <= 0.10),
                  ("axle-1 P/A ratio (creep / wear ctrl)", f"× {t[2]} (§4.3.2)", f"× {pd:.2f}",
                   abs(pd - t[2]) / t[2] <= 0.15),
                  ("axle-1 mass-loss rate ratio (wear / creep ctrl)", f"{t[3] * 100:.0f} % (Ch. VI)",
                   f"{ml * 100:.0f} %", abs(ml - t[3]) <= 0.10))
        for what, th, ours, ok in checks:
            claims.append(Claim(f"wear_pi vs pi_creep, {cond} rail, low speed: {what}", th, ours, bool(ok),
                                "" if ok else (why or "our P/A estimate, wear-PI reading (interpretation 24) and k0 "
                                               "calibration (interpretation 17) settle at a different creep")))
        # Ch. VI regrinding model on our mass-loss ratio: interval (creep / wear)^e, cost its inverse
        gi, gc = float(grinding_interval_ratio(ml, 1.0)), float(regrinding_cost_ratio(ml, 1.0))
        t_gi, t_gc = GRINDING_THESIS[cond]
        for what, th, ours, ok in (
                ("grinding interval, wear / creep ctrl", f"× {t_gi} (Ch. VI)", f"× {gi:.2f}",
                 abs(gi - t_gi) / t_gi <= 0.15),
                ("regrinding cost, wear / creep ctrl", f"{t_gc * 100:.1f} % (Ch. VI)", f"{gc * 100:.1f} %",
                 abs(gc - t_gc) / t_gc <= 0.15)):
            claims.append(Claim(f"wear_pi vs pi_creep, {cond} rail, low speed: {what}", th, ours, bool(ok),
                                "" if ok else f"follows from our mass-loss-rate ratio {ml * 100:.0f} % (thesis "
                                              f"{t[3] * 100:.0f} %) through the thesis' own model"))
    e1 = {c: 1.0 / thesis[c][3] for c in thesis}
    claims.append(Claim("regrinding model: optimum grinding interval ∝ 1 / wear growth rate (Ch. VI text)",
                        f"× {GRINDING_THESIS['dry'][0]} / × {GRINDING_THESIS['fm'][0]} from mass-loss rates "
                        f"{thesis['dry'][3] * 100:.0f} % / {thesis['fm'][3] * 100:.0f} %",
                        f"1 / rate gives × {e1['dry']:.2f} / × {e1['fm']:.2f}; the printed figures are "
                        f"(1 / rate)^0.5 = × {grinding_interval_ratio(thesis['dry'][3], 1.0):.2f} / "
                        f"× {grinding_interval_ratio(thesis['fm'][3], 1.0):.2f}", False,
                        "thesis inconsistency: its text says inversely proportional, its numbers are the square "
                        "root; we follow the numbers (WearParams.grinding_exponent = 0.5, interpretation 38)"))
    text += "\n".join(rows) + "\n\n"
    _history_plot(out / "wear_low_speed.png", low, "thesis_wear_low_speed, 1 ms, exact sensors")
    high = controlled({"pi_creep": "pi_creep", "wear_pi": "wear_pi"}, "thesis_wear_high_speed", sec)
    d = float(np.max(np.abs(high["wear_pi"]["total_tractive_force"] - high["pi_creep"]["total_tractive_force"]))
              / np.mean(high["pi_creep"]["total_tractive_force"]))
    claims.append(Claim("high speed: wear_pi and pi_creep respond identically", "very similar (Fig. 64–69)",
                        f"max force difference {d * 100:.3f} % of the mean", d < 0.01))
    text += "![wear low speed](validation/wear_low_speed.png)\n"
    return Case("8. `wear_pi` vs `pi_creep`, dry ↔ FM (Fig. 58–69)", claims, text)


def case_oscillations(out: Path, quick: bool) -> Case:
    sec = QUICK_SECONDS if quick else 12.0
    h = controlled({"pi_creep_bogie": "pi_creep_bogie"}, "thesis_low_speed", sec)["pi_creep_bogie"]
    wet = np.array([c == "wet" for c in h["condition"][:, 0]])
    t = h["time"]
    t0 = t[wet][0]
    sel = (t >= t0) & (t < t0 + 3.0)
    n = h["normal_force"][sel, 0]
    dt = t[1] - t[0]
    k = max(1, int(round(0.5 / dt)))
    trend = np.convolve(n, np.ones(k) / k, mode="same")
    osc = (n - trend)[k:-k]
    amp = 0.5 * (osc.max() - osc.min())
    spec = np.abs(np.fft.rfft(osc * np.hanning(osc.size)))
    freq = np.fft.rfftfreq(osc.size, dt)
    band = freq > 1.0
    f_dom = float(freq[band][np.argmax(spec[band])])
    modes = modal_analysis()
    k_near = int(np.argmin(np.abs(modes.frequency_hz - f_dom)))
    near = float(modes.frequency_hz[k_near])
    dominant = dominant_dofs(modes)
    family = next((n for n, dofs in FAMILY_DOFS.items() if dominant[k_near] in dofs), dominant[k_near])
    bounce = float(min(f for f, d in zip(modes.frequency_hz, dominant) if d in FAMILY_DOFS["bogie vertical"]))
    mean = float(n.mean())
    claims = [Claim("normal-load oscillation after the dry → wet change", "≈ 1 % of ≈ 220 kN (Paper F §2.3)",
                    f"{amp / 1e3:.2f} kN = {amp / mean * 100:.2f} % of {mean / 1e3:.0f} kN", 0.3 < amp / mean * 100 < 3,
                    "" if 0.3 < amp / mean * 100 < 3 else f"the mode it excites ({family}, {near:.1f} Hz) has "
                    f"ζ = {float(modes.damping_ratio[k_near]):.3f} with Table 1's dampers, so it rings "
                    "several times larger than the thesis' well-damped 3.7 Hz bounce"),
              Claim("oscillation frequency", "≈ 3.7 Hz (Paper F §2.3)", f"{f_dom:.1f} Hz", abs(f_dom - 3.7) / 3.7 <= 0.15,
                    "" if abs(f_dom - 3.7) / 3.7 <= 0.15 else "our bogie modes follow Table 1's primary suspension "
                    "(89 MN/m per axle): bogie pitch 14.1 Hz, bounce 23.4 Hz (case 4), not Paper F's 3.72 Hz"),
              Claim("the oscillation sits at a bogie suspension mode of the model", "bogie vertical mode (Paper F)",
                    f"nearest mode of ours {near:.1f} Hz ({family})", abs(f_dom - near) / near <= 0.15 and
                    family.startswith("bogie"), "" if family.startswith("bogie") else "a forced response")]
    return Case("9. Force oscillations after a friction change (Paper F)", claims,
                "`pi_creep_bogie`, `thesis_low_speed`, axle 1, 3 s after it meets the wet patch; detrended with a "
                "0.5-s moving mean; amplitude = half peak-to-peak; frequency = FFT peak above 1 Hz. Our bogie "
                f"vertical mode: {bounce:.1f} Hz (case 4).\n")


CASES: tuple[Callable[[Path, bool], Case], ...] = (case_polach, case_envelopes, case_acceleration, case_modes,
                                                   case_pi_fuzzy, case_smc, case_threshold_sweep, case_wear,
                                                   case_oscillations)


def report(cases: list[Case], header: str) -> str:
    lines = ["# Validation against the thesis", "", header, "",
             "| # | claim | thesis (section/figure) | ours | agrees? | why not |", "|---|---|---|---|---|---|"]
    for case in cases:
        num = case.title.split(".")[0]
        for c in case.claims:
            lines.append(f"| {num} | {c.claim} | {c.thesis} | {c.ours} | {'yes' if c.agrees else '**no**'} | {c.why} |")
    n_ok = sum(c.agrees for case in cases for c in case.claims)
    n_all = sum(len(case.claims) for case in cases)
    lines += ["", f"{n_ok} of {n_all} claims agree.", ""]
    for case in cases:
        lines += [f"## {case.title}", "", case.text]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> list[Case]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--quick", action="store_true", help="CI size: shorter runs, fewer thresholds")
    ap.add_argument("--output", default=None, help="report file (default docs/validation.md; quick: "
                                                    "runs/validation_quick/validation.md)")
    argv = sys.argv[1:] if argv is None else list(argv)
    args = ap.parse_args(argv)
    out_md = Path(args.output or ("runs/validation_quick/validation.md" if args.quick else "docs/validation.md"))
    fig_dir = out_md.parent / "validation"
    fig_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    cases = []
    for fn in CASES:
        t1 = time.perf_counter()
        cases.append(fn(fig_dir, args.quick))
        print(f"{cases[-1].title}: {time.perf_counter() - t1:.1f} s", flush=True)
    import platform
    header = (f"Generated by `python -m loco_env.tools.validation{' ' + ' '.join(argv) if argv else ''}` on "
              f"{platform.machine()}, {time.strftime('%Y-%m-%d', time.gmtime())}, in {time.perf_counter() - t0:.0f} s. "
              "Controller cases: 1 ms control period, exact measurements. A claim agrees when ours lies within the "
              "tolerance coded next to it in `loco_env/tools/validation.py`: at most ±15 % relative for times, ratios and "
              "frequencies; ±3 points for force changes and adhesion losses; ±10 points for creep changes and "
              "mass-loss ratios; the stated side of a limit (60 N/mm², 2 % creep).")
    out_md.write_text(report(cases, header))
    print(f"wrote {out_md}")
    return cases


if __name__ == "__main__":
    main()
