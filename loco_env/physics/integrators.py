"""The registry of the kernel's integrators (the slip stage of the split step, docs/model.md §6): one
row each, the one home of their names, codes and default substeps.  ``params.INTEGRATORS`` and
``params.DEFAULT_SUBSTEP`` are derived from it, ``layout.pack_model`` packs a row's ``code`` and the
kernel (``physics/step/__init__.py``, ``advance_row``) dispatches on the code constants below.

Pure data: it imports nothing of the package, so ``params`` imports it without a cycle (and
without numba).  Adding an integrator is one module in ``physics/step/`` (its ``advance`` over the
shared toolkit), one row here with a new code constant, and its dispatch line in ``advance_row``.
"""
from __future__ import annotations

from dataclasses import dataclass

IMPLICIT_EULER = 0
TRBDF2 = 1
BALANCED = 2

FRICTION_EVENTS = ("per_impulse", "located")
"""How the kernel places a change of rail in time (``ModelParams.friction_events``; index = what
``layout.pack_model`` packs into ``P[P_EVENTS]``):
  * 'per_impulse' (v0–v3): each impulse step reads the friction map once, at its start for a time
    trigger and at the state's position or peak speed otherwise: a switch lands up to one substep late
    (first order in h);
  * 'located' (v4): an impulse step that a time, speed or position trigger crosses is split at the
    crossing, predicted from the coordinate's rate (``physics/step/events.py``), and every piece reads
    the map at its midpoint: second order.  Needs a TR-BDF2 slip stage (``Integrator.locates_events``)."""
PER_IMPULSE, LOCATED = range(len(FRICTION_EVENTS))

_CONTROL_PERIOD = 0.01
"""= ``params.DEFAULT_CONTROL_PERIOD`` (params imports this module, so it cannot import params;
tests/test_integrators.py checks that the two agree)."""


@dataclass(frozen=True)
class Integrator:
    """One integrator of the kernel's split step."""

    name: str
    """``ModelParams.integrator`` / ``TaskConfig.integrator``."""
    code: int
    """What ``layout.pack_model`` packs into ``P[P_INTEGRATOR]``; the kernel dispatches on it."""
    default_substep: float
    """s: the largest substep that keeps the creep, axle-force and speed error within 1 % of the SciPy
    reference on every accuracy case (``python -m loco_env.tools.order``)."""
    order: int
    """Convergence order of the whole split step."""
    versions: tuple[str, ...]
    """The env ids that run it (``loco_env.versions.VERSIONS``)."""
    module: str
    """Its module under ``loco_env/physics/step/``."""
    summary: str
    located_substep: float | None = None
    """s: the default substep with ``friction_events='located'`` (None: it cannot locate events), the
    largest that keeps every error within 1 % on the accuracy cases of the versions that run it located
    (uniform and friction-switch cases; ``python -m loco_env.tools.order``)."""

    @property
    def locates_events(self) -> bool:
        """Whether it can run ``friction_events='located'`` (``FRICTION_EVENTS``)."""
        return self.located_substep is not None

    def default_for(self, events: str) -> float:
        """The default substep with friction-event mode ``events``, s."""
        return self.located_substep if events == "located" and self.located_substep else self.default_substep


REGISTRY: tuple[Integrator, ...] = (
    Integrator("implicit_euler", IMPLICIT_EULER, 0.5e-3, 1, ("LocoTraction-v0", "LocoTraction-v1"), "implicit_euler",
               "Strang split Φ(h/2)·[B(h)·Φ(h)]^(n−1)·B(h)·Φ(h/2) with an implicit-Euler slip stage: first order"),
    Integrator("trbdf2", TRBDF2, 1e-3, 2, ("LocoTraction-v2",), "trbdf2",
               "B(h/2)·[Φ(h)·B(h)]^(n−1)·Φ(h)·B(h/2) with a TR-BDF2 slip stage (γ = 2 − √2): second order, "
               "L-stable", 1e-3),
    Integrator("trbdf2_balanced", BALANCED, _CONTROL_PERIOD / 3, 2, ("LocoTraction-v3", "LocoTraction-v4"), "balanced",
               "the TR-BDF2 step in a balanced split: the flow carries the wheel spins with their bogie and the "
               "slip stage takes the flow's acceleration of the bogie as a known forcing", _CONTROL_PERIOD / 2),
)


def integrator(name: str) -> Integrator:
    """The registry row of ``name`` (``ValueError`` naming the valid ones otherwise)."""
    for row in REGISTRY:
        if row.name == name:
            return row
    raise ValueError(f"unknown integrator {name!r}: must be one of {[row.name for row in REGISTRY]}")


def check_friction_events(name: str, mode: str) -> None:
    """``ValueError`` for an unknown integrator ``name`` or friction-event ``mode`` (naming the valid ones),
    or for 'located' on an integrator that cannot locate events."""
    row = integrator(name)
    if mode not in FRICTION_EVENTS:
        raise ValueError(f"friction_events must be one of {FRICTION_EVENTS}, got {mode!r}")
    if mode == "located" and not row.locates_events:
        raise ValueError(f"friction_events='located' needs an integrator that locates events "
                         f"({[r.name for r in REGISTRY if r.locates_events]}), got {name!r}; with {name!r} pass "
                         "friction_events='per_impulse'")
