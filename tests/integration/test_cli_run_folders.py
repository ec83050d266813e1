"""``dynamics``, ``sweep`` and ``study`` follow the output conventions of ``ltca`` (issue #11 points 2 and 3), through
the real console script: a bad ``--out`` is one line and exit 2 before anything is computed, and each run writes
into its own run folder, so runs into one ``--out`` do not delete each other's files."""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

HELIXDYN = str(Path(sys.executable).with_name("helixdyn"))
LTCA_FAST = ("--positions", "4", "--points", "8", "--torque", "500", "--no-figures")


def run(*args):
    return subprocess.run([HELIXDYN, *args], capture_output=True, text=True, timeout=600)


def bad_out(tmp_path, kind) -> Path:
    afile = tmp_path / "afile"
    afile.write_text("x")
    return {"regular file": afile, "file as parent": afile / "sub", "no such mount": Path("/proc/helixdyn-x/out")}[kind]


REASON = {"regular file": "is a file", "file as parent": "a parent is a file", "no such mount": "no such folder"}


def _refused(command, out, code, stdout, stderr, tmp_path):
    """The run's refusal of a bad `out`: exit 2, one line naming --out and why, nothing printed or written."""
    assert code == 2, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    assert lines[0].startswith(f"helixdyn {command}: error: --out: ") and str(out) in lines[0]
    assert any(reason in lines[0] for reason in REASON.values())
    assert stdout == ""  # no summary, no header: nothing was started
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]  # nothing written anywhere
    assert (tmp_path / "afile").read_text() == "x"
    return lines[0]


# the default (full) runs: minutes of work each, so a run that computed first could not return within the bound
@pytest.mark.parametrize("command", ["dynamics", "sweep", "study"])
def test_bad_out_is_one_line_exit_2_before_computing(tmp_path, command):
    """Through the real console script (a process start each)."""
    out = bad_out(tmp_path, "file as parent")
    t0 = time.perf_counter()
    res = run(command, "--out", str(out))
    elapsed = time.perf_counter() - t0
    line = _refused(command, out, res.returncode, res.stdout, res.stderr, tmp_path)
    assert REASON["file as parent"] in line
    assert elapsed < 30.0, f"{command} took {elapsed:.1f} s to refuse --out"


@pytest.mark.parametrize("command", ["dynamics", "sweep", "study"])
@pytest.mark.parametrize("kind", list(REASON))
def test_every_bad_out_is_named(tmp_path, capsys, command, kind):
    """Each kind of bad --out, in-process (the console script's `main`)."""
    from helixdyn.cli import main
    out = bad_out(tmp_path, kind)
    code = main([command, "--out", str(out)])
    res = capsys.readouterr()
    assert REASON[kind] in _refused(command, out, code, res.out, res.err, tmp_path)


@pytest.mark.slow  # four commands incl. a study (about 45 s); the four-folder test of this file runs by default
def test_ltca_dynamics_sweep_study_into_one_out_keep_each_others_files(tmp_path):
    out = str(tmp_path)
    res = run("ltca", *LTCA_FAST, "--out", out)
    assert res.returncode == 0, res.stderr
    ltca_nc = tmp_path / "yuan2018" / "ltca-short-analytic" / "ltca.nc"
    res = run("dynamics", "--ltca", str(ltca_nc), "--torque", "500", "--no-figures", "--out", out)
    assert res.returncode == 0, res.stderr
    res = run("sweep", "--speed-rpm", "5900:6300:200", "--torque", "2500", "--workers", "1", "--no-figures",
              "--out", out)
    assert res.returncode == 0, res.stderr
    res = run("study", "--errors", "short", "--torque", "300", "2500", "--positions", "8", "--dynamics-torque",
              "2500", "--sweep-speed-rpm", "1000:10000:1000", "--out", out)
    assert res.returncode == 0, res.stderr
    folders = {"ltca-short-analytic": ("ltca", {"ltca.nc", "summary.csv"}),
               "dynamics-short-hb-given-ltca": ("dynamics", {"dynamics.nc", "summary.csv"}),
               "sweep-short-linear": ("sweep", {"sweep.nc"}),
               "study": ("study", {"report.html"})}
    case = tmp_path / "yuan2018"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["yuan2018"]
    assert sorted(p.name for p in case.iterdir()) == sorted(folders)
    for name, (command, files) in folders.items():
        info = json.loads((case / name / "run.json").read_text())
        assert info["command"] == command and info["command_line"][:2] == ["helixdyn", command]
        assert files <= set(info["files"]), (name, info["files"])
        present = {p.name for p in (case / name).iterdir()}
        assert set(info["files"]) | {"run.json"} == present, (name, present)  # every file it listed survived
    # the model choices are recorded: what the dataset says, also for the resolved defaults
    dyn = json.loads((case / "dynamics-short-hb-given-ltca" / "run.json").read_text())
    assert dyn["ltca_file"] == str(ltca_nc) and dyn["solver"] == "harmonic_balance" and dyn["speed_rpm"] == 5000.0
    assert dyn["torques_Nm"] == [500.0] and dyn["model"]["ltca_positions_per_mesh"] == 4
    sweep = json.loads((tmp_path / "yuan2018" / "sweep-short-linear" / "run.json").read_text())
    assert sweep["speed_rpm"] == {"start": 5900.0, "stop": 6300.0, "count": 3} and sweep["torques_Nm"] == [2500.0]
    assert sweep["mesh"] == "linear" and sweep["model"]["mesh_model"] == "linear"
    study = json.loads((tmp_path / "yuan2018" / "study" / "run.json").read_text())
    assert study["options"]["error_sets"] == ["short"] and study["options"]["positions_per_mesh"] == 8
    assert study["options"]["sweep_speeds"] == [1000.0, 10000.0, 1000.0] and study["failed_parts"] == []


