"""Nonlinear mesh: the force table reproduces the LTCA; linear limits; separation and jump at light load."""
import numpy as np
import pytest

from helixdyn.dynamics import nonlinear as nl
from helixdyn.dynamics.mesh_force import MeshForceTable
from helixdyn.dynamics.run import operating_point
from helixdyn.dynamics.sweep_point import build_context, solve_speeds

N = 2 * nl.STEPS_PER_MESH  # steps per two-mesh cycle


@pytest.fixture(scope="module")
def table(ltca_table):
    return MeshForceTable.from_ltca(ltca_table, N)


@pytest.fixture(scope="module")
def reduced(case, ltca_table):
    out = {}
    for t in (100.0, 2500.0):
        op = operating_point(case, t, ltca_table, speed_rpm=3000.0)
        out[t] = (op, nl.reduce_system(op, N))
    return out


def test_force_table_reproduces_the_ltca(table, ltca_table):
    """At the LTCA positions W_e(θ, ξ(θ, P_j)) = P_j; W_e = 0 below first contact; non-decreasing in δ."""
    every = N // ltca_table.pinion_angle.size
    idx = np.arange(0, N, every)
    P = ltca_table.mesh_force.values
    for j in range(P.size):
        w, _ = table.evaluate(idx, ltca_table.lste.values[j])
        np.testing.assert_allclose(w, P[j], rtol=2e-3)
    w0, s0 = table.evaluate(idx, ltca_table.nlte.values - 1e-7)
    assert np.all(w0 == 0) and np.all(s0 == 0)
    assert np.all(np.diff(table.force, axis=1) >= 0)


def test_tangent_stiffness_exceeds_the_paper_mesh_stiffness(table, ltca_table):
    """dP/dδ of the LTCA relation vs the paper's Eq. 2 k_m: with the Palmgren law the tangent is stiffer."""
    kt, _ = table.tangent(2500.0)
    every = N // ltca_table.pinion_angle.size
    km = ltca_table.mesh_stiffness.sel(torque=2500.0).values
    ratio = kt[::every].mean() / km.mean()
    assert 1.0 < ratio < 1.1


def test_reduced_linear_integration_matches_harmonic_balance(reduced):
    """Reduced structure + Newmark with the paper's linear mesh vs the full-model harmonic balance."""
    op, red = reduced[2500.0]
    speeds = np.array([3000.0, 6000.0])
    lin = nl.sweep_direction(red, None, speeds, linear=True, tolerance=1e-6)
    hb, _, _ = solve_speeds(build_context(op, mesh_periods=2), speeds)
    np.testing.assert_allclose(lin["rms_dte"], hb["rms_dte"], rtol=0.01)
    assert np.all(lin["converged"] == 1)


def test_nonlinear_equals_its_linearisation_while_in_contact(reduced, table):
    """At 2500 N m the teeth never separate: the nonlinear mesh and its own linearisation at the static load
    agree (RMS DTE within 1 %) over the speed range, including the main resonance."""
    _, red = reduced[2500.0]
    speeds = np.array([2000.0, 6000.0, 8300.0])
    nonlin = nl.sweep_direction(red, table, speeds, tolerance=1e-5)
    tangent = nl.sweep_direction(red, table, speeds, linear="tangent", tolerance=1e-5)
    assert np.all(nonlin["separation_fraction"] == 0) and np.all(nonlin["min_mesh_force"] > 0)
    np.testing.assert_allclose(nonlin["rms_dte"], tangent["rms_dte"], rtol=0.01)


def test_quasi_static_nonlinear_equals_linear(reduced, table):
    """Far below resonance both mesh models give the LSTE: RMS DTE within 1 %."""
    op, red = reduced[2500.0]
    nonlin = nl.sweep_direction(red, table, [300.0], tolerance=1e-6)
    hb, _, _ = solve_speeds(build_context(op, mesh_periods=2), [300.0])
    assert nonlin["rms_dte"][0] == pytest.approx(hb["rms_dte"][0], rel=0.01)


@pytest.mark.slow
def test_light_load_separation_and_jump(reduced, table):
    """100 N m through its main resonance: the teeth separate and the up- and down-sweeps differ over a band of
    speeds (coexisting branches, softening). The window follows the model: from 12 % below to 5 % above the
    linear model's RMS-DTE peak s_p (3300 r/min today), so that the down-sweep starts above the resonance, where
    only one periodic state exists, and the up-sweep below the softened band."""
    op, red = reduced[100.0]
    coarse = np.arange(2500.0, 4001.0, 25.0)
    lin, _, _ = solve_speeds(build_context(op, mesh_periods=2), coarse)
    peak = float(coarse[np.argmax(lin["rms_dte"])])
    speeds = np.arange(25.0 * round(0.88 * peak / 25.0), 1.05 * peak + 1.0, 25.0)
    up = nl.sweep_direction(red, table, speeds)
    down = nl.sweep_direction(red, table, speeds[::-1])
    d_rms = down["rms_dte"][::-1]
    assert up["separation_fraction"].max() > 0.1
    jump = np.abs(up["rms_dte"] - d_rms) / np.maximum(up["rms_dte"], d_rms)
    assert jump.max() > 0.2
    # softening: the down-sweep stays on the large-amplitude branch below the speed where the up-sweep jumps
    k = int(np.argmax(jump))
    assert d_rms[k] > up["rms_dte"][k]


def test_light_load_near_resonance_separates(reduced, table, case, ltca_table):
    """Fast subset: 100 N m at 3200 r/min, where the linear model's mesh force goes negative, the nonlinear
    teeth are apart for a sizeable part of the period (and the force never pulls while apart)."""
    op, red = reduced[100.0]
    res = nl.sweep_direction(red, table, [3200.0], max_periods=40)
    lin, _, _ = solve_speeds(build_context(op, mesh_periods=2), [3200.0])
    assert lin["contact_loss_fraction"][0] > 0
    assert res["separation_fraction"][0] > 0.1
    assert res["max_mesh_force"][0] > 1.5 * red.static_force  # the impacts after separation


def test_run_sweep_nonlinear_dataset(case, ltca_table):
    """The nonlinear path of run_sweep: dims, units, both directions, histories, resonances."""
    from helixdyn.dynamics.sweep import run_sweep
    speeds = np.array([2000.0, 2100.0])
    ds = run_sweep(case, speeds, [2500.0], mesh="nonlinear", ltca=ltca_table, history_speeds_rpm=[2100.0],
                   nonlinear={"tolerance": 1e-3})
    assert ds.rms_dte.dims == ("sweep", "torque", "speed") and list(ds.sweep.values) == ["up", "down"]
    for name, var in ds.data_vars.items():
        assert "units" in var.attrs, name
    np.testing.assert_allclose(ds.rms_dte.sel(sweep="up"), ds.rms_dte.sel(sweep="down"), rtol=5e-3)
    h = ds.dte_history.sel(sweep="up", torque=2500.0, history_speed=2100.0).values
    assert h.shape == (N,) and np.all(np.isfinite(h))
    assert "resonance_speed" in ds and np.all(ds.separation_fraction == 0)
