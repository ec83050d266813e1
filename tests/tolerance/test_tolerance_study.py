"""The Monte Carlo tolerance study: every sample is the LTCA of its error set, the decomposition of the LSTE, the
kinematic limit, the variance shares, runs on Dask."""
import math

import numpy as np
import pytest
import xarray as xr

from helixdyn.contact.ltca import face_load_factor
from helixdyn.contact.model import LtcaModel
from helixdyn.errors import InputError
from helixdyn.gear.deviations import ErrorSet
from helixdyn.pipeline import run_ltca
from helixdyn.tolerance import ToleranceModel, ToleranceStudy, run_tolerance_study
from helixdyn.tolerance.result import OUTPUTS
from helixdyn.tolerance.sampling import sample_error_sets

COARSE = LtcaModel(positions_per_mesh=8, points_per_line=12)
TORQUES = [300.0, 1500.0]


@pytest.fixture(scope="module")
def study(pair, tol):
    return run_tolerance_study(pair, tol, TORQUES, 12, model=COARSE, seed=2)


def test_every_sample_is_the_ltca_of_its_error_set(pair, tol, study):
    """Sharing the grid and λ changes nothing: samples 0, 5 and 11 rerun alone with `run_ltca` on the study's
    cycle give the same numbers."""
    ds = study.dataset
    assert ds.attrs["mesh_periods"] == pair.hunting_mesh_periods == 20
    drawn = sample_error_sets(pair, tol, 12, seed=2)
    for i in (0, 5, 11):
        alone = run_ltca(pair, drawn[i].errors, TORQUES, COARSE.replace(cycle=20))
        lste = alone.lste.values
        mean_mesh = lste.reshape(2, 20, 8).mean(axis=1)
        expected = {"lste_peak_to_peak": np.ptp(lste, axis=1), "lste_mesh_peak_to_peak": np.ptp(mean_mesh, axis=1),
                    "mesh_stiffness_mean": alone.mesh_stiffness.mean("pinion_angle").values,
                    "lcme_peak_to_peak": np.ptp(alone.lcme.values, axis=1),
                    "face_load_factor": face_load_factor(alone.point_load.values)}
        for name, value in expected.items():
            np.testing.assert_allclose(ds[name].isel(sample=i).values, value, rtol=1e-12, err_msg=name)
    free = run_ltca(pair, ErrorSet(), TORQUES, COARSE.replace(cycle=20))
    np.testing.assert_allclose(ds.error_free_lste_peak_to_peak.values, np.ptp(free.lste.values, axis=1), rtol=1e-12)


def test_samples_keep_the_design_modifications(pair, tol):
    """With a crowned design every sample carries the crowning too: `study.error_set(i)` rerun alone gives the
    sample, including the outputs the crowning changes most."""
    from helixdyn.gear.deviations import Component, GearErrors
    design = ErrorSet(name="design", pinion=GearErrors(crowning=Component("crowning", amplitude=5e-6)))
    st = run_tolerance_study(pair, tol, [1500.0], 2, model=COARSE, seed=5, design=design)
    for i in range(2):
        es = st.error_set(i)
        assert es.pinion.crowning == design.pinion.crowning and es.pinion.profile is not None
        alone = run_ltca(pair, es, [1500.0], COARSE.replace(cycle=20))
        np.testing.assert_allclose(st.dataset.face_load_factor.values[i], face_load_factor(alone.point_load.values),
                                   rtol=1e-12)
        np.testing.assert_allclose(st.dataset.mesh_stiffness_peak_to_peak.values[i],
                                   np.ptp(alone.mesh_stiffness.values, axis=1), rtol=1e-12)
        lste = alone.lste.values
        rest = lste - np.tile(lste.reshape(1, 20, 8).mean(axis=1), (1, 20))
        np.testing.assert_allclose(st.dataset.lste_non_mesh_rms.values[i], np.sqrt(np.mean(rest ** 2, axis=1)),
                                   rtol=1e-12)
    free = run_ltca(pair, design, [1500.0], COARSE.replace(cycle=20))
    np.testing.assert_allclose(st.dataset.error_free_face_load_factor.values, face_load_factor(free.point_load.values),
                               rtol=1e-12)
    with pytest.raises(InputError, match="sample: must be a whole number in 0..1, got 2"):
        st.error_set(2)


def test_mesh_harmonics_at_the_nyquist_bin(pair, tol):
    """With 4 positions per mesh the 2nd mesh harmonic sits at the Nyquist bin, where the amplitude is
    |Σ x_n (−1)^n| / N (not twice that, as for the other bins)."""
    model = COARSE.replace(positions_per_mesh=4)
    st = run_tolerance_study(pair, ToleranceModel(tol.pinion, tol.wheel, vary=("profile_form",)), [1500.0], 1,
                             model=model, seed=1)
    lste = run_ltca(pair, st.error_set(0), [1500.0], model.replace(cycle=1)).lste.values[0]
    assert lste.size == 4
    c1 = np.sum(lste * np.exp(-2j * np.pi * np.arange(4) / 4)) / 4
    np.testing.assert_allclose(st.dataset.lste_mesh_harmonic.values[0, 0, :2],
                               [2 * abs(c1), abs(np.sum(lste * (-1.0) ** np.arange(4))) / 4], rtol=1e-12)


