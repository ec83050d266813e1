"""Rolling-bearing stiffness from geometry (Lim & Singh 1990) and the static solution with it."""
import math

import numpy as np
import pytest
from scipy.special import beta
from system_models import two_shaft_model

from helixdyn.system import solve_modes, solve_static
from helixdyn.system.bearing import RollingBearing


@pytest.mark.parametrize("kind", ["ball", "roller"])
def test_radial_load_matches_the_load_distribution_integral(kind):
    """Zero clearance, pure radial δ: F_r = Z K_n δⁿ J_r with J_r = B(1/2, (n+2)/2)/(2π) (Sjövall integral;
    0.2288 for point contact, Harris), and k_r = n F_r/δ because F_r is homogeneous of degree n in δ."""
    b = RollingBearing(kind, 200, 0.04, 1e10, 0.0, 0.0, 4e-4 if kind == "ball" else 0.0)
    n = b.exponent
    d = 20e-6
    f = b.force(np.array([d, 0, 0, 0, 0, 0]))
    jr = beta(0.5, (n + 2) / 2) / (2 * math.pi)
    if kind == "ball":
        assert jr == pytest.approx(0.2288, abs=1e-4)
    assert f[0] == pytest.approx(200 * 1e10 * d**n * jr, rel=1e-6)
    assert abs(f[1]) < 1e-9 * f[0] and abs(f[2]) < 1e-9 * f[0]
    k = b.stiffness(np.array([d, 0, 0, 0, 0, 0]))
    assert k[0, 0] == pytest.approx(n * f[0] / d, rel=1e-5)
    assert np.allclose(k, k.T)


def test_axial_load_on_angular_contact_ball_bearing():
    """Pure axial δ_z: every ball carries Q = K_n δⁿ at the new contact angle; no radial force, no moment."""
    b = RollingBearing("ball", 16, 0.045, 8e9, math.radians(25), 0.0, 0.5e-3)
    dz = 15e-6
    f = b.force(np.array([0, 0, dz, 0, 0, 0]))
    a0, al0 = 0.5e-3, math.radians(25)
    az, ar = a0 * math.sin(al0) + dz, a0 * math.cos(al0)
    delta = math.hypot(az, ar) - a0
    assert f[2] == pytest.approx(16 * 8e9 * delta**1.5 * az / math.hypot(az, ar), rel=1e-12)
    assert np.abs(f[[0, 1, 3, 4]]).max() < 1e-9 * f[2]


def test_static_with_rolling_bearings_converges_and_balances():
    m = two_shaft_model(bearing=(1e8, 1e8, 1e8, 0, 0, 0))
    names = list(m.bearings)
    for name in names:  # angular-contact ball bearings (α₀ = 25°), all mounted to take the thrust of this mesh
        b = m.bearings.pop(name)
        node = m.nodes[b.node_dof // 6].name
        m.add_rolling_bearing(name, node, RollingBearing("ball", 16, 0.045, 8e9, math.radians(25), 0.0, 0.5e-3))
    res = solve_static(m, 1500.0)
    assert res.iterations < 40
    W = res.mesh_force
    fz1 = res.bearing_forces["b1"][2] + res.bearing_forces["b2"][2]
    assert fz1 == pytest.approx(-W * math.sin(m.mesh.base_helix_angle), rel=1e-6)
    fy1 = res.bearing_forces["b1"][:2] + res.bearing_forces["b2"][:2]
    assert np.allclose(fy1, res.mesh_force_on_wheel[:2], rtol=1e-6)
    # the tangent stiffness at the static load feeds the modal analysis
    r = solve_modes(m, 6, rolling_stiffness=res.rolling_stiffness)
    assert r.frequencies[0] > 0
    for k in res.rolling_stiffness.values():
        assert k[0, 0] > 0 and k[2, 2] > 0
