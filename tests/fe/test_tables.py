"""FE influence tables (coarse mesh): invariants, interface conventions, cache behaviour."""
import math

import numpy as np
import pytest

pytest.importorskip("skfem")

from helixdyn.cache_entry import DamagedEntry, cache_folder
from helixdyn.contact.fe import cache
from helixdyn.contact.fe.compliance import FEFlankCompliance, fe_flank_compliance
from helixdyn.contact.fe.flank import flank_normal, flank_point
from helixdyn.contact.fe.mesh import resolution_named
from helixdyn.contact.fe.tables import table_key
from helixdyn.gear.geometry import Gear, GearPair


def yuan_pair():
    return GearPair(Gear(20, "right", bore_diameter=0.07), Gear(20, "left", bore_diameter=0.07),
                    0.010, math.radians(20), math.radians(25), 0.060)


@pytest.fixture(scope="module")
def pair():
    return yuan_pair()


@pytest.fixture(scope="module")
def tables(pair):
    """The pinion's coarse tables from the suite's cache: yuan2018's pinion (the same key), built once per session
    and shared with the FE LTCA tests (the first test of a session to ask builds them)."""
    return cache.load_or_build(pair, pair.pinion, "coarse", progress=False)


def test_tables_are_reciprocal_without_symmetrisation(tables):
    slot = list(tables.offsets).index(0)
    for lam in (tables.fe_table[slot], tables.local_table, tables.global_table[slot]):
        assert np.max(np.abs(lam - lam.T)) <= 1e-6 * np.max(np.abs(lam))


def test_global_table_is_positive_definite_and_below_the_raw_fe(tables):
    slot = list(tables.offsets).index(0)
    glob = tables.global_table[slot]
    assert np.linalg.eigvalsh(glob)[0] > 0
    # the local sub-structure is a clamped part of the same mesh: Λ_FE − Λ_local is PSD, so diagonals drop
    assert np.all(np.diag(tables.local_table) > 0)
    assert np.all(np.diag(glob) < np.diag(tables.fe_table[slot]))


def test_neighbour_teeth_are_coupled_and_weaker_than_the_loaded_tooth(tables):
    sums = {int(a): tables.global_table[i].sum() for i, a in enumerate(tables.offsets)}
    assert 0 < sums[1] < 0.3 * sums[0] and 0 < sums[-1] < 0.3 * sums[0]
    assert abs(sums[1] / sums[-1] - 1) < 0.15  # nearly symmetric sector
    assert abs(sums[2]) < abs(sums[1])


def test_flank_normal_is_the_unit_normal_of_the_flank_surface(pair):
    g = pair.pinion
    roll, face = np.array([0.02, 0.04, 0.06]), np.array([0.0, 0.03, 0.055])
    n = flank_normal(pair, g, roll, face)
    h = 1e-7
    dr = (flank_point(pair, g, roll + h, face) - flank_point(pair, g, roll - h, face)) / (2 * h)
    dy = (flank_point(pair, g, roll, face + h) - flank_point(pair, g, roll, face - h)) / (2 * h)
    assert np.allclose(np.linalg.norm(n, axis=0), 1.0)
    assert np.max(np.abs(np.sum(n * dr, 0)) / np.linalg.norm(dr, axis=0)) < 1e-6
    assert np.max(np.abs(np.sum(n * dy, 0)) / np.linalg.norm(dy, axis=0)) < 1e-6
    # inward (towards +angle, into the tooth) and inclined by the base helix angle
    p = flank_point(pair, g, roll, face)
    tangential = -p[1] * n[0] + p[0] * n[1]
    assert np.all(tangential > 0)
    assert np.allclose(np.abs(n[2]), math.sin(pair.base_helix_angle))


