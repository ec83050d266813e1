"""ISO 6336-1 method B stiffness: q', C_B, c', c_gamma, validation.

Published worked example: a KISSsoft 03/2017 ISO 6336:2006 method B report of the NREL 5 MW reference gearbox's
parallel helical stage (see the module docstring of `helixdyn.gear.iso6336`); its printed values are matched to
their last printed digit. Also the spur-gear case the coefficients reduce to by hand, and the paper's gear pair
computed step by step in the comments.
"""
import math

import pytest

from helixdyn.errors import InputError
from helixdyn.gear.iso6336 import (
    basic_rack_factor,
    gear_blank_factor,
    mean_mesh_stiffness_n_per_m,
    mesh_stiffness,
    pair_mesh_stiffness,
    tooth_flexibility,
    virtual_teeth,
)

PAPER_EPS_ALPHA = 1.3745229959  # z 20/20, m_n 10, alpha_n 20 deg, beta 25 deg, x 0, h_aP 1


def test_published_worked_example_kisssoft_nrel_5mw_parallel_stage():
    """m_n 14, alpha_n 20 deg, beta 10 deg, z 24/95, x 0.48/0.6691, ISO 53 A, C_M 0.8, C_R 0.898, eps_alpha 1.463:
    printed z_n 25.037/99.104, C_R 0.898, C_B 0.975, c' 13.832, c_gamma_alpha 18.632, c_gamma_beta 15.837
    N/(mm um). c_gamma is checked to the rounding of the printed eps_alpha (+-0.0005 -> +-0.0052)."""
    c_r = gear_blank_factor(0.25, 5.0)
    assert c_r == pytest.approx(0.898, abs=5e-4)
    r = mesh_stiffness(24, 95, 14.0, 20.0, 10.0, 0.48, 0.6691, 1.463, rim_factor=c_r)
    assert r["virtual_teeth_pinion"] == pytest.approx(25.037, abs=5e-4)
    assert r["virtual_teeth_wheel"] == pytest.approx(99.104, abs=5e-4)
    assert r["basic_rack_factor"] == pytest.approx(0.975, abs=5e-4)
    assert r["c_prime"] == pytest.approx(13.832, abs=5e-4)
    assert r["c_gamma_alpha"] == pytest.approx(18.632, abs=0.0052 + 5e-4)
    assert r["c_gamma_beta"] == pytest.approx(15.837, abs=0.85 * 0.0052 + 5e-4)
    # the cos^3 virtual teeth would miss the printed z_n
    assert virtual_teeth(24, 10.0, 20.0, "helix_cubed") == pytest.approx(25.128, abs=5e-4)


def test_gear_blank_factor():
    assert gear_blank_factor() == 1.0
    assert gear_blank_factor(1.0, 3.0) == pytest.approx(1.0)
    assert gear_blank_factor(0.1, 5.0) == pytest.approx(gear_blank_factor(0.2, 5.0))  # b_s/b limited to 0.2
    assert gear_blank_factor(0.5, 10.0) > gear_blank_factor(0.5, 2.0)  # thicker rims stiffen
    with pytest.raises(InputError, match="rim_thickness_modules: must be a finite number >= 1"):
        gear_blank_factor(0.5, 0.5)


def test_q_prime_coefficients_for_a_documented_spur_case():
    # spur, z1 = z2 = 20, x = 0: q' = 0.04723 + 0.15551/20 + 0.25791/20 = 0.067901 -> c'_th = 14.727
    q = tooth_flexibility(20.0, 20.0, 0.0, 0.0)
    assert q == pytest.approx(0.04723 + (0.15551 + 0.25791) / 20.0, rel=1e-12)
    assert 1.0 / q == pytest.approx(14.727, abs=1e-3)


def test_q_prime_profile_shift_terms_use_each_gears_own_shift():
    zn1, zn2, x1, x2 = 25.0, 60.0, 0.3, -0.2
    expected = (0.04723 + 0.15551 / zn1 + 0.25791 / zn2 - 0.00635 * x1 - 0.11654 * x1 / zn1
                - 0.00193 * x2 - 0.24188 * x2 / zn2 + 0.00529 * x1 ** 2 + 0.00182 * x2 ** 2)
    assert tooth_flexibility(zn1, zn2, x1, x2) == pytest.approx(expected, rel=1e-12)
    # the x2**2 term carries C9 = 0.00182, not C8 (a bug seen in one public implementation)
    curvature = (tooth_flexibility(zn1, zn2, 0.0, 0.5) + tooth_flexibility(zn1, zn2, 0.0, -0.5)
                 - 2 * tooth_flexibility(zn1, zn2, 0.0, 0.0))
    assert curvature == pytest.approx(2 * 0.00182 * 0.25, rel=1e-9)


