"""Measured gears: what per-tooth flanks cost, as users run them (a script, not a test):
``python bench/bench_measurement.py [--base COMMIT]``.

Rows (medians of repeated runs in this process; ratios against a baseline timed in the same run):
  (a) the separation ε of the existing shape-based cases (yuan2018 short: 64 positions, long: 640, and the
      hunting cycle of tests/data/hunting_23_57.toml: 41952 positions) with this code against the code of
      ``--base`` (default 2860115, before per-tooth flanks; read from git, skipped without it): target 1.0;
  (b) the separation of the measured pair (yuan2018_measured, 640 positions) against its shapes on the same grid;
  (c) ``run_ltca`` of the measured pair against its shapes (7 torques, the case's grid): target 1.0;
  (d) reading the example measurements and loading the measured case (first time in a fresh process includes
      the pandas import, timed separately).
"""
from __future__ import annotations

import argparse
import importlib.util
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from helixdyn.case import load_case  # noqa: E402
from helixdyn.contact.grid import contact_grid, positions  # noqa: E402
from helixdyn.contact.model import cycle_mesh_periods  # noqa: E402
from helixdyn.gear.deviations import separation  # noqa: E402
from helixdyn.pipeline import run_ltca  # noqa: E402

HUNTING = ROOT / "tests" / "data" / "hunting_23_57.toml"


def median_time(function, repeat: int = 7) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        function()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def old_separation(base: str):
    """`separation` of the deviations module at commit `base`, loaded inside the helixdyn.gear package."""
    try:
        text = subprocess.run(["git", "-C", str(ROOT), "show", f"{base}:src/helixdyn/gear/deviations.py"],
                              capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    path = Path(tempfile.mkdtemp()) / "deviations_base.py"
    path.write_text(text)
    spec = importlib.util.spec_from_file_location("helixdyn.gear._deviations_base", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module.separation


def grid_of(case, errors):
    pair, model = case.pair, case.ltca.model
    periods = cycle_mesh_periods(pair, errors, model.cycle)
    return contact_grid(pair, positions(pair, model.positions_per_mesh, periods), model.points_per_line)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", default="2860115", help="commit of the baseline separation (default 2860115)")
    args = parser.parse_args()
    old = old_separation(args.base)
    print(f"(a) separation of the shape-based cases, this code / {args.base}")
    for name, errors in (("yuan2018", "short"), ("yuan2018", "long"), (str(HUNTING), "iso6")):
        case = load_case(name)
        es = case.errors(errors)
        grid = grid_of(case, es)
        new = median_time(lambda: separation(case.pair, grid, es), 5 if grid.shape[0] > 10000 else 9)
        line = f"    {case.name} {errors}: {grid.shape[0]} positions, {new * 1e3:.2f} ms"
        if old is not None:
            base = median_time(lambda: old(case.pair, grid, es), 5 if grid.shape[0] > 10000 else 9)
            line += f", base {base * 1e3:.2f} ms, ratio {new / base:.3f}"
        print(line)
    case = load_case("yuan2018_measured")
    measured, shapes = case.errors("measured"), case.errors("shapes")
    grid = grid_of(case, measured)
    tm = median_time(lambda: separation(case.pair, grid, measured))
    ts = median_time(lambda: separation(case.pair, grid, shapes))
    print(f"(b) separation, yuan2018_measured ({grid.shape[0]} positions): measured {tm * 1e3:.2f} ms, shapes "
          f"{ts * 1e3:.2f} ms, ratio {tm / ts:.2f}")
    run = {}
    for i in range(5):  # interleaved, the order turned each time: the machine's drift falls on both
        for name in ("measured", "shapes") if i % 2 == 0 else ("shapes", "measured"):
            t0 = time.perf_counter()
            run_ltca(case, errors=name)
            run.setdefault(name, []).append(time.perf_counter() - t0)
    a, b = statistics.median(run["measured"]), statistics.median(run["shapes"])
    print(f"(c) run_ltca, 640 positions x 7 torques: measured {a:.2f} s, shapes {b:.2f} s, ratio {a / b:.3f}")
    code = ("import time; t0 = time.perf_counter(); import pandas; t1 = time.perf_counter(); "
            "from helixdyn.measurement import read_measurement, example_measurement; t2 = time.perf_counter(); "
            "read_measurement(example_measurement('pinion')); read_measurement(example_measurement('wheel')); "
            "t3 = time.perf_counter(); import helixdyn; helixdyn.load_case('yuan2018_measured'); "
            "t4 = time.perf_counter(); print(f'{t1 - t0:.3f} {t3 - t2:.3f} {t4 - t3:.3f}')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={"PYTHONPATH": str(ROOT / "src")}).stdout.split()
    print(f"(d) fresh process: pandas import {float(out[0]):.2f} s, reading both example measurements "
          f"{float(out[1]):.2f} s, loading yuan2018_measured (reads them again) {float(out[2]):.2f} s")


if __name__ == "__main__":
    main()
