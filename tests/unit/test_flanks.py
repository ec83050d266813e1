"""Per-tooth flanks (`helixdyn.gear.flanks.ToothFlanks`) in the separation ε: the vectorised evaluation against
a plain loop, exact bilinear interpolation, the period of the teeth, the digest that keys the result cache, and
an LTCA of per-tooth flanks that equal a shape-based error set giving the shape-based LTCA."""
from dataclasses import replace

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from helixdyn.contact.grid import contact_grid, positions
from helixdyn.contact.model import LtcaModel, cycle_mesh_periods
from helixdyn.gear.deviations import (
    ErrorSet,
    GearErrors,
    flank_separation,
    profile_roll_range,
    separation,
    tooth_offsets,
)
from helixdyn.gear.flanks import ToothFlanks
from helixdyn.pipeline import run_ltca


def _random_flanks(z, rng, topography=True):
    u = np.sort(np.concatenate([[0.0, 1.0], rng.uniform(0, 1, 9)]))
    v = np.sort(np.concatenate([[0.0, 1.0], rng.uniform(0, 1, 6)]))
    parts = {"offset": rng.normal(0, 1e-6, z), "profile": (u, rng.normal(0, 1e-6, (z, u.size))),
             "helix": (v, rng.normal(0, 1e-6, (z, v.size)))}
    if topography:
        parts["topography"] = (u[::2], v[1:-1], rng.normal(0, 1e-6, (z, u[::2].size, v[1:-1].size)))
    return ToothFlanks(z, **parts)


def test_vectorised_separation_matches_a_loop_over_teeth():
    rng = np.random.default_rng(3)
    fl = _random_flanks(7, rng)
    tooth = rng.integers(0, 7, (5, 4, 1))
    u = rng.uniform(-0.1, 1.1, (5, 4, 9))  # also beyond the positions: constant there
    v = rng.uniform(0, 1, 9)[None, None, :]
    got = fl.separation(tooth, u, v)
    tu, tv, tvals = fl.topography
    for p in range(5):
        for j in range(4):
            k = int(tooth[p, j, 0])
            surface = RegularGridInterpolator((tu, tv), tvals[k], bounds_error=False, fill_value=None)
            pts = np.stack([np.clip(u[p, j], tu[0], tu[-1]), np.clip(v[0, 0], tv[0], tv[-1])], axis=1)
            expected = (fl.offset[k] + np.interp(u[p, j], fl.profile[0], fl.profile[1][k])
                        + np.interp(v[0, 0], fl.helix[0], fl.helix[1][k]) + surface(pts))
            np.testing.assert_allclose(got[p, j], expected, rtol=0, atol=1e-20)


def test_bilinear_topography_reproduces_a_bilinear_surface_exactly():
    u, v = np.array([0.0, 0.4, 1.0]), np.array([0.0, 0.25, 0.5, 1.0])
    f = lambda a, b: 1e-6 * (0.3 + 2 * a - 1.5 * b + 4 * a * b)  # noqa: E731
    values = f(u[:, None], v[None, :])[None].repeat(3, axis=0)
    fl = ToothFlanks(3, topography=(u, v, values))
    a, b = np.random.default_rng(0).uniform(0, 1, (2, 50))
    np.testing.assert_allclose(fl.separation(np.full(50, 2), a, b), f(a, b), rtol=1e-13, atol=1e-22)


def test_period_digest_and_checks():
    base = np.tile([1e-6, -1e-6], 5)
    assert ToothFlanks(10, offset=base).period() == 2
    assert ToothFlanks(10).period() == 1
    assert ToothFlanks(10, offset=base + np.eye(10)[3] * 1e-9).period() == 10
    a, b = ToothFlanks(10, offset=base), ToothFlanks(10, offset=base.copy())
    assert a == b and repr(a) == repr(b) and hash(a) == hash(b)
    changed = base.copy()
    changed[7] += 1e-15  # one value in the last digit changes the digest: no stale cached result
    assert ToothFlanks(10, offset=changed) != a and repr(ToothFlanks(10, offset=changed)) != repr(a)
    with pytest.raises(ValueError, match="shape"):
        ToothFlanks(10, offset=np.zeros(9))
    with pytest.raises(ValueError, match="increase"):
        ToothFlanks(3, profile=([0.0, 0.5, 0.5], np.zeros((3, 3))))
    with pytest.raises(ValueError, match="finite"):
        ToothFlanks(3, offset=[0.0, np.nan, 0.0])


def test_gear_errors_with_flanks_are_tooth_dependent_with_their_period(case):
    pair = case.pair
    es = ErrorSet(pinion=GearErrors(flanks=ToothFlanks(20, offset=np.tile([1e-6, 0, -1e-6, 0], 5))))
    assert es.pinion.tooth_dependent and cycle_mesh_periods(pair, es) == 4
    rng = np.random.default_rng(5)
    es = replace(es, wheel=GearErrors(flanks=_random_flanks(20, rng)))
    assert cycle_mesh_periods(pair, es) == 20


def test_flanks_equal_to_the_short_term_shapes_give_the_same_separation_and_ltca(case):
    """The paper's short-term set as per-tooth flanks (the profile parabola tabulated at the points the grid
    uses, the helix line and the alternating pitch per tooth): ε equal to round-off, LTCA equal to 1e-12."""
    pair = case.pair
    short = case.errors("short")
    model = LtcaModel(positions_per_mesh=8, points_per_line=12)
    grid = contact_grid(pair, positions(pair, 8, 2), 12)
    start, end = profile_roll_range(pair, "pinion")
    u = np.unique(((grid.pinion_roll - start) / (end - start))[grid.active])
    v = np.unique(grid.face / pair.face_width)
    z = pair.pinion.teeth
    e = short.pinion
    profile = flank_separation(pair, "pinion", GearErrors(profile=e.profile), 0, start + u * (end - start), 0.0)
    helix = flank_separation(pair, "pinion", GearErrors(helix=e.helix), 0, start, v * pair.face_width)
    flanks = ToothFlanks(z, offset=tooth_offsets(pair, e, z), profile=(u, np.tile(profile, (z, 1))),
                         helix=(v, np.tile(helix, (z, 1))))
    measured = replace(short, pinion=GearErrors(flanks=flanks))
    a, b = separation(pair, grid, short), separation(pair, grid, measured)
    np.testing.assert_allclose(b[grid.active], a[grid.active], rtol=0, atol=1e-19)
    ra = run_ltca(pair, short, [500, 2500], model)
    rb = run_ltca(pair, measured, [500, 2500], model)
    assert rb.attrs["mesh_periods"] == ra.attrs["mesh_periods"] == 2
    for var in ("lste", "mesh_stiffness", "lcme"):
        np.testing.assert_allclose(rb[var].values, ra[var].values, rtol=1e-12)
