"""Case files: `load_case`, `parse_case` — validation messages name the field and the value, SI conversion,
TOML round trip, the built-in paper case."""
import copy
import math
import tomllib

import pytest

from helixdyn.case import load_case, parse_case
from helixdyn.errors import InputError

MINIMAL = """\
[case]
name = "shifted"

[pair]
normal_module_mm = 4
normal_pressure_angle_deg = 20
helix_angle_deg = 15
face_width_mm = 40

[pinion]
teeth = 17
hand = "right"
profile_shift = 0.3

[wheel]
teeth = 53
hand = "left"
profile_shift = -0.1

[ltca]
torques_Nm = [50, 200]
errors = "mine"

[errors.mine.pinion]
profile = { shape = "parabolic", amplitude_um = 3 }
pitch = { shape = "alternating", amplitude_um = 2, direction = "reference" }
"""


def raw():
    return tomllib.loads(MINIMAL)


def test_toml_round_trip(tmp_path):
    """Written to disk and loaded back: values arrive in SI and equal the in-memory parse of the same text."""
    path = tmp_path / "shifted.toml"
    path.write_text(MINIMAL, encoding="utf-8")
    case = load_case(path)
    p = case.pair
    assert case.name == "shifted"
    assert p.normal_module == pytest.approx(4e-3, rel=1e-15)
    assert p.helix_angle == pytest.approx(math.radians(15), rel=1e-15)
    assert p.normal_pressure_angle == pytest.approx(math.radians(20), rel=1e-15)
    assert p.face_width == pytest.approx(40e-3, rel=1e-15)
    assert (p.pinion.teeth, p.wheel.teeth) == (17, 53)
    assert (p.pinion.profile_shift, p.wheel.profile_shift) == (0.3, -0.1)
    assert p.pinion.dedendum_coefficient == pytest.approx(1.25)  # default bottom clearance 0.25
    assert case.torques() == (50.0, 200.0)
    es = case.errors()
    assert es.pinion.profile.amplitude == pytest.approx(3e-6, rel=1e-15)
    assert es.pinion.pitch.direction == "reference"
    # same content parsed from memory gives the same pair and settings
    again = parse_case(raw(), str(path))
    assert again.pair == case.pair and again.ltca == case.ltca
    assert again.errors() == case.errors()


def test_builtin_paper_case():
    """Table 1 of the paper in SI; error sets short and long; torque lists of Figs. 5–7 and 11–13/15."""
    case = load_case("yuan2018")
    p = case.pair
    assert (p.pinion.teeth, p.wheel.teeth) == (20, 20)
    assert p.normal_module == pytest.approx(10e-3) and p.face_width == pytest.approx(60e-3)
    assert (p.pinion.hand, p.wheel.hand) == ("right", "left")  # the paper's +25° / −25°
    assert set(case.error_sets) >= {"none", "short", "long"}
    assert case.torques("short") == (100, 300, 500, 1000, 1500, 2000, 2500)
    assert case.torques("long") == (100, 200, 300, 400, 500, 600, 2500)


def test_unknown_key_suggests_the_closest_key():
    r = raw()
    r["pair"]["modul"] = r["pair"].pop("normal_module_mm")
    with pytest.raises(InputError, match=r"pair\.modul.*did you mean 'normal_module_mm'"):
        parse_case(r)


@pytest.mark.parametrize("table, key, value, field", [
    ("pair", "normal_module_mm", 0, "pair.normal_module_mm"),
    ("pair", "normal_module_mm", -2, "pair.normal_module_mm"),
    ("pair", "face_width_mm", 0, "pair.face_width_mm"),
    ("pair", "face_width_mm", -40, "pair.face_width_mm"),
    ("pair", "helix_angle_deg", 45, "pair.helix_angle_deg"),
    ("pinion", "teeth", 3, "pinion.teeth"),
])
def test_out_of_range_values_name_field_and_value(table, key, value, field):
    r = raw()
    r[table][key] = value
    with pytest.raises(InputError) as info:
        parse_case(r)
    assert info.value.field == field
    assert str(info.value).startswith(field)
    assert f"got {value:g}" in str(info.value)


def test_negative_torque_names_field_and_value():
    r = raw()
    r["ltca"]["torques_Nm"] = [100, -5]
    with pytest.raises(InputError, match=r"ltca\.torques_Nm.*-5"):
        parse_case(r)


def test_unknown_builtin_case_name():
    with pytest.raises(InputError, match=r"yuan2019.*did you mean 'yuan2018'"):
        load_case("yuan2019")


@pytest.mark.parametrize("hands", [("right", "right"), ("left", "left"), ("spur", "left")])
def test_wrong_hand_combination(hands):
    """An external helical pair meshes only with opposite hands."""
    r = raw()
    r["pinion"]["hand"], r["wheel"]["hand"] = hands
    with pytest.raises(InputError) as info:
        parse_case(r)
    assert info.value.field == "wheel.hand"
    assert repr(hands[0]) in str(info.value) and repr(hands[1]) in str(info.value)


def test_zero_helix_angle_makes_a_spur_pair():
    r = raw()
    r["pair"]["helix_angle_deg"] = 0
    case = parse_case(r)
    assert (case.pair.pinion.hand, case.pair.wheel.hand) == ("spur", "spur")


def test_unknown_error_set_is_named():
    r = raw()
    r["ltca"]["errors"] = "mnie"
    with pytest.raises(InputError, match=r"ltca\.errors.*'mnie'.*did you mean 'mine'"):
        parse_case(r)


def test_pitch_list_needs_one_value_per_tooth():
    r = raw()
    r["errors"]["mine"]["pinion"]["pitch"] = {"shape": "list", "values_um": [1, 2, 3]}
    with pytest.raises(InputError, match=r"pitch\.values_um.*17.*got 3"):
        parse_case(r)


def test_geometry_errors_surface_as_case_errors():
    """ε_α < 1 (addendum 0.4) is caught at load time, not during the LTCA."""
    r = copy.deepcopy(raw())
    for g in ("pinion", "wheel"):
        r[g]["addendum_coefficient"] = 0.4
    with pytest.raises(InputError, match="contact ratio"):
        parse_case(r)


def test_random_pitch_from_iso_grade():
    """pitch random with a grade: amplitude f_pt of ISO 1328-1:1995 for this gear, measured on the reference
    circle (direction 'reference')."""
    from helixdyn.gear.iso1328 import tolerances_1995
    r = raw()
    r["errors"]["mine"]["pinion"]["pitch"] = {"shape": "random", "grade": 6, "seed": 1}
    case = parse_case(r)
    pitch = case.errors().pinion.pitch
    d1 = 17 * 4 / math.cos(math.radians(15))
    assert pitch.amplitude == pytest.approx(tolerances_1995(4, d1, 40, 6)["single_pitch_um"] * 1e-6, rel=1e-12)
    assert pitch.direction == "reference"
