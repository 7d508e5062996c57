"""What both benchmark suites share (``agents.benchmark``: suite v0 and the command line;
``agents.family_benchmark``: suite v1): the per-episode metrics, building a policy from its spec,
one scenario's policies × episodes side by side, the summary rows, the grinding columns, the CSV
files and the job's own throughput (printed and ``timing.json``, never in the tables).  It sits below
both, so neither imports the other's building blocks back.
"""
from __future__ import annotations

import csv
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from loco_env.params import WearParams
from loco_env.physics.wear import grinding_interval_ratio, regrinding_cost_ratio
from loco_env.reward import cost_term
from loco_env.rollout import control_period_of, rollout, steps_for
from loco_env.suite import RANDOM

SLIP_CREEP = 0.15            # creep above which an axle slips (slip events)
STALL_SPEED = 0.01           # m/s: a train whose speed falls to this (stopped or rolling back) has stalled
PD_THRESHOLD = WearParams().type3_power_density  # W/mm², Type II/III boundary (thesis §3.4)
SPIN_SPEED = 0.5 / 3.6       # m/s: below it the train is at a standstill for the wheel-spin figure
SPEED_GAIN = 2.0 / 3.6       # m/s: "time to a speed" is the time to gain this over the initial speed
MIN_DISTANCE = 1.0           # m: the distance the per-metre figures divide by at least (a stalled train)
MIN_WORK = 1e-3              # MJ: the tractive work wear per MJ divides by at least

# metric name -> (column header, format)
METRICS: dict[str, tuple[str, str]] = {
    "mean_force_kN": ("mean force (kN)", ".1f"),
    "work_MJ": ("∫F dx (MJ)", ".2f"),
    "utilisation": ("force / oracle", ".3f"),
    "mass_loss_g": ("mass loss (g)", ".3f"),
    "mean_pd": ("mean P/A (W/mm²)", ".1f"),
    "peak_pd": ("peak P/A (W/mm²)", ".0f"),
    "time_above_s": (f"time P/A>{PD_THRESHOLD:g} (s)", ".2f"),
    "peak_creep": ("peak creep", ".3f"),
    "slip_events": ("slips (creep>15 %)", ".1f"),
    "slip_time_s": ("time creep>15 % (s)", ".2f"),
    "stalled": ("stalls", ".2f"),
    "torque_rate_rms": ("torque rate RMS (kN·m/s)", ".1f"),
    "mean_reward": ("mean reward", ".4f"),
}
# the figures a traction engineer reads (suite v2's family tables; episodes.csv holds both sets)
ENGINEER_METRICS: dict[str, tuple[str, str]] = {
    "distance_m": ("distance (m)", ".1f"),
    "time_to_speed_s": (f"time to +{SPEED_GAIN * 3.6:g} km/h (s)", ".1f"),
    "friction_energy_kJ_per_m": ("frictional energy (kJ/m)", ".2f"),
    "wear_per_MJ": ("mass loss / work (g/MJ)", ".4f"),
    "spin_time_s": (f"spin at standstill (s, creep>15 %, v<{SPIN_SPEED * 3.6:g} km/h)", ".2f"),
}
HISTORY = ("time", "speed", "creep1", "force1", "pd1", "total_force")


@dataclass
class SuiteResult:
    """Per-episode metrics (one dict per policy, scenario, episode), the first episode's histories
    per scenario and policy, the wall time and, per policy, where the time went (``run_scenario``'s
    ``timing``)."""

    episodes: list[dict[str, Any]] = field(default_factory=list)
    histories: dict[str, dict[str, dict[str, np.ndarray]]] = field(default_factory=dict)
    wall_s: float = 0.0
    timing: dict[str, dict[str, float]] = field(default_factory=dict)


