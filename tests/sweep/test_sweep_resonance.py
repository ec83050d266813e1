"""Resonance prediction: closed forms, the Campbell diagram at rest = the modes, peaks at predicted speeds."""
import numpy as np
import pytest

from helixdyn.dynamics import resonance as rz
from helixdyn.dynamics.peaks import local_maxima, prominences, prominent_maxima
from helixdyn.dynamics.sweep import run_sweep
from helixdyn.system.modal import solve_modes

HEAVY = 2500.0


def test_crossing_speed_closed_form():
    n = rz.crossing_speeds([1000.0, 2000.0], 20, (0.5, 1, 2))
    np.testing.assert_allclose(n, [[6000, 12000], [3000, 6000], [1500, 3000]])
    assert rz.orders(2) == (0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0)


def test_campbell_at_rest_equals_modes_and_gyroscopic_splits_whirl(ops):
    op = ops[HEAVY]
    f, share = rz.campbell(op, [0.0, 10000.0])
    res = solve_modes(op["model"], 20, mesh_stiffness=op["system"].mean_stiffness)
    np.testing.assert_allclose(f[0], res.frequencies[:f.shape[1]], rtol=1e-9)
    np.testing.assert_allclose(share[0], res.mesh_energy[:f.shape[1]], rtol=1e-6, atol=1e-9)
    # a degenerate lateral pair splits into backward and forward whirl at speed
    assert np.max(np.abs(f[1] - f[0]) / f[0]) > 1e-3


def test_campbell_branches_solve_the_gyroscopic_problem(ops):
    """Each branch at speed is an eigenpair of the modal gyroscopic problem (Λ − ω² + iωΩ G_r) y = 0, and the
    branches are the lowest ω > 0 of its first-order form [[0, I], [−Λ, −Ω G_r]] solved by a general eigensolver."""
    op = ops[HEAVY]
    s = op["system"]
    speeds = np.array([3000.0, 10000.0])
    f, share = rz.campbell(op, speeds)
    res = solve_modes(op["model"], rz.CAMPBELL_MODES, mesh_stiffness=s.mean_stiffness,
                      rolling_stiffness=op.get("rolling_stiffness"))
    phi = res.shapes[op["model"].free]
    w2 = (2 * np.pi * res.frequencies) ** 2
    m = w2.size
    Gr = phi.T @ (s.G @ phi)
    assert np.abs(Gr + Gr.T).max() <= 1e-12 * np.abs(Gr).max()  # skew: the Hermitian form applies
    for k, rpm in enumerate(speeds):
        om = rpm * 2 * np.pi / 60
        A = np.block([[np.zeros((m, m)), np.eye(m)], [-np.diag(w2), -om * Gr]])
        lam, X = np.linalg.eig(A)
        order = np.argsort(lam.imag[lam.imag > 0])[:f.shape[1]]
        np.testing.assert_allclose(f[k], lam.imag[lam.imag > 0][order] / (2 * np.pi), rtol=1e-10)
        x = X[:m, lam.imag > 0][:, order]
        ref = s.mean_stiffness * np.abs((phi.T @ s.V) @ x) ** 2 / np.einsum("ij,i,ij->j", x.conj(), w2, x).real
        np.testing.assert_allclose(share[k], ref, rtol=1e-6, atol=1e-10)
        for j, fj in enumerate(f[k]):
            wj = 2 * np.pi * fj
            y = np.linalg.svd(np.diag(w2) - wj ** 2 * np.eye(m) + 1j * wj * om * Gr)[1]
            assert y[-1] <= 1e-9 * w2.max(), (rpm, j)  # singular at the branch's ω


def test_crossings_on_branches_straight_line():
    n = np.linspace(0, 10000, 5)
    f = np.column_stack([np.full(5, 1000.0), 1000.0 + 0.01 * n])
    s, _ = rz.crossings_on_branches(n, f, np.ones_like(f), 20, (1,))
    assert s[0, 0] == pytest.approx(3000.0)
    assert s[0, 1] == pytest.approx(1000.0 / (20 / 60 - 0.01))


def test_find_peaks_parabola_refinement():
    x = np.arange(0, 100.0, 2.0)
    y = 1.0 / (1 + ((x - 47.3) / 4) ** 2)
    p, h = rz.find_peaks(x, y)
    assert p.size == 1 and p[0] == pytest.approx(47.3, abs=0.2)


