"""Shared fixtures: the built-in paper case and LTCA runs reused by several tests (computed once per session).

Coarse settings are used where a property does not need resolution; each fixture states its settings.

The suite has its own result cache: ``HELIXDYN_CACHE`` is set, before any test runs, to a temporary folder that
every test and every command it starts (they inherit the environment) uses and that is removed at the end, so the
suite never reads or writes the user's ``~/.cache/helixdyn`` (or their own ``$HELIXDYN_CACHE``). If that folder
changed while the suite ran the session says so (a warning, not a failure: another program on the machine may have
written it; tests/integration/test_cache_isolation.py is the test).
"""
import os
import shutil
import tempfile
from pathlib import Path

import pytest

from helixdyn.case import load_case
from helixdyn.contact.ltca import run_ltca

#: the user's cache folder (helixdyn's default), watched over the session
USER_CACHE = Path.home() / ".cache" / "helixdyn"
#: the suite's own cache folder
SUITE_CACHE = Path(tempfile.mkdtemp(prefix="helixdyn-test-cache-"))
os.environ["HELIXDYN_CACHE"] = str(SUITE_CACHE)


def cache_state(folder: Path):
    """Every file under `folder` with its size and modification time (None: no such folder)."""
    if not folder.is_dir():
        return None
    return sorted((str(p), p.stat().st_size, p.stat().st_mtime_ns) for p in folder.rglob("*") if p.is_file())


USER_CACHE_AT_START = cache_state(USER_CACHE)


def pytest_sessionfinish(session, exitstatus):
    """Remove the suite's cache; say so if the user's cache changed while the suite ran."""
    shutil.rmtree(SUITE_CACHE, ignore_errors=True)
    if cache_state(USER_CACHE) != USER_CACHE_AT_START:
        session.config.get_terminal_writer().line(
            f"WARNING: {USER_CACHE} changed while the tests ran (the suite's own cache was {SUITE_CACHE}: another "
            f"program, or a test that bypassed it)", yellow=True)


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
def ltca_short(case):
    """Short-term errors (paper 4.1), case defaults (32 positions/mesh, 40 points/line), auto cycle (2 meshes)."""
    return run_ltca(case, torques=SHORT_TORQUES, errors="short")


@pytest.fixture(scope="session")
def ltca_long(case):
    """Long-term errors (paper 4.2) over one revolution (20 meshes), coarse 16 positions/mesh x 20 points/line."""
    return run_ltca(case, torques=LONG_TORQUES, errors="long", positions_per_mesh=16, points_per_line=20)


@pytest.fixture(scope="session")
def ltca_none(case):
    """Error-free flanks, case defaults, one mesh cycle."""
    return run_ltca(case, torques=(100, 1500, 2500), errors="none")
