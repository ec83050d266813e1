"""Solver figures against their floor and a peer, measured in one run, written to a checked-in measurements file.

    python bench/bench_floors.py [--out bench/measurements/<date>.json] [--skip-ross]
    python bench/bench_floors.py --sweep-rows [fig8,pair,hb]   # re-measure these rows into the newest file

Measured in this run, on this machine, at this load (all CPU time, one BLAS thread):
- the machine's rates: single-thread dgemm [GFLOP/s] (500 × 500) and memory bandwidth [GB/s] (a copy of a 64 MB
  array: 128 MB of traffic);
- one harmonic-balance point (yuan2018 short-term set, 2500 N m, 5000 r/min, no Floquet; warm, on the chains with
  the compiled kernel, and by SuperLU per harmonic as by default); floor: the FLOP count
  of the sparse LU of every harmonic's D_n (SuperLU's own fill, L and U) plus its solves, at the dgemm rate;
- one Newmark step (same system, 256 steps per cycle), the loop alone; floor: the step's dense (n × 2n+3) product,
  either its FLOP count at the dgemm rate or its memory traffic at the bandwidth, whichever is larger (named);
- the sweep's and the user's rows of `floors_sweep` (the HB point's scipy peer, the Fig. 8 map, the 31/67 pair
  per point, Newmark as `--solver newmark` runs it);
- peers (ROSS 2.3, `pip install -e ".[bench]"`) on the comparable two-shaft rotor of bench/crosscheck_ross.py:
  Newmark per step (same step, same force, responses compared) and the modal analysis (12 modes).

docs/benchmarks.md's table ``benchmarks-floors`` is rendered from the newest file in bench/measurements/ by
docs/tables_benchmarks.py (`python docs/doctables.py --write benchmarks-floors`); a test keeps the two equal.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import time
from pathlib import Path

import floors_sweep
import numpy as np
from timing import best, dgemm_rate

HERE = Path(__file__).resolve().parent


def cpu_best(fn, repeat=5):
    """(shortest CPU time of `repeat` calls of `fn` [s], the last result)."""
    return best(fn, repeat, clock=time.process_time)


def bandwidth_at(nbytes, repeat=5):
    """Copy bandwidth [B/s] of an array of ``nbytes`` (read + write counted): DRAM for a large one, the cache for
    one that fits."""
    src = np.ones(max(int(nbytes) // 8, 1))
    dst = np.empty_like(src)
    count = max(1, int(2e8 // src.nbytes))
    t, _ = cpu_best(lambda: [np.copyto(dst, src) for _ in range(count)], repeat)
    return count * 2 * src.nbytes / t


def rates():
    """Single-thread dgemm [FLOP/s] and DRAM copy bandwidth [B/s] measured now."""
    return dgemm_rate(), bandwidth_at(64 * 2 ** 20)


def lu_flops(D):
    """FLOP count of SuperLU's factorisation of complex D plus one solve per column of its fill (4 real per
    complex multiply-add pair)."""
    import scipy.sparse.linalg as spla
    lu = spla.splu(D.tocsc(), permc_spec="MMD_AT_PLUS_A")
    lcol = np.diff(lu.L.tocsc().indptr) - 1
    urow = np.diff(lu.U.tocsr().indptr) - 1
    factor = 2 * float(np.sum(lcol * urow)) + float(np.sum(lcol))
    solve = 2 * float(lu.L.nnz + lu.U.nnz)
    return 4 * (factor + solve)


def dynamics_rows(flops, bandwidth):
    from bench_dynamics import build

    from helixdyn.case import load_case
    from helixdyn.dynamics.newmark import integrate_newmark
    from helixdyn.pipeline import run_ltca
    from helixdyn.threads import single_blas_thread

    case = load_case("yuan2018")
    ltca = {"short": run_ltca(case, torques=[2500.0], errors="short")}
    s = build(case, ltca, "short", 2500.0)
    rows = [hb_row(flops, s)]
    with single_blas_thread():
        N, steps = 256, 4000
        os.environ["HELIXDYN_NEWMARK_LOOP"] = "compiled"
        res = [integrate_newmark(s, steps_per_period=N, duration=steps * s.period_time / N).convergence[
            "step_time_us"] for _ in range(4)][1:]  # the first call loads numba's code
        os.environ.pop("HELIXDYN_NEWMARK_LOOP")
    n = s.n_free
    traffic, work = 8.0 * n * (2 * n + 3), 2.0 * n * (2 * n + 3)
    cache = bandwidth_at(traffic)  # the step matrix stays in cache between steps
    t_mem, t_flop = 1e6 * traffic / cache, 1e6 * work / flops
    bound = (f"traffic of the {traffic / 1e3:.0f} kB step matrix at the copy bandwidth of that size "
             f"({cache / 1e9:.0f} GB/s)" if t_mem >= t_flop else "FLOPs at dgemm rate")
    rows.append(dict(what=f"Newmark step, loop alone (wall, best of 3), same system ({n} free DOF, dense {n} × "
                          f"{2 * n + 3} product), compiled loop",
                     unit="µs", measured=min(res), floor=max(t_mem, t_flop), bound=bound, peer=None, peer_name=""))
    rows += reduced_newmark_rows(s, N, steps, min(res), bandwidth_at)
    rows.append(solve_ivp_row(s, N, bandwidth_at))
    with single_blas_thread():
        rows.append(floors_sweep.newmark_checked_row(s, flops))
        rows.append(floors_sweep.fig8_row(flops))
        rows.append(floors_sweep.pair_row(flops))
    return rows


def hb_row(flops, s=None):
    """The harmonic-balance point warm with ``HELIXDYN_CHAIN_SOLVER=compiled`` (D_n on its chains, set up once per
    system) against the same point as it runs by default (SuperLU per harmonic) in the same run."""
    from bench_dynamics import build

    from helixdyn.dynamics.harmonic_balance import solve_harmonic_balance
    from helixdyn.threads import single_blas_thread
    if s is None:
        from helixdyn.case import load_case
        from helixdyn.pipeline import run_ltca
        case = load_case("yuan2018")
        s = build(case, {"short": run_ltca(case, torques=[2500.0], errors="short")}, "short", 2500.0)
    lu = s.with_speed(s.speed)  # the same system without the chains kept on it
    with single_blas_thread():
        os.environ["HELIXDYN_CHAIN_SOLVER"] = "compiled"
        try:
            t_hb, r = cpu_best(lambda: solve_harmonic_balance(s, stability=False), 15)
        finally:
            os.environ.pop("HELIXDYN_CHAIN_SOLVER")
        t_lu, _ = cpu_best(lambda: solve_harmonic_balance(lu, stability=False), 15)
        H = int(r.settings["harmonics"])
        w0 = s.fundamental
        work = sum(lu_flops(s.K_mean - (n * w0) ** 2 * s.M + 1j * n * w0 * s.C_total) for n in range(1, H + 1))
        peer_ms, peer_diff = floors_sweep.hb_peer(s, H, 1e3 * t_hb)
    return dict(what=f"harmonic-balance point, yuan2018 short-term, 2500 N m, 5000 r/min (H = {H}, {s.n_free} "
                     f"free DOF, no Floquet), warm, HELIXDYN_CHAIN_SOLVER=compiled: D_n on its chains set up once per "
                     f"system; by default (SuperLU per harmonic) {1e3 * t_lu:.1f} ms in the same run; target < 1 ms "
                     f"({'met' if t_hb < 1e-3 else 'not met'})", unit="ms",
                measured=1e3 * t_hb, floor=1e3 * work / flops,
                bound=f"sparse LU FLOPs ({work / 1e6:.2f} MFLOP) at dgemm rate",
                peer=peer_ms, peer_name=f"scipy `spsolve` per harmonic, the same mesh balance (DTE "
                                        f"harmonics within {peer_diff:.0e})")


def solve_ivp_row(s, N, bandwidth_of, cycles=4):
    """A transient from rest over ``cycles`` excitation cycles on the reduced basis (32 modes): Newmark at N steps
    per cycle against scipy's ``solve_ivp`` (RK45, rtol 1e-2, its loosest setting, already more accurate), both
    compared with Newmark at 16 N steps (error: max |δ − δ_ref| over the peak-to-peak of δ_ref)."""
    from scipy.integrate import solve_ivp

    from helixdyn.dynamics.newmark import integrate_newmark
    from helixdyn.dynamics.newmark_reduced import ReducedSystem, modal_basis
    r = ReducedSystem(s, modal_basis(s, 32))
    m, dur = r.n_free, cycles * s.period_time
    ref = integrate_newmark(r, steps_per_period=16 * N, duration=dur, start="rest")
    t_nm, nm = cpu_best(lambda: integrate_newmark(r, steps_per_period=N, duration=dur, start="rest"), 3)
    Mi = np.linalg.inv(r.M.toarray())
    C, K, V, F, k0 = r.C_total.toarray(), r.K_mean.toarray(), r.V, r.load, s.mean_stiffness

    def rate(t, y):
        k, e, _ = s.mesh.evaluate(np.array([s.speed * t]))
        q, v = y[:m], y[m:]
        return np.concatenate([v, Mi @ (F + V * (k[0] * e[0]) - C @ v - K @ q - V * ((k[0] - k0) * (V @ q)))])
    t_ivp, sol = cpu_best(lambda: solve_ivp(rate, (0.0, dur), np.zeros(2 * m), method="RK45", rtol=1e-2,
                                            atol=1e-16, t_eval=ref.time), 3)
    dref = ref.mesh_deflection
    err = lambda d: float(np.max(np.abs(d - dref)) / np.ptp(dref))  # noqa: E731
    e_nm, e_ivp = err(np.interp(ref.time, nm.time, nm.mesh_deflection)), err(sol.y[:m].T @ V)
    steps = cycles * N
    traffic = 8.0 * m * (2 * m + 3)
    return dict(what=f"transient from rest, {cycles} cycles, reduced basis of {m}, Newmark {N} steps per cycle "
                     f"(error {e_nm:.1e} of the DTE peak-to-peak against {16 * N} steps), whole call",
                unit="ms", measured=1e3 * t_nm, floor=1e3 * steps * traffic / bandwidth_of(traffic),
                bound="the steps' step-matrix traffic at its copy bandwidth",
                peer=1e3 * t_ivp, peer_name=f"scipy `solve_ivp` RK45 rtol 1e-2 on the same system (error {e_ivp:.1e}, "
                                            f"{sol.nfev} evaluations)")


def reduced_newmark_rows(s, N, steps, full_us, bandwidth_of):
    """Newmark on the reduced basis (32 modes + 2 static corrections), against the full step of the same run;
    and on a basis of 4 (2 modes): what the step loop costs when its arithmetic is nothing. Each on the compiled
    loop (`dynamics.newmark_compiled`), with the interpreted numpy step of the same run in the row's text."""
    from helixdyn.dynamics.newmark import integrate_newmark
    from helixdyn.dynamics.newmark_reduced import ReducedSystem, modal_basis, reduced_newmark_error
    from helixdyn.threads import single_blas_thread
    rows = []
    for modes in (32, 2):
        r = ReducedSystem(s, modal_basis(s, modes))
        m = r.n_free
        us = {}
        for loop in ("compiled", "numpy", "compiled"):  # the compiled loop's first call loads numba's code
            os.environ["HELIXDYN_NEWMARK_LOOP"] = loop
            with single_blas_thread():
                us[loop] = min(integrate_newmark(r, steps_per_period=N, duration=steps * s.period_time / N)
                               .convergence["step_time_us"] for _ in range(3))
        os.environ.pop("HELIXDYN_NEWMARK_LOOP")
        traffic = 8.0 * m * (2 * m + 3)
        err = f"; RMS DTE {reduced_newmark_error(s, modes=modes):.1e} from the full Newmark" if modes > 2 else ""
        rows.append(dict(what=f"Newmark step, loop alone (wall, best of 3), reduced basis of {m} ({modes} modes "
                              f"+ static corrections of mesh and load), compiled loop (the numpy step in the same "
                              f"run: {us['numpy']:.3g} µs){err}; target < 10 µs", unit="µs", measured=us["compiled"],
                         floor=1e6 * traffic / bandwidth_of(traffic),
                         bound=f"traffic of the {traffic / 1e3:.1f} kB step matrix at its copy bandwidth",
                         peer=full_us, peer_name="the full Newmark step of this run"))
    return rows


