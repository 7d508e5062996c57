"""Suite v1 (issue 29): its families and seed ranges, the stretch generators, the tachometer fault,
the planner's warm start, the normalized scores and the benchmark's v1 path."""
import json
import math

import gymnasium as gym
import numpy as np
import pytest

import baselines
import loco_env  # noqa: F401  (registers the envs)
from loco_env.params import CONDITIONS
from loco_env.rollout import ACTION, rollout, steps_for
from loco_env.sensors import SensorParams
from loco_env.stretches import MAX_ACCELERATION, STRETCH_SCENARIOS, StretchSpec, stretch_map, stretch_scenario_parts
from loco_env.suite import (BENCHMARK_SEED, EVAL_SEED, FAMILIES, FAMILY_NAMES, HEADLINE_FAMILIES, RANDOM_SEED_OFFSET,
                            TRAIN_SEED_LIMIT, family)
from loco_env.versions import version_kwargs


def test_family_seed_ranges_are_disjoint_and_train_seeds_stay_in_the_training_range():
    seen: dict[int, str] = {}
    for fam in FAMILIES:
        for split, n in (("train", 5000), ("tune", 1000), ("benchmark", 1000)):
            seeds = [s for _, s in fam.episodes(split, n)]
            for s in seeds:
                assert s not in seen, (fam.name, split, s, seen.get(s))
                seen[s] = f"{fam.name}/{split}"
            if split == "train":
                assert max(seeds) < TRAIN_SEED_LIMIT
    # nor do they meet suite v0's evaluation and benchmark seeds
    v0 = {EVAL_SEED + k for k in range(1000)} | {BENCHMARK_SEED + k for k in range(1000)} | {
        BENCHMARK_SEED + RANDOM_SEED_OFFSET + k for k in range(1000)}
    assert not v0 & {s for s, where in seen.items() if not where.endswith("/train")}
    with pytest.raises(ValueError, match="has 1000 benchmark seeds"):
        FAMILIES[0].episodes("benchmark", 1001)
    with pytest.raises(ValueError, match="unknown split"):
        FAMILIES[0].episodes("test", 1)
    thesis = family("thesis")
    assert thesis.by_scenario("tune", 3) == [("thesis_low_speed", [thesis.episodes("tune", 3)[0][1],
                                                                  thesis.episodes("tune", 3)[2][1]]),
                                             ("thesis_wear_low_speed", [thesis.episodes("tune", 3)[1][1]])]
    with pytest.raises(ValueError, match="unknown family 'nowhere'"):
        family("nowhere")


def test_family_env_kwargs_apply_sensor_and_train_changes_on_top_of_the_version():
    kw = family("latency").env_kwargs(version_kwargs("LocoTraction-v1"))
    assert kw["sensors"].latency_steps == 3 and kw["params"].train.resistance == "davis"
    env = gym.make("LocoTraction-v1", **kw)
    task = env.unwrapped.task
    assert task.cfg.sensors.latency_steps == 3 and task.cfg.params.train.resistance == "davis"
    assert task.cfg.params.loco.primary_stiffness == pytest.approx(4.778e6)  # still v1's parameter set
    grade = family("ruling_grade").env_kwargs({})["params"].train
    assert grade.grade == 0.005 and family("ruling_grade").seconds == 40.0
    assert "envelope_check" in FAMILY_NAMES and "envelope_check" not in HEADLINE_FAMILIES


@pytest.mark.parametrize("name", sorted(STRETCH_SCENARIOS))
def test_stretch_generators_are_seeded_and_cover_the_reachable_track(name):
    spec = STRETCH_SCENARIOS[name]
    duration = 20.0
    a = stretch_scenario_parts(np.random.default_rng(7), spec, duration)
    b = stretch_scenario_parts(np.random.default_rng(7), spec, duration)
    assert a[:2] == b[:2] and a[2] == b[2]
    for seed in range(20):
        v0, notch, fmap = stretch_scenario_parts(np.random.default_rng(seed), spec, duration)
        assert spec.speed_kmh[0] <= v0 * 3.6 <= spec.speed_kmh[1] and notch in spec.notches
        reach = v0 * duration + 0.5 * MAX_ACCELERATION * duration ** 2
        mu0 = [c.mu0 for c in fmap.conditions]
        low = min(spec.leaf_mu0[0], spec.field_clip[0]) if "leaf" in spec.kinds else 0.05
        assert min(mu0) >= low - 1e-12 and max(mu0) <= CONDITIONS["dry"].mu0 * 1.2 + 1e-12
        assert all(c != d for c, d in zip(fmap.conditions, fmap.conditions[1:]))  # a change at every boundary
        if spec.field_cell_m == 0.0 and len(fmap.positions) > 1:
            gaps = np.diff(fmap.positions[1:])
            assert gaps.size == 0 or gaps.min() >= spec.stretch_m[0] - 1e-9
        # the map is defined beyond the reach (the last boundary lies before it, the last condition holds on)
        assert fmap.positions[-1] < reach + spec.stretch_m[1] + 20.0


