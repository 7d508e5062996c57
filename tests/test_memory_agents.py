"""Agents with memory and other algorithms (agents/algorithms.py): frame stack, RecurrentPPO, TQC.
Tiny real training runs through train.py; the loaded agents act as they did in training."""
import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("sb3_contrib")

import agents
import train
from agents import training
from agents.algorithms import FrameStacker, check_algorithm, check_frame_stack, stack_frames
from loco_env.sb3 import SB3VecEnv
from loco_env.vector import LocoTractionVectorEnv
from agents.training import PPO_HYPERPARAMS

PPO = ["--hyperparams", str(PPO_HYPERPARAMS)]  # agents/ppo.yml, not train.py's default (agents/ppo_fresh.yml)



def tiny(*params: str) -> list[str]:
    """train.py arguments of a tiny run of the default config with ``params`` overridden."""
    return ["-n", "512", "--n-envs", "4", "-p", "n_steps=64", "batch_size=128", "n_epochs=1", "critic_warmup=128",
            *params, "--env-kwargs", "max_episode_steps=100", "--eval-freq", "0", "--checkpoint-freq", "256",
            "--no-progress", "-v", "0"]


def _rollout(agent, steps=30, seed=5):
    venv = LocoTractionVectorEnv(num_envs=2, max_episode_steps=steps + 1)
    agent.bind(venv)
    obs, _ = venv.reset(seed=[seed, seed + 1], options={"scenario": "thesis_low_speed"})
    out = []
    for t in range(steps):
        act, _ = agent.predict(obs, episode_start=np.ones(2, bool) if t == 0 else None)
        out.append(act)
        obs, *_ = venv.step(act)
    return np.array(out)


@pytest.fixture(scope="module", params=[["frame_stack=3"], ["algo=recurrent_ppo", "policy=MlpLstmPolicy"]],
                ids=["frame_stack", "recurrent_ppo"])
