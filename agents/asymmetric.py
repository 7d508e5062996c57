"""PPO with an asymmetric critic (issue 41): the actor sees the measurements, the critic sees more.

    actor  π(a | measurements)                          — what a deployed locomotive has
    critic V(measurements + privileged columns)         — e.g. ``true_mu0_1..6``, only the simulator knows

Train on the privileged env (``LocoTraction-v4``, ``privileged=True``) with
``PPO(AsymmetricActorCriticPolicy, venv, policy_kwargs={"actor_columns": actor_columns(privileged_names,
measured_names), ...})``.  The critic is thrown away at deployment, so its extra inputs only sharpen the
advantage estimates during training; ``measured_predictor`` then runs the actor on the observations of a
non-privileged env.  ``train.py`` does this for a config with ``asymmetric_critic: true`` (``agents/ppo_v2.yml``,
``agents/training.py``: the actor's columns by name, ``policy_observation_names`` / ``measured_names``), and
``agents.load`` runs such a run's actor on any env.  The idea is Pinto et al., "Asymmetric Actor Critic for
Image-Based Robot Learning", RSS 2018 (arXiv:1710.06542).

The split: SB3's ``ActorCriticPolicy`` with ``share_features_extractor=False``; the actor's features extractor is
``ColumnSelect(actor_columns)``, the critic's the full flattened observation.  SB3's ``MlpExtractor`` takes
one input width, so ``_build_mlp_extractor`` builds it for the full observation (the value net) and replaces
its policy net with one of the same ``net_arch`` on ``len(actor_columns)`` inputs.  ``get_distribution`` /
``_predict`` use only the actor branch, ``predict_values`` only the critic, ``forward`` /
``evaluate_actions`` each branch on its own features (SB3's own code paths for unshared extractors).
"""
from __future__ import annotations

from typing import Any, Sequence

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, MlpExtractor


def _check_columns(columns: Sequence[int], width: int) -> list[int]:
    """``columns`` as a list of ints, each in [0, width); ``ValueError`` otherwise."""
    cols = [int(c) for c in columns]
    if not cols or any(c != col or not 0 <= c < width for c, col in zip(cols, columns)):
        raise ValueError(f"actor_columns {list(columns)!r}: need a non-empty list of indices in [0, {width})")
    return cols


class ColumnSelect(BaseFeaturesExtractor):
    """Features extractor holding a column list: returns ``obs[..., columns]`` of a 1-D Box observation."""

    def __init__(self, observation_space: gym.spaces.Box, columns: Sequence[int]) -> None:
        if len(observation_space.shape) != 1:
            raise ValueError(f"ColumnSelect needs a 1-D Box observation, got shape {observation_space.shape}")
        cols = _check_columns(columns, observation_space.shape[0])
        super().__init__(observation_space, features_dim=len(cols))
        self.columns = cols
        self.register_buffer("index", th.as_tensor(cols, dtype=th.long), persistent=False)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return observations.index_select(-1, self.index)


class AsymmetricActorCriticPolicy(ActorCriticPolicy):
    """``ActorCriticPolicy`` whose actor reads only ``actor_columns`` of the observation and whose critic reads
    all of it.  Holds ``actor_columns`` (saved with the model); takes ActorCriticPolicy's other keyword
    arguments, except ``share_features_extractor`` (always False)."""

    def __init__(self, *args: Any, actor_columns: Sequence[int], **kwargs: Any) -> None:
        if kwargs.pop("share_features_extractor", False):
            raise ValueError("AsymmetricActorCriticPolicy: the actor and critic cannot share a features extractor")
        self.actor_columns = [int(c) for c in actor_columns]  # read by _build, which super().__init__ calls
        super().__init__(*args, share_features_extractor=False, **kwargs)

    def _build(self, lr_schedule) -> None:
        # the parent made two full-width extractors; the actor's becomes the column selection
        self.pi_features_extractor = ColumnSelect(self.observation_space, self.actor_columns)
        self.features_extractor = self.pi_features_extractor  # SB3's name for the actor's extractor
        super()._build(lr_schedule)

    def _build_mlp_extractor(self) -> None:
        super()._build_mlp_extractor()  # both nets on self.features_dim: the full observation (the critic's)
        actor = MlpExtractor(len(self.actor_columns), net_arch=self.net_arch, activation_fn=self.activation_fn,
                             device=self.device)
        self.mlp_extractor.policy_net = actor.policy_net
        self.mlp_extractor.latent_dim_pi = actor.latent_dim_pi

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return {**super()._get_constructor_parameters(), "actor_columns": list(self.actor_columns)}


def actor_columns(privileged_names: Sequence[str], measured_names: Sequence[str]) -> list[int]:
    """Indices of ``measured_names`` (in their order) within the privileged observation's ``privileged_names``;
    ``ValueError`` naming the measured names it lacks."""
    names = list(privileged_names)
    missing = [n for n in measured_names if n not in names]
    if missing:
        raise ValueError(f"measured observations {missing} are not in the privileged observation")
    return [names.index(n) for n in measured_names]


