"""LTCA timing benchmark as users run it (a script, not a test): ``python bench/bench_ltca.py [options]``.

Every figure is printed with the BLAS library, the thread counts and the machine load (os.getloadavg before
and after), and single solves are given as a ratio to ``scipy.linalg.cho_factor`` of a matrix of the same n
timed interleaved with them, so figures from a busy or a different machine can be compared.

Rows (targets on 2 cores, issue #13 / #11):
  (a) one position, default grid (~58 points) and ~320 points: ``solve_contact`` cold (as at the start of a
      warm-start chain) and warm as ``run_ltca`` starts it (water-filling with the previous position's secant
      stiffnesses carried along the contact lines); targets 8x and 2.5x one cho_factor;
  (b) the default run (short-term set, auto cycle: 64 positions x 7 torques), ``solve_seconds``; target 0.3 s;
      and per solve, x cho_factor of the mean point count;
  (c) long-term set, one revolution (640 x 7), ``run_ltca``, and ``helixdyn ltca --errors long --no-figures``
      as a whole process; target 4 s;
  (d) stalls: 10 repeated ``run_ltca`` (default run) beside one competing busy process: max / median, target
      2; and one ~320-point solve with 2 BLAS threads against 1 thread beside the same busy process;
  --hunting: the hunting cycle of tests/data/hunting_23_57.toml (errors on both gears, 41952 positions x 3
      torques), estimate printed first, target 120 s (takes ~1-2 minutes);
  --thresholds: blocked against unblocked factorisation and chord against Newton steps by problem size (the
      measurements behind ``BLOCK_THRESHOLD`` and ``CHORD_THRESHOLD`` in contact/solver.py).
``--markdown`` prints the rows as the table of docs/ltca.md.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import scipy.linalg
from threadpoolctl import threadpool_info, threadpool_limits

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from helixdyn.case import load_case  # noqa: E402
from helixdyn.contact import solver as solver_module  # noqa: E402
from helixdyn.contact.compliance import make_compliance  # noqa: E402
from helixdyn.contact.grid import contact_grid  # noqa: E402
from helixdyn.contact.ltca import describe_estimate, estimate_ltca, mesh_force  # noqa: E402
from helixdyn.contact.positions import PositionBuilder, ltca_workers  # noqa: E402
from helixdyn.contact.solver import rigid_guess, solve_contact  # noqa: E402
from helixdyn.gear.deviations import separation  # noqa: E402
from helixdyn.pipeline import run_ltca  # noqa: E402
from helixdyn.threads import single_blas_thread  # noqa: E402

HUNTING = ROOT / "tests" / "data" / "hunting_23_57.toml"
ROWS: list[tuple] = []


def load() -> str:
    return "/".join(f"{v:.2f}" for v in os.getloadavg())


def blas_description() -> str:
    libs = [f"{i['internal_api']} {i['version']} ({i['prefix']}, {i['num_threads']} threads by default)"
            for i in threadpool_info() if i["user_api"] == "blas"]
    return "; ".join(libs) or "no BLAS found by threadpoolctl"


def spd(n: int, seed: int = 0) -> np.ndarray:
    a = np.random.default_rng(seed).normal(size=(n, n))
    return a @ a.T / n + np.eye(n)


def interleaved(fn, ref, rounds: int, number: int | None = None):
    """Best time of fn and of ref over `rounds` alternating batches (load changes hit both alike; the best batch
    is the least disturbed one on a shared machine). Batches last ~1 ms each unless `number` is given, so that
    both are equally likely to be preempted."""
    return tuple(round_robin([fn, ref], rounds, number))


def round_robin(fns, rounds: int, number: int | None = None):
    numbers = []
    for f in fns:
        t = time.perf_counter()
        f()
        f()
        single = (time.perf_counter() - t) / 2
        numbers.append(number or max(1, min(1000, round(1e-3 / max(single, 1e-7)))))
    times = [[] for _ in fns]
    for _ in range(rounds):
        for f, k, ts in zip(fns, numbers, times):
            t = time.perf_counter()
            for _ in range(k):
                f()
            ts.append((time.perf_counter() - t) / k)
    return [min(ts) for ts in times]


def cpu() -> float:
    """CPU seconds of this process and its waited-for children (forked LTCA workers, the CLI subprocess)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def row(name, seconds, target=None, ratio=None, note=""):
    ROWS.append((name, seconds, target, ratio, note))
    tt = f"{seconds * 1e3:9.3f} ms" if seconds < 1 else f"{seconds:9.3f} s "
    if target is None or isinstance(target, str):
        tg = target or ""
    else:
        tg = f"{target * 1e3:g} ms" if target < 1 else f"{target:g} s"
    rs = "" if ratio is None else f"{ratio:8.2f}"
    print(f"{name:60s} {tt:>12s} {tg:>9s} {rs:>8s} {note}", flush=True)