def test_torque_messages_are_those_of_ltca(tmp_path, capsys):
    """The torque options of the three commands give ltca's messages (in-process: no start-up per case)."""
    from helixdyn.cli import main

    def message(argv, flag):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1, err
        return err.split(f"{flag}: ", 1)[1]

    out = tmp_path / "out"
    for value in ("abc", "inf", "-3"):
        expected = message(["ltca", "--torque", value], "--torque")
        for command, flag in (("dynamics", "--torque"), ("sweep", "--torque"), ("study", "--torque"),
                              ("study", "--dynamics-torque"), ("study", "--sweep-torque")):
            assert message([command, flag, value, "--out", str(out)], flag) == expected, (command, flag, value)
    assert "'abc'" in message(["sweep", "--torque", "abc"], "--torque")
    assert "finite" in message(["dynamics", "--torque", "300", "inf"], "--torque")
    assert not out.exists()


def test_two_cases_and_two_variants_into_one_out_keep_four_complete_run_folders(tmp_path):
    """`--out DIR` is DIR/<case>/<run name>: two cases, each with its default and a ``--cycle mesh`` run, keep four
    folders, each complete (run.json lists what is there, the case and its file recorded); a case file of the same
    name from another file is refused (exit 2, one line naming --out) unless --force. The refusal runs through the
    console script, the other runs in-process (the same `main`)."""
    from helixdyn.cli import main
    out = str(tmp_path / "res")
    fast = ("--positions", "4", "--points", "8", "--torque", "300", "--no-figures")
    for case in ("yuan2018", "example"):
        for variant in ((), ("--cycle", "mesh")):
            extra = ("--no-system-deflection",) if case == "example" else ()
            assert main(["ltca", case, *fast, *extra, *variant, "--out", out]) == 0
    folders = sorted(str(p.relative_to(tmp_path / "res")) for p in (tmp_path / "res").glob("*/*"))
    assert folders == ["example/ltca-grade6-analytic", "example/ltca-grade6-analytic-cycle-mesh",
                       "yuan2018/ltca-short-analytic", "yuan2018/ltca-short-analytic-cycle-mesh"]
    for folder in folders:
        info = json.loads((tmp_path / "res" / folder / "run.json").read_text())
        assert info["case"] == folder.split("/")[0] and info["case_file"] == f"builtin:{info['case']}"
        assert {p.name for p in (tmp_path / "res" / folder).iterdir()} == set(info["files"]) | {"run.json"}
        assert "ltca.nc" in info["files"]
    from importlib import resources
    copy = tmp_path / "copy.toml"  # another file, the same [case] name: its results would replace the built-in's
    copy.write_text(resources.files("helixdyn.cases").joinpath("yuan2018.toml").read_text(encoding="utf-8"))
    before = (tmp_path / "res" / "yuan2018" / "ltca-short-analytic" / "run.json").read_text()
    res = run("ltca", str(copy), *fast, "--out", out)
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1 and "--out" in lines[0] and "--force" in lines[0], res.stderr
    assert (tmp_path / "res" / "yuan2018" / "ltca-short-analytic" / "run.json").read_text() == before
    assert main(["ltca", str(copy), *fast, "--force", "--out", out]) == 0
    info = json.loads((tmp_path / "res" / "yuan2018" / "ltca-short-analytic" / "run.json").read_text())
    assert info["case_file"] == str(copy.resolve())
