"""Shared by the validation cases: claims and their classes, rollouts at the thesis' timing, plots."""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np

from loco_env.params import THESIS_CONTROL_PERIOD, LocomotiveParams, ModelParams
from loco_env.physics.multibody import modal_analysis
from loco_env.task import TaskConfig
from loco_env.versions import FIRST, version_kwargs

_ACTIVE: list[dict] = [version_kwargs(FIRST)]  # the env arguments the cases run on (``under``)


@contextmanager
def under(env_id: str | None = None, parameter_set: str | None = None) -> Iterator[None]:
    """Run the cases on env version ``env_id`` (``loco_env.versions``), or on the default env with the
    locomotive ``parameter_set``: ``model_params`` and ``controlled`` follow it."""
    kw = version_kwargs(env_id) if env_id is not None else {}  # ValueError for an unknown id
    if parameter_set is not None:
        kw["parameter_set"] = parameter_set
    TaskConfig.from_kwargs(**kw)  # ValueError for an unknown set
    _ACTIVE.append(kw)
    try:
        yield
    finally:
        _ACTIVE.pop()


def model_params() -> ModelParams:
    """The default ``ModelParams`` of the active version (its parameter set)."""
    return TaskConfig.from_kwargs(**_ACTIVE[-1]).params


def parameter_set_name() -> str:
    """The locomotive parameter set of the active version ('table1' when it names none)."""
    return _ACTIVE[-1].get("parameter_set") or "table1"


PAPER_F_SET = "paper_f"
"""Paper F's Table 3 (seed lines 2612–2640) as a parameter set (``loco_env.parameter_sets``)."""


def is_paper_f_model() -> bool:
    """Whether the active set's locomotive is Paper F's Table 3 field for field (`table1` is: Table 3 prints Table 1's
    values), so that Paper F's results are a test of it rather than another model's result."""
    return LocomotiveParams.preset(parameter_set_name()) == LocomotiveParams.preset(PAPER_F_SET)

KMH = 1 / 3.6


EXACT_1MS = {"control_period": THESIS_CONTROL_PERIOD, "sensors": False}


WHEEL_LOAD = LocomotiveParams().weight / 12  # static wheel load, N (the same in every parameter set)


QUICK_SECONDS = 4.0  # --quick: every controller case runs 4 s (the first friction change and a little after)


# What a claim's verdict means (issues 12, 28, 42): only "reproduced" counts as agreement that could have failed.
REPRODUCED, BY_CONSTRUCTION, DERIVED, MODEL_DEFECT, THESIS_INCONSISTENCY, NOT_PRINTED, DISAGREES, OTHER_MODEL = (
    "reproduced", "holds by construction", "derived (not a separate reproduction)", "model defect",
    "thesis inconsistency", "data not printed", "disagrees (unexplained)", "another model's result")
KINDS = (REPRODUCED, BY_CONSTRUCTION, DERIVED, MODEL_DEFECT, THESIS_INCONSISTENCY, NOT_PRINTED, DISAGREES, OTHER_MODEL)
NOT_A_TEST = (BY_CONSTRUCTION, DERIVED, OTHER_MODEL)
"""Classes of claims that could not have failed as a test of the set in use: the claim holds by construction, follows
from another row, or compares the set with a result the thesis computed on a different model (issue 42)."""


@dataclass
class Claim:
    """One thesis claim; ``kind`` classifies it: a claim that agrees is ``reproduced`` unless it holds
    by construction; one that does not agree is a model defect, a thesis inconsistency or a case whose
    data the thesis does not print — each with its reason (line, equation or table) in ``why``.  A
    reproduced claim names the printed value with its seed line in ``thesis`` and its ``tolerance`` with
    why that tolerance (issue 42)."""

    claim: str
    thesis: str
    ours: str
    agrees: bool
    why: str = ""
    kind: str = ""
    tolerance: str = ""

    def __post_init__(self) -> None:
        self.agrees = bool(self.agrees)
        if not self.kind:
            self.kind = REPRODUCED if self.agrees else DISAGREES
        if self.kind not in KINDS:
            raise ValueError(f"claim {self.claim!r}: unknown class {self.kind!r}; one of {KINDS}")
        if self.kind == REPRODUCED and not self.agrees:
            raise ValueError(f"claim {self.claim!r} is marked reproduced but does not agree")
        if self.kind == REPRODUCED and not (self.tolerance and "line" in self.thesis):
            raise ValueError(f"claim {self.claim!r} is reproduced without its tolerance or the printed value's seed line")
        if self.kind != REPRODUCED and not self.why:
            raise ValueError(f"claim {self.claim!r} is classed {self.kind!r} without a reason")


# Tolerances shared by several claims, each with why it is that wide (issue 42)
TOL_FREQUENCY = ("±15 % relative: the thesis prints its frequencies to two digits (3.3, 3.7 Hz) or reads them off a "
                 "3-s time history, whose spectral peak moves by a bin of 0.33 Hz, ≈ 10 % of 3.4 Hz")


@dataclass
class Case:
    title: str
    claims: list[Claim]
    text: str


def _fig(out: Path, name: str):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt, out / name


def _rel(a: float, b: float) -> float:
    return (a - b) / b


