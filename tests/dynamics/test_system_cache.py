"""`DynamicSystem.derived`, the system's explicit cache (K̄, C_t, the factored K̄, the harmonic balance's chains and
excitation samples): built once per system, and never read by a system with other matrices — a shallow copy whose
stiffness is then replaced, a `dataclasses.replace`, a `ReducedSystem` projection of it."""
import copy
import dataclasses

import numpy as np
import pytest

from helixdyn.case import load_case
from helixdyn.dynamics.equations import DynamicSystem
from helixdyn.dynamics.harmonic_balance import mesh_receptances, solve_harmonic_balance
from helixdyn.dynamics.newmark_reduced import ReducedSystem, modal_basis
from helixdyn.pipeline import run_ltca, system_model
from helixdyn.system.excitation import MeshExcitation


@pytest.fixture(scope="module")
def system():
    case = load_case("example")  # z 23/57, unlike gears
    ltca = run_ltca(case, torques=[300.0], errors="grade6")
    return DynamicSystem.build(system_model(case, 300.0), MeshExcitation.from_ltca(ltca, 300.0), 5000.0)


def _fresh(s, **fields):
    """The same system built anew (no cache) with ``fields`` replaced."""
    names = [f.name for f in dataclasses.fields(DynamicSystem) if f.init]
    return DynamicSystem(**{n: fields.get(n, getattr(s, n)) for n in names})


def test_the_mean_matrices_are_built_once_and_read_only(system):
    assert system.K_mean is system.K_mean and system.C_total is system.C_total
    assert system.gauged_solver() is system.gauged_solver()
    with pytest.raises(ValueError):
        system.K_mean.data[0] = 0.0
    K = system.K_structure + system.mean_stiffness * _outer(system.V)
    assert abs(system.K_mean - K).max() <= 1e-12 * abs(K).max()


def _outer(v):
    import scipy.sparse as sp
    return sp.csr_matrix(np.outer(v, v))


@pytest.mark.parametrize("how", ["copy", "assignment", "replace"])
def test_a_system_with_other_matrices_never_reads_the_cache_of_the_first(system, how):
    """After a harmonic balance of ``system`` (its cache full), a system with a 1.3× stiffer structure — a shallow
    copy then assigned, the same system assigned, a `dataclasses.replace` — gives the harmonic balance of a system
    built anew with that structure: every DOF's harmonics (24acf22 kept the factored K̄ in the instance dict, which
    a copy carries and an assignment does not clear: its mean displacement was the first system's)."""
    H = 12
    solve_harmonic_balance(system, harmonics=H, stability=False)
    stiffer = (1.3 * system.K_structure).tocsr()
    if how == "replace":
        other = dataclasses.replace(system, K_structure=stiffer)
    else:
        other = copy.copy(system) if how == "copy" else _fresh(system)
        solve_harmonic_balance(other, harmonics=H, stability=False)
        other.K_structure = stiffer
    got = solve_harmonic_balance(other, harmonics=H, stability=False).harmonics["displacement"]
    want = solve_harmonic_balance(_fresh(system, K_structure=stiffer), harmonics=H,
                                  stability=False).harmonics["displacement"]
    first = solve_harmonic_balance(system, harmonics=H, stability=False).harmonics["displacement"]
    assert np.max(np.abs(got - want)) <= 1e-12 * np.max(np.abs(want))
    assert np.max(np.abs(first - want)) > 1e-3 * np.max(np.abs(want))  # the two systems do differ


def test_a_reduced_system_never_sees_the_full_systems_cache(system):
    """A `ReducedSystem` delegates the mesh, the speed and the model to its full system, but not the cache: its
    factored K̄, its receptances and `derived` are its own (a `cached_property` on `DynamicSystem`, found through
    the delegation, gave the reduced Newmark the full system's factorisation: a 156-DOF index on 34 coordinates)."""
    H = 8
    full_u = mesh_receptances(system, H)[0]  # fills the full system's cache
    r = ReducedSystem(system, modal_basis(system, 32))
    m = r.n_free
    assert r.gauged_solver().keep.size == m != system.gauged_solver().keep.size
    assert r.derived("anything", lambda x: x) is r
    with pytest.raises(AttributeError):
        r._derived  # noqa: B018 - the full system's private state is not the projection's
    u, g, static, _ = mesh_receptances(r, H)
    assert u.shape == (H + 1, m) and full_u.shape == (H + 1, system.n_free)
    K, M, C = (A.toarray() for A in (r.K_mean, r.M, r.C_total))
    w = np.arange(1, H + 1) * r.fundamental
    direct = np.linalg.solve(K - (w * w)[:, None, None] * M + (1j * w)[:, None, None] * C,
                             np.broadcast_to(r.V.astype(complex), (H, m))[..., None])[..., 0]
    assert np.max(np.abs(u[1:] - direct)) <= 1e-9 * np.max(np.abs(direct))


def test_a_system_pickles_after_a_solve_and_starts_with_an_empty_cache(system):
    """A system shipped to a worker after a harmonic balance (its cache holds SuperLU factors, which do not pickle:
    24acf22 failed here) arrives without the cache and solves to the same answer."""
    import pickle
    H = 12
    want = solve_harmonic_balance(system, harmonics=H, stability=False).harmonics["displacement"]
    other = pickle.loads(pickle.dumps(system))
    assert other.derived("receptance_chains", lambda x: "not set up") == "not set up"
    got = solve_harmonic_balance(other, harmonics=H, stability=False).harmonics["displacement"]
    assert np.max(np.abs(got - want)) <= 1e-12 * np.max(np.abs(want))
