"""Rows of bench/bench_floors.py for the harmonic balance as the sweep and the user run it (helper, not a script).

- the harmonic-balance point against a plain scipy implementation of the same solve (peer): one
  `scipy.sparse.linalg.spsolve` of D_n per harmonic (its default ordering), the same mesh balance;
- the Fig. 8 map (`run_sweep` of yuan2018, 7 torques x 361 speeds, 1 worker, in this process, error estimate
  on, as `helixdyn sweep` runs it: shared receptances) against the full LU per D_n of the same run (peer); floor:
  the chains' elimination FLOPs per (ω, Ω) pair and the real balances (counted in the run) at the dgemm rate;
- a user's z 31/67 pair (built-in ``webbed_wheel``, grade 6, 300 N m, a pinion-revolution cycle) per speed point
  against the paper case per point in the same run (issue #25's target: within 2x), with the harmonic counts;
- Newmark as ``run_dynamics(solver="newmark")`` runs it (the reduced basis chosen by its a-posteriori check,
  check included) against the full Newmark (``newmark-full``), whole periodic solve of one point.
"""
from __future__ import annotations

import time

import numpy as np


def hb_peer(system, H, measured_ms):
    """CPU [ms] of a plain scipy harmonic balance of ``system`` at H harmonics (spsolve per harmonic, the same
    mesh balance) and the largest relative difference of its DTE harmonics from helixdyn's."""
    import scipy.sparse.linalg as spla

    from helixdyn.dynamics.harmonic_balance import excitation_harmonics, solve_harmonic_balance
    from helixdyn.dynamics.mesh_balance import solve_balance
    s = system
    K, M, C = (A.tocsc() for A in (s.K_mean, s.M, s.C_total))

    def plain():
        static = s.gauged_solver()
        g = np.zeros(H + 1, complex)
        g[0] = s.V @ static.solve(s.V)
        for n in range(1, H + 1):
            w = n * s.fundamental
            g[n] = s.V @ spla.spsolve((K - w * w * M + 1j * w * C).tocsc(), s.V.astype(complex))
        kappa, ke = excitation_harmonics(s.mesh, H)
        return solve_balance(g, kappa, ke[H:], float(s.V @ static.solve(s.load)))[0]

    times = []
    for _ in range(5):
        c = time.process_time()
        delta = plain()
        times.append(time.process_time() - c)
    ours = solve_harmonic_balance(s, harmonics=H, stability=False).harmonics["mesh_deflection"]
    diff = float(np.abs(delta - ours).max() / np.abs(ours).max())
    return 1e3 * min(times), diff


def _counting(module, name, counter, work):
    """Wrap ``module.name`` so that each call adds ``work(*args)`` to ``counter[0]``; returns the original."""
    original = getattr(module, name)

    def counted(*args, **kw):
        counter[0] += work(*args)
        return original(*args, **kw)

    setattr(module, name, counted)
    return original


def _balance_flops(ctx, g):
    """The real (2H+1) LU and solve of `sweep_point.balance` for a block: S × ((2/3) n³ + 2 n²)."""
    n = 2 * ctx.harmonics + 1
    return g.shape[0] * (2.0 * n ** 3 / 3 + 2.0 * n * n)


#: runs of the Fig. 8 map by the shared receptances, the best one reported (the full-LU peer runs once)
RUNS = 3


