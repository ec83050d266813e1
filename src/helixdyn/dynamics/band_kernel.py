"""`band`'s Gaussian elimination within the band compiled with numba: a whole batch of (ω, Ω) in one call.

The same algorithm as `band._eliminate` (no pivoting, then the residual of every solve), with the band values
S = K − ω² M + i ω (C + Ω G) formed inside the loop instead of as an (N, m, 2b+1) array. Imported only when
numba is installed (``pip install helixdyn[fast]``); the compiled code is cached next to this file.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def solve_band(K, M, C, G, v, b, w, omega, x, tolerance):  # pragma: no cover - compiled
    """x[n] = S(w[n], omega[n])⁻¹ v for every n, in place; returns a flag per solve (True: residual above
    ``tolerance`` relative to ‖v‖ or not finite)."""
    m, width = K.shape
    N = w.size
    A = np.empty((m, width), np.complex128)
    y = np.empty(m, np.complex128)
    bad = np.zeros(N, np.bool_)
    vnorm = np.sqrt(np.sum(v * v))
    for n in range(N):
        wn = w[n]
        damp = wn * omega[n]
        for i in range(m):
            for o in range(width):
                A[i, o] = complex(K[i, o] - wn * wn * M[i, o], wn * C[i, o] + damp * G[i, o])
            y[i] = v[i]
        for k in range(m):
            piv = A[k, b]
            bk = min(b, m - 1 - k)
            for d in range(1, bk + 1):
                i = k + d
                lk = A[i, b - d] / piv
                for e in range(1, bk + 1):
                    A[i, b - d + e] -= lk * A[k, b + e]
                y[i] -= lk * y[k]
        for k in range(m - 1, -1, -1):
            acc = y[k]
            for e in range(1, min(b, m - 1 - k) + 1):
                acc -= A[k, b + e] * y[k + e]
            y[k] = acc / A[k, b]
        res = 0.0
        finite = True
        for i in range(m):
            r = -v[i] + 0j
            for o in range(width):
                j = i + o - b
                if 0 <= j < m:
                    r += complex(K[i, o] - wn * wn * M[i, o], wn * C[i, o] + damp * G[i, o]) * y[j]
            res += r.real * r.real + r.imag * r.imag
            x[n, i] = y[i]
            if not (np.isfinite(y[i].real) and np.isfinite(y[i].imag)):
                finite = False
        bad[n] = (not finite) or np.sqrt(res) > tolerance * vnorm
    return bad
