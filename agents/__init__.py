"""Trained agents for LocoTraction-v0, behind the baselines' predictor protocol.

    import agents
    agent = agents.load("ppo")                     # shipped: agents/zoo/ppo/
    agent = agents.load("runs/ppo")                # any train.py output directory
    actions, _ = agent.predict(obs, deterministic=True)

A loaded agent normalises observations with the ``VecNormalize`` statistics saved at
training (frozen), stacks them if it was trained with ``frame_stack``, takes the deterministic
output of its algorithm (PPO, RecurrentPPO with its LSTM state, TQC: ``agents/algorithms.py``) and
maps it to env actions with the action parameterisation it was trained with (``agents/wrappers.py``).
Agents with memory (frame stack, LSTM, residual) forget it where ``episode_start`` is true.  ``bind(env)`` lets it read
observations of an env whose layout differs (e.g. ``privileged=True``, as the benchmark
uses for the oracle): it picks its own columns by observation name.  A run trained with an asymmetric critic
(``asymmetric_critic``, ``agents/asymmetric.py``) on the privileged env reads only its actor's inputs
(``actor_observation_names`` of its metadata), so it runs on a non-privileged env too: its actor alone, on
those columns normalised with the run's statistics of them.

**Model and normalisation files are pickles, which can run code when loaded: load only files
you trust.**  The shipped agents' files are listed with their SHA-256 in ``agents/zoo/SHA256SUMS``
(``python -m agents.checksums`` rewrites it), and ``load`` refuses a shipped file that does not
match.  A missing, truncated or foreign file raises ``ValueError`` naming the file.

Inference runs on ``INFERENCE_TORCH_THREADS`` torch threads whatever the machine: ``load`` calls
``limit_torch_threads()``.  The agents' networks are tiny (64 × 64 MLPs), so torch's default of one
thread per core only adds threads that spin against the env's numba threads and other processes.
"""
from __future__ import annotations

import hashlib
import json
import pickle
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from loco_env.task import observation_names
from loco_env.versions import UNNAMED_RUN_ENV_ID

from .wrappers import check_action_mode, mode_columns, to_env_action

ZOO = Path(__file__).resolve().parent / "zoo"
CHECKSUMS = ZOO / "SHA256SUMS"
SHIPPED_FILES = ("model.zip", "vecnormalize.pkl")  # the pickles: verified before loading
DISTILLED_FILES = ("student.pt", "metadata.json")  # a distilled student's (agents.distill)

INFERENCE_TORCH_THREADS = 1
"""torch intra-op threads of agent inference (issue 39: on a busy 2-core machine 60 steps of a benchmark
scenario took 16–36 ms a step per learned agent with torch's default of one thread per core, 1.6–2.2 ms
with one, with the same results to the bit).  ``limit_torch_threads(n)`` chooses another count for the
process (``python -m agents.benchmark --torch-threads``); training sets its own (``train.py --torch-threads``)."""
_torch_threads = INFERENCE_TORCH_THREADS  # what limit_torch_threads() applies: the last count chosen


def limit_torch_threads(threads: int | None = None) -> int:
    """Run torch on ``threads`` intra-op threads (default: the last count chosen here, at first
    ``INFERENCE_TORCH_THREADS``) and, where torch has not started its inter-op pool yet, as many
    inter-op threads; returns the count.  ``load`` calls it, so every loaded agent infers on it."""
    global _torch_threads
    if threads is not None:
        if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
            raise ValueError(f"torch threads {threads!r}: must be a positive integer")
        _torch_threads = threads
    import torch
    if torch.get_num_threads() != _torch_threads:
        torch.set_num_threads(_torch_threads)
    if torch.get_num_interop_threads() != _torch_threads:
        try:
            torch.set_num_interop_threads(_torch_threads)
        except RuntimeError:  # set before, or parallel work has started: the pool keeps its size
            pass
    return _torch_threads


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def shipped_checksums() -> dict[str, str]:
    """``{"<agent>/<file>": sha256}`` from ``agents/zoo/SHA256SUMS`` (``sha256sum`` format)."""
    if not CHECKSUMS.is_file():
        return {}
    out = {}
    for line in CHECKSUMS.read_text().splitlines():
        if line.strip():
            digest, name = line.split(maxsplit=1)
            out[name.strip().lstrip("*")] = digest
    return out


