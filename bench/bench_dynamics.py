"""Benchmark of the dynamics solvers on the yuan2018 system at 5000 r/min (a script, not a test).

    PYTHONPATH=src python bench/bench_dynamics.py [--markdown]

Times, with the LTCA tables computed first (not timed; analytic compliance):
- one harmonic-balance steady state, short-term error set (cycle = 2 mesh periods) and long-term set (one
  revolution), with and without the Floquet stability check;
- Newmark average acceleration per time step (rank-one Sherman–Morrison update) against a straightforward
  Newmark that assembles K(t) and re-solves the full sparse system every step, in the same run;
- a full periodic Newmark run (static start → periodic state to 1e-6 → one recorded period);
- the per-harmonic solve of D_n: sparse LU against dense LU (single-threaded BLAS), to justify the choice.

The machine is shared: the load average is printed before and after, and the ratios measured in the same run
are the figures to compare.
"""
from __future__ import annotations

import argparse
import os

import numpy as np
from timing import best


def build(case, ltca, errors, torque, speed=5000.0):
    from helixdyn.dynamics.equations import DynamicSystem
    from helixdyn.pipeline import system_model
    from helixdyn.system.excitation import MeshExcitation
    model = system_model(case, torque)
    return DynamicSystem.build(model, MeshExcitation.from_ltca(ltca[errors], torque), speed)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args(argv)
    import scipy.linalg as sla
    import scipy.sparse.linalg as spla

    from helixdyn.case import load_case
    from helixdyn.dynamics.floquet import stability_summary
    from helixdyn.dynamics.harmonic_balance import solve_harmonic_balance
    from helixdyn.dynamics.newmark import integrate_newmark, integrate_newmark_direct
    from helixdyn.pipeline import run_ltca
    from helixdyn.threads import single_blas_thread

    load0 = os.getloadavg()
    case = load_case("yuan2018")
    ltca = {es: run_ltca(case, torques=[300.0, 2500.0], errors=es) for es in ("short", "long")}
    rows = []

    def row(what, value, unit, note=""):
        rows.append((what, value, unit, note))

    for es in ("short", "long"):
        for torque in (300.0, 2500.0):
            s = build(case, ltca, es, torque)
            rep = 7 if es == "short" else 3
            t_hb, r = best(lambda: solve_harmonic_balance(s, stability=False), rep)
            t_fl, st = best(lambda: stability_summary(s), rep)
            row(f"HB steady state, {es}-term set, {torque:g} N m (H = {r.settings['harmonics']}, "
                f"{s.n_free} free DOF)", 1e3 * t_hb, "ms",
                "target < 20 ms" if es == "short" else "target < 500 ms")
            row(f"  + Floquet multipliers ({st['modes']} modes ≤ {st['max_frequency_Hz']:.0f} Hz, "
                f"{st['steps_per_period']} steps), max |λ| = {st['floquet_max_abs']:.4f}", 1e3 * t_fl, "ms")

    s = build(case, ltca, "short", 2500.0)
    N = 256  # steps per cycle = 128 per mesh period
    steps = 4000
    t_nm, rn = best(lambda: integrate_newmark(s, steps_per_period=N, duration=steps * s.period_time / N), 3)
    loop_us = rn.convergence["step_time_us"]
    steps_d = 60
    t_direct, _ = best(lambda: integrate_newmark_direct(s, steps_d, steps_per_period=N), 2)
    us_nm, us_d = 1e6 * t_nm / steps, 1e6 * t_direct / steps_d
    row(f"Newmark step, Sherman–Morrison ({s.n_free} free DOF, incl. setup amortised over {steps} steps)", us_nm,
        "µs", "target < 50 µs")
    row("  the step loop alone", loop_us, "µs")
    row("Newmark step, straightforward (assemble K(t), sparse LU re-solve every step)", us_d, "µs",
        f"ratio {us_d / us_nm:.0f}× slower")
    # calibration of this machine at this moment: the step's dense product and one small numpy call
    A = np.random.default_rng(0).random((s.n_free, 2 * s.n_free))
    xv = np.random.default_rng(1).random(2 * s.n_free)
    with single_blas_thread():
        t_mv, _ = best(lambda: [A @ xv for _ in range(2000)], 3)
    t_uf, _ = best(lambda: [np.multiply(xv, 2.0) for _ in range(2000)], 3)
    row(f"calibration: one {s.n_free}×{2 * s.n_free} matrix–vector product (1 thread)", 1e6 * t_mv / 2000, "µs",
        f"Newmark loop step = {loop_us / (1e6 * t_mv / 2000):.1f} of these")
    row("calibration: one small numpy call (2×408 multiply)", 1e6 * t_uf / 2000, "µs")
    t_per, per = best(lambda: integrate_newmark(s, steps_per_mesh=128), 2)
    c = per.convergence
    row(f"Newmark periodic run, short-term 2500 N m, 128 steps/mesh: {c['periods_to_converge']} periods to "
        f"{c['tolerance']:g} ({c['extrapolations']} extrapolations), {c['steps']} steps", 1e3 * t_per, "ms")
    t_nox, nox = best(lambda: integrate_newmark(s, steps_per_mesh=128, extrapolate=0), 1)
    row(f"  same without extrapolation: {nox.convergence['periods_to_converge']} periods", 1e3 * t_nox, "ms")

    # per-harmonic solve of D_n: sparse LU vs dense LU (single thread)
    w = 10 * s.fundamental
    D = (s.K_mean - w * w * s.M + 1j * w * s.C_total).tocsc()
    V = s.V.astype(complex)
    t_sp, _ = best(lambda: spla.splu(D, permc_spec="MMD_AT_PLUS_A").solve(V), 20)
    Dd = D.toarray()
    with single_blas_thread():
        t_de, _ = best(lambda: sla.lu_solve(sla.lu_factor(Dd, check_finite=False), V, check_finite=False), 5)
    row("one D_n factor + solve, sparse LU (SuperLU)", 1e3 * t_sp, "ms")
    row("one D_n factor + solve, dense LU (LAPACK, 1 thread)", 1e3 * t_de, "ms", f"ratio {t_de / t_sp:.1f}×")

    load1 = os.getloadavg()
    print(f"load average before {load0[0]:.2f} / after {load1[0]:.2f} (1 min), {os.cpu_count()} CPUs")
    if args.markdown:
        print("| measurement | value | unit | note |\n|---|---|---|---|")
        for what, v, u, note in rows:
            print(f"| {what} | {v:.3g} | {u} | {note} |")
    else:
        for what, v, u, note in rows:
            print(f"{what:<110} {v:10.3g} {u:<3} {note}")


if __name__ == "__main__":
    main()