def parse_baseline_spec(spec: str) -> tuple[str, dict[str, float]] | None:
    """``NAME`` or ``NAME:KEY=VALUE,KEY=VALUE`` (numeric parameters of ``baselines.make``) →
    (name, parameters); ``None`` when NAME is not a baseline (an agent).  ``ValueError`` names a
    malformed or non-numeric parameter."""
    import baselines
    name, _, rest = spec.partition(":")
    if name not in baselines.NAMES and name not in baselines.PLANNERS and name not in baselines.REFERENCE_VARIANTS:
        return None
    params: dict[str, float] = {}
    for item in filter(None, rest.split(",")):
        key, eq, value = (part.strip() for part in item.partition("="))
        try:
            if not (eq and key):
                raise ValueError
            params[key] = float(value)
        except ValueError:
            raise ValueError(f"baseline spec {spec!r}: parameter {item!r} is not KEY=NUMBER") from None
    return name, params


def build_policy(spec: str, venv, tuning: str | None = None):
    """A baseline (``NAME`` or ``NAME:KEY=VALUE,...``, see ``parse_baseline_spec``; its tuned set
    ``tuning``, ``baselines.make``) or an agent (shipped name or train.py directory), bound to
    ``venv`` (any env)."""
    import baselines
    parsed = parse_baseline_spec(spec)
    if parsed is not None:
        return baselines.make(parsed[0], venv, tuning=tuning, **parsed[1])
    import agents
    return agents.load(spec).bind(venv)


def episode_metrics(rec: dict[str, np.ndarray], dt: float) -> dict[str, np.ndarray]:
    """Metrics of each copy from recorded histories (steps, copies[, 6])."""
    force, speed = rec["total_force"], rec["speed"]
    creep, pd, torque = rec["creep"], rec["power_density"], rec["axle_torque"]
    above = creep > SLIP_CREEP
    onsets = (above[1:] & ~above[:-1]).sum(axis=(0, 2)) + above[0].sum(axis=1)
    rate = np.diff(torque, axis=0) / dt
    n = len(speed)
    distance = speed.sum(axis=0) * dt
    reached = speed >= speed[0] + SPEED_GAIN  # (steps, copies)
    # first step at the gained speed; never reached: censored at the episode's length
    to_speed = np.where(reached.any(axis=0), (np.argmax(reached, axis=0) + 1) * dt, n * dt)
    work = (force * speed).sum(axis=0) * dt / 1e6
    friction = np.abs(rec["force"] * rec["slip_velocity"]).sum(axis=(0, 2)) * dt  # J: Σ_j |F_j v_slip,j| dt
    standstill = (speed < SPIN_SPEED)[..., None]
    return {
        "mean_force_kN": force.mean(axis=0) / 1e3,
        "work_MJ": work,
        "mass_loss_g": rec["mass_loss_end"] * 1e3,
        "mean_pd": pd.mean(axis=(0, 2)),
        "peak_pd": pd.max(axis=(0, 2)),
        "time_above_s": cost_term(pd, PD_THRESHOLD).sum(axis=0) * dt,  # the reward's cost term over time
        "peak_creep": creep.max(axis=(0, 2)),
        "slip_events": onsets.astype(float),
        "slip_time_s": cost_term(creep, SLIP_CREEP).sum(axis=0) * dt,  # as time_above_s: mean over axles
        "stalled": (speed.min(axis=0) <= STALL_SPEED).astype(float),
        "torque_rate_rms": np.sqrt((rate ** 2).mean(axis=(0, 2))) / 1e3,
        "mean_reward": rec["reward"].mean(axis=0),
        "distance_m": distance,
        "time_to_speed_s": to_speed,
        "friction_energy_kJ_per_m": friction / np.maximum(distance, MIN_DISTANCE) / 1e3,
        "wear_per_MJ": rec["mass_loss_end"] * 1e3 / np.maximum(work, MIN_WORK),
        "spin_time_s": ((creep > SLIP_CREEP) & standstill).mean(axis=2).sum(axis=0) * dt,  # axle-mean, as slip time
    }


BENCHMARK_RECORD = ("total_tractive_force", "speed", "creep", "power_density", "axle_torque", "tractive_force",
                    "time", "total_mass_loss", "slip_velocity")