def test_basic_rack_factor():
    assert basic_rack_factor(1.25, 20.0) == pytest.approx(0.975)
    assert basic_rack_factor(1.2, 20.0) == pytest.approx(1.0)
    assert basic_rack_factor(1.4, 20.0) == pytest.approx(0.9)
    assert basic_rack_factor(1.25, 25.0) == pytest.approx(0.975 * 1.1)


def test_virtual_teeth_definitions():
    assert virtual_teeth(20, 0.0, 20.0) == pytest.approx(20.0)
    assert virtual_teeth(20, 25.0, 20.0, "helix_cubed") == pytest.approx(20.0 / math.cos(math.radians(25)) ** 3)
    # beta_b = 23.39896 deg for alpha_n 20, beta 25
    beta_b = math.radians(23.398961870)
    assert virtual_teeth(20, 25.0, 20.0) == pytest.approx(
        20.0 / (math.cos(beta_b) ** 2 * math.cos(math.radians(25.0))), rel=1e-9)


def test_paper_pair():
    r = mesh_stiffness(20, 20, 10.0, 20.0, 25.0, 0.0, 0.0, PAPER_EPS_ALPHA)
    # z_n = 20 / (cos^2 23.399 * cos 25) = 26.1996; q' = 0.04723 + 0.41342/26.1996 = 0.063010
    assert r["virtual_teeth_pinion"] == pytest.approx(26.1996, abs=1e-4)
    assert r["c_th_prime"] == pytest.approx(15.8706, abs=1e-4)
    # c' = 15.8706 * 0.8 * 1 * 0.975 * cos 25 = 11.2192
    assert r["c_prime"] == pytest.approx(11.2192, abs=1e-4)
    # c_gamma_alpha = 11.2192 * (0.75 * 1.37452 + 0.25) = 14.3706
    assert r["c_gamma_alpha"] == pytest.approx(14.3706, abs=1e-4)
    assert r["c_gamma_beta"] == pytest.approx(0.85 * r["c_gamma_alpha"], rel=1e-12)
    # 14.3706 N/(mm um) * 60 mm = 862.2 N/um = 8.622e8 N/m
    assert mean_mesh_stiffness_n_per_m(r["c_gamma_alpha"], 60.0) == pytest.approx(8.6224e8, rel=1e-4)


def test_paper_pair_with_cos_cubed_virtual_teeth():
    r = mesh_stiffness(20, 20, 10.0, 20.0, 25.0, 0.0, 0.0, PAPER_EPS_ALPHA, virtual_teeth_method="helix_cubed")
    assert r["virtual_teeth_pinion"] == pytest.approx(26.8660, abs=1e-4)
    assert r["c_th_prime"] == pytest.approx(15.9698, abs=1e-4)
    assert r["c_gamma_alpha"] == pytest.approx(14.4605, abs=1e-4)


def test_factors_scale_c_prime_linearly():
    base = mesh_stiffness(25, 60, 4.0, 20.0, 15.0, 0.2, -0.1, 1.5)
    rim = mesh_stiffness(25, 60, 4.0, 20.0, 15.0, 0.2, -0.1, 1.5, rim_factor=0.5)
    cm = mesh_stiffness(25, 60, 4.0, 20.0, 15.0, 0.2, -0.1, 1.5, correction_factor=0.4)
    assert rim["c_prime"] == pytest.approx(0.5 * base["c_prime"])
    assert cm["c_prime"] == pytest.approx(0.5 * base["c_prime"])
    assert rim["c_th_prime"] == base["c_th_prime"]


def test_stiffness_rises_with_teeth_and_falls_with_helix_angle():
    few = mesh_stiffness(17, 40, 3.0, 20.0, 10.0, 0.0, 0.0, 1.5)["c_th_prime"]
    many = mesh_stiffness(40, 80, 3.0, 20.0, 10.0, 0.0, 0.0, 1.5)["c_th_prime"]
    assert many > few
    spur = mesh_stiffness(20, 40, 3.0, 20.0, 0.0, 0.0, 0.0, 1.5)["c_prime"]
    helical = mesh_stiffness(20, 40, 3.0, 20.0, 30.0, 0.0, 0.0, 1.5)["c_prime"]
    assert helical < spur


