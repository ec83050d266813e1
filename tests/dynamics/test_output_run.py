"""run_dynamics / operating_point: defaults from the case, the model at each torque, validation, Dataset layout."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import helixdyn
from helixdyn.dynamics.run import operating_point, run_dynamics
from helixdyn.errors import InputError
from helixdyn.system.elements import mesh_damping


@pytest.fixture(scope="module")
def short_run(case, ltca_short):
    return run_dynamics(case, ltca=ltca_short)  # speed and torque from [system.power]: 5000 r/min, 2500 N m


def test_defaults_from_the_case(short_run):
    ds = short_run
    assert ds.attrs["speed_rpm"] == 5000.0 and list(ds.torque.values) == [2500.0]
    assert ds.attrs["solver"] == "harmonic_balance" and ds.attrs["error_set"] == "short"
    assert ds.attrs["structural_damping"] == "rayleigh" and ds.attrs["structural_damping_ratio"] == 0.02
    assert list(ds.attrs["structural_damping_frequencies_Hz"]) == [200.0, 5000.0]
    # two mesh periods of 1.2 ms at 5000 r/min, 64 samples per mesh, lines every f_m / 2
    assert ds.attrs["excitation_mesh_periods"] == 2
    assert ds.attrs["excitation_period_s"] == pytest.approx(2 * 60 / 5000 / 20, rel=1e-12)
    assert ds.time.size == 128 and ds.frequency.values[1] == pytest.approx(5000 / 60 * 10, rel=1e-12)
    assert str(ds.line_label.sel(frequency=5000 / 60 * 20, method="nearest").values) == "f_m"
    assert str(ds.line_label.sel(frequency=5000 / 60 * 10, method="nearest").values) == "10f_r1 (= 10f_r2)"
    for name in ("series_harmonics", "solve_seconds", "stability_floquet_max_abs", "mean_mesh_stiffness",
                 "mesh_damping", "stable", "contact_loss"):
        assert name in ds and ds[name].dims == ("torque",)
    assert helixdyn.run_dynamics is run_dynamics


def test_operating_point_uses_this_ltca_for_the_mean_stiffness(case, ltca_short, monkeypatch):
    import helixdyn.contact.ltca as ltca_module
    import helixdyn.pipeline as pipeline_module

    def no_ltca(*a, **k):
        raise AssertionError("operating_point must not run a second LTCA")

    monkeypatch.setattr(pipeline_module, "run_ltca", no_ltca)  # the case-level entry
    monkeypatch.setattr(ltca_module, "solve_ltca", no_ltca)  # the LTCA itself
    op = operating_point(case, 300.0, ltca_short, speed_rpm=5000.0)
    model, system = op["model"], op["system"]
    kbar = float(ltca_short.mesh_stiffness.sel(torque=300.0).mean())
    assert model.mesh.element.stiffness == pytest.approx(kbar, rel=1e-12)
    assert model.description["torque"] == 300.0
    assert system.mean_stiffness == pytest.approx(kbar, rel=1e-9)
    # c_m = 2 ζ_m sqrt(k̄ m_e) at this torque's k̄
    m = model.mesh
    # each gear's whole blank (with the gear body: its rim and its hub station)
    ip = [sum(d.polar_inertia for d, _ in model.disks
              if d.node_dof in {6 * model.node(g).index} | ({model.bodies[g].hub_dof} if g in model.bodies else set()))
          for g in (m.pinion_node, m.wheel_node)]
    expected = mesh_damping(0.05, kbar, ip[0], ip[1], m.pinion_base_radius, m.wheel_base_radius, m.base_helix_angle)
    assert system.mesh_damping == pytest.approx(expected, rel=1e-9)
    # the load is the power flow of 300 N m
    assert np.max(np.abs(system.load)) == pytest.approx(300.0, rel=1e-12)
    assert op["choices"]["mesh_stiffness_source"].startswith("ltca")


@pytest.mark.parametrize("kwargs, field", [
    ({"speed_rpm": 0.0}, "speed_rpm"), ({"speed_rpm": float("nan")}, "speed_rpm"), ({"speed_rpm": -1.0}, "speed_rpm"),
    ({"torques": [0.0]}, "torque"), ({"torques": [300.0, 300.0]}, "torque"), ({"torques": [3000.0]}, "torque"),
    ({"solver": "rk4"}, "solver"), ({"errors": "long"}, "errors"), ({"harmonics": 0}, "harmonics"),
    ({"samples_per_mesh": 4}, "samples_per_mesh"),
])
def test_bad_arguments_name_the_field(case, ltca_short, kwargs, field):
    args = {"speed_rpm": 5000.0, "torques": [300.0], "ltca": ltca_short} | kwargs
    with pytest.raises(InputError) as err:
        run_dynamics(case, **args)
    assert err.value.field == field


def test_one_time_axis_for_all_torques_and_units(case, ltca_short):
    ds = run_dynamics(case, 3000.0, [300.0, 1500.0, 2500.0], ltca=ltca_short, stability=False)
    assert ds.dte.dims == ("torque", "time") and ds.acceleration.dims == ("torque", "time", "node", "direction")
    assert ds.bearing_force.dims == ("torque", "time", "bearing", "direction")
    p_static = ds.static_mesh_force.values
    cb = math.cos(case.pair.base_helix_angle)
    expected = np.array([300, 1500, 2500]) / (case.pair.base_radius(case.pair.wheel) * cb)
    assert p_static == pytest.approx(expected, rel=1e-12)
    # the mean mesh force is the static one at every torque (the mean of W = P: equilibrium of the mean)
    assert ds.mesh_force.mean("time").values == pytest.approx(p_static, rel=1e-6)
    for name, var in ds.data_vars.items():
        assert "units" in var.attrs, name


def test_rolling_bearings_mean_force_is_the_hertzian_static_load(case, tmp_path):
    """Angular-contact ball bearings (Lim & Singh) instead of the linear ones: linearised at the static load;
    the mean bearing force is the nonlinear static one (a tangent stiffness times the mean displacement would be
    1.5x it), and the four bearings together balance the internal mesh force."""
    text = (Path(helixdyn.__file__).parent / "cases" / "yuan2018.toml").read_text()
    linear = "radial_stiffness_N_per_m = 5e8\naxial_stiffness_N_per_m = 2e8\nradial_damping_Ns_per_m = 1000"
    ball = ('type = "ball"\nelements = 12\npitch_diameter_mm = 85\nball_diameter_mm = 15\n'
            'contact_stiffness_SI = 8e9\ncontact_angle_deg = 25\nradial_damping_Ns_per_m = 1000')
    assert text.count(linear) == 4
    path = tmp_path / "ball.toml"
    path.write_text(text.replace(linear, ball))
    ball_case = helixdyn.load_case(str(path))
    ltca = helixdyn.run_ltca(ball_case, torques=[2500.0], errors="short", positions_per_mesh=16, points_per_line=20)
    ds = run_dynamics(ball_case, 5000.0, [2500.0], ltca=ltca, stability=False).sel(torque=2500.0)
    op = operating_point(ball_case, 2500.0, ltca, speed_rpm=5000.0)
    p_static = float(ds.static_mesh_force)
    for name in ds.bearing.values:
        assert ds.bearing_force_mean.sel(bearing=name).values == pytest.approx(
            -op["static"].bearing_forces[str(name)][:3], rel=1e-9, abs=1e-9 * p_static)
    assert np.abs(ds.bearing_force_mean.sum("bearing").values).max() < 1e-6 * p_static
    assert float(ds.bearing_force_rms.max()) > 1e-3 * p_static  # and they vibrate
