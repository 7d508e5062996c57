"""Fit the primary suspension of the named parameter sets to the thesis' printed eigenvalues.

    python -m loco_env.tools.suspension_fit            # fits and the eigenvalue table, to stdout
    python -m loco_env.tools.suspension_fit --write    # also docs/parameter_sets.md

Table 1's primary (89 MN/m, 10 kN·s/m per axle) gives a bogie-pitch mode at 14.1 Hz with ζ = 0.005,
which none of the thesis' modal tables shows.  Each fitted set of ``params.PARAMETER_SETS`` frees
one or two ``LocomotiveParams`` fields, holds the rest at Table 1 (plus the set's fixed fields), and
solves for the printed eigenvalue of the bogie-pitch mode by least squares (scipy, log-parameters,
start at the rigid-bogie estimate); ``params.py`` stores the result to 4 digits and
tests/test_parameter_sets.py re-runs the fit against it.
"""
from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from ..params import GRAVITY, PARAMETER_SETS, LocomotiveParams, ModelParams
from ..physics.multibody import modal_analysis, quasi_static_axle_loads, static_wheel_loads

# The thesis' modal tables, per family: (name of the table, eigenvalues as printed, seed line).
THESIS_TABLES: dict[str, dict[str, tuple[complex, ...]]] = {
    # Table 5 (§4.1.1, seed lines 692-705) numbers its modes 1-8 without names; the families are
    # docs/model.md §7's reading (validation case 4).
    "Table 5 (line 692)": {"body vertical": (-3.4624 + 2.7499j,), "body pitch": (-2.9184 + 2.8363j,),
                           "bogie longitudinal": (-1.6874 + 20.644j, -2.201 + 23.333j),
                           "bogie vertical": (-13.119 + 24.2j, -12.63 + 24.778j), "wheelset vertical": (-17.123 + 864.15j,)},
    "Paper A Table 1 (line 1328)": {"body vertical": (-0.3 + 4.9j,), "body pitch": (-1.0 + 8.9j,),
                                    "bogie longitudinal": (-4.6 + 17.1j, -5 + 17.8j), "bogie pitch": (-4.9 + 75.7j,),
                                    "bogie vertical": (-6.2 + 45.4j, -6.5 + 45.3j), "wheelset vertical": (-1.6 + 1361.3j,)},
    "Paper C Table 1 (line 1625)": {"body vertical": (-2.9 + 1.9j,), "body pitch": (-2.1 + 11.4j,),
                                    "bogie pitch": (-1.7 + 20.8j,), "bogie vertical": (-2.9 + 20.6j, -1.7 + 20.8j),
                                    "wheelset vertical": (-17 + 864j,)},
    "Paper D Table 2 (line 2008)": {"body vertical": (-2.9 + 2.8j,), "body pitch": (-2.1 + 11.4j,),
                                    "bogie pitch": (-1.7 + 20.8j, -1.6 + 20.6j), "bogie vertical": (-14 + 22.9j, -13 + 24.2j),
                                    "wheelset vertical": (-17 + 864j,)},
}
PAPER_F_TABLE1 = "Paper F Table 1 (line 2532)"
PAPER_F_TABLE1_HZ: dict[str, tuple[float, ...]] = {
    "body vertical": (0.8,), "body pitch": (1.4,), "bogie longitudinal": (2.8, 2.9), "bogie vertical": (7.2, 7.2),
    "bogie pitch": (12.0, 12.0), "wheelset vertical": (216.0,)}
"""Paper F Table 1 (seed lines 2535-2549): frequencies only, no eigenvalues — Paper A Table 1's, in Hz."""

