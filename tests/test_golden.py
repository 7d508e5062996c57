"""Golden trajectories: replay the recorded episodes of tests/golden/ at a stated tolerance.

Regenerate with ``python -m loco_env.tools.golden`` only on purpose, and record why in the
env's Version History (loco_env/env.py).  A replay passes when every float array lies within
``golden.REPLAY_TOLERANCE`` of the stored one, relative to the array's peak |value|, and every
string, flag and shape matches exactly (issue 26).  The bound and its margins (docs/testing.md):

- ``REPLAY_TOLERANCE`` = 1e-6 for every float array and case (no case needs its own bound:
  the slip-unstable random cases grow 1-ULP differences no more than the others, see below).
- Platform differences, measured: the recording machine against a second x86-64 machine
  (``python -m loco_env.tools.golden --check``): ≤ 1.6e-11 on the float64 signals, 8.4e-11 on
  the float32 observation; a 1-ULP nudge of the state after every step
  (``--perturb every_step --sensitivity``): ≤ 2.1e-11 float64, 1.35e-9 float32 — one float32
  ULP of a creep-rate entry that rounded the other way.  Such a flip is bounded by 2**-23 ≈
  1.2e-7 of the peak: the tolerance is 8× above it and ≥ 1e4× above the float64 figures.
- Mutations (``python -m loco_env.tools.mutations --golden``): the smallest deviation of a
  mutation the goldens catch is 0.021 (drive_lag, Euler torque lag), 2e4× the tolerance; the
  one mutation that leaves every golden unchanged (random_patch: the golden random cases draw
  no patch longer than 250 m) is caught by tests/test_task_checks.py.

Bit-for-bit checks live where they hold on every machine (one process, one libm): the same case
twice here; single env ≡ vector-env copy, serial ≡ parallel kernel and NEXT_STEP ≡ SAME_STEP in
tests/test_invariants.py; a pickled env in tests/test_env.py.
"""
import json

import numpy as np
import pytest

from loco_env.tools import golden



def test_every_case_is_stored_and_small():
    files = sorted(p.name for p in golden.GOLDEN_DIR.glob("*.npz"))
    assert files == sorted(f"{c.name}.npz" for c in golden.CASES)
    # ≈ 1.3 MB for v0 and ≈ 0.2 MB for each later version (its two pinned cases)
    from loco_env.versions import VERSIONS
    assert sum(p.stat().st_size for p in golden.GOLDEN_DIR.glob("*.npz")) < 1.3e6 + 0.2e6 * (len(VERSIONS) - 1)
    # the set covers every thesis scenario, random ones, both env kinds, sensors on/off, both drive settings
    cases = golden.CASES
    assert set(golden.THESIS) <= {c.scenario for c in cases}
    assert sum(c.scenario == "random" and not c.copies for c in cases) >= 3
    assert {bool(c.copies) for c in cases} == {True, False}
    assert {c.sensors for c in cases} == {True, False}
    assert {c.drive_lag for c in cases} == {True, False}
    from loco_env.versions import VERSIONS
    assert {c.env_id for c in cases} == set(VERSIONS)  # every published version is pinned
    for c in cases:  # each thesis case reaches its first friction change within its recorded steps
        if c.scenario in golden.THESIS:
            assert set(golden.load(golden.GOLDEN_DIR / f"{c.name}.npz")["info.condition"].ravel()) - {"dry"}, c.name


@pytest.mark.parametrize("case", golden.CASES, ids=lambda c: c.name)
def test_replay_matches_golden(case):
    stored = golden.load(golden.GOLDEN_DIR / f"{case.name}.npz")
    assert json.loads(str(stored["__meta__"]))["case"]["name"] == case.name
    bad = golden.beyond_tolerance(golden.deviations(case))
    assert not bad, f"{case.name}: deviations beyond {golden.REPLAY_TOLERANCE:g} (relative to each peak): {bad}"


