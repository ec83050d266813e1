"""The harmonic-balance point's receptances on the chains of D_n (`harmonic_balance.mesh_receptances`) against a
sparse LU of every D_n (the reference), the chains kept on the system."""
import numpy as np
import pytest
import scipy.sparse.linalg as spla

from helixdyn.dynamics.harmonic_balance import mesh_receptances


@pytest.mark.parametrize("solver", ["compiled", "numpy"])
def test_chain_receptances_equal_a_sparse_lu_per_harmonic(ops, solver, monkeypatch):
    """compiled: on the chains (set up once per system); numpy: the sparse LU per harmonic."""
    if solver == "compiled":
        pytest.importorskip("numba")
    monkeypatch.setenv("HELIXDYN_CHAIN_SOLVER", solver)
    s = ops[2500.0]["system"].with_speed(5000.0)
    H = s.mesh.response_harmonics()
    u, g, _, residual = mesh_receptances(s, H)
    K, M, C = s.K_mean.tocsc(), s.M.tocsc(), s.C_total.tocsc()
    w = np.arange(1, H + 1) * s.fundamental
    ref = np.array([spla.spsolve((K - x * x * M + 1j * x * C).tocsc(), s.V.astype(complex)) for x in w])
    assert np.max(np.abs(u[1:] - ref)) / np.max(np.abs(ref)) <= 1e-10
    assert np.max(np.abs(g[1:] - ref @ s.V) / np.abs(ref @ s.V)) <= 1e-10
    assert residual <= 1e-10
    def unbuilt(system):
        return "not set up"

    if solver == "numpy":
        assert s.derived("receptance_chains", unbuilt) == "not set up"
        return
    kept = s.derived("receptance_chains", unbuilt)
    assert kept != "not set up"
    mesh_receptances(s, H)
    assert s.derived("receptance_chains", unbuilt) is kept  # set up once per system (`DynamicSystem.derived`)
    assert s.with_speed(6000.0).derived("receptance_chains", unbuilt) == "not set up"
