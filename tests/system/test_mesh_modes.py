"""Point 8 of issue #11: `modes` finds the dominant mesh mode wherever it lies and marks only real mesh modes."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from helixdyn import load_case
from helixdyn.pipeline import system_model
from helixdyn.system import solve_modes
from helixdyn.system.modal import MESH_MODE_SHARE, find_mesh_modes

SPUR = str(Path(__file__).with_name("data") / "spur_25_40.toml")
HELIXDYN = str(Path(sys.executable).with_name("helixdyn"))


@pytest.fixture(scope="module")
def spur():
    return system_model(load_case(SPUR))


def test_dominant_mesh_mode_above_the_first_12_modes_is_found(spur):
    first = solve_modes(spur, 12)
    assert first.mesh_energy.max() < MESH_MODE_SHARE  # none of the first 12 is a mesh mode
    assert first.mesh_modes().size == 0
    everything = solve_modes(spur, 60)  # the reference: enough modes to contain the mesh mode
    j = int(np.argmax(everything.mesh_energy))
    assert everything.mesh_energy[j] > 0.5 and j >= 12
    s = first.mesh_search
    assert s["frequencies"][0] == pytest.approx(everything.frequencies[j], rel=1e-8)
    assert s["mesh_energy"][0] == pytest.approx(everything.mesh_energy[j], rel=1e-6)
    assert s["modes_to_reach"] == j + 1  # --modes N includes it
    # the estimate sqrt(k/m_e)/2pi is within 10 % of the mode it points at
    assert abs(s["estimate_Hz"] / everything.frequencies[j] - 1) < 0.1
    # marked modes are exactly those at or above the share
    assert set(everything.mesh_modes()) == set(np.flatnonzero(everything.mesh_energy >= MESH_MODE_SHARE))


def test_sparse_shift_invert_search_agrees_with_dense(spur):
    mats = spur.assemble()
    k = spur.mesh.element.stiffness
    dense = find_mesh_modes(spur, mats, k, rigid=1, method="dense")
    sparse = find_mesh_modes(spur, mats, k, rigid=1, method="sparse")
    assert sparse["frequencies"][0] == pytest.approx(dense["frequencies"][0], rel=1e-8)


def test_cli_says_the_modes_do_not_reach_the_mesh_mode(tmp_path):
    res = subprocess.run([HELIXDYN, "modes", SPUR, "--modes", "12", "--no-figures", "--out", "/dev/null/x"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2  # --out is checked first: /dev/null is a file
    res = subprocess.run([HELIXDYN, "modes", SPUR, "--modes", "12", "--no-figures", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    out = res.stdout
    assert "<- mesh" not in "\n".join(ln for ln in out.splitlines() if ln[:4].strip().isdigit())
    assert "do not reach the dominant mesh mode" in out and "--modes" in out
    assert f">= {MESH_MODE_SHARE:.0%} of the mode's strain energy in the mesh" in out


def test_modal_eigenproblem_runs_with_one_blas_thread(spur, monkeypatch):
    """The dense eigenproblem of `solve_modes` (as the sweep's resonance prediction) runs with one BLAS thread
    (a second one made these ~200-DOF problems 10-30x slower on a busy 2-core machine), and the thread count is
    restored afterwards."""
    from threadpoolctl import threadpool_info

    from helixdyn.system import modal

    def blas_threads():
        return {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"}

    seen, original = [], modal._eig

    def recording(*args, **kwargs):
        seen.append(blas_threads())
        return original(*args, **kwargs)

    before = blas_threads()
    monkeypatch.setattr(modal, "_eig", recording)
    solve_modes(spur, 12)
    assert seen == [{1}] and blas_threads() == before