def test_lste_splits_into_its_mesh_periodic_part_and_the_rest(pair, tol, study):
    """Error-free and tooth-independent flanks repeat every mesh: nothing outside the mesh harmonics, and the
    mean mesh period is the whole signal. With pitch and runout the rest is what makes sidebands."""
    ds = study.dataset
    scale = float(ds.error_free_lste_peak_to_peak.max())
    assert float(ds.error_free_lste_non_mesh_rms.max()) < 1e-9 * scale
    np.testing.assert_allclose(ds.error_free_lste_mesh_peak_to_peak, ds.error_free_lste_peak_to_peak, rtol=1e-12)
    assert np.all(ds.lste_non_mesh_rms > 0.05 * ds.lste_peak_to_peak)  # per sample and torque
    assert np.all(ds.lste_mesh_peak_to_peak <= ds.lste_peak_to_peak * (1 + 1e-12))
    shape_only = ToleranceModel(tol.pinion, tol.wheel, vary=("profile_slope", "profile_form", "helix_slope"))
    one_mesh = run_tolerance_study(pair, shape_only, [300.0], 3, model=COARSE, seed=1).dataset
    assert one_mesh.attrs["mesh_periods"] == 1
    assert float(one_mesh.lste_non_mesh_rms.max()) < 1e-9 * float(one_mesh.lste_peak_to_peak.max())


def test_no_tolerance_is_the_error_free_pair(pair, tol):
    zero = ToleranceModel(tol.pinion.scaled(0.0), tol.wheel.scaled(0.0))
    ds = run_tolerance_study(pair, zero, [300.0], 4, model=COARSE.replace(cycle=2)).dataset
    for name in OUTPUTS:
        np.testing.assert_array_equal(ds[name].values, np.broadcast_to(ds[f"error_free_{name}"].values, (4, 1)))
    with pytest.raises(InputError, match="vary: a sensitivity needs a deviation that varies"):
        ToleranceStudy(ds).sensitivity()


def test_kinematic_limit_twice_the_tolerances_twice_the_ppte(pair, tol):
    """At 1 N m the loaded flanks barely deflect (P/k ~ 1e-8 m against a PPTE of tens of µm), the LSTE is the
    unloaded transmission error min ε, and ε is linear in the deviations: the same draws at twice the
    tolerances give twice the PPTE."""
    double = ToleranceModel(tol.pinion.scaled(2.0), tol.wheel.scaled(2.0))
    one = run_tolerance_study(pair, tol, [1.0], 4, model=COARSE, seed=7).dataset
    two = run_tolerance_study(pair, double, [1.0], 4, model=COARSE, seed=7).dataset
    ratio = two.lste_peak_to_peak.values / one.lste_peak_to_peak.values
    np.testing.assert_allclose(ratio, 2.0, rtol=2e-3)
    at_1500 = run_tolerance_study(pair, tol, [1500.0], 4, model=COARSE, seed=7).dataset
    assert np.all(np.abs(at_1500.lste_peak_to_peak.values / one.lste_peak_to_peak.values - 1) > 1e-3)


def test_helix_slope_drives_the_face_load_factor(pair, tol):
    """Only the helix slopes vary: both flanks' slopes add up to the mismatch across the face (material missing
    at the same face end on both adds clearance there), and the face load factor follows |mismatch|, not the
    difference of the slopes."""
    only = ToleranceModel(tol.pinion, tol.wheel, vary=("helix_slope",))
    st = run_tolerance_study(pair, only, [1500.0], 40, model=COARSE, seed=4)
    ds = st.dataset
    assert ds.attrs["mesh_periods"] == 1
    mismatch = ds.pinion_helix_slope.values + ds.wheel_helix_slope.values
    y = ds.face_load_factor.sel(torque=1500.0).values
    assert np.corrcoef(np.abs(mismatch), y)[0, 1] > 0.95
    assert abs(np.corrcoef(ds.pinion_helix_slope.values - ds.wheel_helix_slope.values, y)[0, 1]) < 0.5
    assert y.max() > 1.2 * float(ds.error_free_face_load_factor[0])


def test_variance_share_of_known_functions():
    """y = x1² exactly: x1 explains it all though the correlation is ~0; an independent x2 explains nothing."""
    rng = np.random.default_rng(0)
    n = 400
    x1, x2 = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    data = {name: (("sample", "torque"), (x1 ** 2)[:, None], {"units": "m"}) for name in OUTPUTS}
    data.update({f"error_free_{name}": (("torque",), [0.0], {"units": "m"}) for name in OUTPUTS})
    data["pinion_helix_slope"] = (("sample",), x1, {"units": "m"})
    data["wheel_helix_slope"] = (("sample",), x2, {"units": "m"})
    st = ToleranceStudy(xr.Dataset(data, coords={"sample": np.arange(n), "torque": [1.0]}))
    share = st.sensitivity().sel(output="lste_peak_to_peak", torque=1.0)
    assert abs(np.corrcoef(x1, x1 ** 2)[0, 1]) < 0.1
    assert float(share.sel(input="pinion_helix_slope")) > 0.98
    assert float(share.sel(input="wheel_helix_slope")) < 0.05


