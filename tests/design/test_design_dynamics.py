"""Dynamic objectives go through the public `run_sweep` on each candidate's LTCA. The tests hold for any mesh
force law: the design's value is what `run_ltca` + `run_sweep` give for the same flanks, and at a speed far
below the first resonance the dynamic TE ranks the candidates as the static TE does."""
import numpy as np
import pytest

from helixdyn.design import DesignProblem, DesignSpace, Modification
from helixdyn.design.evaluation import Evaluator
from helixdyn.dynamics.sweep import run_sweep
from helixdyn.pipeline import run_ltca

UM, MM = 1e-6, 1e-3
TORQUES = (500.0, 2000.0)


@pytest.fixture(scope="module")
def coarse(case):
    return case.with_settings(positions_per_mesh=16, points_per_line=16)


def test_dynamic_objective_is_run_sweep_of_the_candidates_ltca(coarse):
    space = DesignSpace([Modification("both", "tip_relief", (0.0, 40 * UM), 8 * MM)])
    problem = DesignProblem(coarse, space, TORQUES, objective="rms_dte", speeds_rpm=(3000.0, 4000.0), candidates=8)
    evaluator = Evaluator(problem)
    x = [15 * UM]
    q = evaluator.evaluate(x)
    ltca = run_ltca(coarse, torques=TORQUES, errors=problem.errors(x))
    sweep = run_sweep(coarse, [3000.0, 4000.0], TORQUES, ltca=ltca, resonances=False)
    rms = np.sqrt(np.mean(sweep.rms_dte.values ** 2, axis=1))  # RMS over the speed range, per torque
    np.testing.assert_allclose(q["rms_dte"][0], rms, rtol=1e-9)
    np.testing.assert_allclose(q["dynamic_factor"][0], sweep.dynamic_factor.values.max(axis=1), rtol=1e-9)
    assert evaluator.score(q)["objective"] == pytest.approx(rms.mean(), rel=1e-12)


def test_quasi_static_dte_ranks_candidates_as_the_static_te(coarse):
    """At 300 r/min (mesh frequency 100 Hz, far below the system's first mesh mode) the dynamic TE follows the
    static TE nearly in proportion: the candidates' RMS DTE and PPTE have a rank correlation above 0.9 and
    their ratio varies by less than 25 % over the candidates."""
    space = DesignSpace([Modification("both", "tip_relief", (0.0, 40 * UM), 8 * MM),
                         Modification("both", "crowning", (0.0, 20 * UM))])
    problem = DesignProblem(coarse, space, TORQUES, objective="rms_dte", speeds_rpm=(300.0,), candidates=12)
    evaluator = Evaluator(problem)
    rng = np.random.default_rng(4)
    xs = space.from_unit(rng.random((8, 2)))
    qs = [evaluator.evaluate(x) for x in xs]
    dte = np.array([q["rms_dte"][0].mean() for q in qs])
    ppte = np.array([q["ppte"][0].mean() for q in qs])
    rank = np.corrcoef(np.argsort(np.argsort(dte)), np.argsort(np.argsort(ppte)))[0, 1]
    print(f"rank correlation {rank:.3f}; RMS DTE / PPTE {np.round(dte / ppte, 3)}")
    assert rank > 0.9
    assert (dte / ppte).max() < 1.25 * (dte / ppte).min()
