"""The suite never touches the user's ``~/.cache/helixdyn``: tests and the commands they start use the
suite's own temporary cache (tests/conftest.py sets ``HELIXDYN_CACHE``), also when HOME is somewhere else."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from helixdyn.cache_entry import cache_folder

HELIXDYN = str(Path(sys.executable).with_name("helixdyn"))


def suite_cache() -> Path:
    return Path(os.environ["HELIXDYN_CACHE"])


def test_the_suite_has_its_own_cache_folder():
    folder = suite_cache()
    assert folder.name.startswith("helixdyn-test-cache-") and cache_folder() == folder
    assert Path.home() / ".cache" not in folder.parents


def test_a_command_started_by_a_test_writes_its_cache_into_the_suites_folder(tmp_path):
    """`static --torque` of the paper case caches the LTCA of its mesh stiffness at a torque no other test uses:
    the new entry lands in the suite's cache, and a HOME of its own stays empty."""
    home = tmp_path / "home"
    home.mkdir()
    before = set(suite_cache().glob("ltca-*.nc"))
    res = subprocess.run([HELIXDYN, "static", "--torque", "1234.5", "--out", str(tmp_path / "out")],
                         capture_output=True, text=True, timeout=600,
                         env={**os.environ, "HOME": str(home), "MPLCONFIGDIR": str(tmp_path / "mpl")})
    assert res.returncode == 0, res.stderr
    assert len(set(suite_cache().glob("ltca-*.nc")) - before) == 1
    assert list(home.rglob("*")) == []
