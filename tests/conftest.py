"""The one conftest of the test suite: the built-in paper case and LTCA runs reused by several tests (computed once
per session), the sweep's operating points, the report's studies, the tolerance model and the measurement files.
(One file, because conftest.py files in two folders collide when both folders are named on one command line.)

Coarse settings are used where a property does not need resolution; each fixture states its settings.

The suite has its own result cache: ``HELIXDYN_CACHE`` is set, before any test runs, to a folder of the suite's
that every test and every command it starts (they inherit the environment) uses, so the suite never reads or writes
the user's ``~/.cache/helixdyn`` (or their own ``$HELIXDYN_CACHE``). By default it is a temporary folder removed at
the end of the session. ``HELIXDYN_TEST_CACHE=DIR`` names a kept folder instead, so that consecutive sessions (CI's
default and slow runs) build the FE tables once; it must not be the user's cache folder. If the user's folder
changed while the suite ran the session says so (a warning, not a failure: another program on the machine may have
written it; tests/integration/test_cache_isolation.py is the test).
"""
import contextlib
import os
import shutil
import tempfile
from pathlib import Path

import pytest

from helixdyn.case import load_case
from helixdyn.cli import main
from helixdyn.dynamics.run import operating_point
from helixdyn.pipeline import run_ltca
from helixdyn.tolerance import ToleranceModel

#: the user's cache folder (helixdyn's default), watched over the session
USER_CACHE = Path.home() / ".cache" / "helixdyn"

#: set in the environment to the suite's cache folder by the session that chose it, so that the test processes it
#: starts (pytest-xdist workers) share that folder and leave its removal to it
SESSION_CACHE_VARIABLE = "HELIXDYN_SUITE_CACHE_IN_USE"


def suite_cache_folder() -> tuple[Path, bool]:
    """The suite's cache folder and whether this process removes it at the end (see the module's docstring)."""
    if os.environ.get(SESSION_CACHE_VARIABLE):  # a worker of a session that chose the folder
        return Path(os.environ[SESSION_CACHE_VARIABLE]), False
    kept = os.environ.get("HELIXDYN_TEST_CACHE")
    if not kept:
        return Path(tempfile.mkdtemp(prefix="helixdyn-test-cache-")), True
    folder = Path(kept).expanduser().resolve()
    if folder == USER_CACHE.resolve() or folder == Path(os.environ.get("HELIXDYN_CACHE", USER_CACHE)).resolve():
        raise pytest.UsageError(f"HELIXDYN_TEST_CACHE: must not be the user's cache folder, got {kept}")
    folder.mkdir(parents=True, exist_ok=True)
    return folder, False


#: the suite's own cache folder, and whether this process removes it at the end of the session
SUITE_CACHE, REMOVE_SUITE_CACHE = suite_cache_folder()
os.environ["HELIXDYN_CACHE"] = os.environ[SESSION_CACHE_VARIABLE] = str(SUITE_CACHE)


def cache_state(folder: Path):
    """Every file under `folder` with its size and modification time (None: no such folder)."""
    if not folder.is_dir():
        return None
    return sorted((str(p), p.stat().st_size, p.stat().st_mtime_ns) for p in folder.rglob("*") if p.is_file())


USER_CACHE_AT_START = cache_state(USER_CACHE)


def pytest_sessionfinish(session, exitstatus):
    """Remove the suite's temporary cache; say so if the user's cache changed while the suite ran."""
    if REMOVE_SUITE_CACHE:
        shutil.rmtree(SUITE_CACHE, ignore_errors=True)
    if cache_state(USER_CACHE) != USER_CACHE_AT_START:
        session.config.get_terminal_writer().line(
            f"WARNING: {USER_CACHE} changed while the tests ran (the suite's own cache was {SUITE_CACHE}: another "
            f"program, or a test that bypassed it)", yellow=True)