MODELS = """## Two models in the thesis, and which each version follows

The thesis prints one parameter table — Table 1 (seed lines 371–402), repeated value for value in Paper C (line 1855),
Paper D (Table 1, line 1971) and Paper F (Table 3, lines 2612–2640) — but runs **two models** whose bogie dynamics
differ by a factor of four:

- **Ch. 4's model, bogie modes ≈ 3.3–3.9 Hz**: Table 5 (lines 692–705: 3.29–3.94 Hz), the axle response of Fig. 32
  "about 3.4 Hz" (line 726), the body pitch and bogie motions of Fig. 33 "about 3.3" Hz (line 733), Papers C/D's
  "bogie pitching 3.3 Hz, −1.7 ± 20.8i" (lines 1630, 2013). The controller and wear results the env exists to
  reproduce are Ch. 4's (§4.2–4.3) and Papers B–E's; those that print their model's eigenvalues (Ch. 4, Papers C
  and D) print this model's.
- **Paper F's (and Paper A's) model, bogie pitch ≈ 12–13 Hz**: Paper F's Table 1 (lines 2532–2549: body pitch 1.4,
  bogie pitch 12, bogie vertical 7.2, wheelset 216 Hz — Paper A's Table 1, lines 1328–1338, in Hz) and its Fig. 7,
  "a higher frequency pitching vibration mode at roughly 13Hz" (line 2648).

Table 1 read literally gives the second: its primary (89 MN/m, 10 kN·s/m per axle) puts the bogie pitch at
√(2 k_p L2² / I_b) / 2π = 14.3 Hz (ours 14.1 Hz, ζ 0.005) and the bogie bounce at √(3 k_p / m_b) / 2π = 23.6 Hz;
no reading of Table 1 gives Ch. 4's 3.4 Hz. The printed parameters and the printed Ch. 4 responses disagree
(validation case 12, thesis inconsistency); Paper F's 13 Hz is reproduced by Table 1 as printed.

| version | parameter set | follows |
|---|---|---|
| `LocoTraction-v0` | `table1`: Table 1 literally (= `paper_f`, Paper F's Table 3, field for field) | Paper F's ≈ 13 Hz model |
| `LocoTraction-v1` | `realistic` | Ch. 4's ≈ 3.4 Hz model |
| `LocoTraction-v2`, `-v3` | `realistic` (v1's plant, other integrators) | Ch. 4's |
| `LocoTraction-v4` | `realistic` (v1's plant; v3's integrator, friction changes located in time, the monotone oil) | Ch. 4's |

**Why v1 (and v4) follow Ch. 4's model.** The thesis' controller and wear comparisons — the results the env is
built to reproduce — are Ch. 4's and Papers B–E's, on the 3.3-Hz model. On Table 1 as printed the bogie pitch has
ζ = 0.005: the bogie creep controller with the thesis' gains drives it into ±237 kN load swings on the leading axle
and loses half the force (docs/model.md interpretation 50), which none of those results shows; and 89 MN/m per axle is
19–56× the primaries of comparable locomotives. Paper F's own results are judged on `paper_f` (validation cases 4, 9,
12); on v1 they are "another model's result", neither a reproduction nor a miss of v1.

## `realistic`: an engineering choice consistent with Ch. 4

`realistic` is **not** "the thesis' parameters" and not fitted to the thesis as a whole: no printed parameter table
contains it. It is an engineering choice — a primary suspension of the order of published locomotive primaries
(4.778 MN/m and 37.37 kN·s/m per axle, 40 mm static deflection; docs/model.md interpretation 50) chosen so that the
bogie pitch sits where Ch. 4's responses are (3.31 Hz, ζ 0.081), everything else Table 1. The eigenvalue it is
chosen for is itself ambiguous in the thesis:

- **Label conflict.** Paper C's Table 1 prints −1.7 ± 20.8i twice: as "Bogie 2 vertical 3.3" (line 1629) and as
  "Bogie pitching 3.3" (line 1630). Paper D prints it as "Bogie 1 pitching" (line 2013) beside "Bogie 2 pitching
  −1.6 ± 20.6i" (line 2014), which is Table 5's mode 3, −1.6874 ± 20.644i (line 697), rounded — the mode the thesis
  calls "the out of phase bogie longitudinal motion" (line 708).
- **What the number is.** |λ| of that mode is √(1.6874² + 20.644²) = 20.71 rad/s = √(5.2·10⁶ / 12 121): one
  5.2 MN/m spring (Table 1's secondary, line 382; pivot + shear 5.188 MN/m gives 20.69) on the bogie frame alone
  (12 121 kg, line 374) — no wheelset mass and no primary spring take part.
- **One eigenvalue, used twice.** The same printed mode also sets the model's secondary longitudinal damping,
  c = 2 σ m_b = 4.09·10⁴ N·s/m (docs/model.md §3 interpretation 4, from Table 5's mode 3), while its twin
  −1.7 ± 20.8i sets the `realistic` primary: one printed mode is read as two different modes of ours, the
  bogie-longitudinal (2.52 Hz in ours, with m_b + 3 m_w) and the bogie pitch (3.31 Hz).

So `realistic` is consistent with Ch. 4's bogie frequency (validation case 12: Fig. 32's 3.4 Hz holds by
construction — it is the fitted mode), not a reproduction of Ch. 4.

## What v1 still misses: properties of the model

Not defects to tune away — each follows from Table 1's printed masses, inertias, geometry and secondary suspension,
which every set keeps (validation case 4 compares v1 with Paper D's Table 2, the table of its target):

- **Bogie vertical 6.39 / 6.40 Hz (ζ 0.134) against 3.3–3.9 Hz printed** (Table 5 3.85 / 3.94, Paper C 3.28 / 3.31,
  Paper D 3.64 / 3.85 Hz: 66–95 % off). With Table 1's bogie pitch inertia (37 007 kg·m², line 401), bogie mass
  (line 374) and L2 = 1.3 m (line 394) the bogie pitch can be at most √(2 L2² m_b / (3 I_b)) = 0.61× the bogie
  bounce for *any* primary stiffness (pitch ω² = 2 k_p L2² / I_b, bounce ω² ≥ 3 k_p / m_b; the model gives 0.21–0.60
  over 0.3–89 MN/m), so a 3.3-Hz pitch forces a bounce ≥ 5.4 Hz: no primary stiffness fits both, and a table that
  prints both (Papers C/D) contradicts Table 1's inertia and geometry.
- **Body modes far less damped than Papers C/D**: body pitch 1.56 Hz at ζ 0.025 against 1.81 Hz at ζ 0.181
  (7× less damped); body vertical 1.43 Hz at ζ 0.023 against 0.30–0.45 Hz at ζ 0.72–0.84 (32–37× less damped, and
  3–5× higher). Table 1's secondary (5.2 MN/m, 20 kN·s/m per bogie, lines 382, 387) gives ζ ≈ 0.02 for both on any
  primary. (Issue 42 says "≈ 7×": true of the body pitch, not of the body vertical.)
- **Fig. 33's 3.3-Hz body pitch is absent** (line 733): v1's body pitch after the dry → wet change shows its own
  1.58-Hz mode; its strongest component above 2 Hz is 2.54 Hz, ours' counterpart of Table 5's mode 4 (validation
  case 12).
- **Paper F's 1 % / 3.7 Hz load oscillation comes out 9.2 % at 2.5 Hz** on v1 (validation case 9) — but that is
  Paper F's model, which v1 does not follow; on Paper F's own parameters (`paper_f` = v0) ours swings 105 % at
  14.5 Hz (its ζ = 0.005 bogie pitch, driven by the bogie PI), and Paper F's 3.72 Hz is no mode of its own parameters
  (next section).
- **Wheelset vertical 143.3 Hz at ζ 0.198 against 137.5 Hz at ζ 0.020**: Table 1's rail damping 10⁶ kg/s (line 388)
  gives ζ ≈ 0.19; the printed ζ implies ≈ 10⁵ kg/s.

## Table 5's mode 4, and Paper F's 3.72 Hz

Table 5 prints "Mode 4 · 3.31 Hz · 0.09 · 2.201 · −2.201 ± 23.333i" (line 698; Table 6 repeats 3.31 Hz, line 712).
The eigenvalue gives 23.333 / 2π = **3.71 Hz** (ζ = 2.201 / 23.44 = 0.094, which the row does print): the frequency
column is inconsistent with its own eigenvalue, the only row of Table 5 that is (mode 3: 20.644 / 2π = 3.29 Hz ✓,
mode 5: 3.85 ✓, mode 6: 3.94 ✓). Paper F's "the oscillations at 3.7Hz agrees with the bogie vertical vibration mode
at 3.72Hz" (line 2708) matches this eigenvalue, not the printed 3.31 Hz — and not Paper F's own Table 1, which it
cites there and which puts the bogie vertical at 7.2 Hz (lines 2540–2541), nor its Table 3's parameters, whose bogie
bounce is 23.6 Hz. The thesis calls mode 4 the "in phase locomotive body pitch, bogies' longitudinal" motion
(line 708), not a bogie vertical mode.

## `paper_f`: Paper F's Table 3

Paper F prints its parameters (Table 3, lines 2612–2640; so case 9's old class "data not printed" was wrong). Every
value it prints is Table 1's: bogie 12 121 kg, total 134 t, primary 89 MN/m and 10 kN·s/m, secondary 5.2 MN/m and
2·10⁴ kg/s, shear 0.188 MN/m + traction rods 5 MN/m (Table 1's "central pivot"), wheel contact 2.4·10⁹ N/m, rail
damping 10⁶ kg/s, 13.7 m, 1.3 m, 0.3605 m, 0.127 m, 1.016 m; also the gear ratio 17/90 and the train (50 × 90 t),
which our `DriveParams` / `TrainParams` defaults already hold (its "load force 4.8·10⁶ N" enters no printed equation,
docs/model.md interpretation 8). (Issue 42 reads the contact stiffness, the rail
damping and the 5 µs step as additions to Table 1's suspension; Table 1 prints all three, lines 385, 388, 398.)
So `paper_f` equals `table1` field for field (tests/test_scripts.py). What the model cannot take: the 5 µs
simulation time step (line 2639: a numerics setting, `ModelParams.substep`, not part of a locomotive parameter set;
v0's integrator runs 0.5 ms, docs/model.md §6), the yaw and vertical viscous damper stiffnesses and the lateral shear
(lines 2621–2622, 2624: no place in the 2-D model, interpretation 3), the body length and heights and the bogie height
(lines 2630–2633: no lever of the model uses them, interpretation 5) and the 4 % creep threshold (line 2640: the
controller's). Table 3 omits the wheelset mass and the three pitch inertias; Table 1's (lines 399–402) are kept.

With its own parameters (validation cases 4, 9, 12 on `paper_f`): the **13-Hz bogie pitching is reproduced**
(14.5 Hz); the 1.5-Hz body pitching is not (1.83 Hz: Table 1's secondary and body inertia give 1.85 Hz, the 1.8 Hz
Papers C/D print for the same parameters, while Paper F's Table 1 prints 1.4 Hz); the **1 % / 3.7 Hz load
oscillation is not**: ours swings ≈ 100 % at 14.5 Hz, the ζ = 0.005 bogie pitch of Table 3's own 10 kN·s/m primary
damping driven by the bogie PI, whose gains and filter Paper F does not print (lines 2594–2596); with Paper A's
bogie-pitch damping (the `modal` set) the same run swings ≈ 6 % at 2.5 Hz, the bogie-longitudinal mode — ours'
counterpart of Table 5's mode 4, whose eigenvalue is Paper F's 3.72 Hz (above).

## Line citations

Verified against the seed: −1.7 ± 20.8i is at lines 1629–1630 (Paper C, two labels) and 2013 (Paper D), not 1631 and
2014 (line 2014 holds −1.6 ± 20.6i); the `realistic` source string in `loco_env/parameter_sets.py` (the set table
above) still cites 1631, 2014. The table headings: Table 5 at line 692 (690 is the sentence before it), Paper A
Table 1 at 1328, Paper C Table 1 at 1625, Paper D Table 2 at 2008, Paper F Table 1 at 2532. Fig. 32's "about
3.4 Hz" is at line 726, in §4.1.1 (not 725, not §4.2); Fig. 33's "about 3.3" at 733; Table 5's mode 3 at 697, mode 4
at 698, the mode-3 description at 708; Paper F's 3.72 Hz at 2708.
"""


