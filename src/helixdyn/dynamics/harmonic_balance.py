"""Periodic steady state by harmonic balance, reduced to the mesh coordinate.

Write k_m(θ) = k̄ + κ(θ) and move the fluctuating mesh term to the right-hand side:

    M q'' + C_t q' + K̄ q = F − V r(t),   r = κ δ − k_m e_m,   δ = Vᵀ q,

with K̄ = K_s + k̄ V Vᵀ and C_t = C + c_m V Vᵀ. For the harmonics x_n (e^{i n ω₀ t}, ω₀ the excitation cycle's
angular frequency) this is D_n X_n = F δ_{n0} − V r_n with D_n = K̄ − (nω₀)² M + i nω₀ C_t. Only the mesh
coordinate couples the harmonics, so with the receptances u_n = D_n⁻¹ V and g_n = Vᵀ u_n:

    δ_n + g_n Σ_m κ_{n−m} δ_m = Vᵀ D_0⁺ F δ_{n0} + g_n (k_m e_m)_n,   |n| ≤ H,

a (2H+1) complex system (`mesh_balance`: dense up to a few hundred harmonics, iterative with FFT products
beyond, so that a hunting cycle of thousands of mesh periods fits in memory); then every DOF follows as
X_n = D_0⁺F δ_{n0} − u_n r_n. For the truncated excitation series this is the exact periodic solution up to
the retained harmonics H of δ: the only error is the truncation of δ (reported as the relative size of the last
harmonic). D_n is solved once per harmonic
(one right-hand side each: the receptance to the mesh vector; `mesh_receptances`). D_0 = K̄ is singular on the rigid
modes of a free gear train; it is solved on a gauge and the mean displacement is returned M-orthogonal to them.
"""
from __future__ import annotations

import time
import warnings

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import InputError
from ..threads import single_blas_thread
from .mesh_balance import DENSE_HARMONICS, real_parts, solve_balance
from .solution import ParametricInstabilityWarning, PeriodicResponse, position_force, position_grid

__all__ = ["solve_harmonic_balance", "mesh_receptances"]


def _aligned(mats):
    """The CSC data of several sparse matrices on their common pattern: (indices, indptr, [data, ...])."""
    mats = [sp.csc_matrix(a) for a in mats]
    pattern = sp.csc_matrix(sum(abs(a) for a in mats))
    pattern.sort_indices()
    rows = pattern.indices
    cols = np.repeat(np.arange(pattern.shape[1]), np.diff(pattern.indptr))
    data = [np.asarray(a[rows, cols]).ravel() for a in mats]
    return pattern.indices.copy(), pattern.indptr.copy(), data


