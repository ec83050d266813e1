"""The compiled nonlinear step loop loaded into a process, for the fork server of the local workers.

Importing this module runs one two-step period of `nonlinear_compiled.run_period` with the argument types a
nonlinear sweep passes, so that numba loads its machine code from the on-disk cache (or, on a new installation,
compiles it, once). `parallel.PRELOAD` names it in the fork server's preload, as `chain_start` for the chain
kernel: every worker forked from the server then starts with the loop loaded, instead of loading it itself
(~0.6 s of CPU per worker). Without numba the import fails, and the fork server skips it.
"""
from __future__ import annotations

import numpy as np

from .nonlinear_compiled import run_period  # without numba this fails, and the fork server skips the module


def load() -> None:
    """One period of two steps of a one-coordinate system on a three-point force table."""
    none, steps = np.empty(0), 2
    deltas = np.empty(steps)
    run_period(np.ones((2, 1)), np.zeros(1), np.ones(1), np.ones(1), 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0,
               np.zeros(steps), np.ones(steps), np.zeros((steps, 3)), np.ones(steps), none, none, np.zeros(3), 0.0,
               deltas, np.empty(steps), np.empty(steps, bool), np.empty((steps, 1)))


load()
