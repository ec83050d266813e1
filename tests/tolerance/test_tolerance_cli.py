"""``helixdyn tolerance`` through the installed console script: files, units, bad input named, nothing left."""
import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import xarray as xr

SCRIPT = shutil.which("helixdyn", path=str(Path(sys.executable).parent)) or shutil.which("helixdyn")
pytestmark = pytest.mark.skipif(SCRIPT is None, reason="console script not installed")
FAST = ("--positions", "8", "--points", "12", "--torque", "300", "1500")


def run(*args):
    return subprocess.run([SCRIPT, "tolerance", *args], capture_output=True, text=True, timeout=600)


def test_tolerance_writes_the_study(tmp_path):
    p = run("--samples", "8", "--grade", "7", "--seed", "3", "--workers", "1", *FAST, "--out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    out = tmp_path / "yuan2018" / "tolerance-grade7"
    names = {f.name for f in out.iterdir()}
    assert {"tolerance.nc", "samples.csv", "summary.csv", "sensitivity.csv", "lste_peak_to_peak.png",
            "face_load_factor.png", "run.json"} <= names
    assert not [n for n in names if n.startswith(".staging")]
    info = json.loads((out / "run.json").read_text())
    assert info["command"] == "tolerance" and info["samples"] == 8 and info["tolerances"]["pinion_grade"] == 7
    with xr.open_dataset(out / "tolerance.nc", engine="h5netcdf") as ds:
        assert ds.lste_peak_to_peak.shape == (8, 2) and ds.lste_peak_to_peak.attrs["units"] == "m"
        assert ds.attrs["mesh_periods"] == 20 and ds.attrs["seed"] == 3
        assert ds.pinion_pitch_offset.attrs["direction"].startswith("reference")
    rows = list(csv.DictReader((out / "samples.csv").open()))
    assert len(rows) == 16 and "lste_peak_to_peak [m]" in rows[0]
    assert "80 positions" not in p.stdout and "160 positions each (20 mesh periods)" in p.stdout
    assert "lste_peak_to_peak [um]" in p.stdout and "largest shares of the PPTE variance" in p.stdout


def test_tolerance_with_dynamics(tmp_path):
    p = run("--samples", "4", "--speed-rpm", "3000", "5000", "--positions", "8", "--points", "12", "--torque",
            "1500", "--workers", "1", "--out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    out = tmp_path / "yuan2018" / "tolerance-grade6"
    assert (out / "rms_dte.png").exists()
    with xr.open_dataset(out / "tolerance.nc", engine="h5netcdf") as ds:
        assert ds.rms_dte.shape == (4, 1, 2) and list(ds.speed.values) == [3000.0, 5000.0]
        assert ds.bearing_acceleration_rms_max.attrs["units"] == "m/s^2"
    assert "rms_dte at 5000 rpm [um]" in p.stdout


def test_dynamics_of_a_long_hunting_cycle_are_refused_at_once(tmp_path):
    """z 23/57 with pitch errors: 1311 mesh periods; the harmonic balance of each sample would need hundreds of
    GiB, so the run stops before any work, naming --speed-rpm."""
    import time
    t = time.perf_counter()
    p = run("example", "--speed-rpm", "3000", "--samples", "2", "--positions", "8", "--points", "12", "--torque",
            "300", "--workers", "1", "--out", str(tmp_path))
    assert p.returncode == 2 and "--speed-rpm" in p.stderr and "GiB" in p.stderr and "Traceback" not in p.stderr
    assert time.perf_counter() - t < 30 and not list(tmp_path.iterdir())


def test_without_inspection_every_draw_is_kept(tmp_path):
    p = run("--samples", "4", "--no-inspection", *FAST, "--workers", "1", "--no-figures", "--out", str(tmp_path))
    assert p.returncode == 0, p.stderr
    with xr.open_dataset(tmp_path / "yuan2018" / "tolerance-grade6" / "tolerance.nc", engine="h5netcdf") as ds:
        assert ds.attrs["inspect"] == 0 and int(ds.pinion_attempts.max()) == 1
    assert "inspection:" not in p.stdout


#: bad input, each named in one line; the first through the console script, the rest in-process (the same `main`,
#: without a process start each)
BAD = [
    (("--grade", "13"), "--grade"),
    (("--pinion-grade", "-1"), "--pinion-grade"),
    (("--samples", "0"), "--samples"),
    (("--workers", "0"), "--workers"),
    (("--torque", "-3"), "--torque"),
    (("--positions", "1"), "--positions"),
    (("--vary", "helix_slop"), "--vary"),
    (("--speed-rpm", "-5"), "--speed-rpm"),
    (("--pinion-grade", "6", "--wheel-grade", "13"), "--wheel-grade"),
    (("--grade", "13", "--wheel-grade", "6"), "--grade"),
    (("--vary", "misalignment"), "--misalignment-um"),
    (("--misalignment-um", "-1", "5"), "--misalignment-um"),
]


def _bad_args(args, tmp_path):
    return [*args, "--samples" if "--samples" not in args else "--seed", "2", "--no-figures", "--out", str(tmp_path)]


def test_bad_input_through_the_console_script_is_named_and_writes_nothing(tmp_path):
    args, named = BAD[0]
    p = run(*_bad_args(args, tmp_path))
    assert p.returncode == 2
    assert named in p.stderr and "Traceback" not in p.stderr, p.stderr
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("args, named", BAD)
def test_bad_input_is_named_and_writes_nothing(tmp_path, capsys, args, named):
    from helixdyn.cli import main
    try:
        code = main(["tolerance", *_bad_args(args, tmp_path)])
    except SystemExit as stop:  # argparse's refusal (the console script exits with it)
        code = stop.code
    assert code == 2
    err = capsys.readouterr().err
    assert named in err and len(err.strip().splitlines()) == 1, err
    assert not list(tmp_path.iterdir())
