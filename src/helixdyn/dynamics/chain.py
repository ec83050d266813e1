"""Batched solves of the structure without its mesh: x = S⁻¹ V for many (ω, Ω) at once, on the chains V touches.

Without the mesh the gear train falls apart into short beam chains (each shaft's lateral, axial and torsional
motion, once round-off entries of the assembly are dropped); a chain is a tree of nodes, and in a
minimum-degree order its Gaussian elimination fills almost nothing. S(ω, Ω) = K_s − ω² M + i ω (C₀ + Ω G) on a
chain is factored along that order's static pattern (no pivoting; the pattern, the order and the fill are found
once), vectorised over the batch of (harmonic, speed) pairs, instead of one sparse LU (~0.2 ms of SuperLU's
overhead) per harmonic. Every solve is checked by its residual; the few that fail are solved again by a sparse
LU with partial pivoting. `chain_kernel` holds the same elimination compiled with numba (the ``fast`` extra),
chosen for long batches.

Only the chains that V touches carry a response to the mesh force; the others are not solved (their rows of
S⁻¹V are zero).
"""
from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import connected_components

from ..kernel_choice import choose_kernel

__all__ = ["Chain", "Chains", "chains", "solve_chains", "solve_into", "RESIDUAL_TOLERANCE", "COMPILED_MIN_SOLVES"]

#: entries of an assembled matrix below this fraction of its largest are its round-off and are dropped (they would
#: couple the chains; the caller's check against the full D_n guards the drop)
DROP = 1e-15
#: a solve whose residual ‖S x − V‖ / ‖V‖ exceeds this is solved again by a sparse LU with pivoting
RESIDUAL_TOLERANCE = 1e-10
#: (ω, Ω) pairs of a run from which the compiled kernel (`chain_kernel`) is used when numba is installed: numba's
#: import and the load of the cached code cost ~0.5 s of CPU once per process (numba's own: its import ~0.2 s and
#: its typing and target registries ~0.25 s, whatever the kernel; a new install's first run compiles, ~5 s), and
#: it saves ~0.18 ms a pair on yuan2018 (~10 against ~190 µs for its 6 chains, `bench/bench_chains.py`), so it repays
#: the load from ~3000 pairs and the first compile from ~30000; the choice depends on the count only (not on what
#: a process loaded before: a worker and the caller give the same bits); a harmonic-balance point (H pairs, ~5 ms
#: saved) repays the load only from ~100 points a process, so it is not compiled by default;
#: ``HELIXDYN_CHAIN_SOLVER=numpy|compiled`` chooses for every run
COMPILED_MIN_SOLVES = 10000


@dataclass
class Chain:
    """One connected chain of S that V touches, in its elimination order: the matrices as COO entries and the
    static pattern of the elimination (``below[ptr[k]:ptr[k+1]]``: the rows i > k of L's column k, which are
    also the columns j > k of U's row k: the pattern is symmetric)."""

    rows: np.ndarray  # (m,) positions of the chain's DOFs in the caller's order, in elimination order
    i: np.ndarray  # (nnz,) COO rows and columns (elimination order)
    j: np.ndarray
    K: np.ndarray  # (nnz,) K_s
    M: np.ndarray
    C: np.ndarray  # C₀ (structural, bearing damping; no mesh damping)
    G: np.ndarray  # G per unit pinion speed
    v: np.ndarray  # (m,) V on the chain
    ptr: np.ndarray  # (m+1,)
    below: np.ndarray
    fill: np.ndarray  # (2, f) entries of L + U outside the pattern of S
    # the compiled kernel's program: slots of L + U (S's COO entries first, in their order, then the fill)
    slot_count: int = 0
    diag: np.ndarray = None  # (m,) the pivots' slots
    lower: np.ndarray = None  # (len(below),) slot of L[i, k] for each i of below[ptr[k]:ptr[k+1]]
    upper: np.ndarray = None  # (len(below),) slot of U[k, i]
    update: np.ndarray = None  # slots of (i, j) over i, j in below[ptr[k]:ptr[k+1]], row-major, from update_ptr[k]
    update_ptr: np.ndarray = None  # (m+1,)

    @property
    def size(self) -> int:
        """m, the chain's DOFs."""
        return self.rows.size

    @property
    def operations(self) -> int:
        """Complex multiply-adds of one factorisation and solve (the FLOP floor's count)."""
        r = np.diff(self.ptr)
        return int(np.sum(r * r) + 2 * np.sum(r) + self.i.size)

    def sparse(self, w, omega):
        """S(w, Ω) of the chain as a CSC matrix (the fallback's and the tests' reference)."""
        vals = self.K - w * w * self.M + 1j * w * (self.C + omega * self.G)
        return sp.csc_matrix((vals, (self.i, self.j)), shape=(self.size, self.size))


