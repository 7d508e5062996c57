"""agents.record (issue 15 item 4): episode videos and GIFs of agents and baselines."""
from __future__ import annotations

import numpy as np
import pytest

imageio = pytest.importorskip("imageio.v2")

from agents import record  # noqa: E402


@pytest.mark.slow
def test_records_a_side_by_side_gif_and_an_mp4(tmp_path):
    gif = record.main(["--policy", "notch", "--compare", "pi_creep", "--seconds", "0.25", "--fps", "10",
                       "--scale", "0.5", "-o", str(tmp_path / "a.gif")])
    frames = imageio.mimread(gif)
    assert len(frames) == 3 and frames[0].shape[:2] == (300, 960)   # two 480×300 frames side by side
    left, right = frames[-1][:, :480], frames[-1][:, 480:]
    assert not np.array_equal(left, right)                          # two policies, two pictures
    mp4 = record.main(["--policy", "ppo", "--seconds", "0.1", "--fps", "20", "-o", str(tmp_path / "b.mp4")])
    assert mp4.stat().st_size > 1000


def test_bad_output_and_unknown_policy(tmp_path):
    with pytest.raises(ValueError, match="mp4 or .gif"):
        record.main(["--policy", "notch", "-o", str(tmp_path / "a.avi")])
    with pytest.raises((ValueError, FileNotFoundError), match="nosuch"):
        record.main(["--policy", "nosuch", "--seconds", "0.1", "-o", str(tmp_path / "a.gif")])
