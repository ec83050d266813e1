"""The shipped example measured pair (yuan2018 synthesised from the paper's §4 deviations plus noise): the files
are what the generator writes; the LTCA of the pair as measured reproduces the shape-based LTCA within the
noise (bounded by the flank difference at every position); its inspection matches the shapes' closed-form ISO
values within the noise; the report shows both."""
import math

import numpy as np
import pytest

from helixdyn.case import load_case
from helixdyn.gear.inspection import trace_deviations
from helixdyn.measurement import example_measurement, inspect_measurement, read_measurement
from helixdyn.measurement.example import NOISE, write_example


def test_the_shipped_files_are_what_the_generator_writes(tmp_path):
    written = write_example(tmp_path, load_case("yuan2018").pair)
    shipped = example_measurement("pinion").parent
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted(p.name for p in shipped.iterdir() if p.name.startswith("yuan2018-"))
    for name in names:
        assert (tmp_path / name).read_bytes() == (shipped / name).read_bytes(), name
    assert set(written) == {"pinion", "wheel"}


def test_measured_pair_reproduces_the_shapes_within_the_noise(both):
    """At every position |ΔLSTE| <= max |Δε| (monotone contact problem); the flank difference is measurement
    noise (a few σ of 0.25-0.3 µm); PPTE, LCME and mean k_m agree to well within it."""
    a, b = both["measured"], both["shapes"]
    assert a.attrs["mesh_periods"] == b.attrs["mesh_periods"] == 20
    deps = np.abs(a.separation.values - b.separation.values)
    worst_eps = np.nanmax(deps)
    assert 0.3e-6 < worst_eps < 8 * NOISE["flank"]
    per_position = np.nanmax(deps.reshape(deps.shape[0], -1), axis=1)
    for t in (300, 2500):
        dl = np.abs(a.lste.sel(torque=t).values - b.lste.sel(torque=t).values)
        assert np.all(dl <= per_position * (1 + 1e-9) + 1e-15)
        assert abs(np.ptp(a.lste.sel(torque=t).values) - np.ptp(b.lste.sel(torque=t).values)) < 1e-6
        assert abs(np.ptp(a.lcme.sel(torque=t).values) - np.ptp(b.lcme.sel(torque=t).values)) < 1e-6
        km_a, km_b = float(a.mesh_stiffness.sel(torque=t).mean()), float(b.mesh_stiffness.sel(torque=t).mean())
        assert km_a == pytest.approx(km_b, rel=5e-3)
    assert "measured flanks from" in a.attrs["pinion_measured_flanks"]


def test_example_inspection_matches_the_shapes_within_the_noise(measured_case):
    """Drive flank of the measured pinion: F_α, f_fα, f_Hα of the parabola 8.903/cos β_b µm (transverse) over
    L_α and F_β, f_Hβ of the helix line, within twice the largest noise; F_p of the pitch sinusoid plus the
    alternating pitch within the pitch noise; F_r = 2 A cos α_t of the eccentricity within the runout noise."""
    pair = measured_case.pair
    m = read_measurement(example_measurement("pinion"))
    result = inspect_measurement(m)
    cb = math.cos(pair.base_helix_angle)
    (a, b), (c, d) = result.ranges["profile"], result.ranges["helix"]
    start, g = pair.pinion_roll_start, pair.path_length
    x = np.linspace(a, b, 2001)
    shape = -8.903e-6 / cb * (2 * (x - start) / g - 1) ** 2  # material added = −ε
    ref = trace_deviations(x, shape, a, b)
    y = np.linspace(c, d, 2001)
    ref_h = trace_deviations(y, -8.903e-6 / cb * (y / pair.face_width - 0.5), c, d)
    tol = 2 * 4 * NOISE["flank"]
    for r in result.teeth:
        if r["flank"] != "drive":
            continue
        want = ref if r["kind"] == "profile" else ref_h
        for q in ("total", "form", "slope"):
            assert r[q] == pytest.approx(want[q], abs=tol), (r["tooth"], r["kind"], q)
    k = np.arange(20)
    alpha_t = pair.transverse_pressure_angle
    flank = -(20.20e-6 * np.sin(2 * np.pi * k / 20) + 4.452e-6 / (math.cos(alpha_t) * cb) * (-1.0) ** k)
    assert result.pitch["drive"]["total"] == pytest.approx(np.ptp(flank), abs=8 * NOISE["pitch"])
    assert result.runout == pytest.approx(2 * 20.20e-6 * math.cos(alpha_t), abs=8 * NOISE["runout"])
    grade, what = result.grade()
    assert grade == 8 and what == "f_p (drive)"


