"""The findings of issue 18 (a hostile user's 1,946 attempts), one test or more each; every one failed on the code
before the fix. The tests that run the real command in a subprocess are marked slow (``pytest -m slow``).
Findings 7 (schema), 9 (Dask) and 10 (contact solver) have their own files: test_fuzz.py,
tests/sweep/test_sweep_worker_loss.py, tests/unit/test_contact_solver_boundary.py; the caches' corruption tests
are test_ltca_cache_verification.py (LTCA) and tests/fe/test_fe_cache_verification.py (FE tables)."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

HELIXDYN = str(Path(sys.executable).with_name("helixdyn"))
FAST = ("--positions", "4", "--points", "6", "--torque", "500", "--cycle", "mesh")


def run(*args, timeout=120, **kwargs):
    env = dict(os.environ, **kwargs.pop("env", {}))
    return subprocess.run([HELIXDYN, *args], capture_output=True, text=True, timeout=timeout, env=env, **kwargs)


def one_line(res, code, *words):
    lines = res.stderr.strip().splitlines()
    assert res.returncode == code, (res.returncode, res.stderr)
    errors = [ln for ln in lines if ": error: " in ln]
    assert len(errors) == 1 and "Traceback" not in res.stderr, res.stderr
    for w in words:
        assert w in errors[0], (w, errors[0])
    return errors[0]


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("HELIXDYN_CACHE", str(folder))
    return folder


# ---- finding 2: locks that block a folder for ever -----------------------------------------------------------

@pytest.mark.parametrize("record", [b"", b"{not json", json.dumps({"pid": 1, "host": "elsewhere.example"}).encode(),
                                    json.dumps({"pid": 1, "host": os.uname().nodename}).encode()],
                         ids=["empty (full disk)", "garbage", "another host", "a live reused pid"])
def test_a_lock_left_behind_never_blocks_the_folder(tmp_path, record):
    from helixdyn.output import claim_folder
    folder = tmp_path / "run"
    folder.mkdir()
    (folder / ".helixdyn.lock").write_bytes(record)
    lock, _ = claim_folder(folder)  # the run that wrote it is gone (no process holds the lock)
    info = json.loads((folder / ".helixdyn.lock").read_text())
    assert info["pid"] == os.getpid() and info["host"] == os.uname().nodename and info["started"]
    lock.release()
    assert not (folder / ".helixdyn.lock").exists()


def test_a_held_lock_names_its_run_and_says_what_to_do(tmp_path):
    from helixdyn.errors import InputError
    from helixdyn.output import claim_folder
    folder = tmp_path / "run"
    code = ("import sys, time; from helixdyn.output import claim_folder; claim_folder(sys.argv[1]); "
            "print('held', flush=True); time.sleep(60)")
    holder = subprocess.Popen([sys.executable, "-c", code, str(folder)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(InputError) as err:
            claim_folder(folder)
        text = str(err.value)
        assert f"pid {holder.pid}" in text and "started" in text and "wait for it to finish" in text
        holder.kill()
        holder.wait()
        lock, _ = claim_folder(folder)  # killed: its lock went with it
        lock.release()
    finally:
        holder.kill()


RACE = """
import os, sys, time
from pathlib import Path
real_open = os.open
def slow_open(path, *a, **k):  # widen every window between looking at the lock and taking it
    fd = real_open(path, *a, **k)
    if str(path).endswith(".helixdyn.lock"):
        time.sleep(0.05)
    return fd
os.open = slow_open
real_unlink = os.unlink
def slow_unlink(path, *a, **k):
    if str(path).endswith(".helixdyn.lock"):
        time.sleep(0.05)
    return real_unlink(path, *a, **k)
os.unlink = slow_unlink
from helixdyn.errors import InputError
from helixdyn.output import claim_folder
folder = Path(sys.argv[1])
start = float(sys.argv[2])
while time.time() < start:
    time.sleep(0.001)
try:
    lock, _ = claim_folder(folder)
except InputError:
    print("refused"); sys.exit(0)
