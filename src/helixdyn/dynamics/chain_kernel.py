"""`chain`'s static elimination compiled with numba: a whole batch of (ω, Ω) in one call.

The same algorithm as `chain._eliminate` (the minimum-degree order's static pattern, no pivoting, then the
residual of every solve), on the chain's compact program (`chain.Chain.slot_count` entries of L + U, the slots
each elimination step reads and updates): up to ``LANES`` solves at a time, with the lane innermost, so that every
step is one contiguous loop over the lanes (vectorised by the compiler). A slot's real and imaginary parts are
one row of the work array (slot, 2, lanes), whose lane stride is the caller's (`chain`: the batch's lanes rounded
up to whole ``VECTOR`` s, at most ``LANES``): a short batch (a harmonic-balance point's 31 harmonics) then works on
half the memory of a long one's layout instead of on every other half row of it (fewer pages and cache lines).
Imported only when numba is installed (``pip install helixdyn[fast]``); the compiled code is cached next to this
file (or in numba's user cache where the install is read-only).
"""
from __future__ import annotations

import numpy as np
from numba import njit

#: most solves eliminated together: their slots of L + U (real and imaginary) stay in the core's cache
LANES = 64
#: lanes the compiler's vectorised loop takes at a time (the loops over the lanes run to a multiple of it: a
#: remainder would run lane by lane, ~5× slower for the 31 harmonics of a harmonic-balance point)
VECTOR = 16


@njit(cache=True, error_model="numpy")
def _assemble(source, K, M, C, G, v, ww, w2, wd, nb, A, yre, yim):  # pragma: no cover - compiled
    """S's values into their slots (``source``: each slot's COO entry, −1: the fill's, zeroed), y = v."""
    for s in range(source.size):
        e = source[s]
        if e < 0:
            for b in range(nb):
                A[s, 0, b] = 0.0
                A[s, 1, b] = 0.0
        else:
            k, mm, c, g = K[e], M[e], C[e], G[e]
            for b in range(nb):
                A[s, 0, b] = k - w2[b] * mm
                A[s, 1, b] = ww[b] * c + wd[b] * g
    for k in range(v.size):
        for b in range(nb):
            yre[k, b] = v[k]
            yim[k, b] = 0.0


@njit(cache=True, error_model="numpy")
def _factor(ptr, below, diag, lower, upper, update, update_ptr, nb, A, yre, yim, pre, pim, lre,
            lim):  # pragma: no cover - compiled
    """L U in the slots (pre, pim: the pivots' reciprocals), and the forward substitution of y."""
    for k in range(ptr.size - 1):
        d = diag[k]
        for b in range(nb):
            a, c = A[d, 0, b], A[d, 1, b]
            q = 1.0 / (a * a + c * c)
            pre[k, b] = a * q
            pim[k, b] = -c * q
        r = ptr[k + 1] - ptr[k]
        for p in range(r):
            i, s = below[ptr[k] + p], lower[ptr[k] + p]
            for b in range(nb):
                a, c = A[s, 0, b], A[s, 1, b]
                lr = a * pre[k, b] - c * pim[k, b]
                li = a * pim[k, b] + c * pre[k, b]
                A[s, 0, b], A[s, 1, b], lre[b], lim[b] = lr, li, lr, li
                yre[i, b] -= lr * yre[k, b] - li * yim[k, b]
                yim[i, b] -= lr * yim[k, b] + li * yre[k, b]
            t0 = update_ptr[k] + p * r
            for q in range(r):
                t, u = update[t0 + q], upper[ptr[k] + q]
                for b in range(nb):
                    A[t, 0, b] -= lre[b] * A[u, 0, b] - lim[b] * A[u, 1, b]
                    A[t, 1, b] -= lre[b] * A[u, 1, b] + lim[b] * A[u, 0, b]


@njit(cache=True, error_model="numpy")
def _back(ptr, below, upper, nb, A, yre, yim, pre, pim):  # pragma: no cover - compiled
    """The back substitution U x = y, in y."""
    for k in range(ptr.size - 2, -1, -1):
        for p in range(ptr[k], ptr[k + 1]):
            j, u = below[p], upper[p]
            for b in range(nb):
                yre[k, b] -= A[u, 0, b] * yre[j, b] - A[u, 1, b] * yim[j, b]
                yim[k, b] -= A[u, 0, b] * yim[j, b] + A[u, 1, b] * yre[j, b]
        for b in range(nb):
            a, c = yre[k, b], yim[k, b]
            yre[k, b] = a * pre[k, b] - c * pim[k, b]
            yim[k, b] = a * pim[k, b] + c * pre[k, b]


