"""The search and the robust evaluation: the optimiser against a dense scan, common random numbers, the
robust statistic against independent LTCA runs, the same result on Dask workers, infeasible limits, and the
robust design against the nominal one on fresh draws."""
import math

import numpy as np
import pytest

from helixdyn import Gear, GearPair, LtcaModel
from helixdyn.design import DesignProblem, DesignSpace, Modification, Robust, run_design
from helixdyn.design.evaluation import Evaluator
from helixdyn.errors import InputError
from helixdyn.pipeline import run_ltca
from helixdyn.tolerance import ToleranceModel

UM, MM = 1e-6, 1e-3
COARSE = LtcaModel(positions_per_mesh=16, points_per_line=16)
TORQUES = (500.0, 1500.0, 2500.0)


def tip_relief_space(high=30 * UM):
    return DesignSpace([Modification("both", "tip_relief", (0.0, high), 8 * MM)])


def test_one_variable_optimum_is_the_dense_scan_minimum(pair):
    """On a one-variable problem the search (space-filling points, then COBYQA) finds the minimum a dense scan
    with a step of 0.5 µm finds, within that step, with less than a sixth of the scan's evaluations."""
    problem = DesignProblem(pair, tip_relief_space(60 * UM), TORQUES, model=COARSE, candidates=18, starts=1)
    result = run_design(problem)
    evaluator = Evaluator(problem)
    scan = np.arange(0.0, 60.0 + 1e-9, 0.5) * UM
    values = np.array([evaluator.score(evaluator.evaluate([x]))["objective"] for x in scan])
    found = result.best_x[0]
    print(f"search {found / UM:.2f} um -> {result.best_objective / UM:.4f} um in {result.dataset.sizes['candidate']}"
          f" evaluations; scan {scan[values.argmin()] / UM:.2f} um -> {values.min() / UM:.4f} um in {scan.size}")
    assert 0 < values.argmin() < scan.size - 1  # an interior minimum
    assert abs(found - scan[values.argmin()]) <= 0.5 * UM
    i = values.argmin()
    assert result.best_objective <= min(values[i - 1], values[i + 1])  # as good as the scan can resolve
    assert result.dataset.sizes["candidate"] * 6 < scan.size
    assert result.refinable() == []  # no step of 5 % of the range beats it


def test_robust_draws_are_common_and_the_statistic_is_that_of_independent_ltca_runs(pair):
    """Every candidate is solved on the same drawn deviations (common random numbers), each draw gives the PPTE
    `run_ltca` gives for its error set, and the robust objective is the 90 % quantile over the draws of the
    weighted PPTE over the spectrum."""
    tol = ToleranceModel.from_grades(pair, 7, vary=("profile_slope", "helix_slope"))
    robust = Robust(tol, draws=5, statistic="quantile", quantile=0.9, seed=3)
    problem = DesignProblem(pair, tip_relief_space(), TORQUES, weights=(1, 2, 1), robust=robust, model=COARSE,
                            candidates=8)
    evaluator = Evaluator(problem)
    a, b = evaluator.error_sets([5 * UM]), evaluator.error_sets([20 * UM])
    assert len(a) == 6 and all(x.pinion.profile == y.pinion.profile and x.wheel.helix == y.wheel.helix
                               for x, y in zip(a[1:], b[1:]))
    assert a[1].pinion.tip_relief.amplitude == pytest.approx(5 * UM)
    q = evaluator.evaluate([20 * UM])
    for k in (0, 3):
        ds = run_ltca(pair, b[k], TORQUES, COARSE, check=False)
        np.testing.assert_allclose(q["ppte"][k], np.ptp(ds.lste.values, axis=1), rtol=1e-9)
    weighted = q["ppte"][1:] @ np.array([0.25, 0.5, 0.25])
    assert evaluator.score(q)["objective"] == pytest.approx(np.quantile(weighted, 0.9), rel=1e-12)
    assert evaluator.score(q)["nominal"] == pytest.approx(q["ppte"][0] @ np.array([0.25, 0.5, 0.25]), rel=1e-12)


