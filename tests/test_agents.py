"""train.py, agents.load and the benchmark: a tiny real training run and quick real rollouts."""
import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import gymnasium as gym
import yaml

import agents
import loco_env  # noqa: F401  (registers the env)
import train
from agents import training
from agents import benchmark
from loco_env.suite import BENCHMARK_SEED, EVAL_SEED, check_train_seeds, suite
from agents.training import PPO_HYPERPARAMS

PPO = ["--hyperparams", str(PPO_HYPERPARAMS)]  # agents/ppo.yml, not train.py's default (agents/ppo_fresh.yml)

TINY = ["-n", "1024", "--n-envs", "4", "-p", "n_steps=128", "batch_size=256", "n_epochs=1", "action_mode=envelope_relative",
        "--env-kwargs", "max_episode_steps=200", "--eval-freq", "512", "--eval-envs", "2",
        "--checkpoint-freq", "512", "--no-progress", "-v", "0"]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("ppo") / "tiny"
    train.main([*PPO, *TINY, "-o", str(out)])
    return out


def test_tiny_training_writes_everything(trained):
    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "command.txt", "metadata.json",
                 "monitor.csv", "eval.monitor.csv", "evaluations.npz"):
        assert (trained / name).is_file(), name
    assert list((trained / "checkpoints").glob("rl_model_*_steps.zip"))
    assert list((trained / "checkpoints").glob("rl_model_vecnormalize_*_steps.pkl"))
    meta = json.loads((trained / "metadata.json").read_text())
    assert meta["timesteps"] >= 1024 and meta["seed"] == 0 and meta["wall_time_s"] > 0
    assert meta["command"].startswith("python train.py") and len(meta["observation_names"]) == 45
    assert len(meta["observation_scales"]) == 45
    # monitor rows are real 200-step episodes: 4 copies x 1024/4 steps -> 4 episodes at least
    rows = (trained / "monitor.csv").read_text().splitlines()[2:]
    assert len(rows) >= 4 and all(int(r.split(",")[1]) == 200 for r in rows)


def test_loaded_agent_is_deterministic_and_normalises(trained):
    a, b = agents.load(trained), agents.load(str(trained))
    env = gym.make("LocoTraction-v0")
    obs, _ = env.reset(seed=1, options={"scenario": "thesis_low_speed"})
    batch = np.stack([obs, obs * 0.5])
    act_a, _ = a.predict(batch)
    act_b, _ = b.predict(batch)
    np.testing.assert_array_equal(act_a, act_b)
    assert act_a.shape == (2, 6) and np.all(np.abs(act_a) <= 1)
    # the normalisation really is applied: statistics moved away from the identity
    assert not np.allclose(a.vecnormalize.obs_rms.mean, 0.0)
    u, _ = a.model.predict(a.vecnormalize.normalize_obs(batch), deterministic=True)
    col = env.unwrapped.observation_names.index("envelope_ratio")
    assert a.action_mode == "envelope_relative"  # the fixture trains with a non-default mode
    np.testing.assert_allclose(act_a, np.clip(u, -1, 1) * np.clip(batch[:, col:col + 1], 0, 1), rtol=1e-6)


def test_agent_binds_to_privileged_env_by_name(trained):
    agent = agents.load(trained)
    plain = gym.make("LocoTraction-v0").unwrapped
    priv = gym.make("LocoTraction-v0", privileged=True).unwrapped
    obs_p, _ = priv.reset(seed=3, options={"scenario": "thesis_low_speed"})
    with pytest.raises(ValueError, match="expects 45"):
        agent.predict(obs_p)
    cols = [priv.observation_names.index(n) for n in plain.observation_names]
    np.testing.assert_array_equal(agent.bind(priv).predict(obs_p)[0], agents.load(trained).predict(obs_p[cols])[0])


