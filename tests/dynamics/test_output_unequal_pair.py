"""The dynamics of a pair with z1 ≠ z2 and unequal shafts (the ``example`` case: z 23/57, Ø45/Ø60 bores), where
a pinion/wheel swap shows: the static mesh force uses the wheel's base radius, the mesh and shaft frequencies the
pinion's and the wheel's tooth numbers, and the mean of the dynamic mesh force over a period is the static force
(the mean of the equation of motion along the mesh: the torque carried on average is the applied one).
"""
import math

import numpy as np
import pytest

from helixdyn.case import load_case
from helixdyn.dynamics.run import run_dynamics

SPEED, TORQUE = 3000.0, 300.0


@pytest.fixture(scope="module")
def response():
    case = load_case("example")
    return run_dynamics(case, speed_rpm=SPEED, torques=[TORQUE], stability=False, error_estimate=False,
                        harmonics=24, ltca_settings={"positions_per_mesh": 8, "points_per_line": 12})


def test_frequencies_follow_each_gears_teeth(response):
    a = response.attrs
    assert (a["pinion_teeth"], a["wheel_teeth"]) == (23, 57)
    assert a["mesh_frequency_Hz"] == pytest.approx(23 * SPEED / 60, rel=1e-12)
    assert a["shaft_frequency_pinion_Hz"] == pytest.approx(SPEED / 60, rel=1e-12)
    assert a["shaft_frequency_wheel_Hz"] == pytest.approx(SPEED / 60 * 23 / 57, rel=1e-12)


def test_static_force_on_the_wheel_and_the_mean_dynamic_force(response):
    d = response.sel(torque=TORQUE)
    alpha_t = math.atan(math.tan(math.radians(20.0)) / math.cos(math.radians(15.0)))
    r_b2 = 57 * 4e-3 * math.cos(alpha_t) / (2 * math.cos(math.radians(15.0)))
    beta_b = math.atan(math.tan(math.radians(15.0)) * math.cos(alpha_t))
    p_static = TORQUE / (r_b2 * math.cos(beta_b))
    assert float(d.static_mesh_force) == pytest.approx(p_static, rel=1e-12)
    assert float(np.mean(d.mesh_force.values)) == pytest.approx(p_static, rel=1e-6)
    assert float(d.dynamic_factor) == pytest.approx(float(d.max_mesh_force) / p_static, rel=1e-12)
