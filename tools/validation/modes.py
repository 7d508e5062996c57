"""Validation case 4. Eigenmodes: each set against the ONE modal table it is about (issue 42), frequency and damping."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from loco_env.physics.multibody import modal_analysis
from loco_env.tools.suspension_fit import FITS, PAPER_F_TABLE1, PAPER_F_TABLE1_HZ, TABLE_FAMILIES, THESIS_TABLES
from .common import (BY_CONSTRUCTION, PAPER_F_SET, REPRODUCED, THESIS_INCONSISTENCY, TOL_FREQUENCY, Case, Claim,
                     model_params, parameter_set_name)

TOLERANCE, ZETA_TOLERANCE = 0.15, 0.30  # relative, on the damped frequency and on the damping ratio
TOLERANCE_WHY = (f"{TOL_FREQUENCY}; damping ratio ±30 % relative: a decay rate printed with one digit (Paper A's "
                 "−0.3, −1.0) is uncertain by up to ±17 % from rounding alone, and Table 1 gives each damper to one "
                 "digit (10×10³, 2×10⁴ kg/s)")
PAPER_D = "Paper D Table 2 (line 2008)"
REFERENCE = {"table1": "Table 5 (line 692)", "modal": "Paper A Table 1 (line 1328)", "realistic": PAPER_D,
             "htc_truck": PAPER_D, PAPER_F_SET: PAPER_F_TABLE1}
"""The table each set is compared with: Table 5 for Table 1 as printed (the thesis' eigenvalues of the model whose
parameters Table 1 lists, §4.1.1, line 690); for a fitted set the table of its fit target — Paper D's for −1.7 ± 20.8i,
which Paper C prints under two labels (lines 1629-1630); Paper F's own table for Paper F's Table 3."""


def _hz(lam: complex) -> float:
    return lam.imag / (2 * math.pi)


def _zeta(lam: complex) -> float:
    return -lam.real / abs(lam)


def _printed(table: str, fam: str) -> list[tuple[float, float]]:
    """(Hz, ζ or NaN) of each printed mode of ``fam`` in ``table``, by frequency."""
    if table == PAPER_F_TABLE1:
        return [(f, float("nan")) for f in PAPER_F_TABLE1_HZ.get(fam, ())]
    return sorted((_hz(lam), _zeta(lam)) for lam in THESIS_TABLES[table].get(fam, ()))


def _why_miss() -> dict[str, str]:
    """Per family: why Table 1's printed parameters (the same in Papers C, D and F: lines 1855, 1971, 2612) cannot give
    the printed eigenvalues — quantities of the active set, from its fields."""
    lo = model_params().loco
    m_c, l1 = lo.body_mass, lo.half_bogie_distance
    k_s, c_s = lo.secondary_vertical_stiffness, lo.secondary_vertical_damping
    body_f = math.sqrt(2 * k_s * l1 ** 2 / lo.body_pitch_inertia) / (2 * math.pi)
    body_z = c_s * l1 ** 2 / math.sqrt(2 * k_s * l1 ** 2 * lo.body_pitch_inertia)
    bound = math.sqrt(2 * lo.axle_spacing ** 2 * lo.bogie_mass / (3 * lo.bogie_pitch_inertia))
    m_x = lo.bogie_mass + 3 * lo.wheelset_mass
    k_w = lo.contact_stiffness + lo.primary_stiffness
    return {
        "body vertical": (f"the body modes rest on Table 1's secondary ({k_s / 1e6:.1f} MN/m, {c_s / 1e3:.0f} kN·s/m per bogie, "
                          f"lines 382, 387), kept by every set: √(2 k_s / m_c) / 2π = "
                          f"{math.sqrt(2 * k_s / m_c) / (2 * math.pi):.2f} Hz at ζ ≈ {c_s / math.sqrt(2 * k_s * m_c):.3f}; "
                          "the printed 0.3-0.8 Hz with ζ 0.06-0.84 need a far softer, up to 40× more damped secondary"),
        "body pitch": (f"Table 1's secondary at ±L1 (lines 382, 387, 393) with I_c (line 400) gives √(2 k_s L1² / I_c) / 2π "
                       f"= {body_f:.2f} Hz at ζ ≈ {body_z:.3f} on rigid bogies (a soft primary lowers it); the printed "
                       "damping (ζ 0.11-0.72) needs 5-33× Table 1's secondary damper"),
        "bogie longitudinal": (f"Table 5's 3.29 Hz is √(k_x / m_b) / 2π with the bogie frame alone (12 121 kg); the "
                               f"wheelsets move with the bogie longitudinally in App. B, so ours uses m_b + 3 m_w = "
                               f"{m_x:.0f} kg: {math.sqrt(lo.secondary_longitudinal_stiffness / m_x) / (2 * math.pi):.2f} "
                               "Hz (interpretation 3); its damper is not in Table 1 (ours from Table 5 mode 3, "
                               "interpretation 4), so Paper A's ζ 0.26 and Table 5's 0.08 are two readings of none"),
        "bogie pitch": (f"√(2 k_p L2² / I_b) / 2π with Table 1's primary (lines 379, 386), L2 and I_b (lines 394, 401) is "
                        f"{math.sqrt(2 * 89e6 * lo.axle_spacing ** 2 / lo.bogie_pitch_inertia) / (2 * math.pi):.1f} Hz at "
                        "ζ ≈ 0.005; Paper A/F's 12 Hz (ζ 0.065) needs 13× that damping, Papers C/D's 3.3 Hz 1/19 of "
                        "that stiffness"),
        "bogie vertical": (f"with Table 1's I_b and L2 (lines 394, 401) bogie pitch is at most √(2 L2² m_b / 3 I_b) = "
                           f"{bound:.2f}× bogie bounce for any primary, so a table with pitch 3.3 Hz and bounce 3.1-3.9 Hz "
                           "contradicts Table 1's inertia and geometry; Table 1's own primary gives √(3 k_p / m_b) / 2π "
                           f"= {math.sqrt(3 * 89e6 / lo.bogie_mass) / (2 * math.pi):.1f} Hz"),
        "wheelset vertical": (f"√((k_c + k_p) / m_w) / 2π = {math.sqrt(k_w / lo.wheelset_mass) / (2 * math.pi):.0f} Hz with "
                              f"ζ ≈ {lo.contact_damping / (2 * math.sqrt(k_w * lo.wheelset_mass)):.2f} from Table 1's rail "
                              "damping 10⁶ kg/s (line 388); the printed ζ 0.020 (−17 ± 864i) implies ≈ 10⁵ kg/s, Paper "
                              "A/F's 216 Hz twice the contact stiffness"),
    }


def _family_claim(fam: str, ours: list[tuple[float, float]], table: str, why_miss: str) -> Claim | None:
    """Our modes of ``fam`` against the reference table's, pairwise by frequency: both within tolerance."""
    printed = _printed(table, fam)
    if not printed or not ours:
        return None
    pairs = list(zip(ours, printed))
    ok_f = all(abs(fo - fp) / fp <= TOLERANCE for (fo, _), (fp, _) in pairs)
    ok_z = all(np.isnan(zp) or abs(zo - zp) / zp <= ZETA_TOLERANCE for (_, zo), (_, zp) in pairs)
    fit = FITS.get(parameter_set_name())
    fitted = (fit is not None and fam == "bogie pitch"
              and any(abs(lam - fit.target) < 1e-9 for lam in THESIS_TABLES.get(table, {}).get(fam, ())))
    def txt(modes):
        return " / ".join(dict.fromkeys(f"{f:.2f} Hz" + ("" if np.isnan(z) else f", ζ {z:.3f}") for f, z in modes))
    kind, why = REPRODUCED, ""
    if fitted and ok_f and ok_z:
        kind, why = BY_CONSTRUCTION, (f"the {parameter_set_name()!r} set's primary is fitted to this eigenvalue "
                                      "(`loco_env/tools/suspension_fit.py`)")
    elif not (ok_f and ok_z):
        miss = "frequency and damping" if not (ok_f or ok_z) else ("frequency" if not ok_f else "damping")
        kind, why = THESIS_INCONSISTENCY, f"{miss} off: {why_miss} (docs/model.md §7)"
    note = "" if not np.isnan(printed[0][1]) else " (frequencies only: the table prints no eigenvalues)"
    return Claim(f"{fam} mode (frequency and damping) against {table.split(' (')[0]}, the set's reference table",
                 f"{table.split(' (')[0]}: {txt(printed)}{note} (line {table.split('line ')[1]}", txt(ours),
                 ok_f and ok_z, why, kind, TOLERANCE_WHY)


