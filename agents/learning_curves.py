"""Learning curves: held-out evaluation reward against timesteps, with the baselines as lines.

    python -m agents.learning_curves agents/zoo/ppo agents/zoo/ppo_seed1000 agents/zoo/ppo_seed2000 \\
        -o docs/figures/learning_curves.png --baselines wear_pi mat_pno fuzzy oracle planner
    python -m tools.warm_start_eval agents/zoo/ppo_teacher agents/zoo/ppo_teacher_seed* \\
        --teacher --curves docs/figures/learning_curves_ppo_teacher.png    # suite runs against their warm start

Each run's ``evaluations.npz`` (written by train.py's ``EvalCallback``: the deterministic policy on
the evaluation episodes, random scenarios seeded ``loco_env.suite.EVAL_SEED + i``) gives one line:
mean reward per env step against env steps.  With shared axles SB3 evaluates one episode per axle
agent; the six per-axle returns of a copy sum to its return, so the curve is 6 × the mean per-axle
return.  Each baseline is run on the same episodes (same seeds, same length) and drawn as a
horizontal line; the numbers go to ``<output>.csv`` too.  A run trained on a suite evaluates on the suite's
tuning episodes, not on the random scenarios: baselines are refused there; ``tools.warm_start_eval --curves``
draws the residual runs' common warm start instead (their model with the output layer zeroed, on the same
episodes; ``main``'s ``levels``).
"""
from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np
from tqdm import tqdm

from loco_env.rollout import rollout, steps_for
from loco_env.suite import EVAL_SEED
from loco_env.task import DEFAULTS


def run_curve(run: Path) -> tuple[np.ndarray, np.ndarray]:
    """(env steps, mean reward per env step) of a train.py run directory."""
    meta = json.loads((run / "metadata.json").read_text())
    d = np.load(run / "evaluations.npz")
    shared = bool((meta.get("residual") or {}).get("shared_axles"))
    per = 6 if shared else 1
    lengths = d["ep_lengths"].mean(axis=1)
    return d["timesteps"] // per, d["results"].mean(axis=1) * per / lengths


def baseline_level(name: str, episodes: int, steps: int | None = None, env_kwargs: dict | None = None) -> float:
    """Mean reward per step of baseline ``name`` on the evaluation episodes train.py uses (on the
    env ``env_kwargs``, the runs' own; ``steps`` default: one default episode at that env's period)."""
    import baselines
    steps = steps_for(DEFAULTS.episode_duration, env_kwargs) if steps is None else steps
    with tqdm(total=steps, desc=name, leave=False) as bar:
        rec = rollout([lambda env: baselines.make(name, env)], [EVAL_SEED + i for i in range(episodes)], steps,
                      env_kwargs={**(env_kwargs or {}), "privileged": True}, progress=lambda t: bar.update(1))
    return float(rec["reward"].sum(axis=0).mean() / steps)


def _config(run: Path) -> dict:
    """The run's resolved config (``training.run_config``'s config.yaml), ``{}`` without one."""
    import yaml

    from agents.training import run_config
    path = run_config(run)
    return (yaml.safe_load(path.read_text()) or {}) if path is not None else {}


def check_baselines(runs: list[Path], names: list[str]) -> list[str]:
    """``names``, unless a run evaluated on a suite's episodes (``ValueError``: the baselines' levels are
    measured on the random scenarios, another set of episodes)."""
    suite_runs = [str(r) for r in runs if _config(r).get("suite")]
    if names and suite_runs:
        raise ValueError(f"runs {suite_runs} evaluate on their suite's tuning episodes, not the random scenarios the "
                         f"baselines {names} are run on: pass --baselines with no names (their warm start: tools.warm_start_eval --curves)")
    return list(names)


def run_bases(runs: list[Path]) -> dict[str, str]:
    """Each run's residual base (``ValueError`` if one is not a residual run)."""
    bases = {str(r): (_config(r).get("residual") or {}).get("base") for r in runs}
    if None in bases.values():
        raise ValueError(f"a warm start needs residual runs, got bases {bases}")
    return bases


def warm_start_base(runs: list[Path]) -> str:
    """The residual base the runs share (``ValueError`` if one is not a residual run or they differ)."""
    bases = {str(r): (_config(r).get("residual") or {}).get("base") for r in runs}
    if None in bases.values() or len(set(bases.values())) != 1:
        raise ValueError(f"a warm start needs residual runs on one base, got {bases}")
    return next(iter(bases.values()))


def main(argv: list[str] | None = None, levels: dict[str, float] | None = None) -> None:
    """The command line; ``levels``: more horizontal lines (name: mean reward per step on the runs' own
    evaluation episodes, e.g. their warm start)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("runs", nargs="+", type=Path, help="train.py output directories")
    ap.add_argument("-o", "--output", type=Path, required=True, help="figure (.png); numbers in the same name .csv")
    ap.add_argument("--baselines", nargs="*", default=["wear_pi", "mat_pno", "fuzzy", "pi_creep", "oracle"])
    ap.add_argument("--eval-envs", type=int, default=16, help="evaluation episodes (train.py's --eval-envs)")
    args = ap.parse_args(argv)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    curves = {r.name: run_curve(r) for r in args.runs}
    env_kwargs = [json.loads((r / "metadata.json").read_text()).get("env_kwargs", {}) for r in args.runs]
    if any(kw != env_kwargs[0] for kw in env_kwargs):
        raise ValueError(f"the runs were trained on different envs {env_kwargs}: one figure compares one env")
    levels = {**{b: baseline_level(b, args.eval_envs, env_kwargs=env_kwargs[0]) for b in
                 check_baselines(args.runs, args.baselines)}, **(levels or {})}
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, (x, y) in curves.items():
        ax.plot(x / 1e6, y, marker="o", label=name)
    styles = ["--", ":", "-."]
    for k, (name, v) in enumerate(levels.items()):
        ax.axhline(v, ls=styles[k % 3], lw=1, color=f"C{(k + len(curves)) % 10}", label=f"{name} {v:.4f}")
    ax.set_xlabel("env steps (millions)")
    ax.set_ylabel("held-out eval reward per step")
    from agents.training import evaluation_episodes
    cfg = _config(args.runs[0])
    n_eval = evaluation_episodes(cfg, args.eval_envs)
    ax.set_title(f"Evaluation during training: {n_eval} " + (f"tuning episodes of suite {cfg['suite']['version']}"
                 if cfg.get("suite") else f"random scenarios, seeds {EVAL_SEED}+"))
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    args.output.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.output, dpi=110)
    with open(args.output.with_suffix(".csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["series", "env_steps", "eval_reward_per_step"])
        for name, (x, y) in curves.items():
            w.writerows([name, int(a), f"{b:.5f}"] for a, b in zip(x, y))
        w.writerows([name, "", f"{v:.5f}"] for name, v in levels.items())
    print(f"wrote {args.output} and {args.output.with_suffix('.csv')}")


if __name__ == "__main__":
    main()
