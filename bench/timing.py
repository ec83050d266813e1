"""Timing helper shared by the bench scripts (run them as ``python bench/<script>.py``: this folder is then on
the import path)."""
from __future__ import annotations

import time


def best(fn, repeat=5, clock=time.perf_counter):
    """(shortest time of `repeat` calls of `fn` [s] by `clock` (default wall; time.process_time: CPU), the last
    result)."""
    times, out = [], None
    for _ in range(repeat):
        t = clock()
        out = fn()
        times.append(clock() - t)
    return min(times), out


def ltca_arguments(doc: str):
    """(parsed ``--repeat`` / extra ``helixdyn ltca`` arguments, path of the console script) of a whole-process
    bench of the main job whose module doc is `doc`."""
    import argparse
    import shutil
    import sys
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("extra", nargs="*", help="extra arguments for helixdyn ltca")
    exe = shutil.which("helixdyn") or sys.exit("helixdyn is not installed (pip install -e .)")
    return parser.parse_args(), exe


def spread(times) -> float:
    """Relative spread (max − min) / min of repeated timings: the noise of a row measured in its own run."""
    return (max(times) - min(times)) / min(times) if len(times) > 1 and min(times) > 0 else 0.0


def best_noise(times) -> float:
    """Relative noise of a best-of timing: (second best − best) / best (how well the least disturbed batch
    repeats in its run)."""
    t = sorted(times)
    return (t[1] - t[0]) / t[0] if len(t) > 1 and t[0] > 0 else 0.0


def dgemm_rate(repeat=5) -> float:
    """Single-thread dgemm rate [FLOP/s] measured now (10 products of 500 × 500, the best of `repeat`, CPU time)."""
    import numpy as np

    from helixdyn.threads import single_blas_thread
    rng = np.random.default_rng(0)
    a, b = rng.random((500, 500)), rng.random((500, 500))
    with single_blas_thread():
        t, _ = best(lambda: [a @ b for _ in range(10)], repeat, clock=time.process_time)
    return 10 * 2 * 500 ** 3 / t


def commit() -> str:
    """The source tree measured: ``git describe``-like short hash, ``+dirty`` when it has uncommitted changes."""
    import subprocess
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True, text=True,
                              check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "src"], cwd=root,
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("+dirty" if dirty else "")


def write_measurements(kind: str, data: dict, out=None):
    """Write `data` with the machine, the load before (``data['load0']``) and now, the commit and the time to
    bench/measurements/`kind`/<YYYY-MM-DDTHHMM>.json (names sort by time; docs/doctables.py renders the newest),
    or to `out`; returns the path."""
    import datetime
    import json
    import os
    import platform
    from pathlib import Path

    import numpy as np
    now = datetime.datetime.now(datetime.UTC)
    head = dict(date=f"{now:%Y-%m-%d %H:%M} UTC", load=[round(data.pop("load0"), 2), round(os.getloadavg()[0], 2)],
                machine=f"{platform.machine()}, {os.cpu_count()} CPUs, numpy {np.__version__}", commit=commit())
    path = Path(out) if out else Path(__file__).resolve().parent / "measurements" / kind / f"{now:%Y-%m-%dT%H%M}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({**head, **data}, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    return path


def tree_run(cmd, cwd=None, env=None, stderr=None, processes=None) -> tuple[float, float, int]:
    """(wall [s], CPU [s] of the process and every process under it, exit code) of `cmd`: the tree is sampled with
    psutil every 0.1 s (workers forked from a server are not children of the command), the last sample of each
    process counted. `stderr`: a file for the command's standard error (default: discarded). `processes`: a dict
    filled with each process's CPU [s], the command's own under ``"main"``."""
    import subprocess
    import threading

    import psutil
    seen: dict[int, float] = {}
    t = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL if stderr is None else stderr,
                            cwd=cwd, env=env)
    root, done = psutil.Process(proc.pid), threading.Event()

    def sample():
        while not done.is_set():
            try:
                for p in [root, *root.children(recursive=True)]:
                    times = p.cpu_times()
                    seen[p.pid] = times.user + times.system
            except psutil.Error:
                pass
            done.wait(0.1)

    watcher = threading.Thread(target=sample, daemon=True)
    watcher.start()
    code = proc.wait()
    wall = time.perf_counter() - t
    done.set()
    watcher.join()
    if processes is not None:
        processes.update({("main" if pid == proc.pid else pid): c for pid, c in seen.items()})
    return wall, sum(seen.values()), code


def times_beside_busy_process(fn, calls=10) -> list:
    """Wall times [s] of `calls` calls of `fn` while another process spins on a core (a competing job)."""
    import subprocess
    import sys
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.3)
        times = []
        for _ in range(calls):
            t = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t)
    finally:
        busy.kill()
    return times
