"""What ``train.py`` runs: configs, the training and evaluation VecEnvs, the model, callbacks,
checkpoints and the training loop (``train``).  ``train.py`` is the command line around it;
``agents.sweep`` and ``agents.rllib`` build their trials from the same blocks.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import subprocess
import time
from pathlib import Path
from typing import Any

import yaml

from agents.kv import parse_kv

ROOT = Path(__file__).resolve().parents[1]  # the repository (agents/ppo.yml, git)
DEFAULT_HYPERPARAMS = ROOT / "agents" / "ppo_fresh.yml"  # train.py's default: PPO from each seed's own student, anchored to the oracle (issue 41)
DISTILL_HYPERPARAMS = ROOT / "agents" / "distill_v2_fresh.yml"  # the distilled students, the default's warm starts
DISTILL_V1_HYPERPARAMS = ROOT / "agents" / "distill.yml"  # the suite v1 students it supersedes
PPO_HYPERPARAMS = ROOT / "agents" / "ppo.yml"          # PPO (stable-baselines3) on the residual


def recorded_path(path) -> str:
    """``path`` as a run records it: relative to the repository when inside it (no machine's paths in a
    shipped config), else as given."""
    p = Path(path).resolve()
    return str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else str(path)
OUTPUT_DEFAULT = "runs/train"
DEFAULT_SEED = 0  # --seed when not given (a resumed run: the seed its config records)
MONITOR_INFO_KEYS = ("total_mass_loss",)  # the info entries VecMonitor adds to each episode's row of monitor.csv
# Entries of the YAML file that are not keyword arguments of the algorithm (PPO, RecurrentPPO, TQC).
NON_PPO_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "env_id", "env_kwargs", "action_mode", "residual", "critic_warmup",
                "hyperparams_file", "algo", "frame_stack", "bc", "suite", "asymmetric_critic")


def seed_student(base: Any, seed: int) -> str:
    """The residual base of seed ``seed`` under ``student_per_seed: true``: base ``"student:NAME"`` is the shipped
    student NAME for seed 0 and ``NAME_seed<seed>`` for any other (the zoo's names of one config's seeds), so each
    PPO seed starts from the student of its own seed; ``ValueError`` for a base that names no student, or a seed
    whose student is not shipped (saying how to train it)."""
    from agents.residual import STUDENT
    if not (isinstance(base, str) and base.startswith(STUDENT)):
        raise ValueError(f"student_per_seed needs a residual base 'student:<agent>', not {base!r}")
    name = base if seed == 0 else f"{base}_seed{seed}"
    from agents import student_directory
    try:
        student_directory(name[len(STUDENT):])
    except ValueError:
        trained = recorded_path(DISTILL_HYPERPARAMS)
        raise ValueError(f"student_per_seed: seed {seed} starts from the student {name[len(STUDENT):]!r}, which is not "
                         f"shipped; train it (python train.py --hyperparams {trained} --seed {seed} -o runs/student_s{seed}) "
                         f"and pass -p student_per_seed=false 'residual={{base: \"student:runs/student_s{seed}\"}}', "
                         f"or start from the seed-0 student with -p student_per_seed=false") from None
    return name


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
    if cfg.get("suite") is not None:
        from agents.suite_env import SUITE_VERSIONS, check_suite
        cfg["suite"] = check_suite(cfg["suite"])
        version = SUITE_VERSIONS[cfg["suite"]["version"]]
        if cfg.get("env_id") not in (None, version):
            raise ValueError(f"suite {cfg['suite']['version']} runs on {version}, not env_id {cfg['env_id']!r}")
        cfg["env_id"] = version
        if "scenario" in cfg["env_kwargs"]:
            raise ValueError("suite training: the families choose the scenarios; drop env_kwargs scenario")
    resolve_env(cfg)
    cfg["seed"] = DEFAULT_SEED if args.seed is None else args.seed
    per_seed = cfg.pop("student_per_seed", False)
    if not isinstance(per_seed, bool):
        raise ValueError(f"student_per_seed {per_seed!r}: must be true or false")
    if per_seed:  # recorded resolved: config.yaml names the student this seed started from
        cfg["residual"] = {**(cfg.get("residual") or {}),
                           "base": seed_student((cfg.get("residual") or {}).get("base"), cfg["seed"])}
    for key in ("n_envs", "n_timesteps"):
        if not (isinstance(cfg.get(key), int) and cfg[key] >= 1):
            raise ValueError(f"{key} must be a positive integer, got {cfg.get(key)!r}")
    from agents.algorithms import DEFAULT_ALGORITHM, DEFAULT_FRAME_STACK, check_algorithm, check_frame_stack, settings
    algo, stack = settings(cfg)
    cfg["algo"], cfg["frame_stack"] = check_algorithm(algo), check_frame_stack(stack)
    for key in ("anchor_coef", "anchor_target"):
        if key in cfg and cfg["algo"] != "anchored_ppo":
            raise ValueError(f"{key} {cfg[key]!r}: only for algo 'anchored_ppo', not {cfg['algo']!r}")
    if "anchor_coef" in cfg:
        from agents.anchored_ppo import check_anchor_coef
        check_anchor_coef(cfg["anchor_coef"])
    policy = cfg.get("policy")
    if policy is not None and cfg["algo"] == "recurrent_ppo" and "Lstm" not in str(policy):
        raise ValueError(f"algo 'recurrent_ppo' with policy {policy!r}: give a recurrent policy "
                         "(policy=MlpLstmPolicy)")
    if cfg.get("bc") is not None:
        from agents.bc import check_bc
        cfg["bc"] = check_bc(cfg["bc"], cfg.get("action_mode", "absolute"))
        if (cfg["algo"], cfg["frame_stack"]) != (DEFAULT_ALGORITHM, DEFAULT_FRAME_STACK):
            raise ValueError("bc warm-starts PPO without a frame stack")
    if (cfg.get("residual") or {}).get("shared_axles") and (cfg["frame_stack"] > 1 or cfg["algo"] == "recurrent_ppo"):
        raise ValueError("residual shared_axles (one policy per axle) takes no frame_stack or recurrent_ppo")
    check_asymmetric(cfg)
    if "anchor_target" in cfg:
        check_teacher(cfg)  # after check_asymmetric, which makes the env privileged
    return cfg


def teacher_labels(cfg: dict[str, Any]) -> bool:
    """Whether the training env labels each step with the oracle's residual (``anchor_target: oracle``)."""
    return cfg.get("anchor_target") == "oracle"


