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
      measurements behind ``BLOCK_THRESHOLD`` and ``CHORD_THRESHOLD`` in contact/solver.py), on the rigid gear
      body (``gear_body = "rigid"``: λ block diagonal by tooth pair, where the blocked path applies).
``--markdown`` prints the rows as the table of docs/ltca.md. Rows (a) to (d) are written, each with its floor (one
``cho_factor`` of the same n, timed interleaved, per solve) and its peer where one exists (quadprog on the pure
QP, ``pip install -e ".[bench]"``), to bench/measurements/ltca/<UTC time>.json with the machine, the load, the
commit and the dgemm rate; docs/benchmarks.md's table ``benchmarks-ltca`` is rendered from the newest
(``python docs/doctables.py --write benchmarks-ltca``).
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
from timing import best_noise, dgemm_rate, spread, write_measurements

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from helixdyn.case import load_case  # noqa: E402
from helixdyn.contact import solver as solver_module  # noqa: E402
from helixdyn.contact.compliance import make_compliance  # noqa: E402
from helixdyn.contact.grid import contact_grid  # noqa: E402
from helixdyn.contact.ltca import describe_estimate, estimate_ltca, mesh_force  # noqa: E402
from helixdyn.contact.positions import PositionBuilder, ltca_workers  # noqa: E402
from helixdyn.contact.solver import rigid_guess, solve_contact  # noqa: E402
from helixdyn.errors import ConvergenceError  # noqa: E402
from helixdyn.gear.deviations import separation  # noqa: E402
from helixdyn.pipeline import run_ltca  # noqa: E402
from helixdyn.threads import single_blas_thread  # noqa: E402

HUNTING = ROOT / "tests" / "data" / "hunting_23_57.toml"
ROWS: list[tuple] = []
RECORDS: list[dict] = []  # the rows of the measurements file (bench/measurements/ltca/)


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
    return tuple(min(ts) for ts in batch_times([fn, ref], rounds, number))


def round_robin(fns, rounds: int, number: int | None = None):
    """Best batch time of each of `fns`, interleaved (see `interleaved`)."""
    return [min(ts) for ts in batch_times(fns, rounds, number)]


def batch_times(fns, rounds: int, number: int | None = None):
    """Every batch's time per call of each of `fns` over `rounds` alternating batches."""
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
    return times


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


def record(key, what, unit, measured, floor, bound, spread, peer=None, peer_name="", target=None):
    """One row of the measurements file: `measured` and its `floor` (and the peer's time) in `unit`, wall time
    (``time.perf_counter``, as `run_ltca`'s ``solve_seconds``), the row's relative `spread` over its repeats (its
    noise in this run), `key` the row's name for the regression view."""
    RECORDS.append(dict(key=key, what=what, unit=unit, clock="wall", measured=measured, floor=floor, bound=bound,
                        spread=spread, peer=peer, peer_name=peer_name, target=target))


def cholesky_floor(n: int) -> str:
    """The bound of a single solve's floor."""
    return f"one `scipy.linalg.cho_factor` of n = {n}, 1 BLAS thread, timed interleaved"


