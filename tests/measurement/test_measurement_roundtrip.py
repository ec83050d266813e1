"""Export and re-import: a model error set written in the measurement format and read back gives the same flanks
and the same LTCA (to 1e-12), on the paper's pair and on an unlike pair (z 17/43, left-hand pinion, narrow face);
curved shapes come back within their stated interpolation error; the file itself round-trips."""
import math
from pathlib import Path

import numpy as np
import pytest

from helixdyn.contact.grid import contact_grid, positions
from helixdyn.contact.model import LtcaModel
from helixdyn.errors import InputError
from helixdyn.gear.deviations import Component, ErrorSet, GearErrors, separation
from helixdyn.gear.geometry import Gear, GearPair
from helixdyn.measurement import (
    example_measurement,
    measured_error_set,
    measurement_from_errors,
    read_measurement,
    write_error_set,
    write_measurement,
)
from helixdyn.pipeline import run_ltca
from helixdyn.tolerance import ToleranceModel
from helixdyn.tolerance.sampling import sample_error_sets

UNLIKE = GearPair(Gear(17, "left", profile_shift=0.2), Gear(43, "right"), 4e-3, math.radians(20), math.radians(15),
                  30e-3)


def _round_trip(pair, errors, folder, points=201):
    out = write_error_set(pair, errors, folder, points=points)
    return measured_error_set(pair, out["pinion"], out["wheel"], name=errors.name, misalignment=errors.misalignment)


@pytest.mark.parametrize("which", ["paper", "unlike"])
def test_a_tolerance_draw_round_trips_to_the_same_ltca(case, tmp_path, which):
    """A grade-6 draw (slope + form tables, cumulative pitch, long-term sinusoid, misalignment) exported and read
    back: ε equal to 1e-18 m on the grid, k_m, LSTE, LCME equal to 1e-12 (relative to their largest value)."""
    pair = case.pair if which == "paper" else UNLIKE
    tol = ToleranceModel.from_grades(pair, 6, in_plane_misalignment=5e-6, out_of_plane_misalignment=5e-6)
    drawn = sample_error_sets(pair, tol, 1, seed=4)[0].errors
    assert drawn.pinion.profile.shape == "table" and drawn.wheel.pitch is not None
    back = _round_trip(pair, drawn, tmp_path)
    grid = contact_grid(pair, positions(pair, 16, 6), 16)
    a, b = separation(pair, grid, drawn), separation(pair, grid, back)
    assert np.abs(a - b)[grid.active].max() < 1e-18
    model = LtcaModel(positions_per_mesh=8, points_per_line=16, cycle="6")
    ra, rb = run_ltca(pair, drawn, [500], model), run_ltca(pair, back, [500], model)
    for var in ("lste", "mesh_stiffness", "lcme"):
        scale = np.abs(ra[var].values).max()
        assert np.abs(ra[var].values - rb[var].values).max() <= 1e-12 * scale, var



@pytest.mark.parametrize("unmeasured", ["mean", "interpolate"])
def test_a_measured_set_round_trips_to_the_same_ltca(measured_case, tmp_path, unmeasured):
    """The shipped measured pair (pinion traces on 4 of 20 teeth, wheel topographies on 2, pitch of every tooth)
    exported and read back: every tooth's flank is piecewise linear between written positions, so ε agrees to
    1e-18 m over the hunting cycle and k_m, LSTE, LCME to 1e-12 (relative to their largest value)."""
    from helixdyn.measurement import measured_flanks
    pair = measured_case.pair
    es = measured_case.errors("measured")
    if unmeasured == "interpolate":
        from dataclasses import replace
        flanks = {g: measured_flanks(read_measurement(example_measurement(g)), pair, g, unmeasured=unmeasured)
                  for g in ("pinion", "wheel")}
        es = replace(es, **{g: replace(getattr(es, g), flanks=flanks[g]) for g in flanks})
    back = _round_trip(pair, es, tmp_path)
    grid = contact_grid(pair, positions(pair, 16, 20), 16)
    a, b = separation(pair, grid, es), separation(pair, grid, back)
    assert np.abs(a)[grid.active].max() > 10e-6  # the flanks are not trivial
    assert np.abs(a - b)[grid.active].max() < 1e-18
    model = LtcaModel(positions_per_mesh=8, points_per_line=16, cycle="auto")
    ra, rb = run_ltca(pair, es, [500], model), run_ltca(pair, back, [500], model)
    assert ra.attrs["mesh_periods"] == rb.attrs["mesh_periods"] == 20
    for var in ("lste", "mesh_stiffness", "lcme"):
        scale = np.abs(ra[var].values).max()
        assert np.abs(ra[var].values - rb[var].values).max() <= 1e-12 * scale, var