def case_modes(out: Path, quick: bool) -> Case:
    m = modal_analysis(model_params())
    ours_by_family = m.families()
    table = REFERENCE.get(parameter_set_name(), REFERENCE["table1"])
    head = ["family", "ours (Hz, ζ)", *THESIS_TABLES, PAPER_F_TABLE1]
    rows = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    claims = []
    why_miss = _why_miss()
    for fam in TABLE_FAMILIES:
        ours = [(_hz(lam), _zeta(lam)) for lam in sorted(ours_by_family.get(fam, []), key=lambda z: z.imag)]
        cells = [" / ".join(f"{f:.2f}" + ("" if np.isnan(z) else f", {z:.3f}") for f, z in _printed(t, fam)) or "—"
                 for t in (*THESIS_TABLES, PAPER_F_TABLE1)]
        shown = " / ".join(dict.fromkeys(f"{f:.2f}, {z:.3f}" for f, z in ours))
        rows.append(f"| {fam} | {shown} | " + " | ".join(cells) + " |")
        claim = _family_claim(fam, ours, table, why_miss[fam])
        if claim is not None:
            claims.append(claim)
    stable = bool(np.all(m.eigenvalues.real < 0))
    claims.append(Claim("all vertical/pitch modes stable, one longitudinal rigid-body mode", "§4.1.1 (line 690)",
                        f"max Re λ = {m.eigenvalues.real.max():.3g} 1/s, {m.rigid_body_modes} rigid mode(s)",
                        stable and m.rigid_body_modes == 1, "K and C are symmetric and positive semi-definite by "
                        "construction (docs/model.md §2): a passive system cannot have an unstable mode", BY_CONSTRUCTION))
    text = (f"The {parameter_set_name()!r} set is compared with one table, **{table}** (`modes.REFERENCE`: the thesis' "
            "four modal tables disagree with each other for the same printed parameters, so a match with any of them "
            "would be no test); every family that table prints is a claim on frequency and damping ratio, our modes "
            "paired with the printed ones by frequency. Families are named by their largest kinetic-energy share "
            "(`physics.multibody.MODE_FAMILIES`). All tables, for reference (Hz, ζ from the printed eigenvalues); "
            "every set's eigenvalues: [parameter_sets.md](parameter_sets.md); why the tables differ: docs/model.md "
            "§7.\n\n" + "\n".join(rows) + "\n")
    return Case("4. Eigenmodes", claims, text)