def mesh_receptances(system, harmonics, frequency=None, *, low_rank=True):
    """u_n = D_n⁻¹ V (n = 0..H, free DOFs) and g_n = Vᵀ u_n, with D_0 solved on the rigid-mode gauge.

    D_n = K̄ − (nω₀)² M + i nω₀ C_t is solved on its chains that V touches where the compiled chain kernel is
    chosen (`chain.compiled`: ``HELIXDYN_CHAIN_SOLVER=compiled``, as a point's H pairs are below
    `chain.COMPILED_MIN_SOLVES`, since numba's load costs ~0.6 s once per process; one static minimum-degree
    elimination set up once per system and kept on it, every solve checked by its residual, a sparse LU with
    pivoting where that fails); otherwise factored by sparse LU on one bandwidth-reducing ordering. When the
    system's damping has a low-rank part (``DynamicSystem.low_rank_damping``: C = C_s + U diag(c) Uᵀ, modal
    structural damping, which fills C), only the sparse part S_n = K̄ − (nω₀)² M + i nω₀ (C_s + c_m V Vᵀ) is
    factored (sparse LU) and the rank-r term is added by the Woodbury identity with A = i nω₀ diag(c):

        D_n⁻¹ V = x − Y A (I + Uᵀ Y A)⁻¹ Uᵀ x,   x = S_n⁻¹ V,  Y = S_n⁻¹ U   (an r × r solve).

    Parameters
    ----------
    system : DynamicSystem
    harmonics : int
        H, highest harmonic of the excitation cycle.
    frequency : float, optional
        Fundamental [rad/s] (default: the system's ω₀).
    low_rank : bool
        Use the low-rank damping factors when the system has them (False: factor the full, dense D_n).

    Returns
    -------
    u : ndarray (H+1, n_free) complex [m/N]
    g : ndarray (H+1,) complex [m/N]
    static : GaugedSolver of K̄ (for the mean load)
    residual : float
        Largest ‖D_n u_n − V‖ / ‖V‖ over n ≥ 1 (with the full D_n; on the chains at n = 1 and H, each chain's
        solve being checked by its own residual, `chain.RESIDUAL_TOLERANCE`).
    """
    s = system
    w0 = s.fundamental if frequency is None else float(frequency)
    H = int(harmonics)
    n = s.n_free
    static = s.gauged_solver()  # K̄ on the gauge, factored once per system
    u = np.zeros((H + 1, n), complex)
    u[0] = s.derived("mean_receptance", lambda x: x.gauged_solver().solve(x.V))
    worst = 0.0
    from .chain import compiled
    if H and s.low_rank_damping is None and compiled(H):  # the numpy chains are no faster than SuperLU here
        worst = _chain_receptances(s, np.arange(1, H + 1) * w0, u[1:])
    elif H:
        from scipy.sparse.csgraph import reverse_cuthill_mckee
        K, M, C = s.K_mean, s.M, s.C_total
        U = c = None
        if low_rank and s.low_rank_damping is not None:
            C_s, U, c = s.low_rank_damping
            keep = np.asarray(c) != 0  # rigid modes carry no damping
            U, c = np.asarray(U)[:, keep], np.asarray(c, float)[keep]
            C = (C_s + s.mesh_damping * s._VVt).tocsr()
        # one bandwidth-reducing ordering for all n, applied once to the common pattern; SuperLU then skips
        # its own ordering and prefers diagonal pivots (threshold 0.1): ~2× faster than MMD at this size
        p = reverse_cuthill_mckee(sp.csr_matrix(abs(K) + abs(M) + abs(C)), symmetric_mode=True)
        indices, indptr, (kd, md, cd) = _aligned([A[p][:, p] for A in (K, M, C)])
        Vp = s.V[p].astype(complex)
        rhs = Vp if U is None else np.column_stack([Vp, U[p]]).astype(complex)
        Up = None if U is None else U[p]
        opts = dict(permc_spec="NATURAL", diag_pivot_thresh=0.1, options=dict(SymmetricMode=True))
        nv = np.linalg.norm(Vp)

        def solve(lu, w):
            y = lu.solve(rhs)
            if Up is None:
                return y
            x, Y = y[:, 0], y[:, 1:]
            ya = Y * (1j * w * c)
            return x - ya @ np.linalg.solve(np.eye(c.size) + Up.T @ ya, Up.T @ x)

        def residual(D, x, w):
            r = D @ x - Vp
            if Up is not None:
                r += Up @ ((1j * w * c) * (Up.T @ x))
            return np.linalg.norm(r) / nv

        D = sp.csc_matrix((kd.astype(complex), indices, indptr), shape=(n, n))  # its values replaced per n
        w_all = np.arange(1, H + 1) * w0
        with single_blas_thread():
            for h in range(1, H + 1):
                w = w_all[h - 1]
                if (h - 1) % 64 == 0:  # the values of 64 harmonics at a time, one array operation
                    ws = w_all[h - 1:h + 63, None]
                    values = kd - (ws * ws) * md + (1j * ws) * cd
                D.data = values[(h - 1) % 64]
                x = solve(spla.splu(D, **opts), w)
                res = residual(D, x, w)
                if not res < 1e-10:  # fall back to full partial pivoting
                    x = solve(spla.splu(D, permc_spec="MMD_AT_PLUS_A"), w)
                    res = residual(D, x, w)
                worst = max(worst, float(res))
                u[h, p] = x
    return u, u @ s.V, static, worst


def _chain_receptances(s, w, u):
    """u_n = D_n⁻¹ V into u (H, n_free, zero) at the frequencies w (H,) on the chains of D_n that V touches
    (`chain`: a static elimination order set up once per system, kept on it, each solve checked by its own
    residual, a sparse LU where it fails); returns the full residual ‖D_n u_n − V‖ / ‖V‖ at the lowest and
    highest harmonic (the chains' assembly into u checked)."""
    from .chain import solve_into
    chain_list, KMC, v_norm = s.derived("receptance_chains", _setup_chains)
    solve_into(chain_list, w, s.speed, u)
    n = s.n_free
    probe = [0, w.size - 1] if w.size > 1 else [0]  # every solve's own residual is checked by the chain kernel
    y = (KMC @ np.ascontiguousarray(u[probe].T).view(float)).view(complex)  # K u, M u, C u at once
    wp = w[probe]
    Ku, Mu, Cu = y[:n], y[n:2 * n], y[2 * n:]  # r = K u − ω² M u + i ω C u − V, in place (y is this call's)
    Mu *= wp * wp
    Ku -= Mu
    Cu *= 1j * wp
    Ku += Cu
    Ku -= s.V[:, None]
    return float(np.max(np.linalg.norm(Ku, axis=0)) / v_norm)