def test_resume_continues_the_timestep_count(trained, tmp_path):
    ckpt = sorted((trained / "checkpoints").glob("rl_model_*_steps.zip"))[-1]
    out = tmp_path / "resumed"
    args = [a for a in TINY if not a.startswith("action_mode=")]
    train.main([*PPO, *args, "-n", "512", "--eval-freq", "0", "--checkpoint-freq", "0", "--resume", str(ckpt),
                "-o", str(out)])  # with --hyperparams: its file, under the checkpoint's action mode
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["timesteps"] > int(ckpt.stem.split("_")[2]) and meta["resumed_from"] == str(ckpt)
    assert meta["action_mode"] == "envelope_relative"  # from the checkpoint's run, not the YAML default


def test_bad_train_arguments_raise(tmp_path):
    with pytest.raises(ValueError, match="held out"):
        check_train_seeds(EVAL_SEED - 2, 4)
    with pytest.raises(ValueError, match="key=value"):
        training.parse_kv(["gamma"], "--params")
    with pytest.raises(ValueError, match="n_envs"):
        train.main([*PPO, "--n-envs", "0", "-o", str(tmp_path / "never")])
    with pytest.raises(ValueError, match="unknown agent"):
        agents.load("no_such_agent")


@pytest.mark.slow
def test_quick_benchmark_numbers_come_from_real_rollouts(tmp_path, trained):
    res = benchmark.main(["--quick", "--suite", "v0", "--agents", str(trained), "--baselines", "notch", "oracle",
                          "--scenarios", "thesis_low_speed", "random", "--output", str(tmp_path), "--no-progress"])
    for name in ("benchmark.md", "episodes.csv", "summary.csv", "pareto.png", "history_thesis_low_speed.png"):
        assert (tmp_path / name).is_file(), name
    row = next(r for r in res.episodes if r["policy"] == "notch" and r["scenario"] == "thesis_low_speed")
    # the same episode in a plain single env of suite v0's version (LocoTraction-v1), zero compensation, read from info
    assert "LocoTraction-v1 defaults" in (tmp_path / "benchmark.md").read_text()
    env = gym.make("LocoTraction-v1", privileged=True, max_episode_steps=10_000)
    env.reset(seed=BENCHMARK_SEED, options={"scenario": "thesis_low_speed"})
    forces, mass = [], 0.0
    for _ in range(500):
        _, _, _, _, info = env.step(np.zeros(6, np.float32))
        forces.append(info["total_tractive_force"])
        mass = info["total_mass_loss"]
    assert row["mean_force_kN"] == pytest.approx(np.mean(forces) / 1e3, rel=1e-12)
    assert row["mass_loss_g"] == pytest.approx(mass * 1e3, rel=1e-12)
    oracle = next(r for r in res.episodes if r["policy"] == "oracle" and r["scenario"] == "thesis_low_speed")
    assert oracle["utilisation"] == pytest.approx(1.0) and row["utilisation"] == pytest.approx(
        row["mean_force_kN"] / oracle["mean_force_kN"])
    assert "| notch |" in (tmp_path / "benchmark.md").read_text()


def test_baseline_specs_carry_parameters():
    """``NAME:KEY=VALUE,...`` builds the baseline with those parameters; agents parse to None."""
    from loco_env.vector import LocoTractionVectorEnv
    assert benchmark.parse_baseline_spec("wear_pi") == ("wear_pi", {})
    assert benchmark.parse_baseline_spec("wear_pi:threshold=0.03,wear_threshold=25.5") == (
        "wear_pi", {"threshold": 0.03, "wear_threshold": 25.5})
    assert benchmark.parse_baseline_spec("ppo") is None
    pol = benchmark.build_policy("wear_pi:threshold=0.03,wear_threshold=25.5", LocoTractionVectorEnv(num_envs=1))
    assert (pol.threshold, pol.wear_threshold) == (0.03, 25.5)
    for bad in ("wear_pi:threshold", "wear_pi:threshold=abc", "wear_pi:=3"):
        with pytest.raises(ValueError, match="KEY=NUMBER"):
            benchmark.parse_baseline_spec(bad)
    with pytest.raises(TypeError):  # an unknown parameter of the baseline
        benchmark.build_policy("wear_pi:gain=2", LocoTractionVectorEnv(num_envs=1))


