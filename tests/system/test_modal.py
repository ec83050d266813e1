"""Modal analysis: mesh mode against a closed form, classification, gyroscopic whirl, damping models."""
import math

import numpy as np
import pytest
import scipy.linalg as sla
from system_models import paper_pair, two_shaft_model

from helixdyn.system import SystemModel, damping_matrix, solve_modes


def test_torsional_mesh_mode_on_rigid_supports_matches_two_inertia_closed_form():
    """Rigid shafts and bearings: the one flexible torsional mode is the gear pair on the mesh spring,
    ω² = k cos²β_b (r_b1²/I1 + r_b2²/I2) with I the disk plus the shaft's polar inertia; all its strain energy
    is in the mesh."""
    pair = paper_pair()
    k = 9e8
    m = two_shaft_model(pair, k_mesh=k, bearing=(1e13, 1e13, 1e13, 1e10, 1e10, 0), elements=0.05)
    for s in m.shafts:
        s.elements.youngs_modulus *= 1e5
    r = solve_modes(m, 4)
    i_shaft = 7850 * math.pi * 0.07**4 / 32 * 0.3
    I = 0.11 + i_shaft
    rb1, rb2, cb = pair.base_radius(pair.pinion), pair.base_radius(pair.wheel), math.cos(pair.base_helix_angle)
    f = math.sqrt(k * cb**2 * (rb1**2 / I + rb2**2 / I)) / (2 * math.pi)
    j = int(r.mesh_modes()[0])
    assert r.frequencies[j] == pytest.approx(f, rel=1e-4)
    assert r.mesh_energy[j] == pytest.approx(1.0, abs=1e-3)
    assert r.kinds[j] == "torsional"
    assert j == 0  # everything else is far stiffer


def test_mesh_energy_fraction_is_a_fraction_and_crossings_follow_the_mesh_frequency():
    m = two_shaft_model()
    r = solve_modes(m, 20)
    assert np.all((r.mesh_energy >= 0) & (r.mesh_energy <= 1 + 1e-12))
    assert np.allclose(r.energy_shares.sum(axis=1), 1.0)
    j = r.mesh_modes()[0]
    assert r.mesh_energy[j] == r.mesh_energy.max()
    # at the crossing speed n [rpm] the mesh frequency z1 n/60 equals the natural frequency
    assert 20 * r.crossing_speeds(1)[j] / 60 == pytest.approx(r.frequencies[j])
    assert 2 * 20 * r.crossing_speeds(2)[j] / 60 == pytest.approx(r.frequencies[j])
    ds = r.to_dataset()
    assert all("units" in v.attrs for v in ds.data_vars.values())


def test_gyroscopic_split_forward_whirl_rises():
    """Overhung disk on a spinning shaft: at speed the bending pair splits; the higher branch whirls forward
    (counter-clockwise about +z for positive spin)."""
    m = SystemModel()
    m.add_shaft("s", [(0.5, 0.04, 0.0)], {"b1": 0.0, "b2": 0.3, "disk": 0.5}, max_element_length=0.05)
    m.add_disk("disk", 8.0, 0.06, 0.12)
    for b in ("b1", "b2"):
        m.add_bearing(b, b, [1e8, 1e8, 1e8, 0, 0, 0])
    m.fix("b1", ["θz"])
    mats = m.assemble()
    free = m.free
    M, K, G = (A[free][:, free].toarray() for A in (mats.M, mats.K, mats.G))
    n = M.shape[0]
    f0 = solve_modes(m, 2).frequencies[0]
    omega = 2 * math.pi * 100.0
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, omega * G)]])
    lam, X = sla.eig(A)
    pos = lam.imag > 1.0
    lam, X = lam[pos], X[:n, pos]
    order = np.argsort(lam.imag)
    lam, X = lam[order][:2], X[:, order][:, :2]
    fb, ff = lam.imag / (2 * math.pi)
    assert fb < f0 < ff
    ix = list(np.flatnonzero(free)).index(m.dof("disk", "x"))
    iy = list(np.flatnonzero(free)).index(m.dof("disk", "y"))
    # φ_y = −i φ_x is x = cos ωt, y = sin ωt: counter-clockwise (forward for spin about +z)
    assert np.imag(X[iy, 1] / X[ix, 1]) < 0 < np.imag(X[iy, 0] / X[ix, 0])


def pinned_shaft():
    m = SystemModel()
    m.add_shaft("s", [(1.0, 0.06, 0.0)], {"a": 0.0, "b": 1.0}, max_element_length=0.1)
    m.fix("a", ["x", "y", "z", "θz"])
    m.fix("b", ["x", "y"])
    return m


def test_rayleigh_damping_holds_the_ratio_at_its_two_frequencies():
    m = pinned_shaft()
    r = solve_modes(m, 8)
    f1, f2 = r.frequencies[0], r.frequencies[4]
    C = damping_matrix(m, structural="rayleigh", damping_ratio=0.03, frequencies=(f1, f2))
    for j in (0, 4):
        phi = r.shapes[:, j]
        assert phi @ (C @ phi) / (2 * 2 * math.pi * r.frequencies[j]) == pytest.approx(0.03, rel=1e-6)
    # in between, Rayleigh damping is lower
    j = 2
    phi = r.shapes[:, j]
    assert phi @ (C @ phi) / (2 * 2 * math.pi * r.frequencies[j]) < 0.03


def test_modal_damping_gives_each_mode_its_ratio():
    """The damped system M q'' + C q' + K q = 0 itself (state-space eigenvalues, not the modal projection used
    to build C) must decay at ζ = 0.02 in every mode C was built for: λ = −ζω ± iω√(1−ζ²)."""
    import scipy.linalg as sla
    m = pinned_shaft()
    r = solve_modes(m, 6)
    C = damping_matrix(m, structural="modal", damping_ratio=0.02, modes=r)
    free = m.free
    mats = m.assemble()
    M, K = mats.M.toarray()[np.ix_(free, free)], mats.K.toarray()[np.ix_(free, free)]
    Cf = np.asarray(C.toarray() if hasattr(C, "toarray") else C)[np.ix_(free, free)]
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, Cf)]])
    lam = sla.eigvals(A)
    lam = lam[lam.imag > 0]
    # the lateral modes come in pairs of one frequency; where the 6 modes end inside a pair (its twin is not among
    # them, so C leaves it undamped), the eigenvalues at that frequency are one at ζ = 0.02 and one at ζ = 0
    f = np.asarray(r.frequencies)
    for fi in f:
        w = 2 * math.pi * fi
        near = lam[np.abs(np.abs(lam) - w) < 1e-6 * w]
        zeta = np.sort(-near.real / np.abs(near))
        damped = int(np.sum(np.abs(f - fi) < 1e-6 * fi))  # the modes of r at this frequency
        assert zeta.size >= damped and np.abs(zeta[-damped:] - 0.02).max() < 2e-8
        assert np.abs(zeta[:-damped]).max(initial=0.0) < 1e-12


def test_mesh_damping_enters_the_damping_matrix():
    m = two_shaft_model()
    C = damping_matrix(m, structural="none")
    V = m.mesh_vector()
    assert V @ (C @ V) == pytest.approx(m.mesh.element.damping * (V @ V) ** 2, rel=1e-12)
