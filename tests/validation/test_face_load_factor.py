"""The LTCA's face load factor against the closed form of ISO 6336-1 §7 for a helix mismatch.

A linear separation ε(y) = f (y/b − ½) across the face (helix slope f along the contact normal) on flanks in
contact over the whole face, with per-strip springs k_m/b, gives the linear load per unit face width
w(y) = P/b + (k_m/b) f (½ − y/b) and the face load factor K = w_max/w_mean = 1 + k_m f / (2P): the structure
of ISO 6336-1's K_Hβ = 1 + F_βy c_γβ b / (2 F_m), with the LTCA's own mean mesh stiffness in place of c_γβ b.
The LTCA has more than that: the free face ends carry a little more load already without mismatch (K₀ − 1 ≈
0.055 here, measured) and the Palmgren law is not linear. Where the mismatch dominates (the closed form's
K − 1 at least three times K₀ − 1) and no face strip unloads, K − 1 must be the closed form's plus the edge's
within 10 %.
"""
import numpy as np
import pytest

from helixdyn.contact.ltca import face_load_factor, mesh_force
from helixdyn.contact.model import LtcaModel
from helixdyn.gear.deviations import Component, ErrorSet, GearErrors
from helixdyn.pipeline import run_ltca

MODEL = LtcaModel(positions_per_mesh=16, points_per_line=20)
TORQUES = [500.0, 1500.0, 2500.0]


@pytest.fixture(scope="module")
def error_free(pair):
    return run_ltca(pair, ErrorSet(), TORQUES, MODEL)


def test_face_load_factor_of_a_helix_mismatch(pair, error_free):
    k0 = face_load_factor(error_free.point_load.values)
    assert np.all((k0 > 1.0) & (k0 < 1.1))
    km = error_free.mesh_stiffness.values.mean(axis=1)
    force = np.array([mesh_force(pair, t) for t in TORQUES])
    checked = 0
    for f_um in (2.0, 4.0, 8.0, 16.0):
        ds = run_ltca(pair, ErrorSet(pinion=GearErrors(helix=Component("linear", amplitude=f_um * 1e-6))),
                      TORQUES, MODEL)
        k = face_load_factor(ds.point_load.values)
        closed = 1.0 + km * f_um * 1e-6 / (2.0 * force)
        strips = ds.point_load.values.sum(axis=2).mean(axis=1)
        full = strips.min(axis=1) > 0.2 * strips.mean(axis=1)
        use = full & (closed - 1 >= 3 * (k0 - 1))
        np.testing.assert_allclose((k - 1)[use], ((closed - 1) + (k0 - 1))[use], rtol=0.10)
        assert np.all(k > k0)  # any mismatch concentrates the load
        checked += int(use.sum())
    assert checked >= 5


def test_face_load_factor_converges_under_refinement(pair):
    """Unlike the largest load intensity (a single corner point whose intensity grows as 1/√(slice width)),
    the face load factor settles: within 2 % from 20 to 80 points per line, error-free and with 4 µm mismatch."""
    es = ErrorSet(pinion=GearErrors(helix=Component("linear", amplitude=4e-6)))
    for errors in (ErrorSet(), es):
        k = [face_load_factor(run_ltca(pair, errors, [1500.0], LtcaModel(positions_per_mesh=p, points_per_line=n))
                              .point_load.values)[0] for p, n in ((16, 20), (32, 40), (64, 80))]
        assert np.ptp(k) < 0.02 * k[-1], k
