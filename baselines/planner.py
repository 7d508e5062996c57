"""``planner``: privileged receding-horizon upper bound that plans on copies of the simulator.

Every ``replan`` control periods it copies the true state of each episode it drives (all
21 DOFs, the friction map ahead, the latched trigger, time, accumulated wear) into ``samples``
copies of ``LocoPhysics`` and improves a plan of per-axle actions over the next ``horizon``
periods by the cross-entropy method (Rubinstein 1999; as model-predictive control:
Chua et al. 2018, "PETS"):

    for each iteration:  a^(k) = clip(μ + σ ε^(k), −1, 1),  k = 1..K   (a^(1) = μ, a^(2) = 0)
                         R_j^(k) = Σ_h r_j(x_h^(k))   (per-axle share of the env's reward)
                         μ_j, σ_j ← mean, std of axle j's elite sequences (top ``elite``)
    plan_j = the sequence of the best sample of axle j in the last iteration
    plan   = the best, rolled out jointly, of that plan, the notch demand alone (a = 0) and the
             previous plan shifted

**Warm start** (``prior``, the reference of the benchmark's suite v1): given a recorded action
sequence per episode (the oracle's, ``agents/reference.py``), the plan is an offset δ on it,
a_t = clip(prior_t + δ_t, −1, 1); δ = 0 — the prior replayed — is always a candidate, so where no
sampled change earns more over the horizon the planner reproduces the prior's trajectory exactly
(the dynamics are deterministic given the actions).

with r_j axle j's share of the env's reward (``loco_env.reward.axle_rewards``, from the reward's
named terms; Σ_j r_j is the env's reward).  The plan is piecewise constant over
``knots`` segments; the next plan starts from this one shifted by ``replan`` periods.  The
reward of an axle depends on the others only through the car body and the weight transfer,
so selecting per axle uses one rollout batch for six small searches.  The dynamics are
deterministic given the actions (sensor noise enters only the observations), so the plan's
predicted reward is the reward the env pays.  It reads the simulator's state, not the
observation, and is far slower than real time (≈ 6 s per simulated second on two cores), so it
is outside ``baselines.NAMES`` (``baselines.PLANNERS``) and the benchmark runs it only when
named: ``python -m agents.benchmark --baselines planner oracle wear_pi --episodes 1 --random 4``.
"""
from __future__ import annotations

import numpy as np

from loco_env.physics.loco import PAD_POSITION, LocoPhysics
from loco_env.reward import axle_rewards as reward_shares
from loco_env.reward import envelope_force


def axle_rewards(physics: LocoPhysics, wear_weight: float) -> np.ndarray:
    """Per-axle share r_j of the env's reward at the physics' current outputs, (n, 6)."""
    p = physics.params
    return reward_shares(physics.tractive_force, physics.power_density, envelope_force(physics.speed, physics.notch, p),
                         wear_weight, p.wear.type3_power_density)


