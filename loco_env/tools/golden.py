"""Golden trajectories: recorded episodes that the test suite replays (tests/test_golden.py).

    python -m loco_env.tools.golden            # regenerate tests/golden/*.npz (a deliberate act:
                                               # record it in the env's Version History)
    python -m loco_env.tools.golden --check    # replay and compare, print the worst deviation
    python -m loco_env.tools.golden --check --perturb initial   # after a 1-ULP nudge of the state
    python -m loco_env.tools.golden --check --perturb every_step  # a 1-ULP nudge after every step
    python -m loco_env.tools.golden --check --perturb every_step --sensitivity  # nudged vs not, here

Each case is an episode through the public API only (``gymnasium.make`` with its default
wrappers, or ``gymnasium.make_vec`` for the native vector env) under a fixed, seeded action
sequence; it stores the observation, the reward and every ``info`` array at every step, so
any change of the dynamics, sensors, observation or reward shows up as a difference.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import gymnasium as gym
import numpy as np

import loco_env  # noqa: F401  (registers the env)
from loco_env.versions import FIRST
from loco_env.config import resolve
from loco_env.params import DriveParams, ModelParams
from loco_env.physics.loco import PAD_POSITION
from loco_env.scenarios import THESIS_CASES, THESIS_SUITE

GOLDEN_DIR = Path(__file__).resolve().parents[2] / "tests" / "golden"
# Replay tolerance (issue 26; measured margins in docs/testing.md): a replay passes when every float
# array lies within REPLAY_TOLERANCE of the stored one, relative to the signal's peak |value|
# (``compare``); strings, flags and shapes must match exactly.  Another CPU or libm changes the
# last bits of the float64 state, and they grow over an episode (measured: ≤ 1.6e-11 between the
# recording machine and a second one, ≤ 2.1e-11 with a 1-ULP nudge after every step); the float32
# observation can then round the other way, one float32 ULP, ≤ 2**-23 ≈ 1.2e-7 of its peak (seen:
# 1.35e-9).  The bound sits 8× above that flip and ≥ 2e4× below the smallest deviation a mutation
# of ``loco_env.tools.mutations`` causes (drive_lag, 0.021).
REPLAY_TOLERANCE = 1e-6
DRIVE_LAG = 0.02  # s: the "lagged drive" setting (DriveParams.torque_time_constant; default 0 = ideal)


@dataclass(frozen=True)
class Case:
    """One recorded episode: ``copies`` = 0 for the single env, else the vector env's size."""

    name: str
    scenario: str
    seed: int
    steps: int
    sensors: bool = True
    drive_lag: bool = False
    copies: int = 0
    max_episode_steps: int = 2000
    env_kwargs: dict = field(default_factory=dict)
    options: dict | None = None
    env_id: str = FIRST
    """The registered version (``loco_env.versions``) the episode runs on."""

    def make(self):
        kw = {"scenario": self.scenario, "sensors": self.sensors, "max_episode_steps": self.max_episode_steps,
              **self.env_kwargs}
        if self.drive_lag:
            kw["params"] = ModelParams(drive=DriveParams(torque_time_constant=DRIVE_LAG))
        if self.copies:
            return gym.make_vec(self.env_id, num_envs=self.copies, **kw)
        return gym.make(self.env_id, **kw)


THESIS = THESIS_SUITE
# Lengths keep the files small (≈ 0.7 kB per copy and step) while each thesis case meets its
# first friction change: the speed-triggered cases (all axles at once when the body reaches the
# switch speed) start 0.1 km/h below it, the spatial wear cases at the thesis' speed; the
# default 10 ms period for thesis_low_speed, 50 ms for the others.
COARSE = {"control_period": 0.05}
SPEED_MARGIN_KMH = 0.1


def _thesis_options(name: str) -> dict:
    _, _, switches, trigger = THESIS_CASES[name]
    return {"initial_speed": (switches[0][0] - SPEED_MARGIN_KMH) / 3.6} if trigger == "speed" else {}


