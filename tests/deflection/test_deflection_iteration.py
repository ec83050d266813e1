"""The coupled iteration: convergence (an overhung pinion of large deflection, a system softer in tilt than the
mesh), the limit of a stiff system (the uncoupled LTCA), the tolerance, the recorded history, bad settings."""
import math
import tomllib

import numpy as np
import pytest
from deflection_cases import OVERHUNG, coupled_case

from helixdyn.case import parse_case
from helixdyn.deflection.coupled_ltca import run_coupled_ltca, system_model
from helixdyn.deflection.iteration import CouplingSettings, Iterate, LoadModel, couple
from helixdyn.errors import ConvergenceError, InputError
from helixdyn.pipeline import run_ltca

SMALL = dict(OVERHUNG, positions=16, points=20)


@pytest.fixture(scope="module")
def overhung():
    case = coupled_case(**SMALL)
    return case, run_ltca(case), run_ltca(case, system_deflection=False)


def test_overhung_pinion_converges_with_its_iterations_recorded(overhung):
    case, ds, uncoupled = overhung
    tol = case.ltca.coupling.tolerance
    its = ds.coupling_iterations.values
    assert np.all((its >= 2) & (its <= 5)), its
    last = its - 1
    rows = np.arange(its.size)
    seen, system = ds.coupling_misalignment.values, ds.coupling_system_misalignment.values
    assert np.all(seen[:, 0] == 0) and np.allclose(seen[rows, last], ds.system_misalignment.values, rtol=0, atol=0)
    assert np.all(np.abs(system[rows, last] - seen[rows, last]) <= tol)  # the convergence criterion
    assert np.all(np.isnan(seen[rows[its < seen.shape[1]], its[its < seen.shape[1]]]))  # padding after the last
    # large deflection: tens of µm, more than the contact can close, which the coupling relieves by a third
    f = ds.system_misalignment.values
    assert np.all(np.abs(f) > 5e-6) and np.all(ds.contact_share.mean("pinion_angle").values < 0.8)
    assert np.all(np.abs(system[:, 0]) > 1.25 * np.abs(f))
    # the uncoupled solve is the paper's model: identical to the LTCA without the coupling
    np.testing.assert_array_equal(ds.mesh_stiffness_uncoupled.values, uncoupled.mesh_stiffness.values)
    np.testing.assert_array_equal(ds.face_load_factor_uncoupled.values, uncoupled.face_load_factor.values)
    assert np.all(ds.face_load_factor.values > 2 * uncoupled.face_load_factor.values)
    assert np.all(ds.face_load_factor_error.values <= case.ltca.coupling.face_load_factor_tolerance)
    assert ds.attrs["system_deflection"] == "coupled" and uncoupled.attrs["system_deflection"] == "off"


def test_a_tighter_tolerance_moves_the_result_by_less_than_the_estimated_error(overhung):
    case, ds, _ = overhung
    tight = run_ltca(case.with_settings(coupling=CouplingSettings(tolerance=1e-11, face_load_factor_tolerance=1e-6)))
    assert np.all(tight.coupling_iterations.values >= ds.coupling_iterations.values)
    diff = np.abs(tight.system_misalignment.values - ds.system_misalignment.values)
    assert np.all(diff <= 2 * ds.coupling_misalignment_error.values + 1e-11)
    assert np.all(diff <= case.ltca.coupling.tolerance)
    assert np.all(np.abs(tight.face_load_factor.values - ds.face_load_factor.values) <= 1e-3)


def scaled_model(case, factor):
    """The case's system with every shaft's E and every bearing's stiffness times `factor`."""
    model = system_model(case, case.pair)
    for shaft in model.shafts:
        shaft.elements.youngs_modulus *= factor
    for bearing in model.bearings.values():
        bearing.stiffness = bearing.stiffness * factor
    return model


