"""The reduced-order receptances (`dynamics.reduced`) against the full sparse solve of the sweep."""
import numpy as np
import pytest

from helixdyn.dynamics.reduced import receptance_error, reduce_on_modes
from helixdyn.dynamics.sweep_point import block_reduction, build_context, full_receptance, solve_speeds

LIGHT, HEAVY = 300.0, 2500.0


def _probe(ctx, rpm):
    om = np.atleast_1d(np.asarray(rpm, float)) * 2 * np.pi / 60
    return np.arange(1, ctx.harmonics + 1)[None, :] * ctx.order * om[:, None], om


@pytest.fixture(scope="module")
def ctx(ops):
    return build_context(ops[HEAVY], reduced=True)


def _error(ctx, red, rpm):
    def full(w, omega):
        return full_receptance(ctx, w, omega)
    return receptance_error(red, full, *_probe(ctx, rpm), ctx.V, ctx.out_dofs.ravel())


def test_all_modes_reproduce_the_full_solve(ctx):
    """With every mode kept the projection is exact: M_r = I and the modal C, G are the full ones."""
    red = reduce_on_modes(ctx.modal, np.inf, 4)
    assert red.size == ctx.n and red.modes == ctx.n
    assert _error(ctx, red, [1500.0, 8300.0]) < 1e-9


def test_residual_flexibility_vectors_reduce_the_error(ctx):
    """At a fixed set of modes (those up to the top harmonic at 1375 r/min) more Krylov moments of the modes left
    out lower the receptance error, and the basis grows by one vector per moment."""
    w, _ = _probe(ctx, 1375.0)
    errs, sizes = [], []
    for p in (1, 4, 8):
        red = reduce_on_modes(ctx.modal, w.max(), p)
        errs.append(_error(ctx, red, [1000.0, 1375.0]))
        sizes.append(red.size - red.modes)
    assert sizes == [1, 4, 8]
    assert errs[1] < 0.5 * errs[0] and errs[2] < errs[1]


def test_block_without_a_small_enough_reduction_is_solved_in_full(ctx, ops):
    """The yuan2018 short-term excitation (H = 31 over a two-mesh cycle) reaches 52 kHz at 10 000 r/min, within
    the model's spectrum (216 DOFs, top mode 139 kHz): no basis below 40 % of the DOFs passes the check there,
    and the block's answer is the full solve's to the last bit."""
    speeds = np.linspace(9625.0, 10000.0, 16)
    assert block_reduction(ctx, speeds) is None
    plain = build_context(ops[HEAVY])
    a, b = solve_speeds(ctx, speeds), solve_speeds(plain, speeds)
    for k in a[0]:
        np.testing.assert_array_equal(a[0][k], b[0][k])


@pytest.fixture(scope="module")
def hunting_op():
    """The built-in 23/57 example (grade-6 errors on both gears: a pinion revolution, 23 meshes, H ≈ 460)."""
    from helixdyn.case import load_case
    from helixdyn.dynamics.run import operating_point
    from helixdyn.pipeline import run_ltca
    case = load_case("example")
    return operating_point(case, 300.0, run_ltca(case, torques=[300.0], errors="grade6"), speed_rpm=3000.0)


@pytest.mark.parametrize("which", ["yuan2018", "example 23/57"])
def test_state_space_equals_the_full_solve(which, ops, hunting_op):
    """The poles-and-residues form of each speed (`reduced.state_space`, its per-speed check on) gives the sweep's
    figures of the sparse LU per harmonic to 1e-9 relative, for the paper pair (z 20/20, H = 31) and an unlike pair
    (z 23/57, unequal shafts, H in the hundreds); the automatic choice takes it only for the long cycle."""
    op = ops[HEAVY] if which == "yuan2018" else hunting_op
    full = build_context(op, state_space=False)
    fast = build_context(op, state_space=True)
    assert build_context(op).state_space == (which != "yuan2018")
    speeds = [1000.0, 4000.0, 10000.0]
    a, b = solve_speeds(full, speeds), solve_speeds(fast, speeds)
    for k in ("rms_dte", "dynamic_factor", "peak_to_peak_dte", "max_mesh_force", "mesh_force_rms"):
        np.testing.assert_allclose(b[0][k], a[0][k], rtol=1e-9, err_msg=k)
    np.testing.assert_allclose(b[1], a[1], rtol=0, atol=1e-9 * np.abs(a[1]).max())
    # and it was the poles that answered, not the fallback to the full solve (which would agree to the last bit)
    assert np.all(b[0]["rms_dte"] != a[0]["rms_dte"])
