"""Global compliance: face-coupling kernel, flexibility matrix λ (symmetry, definiteness), slice compliance.

Closed forms: the free-ended Pasternak strip Green's function
G(y, y') = cosh(y_</ℓ) cosh((b − y_>)/ℓ) / (ℓ sinh(b/ℓ)) integrates to 1 over the face; its midpoint sum on a
grid of step h equals (h/2ℓ) coth(h/2ℓ) at every point (sum of a geometric series; the mirror images at the
free ends fall on the same grid).
"""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from helixdyn.contact.compliance import face_coupling, make_compliance, pair_flexibility, slice_compliance
from helixdyn.contact.grid import contact_grid


def cosh_form(y1, y2, b, ell):
    lo, hi = min(y1, y2), max(y1, y2)
    return math.cosh(lo / ell) * math.cosh((b - hi) / ell) / (ell * math.sinh(b / ell))


@pytest.mark.parametrize("b_over_l", [0.5, 3.0, 6.0, 20.0])
def test_face_coupling_equals_the_cosh_green_function(b_over_l):
    b, ell = 0.06, 0.06 / b_over_l
    ys = np.linspace(0, b, 7)
    for y1 in ys:
        for y2 in ys:
            assert face_coupling(y1, y2, b, ell) == pytest.approx(cosh_form(y1, y2, b, ell), rel=1e-12)


@pytest.mark.parametrize("b_over_l", [0.5, 6.0, 1000.0])
def test_face_coupling_integrates_to_one(b_over_l):
    """∫₀ᵇ G(y, y') dy' = 1: a uniform line load deflects each slice exactly as the slice model says.
    Also symmetric in (y, y') (reciprocity) and finite for very long faces (stable form)."""
    b, ell = 0.06, 0.06 / b_over_l
    for y in (0.0, 0.1 * b, 0.5 * b, 0.93 * b, b):
        val, _ = quad(lambda yp: face_coupling(y, yp, b, ell), 0, b, points=[y], limit=200, epsabs=1e-13)
        assert val == pytest.approx(1.0, abs=1e-9)
        assert face_coupling(y, 0.3 * b, b, ell) == pytest.approx(face_coupling(0.3 * b, y, b, ell), rel=1e-14)


def test_face_coupling_end_value_doubles_the_interior_value():
    """Long strip: interior G(y, y) = 1/(2ℓ) (infinite-strip kernel e^{−|y−y'|/ℓ}/2ℓ), free end G(0, 0) = 1/ℓ."""
    b, ell = 0.06, 0.06 / 30
    assert face_coupling(b / 2, b / 2, b, ell) == pytest.approx(1 / (2 * ell), rel=1e-9)
    assert face_coupling(0.0, 0.0, b, ell) == pytest.approx(1 / ell, rel=1e-9)
    # decay by e per coupling length in the interior
    assert face_coupling(b / 2, b / 2 + ell, b, ell) / face_coupling(b / 2, b / 2, b, ell) == pytest.approx(
        math.exp(-1), rel=1e-9)


@pytest.mark.parametrize("slices", [20, 40, 80])
def test_discrete_face_sum_is_h_over_2l_coth(slices, pair):
    b, ell = pair.face_width, pair.normal_module
    h = b / slices
    y = (np.arange(slices) + 0.5) * h
    s = face_coupling(y[:, None], y[None, :], b, ell).sum(axis=1) * h
    x = h / (2 * ell)
    np.testing.assert_allclose(s, x / math.tanh(x), rtol=1e-12)


@pytest.fixture(scope="module")
def position(pair):
    """One engagement position of the paper pair with three tooth pairs in contact."""
    comp = make_compliance(pair)
    theta = 0.3 * pair.mesh_angle
    grid = contact_grid(pair, [theta], 30)
    j, k = np.nonzero(grid.active[0])
    lam = pair_flexibility(comp[0], comp[1], grid.pinion_tooth[0, j], grid.wheel_tooth[0, j],
                           grid.pinion_roll[0, j, k], grid.wheel_roll[0, j, k], grid.face[k])
    return lam, j, comp, grid


def test_flexibility_is_symmetric_and_positive_definite(position):
    """Maxwell–Betti reciprocity λ_ij = λ_ji; strain energy ½FᵀλF > 0 for F ≠ 0 → λ SPD (this makes
    the contact problem strictly convex)."""
    lam, j, _, _ = position
    assert lam.shape[0] > 40 and np.unique(j).size >= 2
    np.testing.assert_array_equal(lam, lam.T)
    assert np.linalg.eigvalsh(lam).min() > 0
    assert np.all(np.diag(lam) > 0)


