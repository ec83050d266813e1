"""Solvers on the yuan2018 system at 5000 r/min: power balance, Sherman–Morrison step, HB against Newmark."""
import numpy as np
import pytest

from helixdyn.case import load_case
from helixdyn.dynamics.equations import DynamicSystem
from helixdyn.dynamics.harmonic_balance import solve_harmonic_balance
from helixdyn.dynamics.newmark import integrate_newmark, integrate_newmark_direct
from helixdyn.dynamics.series import MeshSeries
from helixdyn.pipeline import run_ltca, system_model
from helixdyn.system.excitation import MeshExcitation
from helixdyn.system.modal import damping_matrix

SPEED = 5000.0
TORQUES = (300.0, 2500.0)


@pytest.fixture(scope="module")
def case():
    return load_case("yuan2018")


@pytest.fixture(scope="module")
def ltca(case):
    return {es: run_ltca(case, torques=list(TORQUES), errors=es) for es in ("short", "long")}


def system(case, ltca, errors, torque, speed=SPEED):
    model = system_model(case, torque, ltca=ltca[case.ltca.errors])  # k̄ of the case's error set at the torque
    return DynamicSystem.build(model, MeshExcitation.from_ltca(ltca[errors], torque), speed)


def test_mesh_damping_is_counted_once(case, ltca):
    s = system(case, ltca, "short", 2500.0)
    model = s.model
    s.mesh = MeshSeries.from_harmonics(s.mesh.period, [model.mesh.element.stiffness], [0.0])
    full = damping_matrix(model, structural="none")  # bearings + the model's c_m V Vᵀ
    s2 = DynamicSystem.build(model, s.mesh, SPEED, damping=full)
    free = model.free
    expected = (full[free][:, free] + s2.speed * s2.G).toarray()
    assert s2.mesh_damping == pytest.approx(model.mesh.element.damping, rel=1e-12)
    assert np.allclose(s2.C_total.toarray(), expected, rtol=0, atol=1e-9 * abs(expected).max())
    # c_m follows the excitation's mean stiffness: c ∝ √k̄
    s3 = system(case, ltca, "short", 300.0)
    ratio = s3.mesh.mean_stiffness / s3.model.mesh.element.stiffness
    assert s3.mesh_damping == pytest.approx(s3.model.mesh.element.damping * np.sqrt(ratio), rel=1e-12)


def test_sherman_morrison_step_equals_a_full_re_solve(case, ltca):
    s = system(case, ltca, "short", 300.0)
    for alpha in (0.0, -0.05):
        N = 256
        fast = integrate_newmark(s, steps_per_period=N, alpha=alpha, duration=40 * s.period_time / N)
        q, v, a = integrate_newmark_direct(s, 40, steps_per_period=N, alpha=alpha)
        # the fast path reports displacements with the mean rigid rotation removed: compare the mesh deflection,
        # velocities and accelerations, which do not depend on the gauge
        dq = np.abs(fast.mesh_deflection - q @ s.V).max() / np.ptp(q @ s.V)
        dv = np.abs(fast.velocity[:, s.free] - v).max() / np.abs(v).max()
        da = np.abs(fast.acceleration[:, s.free] - a).max() / np.abs(a).max()
        assert dq < 1e-9 and dv < 1e-8, (alpha, dq, dv)
        # a_{n+1} = a₀(q_{n+1} − q_n) − ...: round-off in q (static part ~1e-4 m) is amplified by a₀ = 1/(βΔt²)
        bound = 1e3 * np.finfo(float).eps * np.abs(q).max() / (0.25 * (s.period_time / N) ** 2) / np.abs(a).max()
        assert da < max(bound, 1e-9), (alpha, da, bound)


