"""The result does not depend on how the sweep is run: serial blocks, a 2-worker LocalCluster, a scheduler."""
import time

import numpy as np
import pytest

from helixdyn.dynamics.sweep import run_sweep
from helixdyn.errors import InputError

pytest.importorskip("distributed")

SPEEDS = np.arange(3000.0, 3301.0, 30.0)  # 11 speeds
TORQUES = [300.0, 2500.0]


def _same(a, b):
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)  # bit for bit
    for name in a.coords:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


@pytest.fixture(scope="module")
def serial(case, ltca_short):
    return run_sweep(case, SPEEDS, TORQUES, ltca=ltca_short, workers=1, resonances=False)


def test_block_size_does_not_matter(case, ltca_short, serial):
    other = run_sweep(case, SPEEDS, TORQUES, ltca=ltca_short, workers=1, resonances=False, block_speeds=3)
    _same(serial, other)


def test_local_cluster_and_scheduler_give_the_same_dataset(case, ltca_short, serial):
    two = run_sweep(case, SPEEDS, TORQUES, ltca=ltca_short, workers=2, resonances=False, block_speeds=4)
    _same(serial, two)
    assert two.attrs["workers"] == 2
    from distributed import LocalCluster
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        threaded = run_sweep(case, SPEEDS, TORQUES, ltca=ltca_short, scheduler=cluster.scheduler_address,
                             resonances=False, block_speeds=5)
    _same(serial, threaded)


def test_unreachable_scheduler_fails_fast_before_any_work(case):
    t = time.perf_counter()
    with pytest.raises(InputError) as err:
        run_sweep(case, SPEEDS, TORQUES, scheduler="tcp://127.0.0.1:9")  # no LTCA given: must not start it
    assert err.value.field == "scheduler"
    assert "127.0.0.1:9" in str(err.value)
    assert time.perf_counter() - t < 10.0


def _malloc_environment():
    """The glibc thresholds of this process as glibc read them: the environment the process (or, for a worker
    forked from a server, that server) was started with (/proc/self/environ on Linux)."""
    import os
    keys = ("MALLOC_TRIM_THRESHOLD_", "MALLOC_MMAP_THRESHOLD_")
    try:
        with open("/proc/self/environ", "rb") as f:
            started = dict(e.decode().split("=", 1) for e in f.read().split(b"\0") if b"=" in e)
    except OSError:
        started = dict(os.environ)
    return {k: started.get(k) for k in keys}


def _blas_threads():
    from threadpoolctl import threadpool_info
    return max([i["num_threads"] for i in threadpool_info() if i.get("user_api") == "blas"] or [1])


def test_local_workers_keep_their_heap():
    """The local workers start with glibc thresholds that keep the LU work arrays on the heap (Dask's default
    trim threshold of 64 KiB made every factorisation map and unmap them: 4-5 s of system time in the workers for
    244 points, 0.6-0.7 s with these)."""
    from helixdyn.dynamics.parallel import WORKER_MALLOC, close, connect
    client, cluster = connect(2)
    try:
        seen = client.run(_malloc_environment)
        blas = client.run(_blas_threads)
    finally:
        close(client, cluster)
    assert len(seen) == 2 and all(v == WORKER_MALLOC for v in seen.values())
    assert set(blas.values()) == {1}  # one BLAS thread per single-threaded worker (forked ones too)


WORKER_PROBE = """
import sys
from helixdyn.dynamics.parallel import close, connect

def loaded():
    import sys
    solver = sys.modules.get("helixdyn.contact.compiled_solver")
    return ("helixdyn.tolerance.study" in sys.modules, solver is not None and len(solver.solve_torques.signatures))

if __name__ == "__main__":
    from helixdyn.dynamics.parallel import PRELOAD
    if sys.argv[1:] == ["after-sweep"]:  # a study's sweep first: its server has the sweep's preload only
        close(*connect(2, preload=PRELOAD["sweep"]))
    client, cluster = connect(2, preload=PRELOAD["tolerance"])
    try:
        print(sorted(client.run(loaded).values()))
    finally:
        close(client, cluster)
"""


@pytest.mark.parametrize("before", [[], ["after-sweep"]])
def test_local_workers_start_with_the_tasks_code_loaded(tmp_path, before):
    """The local workers fork from a server that imported the tolerance study and loaded numba's compiled contact
    solver once (`parallel.WORKER_START`): before any task, each worker has the module and the solver's machine
    code (a spawned worker has neither: it imports them and loads the code itself, ~3 s each). In a fresh process,
    since the server's preload is fixed when it starts; also after the same process ran a sweep's workers, whose
    server had the sweep's preload only (a study: the server is restarted with both)."""
    pytest.importorskip("numba")
    import subprocess
    import sys

    from helixdyn.dynamics.parallel import WORKER_START
    if WORKER_START == "forkserver" and sys.platform == "win32":
        pytest.skip("no fork server on Windows")
    script = tmp_path / "probe.py"
    script.write_text(WORKER_PROBE)
    out = subprocess.run([sys.executable, str(script), *before], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "[(True, 1), (True, 1)]", out.stdout
