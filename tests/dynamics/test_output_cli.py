"""``helixdyn dynamics`` through the installed console script: defaults, outputs, reuse of an ltca.nc, and
one-line errors with exit code 2 for bad input, unstable and non-converging runs."""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from helixdyn.dynamics.accuracy import with_error

CASE_DIR = Path(__file__).resolve().parents[2] / "src" / "helixdyn" / "cases"
SCRIPT = shutil.which("helixdyn", path=str(Path(sys.executable).parent)) or shutil.which("helixdyn")


def helixdyn(*args):
    assert SCRIPT, "the helixdyn console script is not installed (pip install -e .)"
    return subprocess.run([SCRIPT, *args], capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("dyn") / "res"
    res = helixdyn("dynamics", "--out", str(out))
    return res, out / "yuan2018" / "dynamics-long-hb"


def test_default_run_prints_tables_and_writes_everything(default_run):
    res, out = default_run
    assert res.returncode == 0, res.stderr
    text = res.stdout
    assert "errors long, 5000 r/min" in text and "harmonic balance" in text
    for torque in ("=== 300 N m", "=== 2500 N m"):
        assert torque in text
    assert text.count("five largest spectral lines") == 2 and text.count("f_r1 (= f_r2)") >= 2
    names = {p.name for p in out.iterdir()}
    assert {"dynamics.nc", "summary.csv", "run.json", "dte_300Nm.png", "dte_2500Nm.png",
            "bearing1_y_acceleration_300Nm.png", "bearing1_y_acceleration_2500Nm.png"} <= names
    assert not [n for n in names if n.startswith(".staging")]
    info = json.loads((out / "run.json").read_text())
    assert set(info["files"]) <= names and info["command"] == "dynamics" and info["errors"] == "long"
    with xr.open_dataset(out / "dynamics.nc", engine="h5netcdf") as ds:
        assert list(ds.torque.values) == [300.0, 2500.0]
        assert ds.attrs["solver"] == "harmonic_balance" and ds.attrs["speed_rpm"] == 5000.0
        assert ds.attrs["excitation_mesh_periods"] == 20  # one revolution
        for var in ("dte", "mesh_force", "dte_spectrum", "static_dte"):
            assert ds[var].attrs["units"] in ("m", "N") and "normal" in ds[var].attrs["direction"]
        for var in ("acceleration", "bearing_force", "acceleration_rms", "dynamic_factor", "solve_seconds"):
            assert "units" in ds[var].attrs
        # the table prints what the file holds, with the estimated numerical error (`accuracy`)
        d = ds.sel(torque=300.0)
        assert f"RMS DTE {with_error(d.dte_rms, d.dte_rms_error, 1e6)} um" in text
        assert f"dynamic factor {with_error(d.dynamic_factor, d.dynamic_factor_error, spec='.4f')}" in text
        assert d.dte_rms_error.attrs["units"] == "m" and 0 < float(d.dte_rms_error) < float(d.dte_rms)
        # whole periods: the record times are k T / N
        t = ds.time.values
        assert ds.attrs["excitation_period_s"] == pytest.approx(t.size * (t[1] - t[0]), rel=1e-12)
    csv = (out / "summary.csv").read_text().splitlines()
    assert csv[0].startswith("torque [N m],RMS DTE [um]") and len(csv) == 3


def test_short_errors_newmark_no_figures(tmp_path):
    out = tmp_path / "nm"
    res = helixdyn("dynamics", "--errors", "short", "--speed-rpm", "3000", "--torque", "1500", "--solver",
                   "newmark", "--no-figures", "--out", str(out))
    assert res.returncode == 0, res.stderr
    out = out / "yuan2018" / "dynamics-short-newmark"
    assert not list(out.glob("*.png"))
    with xr.open_dataset(out / "dynamics.nc", engine="h5netcdf") as ds:
        assert ds.attrs["solver"] == "newmark" and ds.attrs["error_set"] == "short"
        assert ds.attrs["excitation_mesh_periods"] == 2 and ds.attrs["steps_per_mesh"] == 128
        assert bool(ds.convergence_converged.values.all())
        # 3000 r/min: f_m = 1000 Hz, the record (two mesh periods) puts lines every 500 Hz
        assert ds.frequency.values[1] == pytest.approx(500.0, rel=1e-12)
        assert ds.attrs["mesh_frequency_Hz"] == pytest.approx(1000.0)


def test_given_ltca_is_reused_at_its_own_torques_only(tmp_path):
    lt = tmp_path / "lt"
    res = helixdyn("ltca", "--errors", "short", "--torque", "300", "1500", "--positions", "8", "--points", "12",
                   "--no-figures", "--out", str(lt))
    assert res.returncode == 0, res.stderr
    ltca_nc = lt / "yuan2018" / "ltca-short-analytic" / "ltca.nc"
    out = tmp_path / "dyn"
    res = helixdyn("dynamics", "--ltca", str(ltca_nc), "--torque", "1500", "--no-figures", "--out", str(out))
    assert res.returncode == 0, res.stderr
    out = out / "yuan2018" / "dynamics-short-hb-given-ltca"  # the error set of the given LTCA
    with xr.open_dataset(out / "dynamics.nc", engine="h5netcdf") as ds, \
            xr.open_dataset(ltca_nc, engine="h5netcdf") as ltca:
        assert ds.attrs["error_set"] == "short" and ds.attrs["ltca_positions_per_mesh"] == 8
        # the excitation is the stored one at 1500 N m: its mean stiffness exactly
        k = ltca.mesh_stiffness.sel(torque=1500).mean("pinion_angle").values
        assert float(ds.mean_mesh_stiffness[0]) == pytest.approx(float(k), rel=1e-12)
        assert "at a stored torque" in ds.attrs["ltca_detail"]
    # a torque between (900) or outside (2500) the stored ones is refused: k_m, e_m are not linear in the torque
    for torque in ("900", "2500"):
        res = helixdyn("dynamics", "--ltca", str(ltca_nc), "--torque", torque, "--out", str(tmp_path / "x"))
        assert res.returncode == 2 and "--torque" in res.stderr and "300, 1500 N m" in res.stderr
        assert len(res.stderr.strip().splitlines()) == 1


BAD = [
    (("--speed-rpm", "0"), "--speed-rpm"),
    (("--speed-rpm", "-5000"), "--speed-rpm"),
    (("--speed-rpm", "nan"), "--speed-rpm"),
    (("--speed-rpm", "inf"), "--speed-rpm"),
    (("--torque", "0"), "--torque"),
    (("--torque", "300", "-1"), "--torque"),
    (("--errors", "lng"), "did you mean 'long'"),
    (("--harmonics", "0"), "--harmonics"),
    (("--ltca", "missing.nc"), "file not found"),
    (("yuan2019",), "did you mean 'yuan2018'"),
]


@pytest.mark.parametrize("args, text", BAD[::3])
def test_bad_input_one_line_exit_2(tmp_path, args, text):
    out = tmp_path / "out"
    res = helixdyn("dynamics", *args, "--out", str(out))
    assert res.returncode == 2, res.stdout
    assert text in res.stderr and "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    assert not out.exists() or not any(out.iterdir())


@pytest.mark.parametrize("args, text", [b for i, b in enumerate(BAD) if i % 3])
def test_bad_input_in_process(tmp_path, capsys, args, text):
    """The same checks through cli.main (no interpreter start-up per case)."""
    from helixdyn import cli
    out = tmp_path / "out"
    assert cli.main(["dynamics", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert text in err and len(err.strip().splitlines()) == 1
    assert not out.exists() or not any(out.iterdir())


@pytest.fixture(scope="module")
def undamped_case(tmp_path_factory):
    """yuan2018 with almost no damping: mesh ζ 0.002, no structural or bearing damping."""
    text = (CASE_DIR / "yuan2018.toml").read_text()
    for old, new in (("damping_ratio = 0.05", "damping_ratio = 0.002"),
                     ('structural = "rayleigh"', 'structural = "none"'),
                     ("radial_damping_Ns_per_m = 1000", "radial_damping_Ns_per_m = 0"),
                     ("axial_damping_Ns_per_m = 1000", "axial_damping_Ns_per_m = 0")):
        assert old in text
        text = text.replace(old, new)
    path = tmp_path_factory.mktemp("case") / "undamped.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def parametric_speed_rpm(undamped_case):
    """Pinion speed [r/min] with f_m = 2 x the dominant mesh mode at 2500 N m (short-term set): the principal
    parametric resonance. Computed from the model, so it follows the compliance and the case."""
    from helixdyn import load_case, solve_modes
    from helixdyn.pipeline import operating_point
    case = load_case(undamped_case)
    point = operating_point(case, 2500.0, errors="short")
    modes = solve_modes(point.model, 20)
    f_mesh_mode = float(modes.frequencies[np.argmax(modes.mesh_energy)])
    return 60.0 * 2.0 * f_mesh_mode / case.pair.pinion.teeth


def test_unstable_operating_point_is_an_error_naming_the_cause(tmp_path, undamped_case, parametric_speed_rpm):
    """f_m = 2 x the dominant mesh mode (about 2.8 kHz, 16.9e3 r/min): the principal parametric resonance."""
    out = tmp_path / "out"
    res = helixdyn("dynamics", str(undamped_case), "--errors", "short", "--speed-rpm", f"{parametric_speed_rpm:.0f}",
                   "--torque", "2500",
                   "--no-figures", "--out", str(out))
    assert res.returncode == 2
    line = res.stderr.strip()
    assert len(line.splitlines()) == 1 and "parametrically unstable" in line and "Floquet multiplier" in line
    mu = float(line.split("|mu| = ")[1].split()[0])
    assert mu > 1.01
    assert not out.exists() or not any(out.iterdir())


def test_non_periodic_newmark_run_is_an_error_naming_the_cause(tmp_path, undamped_case, parametric_speed_rpm):
    """Newmark at the same unstable point: the response grows and never becomes periodic."""
    out = tmp_path / "out"
    res = helixdyn("dynamics", str(undamped_case), "--errors", "short", "--speed-rpm", f"{parametric_speed_rpm:.0f}",
                   "--torque", "2500",
                   "--solver", "newmark",
                   "--steps-per-mesh", "8", "--no-figures", "--out", str(out))
    assert res.returncode == 2
    line = res.stderr.strip()
    assert len(line.splitlines()) == 1 and "did not reach a periodic state" in line and "500 periods" in line
    assert not out.exists() or not any(out.iterdir())


def test_figures_are_written_atomically(tmp_path, monkeypatch):
    """A failure while saving a figure leaves nothing that looks complete."""
    from helixdyn import cli, output
    calls = {"n": 0}
    original = output.OutputFolder.savefig

    def failing(self, fig, name, dpi=130):
        calls["n"] += 1
        if calls["n"] == 2:
            raise OSError("disk full (simulated)")
        return original(self, fig, name, dpi)

    monkeypatch.setattr(output.OutputFolder, "savefig", failing)
    out = tmp_path / "res"
    assert cli.main(["dynamics", "--errors", "short", "--torque", "1000", "--out", str(out)]) == 1  # one line
    assert not out.exists() and calls["n"] == 2  # the folders this run created are removed again
