"""Outputs of a periodic response, checked on synthetic responses of the yuan2018 system model whose every
output is known in closed form (a static deflection plus prescribed harmonic motions)."""
from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from helixdyn.case import load_case
from helixdyn.dynamics.outputs import motion_nodes, response_outputs, static_mesh_force
from helixdyn.dynamics.spectrum import MINUS
from helixdyn.pipeline import system_model
from helixdyn.system import solve_static
from helixdyn.system.case_section import system_table

SPEED_RPM = 5000.0
TORQUE = 2500.0


@pytest.fixture(scope="module")
def model():
    case = load_case("yuan2018")
    raw = system_table(case)
    raw = dict(raw, mesh=dict(raw["mesh"], stiffness="given"))  # no LTCA needed for these tests
    return system_model(replace(case, raw=dict(case.raw, system=raw)))


def synthetic(model, shapes, samples_per_mesh=32, revolutions=1):
    """Response q(t) = q_static + Σ a_k cos(2π f_k t) φ_k with exact velocity and acceleration."""
    omega = SPEED_RPM * 2 * math.pi / 60
    n = 20 * samples_per_mesh * revolutions
    T = revolutions * 2 * math.pi / omega
    t = np.arange(n) * T / n
    st = solve_static(model, TORQUE)
    q = np.tile(st.displacement, (n, 1))
    v = np.zeros_like(q)
    a = np.zeros_like(q)
    for f, amp, phi in shapes:
        w = 2 * math.pi * f
        q += amp * np.cos(w * t)[:, None] * phi
        v += -amp * w * np.sin(w * t)[:, None] * phi
        a += -amp * w**2 * np.cos(w * t)[:, None] * phi
    V = model.mesh_vector()
    k = model.mesh.element.stiffness
    delta = q @ V
    W = k * (delta - 0.0) + model.mesh.element.damping * (v @ V)
    return SimpleNamespace(time=t, pinion_angle=omega * t, displacement=q, velocity=v, acceleration=a,
                           mesh_deflection=delta, mesh_stiffness=np.full(n, k), mesh_error=np.zeros(n),
                           mesh_force=W, periods=revolutions, speed=omega, solver="synthetic", settings={},
                           convergence={}, stability=None, elapsed=0.0), st


def unit(model, node, dof):
    u = np.zeros(model.n_dof)
    u[model.dof(node, dof)] = 1.0
    return u


def test_static_record_gives_static_loads_and_no_dynamics(model):
    r, st = synthetic(model, [])
    ds = response_outputs(r, model, TORQUE)
    p_static = TORQUE / (model.mesh.wheel_base_radius * math.cos(model.mesh.base_helix_angle))
    assert static_mesh_force(model, TORQUE) == pytest.approx(p_static, rel=1e-14)
    assert float(ds.dynamic_factor) == pytest.approx(1.0, rel=1e-9)       # static W = P whatever the supports
    assert float(ds.dte_mean) == pytest.approx(st.mesh_deflection, rel=1e-12)
    assert float(ds.dte_rms) < 1e-12 * abs(st.mesh_deflection) and float(ds.acceleration_rms.max()) == 0.0
    # the bearing force is the static reaction with the opposite sign (force on the housing)
    for name in ds.bearing.values:
        assert ds.bearing_force_mean.sel(bearing=name).values == pytest.approx(-st.bearing_forces[name][:3],
                                                                               rel=1e-12, abs=1e-9)
    # the four bearings carry the mesh force: their x, y, z sum is zero over both shafts (W n - W n)
    assert np.abs(ds.bearing_force_mean.sum("bearing").values).max() < 1e-6 * p_static
    # forms of the DTE as the LTCA gives them
    cb = math.cos(model.mesh.base_helix_angle)
    assert float(ds.dte_transverse[0]) == pytest.approx(float(ds.dte[0]) / cb, rel=1e-14)
    assert float(ds.dte_angle[0]) == pytest.approx(float(ds.dte[0]) / cb / model.mesh.pinion_base_radius, rel=1e-14)
    assert float(ds.dte_torsional[0]) == pytest.approx(st.transmission_error, rel=1e-12)