def test_benchmark_rejects_unknown_scenario():
    with pytest.raises(ValueError, match="unknown scenario"):
        suite(1, 1, ["nowhere"])


def test_action_modes_map_policy_outputs():
    from agents.wrappers import mode_columns, to_env_action
    from loco_env.task import observation_names
    names = observation_names(False)
    obs = np.zeros((1, len(names)), np.float32)
    obs[0, names.index("envelope_ratio")] = 0.25
    prev = [names.index(f"previous_action_{j}") for j in range(1, 7)]
    obs[0, prev] = -0.4
    u = np.full((1, 6), -0.8, np.float32)
    np.testing.assert_allclose(to_env_action(u, obs, "absolute", mode_columns(names, "absolute")), u)
    np.testing.assert_allclose(to_env_action(u, obs, "envelope_relative", mode_columns(names, "envelope_relative")),
                               -0.2, rtol=1e-6)
    np.testing.assert_allclose(to_env_action(u, obs, "lowpass", mode_columns(names, "lowpass")), -0.6, rtol=1e-6)
    with pytest.raises(ValueError, match="action_mode"):
        from agents.wrappers import check_action_mode
        check_action_mode("bogus")


def test_seed_rows_spread_over_training_seeds():
    rows = [{"scenario": "s", "policy": p, "episodes": 2, **{k: v for k in benchmark.METRICS},
             **{k + "_std": 9.0 for k in benchmark.METRICS}} for p, v in (("a", 1.0), ("b", 3.0), ("c", 7.0))]
    out = benchmark.add_seed_rows(rows, {"a (2 seeds)": ["a", "b"]})
    g = next(r for r in out if r["policy"] == "a (2 seeds)")
    assert g["mean_reward"] == 2.0 and g["mean_reward_std"] == 1.0 and g["episodes"] == 4
    assert "| a (2 seeds) | 2.000 |" in "\n".join(benchmark.reward_matrix(out))


@pytest.mark.parametrize("name", ["ppo", "distilled"])
def test_a_loaded_agent_infers_on_the_inference_thread_count(name):
    """Issue 39: torch's default (a thread per core) spins against the env's threads for these tiny
    networks; ``agents.load`` sets ``INFERENCE_TORCH_THREADS`` whatever torch ran on before."""
    import torch
    before, other = torch.get_num_threads(), agents.INFERENCE_TORCH_THREADS + 1
    try:
        torch.set_num_threads(other)
        agents.load(name)
        assert torch.get_num_threads() == agents.INFERENCE_TORCH_THREADS
        assert agents.limit_torch_threads(other) == other == torch.get_num_threads()  # a tool's (--torch-threads)
        agents.load(name)
        assert torch.get_num_threads() == other  # ... which later loads keep
        for bad in (0, -1, 1.5, True):
            with pytest.raises(ValueError, match="torch threads"):
                agents.limit_torch_threads(bad)
    finally:
        agents.limit_torch_threads(agents.INFERENCE_TORCH_THREADS)
        torch.set_num_threads(before)
    assert agents.limit_torch_threads() == agents.INFERENCE_TORCH_THREADS


