"""`chain`'s static elimination compiled with numba: a whole batch of (ω, Ω) in one call.

The same algorithm as `chain._eliminate` (the minimum-degree order's static pattern, no pivoting, then the
residual of every solve), on the chain's compact program (`chain.Chain.slot_count` entries of L + U, the slots
each elimination step reads and updates): ``LANES`` solves at a time, real and imaginary parts in separate arrays
with the lane innermost, so that every step is one contiguous loop over the lanes (vectorised by the compiler).
Imported only when numba is installed (``pip install helixdyn[fast]``); the compiled code is cached next to this
file (or in numba's user cache where the install is read-only).
"""
from __future__ import annotations

import numpy as np
from numba import njit

#: solves eliminated together: their slots of L + U (real and imaginary) stay in the core's cache
LANES = 64
#: lanes the compiler's vectorised loop takes at a time (the loops over the lanes run to a multiple of it: a
#: remainder would run lane by lane, ~5× slower for the 31 harmonics of a harmonic-balance point)
VECTOR = 16


@njit(cache=True, error_model="numpy")
def _assemble(ri, K, M, C, G, v, slots, ww, w2, wd, nb, Are, Aim, yre, yim):  # pragma: no cover - compiled
    """S's values into their slots (the fill's slots zeroed), y = v."""
    nnz = ri.size
    for s in range(nnz, slots):
        for b in range(nb):
            Are[s, b] = 0.0
            Aim[s, b] = 0.0
    for e in range(nnz):
        k, mm, c, g = K[e], M[e], C[e], G[e]
        for b in range(nb):
            Are[e, b] = k - w2[b] * mm
            Aim[e, b] = ww[b] * c + wd[b] * g
    for k in range(v.size):
        for b in range(nb):
            yre[k, b] = v[k]
            yim[k, b] = 0.0


@njit(cache=True, error_model="numpy")
def _factor(ptr, below, diag, lower, upper, update, update_ptr, nb, Are, Aim, yre, yim, pre, pim, lre,
            lim):  # pragma: no cover - compiled
    """L U in the slots (pre, pim: the pivots' reciprocals), and the forward substitution of y."""
    for k in range(ptr.size - 1):
        d = diag[k]
        for b in range(nb):
            a, c = Are[d, b], Aim[d, b]
            q = 1.0 / (a * a + c * c)
            pre[k, b] = a * q
            pim[k, b] = -c * q
        r = ptr[k + 1] - ptr[k]
        for p in range(r):
            i, s = below[ptr[k] + p], lower[ptr[k] + p]
            for b in range(nb):
                a, c = Are[s, b], Aim[s, b]
                lr = a * pre[k, b] - c * pim[k, b]
                li = a * pim[k, b] + c * pre[k, b]
                Are[s, b], Aim[s, b], lre[b], lim[b] = lr, li, lr, li
                yre[i, b] -= lr * yre[k, b] - li * yim[k, b]
                yim[i, b] -= lr * yim[k, b] + li * yre[k, b]
            t0 = update_ptr[k] + p * r
            for q in range(r):
                t, u = update[t0 + q], upper[ptr[k] + q]
                for b in range(nb):
                    Are[t, b] -= lre[b] * Are[u, b] - lim[b] * Aim[u, b]
                    Aim[t, b] -= lre[b] * Aim[u, b] + lim[b] * Are[u, b]


@njit(cache=True, error_model="numpy")
def _back(ptr, below, upper, nb, Are, Aim, yre, yim, pre, pim):  # pragma: no cover - compiled
    """The back substitution U x = y, in y."""
    for k in range(ptr.size - 2, -1, -1):
        for p in range(ptr[k], ptr[k + 1]):
            j, u = below[p], upper[p]
            for b in range(nb):
                yre[k, b] -= Are[u, b] * yre[j, b] - Aim[u, b] * yim[j, b]
                yim[k, b] -= Are[u, b] * yim[j, b] + Aim[u, b] * yre[j, b]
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
def _solve_one(ri, ci, K, M, C, G, v, ptr, below, slots, diag, lower, upper, update, update_ptr, w, omega, x,
                tolerance, slot_work, row_work, lane_work, bad):  # pragma: no cover - compiled
    """`solve_chains` on one chain (``x`` its columns, ``bad`` its flags)."""
    m, N, B = v.size, w.size, LANES
    Are, Aim = slot_work[0], slot_work[1]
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
        _assemble(ri, K, M, C, G, v, slots, ww, w2, wd, lanes, Are, Aim, yre, yim)
        _factor(ptr, below, diag, lower, upper, update, update_ptr, lanes, Are, Aim, yre, yim, pre, pim, lre, lim)
        _back(ptr, below, upper, lanes, Are, Aim, yre, yim, pre, pim)
        _residual(ri, ci, K, M, C, G, v, ww, w2, wd, lanes, yre, yim, rre, rim)
        for b in range(nb):
            res = 0.0
            finite = True
            for i in range(m):
                res += rre[i, b] * rre[i, b] + rim[i, b] * rim[i, b]
                x[n0 + b, i] = complex(yre[i, b], yim[i, b])
                finite = finite and np.isfinite(yre[i, b]) and np.isfinite(yim[i, b])
            bad[n0 + b] = (not finite) or np.sqrt(res) > tolerance * vnorm


@njit(cache=True, error_model="numpy")
def solve_chains(at, ri, ci, K, M, C, G, v, ptr, below, slots, diag, lower, upper, update, update_ptr, w, omega,
                 x, tolerance, slot_work, row_work, lane_work):  # pragma: no cover - compiled
    """x[n, rows of chain c] = S_c(w[n], omega[n])⁻¹ v_c for every chain c and every n, in place; returns a flag
    per chain and solve (True: residual above ``tolerance`` relative to ‖v_c‖, or not finite). The chains'
    programs (`chain.Chain`'s) concatenated: chain c's rows, COO entries, ``below`` entries and ``update`` entries
    from ``at[c]`` to ``at[c + 1]`` (columns 0 to 3; its ``ptr`` and ``update_ptr`` from ``at[c, 0] + c``), its
    slots ``slots[c]``. The work arrays (2, ≥ slots, LANES), (6, ≥ m, LANES), (5, LANES) are the caller's (kept:
    a fresh ~1 MB per call costs more in page faults than the solves of a harmonic-balance point)."""
    bad = np.zeros((slots.size, w.size), np.bool_)
    for c in range(slots.size):
        r0, r1, e0, e1 = at[c, 0], at[c + 1, 0], at[c, 1], at[c + 1, 1]
        b0, b1, u0, u1 = at[c, 2], at[c + 1, 2], at[c, 3], at[c + 1, 3]
        _solve_one(ri[e0:e1], ci[e0:e1], K[e0:e1], M[e0:e1], C[e0:e1], G[e0:e1], v[r0:r1], ptr[r0 + c:r1 + c + 1],
                   below[b0:b1], slots[c], diag[r0:r1], lower[b0:b1], upper[b0:b1], update[u0:u1],
                   update_ptr[r0 + c:r1 + c + 1], w, omega, x[:, r0:r1], tolerance, slot_work, row_work,
                   lane_work, bad[c])
    return bad
