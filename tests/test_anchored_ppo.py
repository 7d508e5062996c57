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


def test_the_default_config_is_the_anchored_one_anchored_to_the_oracle():
    import yaml
    anch, teach = (yaml.safe_load((ROOT / "agents" / f).read_text()) for f in ("ppo_anchored.yml", "ppo_teacher.yml"))
    assert {k for k in {*anch, *teach} if anch.get(k) != teach.get(k)} == {"n_timesteps", "anchor_target"}
    assert teach["anchor_target"] == "oracle"


def test_the_default_config_is_ppo_teacher_from_each_seeds_own_student():
    """agents/ppo_fresh.yml (docs/training.md rows N and O): ppo_teacher.yml with student_per_seed and the base
    student distilled_v2_fresh; seed S resolves to the student distilled_v2_fresh_seedS."""
    import yaml
    teach, fresh = (yaml.safe_load((ROOT / "agents" / f).read_text()) for f in ("ppo_teacher.yml", "ppo_fresh.yml"))
    assert {k for k in {*teach, *fresh} if teach.get(k) != fresh.get(k)} == {"residual", "student_per_seed"}
    assert {k for k in teach["residual"] if teach["residual"][k] != fresh["residual"][k]} == {"base"}
    for seed, student in ((0, "distilled_v2_fresh"), (3000, "distilled_v2_fresh_seed3000")):
        cfg = resolve_config(train.make_parser().parse_args(["--seed", str(seed)]))
        assert cfg["residual"]["base"] == f"student:{student}"


def test_the_wide_config_is_the_default_with_the_residual_scale_doubled():
    """agents/ppo_teacher_wide.yml (docs/training.md row L) changes one entry of agents/ppo_teacher.yml."""
    import yaml
    teach, wide = (yaml.safe_load((ROOT / "agents" / f).read_text())
                   for f in ("ppo_teacher.yml", "ppo_teacher_wide.yml"))
    assert {k for k in {*teach, *wide} if teach.get(k) != wide.get(k)} == {"residual"}
    assert {k for k in teach["residual"] if teach["residual"][k] != wide["residual"][k]} == {"scale"}
    assert (teach["residual"]["scale"], wide["residual"]["scale"]) == (0.5, 1.0)


def test_the_standstill_config_is_the_default_with_standstill_starts():
    """agents/ppo_standstill.yml (docs/training.md row P) adds ``suite.standstill`` to agents/ppo_fresh.yml and
    changes nothing else; its suite resolves, the standstill families among the low-adhesion ones."""
    import yaml

    from agents.suite_env import check_suite
    fresh, stand = (yaml.safe_load((ROOT / "agents" / f).read_text()) for f in ("ppo_fresh.yml", "ppo_standstill.yml"))
    assert {k for k in {*fresh, *stand} if fresh.get(k) != stand.get(k)} == {"suite"}
    assert {k: v for k, v in stand["suite"].items() if k != "standstill"} == fresh["suite"]
    assert set(check_suite(stand["suite"])["standstill"]) == {"very_low_adhesion", "low_adhesion_mixed", "crawling",
                                                             "frequent_changes", "mu0_field"}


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
    assert training.DEFAULT_HYPERPARAMS.name == "ppo_fresh.yml"
    cfg = resolve_config(train.make_parser().parse_args([]))
    assert cfg["algo"] == "anchored_ppo" and cfg["asymmetric_critic"] is True and cfg["anchor_target"] == "oracle"
    assert cfg["residual"]["base"] == "student:distilled_v2_fresh" and cfg["env_kwargs"]["privileged"] is True
    assert cfg["suite"]["families"] == list(SUITES["v2"].names) and cfg["env_id"] == "LocoTraction-v4"
    out = tmp_path / "run"  # the default, shrunk to a smoke run on one family
    train.main(["-n", "256", "--n-envs", "2", "--eval-envs", "2", "-p", "suite={version: v2, families: [part_throttle]}",
                "n_steps=64", "batch_size=64", "n_epochs=1", "critic_warmup=128", "--eval-freq", "0",
                "--checkpoint-freq", "0", "--no-progress", "-v", "0", "--seed", "1000", "-o", str(out)])
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["algorithm"] == "AnchoredPPO" and meta["asymmetric_critic"] is True
    a = agents.load(out)
    assert isinstance(a.model, AnchoredPPO) and isinstance(a.model.policy, AsymmetricActorCriticPolicy)
    assert a.model.anchor_target == "oracle"  # trained against the oracle's labels, deployed without them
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
    assert meta["residual"]["base"] == "student:distilled_v2_fresh_seed1000"  # seed 1000's own student
    assert resumed["timesteps"] > meta["timesteps"] and resumed["residual"]["base"] == meta["residual"]["base"]
    assert meta["seed"] == 1000 and resumed["seed"] == 1000  # no --seed: the run's own
    with pytest.raises(ValueError, match="distill"):  # the distillation: its own config, its own keys
        train.main(["--hyperparams", str(training.DISTILL_HYPERPARAMS), "-p", "rounds=1", "-o", str(tmp_path / "x")])


