"""The command line of measured gears: ``helixdyn inspect``, ``helixdyn init --measurement``, a case naming its
measurements (``ltca``, run.json), ``helixdyn tolerance --measured``, and bad files: one line naming file, line
and column, exit code 2, nothing computed or written."""
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from helixdyn.cli import main
from helixdyn.measurement import example_measurement

SCRIPT = shutil.which("helixdyn", path=str(Path(sys.executable).parent)) or shutil.which("helixdyn")
CASES = Path(__file__).resolve().parents[2] / "src" / "helixdyn" / "cases"


def run(*args):
    return subprocess.run([SCRIPT, *args], capture_output=True, text=True, timeout=600)


def test_inspect_prints_the_iso_table_and_writes_with_out(tmp_path, capsys):
    assert main(["inspect", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "L_alpha = roll length 19.012 … 59.689 mm" in text and "L_beta = face 3.000 … 57.000 mm" in text
    assert re.search(r"drive\s+F_p\s+49\.80\s+7\s+all 20", text)
    assert "grade of the gear (its worst quantity): 8, set by f_p (drive)" in text
    out = tmp_path / "inspect-yuan2018-pinion"
    assert {"inspection.csv", "summary.csv", "inspection_drive.png", "inspection_coast.png", "run.json"} <= {
        p.name for p in out.iterdir()}
    info = json.loads((out / "run.json").read_text())
    assert info["command"] == "inspect" and info["evaluation_ranges_mm"]["helix"] == pytest.approx([3.0, 57.0])


def test_inspect_with_a_case_takes_the_active_profile_from_the_mating_gear(tmp_path, capsys):
    """The header without the start of the active profile: an error naming what to give; with --case the
    mating gear gives it."""
    text = example_measurement("pinion").read_text()
    header = tmp_path / "p.toml"
    header.write_text(re.sub(r"active_profile_(start|end)_diameter_mm = .*\n", "", text).replace(
        '"yuan2018-pinion-', f'"{example_measurement("pinion").parent}/yuan2018-pinion-'))
    assert main(["inspect", str(header)]) == 2
    assert "active_profile_start_diameter_mm" in capsys.readouterr().err
    assert main(["inspect", str(header), "--case", "yuan2018"]) == 0
    assert "L_alpha = roll length 19.012 … 59.689 mm" in capsys.readouterr().out
    assert main(["inspect", str(header), "--case", "yuan2018", "--gear", "wheel"]) == 2
    assert "left-hand" in capsys.readouterr().err


def test_init_measurement_writes_an_example_that_reads_and_refuses_to_overwrite(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["init", "--measurement"]) == 0
    names = sorted(f.name for f in tmp_path.iterdir())
    assert names == ["my_measurement-helix.csv", "my_measurement-pitch.csv", "my_measurement-profile.csv",
                     "my_measurement-runout.csv", "my_measurement.toml"]
    assert "# A gear measurement in helixdyn's format" in (tmp_path / "my_measurement.toml").read_text()
    assert main(["inspect", "my_measurement.toml"]) == 0
    assert "grade of the gear (its worst quantity): 8" in capsys.readouterr().out
    assert main(["init", "--measurement"]) == 2
    err = capsys.readouterr().err
    assert "add --force" in err and err.count("\n") == 1
    assert main(["init", "--measurement", "--force"]) == 0


def _case_with(tmp_path, profile_text):
    """A copy of yuan2018_measured whose pinion measurement has the given profile file."""
    folder = tmp_path / "measurements"
    shutil.copytree(CASES / "measurements", folder)
    (folder / "yuan2018-pinion-profile.csv").write_text(profile_text)
    case = tmp_path / "measured.toml"
    case.write_text((CASES / "yuan2018_measured.toml").read_text())
    return case, folder / "yuan2018-pinion-profile.csv"


@pytest.mark.parametrize("line, column, edit, pattern", [
    (6, 3, lambda r: r.replace(",15.2,", ",95.2,"), r"roll_length_mm: 95.2 mm is outside the flank"),
    (6, 4, lambda r: r.rsplit(",", 1)[0] + ",abc", r"deviation_um: must be a finite number, got 'abc'"),
    (6, 4, lambda r: r.rsplit(",", 1)[0] + ",NaN", r"got 'NaN'"),
    (6, 2, lambda r: r.replace("drive", "drvie"), r"did you mean 'drive'"),
    (6, 1, lambda r: "20" + r[1:], r"tooth: must be 0 … 19"),
    (6, 3, lambda r: r.replace(",15.2,", ",14.4,"), r"must increase or decrease strictly"),
])
def test_a_bad_measurement_stops_every_command_before_it_computes(tmp_path, capsys, line, column, edit, pattern):
    rows = (CASES / "measurements" / "yuan2018-pinion-profile.csv").read_text().splitlines()
    assert rows[line - 1].startswith("0,drive,15.2,")
    rows[line - 1] = edit(rows[line - 1])
    case, bad = _case_with(tmp_path, "\n".join(rows) + "\n")
    out = tmp_path / "results"
    expected = rf"{re.escape(str(bad))}:{line}:{column}: .*{pattern}"
    for command in (["ltca", str(case)], ["dynamics", str(case)], ["sweep", str(case)],
                    ["tolerance", str(case), "--measured", "measured"], ["study", str(case)],
                    ["inspect", str(bad.parent / "yuan2018-pinion.toml")]):
        assert main([*command, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and re.search(expected, err), err
        assert not out.exists()  # nothing computed, nothing written


@pytest.mark.skipif(SCRIPT is None, reason="console script not installed")
def test_the_installed_command_exits_2_with_one_line(tmp_path):
    rows = (CASES / "measurements" / "yuan2018-pinion-profile.csv").read_text().splitlines()
    rows[5] = rows[5].replace("drive", "drvie")
    case, bad = _case_with(tmp_path, "\n".join(rows) + "\n")
    p = run("ltca", str(case), "--out", str(tmp_path / "results"))
    assert p.returncode == 2 and p.stdout == ""
    assert p.stderr == (f"helixdyn ltca: error: {bad}:6:2: flank: must be one of left, right, drive, coast, got "
                        "'drvie'; did you mean 'drive'?\n")
    assert not (tmp_path / "results").exists()


def test_ltca_of_a_measured_case_records_how_the_flanks_were_made(tmp_path):
    assert main(["ltca", "yuan2018_measured", "--torque", "500", "--positions", "8", "--points", "12",
                 "--no-figures", "--out", str(tmp_path)]) == 0
    info = json.loads((tmp_path / "yuan2018_measured" / "ltca-measured-analytic" / "run.json").read_text())
    notes = info["measured_gears"]["measured"]
    assert "profile measured on 4 of 20 teeth" in notes["pinion"] and "mean measured flank" in notes["pinion"]
    assert "topography measured on 2 of 20 teeth" in notes["wheel"]
    assert info["mesh_periods"] == 20


def test_tolerance_studies_a_measured_gear_against_drawn_mates(tmp_path, capsys):
    args = ["tolerance", "yuan2018_measured", "--measured", "measured", "--samples", "4", "--torque", "500",
            "--positions", "8", "--points", "12", "--workers", "1", "--no-figures", "--out", str(tmp_path)]
    assert main(args) == 2
    assert "--keep: both gears of error set 'measured' are measured" in capsys.readouterr().err
    assert main([*args, "--keep", "pinion"]) == 0
    text = capsys.readouterr().out
    assert "the pinion is the measured one in every sample" in text
    import xarray as xr
    nc = tmp_path / "yuan2018_measured" / "tolerance-measured-grade6" / "tolerance.nc"
    with xr.open_dataset(nc, engine="h5netcdf") as ds:
        assert ds.attrs["mesh_periods"] == 20 and ds.attrs["pinion_grade"] == -1 and ds.attrs["wheel_grade"] == 6
        assert float(abs(ds.pinion_pitch_offset).max()) == 0.0 and float(abs(ds.wheel_pitch_offset).max()) > 0
        spread = float(ds.lste_peak_to_peak.sel(torque=500).std())
        assert spread > 0.1e-6  # the drawn wheels differ
    assert main(["tolerance", "--measured", "short", "--samples", "4", "--out", str(tmp_path)]) == 2
    assert "has no measured gear" in capsys.readouterr().err
