"""Training on a suite's families (agents/suite_env.py): allocation, seeds, one VecEnv of many."""
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import agents
import train
from agents.suite_env import SUITE_VERSIONS, ConcatVecEnv, allocate, check_suite, family_groups, suite_vec_env
from loco_env.sb3 import SB3_INFO_KEYS, SB3VecEnv
from loco_env.suite import (FAMILY_NAMES, FAMILY_TRAIN_BLOCK, V1_TUNE_SEED, V2_TUNE_SEED, family, family_index,
                            suite_spec)
from loco_env.versions import version_kwargs
from agents.training import PPO_HYPERPARAMS

PPO = ["--hyperparams", str(PPO_HYPERPARAMS)]  # agents/ppo.yml, not train.py's default (agents/ppo_fresh.yml)


def test_allocation_is_proportional_and_complete():
    w = {n: 1.0 for n in FAMILY_NAMES}
    a = allocate(128, w)
    assert sum(a.values()) == 128 and set(a) == set(FAMILY_NAMES) and max(a.values()) - min(a.values()) <= 1
    a = allocate(40, {"thesis": 3.0, "crawling": 1.0})
    assert a == {"thesis": 30, "crawling": 10}
    assert sum(allocate(11, {**w, "thesis": 50.0}).values()) == 11 and min(allocate(11, {**w, "thesis": 50.0}).values()) == 1
    with pytest.raises(ValueError, match="n_envs=3"):
        allocate(3, w)


@pytest.mark.parametrize("cfg, match", [({"version": "v7"}, "v7"), ({"families": ["bogus"]}, "bogus"),
                                        ({"weights": {"crawling": 0}}, "crawling"), ({"families": []}, "empty"),
                                        ({"weights": {"thesis": 1}, "families": ["crawling"]}, "thesis"),
                                        ({"seeds": 1}, "seeds")])
def test_bad_suite_settings_raise(cfg, match):
    with pytest.raises(ValueError, match=match):
        check_suite(cfg)


def test_groups_use_each_familys_own_seeds_and_scenarios():
    suite = check_suite("v1")
    train_groups, tune_groups = family_groups(suite, 24, "train"), family_groups(suite, 24, "tune")
    for split, groups in (("train", train_groups), ("tune", tune_groups)):
        seen = []
        for fam, scenario, seeds, _ in groups:
            assert scenario in fam.scenarios
            n = sum(len(s) for f, _, s, _ in groups if f is fam)
            assert set(seeds) <= {s for c, s in fam.episodes(split, n) if c == scenario}
            seen += seeds
        assert len(seen) == len(set(seen)) == 24
    thesis = [(sc, s) for f, sc, s, _ in train_groups if f.name == "thesis"]
    assert {sc for sc, _ in thesis} == set(family("thesis").scenarios)  # both thesis cases are trained on
    assert all(s >= V1_TUNE_SEED for _, _, seeds, _ in tune_groups for s in seeds)


def test_suite_v2_trains_on_its_own_families_and_seeds():
    assert SUITE_VERSIONS == {"v1": "LocoTraction-v1", "v2": "LocoTraction-v4"}
    assert check_suite("v2")["families"] == list(suite_spec("v2").names)
    suite = check_suite({"version": "v2", "families": ["thesis", "part_throttle"]})
    assert suite == {"version": "v2", "families": ["thesis", "part_throttle"],
                     "weights": {"thesis": 1.0, "part_throttle": 1.0}}
    with pytest.raises(ValueError, match="part_throttle.*suite v1.*'thesis'.*'envelope_check'"):
        check_suite({"version": "v1", "families": ["part_throttle"]})  # names v1's families
    f = family_index("part_throttle", "v2")
    assert f == 10
    train_seeds: dict[str, list[int]] = {}
    for fam, _, seeds, _ in family_groups(suite, 4, "train"):
        assert fam.suite == "v2"
        train_seeds[fam.name] = sorted(train_seeds.get(fam.name, []) + seeds)
    assert train_seeds == {"thesis": [0, 1], "part_throttle": [f * FAMILY_TRAIN_BLOCK, f * FAMILY_TRAIN_BLOCK + 1]}
    assert all(s >= V2_TUNE_SEED for _, _, seeds, _ in family_groups(suite, 4, "tune") for s in seeds)


