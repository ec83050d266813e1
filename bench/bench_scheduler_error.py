"""Wall time until ``helixdyn sweep --scheduler <unreachable>`` gives its one-line error (a script, not a test).

The behaviour (exit code 2, one line naming the option and the address, nothing written) is tested in
tests/sweep/test_sweep_cli.py; the time it takes belongs here, measured as the user feels it (the whole process):
the connect timeout (`dynamics.parallel.CONNECT_TIMEOUT`) plus the interpreter's start. Compared in the same run
with ``helixdyn --version`` (the start alone), interleaved so that both see the same machine load.

    python bench/bench_scheduler_error.py [--repeat 5]
"""
from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _timed(args) -> float:
    start = time.perf_counter()
    subprocess.run(args, capture_output=True, text=True, timeout=300)
    return time.perf_counter() - start


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    script = shutil.which("helixdyn", path=str(Path(sys.executable).parent)) or shutil.which("helixdyn")
    if script is None:
        raise SystemExit("the helixdyn console script is not installed")
    error, start = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeat):
            error.append(_timed([script, "sweep", "--scheduler", "tcp://127.0.0.1:9", "--speed-rpm", "1000:2000:100",
                                 "--out", os.path.join(tmp, f"res{i}")]))
            start.append(_timed([script, "--version"]))
    e, s = statistics.median(error), statistics.median(start)
    print(f"load average {os.getloadavg()[0]:.2f}")
    print(f"unreachable scheduler: median {e:.2f} s (min {min(error):.2f}); interpreter start (--version): median "
          f"{s:.2f} s; the error takes {e - s:.2f} s beyond the start")
    return 0


if __name__ == "__main__":
    sys.exit(main())
