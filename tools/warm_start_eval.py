"""A residual run's warm start, exactly, on train.py's evaluation episodes: the run's model with its output
layer zeroed (residual r = 0: the base or student itself), evaluated as ``EvalCallback`` does (deterministic,
one episode per evaluation copy).  The level the run's ``evaluations.npz`` is to be read against: the first
evaluation of a run is its fresh policy, whose small outputs already move the return (issue 41).

    python -m tools.warm_start_eval runs/ppo_teacher_s0 [--eval-envs 16] [--teacher]
    python -m tools.warm_start_eval agents/zoo/ppo_teacher agents/zoo/ppo_teacher_seed* \\
        --teacher --curves docs/figures/learning_curves_ppo_teacher.png    # the runs' learning curves with it
    python -m tools.warm_start_eval agents/zoo/ppo_teacher --agreement part_throttle thesis   # actor against r*

``--teacher``: also the privileged teacher's residual on the same episodes (the policy output u_k = r*_{k−1}, the
oracle's residual of the step before, ``agents.residual.Residual.label_teacher``, at the run's residual scale):
what the residual could reach if it knew the oracle's creep targets — the ceiling of row K's anchor.

``--agreement FAMILY ...``: how much of the teacher's residual the trained actor learned, per family, on
``--episodes`` of the family's tuning episodes (privileged env, teacher labels on): its deterministic action u_k
(the mean, clipped to ±1) against r*_k of the same step, as the anchor pairs them (docs/training.md, row L).

``--curves``: ``agents.learning_curves`` of the runs with their warm start as a line on the same episodes (mean
reward per step, the curves' measure): one line when the runs share their residual base, else one per run (each
seed from its own student; ``--teacher`` then refused).
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np


def warm_start_return(run: Path, eval_envs: int = 16) -> tuple[float, int]:
    """(mean env return over the evaluation episodes, number of env episodes) of ``run``'s warm start."""
    returns, _ = warm_start_episodes(run, eval_envs)
    return float(returns.mean()), len(returns)


