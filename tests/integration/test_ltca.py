"""LTCA invariants on the paper case (yuan2018): identities of paper Eqs. 2–6, complementarity, invariance
under a uniform separation offset, mirror symmetry of the error-free 20/20 pair, load balance.

Coarse settings (16 positions/mesh, 20 points/line) where the property holds at any resolution.
"""
import math
from dataclasses import replace

import numpy as np
import pytest

from helixdyn.contact.compliance import make_compliance, pair_flexibility
from helixdyn.contact.grid import contact_grid, positions
from helixdyn.contact.ltca import mesh_force
from helixdyn.contact.mesh_stiffness import mesh_quantities
from helixdyn.contact.positions import PositionModel, build_positions
from helixdyn.contact.solver import solve_contact
from helixdyn.errors import InputError
from helixdyn.gear.deviations import Component, ErrorSet
from helixdyn.pipeline import run_ltca

COARSE = dict(positions_per_mesh=16, points_per_line=20)


def test_error_free_lcme_is_zero_and_lste_is_p_over_km(ltca_none):
    """ε = 0 everywhere → e_m = 0 (Eq. 5; here e_m = ξ − P/k_m, zero to round-off) and ξ = P / k_m (Eq. 6)."""
    ds = ltca_none
    assert float(np.abs(ds.lcme).max()) < 1e-3 * 1e-6
    p = ds.mesh_force.values[:, None]
    np.testing.assert_allclose(ds.lste.values, p / ds.mesh_stiffness.values, rtol=1e-9)


@pytest.mark.parametrize("name", ["ltca_short", "ltca_long"])
def test_lste_equals_lcme_plus_p_over_km(name, request):
    """Eq. 4–6: ξ = e_m + P/k_m holds identically at every solved position (given ΣF = P)."""
    ds = request.getfixturevalue(name)
    p = ds.mesh_force.values[:, None]
    rhs = ds.lcme.values + p / ds.mesh_stiffness.values
    np.testing.assert_allclose(ds.lste.values, rhs, rtol=1e-9)


@pytest.mark.parametrize("name", ["ltca_none", "ltca_short", "ltca_long"])
def test_complementarity_residual_is_tiny_and_loads_balance(name, request):
    """Eq. 1 solved: residual ≤ 1e-9 of P / mean deflection; Σ point loads = mesh force W = T2/(r_b2 cos β_b)."""
    ds = request.getfixturevalue(name)
    assert float(ds.complementarity_residual.max()) < 1e-9
    assert np.all(ds.point_load.values >= 0)
    np.testing.assert_allclose(ds.point_load.sum(dim=("line", "face")).values,
                               np.broadcast_to(ds.mesh_force.values[:, None], ds.lste.shape), rtol=1e-12)
    rb2 = ds.attrs["pinion_base_radius_m"]  # equal gears: r_b2 = r_b1
    w = ds.torque.values / (rb2 * math.cos(ds.attrs["base_helix_angle_rad"]))
    np.testing.assert_allclose(ds.mesh_force.values, w, rtol=1e-14)


@pytest.mark.parametrize("name", ["ltca_short", "ltca_long"])
def test_lcme_is_a_weighted_mean_of_loaded_separations(name, request):
    """k_i = F_i/(ξ − ε_i) > 0 on loaded points (λ ≥ 0 in the analytic model, so ξ − ε_i = (λF + u)_i > 0):
    e_m is a convex combination of loaded ε_i, hence between the smallest separation (NLTE) and the largest;
    and k_m > 0."""
    ds = request.getfixturevalue(name)
    eps = ds.separation.values
    assert np.all(ds.mesh_stiffness.values > 0)
    assert np.all(ds.lcme.values >= ds.nlte.values[None, :] - 1e-15)
    assert np.all(ds.lcme.values <= np.nanmax(eps.reshape(eps.shape[0], -1), axis=1)[None, :] + 1e-15)


@pytest.mark.parametrize("name", ["ltca_none", "ltca_short", "ltca_long"])
def test_lste_increases_with_torque_at_every_position(name, request):
    """ξ(P) is the multiplier of ΣF = P, i.e. the derivative of the convex optimal energy V(P) (strictly
    convex since λ is SPD) → strictly increasing in P at every position."""
    ds = request.getfixturevalue(name)
    assert np.all(np.diff(ds.lste.values, axis=0) > 0)


def uniform_offset(errors: ErrorSet, gear: str, c: float) -> ErrorSet:
    """Add c to every tooth of `gear` with a `list` pitch of identical values."""
    ge = getattr(errors, gear)
    assert ge.pitch is None
    return replace(errors, **{gear: replace(ge, pitch=Component("list", values=(c,) * 20))})


