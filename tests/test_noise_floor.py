"""The benchmark's noise floor (issue 43): the perturbation, the rounding to the floor, the noise files,
and that a small benchmark regenerated on this machine gives the same numbers bit for bit."""
import csv
import math

import numpy as np
import pytest

from agents import noise
from agents.noise import NoiseFloor, decimals_above, digits_above, format_with_floor
from loco_env.vector import LocoTractionVectorEnv
from loco_env.versions import version_kwargs

POLICIES = ["pi_creep_thesis", "pi_creep", "oracle"]
SECONDS, REPS = 2.0, 20


def test_digits_above_rounds_to_the_smallest_power_of_ten_not_below_the_spread():
    assert decimals_above(0.006) == 2 and decimals_above(0.01) == 2 and decimals_above(0.0100001) == 1
    assert decimals_above(44.0) == -2 and decimals_above(1.0) == 0 and decimals_above(2e-13) == 12
    assert decimals_above(0.0) is None and decimals_above(None) is None and decimals_above(float("nan")) is None
    assert digits_above(0.70321, 0.006) == 0.70 and digits_above(1055.5, 44.0) == 1100.0
    assert digits_above(0.123456, 0.0) == 0.123456  # no spread: every digit reproduced
    assert digits_above(-0.679, 0.05) == -0.7 and digits_above(-12.975, 1.2) == -10.0
    assert digits_above(0.3, 2.0) == 0.0 and digits_above(-0.679, 1.15) == 0.0  # values below their spread
    assert math.isnan(digits_above(1.0, float("inf")))


def test_format_with_floor_never_shows_more_digits_than_the_table_and_no_negative_zero():
    assert format_with_floor(0.70321, 0.006, ".3f") == "0.70"
    assert format_with_floor(0.3709, 0.0002, ".4f") == "0.371"
    assert format_with_floor(0.3709, 1e-9, ".4f") == "0.3709"  # floor below the table's digits: as before
    assert format_with_floor(0.3709, 0.0, ".4f") == "0.3709" and format_with_floor(0.3709, None, ".4f") == "0.3709"
    assert format_with_floor(1055.5, 44.0, ".1f") == "1100" and format_with_floor(139.0, 44.2, ".1f") == "100"
    assert format_with_floor(-0.679, 1.15, ".3f") == "0" and format_with_floor(-0.04, 0.3, ".3f") == "0"
    assert format_with_floor(-0.679, 0.05, ".3f") == "-0.7"
    assert format_with_floor(float("nan"), 0.1, ".3f") == "nan" and format_with_floor(1.0, float("inf"), ".3f") == "–"
    assert format_with_floor(0.7003, 0.006, ".3f", style="pm") == "0.700 ± 0.006"
    assert format_with_floor(1055.5, 44.0, ".1f", style="pm") == "1060 ± 40"
    with pytest.raises(ValueError, match="style"):
        format_with_floor(1.0, 0.1, ".3f", style="sig")


def test_floor_lookup_falls_back_to_the_column_and_figures_round_to_it():
    floor = NoiseFloor({("headline", "a", "iqm"): 0.006, ("headline", "b", "iqm"): 0.03,
                        ("family:thesis", "a", "slip_events"): 44.0, ("headline", "c", "iqm"): float("inf")})
    assert floor.spread("headline", "a", "iqm") == 0.006
    assert floor.spread("headline", "new", "iqm") == 0.03  # not measured: the column's floor
    assert floor.spread("family:crawling", "a", "slip_events") == 44.0  # the same column of the same kind of table
    assert floor.spread("headline", "a", "other") is None
    fig = noise.Figures(floor)
    assert fig.ci("headline", "a", "iqm", (0.7003, 0.635, 0.758)) == "0.70 [0.64, 0.76]"  # one precision per cell
    assert fig.group("headline", "b", [("iqm", 0.5), ("other", 0.123)], ".3f") == ["0.5", "0.1"]
    assert fig("headline", "c", "iqm", 0.5, ".3f") == "–"
    assert fig.values[("headline", "a", "iqm_ci_high")] == 0.758 and fig.formats[("headline", "c", "iqm")] == ".3f"