def test_mu0_field_is_correlated_along_the_track():
    spec = STRETCH_SCENARIOS["mu0_field"]
    rng = np.random.default_rng(3)
    fmap = stretch_map(rng, spec, 4000.0)
    x = np.arange(0.0, 4000.0, spec.field_cell_m)
    z = np.log([fmap.condition_at(p + 0.5).mu0 for p in x])
    lag = int(spec.field_correlation_m / spec.field_cell_m)
    r = np.corrcoef(z[:-lag], z[lag:])[0, 1]
    assert 0.2 < r < 0.6  # exp(-1) = 0.37 before clipping and rounding
    assert np.corrcoef(z[:-1], z[1:])[0, 1] > 0.8


def test_stretch_spec_rejects_bad_values():
    with pytest.raises(ValueError, match="weights"):
        StretchSpec(speed_kmh=(1, 2), weights=(0.5, 0.5, 0.5, 0.5))
    with pytest.raises(ValueError, match="not conditions"):
        StretchSpec(speed_kmh=(1, 2), kinds=("ice",), weights=(1.0,))
    with pytest.raises(ValueError, match="speed_kmh"):
        StretchSpec(speed_kmh=(5, 1))


def test_tacho_fault_offsets_one_axle_and_leaves_default_streams_alone():
    env = gym.make("LocoTraction-v1", sensors={"tacho_fault_probability": 1.0, "tacho_fault_error": 0.05})
    for seed in range(5):
        env.reset(seed=seed)
        diam = env.unwrapped.task.sensors.diam[0]
        big = np.abs(diam) > 0.04
        assert big.sum() == 1 and abs(abs(diam[big][0]) - 0.05) <= 1e-3 + 1e-12
    a, b = gym.make("LocoTraction-v1"), gym.make("LocoTraction-v1", sensors={"tacho_fault_probability": 0.0})
    oa, _ = a.reset(seed=11)
    ob, _ = b.reset(seed=11)
    np.testing.assert_array_equal(oa, ob)
    for bad in ({"tacho_fault_probability": 1.5}, {"tacho_fault_error": 0.2}, {"tacho_fault_probability": -0.1}):
        with pytest.raises(ValueError, match="tacho_fault"):
            SensorParams(**bad)


def test_rollout_records_the_actions_sent():
    rec = rollout([lambda env: baselines.make("notch", env)], [1, 2], 3, record=(ACTION,))
    assert rec[ACTION].shape == (3, 1, 2, 6) and not rec[ACTION].any()


def test_planner_with_a_prior_and_no_spread_replays_the_prior():
    """δ = 0 is always a candidate: with a vanishing search spread the plan is the prior, and the
    episode is the prior's own (the oracle's) to rounding."""
    fam = family("crawling")
    kw = fam.env_kwargs({**version_kwargs("LocoTraction-v1"), "privileged": True})
    opts = {"scenario": fam.scenarios[0]}
    seeds, steps = [256_000, 256_001], 40
    rec = rollout([lambda env: baselines.make("oracle", env)], seeds, steps, options=opts, env_kwargs=kw,
                  record=(ACTION,))
    prior = np.moveaxis(rec[ACTION][:, 0], 0, 1)
    rep = rollout([lambda env: baselines.make("planner", env, samples=3, iterations=1, sigma=1e-12, prior=prior)],
                  seeds, steps, options=opts, env_kwargs=kw)
    np.testing.assert_allclose(rep["reward"], rec["reward"], rtol=0, atol=1e-6)
    with pytest.raises(ValueError, match="prior"):
        baselines.make("planner", gym.make("LocoTraction-v1"), prior=np.zeros((1, 5, 4)))


def _rows(values: dict[str, list[float]], fam="f", stalled=None):
    return [{"policy": p, "family": fam, "scenario": "s", "seed": k, "mean_reward": v,
             "stalled": float((stalled or {}).get(p, [0] * len(vs))[k])}
            for p, vs in values.items() for k, v in enumerate(vs)]


