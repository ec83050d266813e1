"""What a first-time user sees on the command line (issue #11): the real console script in a subprocess."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from importlib import resources
from pathlib import Path

import pytest

HELIXDYN = str(Path(sys.executable).with_name("helixdyn"))
TEXTBOOK = str(resources.files("helixdyn.cases").joinpath("textbook_spur_rotor.toml"))
FAST = ("--positions", "4", "--points", "8", "--torque", "500")


def run(*args, **kwargs):
    return subprocess.run([HELIXDYN, *args], capture_output=True, text=True, timeout=300, **kwargs)


def in_process(*args):
    """`run` without the process start: the console script's `main` in this process, its output captured (for
    more cases of a refusal that `run` already shows through the real script)."""
    import contextlib
    import io

    from helixdyn.cli import main
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(args))
        except SystemExit as stop:  # argparse's refusal
            code = stop.code
    return subprocess.CompletedProcess(args, code, out.getvalue(), err.getvalue())


def one_line_error(res, *words):
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr and "usage:" not in res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


# ---- point 2: a bad --out fails before any computation, one line, exit 2, every command -------------------

def _bad_out(tmp_path, kind):
    afile = tmp_path / "afile"
    afile.write_text("x")
    return {"regular file": afile / "..", "file as parent": afile / "sub", "existing file": afile,
            "no such mount": Path("/proc/helixdyn-test/out"), "permission": Path("/sys/helixdyn-test")}[kind]


@pytest.mark.parametrize("kind", ["existing file", "file as parent", "no such mount", "permission"])
def test_bad_out_ltca_before_computing(tmp_path, kind):
    """The first kind through the console script, the others in-process."""
    out = _bad_out(tmp_path, kind)
    res = (run if kind == "existing file" else in_process)("ltca", *FAST, "--out", str(out))
    one_line_error(res, "--out")
    assert res.stdout == ""  # nothing computed: the summary table comes after the LTCA


@pytest.mark.parametrize("command", [("static", TEXTBOOK), ("modes", TEXTBOOK, "--modes", "4")])
def test_bad_out_system_commands(tmp_path, command):
    res = run(*command, "--out", str(_bad_out(tmp_path, "file as parent")))
    one_line_error(res, "--out", "a parent is a file")
    assert res.stdout == ""
    res = in_process(*command, "--out", str(_bad_out(tmp_path, "permission")))
    one_line_error(res, "--out", "not permitted")


# ---- point 3: run folders say what they hold; no stale files; model choices; no clobbering; one writer ----

def test_run_folders_name_command_errors_compliance(tmp_path):
    for errors in ("none", "short"):
        assert run("ltca", *FAST, "--errors", errors, "--no-figures", "--out", str(tmp_path)).returncode == 0
    assert sorted(p.name for p in (tmp_path / "yuan2018").iterdir()) == ["ltca-none-analytic", "ltca-short-analytic"]
    info = json.loads((tmp_path / "yuan2018" / "ltca-short-analytic" / "run.json").read_text())
    from helixdyn.contact.model import LtcaModel
    assert set(LtcaModel().attrs()) <= set(info["model"])  # every model choice
    assert info["model"]["positions_per_mesh"] == 4 and info["model"]["points_per_line"] == 8
    assert info["errors"] == "short" and info["torques_Nm"] == [500.0] and info["command"] == "ltca"
    assert info["command_line"][:2] == ["helixdyn", "ltca"]


def test_no_stale_figures_after_no_figures_run(tmp_path):
    assert run("ltca", *FAST, "--out", str(tmp_path)).returncode == 0
    folder = tmp_path / "yuan2018" / "ltca-short-analytic"
    assert (folder / "tvms.png").is_file()
    (folder / "my_notes.txt").write_text("mine")  # a file helixdyn did not write is kept
    assert run("ltca", *FAST, "--no-figures", "--out", str(tmp_path)).returncode == 0
    names = sorted(p.name for p in folder.iterdir())
    assert names == ["ltca.nc", "my_notes.txt", "run.json", "summary.csv"]
    assert sorted(json.loads((folder / "run.json").read_text())["files"]) == ["ltca.nc", "summary.csv"]


def test_static_then_modes_keep_their_own_run_json(tmp_path):
    assert run("static", TEXTBOOK, "--torque", "150", "--out", str(tmp_path)).returncode == 0
    assert run("modes", TEXTBOOK, "--modes", "4", "--no-figures", "--out", str(tmp_path)).returncode == 0
    static = json.loads((tmp_path / "textbook_spur_rotor" / "static" / "run.json").read_text())
    modes = json.loads((tmp_path / "textbook_spur_rotor" / "modes" / "run.json").read_text())
    assert static["files"] == ["static.nc"] and static["torque_Nm"] == 150.0
    assert modes["files"] == ["modes.nc"] and modes["modes"] == 4
    assert modes["mesh_stiffness_source"] == "given" and modes["mesh_stiffness_N_per_m"] == 4e8


def test_two_concurrent_runs_into_one_folder_do_not_both_succeed(tmp_path):
    """The first run is paused (SIGSTOP) while it holds the folder, so the second always meets it running,
    however fast the first would be; resumed, the first completes its result."""
    slow = subprocess.Popen([HELIXDYN, "ltca", "--positions", "128", "--torque", "500", "1500", "--no-figures",
                             "--out", str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lock = tmp_path / "yuan2018" / "ltca-short-analytic" / ".helixdyn.lock"
    deadline = time.time() + 120

    def taken():  # the lock file holds the run's record (it is created empty, then written)
        return lock.exists() and lock.stat().st_size > 0

    while not taken() and slow.poll() is None and time.time() < deadline:
        time.sleep(0.005)
    assert taken(), "the first run did not take the folder"
    os.kill(slow.pid, signal.SIGSTOP)
    try:
        second = run("ltca", *FAST, "--no-figures", "--out", str(tmp_path))
    finally:
        os.kill(slow.pid, signal.SIGCONT)
    first_out, first_err = slow.communicate(timeout=300)
    assert slow.returncode == 0, first_err
    one_line_error(second, "--out", "being written by another helixdyn run", f"pid {slow.pid}")
    info = json.loads((tmp_path / "yuan2018" / "ltca-short-analytic" / "run.json").read_text())
    assert info["model"]["positions_per_mesh"] == 128  # the first run's result, complete
    assert not lock.exists()


def test_stale_lock_of_a_dead_run_is_taken_over(tmp_path):
    folder = tmp_path / "yuan2018" / "ltca-short-analytic"
    folder.mkdir(parents=True)
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (folder / ".helixdyn.lock").write_text(json.dumps({"pid": dead.pid, "host": os.uname().nodename}))
    assert run("ltca", *FAST, "--no-figures", "--out", str(tmp_path)).returncode == 0


# ---- point 9: torque messages ------------------------------------------------------------------------------

def test_torque_messages(tmp_path):
    """The first through the console script, the others in-process."""
    line = one_line_error(run("ltca", "--torque", "inf"), "--torque", "finite", "inf")
    assert "got []" not in line
    one_line_error(in_process("static", TEXTBOOK, "--torque", "inf"), "--torque", "finite")
    one_line_error(in_process("modes", TEXTBOOK, "--torque", "-3"), "--torque", "> 0")
    line = one_line_error(in_process("ltca", "--torque", "abc"), "--torque", "'abc'")
    cli_nan = one_line_error(in_process("ltca", "--torque", "nan"), "--torque")
    case = tmp_path / "nan.toml"
    text = (resources.files("helixdyn.cases") / "yuan2018.toml").read_text()
    case.write_text(text.replace("torques_Nm = [100, 300, 500, 1000, 1500, 2000, 2500]\nerrors",
                                 "torques_Nm = [nan]\nerrors", 1))
    file_nan = one_line_error(in_process("ltca", str(case), "--errors", "none"), "ltca.torques_Nm")
    assert cli_nan.split("--torque: ")[1] == file_nan.split("ltca.torques_Nm: ")[1]  # the same wording
    one_line_error(in_process("ltca", "--positions", "abc"), "--positions", "invalid int")


# ---- point 11: small things --------------------------------------------------------------------------------

def test_small_things(tmp_path):
    res = run("--version")
    import helixdyn
    assert res.returncode == 0 and res.stdout.strip() == f"helixdyn {helixdyn.__version__}"
    res = run("ltca", "--errors", "none", "--cycle", "mesh", "--positions", "4", "--points", "8", "--torque",
              "100.0", "1000", "1e9", "--no-figures", "--out", str(tmp_path))
    assert res.returncode == 0 and "(1 mesh period)" in res.stdout and "1 mesh periods" not in res.stdout
    rows = [ln.split()[0] for ln in res.stdout.splitlines() if ln.strip() and ln.strip()[0].isdigit()]
    assert rows == ["100", "1000", "1e+09"]  # one style for every torque
    assert "nominal contact stress" in res.stderr  # point 4 rides along
    one_line_error(in_process("ltca", "--positions", "2"), "--positions", "4 .. 4096", "2")
    from helixdyn import load_case, run_ltca
    from helixdyn.errors import InputError
    with pytest.raises(InputError, match="positions_per_mesh: must be an integer 4 .. 4096, got 2"):
        run_ltca(load_case("yuan2018"), torques=[500], positions_per_mesh=2)
    assert {"run_ltca", "load_case"} <= set(dir(helixdyn))
    res = run("static", TEXTBOOK, "--torque", "150", "--out", str(tmp_path))
    assert res.returncode == 0 and "-0.0 " not in res.stdout + " " and "bearing reactions" in res.stdout


def test_modes_table_stays_aligned():
    from helixdyn import load_case
    from helixdyn.system import solve_modes
    from helixdyn.system.case_section import build_system, system_table
    case = load_case("yuan2018")
    model = build_system(system_table(case), case.pair, 8.96e8)
    table = solve_modes(model, 20).table().splitlines()
    head = table[0]
    rows = [ln for ln in table[1:] if ln[:4].strip().isdigit()]
    assert any("coupled lateral-torsional" in r for r in rows)
    end = head.index("lat") + 3  # right-aligned: every value ends under the header's last letter
    assert all(r[end - 4:end].replace(".", "").isdigit() and r[end] == " " for r in rows)


def test_fe_tables_build_a_table_shared_by_two_identical_gears_once(monkeypatch, tmp_path, capsys):
    pytest.importorskip("skfem")
    from helixdyn import load_case
    from helixdyn.commands import fe
    built = []

    def fake_build(pair, gear, resolution, cache_dir, progress):
        built.append(gear.teeth)
        progress(0.5, 1.0, "solve")

    monkeypatch.setattr(fe, "_build", fake_build)
    pair = load_case("yuan2018").pair  # pinion and wheel identical: one table file
    states = [s for *_, s in fe.fe_tables(pair, "coarse", cache_dir=tmp_path, force=True)]
    assert built == [20] and states == ["built", "same table as the pinion's"]
    err = capsys.readouterr().err.splitlines()  # stderr is not a terminal here: a start and an end line
    assert err[0].endswith("started") and "done in" in err[1] and "nan" not in "".join(err)


def test_init_writes_a_documented_example_that_runs(tmp_path):
    res = run("init", cwd=tmp_path)
    assert res.returncode == 0 and (tmp_path / "my_case.toml").is_file()
    one_line_error(run("init", cwd=tmp_path), "exists", "--force")
    res = run("ltca", "my_case.toml", *FAST, "--errors", "none", "--no-figures", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    # the example has a [system] table: its LTCA is coupled to the system's deflection
    assert (tmp_path / "results" / "example" / "ltca-none-analytic-coupled" / "ltca.nc").is_file()
    from helixdyn import load_case
    case = load_case(tmp_path / "my_case.toml")
    assert case.pair.wheel.hand == "left"  # the wheel takes the opposite hand of the pinion


def test_packaging_metadata():
    import tomllib
    meta = tomllib.loads((Path(__file__).resolve().parents[2] / "pyproject.toml").read_text())["project"]
    assert meta["license"] == "BSD-3-Clause" and meta["license-files"] == ["LICENSE"]
    assert any(d.startswith("tqdm>=") for d in meta["dependencies"])


# ---- point 7: FE path -----------------------------------------------------------------------------------

def test_fe_without_the_extra_says_what_to_install(tmp_path):
    blocker = tmp_path / "skfem"
    blocker.mkdir()
    (blocker / "__init__.py").write_text("raise ModuleNotFoundError(\"No module named 'skfem'\", name='skfem')\n")
    env = {**os.environ, "PYTHONPATH": str(tmp_path), "HELIXDYN_CACHE": str(tmp_path / "cache")}
    one_line_error(run("ltca", "--compliance", "fe", "--no-figures", "--out", str(tmp_path), env=env),
                   "--compliance", 'pip install "scikit-fem>=12.0"')
    one_line_error(run("compliance", "build", env=env), 'pip install "scikit-fem>=12.0"')


def test_fe_build_start_and_end_lines_one_shared_table_and_prompt_ctrl_c(tmp_path):
    pytest.importorskip("skfem")
    env = {**os.environ, "HELIXDYN_CACHE": str(tmp_path / "cache")}
    # default SIGINT disposition in the child even when this test run ignores SIGINT (a background job)
    proc = subprocess.Popen([HELIXDYN, "compliance", "build", "--resolution", "coarse", "--force"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    first = proc.stderr.readline()
    assert "FE tables pinion" in first and "started" in first  # a start line although stderr is a pipe
    time.sleep(1.5)
    t0 = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    stopped = time.perf_counter() - t0
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err
    assert stopped < 5.0, f"Ctrl-C took {stopped:.1f} s"
    assert not list((tmp_path / "cache").glob("fe-*.nc"))  # nothing half-built left as a table
