"""Validation case 4. Eigenmodes."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from loco_env.physics.multibody import modal_analysis
from loco_env.tools.suspension_fit import FITS, TABLE_FAMILIES, THESIS_TABLES
from .common import (BY_CONSTRUCTION, DISAGREES, REPRODUCED, THESIS_INCONSISTENCY, Case, Claim, model_params,
                     parameter_set_name)

TOLERANCE = 0.15  # relative, on the damped frequency


def _hz(lam: complex) -> float:
    return lam.imag / (2 * math.pi)


def case_modes(out: Path, quick: bool) -> Case:
    m = modal_analysis(model_params())
    ours_by_family = m.families()
    fit = FITS.get(parameter_set_name())
    head = ["family", "ours (Hz)", *THESIS_TABLES]
    rows = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    claims = []
    for fam in TABLE_FAMILIES:
        ours = sorted(_hz(lam) for lam in ours_by_family.get(fam, []))
        printed = {t: [_hz(lam) for lam in table.get(fam, ())] for t, table in THESIS_TABLES.items()}
        txt = "/".join(sorted({f"{f:.2f}" for f in ours})) or "—"
        rows.append(f"| {fam} | {txt} | " + " | ".join("/".join(f"{f:.2f}" for f in v) or "—" for v in printed.values()) + " |")
        matched = [t for t, v in printed.items() if ours and any(abs(ours[0] - f) / f <= TOLERANCE for f in v)]
        fitted = {t for t in matched if fit is not None and fam == "bogie pitch"
                  and any(abs(lam - fit.target) < 1e-9 for lam in THESIS_TABLES[t].get(fam, ()))}
        values = [f for v in printed.values() for f in v]
        spread = max(values) / min(values) if values else float("nan")
        th = " / ".join(f"{t.split(' (')[0]}: " + ("/".join(f"{f:.2f}" for f in v) or "—") for t, v in printed.items())
        if matched and set(matched) - fitted:
            kind, why = REPRODUCED, ""
        elif matched:
            kind, why = BY_CONSTRUCTION, (f"the {parameter_set_name()!r} set's primary suspension is fitted to this "
                                          f"eigenvalue ({', '.join(sorted(fitted))}; `loco_env/tools/suspension_fit.py`)")
        elif spread > 1 + 2 * TOLERANCE:
            kind, why = THESIS_INCONSISTENCY, (f"the thesis' tables disagree with each other by × {spread:.1f} on this "
                                               f"family for the 'same' model, and ours ({txt} Hz) matches none of them "
                                               "within 15 % (docs/model.md §7, docs/parameter_sets.md)")
        else:
            kind, why = DISAGREES, (f"the thesis' tables agree within × {spread:.2f} and ours ({txt} Hz) is outside "
                                    "15 % of all of them")
        claims.append(Claim(f"{fam} mode frequency", f"{th} Hz", f"{txt} Hz" + (f" (matches {', '.join(t.split(' (')[0] for t in matched)})"
                                                                             if matched else ""),
                            bool(matched), why, kind))
    stable = bool(np.all(m.eigenvalues.real < 0))
    claims.append(Claim("all vertical/pitch modes stable, one longitudinal rigid-body mode", "§4.1.1",
                        f"max Re λ = {m.eigenvalues.real.max():.3g} 1/s, {m.rigid_body_modes} rigid mode(s)",
                        stable and m.rigid_body_modes == 1, "K and C are symmetric and positive semi-definite by "
                        "construction (docs/model.md §2): a passive system cannot have an unstable mode", BY_CONSTRUCTION))
    text = ("Damped frequencies; a family's modes are named by their largest kinetic-energy share "
            "(`physics.multibody.MODE_FAMILIES`); a claim agrees when our lowest mode of the family lies within 15 % of "
            "a printed one, and names the table it matches. Eigenvalues of every parameter set: "
            "[parameter_sets.md](parameter_sets.md); why the tables differ: docs/model.md §7.\n\n" + "\n".join(rows) + "\n")
    return Case("4. Eigenmodes", claims, text)
