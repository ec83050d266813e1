"""The mesh stiffness k_m and the loaded composite mesh error e_m (LCME) of solved contact positions: the paper's
Eqs. 2 and 5 on the coupled compliance, as the loaded set's secant stiffness (docs/ltca.md, "Mesh stiffness and
LCME"). `positions.solve_positions` calls `mesh_quantities` for each position's solutions.
"""
from __future__ import annotations

import numpy as np

from .solver import factor_and_solve


def mesh_quantities(pm, load, approach, force):
    """The mesh stiffness k_m and the LCME e_m of one position's solutions: the contact set's secant stiffness.

    k_m = 1ᵀ (λ_A + diag(u_i/F_i))⁻¹ 1 over the loaded points A, each point's local law at its secant u_i/F_i,
    and e_m = ξ − P/k_m, so that the paper's Eq. 6, k_m (ξ − e_m) = P, holds exactly. Since (λ_A +
    diag(u/F)) F = ξ − ε on A, this is the paper's Eq. 2, Σ F_i/(ξ − ε_i), and Eq. 5 whenever λ does not couple
    the loaded points or their ε_i are equal; with a coupled λ it stays bounded (the matrix is positive
    definite), where a point's own secant F_i/(ξ − ε_i) is not (docs/ltca.md, "Mesh stiffness and LCME").

    `pm`: the position's problem (λ, ε, local law); `load` (t, n): point loads F_i [N] per mesh force (0 off
    contact); `approach` (t,): ξ [m]; `force` (t,): mesh forces P [N]. Returns (k_m [N/m], e_m [m]), each (t,).
    """
    load = np.atleast_2d(load)
    k_m = np.empty(load.shape[0])
    secant = _secants(pm.local, load)
    for t, f in enumerate(load):  # one small Cholesky solve per mesh force: the loaded set differs (λ_A + diag(u/F)
        on = (f > 0).nonzero()[0]  # is positive definite, λ being so); a run of points is sliced, not gathered
        _, x = factor_and_solve(pm.flexibility, secant[t, on], on, int(on[0]), int(on[-1]) + 1, np.ones((on.size, 1)))
        k_m[t] = x.sum()  # compiled: compiled_solver._set_stiffness, the same to round-off (test_compiled_solver)
    return k_m, np.asarray(approach, float) - np.asarray(force, float) / k_m


def _secants(local, load):
    """u_i/F_i per mesh force and point (t, n), 0 where F_i = 0 or without a local law: the Palmgren law for every
    force at once, the others force by force."""
    secant = np.zeros(load.shape)
    if local is None:
        return secant
    if local.law == "palmgren":  # u = a F^0.9, as `LocalContact.approach` computes it, for every force at once
        u = load**0.9
        u *= local.palmgren_coefficients()[0]
    else:  # the other laws' floors depend on the whole force
        u = np.array([local.approach(f) for f in load])
    np.divide(u, load, out=secant, where=load > 0)
    return secant
