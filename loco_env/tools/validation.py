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

from ..params import THESIS_CONTROL_PERIOD, ContactParams, LocomotiveParams, ModelParams
from ..physics.contact import adhesion_coefficient, kalker_c11
from ..physics.drive import tractive_envelope_numpy
from ..physics.multibody import modal_analysis
from ..physics.wear import grinding_interval_ratio, regrinding_cost_ratio
from ..track import FrictionMap

KMH = 1 / 3.6
EXACT_1MS = {"control_period": THESIS_CONTROL_PERIOD, "sensors": False}
AREA_MM2 = ContactParams().nominal_area_mm2  # at the static wheel load, mm² (§3.2.2)
WHEEL_LOAD = LocomotiveParams().weight / 12  # static wheel load, N
GRINDING_THESIS = {"dry": (2.36, 0.424), "fm": (2.77, 0.36)}  # Ch. VI: interval × and regrinding cost vs creep ctrl
QUICK_SECONDS = 4.0  # --quick: every controller case runs 4 s (the first friction change and a little after)


# What a claim's verdict means (issue 12): only "reproduced" counts as agreement that could have failed.
REPRODUCED, BY_CONSTRUCTION, MODEL_DEFECT, THESIS_INCONSISTENCY, NOT_PRINTED, DISAGREES = (
    "reproduced", "holds by construction", "model defect", "thesis inconsistency", "data not printed",
    "disagrees (unexplained)")


@dataclass
class Claim:
    """One thesis claim; ``kind`` classifies it: a claim that agrees is ``reproduced`` unless it holds
    by construction; one that does not agree is a model defect, a thesis inconsistency or a case whose
    data the thesis does not print — each with its reason (line, equation or table) in ``why``."""

    claim: str
    thesis: str
    ours: str
    agrees: bool
    why: str = ""
    kind: str = ""

    def __post_init__(self) -> None:
        self.agrees = bool(self.agrees)
        if not self.kind:
            self.kind = REPRODUCED if self.agrees else DISAGREES
        if self.kind == REPRODUCED and not self.agrees:
            raise ValueError(f"claim {self.claim!r} is marked reproduced but does not agree")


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
          "mass_loss_rate", "mass_loss", "total_tractive_force", "condition", "body_pitch", "bogie_pitch",
          "axle_torque")


def controlled(policies: dict, scenario: str | dict, seconds: float,
               params: ModelParams | None = None) -> dict[str, dict[str, np.ndarray]]:
    """Side-by-side rollouts at thesis timing (1 ms, exact sensors) with the thesis' gains (a
    baseline named by a string is built with ``gains="thesis"``); ``scenario``: a name or reset options."""
    from baselines import has_gain_sets, make
    from baselines.rollout import side_by_side
    kw = {**EXACT_1MS, **({"params": params} if params is not None else {})}
    policies = {k: (lambda env, n=v: make(n, env, gains="thesis")) if isinstance(v, str) and has_gain_sets(v) else v
                for k, v in policies.items()}
    return side_by_side(policies, scenario, seconds, env_kwargs=kw, record=RECORD)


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


def _save(fig, axes, path: Path) -> None:
    """Grid and small legends on every axis, then write the figure (80 dpi) and close it."""
    import matplotlib.pyplot as plt
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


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
                              for c in ("dry", "wet", "fm")), moves,
                    "implied by the printed law: μ falls with the slip velocity w = s V (B > 0), eq. 3.7",
                    BY_CONSTRUCTION if moves else "")]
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
                  ("; Paper D never states the speed of its 'high speed' figure (data not printed)")
        claims.append(Claim(f"constant creep reference (10 km/h peak) loses adhesion at {v:.0f} km/h, {c}",
                            f"≈ {thesis_deg[c, v] * 100:.0f} % (Paper D §2.2)", f"{d * 100:.1f} %", ok, why,
                            "" if ok else NOT_PRINTED))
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
        Claim("notch-8 starting tractive effort", "600 kN (GT46C-ACe, RD §5; Fig. 37a shows GT46MAC data, 540 kN)",
              f"{start / 1e3:.0f} kN", abs(start - 600e3) < 15e3, "the envelope's input parameter (DriveParams)",
              BY_CONSTRUCTION),
        Claim("constant-power region of notch 8 (40–100 km/h)", "≈ 3.2 MW traction (GT46C-ACe 4300 hp)",
              f"{power.min() / 1e6:.2f}–{power.max() / 1e6:.2f} MW", bool(np.all(np.abs(power - 3.2e6) < 0.2e6)),
              "the envelope's input parameter (DriveParams)", BY_CONSTRUCTION),
        Claim("peak dynamic-braking effort", "≈ 270 kN (GT46MAC; Fig. 38 shape)", f"{-brake / 1e3:.0f} kN",
              abs(-brake - 270e3) < 20e3, "the envelope's input parameter (DriveParams)", BY_CONSTRUCTION),
    ]
    text = "![Envelopes](validation/envelopes.png)\n"
    return Case("2. Notch traction and dynamic-braking envelopes", claims, text)


