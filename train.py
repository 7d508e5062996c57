"""Train the learned controller: by default PPO from each seed's distilled student (agents/ppo_fresh.yml).

    python train.py                                   # agents/ppo_fresh.yml -> runs/train (the shipped `ppo_fresh`)
    python train.py --seed 1000 -o runs/ppo_fresh_s1000  # from the student `distilled_v2_fresh_seed1000`
    python train.py --hyperparams agents/ppo_teacher.yml  # the default before it, every seed from `distilled_v2`
    python train.py --hyperparams agents/ppo_anchored.yml # the one before that, anchored to the student
    python train.py --hyperparams agents/distill_v2_fresh.yml --seed S  # the students it starts from
    python train.py --hyperparams agents/distill_v2.yml   # the students before them (`distilled_v2`)
    python train.py --hyperparams agents/ppo_v2.yml   # the same PPO without the anchor (issue 41, row G)
    python train.py --hyperparams agents/ppo.yml      # PPO (stable-baselines3) on the native batched env
    python train.py --hyperparams agents/ppo.yml --timesteps 200000 --n-envs 16 --seed 3 --output runs/try
    python train.py --hyperparams agents/ppo.yml --env-kwargs wear_weight=0.5 --params learning_rate=1e-4
    python train.py --resume runs/ppo/checkpoints/rl_model_1000000_steps.zip --timesteps 2000000
    python train.py --resume runs/train               # after a crash: continue the run to its target

The default (``algo: anchored_ppo``, ``agents/anchored_ppo.py``): PPO on suite v2's training seeds
(LocoTraction-v4, all families) as a per-axle residual on a shipped student (``student_per_seed``: seed 0 from
``distilled_v2_fresh``, seed S from ``distilled_v2_fresh_seedS``; the residual's zero is the student, where
training starts), with an asymmetric critic (privileged true μ0 for the critic, only
measurements for the actor) and PPO's loss plus ``anchor_coef`` · mean (μ − r*)² pulling the policy's mean to the
oracle's residual r* (``anchor_target: oracle``: the correction that would set the privileged oracle's creep target,
read from the privileged training env only).
``--hyperparams agents/distill_v2_fresh.yml`` (``algo: distill``, ``agents/distill.py``): the DAgger distillation of
the privileged oracle's creep targets that made the students (fresh training episodes every round); ``--seed`` offsets its training episodes in each
family's seed block.  Without ``--hyperparams``, ``--resume`` takes the checkpoint's own run config
(its config.yaml), else agents/ppo.yml, and without ``--seed`` the seed that run recorded.

Flags follow RL-Zoo: total timesteps, number of envs, seed, env kwargs, hyperparameters
from a YAML file (``--hyperparams``; ``--params k=v`` overrides single entries), output
and TensorBoard directories, resume from a checkpoint.  The env copies run in one batched
kernel behind ``loco_env.sb3.SB3VecEnv``, wrapped in ``VecMonitor`` and ``VecNormalize``.
``EvalCallback`` evaluates on held-out scenario seeds (``loco_env/suite.py``),
``AtomicCheckpoint`` saves the model with its normalisation statistics (each file written to a
temporary name, then renamed, statistics first, so a kill during a save never leaves a corrupt
or half checkpoint; ``--resume RUN_DIR`` continues a killed run from its last checkpoint, into
the same directory, up to its original target, losing at most one checkpoint interval), and
TensorBoard gets the domain metrics (``domain/*``: tractive force, mass loss, creep, P/A).

Output directory: ``model.zip``, ``vecnormalize.pkl``, ``config.yaml`` (resolved),
``command.txt``, ``metadata.json`` (timesteps, seed, wall time, commit, machine),
``monitor.csv`` / ``eval.monitor.csv`` (episodes), ``evaluations.npz``, ``best/`` and
``checkpoints/``.  ``python -m agents.benchmark --agent DIR`` evaluates the result.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from agents.training import DEFAULT_HYPERPARAMS, DEFAULT_SEED, DISTILL_HYPERPARAMS, OUTPUT_DEFAULT, recorded_path, train


def make_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--hyperparams", default=str(DEFAULT_HYPERPARAMS), help=f"YAML file (default {recorded_path(DEFAULT_HYPERPARAMS)}; "
                    f"the distillation: {recorded_path(DISTILL_HYPERPARAMS)}; other PPO: agents/ppo_anchored.yml, "
                    "agents/ppo_teacher.yml, agents/ppo_v2.yml, agents/ppo.yml)")
    ap.add_argument("-p", "--params", nargs="*", metavar="KEY=VALUE", help="override hyperparameters")
    ap.add_argument("--env-kwargs", nargs="*", metavar="KEY=VALUE", help="LocoTraction-v0 keyword arguments")
    ap.add_argument("-n", "--timesteps", type=int, default=None, help="total timesteps (default: YAML)")
    ap.add_argument("--n-envs", type=int, default=None, help="batched env copies (default: YAML)")
    ap.add_argument("--seed", type=int, default=None, help="copy i of the training env gets seed + i (default "
                    f"{DEFAULT_SEED}; with --resume the seed the checkpoint's run recorded)")
    ap.add_argument("-o", "--output", default=OUTPUT_DEFAULT, help="output directory")
    ap.add_argument("--tensorboard-log", default=None, help="TensorBoard directory (default: off)")
    ap.add_argument("--resume", default=None, help="checkpoint zip, finished run directory (its model.zip), or a "
                    "killed run directory (its last complete checkpoint, continued to the run's target); without --hyperparams "
                    "the checkpoint's own run config")
    ap.add_argument("--eval-freq", type=int, default=500_000, help="timesteps between evaluations (0: off)")
    ap.add_argument("--eval-envs", type=int, default=16, help="held-out evaluation episodes")
    ap.add_argument("--checkpoint-freq", type=int, default=1_000_000, help="timesteps between checkpoints")
    ap.add_argument("--torch-threads", type=int, default=1, help="torch CPU threads (the env uses the others)")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    ap.add_argument("-v", "--verbose", type=int, default=1)
    return ap


def main(argv: list[str] | None = None) -> Path:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = make_parser().parse_args(argv)
    args.argv = argv
    return train(args)


if __name__ == "__main__":
    main()
