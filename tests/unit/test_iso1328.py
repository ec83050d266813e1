"""ISO 1328 tolerances: formulas, range means, rounding, grade step, validation, Eq. 9.

No value printed in an ISO 1328 table is publicly available, so the tabulated checks below
are hand computations of the documented procedure (range geometric mean -> formula -> step -> rounding),
written out in the comments so a reader can redo them. The formulas themselves are checked against the
public implementations cited in ``helixdyn.gear.iso1328``.
"""
import math

import numpy as np
import pytest

from helixdyn.errors import InputError
from helixdyn.gear.iso1328 import (
    MODULE_LIMITS_1995_MM,
    pitch_deviation_normal,
    range_mean_1995,
    round_tolerance,
    tolerances_1995,
    tolerances_2013,
)

KEYS_1995 = ("single_pitch_um", "total_cumulative_pitch_um", "total_profile_um", "profile_form_um",
             "profile_slope_um", "total_helix_um", "helix_form_um", "helix_slope_um", "radial_runout_um")


@pytest.mark.parametrize("value, expected", [
    (12.49, 12.0), (12.5, 13.0), (10.4, 10.0), (10.0, 10.0), (7.2, 7.0), (7.25, 7.5), (7.3, 7.5),
    (5.0, 5.0), (4.96, 5.0), (4.94, 4.9), (4.45, 4.5), (0.26, 0.3),
])
def test_rounding_rule_of_clause_5_2_3(value, expected):
    # >10 µm -> integer, 5..10 µm -> 0.5 µm, <5 µm -> 0.1 µm (halves up)
    assert round_tolerance(value) == expected


def test_range_mean_uses_geometric_mean_and_upper_inclusive_limits():
    assert range_mean_1995("d", 220.676, (125.0, 280.0, 560.0)) == pytest.approx(math.sqrt(125 * 280))
    # a limit value belongs to the lower range ("6 < m <= 10")
    assert range_mean_1995("m", 10.0, MODULE_LIMITS_1995_MM) == pytest.approx(math.sqrt(60.0))
    assert range_mean_1995("m", 10.0001, MODULE_LIMITS_1995_MM) == pytest.approx(math.sqrt(160.0))
    assert range_mean_1995("m", 0.5, MODULE_LIMITS_1995_MM) == pytest.approx(1.0)


def test_exact_grade_5_formulas_at_the_gear_size():
    t = tolerances_1995(3.0, 100.0, 30.0, 5, tabulated=False)
    m, b = 3.0, 30.0  # d = 100 mm: sqrt(d) = 10
    assert t["single_pitch_um"] == pytest.approx(0.3 * (m + 0.4 * 10.0) + 4.0)        # 6.1
    assert t["total_cumulative_pitch_um"] == pytest.approx(0.3 * m + 12.5 + 7.0)      # 20.4
    assert t["total_profile_um"] == pytest.approx(3.2 * math.sqrt(m) + 2.2 + 0.7)
    assert t["profile_form_um"] == pytest.approx(2.5 * math.sqrt(m) + 1.7 + 0.5)
    assert t["profile_slope_um"] == pytest.approx(2.0 * math.sqrt(m) + 1.4 + 0.5)
    assert t["total_helix_um"] == pytest.approx(1.0 + 0.63 * math.sqrt(b) + 4.2)
    assert t["helix_form_um"] == pytest.approx(0.7 + 0.45 * math.sqrt(b) + 3.0)
    assert t["helix_slope_um"] == t["helix_form_um"]
    # ISO 1328-2 runout, and the expanded form 0.24 m + sqrt(d) + 5.6 found in a public implementation
    assert t["radial_runout_um"] == pytest.approx(0.24 * m + 10.0 + 5.6)


def test_tabulated_grade_6_hand_computed():
    # m = 3 -> 2 < m <= 3.5, mean sqrt(7) = 2.6458; d = 100 -> 50 < d <= 125, mean sqrt(6250) = 79.057;
    # b = 30 -> 20 < b <= 40, mean sqrt(800) = 28.284; grade 6 factor sqrt(2).
    t = tolerances_1995(3.0, 100.0, 30.0, 6)
    # f_pt5 = 0.3 (2.6458 + 0.4 * 8.8914) + 4 = 5.8607 -> * 1.4142 = 8.288 -> 8.5
    assert t["single_pitch_um"] == 8.5
    # F_p5 = 0.79373 + 11.1143 + 7 = 18.908 -> 26.740 -> 27
    assert t["total_cumulative_pitch_um"] == 27.0
    # F_a5 = 5.2051 + 1.9561 + 0.7 = 7.8612 -> 11.117 -> 11
    assert t["total_profile_um"] == 11.0
    # f_fa5 = 4.0664 + 1.5115 + 0.5 = 6.0779 -> 8.595 -> 8.5
    assert t["profile_form_um"] == 8.5
    # F_b5 = 0.88914 + 3.3506 + 4.2 = 8.4397 -> 11.936 -> 12
    assert t["total_helix_um"] == 12.0
    # F_r = 0.8 * 26.740 = 21.39 -> 21 (rounded from the unrounded F_p)
    assert t["radial_runout_um"] == 21.0


