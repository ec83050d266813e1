"""The main job does not import dask, and the NetCDF file written without it is xarray's own."""
import io
import os
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from helixdyn.dask_guard import netcdf_store_bytes

pytest.importorskip("dask")

PROBE = """
import sys
from helixdyn.cli import main
code = main(["ltca", "--no-figures", "--out", sys.argv[1]])
print(code, "dask" in sys.modules, "distributed" in sys.modules, "matplotlib" in sys.modules)
"""


def test_ltca_without_figures_imports_neither_dask_nor_matplotlib(tmp_path):
    env = dict(os.environ, HELIXDYN_CACHE=str(tmp_path / "cache"))
    out = subprocess.run([sys.executable, "-c", PROBE, str(tmp_path / "out")], capture_output=True, text=True,
                         timeout=300, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split()[-4:] == ["0", "False", "False", "False"]


def test_store_bytes_are_the_same_file_as_to_netcdf():
    ds = xr.Dataset({"k": (("torque", "angle"), np.arange(12.0).reshape(3, 4), {"units": "N/m"}),
                     "name": (("torque",), np.array(["a", "bb", "ccc"]))},
                    coords={"torque": ("torque", [100.0, 300.0, 2500.0], {"units": "N m"})},
                    attrs={"case": "yuan2018", "mesh_periods": 2})
    mine = xr.open_dataset(io.BytesIO(netcdf_store_bytes(ds)), engine="h5netcdf").load()
    ref = xr.open_dataset(io.BytesIO(bytes(ds.to_netcdf(engine="h5netcdf"))), engine="h5netcdf").load()
    assert mine.identical(ref) and mine.identical(ds)


FAKE_PINT = """
import sys
from helixdyn.dask_guard import defer_dask
defer_dask()
print("xarray" in sys.modules)
import numpy as np
import xarray as xr
ds = xr.Dataset({"a": ("x", np.arange(3.0))}, coords={"x": np.arange(3)})
print("pint" in sys.modules, "dask" in sys.modules)
"""


def test_an_installed_pint_is_not_imported_by_building_a_dataset(tmp_path):
    """xarray looks up every duck-array module it knows when it builds an index; pint imports dask itself, so a
    user with pint installed (ROSS needs it) paid dask's import in `helixdyn ltca`. A stand-in pint on the path
    (its import is recorded) shows that building a Dataset after `defer_dask` imports neither; `defer_dask`, called
    before xarray's import, imports no xarray itself (the deferral is made when xarray is imported)."""
    fake = tmp_path / "site" / "pint"
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text("__version__ = '0.25'\nclass Quantity: pass\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path / "site"), os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, "-c", FAKE_PINT], capture_output=True, text=True, timeout=120, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "False", "False"]