def session_folder(tmp_path_factory) -> Path:
    """A folder that every process of this test session shares and no other session sees: the controller's base
    temporary folder under pytest-xdist (the workers' own are inside it), else this process's."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


@contextlib.contextmanager
def first_of_session(tmp_path_factory, name: str):
    """Yields (folder, done) under a lock that the processes of this session share: the first process to come
    finds ``done`` False, makes what `name` holds in `folder` and is marked done when the block ends without an
    error; every later one waits for the lock and finds ``done`` True (what an expensive session fixture computes
    once, not once per pytest-xdist worker)."""
    import fcntl
    root = session_folder(tmp_path_factory)
    folder, mark = root / name, root / f"{name}.done"
    with open(root / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        done = mark.exists()
        if not done:
            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir()
        yield folder, done
        mark.touch()


def once_per_session(tmp_path_factory, name: str, make):
    """``make()``, computed once per test session (`first_of_session`): the first process pickles it into the
    shared folder, the others load that pickle (the same values, bit for bit)."""
    import pickle
    with first_of_session(tmp_path_factory, name) as (folder, done):
        if done:
            return pickle.loads((folder / "value.pickle").read_bytes())
        value = make()
        (folder / "value.pickle").write_bytes(pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL))
        return value


#: short-term torque list of the paper (Figs. 5-7) and the long-term list (Figs. 11-13, 15)
SHORT_TORQUES = (100, 300, 500, 1000, 1500, 2000, 2500)
LONG_TORQUES = (100, 200, 300, 400, 500, 600, 2500)


@pytest.fixture(scope="session")
def case():
    return load_case("yuan2018")


@pytest.fixture(scope="session")
def pair(case):
    return case.pair


@pytest.fixture(scope="session")
def ltca_short(case, tmp_path_factory):
    """Short-term errors (paper 4.1), case defaults (32 positions/mesh, 40 points/line), auto cycle (2 meshes)."""
    return once_per_session(tmp_path_factory, "ltca_short",
                            lambda: run_ltca(case, torques=SHORT_TORQUES, errors="short"))


@pytest.fixture(scope="session")
def ltca_long(case, tmp_path_factory):
    """Long-term errors (paper 4.2) over one revolution (20 meshes), coarse 16 positions/mesh x 20 points/line."""
    return once_per_session(tmp_path_factory, "ltca_long", lambda: run_ltca(
        case, torques=LONG_TORQUES, errors="long", positions_per_mesh=16, points_per_line=20))


@pytest.fixture(scope="session")
def ltca_none(case, tmp_path_factory):
    """Error-free flanks, case defaults, one mesh cycle."""
    return once_per_session(tmp_path_factory, "ltca_none",
                            lambda: run_ltca(case, torques=(100, 1500, 2500), errors="none"))


#: the sweep tests' operating torques [N m]
LIGHT, HEAVY = 300.0, 2500.0


@pytest.fixture(scope="session")
def ops(case, ltca_short):
    """`operating_point` at 300 and 2500 N m from the session's short-term LTCA (reference speed 3000 r/min)."""
    return {t: operating_point(case, t, ltca_short, speed_rpm=3000.0) for t in (LIGHT, HEAVY)}


@pytest.fixture(scope="session")
def ltca_table(case, tmp_path_factory):
    """Short-term LTCA over the nonlinear force-approach torques for operating torques 100, 300, 2500 N m."""
    from helixdyn.dynamics.mesh_force import table_torques
    return once_per_session(tmp_path_factory, "ltca_table", lambda: run_ltca(
        case, torques=table_torques([100.0, 300.0, 2500.0]), errors="short"))


# ---- the report tests: ``helixdyn study`` once per case ----------------------------------------------------
#: a reduced yuan2018 study: both error sets at the paper's two dynamic torques, coarse LTCA and sweep grids
QUICK_YUAN = ["--torque", "300", "2500", "--positions", "8", "--sweep-speed-rpm", "1000:10000:250"]
#: the textbook spur rotor (no error sets, given mesh stiffness, no speed in the case)
QUICK_TEXTBOOK = ["--torque", "100", "200", "--positions", "8", "--speed-rpm", "3000", "--dynamics-torque", "200",
                  "--sweep-speed-rpm", "500:6000:250"]


@pytest.fixture(scope="session")
def yuan_report(tmp_path_factory):
    """The study's report, run once per session (`first_of_session`)."""
    with first_of_session(tmp_path_factory, "study-yuan2018") as (folder, done):
        assert done or main(["study", "yuan2018", "--out", str(folder), *QUICK_YUAN]) == 0
    return folder / "yuan2018" / "study" / "report.html"


@pytest.fixture(scope="session")
def textbook_report(tmp_path_factory):
    """The study's report, run once per session (`first_of_session`)."""
    with first_of_session(tmp_path_factory, "study-textbook") as (folder, done):
        assert done or main(["study", "textbook_spur_rotor", "--out", str(folder), *QUICK_TEXTBOOK]) == 0
    return folder / "textbook_spur_rotor" / "study" / "report.html"


# ---- the tolerance-study tests ------------------------------------------------------------------------------
@pytest.fixture(scope="session")
def tol(pair):
    """Both gears of yuan2018 at ISO 1328-1:1995 grade 6, every deviation but misalignment drawn."""
    return ToleranceModel.from_grades(pair, 6)


# ---- the measurement tests: small measurement files with the shipped example's header ----------------------
HEADER = """[measurement]
format = "helixdyn-measurement 1"
name = "test gear"
{measurement}
[gear]
teeth = 20
normal_module_mm = 10.0
normal_pressure_angle_deg = 20.0
helix_angle_deg = 25.0
hand = "right"
face_width_mm = 60.0
tip_diameter_mm = 240.675583792498
active_profile_start_diameter_mm = 208.2796384741
{gear}
[files]
{files}
"""


@pytest.fixture
def write_measurement_files(tmp_path):
    """write(files={kind: csv text}, measurement="extra lines", gear="extra lines") -> header path."""
    def write(files, measurement="", gear="", name="m"):
        lines = []
        for kind, text in files.items():
            (tmp_path / f"{name}-{kind}.csv").write_text(text)
            lines.append(f'{kind} = "{name}-{kind}.csv"')
        path = tmp_path / f"{name}.toml"
        path.write_text(HEADER.format(measurement=measurement, gear=gear, files="\n".join(lines)))
        return path
    return write


@pytest.fixture(scope="session")
def measured_case():
    return load_case("yuan2018_measured")


@pytest.fixture(scope="session")
def both(measured_case, tmp_path_factory):
    """LTCA of the measured set and of its shapes at 300 and 2500 N m (case grid, 20 mesh periods)."""
    return once_per_session(tmp_path_factory, "measured_both", lambda: {
        name: run_ltca(measured_case, torques=[300, 2500], errors=name) for name in ("measured", "shapes")})
