"""TensorBoard logging of the domain metrics during PPO training (SB3 callback)."""
from __future__ import annotations

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

CREEP_SLIP = 0.15  # creep above which an axle counts as slipping (benchmark's slip events)


class DomainMetricsCallback(BaseCallback):
    """Per rollout: mean total tractive force (kN), mean and peak creep, mean P/A (W/mm²),
    fraction of steps with an axle slipping; per finished episode: mass loss (g).
    Logged as ``domain/*`` next to SB3's own ``rollout/*``."""

    INFO_KEYS = ("creep", "total_tractive_force", "power_density", "total_mass_loss")  # the info entries it reads

    def _on_rollout_start(self) -> None:
        self._force: list[float] = []
        self._creep: list[float] = []
        self._peak = 0.0
        self._pd: list[float] = []
        self._slip: list[float] = []
        self._mass: list[float] = []

    def _on_step(self) -> bool:
        infos = self.locals.get("infos", [])
        if not infos:
            return True
        # one array per key over the copies (a numpy call per copy was ~15 % of a PPO run under cProfile)
        creep = np.array([d["creep"] for d in infos])
        self._force.append(float(np.mean([d["total_tractive_force"] for d in infos])))
        self._creep.append(float(creep.mean()))
        self._peak = max(self._peak, float(creep.max()))
        self._pd.append(float(np.array([d["power_density"] for d in infos]).mean(axis=1).mean()))
        self._slip.append(float((creep.max(axis=1) > CREEP_SLIP).mean()))
        self._mass.extend(d["total_mass_loss"] * 1e3 for d in infos if "terminal_observation" in d)
        return True

    def _on_rollout_end(self) -> None:
        if not self._force:
            return
        self.logger.record("domain/tractive_force_kN", np.mean(self._force) / 1e3)
        self.logger.record("domain/creep_mean", np.mean(self._creep))
        self.logger.record("domain/creep_peak", self._peak)
        self.logger.record("domain/power_density_mean", np.mean(self._pd))
        self.logger.record("domain/slip_fraction", np.mean(self._slip))
        if self._mass:
            self.logger.record("domain/episode_mass_loss_g", np.mean(self._mass))


def actor_parameters(p):
    """The parameters of an SB3 actor-critic policy's actor (not the value network's)."""
    if getattr(p, "lstm_actor", None) is not None and not getattr(p, "shared_lstm", False):
        yield from p.lstm_actor.parameters()  # RecurrentPPO: the actor's own LSTM
    yield from p.mlp_extractor.policy_net.parameters()
    yield from p.action_net.parameters()
    if hasattr(p, "log_std"):
        yield p.log_std


class CriticWarmup(BaseCallback):
    """Hold the policy fixed for the first ``steps`` SB3 timesteps and train only the value
    network: a fresh critic's advantages are mostly its own error, and a residual policy that
    starts at a good controller (``agents/residual.py``) is pushed away from it by them
    (residual RL trains the critic first: Johannink et al., ICRA 2019, §IV)."""

    def __init__(self, steps: int) -> None:
        super().__init__()
        self.steps = int(steps)
        self.frozen = False

    def _set(self, frozen: bool) -> None:
        for param in actor_parameters(self.model.policy):
            param.requires_grad_(not frozen)
        self.frozen = frozen

    def _on_training_start(self) -> None:
        if self.model.num_timesteps < self.steps:
            self._set(True)

    def _on_rollout_start(self) -> None:
        if self.frozen and self.model.num_timesteps >= self.steps:
            self._set(False)

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        if self.frozen:
            self._set(False)