def _setup_chains(s):
    """The chains of D_n that V touches (`chain.chains`, a static elimination order), K̄, M, C_t stacked (3n × n,
    for the residual check) and ‖V‖, once per system (`DynamicSystem.derived`)."""
    from .chain import chains
    K, M, C = s.K_mean.tocsr(), s.M.tocsr(), s.C_total.tocsr()
    G = s.G if s.G is not None else sp.csr_matrix(M.shape)
    return (chains(K.tocsc(), M.tocsc(), (C - s.speed * G).tocsc(), G.tocsc(), s.V), sp.vstack([K, M, C]).tocsr(),
            np.linalg.norm(s.V))


def solve_harmonic_balance(system, harmonics=None, samples_per_period=None, stability=True) -> PeriodicResponse:
    """Periodic steady state of a `DynamicSystem` by harmonic balance on the mesh coordinate.

    Parameters
    ----------
    system : DynamicSystem
    harmonics : int, optional
        H, harmonics of the excitation cycle kept in the response (default: `MeshSeries.response_harmonics`, the
        series' H or more where k_m ripples strongly, so that the quasi-static mesh force does not ring).
    samples_per_period : int, optional
        Time samples per excitation period in the output (default: the smallest multiple of the LTCA table's
        points per cycle that is ≥ 2H+2); must be ≥ 2H+2 so that the sampled response keeps every harmonic.
    stability : bool
        Compute the Floquet multipliers (`floquet.floquet_multipliers`) and warn when the operating point is
        parametrically unstable (``ParametricInstabilityWarning``).

    Returns
    -------
    PeriodicResponse
        One excitation period; ``harmonics`` holds the complex amplitudes X_n (n = 0..H, full DOF) and δ_n,
        ``position_force`` the mesh force W = k_m (δ − e_m) + c_m δ̇ at the LTCA positions (its peak and least
        values; the record ``mesh_force`` uses the series, which overshoots between positions at the jumps).
    """
    t_start = time.perf_counter()
    s = system
    H = s.derived("response_harmonics", lambda x: x.mesh.response_harmonics()) if harmonics is None else int(harmonics)
    if H < 0:
        raise InputError("harmonics", f"must be >= 0, got {H}")
    n_t = _record_length(s, H, samples_per_period)
    w0 = s.fundamental
    c_m = s.mesh_damping
    u, g, static, rec_residual = mesh_receptances(s, H)
    wF, kappa, ke, parts, (k, em, _), grid = s.derived(("point", H, n_t), lambda x: _point_setup(x, H, n_t))
    delta, r, residual = solve_balance(g, kappa, ke[H:], s.V @ wF, parts=parts)
    X = u * (-r)[:, None]  # = −u r exactly, one pass fewer
    X[0] += wF
    X[0] = static.remove_rigid(X[0].real).astype(complex)
    h = np.arange(H + 1)
    iw = 1j * w0 * h
    q, v, a = _sampled_motion(X, iw, n_t)
    t = np.arange(n_t) * (s.period_time / n_t)
    dh = np.zeros((2, n_t // 2 + 1), complex)
    dh[:, :H + 1] = delta * n_t
    dh[1, :H + 1] *= iw
    dte, ddte = np.fft.irfft(dh, n_t, axis=1)
    W = k * (dte - em) + c_m * ddte
    W_positions = position_force(s.mesh, delta, w0, c_m, grid=grid, record=(dte, ddte))  # the same transform
    w_min = float(W_positions.min())
    amp = np.abs(delta[1:])
    tail = float(amp[-1] / amp.max()) if amp.size and amp.max() > 0 else 0.0
    elapsed = time.perf_counter() - t_start
    res = PeriodicResponse(
        time=t, pinion_angle=s.speed * t, displacement=s.expand(q), velocity=s.expand(v),
        acceleration=s.expand(a), mesh_deflection=dte, mesh_stiffness=k, mesh_error=em, mesh_force=W,
        periods=1, speed=s.speed, solver="harmonic_balance",
        settings={"harmonics": H, "samples_per_period": n_t, "mesh_harmonics": s.mesh.harmonics,
                  "fundamental_Hz": w0 / (2 * np.pi)},
        convergence={"mesh_truncation_error": dict(s.mesh.truncation_error), "last_harmonic_ratio": tail,
                     "residual": residual, "receptance_residual": rec_residual,
                     "min_mesh_force": w_min, "contact_loss": bool(w_min < 0)},
        elapsed=elapsed,
        harmonics={"n": h, "frequency": h * w0, "displacement": s.expand(X), "mesh_deflection": delta.copy()},
        position_force=W_positions)
    if w_min < 0:
        warnings.warn(f"mesh force drops to {w_min:.4g} N at {s.speed * 60 / (2 * np.pi):.6g} r/min, "
                      f"{s.torque:g} N m: the teeth would separate (contact loss), which the linear model "
                      "does not represent", RuntimeWarning, stacklevel=2)
    if stability:
        from .floquet import stability_summary
        res.stability = stability_summary(s)
        res.elapsed = time.perf_counter() - t_start
        if not res.stability["stable"]:
            warnings.warn(stability_message(s, res.stability), ParametricInstabilityWarning, stacklevel=2)
    return res


def _point_setup(s, H, n_t):
    """What a point of ``s`` at H harmonics and n_t samples needs that the system determines (kept by
    `DynamicSystem.derived`): K̄⁺F, κ and (k_m e_m)_n, the dense balance's real parts, k_m, e_m, e_m' at the
    samples, the position-force grid."""
    kappa, ke = excitation_harmonics(s.mesh, H)
    parts = real_parts(kappa, H) if H <= DENSE_HARMONICS else None
    return s.gauged_solver().solve(s.load), kappa, ke, parts, s.mesh.sample(n_t), position_grid(s.mesh, H)


def _record_length(s, H, samples_per_period) -> int:
    """Time samples per period: ``samples_per_period`` or the smallest multiple of the LTCA table ≥ 2H+2, even."""
    if samples_per_period:
        n_t = int(samples_per_period)
    else:  # a whole multiple of the LTCA table, so that the record holds every LTCA position
        n_t = max(s.mesh.samples, 1) * -(-(2 * H + 2) // max(s.mesh.samples, 1))
    n_t += n_t % 2
    if n_t < 2 * H + 2:
        raise InputError("samples_per_period", f"{samples_per_period} is below 2H+2 = {2 * H + 2} for H = {H}")
    return n_t


def excitation_harmonics(mesh, H):
    """Two-sided harmonics of the mesh excitation for a response of H harmonics: κ_{−2H..2H} of k_m − k̄ (index
    n + 2H, the last zeroed) and (k_m e_m)_{−H..H} (index n + H) [N/m, N]."""
    Hk = mesh.harmonics
    kappa = mesh.stiffness_harmonics(2 * H)
    kappa[2 * H] = 0.0
    k_h, e_h = mesh.stiffness_harmonics(Hk), mesh.error_harmonics(Hk)
    if Hk > 500:  # a long cycle: by FFT (the direct sum is O(H²), seconds at H = 16 000)
        from scipy.signal import fftconvolve
        ke_full = fftconvolve(k_h, e_h)
    else:
        ke_full = np.convolve(k_h, e_h)  # index n + 2Hk
    ke = np.zeros(2 * H + 1, complex)
    m = min(H, 2 * Hk)
    ke[H - m:H + m + 1] = ke_full[2 * Hk - m:2 * Hk + m + 1]
    return kappa, ke


def _sampled_motion(X, iw, n_t):
    """Displacement, velocity and acceleration (n_t, n) over one period from the harmonics X_n (n = 0..H) and
    iw = i n ω₀ (one inverse FFT of the three)."""
    H = X.shape[0] - 1
    Y = np.zeros((3, n_t // 2 + 1, X.shape[1]), complex)
    np.multiply(X, n_t, out=Y[0, :H + 1])  # no temporaries
    np.multiply(Y[0, :H + 1], iw[:, None], out=Y[1, :H + 1])
    np.multiply(Y[0, :H + 1], (iw * iw)[:, None], out=Y[2, :H + 1])
    return tuple(np.fft.irfft(Y, n_t, axis=1))


def stability_message(system, stab) -> str:
    """One-line warning text for a parametrically unstable operating point."""
    return (f"parametrically unstable at {system.speed * 60 / (2 * np.pi):.6g} r/min, {system.torque:g} N m: "
            f"largest Floquet multiplier |λ| = {stab['floquet_max_abs']:.6g} > 1 (the periodic response "
            "exists but any disturbance grows; a time integration diverges)")
