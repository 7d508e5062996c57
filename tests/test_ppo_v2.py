"""PPO on suite v2 warm-started from the distilled student, with an asymmetric critic (issue 41,
agents/ppo_v2.yml): the student as the residual's base, the critic's privileged columns in training,
an actor that deploys on the ordinary env."""
import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import gymnasium as gym
import torch
import yaml

import agents
import loco_env  # noqa: F401  (registers the envs)
import train
from agents.asymmetric import AsymmetricActorCriticPolicy, measured_names, policy_observation_names
from agents.distill import Features, Student, check_config, observation_record
from agents.residual import LOWPASS_ALPHA, Residual, check_residual, extra_names
from agents.training import PPO_HYPERPARAMS, ROOT, resolve_config
from loco_env.task import observation_names
from loco_env.vector import LocoTractionVectorEnv
from loco_env.versions import version_kwargs

PPO_V2 = ROOT / "agents" / "ppo_v2.yml"
V4 = version_kwargs("LocoTraction-v4")


def make_student(path, seed: int = 0):
    """A distilled student's directory (``agents.distill.train``'s files) with untrained weights, cheaper than
    a DAgger run: its creep thresholds vary with the observation around e^-3.5 ≈ 3 %."""
    torch.manual_seed(seed)
    cfg = check_config({"suite": "v2", "families": ["part_throttle"], "hidden": [8]})
    feats = Features(observation_names(False))
    student = Student(feats.size, cfg["hidden"])
    with torch.no_grad():
        student.net[-1].bias.fill_(-3.5)
    path.mkdir(parents=True)
    torch.save(student.state(), path / "student.pt")
    meta = {"algo": "distill", "config": cfg, **observation_record("v2"), "feature_size": feats.size}
    (path / "metadata.json").write_text(json.dumps(meta))
    return path


@pytest.fixture(scope="module")
def student(tmp_path_factory):
    return make_student(tmp_path_factory.mktemp("student") / "s")


@pytest.mark.parametrize("privileged", [False, True])
def test_zero_residual_on_a_student_base_is_the_student_exactly(student, privileged):
    venv = LocoTractionVectorEnv(num_envs=2, **V4, privileged=privileged)
    res = Residual(venv, f"student:{student}", 0.5, "log_thresholds", 0.1)
    ref = agents.load(student).bind(venv)
    obs, _ = venv.reset(seed=[3, 4], options={"scenario": "crawling_low_adhesion"})
    acts = []
    for t in range(50):
        aug = res.observe(obs, None)
        assert aug.shape == (2, obs.shape[1] + 12)
        a = res.act(np.zeros((2, 6)))
        np.testing.assert_array_equal(a, ref.predict(obs, episode_start=np.ones(2, bool) if t == 0 else None)[0])
        acts.append(a)
        obs, *_ = venv.step(a)
    assert np.ptp(np.array(acts)) > 0.1  # it drives: not a constant action
    loop = res.base  # the student's ThresholdLoop; u = 1 scales its creep threshold by exp(0.5 α), P/A left alone
    wear = res.student.inner.wear_threshold
    res.observe(obs, None)
    res.act(np.ones((2, 6)))
    np.testing.assert_allclose(res.r, 0.1)
    np.testing.assert_allclose(res.student.inner.threshold, np.exp(loop.log_s) * np.exp(0.5 * res.r.astype(np.float64)),
                               rtol=1e-12)
    assert np.all(res.student.inner.wear_threshold == wear)
    assert np.ptp(np.exp(loop.log_s)) > 0  # the student sets a threshold per axle and copy


def test_student_base_settings_are_checked(student, tmp_path):
    ok = check_residual({"base": f"student:{student}", "target": "log_thresholds", "scale": 0.5})
    assert ok["base"] == f"student:{student}" and ok["tuning"] is None and ok["alpha"] == LOWPASS_ALPHA
    for target in ("thresholds", "torque"):
        with pytest.raises(ValueError, match="log_thresholds"):
            check_residual({"base": f"student:{student}", "target": target})
    with pytest.raises(ValueError, match="tuning"):
        check_residual({"base": f"student:{student}", "target": "log_thresholds", "tuning": "v2"})
    (tmp_path / "ppo_run").mkdir()
    (tmp_path / "ppo_run" / "model.zip").write_bytes(b"")  # a PPO run, not a student
    for name in ("surely_no_such_agent", "", str(tmp_path / "ppo_run"), "ppo"):
        with pytest.raises(ValueError, match="unknown student"):
            check_residual({"base": f"student:{name}", "target": "log_thresholds"})


def _resolve(*params, hyperparams=PPO_V2):
    return resolve_config(train.make_parser().parse_args(["--hyperparams", str(hyperparams), "-p", *params]))


