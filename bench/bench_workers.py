"""Worker scaling of the parallel commands: 1 against 2 local workers, paired in one run, written to a
checked-in measurements file.

    python bench/bench_workers.py [--repeat 1] [--samples 100] [--speeds 1000:10000:2.5] [--rows ...] [--out FILE]
    python bench/bench_workers.py --rows sweep7 --repeat 2 --against /tmp/base   # also the tree at /tmp/base

Rows, each measured in this run (the machine's load is recorded before and after):
  (a) ``start``: the wall time until two local workers are up and have run a task that imports the tolerance
      study and calls the compiled contact solver, and the CPU time of one worker by then, for workers started
      by Dask's default ``spawn`` and by helixdyn's fork server (`helixdyn.dynamics.parallel.WORKER_START`);
  (b) ``tolerance``: ``helixdyn tolerance --samples 100 --no-figures`` with ``--workers 1`` and ``--workers 2``,
      interleaved;
  (c) ``sweep1``: ``helixdyn sweep --speed-rpm 1000:10000:2.5 --torque 1500 --no-figures`` (3601 speeds over the
      Fig. 8 range, one torque), the same two, and once without ``--workers``: the command's own default (its
      budget's choice, recorded with its wall and CPU time);
  (d) ``sweep7``: the same 3601 speeds at the sweep's 7 default torques, the same three.
Each whole process: wall time, and CPU time of the process and every process under it (workers forked from a
server are not children of the command, so the tree is sampled with psutil every 0.1 s; the last sample of each
process is counted), with the command's own CPU time (its serial part and feeding the workers) and that of its
busiest other process (a worker) apart: on free cores, wall(2) is about their sum. Speed-up = wall(1) / wall(2),
efficiency = speed-up / 2. ``--against DIR``: every command also run from the tree DIR (a checkout of another
commit, ``git worktree add DIR <commit>``: its ``src`` first on PYTHONPATH), interleaved with this tree's, each
row then also under ``against`` (printed, not rendered).
docs/benchmarks.md's table ``benchmarks-workers`` is rendered from the newest file in bench/measurements/workers/.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from timing import tree_run

HERE = Path(__file__).resolve().parent

PROBE = """
import sys, time
import helixdyn.dynamics.parallel as parallel
parallel.WORKER_START = sys.argv[1]

def task():
    import resource
    import numpy as np
    import helixdyn.tolerance.study  # noqa: F401
    from helixdyn.contact import compiled_solver
    lam = np.array([[2e-10, 1e-11], [1e-11, 2e-10]])
    compiled_solver.solve_torques(lam, np.zeros(2), np.full(2, 1e-13), np.full(2, 1e-13), np.array([100.0]),
                                  np.full((1, 2), 1e9), True, 1e-9, 100, 40, np.zeros(2, np.int64))
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime

if __name__ == "__main__":
    t = time.perf_counter()
    client, cluster = parallel.connect(2, preload=parallel.PRELOAD["tolerance"])
    cpu = client.run(task)
    print(time.perf_counter() - t, max(cpu.values()))
    parallel.close(client, cluster)
