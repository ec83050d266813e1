"""Tooth modifications, misalignment and runout → separation ε, and what they must do to the LTCA."""
import math

import numpy as np
import pytest

from helixdyn.contact.grid import contact_grid, positions
from helixdyn.gear.deviations import Component, ErrorSet, GearErrors, Misalignment, separation
from helixdyn.pipeline import run_ltca

UM, MM = 1e-6, 1e-3


def grid_of(pair, per_mesh=8, slices=24):
    return contact_grid(pair, positions(pair, per_mesh), slices)


def test_tip_and_root_relief_profiles(pair):
    """Linear tip relief: amount at the tip, 0 from the start of relief down; parabolic root relief: quadratic
    in the depth below its end, amount at the start of active profile."""
    g = grid_of(pair)
    amount, length = 12 * UM, 5 * MM
    es = ErrorSet(pinion=GearErrors(tip_relief=Component("linear", amount, length=length),
                                    root_relief=Component("parabolic", amount / 2, length=length)))
    eps = separation(pair, g, es)
    roll = g.pinion_roll
    tip = np.clip((roll - (pair.pinion_roll_end - length)) / length, 0, None) * amount
    root = np.clip(((pair.pinion_roll_start + length) - roll) / length, 0, None) ** 2 * amount / 2
    np.testing.assert_allclose(eps, tip + root, rtol=1e-12, atol=1e-18)
    assert eps[g.active].max() <= amount * (1 + 1e-12)


def test_crowning_and_end_relief_are_symmetric_across_the_face(pair):
    g = grid_of(pair)
    es = ErrorSet(wheel=GearErrors(crowning=Component("parabolic", 8 * UM),
                                   end_relief=Component("linear", 4 * UM, length=6 * MM)))
    eps = separation(pair, g, es)[0, 0]  # depends on the face position only
    np.testing.assert_allclose(eps, eps[::-1], rtol=1e-12)  # mirror symmetric about mid-face
    v = g.face / pair.face_width
    depth = np.maximum(6 * MM - g.face, g.face - (pair.face_width - 6 * MM))
    expected = 8 * UM * (2 * v - 1) ** 2 + 4 * UM * np.clip(depth / (6 * MM), 0, None)
    np.testing.assert_allclose(eps, expected, rtol=1e-12)


def test_misalignment_is_linear_across_the_face_with_the_projection(pair):
    """f_ma = (f_Σδ sin α_wt + f_Σβ cos α_wt) cos β_b, applied as f_ma (v − ½)."""
    g = grid_of(pair)
    mis = Misalignment(in_plane=10 * UM, out_of_plane=20 * UM)
    eps = separation(pair, g, ErrorSet(misalignment=mis))[0, 0]
    f_ma = (10 * math.sin(pair.working_pressure_angle) + 20 * math.cos(pair.working_pressure_angle)) * UM \
        * math.cos(pair.base_helix_angle)
    np.testing.assert_allclose(eps, f_ma * (g.face / pair.face_width - 0.5), rtol=1e-12)
    assert np.ptp(np.diff(eps)) < 1e-18  # exactly linear


def test_runout_is_a_rigid_shift_per_instant(case):
    """First-order runout moves the whole flank set by e cos β_b sin(θ + φ) at each instant: the same for every
    contact point, so k_m and the loads are unchanged and ξ and e_m shift by exactly that amount."""
    pair = case.pair
    runout = 30 * UM
    es = ErrorSet(name="runout", pinion=GearErrors(runout=Component("parabolic", runout, phase=0.3)))
    base = run_ltca(case, torques=[500], errors=ErrorSet(name="base"), positions_per_mesh=4, points_per_line=16,
                    cycle="mesh")
    ds = run_ltca(case, torques=[500], errors=es, positions_per_mesh=4, points_per_line=16)
    assert ds.attrs["mesh_periods"] == pair.pinion.teeth  # one revolution of the pinion
    shift = 0.5 * runout * math.cos(pair.base_helix_angle) * np.sin(ds.pinion_angle.values + 0.3)
    n = base.pinion_angle.size  # the error-free run repeats every mesh period
    km0 = np.tile(base.mesh_stiffness.values[0], pair.pinion.teeth)
    xi0 = np.tile(base.lste.values[0], pair.pinion.teeth)
    np.testing.assert_allclose(ds.mesh_stiffness.values[0], km0, rtol=1e-9)
    np.testing.assert_allclose(ds.lste.values[0] - xi0, shift, atol=1e-12)
    np.testing.assert_allclose(ds.lcme.values[0], shift, atol=1e-12)
    assert n == 4


def test_tip_relief_unloads_the_tip_at_light_load_and_smooths_the_stiffness(case):
    """A long tip relief on both gears makes the entering and leaving pairs take load gradually: at light load
    part of the relieved zone is out of contact, and the peak-to-peak LSTE at the design load drops below the
    unmodified pair's (the purpose of a tip relief)."""
    relief = Component("linear", 15 * UM, length=8 * MM)
    mods = GearErrors(tip_relief=relief)
    es = ErrorSet(name="relief", pinion=mods, wheel=mods)
    kw = dict(torques=[100, 1500], positions_per_mesh=16, points_per_line=20, cycle="mesh")
    plain = run_ltca(case, errors=ErrorSet(name="plain"), **kw)
    mod = run_ltca(case, errors=es, **kw)
    assert float(mod.contact_share.sel(torque=100).mean()) < 1.0
    assert float(plain.contact_share.sel(torque=100).mean()) == pytest.approx(1.0)
    def pp(d):
        return float(np.ptp(d.lste.sel(torque=1500).values))
    assert pp(mod) < 0.8 * pp(plain)  # measured: 1.86 vs 2.81 µm


def test_helix_slope_modification_cancels_a_misalignment_and_adds_to_a_helix_deviation(pair):
    """A lead correction A (v − ½) of A = −f_ma takes out the misalignment's separation exactly, and a helix
    deviation of the same gear adds to it instead of replacing it (the two are separate components)."""
    g = grid_of(pair)
    mis = Misalignment(in_plane=20 * UM, out_of_plane=7 * UM)
    f_ma = mis.across_face(pair)
    corrected = ErrorSet(pinion=GearErrors(helix_slope=Component("linear", -f_ma)), misalignment=mis)
    assert np.abs(separation(pair, g, ErrorSet(misalignment=mis))).max() > 1 * UM
    np.testing.assert_allclose(separation(pair, g, corrected), 0.0, atol=1e-18)
    deviation = GearErrors(helix=Component("linear", 5 * UM))
    both = GearErrors(helix_slope=Component("linear", 3 * UM)).merged(deviation)
    eps = separation(pair, g, ErrorSet(pinion=both))[0, 0]
    np.testing.assert_allclose(eps, 8 * UM * (g.face / pair.face_width - 0.5), rtol=1e-12, atol=1e-20)


def test_case_file_helix_slope_modification(case):
    from helixdyn.case import parse_case
    raw = dict(case.raw, modifications={"wheel": {"helix_slope": {"amount_um": -6.0}}})
    loaded = parse_case(raw)
    assert loaded.modifications["wheel"].helix_slope.amplitude == pytest.approx(-6 * UM)
    merged = loaded.errors("short")  # the set's pinion helix deviation stays; the wheel's correction is kept
    assert merged.wheel.helix_slope.amplitude == pytest.approx(-6 * UM) and merged.pinion.helix is not None