def test_dask_workers_give_the_same_design(pair):
    """Blocks and refinements on a local Dask cluster of two workers give exactly the in-process result."""
    problem = DesignProblem(pair, tip_relief_space(), TORQUES, model=COARSE, candidates=12, starts=1,
                            limits={"face_load_factor": 1.2})
    one = run_design(problem).dataset
    two = run_design(problem, workers=2).dataset
    np.testing.assert_array_equal(one.x.values, two.x.values)
    np.testing.assert_array_equal(one.objective.values, two.objective.values)
    assert one.attrs["best"] == two.attrs["best"]


def test_infeasible_limits_name_the_binding_constraint(pair):
    """A limit no candidate meets is an error naming it, its value and the smallest value found."""
    problem = DesignProblem(pair, tip_relief_space(), TORQUES, model=COARSE, candidates=8, starts=0,
                            limits={"face_load_factor": 1.001, "ppte": 50 * UM})
    with pytest.raises(InputError, match=r"^limits\.face_load_factor: no candidate meets it: the limit is 1\.001"):
        run_design(problem)


SPUR = GearPair(Gear(23, "spur"), Gear(37, "spur"), 4 * MM, math.radians(20), 0.0, 20 * MM)


@pytest.mark.slow
def test_robust_design_is_no_worse_than_the_nominal_one_on_fresh_draws():
    """A spur pair whose tip relief (amount and length) is designed over the grade-6 profile tolerance band: on
    100 fresh draws, used by neither search, the robust design's 90 % quantile PPTE is no worse than the nominal
    optimum's, and the paired bootstrap standard error of the gain is a fraction of the nominal quantile (the
    figures are docs/design.md's generated table design-robust)."""
    space = DesignSpace([Modification("both", "tip_relief", (0.0, 40 * UM), (1 * MM, 8 * MM))])
    tol = ToleranceModel.from_grades(SPUR, 6, vary=("profile_slope", "profile_form"))
    problem = DesignProblem(SPUR, space, (150.0, 300.0, 450.0), robust=Robust(tol, draws=20, seed=1),
                            model=LtcaModel(positions_per_mesh=32, points_per_line=8), candidates=40)
    result = run_design(problem)
    rows = result.comparison()
    gain, error = result.robust_gain
    print(rows, f"gain {gain / UM:.3f} +- {error / UM:.3f} um")
    assert result.dataset.attrs["validation_draws"] == 100
    assert result.dataset.attrs["validation_robust"] <= result.dataset.attrs["validation_nominal"]
    assert gain >= 0 and 0 < error < 0.1 * result.dataset.attrs["validation_nominal"]
    assert rows[0][list(rows[0])[1]] > rows[1][list(rows[1])[1]]  # the robust design takes more relief


def test_a_candidate_whose_contact_solve_fails_is_recorded_and_never_chosen(pair, monkeypatch):
    """A contact solve that does not converge makes its candidate failed (nan objective, infinite violation):
    the search goes on, the failure is counted and the best design is another candidate."""
    from helixdyn.errors import ConvergenceError
    from helixdyn.tolerance.grid import StudyGrid
    real = StudyGrid.solve

    def flaky(self, errors, extra=None):
        relief = errors.pinion.tip_relief
        if relief is not None and relief.amplitude > 20 * UM:
            raise ConvergenceError("contact solver did not converge in 100 iterations")
        return real(self, errors, extra)

    monkeypatch.setattr(StudyGrid, "solve", flaky)
    problem = DesignProblem(pair, tip_relief_space(), TORQUES, model=COARSE, candidates=12, starts=1)
    result = run_design(problem)
    ds = result.dataset
    failed = ds.x.values[:, 0] > 20 * UM
    assert failed.any() and ds.attrs["failed_candidates"] == failed.sum()
    assert np.isnan(ds.objective.values[failed]).all() and np.isinf(ds.violation.values[failed]).all()
    assert result.best_x[0] <= 20 * UM and np.isfinite(result.best_objective)
