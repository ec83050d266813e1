"""Alignment of a measurement to the model: profile positions (roll length, roll angle, diameter) to u, face to v,
the sign (material added in the file, ε > 0 material missing in the model) checked by what the LTCA does with
it, the pitch sign of the pinion's and the wheel's loaded flanks, tooth numbering and mounting options, and the
flanks of unmeasured teeth (mean or interpolated)."""
import math

import numpy as np
import pytest

from helixdyn.contact.grid import contact_grid, positions
from helixdyn.contact.model import LtcaModel
from helixdyn.errors import InputError
from helixdyn.gear.deviations import ErrorSet, GearErrors, profile_roll_range, separation
from helixdyn.gear.geometry import Gear, GearPair
from helixdyn.measurement import Measurement, Pitch, Trace, measured_flanks
from helixdyn.measurement.export import gear_data
from helixdyn.pipeline import run_ltca

UM = 1e-6


def _measurement(pair, gear="pinion", profile=(), helix=(), pitch=None, **kw):
    m = Measurement(gear=gear_data(pair, gear), source="test.toml", **kw)
    m.profile, m.helix = list(profile), list(helix)
    if pitch is not None:
        m.pitch = {"drive": Pitch("drive", cumulative=np.asarray(pitch, float))}
    return m


def _roll(pair, gear, u):
    start, end = profile_roll_range(pair, gear)
    return start + np.asarray(u) * (end - start)


def test_profile_positions_in_any_form_give_the_same_u(pair, write_measurement_files):
    """A trace by roll length, by roll angle (L / r_b) or by diameter (2 √(r_b² + L²)) in the file is the same
    flank; u = (L − L_A) / g_α and ε = −deviation cos β_b relative to the trace at the pitch diameter."""
    from helixdyn.measurement import read_measurement
    rb = pair.base_radius(pair.pinion)
    roll = _roll(pair, "pinion", np.linspace(-0.05, 1.0, 30))
    dev = 3 * UM * np.sin(7 * roll / roll[-1])
    columns = {"roll_length_mm": roll * 1e3, "roll_angle_deg": np.degrees(roll / rb),
               "diameter_mm": 2e3 * np.sqrt(rb**2 + roll**2)}
    u = np.linspace(0, 1, 57)
    got = []
    for name, x in columns.items():
        rows = "".join(f"0,drive,{float(a)!r},{float(d) * 1e6!r}\n" for a, d in zip(x, dev))
        text = f"tooth,flank,{name},deviation_um\n" + rows
        m = read_measurement(write_measurement_files({"profile": text}, name=name))
        got.append(measured_flanks(m, pair, "pinion").separation(np.zeros(57, int), u, 0.5))
    np.testing.assert_allclose(got[1], got[0], rtol=0, atol=1e-19)
    np.testing.assert_allclose(got[2], got[0], rtol=0, atol=1e-19)
    start = profile_roll_range(pair, "pinion")[0]
    up = (math.sqrt(pair.reference_radius(pair.pinion) ** 2 - rb**2) - start) / pair.path_length
    trace_u = (roll - start) / pair.path_length
    expected = -(np.interp(u, trace_u, dev) - np.interp(up, trace_u, dev)) * math.cos(pair.base_helix_angle)
    np.testing.assert_allclose(got[0], expected, rtol=1e-12, atol=1e-20)


def test_material_added_at_the_tip_touches_first(pair):
    """+5 µm material added over the pinion's upper flank (measuring convention) must make ε smaller there
    (ε = −5 cos β_b µm relative to the rest) and move the light-load contact pattern towards the tip."""
    roll = _roll(pair, "pinion", np.linspace(0, 1, 41))
    u = np.linspace(0, 1, 41)
    dev = np.where(u > 0.7, 5 * UM * (u - 0.7) / 0.3, 0.0)
    m = _measurement(pair, profile=[Trace(k, "drive", roll, dev) for k in range(pair.pinion.teeth)])
    es = ErrorSet(pinion=GearErrors(flanks=measured_flanks(m, pair, "pinion")))
    grid = contact_grid(pair, positions(pair, 16, 1), 20)
    eps = separation(pair, grid, es)
    uu = (grid.pinion_roll - profile_roll_range(pair, "pinion")[0]) / pair.path_length
    tip, root = grid.active & (uu > 0.95), grid.active & (uu < 0.5)
    assert eps[tip].max() < eps[root].min() - 3.5 * UM * math.cos(pair.base_helix_angle)
    model = LtcaModel(positions_per_mesh=16, points_per_line=20)
    plain, proud = run_ltca(pair, ErrorSet(), [100], model), run_ltca(pair, es, [100], model)

    def tip_share(ds):
        load = ds.point_load.sel(torque=100).values
        return load[tip].sum() / load.sum()
    assert tip_share(proud) > 2 * tip_share(plain)


UNLIKE = GearPair(Gear(17, "left", profile_shift=0.2), Gear(43, "right"), 4e-3, math.radians(20), math.radians(15),
                  30e-3)


@pytest.mark.parametrize("which", ["paper", "unlike"])
@pytest.mark.parametrize("gear, numbering, sign", [("pinion", "mesh", 1), ("wheel", "mesh", -1),
                                                   ("pinion", "reverse", -1), ("wheel", "reverse", 1)])