"""


def _start_row(method: str) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "probe.py"
        script.write_text(PROBE)
        out = subprocess.run([sys.executable, str(script), method], capture_output=True, text=True, check=True)
    wall, cpu = (float(v) for v in out.stdout.split())
    return {"method": method, "wall_s": wall, "worker_cpu_s": cpu}


def _tree_env(tree):
    """The environment of a command run from the checkout `tree` (None: this tree, as installed)."""
    if tree is None:
        return None
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(Path(tree) / "src"), os.environ.get("PYTHONPATH", "")])}


def _pairs(name: str, args: list, repeat: int, exe: str, tmp: str, default=False, against=None) -> dict:
    """1 against 2 workers of one command (and its own default with `default`), interleaved, `repeat` times; with
    `against` the tree of another commit run alike, interleaved with this one's."""
    trees = {"this": None, **({"against": against} if against else {})}
    counts = [1, 2] + (["default"] if default else [])
    runs = {(t, w): [] for t in trees for w in counts}
    for i in range(repeat):
        for w in counts:
            for tree, where in trees.items():
                out = os.path.join(tmp, f"{name.split()[0]}-{tree}-{w}-{i}")
                chosen = [] if w == "default" else ["--workers", str(w)]
                procs = {}
                wall, cpu, code = tree_run([exe, *args, "--no-figures", *chosen, "--out", out], env=_tree_env(where),
                                           processes=procs)
                if code != 0:
                    sys.exit(f"{name} --workers {w} ({tree} tree) failed with exit code {code}")
                # the command's own CPU (its serial part, plus feeding the workers) and its busiest other process
                run = {"wall_s": wall, "cpu_s": cpu, "main_cpu_s": procs.get("main", 0.0),
                       "largest_other_cpu_s": max([c for p, c in procs.items() if p != "main"], default=0.0)}
                if w == "default":  # what the command chose (its manifest)
                    manifest = next(Path(out).rglob("run.json"))  # <out>/<case>/<run name>/run.json
                    run["workers"] = json.loads(manifest.read_text(encoding="utf-8"))["workers"]
                runs[(tree, w)].append(run)
                print(f"{name} --workers {w} ({tree} tree): {wall:.1f} s wall, {cpu:.1f} s CPU (command "
                      f"{run['main_cpu_s']:.1f} s, busiest other process {run['largest_other_cpu_s']:.1f} s; load "
                      f"{os.getloadavg()[0]:.2f})" + (f", chose {run['workers']}" if "workers" in run else ""),
                      flush=True)

    def row(tree):
        one, two = runs[(tree, 1)], runs[(tree, 2)]
        r = {"one": one, "two": two, "speedup": [a["wall_s"] / b["wall_s"] for a, b in zip(one, two)]}
        if default:
            r["default"] = runs[(tree, "default")]
        return r

    out = {"what": name, "command": " ".join(["helixdyn", *args]), **row("this")}
    if against:
        out["against"] = {"tree": str(against), **row("against")}
    return out


ROWS = ("start", "tolerance", "sweep1", "sweep7")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--samples", type=int, default=100)
    ap.add_argument("--speeds", default="1000:10000:2.5")
    today = datetime.datetime.now(datetime.UTC)
    ap.add_argument("--out", type=Path, default=HERE / "measurements" / "workers" / f"{today:%Y-%m-%d}.json")
    ap.add_argument("--rows", default=",".join(ROWS), help=f"comma-separated rows of {', '.join(ROWS)}")
    ap.add_argument("--against", type=Path, help="also run every command from this checkout's src, interleaved")
    a = ap.parse_args()
    wanted = [r.strip() for r in a.rows.split(",") if r.strip()]
    unknown = [r for r in wanted if r not in ROWS]
    if unknown:
        sys.exit(f"--rows: unknown {', '.join(unknown)} (allowed: {', '.join(ROWS)})")
    exe = shutil.which("helixdyn", path=str(Path(sys.executable).parent)) or sys.exit("helixdyn is not installed")
    load0 = os.getloadavg()[0]
    start = [_start_row(m) for m in ("spawn", "forkserver")] if "start" in wanted else []
    for r in start:
        print(f"worker start ({r['method']}): {r['wall_s']:.2f} s wall, {r['worker_cpu_s']:.2f} s CPU per worker")
    sweep = ["sweep", "--speed-rpm", a.speeds]
    commands = {"tolerance": (f"tolerance --samples {a.samples}", ["tolerance", "--samples", str(a.samples)], False),
                "sweep1": (f"sweep --speed-rpm {a.speeds} --torque 1500", [*sweep, "--torque", "1500"], True),
                "sweep7": (f"sweep --speed-rpm {a.speeds} (7 torques)", sweep, True)}
    with tempfile.TemporaryDirectory() as tmp:
        rows = [_pairs(name, args, a.repeat, exe, tmp, default, a.against)
                for key, (name, args, default) in commands.items() if key in wanted]
    out = {"date": f"{today:%Y-%m-%d %H:%M} UTC", "load": [round(load0, 2), round(os.getloadavg()[0], 2)],
           "machine": f"{platform.machine()}, {os.cpu_count()} CPUs", "start": start, "rows": rows}
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")
    for r in rows:
        print(f"{r['what']}: speed-up 2 vs 1 worker {', '.join(f'{s:.2f}' for s in r['speedup'])}"
              + (f"; against {r['against']['tree']}: {', '.join(f'{s:.2f}' for s in r['against']['speedup'])}"
                 if "against" in r else ""))
    print(f"written to {a.out}")


if __name__ == "__main__":
    main()