def scenario_options(scenario: str, extra: dict | None = None) -> dict | None:
    """The reset options of a named scenario (None: ``RANDOM``, drawn from the seed), with ``extra`` overrides
    (e.g. ``{"initial_speed": 0.0}``: a standstill start, ``tools/heldout.py``)."""
    opts = None if scenario == RANDOM else {"scenario": scenario}
    return {**(opts or {}), **extra} if extra else opts


def run_scenario(policies: list[str], scenario: str | list[str], seeds: list[int], seconds: float,
                 env_kwargs: dict | None = None, bar: tqdm | None = None, tuning: str | None = None,
                 timing: dict[str, dict[str, float]] | None = None, after_reset=None, options: dict | None = None):
    """All policies × episodes of one scenario (or one per seed: a list) in one batched env (``loco_env.rollout``); returns
    (metrics per policy: dict of arrays over episodes, first-episode history per policy).
    ``tuning``: the baselines' tuned sets (``baselines.make``); ``timing``: adds each policy's time
    to it (``add_timing``); ``after_reset``: ``rollout``'s hook (``agents.noise.perturbation``); ``options``: reset
    options added to the scenario's (``scenario_options``)."""
    kw = {**(env_kwargs or {}), "privileged": True}
    dt = control_period_of(kw)
    n_ep = len(seeds)
    clock: dict = {}
    out = rollout([lambda venv, p=p: build_policy(p, venv, tuning) for p in policies], seeds, steps_for(seconds, kw),
                  options=[scenario_options(sc, options) for sc in scenario] if not isinstance(scenario, str)
                  else scenario_options(scenario, options), env_kwargs=kw,
                  record=BENCHMARK_RECORD, progress=None if bar is None else (lambda t: bar.update(1)), timing=clock,
                  after_reset=after_reset)
    if timing is not None:
        add_timing(timing, policies, n_ep, clock)
    rec = {k: v.reshape(v.shape[0], -1, *v.shape[3:]) for k, v in out.items()}  # (steps, policies × episodes, ...)
    rec["force"], rec["total_force"] = rec.pop("tractive_force"), rec.pop("total_tractive_force")
    rec["mass_loss_end"] = rec.pop("total_mass_loss")[-1]
    m = episode_metrics(rec, dt)
    metrics = {p: {k: v[i * n_ep:(i + 1) * n_ep] for k, v in m.items()} for i, p in enumerate(policies)}
    hist = {p: {"time": rec["time"][:, i * n_ep], "speed": rec["speed"][:, i * n_ep],
                "creep1": rec["creep"][:, i * n_ep, 0], "force1": rec["force"][:, i * n_ep, 0],
                "pd1": rec["power_density"][:, i * n_ep, 0], "total_force": rec["total_force"][:, i * n_ep]}
            for i, p in enumerate(policies)}
    return metrics, hist


def add_timing(timing: dict[str, dict[str, float]], policies: list[str], n_ep: int, clock: dict) -> None:
    """Add one rollout's ``clock`` (``loco_env.rollout``'s ``timing``) to each policy's entry: ``steps``
    (control periods), ``env_steps`` (× its ``n_ep`` copies), ``predict_s`` (its own ``predict``) and
    ``env_s`` (its share of the batched ``env.step``, by copies: every policy drives ``n_ep`` of them)."""
    for k, pol in enumerate(policies):
        t = timing.setdefault(pol, {"steps": 0, "env_steps": 0, "predict_s": 0.0, "env_s": 0.0})
        t["steps"] += clock["steps"]
        t["env_steps"] += clock["steps"] * n_ep
        t["predict_s"] += float(clock["predict_s"][k])
        t["env_s"] += clock["step_s"] / len(policies)


def rate_note(res: SuiteResult, t0: float) -> str:
    """", N env steps/s" so far (since ``perf_counter`` time ``t0``) for the progress bar; empty at first."""
    n, dt = sum(t["env_steps"] for t in res.timing.values()), time.perf_counter() - t0
    return f", {n / dt:.0f} env steps/s" if n and dt > 0 else ""


