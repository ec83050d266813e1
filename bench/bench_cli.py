"""Wall time of the main job, ``helixdyn ltca`` (the whole process: imports, LTCA, ltca.nc, figures).

Runs the real console script, interleaving the variants so that they see the same machine load:

* ``figures``        — default: figures drawn by worker processes started before the LTCA
* ``figures-1-worker``, ``figures-2-workers`` — the same with a fixed number of workers
* ``figures-serial`` — the same figures drawn in the main process (``HELIXDYN_FIGURE_WORKERS=0``)
* ``no-figures``     — ``--no-figures`` (the baseline the figures are measured against)

    python bench/bench_cli.py [--repeat 5] [-- extra ltca arguments]

Prints the median wall time of each variant, the ratio to ``no-figures`` and the load average before and after.
Goal (issue #11): ``figures`` under 3 s on an idle 2-core machine; what the figures add is the difference to
``no-figures`` measured in the same run.

Measured 2026-12-16 on the 2-core development machine (5 runs each, load average 1.2 -> 2.4): default (one
figure worker) 1.95 s median (1.68 s min), figures drawn serially 2.28 s, no figures 1.10 s. Under load 7-12 the
worker was no faster than serial drawing (ratios to no-figures 1.7-2.6, noisy).
"""
from __future__ import annotations

import os
import statistics
import subprocess
import tempfile
import time

from timing import ltca_arguments

VARIANTS = {
    "figures": ([], {}),
    "figures-1-worker": ([], {"HELIXDYN_FIGURE_WORKERS": "1"}),
    "figures-2-workers": ([], {"HELIXDYN_FIGURE_WORKERS": "2"}),
    "figures-serial": ([], {"HELIXDYN_FIGURE_WORKERS": "0"}),
    "no-figures": (["--no-figures"], {}),
}


def main() -> None:
    a, exe = ltca_arguments(__doc__)
    times = {k: [] for k in VARIANTS}
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(a.repeat):
            for name, (args, env) in VARIANTS.items():
                t0 = time.perf_counter()
                subprocess.run([exe, "ltca", *a.extra, *args, "--out", os.path.join(tmp, name)], check=True,
                               stdout=subprocess.DEVNULL, env={**os.environ, **env})
                times[name].append(time.perf_counter() - t0)
    load1 = os.getloadavg()
    base = statistics.median(times["no-figures"])
    print(f"helixdyn ltca {' '.join(a.extra)} — {a.repeat} runs each, {os.cpu_count()} cores, "
          f"load average {load0[0]:.2f} before, {load1[0]:.2f} after")
    print(f"{'variant':<16}{'median [s]':>11}{'min [s]':>9}{'/ no-figures':>14}")
    for name, ts in times.items():
        med = statistics.median(ts)
        print(f"{name:<16}{med:11.2f}{min(ts):9.2f}{med / base:14.2f}")


if __name__ == "__main__":
    main()
