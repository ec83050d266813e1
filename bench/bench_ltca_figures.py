"""CPU time of each figure that ``helixdyn ltca`` draws, in one process, paired against another source tree.

    python bench/bench_ltca_figures.py [--rounds 4] [--repeat 5] [--baseline TREE] [--out FILE]

One default LTCA (yuan2018) is computed once and written to a temporary ltca.nc; then, alternating between this
tree and ``--baseline TREE`` (``TREE/src`` first on the import path) for ``--rounds`` rounds, a fresh process per
tree imports what the figure worker imports, takes the figure jobs the command submits (`_submit_figures`, each
with the variables it gets) and draws each ``--repeat`` times as the worker does (`_render_uncollected`, or
`_render` in a tree without it) into PNG files, timing each job's CPU (``time.process_time``). Prints per job the
median over the draws and rounds, and the paired ratio of the sums (this tree / baseline), median of the rounds.
The machine's load is printed before and after: on a shared machine only the paired ratio means something.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
CHILD = r"""
import gc, json, os, pickle, statistics, sys, time
src, nc, repeat, outdir = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
sys.path.insert(0, src)
os.environ["MPLBACKEND"] = "Agg"
from helixdyn.dask_guard import defer_dask
defer_dask()
import matplotlib.pyplot  # noqa: F401
import xarray as xr
from helixdyn.commands import render
from helixdyn.commands.ltca import _submit_figures
from helixdyn.figures.style import use_style
use_style()
draw = getattr(render, "_render_uncollected", render._render)
ds = xr.load_dataset(nc)
class Out:
    def path(self, name):
        return os.path.join(outdir, name)
class Jobs:
    jobs = []
    def submit(self, out, name, plot, *args, **kwargs):
        path = out.path(name) if isinstance(name, str) else [out.path(n) for n in name]
        self.jobs.append((plot, pickle.loads(pickle.dumps(args)), kwargs, path))  # as the worker gets them
_submit_figures(Jobs(), Out(), ds, "face_load_uncoupled" in ds)
gc.freeze()
cpu = {}
for _ in range(repeat):
    for plot, args, kwargs, path in Jobs.jobs:
        name = os.path.basename(path if isinstance(path, str) else path[0])
        t = time.process_time()
        draw(plot, args, kwargs, path, render.DPI)
        cpu.setdefault(name, []).append(time.process_time() - t)
print(json.dumps({k: statistics.median(v) for k, v in cpu.items()}))
"""


def _tree_run(src, nc, repeat, outdir):
    run = subprocess.run([sys.executable, "-c", CHILD, src, nc, str(repeat), outdir], capture_output=True, text=True,
                         check=True)
    return json.loads(run.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--baseline", metavar="TREE", help="source tree to pair against (TREE/src on the path)")
    ap.add_argument("--out", help="JSON file of the results")
    a = ap.parse_args()
    trees = {"this tree": os.path.join(os.path.dirname(HERE), "src")}
    if a.baseline:
        trees["baseline"] = os.path.join(os.path.abspath(a.baseline), "src")
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        nc = os.path.join(tmp, "ltca.nc")
        make = ("import sys; sys.path.insert(0, sys.argv[1]); from helixdyn import load_case, run_ltca; "
                "run_ltca(load_case('yuan2018')).to_netcdf(sys.argv[2])")
        subprocess.run([sys.executable, "-c", make, trees["this tree"], nc], check=True)
        runs = {name: [] for name in trees}
        for _ in range(a.rounds):
            for name, src in trees.items():
                runs[name].append(_tree_run(src, nc, a.repeat, tmp))
    print(f"ltca figures: CPU per job [s], median of {a.rounds} rounds x {a.repeat} draws; "
          f"load average {load_before:.2f} before, {os.getloadavg()[0]:.2f} after")
    result = {"rounds": a.rounds, "repeat": a.repeat, "load": [load_before, os.getloadavg()[0]], "trees": {}}
    for name, rounds in runs.items():
        jobs = {job: statistics.median(r[job] for r in rounds) for job in rounds[0]}
        total = statistics.median(sum(r.values()) for r in rounds)
        result["trees"][name] = {"jobs": jobs, "sum": total}
        print(f"  {name:10s} " + "  ".join(f"{j} {v:.3f}" for j, v in jobs.items()) + f"  sum {total:.3f}")
    if a.baseline:
        pairs = zip(runs["this tree"], runs["baseline"])
        ratio = statistics.median(sum(n.values()) / sum(b.values()) for n, b in pairs)
        result["ratio"] = ratio
        print(f"  this tree / baseline (CPU, sum of the jobs, median of the paired rounds): {ratio:.2f}")
    if a.out:
        with open(a.out, "w", encoding="utf-8") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