mine = folder / f"inside-{os.getpid()}"
mine.write_text("x")
others = [p.name for p in folder.glob("inside-*") if p != mine]
time.sleep(0.3)
mine.unlink()
lock.release()
print("entered", "overlap" if others else "alone")
"""


@pytest.mark.slow  # subprocess runs of the real command
def test_breaking_a_stale_lock_lets_exactly_one_run_in(tmp_path):
    folder = tmp_path / "run"
    folder.mkdir()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    start = time.time() + 3.0
    for _ in range(3):  # three rounds, each with a stale lock of a dead run and six runs at once
        (folder / ".helixdyn.lock").write_text(json.dumps({"pid": dead.pid, "host": os.uname().nodename}))
        procs = [subprocess.Popen([sys.executable, "-c", RACE, str(folder), str(start)], stdout=subprocess.PIPE,
                                  text=True) for _ in range(6)]
        outs = [p.communicate(timeout=120)[0].strip() for p in procs]
        assert all(o in ("refused", "entered alone") for o in outs), outs
        assert outs.count("entered alone") >= 1
        start = time.time() + 1.0


# ---- finding 3: a full disk, results without run.json --------------------------------------------------------

@pytest.mark.slow  # subprocess runs of the real command
def test_a_result_without_its_run_json_is_not_accepted_as_input(tmp_path, cache):
    res = run("ltca", *FAST, "--no-figures", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    folder = tmp_path / "yuan2018" / "ltca-short-analytic-cycle-mesh"
    (folder / "run.json").unlink()  # as a run that filled the disk at its last step left it
    res = run("dynamics", "--ltca", str(folder / "ltca.nc"), "--torque", "500", "--out", str(tmp_path / "d"))
    one_line(res, 2, "--ltca", "no run.json")


@pytest.mark.slow  # subprocess runs of the real command
def test_a_changed_result_is_not_accepted_as_input(tmp_path, cache):
    res = run("ltca", *FAST, "--no-figures", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    nc = tmp_path / "yuan2018" / "ltca-short-analytic-cycle-mesh" / "ltca.nc"
    data = bytearray(nc.read_bytes())
    data[len(data) // 2] ^= 0x01
    nc.write_bytes(bytes(data))
    res = run("dynamics", "--ltca", str(nc), "--torque", "500", "--out", str(tmp_path / "d"))
    one_line(res, 2, "--ltca", "checksum")


# ---- finding 4: SIGTERM, the figure worker, staging folders --------------------------------------------------

def _start_ltca(tmp_path, *extra):
    proc = subprocess.Popen([HELIXDYN, "ltca", "--positions", "256", "--torque", "300", "1500", "2500",
                             *extra, "--out", str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    lock = tmp_path / "yuan2018" / "ltca-short-analytic" / ".helixdyn.lock"
    deadline = time.time() + 120
    while not lock.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    assert lock.exists(), "the run did not start"
    time.sleep(0.5)
    return proc, lock


@pytest.mark.slow  # subprocess runs of the real command
def test_sigterm_stops_a_run_like_ctrl_c(tmp_path, cache):
    proc, lock = _start_ltca(tmp_path, "--no-figures")
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM and "stopped by SIGTERM" in err and "Traceback" not in err, err
    assert not lock.exists() and not (tmp_path / "yuan2018" / "ltca-short-analytic").exists()  # nothing half-written


@pytest.mark.slow  # subprocess runs of the real command
def test_the_figure_worker_dies_with_its_killed_parent(tmp_path, cache):
    psutil = pytest.importorskip("psutil")
    proc, lock = _start_ltca(tmp_path)
    children = psutil.Process(proc.pid).children(recursive=True)
    assert children, "no figure worker was started"
    proc.kill()  # SIGKILL: no clean-up in the parent
    proc.wait()
    gone, alive = psutil.wait_procs(children, timeout=10)
    assert not alive, f"{len(alive)} worker(s) outlived their parent"
    res = run("ltca", *FAST, "--no-figures", "--out", str(tmp_path))  # the folder is free at once
    assert res.returncode == 0, res.stderr


@pytest.mark.slow  # subprocess runs of the real command
def test_staging_folders_of_a_killed_run_are_cleaned_by_the_next(tmp_path, cache):
    folder = tmp_path / "yuan2018" / "ltca-short-analytic-cycle-mesh"
    (folder / ".staging-abc123").mkdir(parents=True)
    (folder / ".staging-abc123" / "ltca.nc").write_bytes(b"half")
    (folder / ".run.json.xyz.tmp").write_bytes(b"{")
    res = run("ltca", *FAST, "--no-figures", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    assert sorted(p.name for p in folder.iterdir()) == ["ltca.nc", "run.json", "summary.csv"]


# ---- finding 5: case names are plain names -------------------------------------------------------------------

@pytest.mark.parametrize("name", ["/abs/dir", "../../x", "..", "a\x00b", "x" * 300, ".hidden"])
def test_a_case_name_that_is_not_a_plain_name_is_refused(tmp_path, name):
    import tomli_w

    from helixdyn.case import load_case
    from helixdyn.errors import InputError
    raw = dict(load_case("yuan2018").raw, case={"name": name})
    path = tmp_path / "c.toml"
    path.write_bytes(tomli_w.dumps(raw).encode())
    with pytest.raises(InputError, match=r"^case\.name: must be a plain name"):
        load_case(path)


# ---- finding 6: large jobs refused before they start, with the figure ----------------------------------------

BIG = [
    (("ltca", "--positions", "4096", "--points", "1000", "--max-memory", "8GB"), "--max-memory"),
    (("sweep", "--speed-rpm", "3000:3000.5:1e-9"), "--speed-rpm"),
    (("sweep", "--workers", "1000"), "--workers"),
    (("sweep", "--speed-rpm", "1:1e7:1"), "--speed-rpm"),
    (("tolerance", "--samples", "1000000000"), "--samples"),
    (("tolerance", "--samples", "100000"), "--max-"),  # memory or time, whichever this machine runs out of
    (("dynamics", "--solver", "newmark", "--steps-per-mesh", "100000000"), "--steps-per-mesh"),
    (("sweep", "--max-time", "10s"), "--max-time"),
    (("ltca", "--max-memory", "1MB"), "--max-memory"),
]



def estimate_first(stdout: str, prefix: str = "estimate: ~") -> bool:
    """The estimate comes before any result: only the run's preamble precedes it (the defaults taken from the
    case, "helixdyn <command>: from the case: ...", and the expected size of ltca.nc)."""
    lines = stdout.splitlines()
    at = next((i for i, line in enumerate(lines) if line.startswith(prefix)), None)
    return at is not None and all(line.startswith(("helixdyn ", "ltca.nc: ~")) for line in lines[:at])


@pytest.mark.slow  # subprocess runs of the real command
@pytest.mark.parametrize("args, flag", BIG, ids=[" ".join(a) for a, _ in BIG])
def test_a_run_beyond_the_limits_is_refused_at_once(tmp_path, cache, args, flag):
    t0 = time.perf_counter()
    res = run(*args, "--out", str(tmp_path / "out"), timeout=90)
    one_line(res, 2, flag)
    assert time.perf_counter() - t0 < 60 and not (tmp_path / "out").exists()
    if flag.startswith("--max-"):  # a refusal by the estimate shows the estimate first
        assert estimate_first(res.stdout), res.stdout


@pytest.mark.slow  # subprocess runs of the real command
def test_a_hunting_cycle_of_1999_2000_teeth_is_refused_by_its_memory(tmp_path, cache):
    text = (Path(__file__).parents[2] / "src" / "helixdyn" / "cases" / "example.toml").read_text()
    case = tmp_path / "big.toml"
    case.write_text(text.replace("teeth = 23", "teeth = 1999").replace("teeth = 57", "teeth = 2000")
                    .replace('name = "example"', 'name = "big"'))
    res = run("ltca", str(case), "--cycle", "hunting", "--out", str(tmp_path / "out"), timeout=90)
    line = one_line(res, 2, "--max-memory", "GB", "shrink it", "--cycle")
    assert estimate_first(res.stdout, "estimate: ") and "GB" in line


def test_a_shaft_of_1e9_mm_is_refused(tmp_path):
    from helixdyn.case import load_case, parse_case
    from helixdyn.errors import InputError
    from helixdyn.pipeline import system_model
    raw = load_case("yuan2018").raw
    system = json.loads(json.dumps(raw["system"]))
    system["shafts"]["shaft1"]["segments"][0]["length_mm"] = 1e9
    with pytest.raises(InputError, match="length_mm: must be a finite number > 0 mm and <= 100000 mm"):
        system_model(parse_case(dict(raw, system=system)))


@pytest.mark.slow  # subprocess runs of the real command
def test_the_estimate_is_printed_first_and_estimate_stops_there(tmp_path, cache):
    res = run("sweep", "--estimate", "--out", str(tmp_path / "out"))
    assert res.returncode == 0 and estimate_first(res.stdout) and "sweep: 361 speeds x 7" in res.stdout
    assert not (tmp_path / "out").exists()
    res = run("ltca", "--positions", "4096", "--points", "1000", "--estimate")  # hours and gigabytes, said first
    assert res.returncode == 0 and " h, peak memory ~" in res.stdout and " GB (LTCA: 8,192 positions" in res.stdout


def test_design_estimates_its_search_before_it_starts(tmp_path, cache, capsys):
    """``design`` (a command newer than the findings) adopts the limits: its estimate counts the evaluator's own
    solves per candidate and grows with the candidates and the robust draws; it is printed first, and a run
    beyond --max-time or with 1000 workers is refused in one line before anything is built or written."""
    from dataclasses import replace

    from helixdyn.budget import design_cost
    from helixdyn.case import load_case
    from helixdyn.cli import main
    from helixdyn.design.case_table import design_problem
    from helixdyn.design.evaluation import Evaluator
    from helixdyn.design.problem import Robust
    from helixdyn.tolerance.sampling import ToleranceModel
    problem = design_problem(load_case("yuan2018"))
    tolerances = ToleranceModel.from_grades(problem.gear_pair, 6, vary=("profile_slope", "helix_slope"))
    robust = replace(problem, robust=Robust(tolerances, draws=20))
    for p in (problem, robust):
        evaluator = Evaluator(p)
        positions, lines, per_line = evaluator.grid.built()[0].shape  # the grid the search solves on
        sets = evaluator.solves_per_candidate // (positions * len(p.torques))
        what = design_cost(p).what
        assert sets == 1 + (p.robust.draws if p.robust else 0)
        assert f"x {sets} error set" in what and f"x {positions} positions, {lines * per_line} contact" in what, what
    one, two = (design_cost(replace(problem, candidates=n)).seconds for n in (200, 400))
    assert 1.6 < two / one < 2.0  # the start, the grid and the report are paid once
    assert 15 < design_cost(robust).seconds / one < 30  # 21 error sets a candidate, the nominal search, the check
    out = str(tmp_path / "out")
    assert main(["design", "--estimate", "--out", out]) == 0
    assert estimate_first(capsys.readouterr().out) and not (tmp_path / "out").exists()
    for flags, field in ((["--max-time", "1s"], "--max-time"), (["--workers", "1000"], "--workers")):
        assert main(["design", *flags, "--out", out]) == 2
        captured = capsys.readouterr()
        errors = [ln for ln in captured.err.splitlines() if ": error: " in ln]
        assert len(errors) == 1 and f"error: {field}: " in errors[0], captured.err
        assert not (tmp_path / "out").exists()


# ---- finding 8: nonsense refused or warned -------------------------------------------------------------------

@pytest.mark.slow  # subprocess runs of the real command
def test_dynamics_refuses_the_ltca_of_another_pair(tmp_path, cache):
    res = run("ltca", "textbook_spur_rotor", "--positions", "4", "--points", "6", "--torque", "150", "--no-figures",
              "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    nc = next(tmp_path.glob("*/ltca-*/ltca.nc"))  # DIR/<case>/<run name>
    res = run("dynamics", "yuan2018", "--ltca", str(nc), "--torque", "150", "--out", str(tmp_path / "d"))
    one_line(res, 2, "--ltca", "another gear pair", "z 25/50", "z 20/20")


@pytest.mark.slow  # subprocess runs of the real command
def test_dynamics_at_a_torque_no_steel_carries_warns(tmp_path, cache):
    res = run("dynamics", "--errors", "short", "--torque", "1e9", "--estimate", "--out", str(tmp_path / "o"))
    assert res.returncode == 0 and "warning" not in res.stderr  # an estimate computes nothing
    res = run("sweep", "--torque", "1e9", "--speed-rpm", "3000", "--workers", "1", "--no-figures",
              "--out", str(tmp_path / "o"))
    assert res.returncode == 0 and "warning: " in res.stderr and "nominal contact stress" in res.stderr, res.stderr


@pytest.mark.parametrize("table, key, value, field", [
    ("pinion", "bore_diameter_mm", 300.0, "pinion.bore_diameter_mm"),
    ("errors", "short.pinion.profile.amplitude_um", 1e9, "errors.short.pinion.profile.amplitude_um"),
    ("errors", "short.pinion.profile.amplitude_um", 20_000.0, "errors.short.pinion.profile.amplitude_um"),
    ("system", "damping.frequencies_Hz", [-100.0, 5000.0], "system.damping.frequencies_Hz"),
    ("system", "damping.frequencies_Hz", [100.0, 100.0], "system.damping.frequencies_Hz"),
    ("system", "power.speed_rpm", 1e300, "system.power.speed_rpm"),
])
def test_physically_senseless_input_is_refused(table, key, value, field):
    from helixdyn.case import load_case, parse_case
    from helixdyn.errors import InputError
    from helixdyn.pipeline import system_model
    raw = json.loads(json.dumps(load_case("yuan2018").raw))
    node = raw[table]
    *path, last = key.split(".")
    for k in path:
        node = node[k]
    node[last] = value
    with pytest.raises(InputError) as err:
        system_model(parse_case(raw), ltca=None) if table == "system" else parse_case(raw)
    assert err.value.field.startswith(field)


@pytest.mark.slow  # subprocess runs of the real command
def test_a_sweep_below_any_meaningful_speed_is_refused(tmp_path):
    res = run("sweep", "--speed-rpm", "1e-300", "--out", str(tmp_path / "o"))
    one_line(res, 2, "--speed-rpm", "0.001 .. 1e+06 r/min")


# ---- minor findings -------------------------------------------------------------------------------------------

@pytest.mark.slow  # subprocess runs of the real command
def test_empty_out_and_errors_are_errors_not_the_defaults(tmp_path):
    one_line(run("ltca", "--out", "", cwd=tmp_path), 2, "--out", "empty")
    one_line(run("ltca", "--errors", "", "--out", str(tmp_path / "o")), 2, "errors", "got ''")
    assert not (tmp_path / "results").exists()


def test_no_bottom_clearance_names_the_clearance_not_the_centre_distance():
    from helixdyn.case import load_case, parse_case
    from helixdyn.errors import InputError
    raw = json.loads(json.dumps(load_case("yuan2018").raw))
    raw["wheel"]["bottom_clearance_coefficient"] = 0.0
    with pytest.raises(InputError) as err:
        parse_case(raw)
    assert err.value.field == "wheel.bottom_clearance_coefficient"


def test_a_warning_repeated_many_times_is_printed_once(capsys):
    import warnings

    from helixdyn.cli import _one_line_warnings
    with _one_line_warnings("ltca"):
        for _ in range(1000):
            warnings.warn("the same thing\n   on two lines", RuntimeWarning, stacklevel=1)
    assert capsys.readouterr().err == "helixdyn ltca: warning: the same thing on two lines\n"