def verify_shipped(directory: Path, files: tuple[str, ...] = SHIPPED_FILES) -> None:
    """Raise ``ValueError`` unless every pickle of the shipped agent in ``directory`` matches its
    listed SHA-256 (a file that is not listed is refused too)."""
    sums = shipped_checksums()
    for f in files:
        key = f"{directory.name}/{f}"
        path = directory / f
        if key not in sums:
            raise ValueError(f"{path}: not listed in {CHECKSUMS} — refusing to unpickle an unverified shipped file")
        if sha256(path) != sums[key]:
            raise ValueError(f"{path}: SHA-256 does not match {CHECKSUMS} (modified or corrupted) — refusing to "
                             "unpickle it")


def available() -> list[str]:
    """Names of the shipped agents (directories of ``agents/zoo`` with a ``model.zip``)."""
    return sorted(p.name for p in ZOO.iterdir() if (p / "model.zip").is_file() or (p / "student.pt").is_file()) \
        if ZOO.is_dir() else []


def superseded_by(name: str) -> str | None:
    """The shipped agent that replaces ``name`` (its ``metadata.json``'s ``superseded_by``: retrained with the
    same method on the benchmark's version, or the agent of the method that took its place in the benchmark,
    with the reason in ``superseded_note``; the successor may itself be superseded: ``successor``), or ``None``.
    A superseded agent stays loadable, for the tables it was published in."""
    meta = ZOO / name / "metadata.json"
    return json.loads(meta.read_text()).get("superseded_by") if meta.is_file() else None


def successor(name: str) -> str:
    """The agent that nothing supersedes at the end of ``name``'s chain of ``superseded_by`` (``name`` itself
    when it is current); ``ValueError`` on a cycle."""
    seen = [name]
    while (nxt := superseded_by(seen[-1])) is not None:
        if nxt in seen:
            raise ValueError(f"agents {seen + [nxt]}: superseded_by runs in a cycle")
        seen.append(nxt)
    return seen[-1]


def current() -> list[str]:
    """The shipped agents that nothing supersedes: what the suite v2 benchmark runs by default."""
    return [n for n in available() if superseded_by(n) is None]