def test_concat_env_steps_each_family_with_its_own_arguments_and_seeds():
    suite = check_suite({"families": ["thesis", "latency", "ruling_grade"]})
    base = version_kwargs("LocoTraction-v1")
    venv = suite_vec_env(suite, 6, "train", base, SB3_INFO_KEYS, lambda v: v, fixed=False)
    assert isinstance(venv, ConcatVecEnv) and venv.num_envs == 6
    seeds = venv.seed(7)
    assert sorted(seeds) == sorted(s + 7 for _, _, ss, _ in family_groups(suite, 6, "train") for s in ss)
    obs = venv.reset()
    assert obs.shape == (6, venv.observation_space.shape[0])
    lat = [e for e in venv.envs if e.venv.config.sensors.latency_steps == 3]
    grade = [e for e in venv.envs if e.venv.config.params.train.grade == 0.005]
    assert len(lat) == 1 and len(grade) == 1 and grade[0].venv.max_episode_steps == 2 * venv.envs[0].venv.max_episode_steps
    obs2, rew, done, infos = venv.step(np.zeros((6, 6), np.float32))
    assert obs2.shape == obs.shape and rew.shape == (6,) and len(infos) == 6 and not done.any()
    # each group equals its own SB3VecEnv stepped alone with the same seeds
    fam, scenario, group_seeds, _ = family_groups(suite, 6, "train")[0]
    alone = SB3VecEnv(len(group_seeds), **{**fam.env_kwargs(base), "scenario": scenario})
    alone._seeds = [s + 7 for s in group_seeds]
    np.testing.assert_array_equal(alone.reset(), obs[:len(group_seeds)])
    assert venv.get_attr("observation_names")[0] == alone.get_attr("observation_names")[0]
    with pytest.raises(ValueError, match="training block"):
        venv.seed(FAMILY_TRAIN_BLOCK - 1)


def test_suite_training_runs_and_the_agent_loads(tmp_path):
    out = tmp_path / "suite"
    train.main([*PPO, "-n", "512", "--n-envs", "11", "-p", "n_steps=32", "batch_size=176", "n_epochs=1",
                "suite={version: v1}", "critic_warmup=0", "--eval-freq", "0", "--checkpoint-freq", "0",
                "--no-progress", "-v", "0", "-o", str(out)])
    a = agents.load(out)
    assert a.action_mode == "residual"
    import yaml
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    assert cfg["env_id"] == "LocoTraction-v1" and cfg["suite"]["families"] == list(FAMILY_NAMES)
    with pytest.raises(ValueError, match="scenario"):
        train.main([*PPO, "-n", "64", "-p", "suite=v1", "--env-kwargs", "scenario=thesis_low_speed", "-o", str(tmp_path / "x")])


def test_standstill_copies_start_from_rest_at_every_reset():
    """``suite.standstill``: the share of a family's copies of each scenario (at least one) that start every
    episode from rest, autoresets included (``LocoTractionVectorEnv(reset_options=)``); the other copies and
    families start as before; bad entries raise naming them; absent, the config has no ``standstill`` key."""
    assert "standstill" not in check_suite("v2")
    for bad, match in (({"bogus": 0.5}, "bogus"), ({"very_low_adhesion": 0.0}, "0.0"),
                       ({"very_low_adhesion": 1.5}, "1.5")):
        with pytest.raises(ValueError, match=match):
            check_suite({"version": "v2", "standstill": bad})
    suite = check_suite({"version": "v2", "families": ["very_low_adhesion", "thesis"],
                         "standstill": {"very_low_adhesion": 0.5}})
    groups = family_groups(suite, 8, "train")
    plain = family_groups({**suite, "standstill": {}}, 8, "train")
    assert sorted(s for *_, seeds, _ in groups for s in seeds) == sorted(s for *_, seeds, _ in plain for s in seeds)
    rest = [g for g in groups if g[3]]
    assert rest and all(f.name == "very_low_adhesion" for f, *_ in rest)
    assert sum(len(g[2]) for g in rest) == 2  # half of the family's 4 copies
    venv = suite_vec_env(suite, 8, "train", {}, SB3_INFO_KEYS, lambda v: v, fixed=False)
    venv.seed(3)
    venv.reset()
    starts = [e.venv.physics.speed.copy() for e in venv.envs]
    opts = [o for *_, o in groups]
    assert all((s == 0).all() == bool(o) for s, o in zip(starts, opts))
    for e in venv.envs:  # an autoreset keeps each group's start
        e.venv.max_episode_steps = 2
    for _ in range(2):  # the second step ends every episode and resets it (SAME_STEP)
        *_, done, _ = venv.step(np.zeros((8, 6), np.float32))
    assert done.all() and all((e.venv.physics.speed == 0).all() == bool(o) for e, o in zip(venv.envs, opts))


def test_vector_reset_options_are_checked_and_overridden_key_by_key():
    from loco_env.vector import LocoTractionVectorEnv
    with pytest.raises(ValueError, match="reset_options.*'speed'"):
        LocoTractionVectorEnv(2, reset_options={"speed": 0.0})
    v = LocoTractionVectorEnv(2, reset_options={"initial_speed": 0.0})
    v.reset(seed=0)
    assert (v.physics.speed == 0).all()
    v.reset(seed=0, options={"initial_speed": 3.0})
    np.testing.assert_allclose(v.physics.speed, 3.0)
