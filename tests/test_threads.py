"""The batched kernels' thread count follows the machine (loco_env/threads.py, issue 39 item 5)."""
from __future__ import annotations

import time

import numba
import numpy as np
import pytest

from loco_env import threads

pytestmark = pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")


def _fake(slow_with: int):
    def fn():
        time.sleep(0.004 if numba.get_num_threads() == slow_with else 0.0005)
        return numba.get_num_threads()
    return fn


@pytest.mark.parametrize("slow_with,expect", [(2, 1), (1, 2)])
def test_chooser_keeps_the_faster_count_and_probes_again(slow_with, expect):
    ch = threads.ThreadChooser()
    used = [ch.run(_fake(slow_with)) for _ in range(2 * threads.PROBE_CALLS + 20)]
    assert ch.choice == expect and used[-20:] == [expect] * 20
    assert set(used[:2 * threads.PROBE_CALLS]) == {1, 2}  # both were measured
    assert ch.interval == threads.PROBE_EVERY  # one probe: no back-off yet


def test_fixed_threads_and_the_cap():
    with threads.fixed_threads(1):
        ch = threads.ThreadChooser()
        assert {ch.run(_fake(1)) for _ in range(30)} == {1}  # no measuring: the fixed count even if slower
    assert threads.max_threads() == numba.config.NUMBA_NUM_THREADS
    with pytest.raises(ValueError, match="max threads"):
        threads.set_max_threads(0)
    with pytest.raises(ValueError, match="max threads"):
        threads.set_max_threads(numba.config.NUMBA_NUM_THREADS + 1)


def test_vector_env_is_bit_identical_whatever_the_thread_count():
    from loco_env.vector import LocoTractionVectorEnv
    from loco_env.versions import version_kwargs
    out = []
    for n in (1, 2):
        with threads.fixed_threads(n):
            env = LocoTractionVectorEnv(num_envs=16, **version_kwargs("LocoTraction-v4"))
            env.reset(seed=list(range(16)))
            a = np.full((16, 6), 0.1, np.float32)
            for _ in range(30):
                obs, *_ = env.step(a)
            out.append(obs.copy())
    assert np.array_equal(out[0], out[1])


def test_openmp_workers_wait_passively_unless_the_user_chose():
    """import loco_env sets OMP_WAIT_POLICY=PASSIVE (numba's spinning workers slowed a torch policy's
    inference 4-5x on a busy machine) and keeps a value the user set."""
    import os
    import subprocess
    import sys
    code = "import loco_env, os; print(os.environ['OMP_WAIT_POLICY'])"
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    assert subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          check=True).stdout.strip() == "PASSIVE"
    assert subprocess.run([sys.executable, "-c", code], env={**env, "OMP_WAIT_POLICY": "ACTIVE"}, capture_output=True,
                          text=True, check=True).stdout.strip() == "ACTIVE"
