"""The mesh-coordinate balance of a long excitation cycle: the iterative (FFT, GMRES) solve against the dense
reference, its preconditioner, its failure, and the memory the estimates count for it."""
import tracemalloc
import types

import numpy as np
import pytest
from solver_models import ME, two_gears

from helixdyn.dynamics import mesh_balance, sweep_point
from helixdyn.dynamics.harmonic_balance import excitation_harmonics, solve_harmonic_balance
from helixdyn.dynamics.series import MeshSeries
from helixdyn.dynamics.solution import position_force, position_grid
from helixdyn.errors import ConvergenceError

K = 1e8
TEETH = 20


def hunting_series(periods, harmonics, seed=0, ripple=0.12, sidebands=0.004):
    """k_m, e_m over a cycle of `periods` mesh periods: the mesh harmonics (multiples of `periods`) with
    tooth-to-tooth sidebands between them, like the per-tooth errors of a hunting cycle."""
    rng = np.random.default_rng(seed)
    n = np.arange(harmonics + 1)
    on_mesh = n % periods == 0
    decay = 1.0 / (1.0 + n / periods) ** 2
    noise = rng.normal(size=n.size) + 1j * rng.normal(size=n.size)
    k = K * decay * np.where(on_mesh, ripple * np.exp(1j * n), sidebands * noise)
    e = 1e-6 * decay * np.where(on_mesh, 0.5, 0.05) * (rng.normal(size=n.size) + 1j * rng.normal(size=n.size))
    k[0], e[0] = K, 0.0
    return MeshSeries.from_harmonics(periods * 2 * np.pi / TEETH, k, e)


def system(periods=7, harmonics=300, ratio=0.9):
    series = hunting_series(periods, harmonics)
    speed = ratio * np.sqrt(K / ME) / TEETH  # mesh frequency at `ratio` of the mesh resonance
    return two_gears(k=K, error=0.0, speed=speed, period=series.period, series=series)


def mesh_periodic(kappa, H, periods, sidebands=0.02):
    """κ with its harmonics off the multiples of `periods` scaled by `sidebands` (the block preconditioner's case)."""
    j = np.arange(-2 * H, 2 * H + 1)
    return np.where(j % periods == 0, kappa, sidebands * kappa)


def rms(delta):
    return np.sqrt(2 * np.sum(np.abs(delta[1:]) ** 2))


@pytest.mark.parametrize("periods, ratio", [(7, 0.9), (31, 1.0), (13, 0.5)])
def test_the_iterative_balance_equals_the_dense_one(monkeypatch, periods, ratio):
    s = system(periods, harmonics=320, ratio=ratio)
    dense = solve_harmonic_balance(s, harmonics=320, stability=False)
    monkeypatch.setattr(mesh_balance, "DENSE_HARMONICS", 10)
    fast = solve_harmonic_balance(s, harmonics=320, stability=False)
    d0, d1 = dense.harmonics["mesh_deflection"], fast.harmonics["mesh_deflection"]
    assert np.max(np.abs(d1 - d0)) <= 1e-9 * np.max(np.abs(d0[1:]))
    assert rms(d1) == pytest.approx(rms(d0), rel=1e-9)
    assert np.max(np.abs(fast.mesh_force - dense.mesh_force)) <= 1e-9 * np.ptp(dense.mesh_force)
    assert fast.convergence["residual"] <= 10 * mesh_balance.TOLERANCE
    assert dense.convergence["residual"] < 1e-12
    assert rms(d0) > 0.1 * abs(d0[0])  # a dynamic response, not a static one that any solver gets right


def test_the_sweep_balance_of_a_long_cycle_equals_its_dense_batch(monkeypatch):
    s = system(11, harmonics=250)
    kappa, ke = excitation_harmonics(s.mesh, 250)
    rng = np.random.default_rng(1)
    g = (1.0 + rng.normal(size=(3, 251)) + 1j * rng.normal(size=(3, 251))) / K  # three speeds' receptances
    g[:, 0] = g[:, 0].real
    ctx = types.SimpleNamespace(harmonics=250, kappa=kappa, ke=ke, static_delta=1e-5)
    monkeypatch.setattr(sweep_point, "SWEEP_DENSE_HARMONICS", 1000)
    d0, r0 = sweep_point.balance(ctx, g)
    monkeypatch.setattr(sweep_point, "SWEEP_DENSE_HARMONICS", 10)
    monkeypatch.setattr(sweep_point, "DENSE_HARMONICS", 10)  # the block's balances by GMRES in lockstep
    d1, r1 = sweep_point.balance(ctx, g)
    assert d1.shape == d0.shape and r1.shape == r0.shape
    assert np.max(np.abs(d1 - d0)) <= 1e-12 * np.max(np.abs(d0))
    assert np.max(np.abs(r1 - r0)) <= 1e-12 * np.max(np.abs(r0))