def _state_after_reset(seeds):
    env = LocoTractionVectorEnv(num_envs=len(seeds), **version_kwargs("LocoTraction-v1"))
    env.reset(seed=seeds, options={"scenario": "thesis_low_speed"})
    return env


def test_perturbation_scale_zero_is_the_identity_and_a_nonzero_scale_moves_the_last_bits_only():
    seeds = [250_000, 250_001, 250_000]
    env = _state_after_reset(seeds)
    x0 = env.physics.X.copy()
    noise.perturbation(0.0, 1)(env, seeds)
    assert np.array_equal(env.physics.X, x0) and env.physics.X.tobytes() == x0.tobytes()
    noise.perturbation(1e-12, 1)(env, seeds)
    x1 = env.physics.X.copy()
    nz = x0 != 0.0
    assert np.all(x1[~nz] == 0.0) and np.all(x1[nz] != x0[nz])
    rel = np.abs(x1[nz] - x0[nz]) / np.abs(x0[nz])
    assert rel.max() <= 1e-11 and rel.max() > 1e-14
    assert np.array_equal(x1[0], x0[0] * (1.0 + 1e-12 * np.random.default_rng([noise.NOISE_SEED, 1, seeds[0]])
                                            .standard_normal(x0.shape[1])))
    assert np.array_equal(x0[0], x0[2]) and np.array_equal(x1[0], x1[2])  # the same episode seed: the same draw
    env2 = _state_after_reset(seeds)
    noise.perturbation(1e-12, 1)(env2, seeds)
    assert np.array_equal(env2.physics.X, x1)  # seeded: a draw replays
    env3 = _state_after_reset(seeds)
    noise.perturbation(1e-12, 2)(env3, seeds)
    assert not np.array_equal(env3.physics.X, x1)  # another draw, other bits
    with pytest.raises(ValueError, match="noise scale"):
        noise.perturbation(-1e-12)
    with pytest.raises(ValueError, match="2 seeds for 3 copies"):
        noise.perturb_state(env, seeds[:2], 1e-12, 1)


@pytest.fixture(scope="module")
def runs():
    """The same tiny benchmark: twice unperturbed, once with scale 0, once perturbed (draw 1)."""
    pytest.importorskip("rliable")
    from agents.family_benchmark import markdown, run_families, tables
    from loco_env.suite import family
    fams = [family("thesis")]
    kw = version_kwargs("LocoTraction-v1")

    def one(hook=None):  # (episodes, figures, benchmark.md's text): family_benchmark.figures and the text
        res = run_families(POLICIES, fams, 1, kw, progress=False, seconds=SECONDS, after_reset=hook)
        fig = noise.Figures()
        return res, fig, markdown(res, fams, "h", *tables(res, fams, {}, {}, REPS, SECONDS), fig, REPS)
    return {"a": one(), "b": one(), "zero": one(noise.perturbation(0.0, 1)), "draw": one(noise.perturbation(1e-12, 1)),
            "fams": fams}


def test_a_small_benchmark_regenerated_here_gives_the_same_numbers_bit_for_bit(runs):
    (ra, fa, ta), (rb, fb, tb) = runs["a"], runs["b"]
    # repr: a float's shortest round trip, so equal text is equal bits (and NaN equals NaN)
    assert fa.values and repr(fa.values) == repr(fb.values) and fa.labels == fb.labels
    assert repr(ra.episodes) == repr(rb.episodes)  # every metric of every episode
    assert ta == tb and "### Headroom per family" in ta and "| pi_creep |" in ta


