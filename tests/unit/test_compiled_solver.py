"""The compiled Newton loop (contact/compiled_solver.py, numba) against `solve_contact` (numpy).

Both take the same steps of the same iteration, so they must agree to round-off: loads, approach and iteration
counts on hand-built problems (small and dense, large enough for the chord steps), and whole LTCA runs of
unlike pairs with errors; the failures (an indefinite λ, too few iterations) are the same errors; and the
choice between the paths follows `COMPILED_MIN_SOLVES`, the environment and whether numba is installed.
"""
import sys

import numpy as np
import pytest

from helixdyn.contact import solver
from helixdyn.contact.local import LocalContact
from helixdyn.contact.mesh_stiffness import mesh_quantities
from helixdyn.contact.model import LtcaModel
from helixdyn.contact.positions import PositionModel
from helixdyn.contact.solver import compiled_kernel, solve_contact
from helixdyn.errors import ConvergenceError, InputError

compiled_solver = pytest.importorskip("helixdyn.contact.compiled_solver")


def problem(seed, n, load=3.0):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, n))
    lam = a @ a.T / n + 0.05 * np.eye(n)
    eps = rng.uniform(0.0, 1.0, n)
    local = LocalContact("palmgren", (2.0, 2.0), 0.3, np.ones(n), rng.uniform(0.5, 2.0, n))
    return lam, eps, local, load


def compiled(lam, eps, local, loads, start, warm=False, max_iterations=100, group=None):
    coef, slope = local.palmgren_coefficients()
    group = np.zeros(eps.size, np.int64) if group is None else group
    return compiled_solver.solve_torques(lam, eps, coef, slope, np.asarray(loads, float),
                                         np.ascontiguousarray(start, float), warm, 1e-10, max_iterations,
                                         solver.CHORD_THRESHOLD, group)


@pytest.mark.parametrize("seed,n,load", [(0, 6, 3.0), (1, 40, 0.5), (2, 40, 30.0), (3, 150, 10.0), (4, 150, 1.0)])
def test_same_loads_approach_and_iterations_as_numpy(seed, n, load):
    """n = 150 takes chord steps (a factor reused: more than CHORD_THRESHOLD active points)."""
    lam, eps, local, load = problem(seed, n, load)
    start = np.ones(n)
    ref = solve_contact(lam, eps, local, load, start)
    loads, approach, its, status, secant, k_m = compiled(lam, eps, local, [load], start[None])
    assert status[0] == compiled_solver.CONVERGED
    np.testing.assert_allclose(loads[0], ref.load, rtol=0, atol=1e-12 * load)
    assert approach[0] == pytest.approx(ref.approach, rel=1e-12)
    assert its[0] == ref.iterations
    on = ref.load > 0
    np.testing.assert_allclose(secant[0, on], ref.load[on] / (ref.approach - eps[on]), rtol=1e-11)
    assert not secant[0, ~on].any()
    pm = PositionModel(0, np.arange(n), lam, eps, local, np.zeros(n, int), np.arange(n))
    assert k_m[0] == pytest.approx(mesh_quantities(pm, ref.load[None], [ref.approach], [load])[0][0], rel=1e-12)


def test_block_by_block_as_solve_contact_with_blocks():
    """Three tooth pairs that do not interact (λ block diagonal), 135 points: both factorise per block."""
    sizes = (40, 50, 45)
    parts = [problem(10 + i, m) for i, m in enumerate(sizes)]
    n = sum(sizes)
    lam = np.zeros((n, n))
    starts = np.cumsum((0,) + sizes)
    for (block, *_), lo, hi in zip(parts, starts[:-1], starts[1:]):
        lam[lo:hi, lo:hi] = block
    eps = np.concatenate([p[1] for p in parts]) * np.repeat([1.0, 0.3, 2.0], sizes)
    local = LocalContact("palmgren", (2.0, 2.0), 0.3, np.ones(n), np.random.default_rng(9).uniform(0.5, 2.0, n))
    labels = np.repeat(np.arange(3), sizes)
    assert n >= solver.BLOCK_THRESHOLD and max(sizes) < solver.CHORD_THRESHOLD
    for load in (2.0, 40.0):
        ref = solve_contact(lam, eps, local, load, np.ones(n), blocks=labels)
        loads, approach, its, status, *_ = compiled(lam, eps, local, [load], np.ones((1, n)), group=labels)
        assert status[0] == compiled_solver.CONVERGED and its[0] == ref.iterations
        np.testing.assert_allclose(loads[0], ref.load, rtol=0, atol=1e-12 * load)
        assert approach[0] == pytest.approx(ref.approach, rel=1e-12)
        assert len({int(b) for b in labels[ref.load > 0]}) >= 2  # more than one pair carries load


def test_water_filling_start_is_rigid_guess():
    """warm=True: the start is `rigid_guess` with the given springs, so the solve is `solve_contact`'s from it."""
    lam, eps, local, load = problem(5, 30)
    springs = np.random.default_rng(5).uniform(0.5, 2.0, 30)
    ref = solve_contact(lam, eps, local, load, solver.rigid_guess(lam, eps, load, springs))
    loads, approach, its, status, *_ = compiled(lam, eps, local, [load], springs[None], warm=True)
    np.testing.assert_allclose(loads[0], ref.load, rtol=0, atol=1e-12 * load)
    assert its[0] == ref.iterations


