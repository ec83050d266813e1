"""The LTCA's mesh stiffness k_m and LCME e_m (`mesh_stiffness.mesh_quantities`, docs/ltca.md "Mesh stiffness
and LCME").

k_m = 1ᵀ (λ_A + diag(u_i/F_i))⁻¹ 1 over the loaded points A and e_m = ξ − P/k_m: Eq. 6, k_m (ξ − e_m) = P,
holds exactly at every position; where λ does not couple the loaded points, or their initial separations are
equal, it is the paper's Eq. 2, k_m = Σ F_i/(ξ − ε_i), and Eq. 5. It stays bounded where a loaded point barely
deforms because the compliance couples it negatively to its neighbours (the gear body's terms): the case that
made Eq. 2 reach 1.6e6 N/µm in a drawn yuan2018 pair.
"""
import math

import numpy as np
import pytest

from helixdyn.contact.local import LocalContact
from helixdyn.contact.ltca import per_point_mesh_quantities, solve_ltca
from helixdyn.contact.mesh_stiffness import mesh_quantities
from helixdyn.contact.model import LtcaModel
from helixdyn.contact.positions import PositionModel
from helixdyn.gear.deviations import ErrorSet
from helixdyn.gear.geometry import Gear, GearPair
from helixdyn.tolerance import ToleranceModel, sample_error_sets


def load_weighted(ds):
    """P²/Σ F_i (ξ − ε_i), the energy-equivalent secant (torque, position)."""
    load, eps = ds.point_load.values, ds.separation.values[None]
    work = np.where(load > 0, load * (ds.lste.values[:, :, None, None] - eps), 0.0).sum(axis=(2, 3))
    return ds.mesh_force.values[:, None] ** 2 / work


def model(lam, eps, local):
    n = eps.size
    return PositionModel(0, np.arange(n), lam, eps, local, np.zeros(n, int), np.arange(n))


def two_points(deformation):
    """Two points coupled negatively (λ₁₂ < 0, λ positive definite; yuan2018's magnitudes), the first loaded with
    a total deformation of only `deformation` [m]: loads, ξ = 0 and ε = −(λF + u(F)) solve Eq. 1."""
    lam = np.array([[1.0, -0.3], [-0.3, 1.0]]) * 8e-9
    local = LocalContact("palmgren", (2.0, 2.0), 0.3, np.ones(2), np.ones(2))
    local._coef, local._slope_coef = np.full(2, 1.9e-9), np.full(2, 0.9 * 1.9e-9)
    f2, lo, hi = 100.0, 0.0, 100.0
    for _ in range(200):  # bisection on F₁: d₁ = (λF + u(F))₁ = deformation
        f1 = 0.5 * (lo + hi)
        d = lam @ [f1, f2] + local.approach(np.array([f1, f2]))
        lo, hi = (f1, hi) if d[0] < deformation else (lo, f1)
    load = np.array([f1, f2])
    eps = -(lam @ load + local.approach(load))  # ξ = 0 at the solution
    assert 0 < f1 < 0.5 * f2 and -eps[0] == pytest.approx(deformation, rel=1e-3, abs=1e-15)
    return load, eps, lam, local


def test_a_barely_deformed_loaded_point_leaves_k_m_bounded():
    """Eq. 2 grows as 1/deformation of the first point; k_m does not move, stays below λ_A's own 1ᵀλ_A⁻¹1
    (the local law only adds compliance) and Eq. 6 holds."""
    ks, eq2 = [], []
    for deformation in (1e-9, 1e-11, 1e-13):
        load, eps, lam, local = two_points(deformation)
        eq2.append(float(np.sum(load / -eps)))
        k_m, e_m = mesh_quantities(model(lam, eps, local), load[None], [0.0], [load.sum()])
        ks.append(float(k_m[0]))
        assert k_m[0] * (0.0 - e_m[0]) == pytest.approx(load.sum(), rel=1e-13)
        assert 0 < k_m[0] < np.linalg.inv(lam).sum()
    assert eq2[2] > 1e3 * eq2[0]
    assert max(ks) / min(ks) < 1.01


def test_uncoupled_points_give_the_papers_eq2_and_eq5_for_any_separations():
    """λ diagonal (independent springs): k_m = Σ F_i/(ξ − ε_i) and e_m = Σ k_i ε_i / k_m, the paper's own model."""
    rng = np.random.default_rng(3)
    n = 30
    lam = np.diag(rng.uniform(5e-9, 1e-8, n))
    local = LocalContact("palmgren", (2.0, 2.0), 0.3, np.ones(n), np.ones(n))
    load = rng.uniform(1.0, 100.0, n)
    load[:5] = 0.0  # off contact
    xi = 1e-5
    eps = xi - (lam @ load + local.approach(load))
    eps[:5] = xi + 1e-6
    k_m, e_m = mesh_quantities(model(lam, eps, local), load[None], [xi], [load.sum()])
    k_i = load[5:] / (xi - eps[5:])
    assert k_m[0] == pytest.approx(k_i.sum(), rel=1e-12)
    assert e_m[0] == pytest.approx(np.dot(k_i, eps[5:]) / k_i.sum(), rel=1e-12, abs=1e-12 * xi)