# -- case 3: acceleration test -----------------------------------------------------------------
NOTCH_SCHEDULE = ((0.0, 1), (4.0, 2), (8.0, 3))  # (time s, notch): thesis silent; raised every 4 s
# §4.1.3 (seed line 780): the 1/6 model, m = 134 t / 6, "GT46MAC mass and traction effort data" (Fig. 37a):
# 540 kN starting effort, 4000 hp gross ≈ 3.0 MW (RD §5); start at 0.01 km/h on dry rail (Table 2 set)
GT46MAC_EFFORT, GT46MAC_POWER, START_KMH = 540e3, 3.0e6, 0.01


def gt46mac_params() -> ModelParams:
    from dataclasses import replace
    p = ModelParams()
    return replace(p, drive=replace(p.drive, starting_tractive_effort=GT46MAC_EFFORT, rated_power=GT46MAC_POWER))


def single_axle_acceleration(interval: float, seconds: float) -> tuple[dict[float, float], object]:
    """Times to 10/20/30 km/h of the 1/6 model, notch 1 → 2 → 3 every ``interval`` s."""
    from ..physics.reference.single_axle import simulate_single_axle
    def notch(t: float) -> int:
        return min(3, 1 + int(t // interval))
    r = simulate_single_axle(gt46mac_params(), FrictionMap.uniform("dry_tian"), START_KMH * KMH, notch, seconds)
    times = {v: float(r.time[np.argmax(r.speed >= v * KMH)]) for v in (10.0, 20.0, 30.0) if r.speed.max() >= v * KMH}
    return times, r


def case_acceleration(out: Path, quick: bool) -> Case:
    thesis_data = {10.0: 6.52, 20.0: 11.54, 30.0: 17.54}
    thesis_model = {10.0: 6.96, 20.0: 12.08, 30.0: 18.0}
    interval = NOTCH_SCHEDULE[1][0]
    times, r = single_axle_acceleration(interval, 20.0)
    # the notch-up interval is not printed: which interval would reproduce 0 → 10 km/h?
    fits = {} if quick else {k: single_axle_acceleration(k, 8.0)[0].get(10.0, np.inf) for k in (1.0, 2.0, 3.0, 4.0, 6.0)}
    plt, path = _fig(out, "acceleration.png")
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(r.time, r.speed * 3.6, label="speed (km/h)")
    ax2 = ax.twinx()
    ax2.plot(r.time, r.force * 6 / 1e3, "tab:orange", label="axle force × 6 (kN)")
    ax.set(xlabel="time (s)", ylabel="speed (km/h)")
    ax2.set_ylabel("axle force × 6 (kN)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    rows = ["| speed range | [106] data (s) | thesis model (s) | ours, 1/6 model, GT46MAC (s) |", "|---|---|---|---|"]
    claims = []
    for v in (10.0, 20.0, 30.0):
        ours = times.get(v, float("nan"))
        rows.append(f"| 0→{v:.0f} km/h | {thesis_data[v]} | {thesis_model[v]} | {ours:.2f} |")
        ok = bool(np.isfinite(ours) and abs(ours - thesis_data[v]) / thesis_data[v] < 0.15)
        claims.append(Claim(f"acceleration time 0→{v:.0f} km/h, notch 1→3, 1/6 model with GT46MAC data",
                            f"{thesis_data[v]} s data, {thesis_model[v]} s model (Table 7, §4.1.3)", f"{ours:.2f} s", ok,
                            "" if ok else f"ours is {abs(ours / thesis_data[v] - 1) * 100:.0f} % "
                            f"{'faster' if ours < thesis_data[v] else 'slower'}; the notch timing (ours: up every "
                            f"{interval:g} s) and the GT46MAC notch power fractions are not printed", "" if ok else NOT_PRINTED))
    fit_txt = ("; 0 → 10 km/h with a notch-up every " + ", ".join(f"{k:g} s: {t:.2f} s" for k, t in fits.items())
               if fits else "")
    text = ("The thesis' own load case (§4.1.3, seed line 780): the simplified 1/6 model — one axle carrying "
            f"134 t / 6, no structural dynamics (`physics/reference/single_axle.py`) — with the GT46MAC traction data of Fig. 37a "
            f"({GT46MAC_EFFORT / 1e3:.0f} kN starting effort, {GT46MAC_POWER / 1e6:.1f} MW, our notch power fractions), from "
            f"{START_KMH} km/h on dry rail (Table 2 set). Notch schedule (thesis silent): "
            f"{', '.join(f'notch {n} from {t:g} s' for t, n in NOTCH_SCHEDULE)}{fit_txt}.\n\n"
            + "\n".join(rows) + "\n\n![Acceleration](validation/acceleration.png)\n")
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
                            "" if ok else "the thesis' four modal tables (Table 5, Paper A/F Table 1, Paper C Table 1, "
                            "Paper D Table 2) disagree with each other for the 'same' Table 1 model; ours follows Table 1 "
                            "(docs/model.md §7 explains each family)", "" if ok else THESIS_INCONSISTENCY))
    stable = bool(np.all(m.eigenvalues.real < 0))
    claims.append(Claim("all vertical/pitch modes stable, one longitudinal rigid-body mode", "§4.1.1",
                        f"max Re λ = {m.eigenvalues.real.max():.3g} 1/s, {m.rigid_body_modes} rigid mode(s)",
                        stable and m.rigid_body_modes == 1, "K and C are symmetric and positive semi-definite by "
                        "construction (docs/model.md §2): a passive system cannot have an unstable mode", BY_CONSTRUCTION))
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
    curve = adhesion_coefficient(grid, 11.5 * KMH, WHEEL_LOAD, "wet_tian", ModelParams().contact)
    s_peak = float(grid[np.argmax(curve)])  # of the wet_tian curve at 11.5 km/h, static wheel load
    claims = [Claim(f"pi_creep holds creep at its {thr * 100:.0f} % threshold on wet rail (Tian set)",
                    f"creep limited at {thr:.2f} (Fig. 45a, Paper B Fig. 8)",
                    f"max deviation from {thr * 100:.0f} %, from 1 s after activation: {dev * 100:.2f} % ({len(devs)} "
                    "axles with a settled stretch)" if devs else "no axle reaches the threshold on wet",
                    bool(devs) and dev <= 0.005,
                    "" if devs and dev <= 0.005 else f"3 % lies beyond the wet_tian peak ({s_peak * 100:.1f} %), on the "
                    "falling side of the curve, where the creep loop is open-loop unstable; the thesis' continuous-time "
                    "gains at 1 ms hold it only this closely (our PI, interpretation 25)",
                    "" if devs and dev <= 0.005 else MODEL_DEFECT),
              Claim("fuzzy gives slightly more force than PI on wet rail (Tian set, PI at 3 %)",
                    "slightly higher (Fig. 43/44, Paper B)",
                    f"fuzzy {f_fz / 1e3:.1f} kN vs PI {f_pi / 1e3:.1f} kN ({_rel(f_fz, f_pi) * 100:+.1f} %); fuzzy mean "
                    f"creep {s_fz * 100:.2f} %, wet_tian peak at {s_peak * 100:.2f} %", f_fz >= f_pi,
                    "" if f_fz >= f_pi else f"our fuzzy controller is not sound on the Tian sets: it settles at "
                    f"{s_fz * 100:.2f} % creep, left of the wet_tian peak at {s_peak * 100:.1f} %, where a sound one "
                    "would sit (the 3 % PI is right of it); its membership ranges are ours (Fig. 27 is not printed, "
                    "interpretation 26) and were tuned on the Polach sets", "" if f_fz >= f_pi else MODEL_DEFECT)]
    _history_plot(out / "pi_vs_fuzzy.png", hist, "thesis_low_speed on the Tian sets (all axles at 11 / 12.5 km/h), "
                  "PI at 3 %, 1 ms, exact sensors")
    return Case("5. `pi_creep` (3 %) vs `fuzzy`, low speed, Tian friction sets (Fig. 41–45, Paper B)", claims,
                "Thesis setting: PI threshold 3 % (Fig. 45 \"limited at 0.03\"), the Tian dry/wet sets of Table 2 "
                "(Paper B Table 1), all axles switched at 11 / 12.5 km/h.\n\n![PI vs fuzzy](validation/pi_vs_fuzzy.png)\n")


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


PAPER_C_PATCH = 6e-3  # Paper C: contact patch a = b = 6 mm (c11 ≈ 4.30)


def case_smc(out: Path, quick: bool) -> Case:
    from dataclasses import replace
    claims = []
    base = ModelParams()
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
        load = float(np.max(np.abs(smc["normal_force"] - pi["normal_force"]).mean(axis=0)))
        idle = bool(np.array_equal(smc["axle_torque"], pi["axle_torque"]))  # neither controller ever acts
        same = ("neither controller acts (identical torques): the claim cannot fail", BY_CONSTRUCTION) if idle else ("", "")
        if sc == "thesis_low_speed":
            claims.append(Claim("fuzzy SMC runs a higher creep than PI at low speed, ~same force",
                                "creep ≈ 4.5 % vs 4 %, force within ≈ 1 % (Fig. 46/47, Paper C)",
                                f"wet: creep {s_smc * 100:.2f} % vs {s_pi * 100:.2f} %, force {_rel(f_smc, f_pi) * 100:+.1f} %",
                                bool(s_smc > s_pi and abs(_rel(f_smc, f_pi)) <= 0.03),
                                "" if s_smc > s_pi and abs(_rel(f_smc, f_pi)) <= 0.03 else
                                "Table 4's membership ranges and the SMC gains γ, D_c, K_s are not printed (ours: "
                                "interpretation 27); our reference generator settles elsewhere",
                                "" if s_smc > s_pi and abs(_rel(f_smc, f_pi)) <= 0.03 else NOT_PRINTED))
        else:
            claims.append(Claim("fuzzy SMC and PI give the same force and creep at high speed",
                                "almost the same (Fig. 50/51)", f"force {_rel(f_smc, f_pi) * 100:+.2f} %, creep "
                                f"{s_smc * 100:.2f} % vs {s_pi * 100:.2f} %", abs(_rel(f_smc, f_pi)) < 0.01,
                                *(same if idle or abs(_rel(f_smc, f_pi)) < 0.01 else (
                                    "fuzzy_smc acts where the envelope binds (its reference generator and gains are "
                                    "ours: Table 4's ranges, γ, D_c, K_s are not printed, interpretation 27)", NOT_PRINTED))))
        claims.append(Claim(f"bogie pitch and axle loads similar with both controllers, {label}",
                            "similar (Fig. 48/49, 52/53)", f"max pitch difference {pitch * 1e3:.2f} mrad, mean "
                            f"axle-load difference {load / 1e3:.2f} kN", bool(load < 0.02 * 219e3),
                            *(same if idle or load < 0.02 * 219e3 else (
                                f"with the motors on the bogie (the thesis' stated physics, interpretation 6) each axle's "
                                f"load follows its own torque (−78 kN on a leading axle at 600 kN): the two controllers' "
                                f"different axle forces ({_rel(f_smc, f_pi) * 100:+.1f} % in total) move the loads apart; "
                                "the thesis' similar loads and creeps (§4.2.3) imply a far smaller weight transfer than its "
                                "own App. B lever r_w + L_bh", THESIS_INCONSISTENCY))))
        name = f"smc_vs_pi_{sc}.png"
        _history_plot(out / name, hist, f"{sc}, 1 ms, exact sensors", pitch=True)
        text += f"![{sc}](validation/{name})\n\n"
    return Case("6. `fuzzy_smc` vs `pi_creep` at 10 and 120 km/h (Fig. 46–53)", claims, text)


def case_threshold_sweep(out: Path, quick: bool) -> Case:
    from baselines import make
    thresholds = (0.03, 0.08) if quick else (0.03, 0.04, 0.06, 0.08)
    sec = QUICK_SECONDS if quick else 12.0
    pols = {f"{t * 100:.0f} %": (lambda env, t=t: make("pi_creep", env, threshold=t, gains="thesis")) for t in thresholds}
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
                            "creep than the threshold (the thesis' area for Tγ/A is not stated)", "" if ok else NOT_PRINTED))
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
                                "" if ok else (why or "Vuong's per-regime k0, the units of eq. 3.28's wear gain and "
                                               "the contact area behind the thesis' P/A are not printed (ours: "
                                               "interpretations 17, 24); our wear loop settles at a different creep"),
                                "" if ok else NOT_PRINTED))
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
                                              f"{t[3] * 100:.0f} %) through the thesis' own model", "" if ok else NOT_PRINTED))
    e1 = {c: 1.0 / thesis[c][3] for c in thesis}
    claims.append(Claim("regrinding model: optimum grinding interval ∝ 1 / wear growth rate (Ch. VI text)",
                        f"× {GRINDING_THESIS['dry'][0]} / × {GRINDING_THESIS['fm'][0]} from mass-loss rates "
                        f"{thesis['dry'][3] * 100:.0f} % / {thesis['fm'][3] * 100:.0f} %",
                        f"1 / rate gives × {e1['dry']:.2f} / × {e1['fm']:.2f}; the printed figures are "
                        f"(1 / rate)^0.5 = × {grinding_interval_ratio(thesis['dry'][3], 1.0):.2f} / "
                        f"× {grinding_interval_ratio(thesis['fm'][3], 1.0):.2f}", False,
                        "thesis inconsistency: its text says inversely proportional, its numbers are the square "
                        "root; we follow the numbers (WearParams.grinding_exponent = 0.5, interpretation 38)",
                        THESIS_INCONSISTENCY))
    text += "\n".join(rows) + "\n\n"
    _history_plot(out / "wear_low_speed.png", low, "thesis_wear_low_speed, 1 ms, exact sensors")
    high = controlled({"pi_creep": "pi_creep", "wear_pi": "wear_pi"}, "thesis_wear_high_speed", sec)
    d = float(np.max(np.abs(high["wear_pi"]["total_tractive_force"] - high["pi_creep"]["total_tractive_force"]))
              / np.mean(high["pi_creep"]["total_tractive_force"]))
    idle = bool(np.array_equal(high["wear_pi"]["axle_torque"], high["pi_creep"]["axle_torque"]))
    claims.append(Claim("high speed: wear_pi and pi_creep respond identically", "very similar (Fig. 64–69)",
                        f"max force difference {d * 100:.3f} % of the mean", d < 0.01,
                        "neither controller acts (identical torques): the claim cannot fail" if idle else "",
                        BY_CONSTRUCTION if idle else ""))
    text += "![wear low speed](validation/wear_low_speed.png)\n"
    return Case("8. `wear_pi` vs `pi_creep`, dry ↔ FM (Fig. 58–69)", claims, text)


