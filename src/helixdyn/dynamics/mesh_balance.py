"""The harmonic-balance system on the mesh coordinate, dense for small H and iterative for large H.

The equations (`harmonic_balance`) for the DTE harmonics δ_n, |n| ≤ H, with δ_{−n} = conj(δ_n):

    δ_n + g_n Σ_m κ_{n−m} δ_m = b_n,   b_n = g_n (k_m e_m)_n + Vᵀ K̄⁺F δ_{n0}.

Up to `DENSE_HARMONICS` they are solved densely (the reference: a real (2H+1) system, O(H²) memory, O(H³) time).
Beyond it the dense matrices of a long excitation cycle (a hunting cycle of thousands of mesh periods: H in the
ten thousands) do not fit in memory, and the same system is solved by GMRES (restarted, in the real unknowns of
δ_0..δ_H) with the convolution Σ_m κ_{n−m} δ_m done by real FFTs of the time signals (O(H log H) per product,
O(H) memory). Its preconditioner is the
exact solve of the mesh-periodic part of the operator: κ of a cycle of P mesh periods is concentrated on the
multiples of P (the tooth-to-tooth errors add small sidebands), and keeping only κ_{jP} decouples the harmonics
into the P residue classes n mod P, each a small dense block of about (2H+1)/P unknowns. The iteration stops at a
relative residual of `TOLERANCE`, which is reported like the dense solve's; a solve that does not reach it raises
`ConvergenceError`.
"""
from __future__ import annotations

import math

import numpy as np
import scipy.fft as sfft
import scipy.sparse.linalg as spla
from scipy.linalg import solve_triangular

from ..errors import ConvergenceError
from ..threads import single_blas_thread

__all__ = ["solve_balance", "solve_dense", "solve_iterative", "real_parts",
           "balance_memory", "lockstep_memory", "balance_seconds", "DENSE_HARMONICS", "SWEEP_DENSE_HARMONICS",
           "TOLERANCE"]

#: the largest H solved by the dense reference (≈ 150 (H+1)² bytes: 0.1 GB at H = 800)
DENSE_HARMONICS = 800
#: the most harmonics whose balance the sweep solves densely for a whole block of speeds at once (S (2H+1)² complex)
SWEEP_DENSE_HARMONICS = 200
#: relative residual ‖A δ − b‖ / ‖b‖ at which the iterative solve stops
TOLERANCE = 1e-13
#: bytes of the dense balances built and solved at a time (`solve_dense`): a few matrices that stay in the cache
#: (a whole block's, 4.5 MB at H = 93 and 16 speeds, is read from memory three times: 1.9× slower)
CACHE_BYTES = 2 ** 20
#: bytes of the GMRES bases that `solve_iterative` holds at a time: the balances it solves in lockstep (8 at
#: H = 972, one from H ≈ 8000: then the memory of one balance, `balance_memory`)
LOCKSTEP_BYTES = 2 ** 23
#: GMRES restart length and most restarts
RESTART, MOST_RESTARTS = 60, 40
#: a GMRES basis vector is orthogonalised a second time when the first pass leaves less than this fraction of its
#: norm (Daniel, Gragg, Kaufman and Stewart's criterion: the cancellation that would lose orthogonality)
REORTHOGONALISE = 1 / np.sqrt(2.0)
#: the preconditioner's residue classes are used only up to this block size (else no preconditioner); its blocks
#: and their inverses hold at most about 48 (2H+1) MOST_BLOCK bytes
MOST_BLOCK = 64