def test_prominent_maxima_are_scipys_peaks():
    """`prominent_maxima` finds the indices of ``scipy.signal.find_peaks(y, prominence=p)``: random curves, random
    walks, integer curves full of plateaus, NaN holes, and curves of 0-2 points."""
    from scipy.signal import find_peaks as scipy_peaks
    rng = np.random.default_rng(7)
    for trial in range(800):
        n = int(rng.integers(0, 50))
        y = [rng.normal(size=n), np.cumsum(rng.normal(size=n)), rng.integers(0, 4, n).astype(float),
             np.where(rng.random(n) < 0.15, np.nan, rng.integers(0, 5, n).astype(float))][trial % 4]
        p = float(rng.choice([0.0, 0.5, 1.0, 2.5]))
        np.testing.assert_array_equal(local_maxima(y), scipy_peaks(y)[0])
        np.testing.assert_array_equal(prominent_maxima(y, p), scipy_peaks(y, prominence=p)[0])
    y = np.array([0, 2, 2, 2, 1, 3, 3, 0, 1.0])  # plateaus: middle index rounded down
    np.testing.assert_array_equal(local_maxima(y), [2, 5])
    np.testing.assert_allclose(prominences(y, [2, 5]), [1.0, 3.0])


def test_find_peaks_leaves_scipy_signal_unloaded():
    """scipy.signal loads scipy.stats (about a second of a command's start): the sweep's peaks do without it."""
    import subprocess
    import sys
    code = ("import sys, numpy as np; from helixdyn.dynamics import resonance as rz; "
            "x = np.linspace(0, 10, 201); rz.peaks_with_errors(x, np.sin(x) ** 2, coarse=(np.sin(x) ** 2,) * 2); "
            "print('scipy.signal' in sys.modules, 'scipy.stats' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]


def test_main_mesh_resonances_at_predicted_speeds_heavy_load(case, ltca_short):
    """Fast subset of the Fig. 8 check: at 2500 N m the RMS DTE peaks within 3 % of the h = 1 crossings of
    the two branches with the largest mesh strain-energy share (speeds from the code, not hard-coded)."""
    probe = run_sweep(case, [1000.0, 10000.0], [HEAVY], ltca=ltca_short)
    share = probe.crossing_mesh_energy.sel(torque=HEAVY, harmonic=1.0).values
    cross = probe.crossing_speed.sel(torque=HEAVY, harmonic=1.0).values
    ok = np.isfinite(cross) & (cross > 1000) & (cross < 10000)
    top = np.argsort(np.where(ok, share, -1))[::-1][:2]
    for k in top:
        predicted = float(cross[k])
        speeds = np.arange(0.95 * predicted, 1.05 * predicted, 20.0)
        ds = run_sweep(case, speeds, [HEAVY], ltca=ltca_short, resonances=False)
        x, y = rz.find_peaks(speeds, ds.rms_dte.sel(torque=HEAVY).values)
        assert x.size >= 1
        best = x[np.argmax(y)]
        assert abs(best - predicted) / predicted < 0.03, (best, predicted)


def test_predicted_peaks_are_the_swept_peaks_heavy_load(case, ltca_short):
    """Fast subset of the claim (`peak_prediction.PREDICTION_CLAIM`) at 2500 N m over 6200-9500 r/min: the swept
    peaks and the predicted peaks are the same list (`rz.compare_peaks`), with the peak the share threshold
    missed among them (a predicted peak on a branch of mesh share < 0.01, at a half order)."""
    from helixdyn.dynamics.sweep import speed_grid
    ds = run_sweep(case, speed_grid(6200, 9500, 25), [HEAVY], ltca=ltca_short, error_estimate=False)
    d = ds.sel(torque=HEAVY)
    c = rz.compare_peaks(d)
    assert len(c["computed"]) >= 3
    assert c["holds"], c
    assert c["speed_deviation"] < rz.CLAIM_SPEED
    ok = np.isfinite(d.predicted_peak_speed.values)
    weak = d.predicted_peak_order.values[ok][d.predicted_peak_mesh_energy.values[ok] < 0.01]
    assert weak.size and np.all(weak != np.round(weak))


def test_predicted_response_converged_in_its_basis_and_harmonics(case, ltca_short, ops, monkeypatch):
    """The mean system's response does not change when the Ritz basis doubles (modes up to 3 instead of 1.5 × the
    highest excitation frequency) and the harmonics go to order 6 instead of 4: the RMS curve within 1 %, its
    peaks within 0.1 % in speed (measured on this 50 r/min grid: 5e-5 and 1e-6; the doubled basis costs ~16 s CPU
    here, twice that on a 25 r/min grid, which measures the same)."""
    from helixdyn.dynamics import peak_prediction as pp
    speeds = np.arange(3000.0, 9500.0, 50.0)
    base = pp.mean_response(ops[HEAVY], speeds, case.pair.pinion.teeth)
    monkeypatch.setattr(pp, "MODE_MARGIN", 3.0)
    monkeypatch.setattr(pp, "HIGHEST_ORDER", 6.0)
    fine = pp.mean_response(ops[HEAVY], speeds, case.pair.pinion.teeth)
    assert fine["modes"] > base["modes"] and fine["orders"].size > base["orders"].size
    assert np.max(np.abs(fine["rms"] / base["rms"] - 1)) < 0.01
    a, b = rz.find_peaks(speeds, base["rms"])[0], rz.find_peaks(speeds, fine["rms"])[0]
    assert a.size == b.size >= 3 and np.max(np.abs(a / b - 1)) < 1e-3
