"""The dynamic headline figures converge under refinement of the LTCA, and their error estimates bound the true
error where the refinement is in its asymptotic range: on the paper case (20/20, m_n 10 mm, β 25°) and on an unlike
pair (20/40, m_n 6 mm, β 15°, the family case of test_dynamics_families.py).

Per operating point (short-term errors; a speed below, between and above the main resonances; a light and a heavy
torque) the figures — RMS DTE, dynamic factor K_v, RMS mesh force and the RMS x and y accelerations of every
bearing — are computed at 32, 64 and 128 positions per mesh (40 points per line), at 40, 80 and 160 points per
line (32 positions), and at 128 positions and 160 points as the reference. Asserted:

- every refinement converges: the sequence f₁, f₂, f₄ is monotone (|f₂ − f₄| < |f₁ − f₂|) for at least 80 % of
  the figures whose change is above the noise (1e-4 relative: the solvers' tolerances), with a median observed
  order log2(|f₁ − f₂| / |f₂ − f₄|) of at least 1; on the paper case in both resolutions, and on the unlike pair
  in the points per line, the median is 1.5–3 (second order, which `dynamics.accuracy.ORDER` assumes). Measured:
  yuan2018 1.99 (positions) and 1.80 (points); the 20/40 pair 2.10 (points) but 1.25 (positions): there
  the figures' second-order Richardson estimate is not conservative for the positions' share;
- from the middle speed up, the estimate at the default resolution (32 positions, 40 points) is at least the true
  error (against the reference) for 90 % of the figures, and every figure whose true error exceeds 5 % is
  flagged (measured: yuan2018 44 of 44, the 20/40 pair 43 of 44, worst ratios 1.06 and 0.99); at the lowest
  speed (2000 and 1500 r/min), where the retained harmonics end below the structural modes the bearings feel
  (docs/sweep.md, "Note on accelerations"), the halved solutions are outside the asymptotic range and the
  estimate is not asserted to bound (yuan2018 20 of 22, the 20/40 pair 19 of 22), but it flags at least 80 % of
  the figures whose true error exceeds 5 % (13 of 13 and 15 of 15). The 20/40 pair's positions converge at about
  first order (the median above): the estimate bounds them because it sums each harmonic's change of energy
  (`dynamics.accuracy`), not because second order holds there.

Before the partial face slices at the ends of the zone of action (`contact.grid`), the same refinements gave no
order (changes up and down) and bearing accelerations moving by 15–37 % at 2000 r/min. The measured numbers are
printed (``pytest -s``).
"""
from __future__ import annotations

import functools
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import helixdyn
from helixdyn.dynamics.run import run_dynamics

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_dynamics_families import Family, family_case, heavy_torque  # noqa: E402 (the family's one definition)

pytestmark = pytest.mark.slow

NOISE = 1e-4  # relative change below which a difference is the solvers' tolerance, not the discretisation
POSITIONS, POINTS = 32, 40  # the default resolution


def _case(name):
    """(case, torques, speeds [r/min]) of a named operating set."""
    if name == "yuan2018":
        return helixdyn.load_case("yuan2018"), (300.0, 2500.0), (2000.0, 3400.0, 8425.0)
    case = family_case(Family(20, 40, 6.0, 15.0))
    heavy = heavy_torque(case.pair)
    return case, (round(heavy / 8, 1), heavy), (1500.0, 4000.0, 9000.0)


def _figures(d):
    """(values, estimates) of one torque of a `run_dynamics` Dataset (estimates NaN without them)."""
    names = [("dte_rms", {}), ("dynamic_factor", {}), ("mesh_force_rms", {})]
    names += [("acceleration_rms", {"node": n, "direction": c}) for n in d.node.values if "bearing" in str(n)
              for c in ("x", "y")]
    vals = np.array([float(d[n].sel(**s)) for n, s in names])
    errs = np.array([float(d[f"{n}_error"].sel(**s)) if f"{n}_error" in d else np.nan for n, s in names])
    return vals, errs


