"""The locomotive's named parameter sets (``LocomotiveParams.preset``, the env's ``parameter_set=``):
pure data, ``LocomotiveParams`` field overrides on top of thesis Table 1 with their sources
(re-exported by ``loco_env.params``; the eigenvalue table of each set: docs/parameter_sets.md).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ParameterSet:
    """A named reading of the locomotive's suspension and geometry: ``LocomotiveParams`` field
    overrides on top of Table 1, with where each value comes from."""

    name: str
    overrides: dict[str, float]
    source: str


PARAMETER_SETS: dict[str, ParameterSet] = {s.name: s for s in (
    ParameterSet("table1", {}, "Thesis Table 1 read literally (seed lines 379, 386): primary 89 MN/m and 10 kN·s/m "
                 "per axle; bogie pitch 14.1 Hz at ζ = 0.005. LocoTraction-v0."),
    # The fitted values below are rounded to 4 digits from `python -m loco_env.tools.suspension_fit`,
    # which fits them to the printed eigenvalue named (tests/test_parameter_sets.py re-runs the fit).
    ParameterSet("modal", {"primary_damping": 1.141e5},
                 "Table 1's 89 MN/m kept, primary damping fitted to Paper A Table 1's bogie-pitch decay rate "
                 "(λ = −4.9 ± 75.7i, seed line 1332): 14.1 Hz, ζ = 0.055."),
    ParameterSet("realistic", {"primary_stiffness": 4.778e6, "primary_damping": 3.737e4},
                 "Primary stiffness and damping fitted to Papers C/D's bogie-pitch eigenvalue (λ = −1.7 ± 20.8i, "
                 "seed lines 1630, 2013): 3.31 Hz, ζ = 0.081; 40 mm static deflection. LocoTraction-v1."),
    ParameterSet("htc_truck", {"axle_spacing": 2.070, "primary_stiffness": 1.882e6, "primary_damping": 1.470e4},
                 "Published truck geometry — EMD's HT-C six-axle truck, 13 ft 7 in (4.14 m) between end axles "
                 "(SD40-2 / SD40T-2 data sheets) — with primary stiffness and damping refitted to Papers C/D's "
                 "bogie-pitch eigenvalue (λ = −1.7 ± 20.8i); 102 mm static deflection."),
    # Paper F's Table 3 as printed (seed lines 2612-2640), each field the model has (issue 42): it equals `table1`
    ParameterSet("paper_f", {"total_mass": 134e3, "bogie_mass": 12121.0, "primary_stiffness": 89e6,
                             "secondary_vertical_stiffness": 5.2e6, "secondary_longitudinal_stiffness": 5.188e6,
                             "contact_stiffness": 2.4e9, "primary_damping": 1e4, "secondary_vertical_damping": 2e4,
                             "contact_damping": 1e6, "bogie_centre_distance": 13.7, "axle_spacing": 1.3,
                             "body_pivot_drop": 0.3605, "bogie_rail_drop": 0.127, "wheel_radius": 0.508},
                 "Paper F Table 3 (seed lines 2612–2640) as printed: every value is Table 1's, so the set equals `table1` "
                 "field for field; it omits the wheelset mass and the pitch inertias (Table 1's kept); not taken: the 5 µs "
                 "time step (numerics, not the locomotive), the damper stiffnesses, lateral shear, body and bogie heights."),
)}
"""Named locomotive parameter sets (``LocomotiveParams.preset``, the env's ``parameter_set=``); the
eigenvalue table of each against the thesis' modal tables: docs/parameter_sets.md."""


def parameter_set(name: str) -> ParameterSet:
    """``PARAMETER_SETS[name]``, or ``ValueError`` listing the valid names."""
    try:
        return PARAMETER_SETS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown parameter set {name!r}; valid: {sorted(PARAMETER_SETS)}") from None