CASES: tuple[Case, ...] = (
    Case("single_thesis_low_speed", "thesis_low_speed", 1, 300, options=_thesis_options("thesis_low_speed")),
    *(Case(f"single_{s}", s, 1, 145, env_kwargs=COARSE, options=_thesis_options(s)) for s in THESIS[1:]),
    *(Case(f"single_random_{k}", "random", 1000 + k, 80) for k in range(3)),
    Case("single_random_exact", "random", 1003, 100, sensors=False),
    Case("single_thesis_low_speed_exact_lagged_drive", "thesis_low_speed", 3, 100, sensors=False, drive_lag=True,
         env_kwargs=COARSE),  # from 10 km/h: meets the wet change within its 5 s
    # the top-speed fade of the notch envelope (no thesis or random case reaches it)
    Case("single_top_speed_fade", "random", 5, 60, options={"initial_speed": 126.5 / 3.6, "notch": 7}),
    Case("single_random_privileged_latency", "random", 1004, 80,
         env_kwargs={"privileged": True, "sensors": {"latency_steps": 2}}),
    Case("vector3_random", "random", 2000, 45, copies=3, max_episode_steps=20),
    Case("vector9_random_exact_lagged_drive", "random", 3000, 15, sensors=False, drive_lag=True, copies=9,
         max_episode_steps=6),
    # LocoTraction-v1 (recorded 2026-12-18 when it was published): its plant from now on
    Case("v1_single_thesis_low_speed", "thesis_low_speed", 1, 145, env_kwargs=COARSE,
         options=_thesis_options("thesis_low_speed"), env_id="LocoTraction-v1"),
    Case("v1_vector3_random", "random", 2000, 45, copies=3, max_episode_steps=20, env_id="LocoTraction-v1"),
    # LocoTraction-v2 (recorded 2026-12-18 when it was published): the second-order split step
    Case("v2_single_thesis_low_speed", "thesis_low_speed", 1, 145, env_kwargs=COARSE,
         options=_thesis_options("thesis_low_speed"), env_id="LocoTraction-v2"),
    Case("v2_vector3_random", "random", 2000, 45, copies=3, max_episode_steps=20, env_id="LocoTraction-v2"),
    # LocoTraction-v3 (recorded 2026-12-18 when it was published): the balanced second-order split
    Case("v3_single_thesis_low_speed", "thesis_low_speed", 1, 145, env_kwargs=COARSE,
         options=_thesis_options("thesis_low_speed"), env_id="LocoTraction-v3"),
    Case("v3_vector3_random", "random", 2000, 45, copies=3, max_episode_steps=20, env_id="LocoTraction-v3"),
    # LocoTraction-v4 (recorded 2026-12-22 when it was published): located friction events by speed
    # (thesis_low_speed) and by position (the random maps' patches)
    Case("v4_single_thesis_low_speed", "thesis_low_speed", 1, 145, env_kwargs=COARSE,
         options=_thesis_options("thesis_low_speed"), env_id="LocoTraction-v4"),
    Case("v4_vector3_random", "random", 2000, 45, copies=3, max_episode_steps=20, env_id="LocoTraction-v4"),
)


def actions_for(case: Case) -> np.ndarray:
    """Fixed action sequence (steps, copies or 1, 6): slow per-axle waves (torque cuts and
    restores that move the creep across the adhesion peak) plus seeded noise."""
    rng = np.random.default_rng(case.seed + 7)
    n = max(case.copies, 1)
    t = np.arange(case.steps)[:, None, None] * resolve(case.env_id, **case.env_kwargs).control_period
    phase = rng.uniform(0, 2 * np.pi, (1, n, 6))
    a = -0.25 + 0.6 * np.sin(2 * np.pi * t / 1.7 + phase) + 0.25 * rng.standard_normal((case.steps, n, 6))
    return np.clip(a, -1.0, 1.0).astype(np.float32)


def _row(info: dict, obs, reward) -> dict[str, np.ndarray]:
    row = {"obs": np.asarray(obs), "reward": np.asarray(reward, dtype=np.float64)}
    for k, v in info.items():
        if k.startswith("_") or k.startswith("final"):
            continue
        row["info." + k] = np.asarray(v).astype(str) if k in ("condition", "scenario") else np.asarray(v)
    return row


PERTURBATIONS = ("initial", "every_step")  # stand-ins for another platform's last-bit differences