def check_teacher(cfg: dict[str, Any]) -> None:
    """``anchor_target`` (``agents.anchored_ppo.ANCHOR_TARGETS``); ``oracle`` reads the oracle's creep target
    from the privileged env during training: a residual on a student (``residual.base: student:<agent>``), one
    policy for the six axles together, on the privileged env; ``ValueError`` naming what is missing."""
    from agents.anchored_ppo import check_anchor_target
    from agents.residual import is_student
    check_anchor_target(cfg["anchor_target"])
    if not teacher_labels(cfg):
        return
    res = cfg.get("residual") or {}
    if cfg.get("action_mode") != "residual" or not is_student(res.get("base")):
        raise ValueError("anchor_target 'oracle': needs action_mode residual on a student base "
                         f"(residual.base student:<agent>), not {cfg.get('action_mode')!r} / {res.get('base')!r}")
    if res.get("shared_axles"):
        raise ValueError("anchor_target 'oracle' with residual shared_axles: not supported")
    if not cfg["env_kwargs"].get("privileged"):
        raise ValueError("anchor_target 'oracle' reads the true rail: train with asymmetric_critic true "
                         "(the privileged env) or env_kwargs privileged=true")


def check_asymmetric(cfg: dict[str, Any]) -> None:
    """``asymmetric_critic`` (default false; ``agents/asymmetric.py``): PPO whose actor reads the measured
    columns and the action mode's own (the residual's ``extra_names()``), by name, and whose critic reads the
    privileged observation too; sets ``env_kwargs["privileged"]`` (training and evaluation envs).  ``ValueError``
    for a setting it cannot honour (another algorithm or policy, behaviour cloning, a layout without a name per
    column: ``agents.asymmetric.policy_observation_names``)."""
    flag = cfg.get("asymmetric_critic", False)
    if not isinstance(flag, bool):
        raise ValueError(f"asymmetric_critic {flag!r}: must be true or false")
    if not flag:
        return
    from agents.algorithms import PPO_VARIANTS
    if cfg["algo"] not in PPO_VARIANTS:
        raise ValueError(f"asymmetric_critic: PPO's policy (AsymmetricActorCriticPolicy), algo one of "
                         f"{list(PPO_VARIANTS)}, not {cfg['algo']!r}")
    if cfg.get("policy") not in (None, "MlpPolicy"):
        raise ValueError(f"asymmetric_critic brings its own policy (AsymmetricActorCriticPolicy); drop policy "
                         f"{cfg['policy']!r}")
    if cfg.get("bc") is not None:
        raise ValueError("asymmetric_critic with bc (behaviour cloning): not supported")
    _policy_names(cfg, [])  # ValueError where the layout has no name per column
    if cfg["env_kwargs"].get("privileged", True) is not True:
        raise ValueError("asymmetric_critic trains on the privileged env (its critic reads true_mu0_1..6): drop "
                         f"env_kwargs privileged={cfg['env_kwargs']['privileged']!r}")
    cfg["env_kwargs"]["privileged"] = True