@pytest.mark.parametrize("periods", [1, 11])
def test_a_balance_solved_in_a_batch_is_the_one_solved_alone_bit_for_bit(periods):
    """`solve_iterative` in lockstep: each speed's answer and residual the same bits alone, in a batch of five
    (speeds that converge at different steps), in batches of two and in another order; with and without the block
    preconditioner."""
    H = 300
    s = system(11, harmonics=H)
    kappa, ke = excitation_harmonics(s.mesh, H)
    if periods > 1:  # κ on the multiples of 11: the block preconditioner
        kappa = mesh_periodic(kappa, H, periods)
    n = np.arange(H + 1)
    g = np.array([1.0 / (K * (1 - (n / 11 / ratio) ** 2 + 0.05j)) for ratio in (0.5, 0.9, 1.0, 1.3, 3.0)])
    g[:, 0] = 1.0 / K
    assert (mesh_balance._preconditioner(mesh_balance._two_sided(g[0]), kappa, H) is None) == (periods == 1)
    batch = mesh_balance.solve_iterative(g, kappa, ke[H:], 1e-5)
    order = [3, 0, 4, 2]
    other = mesh_balance.solve_iterative(g[order], kappa, ke[H:], 1e-5)
    with pytest.MonkeyPatch.context() as mp:  # batches of two
        mp.setattr(mesh_balance, "LOCKSTEP_BYTES", 2 * 8 * 2 * (H + 1) * (mesh_balance.RESTART + 1))
        pairs = mesh_balance.solve_iterative(g, kappa, ke[H:], 1e-5)
    assert all(np.array_equal(a, b) for a, b in zip(pairs, batch))
    for i in range(g.shape[0]):
        alone = mesh_balance.solve_iterative(g[i:i + 1], kappa, ke[H:], 1e-5)
        for a, b in zip(alone, batch):
            assert np.array_equal(a[0], b[i])
        if i in order:
            for a, b in zip(alone, other):
                assert np.array_equal(a[0], b[order.index(i)])
    dense = [mesh_balance.solve_balance(gi, kappa, ke[H:], 1e-5, method="dense") for gi in g]
    for i, (d0, r0, _) in enumerate(dense):
        assert np.max(np.abs(batch[0][i] - d0)) <= 1e-12 * np.max(np.abs(d0))
        assert np.max(np.abs(batch[1][i] - r0)) <= 1e-12 * np.max(np.abs(r0))
    assert np.all(batch[2] <= mesh_balance.TOLERANCE)


def test_a_balance_without_excitation_is_zero():
    """b = 0 (no receptance, no static deflection): δ = 0 and r = −(k_m e_m) without an iteration."""
    H = 900
    s = system(7, harmonics=H)
    kappa, ke = excitation_harmonics(s.mesh, H)
    delta, r, residual = mesh_balance.solve_iterative(np.zeros((2, H + 1), complex), kappa, ke[H:], 0.0)
    assert np.array_equal(delta, np.zeros_like(delta)) and np.array_equal(r, -np.stack([ke[H:]] * 2))
    assert np.all(residual == 0.0)


def test_the_preconditioner_is_exact_for_a_mesh_periodic_stiffness():
    """κ only on the multiples of P: the residue classes decouple exactly, one application solves the system."""
    H, P = 200, 9
    rng = np.random.default_rng(2)
    kap = np.zeros(2 * H + 1, complex)
    kap[P::P] = K * 0.1 * (rng.normal(size=kap[P::P].size) + 1j * rng.normal(size=kap[P::P].size))
    kappa = np.concatenate([np.conj(kap[:0:-1]), kap])
    g2 = (1.0 + rng.normal(size=2 * H + 1) + 1j * rng.normal(size=2 * H + 1)) / K
    b = rng.normal(size=2 * H + 1) + 1j * rng.normal(size=2 * H + 1)
    x = mesh_balance._preconditioner(g2, kappa, H) @ b
    product = x + g2 * np.convolve(kappa, x)[2 * H:4 * H + 1]  # Σ_m κ_{n−m} x_m, |n| ≤ H
    assert np.linalg.norm(product - b) <= 1e-12 * np.linalg.norm(b)