class MeasuredPredictor:
    """The actor of a trained asymmetric policy on measurement-only observations.

    Holds the policy, its ``columns`` (the actor's columns of the privileged observation) and, optionally,
    the normalisation of those columns (``mean``, ``std``, ``clip``).  ``predict(obs)`` takes observations
    of the non-privileged env, (n,) or (B, n) with n = ``len(measured_names)`` in the order the actor was
    built with, and returns ``(actions, state)`` like SB3's ``predict``: the deterministic (mean) action by
    default, clipped to the action space.  No privileged input and no critic are involved.
    """

    def __init__(self, model, measured_names: Sequence[str], obs_rms=None, clip_obs: float = 10.0,
                 epsilon: float = 1e-8) -> None:
        policy = getattr(model, "policy", model)
        if not isinstance(policy, AsymmetricActorCriticPolicy):
            raise ValueError(f"measured_predictor needs an AsymmetricActorCriticPolicy, got {type(policy).__name__}")
        self.policy, self.columns = policy, list(policy.actor_columns)
        self.measured_names = list(measured_names)
        if len(self.measured_names) != len(self.columns):
            raise ValueError(f"{len(self.measured_names)} measured names for an actor of {len(self.columns)} inputs")
        self.mean = self.std = None
        if obs_rms is not None:  # VecNormalize: (obs − mean) / sqrt(var + ε), clipped to ±clip_obs
            self.mean = np.asarray(obs_rms.mean, np.float64)[self.columns]
            self.std = np.sqrt(np.asarray(obs_rms.var, np.float64)[self.columns] + epsilon)
        self.clip = float(clip_obs)

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """``obs`` normalised with the training statistics of the actor's columns (unchanged without them)."""
        if self.mean is None:
            return obs
        return np.clip((obs - self.mean) / self.std, -self.clip, self.clip).astype(np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation, dtype=np.float32)
        if obs.shape[-1] != len(self.columns):
            raise ValueError(f"expected {len(self.columns)} measured observation entries, got {obs.shape[-1]}")
        x = th.as_tensor(self.normalize(obs).reshape(-1, len(self.columns)), device=self.policy.device)
        self.policy.set_training_mode(False)
        with th.no_grad():
            latent = self.policy.mlp_extractor.forward_actor(x)
            u = self.policy._get_action_dist_from_latent(latent).get_actions(deterministic=deterministic)
        u = u.cpu().numpy().reshape((-1, *self.policy.action_space.shape))
        space = self.policy.action_space
        u = self.policy.unscale_action(u) if self.policy.squash_output else np.clip(u, space.low, space.high)
        return (u[0] if obs.ndim == 1 else u), state


def measured_predictor(model, measured_names: Sequence[str], obs_rms=None, clip_obs: float = 10.0,
                       epsilon: float = 1e-8) -> MeasuredPredictor:
    """``MeasuredPredictor`` of ``model`` (a PPO or its policy) for observations named ``measured_names``.
    ``obs_rms``: the training ``VecNormalize``'s ``obs_rms`` (``mean``/``var`` of the full privileged
    observation; give its ``clip_obs`` and ``epsilon`` too), or None for unnormalised training."""
    return MeasuredPredictor(model, measured_names, obs_rms, clip_obs, epsilon)


def policy_observation_names(env_names: Sequence[str], action_mode: str = "absolute", shared_axles: bool = False,
                             frame_stack: int = 1) -> list[str]:
    """Names of the columns of a policy's observation: the env's, then the action mode's own (``residual``:
    ``agents.residual.extra_names()``); ``ValueError`` where the layout has no name per column (a frame stack,
    residual ``shared_axles``: one row per axle)."""
    if frame_stack > 1 or shared_axles:
        raise ValueError("asymmetric_critic needs the name of every observation column, which a frame stack "
                         "(frame_stack > 1) or residual shared_axles (one row per axle) does not give")
    from .residual import extra_names
    return list(env_names) + (extra_names() if action_mode == "residual" else [])


def measured_names(names: Sequence[str], power_density_estimate: bool = True) -> list[str]:
    """``names`` without the privileged ones (``true_mu0_1..6``: the privileged env's names that the measured
    env lacks), in their order; ``ValueError`` where there is no privileged one (not a privileged env)."""
    from loco_env.task import observation_names
    pde = power_density_estimate
    hidden = set(observation_names(True, pde)) - set(observation_names(False, pde))
    out = [n for n in names if n not in hidden]
    if len(out) == len(names):
        raise ValueError(f"asymmetric_critic: the observation has no privileged column ({sorted(hidden)}): "
                         "train it on the privileged env (privileged=True)")
    return out
