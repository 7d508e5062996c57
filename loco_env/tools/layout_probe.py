"""Would a structure-of-arrays batch or float32 pay?  A probe of the kernel's dominant work.

    python -m loco_env.tools.layout_probe

The kernel's cost per substep is dominated by Polach creep-force evaluations inside the
per-bogie Newton (docs/model.md §6).  This probe times one Polach evaluation (force and both
derivatives, eq. 3.6–3.10) for B × 6 contacts laid out as today (copy by copy, each copy's
numbers interleaved in its own row: array of structures) and as structure-of-arrays (one
contiguous array per quantity across copies, the layout LLVM can vectorise), in float64 and
float32, and reports ns per evaluation and the float32 force error.  Issue 11 asked for this
measurement before any rewrite of the kernel's batch layout.
"""
from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit

from ..params import CONDITIONS
from ..physics.contact import polach_force

STIFF = 4.0e7  # N: π G a b c11 / 4 of the default patch, rounded (the probe only needs a realistic value)


@njit(cache=True)
def _aos(rows, out, reps):
    """rows (B·6, 8): s, w, Q, k_A, k_S, μ0, A, B per contact (today's per-copy layout)."""
    for _ in range(reps):
        for c in range(rows.shape[0]):
            f, d1, d2 = polach_force(rows[c, 0], rows[c, 1], rows[c, 2], rows[c, 3], rows[c, 4], rows[c, 5],
                                     rows[c, 6], rows[c, 7], STIFF)
            out[c] = f + d1 + d2


@njit(cache=True, fastmath=True)
def _soa(s, w, q, ka, ks, mu0, a, b, out, reps):
    """One contiguous array per quantity: the inner loop over contacts can be vectorised."""
    for _ in range(reps):
        for c in range(s.size):
            e = np.exp(-b[c] * w[c])
            mu = mu0[c] * ((1.0 - a[c]) * e + a[c])
            eps = STIFF * abs(s[c]) / (q[c] * mu)
            kae = ka[c] * eps
            kse = ks[c] * eps
            g = kae / (1.0 + kae * kae) + np.arctan(kse)
            dg = ka[c] * (1.0 - kae * kae) / (1.0 + kae * kae) ** 2 + ks[c] / (1.0 + kse * kse)
            cc = 2.0 * q[c] / np.pi
            out[c] = cc * mu * g + cc * dg * STIFF / q[c] + cc * (g - eps * dg) * (-mu0[c] * (1.0 - a[c]) * b[c] * e)


def _inputs(n: int, dtype) -> list[np.ndarray]:
    rng = np.random.default_rng(0)
    c = CONDITIONS["wet"]
    cols = [rng.uniform(0.001, 0.2, n), rng.uniform(0.001, 1.0, n), rng.uniform(8e4, 1.3e5, n),
            np.full(n, c.k_A), np.full(n, c.k_S), np.full(n, c.mu0), np.full(n, c.A), np.full(n, c.B)]
    return [np.ascontiguousarray(x, dtype=dtype) for x in cols]


def _time(f, args, reps) -> float:
    f(*args, 1)
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        f(*args, reps)
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--copies", type=int, default=256)
    ap.add_argument("--reps", type=int, default=200)
    args = ap.parse_args(argv)
    n = args.copies * 6
    lines = [f"Polach evaluations (force + derivatives), {args.copies} copies × 6 axles, best of 5:", "",
             "| layout | dtype | ns per evaluation | force error vs float64 AoS |", "|---|---|---|---|"]
    cols64 = _inputs(n, np.float64)
    ref = np.empty(n)
    t = _time(_aos, (np.stack(cols64, axis=1).copy(), ref), args.reps)
    lines.append(f"| array of structures (today) | float64 | {t / (n * args.reps) * 1e9:.1f} | – |")
    for dtype in (np.float64, np.float32):
        cols = _inputs(n, dtype)
        out = np.empty(n, dtype)
        t = _time(_soa, (*cols, out), args.reps)
        err = float(np.max(np.abs(out.astype(np.float64) - ref) / np.abs(ref)))
        lines.append(f"| structure of arrays, fastmath | {np.dtype(dtype).name} | {t / (n * args.reps) * 1e9:.1f} | "
                     f"{err:.1e} |")
    text = "\n".join(lines)
    print(text)
    return text


if __name__ == "__main__":
    main()
