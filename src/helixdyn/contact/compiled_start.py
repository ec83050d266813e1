"""The compiled contact solver loaded into a process, for the fork server of the local workers.

Importing this module calls `compiled_solver.solve_torques` once on a two-point problem (the argument types
`positions` passes), so that numba loads its machine code from the on-disk cache (or, on a
new installation, compiles it, once). `helixdyn.dynamics.parallel.connect` names it in the fork server's
preload: every worker forked from the server then starts with the code loaded, instead of paying ~0.9 s each
(measured in bench/bench_workers.py). Without numba the import fails, and the fork server skips it.
"""
from __future__ import annotations

import numpy as np

from . import compiled_solver
from .positions import MAX_ITERATIONS
from .solver import CHORD_THRESHOLD


def load() -> None:
    """Run `compiled_solver.solve_torques` once on a two-point problem."""
    lam = np.array([[2e-10, 1e-11], [1e-11, 2e-10]])
    eps = np.zeros(2)
    coef = np.full(2, 1e-13)
    compiled_solver.solve_torques(lam, eps, coef, coef.copy(), np.array([100.0]), np.full((1, 2), 1e9), True, 1e-9,
                                  MAX_ITERATIONS, CHORD_THRESHOLD, np.zeros(2, np.int64))


load()
