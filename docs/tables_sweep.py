"""Generated tables of docs/sweep.md (see docs/doctables.py)."""
from __future__ import annotations

import functools
import warnings

import numpy as np
from doctables import table

FIG8_TORQUES = (100.0, 300.0, 500.0, 1000.0, 1500.0, 2000.0, 2500.0)
JUMP_SPEEDS = (3000.0, 3025.0, 3050.0, 3075.0, 3100.0, 3125.0, 3150.0, 3475.0, 3550.0)


@functools.cache
def _case():
    import helixdyn
    return helixdyn.load_case("yuan2018")


def _pm(value, error, scale=1.0, spec=".3g", error_spec=".2g"):
    from helixdyn.dynamics.accuracy import with_error
    return with_error(value, error, scale, spec, error_spec=error_spec)


@functools.cache
def _fig8():
    from helixdyn.dynamics.sweep import run_sweep, speed_grid
    return run_sweep(_case(), speed_grid(1000, 10000, 25), list(FIG8_TORQUES), errors="short", workers=1)


@table("sweep-fig8-peaks", slow=True)
def fig8_peaks():
    """Peaks of the RMS DTE of the Fig. 8 map with their estimates and the nearest predicted resonance."""
    from helixdyn.dynamics.resonance import peaks_with_errors
    ds = _fig8()
    from helixdyn.dynamics.accuracy import THRESHOLD, relative_error
    rows = ["| torque [N m] | peak speeds [r/min] (RMS DTE [µm]) | predicted [r/min] | largest deviation | "
            "flagged speeds: any / RMS DTE / accelerations below 2000 r/min / above |", "|---:|---|---|---:|---:|"]
    slow_speeds = ds.speed.values < 2000
    acc = np.asarray(relative_error(ds, "bearing_acceleration_rms") > THRESHOLD).any(axis=(2, 3))
    rms = np.asarray(relative_error(ds, "rms_dte") > THRESHOLD)
    for k, t in enumerate(ds.torque.values):
        d = ds.isel(torque=k)
        coarse = [d.rms_dte_coarse.isel(coarse=c).values for c in range(ds.coarse.size)]
        x, y, ex, ey = peaks_with_errors(ds.speed.values, d.rms_dte.values, coarse)
        pred = d.resonance_speed.values.ravel()
        pred = pred[np.isfinite(pred)]
        near = [float(pred[np.argmin(np.abs(pred - s))]) for s in x]
        dev = max((100 * (s - p) / p for s, p in zip(x, near)), key=abs)
        # a peak without a counterpart in a coarse solution has no estimate: flagged, as in peaks.csv
        peaks = ", ".join((f"{s:.0f} ± {e:.0f}" if np.isfinite(e) else f"{s:.0f} !") + f" ({_pm(h, eh, 1e6)})"
                          for s, e, h, eh in zip(x, ex, y, ey))
        rows.append(f"| {t:g} | {peaks} | {', '.join(f'{p:.0f}' for p in near)} | {dev:+.1f} % "
                    f"| {float(d.error_flagged.mean()):.0%} / {rms[k].mean():.0%} / {acc[k][slow_speeds].mean():.0%} / "
                    f"{acc[k][~slow_speeds].mean():.0%} |")
    return "\n".join(rows)


#: the default sweep of docs/README: the short-term set, 1000 to 10 000 r/min by 450, the seven Fig. 8 torques
FLAG_SPEEDS = (1000.0, 10000.0, 450.0)
FLAG_FIGURES = ("rms_dte", "dynamic_factor", "min_mesh_force", "mesh_force_rms", "bearing_acceleration_rms")


@table("sweep-flagged", slow=True)
def flagged_share():
    """Per headline figure of the default sweep: the median and largest relative estimate, the flagged entries;
    the points with any flagged figure, all and by speed band."""
    from helixdyn.dynamics.accuracy import THRESHOLD, relative_error
    from helixdyn.dynamics.sweep import run_sweep, speed_grid
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = run_sweep(_case(), speed_grid(*FLAG_SPEEDS), list(FIG8_TORQUES), errors="short", workers=1)
    rows = ["| figure | median estimate | largest estimate | flagged entries (estimate > 5 %) |",
            "|---|---:|---:|---:|"]
    for name in FLAG_FIGURES:
        r = np.asarray(relative_error(ds, name))
        rows.append(f"| `{name}` | {100 * np.nanmedian(r):.2f} % | {100 * np.nanmax(r):.1f} % | "
                    f"{int((r > THRESHOLD).sum())} of {r.size} |")
    rows.append(_flagged_points("any figure, per point", ds))
    rows.append(_flagged_points("the same with 64 positions per mesh", _sweep_at(64, 40)))
    return "\n".join(rows)


