"""Static solution: mesh force, axial thrust with helix hand and sense of rotation, equilibrium, Eq. 8."""
import math

import numpy as np
import pytest
from system_models import paper_pair, two_shaft_model

from helixdyn.system import solve_static

T_OUT = 1500.0


def shaft_balance(res, shaft, point):
    """Sum of forces and moments about ``point`` on one shaft: bearing reactions + mesh force + torques."""
    m = res.model
    total = np.zeros(6)
    gear = m.mesh.pinion_node if shaft == "s1" else m.mesh.wheel_node
    f_mesh = -res.mesh_force_on_wheel if shaft == "s1" else res.mesh_force_on_wheel
    arm = m.mesh.element.pinion_arm if shaft == "s1" else m.mesh.element.wheel_arm
    contact = m.node(gear).position + arm
    total[:3] += f_mesh
    total[3:] += np.cross(contact - point, f_mesh)
    for name, b in m.bearings.items():
        nd = m.nodes[b.node_dof // 6]
        if nd.shaft != shaft:
            continue
        f = res.bearing_forces[name]
        total[:3] += f[:3]
        total[3:] += np.cross(nd.position - point, f[:3]) + f[3:]
    load = m.torque_load(res.output_torque)
    for nd in m.nodes:
        if nd.shaft == shaft:
            total[3:] += load[6 * nd.index + 3:6 * nd.index + 6]
    return total


@pytest.mark.parametrize("phi, s, h, torsion", [(0.0, 1, 1, "free"), (0.7, -1, 1, "free"), (2.0, 1, -1, "motor"),
                                                 (-1.0, -1, -1, "free")])
def test_mesh_force_thrust_and_equilibrium(phi, s, h, torsion):
    pair = paper_pair()
    m = two_shaft_model(pair, phi=phi, rotation=s, hand=h, torsion=torsion)
    res = solve_static(m, T_OUT)
    rb1, rb2, bb = pair.base_radius(pair.pinion), pair.base_radius(pair.wheel), pair.base_helix_angle
    t_in = T_OUT * rb1 / rb2
    W = t_in / (rb1 * math.cos(bb))
    assert res.mesh_force == pytest.approx(W, rel=1e-9)
    # the force on the wheel acts along the unit normal
    f_wheel = res.mesh_force_on_wheel
    assert np.linalg.norm(f_wheel) == pytest.approx(W, rel=1e-9)
    # ... and its direction is physical: it pushes the wheel away from the pinion (separating component
    # W cos β_b sin α_wt along the line of centres), and it drives the wheel in its own sense of rotation (−s)
    # with the output torque, while the reaction on the pinion resists the input torque
    u = np.array([math.cos(phi), math.sin(phi), 0.0])
    assert f_wheel @ u == pytest.approx(W * math.cos(bb) * math.sin(pair.working_pressure_angle), rel=1e-9)
    torque_wheel = np.cross(m.mesh.element.wheel_arm, f_wheel)[2]
    torque_pinion = np.cross(m.mesh.element.pinion_arm, -f_wheel)[2]
    assert torque_wheel == pytest.approx(-s * T_OUT, rel=1e-9)
    assert torque_pinion == pytest.approx(-s * t_in, rel=1e-9)
    # axial bearing reactions carry W sin β_b. Screw rule: a right-hand pinion turned counter-clockwise (s = +1)
    # screws itself into the wheel's teeth towards +z, so the wheel pushes the pinion toward +z and the pinion's
    # bearings pull back with −W sin β_b; the sign flips with the hand and with the sense of rotation.
    fz1 = sum(res.bearing_forces[b][2] for b in ("b1", "b2"))
    fz2 = sum(res.bearing_forces[b][2] for b in ("b3", "b4"))
    assert fz1 == pytest.approx(-s * h * W * math.sin(bb), rel=1e-9)
    assert fz2 == pytest.approx(s * h * W * math.sin(bb), rel=1e-9)
    # all reactions balance the applied loads, shaft by shaft, forces and moments about an arbitrary point
    for shaft in ("s1", "s2"):
        assert np.abs(shaft_balance(res, shaft, np.array([0.1, -0.2, 0.05]))).max() < 1e-6 * W


def test_mesh_deflection_obeys_eq6_and_te_tends_to_it_on_rigid_supports():
    """δ = Vᵀq = W/k_m + e_m for any supports (paper Eq. 6, k_m (ξ − e_m) = P); with very stiff shafts and
    bearings the transmission error from the gear rotations alone tends to the same value."""
    pair = paper_pair()
    e_m, k = 7e-6, 8e8
    W = 500.0 / (pair.base_radius(pair.wheel) * math.cos(pair.base_helix_angle))
    flexible = solve_static(two_shaft_model(pair, k_mesh=k), 500.0, mesh_error=e_m)
    assert flexible.mesh_deflection == pytest.approx(W / k + e_m, rel=1e-9)
    m = two_shaft_model(pair, k_mesh=k, bearing=(1e15, 1e15, 1e15, 1e12, 1e12, 0), elements=0.05)
    for s in m.shafts:
        s.elements.youngs_modulus *= 1e6
    rigid = solve_static(m, 500.0, mesh_error=e_m)
    assert rigid.mesh_force == pytest.approx(W, rel=1e-9)
    assert rigid.transmission_error == pytest.approx(W / k + e_m, rel=1e-5)


def test_flexible_supports_add_to_the_transmission_error():
    """Under load the gear centres separate along the normal, so the gears must turn further: TE > δ."""
    soft = solve_static(two_shaft_model(bearing=(1e8, 1e8, 1e8, 0, 0, 0)), T_OUT)
    hard = solve_static(two_shaft_model(bearing=(1e10, 1e10, 1e10, 0, 0, 0)), T_OUT)
    assert soft.transmission_error > hard.transmission_error > hard.mesh_deflection


def test_displacement_is_free_of_the_rigid_rotation():
    m = two_shaft_model()
    res = solve_static(m, T_OUT)
    B = m.rigid_modes(m.assemble())
    assert B.shape[1] == 1  # only the rigid rotation of the gear train
    assert abs(B[:, 0] @ res.displacement) < 1e-12 * np.linalg.norm(res.displacement) * np.linalg.norm(B)


def test_dataset_has_units():
    ds = solve_static(two_shaft_model(), T_OUT).to_dataset()
    for v in ds.data_vars.values():
        assert "units" in v.attrs
