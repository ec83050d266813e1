"""Numerical error estimates of the headline figures (`dynamics.accuracy`): the mechanism, its coarse solutions,
what `run_dynamics` stores, and a deliberately coarse run flagged where a converged one is not."""
import numpy as np
import pytest
import xarray as xr

import helixdyn.dynamics.accuracy as accuracy
from helixdyn.dynamics.accuracy import THRESHOLD, coarse_excitation, estimate, flagged, relative_error, with_error
from helixdyn.dynamics.coarse import DYNAMIC_FIGURES
from helixdyn.dynamics.run import run_dynamics
from helixdyn.pipeline import run_ltca
from helixdyn.system.excitation import MeshExcitation

SPEED, TORQUE = 5000.0, 300.0


def test_estimate_is_the_second_order_richardson_sum_with_its_safety_factor():
    scale = 1.25 / 3.0  # F_s / (2^p - 1), p = 2
    assert estimate(1.0, 1.1) == pytest.approx(0.1 * scale)
    assert estimate(1.0, 1.1, 1.05) == pytest.approx(0.15 * scale)  # |f - f_a| + |f_a - f_b|
    a = xr.DataArray([1.0, 2.0], dims="x")
    np.testing.assert_allclose(estimate(a, a * 1.1).values, [0.1 * scale, 0.2 * scale])
    assert with_error(2.0, 0.01) == "2 ± 0.01" and with_error(2.0, 0.2) == "2 ± 0.2 !"
    assert with_error(0.5, 0.06, reference=10.0) == "0.5 ± 0.06"  # relative to the reference given
    assert with_error(1.0, float("nan")) == "1"
    assert with_error(4.8, 0.0063, error_spec=".1g") == "4.8 ± 0.006"  # the estimate to one digit
    ds = xr.Dataset({"min_mesh_force": ((), 10.0), "min_mesh_force_error": ((), 60.0), "static_mesh_force": ((), 1e3),
                     "contact_loss_fraction": ((), 0.2), "contact_loss_fraction_error": ((), 0.06)})
    assert float(relative_error(ds, "min_mesh_force")) == pytest.approx(0.06)  # of P, not of W itself
    assert float(relative_error(ds, "contact_loss_fraction")) == pytest.approx(0.06)  # a fraction: absolute
    assert flagged(ds, ["min_mesh_force", "contact_loss_fraction"]) == ["min_mesh_force", "contact_loss_fraction"]


def test_harmonic_energies_sum_to_the_mean_square_of_a_record_of_whole_cycles():
    t = np.arange(24) / 24.0
    x = 3.0 + np.cos(2 * np.pi * t) + 0.5 * np.sin(2 * np.pi * 5 * t) + 0.25 * np.cos(2 * np.pi * 12 * t)  # Nyquist
    e = accuracy.harmonic_energies(x)
    assert e[0] == 0.0 and e.sum() == pytest.approx(np.var(x))
    np.testing.assert_allclose(e[[1, 5, 12]], [0.5, 0.125, 0.0625], atol=1e-15)
    np.testing.assert_allclose(accuracy.harmonic_energies(np.tile(x, 3), periods=3), e, atol=1e-15)  # per cycle


def test_rms_estimate_does_not_let_harmonics_cancel():
    """Energy moving from harmonic 1 to harmonic 2 between the levels leaves the RMS unchanged (the figure's own
    estimate is 0); the parts' estimate counts both changes: E = r (0.1 + 0.1), ε = f − √(f² − E)."""
    r = 1.25 / 3.0
    fine, a = np.array([0.0, 1.0, 0.5]), np.array([0.0, 1.1, 0.4])
    assert estimate(np.sqrt(fine.sum()), np.sqrt(a.sum())) == 0.0
    f = np.sqrt(1.5)
    assert accuracy.rms_error(fine, a) == pytest.approx(f - np.sqrt(f ** 2 - 0.2 * r))
    # a harmonic the coarse solution lacks counts with its whole energy; b's change adds on
    assert accuracy.rms_error(fine, a[:2]) == pytest.approx(f - np.sqrt(f ** 2 - 0.6 * r))
    assert accuracy.rms_error(fine, a, np.array([0.0, 1.1, 0.3])) == pytest.approx(f - np.sqrt(f ** 2 - 0.3 * r))
    # never below the figure's own Richardson estimate (all energy lost: the parts give f − √(f² − r f²) < r f)
    assert accuracy.rms_error(fine, np.zeros(3)) == pytest.approx(r * f)


