"""The compiled chain kernel loaded into a process, for the fork server of the local workers.

Importing this module solves one three-DOF chain through `chain.solve_chains` with the compiled kernel
(`chain_kernel`, the argument types a sweep passes), so that numba loads its machine code from the on-disk cache
(or, on a new installation, compiles it, once). `parallel.PRELOAD` names it in the fork server's preload:
every worker forked from the server then starts with the code loaded, instead of importing numba and loading
the kernel itself (~0.9 s of CPU per worker, measured with py-spy on a 7-torque sweep). Without numba the import
fails, and the fork server skips it; with ``HELIXDYN_CHAIN_SOLVER=numpy`` nothing is loaded, and a value it does
not take is left to the workers to report (an error here would stop the fork server).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..errors import InputError
from . import chain_kernel  # noqa: F401 - without numba this fails, and the fork server skips the module
from .chain import COMPILED_MIN_SOLVES, chains, solve_chains


def load() -> None:
    """Solve S x = V once on a three-DOF chain with the compiled kernel."""
    K = sp.csc_matrix(np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 2.0]]))
    M = sp.identity(3, format="csc")
    try:
        solve_chains(chains(K, M, 0.01 * K, 0.001 * K, np.array([1.0, 0.0, 0.0])), np.array([0.5]), np.array([0.1]),
                     solves=COMPILED_MIN_SOLVES)
    except InputError:  # HELIXDYN_CHAIN_SOLVER set to a value it does not take: each worker's solve says so
        pass


load()
