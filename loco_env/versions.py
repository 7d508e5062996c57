"""The published env versions: each id with the ``TaskConfig`` arguments it fixes (one home).

A published version never changes behaviour; a change of dynamics, reward, observations or defaults
is a new id here (and a Version History entry in ``loco_env.env.LocoTractionEnv``).  ``config.resolve``
turns an id (and keyword overrides) into the full config.
"""
from __future__ import annotations

from types import MappingProxyType
from typing import Any, Mapping


def _version(env_id: str, **kwargs: Any) -> tuple[str, Mapping[str, Any]]:
    """(id, its arguments): each version's arguments name the version, so ``**VERSIONS[id]`` on an
    env class gives that version, not the class default (the newest)."""
    return env_id, MappingProxyType({"version": env_id, **kwargs})


VERSIONS: Mapping[str, Mapping[str, Any]] = MappingProxyType(dict([
    # v0: thesis Table 1 read literally (primary 89 MN/m, 10 kN·s/m per axle).
    _version("LocoTraction-v0"),
    # v1: the primary suspension fitted to Papers C/D's bogie-pitch eigenvalue (params.PARAMETER_SETS).
    _version("LocoTraction-v1", parameter_set="realistic"),
    # v2: v1 with the second-order split step (TR-BDF2 slip stage, its default substep; issue 31).
    _version("LocoTraction-v2", parameter_set="realistic", integrator="trbdf2"),
    # v3: v1 with the balanced second-order split (the flow leaves the slips to the TR-BDF2 stage; 10/3 ms).
    _version("LocoTraction-v3", parameter_set="realistic", integrator="trbdf2_balanced"),
    # v4: v3 with friction changes located in time (5 ms default substep) and the monotone oil (issues 39, 42).
    _version("LocoTraction-v4", parameter_set="realistic", integrator="trbdf2_balanced", friction_events="located",
             condition_set="monotone_oil"),
]))
"""Registered id → the env keyword arguments that make it (on top of ``config.DEFAULTS``)."""

LATEST = list(VERSIONS)[-1]
"""The newest registered version: what an env class built directly (no id) is."""
NEWEST = LATEST
"""= ``LATEST`` (the name the performance harness used)."""
BENCHMARK_ENV_ID = "LocoTraction-v4"
"""The version the README, the benchmark (suite v2), its frozen reference, the tuned baselines and the figures
use (issue 39; suite v1 stays on LocoTraction-v1).  A shipped agent records the version it was trained on."""
UNNAMED_RUN_ENV_ID = "LocoTraction-v1"
"""The version of a training run whose config names none (runs recorded before configs named their version)."""
FIRST = "LocoTraction-v0"
"""The first published version (the goldens in tests/golden/ are recorded on it)."""


def version_kwargs(env_id: str) -> dict[str, Any]:
    """The keyword arguments of ``env_id`` (``ValueError`` naming the registered ids otherwise)."""
    try:
        return dict(VERSIONS[env_id])
    except (KeyError, TypeError):
        raise ValueError(f"unknown env version {env_id!r}; registered: {sorted(VERSIONS)}") from None


def add_env_id_argument(parser, default: str = BENCHMARK_ENV_ID) -> None:
    """``--env-id`` (default the benchmark's version, one of ``VERSIONS``) on an ``argparse`` parser: the
    scripts that run the env (benchmark, recording, baselines report) take it the same way."""
    parser.add_argument("--env-id", default=default, choices=sorted(VERSIONS),
                        help=f"env version whose arguments the run uses (default {default}; loco_env/versions.py)")
