"""Soak test: many steps over many randomised scenarios with random, extreme and adversarial
actions; every observation, reward and info value checked at every step.

    python -m loco_env.tools.soak                          # full size: 256 copies x 4000 steps = 1 024 000
                                                     # steps, episodes of 1000 steps -> 1024 scenarios
    python -m loco_env.tools.soak --copies 32 --steps 600 --episode-steps 150     # CI size
    python -m loco_env.tools.soak --drive induction_dtc ...                       # a detailed drive

Copy i plays action pattern i mod 6: ``random`` (uniform), ``extreme`` (uniform over the
corners ±1), ``bang_bang`` (all axles +1 / −1, switching every 5 steps), ``all_max`` (+1),
``all_min`` (−1, zero torque), ``alternating`` (axles +1/−1 in alternation, flipped every step).
Raises ``SoakFailure`` naming the step, copy and quantity at the first violation.
"""
from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from ..params import DRIVE_KINDS
from ..physics.multibody import BODY_THETA, BODY_X, BODY_Z, BOGIE_THETA_DOFS, BOGIE_X_DOFS, BOGIE_Z_DOFS, WHEEL_Z_DOFS
from ..rollout import with_version
from ..vector import LocoTractionVectorEnv

PATTERNS = ("random", "extreme", "bang_bang", "all_max", "all_min", "alternating")
# Physical bounds a healthy state never leaves (a blow-up exceeds them by orders of magnitude).
MAX_CREEP = 20.0                # |creep|: wheel peripheral speed ≤ 21 × the vehicle speed
MAX_VERTICAL = 0.05             # m, vertical displacement of body, bogies, wheelsets from static equilibrium
MAX_PITCH = 0.05                # rad, body and bogie pitch
MAX_TRACTION_LINK = 0.25        # m, body–bogie deflection (static: 300 kN per bogie / 5.188 MN/m = 58 mm)


class SoakFailure(RuntimeError):
    """A soak check failed (non-finite value, observation outside the space, state out of bounds)."""


@dataclass
class SoakReport:
    steps: int
    episodes: int
    wall_s: float
    max_creep: float
    max_vertical: float
    max_pitch: float
    max_link: float

    def __str__(self) -> str:
        return (f"{self.steps:,} env-steps over {self.episodes:,} scenarios in {self.wall_s:.0f} s: no exception, "
                f"no NaN/inf, observations inside the space; max |creep| {self.max_creep:.2f}, max |vertical| "
                f"{self.max_vertical * 1e3:.2f} mm, max |pitch| {self.max_pitch * 1e3:.2f} mrad, max traction-link "
                f"deflection {self.max_link * 1e3:.2f} mm")


def pattern_actions(step: int, n: int, rng: np.random.Generator) -> np.ndarray:
    """Actions (n, 6) of every copy at ``step``; copy i plays ``PATTERNS[i % 6]``."""
    a = np.empty((n, 6), np.float32)
    kind = np.arange(n) % len(PATTERNS)
    a[kind == 0] = rng.uniform(-1, 1, (np.sum(kind == 0), 6))
    a[kind == 1] = rng.choice([-1.0, 1.0], (np.sum(kind == 1), 6))
    a[kind == 2] = 1.0 if (step // 5) % 2 == 0 else -1.0
    a[kind == 3] = 1.0
    a[kind == 4] = -1.0
    alt = np.where(np.arange(6) % 2 == step % 2, 1.0, -1.0)
    a[kind == 5] = alt
    return a


def _check(step: int, name: str, value: np.ndarray) -> None:
    v = np.asarray(value)
    if v.dtype == object or v.dtype.kind in "US":
        return
    bad = ~np.isfinite(v)
    if bad.any():
        copy = np.argwhere(bad)[0][0]
        raise SoakFailure(f"step {step}: {name} of copy {copy} is not finite ({v[copy]!r})")


def soak(copies: int = 256, steps: int = 4000, episode_steps: int = 1000, seed: int = 0,
         progress: bool = True, **env_kwargs) -> SoakReport:
    venv = LocoTractionVectorEnv(num_envs=copies, max_episode_steps=episode_steps, **with_version(env_kwargs))
    space = venv.single_observation_space
    vert = [BODY_Z, *BOGIE_Z_DOFS, *WHEEL_Z_DOFS]
    pitch = [BODY_THETA, *BOGIE_THETA_DOFS]
    rng = np.random.default_rng(seed)
    obs, _ = venv.reset(seed=seed)
    episodes = copies
    peaks = np.zeros(4)
    t0 = time.perf_counter()
    for step in tqdm(range(steps), desc="soak", unit="step", disable=not progress):
        obs, reward, term, trunc, info = venv.step(pattern_actions(step, copies, rng))
        _check(step, "observation", obs)
        _check(step, "reward", reward)
        for key, val in info.items():
            if not key.startswith("_"):
                _check(step, f"info[{key!r}]", val)
        out = (obs < space.low) | (obs > space.high)
        if out.any():
            i, j = np.argwhere(out)[0]
            raise SoakFailure(f"step {step}: observation {venv.observation_names[j]} of copy {i} = {obs[i, j]} "
                              f"outside [{space.low[j]}, {space.high[j]}]")
        x = venv.physics.X
        _check(step, "state", x)
        link = np.abs(x[:, [BODY_X]] - x[:, list(BOGIE_X_DOFS)])  # x_c − x_bk (pitch term is smaller)
        now = np.array([np.abs(info["creep"]).max(), np.abs(x[:, vert]).max(), np.abs(x[:, pitch]).max(),
                        link.max()])
        peaks = np.maximum(peaks, now)
        for val, bound, what in zip(now, (MAX_CREEP, MAX_VERTICAL, MAX_PITCH, MAX_TRACTION_LINK),
                                    ("|creep|", "|vertical displacement|", "|pitch|", "traction-link deflection")):
            if val > bound:
                raise SoakFailure(f"step {step}: {what} = {val:.4g} exceeds {bound}")
        episodes += int(np.sum(term | trunc))
    wall = time.perf_counter() - t0
    return SoakReport(steps * copies, episodes, wall, *peaks)


def main(argv: list[str] | None = None) -> SoakReport:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--copies", type=int, default=256)
    ap.add_argument("--steps", type=int, default=4000, help="steps of the batched env (each steps every copy)")
    ap.add_argument("--episode-steps", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--drive", default=None, choices=DRIVE_KINDS, help="traction drive model (default: 'envelope')")
    args = ap.parse_args(argv)
    kw = {"drive": args.drive} if args.drive else {}
    rep = soak(args.copies, args.steps, args.episode_steps, args.seed, progress=not args.no_progress, **kw)
    print(rep)
    return rep


if __name__ == "__main__":
    main()