def test_ppo_v2_config_is_ppo_yml_on_suite_v2_with_the_student_and_an_asymmetric_critic():
    v1, v2 = (yaml.safe_load(p.read_text()) for p in (PPO_HYPERPARAMS, PPO_V2))
    changed = {k for k in {*v1, *v2} if v1.get(k) != v2.get(k)}
    assert changed == {"n_timesteps", "suite", "env_id", "residual", "asymmetric_critic", "policy"}
    assert v2["residual"] == {"base": "student:distilled_v2", "target": "log_thresholds", "scale": 0.5,
                              "alpha": 0.1, "shared_axles": False}
    cfg = _resolve()
    assert cfg["asymmetric_critic"] is True and cfg["env_kwargs"]["privileged"] is True
    assert cfg["env_id"] == "LocoTraction-v4" and cfg["suite"]["version"] == "v2"
    assert cfg["suite"]["families"] == list(loco_env.suite.SUITES["v2"].names)
    assert cfg["n_timesteps"] <= 12_000_000 and cfg["critic_warmup"] == v1["critic_warmup"]


@pytest.mark.parametrize("params, match", [(["asymmetric_critic=1"], "true or false"),
                                           (["algo=tqc"], "tqc"), (["frame_stack=2"], "frame stack"),
                                           (["residual={shared_axles: true}"], "shared_axles"),
                                           (["policy=MlpLstmPolicy"], "MlpLstmPolicy"),
                                           (["action_mode=lowpass", "bc={teacher: oracle}"], "bc")])
def test_bad_asymmetric_settings_raise(params, match):
    with pytest.raises(ValueError, match=match):
        _resolve(*params)


def test_an_asymmetric_critic_trains_on_the_privileged_env_only_when_asked_for():
    with pytest.raises(ValueError, match="privileged"):
        resolve_config(train.make_parser().parse_args(["--hyperparams", str(PPO_V2), "--env-kwargs",
                                                       "privileged=false"]))
    assert _resolve("action_mode=lowpass")["env_kwargs"]["privileged"] is True  # any action mode
    plain = _resolve(hyperparams=PPO_HYPERPARAMS)
    assert "asymmetric_critic" not in plain and "privileged" not in plain["env_kwargs"]  # off unless asked for


def test_observation_names_of_the_policy_and_of_its_actor():
    priv = observation_names(True)
    names = policy_observation_names(priv, "residual")
    assert names == priv + extra_names() and policy_observation_names(priv, "lowpass") == priv
    assert measured_names(names) == observation_names(False) + extra_names()
    with pytest.raises(ValueError, match="privileged"):
        measured_names(observation_names(False))
    with pytest.raises(ValueError, match="frame stack"):
        policy_observation_names(priv, "residual", frame_stack=4)


def _rollout(agent, env, steps: int = 30, check=None):
    obs, _ = env.reset(seed=11, options={"scenario": "part_throttle"})
    seq = []
    for t in range(steps):
        if check is not None and t > 0:
            check(obs)
        act, _ = agent.predict(obs, episode_start=np.array([t == 0]))
        seq.append(act)
        obs, *_ = env.step(act)
    return np.array(seq)


def test_asymmetric_ppo_on_a_student_trains_loads_and_deploys_on_the_measured_env(student, tmp_path):
    out = tmp_path / "run"
    train.main(["--hyperparams", str(PPO_V2), "-n", "256", "--n-envs", "2", "--eval-envs", "2",
                "-p", f"residual={{base: 'student:{student}'}}", "suite={version: v2, families: [part_throttle]}",
                "n_steps=64", "batch_size=64", "n_epochs=1", "critic_warmup=128",
                "--eval-freq", "0", "--checkpoint-freq", "0", "--no-progress", "-v", "0", "-o", str(out)])
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["asymmetric_critic"] is True and meta["env_kwargs"]["privileged"] is True
    full = meta["observation_names"] + extra_names()
    assert meta["observation_names"] == observation_names(True)
    assert meta["actor_observation_names"] == observation_names(False) + extra_names()
    a = agents.load(out)
    policy = a.model.policy
    assert isinstance(policy, AsymmetricActorCriticPolicy)
    assert [full[c] for c in policy.actor_columns] == meta["actor_observation_names"]
    assert policy.mlp_extractor.value_net[0].in_features == len(full)  # the critic reads true_mu0_1..6 too
    assert policy.mlp_extractor.policy_net[0].in_features == len(full) - 6

    vn, cols = a.vecnormalize, [meta["observation_names"].index(n) for n in observation_names(False)]

    def same_as_the_model(obs):  # the actor on its columns by name = the SB3 policy on the full observation
        b, r = a._residual.b, a._residual.r
        aug = np.concatenate([obs[None], b, r], axis=1)
        want = a.model.predict(vn.normalize_obs(aug), deterministic=True)[0]
        got = a._act(np.concatenate([obs[None, cols], b, r], axis=1), None, True)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)

    penv = gym.make("LocoTraction-v4", privileged=True)
    priv = _rollout(a.bind(penv), penv, check=same_as_the_model)
    env = gym.make("LocoTraction-v4")
    measured = _rollout(agents.load(out).bind(env), env)
    unbound = _rollout(agents.load(out), gym.make("LocoTraction-v4"))  # the default: the measured env
    np.testing.assert_array_equal(measured, priv)
    np.testing.assert_array_equal(unbound, priv)
    assert np.all(np.abs(priv) <= 1) and np.ptp(priv) > 0
    with pytest.raises(ValueError, match="observation entries"):
        agents.load(out).predict(np.zeros(len(meta["observation_names"]) + 1, np.float32))
