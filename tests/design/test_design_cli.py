"""``helixdyn design`` through the installed console script: the files, the ready case file, the study's
numbers in the dataset; bad input named on one line with exit code 2 and nothing written."""
import csv
import json
import shutil
import subprocess
import sys
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from helixdyn.case import load_case

SCRIPT = shutil.which("helixdyn", path=str(Path(sys.executable).parent)) or shutil.which("helixdyn")
pytestmark = pytest.mark.skipif(SCRIPT is None, reason="console script not installed")
FAST = ("--positions", "8", "--points", "12", "--candidates", "14", "--starts", "1")
DESIGN = """
[design]
torques_Nm = [500, 1500, 2500]
weights = [1, 2, 1]
max_face_load_factor = 1.3
second_objective = "harmonic_1"

[design.both.tip_relief]
amount_um = [0, 40]
length_mm = 8

[design.pinion.crowning]
amount_um = [0, 15]
"""


def case_file(tmp_path, design=DESIGN, name="designed.toml"):
    """yuan2018 with its own [design] tables replaced by `design`."""
    text = resources.files("helixdyn.cases").joinpath("yuan2018.toml").read_text(encoding="utf-8")
    head, _, tail = text.partition("\n[design]")
    path = tmp_path / name
    path.write_text(head + tail[tail.index("\n# ---- Gear"):] + design, encoding="utf-8")
    return path


def run(*args):
    return subprocess.run([SCRIPT, "design", *args], capture_output=True, text=True, timeout=600)


def test_design_writes_the_run_and_a_ready_case_file(tmp_path):
    path = case_file(tmp_path)
    p = run(str(path), *FAST, "--out", str(tmp_path / "out"))
    assert p.returncode == 0, p.stderr
    [out] = (tmp_path / "out").glob("*/design")  # DIR/<case>/<run name>
    names = {f.name for f in out.iterdir()}
    assert {"design.nc", "candidates.csv", "summary.csv", "best.toml", "harris-map.png", "tradeoff.png",
            "sensitivity.png", "contact-pattern.png", "run.json"} <= names
    info = json.loads((out / "run.json").read_text())
    assert info["command"] == "design" and info["variables"] == ["both.tip_relief.amount", "pinion.crowning.amount"]
    assert info["weights"] == [0.25, 0.5, 0.25]
    with xr.open_dataset(out / "design.nc", engine="h5netcdf") as ds:
        best = int(ds.attrs["best"])
        x = ds.x.values[best]
        assert ds.x.attrs["units"] == "m" and ds.map_ppte.attrs["units"] == "m"
        assert ds.ppte.dims == ("candidate", "draw", "torque") and ds.sizes["candidate"] == 14
        assert ds.limit_face_load_factor.values[best] <= 1.3
        objective = float(ds.objective.values[best])
    rows = list(csv.DictReader((out / "candidates.csv").open()))
    assert len(rows) == 14 and "both.tip_relief.amount [um]" in rows[0]
    ready = load_case(out / "best.toml")  # the best design as a case file: same pair, the best modifications
    assert "design" not in ready.raw and ready.pair == load_case("yuan2018").pair
    for gear in ("pinion", "wheel"):
        assert ready.modifications[gear].tip_relief.amplitude == pytest.approx(x[0], abs=1e-10)
    assert ready.modifications["pinion"].crowning.amplitude == pytest.approx(x[1], abs=1e-10)
    assert ready.modifications["wheel"].crowning is None
    from helixdyn.pipeline import run_ltca
    ds = run_ltca(ready, torques=[500, 1500, 2500], errors="none", positions_per_mesh=8, points_per_line=12)
    ppte = np.ptp(ds.lste.values, axis=1) @ np.array([0.25, 0.5, 0.25])
    assert ppte == pytest.approx(objective, rel=1e-4)  # the case file reproduces the design's objective
    assert "best design: both.tip_relief.amount [um] =" in p.stdout and "design load [N m]" in p.stdout