def solve_balance(g, kappa, forcing, static_delta, *, method=None, parts=None):
    """δ_n (n = 0..H), r_n = Σ_m κ_{n−m} δ_m − (k_m e_m)_n and the relative residual of the solve.

    Parameters
    ----------
    g : ndarray (H+1,) complex
        Mesh receptances g_n [m/N].
    kappa : ndarray (4H+1,) complex
        κ_{−2H..2H} of k_m − k̄ (index n + 2H) [N/m].
    forcing : ndarray (H+1,) complex
        (k_m e_m)_n, n = 0..H [N].
    static_delta : float
        Vᵀ K̄⁺ F [m].
    method : {"dense", "iterative"}, optional
        Default: dense up to `DENSE_HARMONICS`, iterative beyond.
    parts : tuple, optional
        `real_parts` (kappa, H) of the dense solve when the caller keeps them (default: computed here).
    """
    H = g.size - 1
    method = method or ("dense" if H <= DENSE_HARMONICS else "iterative")
    if method == "dense":
        return _dense(g, kappa, forcing, static_delta, real_parts(kappa, H) if parts is None else parts)
    if method != "iterative":
        raise ValueError(f"method must be 'dense' or 'iterative', got {method!r}")
    delta, r, residual = solve_iterative(g[None], kappa, forcing, static_delta)
    return delta[0], r[0], float(residual[0])


def balance_memory(harmonics: int) -> float:
    """Peak bytes of `solve_balance` at H harmonics (dense: index arrays, K1, K2, P, Q and the real system)."""
    h = int(harmonics) + 1
    if h - 1 <= DENSE_HARMONICS:
        return 150.0 * h * h
    return _iterative_bytes(h)


def _iterative_bytes(h: int) -> float:
    """Bytes of one iterative balance of h = H + 1 harmonics: the real Krylov basis, FFT work arrays, the
    preconditioner's blocks and their inverses (complex) counted at half the largest allowed (a factor 2)."""
    return 8.0 * (2 * h) * (RESTART + 21 + 2 * MOST_BLOCK)


def lockstep_memory(harmonics: int, systems: int) -> float:
    """Peak bytes of `solve_iterative` for ``systems`` balances at H harmonics: each balance of a lockstep batch
    (at most `LOCKSTEP_BYTES` of GMRES bases) holds what one iterative balance holds (its basis, work arrays and
    preconditioner's blocks, as `balance_memory` counts them)."""
    h = int(harmonics) + 1
    return _iterative_bytes(h) * min(max(int(systems), 1), _lockstep_batch(h))


