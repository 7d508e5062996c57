"""The env's configuration: ``TaskConfig`` (every argument, with its default) and ``resolve``, the one
function that turns an env id or keyword arguments into the full config — version, parameter set,
integrator, substep and control period.  The envs, the scripts and the tools read the control period
and the substep from it (``resolve(env_id, **kwargs).control_period``), never re-derive them.

    cfg = resolve("LocoTraction-v1", control_period=0.005)
    cfg.version, cfg.parameter_set, cfg.integrator, cfg.params.substep, cfg.control_period

Without an env id the newest registered version is resolved (``versions.LATEST``): an env class
built directly (``LocoTractionEnv()``, ``LocoTractionVectorEnv(n)``, ``SB3VecEnv(n)``) is that
version, and its ``config.version`` says so.  ``TaskConfig()`` itself holds the base defaults that
every version's arguments apply on top of (``versions.VERSIONS``; = v0).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

from .params import DEFAULT_CONTROL_PERIOD, DRIVE_KINDS, LocomotiveParams, ModelParams
from .physics.integrators import integrator as integrator_row
from .reward import DEFAULT_WEAR_WEIGHT
from .scenarios import check_scenario_name
from .sensors import SensorParams
from .versions import LATEST, version_kwargs

DIVIDES = 1e-9  # relative slack of "the substep divides the control period"


def _divides(step: float, span: float) -> bool:
    n = span / step
    return abs(n - round(n)) <= DIVIDES and round(n) >= 1


def substep_for(control_period: float, default_substep: float, quantum: float | None = None) -> float:
    """The integrator's default substep where it divides ``control_period`` (bit for bit the published
    one), else the largest substep below it that does, control_period / n; with ``quantum`` (s, the
    switching DTC's sample) also a multiple of it.  ``ValueError`` when no substep can be."""
    if _divides(default_substep, control_period) and (quantum is None or _divides(quantum, default_substep)):
        return default_substep
    n = math.ceil(control_period / default_substep * (1 - DIVIDES))
    while quantum is None or control_period / n >= quantum * (1 - DIVIDES):
        h = control_period / n
        if quantum is None or _divides(quantum, h):
            return h
        n += 1
    raise ValueError(f"control_period={control_period!r} s: no substep ≤ {default_substep!r} s divides it and is a "
                     f"multiple of {quantum!r} s (the switching sample); choose a multiple of {quantum!r} s")


@dataclass(frozen=True)
class TaskConfig:
    """Arguments shared by the single and the vector env: the one list of their defaults."""

    params: ModelParams = field(default_factory=ModelParams)
    control_period: float = DEFAULT_CONTROL_PERIOD
    """Control period, s (a multiple of ``params.substep``; with the integrator's default substep
    any period works: ``substep_for`` picks the substep)."""
    wear_weight: float = DEFAULT_WEAR_WEIGHT
    reward_mode: str = "scalar"
    scenario: str = "random"
    sensors: SensorParams = field(default_factory=SensorParams)
    privileged: bool = False
    power_density_estimate: bool = True
    episode_duration: float = 20.0
    """Episode length, s, over which random patches are placed; at the default period it is also
    the registered TimeLimit (``DEFAULTS.episode_steps`` = 2000 periods)."""
    drive: str | None = None
    """Traction drive model (``params.DRIVE_KINDS``); sets ``params.drive.kind`` (None: keep it).
    After construction it reads the drive in use."""
    parameter_set: str | None = None
    """Locomotive parameter set (``params.PARAMETER_SETS``: 'table1', 'modal', 'realistic', ...); sets
    ``params.loco`` (None: keep it).  ``LocoTraction-v1`` registers 'realistic'.  With a ``params``
    whose locomotive is neither Table 1's nor the named set's, pass ``parameter_set=None``."""
    integrator: str | None = None
    """Slip stage of the kernel's split step (``physics/integrators.py``); sets ``params.integrator``
    and, where ``params.substep`` is the old integrator's default, the new one's default substep (None:
    keep both).  After construction it reads the integrator in use.  ``LocoTraction-v2`` registers 'trbdf2'."""
    friction_events: str | None = None
    """Where in time a change of rail acts (``physics.integrators.FRICTION_EVENTS``: 'per_impulse' or
    'located'); sets ``params.friction_events`` (None: keep it).  After construction it reads the mode in use."""
    condition_set: str | None = None
    """What the named rail conditions mean (``params.CONDITION_SETS``: 'thesis' or 'monotone_oil'); sets
    ``params.condition_set`` (None: keep it).  After construction it reads the set in use."""
    substep: float | None = None
    """Kernel substep, s (None: ``params.substep``, where that is the integrator's default adapted to
    the control period by ``substep_for``).  After construction it reads the substep in use."""
    version: str | None = None
    """The registered env id whose arguments this config was resolved from: a label that ``resolve``
    sets after applying that version's arguments (``TaskConfig(version=...)`` alone applies nothing)."""

    def __post_init__(self) -> None:
        p = self.params
        if self.version is not None:
            version_kwargs(self.version)  # ValueError naming the registered ids
        if self.integrator is not None or self.friction_events is not None:
            # a substep at the old default moves to the new one (``Integrator.default_for``)
            was_default = p.substep == integrator_row(p.integrator).default_for(p.friction_events)
            name = integrator_row(self.integrator or p.integrator).name  # ValueError naming the valid ones
            events = self.friction_events or p.friction_events
            p = replace(p, integrator=name, friction_events=events,  # ModelParams checks the pair
                        substep=integrator_row(name).default_for(events) if was_default else p.substep)
        if self.condition_set is not None:
            p = replace(p, condition_set=self.condition_set)  # ModelParams checks the name
        if self.parameter_set is not None:
            loco = LocomotiveParams.preset(self.parameter_set)  # ValueError for an unknown name
            if p.loco not in (LocomotiveParams(), loco):
                raise ValueError(f"parameter_set={self.parameter_set!r} would replace the locomotive of the given "
                                 "params; pass parameter_set=None to keep params.loco as given")
            p = replace(p, loco=loco)
        if self.drive is not None:
            if self.drive not in DRIVE_KINDS:
                raise ValueError(f"drive={self.drive!r} is not a drive; choose one of {DRIVE_KINDS}")
            p = p.with_drive(self.drive)
        if self.substep is not None:
            p = replace(p, substep=float(self.substep))  # ModelParams checks its range
        elif p.substep == integrator_row(p.integrator).default_for(p.friction_events) and _positive(self.control_period):
            quantum = p.drive.induction.switching_sample if p.drive.kind == "induction_dtc" else None
            p = replace(p, substep=substep_for(self.control_period, p.substep, quantum))
        object.__setattr__(self, "params", p)
        object.__setattr__(self, "integrator", p.integrator)  # what runs (one home: params)
        object.__setattr__(self, "drive", p.drive.kind)
        object.__setattr__(self, "friction_events", p.friction_events)
        object.__setattr__(self, "condition_set", p.condition_set)
        object.__setattr__(self, "substep", p.substep)
        self._check_scalars()

    def _check_scalars(self) -> None:
        if not (math.isfinite(self.wear_weight) and self.wear_weight >= 0):
            raise ValueError(f"wear_weight must be finite and >= 0, got {self.wear_weight!r}")
        if not (math.isfinite(self.episode_duration) and self.episode_duration > 0):
            raise ValueError(f"episode_duration must be finite and > 0 s, got {self.episode_duration!r}")
        if self.reward_mode not in ("scalar", "vector"):
            raise ValueError(f"reward_mode must be 'scalar' or 'vector', got {self.reward_mode!r}")
        check_scenario_name(self.scenario)
        if not _positive(self.control_period):
            raise ValueError(f"control_period must be > 0 s, got {self.control_period!r}")

    @classmethod
    def from_kwargs(cls, **kwargs) -> "TaskConfig":
        """From env keyword arguments (``None`` means the default; ``sensors`` as ``SensorParams.coerce``).
        The base defaults only: ``resolve`` applies a version's arguments first."""
        names = {f.name for f in fields(cls)}
        unknown = set(kwargs) - names
        if unknown:
            raise TypeError(f"unknown LocoTraction argument(s) {sorted(unknown)}; valid: {sorted(names)}")
        kw = {k: v for k, v in kwargs.items() if v is not None or k == "sensors"}
        if "sensors" in kw:
            kw["sensors"] = SensorParams.coerce(kw["sensors"])
        for k in ("control_period", "wear_weight", "episode_duration", "substep"):
            if k in kw:
                kw[k] = float(kw[k])
        for k in ("privileged", "power_density_estimate"):
            if k in kw:
                kw[k] = bool(kw[k])
        return cls(**kw)

    @property
    def episode_steps(self) -> int:
        """Control periods in one episode (the default TimeLimit)."""
        return int(round(self.episode_duration / self.control_period))


def _positive(x: Any) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x) and x > 0


def resolve(env_id: str | None = None, /, **kwargs: Any) -> TaskConfig:
    """The full config of ``env_id`` (a registered id; None: the ``version`` keyword, else the newest,
    ``versions.LATEST``) with the keyword arguments on top — what ``gymnasium.make(env_id, **kwargs)``
    and the env classes build.  ``ValueError`` for an unknown id, ``TypeError`` for an unknown argument."""
    named = kwargs.pop("version", None)
    if env_id is not None and named is not None and named != env_id:
        raise ValueError(f"resolve({env_id!r}) got version={named!r}: name one version")
    version = env_id or named or LATEST
    return TaskConfig.from_kwargs(**{**version_kwargs(version), **kwargs})


DEFAULTS = TaskConfig()
"""The base defaults (every version's arguments apply on top of them; = v0's config)."""