def test_power_balance_over_one_period(case, ltca):
    """⟨δ' k e⟩ + ½⟨k' δ²⟩ (power fed in by the mesh excitation; the constant torques do no net work over a
    period) = ⟨q'ᵀ C_sym q'⟩ + c_m ⟨δ'²⟩ (dissipated; the mesh damping acts on δ' only); the gyroscopic term does
    no work."""
    s = system(case, ltca, "short", 300.0)
    H = s.mesh.harmonics
    r = solve_harmonic_balance(s, samples_per_period=4 * H + 4, stability=False)
    n_t = r.time.size
    kdot = np.fft.irfft(np.fft.rfft(r.mesh_stiffness) * 1j * s.fundamental * np.arange(n_t // 2 + 1), n_t)
    ddot = r.velocity[:, s.free] @ s.V
    p_in = np.mean(ddot * r.mesh_stiffness * r.mesh_error) \
        + 0.5 * np.mean(kdot * r.mesh_deflection**2)
    p_torque = np.mean(r.velocity[:, s.free] @ s.load)
    Cs = 0.5 * (s.C + s.C.T)
    v = r.velocity[:, s.free]
    p_diss = np.mean(np.einsum("ti,ti->t", v, (Cs @ v.T).T)) + s.mesh_damping * np.mean(ddot**2)
    print(f"power in {p_in:.6g} W, dissipated {p_diss:.6g} W, torques {p_torque:.3g} W")
    assert p_diss > 0
    assert p_in == pytest.approx(p_diss, rel=1e-9)
    assert abs(p_torque) < 1e-9 * p_diss
    # the same balance from the time integration, to its discretisation error
    nm = integrate_newmark(s, steps_per_mesh=256, tolerance=1e-7)
    vn = nm.velocity[:, s.free]
    dn = vn @ s.V
    kn = np.fft.irfft(np.fft.rfft(nm.mesh_stiffness) * 1j * s.fundamental * np.arange(nm.time.size // 2 + 1),
                      nm.time.size)
    pin_n = np.mean(dn * nm.mesh_stiffness * nm.mesh_error) \
        + 0.5 * np.mean(kn * nm.mesh_deflection**2)
    pd_n = np.mean(np.einsum("ti,ti->t", vn, (Cs @ vn.T).T)) + s.mesh_damping * np.mean(dn**2)
    assert pin_n == pytest.approx(pd_n, rel=2e-3)
    assert pd_n == pytest.approx(p_diss, rel=2e-3)


def lines(delta, n=10):
    """Amplitudes of the harmonics of one sampled period (exact bins), and the indices of the n largest."""
    amp = 2 * np.abs(np.fft.rfft(delta)) / delta.size
    amp[0] = 0.0
    return amp, np.argsort(amp)[::-1][:n]


@pytest.mark.parametrize("errors", ["short", "long"])
@pytest.mark.parametrize("torque", TORQUES)
def test_harmonic_balance_and_newmark_agree(case, ltca, errors, torque):
    """Δt = mesh period / 256 (2.3 µs at 5000 r/min): the trapezoidal rule's relative frequency error
    (ωΔt)²/12 is 1.4e-4 at the mesh mode (2.8 kHz) and 1.5e-3 at the 3rd mesh harmonic."""
    s = system(case, ltca, errors, torque)
    hb = solve_harmonic_balance(s, stability=False)
    nm = integrate_newmark(s, steps_per_mesh=256, tolerance=1e-6)
    assert nm.convergence["converged"]
    w = hb.harmonics["frequency"]
    X = hb.harmonics["mesh_deflection"]
    d_hb = X[0].real + 2 * np.real(np.exp(1j * np.outer(nm.time, w[1:])) @ X[1:])
    rms_hb, rms_nm = np.std(d_hb), np.std(nm.mesh_deflection)
    a_hb, top = lines(d_hb)
    a_nm, top_nm = lines(nm.mesh_deflection)
    rel = np.abs(a_nm[top] - a_hb[top]) / a_hb[top]
    print(f"{errors} {torque:g} N m: RMS DTE HB {rms_hb * 1e6:.5f} um, Newmark {rms_nm * 1e6:.5f} um "
          f"({abs(rms_nm / rms_hb - 1):.2e}); top-10 lines max rel diff {rel.max():.2e}")
    assert abs(rms_nm / rms_hb - 1) < 1e-3
    assert set(top) == set(top_nm) or np.all(rel < 5e-3)
    assert rel.max() < 5e-3
    # the HB series itself: sampled output equals the harmonics evaluated on its own grid
    assert np.std(hb.mesh_deflection) == pytest.approx(np.sqrt(2 * np.sum(np.abs(X[1:]) ** 2)), rel=1e-10)
