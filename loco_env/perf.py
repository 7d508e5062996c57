"""Kernel speed and accuracy against the SciPy reference (10-s thesis low-speed scenario).

    python -m loco_env.perf [--substeps 0.25e-3 0.5e-3 1e-3] [--no-reference] [--env]

Prints a markdown table: substep, kernel wall time for 10 simulated seconds
(raw kernel calls, after warm-up; best of 5), simulated s per wall s, and the
max error of creep, per-axle force and speed against the SciPy ``solve_ivp``
reference (relative to each signal's peak), with the reference's wall time.
``--env`` adds env throughput: the single env through ``gymnasium.make`` (default
wrappers, random actions) and the native vector env with 1, 64 and 256 copies, on
random scenarios (seed 0), steps per second after warm-up.
"""
from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from .params import ModelParams
from .physics import kernel
from .physics.reference import simulate_reference
from .scenarios import thesis_low_speed
from .simulator import Simulator


def kernel_run(params: ModelParams, sc, record: bool):
    sim = Simulator(params, sc.friction)
    sim.reset(sc.initial_speed, sc.notch)
    n = int(round(sc.duration / sim.dt))
    comp = np.zeros(6)
    rows = []
    args = (sim._P, sim.model.mats, sim.model.mdiag, sim.model.iflex, sim._fpos, sim._fpar, sim._ftrans, sim.outputs)
    t0 = time.perf_counter()
    for _ in range(n):
        kernel.advance_inplace(sim.state, comp, sc.notch, sim.n_sub, *args)
        if record:
            rows.append((sim.creep, sim.tractive_force, sim.speed))
    wall = time.perf_counter() - t0
    return wall, rows


def single_env_rate(steps: int = 4000, seed: int = 0) -> float:
    """Env steps per wall second of ``gymnasium.make("LocoTraction-v0")``, random actions."""
    import gymnasium as gym
    env = gym.make("LocoTraction-v0")
    env.reset(seed=seed)
    env.action_space.seed(seed)
    acts = [env.action_space.sample() for _ in range(steps)]
    for a in acts[:100]:
        env.step(a)
    env.reset(seed=seed)
    t0 = time.perf_counter()
    for a in acts:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - t0)


def vector_env_rate(num_envs: int, env_steps: int = 40000, seed: int = 0) -> float:
    """Env steps (copies × steps) per wall second of the native vector env, random actions."""
    import gymnasium as gym
    venv = gym.make_vec("LocoTraction-v0", num_envs=num_envs)
    venv.reset(seed=seed)
    rng = np.random.default_rng(seed)
    n = max(env_steps // num_envs, 20)
    acts = rng.uniform(-1, 1, (n, num_envs, 6)).astype(np.float32)
    for a in acts[:10]:
        venv.step(a)
    venv.reset(seed=seed)
    t0 = time.perf_counter()
    for a in acts:
        venv.step(a)
    return n * num_envs / (time.perf_counter() - t0)


def env_table(copies: tuple[int, ...] = (1, 64, 256)) -> list[str]:
    import numba
    lines = [f"| env | steps/s (numba threads {numba.get_num_threads()}) |", "|---|---|",
             f"| single, gymnasium.make | {single_env_rate():,.0f} |"]
    lines += [f"| vector, {n} copies | {vector_env_rate(n):,.0f} |" for n in copies]
    return lines


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--substeps", type=float, nargs="+", default=[0.25e-3, 0.5e-3, 1e-3])
    ap.add_argument("--no-reference", action="store_true")
    ap.add_argument("--env", action="store_true", help="also measure env steps per second")
    args = ap.parse_args(argv)
    base = ModelParams()
    sc = thesis_low_speed(base)
    ref = None
    if not args.no_reference:
        t0 = time.perf_counter()
        ref = simulate_reference(base, sc.friction, sc.initial_speed, sc.notch, sc.duration)
        ref_wall = time.perf_counter() - t0
    print(f"machine: {platform.processor() or platform.machine()}, {platform.python_version()}; "
          f"scenario thesis_low_speed, {sc.duration:.0f} s")
    print("| substep (ms) | kernel wall for 10 s (ms) | sim s / wall s | creep err | axle force err | speed err |")
    print("|---|---|---|---|---|---|")
    for h in args.substeps:
        p = ModelParams(substep=h)
        kernel_run(p, sc, False)  # warm-up
        wall = min(kernel_run(p, sc, False)[0] for _ in range(5))
        errs = ["", "", ""]
        if ref is not None:
            _, rows = kernel_run(p, sc, True)
            k = np.array([r[0] for r in rows]), np.array([r[1] for r in rows]), np.array([r[2] for r in rows])
            r = ref.creep[1:], ref.tractive_force[1:], ref.speed[1:]
            errs = [f"{np.max(np.abs(a - b)) / np.max(np.abs(b)) * 100:.2f} %" for a, b in zip(k, r)]
        print(f"| {h * 1e3:g} | {wall * 1e3:.1f} | {sc.duration / wall:.0f} | " + " | ".join(errs) + " |")
    if ref is not None:
        print(f"\nSciPy reference (LSODA, rtol 1e-8): {ref_wall:.1f} s wall, {ref.nfev} RHS evaluations")
    if args.env:
        print()
        print("\n".join(env_table()))


if __name__ == "__main__":
    main()
