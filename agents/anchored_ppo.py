"""PPO anchored to its warm start (issue 41): the clipped surrogate plus a pull of the policy's mean back to
the residual's zero, the controller it started from.

    loss = L_clip + c_ent · L_ent + c_vf · L_vf + anchor_coef · mean_batch( mean_axes( μ_θ(s)² ) )

μ_θ(s) is the Gaussian policy's mean action (the residual's command before its low-pass; ``agents/residual.py``:
μ = 0 is the warm start exactly).  With the exploration width σ held fixed the term is σ² · anchor_coef · 2 ·
KL(π_θ(·|s) ‖ N(0, σ²)) per action dimension: a KL penalty to the warm start, as in KL-regularised policy
optimisation against a reference policy (Jaques et al., "Way Off-Policy Batch Deep Reinforcement Learning of
Implicit Human Preferences in Dialog", arXiv:1907.00456; Ziegler et al., arXiv:1909.08593).  Why (docs/training.md,
issue 41): plain PPO from the distilled student drifts away from it where the advantage estimates are noise
(held-out return falling monotonically, row G); the anchor lets the mean move only where the advantage pulls
it consistently, and the stationary point balances the surrogate's gradient against 2 · anchor_coef · μ.

``anchor_target`` (default ``"warm_start"``) says where the mean is pulled: ``"warm_start"`` is μ = 0 above;
``"oracle"`` pulls it to the privileged oracle's residual r*(s) instead (``agents.residual.Residual.label_teacher``:
the residual that would set the oracle's creep target at the visited state), so the term becomes
anchor_coef · mean((μ_θ(s) − r*(s))²) on the policy's own, fresh states — PPO with a teacher term, as in
kickstarting (Schmitt et al., "Kickstarting Deep Reinforcement Learning", arXiv:1803.03835), the teacher's
target read from the privileged env during training only (the actor still sees measurements only).  The
labels travel in each copy's info (``ResidualVecWrapper(teacher=True)``), are stored beside the rollout
(``TeacherRolloutBuffer``, filled by ``TeacherLabels``) and shuffled with it.

``train()`` is stable-baselines3 2.9.2's ``PPO.train`` (MIT licence, ``stable_baselines3/ppo/ppo.py``) with
the anchor term added to the loss and logged as ``train/anchor_loss``; nothing else differs, and
``anchor_coef = 0`` is SB3's PPO update to the bit (tests/test_anchored_ppo.py).
"""
from __future__ import annotations

from typing import Any, Generator, NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.policies import BaseModel
from stable_baselines3.common.utils import explained_variance
from torch.nn import functional as F


