"""Before/after evidence of the control-period design: every feedback baseline with its
thesis (period-unaware) gains and with its designed gains, at the env's default period.

    python -m baselines.report [--output docs/baselines] [--seconds 20]

Per controller and gain set: mean reward over the tuning suite (``baselines.tune``: seeds
100 000+), and on each thesis scenario (seed 100 000) the mean total force, the RMS axle-torque
rate, the limit-cycle amplitude (half the 5–95 % range of creep on the axle that varies most,
over the wet/fm window from 1 s after the first threshold crossing) and the chatter fraction
(periods whose torque step exceeds half the maximum torque).  Writes ``report.md`` and
``tracking_<controller>.png`` (axle creep and torque on ``thesis_low_speed``, both gain sets).
"""
from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from loco_env.params import CONDITIONS
from loco_env.scenarios import THESIS_SUITE
from loco_env.config import DEFAULTS, resolve
from loco_env.versions import add_env_id_argument, version_kwargs

from .rollout import side_by_side
from .tune import evaluate, suite

FEEDBACK = ("pi_creep", "pi_creep_bogie", "wear_pi", "fuzzy", "fuzzy_smc", "mat_pno", "mat_sg")
GAIN_SETS = {"thesis": {"gains": "thesis"}, "designed": {}}
HEADER = ("| controller | gains | suite reward | scenario | force (kN) | torque rate RMS | limit cycle | chatter |\n"
          "|---|---|---|---|---|---|---|---|")
SETTLE = 1.0  # s after the first crossing of 4 % on the low-adhesion window
LOW_ADHESION_MU0 = CONDITIONS["wet"].mu0  # the window: every axle on rail no better than wet (true μ0 in info)


def tracking_metrics(h: dict[str, np.ndarray], dt: float, max_torque: float) -> dict[str, float]:
    """Torque-rate RMS (kN·m/s), chatter fraction, limit-cycle amplitude (creep, -) of one run."""
    step = np.abs(np.diff(h["axle_torque"], axis=0))
    low = (h["mu0"] <= LOW_ADHESION_MU0).all(axis=1)
    over = low & (h["creep"].max(axis=1) > 0.04)
    amp = np.nan
    if over.any():
        window = low & (h["time"] > h["time"][np.argmax(over)] + SETTLE)
        if window.sum() > 10:
            lo, hi = np.percentile(h["creep"][window], [5, 95], axis=0)
            amp = float(np.max(hi - lo) / 2)
    return {"torque_rate_rms": float(np.sqrt(((step / dt) ** 2).mean()) / 1e3),
            "chatter": float((step > 0.5 * max_torque).mean()), "limit_cycle": amp,
            "force_kN": float(h["total_tractive_force"].mean() / 1e3), "reward": float(h["reward"].mean())}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--output", type=Path, default=Path("runs/baselines"))
    ap.add_argument("--seconds", type=float, default=DEFAULTS.episode_duration)
    add_env_id_argument(ap)
    ap.add_argument("--controllers", nargs="*", default=list(FEEDBACK))
    args = ap.parse_args(argv)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import gymnasium as gym

    from . import make
    max_torque = float(gym.make(args.env_id).unwrapped.task.max_torque)
    env_kwargs = version_kwargs(args.env_id)
    args.output.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    dt = resolve(**env_kwargs).control_period
    episodes = suite(2, 8)
    lines = ["# Baselines before and after the control-period design\n",
             f"`python -m baselines.report --output {args.output}` — {platform.machine()}, Python "
             f"{platform.python_version()}, {time.strftime('%Y-%m-%d')}; {args.env_id} defaults ({dt * 1e3:g} ms, sensors on); "
             "the designed gains as tuned on LocoTraction-v0 (`baselines/tuned/`).\n",
             "Suite reward: mean reward per step over the tuning suite (`baselines.tune`: the thesis scenarios × 2 "
             "and 8 random scenarios, seeds 100 000+, 20 s). Per scenario (seed 100 000): torque-rate RMS "
             "(kN·m/s), limit-cycle amplitude (half the 5–95 % creep range on the low-adhesion window, −), "
             "chatter (share of periods whose torque step exceeds half the maximum torque). — : no low-adhesion "
             "window on all axles at once (the wear cases' patches are spatial).\n"]
    bar = tqdm(total=len(args.controllers) * (len(THESIS_SUITE) + 1), desc="report", unit="run")
    for name in args.controllers:
        suite_reward = evaluate(name, list(GAIN_SETS.values()), episodes, args.seconds, env_kwargs)
        bar.update(1)
        runs = {}
        for sc in THESIS_SUITE:
            pols = {g: (lambda env, kw=kw: make(name, env, **kw)) for g, kw in GAIN_SETS.items()}
            runs[sc] = side_by_side(pols, sc, args.seconds, seed=100_000, env_kwargs=env_kwargs)
            bar.update(1)
        lines += [f"## {name}\n", HEADER]
        for k, g in enumerate(GAIN_SETS):
            for sc in THESIS_SUITE:
                m = tracking_metrics(runs[sc][g], dt, max_torque)
                lc = "—" if np.isnan(m["limit_cycle"]) else f"{m['limit_cycle']:.4f}"
                lines.append(f"| {name} | {g} | {suite_reward[k]:.4f} | {sc} | {m['force_kN']:.1f} | "
                             f"{m['torque_rate_rms']:.1f} | {lc} | {m['chatter']:.3f} |")
        fig, ax = plt.subplots(2, 2, figsize=(11, 6), sharex=True, sharey="row")
        for k, g in enumerate(GAIN_SETS):
            h = runs["thesis_low_speed"][g]
            ax[0, k].plot(h["time"], h["creep"][:, :3], lw=0.7)
            ax[0, k].axhline(0.04, color="k", ls="--", lw=0.8)
            ax[0, k].set_ylim(0, 0.2)
            ax[0, k].set_title(f"{name}, {g} gains")
            ax[1, k].plot(h["time"], h["axle_torque"][:, :3] / 1e3, lw=0.7)
            ax[1, k].set_xlabel("time (s)")
        ax[0, 0].set_ylabel("creep, axles 1–3")
        ax[1, 0].set_ylabel("axle torque (kN·m)")
        fig.suptitle(f"thesis_low_speed at {dt * 1e3:g} ms, sensors on (seed 100 000)")
        fig.tight_layout()
        fig.savefig(args.output / f"tracking_{name}.png", dpi=90)
        plt.close(fig)
        lines.append(f"\n![{name}](tracking_{name}.png)\n")
    bar.close()
    lines.append(f"\nwall time {time.perf_counter() - t0:.0f} s")
    (args.output / "report.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