def test_the_snippet_names_the_files_and_the_misalignment(case, tmp_path):
    drawn = sample_error_sets(case.pair, ToleranceModel.from_grades(case.pair, 6, in_plane_misalignment=4e-6,
                                                                   vary=("misalignment", "pitch")), 1, seed=2)[0].errors
    out = write_error_set(case.pair, drawn, tmp_path)
    text = Path(out["errors"]).read_text()
    assert 'pinion.measurement = { file = "sample-0-pinion.toml" }' in text
    assert f"in_plane_um = {drawn.misalignment.in_plane * 1e6!r}" in text
    import tomllib
    assert tomllib.loads(text)["errors"]["sample-0"]["wheel"]["measurement"]["file"] == "sample-0-wheel.toml"


@pytest.mark.parametrize("points", [101, 401])
def test_curved_shapes_come_back_within_their_interpolation_error(case, tmp_path, points):
    """The parabolic profile A(2u−1)² is written at N points and read back piecewise linear: the largest error is
    A/(N−1)² (midway between two points, h²/8 × its curvature 8A); the linear helix and the pitch are exact."""
    short = case.errors("short")
    back = _round_trip(case.pair, short, tmp_path, points)
    grid = contact_grid(case.pair, positions(case.pair, 32, 2), 40)
    err = np.abs(separation(case.pair, grid, short) - separation(case.pair, grid, back))[grid.active].max()
    bound = 8.903e-6 / (points - 1) ** 2
    assert 0.5 * bound < err <= bound * (1 + 1e-6)
    crowned = ErrorSet(pinion=GearErrors(crowning=Component("", 6e-6), tip_relief=Component("linear", 10e-6,
                                                                                             length=4e-3)))
    back = _round_trip(case.pair, crowned, tmp_path, points)
    err = np.abs(separation(case.pair, grid, crowned) - separation(case.pair, grid, back))[grid.active].max()
    assert err <= 6e-6 / (points - 1) ** 2 * (1 + 1e-6)  # the relief's kink is a written position: exact


def test_runout_has_no_per_tooth_form(case):
    with pytest.raises(InputError, match="runout moves the whole gear"):
        measurement_from_errors(case.pair, GearErrors(runout=Component("", 10e-6)), "pinion")


def test_the_files_round_trip(tmp_path):
    """Every value of the shipped example survives write and read to 1e-15 (15 significant digits)."""
    m = read_measurement(example_measurement("pinion"))
    back = read_measurement(write_measurement(m, tmp_path / "copy.toml"))
    assert back.gear == m.gear and back.flanks == m.flanks
    for a, b in zip(m.profile + m.helix, back.profile + back.helix):
        assert (a.tooth, a.flank) == (b.tooth, b.flank)
        np.testing.assert_allclose(b.position, a.position, rtol=1e-15)
        np.testing.assert_allclose(b.deviation, a.deviation, rtol=1e-14, atol=1e-21)
    for flank in m.pitch:
        np.testing.assert_allclose(back.pitch[flank].cumulative, m.pitch[flank].cumulative, rtol=1e-14, atol=1e-21)
    np.testing.assert_allclose(back.runout, m.runout, rtol=1e-14)
    w = read_measurement(example_measurement("wheel"))
    wb = read_measurement(write_measurement(w, tmp_path / "wheel.toml"))
    for a, b in zip(w.topography, wb.topography):
        np.testing.assert_allclose(b.deviation, a.deviation, rtol=1e-14, atol=1e-21)
        np.testing.assert_allclose(b.roll, a.roll, rtol=1e-15)