def test_shipped_agents_load_and_their_config_retrains(tmp_path):
    """Every shipped agent loads, acts in the action space, and its saved config.yaml is a valid
    --hyperparams file (how to reproduce it): the PPO agents of agents/ppo.yml, the distilled students
    of agents/distill.yml (three seeds), agents/distill_v2.yml and agents/distill_v2_fresh.yml (five each), and the PPO
    agents of train.py's default config (agents/ppo_fresh.yml, five seeds) and of the defaults before it
    (agents/ppo_teacher.yml, agents/ppo_anchored.yml, five each)."""
    import yaml
    from agents.distill import DistilledAgent
    from loco_env.versions import BENCHMARK_ENV_ID, VERSIONS, version_kwargs
    assert {"ppo", "ppo_seed1000", "ppo_seed2000"} <= set(agents.available())  # >= 3 seeds of the PPO config
    assert {"distilled", "distilled_seed1000", "distilled_seed2000"} <= set(agents.available())  # and of the default
    env = gym.make(BENCHMARK_ENV_ID)
    obs, _ = env.reset(seed=5, options={"scenario": "thesis_low_speed"})
    for name in agents.available():
        a = agents.load(name)
        cfg = yaml.safe_load((a.directory / "config.yaml").read_text())
        assert a.metadata["command"].startswith("python train.py") and cfg["env_id"] in VERSIONS, name
        if not isinstance(a, DistilledAgent):
            assert a.metadata["timesteps"] >= cfg["n_timesteps"]
            # recorded before each version's arguments named it: the config's env_id completes them; an
            # asymmetric critic trained on the privileged env (its actor reads only the measurements)
            extra = {"privileged": True} if cfg.get("asymmetric_critic") else {}
            assert a.trained_env_kwargs() == {**version_kwargs(cfg["env_id"]), **extra}, name
        act, _ = a.bind(env).predict(obs)
        assert env.action_space.contains(act)
    def seeds(name):  # the five shipped seeds of a config
        return (name, *(f"{name}_seed{s}" for s in (1000, 2000, 3000, 4000)))
    for hyper, names in ((training.PPO_HYPERPARAMS, ("ppo", "ppo_seed1000", "ppo_seed2000")),
                         (training.DISTILL_V1_HYPERPARAMS, ("distilled", "distilled_seed1000", "distilled_seed2000")),
                         (training.ROOT / "agents" / "distill_v2.yml", seeds("distilled_v2")),
                         (training.DISTILL_HYPERPARAMS, seeds("distilled_v2_fresh"))):
        default = yaml.safe_load(open(hyper))
        default = training.resolve_env(default) if default.get("algo") != "distill" else default
        for name in names:  # the config, trained as shipped
            cfg = yaml.safe_load((agents.ZOO / name / "config.yaml").read_text())
            if "env_kwargs" in cfg:  # shipped before each version's arguments named it
                cfg["env_kwargs"] = {"version": cfg["env_id"], **cfg["env_kwargs"]}
            assert {k: cfg[k] for k in default} == default, name
    teacher, anchored = (training.ROOT / "agents" / f for f in ("ppo_teacher.yml", "ppo_anchored.yml"))  # defaults before
    for name, hyper, ran in [*((n, training.DEFAULT_HYPERPARAMS, teacher) for n in seeds("ppo_fresh")),
                             *((n, teacher, teacher) for n in seeds("ppo_teacher")),
                             *((n, anchored, anchored) for n in seeds("ppo_anchored"))]:  # resolved as train.py does
        cfg = yaml.safe_load((agents.ZOO / name / "config.yaml").read_text())
        want = training.resolve_config(train.make_parser().parse_args(["--hyperparams", str(hyper),
                                                                       "--seed", str(cfg["seed"])]))
        # ppo_fresh ran as ppo_teacher.yml with its seed's student given by -p: the config agents/ppo_fresh.yml resolves to
        assert cfg.pop("hyperparams_file") == training.recorded_path(ran) and cfg == want, name
    cfg = agents.load("ppo").directory / "config.yaml"
    train.main(["--hyperparams", str(cfg), "-n", "512", "--n-envs", "2", "-p", "n_steps=256", "batch_size=256",
                "n_epochs=1", "--eval-freq", "0", "--checkpoint-freq", "0", "--no-progress", "-v", "0",
                "-o", str(tmp_path / "repro")])
    assert (tmp_path / "repro" / "model.zip").is_file()


def test_a_cycle_of_successors_is_refused(monkeypatch):
    monkeypatch.setattr(agents, "superseded_by", {"a": "b", "b": "a", "c": None}.get)
    assert agents.successor("c") == "c"
    with pytest.raises(ValueError, match="cycle"):
        agents.successor("a")