def position(case, slices, phase=0.37):
    pair = case.pair
    grid = contact_grid(pair, np.array([(phase - 1 / 32) * pair.mesh_angle, phase * pair.mesh_angle]), slices)
    eps = separation(pair, grid, case.errors("short"))
    comp = make_compliance(pair, case.ltca.model.compliance, case.ltca.model.face_coupling)
    b = PositionBuilder(pair, grid, eps, comp, case.ltca.model.local_contact)
    return b.model(0), b.model(1)


def warm_guess(prev, prev_sol, pm, force):
    """The warm start of run_ltca: previous secant stiffnesses carried by (engagement, face slice)."""
    order = np.argsort(prev.ids)
    ids = prev.ids[order]
    pos = np.searchsorted(ids, pm.ids).clip(0, ids.size - 1)
    match = ids[pos] == pm.ids
    loaded = prev_sol.load > 0
    secant = np.zeros(prev_sol.load.size)
    secant[loaded] = prev_sol.load[loaded] / (prev_sol.approach - prev.separation[loaded])
    carried = secant[order][pos]
    return rigid_guess(pm.flexibility, pm.separation, force, np.where(match & (carried > 0), carried,
                                                                      pm.stiffness))


def single_solves(case, rounds):
    for slices, target in ((case.ltca.model.points_per_line, 8.0), (220, 2.5)):
        prev, pm = position(case, slices)
        n = pm.separation.size
        a = spd(n)
        for torque in (500.0, 1500.0):
            force = mesh_force(case.pair, torque)
            blocks = pm.line
            psol = solve_contact(prev.flexibility, prev.separation, prev.local, force, blocks=prev.line)
            guess = warm_guess(prev, psol, pm, force)
            cold = solve_contact(pm.flexibility, pm.separation, pm.local, force, blocks=blocks)
            warm = solve_contact(pm.flexibility, pm.separation, pm.local, force, guess, blocks=blocks)
            with single_blas_thread():
                tc, tr = interleaved(lambda: solve_contact(pm.flexibility, pm.separation, pm.local, force,
                                                           blocks=blocks),
                                     lambda: scipy.linalg.cho_factor(a), rounds)
                tw, tr2 = interleaved(lambda: solve_contact(pm.flexibility, pm.separation, pm.local, force, guess,
                                                            blocks=blocks),
                                      lambda: scipy.linalg.cho_factor(a), rounds)
            loaded = int(cold.loaded.sum())
            row(f"(a) n={n} T={torque:g} ({loaded} loaded) cold, {cold.iterations} it", tc, f"{target:g}x",
                tc / tr)
            row(f"(a) n={n} T={torque:g} warm as run_ltca, {warm.iterations} it", tw, f"{target:g}x", tw / tr2)
        row(f"(a) baseline cho_factor {n}x{n}, 1 BLAS thread", tr, None, 1.0)