@pytest.mark.parametrize("base, gear", [("none", "pinion"), ("short", "wheel")])
def test_uniform_offset_shifts_lste_and_lcme_by_c_only(case, base, gear):
    """A uniform separation c at every point only delays contact by c: with F the same, Eq. 1 holds with
    ξ + c (the constraint ΣF = P fixes the shift), so ξ and e_m move by exactly c and k_m, F are unchanged —
    also with partial contact loss (short errors at 100 N m)."""
    c = 5e-6
    torques = (100.0, 1500.0)
    es = case.errors(base)
    ref = run_ltca(case, torques=torques, errors=es, **COARSE)
    off = run_ltca(case, torques=torques, errors=uniform_offset(es, gear, c), **COARSE)
    assert ref.sizes == off.sizes
    scale = float(np.abs(ref.lste).max()) + c
    np.testing.assert_allclose(off.lste.values - c, ref.lste.values, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(off.lcme.values - c, ref.lcme.values, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(off.mesh_stiffness.values, ref.mesh_stiffness.values, rtol=1e-7)
    np.testing.assert_allclose(off.point_load.values, ref.point_load.values, rtol=0,
                               atol=1e-8 * float(ref.mesh_force.max()))
    np.testing.assert_array_equal(off.point_load.values > 0, ref.point_load.values > 0)
    if base == "short":
        assert float(ref.contact_share.sel(torque=100).min()) < 1  # the case really has open points


def test_error_free_km_of_the_equal_pair_is_mirror_symmetric(case):
    """Why it must be symmetric: for the 20/20 pair with identical blanks, the map (path s, face y) →
    (g_α − s, b − y) swaps pinion and wheel roll distances (identical compliances), reflects the face
    (the free-ended coupling kernel and the midpoint slices are symmetric) and keeps line lengths (the Palmgren
    law depends only on those); it maps the contact lines of phase c = r_b1 θ onto those of phase
    g_α + b tan β_b − c. Hence k_m(θ) = k_m(θ₀ − θ), θ₀ = (g_α + b tan β_b)/r_b1 = ε_γ · 2π/z1 (mod 2π/z1).
    It is not symmetric about θ = 0 in general, so the mirror angle θ₀ is the property to check."""
    pair = case.pair
    comp = make_compliance(pair)
    theta0 = (pair.path_length + pair.face_width * math.tan(pair.base_helix_angle)) / pair.base_radius(pair.pinion)
    assert theta0 == pytest.approx(pair.total_contact_ratio * pair.mesh_angle, rel=1e-12)
    th = np.array([0.05, 0.17, 0.33, 0.41, 0.62, 0.8, 0.93]) * pair.mesh_angle
    theta = np.concatenate([th, theta0 - th])
    slices = 30
    grid = contact_grid(pair, theta, slices)
    eps = np.zeros(grid.shape)
    force = mesh_force(pair, 1500.0)
    km = []
    for pm in build_positions(pair, grid, eps, comp, "palmgren"):
        sol = solve_contact(pm.flexibility, pm.separation, pm.local, force)
        km.append(force / sol.approach)  # k_m = Σ F_i / ξ with ε = 0
    km = np.array(km)
    n = th.size
    np.testing.assert_allclose(km[:n], km[n:], rtol=1e-9)
    assert np.ptp(km[:n]) / km.mean() > 0.02  # k_m really varies over the cycle (not a trivial symmetry)


def test_negative_torque_is_rejected(case):
    with pytest.raises(InputError, match="torque"):
        run_ltca(case, torques=[100, -1], errors="none", **COARSE)


def test_outputs_carry_units_and_direction(ltca_short):
    """Outputs carry units; mesh quantities state the contact-normal direction."""
    ds = ltca_short
    for v in ("mesh_stiffness", "lste", "lcme"):
        assert ds[v].attrs["units"] in ("N/m", "m")
        assert "normal" in ds[v].attrs["direction"]
    cb = math.cos(ds.attrs["base_helix_angle_rad"])
    np.testing.assert_allclose(ds.mesh_stiffness_transverse, ds.mesh_stiffness * cb**2, rtol=1e-14)
    assert np.all(ds.loaded_pairs.values <= ds.potential_pairs.values[None, :])


def test_error_free_linear_mesh_stiffness_is_the_flexibility_closed_form(case):
    """Without errors and without the local law every point is loaded and F = ξ λ⁻¹1, so Eq. 2 gives exactly
    k_m = 1ᵀλ⁻¹1 — an independent check of the solver and of `mesh_quantities` on a real position's flexibility
    matrix (Eq. 2 itself, Σ F_i/ξ, agrees)."""
    pair = case.pair
    comp = make_compliance(pair)
    grid = contact_grid(pair, positions(pair, 5), 30)
    for p in range(grid.pinion_angle.size):
        j, k = np.nonzero(grid.active[p])
        lam = pair_flexibility(*comp, grid.pinion_tooth[p, j], grid.wheel_tooth[p, j], grid.pinion_roll[p, j, k],
                               grid.wheel_roll[p, j, k], grid.face[k])
        sol = solve_contact(lam, np.zeros(j.size), None, 1.0e4)
        pm = PositionModel(p, np.arange(j.size), lam, np.zeros(j.size), None, j, k)
        (k_m,), (e_m,) = mesh_quantities(pm, sol.load[None], [sol.approach], [1.0e4])
        assert k_m == pytest.approx(np.linalg.solve(lam, np.ones(j.size)).sum(), rel=1e-10)
        assert k_m == pytest.approx(sol.load.sum() / sol.approach, rel=1e-10)
        assert abs(e_m) < 1e-12 * sol.approach
