"""tools/paired.py on the published suite v2 episodes: the same IQMs and CIs as the benchmark's scores.csv
(a group's aggregate read back from episodes.csv), and unknown policy names refused by name."""
import csv

import pytest

from agents.training import ROOT
from tools import paired

PUBLISHED = ROOT / "docs" / "benchmark_v2"
PPO = ["ppo_fresh", *(f"ppo_fresh_seed{s}" for s in (1000, 2000, 3000, 4000))]  # the default's seeds


def _published(aggregate: str, policy: str) -> tuple[float, float, float]:
    with open(PUBLISHED / "scores.csv", newline="") as fh:
        r = next(r for r in csv.DictReader(fh) if r["aggregate"] == aggregate and r["policy"] == policy)
    return float(r["iqm"]), float(r["ci_low"]), float(r["ci_high"])


def test_the_comparison_reads_back_the_published_aggregates():
    lines = paired.compare(paired.read_episodes(PUBLISHED / "episodes.csv"), PPO, ["wear_pi_retuned"])
    rows = {line.split(" | ")[0].lstrip("| "): line.split(" | ") for line in lines[2:]}
    assert {"headline", "sensor", "all scored", "thesis", "part_throttle"} <= set(rows)
    for agg in ("headline", "all scored"):
        assert rows[agg][1] == paired._ci(_published(agg, "ppo_fresh (5 seeds)"))
        assert rows[agg][2] == paired._ci(_published(agg, "wear_pi_retuned"))


def test_joined_runs_keep_an_episode_once_and_refuse_a_disagreement(tmp_path):
    src = PUBLISHED / "episodes.csv"
    one = paired.read_episodes(src)
    twice = paired.read_episodes(src, src)  # the same run twice: every episode once
    assert [(r["policy"], r["family"], r["seed"]) for r in twice] == [(r["policy"], r["family"], r["seed"]) for r in one]
    text = src.read_text().splitlines()
    head, first = text[0].split(","), text[1].split(",")
    first[head.index("score")] = "0.123456"
    bad = tmp_path / "episodes.csv"
    bad.write_text("\n".join([text[0], ",".join(first)]) + "\n")
    with pytest.raises(ValueError, match="scores"):
        paired.read_episodes(src, bad)


def test_unknown_policies_are_named():
    with pytest.raises(ValueError, match="no_such_agent"):
        paired.compare(paired.read_episodes(PUBLISHED / "episodes.csv"), ["no_such_agent"], ["wear_pi_retuned"])


def test_paired_seeds_keep_the_point_estimates_and_need_equal_groups():
    episodes = paired.read_episodes(PUBLISHED / "episodes.csv")
    students = ["distilled_v2_fresh", *(f"distilled_v2_fresh_seed{s}" for s in (1000, 2000, 3000, 4000))]
    apart = paired.compare(episodes, PPO, students, reps=200)
    together = paired.compare(episodes, PPO, students, reps=200, pair_seeds=True)
    for a, b in zip(apart[2:], together[2:]):
        a, b = a.split(" | "), b.split(" | ")
        assert a[:3] == b[:3] and a[3].split(" [")[0] == b[3].split(" [")[0] and a[5] == b[5]
    with pytest.raises(ValueError, match="as many X policies"):
        paired.compare(episodes, PPO, students[:4], pair_seeds=True)


def test_pair_seeds_names_pairs_that_start_from_different_students():
    """``--pair-seeds`` pairs by order: each shipped ``ppo_fresh`` seed with its own student gives no note, the
    students' list reordered names the pairs that now cross seeds; a baseline has no student and is not checked."""
    students = ["distilled_v2_fresh", *(f"distilled_v2_fresh_seed{s}" for s in (1000, 2000, 3000, 4000))]
    assert paired.pairing_mismatches(PPO, students) == []
    assert paired.pairing_mismatches(PPO, ["wear_pi_retuned"] * len(PPO)) == []
    swapped = [students[1], students[0], *students[2:]]
    notes = paired.pairing_mismatches(PPO, swapped)
    assert len(notes) == 2 and "ppo_fresh (from the student distilled_v2_fresh)" in notes[0]
