"""Period detection of the nonlinear sweep (`nonlinear.repeat_period`): a decaying transient that flips sign every
period must not pass for a period-2 response, genuine subharmonics must be found, non-periodic points marked."""
import numpy as np
import pytest

from helixdyn.dynamics import nonlinear as nl
from helixdyn.dynamics.mesh_force import MeshForceTable
from helixdyn.dynamics.run import operating_point

TOL = 1e-4
N = 2 * nl.STEPS_PER_MESH


def shape(n=64, harmonic=1):
    return np.sin(2 * np.pi * harmonic * np.arange(n) / n)


def last_change_rule(history, tolerance, most=nl.SUBHARMONICS):
    """The rule before: the smallest k whose last change max|δ_n − δ_{n−k}| / p-p is below the tolerance."""
    h = np.asarray(history)
    ptp = np.ptp(h[-1])
    for k in range(1, most + 1):
        if h.shape[0] > k and np.max(np.abs(h[-1] - h[-1 - k])) / ptp < tolerance:
            return k
    return 0


def first_verdict(rule, periods, limit=5000):
    """(verdict, period index) of the first nonzero answer of ``rule`` on the growing history."""
    hist = []
    for n in range(limit):
        hist.append(periods(n))
        found = rule(np.array(hist[-(2 * nl.SUBHARMONICS + 1):]), TOL)
        if found:
            return found, n
    return 0, limit


def test_a_sign_flipping_transient_is_a_period_1_response():
    """δ_n = δ* + a λⁿ φ, λ = −0.99 (a lightly damped mode near half the excitation frequency): the old rule said
    period 2 while 0.5 % of the transient was left; the distance-based rule says period 1, once it is gone."""
    base, mode = shape(), shape(harmonic=3)
    periods = lambda n: base + 0.5 * (-0.99) ** n * mode  # noqa: E731
    old, n_old = first_verdict(last_change_rule, periods)
    new, n_new = first_verdict(nl.repeat_period, periods)
    assert old == 2 and 0.5 * 0.99 ** n_old > 2e-3  # fooled while a visible transient remains
    assert new == 1
    assert 0.5 * 0.99 ** n_new < TOL * np.ptp(base)  # the transient left is within the tolerance (of p-p δ)


def test_a_genuine_period_2_response_is_found():
    """Two alternating shapes (a period-doubled response) with a decaying transient on top: period 2."""
    a, b, mode = shape(), shape() + 0.05 * shape(harmonic=2), shape(harmonic=5)
    periods = lambda n: (a if n % 2 else b) + 0.1 * 0.8 ** n * mode  # noqa: E731
    assert first_verdict(nl.repeat_period, periods)[0] == 2
    # and a period-4 one
    shapes = [shape() + 0.05 * shape(harmonic=j) for j in (2, 3, 4, 5)]
    assert first_verdict(nl.repeat_period, lambda n: shapes[n % 4] + 0.1 * 0.7 ** n * mode)[0] == 4


def test_slow_monotone_transient_waits_for_the_limit():
    """λ = 0.95: the last change is 5 % of the distance to the limit; periodic only when the distance is small."""
    base, mode = shape(), shape(harmonic=2)
    found, n = first_verdict(nl.repeat_period, lambda n: base + 0.3 * 0.95 ** n * mode)
    assert found == 1 and 0.3 * 0.95 ** n < TOL * np.ptp(base)  # the tolerance is relative to p-p δ
    assert nl.repeat_period(np.array([base + 0.01 * k * mode for k in range(9)]), TOL) == 0  # drifting: not periodic


@pytest.fixture(scope="module")
def light(case, ltca_table):
    op = operating_point(case, 100.0, ltca_table, speed_rpm=3000.0)
    return MeshForceTable.from_ltca(ltca_table, N), nl.reduce_system(op, N)


def test_yuan2018_light_load_in_contact_is_period_1(light):
    """yuan2018, 100 N m, up-sweep into 3500-3550 r/min, out of the separation band: the teeth separate for 5 %, 1.6 %
    and 0 of the period at 3500, 3525, 3550 r/min, and the response is period 1 there. The last-change rule reported
    period 2 at 3525-3550 (its transient decays by 0.83 per period and the two-period change passed first). Since the
    elastic gear body, 3475 r/min lies in the band (separation 14 %, a subharmonic on both branches, docs/sweep.md),
    so it is only the sweep's way in here."""
    table, red = light
    res = nl.sweep_direction(red, table, [3450.0, 3475.0, 3500.0, 3525.0, 3550.0], tolerance=TOL)
    assert res["separation_fraction"][-1] == 0.0 and res["separation_fraction"][1] > 0.1
    assert list(res["response_periods"][2:]) == [1, 1, 1]
    assert np.all(res["periods"][2:] < 300)