TABLE_FAMILIES = ("body vertical", "body pitch", "bogie longitudinal", "bogie pitch", "bogie vertical",
                  "wheelset vertical")
"""The oscillatory mode families the thesis' tables list, in their order (``MODE_FAMILIES`` less the rigid
body-longitudinal motion)."""
PAPER_A_BOGIE_PITCH = -4.9 + 75.7j
"""Paper A Table 1, "Bogie pitching 12 Hz, −4.9 ± 75.7i" (seed line 1332)."""
PAPERS_CD_BOGIE_PITCH = -1.7 + 20.8j
"""Paper C Table 1 / Paper D Table 2, "Bogie (1) pitching 3.3 Hz, −1.7 ± 20.8i" (seed lines 1630, 2013; Paper C
also labels it "Bogie 2 vertical", line 1629)."""


@dataclass(frozen=True)
class Fit:
    """Free fields fitted to a target on top of Table 1 and the fixed fields."""

    free: tuple[str, ...]
    target: complex
    decay_only: bool = False
    """Fit the decay rate −Re λ only (one free field: the frequency is left to Table 1's stiffness)."""
    fixed: tuple[tuple[str, float], ...] = ()


FITS: dict[str, Fit] = {
    "modal": Fit(("primary_damping",), PAPER_A_BOGIE_PITCH, decay_only=True),
    "realistic": Fit(("primary_stiffness", "primary_damping"), PAPERS_CD_BOGIE_PITCH),
    "htc_truck": Fit(("primary_stiffness", "primary_damping"), PAPERS_CD_BOGIE_PITCH, fixed=(("axle_spacing", 2.070),)),
}
"""How each fitted set of ``params.PARAMETER_SETS`` is derived ('table1' is Table 1 as printed)."""


