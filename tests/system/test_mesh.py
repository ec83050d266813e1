"""Helical mesh element: unit normal, rigid-body invariance, screw motion of a helical flank, gear ratio,
mesh damping ratio."""
import itertools
import math

import numpy as np
import pytest
from system_models import paper_pair, two_shaft_model

from helixdyn.system.elements import flank_normal, mesh_damping

CASES = list(itertools.product([0.0, 0.3, -2.0], [1, -1], [1, -1]))  # φ, s, h


@pytest.fixture
def pair():
    """The paper's pair without the case's bores (here, not the session's `pair` of the built-in case)."""
    return paper_pair()


def rigid_motion(model, translation, rotation, point):
    """Displacement of every node for a small rigid motion of the whole pair about ``point``."""
    q = np.zeros(model.n_dof)
    for nd in model.nodes:
        q[6 * nd.index:6 * nd.index + 3] = translation + np.cross(rotation, nd.position - point)
        q[6 * nd.index + 3:6 * nd.index + 6] = rotation
    return q


@pytest.mark.parametrize("phi, s, h", CASES)
def test_normal_is_unit_and_in_the_plane_of_action(phi, s, h):
    pair = paper_pair()
    n = flank_normal(pair.base_helix_angle, phi, pair.working_pressure_angle, s, h)
    assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-15)
    assert abs(n[2]) == pytest.approx(math.sin(pair.base_helix_angle))
    # the transverse part makes the working pressure angle with the normal to the line of centres
    u = np.array([math.cos(phi), math.sin(phi)])
    t = n[:2] / np.linalg.norm(n[:2])
    assert abs(t @ u) == pytest.approx(math.sin(pair.working_pressure_angle), abs=1e-12)


@pytest.mark.parametrize("phi, s, h", CASES)
def test_rigid_motions_of_the_pair_give_no_mesh_deflection(phi, s, h):
    m = two_shaft_model(phi=phi, rotation=s, hand=h)
    V = m.mesh_vector()
    rng = np.random.default_rng(3)
    for k in range(6):
        e = np.eye(6)[k]
        point = rng.normal(size=3) * 0.3
        q = rigid_motion(m, e[:3] * 1e-4, e[3:] * 1e-4, point)
        assert abs(V @ q) < 1e-16
    q = rigid_motion(m, rng.normal(size=3), rng.normal(size=3), rng.normal(size=3))
    assert abs(V @ q) < 1e-12 * np.abs(q).max()


@pytest.mark.parametrize("phi, s, h", CASES)
def test_screw_motion_of_each_helical_flank_gives_no_deflection(phi, s, h):
    """A helical flank is invariant under its own screw motion: turning a gear by Δθ about +z and moving it
    by Δz = h r_b Δθ / tan β_b (h = +1 right hand) leaves the surface in place, so δ must stay zero. This fixes
    the sign of the axial part of n independently of the element's formula."""
    pair = paper_pair()
    m = two_shaft_model(pair, phi=phi, rotation=s, hand=h)
    V = m.mesh_vector()
    tb = math.tan(pair.base_helix_angle)
    for node, hand, rb in (("g1", h, pair.base_radius(pair.pinion)), ("g2", -h, pair.base_radius(pair.wheel))):
        q = np.zeros(m.n_dof)
        q[m.dof(node, "θz")] = 1e-3
        q[m.dof(node, "z")] = hand * rb * 1e-3 / tb
        assert abs(V @ q) < 1e-15
        # a pure rotation deflects the mesh by r_b cos β_b Δθ: positive when the pinion turns forward (s) or
        # the wheel turns against its own motion (the wheel turns −s, so +s pushes its flank into the pinion)
        q[m.dof(node, "z")] = 0.0
        sign = s
        assert V @ q == pytest.approx(sign * rb * math.cos(pair.base_helix_angle) * 1e-3, rel=1e-12)


def test_gear_ratio_rotation_gives_no_deflection(pair):
    m = two_shaft_model(pair)
    q = np.zeros(m.n_dof)
    q[m.dof("g1", "θz")] = 1e-3
    q[m.dof("g2", "θz")] = -1e-3 * pair.base_radius(pair.pinion) / pair.base_radius(pair.wheel)
    assert abs(m.mesh_vector() @ q) < 1e-18


def test_spur_mesh_has_no_axial_component():
    pair = paper_pair()
    n = flank_normal(0.0, 0.4, pair.working_pressure_angle, 1, 0)
    assert n[2] == 0.0


def test_mesh_damping_gives_the_requested_ratio_on_the_torsional_mesh_mode(pair):
    """Two rigid gears on their θz only, coupled by k VVᵀ and c VVᵀ: the mesh mode has damping ratio ζ."""
    i1, i2, zeta, k = 0.11, 0.37, 0.07, 1.1e9
    rb1, rb2, bb = pair.base_radius(pair.pinion), 1.7 * pair.base_radius(pair.wheel), pair.base_helix_angle
    c = mesh_damping(zeta, k, i1, i2, rb1, rb2, bb)
    v = np.array([rb1, rb2]) * math.cos(bb)  # torsional part of V (s = +1)
    M, K, C = np.diag([i1, i2]), k * np.outer(v, v), c * np.outer(v, v)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    lam = lam[np.abs(lam) > 1.0]  # drop the (numerically tiny) rigid rotation pair
    assert -lam.real.max() / np.abs(lam).max() == pytest.approx(zeta, rel=1e-9)
