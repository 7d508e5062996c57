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


def test_frames_follow_the_envs_own_control_period(tmp_path):
    """0.1 s at 30 frames/s: a frame every 3rd step of 10 ms (4 frames), every 7th of 5 ms (3 frames);
    the recording takes the period from the env it steps (here ``--env-kwargs control_period=0.005``)."""
    assert list(record.frame_schedule(0.1, 30.0, 0.01)) == [0, 3, 6, 9]
    assert list(record.frame_schedule(0.1, 30.0, 0.005)) == [0, 7, 14]
    assert list(record.frame_schedule(0.1, 1000.0, 0.01)) == list(range(10))  # at most one frame per step
    env = record.record_env(env_kwargs={"control_period": 0.005})
    assert env.unwrapped.config.control_period == 0.005
    env.close()
    gif = record.main(["--policy", "notch", "--seconds", "0.1", "--fps", "30", "--scale", "0.25",
                       "--env-kwargs", "control_period=0.005", "-o", str(tmp_path / "a.gif")])
    assert len(imageio.mimread(gif)) == 3