def test_stiff_shafts_and_bearings_recover_the_uncoupled_ltca():
    """As the system stiffens by s, the coupled LTCA tends to the uncoupled one as 1/s. This overhung pinion is
    soft: at s = 1e7 every output agrees to 1e-6 (k_m of its mean, LSTE and LCME of the mean approach, loads of
    the largest, K_Hβ), iterated at a tolerance far below the misalignment, so that the coupling runs."""
    case = coupled_case(**dict(SMALL, torques=[300.0]))
    uncoupled = run_ltca(case, system_deflection=False)
    settings = CouplingSettings(tolerance=1e-15, face_load_factor_tolerance=1e-9)
    approach = float(uncoupled.lste.mean())  # lengths relative to the mean approach, loads to the largest
    scales = {"mesh_stiffness": float(uncoupled.mesh_stiffness.mean()), "lste": approach, "lcme": approach,
              "point_load": float(uncoupled.point_load.max()), "face_load_factor": 1.0}
    errors = []
    for factor in (1e3, 1e5, 1e7):
        ds = run_coupled_ltca(case, system=scaled_model(case, factor), coupling=settings)
        assert int(ds.coupling_iterations[0]) >= 2
        errors.append(max(np.abs(ds[v].values - uncoupled[v].values).max() / scale
                          for v, scale in scales.items()))
    print("stiff limit: largest relative difference at s = 1e3, 1e5, 1e7:", ", ".join(f"{e:.3g}" for e in errors))
    assert errors[2] < 1e-6, errors
    assert errors[0] / errors[1] == pytest.approx(100, rel=0.2) and errors[1] / errors[2] == pytest.approx(100, rel=0.2)


@pytest.mark.parametrize("gain", [0.3, 5.0, 40.0])
def test_the_iteration_converges_where_plain_fixed_point_iteration_diverges(gain):
    """A closed-form LTCA (the LoadModel's load across the face, k̄ = 5e8 N/m) on a linear system whose loop
    gain −(dF/da)(da/df) is `gain`: plain iteration f ← F(f) diverges for a gain > 1; the bracketed steps of a
    model with half the stiffness (calibrated on the iterates) converge to 0.01 µm in a few solves."""
    true = LoadModel(5e8, 5e3, 0.04, 0.9, 0.0, 0.0)
    slope = -gain / (0.9 * 5e8 * 0.04 / (12 * 5e3))
    a = 50e-6

    def solve(f, previous=None):
        along = true.along(f)
        return Iterate(f, a + slope * along, 1.0 + 1e5 * abs(f), {"along": along})

    model = LoadModel(2.5e8, 5e3, 0.04, 0.9, 0.0, slope)
    result = couple(solve(0.0), solve, model.predict, CouplingSettings())
    root = result.final.seen
    assert result.converged and abs(a + slope * true.along(root) - root) <= 1e-8
    assert result.iterations <= 6, result.iterations
    plain = [0.0, a]
    for _ in range(4):
        plain.append(a + slope * true.along(plain[-1]))
    errors = np.abs(np.array(plain) - root)
    if gain > 1:
        assert errors[-1] > errors[1]  # plain iteration does not approach the root
    else:
        assert errors[-1] < 0.1 * errors[1]


def test_load_model_is_the_closed_form_and_continuous_at_full_contact():
    m = LoadModel(stiffness=5e8, force=5e3, face_width=0.04, sense_cos=0.9, case_misalignment=0.0,
                  system_slope=-1e-3)
    full = 2 * 5e3 / 5e8  # k f / (2W) = 1
    assert m.along(-full * (1 - 1e-9)) == pytest.approx(m.along(-full * (1 + 1e-9)), rel=1e-6)
    assert m.along(full) == pytest.approx(-0.9 * (0.04 / 3 - 0.02), rel=1e-12)  # the resultant at b/3 from face I
    assert m.along(4 * full) == pytest.approx(-0.9 * (math.sqrt(2 * 5e3 * 0.04**2 / (5e8 * 4 * full)) / 3 - 0.02))
    assert m.along(1e-7) == pytest.approx(0.9 * 5e8 * 1e-7 * 0.04 / (12 * 5e3))


def test_bad_settings_and_inputs_are_named(overhung):
    case, _, _ = overhung
    with pytest.raises(InputError, match="tolerance"):
        CouplingSettings(tolerance=0.0)
    with pytest.raises(InputError, match="max_iterations"):
        CouplingSettings(max_iterations=1)
    with pytest.raises(ConvergenceError, match="did not converge in 2 LTCA iterations"):
        run_ltca(case.with_settings(coupling=CouplingSettings(max_iterations=2, tolerance=1e-12)))
    with pytest.raises(InputError, match="system_deflection"):
        run_ltca(case.pair, torques=[100], system_deflection=True)
    with pytest.raises(InputError, match="system"):
        run_coupled_ltca(case.pair, torques=[100])
    with pytest.raises(InputError, match="system_deflection.*needs a \\[system\\]"):
        raw = tomllib.loads(
            "[pair]\nnormal_module_mm = 4\nnormal_pressure_angle_deg = 20\nhelix_angle_deg = 0\nface_width_mm = 40\n"
            "[pinion]\nteeth = 23\n[wheel]\nteeth = 41\n[ltca]\nsystem_deflection = true\n")
        parse_case(raw)
