"""The NetCDF files helixdyn writes are xarray's own, byte for byte, although h5netcdf's path lookups are
memoized during the write (`helixdyn.lookup_memo`): the datasets of ``helixdyn ltca``, ``sweep`` and
``tolerance`` (small runs) written by `netcdf_bytes` equal ``ds.to_netcdf(engine="h5netcdf")``, and read back
they hold every variable, coordinate, attribute, unit and encoding of what was written."""
from __future__ import annotations

import io

import h5netcdf
import h5py
import numpy as np
import pytest
import xarray as xr

from helixdyn.cli import main
from helixdyn.lookup_memo import memoized_lookups
from helixdyn.output import OutputFolder, netcdf_bytes

COMMANDS = {
    "ltca": ["ltca", "--torque", "300", "1500", "--positions", "8", "--points", "12", "--no-figures"],
    "sweep": ["sweep", "yuan2018", "--speed-rpm", "2000:2400:200", "--torque", "2500", "--no-figures",
              "--no-error-estimate"],
    "tolerance": ["tolerance", "--samples", "4", "--positions", "8", "--points", "12", "--torque", "300", "1500",
                  "--workers", "1", "--no-figures"],
}


def _written(command, tmp_path, monkeypatch):
    """The (dataset, encoding) the command hands to `OutputFolder.write_dataset`."""
    seen = []
    original = OutputFolder.write_dataset

    def capture(self, ds, name, encoding=None):
        seen.append((ds, encoding))
        return original(self, ds, name, encoding)

    monkeypatch.setattr(OutputFolder, "write_dataset", capture)
    assert main([*COMMANDS[command], "--out", str(tmp_path / command)]) == 0
    assert len(seen) == 1
    return seen[0]


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_written_file_is_xarrays_own_byte_for_byte_and_reads_back_whole(command, tmp_path, monkeypatch):
    ds, encoding = _written(command, tmp_path, monkeypatch)
    mine = netcdf_bytes(ds, encoding)
    assert mine == bytes(ds.to_netcdf(engine="h5netcdf", encoding=encoding or None))
    back = xr.open_dataset(io.BytesIO(mine), engine="h5netcdf").load()
    assert set(back.variables) == set(ds.variables) and back.attrs == ds.attrs
    for name, var in ds.variables.items():
        got = back[name]
        assert got.dims == var.dims and got.attrs == var.attrs, name
        if "units" in var.attrs:
            assert got.attrs["units"] == var.attrs["units"]
        wanted = (encoding or {}).get(name, {})
        if "dtype" in wanted:
            assert got.encoding["dtype"] == np.dtype(wanted["dtype"]), name
            np.testing.assert_allclose(got.values, var.values.astype(wanted["dtype"]), rtol=0, err_msg=name)
        else:
            assert got.dtype == var.dtype and got.identical(ds[name]), name
        for key in ("zlib", "complevel", "shuffle"):
            if key in wanted:
                assert got.encoding[key] == wanted[key], (name, key)


def test_a_replaced_path_is_looked_up_again():
    """A dataset deleted and created again under the same path is the new one, not a remembered handle."""
    buffer = io.BytesIO()
    with h5netcdf.File(buffer, "w") as f, memoized_lookups(f):
        f.dimensions = {"x": 3}
        first = f._h5file["/x"]
        assert f._h5file["/x"] is first  # remembered
        f.create_variable("x", ("x",), data=np.arange(3.0))
        assert f._h5file["/x"] is not first and f._h5file["/x"][()].tolist() == [0.0, 1.0, 2.0]
    with h5py.File(io.BytesIO(buffer.getvalue()), "r") as back:
        assert back["x"][()].tolist() == [0.0, 1.0, 2.0]
