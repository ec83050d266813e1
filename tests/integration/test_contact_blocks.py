"""Cold contact solves on fine grids with the gear body's compliance (issue #25).

The gear body couples every tooth pair with every other, so λ is not block diagonal by contact line: a solver
that factorised λ + D per line (the ``blocks`` hint, from `BLOCK_THRESHOLD` points) dropped those couplings,
its steps were not Newton steps of Eq. 1 and the active set cycled between three sets (yuan2018, 220 face
slices, n = 321: no convergence in 100 iterations). Unlike pairs (z1 ≠ z2) on purpose.
"""
from __future__ import annotations

import numpy as np
import pytest

from helixdyn.case import load_case
from helixdyn.contact.compliance import make_compliance
from helixdyn.contact.grid import contact_grid
from helixdyn.contact.ltca import mesh_force
from helixdyn.contact.positions import PositionBuilder
from helixdyn.contact.solver import BLOCK_THRESHOLD, check_complementarity, solve_contact
from helixdyn.gear.deviations import separation


def _position(name, errors, slices, phase=0.37):
    """The contact problem of `name`'s error set `errors` at pinion phase `phase` mesh periods."""
    case = load_case(name)
    pair = case.pair
    grid = contact_grid(pair, np.array([phase * pair.mesh_angle]), slices)
    eps = separation(pair, grid, case.errors(errors))
    comp = make_compliance(pair, case.ltca.model.compliance, case.ltca.model.face_coupling)
    return pair, PositionBuilder(pair, grid, eps, comp, case.ltca.model.local_contact).model(0)


@pytest.mark.parametrize("name, errors, slices", [("yuan2018", "short", 220), ("automotive", "grade6", 160)])
@pytest.mark.parametrize("torque", [500.0, 1500.0])
def test_cold_solve_on_a_fine_grid_converges(name, errors, slices, torque):
    pair, pm = _position(name, errors, slices)
    lam, n = pm.flexibility, pm.separation.size
    labels = np.asarray(pm.line)
    assert n >= BLOCK_THRESHOLD and np.unique(labels).size > 1  # the per-block path would be taken
    assert np.abs(lam[labels[:, None] != labels[None, :]]).max() > 1e-3 * np.diag(lam).max()  # coupled blocks
    force = mesh_force(pair, torque)
    sol = solve_contact(lam, pm.separation, pm.local, force, blocks=pm.line)
    assert sol.iterations <= 15
    res = check_complementarity(sol, force)
    assert res["ok"], res
    # equilibrium: ΣF = P, and on the loaded points λF + u + ε = ξ with the whole (coupled) λ
    loaded = sol.load > 0
    assert abs(sol.load.sum() - force) <= 1e-9 * force
    balance = lam @ sol.load + pm.local.approach(sol.load) + pm.separation - sol.approach
    assert np.abs(balance[loaded]).max() <= 1e-8 * np.abs(sol.deflection[loaded]).mean()
    whole = solve_contact(lam, pm.separation, pm.local, force)  # the hint may change the work, not the answer
    assert np.abs(whole.load - sol.load).max() <= 1e-8 * force