@pytest.mark.parametrize("H, support", [(50, 100), (50, 17), (333, 333), (120, 0)])
def test_the_convolution_by_real_ffts_equals_the_direct_sum(H, support):
    """Σ_m κ_{n−m} δ_m (n = 0..H) of a real signal's harmonics, κ nonzero up to |j| = support (its FFT length
    follows the support): the direct sum over the two-sided harmonics."""
    rng = np.random.default_rng(3)
    kap = np.zeros(2 * H + 1, complex)
    kap[1:support + 1] = rng.normal(size=support) + 1j * rng.normal(size=support)
    kap[0] = rng.normal()
    kappa = np.concatenate([np.conj(kap[:0:-1]), kap])
    d = rng.normal(size=H + 1) + 1j * rng.normal(size=H + 1)
    d[0] = d[0].real
    two_sided = np.concatenate([np.conj(d[:0:-1]), d])
    direct = np.convolve(kappa, two_sided)[3 * H:4 * H + 1]
    fast = mesh_balance._Convolution(kappa, H)(d)
    assert np.max(np.abs(fast - direct)) <= 1e-13 * max(np.max(np.abs(direct)), 1.0)


@pytest.mark.parametrize("periods, blocks", [(13, True), (7, False), (13, False)])
def test_the_iterative_balance_holds_the_dense_one_to_round_off(periods, blocks):
    """The GMRES answer (with and without the block preconditioner) against the dense LU, at H = 320: the same
    δ_n and r_n to 1e-12 of the largest, and the residuals both report below the tolerance."""
    H = 320
    s = system(periods, harmonics=H, ratio=0.9)
    kappa, ke = excitation_harmonics(s.mesh, H)
    if blocks:
        kappa = mesh_periodic(kappa, H, periods)
    g = 1.0 / (K * (1 - (np.arange(H + 1) / periods / 0.9) ** 2 + 0.05j))
    g[0] = 1.0 / K  # the static receptance: real
    assert (mesh_balance._preconditioner(mesh_balance._two_sided(g), kappa, H) is not None) == blocks
    d0, r0, res0 = mesh_balance.solve_balance(g, kappa, ke[H:], 1e-5, method="dense")
    d1, r1, res1 = mesh_balance.solve_balance(g, kappa, ke[H:], 1e-5, method="iterative")
    assert np.max(np.abs(d1 - d0)) <= 1e-12 * np.max(np.abs(d0))
    assert np.max(np.abs(r1 - r0)) <= 1e-12 * np.max(np.abs(r0))
    assert res0 < 1e-13 and res1 <= mesh_balance.TOLERANCE
    assert np.sqrt(2 * np.sum(np.abs(d0[1:]) ** 2)) > 0.1 * abs(d0[0])  # a dynamic response


def test_a_balance_that_does_not_converge_raises(monkeypatch):
    s = system(7, harmonics=300, ratio=1.0)
    for name, value in (("DENSE_HARMONICS", 10), ("MOST_BLOCK", 0), ("RESTART", 2), ("MOST_RESTARTS", 1)):
        monkeypatch.setattr(mesh_balance, name, value)
    with pytest.raises(ConvergenceError, match="relative residual .* --harmonics"):
        solve_harmonic_balance(s, harmonics=300, stability=False)


def test_the_position_force_by_fft_equals_the_direct_sum():
    s = system(5, harmonics=60)
    res = solve_harmonic_balance(s, harmonics=90, stability=False)
    delta = res.harmonics["mesh_deflection"]
    table = MeshSeries.from_samples(*(np.asarray(x) for x in (
        np.arange(200) * s.mesh.period / 200, *s.mesh.sample(200)[:2])), harmonics=60)
    fft = position_force(table, delta, s.fundamental, s.mesh_damping)
    angle = table.position_angles()
    k, e, _ = table.evaluate(angle)
    n = np.arange(delta.size)
    z = np.exp(1j * table.order * np.multiply.outer(angle, n))
    w = np.where(n == 0, 1.0, 2.0) * delta
    direct = k * (z @ w).real - k * e + s.mesh_damping * (z @ (w * 1j * s.fundamental * n)).real
    assert np.max(np.abs(fft - direct)) <= 1e-9 * np.max(np.abs(direct))


