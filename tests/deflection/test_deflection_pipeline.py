"""The coupled LTCA through the pipeline: the system model's mesh acts where the coupled load does, the dynamics'
excitation is the coupled LTCA's, the result cache keys the coupling, and the switch gives the paper's model."""
from pathlib import Path

import numpy as np
import pytest
from deflection_cases import OVERHUNG, coupled_case

import helixdyn
from helixdyn import pipeline
from helixdyn.deflection.coupled_ltca import system_misalignment, system_model
from helixdyn.deflection.mesh_motion import SystemResponse
from helixdyn.pipeline import run_ltca
from helixdyn.system.excitation import MeshExcitation
from helixdyn.system.mesh_frame import MeshFrame, place_mesh_load

SMALL = dict(OVERHUNG, positions=16, points=20, torques=[300.0], torque=300)


@pytest.fixture(scope="module")
def case():
    return coupled_case(**SMALL)


@pytest.fixture(scope="module")
def coupled(case):
    return run_ltca(case)


def test_system_model_acts_at_the_coupled_resultant(case, coupled):
    model, k = pipeline.system_model(case, study=True)
    assert "iterations with the system's deflection" in k.detail
    assert k.excitation.load_point == pytest.approx((float(coupled.load_roll[0]), float(coupled.load_face[0])))
    assert model.mesh.element.stiffness == pytest.approx(float(coupled.mesh_stiffness.mean()), rel=1e-12)
    expected = place_mesh_load(system_model(case, case.pair), *k.excitation.load_point)
    np.testing.assert_allclose(model.mesh.element.V, expected.mesh.element.V, rtol=1e-12)
    frame = MeshFrame.of(model)
    assert not np.allclose(model.mesh.element.V, place_mesh_load(model, frame.pitch_roll,
                                                                 frame.face_width / 2).mesh.element.V)
    # the static solution of that model has the coupled state's relative rotation at the mesh
    static = helixdyn.solve_static(model, 300.0)
    el = model.mesh.element
    rotation = static.displacement[el.pinion_dof + 3:el.pinion_dof + 6] - static.displacement[el.wheel_dof + 3:
                                                                                               el.wheel_dof + 6]
    np.testing.assert_allclose(rotation[:2], coupled.relative_tilt.values[0], rtol=1e-9)


def test_dynamics_operating_point_takes_the_coupled_excitation(case, coupled):
    op = pipeline.operating_point(case, 300.0)
    np.testing.assert_allclose(op.excitation.stiffness, coupled.mesh_stiffness.values[0], rtol=1e-12)
    np.testing.assert_allclose(op.excitation.error, coupled.lcme.values[0], rtol=1e-12, atol=1e-18)
    assert op.excitation.load_point is not None
    # an LTCA Dataset passed in carries the resultant too (MeshExcitation.from_ltca)
    ex = MeshExcitation.from_ltca(coupled, 300.0)
    assert ex.load_point == op.excitation.load_point
    assert MeshExcitation.from_ltca(run_ltca(case, system_deflection=False), 300.0).load_point is None


def test_cache_keeps_coupled_and_uncoupled_apart_and_the_resultant(case, tmp_path):
    ex1, d1 = pipeline.ltca_excitation(case, 300.0, cache=tmp_path)
    ex2, d2 = pipeline.ltca_excitation(case, 300.0, cache=tmp_path)
    assert "computed" in d1 and "reused" in d2 and ex2.load_point == pytest.approx(ex1.load_point, rel=0, abs=0)
    off = case.with_settings(system_deflection=False)
    ex3, d3 = pipeline.ltca_excitation(off, 300.0, cache=tmp_path)
    assert "computed" in d3 and ex3.load_point is None
    assert len(list(tmp_path.glob("ltca-*.nc"))) == 2
    assert not np.allclose(ex1.stiffness, ex3.stiffness)


def test_switch_off_is_the_papers_model():
    paper = helixdyn.load_case("yuan2018")
    assert not paper.ltca.system_deflection  # the built-in case reproduces the paper
    ds = run_ltca(paper, torques=[1500], positions_per_mesh=8, points_per_line=16)
    pair, es, _, model = paper.ltca_inputs(torques=[1500], positions_per_mesh=8, points_per_line=16)
    plain = run_ltca(pair, es, [1500], model)
    for v in ("mesh_stiffness", "lste", "lcme", "point_load"):
        np.testing.assert_array_equal(ds[v].values, plain[v].values)
    assert ds.attrs["system_deflection"] == "off" and "system_misalignment" not in ds
    # the example case has a [system] table and couples by default
    assert helixdyn.load_case("example").ltca.system_deflection


