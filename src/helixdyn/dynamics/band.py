"""Batched banded solves of the structure without its mesh: x = S⁻¹ V for many (ω, Ω) at once.

Without the mesh the gear train falls apart into short beam chains (each shaft's lateral, axial and torsional
motion, once round-off entries of the assembly are dropped), and each chain, in a bandwidth-reducing order, is a
band matrix of half-bandwidth b ≈ 2-7. S(ω, Ω) = K_s − ω² M + i ω (C₀ + Ω G) on a chain is factored by Gaussian
elimination within its band (no pivoting: m b² complex multiply-adds, against SuperLU's ~0.2 ms of overhead per
call), vectorised over the batch of (harmonic, speed) pairs; every solve is checked by its residual and the
few that fail are solved again by a sparse LU with partial pivoting. `band_kernel` holds the same elimination
compiled with numba (the ``fast`` extra), chosen for long batches.

Only the chains that V touches carry a response to the mesh force; the others are not solved (their rows of
S⁻¹V are zero).
"""
from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import connected_components, reverse_cuthill_mckee

from ..errors import InputError

__all__ = ["BandedChain", "chains", "solve_chains", "RESIDUAL_TOLERANCE", "COMPILED_MIN_SOLVES"]

#: entries of an assembled matrix below this fraction of its largest are its round-off and are dropped (they would
#: couple the chains and widen the band; the caller's check against the full D_n guards the drop)
DROP = 1e-15
#: a banded solve whose residual ‖S x − V‖ / ‖V‖ exceeds this is solved again by a sparse LU with pivoting
RESIDUAL_TOLERANCE = 1e-10
#: solves in one call from which the compiled kernel (`band_kernel`) is used when numba is installed
#: (``HELIXDYN_BAND_SOLVER=numpy|compiled`` chooses for every call)
COMPILED_MIN_SOLVES = 2000


@dataclass
class BandedChain:
    """One connected chain of S that V touches, in its bandwidth-reducing order, as band arrays (m, 2b+1):
    ``A[i, j − i + b] = A_ij``."""

    rows: np.ndarray  # (m,) positions of the chain's DOFs in the caller's order
    b: int  # half-bandwidth
    K: np.ndarray  # (m, 2b+1) K_s
    M: np.ndarray
    C: np.ndarray  # C₀ (structural, bearing damping; no mesh damping)
    G: np.ndarray  # G per unit pinion speed
    v: np.ndarray  # (m,) V on the chain

    @property
    def size(self) -> int:
        return self.rows.size

    def sparse(self, w, omega):
        """S(w, Ω) of the chain as a CSC matrix (the fallback's and the tests' reference)."""
        m, b = self.size, self.b
        i, o = np.nonzero((self.K != 0) | (self.M != 0) | (self.C != 0) | (self.G != 0))
        vals = self.K[i, o] - w * w * self.M[i, o] + 1j * w * (self.C[i, o] + omega * self.G[i, o])
        return sp.csc_matrix((vals, (i, i + o - b)), shape=(m, m))


def _dropped(A):
    A = sp.csr_matrix(A, dtype=float, copy=True)
    if A.nnz:
        A.data[np.abs(A.data) <= DROP * np.abs(A.data).max()] = 0.0
        A.eliminate_zeros()
    return A


def chains(K, M, C, G, V) -> list[BandedChain]:
    """The `BandedChain` s of S = K − ω² M + iω (C + Ω G) that V touches (sparse n × n matrices, V (n,))."""
    mats = [_dropped(A) for A in (K, M, C, G)]
    pattern = sp.csr_matrix(sum(abs(A) for A in mats))
    count, label = connected_components(pattern, directed=False)
    V = np.asarray(V, float)
    out = []
    for c in np.unique(label[V != 0]):
        idx = np.flatnonzero(label == c)
        local = pattern[idx][:, idx]
        p = np.asarray(reverse_cuthill_mckee(local, symmetric_mode=True), int)
        rows = idx[p]
        coo = sp.coo_matrix(pattern[rows][:, rows])
        b = int(np.max(np.abs(coo.row - coo.col))) if coo.nnz else 0
        bands = []
        for A in mats:
            a = sp.coo_matrix(A[rows][:, rows])
            band = np.zeros((rows.size, 2 * b + 1))
            band[a.row, a.col - a.row + b] = a.data
            bands.append(band)
        out.append(BandedChain(rows, b, *bands, V[rows].copy()))
    return out