def _policy_names(cfg: dict[str, Any], env_names) -> list[str]:
    """``agents.asymmetric.policy_observation_names`` of a config's policy on an env observing ``env_names``."""
    from agents.asymmetric import policy_observation_names
    mode = cfg.get("action_mode", "absolute")
    shared = mode == "residual" and bool((cfg.get("residual") or {}).get("shared_axles"))
    return policy_observation_names(env_names, mode, shared, cfg.get("frame_stack", 1))


def asymmetric_names(cfg: dict[str, Any], venv) -> tuple[list[str], list[str]]:
    """(names of the policy's observation columns, names of the actor's inputs among them) of an
    ``asymmetric_critic`` run on ``venv``."""
    from agents.asymmetric import measured_names
    names = _policy_names(cfg, venv.get_attr("observation_names")[0])
    return names, measured_names(names, cfg["env_kwargs"].get("power_density_estimate", True))


def resolve_env(cfg: dict[str, Any]) -> dict[str, Any]:
    """Set ``cfg["env_id"]`` (default: the latest version — the shipped zoo configs name none) and put that
    version's arguments (``loco_env.versions``) under ``cfg["env_kwargs"]``; returns ``cfg``."""
    from loco_env.versions import BENCHMARK_ENV_ID, version_kwargs
    cfg["env_id"] = cfg.get("env_id") or BENCHMARK_ENV_ID
    cfg["env_kwargs"] = {**version_kwargs(cfg["env_id"]), **(cfg.get("env_kwargs") or {})}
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


def evaluation_episodes(cfg: dict[str, Any], n_eval: int) -> int:
    """The evaluation episodes of a run asked for ``n_eval`` (``--eval-envs``): on a suite at least two per
    family (a family's scenarios alternate)."""
    return max(n_eval, 2 * len(cfg["suite"]["families"])) if cfg.get("suite") else n_eval


