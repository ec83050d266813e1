"""The ``helixdyn`` process (`helixdyn.cli.run_program`): OpenBLAS without its thread pool for the commands of
`ONE_BLAS_THREAD`, a user's own setting kept, and the program's exit code that of `main`."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from helixdyn import cli

#: the threads of a process once numpy and scipy.linalg (each with its OpenBLAS) are loaded after prepare_process
THREADS = ("import os, sys; from helixdyn.cli import prepare_process; prepare_process(sys.argv[1:]); "
           "import numpy, scipy.linalg; print(len(os.listdir('/proc/self/task')))")


def _threads(command: str, **env) -> int:
    clean = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    run = subprocess.run([sys.executable, "-c", THREADS, command], capture_output=True, text=True, timeout=120,
                         env={**clean, **env}, check=True)
    return int(run.stdout)


@pytest.mark.skipif(not os.path.isdir("/proc/self/task") or (os.cpu_count() or 1) < 2,
                    reason="counts the threads in /proc; OpenBLAS starts a pool on 2 or more cores")
def test_ltca_process_loads_openblas_without_its_thread_pool():
    pooled = _threads("modes")  # a command not in ONE_BLAS_THREAD: numpy's and scipy's OpenBLAS start their pools
    assert "ltca" in cli.ONE_BLAS_THREAD and "modes" not in cli.ONE_BLAS_THREAD
    assert _threads("ltca") <= pooled - 2
    assert _threads("ltca", OPENBLAS_NUM_THREADS="2") == pooled  # the user's own setting is kept


def test_prepare_process_sets_one_blas_thread_for_ltca_only(monkeypatch):
    # set, then removed: monkeypatch records the variable as it was and restores it after the test (a bare
    # delenv of an unset variable records nothing, and the setting made below would stay in this worker)
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "0")
    monkeypatch.delenv("OPENBLAS_NUM_THREADS")
    cli.prepare_process(["modes", "yuan2018"])
    assert "OPENBLAS_NUM_THREADS" not in os.environ
    cli.prepare_process([])
    assert "OPENBLAS_NUM_THREADS" not in os.environ
    cli.prepare_process(["ltca", "--no-figures"])
    assert os.environ["OPENBLAS_NUM_THREADS"] == "1"
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "3")
    cli.prepare_process(["ltca"])
    assert os.environ["OPENBLAS_NUM_THREADS"] == "3"


def test_program_exit_code_is_mains(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder\n")
    run = subprocess.run([sys.executable, "-m", "helixdyn.cli", "ltca", "--out", str(blocker)], capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 2 and "error" in run.stderr and "Traceback" not in run.stderr
    run = subprocess.run([sys.executable, "-m", "helixdyn.cli", "ltca", "--estimate", "--out", str(tmp_path / "o")],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0 and "estimate" in run.stdout