def test_scale_zero_gives_the_unperturbed_tables_and_a_draw_changes_them(runs):
    fa, fz, fd = runs["a"][1], runs["zero"][1], runs["draw"][1]
    assert repr(fz.values) == repr(fa.values) and fz.labels == fa.labels and runs["zero"][2] == runs["a"][2]
    assert fd.values.keys() == fa.values.keys() and fd.values != fa.values
    floor = noise.measure([fa, fz, fd], 1e-12)
    assert floor.draws == 2 and all(s >= 0.0 for s in floor.spreads.values() if not math.isnan(s))
    moved = [k for k, v in fd.values.items() if v != fa.values[k]]
    assert all(floor.spreads[k] == abs(fd.values[k] - fa.values[k]) for k in moved)
    assert {t for t, _, _ in floor.spreads} >= {"headline", "headroom", "family_iqm", "reward_by_family", "family:thesis"}


def test_noise_files_have_the_expected_columns_and_read_back(runs, tmp_path):
    fa, fd = runs["a"][1], runs["draw"][1]
    floor = noise.measure([fa, fd], 1e-12)
    path = noise.write(tmp_path, floor, fa)
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert tuple(rows[0]) == noise.NOISE_COLUMNS == ("table", "row", "column", "value", "shown", "spread", "robust",
                                                     "K", "scale")
    assert len(rows) == len(fa.values) and {r["K"] for r in rows} == {"1"} and {r["scale"] for r in rows} == {"1e-12"}
    assert any(r["table"] == "headline" and r["row"] == "oracle" and r["column"] == "mean_reward" for r in rows)
    back = NoiseFloor.load(path)
    assert back.spreads == floor.spreads and back.values == floor.values and back.draws == 1
    md = noise.summary(floor, [fa, fd], "python -m agents.benchmark --noise-draws 1")
    assert "## Floor per column" in md and "| headline | mean_reward |" in md
    assert noise.floor_lines(floor)[0].startswith("noise floor (1 draws, relative scale 1e-12)")
    bad = tmp_path / "bad.csv"
    bad.write_text("table,row\nx,y\n")
    with pytest.raises(ValueError, match="not a noise file"):
        NoiseFloor.load(bad)


def test_benchmark_cli_measures_the_floor_and_rounds_to_a_given_one(tmp_path):
    pytest.importorskip("rliable")
    from agents import benchmark
    out = tmp_path / "b"
    floor = tmp_path / "floor.csv"
    floor.write_text("table,row,column,value,shown,spread,robust,K,scale\n"
                     "headline,oracle,mean_reward,0.6,0.6,0.02,0.01,3,1e-12\n")
    benchmark.main(["--suite", "v1", "--family", "thesis", "--episodes", "1", "--seconds", str(SECONDS), "--agents", "--baselines",
                    "pi_creep_thesis", "oracle", "--no-plots", "--no-progress", "--bootstrap-reps", str(REPS),
                    "--noise-draws", "1", "--noise-floor", str(floor), "--output", str(out)])
    text = (out / "benchmark.md").read_text()
    assert "Figures rounded to the digits above their noise floor (" in text and "floor.csv: 3 reruns" in text
    measured = NoiseFloor.load(out / "noise.csv")  # written, though the tables follow the floor given
    assert measured.draws == 1 and ("headline", "oracle", "mean_reward") in measured.spreads
    assert "# Noise floor of the benchmark tables" in (out / "noise.md").read_text()
    row = next(line for line in text.splitlines() if line.startswith("| oracle | "))  # the headline's row
    assert len(row.split(" | ")[3].split(".")[1]) == 1  # mean reward to 0.1 (spread 0.02), not 0.xxxx
    with pytest.raises(ValueError, match="belong to suite v1"):
        benchmark.main(["--suite", "v0", "--noise-draws", "1", "--output", str(out)])
    with pytest.raises(ValueError, match="--noise-draws must be >= 0"):
        benchmark.main(["--noise-draws", "-1", "--output", str(out)])
    with pytest.raises(ValueError, match="--noise-scale finite and >= 0"):
        benchmark.main(["--noise-draws", "1", "--noise-scale=-1e-12", "--output", str(out)])
    with pytest.raises(FileNotFoundError, match="no such file"):
        benchmark.main(["--noise-floor", str(tmp_path / "none.csv"), "--output", str(out)])
