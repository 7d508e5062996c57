"""The distilled creep-target student (agents/distill.py): features, teacher labels, training, loading."""
import json

import numpy as np
import pytest

pytest.importorskip("torch")

import agents
import baselines
from agents.distill import (DEFAULTS, HISTORY_LAGS, MAX_CREEP, DistilledAgent, Features, ThresholdLoop, check_config,
                            train)
from loco_env.rollout import rollout, steps_for
from loco_env.suite import family
from loco_env.task import observation_names
from loco_env.vector import LocoTractionVectorEnv
from loco_env.versions import version_kwargs

NAMES = observation_names(False)


def test_features_carry_each_axles_history_and_restart_it_at_an_episode_start():
    f = Features(NAMES)
    obs = np.zeros((2, len(NAMES)), np.float32)
    c1 = NAMES.index("creep_1")
    for t in range(25):
        obs[:, c1] = t
        x = f(obs, np.ones(2, bool) if t == 0 else None)
    assert x.shape == (12, f.size)
    base = f.layout.size
    assert x[0, base] == 24 - HISTORY_LAGS[0] and x[0, base + 2] == 24 - HISTORY_LAGS[1]  # creep lags of axle 1
    assert x[0, base + 4] == 24.0  # axle 1's creep against the median axle (0)
    start = np.array([True, False])
    obs[:, c1] = 100
    x = f(obs, start)
    assert x[0, base] == 100 and x[6, base] == 25 - HISTORY_LAGS[0]  # copy 0 forgot its history, copy 1 not


def test_teacher_labels_are_the_oracles_creep_in_the_measured_frame():
    kw = {**version_kwargs("LocoTraction-v1"), "privileged": True}
    venv = LocoTractionVectorEnv(num_envs=2, **kw)
    obs, _ = venv.reset(seed=[3, 4], options={"scenario": "crawling_low_adhesion"})
    loop = ThresholdLoop(venv, check_config({}), NAMES)
    s, _, bound = loop.teacher.creep_targets(loop.teacher.ctx.decode(obs.astype(np.float64)))
    ss = venv.task.sensors
    want = (1 + np.where(bound, MAX_CREEP, s)) * (1 + ss.diam[:2]) / (1 + np.repeat(ss.bias[:2], 3, axis=1)) - 1
    np.testing.assert_allclose(loop.teacher_log_s(obs), np.log(np.clip(want, 1e-3, MAX_CREEP)).ravel())
    assert np.any(ss.diam[:2] != 0)  # the default sensors draw errors: the frame matters


def test_the_oracles_creep_as_threshold_beats_the_designed_loop_where_it_crawls():
    """The premise of distillation: wear_pi_retuned (suite v1 tuning) driven with s* as its creep
    threshold scores above the same loop at its tuned threshold on crawling episodes."""
    fam = family("crawling")
    kw = {**fam.env_kwargs(version_kwargs("LocoTraction-v1")), "privileged": True}
    (scenario, seeds), = fam.by_scenario("tune", 2)
    cfg = check_config({})
    out = rollout([lambda v: baselines.make("wear_pi_retuned", v, tuning="v1"), lambda v: ThresholdLoop(v, cfg, NAMES)],
                  seeds, steps_for(5.0, kw), options={"scenario": scenario}, env_kwargs=kw)
    base, teacher = out["reward"].mean(axis=0).mean(axis=1)
    assert teacher > base + 0.01


@pytest.mark.parametrize("cfg, match", [({"rounds": 0}, "rounds"), ({"alpha": 0}, "alpha"), ({"base": "fuzzy"}, "fuzzy"),
                                        ({"tuning": "v9"}, "v9"), ({"bogus": 1}, "bogus"), ({"suite": "v7"}, "v7"),
                                        ({"families": ["part_throttle"]}, "part_throttle.*suite v1"),
                                        ({"families": "thesis"}, "families"),
                                        ({"fresh_episodes": "yes"}, "fresh_episodes")])
def test_bad_distill_settings_raise(cfg, match):
    with pytest.raises(ValueError, match=match):
        check_config(cfg)


def test_the_suite_picks_the_base_loops_tuning_unless_the_config_names_one():
    assert check_config({})["suite"] == "v1" and check_config({})["tuning"] == "v1"
    assert check_config({"suite": "v2"})["tuning"] == "v2"
    assert check_config({"suite": "v2", "tuning": "v1"})["tuning"] == "v1"
    assert check_config({"suite": "v2", "tuning": None})["tuning"] is None  # v0 tuning, asked for
    assert check_config({"suite": "v2", "families": ["part_throttle"]})["families"] == ["part_throttle"]


@pytest.mark.parametrize("suite, env_id", [(None, "LocoTraction-v1"), ("v1", "LocoTraction-v1"),
                                           ("v2", "LocoTraction-v4")])
def test_distill_configs_run_on_their_suites_env(suite, env_id):
    from agents.training import check_distill_env
    block = {} if suite is None else {"suite": suite}
    assert check_distill_env({"algo": "distill", "distill": block}) == env_id
    assert check_distill_env({"algo": "distill", "env_id": env_id, "distill": block}) == env_id
    other = "LocoTraction-v1" if env_id == "LocoTraction-v4" else "LocoTraction-v4"
    with pytest.raises(ValueError, match=f"{env_id}.*{other}"):
        check_distill_env({"algo": "distill", "env_id": other, "distill": block})