@pytest.mark.parametrize("kwargs, message", [
    (dict(teeth_pinion=3), "teeth_pinion: must be an integer >= 5, got 3"),
    (dict(teeth_wheel=40.0), "teeth_wheel: must be an integer >= 5, got 40.0"),
    (dict(transverse_contact_ratio=1.1), "transverse_contact_ratio: must be a finite number >= 1.2, got 1.1"),
    (dict(helix_angle_deg=50.0), "helix_angle_deg: must be a finite number >= 0 and <= 45, got 50.0"),
    (dict(normal_module_mm=0.0), "normal_module_mm: must be a finite number > 0, got 0.0"),
    (dict(rim_factor=1.2), "rim_factor: must be a finite number > 0 and <= 1, got 1.2"),
    (dict(virtual_teeth_method="cubic"), "virtual_teeth_method: must be one of base_helix, helix_cubed"),
])
def test_bad_input_names_field_value_and_range(kwargs, message):
    args = dict(teeth_pinion=20, teeth_wheel=40, normal_module_mm=3.0, normal_pressure_angle_deg=20.0,
                helix_angle_deg=15.0, profile_shift_pinion=0.0, profile_shift_wheel=0.0,
                transverse_contact_ratio=1.5)
    args.update(kwargs)
    with pytest.raises(InputError) as info:
        mesh_stiffness(**args)
    assert str(info.value).startswith(message)


def test_mean_mesh_stiffness_rejects_non_positive_width():
    with pytest.raises(InputError, match="face_width_mm: must be a finite number > 0"):
        mean_mesh_stiffness_n_per_m(14.0, 0.0)


def _normal_stiffness_by_hand(z1, z2, mn_mm, alpha_n_deg, beta_deg, face_mm, eps_alpha):
    """ISO 6336-1 method B written out here from the standard (x = 0, solid blanks, ISO 53 rack): c_γα b in the
    transverse plane of action, then along the flank normal: F_n = F_bt / cos β_b and δ_n = δ_bt cos β_b, so
    k_n = c_γα b / cos² β_b."""
    beta, alpha = math.radians(beta_deg), math.radians(alpha_n_deg)
    beta_b = math.atan(math.tan(beta) * math.cos(math.atan(math.tan(alpha) / math.cos(beta))))
    zn1, zn2 = (z / (math.cos(beta_b) ** 2 * math.cos(beta)) for z in (z1, z2))
    q = 0.04723 + 0.15551 / zn1 + 0.25791 / zn2
    c_prime = 0.8 * (1 + 0.5 * (1.2 - 1.25)) * (1 - 0.02 * (20 - alpha_n_deg)) * math.cos(beta) / q
    return c_prime * (0.75 * eps_alpha + 0.25) * face_mm * 1e6 / math.cos(beta_b) ** 2


def test_normal_mesh_stiffness_end_to_end_against_the_hand_value():
    """The system model's mean mesh stiffness of a case with ``stiffness = "iso6336"`` (z 23/57, β 15°) is the
    hand value along the flank normal; the paper pair's typed value 1.02369e9 N/m (8.6224e8 / cos² 23.399°)."""
    from helixdyn.case import load_case
    from helixdyn.pipeline import system_model
    case = load_case("example")
    p = case.pair
    assert (p.pinion.teeth, p.wheel.teeth, p.pinion.profile_shift, p.wheel.profile_shift) == (23, 57, 0.0, 0.0)
    hand = _normal_stiffness_by_hand(23, 57, p.normal_module * 1e3, 20.0, 15.0, p.face_width * 1e3,
                                     p.transverse_contact_ratio)
    assert hand == pytest.approx(8.09843e8, rel=1e-5)
    assert system_model(case).mesh.element.stiffness == pytest.approx(hand, rel=1e-9)
    paper = load_case("yuan2018").pair
    assert pair_mesh_stiffness(paper)["normal_N_per_m"] == pytest.approx(1.02369e9, rel=1e-5)
    assert _normal_stiffness_by_hand(20, 20, 10.0, 20.0, 25.0, 60.0, paper.transverse_contact_ratio) == \
        pytest.approx(1.02369e9, rel=1e-5)