def test_superseded_agents_name_a_shipped_successor_and_leave_the_v2_benchmark():
    """A superseded agent stays loadable (the tables it was published in) but names a shipped successor (at the
    end of its chain one trained on the benchmark's version), and the suite v2 benchmark's default agents
    (agents.current()) leave it out."""
    import yaml
    from loco_env.versions import BENCHMARK_ENV_ID
    old = [n for n in agents.available() if agents.superseded_by(n)]
    assert {"distilled", "distilled_seed1000", "distilled_seed2000"} <= set(old)
    assert {"ppo_v4", "ppo"} <= set(old) and agents.successor("ppo") == "ppo_fresh"  # ppo -> ppo_v4 -> ...
    for name in old:
        new = agents.successor(name)
        assert agents.superseded_by(name) in agents.available() and new in agents.current(), name
        assert name not in agents.current() and agents.successor(new) == new, name
        assert yaml.safe_load((agents.ZOO / new / "config.yaml").read_text())["env_id"] == BENCHMARK_ENV_ID
    assert set(agents.current()) | set(old) == set(agents.available())
    from agents.benchmark import default_agents
    assert default_agents("v2") == agents.current() and set(old) <= set(default_agents("v1"))


def test_shipped_agent_acts_deterministically():
    """Two loads of the shipped default agent, each bound to its own env, give bit-identical
    actions over an episode start on the low-speed case (the residual's memories included)."""
    runs = []
    for _ in range(2):
        env = gym.make("LocoTraction-v0")
        agent = agents.load("ppo").bind(env)
        obs, _ = env.reset(seed=7, options={"scenario": "thesis_low_speed"})
        seq = []
        for t in range(150):
            act, _ = agent.predict(obs, episode_start=np.array([t == 0]))
            seq.append(act)
            obs, *_ = env.step(act)
        runs.append(np.array(seq))
    np.testing.assert_array_equal(runs[0], runs[1])


@pytest.mark.parametrize("name", agents.available())
def test_shipped_agent_observation_layout_matches_env(name):
    """The names and scales an agent was trained with (metadata.json) are the env's today: a
    change of the observation layout or of a scale cannot pass unnoticed."""
    meta = json.loads((agents.ZOO / name / "metadata.json").read_text())
    kw = {k: v for k, v in meta["env_kwargs"].items() if k in ("privileged", "power_density_estimate")}
    env = gym.make("LocoTraction-v0", **kw).unwrapped
    assert meta["observation_names"] == env.observation_names
    assert len(meta["observation_scales"]) == len(meta["observation_names"])
    # equal, except the speed scale: agents trained before issue 11 used the rounded 35.5556 m/s, the env now
    # derives it from DriveParams.max_speed = 128/3.6 (1.6e-6 relative; any real change of a scale is far larger)
    np.testing.assert_allclose(meta["observation_scales"], env.observation_scales, rtol=2e-6, atol=0)
    # the scales are what decode_observation applies
    decoded = env.decode_observation(np.ones(len(env.observation_names)))
    for n, scale in zip(meta["observation_names"], meta["observation_scales"]):
        feature, _, axle = n.rpartition("_")
        value = decoded[feature][int(axle) - 1] if axle.isdigit() else decoded[n]
        assert value == pytest.approx(scale, rel=2e-6), n


def test_overall_regrinding_columns_are_relative_to_pi_creep():
    rows = [{"policy": p, "scenario": s, "mean_reward": 0.5, "utilisation": 1.0, "mass_loss_g": m, "slip_events": 0.0,
             "time_above_s": 0.0} for p, m in (("pi_creep", 1.0), ("wear_pi", 0.18)) for s in ("a", "b")]
    out = {r["policy"]: r for r in benchmark.overall(rows)}
    assert out["pi_creep"]["grinding_interval"] == 1.0 and out["pi_creep"]["regrinding_cost"] == 1.0
    # Ch. VI: 18 % of the creep controller's wear → 2.36× the grinding interval, 42.4 % of the cost
    assert out["wear_pi"]["grinding_interval"] == pytest.approx(2.357, abs=1e-3)
    assert out["wear_pi"]["regrinding_cost"] == pytest.approx(0.424, abs=1e-3)
    assert np.isnan(benchmark.overall([dict(rows[2], policy="x")])[0]["grinding_interval"])  # no reference row
    assert "grinding interval vs pi_creep" in benchmark.markdown(benchmark.summarise(
        [dict(r, **{k: 0.0 for k in benchmark.METRICS if k not in r}) for r in rows]), "h")