def build_envs(cfg: dict[str, Any], out: Path, n_eval: int):
    """Training and evaluation VecEnvs: SB3VecEnv -> VecMonitor -> VecNormalize."""
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from agents.axle_policy import AxleVecEnv
    from agents.residual import ResidualVecWrapper, check_residual, residual_args
    from loco_env.suite import EVAL_SEED, check_train_seeds
    from agents.wrappers import ActionModeWrapper, check_action_mode
    from agents.callbacks import DomainMetricsCallback
    from loco_env.sb3 import SB3VecEnv

    if not cfg.get("suite"):
        check_train_seeds(cfg["seed"], cfg["n_envs"])
    env_kwargs = cfg["env_kwargs"]
    norm = {"norm_obs": True, "norm_reward": True, "clip_obs": 10.0, **(cfg.get("normalize") or {})}
    mode = check_action_mode(cfg.get("action_mode", "absolute"))
    obs_kw = {k: env_kwargs[k] for k in ("privileged", "power_density_estimate") if k in env_kwargs}
    # the per-copy info entries that training reads (the domain metrics, VecMonitor's mass loss; the shared
    # axles' rewards): a dict of every key per copy and step was ~5 % of a PPO run under cProfile
    readers = [DomainMetricsCallback.INFO_KEYS, MONITOR_INFO_KEYS]
    if mode == "residual":
        res_kw = check_residual(cfg.get("residual"))
        cfg["residual"] = res_kw
        shared = res_kw["shared_axles"]
        if shared:
            readers.append(AxleVecEnv.INFO_KEYS)

        def action_map(v, teacher: bool = False):
            if shared:
                return AxleVecEnv(v, **residual_args(res_kw))
            return ResidualVecWrapper(v, **residual_args(res_kw), teacher=teacher)
    else:
        def action_map(v, teacher: bool = False):
            return ActionModeWrapper(v, mode, **obs_kw)
    # the training copies carry the oracle's residual in their infos (anchor_target oracle); evaluation needs none
    train_map = (lambda v: action_map(v, teacher=True)) if teacher_labels(cfg) else action_map
    info_keys = tuple(dict.fromkeys(k for keys in readers for k in keys))  # in order, each once
    if cfg.get("suite"):  # the suite's families side by side, on their training / tuning seeds
        from agents.suite_env import suite_vec_env
        venv = suite_vec_env(cfg["suite"], cfg["n_envs"], "train", env_kwargs, info_keys, train_map, fixed=False)
        n_eval = evaluation_episodes(cfg, n_eval)
        eval_env = suite_vec_env(cfg["suite"], n_eval, "tune", env_kwargs, info_keys, action_map, fixed=True)
    else:
        venv = train_map(SB3VecEnv(cfg["n_envs"], info_keys=info_keys, **env_kwargs))
        eval_env = action_map(SB3VecEnv(n_eval, info_keys=info_keys, fixed_seed=EVAL_SEED, **env_kwargs))
    venv.seed(cfg["seed"])
    venv = VecMonitor(venv, str(out / "monitor.csv"), info_keywords=MONITOR_INFO_KEYS)
    venv = VecNormalize(venv, gamma=cfg.get("gamma", 0.99), **norm)
    eval_env = VecMonitor(eval_env, str(out / "eval.monitor.csv"), info_keywords=MONITOR_INFO_KEYS)
    eval_env = VecNormalize(eval_env, training=False, norm_reward=False, norm_obs=norm["norm_obs"],
                            clip_obs=norm["clip_obs"])
    return venv, eval_env


def build_model(cfg: dict[str, Any], venv, verbose: int = 0, tensorboard_log: str | None = None):
    """A fresh model of the config's ``algo`` (default SB3 PPO) for ``venv`` with the config's
    keyword arguments and seed."""
    from agents.algorithms import algorithm_class, default_policy, settings
    algo = settings(cfg)[0]
    kwargs = {k: v for k, v in cfg.items() if k not in NON_PPO_KEYS and k != "seed"}
    policy = cfg.get("policy", default_policy(algo))
    if cfg.get("asymmetric_critic"):  # the actor on its columns of the (privileged) observation, chosen by name
        from agents.asymmetric import AsymmetricActorCriticPolicy, actor_columns
        policy = AsymmetricActorCriticPolicy
        kwargs["policy_kwargs"] = {**(kwargs.get("policy_kwargs") or {}),
                                   "actor_columns": actor_columns(*asymmetric_names(cfg, venv))}
    return algorithm_class(algo)(policy, venv, seed=cfg["seed"], verbose=verbose,
                                 tensorboard_log=tensorboard_log, device="cpu", **kwargs)


def config_callbacks(cfg: dict[str, Any], per: int) -> list:
    """Callbacks a config asks for: ``critic_warmup`` (env steps with the policy held fixed, the value
    network learning alone; ``per`` SB3 agents per env copy)."""
    from agents.algorithms import is_on_policy, settings
    from agents.callbacks import CriticWarmup
    if cfg.get("critic_warmup") and not is_on_policy(settings(cfg)[0]):
        raise ValueError(f"critic_warmup {cfg['critic_warmup']!r}: only for the on-policy algorithms (PPO, "
                         f"RecurrentPPO), not algo {cfg['algo']!r}")
    return [CriticWarmup(int(cfg["critic_warmup"]) * per)] if cfg.get("critic_warmup") else []


