"""Train PPO (stable-baselines3) on LocoTraction-v0, on the native batched env.

    python train.py                                   # defaults of agents/ppo.yml -> runs/ppo
    python train.py --timesteps 200000 --n-envs 16 --seed 3 --output runs/try
    python train.py --env-kwargs wear_weight=0.5 --params learning_rate=1e-4 gamma=0.99
    python train.py --resume runs/ppo/checkpoints/rl_model_1000000_steps.zip --timesteps 2000000

Flags follow RL-Zoo: total timesteps, number of envs, seed, env kwargs, hyperparameters
from a YAML file (``--hyperparams``; ``--params k=v`` overrides single entries), output
and TensorBoard directories, resume from a checkpoint.  The env copies run in one batched
kernel behind ``loco_env.sb3.SB3VecEnv``, wrapped in ``VecMonitor`` and ``VecNormalize``.
``EvalCallback`` evaluates on held-out scenario seeds (``agents/seeds.py``),
``CheckpointCallback`` saves the model with its normalisation statistics, and
TensorBoard gets the domain metrics (``domain/*``: tractive force, mass loss, creep, P/A).

Output directory: ``model.zip``, ``vecnormalize.pkl``, ``config.yaml`` (resolved),
``command.txt``, ``metadata.json`` (timesteps, seed, wall time, commit, machine),
``monitor.csv`` / ``eval.monitor.csv`` (episodes), ``evaluations.npz``, ``best/`` and
``checkpoints/``.  ``python -m agents.benchmark --agent DIR`` evaluates the result.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parent
DEFAULT_HYPERPARAMS = ROOT / "agents" / "ppo.yml"
# Entries of the YAML file that are not PPO keyword arguments.
NON_PPO_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "env_kwargs", "action_mode", "hyperparams_file")


def parse_kv(items: list[str] | None, what: str) -> dict[str, Any]:
    """``["a=1", "b=[64, 64]"]`` -> ``{"a": 1, "b": [64, 64]}`` (values parsed as YAML)."""
    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"{what}: expected key=value, got {item!r}")
        out[key.strip()] = yaml.safe_load(value)
    return out


def resolve_config(args: argparse.Namespace) -> dict[str, Any]:
    """Hyperparameters from the YAML file, overridden by ``--params`` and the flags."""
    path = Path(args.hyperparams)
    if not path.is_file():
        raise ValueError(f"--hyperparams {path}: no such file")
    cfg = yaml.safe_load(path.read_text()) or {}
    for key, value in parse_kv(args.params, "--params").items():
        if isinstance(value, dict) and isinstance(cfg.get(key), dict):
            cfg[key] = {**cfg[key], **value}
        else:
            cfg[key] = value
    if args.timesteps is not None:
        cfg["n_timesteps"] = args.timesteps
    if args.n_envs is not None:
        cfg["n_envs"] = args.n_envs
    cfg["env_kwargs"] = {**(cfg.get("env_kwargs") or {}), **parse_kv(args.env_kwargs, "--env-kwargs")}
    cfg["seed"] = args.seed
    for key in ("n_envs", "n_timesteps"):
        if not (isinstance(cfg.get(key), int) and cfg[key] >= 1):
            raise ValueError(f"{key} must be a positive integer, got {cfg.get(key)!r}")
    return cfg


def git_commit() -> str:
    try:
        sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                             check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               capture_output=True, text=True).stdout.strip()
        return sha + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def build_envs(cfg: dict[str, Any], out: Path, n_eval: int):
    """Training and evaluation VecEnvs: SB3VecEnv -> VecMonitor -> VecNormalize."""
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from agents.seeds import EVAL_SEED, check_train_seeds
    from agents.wrappers import ActionModeWrapper, check_action_mode
    from loco_env.sb3 import SB3VecEnv

    check_train_seeds(cfg["seed"], cfg["n_envs"])
    env_kwargs = cfg["env_kwargs"]
    norm = {"norm_obs": True, "norm_reward": True, "clip_obs": 10.0, **(cfg.get("normalize") or {})}
    mode = check_action_mode(cfg.get("action_mode", "absolute"))
    obs_kw = {k: env_kwargs[k] for k in ("privileged", "power_density_estimate") if k in env_kwargs}
    venv = SB3VecEnv(cfg["n_envs"], **env_kwargs)
    venv.seed(cfg["seed"])
    venv = VecMonitor(ActionModeWrapper(venv, mode, **obs_kw), str(out / "monitor.csv"),
                      info_keywords=("total_mass_loss",))
    venv = VecNormalize(venv, gamma=cfg.get("gamma", 0.99), **norm)
    eval_env = SB3VecEnv(n_eval, fixed_seed=EVAL_SEED, **env_kwargs)
    eval_env = VecMonitor(ActionModeWrapper(eval_env, mode, **obs_kw), str(out / "eval.monitor.csv"),
                          info_keywords=("total_mass_loss",))
    eval_env = VecNormalize(eval_env, training=False, norm_reward=False, norm_obs=norm["norm_obs"],
                            clip_obs=norm["clip_obs"])
    return venv, eval_env


def checkpoint_vecnormalize(checkpoint: Path) -> Path:
    """The statistics saved next to a model: ``model.zip`` -> ``vecnormalize.pkl`` or
    CheckpointCallback's ``rl_model_N_steps.zip`` -> ``rl_model_vecnormalize_N_steps.pkl``."""
    if checkpoint.is_dir():
        checkpoint = checkpoint / "model.zip"
    name = checkpoint.name
    if name.startswith("rl_model_") and name.endswith("_steps.zip"):
        pkl = checkpoint.with_name(name.replace("rl_model_", "rl_model_vecnormalize_").replace(".zip", ".pkl"))
    else:
        pkl = checkpoint.with_name("vecnormalize.pkl")
    if not checkpoint.is_file() or not pkl.is_file():
        raise ValueError(f"--resume {checkpoint}: needs the model zip and its statistics {pkl.name}")
    return pkl


