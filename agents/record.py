"""Record an episode of an agent or a baseline as a video or a GIF.

    python -m agents.record --policy ppo --scenario thesis_low_speed -o out.mp4
    python -m agents.record --policy ppo --compare pi_creep --seconds 8 --fps 8 --scale 0.5 -o docs/ppo_vs_pi.gif

Each frame is the env's ``rgb_array`` render (the locomotive over the track with the rail
condition, per-axle creep and force bars, and the time histories of the frames drawn so far
beside it), labelled with the policy's name; ``--compare`` puts a second policy, run on the same
scenario and seed, side by side.  ``.mp4`` is written by imageio's bundled ffmpeg
(imageio-ffmpeg), ``.gif`` by Pillow.  ``--policy`` / ``--compare``: a baseline name, a shipped
agent or a ``train.py`` output directory.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np
from tqdm import tqdm

import loco_env  # noqa: F401  (registers the envs)
from loco_env.versions import BENCHMARK_ENV_ID, add_env_id_argument

from .benchmark_core import build_policy
from .kv import parse_kv


def label(frame: np.ndarray, text: str, scale: float) -> np.ndarray:
    """``frame`` resized by ``scale`` with ``text`` written in its top-left corner."""
    from PIL import Image, ImageDraw
    img = Image.fromarray(frame)
    if scale != 1.0:
        img = img.resize((max(1, round(img.width * scale)), max(1, round(img.height * scale))), Image.LANCZOS)
    ImageDraw.Draw(img).text((6, 4), text, fill=(0, 0, 0))
    return np.asarray(img)


def record_env(env_id: str = BENCHMARK_ENV_ID, env_kwargs: dict | None = None) -> gym.Env:
    """The env a recording runs on: ``env_id`` with ``env_kwargs``, ``rgb_array`` frames, privileged
    (so that the oracle can run)."""
    return gym.make(env_id, render_mode="rgb_array", privileged=True, **(env_kwargs or {}))


def frame_schedule(seconds: float, fps: float, control_period: float) -> range:
    """The steps (0-based, of an env stepping every ``control_period`` s) after which a frame is taken:
    ``seconds`` of simulated time, a frame every 1/fps s of it (at least every step)."""
    return range(0, int(round(seconds / control_period)), max(1, int(round(1.0 / (fps * control_period)))))


def episode_frames(spec: str, scenario: str, seconds: float, seed: int, fps: float, scale: float,
                   bar: tqdm | None = None, env_id: str = BENCHMARK_ENV_ID, env_kwargs: dict | None = None) -> list[np.ndarray]:
    """Frames of one episode of ``spec`` on ``scenario`` of ``env_id`` (with ``env_kwargs``), one every
    1/fps s of simulated time at the env's own control period."""
    env = record_env(env_id, env_kwargs)
    schedule = frame_schedule(seconds, fps, env.unwrapped.config.control_period)
    policy = build_policy(spec, env)
    obs, _ = env.reset(seed=seed, options={"scenario": scenario})
    frames = []
    for k in range(schedule.stop):
        action, _ = policy.predict(obs, episode_start=np.array([k == 0]), deterministic=True)
        obs, _, terminated, truncated, _ = env.step(action)
        if k % schedule.step == 0:
            frames.append(label(env.render(), spec, scale))
            if bar is not None:
                bar.update(1)
        if terminated or truncated:
            break
    env.close()
    return frames


def main(argv: list[str] | None = None) -> Path:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", required=True)
    ap.add_argument("--compare", default=None, help="a second policy, side by side")
    ap.add_argument("--scenario", default="thesis_low_speed")
    add_env_id_argument(ap)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--fps", type=float, default=10.0, help="frames per second of simulated time (and of playback)")
    ap.add_argument("--scale", type=float, default=1.0, help="frame size relative to the 960×600 render")
    ap.add_argument("--env-kwargs", nargs="*", metavar="KEY=VALUE", help="env arguments (e.g. control_period=0.005)")
    ap.add_argument("-o", "--output", type=Path, required=True, help=".mp4 or .gif")
    args = ap.parse_args(argv)
    if args.output.suffix not in (".mp4", ".gif"):
        raise ValueError(f"--output must end in .mp4 or .gif, got {args.output}")
    if not (args.fps > 0 and args.scale > 0 and args.seconds > 0):
        raise ValueError(f"--fps, --scale and --seconds must be > 0, got {args.fps}, {args.scale}, {args.seconds}")
    env_kwargs = parse_kv(args.env_kwargs, "--env-kwargs")
    specs = [args.policy] + ([args.compare] if args.compare else [])
    env = record_env(args.env_id, env_kwargs)  # the control period the episodes step with
    n = len(frame_schedule(args.seconds, args.fps, env.unwrapped.config.control_period))
    env.close()
    with tqdm(total=n * len(specs), desc="record", unit="frame") as bar:
        runs = [episode_frames(s, args.scenario, args.seconds, args.seed, args.fps, args.scale, bar, args.env_id,
                               env_kwargs) for s in specs]
    frames = [np.concatenate(fs, axis=1) for fs in zip(*runs)]
    import imageio.v2 as imageio
    args.output.parent.mkdir(parents=True, exist_ok=True)
    if args.output.suffix == ".gif":
        imageio.mimsave(args.output, frames, duration=1000.0 / args.fps, loop=0)
    else:
        imageio.mimsave(args.output, frames, fps=args.fps, macro_block_size=1)
    print(f"wrote {args.output} ({len(frames)} frames, {args.output.stat().st_size / 1e6:.2f} MB)")
    return args.output


if __name__ == "__main__":
    main()