def position(case, slices, phase=0.37, body=True):
    """The problems of two neighbouring positions (the second warm-started from the first); ``body`` False: the
    rigid gear body, whose λ is block diagonal by tooth pair (what the blocked factorisation needs)."""
    pair = case.pair
    grid = contact_grid(pair, np.array([(phase - 1 / 32) * pair.mesh_angle, phase * pair.mesh_angle]), slices)
    eps = separation(pair, grid, case.errors("short"))
    comp = make_compliance(pair, case.ltca.model.compliance, case.ltca.model.face_coupling, body=body)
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
    for slices, target, grid in ((case.ltca.model.points_per_line, 8.0, "default"), (220, 2.5, "fine")):
        prev, pm = position(case, slices)
        n = pm.separation.size
        a = spd(n)
        for torque in (500.0, 1500.0):
            force = mesh_force(case.pair, torque)
            blocks = pm.line
            try:
                psol = solve_contact(prev.flexibility, prev.separation, prev.local, force, blocks=prev.line)
                guess = warm_guess(prev, psol, pm, force)
                cold = solve_contact(pm.flexibility, pm.separation, pm.local, force, blocks=blocks)
                warm = solve_contact(pm.flexibility, pm.separation, pm.local, force, guess, blocks=blocks)
            except ConvergenceError as error:  # a row that fails is written as failed, with the solver's message
                print(f"(a) n={n} T={torque:g}: {error}", flush=True)
                for start in ("cold", "warm"):
                    record(f"contact-{grid}-{start}-{torque:g}", f"one contact solve, yuan2018 {grid} grid (n = {n}), "
                           f"{torque:g} N m, {start} (row (a)): failed, {error}", "ms", None, None, "", 0.0)
                continue
            with single_blas_thread():
                cold_t = batch_times([lambda: solve_contact(pm.flexibility, pm.separation, pm.local, force,
                                                            blocks=blocks),
                                      lambda: scipy.linalg.cho_factor(a)], rounds)
                warm_t = batch_times([lambda: solve_contact(pm.flexibility, pm.separation, pm.local, force, guess,
                                                            blocks=blocks),
                                      lambda: scipy.linalg.cho_factor(a)], rounds)
            (tc, tr), (tw, tr2) = (map(min, cold_t), map(min, warm_t))
            loaded = int(cold.loaded.sum())
            row(f"(a) n={n} T={torque:g} ({loaded} loaded) cold, {cold.iterations} it", tc, f"{target:g}x",
                tc / tr)
            row(f"(a) n={n} T={torque:g} warm as run_ltca, {warm.iterations} it", tw, f"{target:g}x", tw / tr2)
            for start, times, sol in (("cold", cold_t, cold), ("warm", warm_t, warm)):
                how = "warm-started as `run_ltca` does" if start == "warm" else "cold (rigid water-filling start)"
                record(f"contact-{grid}-{start}-{torque:g}",
                       f"one contact solve, yuan2018 {grid} grid (n = {n}, {loaded} loaded), {torque:g} N m, {how}, "
                       f"{sol.iterations} iterations (row (a))", "ms", 1e3 * min(times[0]), 1e3 * min(times[1]),
                       cholesky_floor(n), best_noise(times[0]), target=f"< {target:g} × the floor")
            row(f"(a) baseline cho_factor {n}x{n}, 1 BLAS thread", tr, None, 1.0)
    pure_qp(case, rounds)


def pure_qp(case, rounds):
    """The contact problem without the local approach (the pure QP min ½ Fᵀ λ F + εᵀ F, ΣF = P, F ≥ 0) solved
    cold by `solve_contact` and by quadprog (Goldfarb–Idnani, when installed: ``pip install -e ".[bench]"``)."""
    _, pm = position(case, case.ltca.model.points_per_line)
    n, force = pm.separation.size, mesh_force(case.pair, 1500.0)
    lam, eps, a = pm.flexibility, pm.separation, spd(pm.separation.size)
    ours = solve_contact(lam, eps, None, force, blocks=pm.line)
    fns = [lambda: solve_contact(lam, eps, None, force, blocks=pm.line), lambda: scipy.linalg.cho_factor(a)]
    try:
        import quadprog
    except ImportError:
        quadprog = None
    if quadprog is not None:  # F = P f, scaled by P times λ's mean diagonal: G = λ / d, a = -ε / (P d)
        d = float(np.mean(np.diag(lam)))
        G, q = np.ascontiguousarray((lam + lam.T) / (2 * d)), -eps / (force * d)
        C, b = np.hstack([np.ones((n, 1)), np.eye(n)]), np.concatenate([[1.0], np.zeros(n)])
        fns.append(lambda: quadprog.solve_qp(G, q, C, b, 1))
        diff = float(np.max(np.abs(force * fns[-1]()[0] - ours.load)) / force)
    with single_blas_thread():
        times = batch_times(fns, rounds)
    t, tr = min(times[0]), min(times[1])
    row(f"(a) pure QP n={n} T=1500 cold, {ours.iterations} it", t, None, t / tr)
    peer, name = None, "none run (quadprog not installed)"
    if quadprog is not None:
        peer, name = 1e3 * min(times[2]), f"quadprog `solve_qp` (dense, cold), loads within {diff:.0e} P of ours"
        row(f"(a) pure QP n={n} T=1500 by quadprog", min(times[2]), None, min(times[2]) / tr)
    record("contact-pure-qp", f"one contact solve without the local approach (the pure QP), yuan2018 default grid "
                              f"(n = {n}), 1500 N m, cold, {ours.iterations} iterations", "ms", 1e3 * t, 1e3 * tr,
           cholesky_floor(n), best_noise(times[0]), peer, name)


