"""Performance harness: every speed figure of the README, measured in one run on one machine.

    python -m tools.perf                      # full table -> docs/performance.md
    python -m tools.perf --quick              # CI size (seconds), prints only
    python -m tools.perf --no-reference --no-train --output -

Measures (after warm-up; wall-clock, ``time.perf_counter``):
1. the raw simulator kernel on the 10-s ``thesis_low_speed`` scenario at substeps 0.25 / 0.5 /
   1 ms: wall time, simulated seconds per wall second, and the trajectory error against the
   SciPy ``solve_ivp`` reference (LSODA, rtol 1e-8) with the speed ratio at that error;
2. the single env through ``gymnasium.make`` (default wrappers) with random actions and with
   the ``pi_creep`` baseline's actions: steps per second and real-time factor;
3. the native vector env with 1, 16, 64, 256 copies on 1 and 2 numba threads: env-steps/s (every version;
   ``--plants`` prints v1 / v3 / v4 alone, 256 copies on 2 threads);
4. where one single-env step's time goes, per part, in µs (kernel, task layer, info, wrappers);
5. SB3 PPO training with the default ``agents/ppo.yml`` configuration (on its version, v1, and on
   the newest version, ``versions.NEWEST``): timesteps per second, and the share of PPO's own work (rollout policy calls
   and updates) next to the env's.
Every throughput is the best of ``REPEATS`` runs (``--quick``: one).  Targets (issues 11, 31 and 39) are
printed next to each figure; they are goals, not assertions.
"""
from __future__ import annotations

import argparse
import contextlib
import os
import platform
import re
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable

import numpy as np

from loco_env.params import ModelParams
from loco_env.physics.loco import LocoPhysics
from loco_env.task import DEFAULTS
from loco_env.threads import fixed_threads
from loco_env.versions import BENCHMARK_ENV_ID, NEWEST, VERSIONS
from loco_env.physics.reference.multibody import simulate_reference
from loco_env.scenarios import thesis_low_speed

# The plants compared side by side (issue 39 item 4): label → (env id, keyword arguments on top of it).
PLANTS = {"v1": ("LocoTraction-v1", {}), "v3": ("LocoTraction-v3", {}), "v4": ("LocoTraction-v4", {})}
TARGETS_V4 = {"single": 35_000, "vector": 250_000, "train": 25_000}  # issue 39 (vector: 256 copies, 2 threads)
TARGETS = {"single": 20_000, "vector": 200_000, "ratio": 5000, "kernel_ms": 5.0, "train": 30_000}
# issue 31's targets for the second-order step (vector: 256 copies on 2 threads)
TARGETS_SECOND_ORDER = {"single": 25_000, "vector": 100_000, "train": 25_000}
# Each throughput is the best of this many runs (``--quick``: 1): a shared machine's bursts of other work
# only ever slow a run down, so the fastest run is the closest to what the code costs (timeit's rule).
REPEATS = 3


def steal_seconds() -> float | None:
    """CPU time the hypervisor took from this VM's cores so far (``/proc/stat``'s steal column, s), or None
    where the system does not report it: the harness prints its share, so that a slow row on a shared
    host can be told from a slow build."""
    try:
        with open("/proc/stat") as fh:
            return steal_from_stat_line(fh.readline(), os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError):
        return None


def steal_from_stat_line(line: str, ticks_per_second: float) -> float:
    """Seconds of steal in ``/proc/stat``'s aggregate ``cpu`` line (its 8th value: user nice system idle
    iowait irq softirq steal …); ``ValueError`` on any other line."""
    fields = line.split()
    if len(fields) < 9 or fields[0] != "cpu":
        raise ValueError(f"not /proc/stat's aggregate cpu line: {line!r}")
    return int(fields[8]) / ticks_per_second


def steal_note(steal0: float | None, wall: float) -> str:
    """What the hypervisor took of the cores over ``wall`` s since ``steal_seconds()`` read ``steal0``."""
    now = steal_seconds()
    if steal0 is None or now is None:
        return "steal time not reported by this system"
    steal = now - steal0
    return (f"the hypervisor took {steal:.1f} s of the cores' {os.cpu_count() * wall:.0f} s from this VM "
            f"(steal, /proc/stat: {steal / (os.cpu_count() * wall) * 100:.1f} %)")