def bogie_pitch(loco: LocomotiveParams) -> complex:
    """Eigenvalue (Im > 0, 1/s) of the lowest bogie-pitch mode of the model with ``loco``."""
    return modal_analysis(ModelParams(loco=loco)).families()["bogie pitch"][0]


def fit(name: str) -> dict[str, float]:
    """The fitted fields of set ``name`` (``FITS``), unrounded, with its fixed fields."""
    f = FITS[name]
    base = replace(LocomotiveParams(), **dict(f.fixed))
    # start: a rigid bogie pitching on its three primaries, ω² = 2 k L2² / I_b and σ = c L2² / I_b
    lever = base.axle_spacing ** 2 / base.bogie_pitch_inertia
    start = {"primary_stiffness": abs(f.target) ** 2 / (2 * lever), "primary_damping": -f.target.real / lever}
    x0 = np.log([start[k] for k in f.free])

    def residual(x: np.ndarray) -> np.ndarray:
        lam = bogie_pitch(replace(base, **dict(zip(f.free, np.exp(x)))))
        if f.decay_only:
            return np.array([(lam.real - f.target.real) / abs(f.target)])
        return np.array([lam.real - f.target.real, lam.imag - f.target.imag]) / abs(f.target)

    sol = least_squares(residual, x0, xtol=1e-12, ftol=1e-12, gtol=1e-12)
    if not sol.success or np.max(np.abs(sol.fun)) > 1e-6:
        raise RuntimeError(f"the {name!r} fit did not converge: residual {sol.fun}")
    return {**dict(f.fixed), **dict(zip(f.free, np.exp(sol.x).tolist()))}