RECORD = ("time", "speed", "creep", "tractive_force", "normal_force", "power_density", "wear_index",
          "mass_loss_rate", "mass_loss", "total_tractive_force", "condition", "body_pitch", "bogie_pitch",
          "axle_torque")


def controlled(policies: dict, scenario: str | dict, seconds: float,
               params: ModelParams | None = None) -> dict[str, dict[str, np.ndarray]]:
    """Side-by-side rollouts at thesis timing (1 ms, exact sensors) with the thesis' gains (a
    baseline named by a string is built with ``gains="thesis"``); ``scenario``: a name or reset options."""
    from baselines import has_gain_sets, make
    from baselines.rollout import side_by_side
    kw = {**EXACT_1MS, "params": model_params() if params is None else params}
    policies = {k: (lambda env, n=v: make(n, env, gains="thesis")) if isinstance(v, str) and has_gain_sets(v) else v
                for k, v in policies.items()}
    return side_by_side(policies, scenario, seconds, env_kwargs=kw, record=RECORD)


def window(h: dict[str, np.ndarray], condition: str, axle: int = 0, skip: float = 0.5) -> np.ndarray:
    """Mask of samples with ``condition`` under ``axle``, without the first ``skip`` s of each stretch
    (the transient)."""
    on = np.array([c == condition for c in h["condition"][:, axle]])
    t = h["time"]
    start = np.full(t.shape, -np.inf)
    last = -np.inf
    for i in range(t.size):
        if on[i] and (i == 0 or not on[i - 1]):
            last = t[i]
        start[i] = last
    return on & (t - start >= skip)


def _save(fig, axes, path: Path) -> None:
    """Grid and small legends on every axis, then write the figure (80 dpi) and close it."""
    import matplotlib.pyplot as plt
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


# §4.1.3 (seed line 780): the 1/6 model, m = 134 t / 6, "GT46MAC mass and traction effort data" (Fig. 37a):
# 540 kN starting effort, 4000 hp gross ≈ 3.0 MW (RD §5); start at 0.01 km/h on dry rail (Table 2 set)
GT46MAC_EFFORT, GT46MAC_POWER, START_KMH = 540e3, 3.0e6, 0.01


def gt46mac_params() -> ModelParams:
    from dataclasses import replace
    p = model_params()
    return replace(p, drive=replace(p.drive, starting_tractive_effort=GT46MAC_EFFORT, rated_power=GT46MAC_POWER))


def _mean(h, key, mask, axis=None):
    """Mean of ``h[key]`` over the masked samples (all entries, or per column with ``axis=0``); NaN if none."""
    v = h[key][mask]
    if not v.shape[0]:
        return float("nan") if axis is None else np.full(v.shape[1:], np.nan)
    return float(v.mean()) if axis is None else v.mean(axis=axis)


def _history_plot(path: Path, hist: dict, title: str, pitch: bool = False) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = 4 if pitch else 3
    fig, axes = plt.subplots(1, n, figsize=(4.6 * n, 3.8))
    for name, h in hist.items():
        axes[0].plot(h["time"], h["creep"][:, 0] * 100, label=name, lw=1)
        axes[1].plot(h["time"], h["total_tractive_force"] / 1e3, label=name, lw=1)
        axes[2].plot(h["time"], h["normal_force"][:, 0] / 1e3, label=name, lw=1)
        if pitch:
            axes[3].plot(h["time"], h["bogie_pitch"][:, 0] * 1e3, label=name, lw=1)
    axes[0].set(xlabel="time (s)", ylabel="axle-1 creep (%)", yscale="symlog")
    axes[1].set(xlabel="time (s)", ylabel="total tractive force (kN)")
    axes[2].set(xlabel="time (s)", ylabel="axle-1 normal force (kN)")
    if pitch:
        axes[3].set(xlabel="time (s)", ylabel="front bogie pitch (mrad)")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _oscillation(t: np.ndarray, y: np.ndarray, dt: float) -> tuple[float, float]:
    """(half peak-to-peak after a 0.5-s moving-mean detrend, FFT peak frequency above 1 Hz) of y(t)."""
    k = max(1, int(round(0.5 / dt)))
    if y.size <= 2 * k + 8:
        return float("nan"), float("nan")
    osc = (y - np.convolve(y, np.ones(k) / k, mode="same"))[k:-k]
    spec = np.abs(np.fft.rfft(osc * np.hanning(osc.size)))
    freq = np.fft.rfftfreq(osc.size, dt)
    band = freq > 1.0
    return 0.5 * float(osc.max() - osc.min()), float(freq[band][np.argmax(spec[band])])


def _mode_of(f: float) -> str:
    """The model's mode nearest to frequency f (Hz): family, frequency, damping ratio."""
    modes = modal_analysis(model_params())
    k = int(np.argmin(np.abs(modes.frequency_hz - f)))
    return f"{modes.family(k)} {modes.frequency_hz[k]:.1f} Hz, ζ = {modes.damping_ratio[k]:.3f}"


OIL_SWITCH_KMH, OIL_PI_THRESHOLD, OIL_CREEP_LIMIT = 20.0, 0.07, 0.10  # §4.1.3: at 20 km/h, PI above 7 %, creep < 10 %


PAPER_A = {"threshold": 0.06, "switch_s": 0.5}  # Paper A: bogie PI at 6 %, notch 8 from 10 km/h; switch time ours

