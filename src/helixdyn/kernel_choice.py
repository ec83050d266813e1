"""Which implementation of a hot loop runs: the compiled one (numba, the ``fast`` extra) or numpy.

Each such loop has an environment variable (``HELIXDYN_CONTACT_SOLVER``, ``HELIXDYN_CHAIN_SOLVER``,
``HELIXDYN_NEWMARK_LOOP``, ``HELIXDYN_NONLINEAR_LOOP``) that takes ``auto`` (the default: compiled when the run
is long enough to repay numba's load, and numba is installed), ``numpy`` or ``compiled`` (an error when numba is
missing).
"""
from __future__ import annotations

import os

from .errors import InputError

__all__ = ["choose_kernel"]

CHOICES = ("auto", "numpy", "compiled")


def choose_kernel(variable: str, worth_compiling: bool, load):
    """``load()`` (it imports the compiled kernel) or None for the numpy path, as the environment variable
    `variable` asks; with ``auto`` the compiled kernel only when `worth_compiling` and numba imports."""
    choice = os.environ.get(variable, "auto").strip() or "auto"
    if choice not in CHOICES:
        raise InputError(variable, f"must be auto, numpy or compiled, got {choice!r}")
    if choice == "numpy" or (choice == "auto" and not worth_compiling):
        return None
    try:
        return load()
    except ImportError:
        if choice == "compiled":
            raise InputError(variable, "compiled needs numba: pip install 'helixdyn[fast]'") from None
        return None