def test_summary_and_table(study):
    ds = study.dataset
    rows = study.summary()
    assert len(rows) == len(OUTPUTS) * len(TORQUES)
    r = next(r for r in rows if r["output"] == "lste_peak_to_peak" and r["torque [N m]"] == 300.0)
    x = ds.lste_peak_to_peak.sel(torque=300.0).values
    assert r["p50"] == pytest.approx(np.median(x)) and r["p95"] == pytest.approx(np.quantile(x, 0.95))
    assert r["std error of mean"] == pytest.approx(x.std(ddof=1) / math.sqrt(x.size))
    assert r["units"] == "m" and r["error-free"] == float(ds.error_free_lste_peak_to_peak.sel(torque=300.0))
    table = study.to_pandas()
    assert len(table) == 12 * len(TORQUES) and "lste_peak_to_peak [m]" in table
    for name, value in ds.data_vars.items():
        assert "units" in value.attrs, name


def test_progress_and_estimate(pair, tol):
    seen, said = [], []
    run_tolerance_study(pair, tol, [300.0], 5, model=COARSE, block=2, progress=lambda d, t: seen.append((d, t)),
                        announce=said.append)
    assert seen == [(1, 5), (3, 5), (5, 5)]  # sample 0 is solved first, for the estimate
    assert said[0]["samples"] == 5 and said[0]["positions"] == 160 and said[0]["workers"] == 1
    assert 0 < said[0]["seconds_per_sample"] < 10 and said[0]["seconds"] == pytest.approx(
        4 * said[0]["seconds_per_sample"])


def test_two_dask_workers_give_the_same_dataset(pair, tol, study):
    pytest.importorskip("distributed")
    two = run_tolerance_study(pair, tol, TORQUES, 12, model=COARSE, seed=2, workers=2, block=5).dataset
    for name in list(OUTPUTS) + ["lste_mesh_harmonic", "pinion_pitch_offset"]:
        np.testing.assert_array_equal(two[name].values, study.dataset[name].values, err_msg=name)
    assert two.attrs["workers"] == 2


def _count_grids():
    """From now on, count in this process the contact grids built (`contact.grid.contact_grid`, which
    `StudyGrid.built` calls to build a grid); the count so far."""
    from helixdyn.contact import grid
    if not hasattr(grid.contact_grid, "calls"):
        real = grid.contact_grid

        def counted(*args, **kwargs):
            counted.calls += 1
            return real(*args, **kwargs)

        counted.calls = 0
        grid.contact_grid = counted
    return grid.contact_grid.calls


def test_workers_receive_the_built_grid(pair, tol, study, monkeypatch):
    """The grid, compliance and λ are built once, in this process, and travel built: two workers of a local
    cluster (forked from the fork server) solve every block without building a grid themselves, and give the
    samples of one process bit for bit."""
    pytest.importorskip("distributed")
    from helixdyn.contact import grid
    from helixdyn.dynamics.parallel import close, connect
    real, built = grid.contact_grid, []
    monkeypatch.setattr(grid, "contact_grid", lambda *a, **k: built.append(a) or real(*a, **k))
    client, cluster = connect(2)
    try:
        assert set(client.run(_count_grids).values()) == {0}
        two = run_tolerance_study(pair, tol, TORQUES, 12, model=COARSE, seed=2, scheduler=cluster.scheduler_address,
                                  block=3).dataset
        in_workers = client.run(_count_grids)
    finally:
        close(client, cluster)
    assert len(built) == 1
    assert len(in_workers) == 2 and set(in_workers.values()) == {0}
    for name in list(OUTPUTS) + ["lste_mesh_harmonic"]:
        np.testing.assert_array_equal(two[name].values, study.dataset[name].values, err_msg=name)


def test_bad_arguments(pair, tol):
    with pytest.raises(InputError, match="tolerances: must be a ToleranceModel"):
        run_tolerance_study(pair, {"grade": 6}, [300.0], 2)
    with pytest.raises(InputError, match="torques"):
        run_tolerance_study(pair, tol, [-5.0], 2, model=COARSE)
    with pytest.raises(InputError, match="workers"):
        run_tolerance_study(pair, tol, [300.0], 2, model=COARSE, workers=0)
    with pytest.raises(InputError, match="block"):
        run_tolerance_study(pair, tol, [300.0], 2, model=COARSE, block=0)


def test_threaded_workers_give_the_same_dataset(pair, tol, study):
    """A worker with two threads runs two blocks at once on the one grid it holds: each sample's separation must
    stay its own (a shared, mutated ε gave samples each other's flanks)."""
    pytest.importorskip("distributed")
    from distributed import LocalCluster
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        threaded = run_tolerance_study(pair, tol, TORQUES, 12, model=COARSE, seed=2, block=1,
                                       scheduler=cluster.scheduler_address).dataset
    for name in OUTPUTS:
        np.testing.assert_array_equal(threaded[name].values, study.dataset[name].values, err_msg=name)