def warm_start_episodes(run: Path, eval_envs: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """(env return, env steps) of the evaluation episodes of ``run``'s warm start (with shared axles, per six
    axle episodes: their means are the copies')."""
    import torch as th
    from stable_baselines3.common.evaluation import evaluate_policy

    import train
    from agents.algorithms import PPO_VARIANTS, algorithm_class, stack_frames
    from agents.training import build_envs, resolve_config
    cfg = resolve_config(train.make_parser().parse_args(["--hyperparams", str(run / "config.yaml")]))
    if cfg.get("action_mode") != "residual":
        raise ValueError(f"{run}: action_mode {cfg.get('action_mode')!r}, not a residual run (no warm start)")
    if cfg["algo"] not in PPO_VARIANTS:  # the zeroed output layer is a Gaussian actor's action_net
        raise ValueError(f"{run}: algo {cfg['algo']!r}; the warm start is read for {list(PPO_VARIANTS)}")
    with tempfile.TemporaryDirectory() as tmp:
        _, eval_env = build_envs(cfg, Path(tmp), eval_envs)
        eval_env = stack_frames(eval_env, cfg["frame_stack"])  # as train.py's evaluation env
        model = algorithm_class(cfg["algo"]).load(str(run / "model.zip"), device="cpu")
        with th.no_grad():
            model.policy.action_net.weight.zero_()
            model.policy.action_net.bias.zero_()
        returns, lengths = evaluate_policy(model, eval_env, n_eval_episodes=eval_env.num_envs, deterministic=True,
                                           return_episode_rewards=True)
        eval_env.close()
    from agents.axle_policy import N_AXLES
    per = N_AXLES if cfg["residual"].get("shared_axles") else 1  # per-axle returns sum to the env's over the axles
    returns, lengths = np.asarray(returns, float), np.asarray(lengths, float)
    if per > 1:  # one SB3 episode per axle agent: taken in sixes, their sums and mean lengths keep the copies' means
        returns, lengths = returns.reshape(-1, per).sum(axis=1), lengths.reshape(-1, per).mean(axis=1)
    return returns, lengths


def teacher_run_config(run: Path) -> tuple[dict, dict]:
    """(resolved config, residual config) of ``run``; ``ValueError`` unless it is a suite residual run on a
    student base (whose threshold the teacher's residual r* is relative to)."""
    import train
    from agents.residual import is_student
    from agents.training import resolve_config
    cfg = resolve_config(train.make_parser().parse_args(["--hyperparams", str(run / "config.yaml")]))
    res = cfg.get("residual") or {}
    if cfg.get("action_mode") != "residual" or not is_student(res.get("base")) or not cfg.get("suite"):
        raise ValueError(f"{run}: the teacher's residual needs a suite residual run on a student base")
    return cfg, res


def teacher_episodes(run: Path, eval_envs: int = 16, follow: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(env return, env steps) of ``run``'s evaluation episodes driven by the privileged teacher's residual
    u_k = r*_{k−1} (u_0 = 0) on the run's residual (``follow`` False: u = 0 throughout, the student itself);
    ``ValueError`` unless the run is a suite residual run on a student (whose threshold r* is relative to)."""
    from agents.residual import ResidualVecWrapper, residual_args
    from agents.suite_env import suite_vec_env
    from agents.training import evaluation_episodes
    cfg, res = teacher_run_config(run)
    env = suite_vec_env(cfg["suite"], evaluation_episodes(cfg, eval_envs), "tune",
                        {**cfg["env_kwargs"], "privileged": True}, (),
                        lambda v: ResidualVecWrapper(v, **residual_args(res), teacher=True), fixed=True)
    env.reset()
    n = env.num_envs
    returns, lengths, done = np.zeros(n), np.zeros(n), np.zeros(n, bool)
    u = np.zeros((n, 6), np.float32)
    while not done.all():  # one episode per copy, as EvalCallback counts them
        _, reward, ended, infos = env.step(u)
        returns += np.where(done, 0.0, reward)
        lengths += ~done
        done |= ended
        if follow:
            u = np.stack([d[ResidualVecWrapper.TEACHER_KEY] for d in infos])
    env.close()
    return returns, lengths


AGREEMENT_COLUMNS = ("family", "episodes", "mean u", "mean r*", "corr(u, r*)", "explained", "|r*| at the clip",
                     "|u| > 0.5")


def agreement(run: Path, family: str, episodes: int = 8) -> dict[str, float]:
    """The trained actor of ``run`` against the oracle's residual on ``episodes`` tuning episodes of ``family``
    (a family of the run's suite): mean u, mean r*, their correlation, the share of r*'s mean square the actor
    explains (1 − mean (u − r*)² / mean r*², the anchor's loss relative to u = 0, here with the deterministic
    action) and the shares of axle-steps where |r*| = 1 (clipped) and |u| > 0.5, over the steps until each copy's first
    episode ends.  ``ValueError`` for a run it cannot replay (not PPO's policy, shared axles, no privileged env)."""
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.algorithms import PPO_VARIANTS, algorithm_class, stack_frames
    from agents.residual import ResidualVecWrapper, residual_args
    from agents.suite_env import check_suite, suite_vec_env
    cfg, res = teacher_run_config(run)
    if cfg["algo"] not in PPO_VARIANTS or res.get("shared_axles") or not cfg["env_kwargs"].get("privileged"):
        raise ValueError(f"{run}: --agreement replays a PPO actor ({list(PPO_VARIANTS)}) trained on the privileged "
                         f"env with per-copy residuals, not algo {cfg['algo']!r} / shared_axles "
                         f"{res.get('shared_axles')!r} / privileged {cfg['env_kwargs'].get('privileged')!r}")
    suite = check_suite({"version": cfg["suite"]["version"], "families": [family]})  # ValueError names families
    env = suite_vec_env(suite, episodes, "tune", cfg["env_kwargs"], (),
                        lambda v: ResidualVecWrapper(v, **residual_args(res), teacher=True), fixed=True)
    env = VecNormalize.load(str(run / "vecnormalize.pkl"), env)  # as agents.training.build_envs, frames outside
    env.training, env.norm_reward = False, False
    env = stack_frames(env, cfg["frame_stack"])
    model = algorithm_class(cfg["algo"]).load(str(run / "model.zip"), device="cpu")
    u, r = paired_actions(lambda obs: model.predict(obs, deterministic=True)[0], env)
    env.close()
    corr = float(np.corrcoef(u, r)[0, 1]) if u.std() > 0 and r.std() > 0 else float("nan")
    ms = float(np.mean(r ** 2))
    return {"family": family, "episodes": env.num_envs, "mean u": float(u.mean()), "mean r*": float(r.mean()),
            "corr(u, r*)": corr, "explained": 1.0 - float(np.mean((u - r) ** 2)) / ms if ms > 0 else float("nan"),
            "|r*| at the clip": float(np.mean(np.abs(r) >= 1.0 - 1e-6)), "|u| > 0.5": float(np.mean(np.abs(u) > 0.5))}


def paired_actions(act, env) -> tuple[np.ndarray, np.ndarray]:
    """(u, r*) flattened over the axle-steps of each copy's first episode: u_k = clip(act(obs_k), −1, 1) and r*_k
    the teacher's residual in the infos of the step u_k drove (``ResidualVecWrapper(teacher=True)``: the label of
    that step's act), the step an episode ends on included, the steps after a copy's auto-reset not."""
    from agents.residual import ResidualVecWrapper
    obs, done, us, rs = env.reset(), np.zeros(env.num_envs, bool), [], []
    while not done.all():
        u = np.clip(np.asarray(act(obs), np.float64), -1.0, 1.0)
        obs, _, ended, infos = env.step(u)
        us.append(u[~done])
        rs.append(np.stack([d[ResidualVecWrapper.TEACHER_KEY] for d in infos]).astype(np.float64)[~done])
        done |= np.asarray(ended, bool)
    return np.concatenate(us).ravel(), np.concatenate(rs).ravel()


def agreement_table(rows: list[dict[str, float]]) -> str:
    """``agreement`` rows as a markdown table."""
    def fmt(v) -> str:
        return v if isinstance(v, str) else (str(v) if isinstance(v, int) else f"{v:.3f}")
    lines = ["| " + " | ".join(AGREEMENT_COLUMNS) + " |", "|" + "---|" * len(AGREEMENT_COLUMNS)]
    return "\n".join(lines + ["| " + " | ".join(fmt(row[c]) for c in AGREEMENT_COLUMNS) + " |" for row in rows])


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("runs", type=Path, nargs="+", help="train.py output directories of residual runs")
    ap.add_argument("--eval-envs", type=int, default=16, help="as train.py's --eval-envs")
    ap.add_argument("--curves", type=Path, default=None, help="also draw the runs' learning curves with it (.png)")
    ap.add_argument("--teacher", action="store_true", help="also the privileged teacher's residual (u = r* of the "
                    "step before) on the same episodes")
    ap.add_argument("--agreement", nargs="+", default=None, metavar="FAMILY",
                    help="only the trained actor against the teacher's residual on these families of the "
                    "run's suite (then --teacher, --curves and --eval-envs do not apply)")
    ap.add_argument("--episodes", type=int, default=8, help="tuning episodes per family for --agreement")
    args = ap.parse_args(argv)
    if args.agreement:
        for run in args.runs:
            print(f"{run}:\n" + agreement_table([agreement(run, f, args.episodes) for f in args.agreement]))
        return
    from agents.learning_curves import run_bases
    bases = run_bases(args.runs)
    if len(set(bases.values())) > 1 and args.teacher:
        raise ValueError(f"--teacher: the runs have different residual bases {bases}; give the runs of one base")
    if len(set(bases.values())) > 1:  # each seed from its own student (agents/ppo_fresh.yml): each run's warm start
        levels = {}
        for run in args.runs:
            returns, lengths = warm_start_episodes(run, args.eval_envs)
            print(f"{run}: warm start (residual 0, {bases[str(run)]}) mean return {returns.mean():.2f} over "
                  f"{len(returns)} evaluation episodes")
            levels[f"warm start ({bases[str(run)]})"] = float(returns.mean() / lengths.mean())
    else:
        base = next(iter(bases.values()))
        returns, lengths = warm_start_episodes(args.runs[0], args.eval_envs)
        print(f"{args.runs[0]}: warm start (residual 0) mean return {returns.mean():.2f} over {len(returns)} "
              f"evaluation episodes")
        levels = {f"warm start ({base})": float(returns.mean() / lengths.mean())} if args.curves is not None else {}
    if args.teacher:
        t_ret, t_len = teacher_episodes(args.runs[0], args.eval_envs)
        print(f"{args.runs[0]}: the oracle's residual (u = r* of the step before) mean return {t_ret.mean():.2f} "
              f"over {len(t_ret)} evaluation episodes")
        levels["the oracle's residual (privileged)"] = float(t_ret.mean() / t_len.mean())
    if args.curves is not None:
        from agents import learning_curves
        learning_curves.main([*map(str, args.runs), "--baselines", "--eval-envs", str(args.eval_envs), "-o",
                              str(args.curves)], levels=levels)


if __name__ == "__main__":
    main()
