"""The published env versions: each id with the ``TaskConfig`` arguments it fixes (one home).

A published version never changes behaviour; a change of dynamics, reward, observations or defaults
is a new id here (and a Version History entry in ``loco_env.env.LocoTractionEnv``).
"""
from __future__ import annotations

from types import MappingProxyType
from typing import Any, Mapping

VERSIONS: Mapping[str, Mapping[str, Any]] = MappingProxyType({
    # v0: thesis Table 1 read literally (primary 89 MN/m, 10 kN·s/m per axle).
    "LocoTraction-v0": MappingProxyType({}),
    # v1: the primary suspension fitted to Papers C/D's bogie-pitch eigenvalue (params.PARAMETER_SETS).
    "LocoTraction-v1": MappingProxyType({"parameter_set": "realistic"}),
    # v2: v1 with the second-order split step (TR-BDF2 slip stage, its default substep; issue 31).
    "LocoTraction-v2": MappingProxyType({"parameter_set": "realistic", "integrator": "trbdf2"}),
    # v3: v1 with the balanced second-order split (the flow leaves the slips to the TR-BDF2 stage; 10/3 ms).
    "LocoTraction-v3": MappingProxyType({"parameter_set": "realistic", "integrator": "trbdf2_balanced"}),
})
"""Registered id → the env keyword arguments that make it (on top of ``task.DEFAULTS``)."""

LATEST = "LocoTraction-v1"
"""The version the README, the benchmark, the shipped agents and the figures use."""
NEWEST = list(VERSIONS)[-1]
"""The last registered version (the performance harness's scaling and second training rows)."""
FIRST = "LocoTraction-v0"
"""The first published version (the goldens in tests/golden/ are recorded on it)."""


def version_kwargs(env_id: str) -> dict[str, Any]:
    """The keyword arguments of ``env_id`` (``ValueError`` naming the registered ids otherwise)."""
    try:
        return dict(VERSIONS[env_id])
    except KeyError:
        raise ValueError(f"unknown env version {env_id!r}; registered: {sorted(VERSIONS)}") from None


def add_env_id_argument(parser) -> None:
    """``--env-id`` (default ``LATEST``, one of ``VERSIONS``) on an ``argparse`` parser: the scripts that
    run the env (benchmark, recording, baselines report) take it the same way."""
    parser.add_argument("--env-id", default=LATEST, choices=sorted(VERSIONS),
                        help=f"env version whose arguments the run uses (default {LATEST}; loco_env/versions.py)")
