"""tools/warm_start_eval.py: a residual run's warm start does not depend on what the run learned."""
import pytest

pytest.importorskip("stable_baselines3")

import numpy as np
import train
from stable_baselines3 import PPO
from agents.training import PPO_HYPERPARAMS, ROOT
from tools.warm_start_eval import warm_start_return

TINY = ["-n", "256", "--n-envs", "2", "--eval-envs", "2", "-p", "suite={version: v2, families: [part_throttle]}",
        "n_steps=64", "batch_size=64", "n_epochs=1", "critic_warmup=0", "learning_rate=0.01",
        "--eval-freq", "0", "--checkpoint-freq", "0", "--no-progress", "-v", "0"]


def test_two_differently_trained_runs_share_their_warm_start(tmp_path):
    runs = []
    for seed in (0, 1):
        out = tmp_path / f"s{seed}"
        train.main(["--hyperparams", str(ROOT / "agents" / "ppo_v4.yml"), *TINY, "--seed", str(seed), "-o", str(out)])
        runs.append(out)
    models = [PPO.load(str(r / "model.zip"), device="cpu") for r in runs]
    x = np.random.default_rng(0).normal(size=(8, *models[0].observation_space.shape)).astype(np.float32)
    assert not np.array_equal(*(m.predict(x, deterministic=True)[0] for m in models))  # they learned apart
    (a, n), (b, m) = (warm_start_return(r, 2) for r in runs)
    assert a == b and n == m == 2


def test_a_run_without_a_residual_is_refused(tmp_path):
    out = tmp_path / "plain"
    train.main(["--hyperparams", str(PPO_HYPERPARAMS), "-n", "128", "--n-envs", "2", "-p", "n_steps=64",
                "batch_size=64", "n_epochs=1", "action_mode=lowpass", "--env-kwargs", "max_episode_steps=50",
                "--eval-freq", "0", "--checkpoint-freq", "0", "--no-progress", "-v", "0", "-o", str(out)])
    with pytest.raises(ValueError, match="not a residual run"):
        warm_start_return(out)


def test_curves_draw_the_warm_start_per_step_on_the_runs_episodes(tmp_path, monkeypatch):
    """``--curves``: the line is the warm start's mean return over its mean episode length (the curves' measure),
    named by the runs' shared base, and runs on different bases are refused."""
    import agents.learning_curves
    from tools import warm_start_eval
    runs = []
    for name, base in (("a", "student:distilled_v2"), ("b", "student:distilled_v2"), ("c", "wear_pi_retuned")):
        (tmp_path / name).mkdir()
        (tmp_path / name / "config.yaml").write_text(f"residual: {{base: '{base}'}}\n")
        runs.append(str(tmp_path / name))
    monkeypatch.setattr(warm_start_eval, "warm_start_episodes",
                        lambda run, n: (np.array([100.0, 300.0]), np.array([100.0, 300.0]) * 2))
    seen = {}
    monkeypatch.setattr(agents.learning_curves, "main", lambda argv, levels: seen.update(argv=argv, levels=levels))
    warm_start_eval.main([*runs[:2], "--curves", str(tmp_path / "c.png")])
    assert seen["levels"] == {"warm start (student:distilled_v2)": 0.5} and "--baselines" in seen["argv"]
    with pytest.raises(ValueError, match="one base"):
        warm_start_eval.main([runs[0], runs[2], "--curves", str(tmp_path / "c.png")])
