"""CPU time per speed point of the linear sweep: the sparse LU per harmonic against the poles of the first-order
form (`dynamics/reduced.py: state_space`), for the paper pair and a hunting pair, in the same run.

    python bench/bench_sweep_point.py [--speeds 24] [--repeat 3]

Rows: yuan2018 short-term set (2500 and 300 N m; H = 31, 47), the built-in 31/67 ``webbed_wheel`` with grade-6
errors (300 N m; a pinion-revolution cycle, H = 485), each by both paths, interleaved; per point the median CPU
time over the repeats, the ratio of the two paths in the same run, the automatic choice of `build_context`, the
largest relative difference of the sweep figures between the paths and the per-point ratio of each pair to the
paper case (issue #25's target for the 31/67 pair: within 2x).
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics

import numpy as np

CASES = (("yuan2018", "short", 2500.0), ("yuan2018", "short", 300.0), ("webbed_wheel", "grade6", 300.0))


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def main() -> None:
    from helixdyn.case import load_case
    from helixdyn.dynamics.run import operating_point
    from helixdyn.dynamics.sweep_point import build_context, solve_speeds
    from helixdyn.pipeline import run_ltca
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", type=int, default=24)
    parser.add_argument("--repeat", type=int, default=3)
    a = parser.parse_args()
    load0 = os.getloadavg()[0]
    rows = []
    for name, errors, torque in CASES:
        case = load_case(name)
        op = operating_point(case, torque, run_ltca(case, torques=[torque], errors=errors), speed_rpm=3000.0)
        lu, poles = build_context(op, state_space=False), build_context(op, state_space=True)
        speeds = np.linspace(1000.0, 10000.0, a.speeds if name == "yuan2018" else max(a.speeds // 4, 2))
        t_lu, t_poles = [], []
        for _ in range(a.repeat):
            c0 = _cpu()
            x = solve_speeds(lu, speeds)
            c1 = _cpu()
            y = solve_speeds(poles, speeds)
            c2 = _cpu()
            t_lu.append((c1 - c0) / speeds.size)
            t_poles.append((c2 - c1) / speeds.size)
        diff = max(float(np.max(np.abs(x[0][k] - y[0][k]) / np.abs(x[0][k]).max())) for k in x[0]
                   if np.abs(x[0][k]).max() > 0)
        auto = build_context(op).state_space
        best = statistics.median(t_poles if auto else t_lu)
        rows.append((f"{name} {torque:g} N m", lu.n, lu.harmonics, statistics.median(t_lu),
                     statistics.median(t_poles), statistics.median(p / q for p, q in zip(t_poles, t_lu)), auto,
                     diff, best))
    print(f"CPU per speed point, {a.repeat} interleaved repeats; load average {load0:.1f} before, "
          f"{os.getloadavg()[0]:.1f} after")
    print(f"{'pair':<24}{'DOFs':>5}{'H':>5}{'LU [ms]':>9}{'poles [ms]':>11}{'poles/LU':>9}{'auto':>7}"
          f"{'max diff':>10}{'/ paper':>9}")
    paper = rows[0][-1]
    for label, n, H, t1, t2, r, auto, diff, best in rows:
        print(f"{label:<24}{n:5d}{H:5d}{t1 * 1e3:9.1f}{t2 * 1e3:11.1f}{r:9.2f}{'poles' if auto else 'LU':>7}"
              f"{diff:10.1e}{best / paper:9.1f}")


if __name__ == "__main__":
    main()