def rounded(values: dict[str, float], digits: int = 4) -> dict[str, float]:
    """Each value to ``digits`` significant digits (what ``params.py`` stores)."""
    return {k: float(f"{v:.{digits - 1}e}") for k, v in values.items()}


def _mode_text(lams: list[complex]) -> str:
    return " / ".join(f"{lam.imag / (2 * math.pi):.2f} Hz, ζ {-lam.real / abs(lam):.3f}" for lam in lams) or "—"


def eigen_table() -> str:
    """Markdown: each family's modes for every parameter set beside the thesis' tables."""
    sets = {name: modal_analysis(ModelParams.preset(name)).families() for name in PARAMETER_SETS}
    head = ["family", *(f"`{n}`" for n in sets), *THESIS_TABLES, PAPER_F_TABLE1]
    rows = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for fam in TABLE_FAMILIES:
        cells = [_mode_text(sorted(set(np.round(sets[n].get(fam, []), 6)), key=lambda z: z.imag)) for n in sets]
        cells += [_mode_text(list(t.get(fam, ()))) for t in THESIS_TABLES.values()]
        cells.append(" / ".join(f"{f:g} Hz" for f in PAPER_F_TABLE1_HZ.get(fam, ())) or "—")
        rows.append(f"| {fam} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def set_table() -> str:
    """Markdown: each set's fields, static primary deflection and weight transfer at 600 kN."""
    rows = ["| set | k_p (MN/m per axle) | c_p (kN·s/m per axle) | L2 (m) | static primary deflection (mm) | "
            "axle 1 load change at 600 kN, ρ = 1 / ρ = 0 / App. B (kN) | source |", "|---|---|---|---|---|---|---|"]
    for name, s in PARAMETER_SETS.items():
        lo = LocomotiveParams.preset(name)
        deflection = (lo.total_mass - 6 * lo.wheelset_mass) * GRAVITY / 6 / lo.primary_stiffness
        transfer = []
        for rho, form in ((1.0, "app_a"), (0.0, "app_a"), (0.0, "app_b")):
            p = ModelParams(loco=replace(lo, motor_reaction=rho, rail_force_lever_form=form))
            n0 = static_wheel_loads(p)
            transfer.append(float((quasi_static_axle_loads(p, np.full(6, 100e3), static_loads=n0) - n0)[0]))
        rows.append(f"| `{name}` | {lo.primary_stiffness / 1e6:.3f} | {lo.primary_damping / 1e3:.2f} | {lo.axle_spacing:.3f} | "
                    f"{deflection * 1e3:.1f} | " + " / ".join(f"{t / 1e3:+.1f}" for t in transfer) + f" | {s.source} |")
    return "\n".join(rows)


def report() -> str:
    fits = "\n".join(f"- `{n}`: " + ", ".join(f"{k} = {v:.6g}" for k, v in fit(n).items()) +
                     f" (target {f.target.real:g} ± {f.target.imag:g}i{', decay rate only' if f.decay_only else ''})"
                     for n, f in FITS.items())
    return ("# Locomotive parameter sets\n\n"
            "Generated by `python -m loco_env.tools.suspension_fit --write` (`loco_env/tools/suspension_fit.py`). "
            "Select one with `gymnasium.make(..., parameter_set=NAME)` or `LocomotiveParams.preset(NAME)`; "
            "`LocoTraction-v0` is `table1`, `LocoTraction-v1` is `realistic` (why: below, and docs/model.md interpretation "
            "50).\n\n"
            "## The sets\n\n" + set_table() + "\n\n"
            "Weight transfer: the change of axle 1's load under 100 kN on every axle at constant speed "
            "(`physics.multibody.quasi_static_axle_loads`), with the motor reaction on the bogie (ρ = 1, the default), "
            "without (ρ = 0, Paper D App. A's B_m alone) and with App. B's printed lever r_w + L_bh and ρ = 0.\n\n"
            + MODELS + "\n"
            "## The fits (least squares on the bogie-pitch eigenvalue, unrounded)\n\n" + fits + "\n\n"
            "## Eigenvalues of each set against the thesis' tables\n\n"
            "Damped frequency and damping ratio of each mode family (named by its largest share of kinetic energy, "
            "`physics.multibody.MODE_FAMILIES`); the thesis' columns are computed from the eigenvalues they print "
            "(Paper F's Table 1 prints frequencies only).\n\n" + eigen_table() + "\n")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="write docs/parameter_sets.md")
    args = ap.parse_args(argv)
    text = report()
    print(text)
    if args.write:
        Path("docs/parameter_sets.md").write_text(text)
        print("wrote docs/parameter_sets.md")


if __name__ == "__main__":
    main()
