"""How good the numerical error estimates are (docs/dynamics.md, "Numerical error estimates"): each headline figure's
estimate against its error relative to a solution 4 times finer in positions per mesh and points per line.

`validation(positions, points)` is shared with tests/validation/test_error_estimates.py, which asserts on it;
`family_validation(pair)` is the same check on two unlike pairs of the validation family (against 4 times the
positions and the points, as tests/validation/test_ltca_refinement.py).
"""
from __future__ import annotations

import functools
import warnings

import numpy as np
from doctables import table

SPEEDS = (2000.0, 3400.0, 5000.0, 8425.0)
TORQUES = (300.0, 2500.0)
FIGURES = ("K_v", "least W", "RMS W", "RMS DTE", "a_x bearing1", "a_y bearing1", "a_x bearing3", "a_y bearing3")


def _figures(d):
    """(values, estimates, references) of `FIGURES` for one torque of a `run_dynamics` Dataset (estimates NaN when
    the run has none)."""
    def err(name, **sel):
        return float(d[f"{name}_error"].sel(**sel)) if f"{name}_error" in d else float("nan")

    P = float(d.static_mesh_force)
    vals = [float(d.dynamic_factor), float(d.min_mesh_force), float(d.mesh_force_rms), float(d.dte_rms)]
    errs = [err("dynamic_factor"), err("min_mesh_force"), err("mesh_force_rms"), err("dte_rms")]
    refs = [vals[0], P, vals[2], vals[3]]
    for node in ("bearing1", "bearing3"):
        for c in ("x", "y"):
            a = float(d.acceleration_rms.sel(node=node, direction=c))
            vals.append(a)
            errs.append(err("acceleration_rms", node=node, direction=c))
            refs.append(a)
    return np.array(vals), np.array(errs), np.array(refs)


@functools.cache
def validation(positions=32, points=40):
    """(estimate, true error), both relative to the figure's reference (P for the least W), arrays
    (speed × torque, figure), for a run at (positions, points) against (4 positions, 2 points)."""
    import helixdyn
    from helixdyn.dynamics.run import run_dynamics
    case = helixdyn.load_case("yuan2018")
    est, true = [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for rpm in SPEEDS:
            run = run_dynamics(case, speed_rpm=rpm, torques=list(TORQUES), errors="short", stability=False,
                               ltca_settings={"positions_per_mesh": positions, "points_per_line": points})
            ref = run_dynamics(case, speed_rpm=rpm, torques=list(TORQUES), errors="short", stability=False,
                               error_estimate=False,
                               ltca_settings={"positions_per_mesh": 4 * positions, "points_per_line": 2 * points})
            for t in TORQUES:
                v, e, r = _figures(run.sel(torque=t))
                w, _, _ = _figures(ref.sel(torque=t))
                est.append(e / np.abs(r))
                true.append(np.abs(v - w) / np.abs(r))
    return np.array(est), np.array(true)


@table("estimate-validation", slow=True)
def estimate_validation():
    rows = ["| run resolution (reference) | estimate ≥ true error | worst estimate / true error | median estimate / "
            "true error | flagged (estimate > 5 %) | true error > 5 %, of them flagged |", "|---|---|---|---|---|---|"]
    for positions, points, label in ((32, 40, "32 positions, 40 points, the default (128, 80)"),
                                     (64, 80, "64 positions, 80 points (256, 160)")):
        est, true = validation(positions, points)
        ratio = est / np.maximum(true, 1e-300)
        rows.append(f"| {label} | {int((est >= true).sum())} of {est.size} | {ratio.min():.2f} | "
                    f"{np.median(ratio):.1f} | {int((est > 0.05).sum())} of {est.size} | "
                    f"{int((true > 0.05).sum())}, {int(((true > 0.05) & (est > 0.05)).sum())} |")
    return "\n".join(rows)


#: unlike pairs of the validation family (teeth, teeth, normal module [mm], helix angle [deg]) and their speeds
FAMILY = ((20, 40, 6.0, 15.0), (30, 60, 3.0, 25.0))
FAMILY_SPEEDS = (1500.0, 4000.0, 9000.0)


@functools.cache
def family_validation(pair):
    """(estimate, true error, rows (speed, torque)) of `FIGURES` at 32 positions and 40 points against 128 and 160,
    for a family pair at its light and heavy torque (tests/validation/test_dynamics_families.py); the LTCAs from
    the result cache (``$HELIXDYN_CACHE``)."""
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "validation"))
    from test_dynamics_families import Family, family_case, heavy_torque

    from helixdyn.dynamics.run import run_dynamics
    case = family_case(Family(*pair))
    heavy = heavy_torque(case.pair)
    torques = (round(heavy / 8, 1), heavy)
    est, true, rows = [], [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for rpm in FAMILY_SPEEDS:
            run = run_dynamics(case, speed_rpm=rpm, torques=list(torques), errors="short", stability=False,
                               cache="default", ltca_settings={"positions_per_mesh": 32, "points_per_line": 40})
            ref = run_dynamics(case, speed_rpm=rpm, torques=list(torques), errors="short", stability=False,
                               error_estimate=False, cache="default",
                               ltca_settings={"positions_per_mesh": 128, "points_per_line": 160})
            for t in torques:
                v, e, r = _figures(run.sel(torque=t))
                w, _, _ = _figures(ref.sel(torque=t))
                est.append(e / np.abs(r))
                true.append(np.abs(v - w) / np.abs(r))
                rows.append((rpm, t))
    return np.array(est), np.array(true), rows


@table("estimate-validation-family", slow=True)
def estimate_validation_family():
    rows = ["| pair (32 positions, 40 points; reference 128, 160) | from 4000 r/min: estimate ≥ true error | worst "
            "estimate / true error (true > 0.1 %) | median estimate / true error | true error > 5 %, of them flagged "
            "| missed (true > 5 %, estimate ≤ 5 %) |", "|---|---|---|---|---|---|"]
    for pair in FAMILY:
        est, true, where = family_validation(pair)
        fast = np.array([s > FAMILY_SPEEDS[0] for s, _ in where])[:, None] & np.ones(est.shape, bool)
        ratio = est / np.maximum(true, 1e-300)
        big = true > 0.05
        missed = [f"{FIGURES[j]} at {where[i][0]:g} r/min, {where[i][1]:g} N m ({100 * est[i, j]:.1f} % against "
                  f"{100 * true[i, j]:.1f} %)" for i, j in np.argwhere(big & (est <= 0.05))]
        rows.append(f"| {pair[0]}/{pair[1]} m_n {pair[2]:g} β {pair[3]:g}° | {int((est >= true)[fast].sum())} of "
                    f"{int(fast.sum())} | {ratio[fast & (true > 1e-3)].min():.2f} | {np.median(ratio):.1f} | "
                    f"{int(big.sum())}, {int((big & (est > 0.05)).sum())} | {'; '.join(missed) or 'none'} |")
    return "\n".join(rows)