def _values(chain: BandedChain, w, omega):
    """(N, m, 2b+1) complex band values of S at frequencies w (N,) and speeds omega (N,)."""
    w = np.asarray(w, float)[:, None, None]
    om = np.asarray(omega, float)[:, None, None]
    return chain.K - (w * w) * chain.M + (1j * w) * (chain.C + om * chain.G)


def _eliminate(A, y, b):
    """Solve the batch of band systems A (N, m, 2b+1) x = y (N, m) in place (no pivoting); returns x (in y)."""
    N, m, width = A.shape
    F = A.reshape(N, m * width)
    s0, item = F.strides[0], F.itemsize
    f = lambda i, j: 2 * b * i + j + b  # noqa: E731 - flat position of A_ij in a row of F
    pivots = []
    for k in range(m):
        bk = min(b, m - 1 - k)
        start = f(k, k)
        row = F[:, start:start + bk + 1]
        pivots.append((start, bk))
        if bk == 0:
            continue
        slab = np.lib.stride_tricks.as_strided(F[:, f(k + 1, k):], shape=(N, bk, bk + 1),
                                               strides=(s0, 2 * b * item, item), writeable=True)
        lk = slab[:, :, 0] / row[:, :1]
        slab[:, :, 1:] -= lk[:, :, None] * row[:, None, 1:]
        y[:, k + 1:k + bk + 1] -= lk * y[:, k:k + 1]
    for k in range(m - 1, -1, -1):
        start, bk = pivots[k]
        acc = y[:, k]
        if bk:
            acc = acc - np.einsum("nj,nj->n", F[:, start + 1:start + bk + 1], y[:, k + 1:k + bk + 1])
        y[:, k] = acc / F[:, start]
    return y


def band_product(chain: BandedChain, values, x):
    """S x for the batch: values (N, m, 2b+1), x (N, m) -> (N, m)."""
    N, m = x.shape
    b = chain.b
    pad = np.zeros((N, m + 2 * b), x.dtype)
    pad[:, b:b + m] = x
    win = np.lib.stride_tricks.sliding_window_view(pad, 2 * b + 1, axis=1)  # (N, m, 2b+1): x_{i-b..i+b}
    return np.einsum("nio,nio->ni", values, win)


def _kernel(solves):
    choice = os.environ.get("HELIXDYN_BAND_SOLVER", "auto").strip() or "auto"
    if choice not in ("auto", "numpy", "compiled"):
        raise InputError("HELIXDYN_BAND_SOLVER", f"must be auto, numpy or compiled, got {choice!r}")
    if choice == "numpy" or (choice == "auto" and solves < COMPILED_MIN_SOLVES):
        return None
    try:
        from . import band_kernel
    except ImportError:
        if choice == "compiled":
            raise InputError("HELIXDYN_BAND_SOLVER", "compiled needs numba: pip install 'helixdyn[fast]'") from None
        return None
    return band_kernel


def solve_chains(chain_list, w, omega, *, batch=4096):
    """x = S⁻¹ V on each chain at frequencies w (N,) and pinion speeds omega (N,) [rad/s]: a list of (N, m)
    complex arrays, one per chain; every solve checked by its residual (`RESIDUAL_TOLERANCE`), the failures
    solved again by a sparse LU with partial pivoting. Returns (list, number of solves redone)."""
    w = np.asarray(w, float).ravel()
    omega = np.broadcast_to(np.asarray(omega, float), w.shape).ravel()
    kernel = _kernel(w.size * len(chain_list))
    out, redone = [], 0
    for ch in chain_list:
        x = np.empty((w.size, ch.size), complex)
        if kernel is not None:
            bad = kernel.solve_band(ch.K, ch.M, ch.C, ch.G, ch.v, ch.b, w, omega, x, RESIDUAL_TOLERANCE)
            bad = np.flatnonzero(bad)
        else:
            bad = []
            for a in range(0, w.size, batch):
                sl = slice(a, a + batch)
                vals = _values(ch, w[sl], omega[sl])
                y = np.broadcast_to(ch.v.astype(complex), (vals.shape[0], ch.size)).copy()
                x[sl] = _eliminate(vals.copy(), y, ch.b)
                r = band_product(ch, vals, x[sl]) - ch.v
                ok = np.linalg.norm(r, axis=1) <= RESIDUAL_TOLERANCE * np.linalg.norm(ch.v)
                bad.extend(a + np.flatnonzero(~(ok & np.all(np.isfinite(x[sl]), axis=1))))
        for i in bad:
            x[i] = spla.splu(ch.sparse(w[i], omega[i]), permc_spec="MMD_AT_PLUS_A").solve(ch.v.astype(complex))
        redone += len(bad)
        out.append(x)
    return out, redone