@pytest.fixture(scope="module")
def helical_with_errors():
    """An unlike helical pair (23/57, β 17°) with grade-6 errors drawn, over 2 mesh periods."""
    pair = GearPair(Gear(23, "right"), Gear(57, "left"), 3e-3, math.radians(20), math.radians(17), 36e-3)
    errors = sample_error_sets(pair, ToleranceModel.from_grades(pair, 6), 1, seed=23)[0].errors
    return solve_ltca(pair, errors, [150.0, 900.0], LtcaModel(positions_per_mesh=12, points_per_line=20, cycle=2))


def test_eq6_exact_and_not_below_the_energy_equivalent_secant(helical_with_errors):
    """Eq. 6 to round-off at every position; k_m ≥ P²/Σ F_i (ξ − ε_i) (Cauchy–Schwarz in the (λ_A + diag(u/F))⁻¹
    inner product, equal only for equal deformations), strictly somewhere since the errors differ."""
    ds = helical_with_errors
    k_m, e_m = ds.mesh_stiffness.values, ds.lcme.values
    assert np.abs(k_m * (ds.lste.values - e_m) / ds.mesh_force.values[:, None] - 1).max() < 1e-12
    energy = load_weighted(ds)
    assert (k_m >= energy * (1 - 1e-12)).all() and (k_m > 1.01 * energy).any()


@pytest.mark.parametrize("teeth,helix", [((25, 50), 0.0), ((31, 67), 15.0)])
def test_equal_separations_give_the_papers_eq2_and_eq5(teeth, helix):
    """Error-free, unmodified flanks: every loaded ε_i equal, k_m the same as Eq. 2 to round-off."""
    hand = ("right", "left") if helix else ("spur", "spur")
    pair = GearPair(Gear(teeth[0], hand[0]), Gear(teeth[1], hand[1]), 3e-3, math.radians(20),
                    math.radians(helix), 30e-3)
    ds = solve_ltca(pair, ErrorSet(), [200.0, 800.0], LtcaModel(positions_per_mesh=8, points_per_line=16))
    eq2, eq5 = per_point_mesh_quantities(ds)
    assert np.abs(ds.mesh_stiffness.values / eq2 - 1).max() < 1e-12
    assert np.abs(ds.lcme.values - eq5).max() < 1e-12 * np.abs(ds.lste.values).max()


@pytest.fixture(scope="module")
def yuan():
    from helixdyn.case import load_case
    return load_case("yuan2018")


def test_in_full_contact_errors_leave_k_m_at_the_error_free_value(yuan):
    """yuan2018's short-term errors at 2500 N m load every potential point (docs/ltca.md): the loaded set is the
    error-free one, so k_m may differ only by the Palmgren secant u/F ∝ F^−0.1 of the other load distribution
    (< 1 %). The energy-equivalent secant P²/Σ F_i (ξ − ε_i) does not have this property (−5 %)."""
    short = solve_ltca(yuan, "short", [2500.0])
    free = solve_ltca(yuan, ErrorSet(), [2500.0], yuan.ltca.model.replace(cycle=1))
    ratio = float(short.mesh_stiffness.mean()) / float(free.mesh_stiffness.mean())
    assert abs(ratio - 1) < 0.01
    assert float(load_weighted(short).mean()) / float(free.mesh_stiffness.mean()) < 0.97


def test_the_drawn_yuan2018_pair_that_broke_eq2_is_bounded(yuan):
    """yuan2018, grade 6, seed 0, sample 17, 8 positions per mesh over the hunting cycle (as the study report):
    Eq. 2 reaches 1.6e6 N/µm at one position (a loaded face-end point deforms 1.8e-12 m). k_m cannot exceed the
    error-free mesh's by more than the Palmgren secant's share (a loaded subset of the potential points is never
    stiffer than all of them, (λ_A + D)⁻¹ extended by zeros ≤ (λ + D)⁻¹; only D = diag(u/F) changes with the
    loads, hence 2 %); at 2500 N m, nearly in full contact, it stays within [0.5, 2] of it. At 300 N m the
    grade's pitch deviations (F_p 37 µm against an elastic LSTE p-p of 0.4 µm) leave few pairs loaded, so a
    real loss of stiffness is expected there and no lower bound is asserted."""
    m = yuan.ltca.model.replace(positions_per_mesh=8, cycle=20)
    errors = sample_error_sets(yuan.pair, ToleranceModel.from_grades(yuan.pair, 6), 1, seed=0, first=17)[0].errors
    ds = solve_ltca(yuan, errors, [300.0, 2500.0], m)
    free = solve_ltca(yuan, ErrorSet(), [300.0, 2500.0], m.replace(cycle=1))
    eq2, _ = per_point_mesh_quantities(ds)
    assert eq2.max() > 1e12  # the defect is still there in Eq. 2
    mean, free_mean = ds.mesh_stiffness.mean("pinion_angle").values, free.mesh_stiffness.mean("pinion_angle").values
    assert (mean <= 1.02 * free_mean).all() and 0.5 * free_mean[1] <= mean[1]
    assert ds.mesh_stiffness.max() <= 1.02 * free.mesh_stiffness.max()
