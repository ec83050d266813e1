"""The sweep's shared receptances (`base_receptance`: the structure without its mesh solved once for all torques,
each torque by Sherman–Morrison) against the full sparse LU of every torque's D_n (the reference)."""
import numpy as np
import pytest

from helixdyn.dynamics import base_receptance, chain
from helixdyn.dynamics.base_receptance import base_matrices, share, solve_shared_block
from helixdyn.dynamics.sweep_point import build_context, full_receptance, solve_speeds

LIGHT, HEAVY = 300.0, 2500.0
FIGURES = ("rms_dte", "dynamic_factor", "peak_to_peak_dte", "max_mesh_force", "mesh_force_rms")


def _relative(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def _compare(contexts, speeds, rtol=1e-10):
    """Shared against full (LU per harmonic) for (run,) contexts: the figures and the bearing accelerations."""
    group = share([(c,) for c in contexts])
    assert group.shared == {(i, 0) for i in range(len(contexts))}
    got, fallbacks = solve_shared_block(group, speeds, [[] for _ in contexts])
    assert fallbacks == 0
    worst = 0.0
    for ctx, (out, acc, _, _) in zip(contexts, got):
        ref = solve_speeds(ctx, speeds)
        for k in FIGURES:
            worst = max(worst, _relative(out[k], ref[0][k]))
        worst = max(worst, _relative(acc, ref[1]))
    assert worst <= rtol, worst
    return worst


@pytest.fixture(scope="module")
def yuan_contexts(ops):
    return [build_context(ops[t], state_space=False) for t in (LIGHT, HEAVY)]


def test_torques_with_different_harmonics_share_one_base(yuan_contexts):
    """yuan2018 at 300 and 2500 N m (different H: the base is solved to the larger) over the Fig. 8 range."""
    a, b = yuan_contexts
    assert a.harmonics != b.harmonics
    _compare(yuan_contexts, np.linspace(1000.0, 10000.0, 10))


def _unlike(name, errors, torque):
    from helixdyn.case import load_case
    from helixdyn.dynamics.run import operating_point
    from helixdyn.pipeline import run_ltca
    case = load_case(name)
    op = operating_point(case, torque, run_ltca(case, torques=[torque], errors=errors), speed_rpm=3000.0)
    return build_context(op, state_space=False)


@pytest.mark.parametrize("name", ["example", "webbed_wheel"])
def test_unlike_pairs(name):
    """z 23/57 and z 31/67 (unequal shafts, a webbed wheel), error-free flanks (a one-mesh cycle)."""
    ctx = _unlike(name, "none", 500.0)
    assert len(chain.chains(*base_matrices(ctx), ctx.V)) >= 2
    _compare([ctx], np.linspace(1000.0, 10000.0, 7))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["example", "webbed_wheel"])
def test_unlike_pairs_over_a_pinion_revolution(name):
    """The same pairs with grade-6 errors: a pinion-revolution cycle, H in the hundreds, over the Fig. 8 range."""
    ctx = _unlike(name, "grade6", 300.0)
    assert ctx.harmonics > 300
    _compare([ctx], np.linspace(1000.0, 10000.0, 19))


def test_sherman_morrison_at_a_resonance_of_the_structure_without_mesh(yuan_contexts):
    """A harmonic exactly on an undamped mode of the base (no mesh) that V excites: x = S⁻¹V is large (only the
    structural damping holds it), yet g, u of the geared system follow the full solve to 1e-10."""
    import scipy.linalg as sla
    ctx = yuan_contexts[1]
    group = share([(ctx,)])
    ch = max(group.chains, key=lambda c: c.size)
    K = ch.sparse(0.0, 0.0).toarray().real
    M = -(ch.sparse(1.0, 0.0) - ch.sparse(0.0, 0.0)).toarray().real  # S(1, 0) = K − M + iC
    lam, phi = sla.eigh(K, M)
    mode = int(np.argmax(np.abs(phi.T @ ch.v) * (lam > 1e4)))
    w = np.sqrt(lam[mode])
    n = 3  # the third harmonic on it
    om = w / (n * ctx.order)
    group.run_pairs = 1
    got, _ = solve_shared_block(group, [om * 60 / (2 * np.pi)], [[]])
    xs, _ = chain.solve_chains(group.chains, [w], [om])
    g0 = sum(x[0] @ c.v for x, c in zip(xs, group.chains))
    exact = full_receptance(ctx, w, om)
    g = g0 / (1 + (ctx.mean_stiffness + 1j * w * ctx.mesh_damping) * g0)
    assert abs(g0) > 30 * abs(ctx.V @ exact)  # the base resonates; the geared system does not
    assert abs(g - ctx.V @ exact) <= 1e-10 * abs(ctx.V @ exact)
    ref = solve_speeds(ctx, [om * 60 / (2 * np.pi)])
    for k in FIGURES:
        assert _relative(got[0][0][k], ref[0][k]) <= 1e-10, k


def test_failed_check_takes_the_full_solve(yuan_contexts, monkeypatch):
    """Forced to fail, the check sends every context to the full solve: the answer is then the reference's
    to the last bit, and the fallbacks are counted."""
    monkeypatch.setattr(base_receptance, "CHECK_TOLERANCE", -1.0)
    speeds = [2000.0, 7000.0]
    got, fallbacks = solve_shared_block(share([(c,) for c in yuan_contexts]), speeds, [[], []])
    assert fallbacks == 2
    for ctx, (out, acc, _, _) in zip(yuan_contexts, got):
        ref = solve_speeds(ctx, speeds)
        for k in FIGURES:
            np.testing.assert_array_equal(out[k], ref[0][k])
        np.testing.assert_array_equal(acc, ref[1])