def test_benchmark_writes_outside_the_tracked_tree_by_default():
    """The README's main command must leave `git status` clean: its default outputs are git-ignored."""
    import subprocess
    from pathlib import Path
    from agents import benchmark
    root = Path(__file__).resolve().parents[1]
    for out in (benchmark.DEFAULT_OUTPUT, benchmark.QUICK_OUTPUT):
        r = subprocess.run(["git", "check-ignore", "-q", f"{out}/benchmark.md"], cwd=root)
        assert r.returncode in (0, 128), out  # 0: ignored; 128: not a git checkout (nothing to keep clean)
        if r.returncode == 128:
            assert out.startswith("runs/")


def test_shipped_agent_files_match_their_checksums():
    from agents import checksums
    assert checksums.main(["--check"]) == 0
    assert set(agents.shipped_checksums()) == {f"{a}/{f}" for a in agents.available() for f in checksums.agent_files(a)}


def test_load_refuses_a_modified_shipped_file(tmp_path, monkeypatch):
    import shutil
    zoo = tmp_path / "zoo"
    shutil.copytree(agents.ZOO / "ppo", zoo / "ppo")
    shutil.copy(agents.CHECKSUMS, zoo / "SHA256SUMS")
    monkeypatch.setattr(agents, "ZOO", zoo)
    monkeypatch.setattr(agents, "CHECKSUMS", zoo / "SHA256SUMS")
    agents.load("ppo")  # the copy verifies
    pkl = zoo / "ppo" / "vecnormalize.pkl"
    pkl.write_bytes(pkl.read_bytes() + b"\0")
    with pytest.raises(ValueError, match=r"vecnormalize\.pkl: SHA-256 does not match"):
        agents.load("ppo")


def test_load_names_the_bad_file(tmp_path):
    import pickle
    import shutil
    d = tmp_path / "run"
    shutil.copytree(agents.ZOO / "ppo", d)
    (d / "vecnormalize.pkl").unlink()
    with pytest.raises(ValueError, match=r"vecnormalize\.pkl: missing"):
        agents.load(d)
    shutil.copy(agents.ZOO / "ppo" / "vecnormalize.pkl", d / "vecnormalize.pkl")
    (d / "vecnormalize.pkl").write_bytes(pickle.dumps({"not": "statistics"}))
    with pytest.raises(ValueError, match=r"vecnormalize\.pkl: holds a dict"):
        agents.load(d)
    shutil.copy(agents.ZOO / "ppo" / "vecnormalize.pkl", d / "vecnormalize.pkl")
    (d / "vecnormalize.pkl").write_bytes((agents.ZOO / "ppo" / "vecnormalize.pkl").read_bytes()[:100])
    with pytest.raises(ValueError, match=r"vecnormalize\.pkl: not a readable pickle"):
        agents.load(d)
    shutil.copy(agents.ZOO / "ppo" / "vecnormalize.pkl", d / "vecnormalize.pkl")
    (d / "model.zip").write_bytes((agents.ZOO / "ppo" / "model.zip").read_bytes()[:1000])
    with pytest.raises(ValueError, match=r"model\.zip: not a zip archive"):
        agents.load(d)