def _with_program(ch: Chain) -> Chain:
    """``ch`` with its compiled kernel's program (the slots each elimination step reads and updates)."""
    m, nnz = ch.size, ch.i.size
    pos = np.full((m, m), -1, np.int64)
    pos[ch.i, ch.j] = np.arange(nnz)
    pos[ch.fill[0], ch.fill[1]] = nnz + np.arange(ch.fill.shape[1])
    empty = np.flatnonzero(pos[np.arange(m), np.arange(m)] < 0)  # a zero pivot (the residual check catches it)
    pos[empty, empty] = nnz + ch.fill.shape[1] + np.arange(empty.size)
    steps = [ch.below[ch.ptr[k]:ch.ptr[k + 1]] for k in range(m)]
    ch.slot_count = nnz + ch.fill.shape[1] + empty.size
    ch.diag = pos[np.arange(m), np.arange(m)]
    ch.lower = np.concatenate([pos[R, k] for k, R in enumerate(steps)] + [np.zeros(0, np.int64)])
    ch.upper = np.concatenate([pos[k, R] for k, R in enumerate(steps)] + [np.zeros(0, np.int64)])
    ch.update = np.concatenate([pos[R[:, None], R[None, :]].ravel() for R in steps] + [np.zeros(0, np.int64)])
    ch.update_ptr = np.concatenate([[0], np.cumsum([R.size * R.size for R in steps])]).astype(np.int64)
    return ch


def _touch_order(ch: Chain):
    """The compiled kernel's program of ``ch`` with its slots renumbered in the order the elimination first touches
    them (each step's pivot, its column of L, then its updates and row of U): the slots a step reads and writes lie
    close together in the work array (fewer cache lines and pages for the same arithmetic). Returns (source: the
    COO entry of each new slot, −1 for the fill; diag, lower, upper, update renumbered)."""
    seq = []
    for k in range(ch.size):
        a, b = ch.ptr[k], ch.ptr[k + 1]
        r = b - a
        update = ch.update[ch.update_ptr[k]:ch.update_ptr[k + 1]].reshape(r, r)
        pairs = np.stack([update, np.broadcast_to(ch.upper[a:b], (r, r))], axis=2).reshape(r, 2 * r)
        seq += [ch.diag[k:k + 1], np.column_stack([ch.lower[a:b], pairs]).ravel()]  # as `_factor` runs
    seq = np.concatenate(seq + [np.arange(ch.slot_count)])  # every slot (a zero pivot's, an untouched one's) last
    _, first = np.unique(seq, return_index=True)
    old = seq[np.sort(first)]  # old slot of each new slot
    new = np.empty(ch.slot_count, np.int64)
    new[old] = np.arange(ch.slot_count)
    source = np.where(old < ch.i.size, old, -1).astype(np.int64)
    return source, new[ch.diag], new[ch.lower], new[ch.upper], new[ch.update]


class Chains(list):
    """The `Chain` s of one structure (a list), with their programs concatenated for one call of the compiled
    kernel (made once, on first use)."""

    def packed(self):
        """(at, the concatenated arrays) of `chain_kernel.solve_chains`: the chains' programs in `_touch_order`."""
        if getattr(self, "_packed", None) is None:
            names = ("i", "j", "K", "M", "C", "G", "v", "ptr", "below", "diag", "lower", "upper", "update",
                     "update_ptr")
            cat = {k: np.concatenate([getattr(c, k) for c in self]) for k in names}
            touched = [_touch_order(c) for c in self]
            cat["source"] = np.concatenate([x[0] for x in touched])
            for n, k in enumerate(("diag", "lower", "upper", "update")):
                cat[k] = np.concatenate([x[n + 1] for x in touched])
            at = np.zeros((len(self) + 1, 5), np.int64)
            at[1:] = np.cumsum([(c.size, c.i.size, c.below.size, c.update.size, c.slot_count) for c in self], axis=0)
            slots = np.array([c.slot_count for c in self], np.int64)
            self._packed = (at, *(cat[k] for k in names[:9]), slots, *(cat[k] for k in names[9:]), cat["source"])
        return self._packed

    def work_shape(self):
        """(most slots, most DOFs) of a chain: the compiled kernel's work arrays' sizes, found once."""
        if getattr(self, "_work_shape", None) is None:
            packed = self.packed()
            self._work_shape = (int(packed[10].max()), int(np.diff(packed[0][:, 0]).max()))
        return self._work_shape

    def rows(self):
        """The chains' ``rows`` concatenated (`solve_into`'s columns), made once."""
        if getattr(self, "_rows", None) is None:
            self._rows = np.concatenate([c.rows for c in self]).astype(np.int64)
        return self._rows