def run_metadata(cfg: dict[str, Any], venv) -> dict[str, Any]:
    """What ``agents.load`` needs besides the model: observation names and scales, action mode,
    algorithm and frame stack; with ``asymmetric_critic`` the names of the actor's inputs (the loader reads
    them by name on any env)."""
    from agents.algorithms import settings
    asym = {"asymmetric_critic": True, "actor_observation_names": asymmetric_names(cfg, venv)[1]} \
        if cfg.get("asymmetric_critic") else {}
    return {"env_kwargs": cfg["env_kwargs"], "observation_names": list(venv.get_attr("observation_names")[0]),
            "observation_scales": [float(s) for s in venv.get_attr("observation_scales")[0]],
            "action_mode": cfg.get("action_mode", "absolute"),
            **dict(zip(("algo", "frame_stack"), settings(cfg))),
            **({"residual": cfg["residual"]} if cfg.get("action_mode") == "residual" else {}), **asym}


def _atomic(save, path: Path) -> None:
    """``save(tmp)`` then rename to ``path``: readers see the old file or the complete new one."""
    tmp = path.with_name(path.name + ".tmp")
    save(tmp)
    os.replace(tmp, path)


def make_checkpoint_callback(save_freq: int, save_path: Path):
    """SB3 callback: every ``save_freq`` calls write ``rl_model_vecnormalize_N_steps.pkl`` and then
    ``rl_model_N_steps.zip`` atomically (the zip's presence marks a complete checkpoint)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class AtomicCheckpoint(BaseCallback):
        def _on_step(self) -> bool:
            if self.n_calls % save_freq == 0:
                save_path.mkdir(parents=True, exist_ok=True)
                n = self.num_timesteps
                env = self.model.get_vec_normalize_env()
                if env is not None:
                    _atomic(lambda t: env.save(str(t)), save_path / f"rl_model_vecnormalize_{n}_steps.pkl")
                # SB3 appends ".zip" to a name without it: save under "<tmp>.zip", then rename
                zip_path = save_path / f"rl_model_{n}_steps.zip"
                tmp = zip_path.with_name(zip_path.stem + ".tmp.zip")
                self.model.save(str(tmp))
                os.replace(tmp, zip_path)
            return True

    return AtomicCheckpoint()


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The newest complete checkpoint of a run directory (zip and statistics both present)."""
    ckpts = []
    for z in (run_dir / "checkpoints").glob("rl_model_*_steps.zip"):
        try:
            n = int(z.stem.split("_")[2])
        except (IndexError, ValueError):
            continue
        if z.with_name(f"rl_model_vecnormalize_{n}_steps.pkl").is_file():
            ckpts.append((n, z))
    return max(ckpts)[1] if ckpts else None


def resolve_resume(resume: str) -> tuple[Path, bool]:
    """(checkpoint to load, whether it continues a run to its own target).  A run directory
    without ``model.zip`` (a killed run) resumes from its latest complete checkpoint."""
    path = Path(resume)
    if path.is_dir() and not (path / "model.zip").is_file():
        ckpt = latest_checkpoint(path)
        if ckpt is None:
            raise ValueError(f"--resume {path}: no model.zip and no complete checkpoint in {path / 'checkpoints'}")
        return ckpt, True
    return path, False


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


def trained_settings(checkpoint: Path) -> dict[str, Any]:
    """How a checkpoint acts, learns and remembers (``action_mode``, ``algo``, ``frame_stack``; the
    defaults where an older run's config.yaml lacks them), from its run's config.yaml next to
    ``model.zip`` or one level above ``checkpoints/``; ``{}`` if there is none."""
    cfg = run_config(checkpoint)
    if cfg is None:
        return {}
    from agents.algorithms import settings
    saved = yaml.safe_load(cfg.read_text()) or {}
    algo, stack = settings(saved)
    return {"action_mode": saved.get("action_mode", "absolute"), "algo": algo, "frame_stack": stack}


def run_config(checkpoint: Path) -> Path | None:
    """The config.yaml of the run a checkpoint belongs to: next to ``model.zip`` (``checkpoint`` a run
    directory or its model) or one level above ``checkpoints/``; ``None`` if there is none."""
    for d in ([checkpoint] if checkpoint.is_dir() else [checkpoint.parent, checkpoint.parent.parent]):
        if (d / "config.yaml").is_file():
            return d / "config.yaml"
    return None