def test_shipped_distill_configs_name_their_suites():
    import yaml
    from agents.training import ROOT, check_distill_env
    v1, v2 = (yaml.safe_load((ROOT / "agents" / name).read_text()) for name in ("distill.yml", "distill_v2.yml"))
    assert check_distill_env(v1) == "LocoTraction-v1" and check_config(v1["distill"])["suite"] == "v1"
    assert check_distill_env(v2) == "LocoTraction-v4"
    assert check_config(v2["distill"]) == {**check_config(v1["distill"]), "suite": "v2", "tuning": "v2"}
    assert {**v2, "distill": None} == {**v1, "env_id": "LocoTraction-v4", "distill": None}


def test_tiny_distillation_trains_loads_and_acts_deterministically(tmp_path):
    cfg = {"families": ["thesis"], "episodes_per_family": 2, "rounds": 2, "epochs": 1, "hidden": [8]}
    out = train(cfg, tmp_path / "d", progress=False)
    a, b = agents.load(out), agents.load(out)
    assert isinstance(a, DistilledAgent) and a.metadata["algo"] == "distill" and len(a.metadata["rounds"]) == 2
    import gymnasium as gym
    acts = []
    for agent in (a, b):
        env = gym.make("LocoTraction-v1")
        agent.bind(env)
        obs, _ = env.reset(seed=1, options={"scenario": "thesis_low_speed"})
        seq = []
        for t in range(30):
            act, _ = agent.predict(obs, episode_start=np.array([t == 0]))
            seq.append(act)
            obs, *_ = env.step(act)
        acts.append(np.array(seq))
    np.testing.assert_array_equal(acts[0], acts[1])
    assert np.all(np.abs(acts[0]) <= 1) and set(DEFAULTS) == set(a.cfg)
    with pytest.raises(ValueError, match="bind"):
        DistilledAgent(out).predict(obs)


def test_fresh_episodes_roll_out_the_next_block_each_round(tmp_path, monkeypatch):
    import agents.distill as distill
    offsets = []
    real = distill.collect

    def spy(cfg, student, split, offset, progress=True):
        offsets.append(offset)
        return real(cfg, student, split, offset, progress)
    monkeypatch.setattr(distill, "collect", spy)
    cfg = {"families": ["thesis"], "episodes_per_family": 2, "rounds": 3, "epochs": 1, "hidden": [8], "seed": 10}
    same = train(cfg, tmp_path / "same", progress=False)
    fresh = train({**cfg, "fresh_episodes": True}, tmp_path / "fresh", progress=False)
    assert offsets == [10, 10, 10, 10, 12, 14]
    meta = [json.loads((d / "metadata.json").read_text())["rounds"] for d in (same, fresh)]
    assert [r["episode_offset"] for r in meta[1]] == [10, 12, 14]
    assert meta[0][0]["samples"] == meta[1][0]["samples"]  # round 0 the same episodes


def test_shipped_fresh_config_is_distill_v2_with_fresh_rounds():
    import yaml
    from agents.training import ROOT
    v2, fresh = (yaml.safe_load((ROOT / "agents" / n).read_text()) for n in ("distill_v2.yml", "distill_v2_fresh.yml"))
    assert check_config(fresh["distill"]) == {**check_config(v2["distill"]), "fresh_episodes": True, "rounds": 5}


def test_tiny_distillation_on_suite_v2_records_its_env(tmp_path):
    cfg = {"suite": "v2", "families": ["part_throttle"], "episodes_per_family": 2, "rounds": 2, "epochs": 1,
           "hidden": [8]}
    a = agents.load(train(cfg, tmp_path / "d2", progress=False))
    assert a.metadata["env_kwargs"] == version_kwargs("LocoTraction-v4") and a.cfg["tuning"] == "v2"
    import gymnasium as gym
    env = gym.make("LocoTraction-v4")
    obs, _ = env.reset(seed=1, options={"scenario": "part_throttle"})
    act, _ = a.bind(env).predict(obs, episode_start=np.array([True]))
    assert env.action_space.contains(act)


def test_gap_closure_table_states_the_goal_per_family():
    from agents.family_benchmark import gap_closure_lines
    aggs = [{"policy": "wear_pi_retuned", "thesis": (0.98, 0.97, 0.99), "crawling": (0.70, 0.60, 0.80)},
            {"policy": "mat_pno", "thesis": (0.90, 0.85, 0.95), "crawling": (0.75, 0.70, 0.78)},
            {"policy": "oracle", "thesis": (1.0, 1.0, 1.0), "crawling": (1.0, 1.0, 1.0)},
            {"policy": "a (2 seeds)", "thesis": (0.99, 0.98, 1.0), "crawling": (0.90, 0.85, 0.95)},
            {"policy": "a", "thesis": (0.5, 0.4, 0.6), "crawling": (0.5, 0.4, 0.6)}]
    text = "\n".join(gap_closure_lines(aggs, ["thesis", "crawling"], {"a (2 seeds)": ["a", "b"]}))
    assert "| a (2 seeds) | thesis | wear_pi_retuned | 0.980 [0.970, 0.990] | 0.990 [0.980, 1.000] | 50 % | met |" in text
    # crawling: the best baseline is mat_pno (0.75); 0.90 closes 60 %, and 0.85 > 0.78
    assert "| a (2 seeds) | crawling | mat_pno | 0.750 [0.700, 0.780] | 0.900 [0.850, 0.950] | 60 % | met |" in text
    assert "| a | " not in text  # a seed group stands for its members