class PPOAgent:
    """A trained SB3 policy (PPO by default; the run's ``algo``) with frozen observation
    normalisation (predictor protocol)."""

    def trained_env_kwargs(self) -> dict:
        """The env arguments it was trained with: its config's version (``env_id``; runs recorded before the
        versions named themselves in their arguments) under the recorded ``env_kwargs``."""
        import yaml
        cfg_path = self.directory / "config.yaml"
        cfg = yaml.safe_load(cfg_path.read_text()) if cfg_path.exists() else {}
        env_id = (cfg or {}).get("env_id") or UNNAMED_RUN_ENV_ID
        return {"version": env_id, **self.metadata.get("env_kwargs", {})}

    def __init__(self, directory: Path) -> None:
        from stable_baselines3.common.vec_env import VecNormalize

        from .algorithms import (FrameStacker, algorithm_class, check_algorithm, deterministic_actor, is_recurrent,
                                 settings)
        self.directory = Path(directory)
        self.name = self.directory.name
        zip_path, pkl_path = self.directory / "model.zip", self.directory / "vecnormalize.pkl"
        if not zipfile.is_zipfile(zip_path):
            raise ValueError(f"{zip_path}: not a zip archive (truncated or not an SB3 model)")
        try:
            with open(pkl_path, "rb") as fh:
                self.vecnormalize = pickle.load(fh)  # SB3 drops the wrapped env when pickling
        except Exception as exc:  # truncated or foreign pickle
            raise ValueError(f"{pkl_path}: not a readable pickle ({type(exc).__name__}: {exc})") from exc
        if not isinstance(self.vecnormalize, VecNormalize):
            raise ValueError(f"{pkl_path}: holds a {type(self.vecnormalize).__name__}, not SB3 VecNormalize statistics")
        self.vecnormalize.training = False
        meta = self.directory / "metadata.json"
        try:
            self.metadata: dict[str, Any] = json.loads(meta.read_text()) if meta.is_file() else {}
        except json.JSONDecodeError as exc:
            raise ValueError(f"{meta}: not valid JSON ({exc})") from exc
        algo, stack = settings(self.metadata)
        self.algo = check_algorithm(algo)
        try:
            self.model = algorithm_class(self.algo).load(str(zip_path), device="cpu")
        except Exception as exc:  # a zip that is not an SB3 model of the run's algorithm
            raise ValueError(f"{zip_path}: not a loadable SB3 {self.algo} model ({type(exc).__name__}: {exc})") from exc
        self._stacker = FrameStacker(stack)
        self._recurrent = is_recurrent(self.algo)
        self._fast = None if self._recurrent else deterministic_actor(self.model)  # predict(deterministic=True)
        self._lstm_state = None  # RecurrentPPO: the LSTM's (hidden, cell), each (layers, copies, units)
        self.observation_names: list[str] | None = self.metadata.get("observation_names")
        self.action_mode = check_action_mode(self.metadata.get("action_mode", "absolute"))
        self._columns: np.ndarray | None = None
        self._residual = None  # agents.residual.Residual, built on the bound env
        self._layout = None    # agents.axle_policy.AxleLayout (shared axles)
        if self.action_mode == "residual":
            from .residual import check_residual
            self.residual_config = check_residual(self.metadata.get("residual"))
        self._actor = None  # asymmetric critic: agents.asymmetric.MeasuredPredictor, the actor on its own columns
        self._reads = self.observation_names  # the env observations it reads, by name (None: the env's all)
        if self.metadata.get("actor_observation_names") is not None:
            self._actor, self._reads = self._measured_actor(list(self.metadata["actor_observation_names"]), stack)
        if self.action_mode != "residual":
            self._mode_columns = mode_columns(self._reads or observation_names(False), self.action_mode)

    def _measured_actor(self, actor: list[str], stack: int):
        """(the actor of an asymmetric-critic run on its inputs ``actor``, the env observations among them);
        ``ValueError`` unless the model's actor columns are those names' places in its observation."""
        from .asymmetric import actor_columns, measured_predictor, policy_observation_names
        names = policy_observation_names(self.observation_names or [], self.action_mode,
                                         self.action_mode == "residual" and self.residual_config["shared_axles"], stack)
        if actor_columns(names, actor) != list(getattr(self.model.policy, "actor_columns", [])):
            raise ValueError(f"{self.directory}: the model's actor columns are not those of its metadata's "
                             "actor_observation_names")
        vn = self.vecnormalize
        return (measured_predictor(self.model, actor, obs_rms=vn.obs_rms if vn.norm_obs else None,
                                   clip_obs=vn.clip_obs, epsilon=vn.epsilon),
                [n for n in actor if n in (self.observation_names or [])])

    def bind(self, env) -> "PPOAgent":
        """Read observations of ``env`` (single, vector or SB3 adapter): select this agent's
        observation columns by name.  Raises ``ValueError`` if the env lacks one of them."""
        base = getattr(env, "venv", env)
        base = getattr(base, "unwrapped", base)
        names = list(getattr(base, "observation_names"))
        mine = self._reads or names
        missing = [n for n in mine if n not in names]
        if missing:
            raise ValueError(f"agent {self.name} needs observations {missing} that the env does not provide")
        cols = np.array([names.index(n) for n in mine])
        self._columns = None if np.array_equal(cols, np.arange(len(names))) else cols
        if self.action_mode == "residual":
            from .residual import Residual, residual_args
            self._residual = Residual(env, **residual_args(self.residual_config))
        return self

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        full = np.asarray(observation, dtype=np.float32)
        obs = full if self._columns is None else full[..., self._columns]
        residual = self.action_mode == "residual"
        shared = residual and self.residual_config["shared_axles"]
        if shared:
            from .axle_policy import layout_for
            if self._layout is None:
                self._layout = layout_for(self.observation_names or observation_names(False))
            want = len(self.observation_names or observation_names(False))
        elif self._actor is not None:
            want = len(self._reads)
        else:
            want = self.model.observation_space.shape[0] // self._stacker.k - (12 if residual else 0)
        if obs.shape[-1] != want:
            raise ValueError(f"agent {self.name} expects {want} observation entries, got {obs.shape[-1]}; "
                             "use agent.bind(env) for an env with a different layout")
        if residual:
            if self._residual is None:  # not bound: the env it was trained on (an asymmetric critic's: measured)
                from loco_env.env import LocoTractionEnv
                kw = {**self.trained_env_kwargs(), **({"privileged": False} if self._actor else {})}
                self.bind(LocoTractionEnv(**kw))
            single = full.ndim == 1
            aug = self._residual.observe(full, episode_start, policy_obs=obs)
            if shared:  # one row per axle (copy-major: copy i, axle j -> 6 i + j), then back to (B, 6)
                b = 1 if aug.ndim == 1 else aug.shape[0]
                aug = self._layout.split(aug.reshape(b, -1))
                if episode_start is not None:
                    from .axle_policy import N_AXLES
                    episode_start = np.repeat(np.broadcast_to(np.asarray(episode_start, bool), (b,)), N_AXLES)
            u = self._act(aug, episode_start, deterministic)
            act = self._residual.act(np.asarray(u).reshape(-1, 6))
            return (act[0] if single else act), state
        u = self._act(obs, episode_start, deterministic)
        return to_env_action(u, obs, self.action_mode, self._mode_columns), state

    def _act(self, obs: np.ndarray, episode_start, deterministic: bool) -> np.ndarray:
        """The policy's output for the raw policy observations ``obs``: the asymmetric actor on them (it
        normalises its own columns), else the model on the normalised observation."""
        if self._actor is not None:
            return self._actor.predict(obs, deterministic=deterministic)[0]
        return self._policy(self.vecnormalize.normalize_obs(obs), episode_start, deterministic)

    def _policy(self, norm: np.ndarray, episode_start, deterministic: bool) -> np.ndarray:
        """The model's output for normalised observations (B, n) or (n,), through the frame stack and
        the LSTM state of each copy (both reset where ``episode_start`` is true, or for a new batch size)."""
        single = norm.ndim == 1
        x = norm[None] if single else norm
        n = x.shape[0]
        start = np.zeros(n, bool) if episode_start is None else np.broadcast_to(np.asarray(episode_start, bool), (n,))
        x = self._stacker(x, start)
        if self._recurrent:
            if self._lstm_state is None or self._lstm_state[0].shape[1] != n:
                self._lstm_state, start = None, np.ones(n, bool)
            u, self._lstm_state = self.model.predict(x, state=self._lstm_state, episode_start=start,
                                                     deterministic=deterministic)
        elif deterministic and self._fast is not None:
            u = self._fast(x)
        else:
            u, _ = self.model.predict(x, deterministic=deterministic)
        return u[0] if single else u

    def reset(self) -> None:
        """Forget every memory: the residual's, the frame stack, the LSTM state."""
        if self._residual is not None:
            self._residual.r = None
        self._stacker.reset()
        self._lstm_state = None


