"""Every baseline on every thesis scenario: mean tractive force, cumulative mass loss, reward.

    python -m baselines [--seconds 20] [--thesis-timing] [--seed 0]

Default: the env's defaults (10 ms control period, default sensors), designed gains.
``--thesis-timing``: 1 ms control period, exact measurements and the thesis' gains, as the
thesis simulated its controllers.
Prints a markdown table (one row per scenario and baseline).
"""
from __future__ import annotations

import argparse
import platform
import time

from loco_env.params import THESIS_CONTROL_PERIOD
from loco_env.scenarios import THESIS_SUITE
from loco_env.task import DEFAULTS

from . import NAMES, has_gain_sets, make
from .rollout import side_by_side


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=DEFAULTS.episode_duration)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--thesis-timing", action="store_true")
    args = ap.parse_args(argv)
    kw = {"control_period": THESIS_CONTROL_PERIOD, "sensors": False} if args.thesis_timing else {}
    t0 = time.perf_counter()
    print(f"{platform.machine()}, Python {platform.python_version()}; {args.seconds:g} s per scenario, seed "
          f"{args.seed}, env {kw or 'defaults (10 ms, default sensors)'}")
    print("| scenario | baseline | mean total force (kN) | mass loss, all wheels (mg) | axle-1 mass loss (mg) "
          "| reward (sum) | peak creep |")
    print("|---|---|---|---|---|---|---|")
    for sc in THESIS_SUITE:
        pols = {n: (lambda env, n=n: make(n, env, gains="thesis")) if args.thesis_timing and has_gain_sets(n) else n
                for n in NAMES if not (args.thesis_timing and n == "pi_creep_thesis")}
        hist = side_by_side(pols, sc, args.seconds, seed=args.seed, env_kwargs=kw)
        for n, h in hist.items():
            print(f"| {sc} | {n} | {h['total_tractive_force'].mean() / 1e3:.1f} | "
                  f"{h['total_mass_loss'][-1] * 1e6:.1f} | {h['mass_loss'][-1, 0] * 1e6:.2f} | "
                  f"{h['reward'].sum():.1f} | {h['creep'].max():.3f} |")
    print(f"\nwall time {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