def _sweep_at(positions, points):
    """The default sweep with the LTCA (and its coarse solution b) at another resolution."""
    from helixdyn.dynamics.sweep import run_sweep, speed_grid
    from helixdyn.pipeline import run_ltca
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ltca, coarse = (run_ltca(_case(), torques=list(FIG8_TORQUES), errors="short", positions_per_mesh=n,
                                 points_per_line=m) for n, m in ((positions, points), (positions // 2, points // 2)))
        return run_sweep(_case(), speed_grid(*FLAG_SPEEDS), list(FIG8_TORQUES), errors="short", workers=1,
                         ltca=ltca, coarse_ltca=coarse)


def _flagged_points(label, ds):
    flag = np.asarray(ds.error_flagged, bool)  # (torque, speed)
    slow = ds.speed.values < 3000
    return (f"| {label} | | | {int(flag.sum())} of {flag.size} ({flag.mean():.0%}): {int(flag[:, slow].sum())} of "
            f"{flag[:, slow].size} below 3000 r/min, {int(flag[:, ~slow].sum())} of {flag[:, ~slow].size} from 3000 "
            f"r/min |")


@functools.cache
def _jump():
    from helixdyn.dynamics.parallel import default_workers
    from helixdyn.dynamics.sweep import run_sweep, speed_grid
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run_sweep(_case(), speed_grid(2800, 4200, 25), [100.0], errors="short", mesh="nonlinear",
                         workers=min(2, default_workers()))


@table("sweep-jump", slow=True)
def jump():
    """The nonlinear sweep at 100 N m, up and down: RMS DTE, response period and separation at chosen speeds."""
    ds = _jump()
    rows = ["| speed [r/min] | RMS DTE up [µm] | RMS DTE down [µm] | response up / down | separation up / down |",
            "|---:|---|---|---|---|"]
    for s in JUMP_SPEEDS:
        cells = []
        for k in range(ds.sweep.size):
            d = ds.isel(sweep=k, torque=0).sel(speed=s)
            cells.append(d)
        up, down = cells

        def period(d):
            n = int(d.response_periods)
            return "not periodic" if n == 0 else ("1" if n == 1 else f"{n} (subharmonic)")

        def value(d, text):
            # a response that is not periodic has no converged value: its mean over the last periods moves with
            # the CPU's round-off, so no digits are printed for it
            return text if int(d.response_periods) > 0 else "—"
        # the estimates to one digit: where a sweep arrives from a response that was not periodic, its transient
        # (and with it the estimate's second digit) follows the round-off of that response
        rows.append(f"| {s:g} | {value(up, _pm(up.rms_dte, up.rms_dte_error, 1e6, error_spec='.1g'))} | "
                    f"{value(down, _pm(down.rms_dte, down.rms_dte_error, 1e6, error_spec='.1g'))} | "
                    f"{period(up)} / {period(down)} | "
                    f"{value(up, f'{float(up.separation_fraction):.2f}')} / "
                    f"{value(down, f'{float(down.separation_fraction):.2f}')} |")
    n = ds.response_periods.size
    rows.append(f"| all {n // 2} speeds | | | not periodic: {int((ds.response_periods.isel(sweep=0) == 0).sum())} up, "
                f"{int((ds.response_periods.isel(sweep=1) == 0).sum())} down | |")
    return "\n".join(rows)


@table("sweep-predicted-peaks", slow=True)
def predicted_peaks():
    """The Fig. 8 map's swept peaks against the predicted peaks (`resonance.compare_peaks`) per torque."""
    from helixdyn.dynamics.resonance import compare_peaks
    ds = _fig8()
    rows = ["| torque [N m] | predicted peaks [r/min] (RMS DTE [µm]; order h, h·f_m [Hz]) | swept peaks [r/min] "
            "(RMS DTE [µm]) | largest speed deviation | swept / predicted height | unpredicted / not found |",
            "|---:|---|---|---:|---|---|"]
    for t in ds.torque.values:
        d = ds.sel(torque=t)
        c = compare_peaks(d)
        ok = np.isfinite(d.predicted_peak_speed.values)
        pred = ", ".join(f"{s:.0f} ({v * 1e6:.3g}; {h:g}, {f:.0f})" for s, v, h, f in zip(
            d.predicted_peak_speed.values[ok], d.predicted_peak_height.values[ok], d.predicted_peak_order.values[ok],
            d.predicted_peak_frequency.values[ok]))
        swept = ", ".join(f"{s:.0f} ({v * 1e6:.3g})" for s, v in c["computed"])
        lo, hi = c["height_ratio"]
        missing = f"{c['unpredicted'] or '–'} / {c['not_found'] or '–'}"
        rows.append(f"| {t:g} | {pred} | {swept} | {100 * c['speed_deviation']:.2f} % | {lo:.3f}–{hi:.3f} | "
                    f"{missing} |")
    return "\n".join(rows)


#: secant / tangent / nonlinear comparison: the speeds of tests/sweep/test_sweep_tangent.py (the predicted
#: resonances ~3400, ~6000, ~6750 r/min and the 1000 N m main resonance's largest force swing, 8800 r/min) and a
#: 25 r/min scan over the main resonance
MESH_LAW_TORQUES = (1000.0, 2500.0)
MESH_LAW_SPEEDS = (2000.0, 3400.0, 6000.0, 6750.0, 8800.0)
MESH_LAW_SCAN = tuple(np.arange(7800.0, 9600.0 + 1, 25.0))


@functools.cache
def _mesh_laws():
    """Per torque and speed: RMS DTE [m] of the secant, tangent and nonlinear meshes and W_min/W_max."""
    from helixdyn.dynamics import linearisation as lin
    from helixdyn.dynamics import nonlinear as nl
    from helixdyn.dynamics.mesh_force import MeshForceTable, table_torques
    from helixdyn.dynamics.run import operating_point
    from helixdyn.dynamics.sweep_point import build_context, solve_speeds
    from helixdyn.pipeline import run_ltca
    case = _case()
    ltca_t = run_ltca(case, torques=lin.tangent_torques(list(MESH_LAW_TORQUES)), errors="short")
    tangent = lin.tangent_ltca(ltca_t, list(MESH_LAW_TORQUES))
    table_ltca = run_ltca(case, torques=table_torques(list(MESH_LAW_TORQUES)), errors="short")
    n = 2 * nl.STEPS_PER_MESH
    force = MeshForceTable.from_ltca(table_ltca, n)
    out = {}
    for t in MESH_LAW_TORQUES:
        op = operating_point(case, t, table_ltca, speed_rpm=3000.0)
        opt = operating_point(case, t, tangent, speed_rpm=3000.0)
        lin.keep_secant_damping(opt, op["system"].mean_stiffness)
        red = nl.reduce_system(op, n)
        for name, speeds in (("points", MESH_LAW_SPEEDS), ("scan", MESH_LAW_SCAN)):
            s = np.asarray(speeds)
            out[t, name] = {
                "secant": solve_speeds(build_context(op, mesh_periods=2), s)[0],
                "tangent": solve_speeds(build_context(opt, mesh_periods=2), s)[0],
                "nonlinear": nl.sweep_direction(red, force, s, tolerance=1e-5),
                "k_mean": (float(op["system"].mean_stiffness), float(opt["system"].mean_stiffness))}
    return out


@table("sweep-mesh-laws", slow=True)
def mesh_laws():
    """RMS DTE of the secant, tangent and nonlinear meshes (yuan2018 short-term) at chosen speeds, and the main
    resonance of each from a 25 r/min scan."""
    r = _mesh_laws()
    rows = ["| torque [N m] | speed [r/min] | secant [µm] | tangent [µm] | nonlinear [µm] | secant − nl | "
            "tangent − nl | W_min/W_max |", "|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for t in MESH_LAW_TORQUES:
        d = r[t, "points"]
        for i, s in enumerate(MESH_LAW_SPEEDS):
            sec, tan, non = (float(d[k]["rms_dte"][i]) for k in ("secant", "tangent", "nonlinear"))
            w = float(d["nonlinear"]["min_mesh_force"][i]) / float(d["nonlinear"]["max_mesh_force"][i])
            rows.append(f"| {t:g} | {s:g} | {sec * 1e6:.3f} | {tan * 1e6:.3f} | {non * 1e6:.3f} | "
                        f"{100 * (sec / non - 1):+.1f} % | {100 * (tan / non - 1):+.1f} % | {w:.2f} |")
    rows += ["", "| torque [N m] | k̄ secant / tangent [N/µm] | main resonance, 25 r/min scan 7800–9600 r/min: "
             "secant | tangent | nonlinear |", "|---:|---|---|---|---|"]
    for t in MESH_LAW_TORQUES:
        d = r[t, "scan"]
        cells = []
        for k in ("secant", "tangent", "nonlinear"):
            y = np.asarray(d[k]["rms_dte"], float)
            i = int(np.nanargmax(y))
            cells.append(f"{MESH_LAW_SCAN[i]:.0f} r/min, {y[i] * 1e6:.2f} µm")
        ks, kt = d["k_mean"]
        rows.append(f"| {t:g} | {ks / 1e6:.1f} / {kt / 1e6:.1f} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


#: the whole range: 1000…10000 r/min by 100; (errors, operating torques, torques of the nonlinear force table)
RANGE_SPEEDS = np.arange(1000.0, 10001.0, 100.0)
RANGE_SETS = (("short", (100.0, 300.0, 500.0, 700.0, 1000.0, 1500.0, 2500.0), (100.0, 300.0, 2500.0)),
              ("none", (100.0, 1000.0, 2500.0), (100.0, 1000.0, 2500.0)))


def _range_rows(errors, torques, table_at):
    from helixdyn.dynamics import linearisation as lin
    from helixdyn.dynamics import nonlinear as nl
    from helixdyn.dynamics.mesh_force import MeshForceTable, table_torques
    from helixdyn.dynamics.run import operating_point
    from helixdyn.dynamics.sweep_point import build_context, solve_speeds
    from helixdyn.pipeline import run_ltca
    case, n = _case(), 2 * nl.STEPS_PER_MESH
    # the force table's torques and every operating torque (none interpolated between stored LTCA torques)
    table_ltca = run_ltca(case, torques=table_torques(list(table_at) + list(torques)), errors=errors)
    tangent = lin.tangent_ltca(run_ltca(case, torques=lin.tangent_torques(list(torques)), errors=errors),
                               list(torques))
    force = MeshForceTable.from_ltca(table_ltca, n)
    rows = []
    for t in torques:
        op = operating_point(case, t, table_ltca, speed_rpm=3000.0)
        opt = operating_point(case, t, tangent, speed_rpm=3000.0)
        lin.keep_secant_damping(opt, op["system"].mean_stiffness)
        red = nl.reduce_system(op, n)
        non = nl.sweep_direction(red, force, RANGE_SPEEDS, tolerance=1e-5)
        tan = solve_speeds(build_context(opt, mesh_periods=2), RANGE_SPEEDS)[0]["rms_dte"]
        sec = solve_speeds(build_context(op, mesh_periods=2), RANGE_SPEEDS)[0]["rms_dte"]
        P = red.static_force
        # a response that is not periodic has no converged RMS or force range (its values over a finite window
        # move with the CPU's round-off): every figure of the row is taken over the periodic speeds only
        periodic = np.asarray(non["response_periods"]) > 0
        touch = periodic & (non["separation_fraction"] == 0) & (non["min_mesh_force"] > 0)
        swing = np.maximum(non["max_mesh_force"] / P - 1, 1 - non["min_mesh_force"] / P)
        dev_t, dev_s = np.abs(tan / non["rms_dte"] - 1), np.abs(sec / non["rms_dte"] - 1)
        small = touch & (swing <= 0.2)
        above = RANGE_SPEEDS[touch & (dev_t > 0.01)]
        span = f"{above.size} ({above.min():.0f}–{above.max():.0f})" if above.size else "0"
        calm = f"{100 * dev_t[small].max():.2f} % ({small.sum()})" if small.any() else "— (none ≤ 20 %)"
        rows.append(f"| {errors} | {t:g} | {periodic.sum()} | {touch.sum()} | {100 * dev_t[touch].max():.2f} % | "
                    f"{span} | {100 * swing[periodic].max():.0f} % | {calm} | {100 * dev_s[periodic].max():.1f} %, "
                    f"{(dev_s[periodic] > 0.01).sum()} |")
    return rows


@table("sweep-mesh-laws-range", slow=True)
def mesh_laws_range():
    """Tangent and secant against the nonlinear mesh over 1000–10000 r/min by 100 (91 speeds per torque), with the
    short-term errors and with error-free flanks; over the speeds where the nonlinear response is periodic."""
    rows = ["| errors | torque [N m] | periodic speeds | of them with W > 0 throughout | largest \\|tangent − nl\\| "
            "there | speeds above 1 % | largest force swing \\|W − P\\|/P | largest \\|tangent − nl\\| where the "
            "swing ≤ 20 % (speeds) | secant: largest \\|secant − nl\\|, speeds above 1 % |",
            "|---|---:|---:|---:|---:|---|---:|---:|---|"]
    for errors, torques, table_at in RANGE_SETS:
        rows += _range_rows(errors, torques, table_at)
    return "\n".join(rows)