def fig8_row(flops):
    """The Fig. 8 map, 1 worker, error estimate on, as `helixdyn sweep` runs it (shared receptances) against the
    full sparse LU of every torque's D_n (``receptances="full"``) in the same run: CPU [s] of each, the FLOP floor
    of the shared path (the chains' elimination per (ω, Ω) pair plus each context's real balance), the largest
    relative difference of RMS DTE and K_v between the two."""
    from helixdyn.case import load_case
    from helixdyn.dynamics import base_receptance, chain, sweep_point
    from helixdyn.dynamics.sweep import DEFAULT_TORQUES, run_sweep
    from helixdyn.pipeline import run_ltca
    case = load_case("yuan2018")
    run_ltca(case, torques=list(DEFAULT_TORQUES), errors="short")  # warm: imports and the body terms' memo
    run_sweep(case, [1000.0, 1025.0], [100.0], workers=1)
    pairs, lus, balance = [0], [0], [0.0]
    kept = [(base_receptance, "solve_chains", _counting(base_receptance, "solve_chains", pairs,
                                                       lambda chains, w, *a: np.size(w))),
            (sweep_point, "_solve", _counting(sweep_point, "_solve", lus, lambda *a: 1)),
            (base_receptance, "balance", _counting(base_receptance, "balance", balance, _balance_flops))]
    try:
        times = []
        for _ in range(RUNS):  # best of RUNS: single runs gave 2.32 s and 3.00 s an hour apart
            pairs[0] = lus[0] = 0
            balance[0] = 0.0
            c = time.process_time()
            ds = run_sweep(case, workers=1)
            times.append(time.process_time() - c)
        cpu = min(times)
        c = time.process_time()
        ref = run_sweep(case, workers=1, receptances="full")
        cpu_full = time.process_time() - c
    finally:
        for module, name, original in kept:
            setattr(module, name, original)
    from helixdyn.dynamics.run import operating_point
    ctx = sweep_point.build_context(operating_point(case, 2500.0, run_ltca(case, torques=[2500.0], errors="short"),
                                                    speed_rpm=1000.0))
    ops = sum(c.operations for c in chain.chains(*base_receptance.base_matrices(ctx), ctx.V))
    diff = max(float(np.max(np.abs(ds[k] - ref[k]) / np.abs(ref[k]))) for k in ("rms_dte", "dynamic_factor"))
    work = 8.0 * ops * pairs[0] + balance[0]
    return dict(what=f"Fig. 8 map, yuan2018 short-term, {ds.sizes['torque']} torques × {ds.sizes['speed']} speeds, "
                     f"1 worker, best of {RUNS} runs ({', '.join(f'{t:.2f}' for t in times)} s), "
                     f"error estimate on (`run_sweep` with its own LTCA and coarse LTCA, ~0.5 s CPU of "
                     f"it, and its predicted peaks): each speed's receptances once for all "
                     f"torques and coarse solutions ({pairs[0]:,} (ω, Ω) pairs on {ops:,} complex multiply-adds of "
                     f"chains each), each torque's by Sherman–Morrison, {ds.attrs['receptance_fallbacks']} "
                     f"fallbacks; RMS DTE and K_v within {diff:.0e} of the full solve; target < 3 s "
                     f"({'met' if cpu < 3 else 'not met'})",
                unit="s", measured=cpu, floor=work / flops,
                bound=f"the chains' eliminations ({8 * ops / 1e3:.0f} kFLOP a pair) and the real balances "
                      f"({balance[0] / 1e9:.1f} GFLOP) at dgemm rate",
                peer=cpu_full, peer_name=f"the full sparse LU of every torque's D_n (`receptances='full'`, "
                                         f"{lus[0]:,} LUs) in the same run")