def _lockstep_batch(h: int) -> int:
    """Balances of h = H + 1 harmonics that `solve_iterative` runs in lockstep at a time."""
    return max(1, LOCKSTEP_BYTES // (8 * 2 * h * (RESTART + 1)))


def balance_seconds(harmonics: int, flop_seconds: float) -> float:
    """Seconds of `solve_balance` at H harmonics: the dense LU of the (2H+1) real system, or a few hundred FFT
    products counted at length 6H (an upper bound: the real FFTs are of length 2H + K + 1 ≤ 4H + 1) at a twentieth
    of the dense flop rate."""
    h = int(harmonics) + 1
    if h - 1 <= DENSE_HARMONICS:
        return (2.0 * h) ** 3 * 2 / 3 * flop_seconds + 40.0 * h * h * flop_seconds
    n = 4 * h
    return 300 * 10.0 * n * np.log2(n) * flop_seconds * 20  # FFTs run far below the dense flop rate


def _dense(g, kappa, forcing, static_delta, parts):
    """The reference: the real (2H+1) system of one point (as one matrix of `solve_dense`), by LAPACK's gesv."""
    from scipy.linalg.lapack import dgesv
    h = g.size
    F1t, F2t = parts
    gr, gi = np.concatenate([g.real, g.real[1:]]), np.concatenate([g.imag, g.imag[1:]])
    At = F1t * gr
    At += F2t * gi
    At.reshape(-1)[::h + h] += 1.0  # the diagonal (2H+1 = h + h − 1 columns)
    b = g * forcing
    b[0] += static_delta
    rhs = np.concatenate([b.real, b.imag[1:]])
    with single_blas_thread():
        _, _, x, _ = dgesv(At.T, rhs)  # At.T: A in column order, no copy
    residual = float(np.linalg.norm(x @ At - rhs) / max(np.linalg.norm(rhs), 1e-300))
    y = x @ F1t  # F1 x
    delta = x[:h] + 0j
    delta[1:] += 1j * x[h:]
    r = y[:h] - forcing
    r[1:] += 1j * y[h:]
    return delta, r, residual


def real_parts(kappa, H):
    """F1ᵀ, F2ᵀ (2H+1, 2H+1), transposed (each balance matrix is then built in LAPACK's column order): the real
    balance in x = (Re δ_0..δ_H, Im δ_1..δ_H) is (I + γ_r F1 + γ_i F2) x = b, its rows scaled by the real and
    imaginary parts γ of g_n (row n of Re, then of Im, n ≥ 1). With T1 = κ_{n−m},
    T2 = κ_{n+m} (m ≥ 1; the δ_{−m} = conj δ_m), Σ_m κ_{n−m} δ_m = (T1 + T2) Re δ + i (T1 − T2) Im δ, which is
    also (F1 x) (its real parts, then its imaginary parts n ≥ 1; that of n = 0 is 0). Speed independent."""
    h = H + 1
    n = np.arange(h)
    # Σ_m κ_{n−m} δ_m over m = −H..H (the mesh damping acts on δ̇ only: no ė_m term)
    T1 = kappa[(n[:, None] - n[None, :]) + 2 * H]
    T2 = kappa[(n[:, None] + n[None, :]) + 2 * H]
    T2[:, 0] = 0.0
    pr, pi = T1.real + T2.real, T1.imag + T2.imag  # T1 + T2
    mr, mi = T1.real - T2.real, T1.imag - T2.imag  # T1 − T2
    del T1, T2  # the peak memory of a large H (`balance_memory`)
    F1t, F2t = np.empty((2, 2 * H + 1, 2 * H + 1))  # stored transposed: F1t[m, n] = F1[n, m]
    F1t[:h, :h], F1t[h:, :h], F1t[:h, h:], F1t[h:, h:] = pr.T, -mi[:, 1:].T, pi[1:].T, mr[1:, 1:].T
    F2t[:h, :h], F2t[h:, :h], F2t[:h, h:], F2t[h:, h:] = -pi.T, -mr[:, 1:].T, pr[1:].T, -mi[1:, 1:].T
    return F1t, F2t


def solve_dense(g, kappa, forcing, static_delta, *, residual=False):
    """δ_n (S, H+1), r_n = Σ_m κ_{n−m} δ_m − (k_m e_m)_n (S, H+1) and, with ``residual``, the relative residual
    (S,) of S balances at once (receptances g (S, H+1), one κ and forcing): the real (2H+1) systems of `real_parts`
    built by two row scalings and solved by batched LAPACK calls of `CACHE_BYTES` each (each matrix on its own: a
    speed's answer does not depend on the batch it is in, bit for bit)."""
    S, h = g.shape
    H = h - 1
    F1t, F2t = real_parts(kappa, H)
    gr = np.concatenate([g.real, g.real[:, 1:]], axis=1)
    gi = np.concatenate([g.imag, g.imag[:, 1:]], axis=1)
    b = g * forcing
    b[:, 0] += static_delta
    rhs = np.concatenate([b.real, b.imag[:, 1:]], axis=1)
    x = np.empty_like(rhs)
    res = np.empty(S)
    diagonal = np.arange(2 * H + 1)
    chunk = max(1, CACHE_BYTES // (8 * diagonal.size ** 2))  # matrices built and solved while in cache
    with single_blas_thread():
        for i in range(0, S, chunk):
            At = F1t * gr[i:i + chunk, None, :]  # Aᵀ: the rows of A scaled, as columns
            At += F2t * gi[i:i + chunk, None, :]
            At[:, diagonal, diagonal] += 1.0
            x[i:i + chunk] = np.linalg.solve(At.transpose(0, 2, 1), rhs[i:i + chunk, :, None])[..., 0]
            if residual:
                ax = np.einsum("sji,sj->si", At, x[i:i + chunk]) - rhs[i:i + chunk]
                res[i:i + chunk] = np.linalg.norm(ax, axis=1) / np.maximum(np.linalg.norm(rhs[i:i + chunk], axis=1),
                                                                           1e-300)
            del At
    delta = x[:, :h].astype(complex)
    delta[:, 1:] += 1j * x[:, h:]
    y = np.einsum("ji,sj->si", F1t, x)  # F1 x row by row (not a GEMM whose blocking depends on the batch size)
    r = y[:, :h] - forcing
    r[:, 1:] += 1j * y[:, h:]
    if not residual:
        return delta, r
    return delta, r, res


class _Convolution:
    """c_n = Σ_m κ_{n−m} δ_m for n = 0..H of a real signal's harmonics δ_0..δ_H (δ_{−m} = conj δ_m) and κ_j
    nonzero for |j| ≤ K (K ≤ 2H): the product of the real time signals of κ and δ by real FFTs of length
    L ≥ 2H + K + 1, the least circular convolution whose outputs |n| ≤ H take no alias (the product spans ±(H + K):
    a wrapped term n ± L lies beyond it). κ's signal made once."""

    def __init__(self, kappa, H):
        self.H = H
        nonzero = np.flatnonzero(kappa[2 * H:])
        K = int(nonzero[-1]) if nonzero.size else 0
        self.size = sfft.next_fast_len(2 * H + K + 1, real=True)
        self.kappa_signal = self.size * sfft.irfft(kappa[2 * H:2 * H + K + 1], self.size)  # Σ_j κ_j e^{2πijt/L}

    def __call__(self, d):
        """c_0..c_H of δ_0..δ_H (the last axis; any leading axes: one transform each)."""
        return sfft.rfft(self.kappa_signal * sfft.irfft(d, self.size, axis=-1), axis=-1)[..., :self.H + 1]


def _two_sided(x):
    """x_{−H..H} from x_{0..H} with x_{−n} = conj(x_n)."""
    return np.concatenate([np.conj(x[:0:-1]), x])


def solve_iterative(g, kappa, forcing, static_delta):
    """δ_n (S, H+1), r_n (S, H+1) and the relative residuals (S,) of S balances at once (receptances g (S, H+1),
    one κ and forcing) by `_gmres` in lockstep: GMRES on the real form of the two-sided system (δ_{−n} = conj δ_n)
    in the unknowns u_n = s_n δ_n, n = 0..H (s_0 = 1, s_n = √2) as 2H + 2 reals, whose Euclidean norm is that of the
    two-sided δ_{−H..H} (GMRES minimises the two-sided residual; Im u_0 stays 0: δ_0 is real, as in the dense
    reference); the convolutions by real FFTs (`_Convolution`), a batch's in one call; right-preconditioned by the
    mesh-periodic block solve. Each balance's arithmetic is its own: its answer does not depend on the batch it is
    in, bit for bit; batches of `LOCKSTEP_BYTES`."""
    g = np.atleast_2d(g)
    S, h = g.shape
    H = h - 1
    chunk = _lockstep_batch(h)
    if S > chunk:
        parts = [solve_iterative(g[i:i + chunk], kappa, forcing, static_delta) for i in range(0, S, chunk)]
        return tuple(np.concatenate(x) for x in zip(*parts))
    s = np.full(h, np.sqrt(2.0))
    s[0] = 1.0
    sg, inv = s * g, 1.0 / s
    b = g * forcing
    b[:, 0] = b[:, 0].real + static_delta
    conv = _Convolution(kappa, H)
    answer = np.zeros((S, h), complex)  # the convolution of each answer (its last product: the residual's; 0: x = 0)

    def product(x, rows, keep=False):
        u = x.view(complex)
        c = conv(u * inv)
        if keep:
            answer[rows] = c
        y = u + sg[rows] * c
        y[:, 0] = y[:, 0].real  # row Im 0 dropped, as the dense reference does (Im u_0 stays 0)
        return y.view(float)

    classes = _classes(kappa, H)  # κ's part, once for the batch
    blocks = [_preconditioner(_two_sided(gi), kappa, H, classes) for gi in g]
    M = None
    if blocks[0] is not None:  # the classes depend on κ alone: all or none
        def M(v, rows):
            u = v.view(complex) * inv
            return np.array([s * (blocks[i] @ _two_sided(ui))[H:] for i, ui in zip(rows, u)]).view(float)
    rhs = (s * b).view(float)
    scale = np.maximum(np.sqrt(_row_dots(rhs, rhs)), 1e-300)
    with single_blas_thread():
        x, residual = _gmres(product, rhs, M, TOLERANCE * scale, RESTART, MOST_RESTARTS)
    residual = residual / scale
    if not np.all(residual <= TOLERANCE):
        raise ConvergenceError(
            f"harmonic balance: the iterative solve of the {2 * H + 1}-harmonic mesh system reached a relative "
            f"residual of {residual.max():.3g} after {MOST_RESTARTS} restarts of {RESTART} (asked {TOLERANCE:g}); "
            "fewer --harmonics or a shorter excitation cycle (--cycle mesh) keep it to the dense solve")
    return x.view(complex) * inv, answer - forcing, residual


def _row_dots(a, b):
    """a_s · b_s of each row (a stacked BLAS product: each row's bits its own, in any batch)."""
    return np.matmul(a[:, None, :], b[:, :, None])[:, 0, 0]


def _gmres(product, b, precondition, tolerance, restart, most_restarts):
    """X (S, n) with ‖b_s − A_s x_s‖ ≤ ``tolerance`` (S,) for S systems by restarted GMRES in lockstep, and the true
    residuals (S,) of the X returned (computed at each restart: the stopping test). ``product(X, rows, keep)``:
    A_s x_s of the systems ``rows`` (``keep``: the residual's product of an answer); right-preconditioned by the
    linear maps ``precondition(V, rows)`` or none. Classical Gram–Schmidt against each system's basis, twice where
    `REORTHOGONALISE` asks it; the Hessenberg matrices' QR by Givens rotations, their product Qᵀ kept (the new
    column rotated by one small product, the residual estimate β |Qᵀ_{j+1,0}|). A system stops at its own
    step; the others go on."""
    S, n = b.shape
    x = np.zeros_like(b)
    r = b.copy()
    beta = np.sqrt(_row_dots(r, r))
    for _ in range(most_restarts):
        live = np.flatnonzero(beta > tolerance)
        if not live.size:
            break
        m = live.size
        V = np.empty((m, restart + 1, n))
        R = np.zeros((m, restart, restart))
        Qt = np.zeros((m, restart + 1, restart + 1))
        Qt[:, np.arange(restart + 1), np.arange(restart + 1)] = 1.0
        V[:, 0] = r[live] / beta[live, None]
        k = np.zeros(m, int)
        run = np.arange(m)  # the systems (positions in live) still iterating
        at, on = slice(None), live  # run as a slice while every system runs (views, not copies)
        for j in range(restart):
            q = V[at, j]
            w = product(q if precondition is None else precondition(q, on), on)
            col = np.empty((run.size, j + 2))
            for i, p in enumerate(run):  # each system's basis
                wi, Vp = w[i], V[p, :j + 1]
                before = math.sqrt(wi @ wi)
                hh = Vp @ wi
                wi -= hh @ Vp
                norm = math.sqrt(wi @ wi)
                if norm < REORTHOGONALISE * before:  # cancellation: a second pass, orthogonal to round-off again
                    h2 = Vp @ wi
                    wi -= h2 @ Vp
                    hh += h2
                    norm = math.sqrt(wi @ wi)
                col[i, :j + 1], col[i, j + 1] = hh, norm
            t = np.matmul(Qt[at, :j + 1, :j + 1], col[:, :j + 1, None])[:, :, 0]  # the earlier rotations
            a, c = t[:, j], col[:, j + 1]
            rho = np.hypot(a, c)
            safe = np.where(rho > 0, rho, 1.0)
            cj, sj = np.where(rho > 0, a / safe, 1.0)[:, None], np.where(rho > 0, c / safe, 0.0)[:, None]
            R[at, :j, j] = t[:, :j]
            R[at, j, j] = rho
            top, low = Qt[at, j, :j + 2], Qt[at, j + 1, :j + 2]
            Qt[at, j, :j + 2], Qt[at, j + 1, :j + 2] = cj * top + sj * low, cj * low - sj * top
            k[at] = j + 1
            going = (beta[on] * np.abs(Qt[at, j + 1, 0]) > tolerance[on]) & (c > 0.0)
            if going.all():
                V[at, j + 1] = w / c[:, None]
                continue
            V[run[going], j + 1] = w[going] / c[going, None]
            run = run[going]
            at, on = run, live[run]
            if not run.size:
                break
        steps = np.empty((m, n))
        for p in range(m):  # each system's least squares R y = β Qᵀ e_0
            y = solve_triangular(R[p, :k[p], :k[p]], beta[live[p]] * Qt[p, :k[p], 0])
            steps[p] = y @ V[p, :k[p]]
        x[live] += steps if precondition is None else precondition(steps, live)
        r[live] = b[live] - product(x[live], live, keep=True)
        beta[live] = np.sqrt(_row_dots(r[live], r[live]))
    return x, beta


def _period(kappa, H) -> int:
    """P: the greatest common divisor of the harmonics of the cycle with |κ| ≥ a tenth of the largest (a cycle of
    P mesh periods carries most of κ on the multiples of P; the tooth-to-tooth sidebands are far smaller)."""
    amp = np.abs(kappa[2 * H + 1:])
    if not (amp.size and amp.max() > 0):
        return 1
    return int(np.gcd.reduce(np.flatnonzero(amp >= 0.1 * amp.max()) + 1))


def _classes(kappa, H):
    """What the block preconditioner of κ takes from κ alone, the same for every receptance (`_preconditioner`):
    the residue classes' two-sided positions, their validity, the Toeplitz block κ_{(i−j)P} and the scatter
    index; None when the classes are larger than `MOST_BLOCK`."""
    P = _period(kappa, H)
    N = 2 * H + 1
    L = -(-N // P)
    if L > MOST_BLOCK:
        return None
    index = np.full(P * L, -1)
    index[:N] = np.arange(N)
    cls = index.reshape(L, P).T  # cls[r, j]: two-sided position of n = −H + r + jP (−1: past the end)
    valid = cls >= 0
    j = np.arange(L)
    lag = (j[:, None] - j[None, :]) * P  # κ_{(i−j)P}
    Tk = np.where(np.abs(lag) <= 2 * H, kappa[np.clip(lag + 2 * H, 0, 4 * H)], 0.0)
    return cls, valid, Tk, np.where(valid, cls, N)


def _preconditioner(g2, kappa, H, classes=False):
    """The exact inverse of I + diag(g) T_P, T_P the Toeplitz operator of κ on the multiples of P only: a batched
    dense solve per residue class n mod P (None when the classes are larger than `MOST_BLOCK`); ``classes``:
    `_classes` of κ when the caller made them once for several receptances."""
    classes = _classes(kappa, H) if classes is False else classes
    if classes is None:
        return None
    cls, valid, Tk, flat = classes
    N = 2 * H + 1
    L = Tk.shape[0]
    j = np.arange(L)
    gc = np.where(valid, g2[np.clip(cls, 0, N - 1)], 0.0)
    B = gc[:, :, None] * Tk[None]
    B[:, j, j] += 1.0
    B *= valid[:, :, None] | np.eye(L, dtype=bool)[None]  # padded rows: identity
    B *= valid[:, None, :] | np.eye(L, dtype=bool)[None]
    with single_blas_thread():
        inverse = np.linalg.inv(B)

    def apply(v):
        w = np.append(v, 0.0)[flat]
        out = np.zeros(N + 1, complex)
        out[flat] = np.einsum("rij,rj->ri", inverse, w)
        return out[:N]

    return spla.LinearOperator((N, N), matvec=apply, dtype=complex)
