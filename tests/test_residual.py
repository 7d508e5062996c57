"""The residual action mode (agents/residual.py): baseline + low-passed learned correction."""
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import gymnasium as gym

import agents
import baselines
import loco_env  # noqa: F401  (registers the env)
import train
from agents.residual import (Residual, ResidualEnvWrapper, ResidualVecWrapper, check_residual, extra_names,
                             residual_args)
from agents.wrappers import LOWPASS_ALPHA
from loco_env.sb3 import SB3VecEnv
from loco_env.vector import LocoTractionVectorEnv
from agents.training import PPO_HYPERPARAMS

PPO = ["--hyperparams", str(PPO_HYPERPARAMS)]  # agents/ppo.yml, not train.py's default (agents/ppo_fresh.yml)


def test_zero_residual_is_the_baseline_exactly():
    venv = LocoTractionVectorEnv(num_envs=3)
    res, ref = Residual(venv, "wear_pi", 0.25), baselines.make("wear_pi", venv)
    obs, _ = venv.reset(seed=[5, 6, 7], options={"scenario": "thesis_low_speed"})
    for t in range(60):
        aug = res.observe(obs, None)
        assert aug.shape == (3, obs.shape[1] + 12)
        a = res.act(np.zeros((3, 6)))
        b = ref.predict(obs, episode_start=np.ones(3, bool) if t == 0 else None)[0]
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(aug[:, -12:-6], b)
        obs, *_ = venv.step(a)


def test_thresholds_target_scales_the_base_thresholds():
    """u = 0 leaves wear_pi as it is; a positive residual raises each axle's creep and P/A
    thresholds (m = 1 + scale r), so the base cuts no more torque than at its own thresholds."""
    venv = LocoTractionVectorEnv(num_envs=2, version="LocoTraction-v0")
    res, ref = Residual(venv, "wear_pi", 0.5, "thresholds"), baselines.make("wear_pi", venv)
    obs, _ = venv.reset(seed=[5, 6], options={"scenario": "thesis_low_speed"})
    for t in range(80):
        res.observe(obs, None)
        a = res.act(np.zeros((2, 6)))
        np.testing.assert_array_equal(a, ref.predict(obs, episode_start=np.ones(2, bool) if t == 0 else None)[0])
        obs, *_ = venv.step(a)
    res.observe(obs, None)
    up = res.act(np.ones((2, 6)))
    np.testing.assert_allclose(res.base.threshold, ref.threshold * (1 + 0.5 * LOWPASS_ALPHA))
    np.testing.assert_allclose(res.base.wear_threshold, ref.wear_threshold * (1 + 0.5 * LOWPASS_ALPHA))
    assert np.all(up >= ref.predict(obs)[0] - 1e-6)


def test_log_thresholds_target_reaches_a_wide_range_and_uses_the_chosen_tuning():
    """target log_thresholds: thresholds × exp(scale r); u = 0 is the base with the asked tuning."""
    venv = LocoTractionVectorEnv(num_envs=2, version="LocoTraction-v0")
    res = Residual(venv, "wear_pi_retuned", 2.5, "log_thresholds", alpha=1.0, tuning="v1")
    ref = baselines.make("wear_pi_retuned", venv, tuning="v1")
    assert ref.threshold != baselines.make("wear_pi_retuned", venv).threshold  # the two tunings differ
    obs, _ = venv.reset(seed=[5, 6], options={"scenario": "thesis_low_speed"})
    res.observe(obs, None)
    np.testing.assert_array_equal(res.act(np.zeros((2, 6))), ref.predict(obs, episode_start=np.ones(2, bool))[0])
    res.observe(obs, None)
    res.act(np.array([[1, -1, 0.5, 0, 1, -1]] * 2, np.float32))
    m = np.exp(2.5 * np.array([1, -1, 0.5, 0, 1, -1]))
    np.testing.assert_allclose(res.base.threshold, ref.threshold * m[None].repeat(2, 0), rtol=1e-6)
    np.testing.assert_allclose(res.base.wear_threshold, ref.wear_threshold * m[None].repeat(2, 0), rtol=1e-6)
    assert m.max() * ref.threshold > 0.26 and m.min() * ref.threshold < 0.012  # crawl optimum and low-adhesion one