def check_distill_env(cfg: dict[str, Any]) -> str:
    """The env id of an ``algo: distill`` config: its ``distill`` block's suite's (``loco_env.suite.SUITES``,
    default v1); ``ValueError`` on other top-level keys or an ``env_id`` of another version."""
    from agents.distill import DEFAULTS
    from loco_env.suite import suite_spec
    unknown = set(cfg) - {"algo", "env_id", "distill"}
    if unknown:
        raise ValueError(f"algo 'distill' takes only the keys algo, env_id, distill; got {sorted(unknown)}")
    suite = (cfg.get("distill") or {}).get("suite", DEFAULTS["suite"])
    env_id = suite_spec(suite).env_id
    if cfg.get("env_id", env_id) != env_id:
        raise ValueError(f"algo 'distill' trains on suite {suite}'s {env_id}, not env_id {cfg['env_id']!r}")
    return env_id


def train_distilled(args: argparse.Namespace, cfg: dict[str, Any]) -> Path:
    """``algo: distill`` (``agents/distill.py``): the config's ``distill`` block, the run's seed, its output."""
    from agents.distill import train as distill_train
    check_distill_env(cfg)
    if args.params or args.env_kwargs or args.resume or args.timesteps or args.n_envs:
        raise ValueError("algo 'distill': set its entries in the YAML's distill block (python -m agents.distill -p "
                         "KEY=VALUE for one-off changes); --params, --env-kwargs, --resume, -n and --n-envs are PPO's")
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    (out / "command.txt").write_text("python train.py " + " ".join(shlex.quote(a) for a in args.argv) + "\n")
    (out / "config.yaml").write_text(yaml.safe_dump({**cfg, "seed": args.seed,
                                                     "hyperparams_file": recorded_path(args.hyperparams)}, sort_keys=False))
    commit = git_commit()
    distill_train({**(cfg.get("distill") or {}), "seed": args.seed}, out, progress=not args.no_progress)
    meta = json.loads((out / "metadata.json").read_text())
    meta.update({"commit": commit, "command": (out / "command.txt").read_text().strip(), "seed": args.seed,
                 "python": platform.python_version()})
    (out / "metadata.json").write_text(json.dumps(meta, indent=2) + "\n")
    print(f"distilled in {meta['wall_time_s']:.0f} s -> {out}")
    return out


def resume_arguments(args: argparse.Namespace) -> tuple[Path | None, bool]:
    """(the checkpoint to resume, whether a killed run continues) for ``--resume``, (None, False) without it; fills
    what the command line left out from the checkpoint's own run: ``--hyperparams`` (its config, else
    agents/ppo.yml), ``--seed`` (the seed it recorded, else ``DEFAULT_SEED``) and a continued run's output."""
    run_dir = Path(args.resume) if args.resume else None
    resume, continue_run = resolve_resume(args.resume) if args.resume else (None, False)
    saved_path = run_config(run_dir if continue_run else resume) if resume is not None else None
    if resume is not None and args.hyperparams == str(DEFAULT_HYPERPARAMS):  # no --hyperparams given
        args.hyperparams = str(saved_path or PPO_HYPERPARAMS)
    if args.seed is None and saved_path is not None:  # no --seed given: the seed the checkpoint's run recorded
        args.seed = (yaml.safe_load(saved_path.read_text()) or {}).get("seed")
    if args.seed is None:
        args.seed = DEFAULT_SEED
    if continue_run and args.output == OUTPUT_DEFAULT:
        args.output = str(run_dir)
    return resume, continue_run


