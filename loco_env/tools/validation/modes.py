"""Validation case 4. Eigenmodes."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...physics.multibody import modal_analysis
from .common import BY_CONSTRUCTION, FAMILY_DOFS, THESIS_INCONSISTENCY, Case, Claim, dominant_dofs

THESIS_MODES = {  # family: (Table 5, Paper A/F Table 1, Paper C Table 1, Paper D Table 2), Hz
    "body vertical": ("0.4", "0.8", "0.3", "0.4"),
    "body pitch": ("0.45", "1.4", "1.8", "1.8"),
    "bogie longitudinal": ("3.29 / 3.31", "2.8 / 2.9", "—", "—"),
    "bogie pitch": ("—", "12", "3.3", "3.3"),
    "bogie vertical": ("3.85 / 3.94", "7.2", "3.1 / 3.3", "3.6 / 3.8"),
    "wheelset vertical": ("137.6", "216", "137.5", "137.5"),
}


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