def test_extreme_estimate_is_the_largest_change_at_a_shared_position():
    r = 1.25 / 3.0
    fine = np.array([1.0, 2.0, 3.0, 2.0, 1.0, 0.0, -1.0, 0.0])
    a = fine[::2] + np.array([0.0, 0.3, 0.0, -0.2])  # every other position; the extremes hardly move
    assert accuracy.extreme_error(fine, a) == pytest.approx(0.3 * r)
    assert accuracy.extreme_error(fine, a, extreme=np.min) == pytest.approx(0.3 * r)
    assert accuracy.extreme_error(fine, a, a + 0.05) == pytest.approx(0.35 * r)
    assert accuracy.extreme_error(fine, fine[:3]) == 0.0  # no shared positions: the figure's own change (none)


def test_every_other_position_is_the_ltca_at_half_the_resolution(case):
    """The LTCA at N/2 uniform positions from θ = 0 is every other position of the N-position run: solution a
    needs no LTCA (contact.grid.positions)."""
    fine = run_ltca(case, torques=[TORQUE], errors="short", positions_per_mesh=16, points_per_line=20)
    half = run_ltca(case, torques=[TORQUE], errors="short", positions_per_mesh=8, points_per_line=20)
    a = coarse_excitation(MeshExcitation.from_ltca(fine, TORQUE))
    b = MeshExcitation.from_ltca(half, TORQUE)
    np.testing.assert_array_equal(a.pinion_angle, b.pinion_angle)
    np.testing.assert_allclose(a.stiffness, b.stiffness, rtol=1e-8)
    np.testing.assert_allclose(a.error, b.error, rtol=1e-8, atol=1e-8 * np.abs(b.error).max())
    assert coarse_excitation(MeshExcitation(a.pinion_angle[:-1], a.stiffness[:-1], a.error[:-1], TORQUE)) is None


@pytest.fixture(scope="module")
def coarse_run(case):
    """A deliberately coarse LTCA: 8 positions per mesh, 10 points per line."""
    return run_dynamics(case, speed_rpm=SPEED, torques=[TORQUE], errors="short", stability=False,
                        ltca_settings={"positions_per_mesh": 8, "points_per_line": 10})


def test_estimates_stored_with_units_and_the_coarse_run_flagged(coarse_run):
    ds = coarse_run
    for name in DYNAMIC_FIGURES:
        err = ds[f"{name}_error"]
        assert err.dims == ds[name].dims and err.attrs["units"] == ds[name].attrs["units"]
        assert np.all(np.isfinite(err.values)) and np.all(err.values >= 0)
    assert ds.attrs["error_estimate_parts"] == "positions, points per line" and ds.attrs["error_threshold"] == 0.05
    # against 128 positions and 80 points the RMS mesh force is 4.2 % off and the bearing accelerations up to 15 %
    # (flagged: estimates 26 % and 25 %); the RMS DTE only 0.6 % (estimate 2.0 %, not flagged)
    names = flagged(ds, DYNAMIC_FIGURES)
    assert "mesh_force_rms" in names and "acceleration_rms" in names and "dte_rms" not in names, names


def test_a_converged_run_is_not_flagged(case):
    """128 positions per mesh, 80 points per line (yuan2018, short-term errors, 300 N m, 5000 r/min): every
    headline figure's estimate below 5 % (measured: RMS DTE 0.03 %, K_v 0.2 %, least W 0.26 % of P, RMS W 0.15 %,
    RMS bearing accelerations ≤ 0.23 %; at 64 positions ≤ 1.3 %)."""
    ds = run_dynamics(case, speed_rpm=SPEED, torques=[TORQUE], errors="short", stability=False,
                      ltca_settings={"positions_per_mesh": 128, "points_per_line": 80})
    bearings = [str(n) for n, r in zip(ds.node.values, ds.node_role.values) if str(r).startswith("bearing")]
    assert flagged(ds.sel(node=bearings), DYNAMIC_FIGURES) == []
    assert float(relative_error(ds, "dte_rms").max()) < THRESHOLD / 50


def test_newmark_halves_its_time_step_with_the_table(case, coarse_run):
    """The same figures with Newmark: the coarse solutions take 2Δt; the estimates agree with the harmonic
    balance's to their own size (both measure the LTCA resolution)."""
    nm = run_dynamics(case, speed_rpm=SPEED, torques=[TORQUE], errors="short", solver="newmark",
                      ltca_settings={"positions_per_mesh": 8, "points_per_line": 10})
    for name in ("dte_rms", "dynamic_factor"):
        hb, ne = coarse_run[f"{name}_error"].item(), nm[f"{name}_error"].item()
        assert ne == pytest.approx(hb, rel=0.5), name
