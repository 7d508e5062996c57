"""The thesis low-speed scenario with the notch alone, summarised (no controller).

    python -m loco_env.tools.demo [--duration 10] [--plot out.png]

Notch 8 from 10 km/h on dry rail, wet from where an ideal adhesion-limited run reaches
11 km/h, dry again where it reaches 12.5 km/h (thesis §4.2; patch placement in
``loco_env/scenarios.py``).  The notch alone slips on the wet patch.  Prints the per-axle
summary and the physics' speed (simulated seconds per wall second).
"""
from __future__ import annotations

import argparse
import time

import numpy as np
from tqdm import tqdm

from ..params import ModelParams
from ..scenarios import thesis_low_speed
from ..simulator import Simulator


def _start(p: float, trigger: str) -> str:
    """Where a friction segment starts, in words: position (m), time (s) or body speed (km/h)."""
    return {"position": f"at {p:.1f} m: ", "time": f"at {p:.2f} s: ",
            "speed": f"at {p * 3.6:.1f} km/h (all axles): "}[trigger]


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0, help="simulated time, s")
    ap.add_argument("--plot", default=None, help="write a PNG of creep, force and normal load")
    args = ap.parse_args(argv)
    params = ModelParams()
    sc = thesis_low_speed(params, args.duration)
    sim = Simulator(params, sc.friction)
    sim.reset(sc.initial_speed, sc.notch)
    sim.step()  # compile / load the cached kernel
    sim.reset(sc.initial_speed, sc.notch)
    n = int(round(sc.duration / sim.control_period))
    hist = {k: np.empty((n, 6)) for k in ("creep", "force", "normal", "pd")}
    speed = np.empty(n)
    t0 = time.perf_counter()
    for i in tqdm(range(n), desc="thesis_low_speed", unit="step", mininterval=0.5):
        sim.step()
        hist["creep"][i], hist["force"][i] = sim.creep, sim.tractive_force
        hist["normal"][i], hist["pd"][i], speed[i] = sim.normal_load, sim.power_density, sim.speed
    wall = time.perf_counter() - t0
    print(f"\nthesis_low_speed: notch {sc.notch}, {sc.initial_speed * 3.6:.1f} km/h start, friction "
          + " → ".join(_start(p, sc.friction.trigger) + c if np.isfinite(p) else c
                       for p, c in zip(sc.friction.positions, sc.friction.names())))
    print(f"final speed {sim.speed * 3.6:.2f} km/h after {sim.time:.2f} s, distance {sim.position:.1f} m")
    print(f"mean total tractive force {hist['force'].sum(1).mean() / 1e3:.1f} kN")
    print("axle            " + " ".join(f"{j:>8d}" for j in range(1, 7)))
    rows = (("peak creep %", 100 * np.abs(hist["creep"]).max(0)), ("mean force kN", hist["force"].mean(0) / 1e3),
            ("mean load kN", hist["normal"].mean(0) / 1e3), ("peak P/A W/mm²", hist["pd"].max(0)),
            ("mass loss g", 1e3 * sim.mass_loss))
    for name, vals in rows:
        print(f"{name:<16}" + " ".join(f"{v:8.2f}" for v in vals))
    print(f"kernel speed: {sc.duration / wall:.0f} simulated s per wall s "
          f"({wall * 1e3:.0f} ms for {sc.duration:.0f} s incl. Python stepping)")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        t = np.arange(1, n + 1) * sim.control_period
        fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
        for j in range(6):
            ax[0].plot(t, hist["creep"][:, j], label=f"axle {j + 1}")
            ax[1].plot(t, hist["force"][:, j] / 1e3)
            ax[2].plot(t, hist["normal"][:, j] / 1e3)
        ax[0].set_ylabel("creep")
        ax[0].set_yscale("symlog", linthresh=0.05)
        ax[1].set_ylabel("tractive force, kN")
        ax[2].set_ylabel("normal load, kN")
        ax[2].set_xlabel("time, s")
        ax[0].legend(ncol=3, fontsize=8)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
