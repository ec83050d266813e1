"""The local workers without Dask (`helixdyn.dynamics.local_pool`, `parallel.map_blocks` with ``workers=2``): the
results of an in-process loop in task order, a task's own error raised as it was, a killed worker replaced
without losing a task, and workers that start with their environment and the preloaded code, without Dask."""
import os
import signal
import subprocess
import sys

import numpy as np
import pytest

from helixdyn.dynamics.parallel import WORKER_ENVIRON, WORKER_START, close, map_blocks, open_workers
from helixdyn.errors import InputError

if WORKER_START == "forkserver" and sys.platform == "win32":
    pytest.skip("no fork server on Windows", allow_module_level=True)

SHARED = [np.array([[1.0, 0.5], [0.25, 1.0]]), np.array([[0.9, -0.3], [0.2, 1.1]])]
TASKS = [(k % 2, (k,)) for k in range(23)]


def _serial():
    return map_blocks(np.linalg.matrix_power, SHARED, TASKS, workers=1)


def test_two_workers_give_the_loop_s_results_in_task_order():
    seen = []
    two = map_blocks(np.linalg.matrix_power, SHARED, TASKS, workers=2, progress=lambda d, t: seen.append((d, t)))
    for a, b in zip(_serial(), two, strict=True):
        np.testing.assert_array_equal(a, b)  # bit for bit
    assert seen == [(d, len(TASKS)) for d in range(1, len(TASKS) + 1)]


def test_a_task_s_error_is_raised_as_the_task_raised_it():
    from helixdyn.errors import positive_values  # an InputError naming its field
    with pytest.raises(InputError) as err:
        map_blocks(positive_values, ["speed"], [(0, ([1.0],)), (0, ([-2.0],)), (0, ([3.0],))], workers=2)
    assert err.value.field == "speed"


def test_a_killed_worker_is_replaced_and_no_task_is_lost():
    pool, _ = open_workers(2)
    try:
        killed = []

        def progress(done, total):
            if done == 3 and not killed:  # a worker is lost with the tasks it held
                victim = pool._workers[0].process.pid
                os.kill(victim, signal.SIGKILL)
                killed.append(victim)

        slow = [(0, ())] * 12
        two = pool.map(_SLEEP, [0.05], slow, progress)
        assert killed and killed[0] not in [w.process.pid for w in pool._workers]
        assert two == [None] * len(slow)
        again = pool.map(np.linalg.matrix_power, SHARED, TASKS)  # the pool keeps working
    finally:
        close(pool)
    for a, b in zip(_serial(), again, strict=True):
        np.testing.assert_array_equal(a, b)


_SLEEP = __import__("time").sleep

PROBE = """
import os, sys
from helixdyn.dynamics.parallel import WORKER_ENVIRON, close, map_blocks, open_workers
if __name__ == "__main__":
    pool, _ = open_workers(2, preload=["helixdyn.tolerance.study"])
    try:
        env = pool.map(os.getenv, list(WORKER_ENVIRON), [(i, ()) for i in range(len(WORKER_ENVIRON))] * 2)
        mods = pool.map(eval, ["[m in __import__('sys').modules for m in ('helixdyn.tolerance.study', 'distributed')]"],
                        [(0, ())] * 4)
    finally:
        close(pool)
    print(env == list(WORKER_ENVIRON.values()) * 2, mods == [[True, False]] * 4, "distributed" in sys.modules)
"""


def test_workers_start_with_their_environment_and_code_without_dask(tmp_path):
    """Forked from a server started with `WORKER_ENVIRON` (one BLAS thread, glibc's thresholds) that imported the
    preload; neither the workers nor the calling process import Dask (a fresh process: the fork server's preload
    is fixed when it starts)."""
    script = tmp_path / "probe.py"
    script.write_text(PROBE)
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split() == ["True", "True", "False"], (out.stdout, WORKER_ENVIRON)
