"""Distillation of the privileged oracle's creep targets into a non-privileged controller (issue 30).

The oracle knows the true μ0 under each axle and holds the creep s* that maximises the reward on
the quasi-static Polach curve (``baselines/oracle.py``).  Driving the designed ``wear_pi_retuned``
loop (suite v1 tuning) with s* as its per-axle creep threshold, P/A threshold unchanged, scores at
the oracle's level on every family of suite v1 (docs/training.md, "Distillation"): the designed loop
does the fast regulation, the only missing piece is s*.  The student learns s* from what it can observe:

    ln s_j ≈ g_θ(features_j),   threshold_j = exp(low-pass(ln s_j)),

one small MLP g_θ shared by the six axles (``agents/axle_policy.AxleLayout``: axle j's own entries
of the observation, the scalars, a one-hot of j) plus a short history of the axle's (creep, μ̂) pairs
(``HISTORY_LAGS`` control periods back: where on its friction curve the axle has been) and the
axle's (creep, μ̂) against the median axle and against the other bogie's mean (sensor errors).
The labels are s* in the measured creep's frame (the radar bias and tachometer errors of the
episode, which the privileged rollout knows), so that the loop, regulating measured creep, holds
the true creep at s*.  Training is
DAgger (Ross et al., AISTATS 2011): round 0 rolls out the teacher-driven loop, later rounds the
student-driven one, on the families' **training** seeds of the config's ``suite`` (``loco_env.suite``:
v1, the default, on ``LocoTraction-v1``; v2 on ``LocoTraction-v4``, issue 40), with the base loop tuned
on that suite unless ``tuning`` says otherwise; the oracle labels every visited state; the net is
refitted on all rounds (mean squared error on ln s*).

    python -m agents.distill -o runs/distill                 # the default config (DEFAULTS)
    python -m agents.distill -o runs/distill_v2 -p suite=v2  # suite v2 (agents/distill_v2.yml)
    python -m agents.benchmark --agents runs/distill --eval-seeds

A trained student is a directory with ``student.pt`` (weights and feature normalisation, loaded
with ``torch.load(weights_only=True)``) and ``metadata.json`` (``"algo": "distill"``);
``agents.load`` returns a ``DistilledAgent`` for it (predictor protocol, like the PPO agents).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path
from typing import Any

import numpy as np

from .axle_policy import N_AXLES, AxleLayout

HISTORY_LAGS = (5, 20)  # control periods: (creep, μ̂) of the axle 0.05 s and 0.2 s ago
SAMPLE_EVERY = 4  # control periods between recorded samples (neighbours are nearly equal)
MIN_CREEP, MAX_CREEP = 1e-3, 0.5  # the threshold's range; the teacher's s* where the envelope binds → MAX
DEFAULTS: dict[str, Any] = {
    "base": "wear_pi_retuned", "tuning": "v1", "alpha": 0.5, "suite": "v1", "families": "all",
    "episodes_per_family": 8, "rounds": 4, "epochs": 20, "batch_size": 8192, "learning_rate": 1e-3,
    "hidden": [64, 64], "seed": 0, "fresh_episodes": False,
}
"""The default config: base loop and its tuning (when not given: the suite's, ``check_config``), the
low-pass of ln s per control period, the suite (``loco_env.suite.SUITES``) and its families, training
episodes per family and DAgger round, the fit; ``fresh_episodes`` True: each round rolls out new training
episodes (round r the ``episodes_per_family`` after round r − 1's) instead of the same ones every round."""


def check_config(cfg: dict[str, Any] | None) -> dict[str, Any]:
    """The config with defaults, ``tuning`` the ``suite``'s where not given; ``ValueError`` naming a bad entry."""
    from loco_env.suite import family, suite_spec
    given = cfg or {}
    cfg = {**DEFAULTS, **given}
    unknown = set(cfg) - set(DEFAULTS)
    if unknown:
        raise ValueError(f"distill: unknown keys {sorted(unknown)}; valid: {sorted(DEFAULTS)}")
    suite_spec(cfg["suite"])  # ValueError names the suites
    if "tuning" not in given:
        cfg["tuning"] = cfg["suite"]
    if isinstance(cfg["families"], str) and cfg["families"] != "all":
        raise ValueError(f"distill families {cfg['families']!r}: 'all' or a list of names")
    if cfg["families"] != "all":
        for name in cfg["families"]:
            family(name, cfg["suite"])  # ValueError names the suite's families
    for key in ("episodes_per_family", "rounds", "epochs", "batch_size"):
        if isinstance(cfg[key], bool) or not isinstance(cfg[key], int) or cfg[key] < 1:
            raise ValueError(f"distill {key} {cfg[key]!r}: must be a positive integer")
    if not isinstance(cfg["fresh_episodes"], bool):
        raise ValueError(f"distill fresh_episodes {cfg['fresh_episodes']!r}: must be true or false")
    if not (0.0 < float(cfg["alpha"]) <= 1.0):
        raise ValueError(f"distill alpha {cfg['alpha']!r}: must lie in (0, 1]")
    from agents.residual import check_residual
    check_residual({"base": cfg["base"], "target": "thresholds", "tuning": cfg["tuning"]})
    return cfg


class Features:
    """Per-axle student features of a batch of observations, with the (creep, μ̂) history per copy."""

    def __init__(self, names: list[str]) -> None:
        self.names = list(names)
        self.layout = AxleLayout(self.names)
        self.creep = np.array([self.names.index(f"creep_{j}") for j in range(1, 7)])
        self.adhesion = np.array([self.names.index(f"adhesion_{j}") for j in range(1, 7)])
        self.size = self.layout.size + 2 * len(HISTORY_LAGS) + 4
        self.ring: np.ndarray | None = None

    def __call__(self, obs: np.ndarray, start: np.ndarray | None) -> np.ndarray:
        """(B, n) observations (the student's columns) -> (6 B, size) features; copies where ``start`` is
        true (or a new batch size) restart their history at the current values."""
        obs = np.asarray(obs, np.float32)
        b = obs.shape[0]
        now = np.stack([obs[:, self.creep], obs[:, self.adhesion]], axis=-1)  # (B, 6, 2)
        depth = max(HISTORY_LAGS) + 1
        if self.ring is None or self.ring.shape[1] != b:
            self.ring = np.repeat(now[None], depth, axis=0)
        elif start is not None and np.any(start):
            self.ring[:, np.asarray(start, bool)] = now[np.asarray(start, bool)]
        self.ring = np.concatenate([now[None], self.ring[:-1]])  # ring[k]: k periods ago
        hist = np.concatenate([self.ring[lag] for lag in HISTORY_LAGS], axis=-1)  # (B, 6, 2 L)
        # against the other axles: a sensor error (a faulty tachometer, a bogie's radar bias) shows as an
        # axle (or bogie) whose creep differs from the rest at the same adhesion
        rel = now - np.median(now, axis=1, keepdims=True)                         # (B, 6, 2)
        bogie = now.reshape(b, 2, 3, 2).mean(axis=2)                               # (B, 2, 2)
        other = np.repeat(bogie[:, ::-1], 3, axis=1)                               # the other bogie's means
        return np.concatenate([self.layout.split(obs), hist.reshape(b * N_AXLES, -1),
                               rel.reshape(b * N_AXLES, -1), (now - other).reshape(b * N_AXLES, -1)], axis=1)

    def reset(self) -> None:
        self.ring = None


class ThresholdLoop:
    """The designed loop with per-axle creep thresholds from ``target(features) -> ln s (6 B,)``;
    ``target=None``: the teacher's s* (needs the privileged observation).  With ``label`` (or no
    target) every ``SAMPLE_EVERY``-th call appends (features, teacher ln s*) to ``record`` when that is
    a list.  Predictor protocol."""

    def __init__(self, env, cfg: dict[str, Any], student_names: list[str], target=None, label: bool = False) -> None:
        import baselines
        self.base = baselines.make(cfg["base"], env, tuning=cfg["tuning"])
        self.alpha = float(cfg["alpha"])
        self.target = target
        self.teacher = baselines.make("oracle", env) if target is None or label else None
        self.env = env
        env_names = list(getattr(getattr(env, "unwrapped", env), "observation_names"))
        self.cols = np.array([env_names.index(n) for n in student_names])
        self.features = Features(student_names)
        self.log_s: np.ndarray | None = None
        self.record: list[tuple[np.ndarray, np.ndarray]] | None = None  # (features, teacher ln s*) when labelling
        self.calls = 0
        self.last_label: np.ndarray | None = None
        self.copies: np.ndarray | None = None  # the env copies it drives (None: all)

    def use_copies(self, rows) -> None:
        """Drive env copies ``rows`` of a shared batched env (``loco_env.rollout``); the teacher reads their rail."""
        self.copies = np.asarray(rows, dtype=np.int64)
        if self.teacher is not None:
            self.teacher.use_copies(rows)

    def teacher_log_s(self, obs: np.ndarray) -> np.ndarray:
        """ln of the oracle's s*, in the frame of the measured creep the loop regulates: with radar bias b
        and wheel-diameter (tachometer) error ε the sensors read (1 + s)(1 + ε)/(1 + b) − 1
        (``loco_env/sensors.py``), so the threshold that holds the true creep at s* is s* seen that way."""
        s, _, bound = self.teacher.creep_targets(self.teacher.ctx.decode(np.asarray(obs, np.float64)))
        s = np.where(bound, MAX_CREEP, s)
        sensors = getattr(getattr(self.env, "task", None), "sensors", None)
        if sensors is not None:
            b = obs.shape[0]
            rows = slice(b) if self.copies is None else self.copies
            bias = np.repeat(sensors.bias[rows], 3, axis=1)  # radar of each axle's bogie
            s = (1.0 + s) * (1.0 + sensors.diam[rows]) / (1.0 + bias) - 1.0
        return np.log(np.clip(s, MIN_CREEP, MAX_CREEP)).reshape(-1)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation, np.float32)
        single = obs.ndim == 1
        obs = obs[None] if single else obs
        b = obs.shape[0]
        start = np.ones(b, bool) if self.log_s is None or self.log_s.shape[0] != b else (
            np.zeros(b, bool) if episode_start is None else np.asarray(episode_start, bool).reshape(b))
        feats = self.features(obs[:, self.cols], start)
        label = self.teacher_log_s(obs) if self.teacher is not None else None
        self.last_label = label  # the teacher's ln s* of this call (None without a teacher): a residual's target
        want = label if self.target is None else np.asarray(self.target(feats), np.float64).reshape(-1)
        if self.record is not None and self.calls % SAMPLE_EVERY == 0:
            self.record.append((feats, label))
        self.calls += 1
        want = np.clip(want, np.log(MIN_CREEP), np.log(MAX_CREEP)).reshape(b, N_AXLES)
        if self.log_s is None or self.log_s.shape[0] != b:
            self.log_s = want.copy()
        self.log_s[start] = want[start]
        self.log_s += self.alpha * (want - self.log_s)
        self.base.threshold = np.exp(self.log_s)
        act, _ = self.base.predict(obs, episode_start=start)
        return (act[0] if single else act), state

    def reset(self) -> None:
        self.log_s = None
        self.features.reset()
        self.base.reset()


class Student:
    """The MLP g_θ with its feature normalisation (torch, CPU)."""

    def __init__(self, n_in: int, hidden: list[int], mean=None, std=None) -> None:
        import torch
        layers: list = []
        width = n_in
        for h in hidden:
            layers += [torch.nn.Linear(width, h), torch.nn.Tanh()]
            width = h
        layers.append(torch.nn.Linear(width, 1))
        self.net = torch.nn.Sequential(*layers)
        self.mean = np.zeros(n_in, np.float32) if mean is None else np.asarray(mean, np.float32)
        self.std = np.ones(n_in, np.float32) if std is None else np.asarray(std, np.float32)

    def __call__(self, feats: np.ndarray) -> np.ndarray:
        import torch
        with torch.no_grad():
            x = torch.as_tensor((np.asarray(feats, np.float32) - self.mean) / self.std)
            return self.net(x).numpy()[:, 0]

    def fit(self, x: np.ndarray, y: np.ndarray, cfg: dict[str, Any], rng: np.random.Generator) -> float:
        """Adam on the mean squared error of ln s; the last epoch's mean loss."""
        import torch
        self.mean, self.std = x.mean(0), np.maximum(x.std(0), 1e-6)
        xt = torch.as_tensor((x - self.mean) / self.std, dtype=torch.float32)
        yt = torch.as_tensor(y, dtype=torch.float32)
        opt = torch.optim.Adam(self.net.parameters(), lr=float(cfg["learning_rate"]))
        loss_sum = 0.0
        for _ in range(cfg["epochs"]):
            order = torch.as_tensor(rng.permutation(len(xt)))
            loss_sum = 0.0
            for i in range(0, len(xt), cfg["batch_size"]):
                idx = order[i:i + cfg["batch_size"]]
                loss = torch.mean((self.net(xt[idx])[:, 0] - yt[idx]) ** 2)
                opt.zero_grad()
                loss.backward()
                opt.step()
                loss_sum += float(loss.detach()) * len(idx)
        return loss_sum / len(xt)

    def state(self) -> dict[str, Any]:
        import torch
        return {"net": self.net.state_dict(), "mean": torch.as_tensor(self.mean), "std": torch.as_tensor(self.std)}


def collect(cfg: dict[str, Any], student: Student | None, split: str, offset: int,
            progress: bool = True) -> tuple[np.ndarray, np.ndarray, float]:
    """(features, teacher ln s*, mean reward) over ``episodes_per_family`` episodes of every family of
    ``split`` (seeds from ``offset`` on within each family's block), driven by the teacher (``student``
    None) or the student."""
    from loco_env.rollout import rollout, steps_for
    from loco_env.suite import suite_spec
    from loco_env.task import observation_names
    from loco_env.versions import version_kwargs
    names = observation_names(False)
    spec = suite_spec(cfg["suite"])
    fams = [f for f in spec.families if cfg["families"] == "all" or f.name in cfg["families"]]
    xs, ys, rewards = [], [], []
    for fam in fams:
        kw = {**fam.env_kwargs(version_kwargs(spec.env_id)), "privileged": True}
        eps = fam.episodes(split, offset + cfg["episodes_per_family"])[offset:]
        for scenario in dict.fromkeys(c for c, _ in eps):
            seeds = [s for c, s in eps if c == scenario]
            loops: list[ThresholdLoop] = []

            def build(venv):
                loop = ThresholdLoop(venv, cfg, names, None if student is None else student, label=True)
                loop.record = []
                loops.append(loop)
                return loop
            out = rollout([build], seeds, steps_for(fam.seconds, kw), options={"scenario": scenario}, env_kwargs=kw)
            rewards.append(float(out["reward"].mean()))
            xs += [f for f, _ in loops[0].record]
            ys += [y for _, y in loops[0].record]
        if progress:
            print(f"  {fam.name}: {len(xs)} batches", flush=True)
    return np.concatenate(xs), np.concatenate(ys), float(np.mean(rewards))


def observation_record(suite: str = "v1") -> dict[str, Any]:
    """What a student was trained on: the env arguments (the version ``suite`` is measured on) and the
    observation names and scales it reads (``tests/test_agents.py`` checks them against today's env)."""
    from loco_env.suite import suite_spec
    from loco_env.vector import LocoTractionVectorEnv
    from loco_env.versions import version_kwargs
    kw = version_kwargs(suite_spec(suite).env_id)
    env = LocoTractionVectorEnv(num_envs=1, **kw)
    return {"env_kwargs": kw, "observation_names": list(env.observation_names),
            "observation_scales": [float(x) for x in env.observation_scales]}


def train(cfg: dict[str, Any], output: Path, progress: bool = True) -> Path:
    """DAgger: round 0 teacher-driven, rounds 1… student-driven; refit on all data after each round."""
    import torch
    cfg = check_config(cfg)
    torch.manual_seed(cfg["seed"])
    rng = np.random.default_rng(cfg["seed"])
    from loco_env.task import observation_names
    feats = Features(observation_names(False))
    student = Student(feats.size, list(cfg["hidden"]))
    output.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    xs, ys, log = [], [], []
    for r in range(cfg["rounds"]):
        offset = cfg["seed"] + (r * cfg["episodes_per_family"] if cfg["fresh_episodes"] else 0)
        x, y, reward = collect(cfg, None if r == 0 else student, "train", offset, progress)
        xs.append(x)
        ys.append(y)
        loss = student.fit(np.concatenate(xs), np.concatenate(ys), cfg, rng)
        log.append({"round": r, "driver": "teacher" if r == 0 else "student", "episode_offset": offset,
                    "samples": int(sum(map(len, xs))),
                    "driver_mean_reward": round(reward, 5), "fit_mse_log_s": round(loss, 5),
                    "wall_s": round(time.perf_counter() - t0, 1)})
        if progress:
            print(json.dumps(log[-1]), flush=True)
    torch.save(student.state(), output / "student.pt")
    meta = {"algo": "distill", "config": cfg, "rounds": log, **observation_record(cfg["suite"]),
            "feature_size": feats.size, "history_lags": list(HISTORY_LAGS), "wall_time_s": round(time.perf_counter() - t0, 1),
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
            "machine": f"{platform.machine()}, {os.cpu_count()} cores"}
    (output / "metadata.json").write_text(json.dumps(meta, indent=2) + "\n")
    return output


class DistilledAgent:
    """A trained student (``train``) as a predictor: ``bind(env)`` then ``predict``."""

    def __init__(self, directory: Path) -> None:
        import torch
        self.directory = Path(directory)
        self.name = self.directory.name
        self.metadata = json.loads((self.directory / "metadata.json").read_text())
        self.cfg = check_config(self.metadata["config"])
        state = torch.load(self.directory / "student.pt", weights_only=True)
        self.student = Student(int(self.metadata["feature_size"]), list(self.cfg["hidden"]),
                               state["mean"].numpy(), state["std"].numpy())
        self.student.net.load_state_dict(state["net"])
        self.observation_names = list(self.metadata["observation_names"])
        self._loop: ThresholdLoop | None = None

    def bind(self, env) -> "DistilledAgent":
        base = getattr(env, "venv", env)
        names = list(getattr(getattr(base, "unwrapped", base), "observation_names"))
        missing = [n for n in self.observation_names if n not in names]
        if missing:
            raise ValueError(f"agent {self.name} needs observations {missing} that the env does not provide")
        self._loop = ThresholdLoop(env, self.cfg, self.observation_names, self.student)
        return self

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        if self._loop is None:
            raise ValueError(f"agent {self.name}: call bind(env) first")
        return self._loop.predict(observation, state, episode_start, deterministic)

    def reset(self) -> None:
        if self._loop is not None:
            self._loop.reset()


def main(argv: list[str] | None = None) -> Path:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, default=Path("runs/distill"))
    ap.add_argument("--seed", type=int, default=DEFAULTS["seed"], help="offset of the training episodes in each "
                    "family's block, and the fit's seed")
    ap.add_argument("-p", "--params", nargs="*", metavar="KEY=VALUE", help="override DEFAULTS entries")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    from .kv import parse_kv
    cfg = {**parse_kv(args.params, "--params"), "seed": args.seed}
    out = train(cfg, args.output, not args.no_progress)
    print(f"-> {out}")
    return out


if __name__ == "__main__":
    main()