def test_system_misalignment_for_a_design(case, coupled):
    """`system_misalignment` gives the converged misalignment as an error set's `Misalignment`, whose separation
    across the face is the system's."""
    out = system_misalignment(case, 300.0, errors="none")
    assert out["face"] == pytest.approx(float(coupled.system_misalignment[0]), rel=1e-12)
    assert out["misalignment"].across_face(case.pair) == pytest.approx(out["face"], rel=2e-3)
    assert out["iterations"] == int(coupled.coupling_iterations[0])


def test_static_solution_at_every_step_is_the_superposition(case):
    """Without superposition (`SystemResponse(linear=False)`, the path of rolling bearings) the relative rotation
    is the same to round-off."""
    linear = SystemResponse(system_model(case, case.pair))
    static = SystemResponse(system_model(case, case.pair), linear=False)
    frame = linear.frame
    for point in (frame.point(frame.pitch_roll + 2e-3, 0.01), frame.point(frame.pitch_roll - 5e-3, 0.035)):
        a, b = linear.motion(300.0, point).rotation, static.motion(300.0, point).rotation
        np.testing.assert_allclose(b[:2], a[:2], rtol=1e-9)


@pytest.mark.parametrize("boundary", ["motor", "load"])
def test_superposition_holds_with_a_torsional_boundary(boundary):
    """With the motor or the load held behind a torsional coupling the tilts are still the static solution's."""
    import copy

    from helixdyn.system.case_section import build_system
    paper = helixdyn.load_case("yuan2018")
    raw = copy.deepcopy(paper.raw["system"])
    raw["power"].update(torsional_boundary=boundary, input_coupling_Nm_per_rad=2e5, motor_inertia_kg_m2=0.1,
                        output_coupling_Nm_per_rad=3e5, load_inertia_kg_m2=0.2)
    model = build_system(raw, paper.pair, 9e8)
    linear, static = SystemResponse(model), SystemResponse(model, linear=False)
    point = linear.frame.point(linear.frame.pitch_roll + 3e-3, 0.01)
    a, b = linear.motion(1500.0, point), static.motion(1500.0, point)
    np.testing.assert_allclose(b.rotation[:2], a.rotation[:2], rtol=1e-9)
    assert linear.misalignment(a)["face"] == pytest.approx(static.misalignment(b)["face"], rel=1e-9)


@pytest.mark.slow
def test_rolling_bearings_couple_through_the_nonlinear_static_solution(tmp_path):
    """yuan2018 on angular-contact ball bearings (Lim & Singh), coupled: every step runs `solve_static` (Newton);
    the converged misalignment is what the static solution with the mesh force at the final resultant gives."""
    text = (Path(helixdyn.__file__).parent / "cases" / "yuan2018.toml").read_text()
    linear = "radial_stiffness_N_per_m = 5e8\naxial_stiffness_N_per_m = 2e8\nradial_damping_Ns_per_m = 1000"
    ball = ('type = "ball"\nelements = 12\npitch_diameter_mm = 85\nball_diameter_mm = 15\n'
            'contact_stiffness_SI = 8e9\ncontact_angle_deg = 25\nradial_damping_Ns_per_m = 1000')
    assert text.count(linear) == 4
    path = tmp_path / "ball.toml"
    path.write_text(text.replace(linear, ball).replace("system_deflection = false", "system_deflection = true"))
    case = helixdyn.load_case(str(path))
    ds = run_ltca(case, torques=[2500.0], positions_per_mesh=16, points_per_line=20)
    model = system_model(case, case.pair)
    assert model.rolling_bearings and not SystemResponse(model).linear
    placed = place_mesh_load(model, float(ds.load_roll[0]), float(ds.load_face[0]))
    static = helixdyn.solve_static(placed, 2500.0)
    el = placed.mesh.element
    rotation = static.displacement[el.pinion_dof + 3:el.pinion_dof + 6] - static.displacement[el.wheel_dof + 3:
                                                                                               el.wheel_dof + 6]
    face = MeshFrame.of(model).face_misalignment(MeshFrame.of(model).approach_gradient(rotation))
    assert abs(face - float(ds.system_misalignment[0])) <= case.ltca.coupling.tolerance
    assert abs(face) > 0.2e-6 and int(ds.coupling_iterations[0]) >= 2