@pytest.mark.parametrize("samples", [None, 300])
def test_the_point_reads_its_position_force_from_the_record_bit_for_bit(samples):
    """A point's record of δ, δ̇ is the position force's inverse FFT when their lengths agree (read, not transformed
    again: the same bits as `position_force`'s own transform); another record length is transformed anew."""
    s = system(5, harmonics=60)
    res = solve_harmonic_balance(s, stability=False, samples_per_period=samples)
    delta = res.harmonics["mesh_deflection"]
    own = position_force(s.mesh, delta, s.fundamental, s.mesh_damping)
    assert np.array_equal(res.position_force, own)
    shifted = (res.mesh_deflection + 1e-6, np.zeros_like(res.mesh_deflection))
    read = position_force(s.mesh, delta, s.fundamental, s.mesh_damping, record=shifted)
    if samples is None:  # the record's length is the grid's: its values are the ones read
        step, k, e = position_grid(s.mesh, delta.size - 1)
        assert np.array_equal(read, k * (shifted[0][::step] - e))
    else:
        assert np.array_equal(read, own)


@pytest.mark.parametrize("harmonics, periods", [(300, 41), (3000, 201)])
def test_the_counted_memory_bounds_the_balance(monkeypatch, harmonics, periods):
    """`balance_memory` (what the estimates count) holds the traced peak of the solve, within a factor 3
    (dense at H = 300, iterative at H = 3000: κ spread over every harmonic, no preconditioner)."""
    monkeypatch.setattr(mesh_balance, "DENSE_HARMONICS", 400)
    s = system(periods, harmonics=harmonics)
    kappa, ke = excitation_harmonics(s.mesh, harmonics)
    g = 1.0 / (K * (1 - (np.arange(harmonics + 1) / periods / 0.9) ** 2 + 0.05j))
    tracemalloc.start()
    mesh_balance.solve_balance(g, kappa, ke[harmonics:], 1e-5)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    counted = mesh_balance.balance_memory(harmonics)
    assert peak <= counted <= 3 * peak, (peak, counted)


@pytest.mark.parametrize("periods, blocks", [(11, False), (41, True)])
def test_the_counted_memory_bounds_a_lockstep_batch(periods, blocks):
    """`lockstep_memory` (what the sweep's estimate counts for a block of speeds) holds the traced peak of eight
    balances solved in lockstep, within a factor 3, with and without the block preconditioner; the batch holds
    more than the one balance `balance_memory` counts."""
    H, S = 1000, 8
    s = system(periods, harmonics=H)
    kappa, ke = excitation_harmonics(s.mesh, H)
    if blocks:  # κ on the multiples of the cycle's mesh periods: classes of 2H/41 < MOST_BLOCK harmonics
        kappa = mesh_periodic(kappa, H, periods)
    n = np.arange(H + 1)
    g = np.array([1.0 / (K * (1 - (n / periods / ratio) ** 2 + 0.05j)) for ratio in np.linspace(0.5, 3.0, S)])
    g[:, 0] = 1.0 / K
    assert (mesh_balance._preconditioner(mesh_balance._two_sided(g[0]), kappa, H) is None) == (not blocks)
    tracemalloc.start()
    mesh_balance.solve_iterative(g, kappa, ke[H:], 1e-5)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    counted = mesh_balance.lockstep_memory(H, S)
    assert peak <= counted <= 3 * peak, (peak, counted)
    assert peak > mesh_balance.balance_memory(H), peak


@pytest.mark.parametrize("speed_rpm", [3000.0, 5000.0])
def test_the_iterative_balance_equals_the_dense_one_on_the_fe_system(monkeypatch, case, ltca_long, speed_rpm):
    """yuan2018 with its long-term errors (one revolution, 20 mesh periods) on the full gear-shaft-bearing model."""
    from helixdyn.dynamics.run import operating_point
    s = operating_point(case, float(ltca_long.torque[0]), ltca_long, speed_rpm=speed_rpm)["system"]
    dense = solve_harmonic_balance(s, stability=False)
    H = dense.settings["harmonics"]
    monkeypatch.setattr(mesh_balance, "DENSE_HARMONICS", 10)
    fast = solve_harmonic_balance(s, stability=False)
    d0, d1 = dense.harmonics["mesh_deflection"], fast.harmonics["mesh_deflection"]
    assert H > 100 and fast.settings["harmonics"] == H
    assert np.max(np.abs(d1 - d0)) <= 1e-9 * np.max(np.abs(d0[1:]))
    assert rms(d1) == pytest.approx(rms(d0), rel=1e-9)
    assert fast.convergence["residual"] <= 10 * mesh_balance.TOLERANCE
    X0, X1 = dense.harmonics["displacement"], fast.harmonics["displacement"]
    assert np.max(np.abs(X1 - X0)) <= 1e-9 * np.max(np.abs(X0[1:]))
