"""LTCA with FE tables (coarse mesh, the suite's cache): the same invariants as the analytic path."""
import numpy as np
import pytest

pytest.importorskip("skfem")

import helixdyn
from helixdyn.contact.compliance import make_compliance, pair_flexibility
from helixdyn.contact.grid import contact_grid, positions


@pytest.fixture(scope="module")
def fe_case():
    """yuan2018 on the coarse FE tables, from the suite's cache (tests/conftest.py): built once per session, shared
    with the regression test's FE run."""
    return helixdyn.load_case("yuan2018").with_settings(compliance="fe", fe_resolution="coarse",
                                                        positions_per_mesh=8, points_per_line=16)


def test_fe_pair_flexibility_is_reciprocal_and_positive_definite(fe_case):
    """Eq. 1 is an energy minimum only for a reciprocal, positive definite λ. Within one tooth the interpolated
    FE influences are reciprocal before any symmetrisation (Maxwell–Betti through the bilinear weights); between
    neighbouring teeth they come from one load case in a non-cyclic sector and agree only approximately, which is
    why `pair_flexibility` takes the symmetric part; the assembled λ must then be positive definite."""
    pair = fe_case.pair
    comp = make_compliance(pair, "fe", resolution="coarse", progress=False)
    grid = contact_grid(pair, positions(pair, 4), 16)
    for p in range(grid.pinion_angle.size):
        j, k = np.nonzero(grid.active[p])
        roll, face = grid.pinion_roll[p, j, k], grid.face[k]
        ri, fi, rj, fj = roll[:, None], face[:, None], roll[None, :], face[None, :]
        own = comp[0].influence(0, ri, fi, rj, fj)
        np.testing.assert_allclose(own, own.T, rtol=0, atol=1e-9 * np.abs(own).max())
        ahead, behind = comp[0].influence(1, ri, fi, rj, fj), comp[0].influence(-1, ri, fi, rj, fj)
        mismatch = np.abs(ahead - behind.T).max()
        # measured (coarse and default meshes alike, so a sector-boundary effect, not discretisation): about 12 %
        # of the neighbour coupling, under 1 % of the loaded tooth's own compliance
        assert 0 < mismatch < 0.2 * np.abs(ahead).max()
        assert mismatch < 0.02 * np.abs(own).max()
        lam = pair_flexibility(*comp, grid.pinion_tooth[p, j], grid.wheel_tooth[p, j], grid.pinion_roll[p, j, k],
                               grid.wheel_roll[p, j, k], face)
        # positive definite to the tables' resolution: the FE tooth's interpolated table alone is nearly singular
        # (smallest eigenvalue ~1e-6 of the largest: points closer than its hat grid), and the body kernel, which
        # has the rim's rigid motion removed (−n_i·n_j/k_t, a negative rank-2 term the gear-body element puts
        # back in series), is not positive on its own: in those unresolved directions the sum dips to −6e-5 of
        # the largest (measured, coarse tables); the analytic tooth's slices keep 0.08
        eig = np.linalg.eigvalsh(lam)
        assert eig.min() > -1e-4 * eig.max()
        # the two tooth pairs in mesh interact through the rim: off-diagonal blocks are not zero
        if len(set(j)) > 1:
            assert np.abs(lam[np.ix_(j == j[0], j != j[0])]).max() > 0


@pytest.mark.parametrize("errors", ["short", "long"])
def test_fe_ltca_with_errors_converges_and_keeps_eq6(fe_case, errors):
    """With manufacturing errors (contact loss at light load) every position converges, complementarity holds
    and ξ = e_m + P/k_m (Eq. 6) to round-off."""
    ds = helixdyn.run_ltca(fe_case, torques=[100, 2500], errors=errors,
                           cycle="mesh" if errors == "short" else "auto")
    assert float(ds.complementarity_residual.max()) < 1e-9
    p = ds.mesh_force.values[:, None]
    np.testing.assert_allclose(ds.lste.values, ds.lcme.values + p / ds.mesh_stiffness.values, rtol=1e-9)
    share = ds.contact_share.mean("pinion_angle").values
    assert share[0] < 1.0 and share[1] > share[0]  # contact loss at 100 N m, more contact at 2500 N m


def test_custom_mesh_resolution_from_python(fe_case):
    """`fe_resolution` also takes a `MeshResolution` (e.g. another sector width, for studies); the run records its
    name, and a narrower sector, whose clamped radial cuts lie closer to the loaded tooth, gives a stiffer mesh."""
    import dataclasses

    from helixdyn.contact.fe.mesh import RESOLUTIONS
    three = dataclasses.replace(RESOLUTIONS["coarse"], name="coarse-3-teeth", teeth=3)
    narrow = helixdyn.run_ltca(fe_case.with_settings(fe_resolution=three), torques=[1500.0], errors="none")
    five = helixdyn.run_ltca(fe_case, torques=[1500.0], errors="none")
    assert narrow.attrs["fe_resolution"] == "coarse-3-teeth" and five.attrs["fe_resolution"] == "coarse"
    ratio = float(narrow.mesh_stiffness.mean() / five.mesh_stiffness.mean())
    print(f"3-tooth / 5-tooth sector mean k_m: {ratio:.3f}")
    assert 1.01 < ratio < 1.3