def _oscillation(t: np.ndarray, y: np.ndarray, dt: float) -> tuple[float, float]:
    """(half peak-to-peak after a 0.5-s moving-mean detrend, FFT peak frequency above 1 Hz) of y(t)."""
    k = max(1, int(round(0.5 / dt)))
    if y.size <= 2 * k + 8:
        return float("nan"), float("nan")
    osc = (y - np.convolve(y, np.ones(k) / k, mode="same"))[k:-k]
    spec = np.abs(np.fft.rfft(osc * np.hanning(osc.size)))
    freq = np.fft.rfftfreq(osc.size, dt)
    band = freq > 1.0
    return 0.5 * float(osc.max() - osc.min()), float(freq[band][np.argmax(spec[band])])


def _mode_of(f: float) -> str:
    """The model's mode nearest to frequency f (Hz): family, frequency, damping ratio."""
    modes = modal_analysis()
    dominant = dominant_dofs(modes)
    k = int(np.argmin(np.abs(modes.frequency_hz - f)))
    fam = next((n for n, dofs in FAMILY_DOFS.items() if dominant[k] in dofs), dominant[k])
    return f"{fam} {modes.frequency_hz[k]:.1f} Hz, ζ = {modes.damping_ratio[k]:.3f}"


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


# -- case 10: dry → oil transients ------------------------------------------------------------
OIL_SWITCH_KMH, OIL_PI_THRESHOLD, OIL_CREEP_LIMIT = 20.0, 0.07, 0.10  # §4.1.3: at 20 km/h, PI above 7 %, creep < 10 %
PAPER_A = {"threshold": 0.06, "switch_s": 0.5}  # Paper A: bogie PI at 6 %, notch 8 from 10 km/h; switch time ours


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
    from ..physics.reference.single_axle import simulate_single_axle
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
    claims = [Claim("dry → oil at 20 km/h, PI at 7 %, every notch: creep stays below 10 % (1/6 model)",
                    "< 10 % for all notches, no full sliding (§4.1.3, Fig. 39a)",
                    f"peak creep {worst * 100:.1f} % (notches {notches[0]}–{notches[-1]})", worst < OIL_CREEP_LIMIT),
              Claim("higher notches give higher peak creep after the oil change (1/6 model)", "§4.1.3, Fig. 39a",
                    ", ".join(f"n{n}: {peaks[n] * 100:.1f} %" for n in notches), monotone)]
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
    for (label, key), th in thesis_over.items():
        ours = over[label, key]
        ok = abs(ours - th) <= 0.10
        claims.append(Claim(f"Paper A dry → oil, bogie PI at 6 %: {label}-axle {key.replace('_', ' ')} overshoot over "
                            "its oily steady state", f"≈ {th * 100:.0f} % (Paper A, Fig. 4)", f"{ours * 100:.0f} %", ok,
                            "" if ok else "Paper A prints neither its Polach set for oil on this model, nor the switch "
                            "instant, nor its PI gains; ours: Table 2 dry → oil, all axles at 0.5 s, thesis gains",
                            "" if ok else NOT_PRINTED))
    for what, th, ours in (("car-body pitch", 1.5, f_body), ("bogie pitch", 12.0, f_bogie)):
        ok = abs(ours - th) / th <= 0.15
        claims.append(Claim(f"Paper A dry → oil: {what} response frequency", f"≈ {th:g} Hz (Paper A)", f"{ours:.1f} Hz",
                            ok, "" if ok else "Paper A's modal table (Table 1: body pitch 1.4, bogie pitch 12 Hz) comes "
                            "from a model that differs from Table 1 (case 4)", "" if ok else THESIS_INCONSISTENCY))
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


