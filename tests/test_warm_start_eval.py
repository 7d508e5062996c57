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
    named by the runs' shared base; runs on different bases (each seed from its own student) get one line each,
    and ``--teacher`` is refused for them."""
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
    warm_start_eval.main([runs[0], runs[2], "--curves", str(tmp_path / "c.png")])
    assert seen["levels"] == {"warm start (student:distilled_v2)": 0.5, "warm start (wear_pi_retuned)": 0.5}
    with pytest.raises(ValueError, match="different residual bases"):
        warm_start_eval.main([runs[0], runs[2], "--teacher", "--curves", str(tmp_path / "c.png")])


def test_the_teachers_residual_beats_the_student_where_the_oracle_does(tmp_path):
    """``--teacher``: u = r* of the step before (the oracle's creep target relative to the student's threshold)
    on the run's evaluation episodes; on very low adhesion, where the oracle is far above the student (suite v2:
    0.999 against 0.930), it raises the student's return; a run on a designed base is refused."""
    import yaml

    from agents.training import DEFAULT_HYPERPARAMS
    from tools import warm_start_eval
    cfg = yaml.safe_load(DEFAULT_HYPERPARAMS.read_text())
    cfg.pop("student_per_seed", None)  # a run's config.yaml holds its seed's student resolved (seed 0's here)
    cfg["suite"] = {"version": "v2", "families": ["very_low_adhesion"]}
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(cfg))
    student, s_len = warm_start_eval.teacher_episodes(tmp_path, 2, follow=False)
    teacher, t_len = warm_start_eval.teacher_episodes(tmp_path, 2)
    assert len(teacher) == 2 and np.all(t_len == s_len) and np.all(t_len == 2000)
    assert teacher.mean() > student.mean()
    cfg["residual"] = {**cfg["residual"], "base": "wear_pi_retuned"}
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(cfg))
    with pytest.raises(ValueError, match="student base"):
        warm_start_eval.teacher_episodes(tmp_path, 2)


def test_agreement_reads_the_actor_against_the_teachers_residual(tmp_path, monkeypatch):
    """``--agreement``: a run of train.py's default (student base, teacher labels); with its output layer zeroed
    the actor's action is 0 everywhere, so it explains none of r* (which is not 0: the student is not the oracle);
    an unknown family and runs it cannot replay (shared axles, another algorithm, no privileged env) are refused
    (paired_actions' pairing: the test below)."""
    import torch as th

    from agents.algorithms import algorithm_class
    from agents.training import DEFAULT_HYPERPARAMS
    from tools import warm_start_eval
    out = tmp_path / "run"
    train.main(["--hyperparams", str(DEFAULT_HYPERPARAMS), *TINY, "-o", str(out)])
    cls = algorithm_class("anchored_ppo")
    model = cls.load(str(out / "model.zip"), device="cpu")
    with th.no_grad():
        model.policy.action_net.weight.zero_()
        model.policy.action_net.bias.zero_()
    model.save(str(out / "model.zip"))
    row = warm_start_eval.agreement(out, "part_throttle", 2)
    assert row["episodes"] == 2 and row["mean u"] == 0.0 and row["|u| > 0.5"] == 0.0
    assert row["explained"] == 0.0 and row["mean r*"] != 0.0
    assert "| part_throttle | 2 | 0.000 |" in warm_start_eval.agreement_table([row])
    with pytest.raises(ValueError, match="no_such_family"):
        warm_start_eval.agreement(out, "no_such_family", 2)
    cfg, res = warm_start_eval.teacher_run_config(out)
    for bad in ({"residual": {**res, "shared_axles": True}}, {"algo": "tqc"},
                {"env_kwargs": {**cfg["env_kwargs"], "privileged": False}}):  # what its replay does not rebuild
        changed = {**cfg, **bad}
        monkeypatch.setattr(warm_start_eval, "teacher_run_config", lambda run: (changed, changed["residual"]))
        with pytest.raises(ValueError, match="replays a PPO actor"):
            warm_start_eval.agreement(out, "part_throttle", 2)


class _LabelledEnv:
    """Two copies whose observation and teacher label at step k are k mod 3 (copy 0) and 10 + k mod 5 (copy 1):
    copy 0's episode ends on step 2, copy 1's on step 4, then each auto-resets, as SB3's VecEnvs do."""
    num_envs = 2

    def __init__(self):
        self.k = 0

    def _obs(self):
        return np.array([[self.k % 3] * 6, [10 + self.k % 5] * 6], float)

    def reset(self):
        return self._obs()

    def step(self, u):
        label = self._obs()  # the label of the act u drove: this step's
        self.k += 1
        ended = np.array([self.k % 3 == 0, self.k % 5 == 0])
        return self._obs(), np.zeros(2), ended, [{"teacher_residual": row} for row in label]


def test_paired_actions_pair_each_action_with_the_label_of_its_step_until_the_first_episode_ends():
    from tools.warm_start_eval import paired_actions
    u, r = paired_actions(lambda obs: obs / 100.0, _LabelledEnv())
    # copy 0: steps 0, 1, 2; copy 1: steps 0 … 4; u clipped to ±1 (copy 1's 0.1 … 0.14 pass, nothing beyond)
    assert np.array_equal(r.reshape(-1, 6)[:, 0], [0, 10, 1, 11, 2, 12, 13, 14])
    assert np.allclose(u.reshape(-1, 6)[:, 0], np.array([0, 10, 1, 11, 2, 12, 13, 14]) / 100.0)
    u, _ = paired_actions(lambda obs: obs, _LabelledEnv())
    assert u.max() == 1.0 and u.min() == 0.0  # clipped to the action space