def pair_row(flops):
    """Per speed point, the 31/67 pair over a pinion revolution against the paper case, both by the sweep's shared
    receptances on one torque (the compiled chain kernel, as a whole sweep chooses it), same run, interleaved."""
    from helixdyn.case import load_case
    from helixdyn.dynamics import base_receptance
    from helixdyn.dynamics.run import operating_point
    from helixdyn.dynamics.sweep_point import build_context
    from helixdyn.pipeline import run_ltca
    from helixdyn.threads import single_blas_thread
    ctx = {}
    for name, errors, torque in (("yuan2018", "short", 2500.0), ("webbed_wheel", "grade6", 300.0)):
        case = load_case(name)
        ctx[name] = build_context(operating_point(case, torque, run_ltca(case, torques=[torque], errors=errors),
                                                  speed_rpm=3000.0))
    speeds = {"yuan2018": np.linspace(1000.0, 10000.0, 24), "webbed_wheel": np.linspace(1000.0, 10000.0, 6)}
    groups = {k: base_receptance.share([(c,)]) for k, c in ctx.items()}
    for g in groups.values():
        g.run_pairs = 10 ** 9  # as in a whole sweep: the compiled kernel
    per = {k: [] for k in ctx}
    with single_blas_thread():
        for k, g in groups.items():
            base_receptance.solve_shared_block(g, speeds[k][:2], [[]])  # numba loaded and warm
        for _ in range(3):
            for k, g in groups.items():
                t = time.process_time()
                base_receptance.solve_shared_block(g, speeds[k], [[]])
                per[k].append((time.process_time() - t) / speeds[k].size)
    paper, pair = min(per["yuan2018"]), min(per["webbed_wheel"])
    c, p = ctx["webbed_wheel"], ctx["yuan2018"]

    from helixdyn.dynamics.mesh_balance import SWEEP_DENSE_HARMONICS

    def floor(x, group):  # the balance's dense LU only where the sweep solves it densely (else iterative, O(H log H))
        n = 2 * x.harmonics + 1
        dense = 2.0 * n ** 3 / 3 if x.harmonics <= SWEEP_DENSE_HARMONICS else 0.0
        return x.harmonics * 8.0 * sum(ch.operations for ch in group.chains) + dense
    ratio = floor(c, groups["webbed_wheel"]) / floor(p, groups["yuan2018"])
    in_band = _modes_below(c, speeds["webbed_wheel"].max())
    chain_floor = floor(c, groups["webbed_wheel"]) / flops
    return dict(what=f"sweep point of a user's z 31/67 pair (`webbed_wheel` grade 6, 300 N m, a pinion revolution: "
                     f"H = {c.harmonics}, {c.n} free DOF) against the paper case's point (H = {p.harmonics}, "
                     f"{p.n} DOF), both by the shared receptances, same run: {pair / paper:.1f}× per point, harmonic "
                     f"count {c.harmonics / p.harmonics:.1f}×, floor {ratio:.0f}×; target within 2× "
                     f"({'met' if pair <= 2 * paper else 'not met'}: 2× the paper case's point is "
                     f"{2e3 * paper:.2f} ms, {'below' if 2 * paper < chain_floor else 'above'} this pair's floor; "
                     f"{in_band[0]} of its {c.n} modes lie below the top harmonic's frequency at "
                     f"{speeds['webbed_wheel'].max():.0f} r/min, so a modal basis keeps nearly all of them)",
                unit="ms", measured=1e3 * pair, floor=1e3 * floor(c, groups["webbed_wheel"]) / flops,
                bound="the chains' eliminations per harmonic (+ the real (2H+1) balance's LU where dense) at dgemm "
                      "rate",
                peer=1e3 * paper, peer_name="the paper case's point")


def _modes_below(ctx, speed_rpm):
    """(modes of the context's (K̄, M) below the frequency of its top harmonic H at ``speed_rpm``, all modes): how
    much of the model a modal basis that resolves every harmonic must keep. From the modes the context keeps for
    its poles (`sweep_point.build_context`: a long cycle's H pays for them)."""
    if ctx.modal is None:
        raise RuntimeError("the pair's context keeps no modal basis (reduced.state_space_pays changed?)")
    top = ctx.harmonics * ctx.order * speed_rpm * 2.0 * np.pi / 60.0  # [rad/s]
    return int(np.sum(ctx.modal.eigenvalues < top * top)), ctx.modal.eigenvalues.size


def newmark_checked_row(system, flops):
    """Whole periodic Newmark of one point: checked reduced (what `--solver newmark` runs) against full."""
    from helixdyn.dynamics.newmark import integrate_newmark
    from helixdyn.dynamics.newmark_reduced import integrate_newmark_checked
    t_r, t_f = [], []
    for _ in range(3):
        c = time.process_time()
        r = integrate_newmark_checked(system)
        c1 = time.process_time()
        f = integrate_newmark(system)
        t_f.append(time.process_time() - c1)
        t_r.append(c1 - c)
    rms = [float(np.sqrt(np.mean((x.mesh_deflection - x.mesh_deflection.mean()) ** 2))) for x in (r, f)]
    m = int(r.settings["basis_size"])
    work = 2.0 * m * (2 * m + 3) * max(int(r.convergence["steps"]), 1)
    return dict(what=f"Newmark, one periodic point as `helixdyn dynamics --solver newmark` runs it (yuan2018, "
                     f"2500 N m, 5000 r/min): basis of {m} chosen by the a-posteriori check "
                     f"({r.convergence['basis_error']:.1e}), check and basis included; RMS DTE "
                     f"{abs(rms[0] / rms[1] - 1):.1e} from the full Newmark",
                unit="ms", measured=1e3 * min(t_r), floor=1e3 * work / flops,
                bound="the reduced steps' FLOPs (2m (2m+3) each) at dgemm rate",
                peer=1e3 * min(t_f), peer_name="the full Newmark (`--solver newmark-full`) of this run")