def test_teeth_interact_only_through_the_gear_body(position, pair):
    """Different tooth pairs are coupled by the gear body's part alone (`contact.body_terms`), which is the whole
    difference to the rigid-body model; that one is block diagonal by tooth pair and positive within a block."""
    lam, j, comp, grid = position
    rigid = make_compliance(pair, body=False)
    jj, k = np.nonzero(grid.active[0])
    args = (grid.pinion_tooth[0, jj], grid.wheel_tooth[0, jj], grid.pinion_roll[0, jj, k], grid.wheel_roll[0, jj, k],
            grid.face[k])
    lam_rigid = pair_flexibility(rigid[0], rigid[1], *args)
    other = j[:, None] != j[None, :]
    assert np.all(lam_rigid[other] == 0) and np.all(lam_rigid[~other] > 0)
    p1, w1, r1, r2, y = args
    body = (comp[0].body.influence(p1[:, None] - p1[None, :], r1[:, None], y[:, None], r1[None, :], y[None, :])
            + comp[1].body.influence(w1[:, None] - w1[None, :], r2[:, None], y[:, None], r2[None, :], y[None, :]))
    np.testing.assert_allclose(lam - lam_rigid, 0.5 * (body + body.T), rtol=1e-12, atol=1e-12 * np.abs(lam).max())
    assert np.all(lam[other] > 0)  # neighbouring teeth deflect with the loaded one


def test_equal_gears_have_mirror_symmetric_pair_compliance(pair):
    """20/20 pair with identical blanks: pinion roll s and wheel roll T1T2 − s swap under s → g_α − s along the
    path, so the pair's slice compliance c1(ρ1) + c2(ρ2) is symmetric about the middle of the path."""
    c1, c2 = make_compliance(pair)
    s = np.linspace(0, pair.path_length, 9)
    r1 = pair.pinion_roll_start + s
    total = c1.slice(r1) + c2.slice(pair.line_of_action_length - r1)
    np.testing.assert_allclose(total, total[::-1], rtol=1e-12)


def test_slice_compliance_grows_towards_the_tip(pair):
    """A cantilever loaded further from its root is more compliant: bending and total slice compliance increase
    monotonically with roll distance; all parts are positive."""
    r = np.linspace(pair.pinion_roll_start, pair.pinion_roll_end, 40)
    parts = slice_compliance(pair, pair.pinion, r)
    for name in ("bending", "shear", "axial", "foundation"):
        assert np.all(parts[name] > 0), name
    assert np.all(np.diff(parts["bending"]) > 0)
    assert np.all(np.diff(parts["total"]) > 0)
    np.testing.assert_allclose(parts["total"], parts["bending"] + parts["shear"] + parts["axial"]
                               + parts["foundation"], rtol=1e-14)


# ---- local contact laws (contact/local.py) ---------------------------------------------------------------------
from helixdyn.contact.local import LocalContact  # noqa: E402

STEEL = (206e9, 206e9)


def test_palmgren_is_the_design_formula_with_the_contact_modulus():
    """Palmgren-type law δ = 1.275 F^0.9 / (E_c^0.9 L^0.8), 1/E_c = 1/E1 + 1/E2 (SI), checked with unequal moduli.

    Note: against Palmgren's steel constant δ = 3.84e-5 F^0.9 / L^0.8 [mm, N] this gives a 2.2 % larger δ — local.py's docstring says "within 2 %"; the ratio is 1.275 (1e3)^0.8 / (3.84e-8 (103e9)^0.9)
    = 1.022, a rounding-level difference of the two empirical constants."""
    L, F, e1, e2 = 0.03, 5000.0, 206e9, 150e9
    ec = e1 * e2 / (e1 + e2)
    law = LocalContact("palmgren", (e1, e2), 0.3, [L], [L])
    assert law.approach(np.array([F]))[0] == pytest.approx(1.275 * F**0.9 / (ec**0.9 * L**0.8), rel=1e-12)
    steel = LocalContact("palmgren", STEEL, 0.3, [L], [L]).approach(np.array([F]))[0]
    classical = 3.84e-5 * F**0.9 / (L * 1e3) ** 0.8 * 1e-3
    assert steel / classical == pytest.approx(1.275 * 1e3**0.8 / (3.84e-8 * 103e9**0.9), rel=1e-12)
    assert abs(steel / classical - 1) < 0.03  # same law to the precision of its empirical constants