class _Labelled(gym.Env):
    """Observations x ~ U(-1, 1)^3; each step's info carries tanh(2 x) of the observation it acted on: the
    'teacher residual' of that observation (what ResidualVecWrapper(teacher=True) reports)."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x = self.np_random.uniform(-1, 1, 3).astype(np.float32)
        return self.x, {}

    def step(self, action):
        from agents.residual import ResidualVecWrapper
        label = np.tanh(2.0 * self.x)
        self.x = self.np_random.uniform(-1, 1, 3).astype(np.float32)
        return self.x, 0.0, False, False, {ResidualVecWrapper.TEACHER_KEY: label}


def _labelled_model(**kw):
    from stable_baselines3.common.env_util import make_vec_env
    venv = make_vec_env(_Labelled, n_envs=2, seed=0)
    return AnchoredPPO("MlpPolicy", venv, anchor_target="oracle", **{**SETTINGS, **kw})


def test_the_oracle_anchor_stores_each_observation_with_its_own_label_and_pulls_the_mean_to_it():
    """anchor_target 'oracle': the rollout buffer keeps, beside each observation, the label the env reported
    for the step that acted on it (not the next one's), and the anchor pulls the mean to those labels."""
    from stable_baselines3.common.callbacks import BaseCallback

    from agents.anchored_ppo import TeacherRolloutBuffer
    model = _labelled_model(anchor_coef=0.0)
    assert isinstance(model.rollout_buffer, TeacherRolloutBuffer)

    class Grab(BaseCallback):  # the buffer as collected, before train() flattens it
        def _on_rollout_end(self):
            self.obs = self.model.rollout_buffer.observations.copy()
            self.teacher = self.model.rollout_buffer.teacher.copy()

        def _on_step(self):
            return True
    grab = Grab()
    model.learn(64, callback=grab)  # one rollout
    np.testing.assert_allclose(grab.teacher, np.tanh(2.0 * grab.obs), rtol=1e-6, atol=1e-7)
    obs = th.as_tensor(np.random.default_rng(1).uniform(-1, 1, (256, 3)), dtype=th.float32)
    target = np.tanh(2.0 * obs.numpy())
    free, pulled = (_labelled_model(anchor_coef=c, learning_rate=1e-2) for c in (0.0, 20.0))
    for m in (free, pulled):
        m.learn(4096)
    err = {m: np.mean((m._mean_actions(obs).detach().numpy() - target) ** 2) for m in (free, pulled)}
    assert err[pulled] < 0.1 * err[free] and err[pulled] < 0.02


def test_the_oracle_anchor_refuses_an_env_without_labels_and_bad_targets():
    with pytest.raises(ValueError, match="anchor_target 'teacher'"):
        AnchoredPPO("MlpPolicy", gym.make("Pendulum-v1"), anchor_target="teacher")
    model = AnchoredPPO("MlpPolicy", gym.make("Pendulum-v1"), anchor_target="oracle", **SETTINGS)
    with pytest.raises(RuntimeError, match="teacher label"):
        model.learn(64)


def test_anchor_target_is_checked_in_the_config():
    hp = str(ROOT / "agents" / "ppo_anchored.yml")

    def resolve(*params, path=hp):
        return resolve_config(train.make_parser().parse_args(["--hyperparams", path, "-p", *params]))

    assert resolve("anchor_target=oracle")["anchor_target"] == "oracle"
    with pytest.raises(ValueError, match="anchor_target 'teacher'"):
        resolve("anchor_target=teacher")
    with pytest.raises(ValueError, match="only for algo 'anchored_ppo'"):
        resolve("algo=ppo", "anchor_target=oracle")
    with pytest.raises(ValueError, match="student base"):
        resolve("anchor_target=oracle", "residual={base: wear_pi}")
    with pytest.raises(ValueError, match="shared_axles"):
        resolve("anchor_target=oracle", "residual={shared_axles: true}", "asymmetric_critic=false")


def test_the_residuals_teacher_label_is_the_oracles_creep_target_relative_to_the_student():
    """r* = clip((ln s*_oracle − ln s_student) / scale, −1, 1): where it is not clipped, the student's threshold
    scaled by exp(scale r*) is the oracle's creep target (the distillation's label, ThresholdLoop.teacher_log_s)."""
    from agents.residual import ResidualVecWrapper
    from loco_env.sb3 import SB3VecEnv
    from loco_env.versions import version_kwargs
    venv = SB3VecEnv(3, fixed_seed=[5, 6, 7], **{**version_kwargs("LocoTraction-v4"), "privileged": True,
                                                  "scenario": "low_adhesion_mixed"})
    w = ResidualVecWrapper(venv, base="student:distilled_v2", scale=0.5, target="log_thresholds", alpha=0.1,
                           teacher=True)
    loop = w.residual.base
    n_raw = venv.observation_space.shape[0]
    obs = w.reset()
    for _ in range(30):
        acted_on = obs[:, :n_raw]  # the env's observation the step acts on (the wrapper's first columns)
        obs, _, _, infos = w.step(np.zeros((3, 6), np.float32))
    r_star = np.stack([d[ResidualVecWrapper.TEACHER_KEY] for d in infos])
    label = loop.last_label.reshape(3, 6)
    np.testing.assert_allclose(label.ravel(), loop.teacher_log_s(acted_on))  # the acted-on state's, not the next
    free = np.abs(r_star) < 1.0
    assert free.any() and (~free).sum() < free.sum()
    np.testing.assert_allclose((loop.log_s + 0.5 * r_star)[free], label[free], rtol=1e-5, atol=1e-6)
    np.testing.assert_array_equal(np.abs(r_star[~free]), 1.0)
    assert np.all(np.sign(r_star[~free]) == np.sign((label - loop.log_s)[~free]))
    with pytest.raises(ValueError, match="student base"):
        ResidualVecWrapper(venv, base="wear_pi", scale=0.5, target="log_thresholds", teacher=True)