def test_normalized_scores_span_the_thesis_controller_to_the_best_known():
    from agents import scores
    eps = _rows({"pi_creep_thesis": [0.1, 0.2, 0.5], "a": [0.3, 0.25, 0.5], "oracle": [0.5, 0.2, 0.5]},
                stalled={"a": [0, 1, 0]})
    ref = {("f", "s", 0, 20.0): {"oracle": 0.5, "planner": 0.6, "planner_2x": 0.7, "wall_s": 1.0}}
    details = scores.add_scores(eps, ref, {"f": 20.0})
    by = {(r["policy"], r["seed"]): r for r in eps}
    assert details[("f", "s", 0)]["by"] == "planner (stored)" and by[("a", 0)]["reference"] == 0.7
    assert by[("a", 0)]["score"] == pytest.approx((0.3 - 0.1) / (0.7 - 0.1))
    assert by[("pi_creep_thesis", 0)]["score"] == 0.0
    assert by[("a", 1)]["score"] == 0.0       # best on the episode, but its train stalled: min(score, 0)
    assert by[("oracle", 1)]["score"] < 0.0 or by[("oracle", 1)]["regret"] > 0
    assert math.isnan(by[("a", 2)]["score"])  # every policy ties: no span, no score
    assert by[("oracle", 0)]["regret"] == pytest.approx(0.2)


def test_iqm_and_its_bootstrap_interval_are_rliable_s_and_reproducible():
    pytest.importorskip("rliable")
    from agents import scores
    rng = np.random.default_rng(0)
    m = rng.uniform(0, 1, (12, 3))
    point, lo, hi = scores.interval(m, reps=300)
    flat = np.sort(m.ravel())
    assert point == pytest.approx(flat[9:27].mean())  # IQM of 36 values: the middle 18
    from rliable import metrics
    for shape in ((12, 3), (7, 1), (5, 4), (1, 1)):
        x = rng.normal(size=shape)
        assert scores.iqm(x) == pytest.approx(metrics.aggregate_iqm(x), rel=1e-12)
    assert lo <= point <= hi and (lo, hi) == scores.interval(m, reps=300)[1:]
    p, plo, phi = scores.probability_of_improvement(m + 0.5, m, reps=200)
    assert p > 0.8 and plo <= p <= phi


def test_score_matrix_leaves_out_unscored_episodes_for_every_policy_alike():
    from agents import scores
    eps = _rows({"a": [0.1, 0.2, 0.3], "b": [0.2, 0.3, 0.4]}, fam="f") + _rows({"a": [0.5, 0.6], "b": [0.1, 0.2]}, fam="g")
    for r in eps:
        r["score"] = float("nan") if (r["family"], r["seed"]) == ("f", 1) else r["mean_reward"]
    m = scores.score_matrix(eps, ["a"], ["f", "g"])
    np.testing.assert_allclose(m, [[0.1, 0.5], [0.3, 0.6]])
    m2 = scores.score_matrix(eps, ["a", "b"], ["f", "g"])  # two members: each cut alike
    np.testing.assert_allclose(m2, [[0.1, 0.5], [0.3, 0.6], [0.2, 0.1], [0.4, 0.2]])
    assert scores.score_matrix(eps, ["c"], ["f"]) is None


def test_headroom_names_the_best_non_privileged_policy():
    from agents import scores
    eps = _rows({"pi_creep_thesis": [0.1, 0.1], "a": [0.3, 0.35], "b": [0.2, 0.4], "oracle": [0.4, 0.4]})
    details = scores.add_scores(eps)
    (h,) = scores.headroom(eps, details, ["f"])
    assert h["best_policy"] == "a" and h["reference"] == pytest.approx(0.4)
    assert h["gap"] == pytest.approx((0.4 - 0.325) / 0.4) and h["stored"] == 0


def test_reference_file_round_trip(tmp_path):
    from agents import reference
    path = tmp_path / "ref.csv"
    path.write_text("env_id,family,scenario,seed,seconds,oracle,planner,planner_2x,samples,iterations,wall_s\n"
                    "LocoTraction-v1,crawling,crawling_low_adhesion,254000,20.0,0.3,0.31,0.312,24,3,50.0\n"
                    "LocoTraction-v0,crawling,crawling_low_adhesion,254000,20.0,0.1,0.1,0.1,24,3,50.0\n")
    ref = reference.load_reference(path, "LocoTraction-v1")
    (key, row), = ref.items()
    assert key == ("crawling", "crawling_low_adhesion", 254000, 20.0)
    assert {k: row[k] for k in ("oracle", "planner", "planner_2x", "wall_s", "best")} == \
        {"oracle": 0.3, "planner": 0.31, "planner_2x": 0.312, "wall_s": 50.0, "best": 0.312}
    assert np.isnan(row["planner_2iter"]) and np.isnan(row["planner_2horizon"])  # columns suite v1 never ran
    gain, n = reference.convergence([{"family": "x", "planner": "1.0", "planner_2x": "1.01"}])["x"]
    assert gain == pytest.approx(0.01 / 1.01) and n == 1
    assert reference.load_reference(tmp_path / "none.csv") == {}
    rows = [{"family": "x", "oracle": "0.5", "planner": "0.6", "planner_2x": "", "wall_s": "60"},
            {"family": "x", "oracle": "0.5", "planner": "0.4", "planner_2x": "0.41", "wall_s": "60"}]
    text = reference.summary(rows)
    assert "| x | 2 | 0.5000 | 0.5000 | 0.5500 | +0.00 % | 1/2 | +2.439 % (1 ep.) | planner_2x | 2.0 |" in text