def memory_run(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("mem") / "run"
    train.main([*PPO, *tiny(*request.param), "-o", str(out)])
    return out


def test_memory_agent_records_and_replays_its_settings(memory_run):
    meta = json.loads((memory_run / "metadata.json").read_text())
    a = agents.load(memory_run)
    assert a.algo == meta["algo"] and a._stacker.k == meta["frame_stack"]
    assert (meta["algo"], meta["frame_stack"]) in {("ppo", 3), ("recurrent_ppo", 1)}
    first = _rollout(a)
    again = _rollout(agents.load(memory_run))
    np.testing.assert_array_equal(first, again)  # same agent, same episode: same actions, bit for bit
    a.reset()
    np.testing.assert_array_equal(_rollout(a), first)  # reset forgets the memory


def test_resume_keeps_the_checkpoints_algorithm_and_stack(memory_run, tmp_path):
    """Resuming under the default hyperparameter file learns and remembers as the checkpoint did."""
    ckpt = sorted((memory_run / "checkpoints").glob("rl_model_*_steps.zip"))[-1]
    out = tmp_path / "resumed"
    train.main([*PPO, "-n", "256", "--n-envs", "4", "-p", "n_steps=64", "batch_size=128", "n_epochs=1",
                "--env-kwargs", "max_episode_steps=100", "--eval-freq", "0", "--checkpoint-freq", "0",
                "--no-progress", "-v", "0", "--resume", str(ckpt), "-o", str(out)])
    first, again = (json.loads((d / "metadata.json").read_text()) for d in (memory_run, out))
    assert (again["algo"], again["frame_stack"], again["algorithm"]) == (first["algo"], first["frame_stack"],
                                                                         first["algorithm"])
    assert again["timesteps"] > int(ckpt.stem.split("_")[2])


def test_memory_agent_acts_as_in_training(memory_run):
    """A deployed agent, fed the raw observations, steps its env exactly as the training wrappers
    (residual -> frozen VecNormalize -> VecFrameStack, LSTM state carried) step a twin env, across an
    episode end: same rewards and ends, bit for bit."""
    import yaml
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.residual import ResidualVecWrapper, residual_args
    cfg = yaml.safe_load((memory_run / "config.yaml").read_text())
    a = agents.load(memory_run)
    twin = SB3VecEnv(2, fixed_seed=123, **cfg["env_kwargs"])
    chain = VecNormalize.load(str(memory_run / "vecnormalize.pkl"),
                              ResidualVecWrapper(twin, **residual_args(cfg["residual"])))
    chain.training, chain.norm_reward = False, False
    chain = stack_frames(chain, cfg["frame_stack"])
    env = SB3VecEnv(2, fixed_seed=123, **cfg["env_kwargs"])
    a.bind(env)
    seen = []  # what the deployed agent hands its model, and what the model answers
    model_predict = a.model.predict

    def spy(x, **kw):
        out = model_predict(x, **kw)
        seen.append((np.array(x), np.array(out[0])))
        return out

    a.model.predict = spy
    if a._fast is not None:  # the agent's deterministic path (agents.algorithms.deterministic_actor), spied alike
        fast = a._fast

        def fast_spy(x):
            out = fast(x)
            seen.append((np.array(x), np.array(out)))
            return out
        a._fast = fast_spy
    obs, raw = chain.reset(), env.reset()
    state, start = None, np.ones(2, bool)
    ends = 0
    for _ in range(130):  # max_episode_steps 100: crosses an episode end
        u, state = model_predict(obs, state=state, episode_start=start, deterministic=True)
        act, _ = a.predict(raw, episode_start=start)
        np.testing.assert_array_equal(seen[-1][0], obs)  # the same policy input (stack, normalisation)
        np.testing.assert_array_equal(seen[-1][1], u)    # the same output (LSTM state carried and reset)
        obs, rew_train, start, _ = chain.step(u)
        raw, rew, done, _ = env.step(act)
        np.testing.assert_array_equal(rew, rew_train)
        np.testing.assert_array_equal(done, start)
        ends += int(done.sum())
    assert ends == 2


def test_frame_stacker_matches_vec_frame_stack():
    venv = SB3VecEnv(3, fixed_seed=7, max_episode_steps=5)
    n = venv.observation_space.shape[0]
    stacked = stack_frames(venv, 3)
    mine = FrameStacker(3)
    got = stacked.reset()
    np.testing.assert_array_equal(mine(got[:, -n:]), got)
    rng = np.random.default_rng(0)
    for _ in range(12):  # crosses two episode ends; the older frames come from the stacker's own history
        obs, _, done, _ = stacked.step(rng.uniform(-0.2, 0.2, (3, 6)).astype(np.float32))
        np.testing.assert_array_equal(mine(obs[:, -n:], done), obs)


def test_tqc_trains_and_loads(tmp_path):
    out = tmp_path / "tqc"
    train.main(["--hyperparams", str(training.ROOT / "agents" / "tqc.yml"), "-n", "256", "--n-envs", "4",
                "-p", "learning_starts=64", "batch_size=64", "--env-kwargs", "max_episode_steps=100",
                "--eval-freq", "0", "--checkpoint-freq", "0", "--no-progress", "-v", "0", "-o", str(out)])
    a = agents.load(out)
    assert a.algo == "tqc" and type(a.model).__name__ == "TQC"
    np.testing.assert_array_equal(_rollout(a, 10), _rollout(agents.load(out), 10))


def test_bad_memory_settings_raise(tmp_path):
    with pytest.raises(ValueError, match="unknown algo 'dqn'"):
        check_algorithm("dqn")
    for k in (0, 2.5, True, 65):
        with pytest.raises(ValueError, match="frame_stack"):
            check_frame_stack(k)
    with pytest.raises(ValueError, match="MlpLstmPolicy"):
        train.main([*PPO, "-n", "64", "-p", "algo=recurrent_ppo", "-o", str(tmp_path / "never")])
    with pytest.raises(ValueError, match="critic_warmup"):
        train.main(["--hyperparams", str(training.ROOT / "agents" / "tqc.yml"), "-n", "64", "-p", "critic_warmup=10",
                    "-o", str(tmp_path / "never_tqc")])


@pytest.mark.parametrize("mode", ["absolute", "envelope_relative", "lowpass"])
def test_bc_targets_invert_the_action_modes(mode):
    from agents.wrappers import from_env_action, mode_columns, to_env_action
    from loco_env.task import observation_names
    names = observation_names(False)
    cols = mode_columns(names, mode)
    rng = np.random.default_rng(3)
    obs = rng.uniform(0.05, 1.0, (50, len(names))).astype(np.float32)
    u = rng.uniform(-1, 1, (50, 6)).astype(np.float32)
    if mode == "lowpass":  # previous actions in [-1, 1]
        obs[:, cols] = rng.uniform(-1, 1, (50, 6))
    a = to_env_action(u, obs, mode, cols)
    np.testing.assert_allclose(from_env_action(a, obs, mode, cols), u, atol=2e-6)


def test_bc_fits_the_actor_to_the_teacher():
    """The warm start moves the policy's mean toward the teacher's targets, and only the actor."""
    import torch
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.bc import teacher_rollouts, warm_start
    cfg = training.resolve_config(train.make_parser().parse_args(
        [*PPO, *tiny("action_mode=lowpass", "bc={teacher: oracle, epochs: 30, batch_size: 256}"),
         "--env-kwargs", "scenario=thesis_low_speed", "max_episode_steps=100"]))
    venv = VecNormalize(SB3VecEnv(4, **cfg["env_kwargs"]))
    venv.seed(0)
    model = training.build_model(cfg, venv)
    names = list(venv.get_attr("observation_names")[0])
    x, u = teacher_rollouts("oracle", cfg["env_kwargs"], 0, 4, names, "lowpass")
    assert np.abs(u).max() > 0.1  # a teacher that acts: the fit has something to learn

    def mse():
        with torch.no_grad():
            mean = model.policy.get_distribution(torch.as_tensor(venv.normalize_obs(x))).distribution.mean
        return float(torch.mean((mean - torch.as_tensor(u)) ** 2))

    critic = [p.detach().clone() for p in model.policy.mlp_extractor.value_net.parameters()]
    warm_start(model, venv, cfg["bc"], "lowpass", 0, 4, cfg["env_kwargs"])
    assert mse() < 0.5 * float(np.mean(u ** 2))  # better than half the fresh policy's (its u ≈ 0)
    for p, q in zip(critic, model.policy.mlp_extractor.value_net.parameters()):
        assert torch.equal(p, q)


def test_bad_bc_settings_raise():
    from agents.bc import check_bc
    with pytest.raises(ValueError, match="residual"):
        check_bc({}, "residual")
    with pytest.raises(ValueError, match="teacher 'nobody'"):
        check_bc({"teacher": "nobody"}, "lowpass")
    with pytest.raises(ValueError, match="unknown keys"):
        check_bc({"epoch": 3}, "lowpass")
    with pytest.raises(ValueError, match="epochs"):
        check_bc({"epochs": 0}, "lowpass")
    with pytest.raises(ValueError, match="rounds"):
        check_bc({"rounds": 1.5}, "lowpass")


def test_dagger_rounds_label_the_students_states():
    """With a student acting, the teacher labels the states the student visits (not its own)."""
    from agents.bc import teacher_rollouts
    from loco_env.task import observation_names
    kw = {"scenario": "thesis_low_speed", "max_episode_steps": 60}
    names = observation_names(False)
    x_t, u_t = teacher_rollouts("oracle", kw, 0, 2, names, "absolute")
    x_s, u_s = teacher_rollouts("oracle", kw, 0, 2, names, "absolute", student=lambda raw: np.zeros((len(raw), 6),
                                                                                                     np.float32))
    assert x_t.shape == x_s.shape and u_t.shape == u_s.shape == (120, 6)
    np.testing.assert_array_equal(x_t[:2], x_s[:2])  # same start
    assert not np.array_equal(x_t, x_s)               # then the student's own trajectory
    prev = [names.index(f"previous_action_{j}") for j in range(1, 7)]
    np.testing.assert_array_equal(x_s[2:, prev], 0.0)  # the applied actions were the student's zeros
    assert np.abs(u_s).max() > 0.1                      # while the teacher's labels act