# -- case 11: the detailed drives (Paper F, Paper A, §4.1.3 Fig. 39b) ---------------------------------
PAPER_F = {"rise_s": {"envelope": 0.02, "induction": 0.13}, "delay_s": 0.3, "force_var": 0.006, "force_hz": 3.7,
           "settle_s": 30.0}
SETTLE_BAND = 0.002  # creep: "settled" once every axle stays within 0.2 points of its final value
DRIVE_DIFFERENCE = ("Paper F prints neither the motor parameters (it cites [17]) nor the DTC tuning; ours tracks its "
                    "torque reference within 1–6 ms (docs/drives.md), so the creep after the change is set by the "
                    "mechanics and the controller, as with the envelope drive (figure: the bogie PI rings the 14-Hz "
                    "bogie-pitch mode on every drive, before and after the change)")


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


def case_drives(out: Path, quick: bool) -> Case:
    from baselines import make
    from .drive_report import ripple
    sec = 6.0 if quick else 10.0
    # the designed gains: with the thesis' gains at 1 ms the bogie PI chatters between zero and full torque
    # on this model (a limit cycle, case 9), which leaves no transient to time
    bogie_pi = {"pi_creep_bogie": lambda env: make("pi_creep_bogie", env)}
    runs = {k: controlled(bogie_pi, "thesis_low_speed", sec, ModelParams().with_drive(k))["pi_creep_bogie"]
            for k in ("envelope", "induction", "induction_dtc")}
    rise = {k: _rise_to_peak(h) for k, h in runs.items()}
    claims = []
    for k in ("induction", "induction_dtc"):
        ok = abs(rise[k] - PAPER_F["rise_s"]["induction"]) / PAPER_F["rise_s"]["induction"] <= 0.15
        claims.append(Claim(f"creep rise to its peak after dry → wet, detailed drive ({k}), bogie PI",
                            "≈ 0.13 s, against 0.02 s with the simplified drive (Paper F §2.2, Fig. 9)",
                            f"{rise[k]:.3f} s (envelope drive {rise['envelope']:.3f} s)", ok,
                            "" if ok else DRIVE_DIFFERENCE, "" if ok else NOT_PRINTED))
    from .drive_report import step_metrics
    lag = {k: step_metrics(k, 10.0 * KMH)[0] / 1e3 for k in ("induction", "induction_dtc")}
    ok = abs(lag["induction"] - PAPER_F["delay_s"]) / PAPER_F["delay_s"] <= 0.15
    claims.append(Claim("the detailed drive delays the creep controller's effect (drive response to a torque command)",
                        "≈ 0.3 s (Paper F §2.2)", f"10–90 % torque rise {lag['induction'] * 1e3:.1f} ms (averaged DTC), "
                        f"{lag['induction_dtc'] * 1e3:.1f} ms (switching), bench at 10 km/h", ok,
                        "" if ok else DRIVE_DIFFERENCE, "" if ok else NOT_PRINTED))
    share, std, _, _ = ripple()
    claims.append(Claim("traction-force (torque) ripple of the AC drive lies above 1 kHz", "> 1 kHz (Paper F §2.3, Fig. 15)",
                        f"{share * 100:.0f} % of the switching drive's torque-ripple power above 1 kHz "
                        f"(std {std:.1f} % of the mean, bench at 20 km/h)", share > 0.5))
    h = runs["induction"]
    after, t0 = _after_change(h)
    sel = after & (h["time"] > t0 + 1.0) & (h["time"] < t0 + 3.0)  # past the controller's first correction
    dt = h["time"][1] - h["time"][0]
    amp, f_dom = _oscillation(h["time"][sel], h["tractive_force"][sel, 0], dt)
    var = amp / float(h["tractive_force"][sel, 0].mean())
    ok_var, ok_f = abs(var - PAPER_F["force_var"]) <= 0.003, abs(f_dom - PAPER_F["force_hz"]) / PAPER_F["force_hz"] <= 0.15
    claims.append(Claim("traction-force variation 1–3 s after the change, detailed drive", "≈ 0.6 % at 3.7 Hz "
                        "(Paper F §2.3, Fig. 16)", f"{var * 100:.2f} % at {f_dom:.1f} Hz", ok_var and ok_f,
                        "" if ok_var and ok_f else f"the force swings at {f_dom:.1f} Hz, our bogie-pitch mode (Table 1's "
                        "primary suspension: 14.1 Hz, ζ = 0.005; case 4), which the bogie controller's common torque cut "
                        "excites (case 9); Paper F's model differs from Table 1 (line 2708: its bogie mode is 3.72 Hz)",
                        "" if ok_var and ok_f else THESIS_INCONSISTENCY))
    long_sec = 50.0  # Paper F: settled after ≈ 30 s; the run must be well longer for the measure to mean anything
    long = {k: controlled(bogie_pi, "thesis_low_speed", long_sec, ModelParams().with_drive(k))["pi_creep_bogie"]
            for k in ("envelope", "induction")}
    settle = {k: _settling_time(v) for k, v in long.items()}
    horizon = long_sec - _after_change(long["induction"])[1] - 3.0  # a later "settling" is the run ending
    said = {k: f"{v:.1f} s" if v < horizon else f"not within the run (last excursion {v:.1f} s after)"
            for k, v in settle.items()}
    ok = settle["induction"] < horizon and abs(settle["induction"] - PAPER_F["settle_s"]) / PAPER_F["settle_s"] <= 0.15
    claims.append(Claim("creep settles after the dry → wet change, detailed drive", "≈ 30 s (Paper F §3)",
                        f"{said['induction']} (envelope {said['envelope']}; band ±{SETTLE_BAND * 100:.1f} "
                        f"points, {long_sec:.0f}-s run)", ok,
                        "" if ok else "on this model the bogie PI at 1 ms keeps the bogie-pitch mode (14 Hz, ζ = 0.005) "
                        "ringing with ±1–3 points of creep while the train accelerates (figure), on every drive alike; "
                        "Paper F's long run accelerates from its own initial state towards top speed "
                        "(“after 45 s the locomotive reached its maximum velocity”) on its own model; ours is "
                        "`thesis_low_speed` (dry → wet at 11 km/h, notch 8); neither the initial speed nor the "
                        "train load of that run is printed", "" if ok else NOT_PRINTED))
    hl = long["induction"]
    after, t0 = _after_change(hl)
    sel = after & (hl["time"] > t0 + 5.0) & (hl["time"] < t0 + 25.0)
    amp_l, f_l = _oscillation(hl["time"][sel], hl["tractive_force"][sel, 0], hl["time"][1] - hl["time"][0])
    var_l = amp_l / float(hl["tractive_force"][sel, 0].mean())
    ok = abs(var_l - 0.05) <= 0.02
    claims.append(Claim("later traction-force variation (5–25 s after the change), detailed drive",
                        "up to ≈ 5 %, from the creep variations (Paper F §3)", f"{var_l * 100:.1f} % at {f_l:.1f} Hz", ok,
                        "" if ok else f"the bogie PI keeps the force swinging at {f_l:.1f} Hz (nearest mode: "
                        f"{_mode_of(f_l)}) on this model, with its bogie pitch ringing at 14 Hz (the settling claim); "
                        "Paper F's model differs from Table 1 (line 2708)", "" if ok else
                        THESIS_INCONSISTENCY))
    # Paper A on the DC drive: bogie PI at 6 %, notch 8 from 10 km/h, dry → oil on all axles
    sec_a = 3.0 if quick else 6.0
    amap = FrictionMap.from_list([(PAPER_A["switch_s"], "oil")], before="dry_tian", trigger="time")
    ha = controlled({"pi_creep_bogie": lambda env: make("pi_creep_bogie", env, gains="thesis", threshold=PAPER_A["threshold"],
                                                        target_offset=0.0, filter_tau=0.0)},
                    {"friction": amap, "initial_speed": 10.0 * KMH, "notch": 8}, sec_a, ModelParams().with_drive("dc"))["pi_creep_bogie"]
    t = ha["time"]
    after = t > PAPER_A["switch_s"]
    steady = t > sec_a - 1.0
    thesis_over = {("middle", "creep"): 0.33, ("rear", "creep"): 0.50, ("middle", "tractive_force"): 0.47,
                   ("rear", "tractive_force"): 0.58}
    for (label, key), th in thesis_over.items():
        j = 1 if label == "middle" else 2
        ours = float(ha[key][after, j].max()) / float(ha[key][steady, j].mean()) - 1.0
        ok = abs(ours - th) <= 0.10
        claims.append(Claim(f"Paper A on the DC drive: {label}-axle {key.replace('_', ' ')} overshoot after dry → oil",
                            f"≈ {th * 100:.0f} % (Paper A Fig. 4)", f"{ours * 100:.0f} %", ok,
                            "" if ok else "as case 10: Paper A prints neither its oil set, the switch instant nor its "
                            "gains; its DC drive is a notch look-up (eq. 7), ours a current-controlled DC machine",
                            "" if ok else NOT_PRINTED))
    dt_a = t[1] - t[0]
    for what, th, y in (("car-body pitch", 1.5, ha["body_pitch"]), ("bogie pitch", 12.0, ha["bogie_pitch"][:, 0])):
        f = _oscillation(t[after], y[after], dt_a)[1]
        ok = abs(f - th) / th <= 0.15
        claims.append(Claim(f"Paper A on the DC drive: {what} response frequency", f"≈ {th:g} Hz (Paper A)", f"{f:.1f} Hz",
                            ok, "" if ok else "the modes follow Table 1, not Paper A's table (case 4)",
                            "" if ok else THESIS_INCONSISTENCY))
    # §4.1.3 Fig. 39b: the DC drive, dry → oil at 20 km/h, PI at 7 %: peak creep rises with the notch
    notches = (2, 5, 8) if quick else tuple(range(1, 9))
    fmap = FrictionMap.from_list([(0.5, "oil")], before="dry_tian", trigger="time")  # low notches barely accelerate
    peaks = {}
    for n in notches:
        hn = controlled({"pi_creep": lambda env: make("pi_creep", env, gains="thesis", threshold=OIL_PI_THRESHOLD)},
                        {"friction": fmap, "initial_speed": OIL_SWITCH_KMH * KMH, "notch": n}, 2.0,
                        ModelParams().with_drive("dc"))["pi_creep"]
        oil = np.array([c == "oil" for c in hn["condition"][:, 0]])
        peaks[n] = float(hn["creep"][oil, 0].max()) if oil.any() else float("nan")
    order = [peaks[n] for n in notches]
    claims.append(Claim("DC drive: higher notches give higher peak creep after dry → oil (full model, PI at 7 %)",
                        "§4.1.3, Fig. 39b", ", ".join(f"n{n}: {peaks[n] * 100:.1f} %" for n in notches),
                        all(b >= a - 1e-4 for a, b in zip(order, order[1:]))))
    plt, path = _fig(out, "drives.png")
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for k, hk in runs.items():
        _, t0 = _after_change(hk)
        w = (hk["time"] > t0 - 0.2) & (hk["time"] < t0 + 1.0)
        axes[0].plot(hk["time"][w] - t0, hk["creep"][w, 0] * 100, label=k, lw=1)
    axes[0].set(xlabel="time after the wet change (s)", ylabel="axle-1 creep (%)", title="thesis_low_speed, bogie PI")
    for k, hk in long.items():
        axes[1].plot(hk["time"], hk["creep"][:, 0] * 100, label=k, lw=0.8)
    axes[1].set(xlabel="time (s)", ylabel="axle-1 creep (%)", title=f"{long_sec:.0f}-s run: settling")
    _save(fig, axes, path)
    text = ("Paper F: `pi_creep_bogie` (Paper F §2.5; its designed gains, as the thesis gains chatter at 1 ms on "
            "this model) on `thesis_low_speed`, the same run on the `envelope`, "
            "`induction` (averaged DTC) and `induction_dtc` (switching DTC) drives; the ripple claim uses the switching "
            "drive on the bench (docs/drives.md). Paper A: case 10's run on the `dc` drive. Fig. 39b: the full model "
            "with the `dc` drive, `pi_creep` at 7 %, dry → oil 0.5 s after starting at 20 km/h, per notch (the thesis "
            "used its 1/6 model and switched at 20 km/h, which the low notches take long to reach with the full train). "
            "Drive equations and parameters: docs/model.md §8.\n\n![drives](validation/drives.png)\n")
    return Case("11. The detailed drives (Paper F, Paper A, §4.1.3 Fig. 39b)", claims, text)