def runs(case, repeat, rounds):
    run_ltca(case, cycle="mesh", torques=(500,))  # imports and one-off caches
    times, solve = [], []
    c0 = cpu()
    for _ in range(repeat):
        t = time.perf_counter()
        ds = run_ltca(case)
        times.append(time.perf_counter() - t)
        solve.append(ds.attrs["solve_seconds"])
    cpu_b = (cpu() - c0) / repeat
    n_mean = float(np.isfinite(ds.separation.values).sum(axis=(1, 2)).mean())
    solves = ds.sizes["pinion_angle"] * ds.sizes["torque"]
    with single_blas_thread():
        ref = spd(int(round(n_mean)))
        _, tref = interleaved(lambda: None, lambda: scipy.linalg.cho_factor(ref), rounds)
    med = statistics.median(solve)
    workers = ltca_workers(solves)
    row(f"(b) default run: {ds.sizes['pinion_angle']} pos x {ds.sizes['torque']} T, solve_seconds", med, 0.3,
        None, f"{workers} process(es), iterations {float(ds.solver_iterations.mean()):.2f}, whole call "
              f"{statistics.median(times):.3f} s wall / {cpu_b:.3f} s CPU")
    row(f"(b)   per solve, CPU time (x cho_factor n={n_mean:.0f})", cpu_b / solves, "8x", cpu_b / solves / tref,
        "all of run_ltca (build, warm start, solve, checks) / solves")
    longs = []
    c0 = cpu()
    for _ in range(repeat):
        ds = run_ltca(case, errors="long")
        longs.append(ds.attrs["solve_seconds"])
    cpu_c = (cpu() - c0) / repeat
    solves = ds.sizes["pinion_angle"] * ds.sizes["torque"]
    row(f"(c) long: {ds.sizes['pinion_angle']} pos x {ds.sizes['torque']} T, solve_seconds",
        statistics.median(longs), None, None, f"{ltca_workers(solves)} process(es), iterations "
                                              f"{float(ds.solver_iterations.mean()):.2f}, {cpu_c:.2f} s CPU")
    walls = []
    c0 = cpu()
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "helixdyn.cli", "ltca", "--errors", "long", "--no-figures", "--out",
                        str(Path(os.environ.get("TMPDIR", "/tmp")) / "bench_ltca_out")], check=True,
                       capture_output=True, env={**os.environ, "PYTHONPATH": str(ROOT / "src")})
        walls.append(time.perf_counter() - t)
    row("(c) helixdyn ltca --errors long --no-figures, whole process", statistics.median(walls), 4.0, None,
        f"{(cpu() - c0) / repeat:.2f} s CPU (all processes), load {load()}")


def stalls(case):
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.3)
        times = []
        for _ in range(10):
            t = time.perf_counter()
            run_ltca(case)
            times.append(time.perf_counter() - t)
        med = statistics.median(times)
        row("(d) 10 x run_ltca(default) beside a busy process: median", med, None, None, f"load {load()}")
        row("(d)   max / median (no stalls)", max(times), "2x", max(times) / med)
        _, pm = position(case, 220)
        force = mesh_force(case.pair, 1500.0)
        out = {}
        for threads in (1, 2):
            with threadpool_limits(threads, user_api="blas"):
                ts = []
                for _ in range(20):
                    t = time.perf_counter()
                    solve_contact(pm.flexibility, pm.separation, pm.local, force, blocks=pm.line)
                    ts.append(time.perf_counter() - t)
            out[threads] = ts
            row(f"(d) n={pm.separation.size} solve with {threads} BLAS thread(s) beside it: median",
                statistics.median(ts), None, None, f"max {max(ts) * 1e3:.1f} ms")
    finally:
        busy.kill()
        busy.wait()