def train(args: argparse.Namespace) -> Path:
    import torch
    from stable_baselines3.common.callbacks import CallbackList, EvalCallback
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.algorithms import algorithm_class, stack_frames
    from agents.callbacks import DomainMetricsCallback

    resume, continue_run = resume_arguments(args)
    run_dir = Path(args.resume) if args.resume else None
    raw = yaml.safe_load(Path(args.hyperparams).read_text()) if Path(args.hyperparams).is_file() else {}
    if (raw or {}).get("algo") == "distill":
        return train_distilled(args, raw)
    cfg = resolve_config(args)
    if resume is not None:  # act, learn and remember as the checkpoint did, unless --params says otherwise
        given = parse_kv(args.params, "--params")
        cfg.update({k: v for k, v in trained_settings(resume).items() if k not in given})
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(args.torch_threads)
    command = "python train.py " + " ".join(shlex.quote(a) for a in args.argv)
    if continue_run and out.resolve() == run_dir.resolve():  # keep the run's own config and command
        with open(out / "command.txt", "a") as fh:
            fh.write(f"# resumed from {resume.name}: {command}\n")
    else:
        (out / "command.txt").write_text(command + "\n")
        (out / "config.yaml").write_text(yaml.safe_dump({**cfg, "hyperparams_file": recorded_path(args.hyperparams)},
                                                        sort_keys=False))
    commit = git_commit()  # the code the run starts from: HEAD may move while it trains
    venv, eval_env = build_envs(cfg, out, args.eval_envs)
    bc_summary = None
    if resume is not None:
        ckpt = resume
        pkl = checkpoint_vecnormalize(ckpt)
        venv = VecNormalize.load(str(pkl), venv.venv)
        venv = stack_frames(venv, cfg["frame_stack"])
        model = algorithm_class(cfg["algo"]).load(str(ckpt / "model.zip" if ckpt.is_dir() else ckpt), env=venv,
                                                  tensorboard_log=args.tensorboard_log, device="cpu")
        print(f"resumed from {ckpt} at {model.num_timesteps} timesteps")
    else:
        venv = stack_frames(venv, cfg["frame_stack"])
        model = build_model(cfg, venv, args.verbose, args.tensorboard_log)
        if cfg.get("bc"):
            from agents.bc import warm_start
            t_bc = time.perf_counter()
            bc_summary = warm_start(model, venv, cfg["bc"], cfg.get("action_mode", "absolute"), cfg["seed"],
                                    cfg["n_envs"], cfg["env_kwargs"])
            bc_summary["wall_time_s"] = round(time.perf_counter() - t_bc, 1)
            print(f"behaviour cloning: {bc_summary}")
    eval_env = stack_frames(eval_env, cfg["frame_stack"])
    n_envs = cfg["n_envs"]
    per = venv.num_envs // n_envs  # SB3 agents per env copy: 6 with shared axles (axle-steps), else 1
    callbacks = [DomainMetricsCallback(), *config_callbacks(cfg, per)]
    if args.eval_freq > 0:
        callbacks.append(EvalCallback(eval_env, n_eval_episodes=eval_env.num_envs,
                                      eval_freq=max(1, args.eval_freq // n_envs), log_path=str(out),
                                      best_model_save_path=str(out / "best"), deterministic=True,
                                      verbose=args.verbose))
    if args.checkpoint_freq > 0:
        callbacks.append(make_checkpoint_callback(max(1, args.checkpoint_freq // n_envs), out / "checkpoints"))
    # a continued run trains up to its target; a resumed checkpoint trains n_timesteps more
    steps = (max(0, cfg["n_timesteps"] * per - model.num_timesteps) if continue_run
             else cfg["n_timesteps"] * per)  # SB3 timesteps (axle-steps with shared axles)
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps, callback=CallbackList(callbacks),
                progress_bar=not args.no_progress, reset_num_timesteps=resume is None,
                tb_log_name=out.name)
    wall = time.perf_counter() - t0
    _atomic(lambda t: model.get_vec_normalize_env().save(str(t)), out / "vecnormalize.pkl")
    tmp = out / "model.tmp.zip"
    model.save(str(tmp))
    os.replace(tmp, out / "model.zip")
    run = run_metadata(cfg, venv)
    meta = {
        "algorithm": type(model).__name__, "timesteps": int(model.num_timesteps) // per, "seed": cfg["seed"], "n_envs": n_envs,
        "wall_time_s": round(wall, 1), "steps_per_second": round(steps / per / wall, 1) if wall > 0 else None,
        "commit": commit, "command": command, "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, torch threads {args.torch_threads}",
        "python": platform.python_version(), "env_kwargs": run["env_kwargs"],
        "observation_names": run["observation_names"], "observation_scales": run["observation_scales"],
        "resumed_from": str(resume) if resume is not None else None,
        **({"bc": bc_summary} if bc_summary else {}),
        "action_mode": run["action_mode"], "algo": run["algo"], "frame_stack": run["frame_stack"],
        **{k: run[k] for k in ("residual", "asymmetric_critic", "actor_observation_names") if k in run},
    }
    (out / "metadata.json").write_text(json.dumps(meta, indent=2) + "\n")
    venv.close()
    eval_env.close()
    print(f"trained {meta['timesteps']} env steps in {wall:.0f} s ({meta['steps_per_second']:.0f} steps/s) "
          f"-> {out}")
    return out