def test_suite_v2_reference_is_a_folder_of_family_files(tmp_path):
    from agents import reference
    folder = tmp_path / "suite_v2"
    folder.mkdir()
    head = ",".join(reference.COLUMNS) + "\n"
    (folder / "a.csv").write_text(head + "LocoTraction-v4,a,s,1,20.0,0.3,0.31,,0.33,0.29,24,3,20,10\n")
    (folder / "b.csv").write_text(head + "LocoTraction-v4,b,s,2,60.0,0.5,0.49,,,,24,3,20,10\n")
    ref = reference.load_reference(folder, "LocoTraction-v4")
    assert ref[("a", "s", 1, 20.0)]["best"] == 0.33 and ref[("b", "s", 2, 60.0)]["best"] == 0.5
    assert reference.reference_path("LocoTraction-v4", "v2").name == "suite_v2"
    assert reference.needed_setting(reference._read_rows(folder), "a") == "planner_2iter"


def test_stored_reference_covers_the_benchmark_episodes():
    """The shipped reference holds, per headline family, the benchmark's default episodes."""
    from agents import benchmark, reference
    ref = reference.load_reference()
    if not ref:
        pytest.skip("no stored reference")
    for name in HEADLINE_FAMILIES:
        fam = family(name)
        rows = [ref[(name, scenario, seed, fam.seconds)] for scenario, seed in
                fam.episodes("benchmark", benchmark.V1_EPISODES)]
        assert all(np.isfinite([r["oracle"], r["planner"], r["wall_s"]]).all() for r in rows)
        assert sum(np.isfinite(r["planner_2x"]) for r in rows) >= reference.CONVERGENCE_EPISODES, name


def test_quick_v1_benchmark_writes_scores_and_headroom(tmp_path):
    pytest.importorskip("rliable")
    from agents import benchmark
    res = benchmark.main(["--suite", "v1", "--quick", "--family", "crawling", "latency", "--agents", "--baselines", "pi_creep_thesis",
                          "wear_pi", "oracle", "--output", str(tmp_path), "--no-progress", "--bootstrap-reps", "100"])
    for name in ("benchmark.md", "episodes.csv", "summary.csv", "scores.csv", "headroom.csv", "scores.png",
                 "pareto.png", "history_crawling.png", "timing.json"):
        assert (tmp_path / name).is_file(), name
    text = (tmp_path / "benchmark.md").read_text()
    assert "### Headroom per family" in text and "| latency |" in text and "IQM score" in text
    # the job's throughput: in timing.json (and printed), never in the tables compared across runs
    tp = json.loads((tmp_path / "timing.json").read_text())
    steps = 2 * steps_for(5.0, version_kwargs("LocoTraction-v1"))  # two families, one 5 s episode each
    assert set(tp["policies"]) == {"pi_creep_thesis", "wear_pi", "oracle"} and tp["torch_threads"] == 1
    assert all(t["steps"] == t["env_steps"] == steps and t["ms_per_step"] > 0 for t in tp["policies"].values())
    assert tp["env_steps"] == 3 * steps and tp["env_steps_per_s"] > 0 and "env steps/s" not in text
    low = [r for r in res.episodes if r["policy"] == "pi_creep_thesis"]
    assert {r["family"] for r in res.episodes} == {"crawling", "latency"} and all(r["score"] == 0.0 for r in low)
    assert all(r["reference"] >= r["mean_reward"] for r in res.episodes)


def test_stored_oracle_return_is_what_the_oracle_scores_here():
    """The stored reference was computed on the same episodes: the oracle's return replays (to a
    cross-machine tolerance: another CPU or libm differs in the last bits, which grow over 2000 steps)."""
    from agents import reference
    ref = reference.load_reference()
    if not ref:
        pytest.skip("no stored reference")
    fam = family("crawling")
    scenario, seed = fam.episodes("benchmark", 1)[0]
    kw = fam.env_kwargs({**version_kwargs("LocoTraction-v1"), "privileged": True})
    rec = rollout([lambda env: baselines.make("oracle", env)], [seed], steps_for(fam.seconds, kw),
                  options={"scenario": scenario}, env_kwargs=kw)
    stored = ref[(fam.name, scenario, seed, fam.seconds)]
    assert rec["reward"][:, 0, 0].mean() == pytest.approx(stored["oracle"], rel=1e-3, abs=1e-4)
    assert stored["planner"] >= stored["oracle"] - 0.05 * abs(stored["oracle"])  # warm start: no collapse