def kernel_run(params: ModelParams, sc, record: bool):
    """Wall time of ``LocoPhysics(1).step`` over the scenario (one call per 10 ms), optional samples."""
    phys = LocoPhysics(1, params)
    phys.reset_copy(0, sc.initial_speed, sc.notch, sc.friction)
    n = int(round(sc.duration / phys.control_period))
    comp = np.zeros((1, 6))
    rows = []
    t0 = time.perf_counter()
    for _ in range(n):
        phys.step(comp)
        if record:
            rows.append((phys.creep[0], phys.tractive_force[0], phys.speed[0]))
    wall = time.perf_counter() - t0
    return wall, rows


def kernel_table(substeps: list[float], reference: bool, repeats: int = 5) -> list[str]:
    base = ModelParams()
    sc = thesis_low_speed(base)
    ref = None
    if reference:
        t0 = time.perf_counter()
        ref = simulate_reference(base, sc.friction, sc.initial_speed, sc.notch, sc.duration)
        ref_wall = time.perf_counter() - t0
    lines = [f"Kernel, `thesis_low_speed` {sc.duration:.0f} s, zero compensation, best of {repeats} "
             f"(target: 10 s in ≤ {TARGETS['kernel_ms']:.0f} ms; ≥ {TARGETS['ratio']}× the reference at ≤ 1 % error)",
             "", "| substep (ms) | wall for 10 s (ms) | sim s / wall s | creep err | axle force err | speed err "
             "| × faster than reference |", "|---|---|---|---|---|---|---|"]
    for h in substeps:
        p = ModelParams(substep=h)
        kernel_run(p, sc, False)  # warm-up (compile or cache load)
        wall = min(kernel_run(p, sc, False)[0] for _ in range(repeats))
        errs, ratio = ["–"] * 3, "–"
        if ref is not None:
            _, rows = kernel_run(p, sc, True)
            k = [np.array([r[i] for r in rows]) for i in range(3)]
            r = ref.creep[1:], ref.tractive_force[1:], ref.speed[1:]
            errs = [f"{np.max(np.abs(a - b)) / np.max(np.abs(b)) * 100:.2f} %" for a, b in zip(k, r)]
            ratio = f"{ref_wall / wall:,.0f}"
        lines.append(f"| {h * 1e3:g} | {wall * 1e3:.1f} | {sc.duration / wall:.0f} | " + " | ".join(errs)
                     + f" | {ratio} |")
    if ref is not None:
        lines += ["", f"SciPy reference (`solve_ivp` LSODA, rtol 1e-8, atol 1e-9): {ref_wall:.1f} s wall, "
                      f"{ref.nfev} right-hand-side evaluations. Errors: max over the run, relative to each "
                      "signal's peak."]
    return lines


def single_env_runner(steps: int = 4000, seed: int = 0, policy: str | None = None,
                      env_id: str = "LocoTraction-v0", env_kwargs: dict | None = None) -> Callable[[], float]:
    """A timed run of ``gymnasium.make(env_id, **env_kwargs)`` after warm-up: each call resets with ``seed``
    and returns env steps per wall second over ``steps`` random actions, or those of the baseline ``policy``
    (its predict time included)."""
    import gymnasium as gym
    env = gym.make(env_id, **(env_kwargs or {}))
    ctrl = None
    if policy is not None:
        import baselines
        ctrl = baselines.make(policy, env)
    env.action_space.seed(seed)
    acts = [env.action_space.sample() for _ in range(steps)]
    obs, _ = env.reset(seed=seed)
    for a in acts[:100]:  # warm-up
        obs = env.step(a if ctrl is None else ctrl.predict(obs)[0])[0]

    def run() -> float:
        obs, _ = env.reset(seed=seed)
        t0 = time.perf_counter()
        for a in acts:
            obs, _, term, trunc, _ = env.step(a if ctrl is None else ctrl.predict(obs)[0])
            if term or trunc:
                obs, _ = env.reset()
        return steps / (time.perf_counter() - t0)
    return run