def test_same_case_twice_in_one_process_is_bit_identical():
    case = next(c for c in golden.CASES if c.copies)  # the vector env: autoresets and several copies
    first, second = golden.record(case), golden.record(case)
    assert set(golden.compare(first, second).values()) == {0.0}


def test_one_ulp_nudge_stays_within_the_tolerance_and_is_seen():
    """The stand-in for another platform: a 1-ULP nudge of the state after every step moves the
    replay (the comparison sees it) but stays inside the tolerance: the float64 signals far inside,
    the float32 observation within a float32 rounding flip."""
    case = next(c for c in golden.CASES if c.name == "single_random_0")
    dev = golden.sensitivity(case, "every_step")
    float64 = {k: d for k, d in dev.items() if not k.startswith("obs")}
    assert 0.0 < max(float64.values()) < golden.REPLAY_TOLERANCE / 1000, float64
    assert max(dev.values()) < golden.REPLAY_TOLERANCE, dev


# The measured figures the tolerance is chosen against (docs/testing.md; rerun the commands there
# when the goldens or the mutations change): the smallest golden deviation of a mutation
# (``mutations --golden``), the largest cross-machine deviation (``golden --check`` on a second
# machine) and one float32 rounding flip at the peak.
SMALLEST_MUTATION_DEVIATION = 0.0206
LARGEST_PLATFORM_DEVIATION = 8.4e-11
FLOAT32_FLIP = 2.0 ** -23


def test_tolerance_keeps_its_stated_margins():
    """≥ 100× below the smallest mutation's effect, ≥ 100× above the platform figures, above a
    float32 flip: widening or tightening the bound past its reasons fails here."""
    tol = golden.REPLAY_TOLERANCE
    assert tol <= SMALLEST_MUTATION_DEVIATION / 100
    assert tol >= 100 * LARGEST_PLATFORM_DEVIATION and tol > FLOAT32_FLIP


def test_a_deviation_beyond_the_tolerance_fails_the_replay():
    """One wheelset's force at one step moved by twice the tolerance (relative to the signal's
    peak) is reported on that key alone; half the tolerance is not."""
    case = golden.CASES[0]
    stored = golden.load(golden.GOLDEN_DIR / f"{case.name}.npz")
    f = stored["info.tractive_force"]
    for factor, caught in ((2.0, True), (0.5, False)):
        moved = f.copy()
        moved[150, 2] += factor * golden.REPLAY_TOLERANCE * np.abs(f).max()
        bad = golden.beyond_tolerance(golden.compare(stored, {**stored, "info.tractive_force": moved}))
        assert set(bad) == ({"info.tractive_force"} if caught else set()), (factor, bad)


def test_compare_detects_a_one_ulp_change():
    case = golden.CASES[0]
    stored = golden.load(golden.GOLDEN_DIR / f"{case.name}.npz")
    changed = dict(stored)
    f = stored["info.tractive_force"].copy()
    f[150, 2] = np.nextafter(f[150, 2], np.inf)
    changed["info.tractive_force"] = f
    dev = golden.compare(stored, changed)
    assert 0 < dev["info.tractive_force"] < 1e-15 and dev["obs"] == 0.0
    changed["info.condition"] = np.where(stored["info.condition"] == "dry", "wet", stored["info.condition"])
    assert golden.compare(stored, changed)["info.condition"] == np.inf


def test_compare_sees_a_moved_patch_beside_the_pad_marker():
    """A friction map's positions start with the packed −∞ (−1e30): a patch moved by 1 m must
    not vanish against that peak, and a changed marker is an exact mismatch."""
    pos = np.array([-1e30, 50.0, 150.0])
    moved = np.array([-1e30, 50.0, 151.0])
    assert golden.compare({"p": pos}, {"p": moved})["p"] == 1.0 / 151.0
    assert golden.compare({"p": pos}, {"p": np.array([-1e29, 50.0, 150.0])})["p"] == np.inf