def throughput(res: SuiteResult, torch_threads: int | None = None) -> dict[str, Any]:
    """The job's own throughput: env steps (control periods × copies, every policy), wall time, env
    steps per second, the time in ``predict`` and ``env.step`` (``stepping_s``; the rest of the wall time
    builds envs and policies, resets, records and compiles), and per policy its steps and mean ms per
    control period (``predict`` and its share of ``env.step``; ``ms_per_step``: both)."""
    total = sum(t["env_steps"] for t in res.timing.values())
    per = {pol: {**t, "predict_ms_per_step": 1e3 * t["predict_s"] / t["steps"], "env_ms_per_step":
                 1e3 * t["env_s"] / t["steps"], "ms_per_step": 1e3 * (t["predict_s"] + t["env_s"]) / t["steps"]}
           for pol, t in res.timing.items() if t["steps"]}
    stepping = sum(t["predict_s"] + t["env_s"] for t in res.timing.values())
    return {"env_steps": total, "wall_s": res.wall_s, "stepping_s": stepping,
            "env_steps_per_s": total / res.wall_s if res.wall_s else 0.0, "torch_threads": torch_threads,
            "policies": per}


def throughput_lines(tp: dict[str, Any]) -> list[str]:
    """``throughput`` as printed text: the totals, then one line per policy, slowest first."""
    threads = f", torch threads {tp['torch_threads']}" if tp["torch_threads"] is not None else ""
    lines = [f"throughput: {tp['env_steps']} env steps (control periods × copies, all policies) in "
             f"{tp['wall_s']:.1f} s ({tp['stepping_s']:.1f} s in predict and env.step): "
             f"{tp['env_steps_per_s']:.0f} env steps/s{threads}",
             "  policy: ms per control period (predict + share of env.step), over its steps"]
    for pol, t in sorted(tp["policies"].items(), key=lambda kv: -kv[1]["ms_per_step"]):
        lines.append(f"  {pol}: {t['ms_per_step']:.2f} ms ({t['predict_ms_per_step']:.2f} predict + "
                     f"{t['env_ms_per_step']:.2f} env) over {t['steps']} steps ({t['env_steps']} env steps)")
    return lines


def write_timing(path: Path, tp: dict[str, Any]) -> None:
    """``throughput`` as JSON (beside the tables, which never hold timings)."""
    path.write_text(json.dumps(tp, indent=2) + "\n")


def summarise(episodes: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Mean and standard deviation over episodes per (scenario, policy), in suite order."""
    keys: list[tuple[str, str]] = []
    for r in episodes:
        if (r["scenario"], r["policy"]) not in keys:
            keys.append((r["scenario"], r["policy"]))
    rows = []
    for sc, pol in keys:
        sel = [r for r in episodes if r["scenario"] == sc and r["policy"] == pol]
        row: dict[str, Any] = {"scenario": sc, "policy": pol, "episodes": len(sel)}
        for k in METRICS:
            v = np.array([r[k] for r in sel])
            row[k], row[k + "_std"] = float(v.mean()), float(v.std())
        rows.append(row)
    return rows


GRINDING_REFERENCE = "pi_creep"  # the regrinding columns are relative to the thesis' creep controller


def add_grinding_columns(rows: list[dict[str, Any]]) -> None:
    """Set ``grinding_interval`` and ``regrinding_cost`` of each row (a policy's ``mass_loss_g``)
    relative to ``GRINDING_REFERENCE``'s row (thesis Ch. VI; NaN without it)."""
    ref = next((r["mass_loss_g"] for r in rows if r["policy"] == GRINDING_REFERENCE), None)
    for r in rows:
        ok = ref is not None and ref > 0 and r["mass_loss_g"] > 0
        r["grinding_interval"] = float(grinding_interval_ratio(r["mass_loss_g"], ref)) if ok else float("nan")
        r["regrinding_cost"] = float(regrinding_cost_ratio(r["mass_loss_g"], ref)) if ok else float("nan")


def write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
