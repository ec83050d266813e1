"""Cold-start profile of the main job: where ``helixdyn ltca`` spends its time before and around the LTCA.

    python bench/bench_cold_start.py [--repeat 5] [-- extra ltca arguments]

Runs, interleaved so that they share the machine's load, the console script with and without figures and a bare
``python -c "import numpy, scipy, xarray"`` (the floor of any xarray tool), each as a whole process, and prints
wall and CPU time (the children's ``getrusage``) with the ratios of the acceptance of issue #25: figures / no
figures (≤ 1.3) and ltca − bare imports (≤ 1.5 s). Then one ``python -X importtime`` run of the job without figures:
the largest top-level imports and whether dask, distributed and matplotlib were imported at all.
"""
from __future__ import annotations

import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time

from timing import ltca_arguments

PROBE = ("import sys; from helixdyn.cli import main; code = main(sys.argv[1:]); "
         "print(*(m in sys.modules for m in ('dask', 'distributed', 'matplotlib')), file=sys.stderr)")


def _timed(cmd, env=None):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _import_profile(args, out):
    proc = subprocess.run([sys.executable, "-X", "importtime", "-c", PROBE, "ltca", "--no-figures", *args,
                           "--out", out], capture_output=True, text=True, check=True)
    rows = []
    for line in proc.stderr.splitlines():
        m = re.match(r"import time:\s+(\d+) \|\s+(\d+) \|( *)(\S+)", line)
        if m and len(m.group(3)) == 1:  # imported by the job itself (top level)
            rows.append((int(m.group(2)) / 1e6, m.group(4)))
    flags = proc.stderr.strip().splitlines()[-1].split()
    return sorted(rows, reverse=True), dict(zip(("dask", "distributed", "matplotlib"), flags))


def main() -> None:
    a, exe = ltca_arguments(__doc__)
    load0 = os.getloadavg()
    runs = {"bare imports": [], "ltca --no-figures": [], "ltca": []}
    with tempfile.TemporaryDirectory() as tmp:
        cmds = {"bare imports": [sys.executable, "-c", "import numpy, scipy, xarray"],
                "ltca --no-figures": [exe, "ltca", *a.extra, "--no-figures", "--out", os.path.join(tmp, "a")],
                "ltca": [exe, "ltca", *a.extra, "--out", os.path.join(tmp, "b")]}
        for cmd in cmds.values():  # warm the caches (files, LTCA cache) once
            _timed(cmd)
        for _ in range(a.repeat):
            for name, cmd in cmds.items():
                runs[name].append(_timed(cmd))
        profile, flags = _import_profile(a.extra, os.path.join(tmp, "c"))
    load1 = os.getloadavg()
    print(f"helixdyn ltca {' '.join(a.extra)}: {a.repeat} runs each, interleaved, {os.cpu_count()} cores, "
          f"load average {load0[0]:.2f} before, {load1[0]:.2f} after")
    print(f"{'process':<20}{'wall median [s]':>16}{'wall min':>10}{'CPU median [s]':>16}")
    for name, rs in runs.items():
        walls, cpus = [r[0] for r in rs], [r[1] for r in rs]
        print(f"{name:<20}{statistics.median(walls):16.2f}{min(walls):10.2f}{statistics.median(cpus):16.2f}")
    pair = lambda k, i: [r[i] for r in runs[k]]  # noqa: E731
    fig = statistics.median(f / n for f, n in zip(pair("ltca", 0), pair("ltca --no-figures", 0)))
    over = statistics.median(f - b for f, b in zip(pair("ltca", 0), pair("bare imports", 0)))
    over_cpu = statistics.median(f - b for f, b in zip(pair("ltca", 1), pair("bare imports", 1)))
    print(f"figures / no figures, median of pairs (wall): {fig:.2f}   (target <= 1.3)")
    print(f"ltca - bare imports, median of pairs: {over:.2f} s wall, {over_cpu:.2f} s CPU   (target <= 1.5 s)")
    print("imported by the job without figures: " + ", ".join(f"{k} {v}" for k, v in flags.items()))
    print("largest top-level imports (cumulative, one run):")
    for sec, name in profile[:10]:
        print(f"  {sec:7.3f} s  {name}")


if __name__ == "__main__":
    main()
