"""`chain`'s static elimination compiled with numba: a whole batch of (ω, Ω) in one call.

The same algorithm as `chain._eliminate` (the minimum-degree order's static pattern, no pivoting, then the
residual of every solve), on one dense m × m work array whose pattern entries are reset per solve. Imported only
when numba is installed (``pip install helixdyn[fast]``); the compiled code is cached next to this file.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def solve_chain(ri, ci, K, M, C, G, v, ptr, below, fi, fj, w, omega, x, tolerance):  # pragma: no cover - compiled
    """x[n] = S(w[n], omega[n])⁻¹ v for every n, in place; returns a flag per solve (True: residual above
    ``tolerance`` relative to ‖v‖, or not finite). ``fi, fj``: the fill entries (zeroed before each solve)."""
    m = v.size
    nnz = ri.size
    N = w.size
    A = np.zeros((m, m), np.complex128)
    vals = np.empty(nnz, np.complex128)
    y = np.empty(m, np.complex128)
    bad = np.zeros(N, np.bool_)
    r = np.empty(m, np.complex128)
    vnorm = np.sqrt(np.sum(v * v))
    for n in range(N):
        wn = w[n]
        damp = wn * omega[n]
        for e in range(fi.size):
            A[fi[e], fj[e]] = 0.0
        for e in range(nnz):
            vals[e] = complex(K[e] - wn * wn * M[e], wn * C[e] + damp * G[e])
            A[ri[e], ci[e]] = vals[e]
        for k in range(m):
            y[k] = v[k]
        for k in range(m):
            piv = A[k, k]
            for p in range(ptr[k], ptr[k + 1]):
                i = below[p]
                lk = A[i, k] / piv
                A[i, k] = lk
                for q in range(ptr[k], ptr[k + 1]):
                    j = below[q]
                    A[i, j] -= lk * A[k, j]
                y[i] -= lk * y[k]
        for k in range(m - 1, -1, -1):
            acc = y[k]
            for p in range(ptr[k], ptr[k + 1]):
                acc -= A[k, below[p]] * y[below[p]]
            y[k] = acc / A[k, k]
        res = 0.0
        r[:] = 0.0
        for e in range(nnz):
            r[ri[e]] += vals[e] * y[ci[e]]
        finite = True
        for i in range(m):
            d = r[i] - v[i]
            res += d.real * d.real + d.imag * d.imag
            x[n, i] = y[i]
            if not (np.isfinite(y[i].real) and np.isfinite(y[i].imag)):
                finite = False
        bad[n] = (not finite) or np.sqrt(res) > tolerance * vnorm
    return bad