def test_the_report_shows_measured_and_shapes(measured_case, both):
    """The study report's parts: the comparison of the sets (each set's numbers, their differences, the bound),
    the inspection of both measured gears, the measured flanks among the errors of the case section."""
    from helixdyn.report.html import Document
    from helixdyn.report.measurement_part import comparison_part, comparison_rows, inspection_part
    from helixdyn.report.sections import error_rows
    from helixdyn.report.study import Stage, Study, StudyOptions, check_options
    options = check_options(measured_case, StudyOptions(torques=(300, 2500), tolerance_samples=0))
    study = Study(measured_case, options, ltca_sets=("measured", "shapes"), dynamics_set="measured",
                  sweep_set="measured", system_set="measured",
                  stages={f"ltca:{n}": Stage(f"ltca:{n}", result=ds) for n, ds in both.items()})
    doc = Document("test")
    section = doc.section("ltca", "LTCA")
    strict = lambda sec, what, function, ident=None: function(sec)  # noqa: E731 - a failure fails the test
    inspection_part(section, study, strict)
    comparison_part(section, study, strict)
    html = doc.html()
    for ident in ("measured-vs-shapes-table", "fig-measured-vs-shapes", "inspection-yuan2018-pinion",
                  "inspection-yuan2018-wheel", "fig-inspection-yuan2018-pinion"):
        assert f'id="{ident}"' in html, ident
    rows = comparison_rows(study)
    diff = [r for r in rows if r["flanks"] == "difference"]
    assert len(diff) == 2 and all(r["max |ΔLSTE| [µm]"] <= r["max |Δε| [µm]"] for r in diff)
    measured = [r for r in error_rows(measured_case, ["measured"]) if r["component"] == "measured flanks"]
    assert [r["gear"] for r in measured] == ["pinion", "wheel"]
    assert "yuan2018-pinion.toml (drive flank; profile measured on 4 of 20 teeth" in measured[0]["notes"]


def test_dynamics_and_sweep_run_on_the_gears_as_measured(measured_case):
    """The measured set is an error set like any other: dynamics and a sweep of the measured pair give the RMS
    DTE of its shapes within 2 % (the noise: 0.6 % measured), coarse grid (8 positions per mesh, 12 points)."""
    from helixdyn.dynamics.run import run_dynamics
    from helixdyn.dynamics.sweep import run_sweep
    case = measured_case.with_settings(positions_per_mesh=8, points_per_line=12)
    dyn = {n: run_dynamics(case, speed_rpm=5000, torques=[2500], errors=n) for n in ("measured", "shapes")}
    a, b = (float(dyn[n].dte_rms.values.ravel()[0]) for n in ("measured", "shapes"))
    assert a == pytest.approx(b, rel=0.02) and a != b
    assert dyn["measured"].attrs["error_set"] == "measured"
    sweep = {n: run_sweep(case, [2000, 6000], [2500], errors=n, workers=1).rms_dte.values.ravel()
             for n in ("measured", "shapes")}
    np.testing.assert_allclose(sweep["measured"], sweep["shapes"], rtol=0.02)


def test_the_measured_case_is_the_paper_case_but_for_its_errors():
    """yuan2018_measured is yuan2018 with measured and shape-based error sets: its pair, gears, LTCA settings and
    system are the paper case's table for table (a change to one that misses the other fails here), and its
    shapes are the paper's short- and long-term sets together."""
    import tomllib
    from importlib import resources

    from helixdyn.case import load_case
    read = lambda name: tomllib.loads(resources.files("helixdyn.cases").joinpath(f"{name}.toml").read_text())  # noqa: E731
    paper, measured = read("yuan2018"), read("yuan2018_measured")
    for key in sorted(set(paper) | set(measured)):
        if key in ("case", "errors", "design"):
            continue
        a, b = dict(paper.get(key, {})), dict(measured.get(key, {}))
        if key == "ltca":
            a.pop("errors"), b.pop("errors")
        if key == "dynamics":  # the same operating points; the error sets they name are each case's own
            for name in ("errors", "sweep_errors"):
                a.pop(name, None), b.pop(name, None)
        assert a == b, key
    p, m = load_case("yuan2018"), load_case("yuan2018_measured")
    assert m.pair == p.pair
    short, long_, shapes = p.errors("short").pinion, p.errors("long").pinion, m.errors("shapes").pinion
    assert (shapes.profile, shapes.helix, shapes.pitch) == (short.profile, short.helix, short.pitch)
    assert shapes.accumulated_pitch == long_.accumulated_pitch


@pytest.mark.slow
def test_the_comparison_is_converged_on_the_case_grid(measured_case, both):
    """Refining the grid (64 positions per mesh and 80 points per line against the case's 32 and 40) moves
    PPTE by < 0.05 µm, LCME p-p by < 0.2 µm and mean k_m by < 0.1 % for either set, and the measured pair stays
    within the noise of its shapes there too (|ΔLSTE| <= max |Δε| at every position, |ΔPPTE| < 2σ)."""
    from helixdyn.pipeline import run_ltca
    fine_case = measured_case.with_settings(positions_per_mesh=64, points_per_line=80)
    fine = {n: run_ltca(fine_case, torques=[300, 2500], errors=n) for n in ("measured", "shapes")}
    for name in ("measured", "shapes"):
        for t in (300, 2500):
            a, b = both[name].sel(torque=t), fine[name].sel(torque=t)
            assert abs(np.ptp(a.lste.values) - np.ptp(b.lste.values)) < 0.05e-6, (name, t)
            assert abs(np.ptp(a.lcme.values) - np.ptp(b.lcme.values)) < 0.2e-6, (name, t)
            assert float(a.mesh_stiffness.mean()) == pytest.approx(float(b.mesh_stiffness.mean()), rel=1e-3)
    a, b = fine["measured"], fine["shapes"]
    deps = np.abs(a.separation.values - b.separation.values)
    per_position = np.nanmax(deps.reshape(deps.shape[0], -1), axis=1)
    for t in (300, 2500):
        dl = np.abs(a.lste.sel(torque=t).values - b.lste.sel(torque=t).values)
        assert np.all(dl <= per_position * (1 + 1e-9) + 1e-15)
        assert abs(np.ptp(a.lste.sel(torque=t).values) - np.ptp(b.lste.sel(torque=t).values)) < 2 * NOISE["flank"]
