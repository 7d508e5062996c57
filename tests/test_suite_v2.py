"""Suite v2 (issue 40): its families and seeds, the notch schedule, the frozen reference, the score
rules and the two-level statistics."""
from __future__ import annotations

import numpy as np
import pytest

from agents import scores_v2 as sv
from loco_env.scenarios import scenario_from_options
from loco_env.params import ModelParams
from loco_env.stretches import STRETCH_SCENARIOS, StretchSpec, notch_schedule
from loco_env.suite import (FAMILIES, FAMILIES_V2, GROUPS, SUITES, V2_BENCHMARK_SEED, V2_TUNE_SEED, family,
                            family_index, suite_spec)


def test_v2_families_cover_the_operating_points_v1_skips():
    names = SUITES["v2"].names
    assert len(set(names)) == len(names)
    for new in ("part_throttle", "notch_changes", "very_low_adhesion", "blends", "long_grade"):
        assert new in names and family(new, "v2").group == "headline"
    assert all(f.group in GROUPS for f in FAMILIES_V2)
    assert set(SUITES["v2"].group("sensor")) == {"latency", "radar_bias", "tacho_fault"}
    assert SUITES["v2"].group("model") == ("crawling_oil",)
    assert family("long_grade", "v2").seconds >= 60.0
    assert STRETCH_SCENARIOS["very_low_adhesion"].leaf_mu0[1] <= STRETCH_SCENARIOS["low_adhesion_mixed"].leaf_mu0[0]
    assert max(STRETCH_SCENARIOS["part_throttle"].notches) < 8


def test_v2_seeds_are_disjoint_from_each_other_and_from_v1():
    seen: dict[int, str] = {}
    for version in ("v1", "v2"):
        for fam in suite_spec(version).families:
            for split in ("tune", "benchmark"):
                for _, s in fam.episodes(split, 64):
                    assert s not in seen, (version, fam.name, split, s, seen.get(s))
                    seen[s] = f"{version}/{fam.name}/{split}"
    assert family("thesis", "v2").episodes("benchmark", 1)[0][1] == V2_BENCHMARK_SEED
    assert family("thesis", "v2").episodes("tune", 1)[0][1] == V2_TUNE_SEED
    # suite v1's seeds stay where they were (its published tables replay)
    assert [f.name for f in FAMILIES] == list(SUITES["v1"].names)
    assert family("crawling").episodes("benchmark", 1)[0][1] == 250_000 + 4 * 1000
    with pytest.raises(ValueError, match="part_throttle"):
        family_index("nope", "v2")
    with pytest.raises(ValueError, match="v2"):
        suite_spec("v9")


def test_notch_schedule_draws_only_when_asked_and_changes_the_notch():
    spec = STRETCH_SCENARIOS["notch_changes"]
    rng = np.random.default_rng(0)
    sched = notch_schedule(rng, spec, 20.0, 5)
    times = [t for t, _ in sched]
    assert times == sorted(times) and all(0 < t < 20 for t in times) and len(sched) >= 3
    notches = [5] + [n for _, n in sched]
    assert all(a != b for a, b in zip(notches, notches[1:])) and set(notches) <= set(spec.notches)
    quiet = np.random.default_rng(0)
    state = quiet.bit_generator.state
    assert notch_schedule(quiet, STRETCH_SCENARIOS["low_adhesion_mixed"], 20.0, 8) == ()
    assert quiet.bit_generator.state == state  # suite v1's streams unchanged
    with pytest.raises(ValueError, match="notch_change_s"):
        StretchSpec(speed_kmh=(5.0, 10.0), notch_change_s=(2.0, 1.0), notches=(4, 5))


def test_env_applies_the_notch_schedule_from_its_control_period():
    import gymnasium as gym
    import loco_env  # noqa: F401
    env = gym.make("LocoTraction-v4")
    env.reset(seed=3, options={"scenario": "notch_changes"})
    assert scenario_from_options({"scenario": "notch_changes"}, np.random.default_rng(0), "random", ModelParams(),
                                 20.0).notch_schedule
    task = env.unwrapped.task
    first, notches = task._notch_plans[0]
    seen = []
    for _ in range(int(first[1]) + 1):
        _, _, _, _, info = env.step(np.zeros(6))
        seen.append(info["notch"])
    assert seen[int(first[0]) - 1] != seen[int(first[0])] == notches[0]
    assert seen[int(first[1])] == notches[1]
    env.reset(seed=3, options={"scenario": "notch_changes", "notch": 6})  # the user's notch holds
    assert 0 not in task._notch_plans


def _episodes(returns: dict[str, list[float]], family_name="f", stalled=None, spin=None):
    rows = []
    for pol, rs in returns.items():
        for k, r in enumerate(rs):
            rows.append({"policy": pol, "family": family_name, "scenario": "s", "seed": k, "mean_reward": r,
                         "stalled": float((stalled or {}).get((pol, k), 0.0)),
                         "spin_time_s": (spin or {}).get((pol, k), 0.0)})
    return rows