@functools.cache
def _measured(name):
    """Arrays (operating point, figure): values at every resolution (dict), the default's estimates; the speed's
    index (0: the lowest) of each operating point."""
    case, torques, speeds = _case(name)
    runs = [(POSITIONS, POINTS), (2 * POSITIONS, POINTS), (4 * POSITIONS, POINTS), (POSITIONS, 2 * POINTS),
            (POSITIONS, 4 * POINTS), (4 * POSITIONS, 4 * POINTS)]
    values = {r: [] for r in runs}
    estimates, rows = [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for rpm in speeds:
            for r in runs:
                d = run_dynamics(case, speed_rpm=rpm, torques=list(torques), errors="short", stability=False,
                                 error_estimate=r == runs[0], cache="default",
                                 ltca_settings={"positions_per_mesh": r[0], "points_per_line": r[1]})
                for t in torques:
                    v, e = _figures(d.sel(torque=t))
                    values[r].append(v)
                    if r == runs[0]:
                        estimates.append(e)
                        rows.append(speeds.index(rpm))
    return {r: np.array(v) for r, v in values.items()}, np.array(estimates), np.array(rows)


def _orders(f1, f2, f4):
    """Observed orders and monotonicity of the sequences whose change exceeds `NOISE`."""
    d1, d2 = np.abs(f1 - f2), np.abs(f2 - f4)
    keep = np.abs(f1 - f4) > NOISE * np.abs(f4)
    return np.log2(d1[keep] / np.maximum(d2[keep], 1e-300)), (d2 < d1)[keep]


@pytest.mark.parametrize("name", ["yuan2018", "family 20/40 b15"])
def test_headline_figures_converge(name):
    values, _, _ = _measured("yuan2018" if name == "yuan2018" else "family")
    p, q = POSITIONS, POINTS
    for label, seq in (("positions", [(p, q), (2 * p, q), (4 * p, q)]), ("points", [(p, q), (p, 2 * q), (p, 4 * q)])):
        order, monotone = _orders(*(values[r] for r in seq))
        print(f"{name} {label}: median order {np.median(order):.2f} (quartiles {np.percentile(order, 25):.2f}–"
              f"{np.percentile(order, 75):.2f}), monotone {monotone.sum()} of {monotone.size}")
        assert monotone.size >= 10
        assert monotone.mean() >= 0.8
        assert np.median(order) >= 1.0
        if name == "yuan2018" or label == "points":
            assert 1.5 <= np.median(order) <= 3.0


@pytest.mark.parametrize("name", ["yuan2018", "family 20/40 b15"])
def test_estimates_bound_the_true_error_in_the_asymptotic_range(name):
    values, estimates, rows = _measured("yuan2018" if name == "yuan2018" else "family")
    fine, default = values[(4 * POSITIONS, 4 * POINTS)], values[(POSITIONS, POINTS)]
    true = np.abs(default - fine) / np.abs(fine)
    est = estimates / np.abs(fine)
    assert np.all(np.isfinite(est))
    for label, sel in (("lowest speed", rows == 0), ("from the middle speed", rows > 0)):
        e, t = est[sel], true[sel]
        ratio = e / np.maximum(t, 1e-300)
        big = t > 0.05
        print(f"{name}, {label}: estimate >= true error {(e >= t).sum()} of {e.size}, worst ratio {ratio.min():.2f}, "
              f"median {np.median(ratio):.1f}; true error median {100 * np.median(t):.2f} %, max {100 * t.max():.1f} "
              f"%; flagged {(e > 0.05).sum()}, true > 5 % {big.sum()}, of them flagged {(e[big] > 0.05).sum()}")
        if label == "lowest speed":
            assert (e[big] > 0.05).mean() >= 0.8
        else:
            assert (e >= t).mean() >= 0.9
            assert np.all(e[big] > 0.05)
