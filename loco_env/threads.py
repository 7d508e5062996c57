"""How many numba threads the batched kernels use: chosen by measuring, not assumed (issue 39, item 5).

The batched step (``task_kernel.task_step_parallel``, ``physics.step.advance_parallel``) splits its
copies evenly over numba's threads (OpenMP layer).  On an idle machine two threads nearly halve a large
batch's step; on a busy one — another process on a core, a torch pool, a second env — the thread
that shares its core with it finishes its half late and the whole step waits for it: measured on 2
cores with one busy loop, the benchmark's per-policy step time rose 2.4× with both threads, where
one thread costs at most the 2× of losing the second core.  The result is bit-identical with any
number of threads (every copy is computed alone), so the choice is free to follow the machine.

``ThreadChooser.run(fn, *args)`` calls a parallel kernel with the thread count that was fastest the
last time it looked: every ``PROBE_EVERY`` calls it times ``PROBE_CALLS`` calls with one thread and
as many with ``max_threads()``, and keeps the faster by the mean — a stalled call counts (while the loser is more than
``CLEAR_LOSS`` times slower, the interval doubles, up to ``MAX_BACKOFF`` times: a probe of the slow
count costs its slowness).  ``set_max_threads(k)`` caps the
count for the whole process (1: serial everywhere); ``set_adaptive(False)`` keeps ``max_threads()``
fixed (``tools/perf.py`` measures fixed counts).  ``NUMBA_NUM_THREADS`` caps it as numba's own
setting does.
"""
from __future__ import annotations

import os
import time

# numba's OpenMP workers spin after each parallel step by default (OMP_WAIT_POLICY unset: GNU OpenMP's
# active wait), taking the cores from whatever runs next in the process — a torch policy's
# inference above all: measured on 2 busy cores, the distilled student's step 9.9 ms with both
# threads spinning, 2.6 ms passive, 1.9 ms on one thread.  Passive unless the user chose; it must be set
# before numba starts its thread pool (the first parallel call), so here, at import.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import numba  # noqa: E402

PROBE_EVERY = 400   # calls between two probes ...
MAX_BACKOFF = 8     # ... up to this many times more while the loser stays clearly slower
CLEAR_LOSS = 1.5    # a loser this much slower (mean) doubles the interval; a closer call or a change resets it
PROBE_CALLS = 8     # calls timed per candidate thread count in a probe

_max_threads: int | None = None   # None: numba's launch count (NUMBA_NUM_THREADS)
_adaptive = True
_current: int | None = None       # what this module last set (avoids numba's ≈ 3 µs setter per call)


def max_threads() -> int:
    """The most threads a kernel may use: ``set_max_threads``' cap, else numba's launch count."""
    return _max_threads or numba.config.NUMBA_NUM_THREADS


def set_max_threads(n: int | None) -> None:
    """Cap the kernels' threads at ``n`` (None: numba's launch count); ``ValueError`` names a bad value."""
    global _max_threads
    if n is not None and not (isinstance(n, int) and 1 <= n <= numba.config.NUMBA_NUM_THREADS):
        raise ValueError(f"max threads must be an integer in [1, {numba.config.NUMBA_NUM_THREADS}] "
                         f"(NUMBA_NUM_THREADS) or None, got {n!r}")
    _max_threads = n


def set_adaptive(on: bool) -> None:
    """Whether ``ThreadChooser`` measures (True, default) or always uses ``max_threads()``."""
    global _adaptive
    _adaptive = bool(on)


def _use(n: int) -> None:
    global _current
    if n != _current:
        numba.set_num_threads(n)
        _current = n


class ThreadChooser:
    """Per batched kernel call site: runs ``fn`` with the thread count measured fastest (module docstring)."""

    def __init__(self) -> None:
        self.calls = 0
        self.choice: int | None = None
        self.interval = PROBE_EVERY
        self._times: dict[int, list[float]] = {}

    def candidates(self) -> tuple[int, ...]:
        top = max_threads()
        return (1, top) if top > 1 and _adaptive else (top,)

    def run(self, fn, *args):
        cands = self.candidates()
        if len(cands) == 1:
            _use(cands[0])
            return fn(*args)
        phase = self.calls % self.interval
        self.calls += 1
        probing = phase < PROBE_CALLS * len(cands) or self.choice not in cands
        if not probing:
            _use(self.choice)
            return fn(*args)
        n = cands[(phase // PROBE_CALLS) % len(cands)]
        _use(n)
        t0 = time.perf_counter()
        out = fn(*args)
        self._times.setdefault(n, []).append(time.perf_counter() - t0)
        if all(len(self._times.get(c, ())) >= PROBE_CALLS for c in cands):
            mean = {c: sum(self._times[c]) / len(self._times[c]) for c in cands}  # throughput, stalls counted
            best = min(cands, key=mean.get)
            clear = all(mean[c] > CLEAR_LOSS * mean[best] for c in cands if c != best)
            grow = best == self.choice and clear
            self.interval = min(2 * self.interval, MAX_BACKOFF * PROBE_EVERY) if grow else PROBE_EVERY
            self.choice, self._times, self.calls = best, {}, PROBE_CALLS * len(cands)
        return out


class fixed_threads:
    """``with fixed_threads(n):`` every kernel runs on exactly ``n`` threads (no measuring), then the
    earlier cap and mode come back — for measuring one count (``tools/perf.py``)."""

    def __init__(self, n: int) -> None:
        self.n = n

    def __enter__(self) -> "fixed_threads":
        self._saved = (_max_threads, _adaptive)
        set_max_threads(self.n)
        set_adaptive(False)
        return self

    def __exit__(self, *exc) -> None:
        set_max_threads(self._saved[0])
        set_adaptive(self._saved[1])
