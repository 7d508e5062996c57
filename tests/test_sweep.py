"""Ray Tune sweeps (issue 15 item 1): a two-trial sweep of a few hundred steps in local mode."""
from __future__ import annotations

import csv
import subprocess
import sys

import pytest

pytest.importorskip("ray.tune")

from agents import sweep  # noqa: E402


def test_sweep_file_validation(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("timesteps: 100\nn_envs: 2\nreport_every: 50\ngrid: {seed: [0]}\nbogus: 1\n")
    with pytest.raises(ValueError, match="bogus"):
        sweep.load_sweep(bad)
    bad.write_text("timesteps: 100\nn_envs: 2\nreport_every: 50\ngrid: {seed: []}\n")
    with pytest.raises(ValueError, match="grid"):
        sweep.load_sweep(bad)
    with pytest.raises(ValueError, match="no such file"):
        sweep.load_sweep(tmp_path / "missing.yaml")


def test_grid_points_resolve_to_train_configs():
    spec = sweep.load_sweep(sweep.ROOT / "agents" / "sweeps" / "wear_weight.yaml")
    points = sweep.trial_configs(spec)
    assert len(points) >= 5 and len({p["env_kwargs.wear_weight"] for p in points}) >= 5
    cfg = sweep.resolve(spec, points[0])
    assert cfg["env_kwargs"]["wear_weight"] == points[0]["env_kwargs.wear_weight"]
    assert cfg["n_timesteps"] == spec["timesteps"] and cfg["n_envs"] == spec["n_envs"]


@pytest.mark.slow
def test_two_trial_sweep_runs_locally(tmp_path):
    """Two trials of 512 env steps, two reports each, through Ray Tune on this machine (≈ 10 s idle;
    in a subprocess with a time limit, so that a stuck Ray fails the test instead of hanging CI)."""
    f = tmp_path / "tiny.yaml"
    f.write_text("name: tiny\ntimesteps: 512\nn_envs: 4\neval_envs: 2\nreport_every: 256\nseconds: 2.0\n"
                 "baselines: [wear_pi]\ngrid:\n  env_kwargs.wear_weight: [0.1, 0.4]\n")
    subprocess.run([sys.executable, "-m", "agents.sweep", str(f), "--storage", str(tmp_path / "ray"), "--output",
                    str(tmp_path / "out"), "--num-cpus", "2"], check=True, cwd=sweep.ROOT, capture_output=True,
                   timeout=600)
    with open(tmp_path / "out" / "tiny.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [float(r["env_kwargs.wear_weight"]) for r in rows] == [0.1, 0.4]
    assert all(int(r["env_steps"]) >= 512 and float(r["force_kN"]) > 0 and float(r["mass_loss_g"]) > 0
               for r in rows)
    assert (tmp_path / "out" / "tiny.png").stat().st_size > 0 and (tmp_path / "out" / "tiny.md").is_file()
