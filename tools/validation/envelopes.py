"""Validation case 2. Notch traction and dynamic-braking envelopes."""
from __future__ import annotations

from pathlib import Path

import numpy as np


from loco_env.physics.drive import tractive_envelope_numpy
from .common import BY_CONSTRUCTION, KMH, Case, Claim, model_params


def case_envelopes(out: Path, quick: bool) -> Case:
    from loco_env.tools.figures import envelope_figure
    d = model_params().drive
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
