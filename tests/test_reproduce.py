"""The published small benchmark reproduces (issue 43, item 3; agents/reproduce.py): exactly on the
machine that recorded it, within the documented tolerance elsewhere."""
from __future__ import annotations

import math

import pytest

from agents import reproduce


def test_tolerance_is_the_floor_with_a_margin():
    assert reproduce.tolerance(0.5, 0.001) == pytest.approx(reproduce.SPREAD_FACTOR * 0.001)
    assert reproduce.tolerance(0.5, 0.0) == pytest.approx(reproduce.RELATIVE_FLOOR * 0.5)
    assert reproduce.tolerance(0.0, 0.0) == reproduce.ABSOLUTE_FLOOR
    assert math.isinf(reproduce.tolerance(0.5, math.inf))


def test_fingerprint_names_what_decides_the_last_bits():
    fp = reproduce.fingerprint()
    assert {"machine", "cpu", "libc", "numpy", "numba", "llvmlite", "python"} <= set(fp)


@pytest.mark.skipif(not (reproduce.SMALL_DIR / "noise.csv").is_file(), reason="no published small benchmark")
def test_published_small_benchmark_reproduces_here(tmp_path):
    same, bad = reproduce.compare(rerun=tmp_path)
    assert not bad, ("exact on the recording machine" if same else "within the tolerance") + ":\n" + "\n".join(bad[:20])