def _dropped(A):
    A = sp.csr_matrix(A, dtype=float, copy=True)
    if A.nnz:
        A.data[np.abs(A.data) <= DROP * np.abs(A.data).max()] = 0.0
        A.eliminate_zeros()
    return A


def minimum_degree(pattern):
    """Elimination order of a symmetric sparsity pattern (m × m) by minimum degree, and each pivot's later
    neighbours in that order (the static pattern of L): (order (m,), [neighbours of the k-th pivot])."""
    m = pattern.shape[0]
    coo = sp.coo_matrix(pattern)
    adj = [set() for _ in range(m)]
    for a, b in zip(coo.row, coo.col):
        if a != b:
            adj[a].add(int(b))
            adj[b].add(int(a))
    left = set(range(m))
    order, later = [], []
    while left:
        k = min(left, key=lambda x: (len(adj[x]), x))
        nb = adj[k]
        for a in nb:
            adj[a] |= nb - {a}
            adj[a].discard(k)
        order.append(k)
        later.append(set(nb))
        left.remove(k)
        adj[k] = set()
    return np.array(order, int), later


def chains(K, M, C, G, V) -> Chains:
    """The `Chain` s of S = K − ω² M + iω (C + Ω G) that V touches (sparse n × n matrices, V (n,))."""
    mats = [_dropped(A) for A in (K, M, C, G)]
    pattern = sp.csr_matrix(sum(abs(A) for A in mats))
    count, label = connected_components(pattern, directed=False)
    V = np.asarray(V, float)
    out = Chains()
    for c in np.unique(label[V != 0]):
        idx = np.flatnonzero(label == c)
        order, later = minimum_degree(pattern[idx][:, idx])
        rows = idx[order]
        position = np.empty(order.size, int)
        position[order] = np.arange(order.size)
        below = [np.sort(position[list(s)]) for s in later]
        ptr = np.concatenate([[0], np.cumsum([b.size for b in below])]).astype(np.int64)
        local = sp.coo_matrix(pattern[rows][:, rows])
        vals = [np.asarray(A[rows][:, rows][local.row, local.col]).ravel() for A in mats]
        filled = np.zeros((rows.size, rows.size), bool)
        for k, b in enumerate(below):
            filled[b, k] = filled[k, b] = True
            filled[np.ix_(b, b)] = True
        filled[local.row, local.col] = False
        out.append(_with_program(Chain(
            rows, local.row.astype(np.int64), local.col.astype(np.int64), *vals, V[rows].copy(), ptr,
            np.concatenate(below).astype(np.int64) if below else np.zeros(0, np.int64),
            np.array(np.nonzero(filled), np.int64))))
    return out


def _eliminate(ch: Chain, w, omega):
    """x (N, m) of the batch by the static elimination on the chain's program (its L + U slots), vectorised over
    the batch (numpy; the batch innermost: each step's slots are contiguous rows), and the failed solves (N,)."""
    N, m = w.size, ch.size
    vals = ch.K[:, None] - (w * w) * ch.M[:, None] + (1j * w) * (ch.C[:, None] + omega * ch.G[:, None])
    A = np.zeros((ch.slot_count, N), complex)
    A[:ch.i.size] = vals
    y = np.repeat(ch.v.astype(complex)[:, None], N, axis=1)
    ptr, below, lower, upper, diag = ch.ptr, ch.below, ch.lower, ch.upper, ch.diag
    for k in range(m):
        a, b = ptr[k], ptr[k + 1]
        if a < b:
            lk = A[lower[a:b]] / A[diag[k]]
            A[lower[a:b]] = lk
            A[ch.update[ch.update_ptr[k]:ch.update_ptr[k + 1]]] -= (lk[:, None] * A[upper[a:b]][None]).reshape(-1, N)
            y[below[a:b]] -= lk * y[k]
    for k in range(m - 1, -1, -1):
        a, b = ptr[k], ptr[k + 1]
        if a < b:
            y[k] -= np.einsum("jn,jn->n", A[upper[a:b]], y[below[a:b]])
        y[k] /= A[diag[k]]
    r = np.zeros((m, N), complex)
    np.add.at(r, ch.i, vals * y[ch.j])
    ok = np.linalg.norm(r - ch.v[:, None], axis=0) <= RESIDUAL_TOLERANCE * np.linalg.norm(ch.v)
    return y.T, ~(ok & np.all(np.isfinite(y), axis=0))


def _eliminate_batches(ch: Chain, w, omega, batch):
    """(x (N, m), the solves that failed) of one chain by `_eliminate`, ``batch`` solves at a time."""
    x = np.empty((w.size, ch.size), complex)
    bad = []
    for a in range(0, w.size, batch):
        x[a:a + batch], fail = _eliminate(ch, w[a:a + batch], omega[a:a + batch])
        bad.extend(a + np.flatnonzero(fail))
    return x, bad