def ross_rows(flops, bandwidth):
    import crosscheck_ross as cr
    _, timing = cr.time_response_check()
    model = cr.helixdyn_model()
    n = model.n_dof
    traffic = 8.0 * n * (2 * n + 3)
    cache = bandwidth_at(traffic)
    rows = [dict(what=f"Newmark step with set-up (wall), crosscheck rotor ({n} DOF, {timing['steps']} steps, "
                      f"forced response from rest of helixdyn and ROSS compared in bench/crosscheck_ross.py)",
                 unit="µs",
                 measured=timing["helixdyn us/step"], floor=1e6 * traffic / cache,
                 bound=f"traffic of the {traffic / 1e3:.0f} kB step matrix at its copy bandwidth "
                       f"({cache / 1e9:.0f} GB/s)",
                 peer=timing["ROSS us/step"], peer_name="ROSS 2.3 `run_time_response(method='newmark')`")]
    t_h, _ = cpu_best(lambda: cr.helixdyn_freqs(), 3)
    t_r, _ = cpu_best(lambda: cr.ross_run_modal(cr.ross_multirotor()), 3)
    rows.append(dict(what=f"modal analysis, crosscheck rotor, {cr.N_COMPARE} modes (model build included)",
                     unit="ms", measured=1e3 * t_h, floor=1e3 * 9.0 * n ** 3 / flops,
                     bound="dense symmetric eigensolver FLOPs (≈ 9 n³) at dgemm rate; both codes build their model "
                           "in the timing",
                     peer=1e3 * t_r, peer_name="ROSS 2.3 `run_modal`"))
    return rows


