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
    import os
    return {k: os.environ.get(k) for k in ("MALLOC_TRIM_THRESHOLD_", "MALLOC_MMAP_THRESHOLD_")}


def test_local_workers_keep_their_heap():
    """The local workers start with glibc thresholds that keep the LU work arrays on the heap (Dask's default
    trim threshold of 64 KiB made every factorisation map and unmap them: 4-5 s of system time in the workers for
    244 points, 0.6-0.7 s with these)."""
    from helixdyn.dynamics.parallel import WORKER_MALLOC, close, connect
    client, cluster = connect(2)
    try:
        seen = client.run(_malloc_environment)
    finally:
        close(client, cluster)
    assert len(seen) == 2 and all(v == WORKER_MALLOC for v in seen.values())