def _reference(best: list[float], family_name="f", seconds=20.0):
    return {(family_name, "s", k, seconds): {"best": b} for k, b in enumerate(best)}


def test_scores_use_the_frozen_reference_only_and_may_exceed_one():
    eps = _episodes({"pi_creep_thesis": [0.1, 0.2, 0.3, 0.4], "x": [0.5, 0.6, 0.7, 0.9]})
    sv.add_scores(eps, _reference([0.5, 0.6, 0.7, 0.8]), {"f": 20.0})
    x = [r for r in eps if r["policy"] == "x"]
    assert [r["score"] for r in x] == pytest.approx([1.0, 1.0, 1.0, 1.25])
    assert [r["beats_reference"] for r in x] == [0.0, 0.0, 0.0, 1.0]
    eps2 = _episodes({"pi_creep_thesis": [0.1], "x": [0.5]})
    sv.add_scores(eps2, {}, {"f": 20.0})  # no stored reference: no score, never the run's best
    assert all(np.isnan(r["score"]) for r in eps2)


def test_span_floor_and_stall_rule():
    # episode 3's span (0.01) is far below the family's median (0.4): floored at 0.25 × 0.4 = 0.1
    eps = _episodes({"pi_creep_thesis": [0.1, 0.1, 0.1, 0.5], "x": [0.3, 0.3, -5.0, 0.505], "y": [0.2, 0.0, 0.0, 0.0]},
                    stalled={("y", 1): 1, ("y", 2): 1}, spin={("y", 2): 20.0})
    sv.add_scores(eps, _reference([0.5, 0.5, 0.5, 0.51]), {"f": 20.0})
    s = {(r["policy"], r["seed"]): r["score"] for r in eps}
    assert s[("x", 3)] == pytest.approx(0.005 / 0.1)
    assert s[("x", 2)] == sv.SCORE_FLOOR  # far below: clipped, still above any stall
    assert s[("y", 1)] == sv.STALL_SCORE and s[("y", 2)] == sv.STALL_SCORE - sv.STALL_SPIN_PENALTY
    assert max(s[("y", 1)], s[("y", 2)]) < min(v for k, v in s.items() if k not in (("y", 1), ("y", 2)))


def test_two_level_bootstrap_is_wider_than_treating_seeds_as_independent():
    rng = np.random.default_rng(1)
    episode_effect = rng.normal(0, 0.3, 32)
    seed_effect = rng.normal(0, 0.1, (5, 1))
    t = [episode_effect[None, :] + seed_effect + rng.normal(0, 0.02, (5, 32))]
    point, lo, hi = sv.interval(t, reps=500)
    assert lo < point < hi
    flat = [t[0].reshape(1, -1)]  # 160 "independent" runs of one seed
    _, flo, fhi = sv.interval(flat, reps=500)
    assert hi - lo > 1.3 * (fhi - flo)
    assert sv.interval(t, reps=500) == (point, lo, hi)  # seeded: reproducible


def test_paired_comparison_sees_a_small_consistent_gain_that_unpaired_noise_hides():
    rng = np.random.default_rng(2)
    base = rng.normal(0.5, 0.3, 32)  # episodes differ a lot
    y = [np.tile(base, (5, 1)) + rng.normal(0, 0.005, (5, 32))]
    x = [np.tile(base + 0.03, (5, 1)) + rng.normal(0, 0.005, (5, 32))]
    out = sv.paired(x, y, reps=500)
    d, lo, hi = out["iqm_difference"]
    assert 0.0 < lo < d < hi
    assert out["poi"][0] > 0.95 and out["poi"][1] > 0.9
    same = sv.paired(y, y, reps=200)
    assert same["poi"][0] == pytest.approx(0.5) and same["iqm_difference"][0] == 0.0
    with pytest.raises(ValueError, match="same episodes"):
        sv.paired(x, [y[0][:, :10]])


def test_paired_seeds_cancel_a_spread_that_each_x_seed_inherits_from_its_y_seed():
    rng = np.random.default_rng(3)
    base = rng.normal(0.5, 0.3, 32)
    seed_effect = rng.normal(0, 0.1, (5, 1))  # the students differ; each X seed keeps its student's offset
    y = [base[None, :] + seed_effect + rng.normal(0, 0.005, (5, 32))]
    x = [y[0] + 0.01 + rng.normal(0, 0.002, (5, 32))]
    apart, together = sv.paired(x, y, reps=500), sv.paired(x, y, reps=500, pair_seeds=True)
    assert apart["iqm_difference"][0] == together["iqm_difference"][0]  # the same point estimate
    assert apart["iqm_difference"][1] < 0 < together["iqm_difference"][1]  # only the seed-paired CI excludes 0
    assert sv.paired(x, y, reps=500) == apart  # the default draws as before
    with pytest.raises(ValueError, match="as many X seeds"):
        sv.paired(x, [y[0][:4]], pair_seeds=True)


