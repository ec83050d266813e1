"""Benchmark of the dynamics solvers on the yuan2018 system at 5000 r/min (a script, not a test).

    python bench/bench_dynamics.py [--markdown] [--out FILE]

Times (CPU time of this process, one BLAS thread, the best of a few calls), with the LTCA tables computed first
(not timed; analytic compliance):
- one harmonic-balance steady state, short-term error set (cycle = 2 mesh periods) and long-term set (one
  revolution), as `solve_harmonic_balance` runs it by default, and the Floquet stability check apart; floor: the
  FLOP count of SuperLU's factorisation and solve of every harmonic's D_n plus the dense mesh balance (a real
  2(H+1) LU) at the dgemm rate measured in the same run; peer of the short-term points: a plain scipy harmonic
  balance (`spsolve` per harmonic, the same mesh balance);
- Newmark average acceleration per time step (rank-one Sherman–Morrison update), with its set-up and the loop
  alone, against a straightforward Newmark that assembles K(t) and re-solves the full sparse system every step;
  floor: the traffic of the step matrix at the copy bandwidth of its size, measured in the same run;
- a full periodic Newmark run (static start → periodic state to 1e-6 → one recorded period), its peer the same
  run without extrapolation;
- the per-harmonic solve of D_n: sparse LU (SuperLU) against a dense LU (LAPACK), to justify the choice.

The rows are written to bench/measurements/dynamics/<UTC time>.json with the machine, the load, the commit and the
rates; docs/benchmarks.md's table ``benchmarks-dynamics`` is rendered from the newest file
(``python docs/doctables.py --write benchmarks-dynamics``).
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np
from timing import best, best_noise, dgemm_rate, write_measurements

ROWS: list[dict] = []


def build(case, ltca, errors, torque, speed=5000.0):
    from helixdyn.dynamics.equations import DynamicSystem
    from helixdyn.pipeline import system_model
    from helixdyn.system.excitation import MeshExcitation
    model = system_model(case, torque)
    return DynamicSystem.build(model, MeshExcitation.from_ltca(ltca[errors], torque), speed)


def cpu_times(fn, repeat):
    """(CPU times [s] of `repeat` calls of `fn`, the last result)."""
    times, out = [], None
    for _ in range(repeat):
        t = time.process_time()
        out = fn()
        times.append(time.process_time() - t)
    return times, out


def record(key, what, unit, measured, floor, bound, noise, peer=None, peer_name="", target=None, clock="cpu"):
    """One row of the measurements file (see bench/bench_floors.py's rows; `noise`: the relative noise of the
    best-of timing in this run, `key`: the row's name for the regression view)."""
    ROWS.append(dict(key=key, what=what, unit=unit, clock=clock, measured=measured, floor=floor, bound=bound,
                     spread=noise, peer=peer, peer_name=peer_name, target=target))


def hb_floor(s, H):
    """FLOPs of SuperLU's factorisation and solve of D_n for n = 1..H and of the dense mesh balance."""
    from bench_floors import lu_flops

    from helixdyn.dynamics.mesh_balance import DENSE_HARMONICS
    w0 = s.fundamental
    lu = sum(lu_flops(s.K_mean - (n * w0) ** 2 * s.M + 1j * n * w0 * s.C_total) for n in range(1, H + 1))
    m = 2 * (H + 1)
    return lu + (2.0 * m ** 3 / 3 + 2.0 * m * m if H <= DENSE_HARMONICS else 0.0)


def hb_rows(case, ltca, flops):
    import floors_sweep

    from helixdyn.dynamics.floquet import stability_summary
    from helixdyn.dynamics.harmonic_balance import solve_harmonic_balance
    for es in ("short", "long"):
        for torque in (300.0, 2500.0):
            s = build(case, ltca, es, torque)
            rep = 7 if es == "short" else 3
            times, r = cpu_times(lambda: solve_harmonic_balance(s, stability=False), rep)
            H = int(r.settings["harmonics"])
            work = hb_floor(s, H)
            peer, name = None, "none run (a plain scipy balance of this H: see the short-term rows)"
            if es == "short":
                peer, diff = floors_sweep.hb_peer(s, H, 1e3 * min(times))
                name = f"scipy `spsolve` per harmonic, the same mesh balance (DTE harmonics within {diff:.0e})"
            record(f"hb-{es}-{torque:g}", f"harmonic-balance steady state, {es}-term set, {torque:g} N m (H = {H}, "
                                          f"{s.n_free} free DOF), no Floquet", "ms", 1e3 * min(times),
                   1e3 * work / flops, f"SuperLU FLOPs of every D_n and the dense mesh balance ({work / 1e6:.3g} "
                                       "MFLOP) at dgemm rate", best_noise(times), peer, name,
                   "< 20 ms" if es == "short" else "< 500 ms")
            times, st = cpu_times(lambda: stability_summary(s), rep)
            m, steps = 2 * st["modes"], st["steps_per_period"]
            record(f"floquet-{es}-{torque:g}", f"Floquet multipliers of that point ({st['modes']} modes ≤ "
                                               f"{st['max_frequency_Hz']:.0f} Hz, {steps} steps), largest "
                                               f"multiplier modulus {st['floquet_max_abs']:.4f}", "ms",
                   1e3 * min(times),
                   1e3 * steps * 2.0 * m ** 3 / flops, f"one dense {m} × {m} product per step at dgemm rate",
                   best_noise(times))


def newmark_rows(case, ltca, flops):
    from bench_floors import bandwidth_at

    from helixdyn.dynamics.newmark import integrate_newmark, integrate_newmark_direct
    s = build(case, ltca, "short", 2500.0)
    n, N, steps, steps_d = s.n_free, 256, 4000, 60  # 256 steps per cycle = 128 per mesh period
    traffic = 8.0 * n * (2 * n + 3)
    step_floor = 1e6 * traffic / bandwidth_at(traffic)
    bound = f"traffic of the {traffic / 1e3:.0f} kB step matrix at the copy bandwidth of that size"
    times, rn = cpu_times(lambda: integrate_newmark(s, steps_per_period=N, duration=steps * s.period_time / N), 3)
    loop = [integrate_newmark(s, steps_per_period=N, duration=steps * s.period_time / N).convergence["step_time_us"]
            for _ in range(3)]
    direct, _ = cpu_times(lambda: integrate_newmark_direct(s, steps_d, steps_per_period=N), 2)
    us_d = 1e6 * min(direct) / steps_d
    record("newmark-step", f"Newmark step, Sherman–Morrison ({n} free DOF, set-up amortised over {steps} steps)", "µs",
           1e6 * min(times) / steps, step_floor, bound, best_noise(times), us_d,
           "a straightforward Newmark (K(t) assembled, sparse LU re-solve every step)", "< 50 µs")
    record("newmark-loop", "Newmark step, the loop alone (wall, as `integrate_newmark` times it)", "µs", min(loop),
           step_floor, bound, best_noise(loop), clock="wall")
    times, per = cpu_times(lambda: integrate_newmark(s, steps_per_mesh=128), 2)
    nox_t, nox = cpu_times(lambda: integrate_newmark(s, steps_per_mesh=128, extrapolate=0), 1)
    c = per.convergence
    record("newmark-periodic", f"Newmark periodic run, short-term 2500 N m, 128 steps per mesh period: "
                               f"{c['periods_to_converge']} periods to {c['tolerance']:g} ({c['extrapolations']} "
                               f"extrapolations), {c['steps']} steps", "ms", 1e3 * min(times),
           1e-3 * c["steps"] * step_floor, "its steps at the step's floor", best_noise(times), 1e3 * min(nox_t),
           f"the same without extrapolation ({nox.convergence['periods_to_converge']} periods)")
    return s


def dn_row(s, flops):
    import scipy.linalg as sla
    import scipy.sparse.linalg as spla
    from bench_floors import lu_flops
    w = 10 * s.fundamental
    D = (s.K_mean - w * w * s.M + 1j * w * s.C_total).tocsc()
    V = s.V.astype(complex)
    sparse, _ = cpu_times(lambda: spla.splu(D, permc_spec="MMD_AT_PLUS_A").solve(V), 20)
    Dd = D.toarray()
    dense, _ = cpu_times(lambda: sla.lu_solve(sla.lu_factor(Dd, check_finite=False), V, check_finite=False), 5)
    record("dn-lu", f"one D_n factor + solve at the 10th harmonic, sparse LU (SuperLU, {s.n_free} free DOF)", "ms",
           1e3 * min(sparse), 1e3 * lu_flops(D) / flops, "SuperLU's FLOPs (its own fill) at dgemm rate",
           best_noise(sparse), 1e3 * min(dense), "a dense LU (LAPACK `lu_factor` + `lu_solve`)")


def print_rows(markdown):
    if markdown:
        print("| measurement | value | floor | unit | peer |\n|---|---|---|---|---|")
    for r in ROWS:
        peer = "" if r["peer"] is None else f"{r['peer_name']}: {r['peer']:.3g}"
        if markdown:
            print(f"| {r['what']} | {r['measured']:.3g} | {r['floor']:.3g} | {r['unit']} | {peer} |")
        else:
            print(f"{r['what']:<110} {r['measured']:10.3g} {r['unit']:<3} floor {r['floor']:.3g}  {peer}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--out", default=None, help="measurements file (default bench/measurements/dynamics/<UTC "
                                                "time>.json)")
    args = ap.parse_args(argv)
    from helixdyn.case import load_case
    from helixdyn.pipeline import run_ltca
    from helixdyn.threads import single_blas_thread

    load0 = os.getloadavg()[0]
    flops = dgemm_rate()
    case = load_case("yuan2018")
    ltca = {es: run_ltca(case, torques=[300.0, 2500.0], errors=es) for es in ("short", "long")}
    with single_blas_thread():
        hb_rows(case, ltca, flops)
        s = newmark_rows(case, ltca, flops)
        dn_row(s, flops)
        # calibration of this machine at this moment: the step's dense product
        A = np.random.default_rng(0).random((s.n_free, 2 * s.n_free))
        xv = np.random.default_rng(1).random(2 * s.n_free)
        t_mv, _ = best(lambda: [A @ xv for _ in range(2000)], 3, clock=time.process_time)
    print_rows(args.markdown)
    print(f"calibration: one {s.n_free}×{2 * s.n_free} matrix–vector product (1 thread) {1e6 * t_mv / 2000:.3g} µs")
    path = write_measurements("dynamics", dict(load0=load0, dgemm_GFLOPs=flops / 1e9, rows=ROWS), args.out)
    print(f"load average before {load0:.2f} / after {os.getloadavg()[0]:.2f} (1 min), {os.cpu_count()} CPUs; "
          f"wrote {path}")


if __name__ == "__main__":
    main()