@pytest.mark.parametrize("law", ["palmgren", "lundberg"])
def test_uniformly_loaded_line_reproduces_the_line_formula(law):
    """Splitting a line of length L into n points of width L/n with F/n each gives every point the approach
    of the whole line under F (applied per contact line: a power law depends on the length)."""
    L, F, n, R = 0.04, 8000.0, 16, 0.02
    whole = LocalContact(law, STEEL, 0.3, [L], [L], radius=[R]).approach(np.array([F]))[0]
    split = LocalContact(law, STEEL, 0.3, np.full(n, L / n), np.full(n, L), radius=np.full(n, R))
    np.testing.assert_allclose(split.approach(np.full(n, F / n)), whole, rtol=1e-12)


def test_lundberg_closed_form():
    """u = 2q(1−ν²)/(πE) [1.8864 + ln(L/(2a))], a = √(8qR(1−ν²)/(πE)) (Hertz half width, equal moduli)."""
    L, F, R, E, nu = 0.04, 8000.0, 0.02, 206e9, 0.3
    q = F / L
    a = math.sqrt(8 * q * R * (1 - nu**2) / (math.pi * E))
    expected = 2 * q * (1 - nu**2) / (math.pi * E) * (1.8864 + math.log(L / (2 * a)))
    got = LocalContact("lundberg", STEEL, nu, [L], [L], radius=[R]).approach(np.array([F]))[0]
    assert got == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("law", ["palmgren", "weber", "lundberg"])
def test_local_law_slope_is_the_derivative_and_positive(law):
    """The solver linearises u with du/dF: it must be the derivative (central difference) and > 0 (u
    increasing → convex contact energy → unique solution)."""
    n = 5
    f = np.linspace(200.0, 3000.0, n)
    obj = LocalContact(law, STEEL, 0.3, np.full(n, 1.5e-3), np.full(n, 0.05), radius=np.full(n, 0.02),
                       depth=np.full((2, n), 8e-3))
    u, du = obj.approach_and_slope(f)
    h = 1e-4 * f
    fd = (obj.approach(f + h) - obj.approach(f - h)) / (2 * h)
    np.testing.assert_allclose(du, fd, rtol=1e-6)
    assert np.all(du > 0) and np.all(np.diff(u) > 0)


# ---- normal-section slices, fillet foundation, strip-averaged face kernel -----------------------------------------
from helixdyn.contact.compliance import SliceCompliance, sainsot_foundation, virtual_spur_pair, weber_foundation  # noqa: E402
from helixdyn.gear.iso6336 import virtual_teeth  # noqa: E402


def test_virtual_spur_gear_is_the_iso_normal_section(pair):
    """z_n = z/(cos²β_b cos β) — the same number as ISO 6336's virtual teeth — module m_n, pressure angle α_n,
    spur;
    its involute's roll distance at the reference circle is the real flank's normal curvature radius ρ_t/cos β_b
    (sin α_n = sin α_t cos β_b), so the slice is loaded where the real flank is."""
    vp, vg = virtual_spur_pair(pair, pair.pinion)
    assert vg.teeth == pytest.approx(float(virtual_teeth(20, 25.0, 20.0)), rel=1e-12)
    assert vp.helix_angle == 0.0 and vp.normal_module == pair.normal_module
    rho_t = pair.reference_radius(pair.pinion) * math.sin(pair.transverse_pressure_angle)
    rho_n = vp.reference_radius(vg) * math.sin(vp.transverse_pressure_angle)
    assert rho_n == pytest.approx(rho_t / math.cos(pair.base_helix_angle), rel=1e-12)


def test_spur_slice_is_the_virtual_slice_and_helical_slice_scales_with_cos_beta(pair):
    """For β = 0 the virtual gear is the gear itself; for a helical gear c' is the virtual spur gear's slice at
    ρ_t/cos β_b times cos β (one unit of face width holds 1/cos β of tooth carrying cos β of the load each)."""
    from dataclasses import replace
    vp, vg = virtual_spur_pair(pair, pair.pinion)
    roll = np.linspace(pair.pinion_roll_start, pair.pinion_roll_end, 7)
    helical = slice_compliance(pair, pair.pinion, roll)["total"]
    spur = slice_compliance(vp, vg, roll / math.cos(pair.base_helix_angle))["total"]
    np.testing.assert_allclose(helical, spur * math.cos(pair.helix_angle), rtol=1e-12)
    _, vg2 = virtual_spur_pair(vp, vg)
    assert vg2.teeth == vg.teeth and replace(vg2, hand=vg.hand) == vg