@pytest.mark.parametrize("alpha", [None, 0.1])
def test_residual_is_low_passed_and_scaled(alpha):
    """r_k = r_{k-1} + α (u_k − r_{k-1}), α the config's ``alpha`` (default LOWPASS_ALPHA)."""
    venv = LocoTractionVectorEnv(num_envs=1)
    obs, _ = venv.reset(seed=0, options={"scenario": "thesis_medium_speed"})
    cfg = {"base": "notch", "scale": 0.3, **({} if alpha is None else {"alpha": alpha})}
    a = LOWPASS_ALPHA if alpha is None else alpha
    res = Residual(venv, **residual_args(cfg))  # notch: base action 0, so the action is the scaled residual
    res.observe(obs, None)
    np.testing.assert_allclose(res.act(np.ones((1, 6))), 0.3 * a, rtol=1e-6)
    aug = res.observe(obs, None)
    np.testing.assert_allclose(aug[0, -6:], a, rtol=1e-6)  # the policy sees r_{k-1}
    r2 = a + a * (1 - a)
    np.testing.assert_allclose(res.act(np.full((1, 6), 5.0)), 0.3 * r2, rtol=1e-6)  # u clipped to 1
    res.observe(obs, np.ones(1, bool))  # an episode start forgets the residual
    np.testing.assert_array_equal(res.act(np.zeros((1, 6))), 0.0)


@pytest.mark.parametrize("cfg, match", [({"base": "bogus"}, "bogus"), ({"base": "oracle"}, "oracle"),
                                        ({"scale": 0.0}, "scale"), ({"scale": float("nan")}, "scale"),
                                        ({"gain": 1}, "gain"), ({"target": "speed"}, "target"),
                                        ({"target": "thresholds", "base": "fuzzy"}, "fuzzy"),
                                        ({"alpha": 0.0}, "alpha"), ({"alpha": 1.5}, "alpha"),
                                        ({"scale": 2.5}, "scale"), ({"scale": 4.5, "target": "log_thresholds"}, "4.5"),
                                        ({"target": "log_thresholds", "base": "mat_pno"}, "mat_pno"),
                                        ({"tuning": "v9"}, "v9")])
def test_bad_residual_settings_raise(cfg, match):
    with pytest.raises(ValueError, match=match):
        check_residual(cfg)


def test_vec_and_single_wrappers_agree():
    """The SB3 wrapper (train.py) and the gym wrapper (rl_zoo3) give the same observations and
    actions for the same outputs; terminal observations carry the 12 extra entries."""
    sv = ResidualVecWrapper(SB3VecEnv(1, max_episode_steps=30, version="LocoTraction-v0"), "wear_pi", 0.25)
    sv.seed(3)
    single = ResidualEnvWrapper(gym.make("LocoTraction-v0", max_episode_steps=30), "wear_pi", 0.25)
    o_v = sv.reset()
    o_s, _ = single.reset(seed=3)
    assert sv.observation_space.shape == single.observation_space.shape == (o_s.shape[0],)
    np.testing.assert_allclose(o_v[0], o_s, rtol=1e-6, atol=1e-7)
    rng = np.random.default_rng(0)
    for t in range(30):
        u = rng.uniform(-1, 1, (1, 6)).astype(np.float32)
        o_v, _, done, infos = sv.step(u)
        o_s, *_ = single.step(u[0])
        if done[0]:
            assert infos[0]["terminal_observation"].shape == o_s.shape
            np.testing.assert_allclose(infos[0]["terminal_observation"], o_s, rtol=1e-5, atol=1e-6)
        else:
            np.testing.assert_allclose(o_v[0], o_s, rtol=1e-5, atol=1e-6)
    assert done[0]
    assert len(extra_names()) == 12


def test_residual_training_and_loading(tmp_path):
    out = tmp_path / "res"
    train.main([*PPO, "-n", "512", "--n-envs", "4", "-p", "n_steps=128", "batch_size=256", "n_epochs=1",
                "action_mode=residual", "residual={base: pi_creep, scale: 0.2}", "--env-kwargs",
                "max_episode_steps=100", "--eval-freq", "0", "--checkpoint-freq", "0", "--no-progress", "-v", "0",
                "-o", str(out)])
    a, b = agents.load(out), agents.load(out)
    # --params merges into ppo.yml's residual block: base and scale replaced, its target kept
    assert a.action_mode == "residual" and {k: a.residual_config[k] for k in ("base", "scale")} == {
        "base": "pi_creep", "scale": 0.2}
    env = gym.make("LocoTraction-v0")
    obs, _ = env.reset(seed=1, options={"scenario": "thesis_low_speed"})
    acts = []
    for agent in (a, b):
        agent.bind(env)
        o, seq = obs, []
        env.reset(seed=1, options={"scenario": "thesis_low_speed"})
        for t in range(20):
            act, _ = agent.predict(o, episode_start=np.array([t == 0]))
            seq.append(act)
            o, *_ = env.step(act)
        acts.append(np.array(seq))
    np.testing.assert_array_equal(acts[0], acts[1])  # deterministic, state reset at the start
    assert acts[0].shape == (20, 6) and np.all(np.abs(acts[0]) <= 1)


