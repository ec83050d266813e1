"""`helixdyn ltca` with the system's deflection: the switch, the run folder, the outputs with units, run.json's
record of the iterations, the figures with and without the coupling, and errors naming the key or flag."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from helixdyn import cli

HELIXDYN = str(Path(sys.executable).with_name("helixdyn"))


def test_ltca_coupled_writes_the_coupling(tmp_path):
    rc = cli.main(["ltca", "--system-deflection", "--torque", "500", "2500", "--positions", "8", "--points", "12",
                   "--out", str(tmp_path)])
    assert rc == 0
    out = tmp_path / "yuan2018" / "ltca-short-analytic-coupled"
    names = {p.name for p in out.iterdir()}
    assert {"ltca.nc", "contact_pattern.png", "contact_pattern_uncoupled.png", "face_load.png",
            "summary.csv", "run.json"} <= names
    info = json.loads((out / "run.json").read_text())
    assert info["system_deflection"] is True
    coupling = info["coupling"]
    assert coupling["tolerance_um"] == 0.01 and len(coupling["iterations"]) == 2
    assert all(len(h) == n and h[0] == 0.0 for h, n in zip(coupling["misalignment_history_um"],
                                                           coupling["iterations"]))
    with xr.open_dataset(out / "ltca.nc", engine="h5netcdf") as ds:
        assert ds.attrs["system_deflection"] == "coupled"
        for name in ("system_misalignment", "face_load", "face_load_factor", "face_load_factor_uncoupled",
                     "face_load_factor_iso", "coupling_iterations", "centre_distance_change", "relative_tilt",
                     "load_intensity_uncoupled"):
            assert "units" in ds[name].attrs, name
        assert np.allclose(coupling["misalignment_um"], ds.system_misalignment.values * 1e6)
    header = (out / "summary.csv").read_text().splitlines()[0]
    assert "K_Hbeta uncoupled" in header and "iterations" in header


def test_no_system_deflection_is_the_default_run_of_the_paper_case(tmp_path):
    rc = cli.main(["ltca", "--no-system-deflection", "--torque", "500", "--positions", "8", "--points", "12",
                   "--no-figures", "--out", str(tmp_path)])
    assert rc == 0 and (tmp_path / "yuan2018" / "ltca-short-analytic" / "ltca.nc").exists()


def test_coupling_a_case_without_system_is_a_one_line_error(tmp_path):
    case = tmp_path / "pair.toml"
    case.write_text("[pair]\nnormal_module_mm = 4\nnormal_pressure_angle_deg = 20\nhelix_angle_deg = 0\n"
                    "face_width_mm = 40\n[pinion]\nteeth = 23\n[wheel]\nteeth = 41\n")
    res = subprocess.run([HELIXDYN, "ltca", str(case), "--system-deflection", "--out", str(tmp_path / "o")],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "--system-deflection" in res.stderr and "[system]" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
