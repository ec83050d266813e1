"""`helixdyn modes` and `helixdyn static` end to end on the textbook case (fast: given mesh stiffness)."""
from importlib import resources

import pytest
import xarray as xr

pytest.importorskip("helixdyn.cli")
from helixdyn.cli import main  # noqa: E402

TEXTBOOK = str(resources.files("helixdyn.cases").joinpath("textbook_spur_rotor.toml"))


def test_modes_command(tmp_path, capsys):
    assert main(["modes", TEXTBOOK, "--modes", "8", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "dominant mesh mode" in out and "rigid-body mode(s) filtered" in out
    ds = xr.load_dataset(tmp_path / "textbook_spur_rotor" / "modes" / "modes.nc")
    assert ds.frequency.size == 8 and ds.frequency.attrs["units"] == "Hz"
    assert (tmp_path / "textbook_spur_rotor" / "modes" / "modes.png").is_file()


def test_static_command(tmp_path, capsys):
    assert main(["static", TEXTBOOK, "--torque", "150", "--out", str(tmp_path)]) == 0
    assert "bearing reactions" in capsys.readouterr().out
    ds = xr.load_dataset(tmp_path / "textbook_spur_rotor" / "static" / "static.nc")
    assert float(ds.output_torque) == 150.0
    assert ds.bearing_force.attrs["units"].startswith("N")


def test_bad_torque_is_a_one_line_error(tmp_path, capsys):
    assert main(["static", TEXTBOOK, "--torque", "-1", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--torque" in err
