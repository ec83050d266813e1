"""The harmonic-balance system on the mesh coordinate, dense for small H and iterative for large H.

The equations (`harmonic_balance`) for the DTE harmonics δ_n, |n| ≤ H, with δ_{−n} = conj(δ_n):

    δ_n + g_n Σ_m κ_{n−m} δ_m = b_n,   b_n = g_n (k_m e_m)_n + Vᵀ K̄⁺F δ_{n0}.

Up to `DENSE_HARMONICS` they are solved densely (the reference: a real (2H+1) system, O(H²) memory, O(H³) time).
Beyond it the dense matrices of a long excitation cycle (a hunting cycle of thousands of mesh periods: H in the
ten thousands) do not fit in memory, and the same two-sided system is solved by GMRES (scipy.sparse.linalg) with
the convolution Σ_m κ_{n−m} δ_m done by FFT (O(H log H) per product, O(H) memory). Its preconditioner is the
exact solve of the mesh-periodic part of the operator: κ of a cycle of P mesh periods is concentrated on the
multiples of P (the tooth-to-tooth errors add small sidebands), and keeping only κ_{jP} decouples the harmonics
into the P residue classes n mod P, each a small dense block of about (2H+1)/P unknowns. The iteration stops at a
relative residual of `TOLERANCE`, which is reported like the dense solve's; a solve that does not reach it raises
`ConvergenceError`.
"""
from __future__ import annotations

import numpy as np
import scipy.fft as sfft
import scipy.sparse.linalg as spla

from ..errors import ConvergenceError
from ..threads import single_blas_thread

__all__ = ["solve_balance", "solve_dense", "real_parts",
           "balance_memory", "balance_seconds", "DENSE_HARMONICS", "SWEEP_DENSE_HARMONICS",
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
#: GMRES restart length and most restarts
RESTART, MOST_RESTARTS = 60, 40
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
    return _iterative(g, kappa, forcing, static_delta)


def balance_memory(harmonics: int) -> float:
    """Peak bytes of `solve_balance` at H harmonics (dense: index arrays, K1, K2, P, Q and the real system)."""
    h = int(harmonics) + 1
    if h - 1 <= DENSE_HARMONICS:
        return 150.0 * h * h
    # Krylov basis, FFT work arrays, the preconditioner's blocks counted at half the largest allowed (a factor 2)
    return 16.0 * (2 * h) * (RESTART + 20 + 1.5 * MOST_BLOCK)


def balance_seconds(harmonics: int, flop_seconds: float) -> float:
    """Seconds of `solve_balance` at H harmonics: the dense LU of the (2H+1) real system, or a few hundred FFT
    products of length ≈ 6H (counted at a twentieth of the dense flop rate)."""
    h = int(harmonics) + 1
    if h - 1 <= DENSE_HARMONICS:
        return (2.0 * h) ** 3 * 2 / 3 * flop_seconds + 40.0 * h * h * flop_seconds
    n = 6 * h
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
    """c_n = Σ_{|m| ≤ H} κ_{n−m} d_m for |n| ≤ H by FFT, the transform of κ computed once."""

    def __init__(self, kappa, H):
        self.H = H
        self.size = sfft.next_fast_len(6 * H + 1)
        self.kappa_hat = sfft.fft(kappa, self.size)

    def __call__(self, d):
        full = sfft.ifft(self.kappa_hat * sfft.fft(d, self.size))
        return full[2 * self.H:4 * self.H + 1]  # output index k is n = k − 3H (κ from −2H, d from −H)


def _two_sided(x):
    """x_{−H..H} from x_{0..H} with x_{−n} = conj(x_n)."""
    return np.concatenate([np.conj(x[:0:-1]), x])


def _iterative(g, kappa, forcing, static_delta):
    """GMRES on the two-sided complex system with an FFT product and the mesh-periodic block preconditioner."""
    H = g.size - 1
    g2 = _two_sided(g)
    b = g2 * _two_sided(forcing)
    b[H] += static_delta
    conv = _Convolution(kappa, H)
    N = 2 * H + 1

    def product(d):
        return d + g2 * conv(d)

    A = spla.LinearOperator((N, N), matvec=product, dtype=complex)
    M = _preconditioner(g2, kappa, H)
    scale = max(np.linalg.norm(b), 1e-300)
    with single_blas_thread():
        d, info = spla.gmres(A, b, rtol=TOLERANCE, atol=0.0, restart=RESTART, maxiter=MOST_RESTARTS, M=M)
    residual = float(np.linalg.norm(product(d) - b) / scale)
    if info != 0 or not residual <= 10 * TOLERANCE:
        raise ConvergenceError(
            f"harmonic balance: the iterative solve of the {N}-harmonic mesh system reached a relative residual of "
            f"{residual:.3g} after {MOST_RESTARTS} restarts of {RESTART} (asked {TOLERANCE:g}); fewer --harmonics "
            "or a shorter excitation cycle (--cycle mesh) keep it to the dense solve")
    delta = 0.5 * (d[H:] + np.conj(d[H::-1]))  # the conjugate symmetry, held to the residual, made exact
    return delta, conv(_two_sided(delta))[H:] - forcing, residual


def _period(kappa, H) -> int:
    """P: the greatest common divisor of the harmonics of the cycle with |κ| ≥ a tenth of the largest (a cycle of
    P mesh periods carries most of κ on the multiples of P; the tooth-to-tooth sidebands are far smaller)."""
    amp = np.abs(kappa[2 * H + 1:])
    if not (amp.size and amp.max() > 0):
        return 1
    return int(np.gcd.reduce(np.flatnonzero(amp >= 0.1 * amp.max()) + 1))


def _preconditioner(g2, kappa, H):
    """The exact inverse of I + diag(g) T_P, T_P the Toeplitz operator of κ on the multiples of P only: a batched
    dense solve per residue class n mod P (None when the classes are larger than `MOST_BLOCK`)."""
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
    gc = np.where(valid, g2[np.clip(cls, 0, N - 1)], 0.0)
    B = gc[:, :, None] * Tk[None]
    B[:, j, j] += 1.0
    B *= valid[:, :, None] | np.eye(L, dtype=bool)[None]  # padded rows: identity
    B *= valid[:, None, :] | np.eye(L, dtype=bool)[None]
    with single_blas_thread():
        inverse = np.linalg.inv(B)
    flat = np.where(valid, cls, N)

    def apply(v):
        w = np.append(v, 0.0)[flat]
        out = np.zeros(N + 1, complex)
        out[flat] = np.einsum("rij,rj->ri", inverse, w)
        return out[:N]

    return spla.LinearOperator((N, N), matvec=apply, dtype=complex)
