"""tools/heldout.py: issue 41's held-out operating points (standstill starts on low adhesion), scored as suite v2
scores with the oracle's return as each episode's best known value, on seeds no suite split uses."""
import pytest

from loco_env.suite import FAMILY_STRIDE, FAMILY_TRAIN_BLOCK, SUITES
from tools import heldout, paired


def test_the_held_out_seeds_are_outside_every_suite_split():
    top = max(max(s.train_seed + len(s.families) * FAMILY_TRAIN_BLOCK,
                  s.tune_seed + len(s.families) * FAMILY_STRIDE,
                  s.benchmark_seed + len(s.families) * FAMILY_STRIDE) for s in SUITES.values())
    all_seeds = [s for c in heldout.CASES for s in heldout.seeds(c, heldout.CASE_STRIDE)]
    assert min(all_seeds) >= heldout.HELDOUT_SEED > top and len(set(all_seeds)) == len(all_seeds)
    with pytest.raises(ValueError, match="unknown held-out case 'nope'"):
        heldout.case("nope")
    with pytest.raises(ValueError, match="episodes 0"):
        heldout.seeds(heldout.CASES[0], 0)


def test_standstill_episodes_start_at_rest_and_score_between_the_anchors(tmp_path):
    c = heldout.case("standstill_very_low_adhesion")
    rows = heldout.run(["pi_creep"], [c], 3)
    by = {(r["policy"], r["seed"]): r for r in rows}
    assert {p for p, _ in by} == {"pi_creep", "wear_pi_retuned", "oracle", "pi_creep_thesis"}
    for s in heldout.seeds(c, 3):  # the best of the reference policies scores 1, the thesis' controller 0
        assert max(by[(p, s)]["score"] for p in heldout.REFERENCE_POLICIES) == pytest.approx(1.0)
        assert by[("pi_creep_thesis", s)]["score"] == 0.0
        assert by[("wear_pi_retuned", s)]["distance_m"] > 0.0  # it moved off
    import gymnasium as gym
    from agents.benchmark_core import scenario_options
    env = gym.make("LocoTraction-v4")
    env.reset(seed=heldout.seeds(c, 1)[0], options=scenario_options("very_low_adhesion", c.options))
    assert env.unwrapped.task.physics.speed[0] == 0.0  # the case's reset options: a standstill start
    heldout.write(rows, tmp_path / "episodes.csv")
    back = paired.read_episodes(tmp_path / "episodes.csv")
    lines = paired.compare(back, ["pi_creep"], ["pi_creep_thesis"], reps=200, families=[c.name])
    assert [line.split(" | ")[0].lstrip("| ") for line in lines[2:]] == ["all", c.name]
    with pytest.raises(ValueError, match="families \\['thesis'\\] are not in the episodes"):
        paired.compare(back, ["pi_creep"], ["pi_creep_thesis"], reps=200, families=["thesis"])


def test_summary_means_pool_a_groups_episodes_per_case(tmp_path, capsys):
    rows = [{"policy": p, "family": f, "spin_time_s": str(v), "mass_loss_g": "0", "mean_reward": str(v / 10)}
            for p, f, v in (("a", "c1", 1.0), ("b", "c1", 3.0), ("a", "c2", 5.0), ("z", "c2", 100.0))]
    lines = heldout.column_means(rows, ["a", "b"])
    assert lines[2] == "| c1 | 2 | 0 | 0.2 |" and lines[3] == "| c2 | 5 | 0 | 0.5 |" and len(lines) == 4
    with pytest.raises(ValueError, match="'nope'"):
        heldout.column_means(rows, ["nope"])
    path = tmp_path / "e.csv"
    import csv
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    heldout.main(["--summary", str(path), "--x", "a"])
    assert "| c1 | 1 | 0 | 0.1 |" in capsys.readouterr().out
