"""The nonlinear mesh's step loop (`nonlinear_step`) compiled with numba: one excitation period in one call.

The same arithmetic as `nonlinear_step.run_period` — the step's product A [u; u₂] written as a loop down the
rows of Aᵀ (each column of A times one coordinate, a loop the compiler vectorises), the scalar Newton iteration
of `mesh_equation.solve_mesh` on the force table or the linear law — so that no interpreter runs per step.
Needs numba (``pip install helixdyn[fast]``); the machine code is cached next to this file (``cache=True``).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .mesh_equation import solve_mesh

#: `mesh_equation.solve_mesh` itself, compiled: one source for both loops
_solve_mesh = njit(cache=True)(solve_mesh)


@njit(cache=True)
def run_period(At, qF, z, V, a0, a2, c2, half_h, sq, sv, c, start, step, force, end_slope, lin_k, lin_e, x, W,
               deltas, forces, touch, accel):  # pragma: no cover - compiled; long because: the step's operands
    """One period of steps from the state ``x`` = [q, v, a] (in place) and the last mesh force ``W``; results
    of step j at index (j + 1) mod N of ``deltas``, ``forces``, ``touch``, ``accel``. Returns the last W."""
    m = qF.size
    N = deltas.size
    u = np.empty(2 * m)
    qy = np.empty(m)
    for j in range(N):
        j1 = (j + 1) % N
        for k in range(m):
            u[k] = a0 * x[k] + a2 * x[m + k] + x[2 * m + k]
            u[m + k] = c2 * x[k] + x[m + k]
            qy[k] = qF[k]
        for r in range(2 * m):
            ur = u[r]
            for k in range(m):
                qy[k] += At[r, k] * ur
        dy = 0.0
        dvy = 0.0
        for k in range(m):
            q, v, a = x[k], x[m + k], x[2 * m + k]
            ay = a0 * (qy[k] - q) - a2 * v - a
            vy = v + half_h * (a + ay)
            x[k], x[m + k], x[2 * m + k] = qy[k], vy, ay
            dy += V[k] * qy[k]
            dvy += V[k] * vy
        d, W, t = _solve_mesh(j1, dy, dvy, sq, sv, c, start, step, force, end_slope, lin_k, lin_e, W)
        hw = half_h * a0
        for k in range(m):
            zw = z[k] * W
            x[k] -= zw
            x[m + k] -= hw * zw
            x[2 * m + k] -= a0 * zw
            accel[j1, k] = x[2 * m + k]
        deltas[j1], forces[j1], touch[j1] = d, W, t
    return W
