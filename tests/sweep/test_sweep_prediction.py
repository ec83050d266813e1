"""The predicted peaks' mean system taken from the sweep's own receptances (`peak_prediction.mean_response` with
``receptances``): the same numbers as a dense solve of the mean system to round-off, the Ritz basis's within its
truncation, shared = full."""
import numpy as np
import scipy.sparse.linalg as spla

from helixdyn.dynamics.peak_prediction import mean_response
from helixdyn.dynamics.sweep import run_sweep
from helixdyn.dynamics.sweep_point import build_context, solve_speeds

HEAVY = 2500.0
SPEEDS = np.array([2000.0, 3380.0, 6600.0, 9000.0])


def _dense_mean_receptances(op, speeds, H, order):
    """Vᵀ D_n⁻¹ V of the mean system K̄ − w²M + i w (C + Ω G + c_m V Vᵀ), one sparse LU each (the reference)."""
    s = op["system"]
    C0 = s.C_total - s.speed * s.G if s.G is not None else s.C_total
    out = np.empty((speeds.size, H), complex)
    for a, n in enumerate(speeds):
        omega = n * 2 * np.pi / 60
        for h in range(1, H + 1):
            w = h * order * omega
            D = (s.K_mean - w * w * s.M + 1j * w * (C0 + (omega * s.G if s.G is not None else 0))).tocsc()
            out[a, h - 1] = s.V @ spla.spsolve(D, s.V.astype(complex))
    return out


def test_prediction_from_the_sweeps_receptances(case, ops):
    op = ops[HEAVY]
    z1 = case.pair.pinion.teeth
    ctx = build_context(op, state_space=False)
    rec = solve_speeds(ctx, SPEEDS)[0]["mesh_receptance"]
    assert rec.shape == (SPEEDS.size, ctx.harmonics)
    ref = _dense_mean_receptances(op, SPEEDS, ctx.harmonics, ctx.order)
    assert np.max(np.abs(rec - ref) / np.abs(ref)) <= 1e-10
    exact = mean_response(op, SPEEDS, z1, ref)
    got = mean_response(op, SPEEDS, z1, rec)
    ritz = mean_response(op, SPEEDS, z1)
    assert got["modes"] == 0 and ritz["modes"] > 0
    np.testing.assert_array_equal(got["orders"], ritz["orders"])
    assert np.max(np.abs(got["amplitude"] - exact["amplitude"]) / exact["amplitude"].max()) <= 1e-10
    # the Ritz basis (modes to 1.5x the top excitation frequency + the static shape): its truncation only
    assert np.max(np.abs(ritz["rms"] - got["rms"]) / got["rms"].max()) <= 1e-3
    # too few harmonics for order 4: the Ritz basis is solved
    assert mean_response(op, SPEEDS, z1, rec[:, :1])["modes"] > 0


def test_predicted_peaks_shared_equal_full(case, ltca_short):
    speeds = np.linspace(3000.0, 3800.0, 9)
    kw = dict(torques=[HEAVY], ltca=ltca_short, error_estimate=False)
    a = run_sweep(case, speeds, receptances="shared", **kw)
    b = run_sweep(case, speeds, receptances="full", **kw)
    assert np.max(np.abs(a.predicted_rms_dte - b.predicted_rms_dte) / b.predicted_rms_dte.max()) <= 1e-10
