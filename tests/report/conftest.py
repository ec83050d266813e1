"""Shared helpers of the report tests: run ``helixdyn study`` once per case and parse its report."""
from __future__ import annotations

import pytest

from helixdyn.cli import main

#: a reduced yuan2018 study: both error sets at the paper's two dynamic torques, coarse LTCA and sweep grids
QUICK_YUAN = ["--torque", "300", "2500", "--positions", "8", "--sweep-speed-rpm", "1000:10000:250"]
#: the textbook spur rotor (no error sets, given mesh stiffness, no speed in the case)
QUICK_TEXTBOOK = ["--torque", "100", "200", "--positions", "8", "--speed-rpm", "3000", "--dynamics-torque", "200",
                  "--sweep-speed-rpm", "500:6000:250"]


@pytest.fixture(scope="session")
def yuan_report(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study-yuan2018")
    assert main(["study", "yuan2018", "--out", str(folder), *QUICK_YUAN]) == 0
    return folder / "yuan2018" / "study" / "report.html"


@pytest.fixture(scope="session")
def textbook_report(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study-textbook")
    assert main(["study", "textbook_spur_rotor", "--out", str(folder), *QUICK_TEXTBOOK]) == 0
    return folder / "textbook_spur_rotor" / "study" / "report.html"