def test_quick_v2_benchmark_scores_against_the_given_reference_only(tmp_path):
    from agents import benchmark, reference
    from loco_env.rollout import steps_for  # noqa: F401
    folder = tmp_path / "ref"
    folder.mkdir()
    fam = family("part_throttle", "v2")
    (scenario, seed), = fam.episodes("benchmark", 1)
    (folder / "part_throttle.csv").write_text(",".join(reference.COLUMNS) + "\n" + ",".join(map(str, [
        "LocoTraction-v4", "part_throttle", scenario, seed, 5.0, 0.9, 0.95, "", "", "", 24, 3, 20, 1.0])) + "\n")
    out = tmp_path / "out"
    res = benchmark.main(["--suite", "v2", "--quick", "--family", "part_throttle", "notch_changes", "--agents",
                          "--baselines", "pi_creep_thesis", "wear_pi_retuned", "--output", str(out), "--no-progress",
                          "--no-plots", "--bootstrap-reps", "50", "--reference", str(folder), "--noise-draws", "1"])
    assert {r["policy"] for r in res.episodes} == {"pi_creep_thesis", "wear_pi_retuned", "oracle_force"}
    scored = [r for r in res.episodes if r["family"] == "part_throttle"]
    assert all(r["reference"] == 0.95 for r in scored)  # the stored best known, not the run's best
    assert next(r for r in scored if r["policy"] == "pi_creep_thesis")["score"] == 0.0
    assert all(np.isnan(r["score"]) for r in res.episodes if r["family"] == "notch_changes")  # none stored
    text = (out / "benchmark.md").read_text()
    assert "two-level bootstrap" in text and "force / oracle_force" in text and "spin at standstill" in text
    assert "1 of this run's without one" in text
    assert "noise floor" in text  # --noise-draws: the tables rounded to the measured spread (issue 43)
    for name in ("episodes.csv", "summary.csv", "scores.csv", "timing.json", "noise.csv", "noise.md"):
        assert (out / name).is_file()
    with pytest.raises(ValueError, match="LocoTraction-v4"):
        benchmark.main(["--suite", "v2", "--env-id", "LocoTraction-v1", "--quick", "--output", str(out)])


def test_front_moves_along_the_wear_weight(tmp_path):
    from agents import front
    rows = front.main(["--family", "blends", "--episodes", "1", "--seconds", "3", "--wear-weights", "0", "0.8",
                       "--threshold-scales", "0.4", "1.0", "--agents", "--output", str(tmp_path), "--no-progress"])
    by = {r["policy"]: r for r in rows if r["family"] == "blends"}
    assert by["oracle:wear_weight=0"]["mass_loss_g"] > by["oracle:wear_weight=0.8"]["mass_loss_g"]
    assert by["oracle:wear_weight=0"]["work_MJ"] >= by["oracle:wear_weight=0.8"]["work_MJ"]
    assert {r["family"] for r in rows} == {"blends", "mean"} and "pi_creep_thesis" in by
    assert (tmp_path / "front.png").is_file() and (tmp_path / "front.csv").is_file()


def test_noise_draws_run_in_other_processes_give_the_same_floor(tmp_path):
    """--noise-draw D runs one perturbed draw alone; --noise-runs joins such draws to a later run: the
    floor equals --noise-draws K's in one process (the draws in parallel processes, issue 43)."""
    from agents import benchmark
    common = ["--suite", "v2", "--quick", "--family", "thesis", "--agents", "--baselines", "pi_creep_thesis",
              "wear_pi_retuned", "--no-progress", "--no-plots", "--bootstrap-reps", "50"]
    benchmark.main([*common, "--noise-draw", "1", "--output", str(tmp_path / "d1")])
    assert "Perturbed draw 1" in (tmp_path / "d1" / "benchmark.md").read_text()
    benchmark.main([*common, "--noise-runs", str(tmp_path / "d1"), "--output", str(tmp_path / "joined")])
    benchmark.main([*common, "--noise-draws", "1", "--output", str(tmp_path / "inline")])
    assert (tmp_path / "joined" / "noise.csv").read_text() == (tmp_path / "inline" / "noise.csv").read_text()
    with pytest.raises(ValueError, match="does not join"):
        benchmark.main([*common, "--episodes", "2", "--noise-runs", str(tmp_path / "d1"), "--output", str(tmp_path / "x")])
    with pytest.raises(ValueError, match="runs one perturbed draw alone"):
        benchmark.main([*common, "--noise-draw", "1", "--noise-draws", "1", "--output", str(tmp_path / "x")])


def test_the_readme_headline_is_the_published_suite_v2_table():
    """Every table row of the README's suite v2 headline is a row of docs/benchmark_v2/benchmark.md (the
    command's output), so the README shows no number the published run did not print."""
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    readme = (root / "README.md").read_text()
    start = readme.index("### Headline results: benchmark suite v2")
    section = readme[start:readme.index("\n## ", start)]
    published = set((root / "docs" / "benchmark_v2" / "benchmark.md").read_text().splitlines())
    rows = [line for line in section.splitlines() if line.startswith("| ") and not line.startswith("| policy")]
    assert len(rows) >= 10
    assert [r for r in rows if r not in published] == []