def test_bearing_motion_force_rms_and_spectrum(model):
    f_r = SPEED_RPM / 60
    a1, a2 = 2e-6, 0.5e-6
    # bearing1 moves in y at the mesh frequency, in x at the first lower sideband
    r, st = synthetic(model, [(20 * f_r, a1, unit(model, "bearing1", "y")),
                              (19 * f_r, a2, unit(model, "bearing1", "x"))])
    ds = response_outputs(r, model, TORQUE)
    assert [n for n, _ in motion_nodes(model)] == list(ds.node.values) == ["bearing1", "bearing2", "bearing3",
                                                                             "bearing4", "pinion", "wheel"]
    w = 2 * math.pi * 20 * f_r
    acc = ds.acceleration_rms.sel(node="bearing1")
    assert float(acc.sel(direction="y")) == pytest.approx(a1 * w**2 / math.sqrt(2), rel=1e-12)
    assert float(acc.sel(direction="x")) == pytest.approx(a2 * (2 * math.pi * 19 * f_r) ** 2 / math.sqrt(2), rel=1e-12)
    assert float(ds.acceleration_rms.sel(node="bearing2").max()) == 0.0
    # bearing force: K_b q + C_b q' (5e8 N/m radial, 1000 N s/m) at the bearing
    fy = ds.bearing_force.sel(bearing="bearing1", direction="y").values
    expected = 5e8 * r.displacement[:, model.dof("bearing1", "y")] + 1000 * r.velocity[:, model.dof("bearing1", "y")]
    assert fy == pytest.approx(expected, rel=1e-12)
    assert float(ds.bearing_force_rms.sel(bearing="bearing1", direction="y")) == pytest.approx(
        a1 * math.hypot(5e8, 1000 * w) / math.sqrt(2), rel=1e-12)
    # spectrum of the y acceleration: one line at f_m of amplitude a w^2, labelled
    spec = ds.acceleration_spectrum.sel(node="bearing1", direction="y")
    assert float(spec.sel(frequency=20 * f_r)) == pytest.approx(a1 * w**2, rel=1e-12)
    assert str(ds.line_label.sel(frequency=20 * f_r).values) == "f_m"
    assert str(ds.line_label.sel(frequency=19 * f_r).values) == f"f_m{MINUS}f_r1"
    assert list(ds.reference_acceleration_line_label.values[:1]) == ["f_m"]
    assert ds.attrs["reference_bearing"] == "bearing1"


def test_dte_spectrum_rms_peak_to_peak_and_units(model):
    f_r = SPEED_RPM / 60
    # a torsional counter-rotation of the gears gives a mesh deflection of known amplitude
    mesh = model.mesh
    cb = math.cos(mesh.base_helix_angle)
    phi = unit(model, "pinion", "θz") / (mesh.pinion_base_radius * cb) * mesh.rotation
    V = model.mesh_vector()
    scale = 1.0 / (V @ phi)  # unit mesh deflection
    r, st = synthetic(model, [(f_r, 3e-6, scale * phi), (21 * f_r, 1e-6, scale * phi)])
    ds = response_outputs(r, model, TORQUE)
    assert float(ds.dte_rms) == pytest.approx(math.sqrt((3e-6**2 + 1e-6**2) / 2), rel=1e-9)
    assert float(ds.dte_spectrum.sel(frequency=f_r)) == pytest.approx(3e-6, rel=1e-9)
    assert list(ds.dte_line_label.values[:2]) == ["f_r1 (= f_r2)", "f_m+f_r1"]
    assert float(ds.dte_line_amplitude[1]) == pytest.approx(1e-6, rel=1e-9)
    d = r.mesh_deflection
    assert float(ds.dte_peak_to_peak) == pytest.approx(d.max() - d.min(), rel=1e-14)
    # the mesh force of this motion, relative to P, is the dynamic factor
    assert float(ds.dynamic_factor) == pytest.approx(r.mesh_force.max() / float(ds.static_mesh_force), rel=1e-14)
    for name, var in ds.data_vars.items():
        assert "units" in var.attrs, name
        if name.startswith(("dte", "mesh_")) and var.attrs["units"] in ("m", "N", "N/m"):
            assert "direction" in var.attrs, name
    # a record that is not a whole number of excitation periods is refused (leakage)
    with pytest.raises(ValueError, match="whole number"):
        response_outputs(r, model, TORQUE, excitation_period=1.5 / f_r)
