"""Golden trajectories: replay the recorded episodes of tests/golden/ and require equality.

Regenerate with ``python -m loco_env.tools.golden`` only on purpose, and record why in the
env's Version History (loco_env/env.py).  Each stored array must match to the bound of
ALL_KEYS (or of its entry in TOLERANCE), relative to the array's peak |value|; each bound
says why the computation is no longer bit-identical to the recording.
"""
import json

import numpy as np
import pytest

from loco_env.tools import golden

# Every key: max deviation relative to the key's peak |value|, and why it is not zero (0: unchanged).
ALL_KEYS = (0.0, "the computation is unchanged since the recording")
# key -> (tolerance, reason) where a key needs more than ALL_KEYS.
TOLERANCE: dict[str, tuple[float, str]] = {}


def test_every_case_is_stored_and_small():
    files = sorted(p.name for p in golden.GOLDEN_DIR.glob("*.npz"))
    assert files == sorted(f"{c.name}.npz" for c in golden.CASES)
    assert sum(p.stat().st_size for p in golden.GOLDEN_DIR.glob("*.npz")) < 1.5e6
    # the set covers every thesis scenario, random ones, both env kinds, sensors on/off, both drive settings
    cases = golden.CASES
    assert set(golden.THESIS) <= {c.scenario for c in cases}
    assert sum(c.scenario == "random" and not c.copies for c in cases) >= 3
    assert {bool(c.copies) for c in cases} == {True, False}
    assert {c.sensors for c in cases} == {True, False}
    assert {c.drive_lag for c in cases} == {True, False}
    for c in cases:  # each thesis case reaches its first friction change within its recorded steps
        if c.scenario in golden.THESIS:
            assert set(golden.load(golden.GOLDEN_DIR / f"{c.name}.npz")["info.condition"].ravel()) - {"dry"}, c.name


@pytest.mark.parametrize("case", golden.CASES, ids=lambda c: c.name)
def test_replay_matches_golden(case):
    stored = golden.load(golden.GOLDEN_DIR / f"{case.name}.npz")
    assert json.loads(str(stored["__meta__"]))["case"]["name"] == case.name
    cols = {"speed": int(stored["obs"].shape[-1]) - 3}  # the scalar 'speed' entry (see TOLERANCE)
    dev = golden.compare(golden.split_columns(stored, "obs", cols), golden.split_columns(golden.record(case), "obs", cols))
    bad = {k: d for k, d in dev.items() if d > TOLERANCE.get(k, ALL_KEYS)[0]}
    assert not bad, f"{case.name}: deviations beyond tolerance (relative): {bad}"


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