def hunting():
    case = load_case(HUNTING)
    t = time.perf_counter()
    est = estimate_ltca(case)
    print(describe_estimate(est), f"[estimate took {time.perf_counter() - t:.2f} s]", flush=True)
    t, c0 = time.perf_counter(), cpu()
    ds = run_ltca(case)
    wall = time.perf_counter() - t
    row(f"(e) hunting cycle z 23/57: {ds.sizes['pinion_angle']} pos x {ds.sizes['torque']} T", wall, 120.0, None,
        f"estimate {est['seconds']:.0f} s, {est['workers']} processes, {cpu() - c0:.0f} s CPU, max residual "
        f"{float(ds.complementarity_residual.max()):.1e}, load {load()}")


def thresholds(case, rounds):
    """Blocked vs unblocked and chord vs Newton by size, cold solves at 1500 N m (one BLAS thread)."""
    force = mesh_force(case.pair, 1500.0)
    saved = solver_module.BLOCK_THRESHOLD, solver_module.CHORD_THRESHOLD
    try:
        for slices in (40, 80, 150, 220, 400):
            _, pm = position(case, slices)
            n = pm.separation.size
            variants = {"unblocked Newton": (10**9, 10**9), "blocked Newton": (0, 10**9),
                        "unblocked chord": (10**9, 0), "blocked chord": (0, 0)}

            def solve_with(block, chord):
                def f():
                    solver_module.BLOCK_THRESHOLD, solver_module.CHORD_THRESHOLD = block, chord
                    solve_contact(pm.flexibility, pm.separation, pm.local, force, blocks=pm.line)
                return f
            with single_blas_thread():
                best = round_robin([solve_with(*v) for v in variants.values()], rounds)
            res = dict(zip(variants, best))
            base = res["unblocked Newton"]
            print(f"(t) n={n:4d} (largest line {np.bincount(pm.line).max()}): "
                  + ", ".join(f"{k} {v * 1e3:.3f} ms ({v / base:.2f}x)" for k, v in res.items()), flush=True)
    finally:
        solver_module.BLOCK_THRESHOLD, solver_module.CHORD_THRESHOLD = saved


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    ap.add_argument("--hunting", action="store_true", help="also time the hunting cycle (1-2 minutes)")
    ap.add_argument("--thresholds", action="store_true", help="also measure the block and chord thresholds")
    ap.add_argument("--skip-stalls", action="store_true", help="do not start a competing busy process")
    ap.add_argument("--markdown", action="store_true", help="print the rows as a markdown table at the end")
    args = ap.parse_args(argv)
    rounds, repeat = (9, 3) if args.quick else (31, 5)
    case = load_case("yuan2018")
    start_load = load()
    print(f"helixdyn LTCA benchmark — {os.cpu_count()} CPUs ({len(os.sched_getaffinity(0))} usable), "
          f"numpy {np.__version__}, scipy {scipy.__version__}")
    print(f"BLAS: {blas_description()}; contact solves run with 1 BLAS thread; "
          f"run_ltca processes: {ltca_workers(10**6)} for large jobs")
    print(f"load average (1/5/15 min) at start: {start_load}")
    print(f"{'row':60s} {'time':>12s} {'target':>9s} {'ratio':>8s}")
    single_solves(case, rounds)
    runs(case, repeat, rounds)
    if not args.skip_stalls:
        stalls(case)
    if args.thresholds:
        thresholds(case, rounds)
    if args.hunting:
        hunting()
    print(f"load average at end: {load()}")
    print("ratio: x one scipy.linalg.cho_factor of the same n, interleaved in the same run (best batches)")
    if args.markdown:
        print("\n| row | time | target | ratio |\n|---|---|---|---|")
        for name, seconds, target, ratio, note in ROWS:
            t = f"{seconds * 1e3:.3g} ms" if seconds < 1 else f"{seconds:.3g} s"
            tg = "" if target is None else (target if isinstance(target, str) else
                                            (f"< {target * 1e3:g} ms" if target < 1 else f"< {target:g} s"))
            rs = "" if ratio is None else f"{ratio:.2f}"
            print(f"| {name[4:]}{' — ' + note if note else ''} | {t} | {tg} | {rs} |")


if __name__ == "__main__":
    main()
