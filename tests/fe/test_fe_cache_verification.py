"""The FE compliance cache serves only tables that verify (issue 18, finding 1): a flipped byte, a NaN, a table
scaled by hand (× 1.3) and tables made by other FE code are each caught, reported in one line and rebuilt."""
import numpy as np
import pytest
import xarray as xr

pytest.importorskip("skfem")

from helixdyn.cache_entry import DamagedEntry  # noqa: E402
from helixdyn.contact.fe import cache  # noqa: E402
from helixdyn.contact.fe.mesh import resolution_named  # noqa: E402
from helixdyn.contact.fe.tables import table_key  # noqa: E402
from helixdyn.gear.geometry import Gear, GearPair  # noqa: E402


@pytest.fixture(scope="module")
def built():
    """yuan2018's pinion on the coarse mesh, from the suite's cache (built once per session, shared with the FE
    LTCA tests): the damage below is done to copies in each test's own folder."""
    import math
    pair = GearPair(Gear(20, "right", bore_diameter=0.07), Gear(20, "left", bore_diameter=0.07), 0.010,
                    math.radians(20), math.radians(25), 0.060)
    return pair, cache.load_or_build(pair, pair.pinion, "coarse", progress=False)


def _rewrite(path, change):
    with xr.open_dataset(path, engine="h5netcdf") as f:
        ds = f.load()
    change(ds)
    ds.to_netcdf(path, engine="h5netcdf")


def _flip(path, values):
    data = bytearray(path.read_bytes())
    at = data.find(np.ascontiguousarray(values).tobytes()[:16])
    assert at > 0
    data[at + 7] ^= 0x10
    path.write_bytes(bytes(data))


@pytest.mark.parametrize("damage", ["flipped byte", "NaN", "scaled x 1.3", "other FE code"])
def test_a_damaged_table_is_rebuilt_never_used(built, tmp_path, monkeypatch, damage):
    import shutil
    pair, tables = built
    key = table_key(pair, pair.pinion, resolution_named("coarse"))
    path = cache.cache_path(pair, pair.pinion, "coarse", tmp_path)
    if damage == "other FE code":  # written by another version of the FE code: its key holds another fingerprint
        monkeypatch.setattr(cache, "CODE", ("helixdyn.contact.fe.mesh",), raising=False)
        cache.save_tables(path, tables, key)
        monkeypatch.undo()
    else:
        cache.save_tables(path, tables, key)
        if damage == "flipped byte":
            _flip(path, tables.global_table)
        elif damage == "NaN":
            _rewrite(path, lambda ds: ds["global_table"].values.__setitem__((0, 1, 1), np.nan))
        else:
            _rewrite(path, lambda ds: ds["global_table"].__imul__(1.3))
    kept = tmp_path / "kept" / path.name  # the damaged entry as it was, for the checks below
    kept.parent.mkdir()
    shutil.copy(path, kept)
    calls = []
    with pytest.warns(UserWarning, match="failed verification") as caught:  # the code before used it silently
        back = cache.load_or_build(pair, pair.pinion, "coarse", lambda *a, **k: calls.append(1) or tables,
                                   cache_dir=tmp_path)
    assert calls == [1] and len(caught) == 1 and "\n" not in str(caught[0].message)
    np.testing.assert_array_equal(back.global_table, tables.global_table)
    assert cache.check_file(path)[0] == "ok"  # the rebuilt table replaced it
    with pytest.raises(DamagedEntry):
        cache.load_tables(kept, key)
    assert cache.check_file(kept)[0] == ("stale" if damage == "other FE code" else "damaged")


def test_tables_that_break_physics_are_refused_even_with_a_valid_checksum(built):
    _, tables = built
    from dataclasses import replace
    cache.check_tables(tables)
    bad = replace(tables, fe_table=tables.fe_table.copy())
    bad.fe_table[list(tables.offsets).index(0), 0, 0] *= -1  # a negative compliance on the diagonal
    with pytest.raises(DamagedEntry, match="diagonal"):
        cache.check_tables(bad)