def test_failures_are_reported_not_returned():
    lam, eps, local, load = problem(6, 20)
    *_, status, _, _ = compiled(lam, eps, local, [load], np.ones((1, 20)), max_iterations=1)
    assert status[0] == compiled_solver.NOT_CONVERGED
    bad = -np.eye(20)
    *_, status, _, _ = compiled(bad, eps, local, [load], np.ones((1, 20)))
    assert status[0] == compiled_solver.NOT_POSITIVE_DEFINITE
    with pytest.raises(ConvergenceError):
        solve_contact(bad, eps, local, load, np.ones(20))


def ltca(monkeypatch, path, pair, errors, model, check=True):
    from helixdyn.contact.ltca import solve_ltca
    monkeypatch.setenv("HELIXDYN_CONTACT_SOLVER", path)
    return solve_ltca(pair, errors, [150.0, 900.0], model, check=check)


@pytest.mark.parametrize("teeth,helix,module", [((23, 57), 17.0, 3e-3), ((31, 19), 0.0, 5e-3)])
def test_whole_ltca_of_unlike_pairs_with_errors_agrees(monkeypatch, teeth, helix, module):
    import math

    from helixdyn.gear.geometry import Gear, GearPair
    from helixdyn.tolerance import ToleranceModel, sample_error_sets
    hand = ("right", "left") if helix else ("spur", "spur")
    pair = GearPair(Gear(teeth[0], hand[0]), Gear(teeth[1], hand[1]), module, math.radians(20),
                    math.radians(helix), 12 * module)
    errors = sample_error_sets(pair, ToleranceModel.from_grades(pair, 6), 1, seed=teeth[0])[0].errors
    model = LtcaModel(positions_per_mesh=12, points_per_line=24, cycle=3)
    a, b = (ltca(monkeypatch, p, pair, errors, model) for p in ("numpy", "compiled"))
    np.testing.assert_array_equal(a.solver_iterations.values, b.solver_iterations.values)
    for name in ("lste", "mesh_stiffness", "lcme", "point_load"):
        ref = a[name].values
        assert np.abs(b[name].values - ref).max() <= 1e-12 * np.abs(ref).max(), name
    assert float(b.complementarity_residual.max()) < 1e-9


def test_choice_of_path(monkeypatch):
    monkeypatch.delenv("HELIXDYN_CONTACT_SOLVER", raising=False)
    assert compiled_kernel("palmgren", solver.COMPILED_MIN_SOLVES - 1) is None
    assert compiled_kernel("palmgren", solver.COMPILED_MIN_SOLVES) is compiled_solver
    assert compiled_kernel("weber", 10 ** 9) is None  # only the Palmgren law is compiled
    monkeypatch.setenv("HELIXDYN_CONTACT_SOLVER", "numpy")
    assert compiled_kernel("palmgren", 10 ** 9) is None
    monkeypatch.setenv("HELIXDYN_CONTACT_SOLVER", "compiled")
    assert compiled_kernel("palmgren", 1) is compiled_solver
    monkeypatch.setenv("HELIXDYN_CONTACT_SOLVER", "fast")
    with pytest.raises(InputError, match="HELIXDYN_CONTACT_SOLVER.*auto, numpy or compiled, got 'fast'"):
        compiled_kernel("palmgren", 1)


def test_without_numba_the_numpy_path_runs(monkeypatch):
    """numba is an optional extra: without it `auto` falls back, and `compiled` says what to install."""
    monkeypatch.setitem(sys.modules, "numba", None)
    monkeypatch.delitem(sys.modules, "helixdyn.contact.compiled_solver")
    monkeypatch.delattr("helixdyn.contact.compiled_solver", raising=False)
    monkeypatch.setenv("HELIXDYN_CONTACT_SOLVER", "auto")
    assert compiled_kernel("palmgren", 10 ** 9) is None
    monkeypatch.setenv("HELIXDYN_CONTACT_SOLVER", "compiled")
    with pytest.raises(InputError, match=r"needs numba: pip install 'helixdyn\[fast\]'"):
        compiled_kernel("palmgren", 1)


def test_compiled_solution_is_complementary():
    """F ≥ 0, ΣF = P, d = 0 where loaded and d ≥ 0 elsewhere (d = λF + u(F) + ε − ξ)."""
    lam, eps, local, load = problem(7, 50)
    loads, approach, *_ = compiled(lam, eps, local, [load], np.ones((1, 50)))
    f = loads[0]
    deflection = lam @ f + local.approach(f)
    gap = deflection + eps - approach[0]
    scale = np.abs(deflection).max()
    assert f.min() >= 0 and abs(f.sum() - load) < 1e-14 * load
    assert np.abs(gap[f > 0]).max() < 1e-9 * scale and gap[f == 0].min() > -1e-12 * scale
    assert 0 < (f > 0).sum() < 50
