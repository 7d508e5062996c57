"""Does the published benchmark reproduce here? A small suite v2 benchmark, published with its noise
floor, rerun and compared figure by figure (issue 43, item 3).

    python -m agents.reproduce            # rerun the small benchmark, compare with docs/benchmark_v2/small/
    python -m agents.reproduce --write    # regenerate the published small benchmark (and its floor, K draws)

The small benchmark (``SMALL_ARGS``: two families, two episodes each, three baselines) is published in
``docs/benchmark_v2/small/`` with ``noise.csv`` (every figure of its tables at full precision and its
spread over ``NOISE_DRAWS`` reruns with the state perturbed in its last bits, ``agents/noise.py``) and
``machine.json`` (the fingerprint of the machine that recorded it).  ``check`` reruns it and compares
every figure: on the recording machine (same fingerprint) they must be **equal**; on any other machine
each figure must lie within ``tolerance(value, spread)`` = max(``SPREAD_FACTOR`` × spread,
``RELATIVE_FLOOR`` × |value|, ``ABSOLUTE_FLOOR``) of the published one — the measured floor with a
margin, since K draws estimate the spread from below (docs/noise.md says what to expect).
"""
from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import tempfile
from pathlib import Path

SMALL_DIR = Path(__file__).resolve().parent.parent / "docs" / "benchmark_v2" / "small"
SMALL_ARGS = ("--suite", "v2", "--family", "thesis", "part_throttle", "--episodes", "2", "--agents", "--baselines",
              "pi_creep_thesis", "wear_pi_retuned", "oracle", "--no-plots", "--no-progress", "--bootstrap-reps", "200")
NOISE_DRAWS = 5
SPREAD_FACTOR = 3.0     # another machine: within 3 × the measured spread ...
RELATIVE_FLOOR = 1e-6   # ... or a relative 1e-6 of the value ...
ABSOLUTE_FLOOR = 1e-9   # ... or 1e-9 absolute, whichever is largest


def fingerprint() -> dict[str, str]:
    """What decides the last bits of the arithmetic: CPU model, libc, Python, NumPy, numba, llvmlite."""
    import llvmlite
    import numba
    import numpy
    cpu = platform.processor() or ""
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                   if line.startswith("model name")) or cpu
    except (OSError, StopIteration):
        pass
    return {"machine": platform.machine(), "cpu": cpu, "libc": " ".join(platform.libc_ver()),
            "python": platform.python_version(), "numpy": numpy.__version__, "numba": numba.__version__,
            "llvmlite": llvmlite.__version__}


def tolerance(value: float, spread: float) -> float:
    """How far a figure may differ on another machine (module docstring); inf for an unstable entry."""
    if math.isinf(spread):
        return math.inf
    s = 0.0 if math.isnan(spread) else spread
    return max(SPREAD_FACTOR * s, RELATIVE_FLOOR * abs(value), ABSOLUTE_FLOOR)


def read_figures(path: Path) -> dict[tuple[str, str, str], float]:
    """A run's ``figures.csv`` (``agents.benchmark_v2.report``) by (table, row, column)."""
    import csv
    with open(path, newline="") as fh:
        return {(r["table"], r["row"], r["column"]): float(r["value"]) for r in csv.DictReader(fh)}


def write(out: Path = SMALL_DIR) -> None:
    """Run the small benchmark with its noise floor into ``out`` and record the machine."""
    import os

    from . import benchmark
    out.mkdir(parents=True, exist_ok=True)
    shown = os.path.relpath(out, SMALL_DIR.parent.parent.parent)  # the command in the header: no machine path
    cwd = os.getcwd()
    os.chdir(SMALL_DIR.parent.parent.parent)
    try:
        benchmark.main([*SMALL_ARGS, "--noise-draws", str(NOISE_DRAWS), "--output", shown])
    finally:
        os.chdir(cwd)
    (out / "timing.json").unlink(missing_ok=True)  # timings differ with every run: not published
    (out / "machine.json").write_text(json.dumps(fingerprint(), indent=1) + "\n")


def compare(published: Path = SMALL_DIR, rerun: Path | None = None) -> tuple[bool, list[str]]:
    """(same machine, mismatches): rerun the small benchmark (into ``rerun``, default a temporary
    folder) and compare every figure with ``published``'s ``noise.csv`` — exactly on the recording
    machine, within ``tolerance`` elsewhere."""
    from . import benchmark
    from .noise import NoiseFloor
    floor = NoiseFloor.load(published / "noise.csv")
    same = json.loads((published / "machine.json").read_text()) == fingerprint()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(rerun or tmp)
        benchmark.main([*SMALL_ARGS, "--output", str(out)])
        fresh = read_figures(out / "figures.csv")
    bad = []
    for key, v in floor.values.items():
        w = fresh.get(key)
        if w is None:
            bad.append(f"{'/'.join(key)}: missing in the rerun")
            continue
        both_nan = math.isnan(v) and math.isnan(w)
        ok = both_nan or (v == w if same else abs(w - v) <= tolerance(v, floor.spreads[key]))
        if not ok:
            bad.append(f"{'/'.join(key)}: published {v!r}, here {w!r} (spread {floor.spreads[key]:.3g})")
    return same, bad


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--write", action="store_true", help="regenerate docs/benchmark_v2/small/")
    args = ap.parse_args(argv)
    if args.write:
        write()
        print(f"wrote {SMALL_DIR}")
        return 0
    same, bad = compare()
    print(f"{'recording machine: exact' if same else 'another machine: within the tolerance'}; "
          f"{len(bad)} mismatches")
    for line in bad[:40]:
        print("  " + line)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