def runs(case, repeat, rounds, quick=False):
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
    record("ltca-short", f"default short-term set, solve only (`solve_seconds` of `run_ltca(yuan2018)`: "
                         f"{ds.sizes['pinion_angle']} positions × {ds.sizes['torque']} torques, {workers} process(es), "
                         f"median of {repeat}; the whole call {cpu_b:.3f} s CPU; row (b))", "ms", 1e3 * med,
           1e3 * solves * tref,
           f"{solves} `cho_factor`s of the mean n = {n_mean:.0f}, 1 BLAS thread", spread(solve), target="< 300 ms")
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
    n_long = float(np.isfinite(ds.separation.values).sum(axis=(1, 2)).mean())
    with single_blas_thread():
        ref = spd(int(round(n_long)))
        _, tref = interleaved(lambda: None, lambda: scipy.linalg.cho_factor(ref), rounds)
    record("ltca-long", f"long-term set, solve only (`solve_seconds` of `run_ltca(yuan2018, errors='long')`: "
                        f"{ds.sizes['pinion_angle']} positions × {ds.sizes['torque']} torques, "
                        f"{ltca_workers(solves)} process(es), median of {repeat}; {cpu_c:.2f} s CPU; row (c))", "s",
           statistics.median(longs), solves * tref, f"{solves} `cho_factor`s of the mean n = {n_long:.0f}, 1 BLAS "
                                                    "thread", spread(longs))
    if quick:  # the whole process is a row of bench/bench_commands.py
        return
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
        record("ltca-stalls", "10 × `run_ltca(yuan2018)` beside one busy process: the slowest run (row (d))", "s",
               max(times), med, "the median run of the same 10 (a run without a stall)", 0.0,
               target="< 2 × the floor")
        _, pm = position(case, 220)
        force = mesh_force(case.pair, 1500.0)
        out = {}
        try:
            solve_contact(pm.flexibility, pm.separation, pm.local, force, blocks=pm.line)
        except ConvergenceError as error:
            print(f"(d) n={pm.separation.size}: {error}", flush=True)
            return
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
    """Blocked vs unblocked and chord vs Newton by size, cold solves at 1500 N m (one BLAS thread), on the rigid
    gear body: the elastic body couples every tooth pair, and `solve_contact` factorises per block only where λ is
    block diagonal (otherwise every variant would be the unblocked one)."""
    force = mesh_force(case.pair, 1500.0)
    saved = solver_module.BLOCK_THRESHOLD, solver_module.CHORD_THRESHOLD
    try:
        for slices in (40, 80, 150, 220, 400):
            _, pm = position(case, slices, body=False)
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
    ap.add_argument("--out", type=Path, default=None,
                    help="measurements file (default bench/measurements/ltca/<UTC time>.json, rendered by "
                         "`python docs/doctables.py --write benchmarks-ltca`)")
    args = ap.parse_args(argv)
    rounds, repeat = (9, 3) if args.quick else (31, 5)
    case = load_case("yuan2018")
    start_load, load0, dgemm = load(), os.getloadavg()[0], dgemm_rate()
    print(f"helixdyn LTCA benchmark — {os.cpu_count()} CPUs ({len(os.sched_getaffinity(0))} usable), "
          f"numpy {np.__version__}, scipy {scipy.__version__}")
    print(f"BLAS: {blas_description()}; contact solves run with 1 BLAS thread; "
          f"run_ltca processes: {ltca_workers(10**6)} for large jobs")
    print(f"load average (1/5/15 min) at start: {start_load}")
    print(f"{'row':60s} {'time':>12s} {'target':>9s} {'ratio':>8s}")
    single_solves(case, rounds)
    runs(case, repeat, rounds, args.quick)
    if not args.skip_stalls:
        stalls(case)
    if args.thresholds:
        thresholds(case, rounds)
    if args.hunting:
        hunting()
    print(f"load average at end: {load()}")
    print("ratio: x one scipy.linalg.cho_factor of the same n, interleaved in the same run (best batches)")
    path = write_measurements("ltca", dict(load0=load0, dgemm_GFLOPs=dgemm / 1e9, quick=args.quick,
                                           rounds=rounds, repeat=repeat, rows=RECORDS), args.out)
    print(f"wrote {path}")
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