@njit(cache=True, error_model="numpy")
def _residual(ri, ci, K, M, C, G, v, ww, w2, wd, nb, yre, yim, rre, rim):  # pragma: no cover - compiled
    """r = S y − v."""
    for i in range(v.size):
        for b in range(nb):
            rre[i, b] = -v[i]
            rim[i, b] = 0.0
    for e in range(ri.size):
        i, j, k, mm, c, g = ri[e], ci[e], K[e], M[e], C[e], G[e]
        for b in range(nb):
            vr = k - w2[b] * mm
            vi = ww[b] * c + wd[b] * g
            rre[i, b] += vr * yre[j, b] - vi * yim[j, b]
            rim[i, b] += vr * yim[j, b] + vi * yre[j, b]


@njit(cache=True, error_model="numpy")
def _solve_one(ri, ci, K, M, C, G, v, ptr, below, source, diag, lower, upper, update, update_ptr, w, omega, place,
               x, tolerance, slot_work, row_work, lane_work, bad):  # pragma: no cover - compiled
    """`solve_chains` on one chain (``place`` its rows' columns of ``x``, ``bad`` its flags)."""
    m, N, B = v.size, w.size, slot_work.shape[2]
    A = slot_work
    yre, yim, pre, pim, rre, rim = row_work[0], row_work[1], row_work[2], row_work[3], row_work[4], row_work[5]
    lre, lim, ww, w2, wd = lane_work[0], lane_work[1], lane_work[2], lane_work[3], lane_work[4]
    vnorm = np.sqrt(np.sum(v * v))
    for n0 in range(0, N, B):
        nb = min(B, N - n0)
        lanes = min(B, -(-nb // VECTOR) * VECTOR)  # whole vectors: the spare lanes repeat the batch's last solve
        for b in range(lanes):
            n = n0 + min(b, nb - 1)
            ww[b] = w[n]
            w2[b] = ww[b] * ww[b]
            wd[b] = ww[b] * omega[n]
        _assemble(source, K, M, C, G, v, ww, w2, wd, lanes, A, yre, yim)
        _factor(ptr, below, diag, lower, upper, update, update_ptr, lanes, A, yre, yim, pre, pim, lre, lim)
        _back(ptr, below, upper, lanes, A, yre, yim, pre, pim)
        _residual(ri, ci, K, M, C, G, v, ww, w2, wd, lanes, yre, yim, rre, rim)
        for b in range(nb):
            res = 0.0
            finite = True
            for i in range(m):
                res += rre[i, b] * rre[i, b] + rim[i, b] * rim[i, b]
                x[n0 + b, place[i]] = complex(yre[i, b], yim[i, b])
                finite = finite and np.isfinite(yre[i, b]) and np.isfinite(yim[i, b])
            bad[n0 + b] = (not finite) or np.sqrt(res) > tolerance * vnorm


@njit(cache=True, error_model="numpy")
def solve_chains(at, ri, ci, K, M, C, G, v, ptr, below, slots, diag, lower, upper, update, update_ptr, source, w,
                 omega, place, x, tolerance, slot_work, row_work, lane_work):  # pragma: no cover - compiled
    """x[n, place[rows of chain c]] = S_c(w[n], omega[n])⁻¹ v_c for every chain c and every n, in place; returns a
    flag per chain and solve (True: residual above ``tolerance`` relative to ‖v_c‖, or not finite). The chains'
    programs (`chain.Chain`'s) concatenated: chain c's rows, COO entries, ``below`` entries and ``update`` entries
    from ``at[c]`` to ``at[c + 1]`` (columns 0 to 3; its ``ptr`` and ``update_ptr`` from ``at[c, 0] + c``), its
    ``slots[c]`` slots' COO entries ``source`` from ``at[c, 4]`` (−1: a slot of the fill). The work arrays
    (≥ slots, 2, B), (6, ≥ m, B), (5, B) are the caller's, B ≤ ``LANES`` the lanes of a batch (kept: a fresh ~1 MB
    per call costs more in page faults than the solves of a harmonic-balance point)."""
    bad = np.zeros((slots.size, w.size), np.bool_)
    for c in range(slots.size):
        r0, r1, e0, e1 = at[c, 0], at[c + 1, 0], at[c, 1], at[c + 1, 1]
        b0, b1, u0, u1, s0, s1 = at[c, 2], at[c + 1, 2], at[c, 3], at[c + 1, 3], at[c, 4], at[c + 1, 4]
        _solve_one(ri[e0:e1], ci[e0:e1], K[e0:e1], M[e0:e1], C[e0:e1], G[e0:e1], v[r0:r1], ptr[r0 + c:r1 + c + 1],
                   below[b0:b1], source[s0:s1], diag[r0:r1], lower[b0:b1], upper[b0:b1], update[u0:u1],
                   update_ptr[r0 + c:r1 + c + 1], w, omega, place[r0:r1], x, tolerance, slot_work,
                   row_work, lane_work, bad[c])
    return bad
