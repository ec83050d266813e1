"""``helixdyn study`` of a case with a ``[design]`` table carries the design in its LTCA section."""
from report_html import parse_report

from helixdyn.cli import main

PAIR_ONLY = """[case]
name = "designed_pair"
[pair]
normal_module_mm = 3
normal_pressure_angle_deg = 20
helix_angle_deg = 15
face_width_mm = 25
[pinion]
teeth = 23
hand = "right"
[wheel]
teeth = 41
[ltca]
torques_Nm = [50, 100, 150]
[design]
candidates = 10
starts = 1
max_face_load_factor = 1.5
[design.both.tip_relief]
amount_um = [0, 20]
length_mm = 6
"""


def test_study_report_has_the_design(tmp_path):
    src = tmp_path / "designed.toml"
    src.write_text(PAIR_ONLY, encoding="utf-8")
    assert main(["study", str(src), "--out", str(tmp_path / "out"), "--positions", "8",
                 "--tolerance-samples", "0"]) == 0
    path = tmp_path / "out" / "designed_pair" / "study" / "report.html"
    report = parse_report(path)
    assert {"design-best", "design-summary", "design-loads"} <= set(report.ids["table"])
    assert {"fig-design-harris", "fig-design-tradeoff"} <= set(report.ids["figure"])
    header, *rows = report.tables["design-summary"]
    assert header == ["quantity", "baseline", "best", "limit"] and rows[0][0].startswith("ppte [um]")
    assert float(rows[0][2]) < float(rows[0][1])  # the best design is quieter than the unmodified pair
    assert not [f for f in report.failed if "design" in f.lower()]
    assert "Microgeometry design" in path.read_text(encoding="utf-8")


def test_the_report_caps_the_search_and_says_so(tmp_path):
    """A [design] table asking for more candidates than the report's cap is searched with the cap in the report
    (the search is most of a study's cost); the report says how many of the table's candidates it ran."""
    from helixdyn.case import load_case
    from helixdyn.report.design_part import REPORT_CANDIDATES, design_stage
    from helixdyn.report.study import StudyOptions
    src = tmp_path / "designed.toml"
    src.write_text(PAIR_ONLY.replace("candidates = 10", f"candidates = {REPORT_CANDIDATES + 30}"), encoding="utf-8")
    result = design_stage(load_case(str(src)), StudyOptions(positions_per_mesh=8))
    assert result.problem.candidates == REPORT_CANDIDATES  # (a refinement may stop before its budget)
    assert result.dataset.sizes["candidate"] <= REPORT_CANDIDATES
    assert result.dataset.attrs["table_candidates"] == REPORT_CANDIDATES + 30