def test_cumulative_pitch_sign_follows_the_loaded_flank(pair, which, gear, numbering, sign):
    """Tooth 3 further along the numbering by P: the pinion's loaded flank (facing its rotation, against the
    mesh order) loses material, ε_3 = +P cos α_t cos β_b; the wheel's (facing the other way) gains it; a file
    numbered against the mesh order turns both round (the paper's pair and a 17/43 pair with a left-hand
    pinion, whose teeth cannot be swapped unnoticed)."""
    pair = pair if which == "paper" else UNLIKE
    z = getattr(pair, gear).teeth
    p = np.zeros(z)
    file_tooth = 3 if numbering == "mesh" else (-3) % z
    p[file_tooth] = 6 * UM
    m = _measurement(pair, gear, pitch=p)
    f = measured_flanks(m, pair, gear, numbering=numbering)
    expected = np.zeros(z)
    expected[3] = sign * 6 * UM * math.cos(pair.transverse_pressure_angle) * math.cos(pair.base_helix_angle)
    np.testing.assert_allclose(f.offset, expected, rtol=1e-14, atol=1e-22)


def test_a_pinion_tooth_further_along_carries_less_load(pair):
    """The pitch sign by its effect: pinion tooth 3 trailing by 8 µm (cumulative pitch, mesh order) meets later,
    so the lines of tooth 3 carry less than the others at the same phase; the wheel's tooth 3 trailing meets
    earlier and carries more."""
    model = LtcaModel(positions_per_mesh=8, points_per_line=12, cycle="20")
    for gear, more in (("pinion", False), ("wheel", True)):
        p = np.zeros(20)
        p[3] = 8 * UM
        es = ErrorSet(**{gear: GearErrors(flanks=measured_flanks(_measurement(pair, gear, pitch=p), pair, gear))})
        ds = run_ltca(pair, es, [500], model)
        load = ds.point_load.sel(torque=500).sum("face")
        tooth = ds.pinion_tooth if gear == "pinion" else ds.wheel_tooth
        on3 = float(load.where(tooth == 3).sum()) / 1
        on5 = float(load.where(tooth == 5).sum())
        assert (on3 > 1.05 * on5) if more else (on3 < 0.95 * on5)


def test_first_tooth_and_reference_face_and_flank_names(pair):
    face = np.linspace(0, pair.face_width, 21)
    helix = [Trace(7, "left", face, 4 * UM * face / pair.face_width), Trace(7, "right", face, 0 * face)]
    m = _measurement(pair, helix=helix)
    with pytest.raises(InputError, match="left/right: say which one"):
        measured_flanks(m, pair, "pinion")
    f = measured_flanks(m, pair, "pinion", drive_flank="left", first_tooth=7)
    v = np.array([0.0, 1.0])
    np.testing.assert_allclose(f.separation(np.array([0, 0]), 0.5, v) - f.separation(0, 0.5, 0.5),
                               np.array([2, -2]) * UM * math.cos(pair.base_helix_angle), rtol=1e-12)
    flipped = measured_flanks(m, pair, "pinion", drive_flank="left", first_tooth=7, reference_face="II")
    np.testing.assert_allclose(flipped.separation(np.array([0, 0]), 0.5, v),
                               f.separation(np.array([0, 0]), 0.5, v[::-1]), rtol=1e-12)
    assert measured_flanks(m, pair, "pinion", drive_flank="right").separation(0, 0.5, v).max() == 0
    with pytest.raises(InputError, match="first_tooth"):
        measured_flanks(m, pair, "pinion", drive_flank="left", first_tooth=20)


@pytest.mark.parametrize("unmeasured", ["mean", "interpolate"])
def test_unmeasured_teeth_get_the_mean_or_the_interpolated_flank(pair, unmeasured):
    """Slopes s0 on tooth 0 and s10 on tooth 10: `mean` gives every other tooth (s0 + s10)/2; `interpolate` gives
    tooth k between them (1 − k/10) s0 + k/10 s10, and tooth 15 (between 10 and 20 ≡ 0) the mean."""
    roll = _roll(pair, "pinion", [0.0, 1.0])
    s0, s10 = 2 * UM, 6 * UM
    m = _measurement(pair, profile=[Trace(0, "drive", roll, np.array([0, s0])),
                                    Trace(10, "drive", roll, np.array([0, s10]))])
    f = measured_flanks(m, pair, "pinion", unmeasured=unmeasured)
    cb = math.cos(pair.base_helix_angle)
    slope = -(f.separation(np.arange(20), 1.0, 0.5) - f.separation(np.arange(20), 0.0, 0.5)) / cb
    k = np.arange(20)
    if unmeasured == "mean":
        expected = np.where(k == 0, s0, np.where(k == 10, s10, 0.5 * (s0 + s10)))
    else:
        w = np.where(k <= 10, k / 10, (20 - k) / 10)
        expected = (1 - w) * s0 + w * s10
    np.testing.assert_allclose(slope, expected, rtol=1e-12)
    assert unmeasured.split("e")[0] in f.note or "interpolated" in f.note


def test_the_measured_gear_must_be_the_cases(pair):
    m = _measurement(pair, pitch=np.zeros(20))
    with pytest.raises(InputError, match="left-hand"):
        measured_flanks(m, pair, "wheel")  # the pinion's measurement (right hand) for the left-hand wheel
    other = gear_data(pair, "pinion").__dict__ | {"teeth": 21}
    with pytest.raises(InputError, match="21 teeth, the case's pinion 20"):
        measured_flanks(Measurement(gear=type(m.gear)(**other), source="x.toml"), pair, "pinion")
    wide = gear_data(pair, "pinion").__dict__ | {"face_width": 0.07}
    with pytest.raises(InputError, match=r"face_width_mm: the measurement says 70 mm, the case's pair 60 mm"):
        measured_flanks(Measurement(gear=type(m.gear)(**wide), source="x.toml"), pair, "pinion")
