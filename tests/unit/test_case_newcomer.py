"""Points 5 and 6 of issue #11: helix hands, the case-file reference, an ISO 1328 grade for every deviation."""
import copy
import tomllib
from importlib import resources
from pathlib import Path

import pytest

from helixdyn.case import parse_case
from helixdyn.case_deviations import GEAR_ERRORS
from helixdyn.case_doc import schema_markdown
from helixdyn.errors import InputError
from helixdyn.gear.iso1328 import DEVIATION_TOLERANCES, tolerances_1995

ROOT = Path(__file__).resolve().parents[2]


def example():
    return tomllib.loads((resources.files("helixdyn.cases") / "example.toml").read_text())


def test_missing_hands_on_a_helical_pair_name_the_key_not_invented_values():
    raw = example()
    del raw["pinion"]["hand"]
    with pytest.raises(InputError) as info:
        parse_case(raw)
    assert info.value.field == "pinion.hand" and "'right' and" not in str(info.value)
    raw["wheel"]["hand"] = "right"  # one hand given: the other gear takes the opposite one
    case = parse_case(raw)
    assert (case.pair.pinion.hand, case.pair.wheel.hand) == ("left", "right")


def test_reference_is_generated_and_documents_system_and_shapes():
    text = (ROOT / "docs" / "case-file.md").read_text(encoding="utf-8")
    assert text.strip() == schema_markdown().strip(), "regenerate: python -m helixdyn.case_doc > docs/case-file.md"
    from helixdyn.system import case_schema as sy
    for spec in (sy.SYSTEM, sy.SHAFT, sy.SEGMENT, sy.BEARING, sy.GEAR_BLANK, sy.MESH, sy.POWER, sy.DAMPING):
        for key in spec:
            assert f"| `{key}` |" in text
    for kind, shapes in DEVIATION_TOLERANCES.items():
        for shape in shapes:
            assert f"| {kind} | `{shape}` |" in text or kind == "runout"
    assert "peak-to-peak" in text and "zero at" in text
    # the documented default of hand agrees with the code: none, required on one gear of a helical pair
    assert "required on the pinion or the wheel" in text


@pytest.mark.parametrize("kind, shape, factor, tolerance", [
    ("profile", "parabolic", 1.0, "profile_form_um"), ("profile", "linear", 1.0, "profile_slope_um"),
    ("helix", "crowning", 1.0, "helix_form_um"), ("helix", "linear", 1.0, "helix_slope_um"),
    ("pitch", "random", 1.0, "single_pitch_um"), ("pitch", "alternating", 0.5, "single_pitch_um"),
    ("accumulated_pitch", "sinusoid", 0.5, "total_cumulative_pitch_um"), ("runout", None, 1.0, "radial_runout_um")])
def test_grade_gives_the_tabulated_iso_1328_amplitude(kind, shape, factor, tolerance):
    raw = example()
    comp = {"grade": 5} if shape is None else {"shape": shape, "grade": 5}
    raw["errors"]["g5"] = {"pinion": {kind: comp}}
    case = parse_case(raw)
    pair = case.pair
    tol = tolerances_1995(pair.normal_module * 1e3, 2e3 * pair.reference_radius(pair.pinion), pair.face_width * 1e3, 5)
    c = getattr(case.error_sets["g5"].pinion, kind)
    assert c.amplitude == pytest.approx(tol[tolerance] * factor * 1e-6)
    assert c.direction == DEVIATION_TOLERANCES[kind]["" if shape is None else shape][2]
    assert set(GEAR_ERRORS) - {"measurement"} == set(DEVIATION_TOLERANCES)  # a measurement is not a shape


def test_grade_and_amplitude_together_or_on_a_table_are_errors():
    raw = example()
    raw["errors"]["bad"] = {"pinion": {"helix": {"shape": "linear", "grade": 6, "amplitude_um": 3}}}
    with pytest.raises(InputError, match=r"errors\.bad\.pinion\.helix\.grade: give either amplitude_um or grade"):
        parse_case(raw)
    raw = example()
    raw["errors"]["bad"] = {"pinion": {"accumulated_pitch": {"shape": "list", "grade": 6, "values_um": [0] * 23}}}
    with pytest.raises(InputError, match=r"accumulated_pitch\.grade: a grade gives the amplitude of shape sinusoid"):
        parse_case(copy.deepcopy(raw))