def test_contact_lines_of_the_grid_are_generators_of_the_modelled_flank(pair):
    """Along a contact line roll changes with face at −tan β_b for a right-hand gear: those points of the
    −angle flank of the right-hand model lie on one straight line (a generator of the involute helicoid)."""
    g = pair.pinion
    face = np.linspace(0.0, 0.06, 7)
    roll = 0.05 - face * math.tan(pair.base_helix_angle)
    p = flank_point(pair, g, roll, face)
    d = p - p[:, :1]
    cross = np.cross(d[:, 1:].T, d[:, -1])
    assert np.max(np.linalg.norm(cross, axis=1)) < 1e-12


def test_interface_broadcasts_mirrors_and_wraps_offsets(pair, tables):
    pin = FEFlankCompliance(pair, pair.pinion, tables, "pinion")
    whl = FEFlankCompliance(pair, pair.wheel, tables, "wheel")
    rng = np.random.default_rng(1)
    roll = rng.uniform(0.02, 0.06, 12)
    face = rng.uniform(0.0, 0.06, 12)
    off = rng.integers(-2, 3, (12, 12))
    outer = pin.influence(off, roll[:, None], face[:, None], roll[None, :], face[None, :])
    general = pin.influence(off, np.broadcast_to(roll[:, None], (12, 12)), np.broadcast_to(face[:, None], (12, 12)),
                            np.broadcast_to(roll[None, :], (12, 12)), np.broadcast_to(face[None, :], (12, 12)))
    assert np.allclose(outer, general, rtol=1e-12, atol=0)
    same = pin.influence(0, roll[:, None], face[:, None], roll[None, :], face[None, :])
    assert np.allclose(same, same.T, rtol=1e-9) and np.linalg.eigvalsh(same)[0] > 0
    # left hand = mirror across the face: the wheel at face y is the right-hand table at b − y, offsets reversed
    b = pair.face_width
    assert np.allclose(whl.influence(-1, roll, face, roll[::-1], face[::-1]),
                       pin.influence(1, roll, b - face, roll[::-1], b - face[::-1]))
    # tooth numbers wrap: 0 − 19 is the neighbour +1 of a 20-tooth gear
    assert np.allclose(pin.influence(-19, roll, face, roll, face), pin.influence(1, roll, face, roll, face))
    assert np.all(pin.influence(5, roll, face, roll, face) == 0)


def test_cache_round_trip_and_rejects_foreign_or_corrupt_files(pair, tables, tmp_path, monkeypatch):
    key = table_key(pair, pair.pinion, resolution_named("coarse"))
    path = cache.cache_path(pair, pair.pinion, "coarse", tmp_path)
    cache.save_tables(path, tables, key)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # atomic: no temporary left behind
    back = cache.load_tables(path, key)
    assert np.array_equal(back.global_table, tables.global_table)
    # a different material is a different key -> different file; loading with the wrong key is refused
    other = dict(key, youngs_modulus=210e9)
    with pytest.raises(DamagedEntry):
        cache.load_tables(path, other)
    # corrupt file: detected, rebuilt (here: the builder is replaced to count calls), never used
    path.write_bytes(b"not a netcdf file")
    with pytest.raises(DamagedEntry):
        cache.load_tables(path, key)
    calls = []
    monkeypatch.setattr("helixdyn.contact.fe.compliance.build_flank_tables",
                        lambda *a, **k: calls.append(1) or tables)
    with pytest.warns(UserWarning, match="rebuilding"):
        comp = fe_flank_compliance(pair, pair.pinion, "coarse", cache_dir=tmp_path, progress=False)
    assert calls == [1] and comp.role == "pinion"
    again = fe_flank_compliance(pair, pair.pinion, "coarse", cache_dir=tmp_path, progress=False)
    assert calls == [1]  # reused
    assert np.array_equal(again.tables.global_table, tables.global_table)
    # HELIXDYN_CACHE selects the folder
    monkeypatch.setenv("HELIXDYN_CACHE", str(tmp_path / "env"))
    assert cache_folder() == tmp_path / "env"