_WORK = threading.local()  # the compiled kernel's work arrays, per thread and lane count, kept (grown as needed)


def _work(slots, m, lanes):
    """Work arrays of the compiled kernel for chains up to ``slots`` slots and ``m`` DOFs, ``lanes`` solves at a time
    (this thread's)."""
    kept = getattr(_WORK, "arrays", None)
    if kept is None:
        kept = _WORK.arrays = {}
    have = kept.get(lanes)
    if have is None or have[0].shape[0] < slots or have[1].shape[1] < m:
        have = kept[lanes] = (np.zeros((slots, 2, lanes)), np.zeros((6, m, lanes)), np.zeros((5, lanes)))
    return have


def _kernel(solves):
    def load():
        from . import chain_kernel
        return chain_kernel

    return choose_kernel("HELIXDYN_CHAIN_SOLVER", solves >= COMPILED_MIN_SOLVES, load)


def compiled(solves) -> bool:
    """Whether `solve_chains` takes the compiled kernel for a run of ``solves`` (ω, Ω) pairs."""
    return _kernel(solves) is not None


def _pairs(w, omega):
    """w (N,) and Ω (N,) as writable contiguous float arrays (one specialisation of the compiled kernel)."""
    w = np.array(w, float).ravel()
    speeds = np.empty_like(w)
    speeds[:] = np.asarray(omega, float).ravel() if np.ndim(omega) else omega
    return w, speeds


def _compiled(kernel, chain_list, w, omega, x, place):
    """The compiled kernel's solves of every chain into x[:, place[rows of the chain]]: the flags (chain, N) of the
    solves to redo."""
    chain_list = chain_list if isinstance(chain_list, Chains) else Chains(chain_list)
    packed = chain_list.packed()
    lanes = min(kernel.LANES, max(-(-w.size // kernel.VECTOR), 1) * kernel.VECTOR)  # a short batch: a short stride
    work = _work(*chain_list.work_shape(), lanes)
    return kernel.solve_chains(*packed, w, omega, place, x, RESIDUAL_TOLERANCE, *work)


def _redo(ch: Chain, w, omega):
    """S⁻¹ V of the chain at one (w, Ω) by a sparse LU with partial pivoting (a failed solve's fallback)."""
    return spla.splu(ch.sparse(w, omega), permc_spec="MMD_AT_PLUS_A").solve(ch.v.astype(complex))


def solve_chains(chain_list, w, omega, *, batch=256, solves=None):
    """x = S⁻¹ V on each chain at frequencies w (N,) and pinion speeds omega (N,) [rad/s]: a list of (N, m)
    complex arrays, one per chain; every solve checked by its residual (`RESIDUAL_TOLERANCE`), the failures
    solved again by a sparse LU with partial pivoting. ``solves``: the run's (ω, Ω) pairs (chooses the kernel;
    default this call's). Returns (list, number of solves redone)."""
    w, omega = _pairs(w, omega)
    kernel = _kernel(w.size if solves is None else solves)
    if kernel is not None and chain_list:
        total = sum(ch.size for ch in chain_list)
        x_all = np.empty((w.size, total), complex)
        flags = _compiled(kernel, chain_list, w, omega, x_all, np.arange(total))
        at = np.concatenate([[0], np.cumsum([ch.size for ch in chain_list])])
        parts = [(x_all[:, at[c]:at[c + 1]], np.flatnonzero(flags[c])) for c in range(len(chain_list))]
    else:
        parts = [_eliminate_batches(ch, w, omega, batch) for ch in chain_list]
    out, redone = [], 0
    for ch, (x, bad) in zip(chain_list, parts):
        for n in bad:
            x[n] = _redo(ch, w[n], omega[n])
        redone += len(bad)
        out.append(x)
    return out, redone


def solve_into(chain_list, w, omega, out, *, solves=None) -> int:
    """`solve_chains` written into ``out`` (N, n) complex, C-contiguous: out[:, ch.rows] = x of each chain (the other
    columns untouched; the compiled kernel writes there directly). Returns the number of solves redone."""
    w, omega = _pairs(w, omega)
    kernel = _kernel(w.size if solves is None else solves)
    if kernel is None or not chain_list:
        xs, redone = solve_chains(chain_list, w, omega, solves=solves)
        for x, ch in zip(xs, chain_list):
            out[:, ch.rows] = x
        return redone
    chain_list = chain_list if isinstance(chain_list, Chains) else Chains(chain_list)
    flags = _compiled(kernel, chain_list, w, omega, out, chain_list.rows())
    redone = 0
    for ch, bad in zip(chain_list, flags if flags.any() else ()):
        for n in np.flatnonzero(bad):
            out[n, ch.rows] = _redo(ch, w[n], omega[n])
            redone += 1
    return redone
