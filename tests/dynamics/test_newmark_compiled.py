"""The compiled Newmark step loop (`dynamics.newmark_compiled`, numba) against the interpreted numpy step of
`dynamics.newmark_march`: the same responses to round-off, on the full system and on the reduced basis, in
periodic mode and in a transient with a torque ramp and an extra force (the step's scalars from histories)."""
import numpy as np
import pytest

from helixdyn.case import load_case
from helixdyn.dynamics.equations import DynamicSystem
from helixdyn.dynamics.newmark import integrate_newmark
from helixdyn.dynamics.newmark_reduced import ReducedSystem, modal_basis
from helixdyn.errors import InputError
from helixdyn.pipeline import run_ltca, system_model
from helixdyn.system.excitation import MeshExcitation

pytest.importorskip("numba")


@pytest.fixture(scope="module")
def system():
    case = load_case("example")  # z 23/57, unlike gears
    ltca = run_ltca(case, torques=[300.0], errors="grade6")
    return DynamicSystem.build(system_model(case, 300.0), MeshExcitation.from_ltca(ltca, 300.0), 5000.0)


def _both(monkeypatch, run):
    out = {}
    for loop in ("numpy", "compiled"):
        monkeypatch.setenv("HELIXDYN_NEWMARK_LOOP", loop)
        out[loop] = run()
    return out["numpy"], out["compiled"]


def _same(a, b):
    scale = np.abs(a.mesh_deflection).max()
    np.testing.assert_allclose(b.mesh_deflection, a.mesh_deflection, rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(b.displacement, a.displacement, rtol=0, atol=1e-10 * np.abs(a.displacement).max())
    assert a.convergence["steps"] == b.convergence["steps"]


@pytest.mark.parametrize("reduced", [False, True])
def test_compiled_steps_equal_the_numpy_steps_periodic(system, monkeypatch, reduced):
    s = ReducedSystem(system, modal_basis(system, 32)) if reduced else system
    a, b = _both(monkeypatch, lambda: integrate_newmark(s, steps_per_period=256))
    _same(a, b)


def test_compiled_steps_equal_the_numpy_steps_transient_with_histories(system, monkeypatch):
    s = ReducedSystem(system, modal_basis(system, 32))
    T = 4 * system.period_time
    ramp = ([0.0, T], [0.5 * system.torque, system.torque])
    force = (np.ones(s.n_free), lambda t: np.sin(2e3 * t))  # a vectorised history
    one_at_a_time = (np.ones(s.n_free), lambda t: 1.0 if t < T / 2 else 0.0)  # written for one time
    for extra in (force, one_at_a_time):
        a, b = _both(monkeypatch, lambda: integrate_newmark(s, steps_per_period=256, duration=T, start="rest",
                                                            torque_history=ramp, force=extra))
        _same(a, b)


def test_loop_choice_is_checked(system, monkeypatch):
    monkeypatch.setenv("HELIXDYN_NEWMARK_LOOP", "fast")
    with pytest.raises(InputError, match="HELIXDYN_NEWMARK_LOOP"):
        integrate_newmark(system, steps_per_period=64)