def test_critic_warmup_holds_the_policy_and_trains_the_value_network():
    import torch
    from stable_baselines3 import PPO

    from agents.callbacks import CriticWarmup, actor_parameters
    venv = ResidualVecWrapper(SB3VecEnv(2, max_episode_steps=64), "wear_pi", 0.25)
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=2, seed=0, device="cpu")
    warm = CriticWarmup(10_000)
    pol = model.policy
    pi0 = [p.detach().clone() for p in (*pol.mlp_extractor.policy_net.parameters(), *pol.action_net.parameters(),
                                        pol.log_std)]
    vf0 = [p.detach().clone() for p in model.policy.mlp_extractor.value_net.parameters()]
    model.learn(256, callback=warm)
    pi1 = list(actor_parameters(model.policy))
    assert all(torch.equal(a, b) for a, b in zip(pi0, pi1))
    assert not all(torch.equal(a, b) for a, b in zip(vf0, model.policy.mlp_extractor.value_net.parameters()))
    assert all(p.requires_grad for p in pi1)  # released at the end of training


def test_domain_metrics_callback_aggregates_per_copy_values():
    """The rollout's logged means equal the per-copy arithmetic (force, creep, P/A, slip share, mass)."""
    from agents.callbacks import CREEP_SLIP, DomainMetricsCallback
    rng = np.random.default_rng(0)
    cb = DomainMetricsCallback()
    cb._on_rollout_start()
    steps = []
    for _ in range(3):
        infos = [{"creep": rng.uniform(0, 0.2, 6).tolist(), "total_tractive_force": float(rng.uniform(0, 4e5)),
                  "power_density": rng.uniform(0, 30, 6).tolist(), "total_mass_loss": float(rng.uniform(0, 1e-3))}
                 for _ in range(5)]
        infos[2]["terminal_observation"] = np.zeros(3)
        cb.locals = {"infos": infos}
        cb._on_step()
        steps.append(infos)
    force = [sum(d["total_tractive_force"] for d in s) / 5 for s in steps]
    pd = [sum(sum(d["power_density"]) / 6 for d in s) / 5 for s in steps]
    slip = [sum(max(d["creep"]) > CREEP_SLIP for d in s) / 5 for s in steps]
    np.testing.assert_allclose(cb._force, force, rtol=1e-12)
    np.testing.assert_allclose(cb._pd, pd, rtol=1e-12)
    np.testing.assert_allclose(cb._slip, slip, rtol=1e-12)
    np.testing.assert_allclose(cb._creep, [np.mean([d["creep"] for d in s]) for s in steps], rtol=1e-12)
    assert cb._peak == max(max(d["creep"]) for s in steps for d in s)
    assert cb._mass == [s[2]["total_mass_loss"] * 1e3 for s in steps]


@pytest.mark.parametrize("shared", [False, True])
def test_training_envs_carry_every_info_entry_their_readers_need(tmp_path, shared):
    """build_envs asks the SB3 adapter for the entries the domain metrics, VecMonitor and (shared axles)
    the axle rewards read, and a step's infos hold them."""
    from agents import training
    from agents.axle_policy import AxleVecEnv
    from agents.callbacks import DomainMetricsCallback
    args = train.make_parser().parse_args([*PPO, "--n-envs", "2", "-p", f"residual={{shared_axles: {str(shared).lower()}}}"])
    cfg = training.resolve_config(args)
    venv, eval_env = training.build_envs(cfg, tmp_path, 1)
    inner = venv
    while not isinstance(inner, SB3VecEnv):
        inner = inner.venv
    need = {*DomainMetricsCallback.INFO_KEYS, *training.MONITOR_INFO_KEYS, *(AxleVecEnv.INFO_KEYS if shared else ())}
    assert need <= set(inner.info_keys)
    inner.reset()
    _, _, _, infos = inner.step(np.zeros((inner.num_envs, 6), np.float32))
    assert all(need <= set(d) for d in infos)
    venv.close()
    eval_env.close()
