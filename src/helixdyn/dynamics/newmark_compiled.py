"""The Newmark (HHT-α) step loop compiled with numba: a run of consecutive steps in one call.

The same arithmetic as the numpy step of `newmark_march` (the step q' = S [U x; scalars], its Sherman–Morrison
correction along z for the step's mesh stiffness, the update [q', q, v, a] -> [q', v', a']), written as loops
around the step's product S·u (BLAS above `SMALL` coordinates), so that no interpreter runs per step: on the
reduced basis the step's arithmetic is a few thousand multiply-adds, far less than the dozen numpy calls of an
interpreted step. Both paths agree to round-off (tests/dynamics/test_newmark_compiled.py). Needs numba
(``pip install helixdyn[fast]``); the machine code is cached next to this file (``cache=True``).
"""
from __future__ import annotations

import numpy as np
from numba import njit

#: coordinates up to which the step's product S·u is written as loops (a BLAS call costs more at this size)
SMALL = 64


@njit(cache=True)
def run_steps(S, Ucoef, Cmat, z, sz, V, kap_tab, fe_tab, kp, alpha, B, U2, delta, step, count, N, torque_terms,
              force_terms, rec, row, rd, d_period):  # long because: the step's operands, state and records
    """`count` steps from `step` on the state B = [q', q, v, a] (in place); returns the last mesh deflection.
    ``torque_terms`` / ``force_terms`` (count,) or empty: the step's scalars of the torque ratio and the extra
    force; with ``row`` ≥ 0 the states [q, v, a] and deflections go to ``rec[row + 1 + i]``, ``rd[...]``, else
    the deflections to ``d_period`` at the step's phase."""
    n = z.size
    nb = Ucoef.shape[0]
    for i in range(count):
        j = (step + i) % N
        j1 = (step + i + 1) % N
        for b in range(nb):
            u0, u1, u2 = Ucoef[b, 0], Ucoef[b, 1], Ucoef[b, 2]
            for k in range(n):
                U2[b * n + k] = u0 * B[n + k] + u1 * B[2 * n + k] + u2 * B[3 * n + k]
        U2[nb * n] = kp * fe_tab[j1] - alpha * fe_tab[j] + alpha * kap_tab[j] * delta
        if torque_terms.size:
            U2[nb * n + 1] = torque_terms[i]
        if force_terms.size:
            U2[nb * n + 2] = force_terms[i]
        d_star = 0.0
        if n > SMALL:
            qn = np.dot(S, U2)  # BLAS: the one product that grows as n²
            for k in range(n):
                B[k] = qn[k]
                d_star += V[k] * qn[k]
        else:  # a reduced basis: loops beat a BLAS call's overhead
            for k in range(n):
                acc = 0.0
                for m in range(S.shape[1]):
                    acc += S[k, m] * U2[m]
                B[k] = acc
                d_star += V[k] * acc
        c = kp * kap_tab[j1]
        coef = c * d_star / (1.0 + c * sz)
        for k in range(n):
            q1 = B[k] - z[k] * coef
            B[k] = q1
            q, v, a = B[n + k], B[2 * n + k], B[3 * n + k]
            for r in range(3):
                B[(1 + r) * n + k] = Cmat[r, 0] * q1 + Cmat[r, 1] * q + Cmat[r, 2] * v + Cmat[r, 3] * a
        delta = d_star - coef * sz
        if row >= 0:
            rec[row + 1 + i, :] = B[n:]
            rd[row + 1 + i] = delta
        else:
            d_period[j] = delta
    return delta
