"""The numerical error estimates (`dynamics.accuracy`) against the true errors, measured by solutions 4 times finer
in positions per mesh and 2 times in points per line (docs/tables_accuracy.py computes both; the docs' table
``estimate-validation`` prints them).

Asserted: from 3400 r/min up (the refinement's asymptotic range, tests/validation/test_ltca_refinement.py) the
estimate bounds the true error in at least 90 % of the figures and is never below 0.4 of a true error above
0.1 %; every figure whose true error exceeds 5 % is flagged, at every speed; at 64 positions and 80 points the
estimates are smaller than at the default in the median (the estimate shrinks with refinement). Measured (the
estimate from the figures' parts, `dynamics.accuracy`): at 32/40 48 of 48 figures from 3400 r/min bounded, worst
ratio 0.97, the 7 true errors above 5 % (all at 2000 r/min) flagged; at 64/80 48 of 48, worst ratio 1.46. The
figures' own Richardson estimate (before) bounded 42 of 48 at 32/40 and had a worst ratio of 0.24 at 64/80: the
harmonics' changes cancelled in a figure at the halved level (5000 r/min, 300 N m: K_v changes by 0.10, 0.45 and
0.05 % from 16 to 32, 64 and 128 positions per mesh). The same claims over two unlike pairs of the family
(``estimate-validation-family``, against 128 positions and 160 points): the 20/40 m_n 6 β 15° pair meets them
(31 of 32); the 30/60 m_n 3 β 25° pair does not (strict xfail, the cause in its reason)."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "docs"))
import doctables  # noqa: E402 (docs/ is not a package: the tables are scripts of the docs)

pytestmark = pytest.mark.slow


def _accuracy_tables():
    doctables.load_generators()
    return sys.modules["doctables_tables_accuracy"]


def _validation(positions, points):
    """(estimate, true error, rows, estimate / true, rows from 3400 r/min) of the accuracy table's validation."""
    tables = _accuracy_tables()
    est, true = tables.validation(positions, points)
    rows = [(s, t) for s in tables.SPEEDS for t in tables.TORQUES]
    ratio = est / np.maximum(true, 1e-300)
    fast = np.array([s >= 3400.0 for s, _ in rows])
    print(f"{positions}/{points}: bounds {(est >= true).sum()} of {est.size} ({(est >= true)[fast].sum()} of "
          f"{est[fast].size} from 3400 r/min), worst {ratio.min():.2f} ({ratio[fast].min():.2f}), median "
          f"{np.median(ratio):.1f}, flagged {(est > 0.05).sum()}, true > 5 % {(true > 0.05).sum()}")
    return est, true, rows, ratio, fast


@pytest.mark.parametrize("positions, points", [(32, 40), (64, 80)])
def test_estimates_bound_the_error_and_flag_the_real_ones(positions, points):
    """From 3400 r/min the estimate bounds the true error of at least 90 % of the figures, and it flags every
    true error above 5 % at every speed."""
    est, true, rows, ratio, fast = _validation(positions, points)
    assert (est >= true)[fast].mean() >= 0.9
    missed = np.argwhere((true > 0.05) & (est <= 0.05))
    names = [(rows[i][0], rows[i][1], _accuracy_tables().FIGURES[j]) for i, j in missed]
    assert names == []


@pytest.mark.parametrize("positions, points", [(32, 40), (64, 80)])
def test_no_estimate_far_below_a_true_error_above_a_tenth_of_a_percent(positions, points):
    """The worst ratio estimate / true among true errors above 0.1 %: below it the reference (only twice the
    points) and the solvers' tolerances are of the error's size."""
    est, true, rows, ratio, fast = _validation(positions, points)
    assert ratio[fast & (true > 1e-3)].min() > 0.4


def test_estimates_shrink_with_refinement():
    tables = _accuracy_tables()
    default, fine = tables.validation(32, 40)[0], tables.validation(64, 80)[0]
    assert np.median(fine) < 0.5 * np.median(default)


@pytest.mark.parametrize("pair", [
    (20, 40, 6.0, 15.0),
    pytest.param((30, 60, 3.0, 25.0), marks=pytest.mark.xfail(strict=True, reason=(
        "open: on the 30/60 m_n 3 pair the default 32/40 is not in the asymptotic range (the sequences are not "
        "monotone: from 32 to 64 positions and from 40 to 80 points the figures move more than from 16 to 32 "
        "positions); the estimate bounds 25 of 32 figures from 4000 r/min and misses the RMS x acceleration of "
        "bearing 3 at 4000 r/min, 893.7 N m (3.7 % against 15.8 %); halved solutions cannot see it "
        "(docs/dynamics.md)")))])
def test_family_estimates_bound_the_error_and_flag_the_real_ones(pair):
    """The same claims over unlike pairs of the family (docs table ``estimate-validation-family``): from the middle
    speed at least 90 % bounded, every true error above 5 % flagged."""
    tables = _accuracy_tables()
    est, true, rows = tables.family_validation(pair)
    fast = np.array([s > tables.FAMILY_SPEEDS[0] for s, _ in rows])
    print(f"{pair}: bounds {(est >= true)[fast].sum()} of {est[fast].size} from the middle speed")
    assert (est >= true)[fast].mean() >= 0.9
    assert np.all(est[true > 0.05] > 0.05)