def vector_env_runner(num_envs: int, env_steps: int = 40000, seed: int = 0, env_id: str = "LocoTraction-v0",
                      env_kwargs: dict | None = None, threads: int | None = None) -> Callable[[], float]:
    """A timed run of the native vector env after warm-up: each call resets with ``seed`` and returns env
    steps (copies × steps) per wall second over random actions, on ``threads`` numba threads (a fixed count;
    None: the process's setting)."""
    import gymnasium as gym
    venv = gym.make_vec(env_id, num_envs=num_envs, **(env_kwargs or {}))
    venv.reset(seed=seed)
    rng = np.random.default_rng(seed)
    n = max(env_steps // num_envs, 20)
    acts = rng.uniform(-1, 1, (n, num_envs, 6)).astype(np.float32)
    for a in acts[:10]:
        venv.step(a)

    def run() -> float:
        with fixed_threads(threads) if threads else contextlib.nullcontext():
            venv.reset(seed=seed)
            t0 = time.perf_counter()
            for a in acts:
                venv.step(a)
            return n * num_envs / (time.perf_counter() - t0)
    return run


def best_of() -> str:
    """How the tables' throughputs were taken, in words."""
    return f"best of {REPEATS} runs" if REPEATS > 1 else "one run"


def vector_env_rate(num_envs: int, env_steps: int = 40000, seed: int = 0, env_id: str = "LocoTraction-v0",
                    env_kwargs: dict | None = None) -> float:
    """Env steps per wall second of the vector env (``vector_env_runner``), the best of ``REPEATS`` runs."""
    run = vector_env_runner(num_envs, env_steps, seed, env_id, env_kwargs)
    return max(run() for _ in range(REPEATS))


def env_table(copies: tuple[int, ...], threads: tuple[int, ...], steps: int,
              plants: dict[str, tuple[str, dict]] | None = None) -> list[str]:
    """Single and vector env rates of each plant (label → (env id, kwargs); default v0 alone).  Every row's
    runner is built first and the repeats go round all rows, so that the plants compared side by side see
    the same phases of a shared machine."""
    import numba
    dt = DEFAULTS.control_period
    lines = [f"Env, random scenarios (seed 0), after warm-up, {best_of()}{' taken in turn over the rows' if REPEATS > 1 else ''} "
             f"(targets: issue 11 single ≥ {TARGETS['single']:,}, vector ≥ "
             f"{TARGETS['vector']:,} env-steps/s; issue 31 single ≥ {TARGETS_SECOND_ORDER['single']:,}, vector ≥ "
             f"{TARGETS_SECOND_ORDER['vector']:,} at 256 copies on 2 threads; issue 39, v4: single ≥ "
             f"{TARGETS_V4['single']:,}, vector ≥ {TARGETS_V4['vector']:,})", "",
             "| version | env | actions | numba threads | steps/s | real-time factor |", "|---|---|---|---|---|---|"]
    rows: list[tuple[str, Callable[[], float]]] = []
    for v, (env_id, kw) in (plants or {"v0": ("LocoTraction-v0", {})}).items():
        for pol in (None, "pi_creep"):
            rows.append((f"| {v} | single, `gymnasium.make` | {pol or 'random'} | {numba.get_num_threads()} |",
                         single_env_runner(steps, policy=pol, env_id=env_id, env_kwargs=kw)))
        for t in threads:
            if t > numba.config.NUMBA_NUM_THREADS:
                continue
            for n in copies:
                rows.append((f"| {v} | vector, {n} copies | random | {t} |",
                             vector_env_runner(n, env_steps=steps * 10, env_id=env_id, env_kwargs=kw, threads=t)))
    best = [0.0] * len(rows)
    for _ in range(REPEATS):
        for i, (_, run) in enumerate(rows):
            best[i] = max(best[i], run())
    lines += [f"{label} {r:,.0f} | {r * dt:,.0f} |" for (label, _), r in zip(rows, best)]
    return lines


def scaling_table(env_id: str, copies: tuple[int, ...] = (1, 16, 256, 1024, 4096), steps: int = 2000) -> list[str]:
    """How the cost grows: µs per copy-step and memory per copy against the number of copies (2 numba
    threads where available), and a single env's µs per step early and late in a 2000-step episode."""
    import gymnasium as gym
    import tracemalloc
    lines = [f"Scaling ({env_id}, random scenarios, random actions; env-steps/s the {best_of()})", "",
             "| copies | env-steps/s | µs per copy-step | memory per copy (kB, traced allocations) |", "|---|---|---|---|"]
    for n in copies:
        tracemalloc.start()
        venv = gym.make_vec(env_id, num_envs=n)
        venv.reset(seed=0)
        mem = tracemalloc.get_traced_memory()[0]
        tracemalloc.stop()
        venv.close()
        r = vector_env_rate(n, env_steps=max(steps * 10, 20 * n), env_id=env_id)
        lines.append(f"| {n} | {r:,.0f} | {1e6 / r:.2f} | {mem / n / 1024:.1f} |")
    env = gym.make(env_id)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    acts = rng.uniform(-1, 1, (2000, 6)).astype(np.float32)
    marks = []
    t_prev = time.perf_counter()
    for k, a in enumerate(acts):
        env.step(a)
        if (k + 1) % 500 == 0:
            t = time.perf_counter()
            marks.append((k + 1, (t - t_prev) / 500 * 1e6))
            t_prev = t
    lines += ["", "Single env, µs per step over an episode (steps 1–500, …, 1501–2000): "
              + ", ".join(f"{us:.1f}" for _, us in marks) + " (one run; flat: no cost grows with the episode)."]
    return lines


def _best_us(f, n: int, repeats: int = 5) -> float:
    """Best-of-``repeats`` wall time of ``f()``, µs per call over ``n`` calls."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            f()
        best = min(best, (time.perf_counter() - t0) / n * 1e6)
    return best


def profile_table(n: int = 2000) -> list[str]:
    """Where one step of ``gymnasium.make("LocoTraction-v0")`` spends its time (thesis_medium_speed,
    zero actions, best of 5), by timing each layer and subtracting the one below."""
    import gymnasium as gym
    env = gym.make("LocoTraction-v0")
    u = env.unwrapped
    env.reset(seed=0, options={"scenario": "thesis_medium_speed", "initial_speed": 5.0})
    a = np.zeros(6, np.float32)
    task, ph = u.task, u.physics
    acts = task.check_actions(a)
    for _ in range(50):
        env.step(a)
    n_sub = ph.n_sub

    def task_no_substeps():  # the task step without its kernel substeps
        ph.n_sub = 0
        task.step(acts, [u.np_random])
        ph.n_sub = n_sub

    parts = {"env": lambda: env.step(a), "unwrapped": lambda: u.step(a),
             "task": lambda: task.step(acts, [u.np_random]), "info": task.single_info,
             "phys": lambda: ph.step(np.zeros((1, 6))), "task0": task_no_substeps}
    best = dict.fromkeys(parts, float("inf"))
    for _ in range(7):  # interleaved, so that every part sees the same machine (its speed drifts)
        for name, f in parts.items():
            best[name] = min(best[name], _best_us(f, n // 4, repeats=1))
    t_env, t_unwrapped, t_task, t_info, t_phys, t_task0 = (best[k] for k in parts)
    kernel = t_task - t_task0
    rows = [("kernel: 20 substeps of 0.5 ms (inside the compiled task step)", kernel),
            ("task step without the substeps: call, sensors, observation, reward, info row", t_task0),
            ("info dict of the single env (`single_info`)", t_info),
            ("rest of `LocoTractionEnv.step` (action check, reward, dict copy)", t_unwrapped - t_task - t_info),
            ("Gymnasium wrappers (TimeLimit, OrderEnforcing, PassiveEnvChecker)", t_env - t_unwrapped)]
    lines = [f"Where one single-env step goes (`thesis_medium_speed` from 5 km/h, zero actions, best of 7 × "
             f"{n // 4}, parts interleaved): "
             f"{t_env:.1f} µs in all; `LocoPhysics(1).step` alone (kernel + its Python call) {t_phys:.1f} µs.", "",
             "| part | µs per step | share |", "|---|---|---|"]
    lines += [f"| {name} | {us:.1f} | {us / t_env * 100:.0f} % |" for name, us in rows]
    return lines


def train_rate(timesteps: int, env_id: str | None = None) -> list[str]:
    """Timesteps per second of ``train.py`` with the PPO hyperparameters ``agents/ppo.yml`` (no evaluation;
    on ``env_id`` instead of the file's version where given; the best of ``REPEATS`` runs), and the env's
    share of it (the same number of vector-env steps with random actions)."""
    import yaml
    root = Path(__file__).resolve().parents[1]
    sys.path.insert(0, str(root))
    import train
    with tempfile.TemporaryDirectory() as tmp:
        import json
        config = root / "agents" / "ppo.yml"
        if env_id is not None:
            config = Path(tmp) / "ppo.yml"
            text = re.sub(r"(?m)^env_id:.*$", "", (root / "agents" / "ppo.yml").read_text())
            config.write_text(text + f"\nenv_id: {env_id}\n")
        metas = []
        for k in range(REPEATS):  # the fastest of REPEATS identical runs
            train.main(["--hyperparams", str(config), "-n", str(timesteps), "--eval-freq", "0",
                        "--checkpoint-freq", "0", "--no-progress", "-v", "0", "-o", str(Path(tmp) / f"run{k}")])
            metas.append(json.loads((Path(tmp) / f"run{k}" / "metadata.json").read_text()))
        meta = max(metas, key=lambda m: m["steps_per_second"])
    env_id = env_id or yaml.safe_load((root / "agents" / "ppo.yml").read_text()).get("env_id") or BENCHMARK_ENV_ID
    env_rate = vector_env_rate(meta["n_envs"], env_steps=meta["timesteps"], env_id=env_id)
    env_s = meta["timesteps"] / env_rate
    wall = meta["wall_time_s"]
    return [f"SB3 PPO training on {env_id}, `agents/ppo.yml` ({meta['n_envs']} copies), {meta['timesteps']:,} "
            f"timesteps: {meta['steps_per_second']:,.0f} timesteps/s ({best_of()}; targets ≥ {TARGETS['train']:,} issue 11, "
            f"≥ {TARGETS_SECOND_ORDER['train']:,} issue 31"
            + (f", ≥ {TARGETS_V4['train']:,} issue 39" if env_id == PLANTS["v4"][0] else "") + f"; {wall:.1f} s). Of that, "
            f"stepping the env alone takes {env_s:.1f} s ({env_rate:,.0f} env-steps/s, {env_s / wall * 100:.0f} %); "
            f"PPO's own work (policy calls during rollouts, VecNormalize, gradient updates) the other "
            f"{wall - env_s:.1f} s ({(wall - env_s) / wall * 100:.0f} %)."]


def main(argv: list[str] | None = None) -> str:
    """The harness (module docstring); ``--quick`` takes one run per throughput for this call only."""
    global REPEATS
    saved = REPEATS
    try:
        return _main(argv)
    finally:
        REPEATS = saved


def _main(argv: list[str] | None) -> str:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--quick", action="store_true", help="CI size: 0.5 ms only, no reference, few steps")
    ap.add_argument("--substeps", type=float, nargs="+", default=[0.25e-3, 0.5e-3, 1e-3])
    ap.add_argument("--no-reference", action="store_true", help="skip the SciPy reference (~20 s)")
    ap.add_argument("--no-train", action="store_true", help="skip the PPO training throughput")
    ap.add_argument("--output", default=None, help="markdown file (default docs/performance.md; '-': print only)")
    ap.add_argument("--plants", action="store_true",
                    help=f"only the env table of {', '.join(PLANTS)} side by side (issue 39), prints only")
    argv = sys.argv[1:] if argv is None else list(argv)
    args = ap.parse_args(argv)
    global REPEATS
    quick = args.quick
    if quick:
        REPEATS = 1
    if args.plants:
        t0, steal0 = time.perf_counter(), steal_seconds()
        text = "\n".join(env_table((256,), (2,), 4000, PLANTS)) + "\n"
        text += f"\n{steal_note(steal0, time.perf_counter() - t0)}\n"
        print(text)
        return text
    import numba
    t0 = time.perf_counter()
    steal0 = steal_seconds()
    head = [f"Machine: {platform.machine()}, {os.cpu_count()} cores, {numba.config.NUMBA_NUM_THREADS} "
            f"numba threads available, Python {platform.python_version()}, numba {numba.__version__}; "
            f"{time.strftime('%Y-%m-%d', time.gmtime())}. Command: `python -m tools.perf"
            f"{' ' + ' '.join(argv) if argv else ''}`.", ""]
    lines = head + kernel_table([0.5e-3] if quick else args.substeps, not (quick or args.no_reference),
                                repeats=1 if quick else 5)
    lines += [""] + env_table((1, 16) if quick else (1, 16, 64, 256), (1, 2), 400 if quick else 4000,
                              None if quick else {v.split("-")[-1]: (v, {}) for v in VERSIONS})
    lines += [""] + profile_table(200 if quick else 2000)
    if not quick:
        from loco_env.tools.kernel_parts import __doc__ as parts_doc, markdown as parts_markdown
        lines += ["", "The kernel's parts, ns per substep (`python -m loco_env.tools.kernel_parts`): "
                  + " ".join(parts_doc.split("\n\n")[2].split()), "", parts_markdown()]
        lines += [""] + scaling_table(NEWEST)
    if not (quick or args.no_train):
        lines += [""] + train_rate(16384 * 6) + [""] + train_rate(16384 * 6, NEWEST)
    wall = time.perf_counter() - t0
    lines += ["", f"Harness wall time {wall:.0f} s; {steal_note(steal0, wall)}."]
    text = "\n".join(lines) + "\n"
    print(text)
    out = args.output if args.output is not None else (None if quick else "docs/performance.md")
    if out and out != "-":
        Path(out).write_text("# Performance\n\nGenerated by `python -m tools.perf`.\n\n" + text)
    return text


if __name__ == "__main__":
    main()