BAD = [
    ("[design.both.tip_releif]\namount_um = [0, 30]\nlength_mm = 8\n", "design.both.tip_releif: unknown key; did "
                                                                        "you mean 'tip_relief'?"),
    ("[design.pinion.tip_relief]\namount_um = [30, 10]\nlength_mm = 8\n", "design.pinion.tip_relief.amount_um: "
                                                                          "empty range [30, 10] um"),
    ("[design]\nweights = [1, -1, 1]\ntorques_Nm = [1, 2, 3]\n[design.both.crowning]\namount_um = [0, 10]\n",
     "design.weights[1]: must be a finite number > 0 and <= 1e+12, got -1"),
    ("[design]\nweights = [1, 1]\ntorques_Nm = [1, 2, 3]\n[design.both.crowning]\namount_um = [0, 10]\n",
     "design.weights: needs one weight per torque (3), got 2"),
    ("[design]\nobjectiv = 'ppte'\n", "design.objectiv: unknown key; did you mean 'objective'?"),
    ("[design.both.crowning]\namount_um = 5\n", "design: every parameter is fixed"),
    ("[design.wheel.tip_relief]\namount_um = [0, 10]\n", "design.wheel.tip_relief.length_mm: is required"),
    ("[design]\nmax_face_load_factor = 1.0001\ncandidates = 8\nstarts = 0\n[design.both.crowning]\n"
     "amount_um = [0, 10]\n", "design.max_face_load_factor: no candidate meets it"),
]


@pytest.mark.parametrize("design, message", BAD)
def test_bad_design_input_is_one_line_exit_2_and_nothing_written(tmp_path, design, message):
    path = case_file(tmp_path, design)
    out = tmp_path / "out"
    p = run(str(path), "--positions", "8", "--points", "8", "--out", str(out), "--no-figures")
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    assert message in lines[0], lines[0]
    assert not out.exists(), "nothing may be written"


def test_a_case_without_a_design_table_says_so(tmp_path):
    p = run("textbook_spur_rotor", "--out", str(tmp_path))
    assert p.returncode == 2 and "design: the case has no [design] table" in p.stderr
    assert not any(tmp_path.iterdir())


def test_robust_design_compares_with_the_nominal_optimum(tmp_path):
    robust = DESIGN + ('\n[design.robust]\ngrade = 7\ndraws = 2\nquantile = 0.5\n'
                       'vary = ["profile_slope", "profile_form"]\n')
    path = case_file(tmp_path, robust)
    p = run(str(path), "--positions", "8", "--points", "8", "--candidates", "12", "--starts", "0", "--out",
            str(tmp_path / "out"))
    assert p.returncode == 0, p.stderr
    [out] = (tmp_path / "out").glob("*/design-robust")
    assert (out / "robust.png").exists() and (out / "best.toml").exists()
    with xr.open_dataset(out / "design.nc", engine="h5netcdf") as ds:
        assert ds.sizes["draw"] == 3 and ds.sizes["validation_draw"] == 10  # 5 x the search's draws, fresh
        assert ds.attrs["validation_seed"] == 2 and ds.attrs["robust_draws"] == 2
        gain = ds.attrs["validation_nominal"] - ds.attrs["validation_robust"]
        assert gain == pytest.approx(ds.attrs["robust_gain"], rel=1e-12)
    assert "fresh draws (seed 2, not used by either search) the robust design gains" in p.stdout


def test_an_unknown_base_error_set_names_the_design_key(case):
    from helixdyn.case import parse_case
    from helixdyn.design.case_table import design_problem
    from helixdyn.errors import InputError
    raw = dict(case.raw, design=dict(case.raw["design"], errors="shrot"))
    with pytest.raises(InputError, match=r"^design\.errors: error set must be one of .*did you mean 'short'"):
        design_problem(parse_case(raw))
