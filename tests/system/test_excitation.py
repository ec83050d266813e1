"""LTCA mesh tables → the mesh element: periodic interpolation, torque interpolation, static with k_m, e_m."""
import numpy as np
import pytest
import xarray as xr
from system_models import two_shaft_model

from helixdyn.errors import InputError
from helixdyn.system import solve_static
from helixdyn.system.excitation import MeshExcitation


def ltca_like():
    theta = np.linspace(0, 2 * np.pi / 20, 16, endpoint=False)
    torque = np.array([100.0, 500.0])
    k = np.array([8e8, 9e8])[:, None] * (1 + 0.1 * np.cos(20 * theta))[None, :]
    e = np.array([4e-6, 2e-6])[:, None] * np.sin(20 * theta)[None, :]
    return xr.Dataset({"mesh_stiffness": (("torque", "pinion_angle"), k, {"units": "N/m"}),
                       "lcme": (("torque", "pinion_angle"), e, {"units": "m"})},
                      coords={"torque": torque, "pinion_angle": theta})


def test_periodic_and_torque_interpolation():
    ds = ltca_like()
    ex = MeshExcitation.from_ltca(ds, 300.0)
    assert ex.period == pytest.approx(2 * np.pi / 20)
    k0, e0 = ex.at(ds.pinion_angle.values[3])
    assert k0 == pytest.approx(0.5 * (ds.mesh_stiffness[0, 3] + ds.mesh_stiffness[1, 3]))
    k1, e1 = ex.at(ds.pinion_angle.values[3] + 7 * ex.period)
    assert (k1, e1) == pytest.approx((k0, e0))
    with pytest.raises(InputError):
        MeshExcitation.from_ltca(ds, 50.0)


def test_static_at_a_pinion_angle_uses_km_and_em():
    ex = MeshExcitation.from_ltca(ltca_like(), 500.0)
    k, e = ex.at(0.05)
    res = solve_static(two_shaft_model(), 500.0, mesh_stiffness=k, mesh_error=e)
    assert res.mesh_stiffness == k
    assert res.mesh_deflection == pytest.approx(res.mesh_force / k + e, rel=1e-9)
