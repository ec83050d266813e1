"""Geometric rolling bearings: the dynamics is linearised about the nonlinear static solution q_s, so the mean
displacement is q_s — not the tangent-stiffness solution K̄_t⁻¹F, which with Hertzian contact is far off.
Velocities, accelerations, the DTE and the bearing forces (mean from the static solution, fluctuation through
K_t) do not depend on it; only the mean of ``displacement`` did."""
import dataclasses
from pathlib import Path

import numpy as np
import pytest

import helixdyn
from helixdyn.dynamics.equations import DynamicSystem
from helixdyn.dynamics.harmonic_balance import solve_harmonic_balance
from helixdyn.dynamics.run import operating_point
from helixdyn.dynamics.series import MeshSeries

TORQUE = 2500.0


@pytest.fixture(scope="module")
def ball(tmp_path_factory):
    """yuan2018 on angular-contact ball bearings (Lim & Singh) instead of the linear ones."""
    text = (Path(helixdyn.__file__).parent / "cases" / "yuan2018.toml").read_text()
    linear = "radial_stiffness_N_per_m = 5e8\naxial_stiffness_N_per_m = 2e8\nradial_damping_Ns_per_m = 1000"
    ball = ('type = "ball"\nelements = 12\npitch_diameter_mm = 85\nball_diameter_mm = 15\n'
            'contact_stiffness_SI = 8e9\ncontact_angle_deg = 25\nradial_damping_Ns_per_m = 1000')
    assert text.count(linear) == 4
    path = tmp_path_factory.mktemp("ball") / "ball.toml"
    path.write_text(text.replace(linear, ball))
    case = helixdyn.load_case(str(path))
    ltca = helixdyn.run_ltca(case, torques=[TORQUE], errors="short", positions_per_mesh=16, points_per_line=20)
    return operating_point(case, TORQUE, ltca, speed_rpm=5000.0)


def _bearing_dofs(model):
    return np.concatenate([model.dof(node, 0) + np.arange(3) for node, _, _ in model.rolling_bearings.values()])


def test_mean_displacement_is_the_nonlinear_static_solution(ball):
    model, static = ball["model"], ball["static"]
    assert model.rolling_bearings and static is not None
    # constant mesh stiffness = the model's k̄ (the static solver's), no error: the periodic state is static
    s0 = ball["system"]
    const = dataclasses.replace(MeshSeries.from_harmonics(s0.mesh.period, [model.mesh.element.stiffness], [0.0]),
                                torque=TORQUE)
    s = DynamicSystem.build(model, const, 5000.0, static=static)
    q = solve_harmonic_balance(s, stability=False).displacement.mean(axis=0)
    gauge = s.gauged_solver()
    q_s = s.expand(gauge.remove_rigid(static.displacement[s.free]))
    d = _bearing_dofs(model)
    scale = np.abs(q_s[d]).max()
    assert np.abs(q[d] - q_s[d]).max() <= 1e-8 * scale
    # the tangent system with the plain load F (what the solvers did before) is off by a large factor
    F = model.torque_load(TORQUE)[s.free]
    q_tangent = s.expand(gauge.solve(F))
    ratio = np.abs(q_tangent[d]).max() / scale
    print(f"bearing displacement: nonlinear static {scale * 1e6:.3f} um, tangent-linear {ratio:.3f}x that")
    # K_t q_s ≠ f(q_s) (Hertz f ∝ δ^1.5 gives 1.5; measured 1.3-1.6 radially at bearings 1-2, 4.5-9 at bearings 3-4):
    # the tangent-linear mean is 0.09 x the static displacement at the largest bearing displacement
    assert ratio < 0.5
    # the mesh deflection does not care (the mesh force is P either way)
    assert s.V @ q[s.free] == pytest.approx(static.mesh_deflection, rel=1e-8)


def test_operating_point_response_mean_is_the_static_one_at_the_bearings(ball):
    s, static, model = ball["system"], ball["static"], ball["model"]
    r = solve_harmonic_balance(s, stability=False)
    q = r.displacement.mean(axis=0)
    q_s = s.expand(s.gauged_solver().remove_rigid(static.displacement[s.free]))
    d = _bearing_dofs(model)
    # mean equilibrium: K_t,s q̄ + V W̄ = F + r with W̄ = P, the same as the static one, whatever k_m(θ), e_m(θ)
    assert np.abs(q[d] - q_s[d]).max() <= 1e-6 * np.abs(q_s[d]).max()
