"""Whole commands as a user runs them, against the floor of any Python process that imports the stack, written
to a checked-in measurements file.

    python bench/bench_commands.py [--repeat 1] [--only NAME ...] [--out FILE]

Each row is one ``helixdyn`` command in a fresh process: its wall time and the CPU time of the process and every
process under it (workers, the figure worker: the tree is sampled as in bench/bench_workers.py), at least
`--repeat` times, interleaved with the floor: a bare ``python -c "import numpy, scipy, xarray"`` (what any
command that writes an xarray file costs at least), timed before each row. The row's floor is that process's
CPU time, measured next to it; a row with a peer (the same job without the feature the row adds) times the peer
in the same run. The machine's load is recorded before and after each row. docs/benchmarks.md's table
``benchmarks-commands`` is rendered from the newest file in bench/measurements/commands/ (with the tolerance rows
of bench/measurements/workers/ and the main job's of bench/measurements/cold_start/).
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import shutil
import statistics
import sys
import tempfile
from pathlib import Path

from timing import tree_run

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BARE = [sys.executable, "-c", "import numpy, scipy, xarray"]
HUNTING = str(ROOT / "tests" / "data" / "hunting_23_57.toml")

#: name: (what, helixdyn arguments, target, peer arguments or None, peer name)
ROWS = {
    "long-term": ("long-term set, 640 positions × 7 torques", ["ltca", "--errors", "long", "--no-figures"],
                  "< 4 s", None, ""),
    "hunting": ("hunting cycle, z 23/57, errors on both gears, 32 positions per mesh, 3 torques (41 952 positions)",
                ["ltca", HUNTING, "--errors", "iso6", "--positions", "32", "--torque", "300", "1000", "3000",
                 "--no-figures"], "< 2 min", None, ""),
    "coupled": ("LTCA coupled to the system's deflection (docs/deflection.md)",
                ["ltca", "--system-deflection", "--no-figures"], "≤ 3 × the uncoupled job",
                ["ltca", "--no-figures"], "the uncoupled `helixdyn ltca --no-figures`"),
    "nonlinear": ("nonlinear sweep, 300 N m, 361 speeds up and down, 2 workers",
                  ["sweep", "--mesh", "nonlinear", "--torque", "300", "--speed-rpm", "1000:10000:25", "--workers",
                   "2", "--no-figures"], "< 2 min", None, ""),
    "design": ("microgeometry design, 3 variables, 5 torques, 200 candidates (yuan2018 error-free + modifications, "
               "bench/bench_design.py's case)", ["design", "{design}"], "< 60 s on 2 cores", None, ""),
    "tolerance": ("tolerance study, 100 samples × 7 torques × 640 positions (yuan2018, grade 6), 2 workers",
                  ["tolerance", "--samples", "100", "--no-figures", "--workers", "2"], "—",
                  ["tolerance", "--samples", "100", "--no-figures", "--workers", "1"], "the same with `--workers 1` "
                  "(wall: the speed-up)"),
    "study": ("the whole paper in one report (`report.html`)", ["study"], "< 2 min", None, ""),
}


def _timed(cmd, cwd) -> dict:
    wall, cpu, code = tree_run(cmd, cwd=cwd)
    if code != 0:
        sys.exit(f"{' '.join(map(str, cmd))} failed with exit code {code}")
    return {"wall_s": wall, "cpu_s": cpu}


def _row(name, exe, repeat, tmp, design) -> dict:
    what, args, target, peer, peer_name = ROWS[name]
    args = [a.replace("{design}", str(design)) for a in args]
    load0 = os.getloadavg()[0]
    runs, floors, peers = [], [], []
    for i in range(repeat):
        floors.append(_timed(BARE, tmp))
        runs.append(_timed([exe, *args, "--out", os.path.join(tmp, f"{name}-{i}")], tmp))
        if peer is not None:
            peers.append(_timed([exe, *peer, "--out", os.path.join(tmp, f"{name}-peer-{i}")], tmp))
        print(f"{name}: {runs[-1]['wall_s']:.1f} s wall, {runs[-1]['cpu_s']:.1f} s CPU; bare imports "
              f"{floors[-1]['cpu_s']:.2f} s CPU (load {os.getloadavg()[0]:.2f})", flush=True)
    return {"name": name, "what": what, "command": " ".join(["helixdyn", *args]).replace(str(ROOT) + "/", ""),
            "target": target, "runs": runs, "floor": floors, "peer": peers or None, "peer_name": peer_name,
            "load": [round(load0, 2), round(os.getloadavg()[0], 2)]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--only", nargs="+", choices=sorted(ROWS), help="these rows (default: all)")
    today = datetime.datetime.now(datetime.UTC)
    ap.add_argument("--out", type=Path, default=HERE / "measurements" / "commands" / f"{today:%Y-%m-%d}.json")
    a = ap.parse_args()
    exe = shutil.which("helixdyn", path=str(Path(sys.executable).parent)) or sys.exit("helixdyn is not installed")
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        sys.path.insert(0, str(HERE))
        from bench_design import case_file
        design = case_file(Path(tmp), robust=False)
        rows = []
        for name in a.only or ROWS:  # the file is written after each row: a long run stopped keeps its rows
            rows.append(_row(name, exe, a.repeat, tmp, design))
            out = {"date": f"{today:%Y-%m-%d %H:%M} UTC", "load": [round(load0, 2), round(os.getloadavg()[0], 2)],
                   "machine": f"{platform.machine()}, {os.cpu_count()} CPUs", "repeat": a.repeat, "rows": rows}
            a.out.parent.mkdir(parents=True, exist_ok=True)
            partial = a.out.with_suffix(".part")
            partial.write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")
            partial.replace(a.out)
    for r in rows:
        cpu = statistics.median(x["cpu_s"] for x in r["runs"])
        print(f"{r['name']}: {cpu:.1f} s CPU, {cpu / statistics.median(x['cpu_s'] for x in r['floor']):.1f} x floor")
    print(f"written to {a.out}")


if __name__ == "__main__":
    main()
