"""The nonlinear mesh's compiled step loop (`dynamics.nonlinear_compiled`, numba) against the interpreted step of
`dynamics.nonlinear_step` (one affine map a step): the same periods to round-off, with the force table through
contact loss and with a linear law, and the same sweep."""
import numpy as np
import pytest

from helixdyn.dynamics import nonlinear as nl
from helixdyn.dynamics import nonlinear_step as st
from helixdyn.dynamics.mesh_force import MeshForceTable
from helixdyn.dynamics.run import operating_point
from helixdyn.errors import InputError

pytest.importorskip("numba")

N = 2 * nl.STEPS_PER_MESH  # steps per two-mesh cycle


@pytest.fixture(scope="module")
def light(case, ltca_table):
    op = operating_point(case, 100.0, ltca_table, speed_rpm=3000.0)
    return nl.reduce_system(op, N), MeshForceTable.from_ltca(ltca_table, N)


def _periods(monkeypatch, loop, red, law, rpm, count):
    """δ, W, contact, a over ``count`` periods from the sweep's start state, with the loop ``loop``."""
    monkeypatch.setenv("HELIXDYN_NONLINEAR_LOOP", loop)
    run = st.period_kernel(0)
    s = st.step_map(red, rpm * 2 * np.pi / 60, N)
    x, W = nl.initial_state(red), float(red.static_force)
    m = red.K.shape[0]
    out = (np.empty((count, N)), np.empty((count, N)), np.empty((count, N), bool), np.empty((count, N, m)))
    for i in range(count):
        W, x = run(s, red.mesh_damping, law, x, W, *(o[i] for o in out))
    return out, x


@pytest.mark.parametrize("law", ["table", "linear"])
def test_compiled_period_is_the_interpreted_period(light, monkeypatch, law):
    """Eight periods at 3200 r/min, 100 N m (the teeth separate there with the table): every step's δ, W,
    contact and acceleration agree to round-off (1e-9 of their range)."""
    red, table = light
    mesh = st.mesh_law(table) if law == "table" else st.mesh_law(k=red.k_linear, e=red.error)
    (d0, w0, t0, a0), x0 = _periods(monkeypatch, "numpy", red, mesh, 3200.0, 8)
    (d1, w1, t1, a1), x1 = _periods(monkeypatch, "compiled", red, mesh, 3200.0, 8)
    if law == "table":
        assert (~t0).mean() > 0.05  # contact loss: the bracketed Newton iteration is exercised
    for a, b in ((d0, d1), (w0, w1), (a0, a1), (x0, x1)):
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-9 * np.ptp(a))
    assert np.array_equal(t0, t1)


def test_compiled_sweep_is_the_interpreted_sweep(light, monkeypatch):
    """A short up-sweep onto the light-load resonance's periodic branch with contact loss (3050, 3075 r/min;
    docs/sweep.md): the same periods integrated, the statistics to 1e-7 (the periodicity test's tolerance, 1e-4,
    bounds how far each is from its limit; both stop at the same period, so round-off alone separates them)."""
    red, table = light
    speeds = [3025.0, 3050.0, 3075.0]
    res = {}
    for loop in ("numpy", "compiled"):
        monkeypatch.setenv("HELIXDYN_NONLINEAR_LOOP", loop)
        res[loop] = nl.sweep_direction(red, table, speeds)
    a, b = res["numpy"], res["compiled"]
    assert np.all(a["response_periods"] == 1) and np.all(a["separation_fraction"][1:] > 0.1)
    assert np.array_equal(a["periods"], b["periods"])
    for k in ("rms_dte", "peak_to_peak_dte", "max_mesh_force", "mesh_force_rms", "separation_fraction"):
        np.testing.assert_allclose(b[k], a[k], rtol=1e-7, err_msg=k)


def test_unknown_loop_is_an_input_error(monkeypatch):
    monkeypatch.setenv("HELIXDYN_NONLINEAR_LOOP", "fast")
    with pytest.raises(InputError, match="HELIXDYN_NONLINEAR_LOOP"):
        st.period_kernel(0)


WORKER_PROBE = """
from helixdyn.dynamics.parallel import close, connect

def loaded():
    import sys
    loop = sys.modules.get("helixdyn.dynamics.nonlinear_compiled")
    return ("helixdyn.dynamics.nonlinear_sweep" in sys.modules, loop is not None and len(loop.run_period.signatures))

if __name__ == "__main__":
    from helixdyn.dynamics.parallel import PRELOAD
    client, cluster = connect(2, preload=PRELOAD["nonlinear"])
    try:
        print(sorted(client.run(loaded).values()))
    finally:
        close(client, cluster)
"""


def test_nonlinear_sweep_workers_start_with_the_loop_loaded(tmp_path):
    """A nonlinear sweep's local workers fork from a server that loaded the compiled step loop
    (`nonlinear_start`): before any task each has the tasks' module and the loop's machine code."""
    pytest.importorskip("distributed")
    import subprocess
    import sys
    if sys.platform == "win32":
        pytest.skip("no fork server on Windows")
    script = tmp_path / "probe.py"
    script.write_text(WORKER_PROBE)
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "[(True, 1), (True, 1)]", out.stdout
