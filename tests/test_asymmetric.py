"""The asymmetric actor-critic policy (agents/asymmetric.py): the actor reads only the measurements."""
import numpy as np
import pytest
import torch as th

from agents.asymmetric import AsymmetricActorCriticPolicy, ColumnSelect, actor_columns, measured_predictor
from loco_env.task import observation_names
from loco_env.versions import version_kwargs

PRIVILEGED = observation_names(True)
MEASURED = observation_names(False)
COLS = actor_columns(PRIVILEGED, MEASURED)
HIDDEN = [i for i in range(len(PRIVILEGED)) if i not in COLS]  # the privileged columns (true_mu0_1..6)


def test_actor_columns_pick_the_measurements_by_name():
    assert [PRIVILEGED[c] for c in COLS] == MEASURED
    assert [PRIVILEGED[c] for c in HIDDEN] == [f"true_mu0_{j}" for j in range(1, 7)]
    with pytest.raises(ValueError, match="'radar_speed'"):
        actor_columns(PRIVILEGED, MEASURED + ["radar_speed"])


def test_actor_ignores_privileged_columns_critic_reads_them():
    import gymnasium as gym
    obs_space = gym.spaces.Box(-5.0, 5.0, (len(PRIVILEGED),), np.float32)
    act_space = gym.spaces.Box(-1.0, 1.0, (6,), np.float32)
    th.manual_seed(0)
    policy = AsymmetricActorCriticPolicy(obs_space, act_space, lambda _: 3e-4, actor_columns=COLS,
                                         net_arch=[16, 16])
    assert isinstance(policy.pi_features_extractor, ColumnSelect)
    assert policy.mlp_extractor.policy_net[0].in_features == len(MEASURED)
    assert policy.mlp_extractor.value_net[0].in_features == len(PRIVILEGED)
    rng = np.random.default_rng(0)
    obs = rng.uniform(-1, 1, (4, len(PRIVILEGED))).astype(np.float32)
    moved = obs.copy()
    moved[:, HIDDEN] += 4.0
    a, _ = policy.predict(obs, deterministic=True)
    b, _ = policy.predict(moved, deterministic=True)
    np.testing.assert_array_equal(a, b)
    with th.no_grad():
        x, y = th.as_tensor(obs), th.as_tensor(moved)
        acts = th.as_tensor(a)
        v0, lp0, _ = policy.evaluate_actions(x, acts)
        v1, lp1, _ = policy.evaluate_actions(y, acts)
        th.testing.assert_close(lp0, lp1, rtol=0, atol=0)
        th.testing.assert_close(policy.get_distribution(x).mode(), policy.get_distribution(y).mode(), rtol=0, atol=0)
        th.testing.assert_close(policy.predict_values(x), v0)
        assert (policy.predict_values(x) - policy.predict_values(y)).abs().min() > 0
        assert (v0 - v1).abs().min() > 0
    with pytest.raises(ValueError, match="share"):
        AsymmetricActorCriticPolicy(obs_space, act_space, lambda _: 3e-4, actor_columns=COLS,
                                    share_features_extractor=True)


def test_trained_policy_deploys_on_measurements(tmp_path):
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from loco_env.sb3 import SB3VecEnv
    kw = version_kwargs("LocoTraction-v4")
    base = SB3VecEnv(2, privileged=True, max_episode_steps=64, **kw)
    assert list(base.get_attr("observation_names")[0]) == PRIVILEGED
    venv = VecNormalize(base, clip_obs=10.0)
    model = PPO(AsymmetricActorCriticPolicy, venv, n_steps=16, batch_size=16, n_epochs=1, seed=0, device="cpu",
                policy_kwargs={"actor_columns": COLS, "net_arch": [16, 16]})
    model.learn(32)
    model.save(tmp_path / "model.zip")
    loaded = PPO.load(tmp_path / "model.zip", device="cpu")
    assert isinstance(loaded.policy, AsymmetricActorCriticPolicy) and loaded.policy.actor_columns == COLS
    for p, q in zip(model.policy.state_dict().values(), loaded.policy.state_dict().values()):
        th.testing.assert_close(p, q, rtol=0, atol=0)

    plain = SB3VecEnv(2, max_episode_steps=64, **kw)  # the same state, without the privileged columns
    base.seed(5)
    plain.seed(5)
    full, measured = base.reset(), plain.reset()
    np.testing.assert_array_equal(full[:, COLS], measured)
    rms = venv.obs_rms
    agent = measured_predictor(loaded, MEASURED, obs_rms=rms, clip_obs=venv.clip_obs, epsilon=venv.epsilon)
    want, _ = loaded.predict(venv.normalize_obs(full), deterministic=True)
    got, _ = agent.predict(measured)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)
    np.testing.assert_allclose(agent.predict(measured[0])[0], want[0], rtol=0, atol=1e-6)
    raw = measured_predictor(loaded, MEASURED)  # no statistics: the raw observation goes in
    np.testing.assert_allclose(raw.predict(measured)[0], loaded.predict(full, deterministic=True)[0], atol=1e-6)
    with pytest.raises(ValueError, match="measured observation entries"):
        agent.predict(full)
