"""PPO anchored to its warm start (agents/anchored_ppo.py): with anchor_coef 0 it is SB3's PPO to the bit; the
anchor pulls the policy's mean to zero and nothing else; bad settings are refused by name."""
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import gymnasium as gym
import torch as th
from stable_baselines3 import PPO

import train
from agents.algorithms import algorithm_class
from agents.anchored_ppo import AnchoredPPO, check_anchor_coef
from agents.training import ROOT, resolve_config

SETTINGS = dict(n_steps=64, batch_size=32, n_epochs=2, learning_rate=1e-3, seed=3, device="cpu",
                policy_kwargs={"net_arch": [8, 8]})


def _trained(cls, steps=128, **kw):
    model = cls("MlpPolicy", gym.make("Pendulum-v1"), **{**SETTINGS, **kw})
    with th.no_grad():
        model.policy.action_net.bias.fill_(0.5)  # a mean away from the anchor
    model.learn(steps)
    return model


def _params(model):
    return [p.detach().numpy().copy() for p in model.policy.parameters()]


def _mean(model, n=256):
    obs = th.as_tensor(np.random.default_rng(0).uniform(-1, 1, (n, 3)), dtype=th.float32)
    with th.no_grad():
        return model._mean_actions(obs).numpy() if isinstance(model, AnchoredPPO) else \
            model.policy.get_distribution(obs).distribution.mean.numpy()


def test_anchor_zero_is_sb3_ppo_to_the_bit():
    a, b = _trained(PPO), _trained(AnchoredPPO, anchor_coef=0.0)
    for x, y in zip(_params(a), _params(b)):
        np.testing.assert_array_equal(x, y)
    np.testing.assert_array_equal(_mean(a), _mean(b))  # _mean_actions is the distribution's mean


def test_the_anchor_pulls_the_mean_to_zero():
    kw = dict(steps=1024, learning_rate=1e-2)  # 64 Adam steps of about 1e-2 each
    free, pulled = _trained(AnchoredPPO, anchor_coef=0.0, **kw), _trained(AnchoredPPO, anchor_coef=50.0, **kw)
    assert np.mean(_mean(pulled) ** 2) < 0.5 * np.mean(_mean(free) ** 2)
    assert np.mean(np.abs(_mean(free))) > 0.3  # without it the mean stays near its start (0.5)


@pytest.mark.parametrize("bad", [-1.0, float("nan"), float("inf"), "1", True, None])
def test_bad_anchor_coef_is_refused_by_value(bad):
    with pytest.raises(ValueError, match="anchor_coef"):
        check_anchor_coef(bad)


def test_anchor_coef_needs_anchored_ppo_and_is_checked_in_the_config():
    hp = str(ROOT / "agents" / "ppo_v2.yml")

    def resolve(*params):
        return resolve_config(train.make_parser().parse_args(["--hyperparams", hp, "-p", *params]))

    with pytest.raises(ValueError, match="anchored_ppo"):
        resolve("anchor_coef=1.0")
    with pytest.raises(ValueError, match="anchor_coef -2"):
        resolve("algo=anchored_ppo", "anchor_coef=-2")
    cfg = resolve("algo=anchored_ppo", "anchor_coef=1.0")
    assert cfg["algo"] == "anchored_ppo" and cfg["asymmetric_critic"] is True
    assert algorithm_class("anchored_ppo") is AnchoredPPO


def test_a_saved_anchored_model_loads_with_its_anchor(tmp_path):
    model = _trained(AnchoredPPO, anchor_coef=2.5)
    model.save(tmp_path / "m.zip")
    back = algorithm_class("anchored_ppo").load(tmp_path / "m.zip", device="cpu")
    assert isinstance(back, AnchoredPPO) and back.anchor_coef == 2.5
    np.testing.assert_array_equal(_mean(back), _mean(model))
    with pytest.raises(ValueError, match="Box"):
        AnchoredPPO("MlpPolicy", gym.make("CartPole-v1"))


def test_the_anchored_config_is_ppo_v2_with_the_anchor():
    import yaml
    v2, anch = (yaml.safe_load((ROOT / "agents" / f).read_text()) for f in ("ppo_v2.yml", "ppo_anchored.yml"))
    assert {k for k in {*v2, *anch} if v2.get(k) != anch.get(k)} == {"n_timesteps", "algo", "anchor_coef"}
    cfg = resolve_config(train.make_parser().parse_args(["--hyperparams", str(ROOT / "agents" / "ppo_anchored.yml")]))
    assert cfg["algo"] == "anchored_ppo" and cfg["anchor_coef"] == 1.0 and cfg["asymmetric_critic"] is True


def test_train_py_default_is_anchored_ppo_from_the_student_with_an_asymmetric_critic(tmp_path):
    """Issue 41 item 1: ``python train.py`` trains PPO (anchored) on suite v2 from the shipped student, the
    critic reading the privileged columns and the trained actor only measurements; the distillation that made
    the student stays available as a config."""
    import json

    import agents
    from agents import training
    from agents.asymmetric import AsymmetricActorCriticPolicy
    from loco_env.suite import SUITES
    from loco_env.task import observation_names
    assert training.DEFAULT_HYPERPARAMS.name == "ppo_anchored.yml"
    cfg = resolve_config(train.make_parser().parse_args([]))
    assert cfg["algo"] == "anchored_ppo" and cfg["asymmetric_critic"] is True
    assert cfg["residual"]["base"] == "student:distilled_v2" and cfg["env_kwargs"]["privileged"] is True
    assert cfg["suite"]["families"] == list(SUITES["v2"].names) and cfg["env_id"] == "LocoTraction-v4"
    out = tmp_path / "run"  # the default, shrunk to a smoke run on one family
    train.main(["-n", "256", "--n-envs", "2", "--eval-envs", "2", "-p", "suite={version: v2, families: [part_throttle]}",
                "n_steps=64", "batch_size=64", "n_epochs=1", "critic_warmup=128", "--eval-freq", "0",
                "--checkpoint-freq", "0", "--no-progress", "-v", "0", "-o", str(out)])
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["algorithm"] == "AnchoredPPO" and meta["asymmetric_critic"] is True
    a = agents.load(out)
    assert isinstance(a.model, AnchoredPPO) and isinstance(a.model.policy, AsymmetricActorCriticPolicy)
    assert not any(n.startswith("true_mu0") for n in meta["actor_observation_names"])
    env = gym.make("LocoTraction-v4")  # the ordinary env: no privileged column to read
    obs, _ = env.reset(seed=2, options={"scenario": "part_throttle"})
    assert obs.shape == (len(observation_names(False)),) and "true_mu0_1" in meta["observation_names"]
    act, _ = a.bind(env).predict(obs)
    assert env.action_space.contains(act)
    again = tmp_path / "again"  # resumed without --hyperparams: the run's own config, not agents/ppo.yml
    train.main(["--resume", str(out), "-n", "512", "--eval-freq", "0", "--checkpoint-freq", "0", "--no-progress",
                "-v", "0", "-o", str(again)])
    resumed = json.loads((again / "metadata.json").read_text())
    assert resumed["algorithm"] == "AnchoredPPO" and resumed["asymmetric_critic"] is True
    assert resumed["timesteps"] > meta["timesteps"] and resumed["residual"]["base"] == "student:distilled_v2"
    with pytest.raises(ValueError, match="distill"):  # the distillation: its own config, its own keys
        train.main(["--hyperparams", str(training.DISTILL_HYPERPARAMS), "-p", "rounds=1", "-o", str(tmp_path / "x")])
