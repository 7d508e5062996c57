import numpy as np
import pytest

import loco_env as le
from loco_env.tools import demo


def test_demo_main_job_prints_a_summary(capsys):
    demo.main(["--duration", "0.5"])
    out = capsys.readouterr().out
    assert "thesis_low_speed" in out and "mean total tractive force" in out and "mass loss g" in out


def test_accessors_units():
    sim = le.Simulator()
    sim.reset(20 / 3.6, 8)
    for _ in range(50):
        sim.step()
    np.testing.assert_allclose(sim.motor_torque, sim.axle_torque * 17 / 90)
    assert set(sim.wear_regime) <= {1, 2, 3}
    assert np.all(sim.power_density >= 0) and np.all(sim.mass_loss > 0)
    # P/A = (Tγ/A) · V on every axle (RD §6)
    np.testing.assert_allclose(sim.power_density, sim.wear_index * np.abs(sim.slip_velocity / sim.creep), rtol=1e-9)


@pytest.mark.slow
def test_validation_quick_writes_every_case(tmp_path):
    from tools import validation
    runs = validation.main(["--quick", "--output", str(tmp_path / "validation.md")])
    # every claim under the benchmark's (= the newest, issue 39) and the first version, and the Paper F cases on
    # Paper F's own Table 3 (issue 42)
    assert list(runs) == ["LocoTraction-v4", "LocoTraction-v0", "paper_f"]
    text = (tmp_path / "validation.md").read_text()
    assert "| LocoTraction-v4: ours | LocoTraction-v4: agrees, class | LocoTraction-v0: ours |" in text
    assert "| tolerance (why) |" in text and "| paper_f: ours | paper_f: agrees, class |" in text
    for version, cases in runs.items():
        numbers = [str(i) for i in range(1, 13)] if version != "paper_f" else ["4", "9", "12"]
        assert [c.title.split(".")[0] for c in cases] == numbers
        assert all(c.claims for c in cases)
        assert f"**{version}**" in text and validation.counts(cases) in text
        for c in (c for case in cases for c in case.claims):
            assert c.kind in validation.KINDS and (c.kind != validation.REPRODUCED or c.agrees)
            assert c.kind == validation.REPRODUCED or c.why, c.claim  # every other class has its reason
            assert c.kind != validation.REPRODUCED or (c.tolerance and "line" in c.thesis), c.claim
        figs = ("polach_curves.png", "envelopes.png", "acceleration.png", "pi_vs_fuzzy.png", "threshold_sweep.png",
                "oil_transients.png", "drives.png", "response.png") if version != "paper_f" else ("response.png",)
        for fig in figs:
            sub = "" if version == "LocoTraction-v4" else version  # the first version's figures: the main ones
            assert (tmp_path / "validation" / sub / fig).is_file(), (version, fig)
    assert "](validation/LocoTraction-v0/" in text  # the v0 sections point at the v0 figures
    # Paper F's Table 3 is Table 1: the paper_f run is v0's, claim for claim
    v0 = {c.claim: (c.ours, c.agrees) for case in runs["LocoTraction-v0"] if case.title[:2] in ("4.", "9.", "12")
          for c in case.claims}
    assert {c.claim: (c.ours, c.agrees) for case in runs["paper_f"] for c in case.claims if c.claim in v0} == \
        {k: v for k, v in v0.items() if any(k == c.claim for case in runs["paper_f"] for c in case.claims)}
    # on v4 (v1's realistic set, not Paper F's), Paper F's mechanical results are another model's, never reproductions
    v1_f = [c for case in runs["LocoTraction-v4"] if case.title[:2] in ("9.", "12") for c in case.claims
            if "Paper F" in c.thesis]
    assert v1_f and all(c.kind == validation.OTHER_MODEL for c in v1_f)


def test_validation_agreement_is_computed_not_asserted(tmp_path):
    """Claims carry what the case computed, and the report prints that verdict."""
    from tools import validation
    case = validation.case_polach(tmp_path, quick=True)
    assert case.claims[0].agrees  # our curves: the peak moves to lower creep with speed
    ok = validation.Claim("x", "y (line 1)", "z", True, tolerance="±15 %: why")
    bad = validation.Claim("x", "y", "z", False, "because")
    assert bad.kind == validation.DISAGREES
    assert "| z | yes, reproduced |" in validation.report({"v": [validation.Case("1. t", [ok], "")]}, "h")
    assert "| z | **no**, disagrees (unexplained) |" in validation.report({"v": [validation.Case("1. t", [bad], "")]}, "h")
    # a claim that holds by construction, or is derived from another row, is not one that could have failed
    taut = validation.Claim("x2", "y", "z", True, "input = output", validation.BY_CONSTRUCTION)
    derived = validation.Claim("x3", "y", "z", False, "from x", validation.DERIVED)
    other = validation.Claim("x4", "y", "z", True, "another model's figure", validation.OTHER_MODEL)
    unprinted = validation.Claim("x5", "y", "z", True, "rests on a schedule of ours", validation.NOT_PRINTED)
    text = validation.report({"v": [validation.Case("1. t", [ok, taut, derived, other, unprinted], "")]}, "h")
    assert "1 of 2 claims that could have failed are reproduced; 2 of the 2 did not fail (1 of those" in text
    assert "3 could not fail (1 hold by construction, 1 are derived from another row, 1 compare" in text
    assert "| ±15 %: why |" in text  # the tolerance is printed in its row
    with pytest.raises(ValueError, match="without its tolerance or the printed value's seed line"):
        validation.Claim("x", "y (line 1)", "z", True)  # a reproduction names its tolerance
    with pytest.raises(ValueError, match="without its tolerance or the printed value's seed line"):
        validation.Claim("x", "y", "z", True, tolerance="±15 %")  # and the printed value's line
    with pytest.raises(ValueError, match="marked reproduced but does not agree"):
        validation.Claim("x", "y", "z", False, kind=validation.REPRODUCED)
    with pytest.raises(ValueError, match="without a reason"):
        validation.Claim("x", "y", "z", False)  # a claim that does not agree says why
    with pytest.raises(ValueError, match="unknown class"):
        validation.Claim("x", "y", "z", False, "w", "thesis is wrong")