def test_a_context_with_another_structure_is_not_shared(yuan_contexts):
    """A torque whose structure without the mesh differs (here its bearing/structural damping scaled) is solved
    by its own full solve."""
    import copy
    a, b = yuan_contexts
    other = copy.copy(b)
    other.c_data = b.c_data * 1.01
    group = share([(a,), (other,)])
    assert group.shared == {(0, 0)}
    got, _ = solve_shared_block(group, [3000.0], [[], []])
    np.testing.assert_array_equal(got[1][0]["rms_dte"], solve_speeds(other, [3000.0])[0]["rms_dte"])


def test_chain_kernels_agree_and_the_residual_fallback(yuan_contexts, monkeypatch):
    """numpy and compiled eliminations agree; a failed residual check re-solves by a pivoting sparse LU."""
    ctx = yuan_contexts[1]
    chains = chain.chains(*base_matrices(ctx), ctx.V)
    om = np.repeat(np.array([1000.0, 9000.0]) * 2 * np.pi / 60, 5)
    w = om * ctx.order * np.tile(np.arange(1, 6), 2)
    monkeypatch.setenv("HELIXDYN_CHAIN_SOLVER", "numpy")
    a, redone = chain.solve_chains(chains, w, om)
    assert redone == 0
    for c, x in zip(chains, a):
        ref = np.array([np.linalg.solve(c.sparse(wi, oi).toarray(), c.v) for wi, oi in zip(w, om)])
        assert _relative(x, ref) < 1e-11
    pytest.importorskip("numba")
    monkeypatch.setenv("HELIXDYN_CHAIN_SOLVER", "compiled")
    b, _ = chain.solve_chains(chains, w, om)
    for x, y in zip(a, b):
        assert _relative(x, y) < 1e-12
    monkeypatch.setattr(chain, "RESIDUAL_TOLERANCE", -1.0)
    c_, redone = chain.solve_chains(chains, w, om)
    assert redone == w.size * len(chains)
    for x, y in zip(a, c_):
        assert _relative(x, y) < 1e-11



def test_compiled_chains_do_not_depend_on_the_batch_and_solve_into_places_them(yuan_contexts, monkeypatch):
    """The compiled kernel's lane stride follows the batch (a short one works on a short stride): a solve's bits are
    the same in a batch of 1, 17, 31 or 100 pairs (its slots renumbered in the order of first touch: a permutation);
    `solve_into` writes each chain's solutions at its rows, bit for
    bit those of `solve_chains`, the fallback's too, and leaves the other columns as they were."""
    pytest.importorskip("numba")
    ctx = yuan_contexts[1]
    chains = chain.Chains(chain.chains(*base_matrices(ctx), ctx.V))
    om = np.repeat(np.linspace(1000.0, 9000.0, 10) * 2 * np.pi / 60, 10)
    w = om * ctx.order * np.tile(np.arange(1, 11), 10)
    monkeypatch.setenv("HELIXDYN_CHAIN_SOLVER", "compiled")
    for c in chains:  # the kernel's slots renumbered: each COO entry in one slot, the fill's slots zeroed
        source = chain._touch_order(c)[0]
        np.testing.assert_array_equal(np.sort(source[source >= 0]), np.arange(c.i.size))
        assert source.size == c.slot_count and np.sum(source < 0) == c.slot_count - c.i.size
    whole, _ = chain.solve_chains(chains, w, om)
    for N in (1, 17, 31):
        part, _ = chain.solve_chains(chains, w[:N], om[:N])
        for x, y in zip(part, whole):
            np.testing.assert_array_equal(x, y[:N])
    rows = np.concatenate([c.rows for c in chains])
    for tolerance in (chain.RESIDUAL_TOLERANCE, -1.0):  # -1: every solve redone by the sparse LU
        monkeypatch.setattr(chain, "RESIDUAL_TOLERANCE", tolerance)
        ref, redone = chain.solve_chains(chains, w, om)
        out = np.full((w.size, ctx.n), 7.0 + 0j)
        assert chain.solve_into(chains, w, om, out) == redone == (0 if tolerance > 0 else w.size * len(chains))
        for c, x in zip(chains, ref):
            np.testing.assert_array_equal(out[:, c.rows], x)
        assert np.all(np.delete(out, rows, axis=1) == 7.0)

def test_run_sweep_shared_equals_full(case, ltca_short):
    """The whole linear sweep with its error estimate (coarse solutions share the base too): every figure of the
    default (shared) sweep is the reference's within 1e-10; unknown ``receptances`` is refused."""
    from helixdyn.dynamics.sweep import run_sweep
    from helixdyn.errors import InputError
    speeds = np.linspace(1000.0, 10000.0, 6)
    kw = dict(torques=[100.0, 2500.0], ltca=ltca_short, resonances=False, error_estimate=False)
    a = run_sweep(case, speeds, receptances="shared", **kw)
    b = run_sweep(case, speeds, receptances="full", **kw)
    assert a.attrs["receptances"] == "shared" and a.attrs["receptance_fallbacks"] == 0
    for k in FIGURES + ("bearing_acceleration_rms",):
        assert _relative(a[k].values, b[k].values) <= 1e-10, k
    with pytest.raises(InputError, match="receptances"):
        run_sweep(case, speeds, receptances="modal", **kw)
