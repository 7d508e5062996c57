"""Throughput of two revisions of the repository, measured in turn (an A/B on a shared machine).

    python -m tools.ab 80f2580                       # that commit against the working tree, PPO on v4
    python -m tools.ab 80f2580 HEAD --what train vector single --pairs 13

Each revision is checked out into a temporary git worktree (``WORKTREE``: this checkout as it is, edits
included) and every measurement runs in a fresh Python process that imports that tree's ``loco_env``,
``agents`` and ``train.py`` (numba compiles each tree once, in a warm-up run).  The two trees alternate
pair by pair, so both see the same phases of the machine; the report gives each tree's median and best and
the paired differences (B − A), since on a shared host one run's spread exceeds most code changes
(docs/results.md, issue 39).  What is measured, after warm-up:
  * ``train``: ``train.py`` with ``agents/ppo.yml`` on ``tools.perf``'s v4 plant, 98 304 timesteps, no
    evaluation: the run's own timesteps/s (``metadata.json``);
  * ``vector``: 256 copies of that plant on 2 numba threads, random actions: env-steps/s;
  * ``single``: one env through ``gymnasium.make``, random actions: steps/s.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WORKTREE = "WORKTREE"
WHAT = ("train", "vector", "single")

# One measurement in a child process; argv: tree, what, env id.  Only APIs both old and new trees have.
CHILD = r'''
import json, re, sys, tempfile, time
from pathlib import Path
tree, what, env_id = Path(sys.argv[1]), sys.argv[2], sys.argv[3]
sys.path.insert(0, str(tree))
import numpy as np, gymnasium as gym, loco_env
assert Path(loco_env.__file__).resolve().is_relative_to(tree.resolve()), loco_env.__file__
if what == "train":
    import train
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "ppo.yml"
        cfg.write_text(re.sub(r"(?m)^env_id:.*$", "", (tree / "agents" / "ppo.yml").read_text()) + f"\nenv_id: {env_id}\n")
        train.main(["--hyperparams", str(cfg), "-n", "98304", "--eval-freq", "0", "--checkpoint-freq", "0",
                    "--no-progress", "-v", "0", "-o", str(Path(tmp) / "run")])
        rate = json.loads((Path(tmp) / "run" / "metadata.json").read_text())["steps_per_second"]
elif what == "vector":
    from loco_env.threads import fixed_threads
    with fixed_threads(2):
        v = gym.make_vec(env_id, num_envs=256)
        v.reset(seed=0)
        acts = np.random.default_rng(0).uniform(-1, 1, (160, 256, 6)).astype(np.float32)
        for a in acts[:10]:
            v.step(a)
        v.reset(seed=0)
        t0 = time.perf_counter()
        for a in acts:
            v.step(a)
        rate = acts.shape[0] * 256 / (time.perf_counter() - t0)
else:
    e = gym.make(env_id)
    e.action_space.seed(0)
    acts = [e.action_space.sample() for _ in range(4000)]
    e.reset(seed=0)
    for a in acts[:100]:
        e.step(a)
    e.reset(seed=0)
    t0 = time.perf_counter()
    for a in acts:
        if any(e.step(a)[2:4]):
            e.reset()
    rate = len(acts) / (time.perf_counter() - t0)
print(json.dumps(rate))
'''


def measure(tree: Path, what: str, env_id: str) -> float:
    """One run of ``what`` in a fresh process importing ``tree``'s packages."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run([sys.executable, "-c", CHILD, str(tree), what, env_id], cwd=tree, env=env,
                         capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"{what} in {tree} failed:\n{out.stderr[-2000:]}")
    return float(json.loads(out.stdout.strip().splitlines()[-1]))


def checkout(rev: str, tmp: Path) -> Path:
    """The tree of ``rev``: this checkout for ``WORKTREE``, else a detached worktree under ``tmp``."""
    if rev == WORKTREE:
        return ROOT
    path = tmp / rev.replace("/", "_")
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-f", str(path), rev], check=True,
                   capture_output=True)
    return path


def summary(name: str, a: list[float], b: list[float]) -> list[str]:
    """Medians, bests and paired differences of the two trees' runs of one measurement."""
    d = [y - x for x, y in zip(a, b)]
    return [f"{name}: A median {statistics.median(a):,.0f}, best {max(a):,.0f}; "
            f"B median {statistics.median(b):,.0f}, best {max(b):,.0f}; "
            f"B − A median {statistics.median(d):+,.0f} ({statistics.median(d) / statistics.median(a) * 100:+.1f} %), "
            f"mean {statistics.fmean(d):+,.0f}; B faster in {sum(x > 0 for x in d)} of {len(d)} pairs"]


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("a", help="revision A (a commit, a branch, or WORKTREE)")
    ap.add_argument("b", nargs="?", default=WORKTREE, help=f"revision B (default {WORKTREE}: this checkout)")
    ap.add_argument("--what", nargs="+", choices=WHAT, default=["train"])
    ap.add_argument("--pairs", type=int, default=13)
    args = ap.parse_args(argv)
    if args.pairs < 1:
        raise ValueError(f"--pairs must be >= 1, got {args.pairs}")
    sys.path.insert(0, str(ROOT))
    from tools.perf import PLANTS
    env_id = PLANTS["v4"][0]
    lines = [f"A = {args.a}, B = {args.b}; {env_id}; {args.pairs} pairs, A then B in each"]
    with tempfile.TemporaryDirectory() as tmp:
        trees = [checkout(r, Path(tmp)) for r in (args.a, args.b)]
        try:
            for what in args.what:
                for t in trees:  # warm-up: numba compiles each tree once
                    measure(t, what, env_id)
                runs: list[list[float]] = [[], []]
                for k in range(args.pairs):
                    for i, t in enumerate(trees):
                        runs[i].append(measure(t, what, env_id))
                    print(f"{what} pair {k + 1}: {runs[0][-1]:,.0f} {runs[1][-1]:,.0f}", flush=True)
                lines += summary(what, *runs)
        finally:
            for t in trees:
                if t != ROOT:
                    subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(t)],
                                   capture_output=True)
    text = "\n".join(lines)
    print(text)
    return text


if __name__ == "__main__":
    main()
