"""``helixdyn cache info|verify|clear`` on a folder that holds entries of every kind: LTCA excitations
(``ltca-*.nc``), FE tables (``fe-*.nc``) and gear-body element stiffnesses (``body-*.nc``, which the command once
ignored). Each kind is counted, verified (ok / stale / damaged) and removed like the others."""
import numpy as np
import pytest
import xarray as xr

from helixdyn.case import load_case
from helixdyn.cli import main
from helixdyn.contact.fe import body_element
from helixdyn.gear.blank import BlankLayers

pytest.importorskip("skfem")

E, NU = 206e9, 0.3
#: small webbed blanks on the coarsest mesh (2 elements across the web): a fraction of a second each
BLANKS = [BlankLayers(np.array([0.02, 0.03, 0.05, 0.06]), np.array([0.02, web, 0.02]), np.array([0.0, 0.002, 0.0]),
                      0.02) for web in (0.006, 0.008, 0.010)]


def _body_entry(folder, layers):
    """The element of `layers` computed and cached in `folder`; its file."""
    before = set(folder.glob("body-*.nc"))
    body_element.element_stiffness(layers, E, NU, 2, folder)
    (path,) = set(folder.glob("body-*.nc")) - before
    return path


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """A cache folder with one sound LTCA entry, one damaged FE file, and three gear-body entries: one sound, one
    made by other FE code (stale), one edited by hand after it was written (damaged). Built once; each test gets
    a copy (`folder`)."""
    from helixdyn import pipeline
    path = tmp_path_factory.mktemp("cache")
    body_element._cached.cache_clear()
    case = load_case("yuan2018").with_settings(positions_per_mesh=8, points_per_line=12)
    pipeline.ltca_excitation(case, 2500.0, cache=path)
    (path / "fe-0123456789abcdef.nc").write_bytes(b"not a netcdf file")
    ok = _body_entry(path, BLANKS[0])
    with pytest.MonkeyPatch.context() as mp:  # another version of the FE code
        mp.setattr(body_element, "CODE", ("helixdyn.contact.fe.mesh",))
        stale = _body_entry(path, BLANKS[1])
    damaged = _body_entry(path, BLANKS[2])
    with xr.open_dataset(damaged, engine="h5netcdf") as f:
        ds = f.load()
    ds["stiffness"].values[0, 0] *= 1.3  # the checksum no longer matches
    ds.to_netcdf(damaged, engine="h5netcdf")
    body_element._cached.cache_clear()
    yield path, {"ok": ok.name, "stale": stale.name, "damaged": damaged.name}
    body_element._cached.cache_clear()


@pytest.fixture
def folder(built, tmp_path):
    """This test's copy of the `built` folder, and its body entries by state."""
    import shutil
    source, names = built
    path = tmp_path / "cache"
    shutil.copytree(source, path)
    body_element._cached.cache_clear()
    return path, {state: path / name for state, name in names.items()}


def _rows(text: str) -> dict:
    """{first cell: the other cells} of the table lines `print_table` wrote."""
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.split("  ") if c.strip()]
        if len(cells) >= 2:
            rows[cells[0]] = cells[1:]
    return rows


def test_info_counts_every_kind(folder, capsys):
    path, _ = folder
    assert main(["cache", "info", "--cache-dir", str(path)]) == 0
    rows = _rows(capsys.readouterr().out)
    assert rows["LTCA mesh excitation"][0] == "1"
    assert rows["FE compliance tables"][0] == "1"
    assert rows["gear-body element stiffness"][0] == "3"
    size = sum(p.stat().st_size for p in path.glob("body-*.nc")) / 1e6
    assert float(rows["gear-body element stiffness"][1]) == pytest.approx(size, abs=0.051)


def test_verify_tells_sound_stale_and_damaged_body_entries_apart(folder, capsys):
    path, body = folder
    assert main(["cache", "verify", "--cache-dir", str(path)]) == 1  # damaged entries: exit 1
    out = capsys.readouterr().out
    rows = _rows(out)
    for state, entry in body.items():
        assert rows[entry.name][0] == state, (entry.name, rows[entry.name])
    assert "axial" in rows[body["ok"].name][1] and "2 elements across" in rows[body["ok"].name][1]
    (ltca,) = path.glob("ltca-*.nc")
    assert rows[ltca.name][0] == "ok" and rows["fe-0123456789abcdef.nc"][0] == "damaged"
    assert "5 entries: 2 ok, 1 stale" in out and "2 damaged" in out


def test_a_renamed_or_foreign_body_file_is_damaged(folder):
    path, body = folder
    renamed = body["ok"].with_name("body-0000000000000000.nc")
    body["ok"].rename(renamed)
    assert body_element.check_file(renamed) == ("damaged", "its key does not match its file name")
    foreign = path / "body-1111111111111111.nc"
    xr.Dataset({"stiffness": (("dof_i", "dof_j"), np.eye(6))}).to_netcdf(foreign, engine="h5netcdf")
    assert body_element.check_file(foreign)[0] == "damaged"


def test_clear_stale_keeps_only_sound_entries_then_clear_removes_all(folder, capsys, monkeypatch):
    path, body = folder
    assert main(["cache", "clear", "--stale", "--cache-dir", str(path)]) == 0
    assert "removed 3 entries (2 sound entries kept)" in capsys.readouterr().out
    assert sorted(p.name for p in path.glob("body-*.nc")) == [body["ok"].name]
    assert len(list(path.glob("ltca-*.nc"))) == 1 and not list(path.glob("fe-*.nc"))
    # the kept element is served from its file: no FE
    from helixdyn.contact.fe import axisymmetric
    calls = []
    real = axisymmetric.rim_stiffness_matrix
    monkeypatch.setattr(axisymmetric, "rim_stiffness_matrix", lambda *a: calls.append(a) or real(*a))
    body_element.element_stiffness(BLANKS[0], E, NU, 2, path)
    assert not calls
    assert main(["cache", "clear", "--cache-dir", str(path)]) == 0
    assert "removed 2 entries" in capsys.readouterr().out
    assert not list(path.glob("*.nc"))