@pytest.mark.slow
def test_training_killed_mid_run_resumes_from_its_last_checkpoint(tmp_path):
    """SIGKILL a run after its first checkpoints, then ``train.py --resume RUN_DIR``: it continues
    from the newest complete checkpoint (no temporary file left behind counts) into the same
    directory, up to the run's target, and the result loads."""
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    run = tmp_path / "run"
    args = [a for a in TINY if a not in ("1024",)]
    args[args.index("-n") + 1:args.index("-n") + 1] = ["200000"]
    cmd = [sys.executable, "train.py", *PPO, *args, "--eval-freq", "0", "-o", str(run)]
    proc = subprocess.Popen(cmd, cwd=root, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 240
    while time.time() < deadline and len(list((run / "checkpoints").glob("rl_model_*_steps.zip"))) < 2:
        time.sleep(0.2)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = training.latest_checkpoint(run)
    assert done is not None and not (run / "model.zip").exists()
    n_done = int(done.stem.split("_")[2])
    # a half-written save (as a kill during it would leave) is ignored
    (run / "checkpoints" / "rl_model_99999999_steps.tmp.zip").write_bytes(b"partial")
    train.main(["--resume", str(run), "-n", str(n_done + 1024), "--no-progress", "-v", "0", "--eval-freq", "0",
                "--checkpoint-freq", "512", "--n-envs", "4"])
    meta = json.loads((run / "metadata.json").read_text())
    assert meta["resumed_from"] == str(done) and n_done < meta["timesteps"] <= n_done + 1024 + 512
    assert "# resumed from" in (run / "command.txt").read_text()
    agents.load(run)


def test_training_config_names_its_env_version():
    """A config trains on its env_id (default the benchmark's); --env-kwargs and --params add to it."""
    import yaml
    env_id = yaml.safe_load(PPO_HYPERPARAMS.read_text())["env_id"]
    args = train.make_parser().parse_args([*PPO, "--seed", "0"])
    cfg = training.resolve_config(args)
    assert cfg["env_id"] == env_id == "LocoTraction-v1"  # ppo.yml names its version
    assert cfg["env_kwargs"] == {"version": env_id, "parameter_set": "realistic"}
    args = train.make_parser().parse_args([*PPO, "--seed", "0", "--env-kwargs", "parameter_set=modal"])
    assert training.resolve_config(args)["env_kwargs"] == {"version": env_id, "parameter_set": "modal"}
    args = train.make_parser().parse_args([*PPO, "--seed", "0", "-p", "env_id=LocoTraction-v0"])
    assert training.resolve_config(args)["env_kwargs"] == {"version": "LocoTraction-v0"}
    with pytest.raises(ValueError, match="unknown env version"):
        training.resolve_config(train.make_parser().parse_args([*PPO, "--seed", "0", "-p", "env_id=LocoTraction-v7"]))


def test_student_per_seed_starts_each_seed_from_its_own_student():
    assert training.seed_student("student:distilled_v2", 0) == "student:distilled_v2"
    assert training.seed_student("student:distilled_v2", 3000) == "student:distilled_v2_seed3000"
    with pytest.raises(ValueError, match="wear_pi_retuned"):
        training.seed_student("wear_pi_retuned", 1000)
    base = ["--hyperparams", str(training.ROOT / "agents" / "ppo_teacher.yml")]
    cfg = training.resolve_config(train.make_parser().parse_args([*base, "--seed", "2000", "-p", "student_per_seed=true"]))
    assert cfg["residual"]["base"] == "student:distilled_v2_seed2000" and "student_per_seed" not in cfg  # recorded resolved
    with pytest.raises(ValueError, match="seed 7 starts from the student 'distilled_v2_seed7', which is not shipped"):
        training.seed_student("student:distilled_v2", 7)
    with pytest.raises(ValueError, match="student_per_seed 2"):
        training.resolve_config(train.make_parser().parse_args([*base, "-p", "student_per_seed=2"]))


def test_runs_record_repository_paths_relative():
    """A shipped config names its hyperparameter file relative to the repository, not by a machine's path."""
    assert training.recorded_path(training.DEFAULT_HYPERPARAMS) == "agents/ppo_fresh.yml"
    assert training.recorded_path("/elsewhere/x.yml") == "/elsewhere/x.yml"
    for name in agents.available():
        cfg = yaml.safe_load((agents.ZOO / name / "config.yaml").read_text())
        assert not str(cfg.get("hyperparams_file", "")).startswith("/"), name
        command = json.loads((agents.ZOO / name / "metadata.json").read_text())["command"]
        assert not any(word.startswith("/") for word in command.split()), (name, command)  # nor in its command


def test_the_fast_deterministic_actor_is_predict_bit_for_bit():
    """agents.algorithms.deterministic_actor (the benchmark's inference path) = SB3 predict(deterministic=True)
    on every shipped SB3 agent, on observations inside and far outside the normalised range."""
    from agents.algorithms import deterministic_actor
    rng = np.random.default_rng(3)
    checked = 0
    for name in agents.available():
        a = agents.load(name)
        model = getattr(a, "model", None)
        if model is None:
            continue
        fast = deterministic_actor(model)
        if fast is None:
            continue
        x = (rng.standard_normal((64, *model.observation_space.shape)) * 4).astype(np.float32)
        np.testing.assert_array_equal(fast(x), model.predict(x, deterministic=True)[0])
        checked += 1
    assert checked >= 3


def test_seeds_from_their_own_students_group_as_one_config():
    """``agents.benchmark.seed_groups``: the default's seeds (each from its own student, ``student_per_seed``)
    form one group, as the seeds of one student do; configs that differ otherwise stay apart."""
    from agents.benchmark import seed_groups
    fresh = ["ppo_fresh", *(f"ppo_fresh_seed{s}" for s in (1000, 2000, 3000, 4000))]
    teacher = ["ppo_teacher", *(f"ppo_teacher_seed{s}" for s in (1000, 2000, 3000, 4000))]
    assert seed_groups([*fresh, *teacher]) == {"ppo_fresh (5 seeds)": fresh, "ppo_teacher (5 seeds)": teacher}


def _copied_run(tmp_path, name: str, **changes) -> str:
    """A copy of shipped run ``name`` under ``tmp_path`` with ``changes`` to its config.yaml (its files otherwise
    unchanged, so ``agents.load`` takes it)."""
    import shutil
    d = tmp_path / f"{name}_{len(list(tmp_path.iterdir()))}"
    shutil.copytree(agents.ZOO / name, d)
    cfg = yaml.safe_load((d / "config.yaml").read_text())
    for key, value in changes.items():
        cfg[key] = {**cfg[key], **value} if isinstance(value, dict) else value
    (d / "config.yaml").write_text(yaml.safe_dump(cfg))
    return str(d)


def test_seed_groups_read_each_students_seed_and_never_repeat_a_seed(tmp_path):
    """A seed-S run from the seed-0 student is not one of the own-student seeds; a seed-0 run from the seed-0
    student is one of both designs (the second group named "own students"); two runs of one config and seed
    form no group, with a warning."""
    from agents.benchmark import seed_groups
    fresh = ["ppo_fresh", *(f"ppo_fresh_seed{s}" for s in (1000, 2000, 3000, 4000))]
    from_seed0 = _copied_run(tmp_path, "ppo_fresh_seed1000", residual={"base": "student:distilled_v2_fresh"})
    assert seed_groups([*fresh, from_seed0]) == {"ppo_fresh (5 seeds)": fresh,
                                                 "ppo_fresh (2 seeds)": ["ppo_fresh", from_seed0]}
    own1000 = _copied_run(tmp_path, "ppo_teacher_seed1000", residual={"base": "student:distilled_v2_seed1000"})
    assert seed_groups(["ppo_teacher", "ppo_teacher_seed1000", own1000]) == {
        "ppo_teacher (2 seeds)": ["ppo_teacher", "ppo_teacher_seed1000"],
        "ppo_teacher (2 seeds, own students)": ["ppo_teacher", own1000]}
    with pytest.warns(UserWarning, match="repeat a seed"):
        assert seed_groups(["ppo_fresh", _copied_run(tmp_path, "ppo_fresh")]) == {}