def perturb_state_one_ulp(env, direction: np.ndarray | float = np.inf) -> None:
    """Move every non-zero entry of the physics state one ULP towards ``direction`` (±inf, per
    entry): a stand-in for the last-bit differences another CPU or libm makes (issue 26)."""
    x = env.unwrapped.physics.X
    x[...] = np.where(x != 0.0, np.nextafter(x, direction), x)


def record(case: Case, perturb: str | None = None) -> dict[str, np.ndarray]:
    """Run the case and return its arrays, each stacked over steps (reset first: step 0).
    ``perturb="initial"`` nudges the state by one ULP after the reset, ``"every_step"`` after the
    reset and after every step in seeded random directions (``perturb_state_one_ulp``)."""
    if perturb not in (None, *PERTURBATIONS):
        raise ValueError(f"perturb={perturb!r}; valid: None, {list(PERTURBATIONS)}")
    env = case.make()
    acts = actions_for(case)
    obs, info = env.reset(seed=case.seed, options=case.options)
    nudge = np.random.default_rng(case.seed + 11)
    if perturb:
        perturb_state_one_ulp(env)
    zero = np.zeros(case.copies) if case.copies else 0.0
    rows = [_row(info, obs, zero)]
    maps = env.unwrapped.friction_maps if case.copies else [env.unwrapped.friction]
    flags = []
    for a in acts:
        obs, r, term, trunc, info = env.step(a if case.copies else a[0])
        if perturb == "every_step":
            perturb_state_one_ulp(env, np.where(nudge.random(env.unwrapped.physics.X.shape) < 0.5, -np.inf, np.inf))
        rows.append(_row(info, obs, r))
        flags.append(np.stack([np.asarray(term), np.asarray(trunc)]))
    env.close()
    out = {k: np.stack([row[k] for row in rows]) for k in rows[0]}
    out["terminated_truncated"] = np.stack(flags)
    for i, fmap in enumerate(maps):  # the friction maps drawn at the first reset
        pos, table = fmap.packed(loco_env.WearParams())
        out[f"friction{i}.positions"], out[f"friction{i}.table"] = pos, table
        out[f"friction{i}.names"] = np.array(fmap.names())
        out[f"friction{i}.trigger"] = np.array(fmap.trigger)
    return out


def _git_commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              cwd=GOLDEN_DIR.parent, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def write(directory: Path = GOLDEN_DIR, names: list[str] | None = None) -> list[Path]:
    """Record ``names`` (default every case) into ``directory``."""
    directory.mkdir(parents=True, exist_ok=True)
    unknown = set(names or ()) - {c.name for c in CASES}
    if unknown:
        raise ValueError(f"unknown golden case(s) {sorted(unknown)}; valid: {[c.name for c in CASES]}")
    paths = []
    for case in CASES:
        if names and case.name not in names:
            continue
        data = record(case)
        meta = {"case": case.__dict__, "commit": _git_commit(), "command": "python -m loco_env.tools.golden",
                "env_version": case.env_id, "numpy": np.__version__}
        path = directory / f"{case.name}.npz"
        np.savez_compressed(path, __meta__=np.array(json.dumps(meta)), **data)
        paths.append(path)
    return paths


def split_columns(data: dict[str, np.ndarray], key: str, columns: dict[str, int]) -> dict[str, np.ndarray]:
    """``data`` with the named last-axis columns of ``key`` moved to keys ``key.name``."""
    out = dict(data)
    if key in out:
        arr = out.pop(key)
        rest = [c for c in range(arr.shape[-1]) if c not in columns.values()]
        out[key] = arr[..., rest]
        out.update({f"{key}.{name}": arr[..., c] for name, c in columns.items()})
    return out


