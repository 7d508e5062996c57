"""Friction conditions along the track, or changes triggered for all axles at once.

A ``FrictionMap`` is a sequence of segments: segment i holds condition c_i
from p_i up to p_{i+1}.  What p is depends on the map's ``trigger``:

* ``"position"`` (default): track position, m (the leading axle at reset = 0).  Every
  axle reads the map at its own position, so a patch is met axle by axle (thesis §4.3.2).
* ``"time"``: time since reset, s; every axle changes at once.
* ``"speed"``: car-body speed, m/s; every axle changes at once, the first time the body
  reaches p_i (a latch on the peak speed since reset), as the thesis' §4.2 and Papers B, C
  and F switch conditions ("triggered by speed", e.g. dry → wet at 11 km/h, → dry at 12.5).

Within ``transition_length`` (in p's unit) centred on each boundary the creep force is
blended linearly between the two conditions (a mixed contact patch).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Iterable, NamedTuple, Sequence

import numpy as np

from .params import CONDITION_SETS, CONDITIONS, ContactCondition, ContactParams, WearParams
from .physics.contact import polach_force_numpy

# Columns of the packed parameter table.
K_A, K_S, MU0, A_P, B_P, WEAR_SCALE = range(6)
TRIGGERS = ("position", "time", "speed")  # index = the kernel's trigger code (layout.Track.trigger)
TRIGGER_UNITS = {"position": "m", "time": "s", "speed": "m/s"}


def _as_condition(c: str | ContactCondition) -> ContactCondition:
    if isinstance(c, ContactCondition):
        return c
    if not isinstance(c, str):
        raise ValueError(f"a friction condition must be a name or ContactCondition, got {c!r}")
    return ContactCondition.preset(c)


class RailUnderAxle(NamedTuple):
    """The true rail under one axle as the simulator holds it: the force is
    (1 − ``weight``) F(``leaving``) + ``weight`` F(``entering``) (a mixed patch within a transition;
    outside one both are the same condition and ``weight`` is 0)."""

    leaving: ContactCondition
    entering: ContactCondition
    weight: float

    @property
    def blended(self) -> bool:
        """Whether two different conditions share the patch."""
        return 0.0 < self.weight < 1.0 and self.leaving != self.entering

    @property
    def condition(self) -> ContactCondition:
        """The one condition under the axle (outside a blend; the nearer one inside)."""
        return self.entering if self.weight >= 0.5 else self.leaving


def wheel_force_numpy(s, V, Q, rail: "ContactCondition | RailUnderAxle", contact: ContactParams | None = None):
    """Creep force of one wheel, N (``physics.contact.polach_force_numpy``) on a condition or on the
    blend ``rail`` (the kernel's linear blend of the two forces at the same creep and load)."""
    if isinstance(rail, ContactCondition):
        return polach_force_numpy(s, V, Q, rail, contact)
    if not rail.blended:
        return polach_force_numpy(s, V, Q, rail.condition, contact)
    return ((1.0 - rail.weight) * polach_force_numpy(s, V, Q, rail.leaving, contact)
            + rail.weight * polach_force_numpy(s, V, Q, rail.entering, contact))


@dataclass(frozen=True)
class FrictionMap:
    """Piecewise contact conditions over track position (m), time (s) or peak body speed (m/s)."""

    positions: tuple[float, ...]
    conditions: tuple[ContactCondition, ...]
    transition_length: float = 0.0
    trigger: str = "position"

    def __post_init__(self) -> None:
        if self.trigger not in TRIGGERS:
            raise ValueError(f"unknown friction trigger {self.trigger!r}; valid: {list(TRIGGERS)}")
        if len(self.positions) != len(self.conditions) or not self.positions:
            raise ValueError("FrictionMap needs one start position per condition (at least one)")
        for i, p in enumerate(self.positions):
            if not (math.isfinite(p) or (i == 0 and p == -math.inf)):
                raise ValueError(f"FrictionMap position must be finite, got {p!r}")
        if any(b <= a for a, b in zip(self.positions, self.positions[1:])):
            raise ValueError(f"FrictionMap positions must increase strictly, got {self.positions}")
        if not (math.isfinite(self.transition_length) and self.transition_length >= 0):
            raise ValueError(f"transition_length must be finite and >= 0, got {self.transition_length!r}")
        gaps = np.diff(self.positions[1:])
        if gaps.size and self.transition_length > gaps.min():
            raise ValueError(f"transition_length={self.transition_length} exceeds the shortest segment "
                             f"({gaps.min():.3f} {TRIGGER_UNITS[self.trigger]})")

    @classmethod
    def uniform(cls, condition: str | ContactCondition = "dry") -> "FrictionMap":
        return cls((-math.inf,), (_as_condition(condition),))

    @classmethod
    def from_list(cls, items: Iterable[tuple[float, str | ContactCondition]], *,
                  before: str | ContactCondition = "dry", transition_length: float = 0.0,
                  trigger: str = "position") -> "FrictionMap":
        """From ``[(start, condition), ...]`` (start in the trigger's unit: m, s or m/s);
        ``before`` holds ahead of the first start."""
        items = list(items)
        for it in items:
            if not (isinstance(it, (tuple, list)) and len(it) == 2):
                raise ValueError(f"friction entries must be (position_m, condition) pairs, got {it!r}")
        pos = [-math.inf] + [float(p) for p, _ in items]
        cond = [_as_condition(before)] + [_as_condition(c) for _, c in items]
        return cls(tuple(pos), tuple(cond), float(transition_length), trigger)

    @property
    def trigger_code(self) -> int:
        """The kernel's code of ``trigger`` (0 position, 1 time, 2 speed)."""
        return TRIGGERS.index(self.trigger)

    def condition_at(self, position: float) -> ContactCondition:
        """The condition holding at ``position`` (the trigger's coordinate), ignoring the transition blend."""
        i = int(np.searchsorted(np.asarray(self.positions), position, side="right")) - 1
        return self.conditions[max(i, 0)]

    def in_condition_set(self, name: str) -> "FrictionMap":
        """This map with each preset of ``params.CONDITIONS`` replaced by condition set ``name``'s
        condition of the same id (``params.CONDITION_SETS``); custom conditions stay (self if none changes)."""
        try:
            table = CONDITION_SETS[name]
        except (KeyError, TypeError):
            raise ValueError(f"unknown condition set {name!r}; valid: {sorted(CONDITION_SETS)}") from None
        conds = tuple(table.get(c.name, c) if CONDITIONS.get(c.name) == c else c for c in self.conditions)
        return self if conds == self.conditions else replace(self, conditions=conds)

    def packed(self, wear: WearParams) -> tuple[np.ndarray, np.ndarray]:
        """(positions (K,), parameter table (K, 6)) for the kernel; −inf becomes −1e30."""
        pos = np.array([max(p, -1e30) for p in self.positions], dtype=np.float64)
        table = np.empty((len(self.conditions), 6))
        for i, c in enumerate(self.conditions):
            table[i, :5] = c.as_tuple()
            table[i, WEAR_SCALE] = c.wear_scale(wear)
        return pos, table

    def names(self) -> Sequence[str]:
        return [c.name for c in self.conditions]
