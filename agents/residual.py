"""Residual action mode: the agent corrects a designed baseline instead of replacing it.

    env action a_k = clip(b_k + scale · r_k, −1, 1),   r_k = r_{k−1} + α (u_k − r_{k−1})   (target "torque")
    env action a_k = b_k(thresholds × (1 + scale · r_k))                                (target "thresholds")
    env action a_k = b_k(thresholds × exp(scale · r_k))                                 (target "log_thresholds")

b_k is the baseline's action (``baselines.make(base, env)``, default the designed ``wear_pi``,
which reads only the ordinary observation) at the same observation, u_k ∈ [−1, 1] the policy
output, r_k the low-passed residual (α: ``alpha``, default ``agents.wrappers.LOWPASS_ALPHA``: a
memoryless Gaussian policy otherwise chatters, see ``agents/wrappers.py``), ``scale`` its authority as a
fraction of the env's torque scale.  With ``target: thresholds`` the residual instead scales the
base's creep and P/A thresholds per axle (``scale`` 0.5: 0.5–1.5 ×, i.e. 2–6 % creep and
17–51 W/mm² for ``wear_pi``): the agent supervises the designed loop and chooses how hard each
axle works, the loop does the fast regulation.  ``target: log_thresholds`` scales them by
exp(scale · r) instead (``scale`` ln 12 ≈ 2.5: 1/12–12 ×, i.e. 0.18–27 % creep for a 2.2 % base
threshold), a range that reaches both the 6–26 % creep that is reward-optimal at crawl speed and the
1.2–1.4 % at 20–50 km/h on low adhesion (issue 30).  ``tuning`` picks the base's parameter set
(``baselines.make(..., tuning=)``: None the v0 set, "v1" suite v1's).  ``base: "student:<agent>"`` (issue 41)
is a distilled student (``agents/distill.py``: a shipped agent's name or a directory with ``student.pt``) driving
its designed loop: with target ``log_thresholds`` (the only one it takes) the residual scales the creep
threshold the student sets per axle, exp(low-pass(ln s)) × exp(scale · r), and leaves the P/A threshold as the
student's loop has it (its tuned value); ``tuning`` is the student's own.  The policy observes the env's
observation followed by ``base_action_1..6`` (b_k; b_{k−1} for the thresholds targets, whose base acts after
the policy) and ``residual_1..6`` (r_{k−1}).  A fresh PPO policy outputs u ≈ 0
(SB3 initialises the action layer with gain 0.01), so training starts at the baseline and the
search is over corrections to it (residual policy learning: Johannink et al., "Residual
Reinforcement Learning for Robot Control", ICRA 2019; Silver et al., "Residual Policy
Learning", arXiv:1812.06298).

``Residual`` holds the per-copy state (the baseline's memories and r); ``ResidualVecWrapper``
(train.py, SB3 VecEnv) and ``ResidualEnvWrapper`` (a single env: rl_zoo3) apply it; a loaded
agent (``agents.load``) runs the same object, so training and deployment share one code path.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnvWrapper

from .wrappers import LOWPASS_ALPHA

DEFAULT_BASE = "wear_pi"
DEFAULT_SCALE = 0.25
# what the residual moves: the torque (added to the base's action) or the base's thresholds
TARGETS = ("torque", "thresholds", "log_thresholds")
THRESHOLD_TARGETS = ("thresholds", "log_thresholds")
MAX_SCALE = {"torque": 2.0, "thresholds": 2.0, "log_thresholds": 4.0}  # log: up to e^4 ≈ 55 ×
THRESHOLD_BASES = ("pi_creep", "wear_pi")  # designed creep loops with a creep (and P/A) threshold
STUDENT = "student:"  # base "student:<agent>": a distilled student's loop (agents/distill.py)
# How a student base is found and loaded: set by agents/__init__.py, which holds the zoo and ``load`` (this module
# sits below agents.distill, which imports it, so it cannot import them itself)
find_student: Callable[[str], Path] | None = None  # "<agent>" -> the student's directory; ValueError if none
load_student: Callable[[Path], Any] | None = None  # that directory -> its agents.distill.DistilledAgent


def extra_names() -> list[str]:
    """Names of the observation entries the residual mode appends."""
    return [f"base_action_{j}" for j in range(1, 7)] + [f"residual_{j}" for j in range(1, 7)]


# the keys of a residual config that build a ``Residual`` (``residual_args``)
RESIDUAL_ARGS = ("base", "scale", "target", "alpha", "tuning")


def check_residual(cfg: dict[str, Any] | None) -> dict[str, Any]:
    """``{"base": name, "scale": s, "target": t, "alpha": α, "tuning": None | "v1", "shared_axles": bool}``
    with defaults; ``ValueError`` naming a bad entry.  ``alpha``: the residual's low-pass coefficient per control
    period (time constant ≈ T/α).  ``shared_axles``: one policy per axle, learning from the axle's
    share of the reward (``agents/axle_policy.py``)."""
    cfg = dict(cfg or {})
    valid = sorted({*RESIDUAL_ARGS, "shared_axles"})
    unknown = set(cfg) - set(valid)
    if unknown:
        raise ValueError(f"residual: unknown keys {sorted(unknown)}; valid: {valid}")
    target = cfg.get("target", "torque")
    if target not in TARGETS:
        raise ValueError(f"residual target {target!r}: must be one of {list(TARGETS)}")
    shared = cfg.get("shared_axles", False)
    if not isinstance(shared, bool):
        raise ValueError(f"residual shared_axles {shared!r}: must be true or false")
    base = cfg.get("base", DEFAULT_BASE)
    _check_base(base, target, cfg.get("tuning"))
    scale = float(cfg.get("scale", DEFAULT_SCALE))
    if not (np.isfinite(scale) and 0.0 < scale <= MAX_SCALE[target]):
        raise ValueError(f"residual scale {scale!r}: must lie in (0, {MAX_SCALE[target]}] for target {target!r}")
    from baselines.tune import TUNINGS
    tuning = cfg.get("tuning")
    if tuning not in TUNINGS:
        raise ValueError(f"residual tuning {tuning!r}: must be one of {list(TUNINGS)}")
    alpha = float(cfg.get("alpha", LOWPASS_ALPHA))
    if not (np.isfinite(alpha) and 0.0 < alpha <= 1.0):
        raise ValueError(f"residual alpha {alpha!r}: must lie in (0, 1]")
    return {"base": base, "scale": scale, "shared_axles": shared, "target": target, "alpha": alpha,
            "tuning": tuning}


def is_student(base) -> bool:
    """Whether a residual base names a distilled student (``"student:<agent>"``)."""
    return isinstance(base, str) and base.startswith(STUDENT)


def student_directory(base: str) -> Path:
    """The directory of the student that base ``"student:<agent>"`` names (``agents.student_directory``: a
    directory holding a distilled student or a shipped one's name); ``ValueError`` naming the base otherwise."""
    try:
        return find_student(base[len(STUDENT):])
    except ValueError as exc:
        raise ValueError(f"residual base {base!r}: {exc}") from None


def run_student(cfg: dict) -> Path | None:
    """The directory of the student a run's resolved config starts from (its residual base
    ``"student:<agent>"``), None for any other base; ``ValueError`` when the named student is not found."""
    base = (cfg.get("residual") or {}).get("base")
    return student_directory(base) if is_student(base) else None


def _check_base(base, target: str, tuning) -> None:
    """``ValueError`` unless ``base`` is a non-privileged baseline (with creep thresholds for the thresholds
    targets) or a distilled student (target ``log_thresholds``, no ``tuning`` of its own)."""
    import baselines
    if is_student(base):
        student_directory(base)
        if target != "log_thresholds":
            raise ValueError(f"residual base {base!r} (a distilled student) takes target 'log_thresholds' (the "
                             f"student's creep threshold x exp(scale r)), not {target!r}")
        if tuning is not None:
            raise ValueError(f"residual base {base!r}: a student's loop has its own tuning; drop tuning {tuning!r}")
        return
    if base not in baselines.NAMES or base == "oracle":
        raise ValueError(f"residual base {base!r}: must be a non-privileged baseline of {list(baselines.NAMES)} "
                         f"or {STUDENT}<distilled agent>")
    if target in THRESHOLD_TARGETS and baselines.controller_of(base) not in THRESHOLD_BASES:
        raise ValueError(f"residual target {target!r} needs a base with creep thresholds {list(THRESHOLD_BASES)}, "
                         f"got {base!r}")


class ScaledThreshold:
    """Between a distilled student's ``ThresholdLoop`` and the designed loop it drives: the loop's base, which
    applies the creep threshold the student sets (``threshold``) × ``scale`` (per axle; 1: the student's own)."""

    def __init__(self, inner) -> None:
        self.inner = inner
        self.threshold = inner.threshold
        self.scale = 1.0

    def predict(self, *args, **kwargs):
        self.inner.threshold = self.threshold * self.scale
        return self.inner.predict(*args, **kwargs)

    def reset(self) -> None:
        self.inner.reset()


def student_loop(env, base: str):
    """(the student's ``ThresholdLoop`` on ``env``, its ``ScaledThreshold``) for base ``"student:<agent>"``."""
    agent = load_student(student_directory(base))
    agent.bind(getattr(env, "venv", env))  # an SB3 adapter: the vector env it holds (the loop reads its names)
    loop = agent._loop
    loop.base = scaled = ScaledThreshold(loop.base)
    return loop, scaled


def residual_args(cfg: dict[str, Any] | None) -> dict[str, Any]:
    """The keyword arguments of ``Residual`` (and its wrappers) for a residual config."""
    full = check_residual(cfg)
    return {k: full[k] for k in RESIDUAL_ARGS}


def observation_space(inner: gym.spaces.Box) -> gym.spaces.Box:
    """The env's observation space with the 12 residual entries (in [−1, 1]) appended."""
    low = np.concatenate([inner.low, -np.ones(12, np.float32)]).astype(np.float32)
    high = np.concatenate([inner.high, np.ones(12, np.float32)]).astype(np.float32)
    return gym.spaces.Box(low, high, dtype=np.float32)


class Residual:
    """Per-copy residual state over a batch; ``observe`` then ``act`` once per control period."""

    def __init__(self, env, base: str = DEFAULT_BASE, scale: float = DEFAULT_SCALE, target: str = "torque",
                 alpha: float = LOWPASS_ALPHA, tuning: str | None = None) -> None:
        import baselines
        cfg = check_residual({"base": base, "scale": scale, "target": target, "alpha": alpha, "tuning": tuning})
        self.base_name, self.scale, self.target, self.alpha = cfg["base"], cfg["scale"], cfg["target"], cfg["alpha"]
        self.student: ScaledThreshold | None = None  # a student base: what scales the creep threshold it sets
        if is_student(self.base_name):
            self.base, self.student = student_loop(env, self.base_name)
            self.thresholds: dict[str, Any] = {}
        else:
            self.base = baselines.make(self.base_name, env, tuning=cfg["tuning"])
            # thresholds target: the base's own thresholds, scaled per axle by m = 1 + scale · r
            self.thresholds = {k: getattr(self.base, k) for k in ("threshold", "wear_threshold")
                               if hasattr(self.base, k)}
        self.r: np.ndarray | None = None
        self.b: np.ndarray | None = None
        self.teacher_residual: np.ndarray | None = None  # with a teacher (``label_teacher``): r* of the last act
        self._raw: np.ndarray | None = None
        self._start: np.ndarray | None = None

    def label_teacher(self, env) -> None:
        """Label every ``act`` with the oracle's residual (training only: ``env`` privileged, issue 41):

            r*_k = clip((ln s*_k − ln s_k) / scale, −1, 1)   per axle,

        ln s*_k the privileged oracle's creep target in the measured-creep frame (``agents.distill.ThresholdLoop.
        teacher_log_s``, what the student was distilled from), ln s_k the student's own low-passed ln threshold at
        the same step: the residual that would have set the oracle's threshold (``teacher_residual``, (B, 6)).
        Needs a student base; ``ValueError`` otherwise."""
        if self.student is None:
            raise ValueError(f"a teacher label needs a student base (student:<agent>), not {self.base_name!r}")
        import baselines
        self.base.teacher = baselines.make("oracle", getattr(env, "venv", env))  # ValueError unless privileged

    def observe(self, raw_obs: np.ndarray, episode_start: np.ndarray | None,
                policy_obs: np.ndarray | None = None) -> np.ndarray:
        """The policy's observation for ``raw_obs`` (B, n) of the env the base was built on;
        copies where ``episode_start`` is true forget their memories first.  ``policy_obs``:
        the columns the policy reads (default ``raw_obs``)."""
        raw = np.asarray(raw_obs, dtype=np.float32)
        raw = raw[None] if raw.ndim == 1 else raw
        n = raw.shape[0]
        if self.r is None or self.r.shape[0] != n:
            self.r = np.zeros((n, 6), np.float32)
            self.b = np.zeros((n, 6), np.float32)
            self.base.reset()
            start = np.ones(n, bool)
        else:
            start = np.zeros(n, bool) if episode_start is None else np.asarray(episode_start, bool).reshape(n)
            self.r[start] = 0.0
            self.b[start] = 0.0
        if self.target == "torque":
            self.b = self._base_action(raw, start)
        else:  # the base acts once the policy has set its thresholds (act); it sees b_{k-1}
            self._raw, self._start = raw, start
        mine = raw if policy_obs is None else np.asarray(policy_obs, np.float32).reshape(n, -1)
        return np.concatenate([mine, self.b, self.r], axis=1)

    def _base_action(self, raw: np.ndarray, start: np.ndarray) -> np.ndarray:
        return np.asarray(self.base.predict(raw, episode_start=start)[0], np.float32).reshape(raw.shape[0], 6)

    def augment_terminal(self, raw_obs: np.ndarray, i: int) -> np.ndarray:
        """A terminal observation of copy ``i`` with the last base action and residual (for
        SB3's value bootstrap at truncation; leaves the state alone)."""
        return np.concatenate([np.asarray(raw_obs, np.float32), self.b[i], self.r[i]])

    def act(self, u: np.ndarray) -> np.ndarray:
        """Env actions for policy outputs ``u`` (B, 6), after ``observe`` of the same step."""
        u = np.clip(np.asarray(u, np.float32).reshape(self.r.shape), -1.0, 1.0)
        self.r = (self.r + self.alpha * (u - self.r)).astype(np.float32)
        if self.target == "torque":
            return np.clip(self.b + self.scale * self.r, -1.0, 1.0).astype(np.float32)
        r = self.r.astype(np.float64)
        m = np.exp(self.scale * r) if self.target == "log_thresholds" else 1.0 + self.scale * r
        if self.student is not None:
            self.student.scale = m
        for k, v in self.thresholds.items():
            setattr(self.base, k, v * m)
        self.b = self._base_action(self._raw, self._start)
        label = getattr(self.base, "last_label", None)
        if label is not None:  # r*: what the residual should have been at this step (label_teacher)
            gap = label.reshape(self.r.shape) - self.base.log_s
            self.teacher_residual = np.clip(gap / self.scale, -1.0, 1.0).astype(np.float32)
        return self.b.copy()


class ResidualVecWrapper(VecEnvWrapper):
    """The residual mode between an SB3 policy and an SB3 VecEnv of LocoTraction-v0."""

    TEACHER_KEY = "teacher_residual"  # with ``teacher``: each copy's info carries r* of the step (Residual.act)

    def __init__(self, venv, base: str = DEFAULT_BASE, scale: float = DEFAULT_SCALE, target: str = "torque",
                 alpha: float = LOWPASS_ALPHA, tuning: str | None = None, teacher: bool = False) -> None:
        super().__init__(venv, observation_space=observation_space(venv.observation_space))
        self.residual = Residual(venv, base, scale, target, alpha, tuning)
        self.teacher = bool(teacher)
        if self.teacher:
            self.residual.label_teacher(venv)

    def reset(self):
        self.residual.r = None
        return self.residual.observe(self.venv.reset(), None)

    def step_async(self, actions: np.ndarray) -> None:
        self.venv.step_async(self.residual.act(actions))

    def step_wait(self):
        obs, rew, done, infos = self.venv.step_wait()
        if self.teacher:  # the label of the observation the step acted on (the one SB3 stores next)
            for info, label in zip(infos, self.residual.teacher_residual):
                info[self.TEACHER_KEY] = label
        for i in np.flatnonzero(done):
            if "terminal_observation" in infos[i]:
                infos[i]["terminal_observation"] = self.residual.augment_terminal(infos[i]["terminal_observation"], i)
        return self.residual.observe(obs, done), rew, done, infos


class ResidualEnvWrapper(gym.Wrapper):
    """The residual mode around a single LocoTraction-v0 env (rl_zoo3's ``env_wrapper``)."""

    def __init__(self, env: gym.Env, base: str = DEFAULT_BASE, scale: float = DEFAULT_SCALE,
                 target: str = "torque", alpha: float = LOWPASS_ALPHA, tuning: str | None = None) -> None:
        super().__init__(env)
        self.observation_space = observation_space(env.observation_space)
        self.residual = Residual(env, base, scale, target, alpha, tuning)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.residual.r = None
        return self.residual.observe(obs, None)[0], info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(self.residual.act(action)[0])
        return self.residual.observe(obs, None)[0], reward, terminated, truncated, info