def check_anchor_coef(value: Any) -> float:
    """``value`` as a float ≥ 0; ``ValueError`` naming it otherwise."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value < 0:
        raise ValueError(f"anchor_coef {value!r}: must be a finite number >= 0")
    return float(value)


ANCHOR_TARGETS = ("warm_start", "oracle")  # where the mean is pulled: μ = 0, or the oracle's residual r*(s)


def check_anchor_target(value: Any) -> str:
    """``value`` if it is one of ``ANCHOR_TARGETS``; ``ValueError`` naming it otherwise."""
    if value not in ANCHOR_TARGETS:
        raise ValueError(f"anchor_target {value!r}: must be one of {list(ANCHOR_TARGETS)}")
    return value


class TeacherSamples(NamedTuple):
    """SB3's ``RolloutBufferSamples`` plus the teacher's residual r* of each sample."""
    observations: th.Tensor
    actions: th.Tensor
    old_values: th.Tensor
    old_log_prob: th.Tensor
    advantages: th.Tensor
    returns: th.Tensor
    teacher_residual: th.Tensor


class TeacherRolloutBuffer(RolloutBuffer):
    """SB3's ``RolloutBuffer`` that also stores the teacher's residual r* (``pending``, set by ``TeacherLabels``
    before each ``add``) and returns it with every minibatch, shuffled with the rest."""

    def reset(self) -> None:
        super().reset()
        self.teacher = np.zeros((self.buffer_size, self.n_envs, self.action_dim), dtype=np.float32)
        self.pending: np.ndarray | None = None

    def add(self, *args: Any, **kwargs: Any) -> None:
        if self.pending is None:
            raise RuntimeError("TeacherRolloutBuffer.add without a teacher label: the env's infos carry none "
                               "(train on ResidualVecWrapper(teacher=True) with the TeacherLabels callback)")
        self.teacher[self.pos] = self.pending.reshape(self.n_envs, self.action_dim)
        self.pending = None
        super().add(*args, **kwargs)

    def get(self, batch_size: int | None = None) -> Generator[TeacherSamples, None, None]:
        if not self.generator_ready:  # flatten the labels as RolloutBuffer.get flattens its own arrays
            self.teacher = self.swap_and_flatten(self.teacher)
        yield from super().get(batch_size)

    def _get_samples(self, batch_inds: np.ndarray, env=None) -> TeacherSamples:
        return TeacherSamples(*super()._get_samples(batch_inds, env), self.to_torch(self.teacher[batch_inds]))


class TeacherLabels(BaseCallback):
    """Hands each step's teacher labels (the copies' infos, ``ResidualVecWrapper.TEACHER_KEY``) to the rollout
    buffer: SB3 calls ``on_step`` after ``env.step`` and before storing the observation the step acted on."""

    def _on_step(self) -> bool:
        from agents.residual import ResidualVecWrapper
        infos = self.locals["infos"]
        missing = [i for i, d in enumerate(infos) if ResidualVecWrapper.TEACHER_KEY not in d]
        if missing:
            raise RuntimeError(f"anchor_target 'oracle': copies {missing[:5]} report no teacher label "
                               f"(info key {ResidualVecWrapper.TEACHER_KEY!r}); train on the privileged env")
        self.model.rollout_buffer.pending = np.stack([d[ResidualVecWrapper.TEACHER_KEY] for d in infos])
        return True


class AnchoredPPO(PPO):
    """SB3 ``PPO`` with ``anchor_coef`` (≥ 0, default 0: plain PPO): the weight of the mean's pull to
    ``anchor_target`` (``ANCHOR_TARGETS``: the warm start μ = 0, or the oracle's residual, whose labels the env
    must carry). For Box actions with a Gaussian policy (the residual's); other arguments as ``PPO``."""

    def __init__(self, *args: Any, anchor_coef: float = 0.0, anchor_target: str = "warm_start",
                 **kwargs: Any) -> None:
        self.anchor_coef = check_anchor_coef(anchor_coef)
        self.anchor_target = check_anchor_target(anchor_target)
        if self.anchor_target == "oracle":
            kwargs["rollout_buffer_class"] = TeacherRolloutBuffer
        super().__init__(*args, **kwargs)
        space = getattr(self, "action_space", None)  # None while load() rebuilds the model without an env
        if space is not None and not isinstance(space, spaces.Box):
            raise ValueError(f"AnchoredPPO: a Box action space (the residual's), not {space}")

    def _init_callback(self, callback, progress_bar: bool = False):
        if self.anchor_target == "oracle":  # the labels' way into the buffer (TeacherLabels) runs first
            callback = CallbackList([TeacherLabels(), *([] if callback is None else
                                                        callback.callbacks if isinstance(callback, CallbackList)
                                                        else [callback])])
        return super()._init_callback(callback, progress_bar)

    def _mean_actions(self, observations: th.Tensor) -> th.Tensor:
        """μ_θ(s): the policy's Gaussian mean, with its graph (the actor branch only)."""
        pol = self.policy
        features = BaseModel.extract_features(pol, observations, pol.pi_features_extractor)
        return pol.action_net(pol.mlp_extractor.forward_actor(features))

    def train(self) -> None:  # SB3 2.9.2 PPO.train, plus the anchor (marked "anchor")
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        clip_range = self.clip_range(self._current_progress_remaining)  # type: ignore[operator]
        if self.clip_range_vf is not None:
            clip_range_vf = self.clip_range_vf(self._current_progress_remaining)  # type: ignore[operator]
        entropy_losses, pg_losses, value_losses, clip_fractions, anchor_losses = [], [], [], [], []
        continue_training = True
        for epoch in range(self.n_epochs):
            approx_kl_divs = []
            for rollout_data in self.rollout_buffer.get(self.batch_size):
                actions = rollout_data.actions
                values, log_prob, entropy = self.policy.evaluate_actions(rollout_data.observations, actions)
                values = values.flatten()
                advantages = rollout_data.advantages
                if self.normalize_advantage and len(advantages) > 1:
                    advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
                ratio = th.exp(log_prob - rollout_data.old_log_prob)
                policy_loss_1 = advantages * ratio
                policy_loss_2 = advantages * th.clamp(ratio, 1 - clip_range, 1 + clip_range)
                policy_loss = -th.min(policy_loss_1, policy_loss_2).mean()
                pg_losses.append(policy_loss.item())
                clip_fractions.append(th.mean((th.abs(ratio - 1) > clip_range).float()).item())
                if self.clip_range_vf is None:
                    values_pred = values
                else:
                    values_pred = rollout_data.old_values + th.clamp(values - rollout_data.old_values,
                                                                     -clip_range_vf, clip_range_vf)
                value_loss = F.mse_loss(rollout_data.returns, values_pred)
                value_losses.append(value_loss.item())
                entropy_loss = -th.mean(-log_prob) if entropy is None else -th.mean(entropy)
                entropy_losses.append(entropy_loss.item())
                loss = policy_loss + self.ent_coef * entropy_loss + self.vf_coef * value_loss
                if self.anchor_coef > 0:  # anchor: the mean's pull to the warm start (mu = 0) or the oracle's r*
                    target = rollout_data.teacher_residual if self.anchor_target == "oracle" else 0.0
                    anchor_loss = th.mean((self._mean_actions(rollout_data.observations) - target) ** 2)
                    anchor_losses.append(anchor_loss.item())
                    loss = loss + self.anchor_coef * anchor_loss
                with th.no_grad():
                    log_ratio = log_prob - rollout_data.old_log_prob
                    approx_kl_div = th.mean((th.exp(log_ratio) - 1) - log_ratio).cpu().numpy()
                    approx_kl_divs.append(approx_kl_div)
                if self.target_kl is not None and approx_kl_div > 1.5 * self.target_kl:
                    continue_training = False
                    if self.verbose >= 1:
                        print(f"Early stopping at step {epoch} due to reaching max kl: {approx_kl_div:.2f}")
                    break
                self.policy.optimizer.zero_grad()
                loss.backward()
                th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
                self.policy.optimizer.step()
            self._n_updates += 1
            if not continue_training:
                break
        explained_var = explained_variance(self.rollout_buffer.values.flatten(), self.rollout_buffer.returns.flatten())
        self.logger.record("train/entropy_loss", np.mean(entropy_losses))
        self.logger.record("train/policy_gradient_loss", np.mean(pg_losses))
        self.logger.record("train/value_loss", np.mean(value_losses))
        if anchor_losses:
            self.logger.record("train/anchor_loss", np.mean(anchor_losses))
        if self.anchor_target == "oracle":  # the anchor loss at μ = 0: 1 − anchor_loss / this = r*'s share explained
            self.logger.record("train/teacher_residual_ms", float(np.mean(self.rollout_buffer.teacher ** 2)))
        self.logger.record("train/approx_kl", np.mean(approx_kl_divs))
        self.logger.record("train/clip_fraction", np.mean(clip_fractions))
        self.logger.record("train/loss", loss.item())
        self.logger.record("train/explained_variance", explained_var)
        if hasattr(self.policy, "log_std"):
            self.logger.record("train/std", th.exp(self.policy.log_std).mean().item())
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/clip_range", clip_range)
        if self.clip_range_vf is not None:
            self.logger.record("train/clip_range_vf", clip_range_vf)