def test_tabulated_value_is_the_exact_formula_at_the_range_means():
    tab = tolerances_1995(10.0, 220.676, 60.0, 6)
    exact_at_means = tolerances_1995(math.sqrt(60.0), math.sqrt(125 * 280.0), math.sqrt(40 * 80.0), 6,
                                     tabulated=False)
    for key in KEYS_1995:
        assert tab[key] == round_tolerance(exact_at_means[key])


@pytest.mark.parametrize("grade", range(0, 12))
def test_sqrt2_step_between_grades(grade):
    lower = tolerances_1995(4.0, 150.0, 50.0, grade, tabulated=False)
    upper = tolerances_1995(4.0, 150.0, 50.0, grade + 1, tabulated=False)
    for key in KEYS_1995:
        assert upper[key] / lower[key] == pytest.approx(math.sqrt(2.0), rel=1e-12)


def test_monotonic_in_size_and_grade():
    small = tolerances_1995(2.0, 50.0, 20.0, 7, tabulated=False)
    large = tolerances_1995(8.0, 400.0, 100.0, 7, tabulated=False)
    assert all(large[key] > small[key] for key in KEYS_1995)
    tabulated = [tolerances_1995(5.0, 200.0, 50.0, q)["total_cumulative_pitch_um"] for q in range(13)]
    assert all(b >= a for a, b in zip(tabulated, tabulated[1:]))
    assert tabulated[-1] > tabulated[0]


def test_2013_formulas_and_rss_totals():
    # class 6, m_n = 3, d = 120, b = 30 (the example a public implementation tests: f_pT 8.94 -> 9,
    # F_pT 28.80 -> 29)
    raw = tolerances_2013(3.0, 120.0, 30.0, 6, rounded=False)
    s = math.sqrt(2.0)
    assert raw["single_pitch_um"] == pytest.approx((0.12 + 1.2 + 5.0) * s)
    assert raw["total_cumulative_pitch_um"] == pytest.approx((0.24 + 0.55 * math.sqrt(120) + 2.1 + 12) * s)
    assert raw["total_profile_um"] == pytest.approx(math.hypot(raw["profile_slope_um"], raw["profile_form_um"]))
    assert raw["total_helix_um"] == pytest.approx(math.hypot(raw["helix_slope_um"], raw["helix_form_um"]))
    rounded = tolerances_2013(3.0, 120.0, 30.0, 6)
    assert rounded["single_pitch_um"] == 9.0
    assert rounded["total_cumulative_pitch_um"] == 29.0
    # totals come from the unrounded parts (7.52, 9.40 -> hypot 12.04 -> 12)
    assert rounded["total_profile_um"] == round_tolerance(raw["total_profile_um"])
    assert rounded["total_profile_um"] == 12.0


@pytest.mark.parametrize("call, message", [
    (lambda: tolerances_1995(3, 100, 30, 13), "grade: must be an integer >= 0 and <= 12, got 13"),
    (lambda: tolerances_1995(3, 100, 30, -1), "grade: must be an integer >= 0 and <= 12, got -1"),
    (lambda: tolerances_1995(3, 100, 30, 6.0), "grade: must be an integer >= 0 and <= 12, got 6.0"),
    (lambda: tolerances_1995(3, 100, 30, True), "grade: must be an integer >= 0 and <= 12, got True"),
    (lambda: tolerances_1995(0, 100, 30, 6), "normal_module_mm: must be a finite number > 0, got 0"),
    (lambda: tolerances_1995(3, -5, 30, 6), "reference_diameter_mm: must be a finite number > 0, got -5"),
    (lambda: tolerances_1995(3, 100, float("nan"), 6, tabulated=False), "face_width_mm: must be a finite"),
    (lambda: tolerances_1995(3, 12000, 30, 6), "reference_diameter_mm: must be within 5..10000 mm"),
    (lambda: tolerances_1995(80, 1000, 30, 6), "normal_module_mm: must be within 0.5..70 mm"),
    (lambda: tolerances_2013(3, 100, 30, 0), "tolerance_class: must be an integer >= 1 and <= 11, got 0"),
    (lambda: tolerances_2013(3, 100, 30, 12), "tolerance_class: must be an integer >= 1 and <= 11, got 12"),
    (lambda: tolerances_2013(3, 100, 1300, 6), "face_width_mm: must be within 4..1200 mm"),
])
def test_bad_input_names_field_value_and_range(call, message):
    with pytest.raises(ValueError) as info:
        call()
    assert isinstance(info.value, InputError)
    assert str(info.value).startswith(message)


def test_exact_mode_accepts_sizes_outside_the_tables():
    # no table lookup needed, so only positivity is required
    assert tolerances_1995(80.0, 12000.0, 1500.0, 6, tabulated=False)["single_pitch_um"] > 0


def test_pitch_deviation_normal_eq9():
    alpha_t = math.radians(21.880232672)
    beta_b = math.radians(23.398961870)
    assert pitch_deviation_normal(11.0, alpha_t, beta_b) == pytest.approx(
        11.0 * math.cos(alpha_t) * math.cos(beta_b))
    assert pitch_deviation_normal(10.0, 0.0, 0.0) == pytest.approx(10.0)
    # spur gear: only the transverse pressure angle reduces it
    assert pitch_deviation_normal(10.0, math.radians(20.0), 0.0) == pytest.approx(9.396926, rel=1e-6)
    values = pitch_deviation_normal(np.array([5.0, 10.0]), alpha_t, beta_b)
    assert values.shape == (2,) and values[1] == pytest.approx(2 * values[0])
