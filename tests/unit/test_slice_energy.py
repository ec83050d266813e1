"""The analytic slice compliance term by term against the Timoshenko cantilever energy, integrated here.

A tooth slice is a cantilever of depth 2h(x) along its centre line x, clamped at the root circle, loaded at the
point (x_c, h_c) of the flank by a unit force inclined by α to the normal of the centre line. Its
complementary energy per unit width gives the compliance parts (Timoshenko & Gere; the potential-energy method
of Yang & Lin and Tian for gear teeth):

    bending  ∫ (cos α (x_c − x) − sin α h_c)² / (E' I) dx,    I = (2h)³ / 12
    shear    ∫ κ cos² α / (G A) dx,                           A = 2h, κ = 6/5 (rectangular section)
    axial    ∫ sin² α / (E' A) dx

with E' = E / (1 − ν²) (plane strain) and G = E / (2 (1 + ν)). The tooth outline is the gear's (generated fillet
and involute, `gear.tooth.tooth_profile`); the load point and angle follow from the involute; the integrals are
adaptive quadratures, not the model's Gauss rule. Spur gears of different tooth numbers, so the slice is the
transverse section itself.
"""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from helixdyn.contact.compliance import slice_compliance
from helixdyn.gear.geometry import Gear, GearPair
from helixdyn.gear.tooth import tooth_profile

SHEAR_COEFFICIENT = 6 / 5


def _timoshenko(pair, gear, roll):
    mat = gear.material
    e_plane = mat.youngs_modulus / (1 - mat.poisson_ratio**2)
    g_mod = mat.youngs_modulus / (2 * (1 + mat.poisson_ratio))
    prof = tooth_profile(pair, gear)
    x, y = prof.radius * np.cos(prof.half_angle), prof.radius * np.sin(prof.half_angle)
    keep = np.concatenate([[True], np.diff(x) > 0])
    x, y = x[keep], y[keep]
    rb = pair.base_radius(gear)
    rc = math.hypot(rb, roll)
    psi = float(pair.transverse_tooth_half_angle(gear, rc))
    alpha = math.acos(rb / rc) - psi
    xc, hc = rc * math.cos(psi), rc * math.sin(psi)
    h = lambda s: float(np.interp(s, x, y))  # noqa: E731
    points = list(x[(x > x[0]) & (x < xc)][::20])
    opts = {"limit": 400, "points": points, "epsrel": 1e-10}
    ca, sa = math.cos(alpha), math.sin(alpha)
    bending = quad(lambda s: (ca * (xc - s) - sa * hc) ** 2 / (e_plane * (2 * h(s)) ** 3 / 12), x[0], xc, **opts)[0]
    shear = quad(lambda s: SHEAR_COEFFICIENT * ca**2 / (g_mod * 2 * h(s)), x[0], xc, **opts)[0]
    axial = quad(lambda s: sa**2 / (e_plane * 2 * h(s)), x[0], xc, **opts)[0]
    return {"bending": bending, "shear": shear, "axial": axial}


@pytest.mark.parametrize(("z1", "z2"), [(19, 43), (31, 67)])
def test_slice_parts_equal_the_timoshenko_energy(z1, z2):
    pair = GearPair(Gear(z1, "spur"), Gear(z2, "spur"), 4e-3, math.radians(20), 0.0, 40e-3)
    for gear in (pair.pinion, pair.wheel):
        rb = pair.base_radius(gear)
        tip = math.sqrt(pair.tip_radius(gear) ** 2 - rb**2)
        form = pair.form_roll_distance(gear)
        for roll in np.linspace(form + 0.1 * (tip - form), tip - 0.05 * (tip - form), 3):
            model = slice_compliance(pair, gear, roll, nodes=96)
            reference = _timoshenko(pair, gear, roll)
            for part, value in reference.items():
                assert float(model[part][0]) == pytest.approx(value, rel=2e-5, abs=0), (z1, z2, gear.teeth, part, roll)


def test_shear_to_axial_ratio_is_the_shear_coefficient_exactly():
    """Both integrals run over the same 1/A: shear/axial = κ (E'/G) cot² α at every load point."""
    pair = GearPair(Gear(23, "spur"), Gear(57, "spur"), 4e-3, math.radians(20), 0.0, 40e-3)
    gear = pair.pinion
    nu = gear.material.poisson_ratio
    rb = pair.base_radius(gear)
    roll = 0.5 * (pair.form_roll_distance(gear) + math.sqrt(pair.tip_radius(gear) ** 2 - rb**2))
    rc = math.hypot(rb, roll)
    alpha = math.acos(rb / rc) - float(pair.transverse_tooth_half_angle(gear, rc))
    parts = slice_compliance(pair, gear, roll)
    ratio = float(parts["shear"][0] / parts["axial"][0])
    assert ratio == pytest.approx(SHEAR_COEFFICIENT * 2 / (1 - nu) / math.tan(alpha) ** 2, rel=1e-9, abs=0)
