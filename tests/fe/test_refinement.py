"""Mesh refinement study of the FE mean mesh stiffness (slow: builds the default and fine tables)."""
import numpy as np
import pytest

pytest.importorskip("skfem")


@pytest.mark.slow
def test_mean_mesh_stiffness_changes_less_than_two_percent_default_to_fine(tmp_path, monkeypatch):
    from helixdyn.case import load_case
    from helixdyn.pipeline import run_ltca
    monkeypatch.setenv("HELIXDYN_CACHE", str(tmp_path))
    case = load_case("yuan2018")
    km = {res: run_ltca(case, torques=[100, 1000, 2500], errors="none", compliance="fe",
                        fe_resolution=res).mesh_stiffness.values.mean(axis=1) for res in ("default", "fine")}
    assert np.max(np.abs(km["fine"] / km["default"] - 1)) < 0.02