def load(name_or_path: str | Path):
    """A shipped agent by name (``available()``) or a ``train.py`` output directory (a ``PPOAgent``), or a
    distilled student's directory (``agents.distill``, a ``DistilledAgent``); torch infers on
    ``limit_torch_threads()``'s count (``INFERENCE_TORCH_THREADS`` unless a tool chose another)."""
    path = Path(name_or_path)
    if not (path / "model.zip").is_file() and not (path / "student.pt").is_file():
        path = ZOO / str(name_or_path)
    limit_torch_threads()
    if (path / "student.pt").is_file():
        from .distill import DistilledAgent
        if path.resolve().parent == ZOO.resolve():
            verify_shipped(path.resolve(), DISTILLED_FILES)
        return DistilledAgent(path)
    if not (path / "model.zip").is_file():
        raise ValueError(f"unknown agent {str(name_or_path)!r}: not a directory with model.zip, nor a shipped "
                         f"agent {available()}")
    if not (path / "vecnormalize.pkl").is_file():
        raise ValueError(f"{path / 'vecnormalize.pkl'}: missing (an agent directory holds model.zip and its "
                         "normalisation statistics)")
    if path.resolve().parent == ZOO.resolve():
        verify_shipped(path.resolve())
    return PPOAgent(path)


def student_directory(name: str) -> Path:
    """The directory of the distilled student ``name`` (``agents.distill``): a directory holding its files
    (``DISTILLED_FILES``) or a shipped student's name, as ``load`` resolves them; ``ValueError`` for any other."""
    for d in ([Path(name), ZOO / name] if name else []):
        if all((d / f).is_file() for f in DISTILLED_FILES):
            return d
    students = [a for a in available() if (ZOO / a / "student.pt").is_file()]
    raise ValueError(f"unknown student {name!r}: not a directory with a distilled student "
                     f"({', '.join(DISTILLED_FILES)}), nor a shipped one of {students}")


# a residual base "student:<agent>" (agents/residual.py, which agents.distill imports) is found and loaded here
from . import residual as _residual  # noqa: E402

_residual.find_student, _residual.load_student = student_directory, load
