"""The sweep's numerical error estimate (`dynamics.sweep_errors`) is the single-point one (`dynamics.accuracy`,
`run.run_dynamics`): the same coarse solutions, the same parts (the harmonics' energies of the RMS figures, W at
the LTCA positions for the extremes)."""
import numpy as np
import pytest

from helixdyn.dynamics.run import run_dynamics
from helixdyn.dynamics.sweep import run_sweep

SPEEDS, TORQUE = (3400.0, 5000.0), 300.0


@pytest.mark.filterwarnings("ignore:.*the teeth would separate:RuntimeWarning")  # 3400 r/min: the linear mesh
def test_sweep_and_run_dynamics_estimate_alike(case):
    sw = run_sweep(case, list(SPEEDS), [TORQUE], errors="short").sel(torque=TORQUE)
    for speed in SPEEDS:
        d = run_dynamics(case, speed_rpm=speed, torques=[TORQUE], errors="short", stability=False).sel(torque=TORQUE)
        point = sw.sel(speed=speed)
        for sweep_name, name in (("rms_dte", "dte_rms"), ("dynamic_factor", "dynamic_factor"),
                                 ("min_mesh_force", "min_mesh_force"), ("mesh_force_rms", "mesh_force_rms")):
            assert float(point[f"{sweep_name}_error"]) == pytest.approx(float(d[f"{name}_error"]), rel=0.02), name
        bearings = [str(b) for b in point.bearing_node.values]
        np.testing.assert_allclose(point.bearing_acceleration_rms_error.values,
                                   d.acceleration_rms_error.sel(node=bearings).values, rtol=0.02)
        # the parts' estimate is at least the figure's own Richardson estimate from the coarse maps
        own = 1.25 / 3 * (abs(point.rms_dte - point.rms_dte_coarse.sel(coarse="a"))
                          + abs(point.rms_dte_coarse.sel(coarse="a") - point.rms_dte_coarse.sel(coarse="b")))
        assert float(point.rms_dte_error) >= float(own) * (1 - 1e-12)
