"""Benchmark of the LTCA coupled to the system's deflection against the uncoupled LTCA (a script, not a test).

    python bench/bench_deflection.py [--repeat N]

Times `run_ltca` with and without ``system_deflection`` on the same case, interleaved and best of N (the machine
is shared: ratios within one run compare, absolute times do not), for the paper case yuan2018 (its 7 short-term
torques, coupled on purpose: the built-in case runs without), the example case (helixdyn init: 736 positions
over a pinion revolution, 3 torques) and an overhung pinion of large deflection (the case of
tests/deflection/test_deflection_iteration.py). Prints per case the wall times, their ratio, the contact solves and the
LTCA iterations per torque.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "deflection"))

from deflection_cases import OVERHUNG, coupled_case  # noqa: E402

import helixdyn  # noqa: E402
from helixdyn.pipeline import run_ltca  # noqa: E402


def cases():
    yield "yuan2018, short, 7 torques", helixdyn.load_case("yuan2018").with_settings(system_deflection=True)
    yield "example (init), 736 positions x 3", helixdyn.load_case("example")
    yield "overhung pinion, helical 15 deg", coupled_case(**OVERHUNG)


def timed(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    for label, case in cases():
        run_ltca(case)  # warm-up: imports, face tables
        pairs = []
        for _ in range(args.repeat):  # interleaved: the two see the same machine load
            tu, _ = timed(lambda: run_ltca(case, system_deflection=False), 1)
            tc, ds = timed(lambda: run_ltca(case), 1)
            pairs.append((tu, tc))
        tu, tc = (min(p[i] for p in pairs) for i in (0, 1))
        ratio = np.median([c / u for u, c in pairs])
        its = ds.coupling_iterations.values
        print(f"{label}: uncoupled {tu:.3f} s, coupled {tc:.3f} s, ratio best {tc / tu:.2f}, median {ratio:.2f}; "
              f"LTCA iterations per torque {its.tolist()}; misalignment from the system "
              f"{np.round(ds.system_misalignment.values * 1e6, 3).tolist()} um")


if __name__ == "__main__":
    main()
