"""Shared fixtures: the built-in paper case and LTCA runs reused by several tests (computed once per session).

Coarse settings are used where a property does not need resolution; each fixture states its settings.
"""
import pytest

from helixdyn.case import load_case
from helixdyn.contact.ltca import run_ltca
from helixdyn.dynamics.run import operating_point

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


#: the sweep tests' operating torques [N m]
LIGHT, HEAVY = 300.0, 2500.0


@pytest.fixture(scope="session")
def ops(case, ltca_short):
    """`operating_point` at 300 and 2500 N m from the session's short-term LTCA (reference speed 3000 r/min)."""
    return {t: operating_point(case, t, ltca_short, speed_rpm=3000.0) for t in (LIGHT, HEAVY)}


@pytest.fixture(scope="session")
def ltca_table(case):
    """Short-term LTCA over the nonlinear force-approach torques for operating torques 100, 300, 2500 N m."""
    from helixdyn.dynamics.nonlinear import table_torques
    return run_ltca(case, torques=table_torques([100.0, 300.0, 2500.0]), errors="short")