def test_perf_steal_reading():
    """The steal column is /proc/stat's 8th value of the aggregate cpu line; any other line is refused;
    the note says when the system reports none."""
    from tools import perf
    line = "cpu  188944 0 14448 229450 287 0 135 5845 0 0"
    assert perf.steal_from_stat_line(line, 100) == 58.45
    for bad in ("cpu0 1 2 3 4 5 6 7 8 9", "intr 1 2", "cpu 1 2"):
        with pytest.raises(ValueError):
            perf.steal_from_stat_line(bad, 100)
    assert perf.steal_note(None, 1.0).startswith("steal time not reported")
    a = perf.steal_seconds()
    if a is not None:  # Linux
        assert 0.0 <= a <= perf.steal_seconds() and "steal, /proc/stat" in perf.steal_note(a, 1.0)


def test_ab_summary_pairs_the_runs():
    """tools.ab's report: medians, bests and the paired differences B − A, pair by pair."""
    from tools import ab
    line = ab.summary("train", [100.0, 200.0, 300.0], [110.0, 190.0, 330.0])[0]
    assert "A median 200, best 300" in line and "B median 190, best 330" in line
    assert "B − A median +10 (+5.0 %)" in line and "mean +10" in line and "B faster in 2 of 3 pairs" in line
    with pytest.raises(ValueError, match="pairs"):
        ab.main(["HEAD", "--pairs", "0"])


def test_perf_quick_prints_every_section():
    from tools import perf
    repeats = perf.REPEATS
    text = perf.main(["--quick", "--output", "-"])
    for key in ("sim s / wall s", "single, `gymnasium.make`", "vector, 16 copies", "real-time factor", "one run"):
        assert key in text, key
    assert perf.REPEATS == repeats  # --quick's single run holds for that call only


def test_layout_probe_runs():
    from loco_env.tools import layout_probe
    text = layout_probe.main(["--copies", "4", "--reps", "2"])
    assert "structure of arrays" in text and "float32" in text


def test_cache_guard_clears_numba_caches_when_any_source_changes(tmp_path):
    from loco_env._cache_guard import clear_stale_caches
    pkg = tmp_path / "pkg"
    (pkg / "physics" / "__pycache__").mkdir(parents=True)
    (pkg / "physics" / "kernel.py").write_text("x = 1\n")
    (pkg / "task_kernel.py").write_text("y = 2\n")
    cache = pkg / "physics" / "__pycache__" / "task_kernel.task_step-1.py311.nbi"
    cache.write_text("stale")
    assert clear_stale_caches(pkg) and not cache.exists()          # first sight: cleared, stamped
    cache.write_text("fresh")
    assert not clear_stale_caches(pkg) and cache.exists()          # nothing changed: kept
    (pkg / "physics" / "kernel.py").write_text("x = 3\n")          # the callee changes
    assert clear_stale_caches(pkg) and not cache.exists()


def test_response_peak_is_a_local_maximum_not_a_band_edge():
    """Case 12's frequency measure: a strong 1.5-Hz mode leaking above 2 Hz must not hide a weaker 3.4-Hz one."""
    from tools.validation.response import _peak
    t = np.arange(0.0, 3.0, 1e-3)
    y = 10 * np.sin(2 * np.pi * 1.5 * t) + np.sin(2 * np.pi * 3.4 * t) + 0.3 * t
    assert _peak(t, y, 2.0, 30.0) == pytest.approx(3.4, abs=0.06)
    assert _peak(t, y, 0.5, 5.0) == pytest.approx(1.5, abs=0.06)
    assert np.isnan(_peak(t, 10 * np.sin(2 * np.pi * 1.5 * t), 2.0, 30.0))  # only a tail: no peak in the band


def test_paper_f_set_is_table_1_and_judges_paper_f_claims():
    """Paper F's Table 3 prints Table 1's values (seed lines 2612-2640): the `paper_f` set is `table1` field for field,
    so Paper F's results are a test of v0 and of `paper_f`, and another model's result on v1 (issue 42)."""
    from loco_env.params import LocomotiveParams
    from tools.validation.common import is_paper_f_model, under
    assert LocomotiveParams.preset("paper_f") == LocomotiveParams.preset("table1")
    for env_id, ps, judged in (("LocoTraction-v0", None, True), ("LocoTraction-v0", "paper_f", True),
                               ("LocoTraction-v1", None, False)):
        with under(env_id, ps):
            assert is_paper_f_model() is judged
