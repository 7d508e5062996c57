"""agents/learning_curves.py: the levels drawn beside a run's curve are measured on its own evaluation episodes."""
import pytest
import yaml

from agents import learning_curves as lc
from agents.training import evaluation_episodes


def _run(path, **cfg):
    path.mkdir()
    (path / "config.yaml").write_text(yaml.safe_dump(cfg))
    return path


def test_baselines_are_refused_beside_runs_that_evaluate_on_a_suite(tmp_path):
    plain = _run(tmp_path / "plain", action_mode="lowpass")
    suite = _run(tmp_path / "suite", suite={"version": "v2", "families": ["thesis", "crawling"]})
    assert lc.check_baselines([plain], ["wear_pi"]) == ["wear_pi"]
    assert lc.check_baselines([plain, suite], []) == []
    with pytest.raises(ValueError, match="suite's tuning episodes"):
        lc.check_baselines([plain, suite], ["wear_pi"])


def test_the_warm_start_needs_residual_runs_on_one_base(tmp_path):
    a = _run(tmp_path / "a", residual={"base": "student:distilled_v2"})
    b = _run(tmp_path / "b", residual={"base": "student:distilled_v2"})
    c = _run(tmp_path / "c", residual={"base": "wear_pi_retuned"})
    d = _run(tmp_path / "d", action_mode="lowpass")
    assert lc.warm_start_base([a, b]) == "student:distilled_v2"
    assert lc.run_bases([a, c]) == {str(a): "student:distilled_v2", str(c): "wear_pi_retuned"}
    with pytest.raises(ValueError, match="residual runs"):
        lc.run_bases([a, d])
    for runs in ([a, c], [a, d]):
        with pytest.raises(ValueError, match="one base"):
            lc.warm_start_base(runs)


def test_a_suite_run_evaluates_at_least_two_episodes_a_family():
    assert evaluation_episodes({}, 16) == 16
    assert evaluation_episodes({"suite": {"families": ["a"] * 16}}, 16) == 32
    assert evaluation_episodes({"suite": {"families": ["a"] * 4}}, 16) == 16