def test_foundation_formulas_closed_forms():
    """Weber–Banaschek half-plane and Sainsot rim formulas evaluated by hand at one point; Sainsot's rim term grows
    with h_f = r_f/r_int (a deeper body clamped at a smaller bore is more compliant)."""
    a, ratio, e, nu = 0.3, 0.4, 206e9, 0.3
    hand = math.cos(a) ** 2 / e * ((1 - nu**2) * 16.67 / math.pi * ratio**2 + 2 * (1 - nu - 2 * nu**2) / math.pi
                                   * ratio + 1.534 * (1 + math.tan(a) ** 2 / (2.4 * (1 + nu))))
    assert weber_foundation(a, ratio, e, nu) == pytest.approx(hand, rel=1e-14, abs=0)
    theta, h = 0.15, 2.5
    x = [1 / theta**2, h**2, h / theta, 1 / theta, h, 1.0]
    ls, ms, ps, qs = (sum(c * v for c, v in zip(row, x)) for row in (
        (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
        (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
        (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
        (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904)))
    hand = math.cos(a) ** 2 / e * (ls * ratio**2 + ms * ratio + ps * (1 + qs * math.tan(a) ** 2))
    assert sainsot_foundation(a, ratio, theta, h, e) == pytest.approx(hand, rel=1e-12, abs=0)
    assert sainsot_foundation(a, ratio, theta, 3.0, e) > sainsot_foundation(a, ratio, theta, 2.0, e)


def test_root_thickness_is_the_fillet_junction_on_the_root_circle(pair):
    """θ_f is the half angle where the generated fillets meet the root circle (the ISO 53 rack leaves a bottom land
    of (π/2 − 2 h_fP tan α_n − 2 ρ_fP (1 − sin α_n)/cos α_n) m_n ≈ 0.129 m_n on the rolling line, an angle
    of that over the reference radius, so θ_f is just below π/z_n)."""
    from helixdyn.gear.tooth import tooth_outline
    vp, vg = virtual_spur_pair(pair, pair.pinion)
    _, _, theta_f = tooth_outline(vp, vg)
    an = vp.normal_pressure_angle
    land = (math.pi / 2 - 2 * 1.25 * math.tan(an) - 2 * 0.38 * (1 - math.sin(an)) / math.cos(an)) * vp.normal_module
    expected = math.pi / vg.teeth - 0.5 * land / vp.reference_radius(vg)
    assert theta_f == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize("slices", [20, 40, 80])
def test_strip_averaged_kernel_makes_a_uniform_load_exact(pair, slices):
    """With the grid's face step the kernel is the source-strip average of G: the row sums of a uniform grid are 1
    in the interior (exact for the exponential kernel, any step), so a uniform line load deflects as the slice
    model says; the point kernel's sums are (h/2ℓ) coth(h/2ℓ) (test above). Also symmetric positive definite."""
    b = pair.face_width
    h = b / slices
    y = (np.arange(slices) + 0.5) * h
    comp = SliceCompliance(pair, pair.pinion, face_step=h, body=False)  # the face kernel alone
    roll = np.full(slices, 0.5 * (pair.pinion_roll_start + pair.pinion_roll_end))
    lam = comp.influence(0, roll[:, None], y[:, None], roll[None, :], y[None, :])
    sums = lam.sum(axis=1) * h / comp.slice(roll[0])
    interior = (y > 6 * comp.coupling_length) & (y < b - 6 * comp.coupling_length)
    np.testing.assert_allclose(sums[interior], 1.0, rtol=1e-6)
    np.testing.assert_allclose(lam, lam.T, rtol=1e-14)
    assert np.linalg.eigvalsh(lam).min() > 0


def test_positive_definite_repairs_a_slightly_indefinite_flexibility_and_refuses_a_wrong_one():
    """A positive-definite λ is returned as it is; one with an eigenvalue of −6e-5 of the largest (the FE path
    with the gear body) comes back positive definite, changed by no more than that share of its norm; one with
    −1e-2 is refused."""
    from helixdyn.contact.compliance import EIGENVALUE_FLOOR, positive_definite
    from helixdyn.errors import ConvergenceError

    rng = np.random.default_rng(3)
    q, _ = np.linalg.qr(rng.normal(size=(12, 12)))
    w = np.geomspace(1.0, 1e-3, 12)
    good = (q * w) @ q.T
    assert positive_definite(good) is good
    w_bad = w.copy()
    w_bad[-1] = -6e-5
    bad = (q * w_bad) @ q.T
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.cholesky(bad)
    fixed = positive_definite(bad)
    np.linalg.cholesky(fixed)
    assert np.allclose(fixed, fixed.T, rtol=0, atol=1e-15)
    assert np.linalg.eigvalsh(fixed)[0] == pytest.approx(EIGENVALUE_FLOOR, rel=1e-6)
    assert np.linalg.norm(fixed - bad, 2) == pytest.approx(6e-5 + EIGENVALUE_FLOOR, rel=1e-6)
    w_bad[-1] = -1e-2
    with pytest.raises(ConvergenceError, match="indefinite"):
        positive_definite((q * w_bad) @ q.T)
