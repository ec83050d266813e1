"""The sweep engine reproduces the single-point harmonic balance and the quasi-static LTCA; bad input."""
import warnings

import numpy as np
import pytest

from helixdyn.dynamics.harmonic_balance import solve_harmonic_balance
from helixdyn.dynamics.outputs import response_outputs
from helixdyn.dynamics.sweep import run_sweep, speed_grid
from helixdyn.dynamics.sweep_point import build_context, solve_speed
from helixdyn.errors import InputError

LIGHT, HEAVY = 300.0, 2500.0


@pytest.mark.parametrize("torque", [LIGHT, HEAVY])
def test_point_equals_single_point_harmonic_balance(ops, torque):
    """Per-speed path (matrices once, receptances per speed) == solve_harmonic_balance + response_outputs."""
    op = ops[torque]
    # 32 samples per mesh = the single-point record (64 per two-mesh cycle), so max W is sampled alike
    ctx = build_context(op, samples_per_mesh=32, mesh_periods=2)
    for rpm in (1500.0, 5000.0, 8300.0):
        system = op["system"].with_speed(rpm)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            resp = solve_harmonic_balance(system, stability=False)
        ref = response_outputs(resp, op["model"], torque, excitation_period=system.period_time)
        mine = solve_speed(ctx, rpm)
        assert mine["rms_dte"] == pytest.approx(float(ref.dte_rms), rel=1e-9)
        assert mine["peak_to_peak_dte"] == pytest.approx(float(ref.dte_peak_to_peak), rel=1e-9)
        assert mine["dynamic_factor"] == pytest.approx(float(ref.dynamic_factor), rel=1e-9)
        assert mine["min_mesh_force"] == pytest.approx(float(ref.min_mesh_force), rel=1e-7, abs=1e-6)
        bearing_nodes = [i for i, r in enumerate(ref.node_role.values) if str(r).startswith("bearing")]
        acc = ref.acceleration_rms.values[bearing_nodes]
        np.testing.assert_allclose(mine["bearing_acceleration_rms"], acc, rtol=1e-8, atol=1e-12 * acc.max())


def test_quasi_static_limit_is_the_lste(ops, ltca_short):
    """At 1 r/min the DTE is the LTCA's LSTE and the mesh force the static P: RMS DTE = RMS LSTE, K_v = 1."""
    op = ops[HEAVY]
    ctx = build_context(op, mesh_periods=2)
    r = solve_speed(ctx, 1.0)
    lste = ltca_short.lste.sel(torque=HEAVY).values
    assert r["rms_dte"] == pytest.approx(float(np.std(lste)), rel=2e-3)
    assert r["dynamic_factor"] == pytest.approx(1.0, abs=2e-3)
    assert r["contact_loss_fraction"] == 0.0


@pytest.mark.parametrize("args, text", [
    ((5000, 4000, 25), "reversed"), ((0, 1000, 25), "> 0"), ((-100, 1000, 25), "> 0"),
    ((1000, 2000, 0), "step"), ((1000, 2000, -5), "step"), ((1000, float("nan"), 25), "finite")])
def test_speed_grid_rejects(args, text):
    with pytest.raises(InputError, match=text) as err:
        speed_grid(*args)
    assert err.value.field == "speed_rpm"


def test_speed_grid_includes_stop():
    s = speed_grid(1000, 10000, 25)
    assert s.size == 361 and s[0] == 1000 and s[-1] == 10000


@pytest.mark.parametrize("kw, field", [
    ({"speeds_rpm": []}, "speed_rpm"), ({"speeds_rpm": [3000, 2000]}, "speed_rpm"),
    ({"speeds_rpm": [0.0, 100.0]}, "speed_rpm"), ({"speeds_rpm": [-10.0]}, "speed_rpm"),
    ({"torques": [-5]}, "torque"), ({"mesh": "cubic"}, "mesh"), ({"workers": 0}, "workers"),
    ({"history_speeds_rpm": [1234.5]}, "history_speeds_rpm")])
def test_run_sweep_rejects_bad_input_before_any_work(case, kw, field):
    args = {"speeds_rpm": [2000.0, 3000.0], "torques": [300.0]}
    args.update(kw)
    with pytest.raises(InputError) as err:
        run_sweep(case, **args)
    assert err.value.field == field


def test_dataset_units_histories_and_resonances(case, ltca_short):
    speeds = np.arange(2000.0, 2201.0, 50.0)
    ds = run_sweep(case, speeds, [LIGHT, HEAVY], ltca=ltca_short, history_speeds_rpm=[2100.0])
    for name, var in ds.data_vars.items():
        assert "units" in var.attrs, name
    for name in ("rms_dte", "peak_to_peak_dte", "max_mesh_force", "min_mesh_force", "dte_history"):
        assert "normal" in ds[name].attrs["direction"]
    assert ds.rms_dte.dims == ("torque", "speed") and ds.rms_dte.shape == (2, speeds.size)
    assert ds.bearing_acceleration_rms.shape == (2, speeds.size, 4, 3)
    # the history of the one requested speed has the RMS of the sweep point
    h = ds.dte_history.sel(history_speed=2100.0)
    assert list(ds.history_speed.values) == [2100.0]
    np.testing.assert_allclose(h.std("sample").values, ds.rms_dte.sel(speed=2100.0).values, rtol=1e-9)
    assert np.all(ds.rms_dte > 0) and np.all(ds.dynamic_factor > 1)
    # every predicted resonance lies in the swept range and belongs to a branch above the threshold
    rs = ds.resonance_speed.values
    ok = np.isfinite(rs)
    assert np.all((rs[ok] >= speeds[0]) & (rs[ok] <= speeds[-1]))
    assert np.all(ds.crossing_mesh_energy.values[ok] >= ds.attrs["mesh_energy_threshold"])
