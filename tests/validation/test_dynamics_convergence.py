"""The dynamic headline figures converge under refinement of the LTCA positions (issue #17: with damping on ė_m the
dynamic factor grew without bound, 1.15 → 2.56 from 16 to 256 positions per mesh).

yuan2018 at 5000 r/min, 300 and 2500 N m, short- and long-term errors: the dynamic factor, the least and the RMS
mesh force change by less than 1 % from 64 to 256 positions per mesh, and so at one light-load
sweep speed (300 N m, 8425 r/min, the sweep's engine); at 1 r/min the dynamic factor is 1. The long-term set's
256-position table (5120 positions per revolution) keeps the response's harmonics of the 64-position run
(1278 of one revolution, mesh harmonic 64 = 107 kHz at 5000 r/min; its last harmonic is 3e-8 of the largest): the
automatic choice would keep up to 4 × 2559, a dense harmonic-balance system of 20000 unknowns.

Points per line: 80 for the short-term set, 40 (the case's) for the long-term one. With the gear body the short
set's RMS mesh force at 2500 N m is a fluctuation of 4 % of P that carries the contact grid's own ripple (the points
enter the zone one at a time, a second discretisation, halved by doubling the points): at 40 points it changes by
1.08 % from 64 to 256 positions (1033.7 -> 1044.9 N, 0.05 % of P), at 80 points by 0.52 % (1029.3 -> 1034.7 N).
"""
import warnings

import numpy as np
import pytest

from helixdyn.dynamics.run import run_dynamics
from helixdyn.dynamics.sweep import run_sweep
from helixdyn.pipeline import run_ltca

pytestmark = pytest.mark.slow

TORQUES = [300.0, 2500.0]


def figures(ds, torque):
    d = ds.sel(torque=torque)
    return {"dynamic factor": float(d.dynamic_factor), "least W": float(d.min_mesh_force),
            "RMS W": float(d.mesh_force_rms)}


@pytest.fixture(scope="module")
def runs(case):
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for errors, fine_h, points in (("short", None, 80), ("long", 1278, 40)):
            for n, h in ((64, None), (256, fine_h)):
                out[errors, n] = run_dynamics(case, speed_rpm=5000.0, torques=TORQUES, errors=errors, harmonics=h,
                                              ltca_settings={"positions_per_mesh": n, "points_per_line": points},
                                              stability=False, error_estimate=False)
    return out


@pytest.mark.parametrize("errors", ["short", "long"])
@pytest.mark.parametrize("torque", TORQUES)
def test_headline_figures_change_less_than_1_percent_from_64_to_256_positions(runs, errors, torque):
    coarse, fine = figures(runs[errors, 64], torque), figures(runs[errors, 256], torque)
    print(errors, torque, {k: (round(coarse[k], 5), round(fine[k], 5)) for k in coarse})
    for name in coarse:
        assert coarse[name] == pytest.approx(fine[name], rel=0.01), name
    if errors == "long":  # the harmonics held are converged: the last one is negligible
        assert float(runs[errors, 256].convergence_last_harmonic_ratio.sel(torque=torque)) < 1e-6


def test_light_load_sweep_speed_converges(case):
    """The sweep's engine at 300 N m, 8425 r/min (issue: 1.57 → 2.11 → 2.80 with damping on ė_m)."""
    out = {}
    for n in (64, 256):
        lt = run_ltca(case, torques=[300.0], errors="short", positions_per_mesh=n)
        out[n] = run_sweep(case, [8425.0], [300.0], ltca=lt, resonances=False, error_estimate=False).isel(speed=0)
    for name in ("dynamic_factor", "min_mesh_force", "mesh_force_rms"):
        a, b = (float(out[n][name].sel(torque=300.0)) for n in (64, 256))
        assert a == pytest.approx(b, rel=0.01), name


@pytest.mark.parametrize("positions", [64, 256])
def test_quasi_static_dynamic_factor_is_one(case, positions):
    ds = run_dynamics(case, speed_rpm=1.0, torques=TORQUES, errors="short", stability=False, error_estimate=False,
                      ltca_settings={"positions_per_mesh": positions})
    np.testing.assert_allclose(ds.dynamic_factor.values, 1.0, atol=2e-3)
