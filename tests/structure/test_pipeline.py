"""The LTCA → system chain in `helixdyn.pipeline`: the mean mesh stiffness comes from one LTCA, which is reused
(passed in or from the keyed result cache) instead of re-run, and every model says where its stiffness came from."""
import numpy as np
import pytest

import helixdyn
from helixdyn import pipeline, result_cache
from helixdyn.pipeline import run_ltca
from helixdyn.system.case_section import system_settings, system_table

COARSE = {"positions_per_mesh": 8, "points_per_line": 16}


@pytest.fixture(scope="module")
def case():
    return helixdyn.load_case("yuan2018").with_settings(**COARSE)


def test_system_stiffness_is_the_ltca_mean_at_the_operating_torque(case):
    model, k = pipeline.system_model(case, study=True)
    torque = model.settings.torque
    ds = run_ltca(case, torques=[torque])
    assert k.source == "ltca" and "computed" in k.detail
    assert model.mesh.element.stiffness == pytest.approx(float(ds.mesh_stiffness.mean()), rel=1e-12)
    assert np.array_equal(model.mesh.excitation.stiffness, ds.mesh_stiffness.sel(torque=torque).values)


def test_cache_reuses_the_ltca_and_is_keyed_by_the_settings(case, tmp_path, monkeypatch):
    calls = []
    real = run_ltca

    def counting(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr("helixdyn.pipeline.run_ltca", counting)
    first, k1 = pipeline.system_model(case, cache=tmp_path, study=True)
    second, k2 = pipeline.system_model(case, cache=tmp_path, study=True)
    assert len(calls) == 1, "the second model must reuse the cached LTCA"
    assert "cached in" in k1.detail and "reused from the cache" in k2.detail
    assert second.mesh.element.stiffness == first.mesh.element.stiffness  # exactly: same numbers from the file
    # another LTCA setting or another torque is another entry, never a stale one
    finer = case.with_settings(points_per_line=18)
    _, k3 = pipeline.system_model(finer, cache=tmp_path, study=True)
    _, k4 = pipeline.system_model(case, 1000.0, cache=tmp_path, study=True)
    assert len(calls) == 3 and "computed" in k3.detail and "computed" in k4.detail
    assert k3.value != k1.value and k4.value < k1.value  # softer at a lower torque
    assert len(list(tmp_path.glob("ltca-*.nc"))) == 3


def test_cache_key_covers_pair_errors_model_torque_and_code(case):
    pair, es, _, model = case.ltca_inputs(torques=[100])
    key = result_cache.ltca_key(pair, es, model, 100.0)
    assert key == result_cache.ltca_key(pair, es, model, 100.0)
    assert key != result_cache.ltca_key(pair, case.errors("long"), model, 100.0)
    assert key != result_cache.ltca_key(pair, es, model.replace(local_contact="weber"), 100.0)
    assert key != result_cache.ltca_key(pair, es, model, 100.5)
    assert len(result_cache.code_fingerprint()) == 64


def test_a_corrupt_cache_entry_is_recomputed(case, tmp_path):
    pair, es, _, model = case.ltca_inputs(torques=[500])
    key = result_cache.ltca_key(pair, es, model, 500.0)
    (tmp_path / f"ltca-{key[:16]}.nc").write_bytes(b"not netcdf")
    with pytest.warns(UserWarning, match="failed verification: unreadable"):
        ex, detail = pipeline.ltca_excitation(case, 500.0, cache=tmp_path)
    assert "computed" in detail and ex.torque == 500.0


def test_an_ltca_result_can_be_passed_in(case):
    ds = run_ltca(case, torques=[1500, 2500])
    model, k = pipeline.system_model(case, ltca=ds, study=True)
    assert "given LTCA result" in k.detail
    assert model.mesh.element.stiffness == pytest.approx(float(ds.mesh_stiffness.sel(torque=2500).mean()), rel=1e-12)
    with pytest.raises(helixdyn.errors.InputError, match="outside the LTCA torques"):
        pipeline.system_model(case, 300.0, ltca=ds)


def test_given_and_iso_sources_run_no_ltca(case, monkeypatch):
    monkeypatch.setattr("helixdyn.pipeline.run_ltca", lambda *a, **k: pytest.fail("no LTCA expected"))
    raw = system_table(case)
    given = float(raw["mesh"]["stiffness_N_per_m"])  # the case file's value [N/m]
    for source, expected in (("given", given), ("iso6336", None)):
        mesh = dict(raw["mesh"], stiffness=source)
        settings = system_settings(dict(raw, mesh=mesh))
        k = pipeline.mesh_stiffness(case, settings)
        assert k.source == source and k.value > 0
        if expected:
            assert k.value == expected


def test_settings_the_dynamics_will_read_are_parsed(case):
    s = pipeline.system_model(case, ltca=run_ltca(case, torques=[2500])).settings
    assert s.speed_rpm == pytest.approx(5000.0)  # [system.power].speed_rpm
    assert s.speed == pytest.approx(5000.0 * 2 * np.pi / 60)  # rad/s
    assert (s.damping.model, s.damping.damping_ratio, s.damping.frequencies) == ("rayleigh", 0.02, (200.0, 5000.0))


def test_parser_alone_never_runs_the_ltca(case, monkeypatch):
    from helixdyn.system.case_section import build_system
    ds = run_ltca(case, torques=[2500])
    via_pipeline = pipeline.system_model(case)  # the pipeline runs the LTCA
    assert via_pipeline.mesh.element.stiffness == pytest.approx(float(ds.mesh_stiffness.mean()), rel=1e-12)
    monkeypatch.setattr("helixdyn.pipeline.run_ltca", lambda *a, **k: pytest.fail("no LTCA expected"))
    assert build_system(system_table(case), case.pair, 9e8).mesh.element.stiffness == 9e8


def test_modes_command_says_which_stiffness_it_used_and_reuses_it(tmp_path, monkeypatch, capsys):
    from helixdyn.cli import main
    monkeypatch.setenv("HELIXDYN_CACHE", str(tmp_path / "cache"))
    args = ["modes", "--modes", "4", "--no-figures", "--out", str(tmp_path / "out")]
    assert main(args) == 0
    first = capsys.readouterr().out
    assert main(args) == 0
    second = capsys.readouterr().out
    assert "LTCA at 2500 N m, errors short, computed" in first
    assert "reused from the cache" in second
    assert first.splitlines()[2:] == second.splitlines()[2:]  # same modes