class Planner:
    """Cross-entropy receding-horizon planner on simulator copies (SB3 predictor protocol)."""

    name = "planner"

    def __init__(self, env, horizon: int = 20, knots: int = 4, samples: int = 24, iterations: int = 3,
                 replan: int = 5, elite: float = 0.25, sigma: float = 0.2, seed: int = 0,
                 prior: np.ndarray | None = None) -> None:
        base = getattr(env, "venv", None)
        env = base if base is not None and hasattr(base, "task") else env
        self.task = getattr(getattr(env, "unwrapped", env), "task", None)
        if self.task is None:
            raise ValueError(f"{env!r} is not a LocoTraction env (no task): the planner needs its simulator")
        for name, v, lo in (("horizon", horizon, 1), ("knots", knots, 1), ("samples", samples, 3),
                            ("iterations", iterations, 1), ("replan", replan, 1)):
            if not (isinstance(v, (int, np.integer)) and v >= lo):
                raise ValueError(f"planner {name} must be an integer >= {lo}, got {v!r}")
        if horizon % knots or replan > horizon:
            raise ValueError(f"planner horizon {horizon} must be a multiple of knots {knots} and >= replan {replan}")
        if not (0.0 < elite <= 1.0 and sigma > 0.0):
            raise ValueError(f"planner elite must lie in (0, 1] and sigma > 0, got elite={elite!r}, sigma={sigma!r}")
        self.horizon, self.knots, self.samples, self.iterations = horizon, knots, samples, iterations
        self.replan, self.sigma, self.seed = replan, sigma, seed
        self.n_elite = max(2, int(round(elite * samples)))
        self.prior = None if prior is None else np.asarray(prior, dtype=np.float64)
        if self.prior is not None and (self.prior.ndim != 3 or self.prior.shape[2] != 6
                                       or not np.all(np.isfinite(self.prior))):
            raise ValueError(f"planner prior must be finite actions of shape (episodes, steps, 6), "
                             f"got shape {self.prior.shape}")
        self.wear_weight = self.task.cfg.wear_weight
        self.copies: np.ndarray | None = None  # rows of the env this planner drives (default: all)
        self.n = 0

    def use_copies(self, rows) -> None:
        """Drive env copies ``rows`` (the benchmark gives each policy a slice of one batched env)."""
        self.copies = np.asarray(rows, dtype=np.int64)
        self.n = 0

    def reset(self) -> None:
        self.n = 0

    def _allocate(self, b: int) -> None:
        self.n = b
        self.rng = np.random.default_rng(self.seed)
        self._sims: dict[tuple[int, int], LocoPhysics] = {}  # planning copies by (episodes, clones each)
        self.plan = np.zeros((b, self.horizon, 6))  # actions, or offsets on the prior
        self.age = np.full(b, self.replan)  # periods since the last plan: plan now
        self.t = np.zeros(b, np.int64)      # periods since the episode started (index into the prior)
        if self.prior is not None and len(self.prior) != b:
            raise ValueError(f"planner prior holds {len(self.prior)} episodes but drives {b} env copies")

    def _prior(self, due: np.ndarray, steps: int) -> np.ndarray:
        """The prior's actions (d, steps, 6) from each copy's current period (its last one held); zeros
        without a prior."""
        if self.prior is None:
            return np.zeros((len(due), steps, 6))
        idx = np.minimum(self.t[due, None] + np.arange(steps)[None, :], self.prior.shape[1] - 1)
        return self.prior[due[:, None], idx]

    def _clone(self, rows: np.ndarray, k: int) -> LocoPhysics:
        """Planning copies holding ``k`` clones of each env copy in ``rows``."""
        src = self.task.physics
        dst = self._sims.get((len(rows), k))
        if dst is None:
            dst = self._sims[(len(rows), k)] = LocoPhysics(len(rows) * k, self.task.cfg.params, self.task.control_period)
        width = src.track.pos.shape[1]
        if dst.track.pos.shape[1] < width:
            dst._grow(width)
        rep = np.repeat(rows, k)
        dst.X[:] = src.X[rep]
        dst.out[:] = src.out[rep]
        dst.notch[:] = src.notch[rep]
        dst.track.pos[:] = PAD_POSITION  # padding beyond the source's table
        dst.track.pos[:, :width] = src.track.pos[rep]
        dst.track.par[:] = src.track.par[rep][:, -1:]
        dst.track.par[:, :width] = src.track.par[rep]
        dst.track.trans[:] = src.track.trans[rep]
        dst.track.trigger[:] = src.track.trigger[rep]
        return dst

    def _rollout(self, rows: np.ndarray, seqs: np.ndarray, base: np.ndarray | None = None) -> np.ndarray:
        """Per-axle returns (b, K, 6) of knot sequences ``seqs`` (b, K, knots, 6), offsets on the actions
        ``base`` (b, horizon, 6; default none), from the env's state."""
        b, k = seqs.shape[:2]
        if base is None:
            base = np.zeros((b, self.horizon, 6))
        sim = self._clone(rows, k)
        seg = self.horizon // self.knots
        total = np.zeros((b * k, 6))
        flat = seqs.reshape(b * k, self.knots, 6)
        base = np.repeat(base, k, axis=0)
        for h in range(self.horizon):
            sim.step(np.clip(base[:, h] + flat[:, h // seg], -1.0, 1.0) * self.task.max_torque)
            total += axle_rewards(sim, self.wear_weight)
        return total.reshape(b, k, 6)

    def _optimise(self, rows: np.ndarray, mean: np.ndarray, base: np.ndarray) -> np.ndarray:
        """Best knot plan (b, knots, 6), offsets on ``base`` (b, horizon, 6), starting from ``mean``."""
        b, K = len(rows), self.samples
        start = mean.copy()
        sigma = np.full_like(mean, self.sigma)
        for it in range(self.iterations):
            seqs = np.clip(mean[:, None] + sigma[:, None] * self.rng.standard_normal((b, K, self.knots, 6)), -1, 1)
            seqs[:, 0] = mean
            seqs[:, 1] = 0.0  # the notch demand alone, or the prior replayed
            ret = self._rollout(rows, seqs, base)                     # (b, K, 6)
            order = np.argsort(-ret, axis=1)                      # per axle, best first
            idx = order[:, :self.n_elite, :]                      # (b, E, 6) sample index per axle
            el = np.take_along_axis(seqs, idx[:, :, None, :].repeat(self.knots, axis=2), axis=1)  # (b, E, knots, 6)
            best = np.take_along_axis(seqs, order[:, :1, None, :].repeat(self.knots, axis=2), axis=1)[:, 0]
            mean = el.mean(axis=1)
            sigma = np.maximum(el.std(axis=1), 0.02)
        # the per-axle choice ignores how the axles couple (body, weight transfer): keep it only if,
        # rolled out jointly, it earns at least the notch demand alone and the shifted previous plan
        cands = np.stack([best, np.zeros_like(best), start], axis=1)  # (b, 3, knots, 6)
        joint = self._rollout(rows, cands, base).sum(axis=2)                # (b, 3)
        return cands[np.arange(b), np.argmax(joint, axis=1)]

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation)
        single = obs.ndim == 1
        b = 1 if single else obs.shape[0]
        rows = self.copies if self.copies is not None else np.arange(b)
        if len(rows) != b:
            raise ValueError(f"planner drives {len(rows)} env copies but got {b} observations")
        if b != self.n:
            self._allocate(b)
        elif episode_start is not None:
            start = np.asarray(episode_start, bool).reshape(b)
            self.plan[start] = 0.0
            self.age[start] = self.replan
            self.t[start] = 0
        due = np.flatnonzero(self.age >= self.replan)
        if due.size:
            seg = self.horizon // self.knots
            shifted = np.concatenate([self.plan[due, self.replan:], np.repeat(self.plan[due, -1:], self.replan, 1)], 1)
            mean = shifted[:, ::seg]                              # (d, knots, 6)
            best = self._optimise(rows[due], mean, self._prior(due, self.horizon))
            self.plan[due] = np.repeat(best, seg, axis=1)
            self.age[due] = 0
        offset = self.plan[np.arange(b), self.age]
        action = (offset if self.prior is None
                  else np.clip(self._prior(np.arange(b), 1)[:, 0] + offset, -1.0, 1.0)).astype(np.float32)
        self.age += 1
        self.t += 1
        return (action[0] if single else action), state