CASES: tuple[Callable[[Path, bool], Case], ...] = (case_polach, case_envelopes, case_acceleration, case_modes,
                                                   case_pi_fuzzy, case_smc, case_threshold_sweep, case_wear,
                                                   case_oscillations, case_oil_transients, case_drives)


def report(cases: list[Case], header: str) -> str:
    lines = ["# Validation against the thesis", "", header, "",
             "| # | claim | thesis (section/figure) | ours | agrees? | class | why (not) |", "|---|---|---|---|---|---|---|"]
    for case in cases:
        num = case.title.split(".")[0]
        for c in case.claims:
            lines.append(f"| {num} | {c.claim} | {c.thesis} | {c.ours} | {'yes' if c.agrees else '**no**'} | {c.kind} "
                         f"| {c.why} |")
    claims = [c for case in cases for c in case.claims]
    counts = {k: sum(c.kind == k for c in claims) for k in (REPRODUCED, BY_CONSTRUCTION, MODEL_DEFECT,
                                                             THESIS_INCONSISTENCY, NOT_PRINTED, DISAGREES)}
    n_agree = sum(c.agrees for c in claims)
    lines += ["", f"{counts[REPRODUCED]} of {len(claims) - counts[BY_CONSTRUCTION]} claims that could have failed are "
              f"reproduced ({n_agree} of {len(claims)} agree, {counts[BY_CONSTRUCTION]} of them by construction). "
              "Classes: " + ", ".join(f"{k} {v}" for k, v in counts.items()) + ".", ""]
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