def sweep_rows(which=("fig8", "pair")):
    """Replace the Fig. 8 and 31/67 rows of the newest measurements file by a new measurement (their load and
    date in the row's text); the other rows keep theirs."""
    from helixdyn.threads import single_blas_thread
    path = sorted((HERE / "measurements").glob("*.json"))[-1]
    data = json.loads(path.read_text(encoding="utf-8"))
    load0 = os.getloadavg()[0]
    flops, _ = rates()
    with single_blas_thread():
        new = {key: row(flops) for name, key, row in (("fig8", "Fig. 8 map", floors_sweep.fig8_row),
                                                      ("pair", "sweep point of a user's", floors_sweep.pair_row),
                                                      ("hb", "harmonic-balance point", hb_row))
               if name in which}
    stamp = (f" [re-measured {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC at load "
             f"{load0:.1f}-{os.getloadavg()[0]:.1f}, dgemm {flops / 1e9:.1f} GFLOP/s]")
    for key, row in new.items():
        row["what"] += stamp
        row["floor"] *= flops / (data["dgemm_GFLOPs"] * 1e9)  # the file's rate: one rate per file
        hit = [i for i, r in enumerate(data["rows"]) if r["what"].startswith(key)]
        data["rows"][hit[0] if hit else len(data["rows"]):hit[0] + 1 if hit else None] = [row]
    path.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    print(json.dumps(list(new.values()), indent=1, ensure_ascii=False))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    today = datetime.datetime.now(datetime.UTC)
    ap.add_argument("--out", type=Path, default=HERE / "measurements" / f"{today:%Y-%m-%d}.json")
    ap.add_argument("--skip-ross", action="store_true")
    ap.add_argument("--sweep-rows", nargs="?", const="fig8,pair", default=None,
                    help="re-measure only these rows (fig8, pair, hb; default fig8,pair) and replace them in the "
                         "newest file")
    args = ap.parse_args(argv)
    if args.sweep_rows:
        return sweep_rows(args.sweep_rows.split(","))
    load0 = os.getloadavg()[0]
    flops, bandwidth = rates()
    from helixdyn.threads import single_blas_thread
    rows = dynamics_rows(flops, bandwidth)
    if not args.skip_ross:
        with single_blas_thread():  # both codes on one BLAS thread: CPU time then does not count idle spinning
            rows += ross_rows(flops, bandwidth)
    load1 = os.getloadavg()[0]
    out = dict(date=f"{today:%Y-%m-%d %H:%M} UTC", load=[round(load0, 1), round(load1, 1)],
               machine=f"{platform.machine()}, {os.cpu_count()} CPUs, numpy {np.__version__}",
               dgemm_GFLOPs=flops / 1e9, bandwidth_GBs=bandwidth / 1e9, rows=rows)
    args.out.parent.mkdir(exist_ok=True)
    args.out.write_text(json.dumps(out, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    print(json.dumps(out, indent=1, ensure_ascii=False))


if __name__ == "__main__":
    main()
