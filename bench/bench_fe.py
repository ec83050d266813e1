"""Benchmark of the FE compliance (script, not a test): table build time and peak memory per gear, and LTCA
time with cached FE tables vs the analytic compliance. Targets: build < 2 min and < 4 GB on
2 cores; LTCA with cached tables within 1.5× of the analytic path.

    PYTHONPATH=src python bench/bench_fe.py [--resolution default] [--refine]

--refine also builds the 'fine' mesh and reports the mesh-refinement study of the mean k_m.
Each build runs in a child process so that its peak resident memory is measured on its own.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

CHILD = r"""
import json, resource, sys, time
from helixdyn.case import load_case
from helixdyn.contact.fe.cache import load_or_build
case = load_case("yuan2018")
t = time.perf_counter()
tab = load_or_build(case.pair, case.pair.pinion, sys.argv[1], cache_dir=sys.argv[2], progress=False)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"seconds": time.perf_counter() - t, "peak_MB": peak, **tab.meta}))
"""


def build(resolution: str, cache_dir: str) -> dict:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([os.path.join(os.path.dirname(__file__), "..", "src"),
                                                       os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, "-c", CHILD, resolution, cache_dir], capture_output=True, text=True,
                         env=env, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def ltca(compliance: str, resolution: str, cache_dir: str, torques, repeat: int = 3):
    from helixdyn.case import load_case
    from helixdyn.pipeline import run_ltca
    os.environ["HELIXDYN_CACHE"] = cache_dir
    case = load_case("yuan2018")
    kw = {"compliance": compliance}
    if compliance == "fe":
        kw["fe_resolution"] = resolution
    run_ltca(case, torques=torques, errors="none", **kw)  # warm-up (loads the tables)
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        ds = run_ltca(case, torques=torques, errors="none", **kw)
        best = min(best, time.perf_counter() - t)
    return best, ds


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolution", default="default")
    ap.add_argument("--refine", action="store_true")
    ap.add_argument("--cache-dir", default=None, help="default: a fresh temporary folder (cold build)")
    a = ap.parse_args(argv)
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "src"))
    cache_dir = a.cache_dir or tempfile.mkdtemp(prefix="helixdyn-bench-")
    resolutions = [a.resolution] + (["fine"] if a.refine and a.resolution != "fine" else [])
    torques = [100, 300, 500, 1000, 1500, 2000, 2500]
    print(f"cache: {cache_dir}")
    km = {}
    for res in resolutions:
        b = build(res, cache_dir)
        print(f"[{res}] build per gear: {b['seconds']:.1f} s, peak {b['peak_MB']:.0f} MB, {b['dofs']} DOFs "
              f"(assemble {b['time_assemble']:.1f} s, factorise {b['time_factorise']:.1f} s, "
              f"solve {b['time_solve']:.1f} s)"
              f"  targets: < 120 s, < 4096 MB")
        t_fe, ds = ltca("fe", res, cache_dir, torques)
        km[res] = ds.mesh_stiffness.values.mean(axis=1)
        print(f"[{res}] LTCA, cached FE tables: {t_fe:.3f} s for {len(torques)} torques × "
              f"{ds.sizes['pinion_angle']} positions")
    t_an, ds_an = ltca("analytic", "default", cache_dir, torques)
    print(f"LTCA, analytic: {t_an:.3f} s; ratio FE/analytic = {t_fe / t_an:.2f} (target <= 1.5)")
    print("\nmean k_m along the contact normal [N/m]:")
    print("torque  " + "  ".join(f"{r:>10s}" for r in resolutions) + "    analytic")
    for i, t in enumerate(torques):
        print(f"{t:6d}  " + "  ".join(f"{km[r][i]:10.4e}" for r in resolutions)
              + f"  {ds_an.mesh_stiffness.values[i].mean():10.4e}")
    if len(resolutions) > 1:
        change = np.abs(km["fine"] / km[a.resolution] - 1).max()
        print(f"refinement {a.resolution} -> fine: max change of mean k_m {100 * change:.2f} % (target < 2 %)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