def compare(stored: dict[str, np.ndarray], fresh: dict[str, np.ndarray]) -> dict[str, float]:
    """Largest deviation per key of the recording ``stored`` relative to the key's peak |value|
    (0 = bit-identical; inf = shape, missing key or string mismatch).  Keys that only ``fresh``
    has (info entries added after the recording, e.g. the reward terms ``wear_base`` and
    ``wear_excess``) are not compared: adding an entry never changes a recorded one, and the
    recording pins what it holds.  Pad markers (|value| ≥ ``PAD_POSITION``: the friction map's
    "from −∞" start, packed as −1e30) must match exactly and stay out of the peak, which they
    would otherwise swamp (a patch moved by 14 m read as 1e-29)."""
    dev = {}
    for k in sorted(stored):
        if k == "__meta__":
            continue
        if k not in fresh or stored[k].shape != fresh[k].shape:
            dev[k] = float("inf")
            continue
        a, b = stored[k], fresh[k]
        if a.dtype.kind in "USb":
            dev[k] = 0.0 if np.array_equal(a, b) else float("inf")
            continue
        a, b = a.astype(np.float64), b.astype(np.float64)
        if np.array_equal(a, b):
            dev[k] = 0.0
            continue
        pad_a, pad_b = np.abs(a) >= PAD_POSITION, np.abs(b) >= PAD_POSITION
        if not (np.array_equal(pad_a, pad_b) and np.array_equal(a[pad_a], b[pad_b])):
            dev[k] = float("inf")
            continue
        a, b = a[~pad_a], b[~pad_b]
        peak = max(float(np.max(np.abs(a), initial=0.0)), float(np.max(np.abs(b), initial=0.0)))
        dev[k] = float(np.max(np.abs(a - b), initial=0.0)) / (peak if peak > 0 else 1.0)
    return dev


def load(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _compare_split(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> dict[str, float]:
    """``compare`` with the scalar speed observation as its own key ``obs.speed``, so that the
    per-axle columns are measured against their own peak."""
    cols = {"speed": int(a["obs"].shape[-1]) - 3}
    return compare(split_columns(a, "obs", cols), split_columns(b, "obs", cols))


def deviations(case: Case, directory: Path = GOLDEN_DIR, perturb: str | None = None) -> dict[str, float]:
    """Deviation of a fresh replay (optionally perturbed) from the stored case."""
    return _compare_split(load(directory / f"{case.name}.npz"), record(case, perturb))


def sensitivity(case: Case, perturb: str = "every_step") -> dict[str, float]:
    """Deviation of a perturbed replay from an unperturbed one on this machine: how far 1-ULP
    differences grow over the case, whatever machine the goldens were recorded on."""
    return _compare_split(record(case), record(case, perturb))


def beyond_tolerance(dev: dict[str, float], tolerance: float = REPLAY_TOLERANCE) -> dict[str, float]:
    """The keys of a ``compare`` result whose deviation exceeds ``tolerance`` (inf: exact mismatch)."""
    return {k: d for k, d in dev.items() if d > tolerance}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="replay the stored cases and report deviations")
    ap.add_argument("--perturb", choices=PERTURBATIONS, default=None,
                    help="with --check: nudge the state by one ULP after the reset (initial) or after every step")
    ap.add_argument("--sensitivity", action="store_true",
                    help="with --check --perturb: compare with an unperturbed replay instead of the stored case")
    ap.add_argument("--json", type=Path, default=None, help="with --check: write {case: {key: deviation}} here")
    ap.add_argument("--dir", type=Path, default=GOLDEN_DIR)
    ap.add_argument("--cases", nargs="*", default=None, help="record only these cases (a new version's; the published "
                                                             "versions' files are never rewritten to let a change through)")
    args = ap.parse_args(argv)
    if not args.check:
        paths = write(args.dir, args.cases)
        total = sum(p.stat().st_size for p in paths)
        print(f"wrote {len(paths)} cases to {args.dir} ({total / 1024:.0f} kB)")
        return 0
    failed, table = [], {}
    for case in CASES:
        dev = table[case.name] = (sensitivity(case, args.perturb) if args.sensitivity and args.perturb
                                  else deviations(case, args.dir, args.perturb))
        k = max(dev, key=dev.get)
        bad = beyond_tolerance(dev)
        failed += [case.name] if bad else []
        print(f"{case.name:45s} max relative deviation {dev[k]:.3g} ({k}){'  FAIL' if bad else ''}", flush=True)
    if args.json is not None:
        args.json.write_text(json.dumps(table, indent=1) + "\n")
    print(f"{len(CASES) - len(failed)} of {len(CASES)} cases within the replay tolerance {REPLAY_TOLERANCE:g}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