def trained_action_mode(checkpoint: Path, default: str) -> str:
    """The action parameterisation a checkpoint was trained with (its run's config.yaml, next to
    ``model.zip`` or one level above ``checkpoints/``); ``default`` if there is none."""
    for d in ([checkpoint] if checkpoint.is_dir() else [checkpoint.parent, checkpoint.parent.parent]):
        cfg = d / "config.yaml"
        if cfg.is_file():
            return (yaml.safe_load(cfg.read_text()) or {}).get("action_mode", "absolute")
    return default


def train(args: argparse.Namespace) -> Path:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.callbacks import DomainMetricsCallback

    cfg = resolve_config(args)
    if args.resume and "action_mode" not in parse_kv(args.params, "--params"):
        cfg["action_mode"] = trained_action_mode(Path(args.resume), cfg.get("action_mode", "absolute"))
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(args.torch_threads)
    command = "python train.py " + " ".join(shlex.quote(a) for a in args.argv)
    (out / "command.txt").write_text(command + "\n")
    (out / "config.yaml").write_text(yaml.safe_dump({**cfg, "hyperparams_file": str(args.hyperparams)},
                                                    sort_keys=False))
    venv, eval_env = build_envs(cfg, out, args.eval_envs)
    ppo_kwargs = {k: v for k, v in cfg.items() if k not in NON_PPO_KEYS and k != "seed"}
    if args.resume:
        ckpt = Path(args.resume)
        pkl = checkpoint_vecnormalize(ckpt)
        venv = VecNormalize.load(str(pkl), venv.venv)
        model = PPO.load(str(ckpt / "model.zip" if ckpt.is_dir() else ckpt), env=venv,
                         tensorboard_log=args.tensorboard_log, device="cpu")
        print(f"resumed from {ckpt} at {model.num_timesteps} timesteps")
    else:
        model = PPO(cfg.get("policy", "MlpPolicy"), venv, seed=cfg["seed"], verbose=args.verbose,
                    tensorboard_log=args.tensorboard_log, device="cpu", **ppo_kwargs)
    n_envs = cfg["n_envs"]
    callbacks = [DomainMetricsCallback()]
    if args.eval_freq > 0:
        callbacks.append(EvalCallback(eval_env, n_eval_episodes=args.eval_envs,
                                      eval_freq=max(1, args.eval_freq // n_envs), log_path=str(out),
                                      best_model_save_path=str(out / "best"), deterministic=True,
                                      verbose=args.verbose))
    if args.checkpoint_freq > 0:
        callbacks.append(CheckpointCallback(save_freq=max(1, args.checkpoint_freq // n_envs),
                                            save_path=str(out / "checkpoints"), save_vecnormalize=True))
    t0 = time.perf_counter()
    model.learn(total_timesteps=cfg["n_timesteps"], callback=CallbackList(callbacks),
                progress_bar=not args.no_progress, reset_num_timesteps=not args.resume,
                tb_log_name=out.name)
    wall = time.perf_counter() - t0
    model.save(str(out / "model.zip"))
    venv.save(str(out / "vecnormalize.pkl"))
    names = venv.get_attr("observation_names")[0]
    scales = venv.get_attr("observation_scales")[0]
    meta = {
        "algorithm": "PPO", "timesteps": int(model.num_timesteps), "seed": cfg["seed"], "n_envs": n_envs,
        "wall_time_s": round(wall, 1), "steps_per_second": round(cfg["n_timesteps"] / wall, 1),
        "commit": git_commit(), "command": command, "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, torch threads {args.torch_threads}",
        "python": platform.python_version(), "env_kwargs": cfg["env_kwargs"], "observation_names": list(names),
        "observation_scales": [float(s) for s in scales],
        "resumed_from": str(args.resume) if args.resume else None,
        "action_mode": cfg.get("action_mode", "absolute"),
    }
    (out / "metadata.json").write_text(json.dumps(meta, indent=2) + "\n")
    venv.close()
    eval_env.close()
    print(f"trained {model.num_timesteps} timesteps in {wall:.0f} s ({meta['steps_per_second']:.0f} steps/s) "
          f"-> {out}")
    return out


def make_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--hyperparams", default=str(DEFAULT_HYPERPARAMS), help="YAML file (default agents/ppo.yml)")
    ap.add_argument("-p", "--params", nargs="*", metavar="KEY=VALUE", help="override hyperparameters")
    ap.add_argument("--env-kwargs", nargs="*", metavar="KEY=VALUE", help="LocoTraction-v0 keyword arguments")
    ap.add_argument("-n", "--timesteps", type=int, default=None, help="total timesteps (default: YAML)")
    ap.add_argument("--n-envs", type=int, default=None, help="batched env copies (default: YAML)")
    ap.add_argument("--seed", type=int, default=0, help="copy i of the training env gets seed + i")
    ap.add_argument("-o", "--output", default="runs/ppo", help="output directory")
    ap.add_argument("--tensorboard-log", default=None, help="TensorBoard directory (default: off)")
    ap.add_argument("--resume", default=None, help="checkpoint zip (or output dir) to continue from")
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
