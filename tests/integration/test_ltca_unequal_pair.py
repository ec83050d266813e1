"""The LTCA of a pair with z1 ≠ z2 (23/57, the ``example`` case), where a pinion/wheel swap changes the numbers.

Equilibrium of the wheel: the contact loads, each along the flank normal (inclined by β_b to the transverse
plane) at the wheel's base radius, carry the output torque T2: Σ Q r_b2 cos β_b = T2 at every position, with
r_b2 = z2 m_n cos α_t / (2 cos β) and tan β_b = tan β cos α_t written out here from the gear data.
"""
import math

import numpy as np
import pytest

from helixdyn.case import load_case
from helixdyn.pipeline import run_ltca

TORQUES = (150.0, 600.0)


@pytest.fixture(scope="module")
def ltca():
    case = load_case("example")
    model = case.ltca.model.replace(positions_per_mesh=8, points_per_line=12)
    return case.pair, run_ltca(case.pair, case.errors("grade6"), TORQUES, model)


def test_contact_loads_carry_the_output_torque_on_the_wheel(ltca):
    pair, ds = ltca
    assert (pair.pinion.teeth, pair.wheel.teeth) == (23, 57)
    alpha_t = math.atan(math.tan(math.radians(20.0)) / math.cos(math.radians(15.0)))
    r_b2 = 57 * 4e-3 * math.cos(alpha_t) / (2 * math.cos(math.radians(15.0)))
    beta_b = math.atan(math.tan(math.radians(15.0)) * math.cos(alpha_t))
    for t in TORQUES:
        total = ds.point_load.sel(torque=t).sum(dim=("line", "face")).values
        np.testing.assert_allclose(total * r_b2 * math.cos(beta_b), t, rtol=1e-8)
