"""Generated tables of docs/dynamics.md and docs/dynamics-solvers.md (see docs/doctables.py)."""
from __future__ import annotations

import functools
import warnings

import numpy as np
from doctables import table

SPEED = 5000.0
TORQUES = (300.0, 2500.0)


@functools.cache
def _case():
    import helixdyn
    return helixdyn.load_case("yuan2018")


@functools.cache
def _dynamics(errors, solver="hb", positions=None, points=None, estimate=True):
    from helixdyn.dynamics.run import run_dynamics
    settings = {k: v for k, v in (("positions_per_mesh", positions), ("points_per_line", points)) if v}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run_dynamics(_case(), speed_rpm=SPEED, torques=list(TORQUES), errors=errors, solver=solver,
                            ltca_settings=settings or None, error_estimate=estimate, stability=solver == "hb")


def _lines(labels, amplitudes, scale, n=5, digits=3):
    return ", ".join(f"{str(lab).replace('10f_r1 (= 10f_r2)', 'f_m/2').replace('f_r1 (= f_r2)', 'f_r1')} "
                     f"{a * scale:.{digits}g}" for lab, a in list(zip(labels, amplitudes))[:n])


def _pm(value, error, scale=1.0, spec=".4g"):
    from helixdyn.dynamics.accuracy import with_error
    return with_error(value, error, scale, spec)


@table("dynamics-results", slow=True)
def dynamics_results():
    """yuan2018 at 5000 r/min, both error sets: headline figures with their estimates, largest lines."""
    rows = ["| errors | torque [N m] | RMS DTE [µm] | p-p DTE [µm] | dynamic factor | least W / P | RMS a_y bearing 1 "
            "[m/s²] | largest DTE lines [µm] | largest bearing-1 a_y lines [m/s²] |",
            "|---|---|---|---|---|---|---|---|---|"]
    for errors in ("long", "short"):
        ds = _dynamics(errors)
        for t in TORQUES:
            d = ds.sel(torque=t)
            P = float(d.static_mesh_force)
            a = d.acceleration_rms.sel(node="bearing1", direction="y")
            ae = d.acceleration_rms_error.sel(node="bearing1", direction="y")
            dte_lines = _lines(d.dte_line_label.values, d.dte_line_amplitude.values, 1e6)
            acc_lines = _lines(d.reference_acceleration_line_label.values,
                               d.reference_acceleration_line_amplitude.values, 1)
            rows.append(
                f"| {errors} | {t:g} | {_pm(d.dte_rms, d.dte_rms_error, 1e6)} | {float(d.dte_peak_to_peak) * 1e6:.4g} "
                f"| {_pm(d.dynamic_factor, d.dynamic_factor_error, spec='.3f')} "
                f"| {_pm(float(d.min_mesh_force) / P, float(d.min_mesh_force_error) / P, spec='.3f')} "
                f"| {_pm(a, ae)} | {dte_lines} | {acc_lines} |")
    return "\n".join(rows)


@functools.cache
def _convergence(errors, positions):
    return _dynamics(errors, positions=positions)


@table("dynamics-convergence", slow=True)
def dynamics_convergence():
    """Short-term set, 300 and 2500 N m, 5000 r/min: the headline figures and their estimates against the LTCA
    positions per mesh (40 points per line)."""
    rows = ["| torque [N m] | positions per mesh | dynamic factor | least W / P | RMS W [N] | RMS DTE [µm] | "
            "RMS a_y bearing 1 [m/s²] |", "|---|---|---|---|---|---|---|"]
    for t in TORQUES:
        for n in (16, 32, 64, 128, 256):
            d = _convergence("short", n).sel(torque=t)
            P = float(d.static_mesh_force)
            a = d.acceleration_rms.sel(node="bearing1", direction="y")
            ae = d.acceleration_rms_error.sel(node="bearing1", direction="y")
            rows.append(f"| {t:g} | {n} | {_pm(d.dynamic_factor, d.dynamic_factor_error, spec='.4f')} "
                        f"| {_pm(float(d.min_mesh_force) / P, float(d.min_mesh_force_error) / P, spec='.4f')} "
                        f"| {_pm(d.mesh_force_rms, d.mesh_force_rms_error, spec='.4g')} "
                        f"| {_pm(d.dte_rms, d.dte_rms_error, 1e6, '.5g')} | {_pm(a, ae)} |")
    return "\n".join(rows)


@table("solvers-hb-newmark", slow=True)
def hb_against_newmark():
    """docs/dynamics-solvers.md: RMS DTE of the harmonic balance and Newmark (256 steps per mesh) and the ten
    largest lines, yuan2018 at 5000 r/min (the solvers' test settings)."""
    from helixdyn.dynamics.harmonic_balance import solve_harmonic_balance
    from helixdyn.dynamics.newmark import integrate_newmark
    from helixdyn.dynamics.run import operating_point
    from helixdyn.dynamics.spectrum import amplitude_spectrum
    rows = ["| error set, torque | RMS DTE HB [µm] | RMS DTE Newmark [µm] | rel. difference | ten largest lines, max "
            "rel. difference |", "|---|---|---|---|---|"]
    for errors in ("short", "long"):
        for t in TORQUES:
            op = operating_point(_case(), t, speed_rpm=SPEED, errors=errors)
            s = op["system"]
            hb = solve_harmonic_balance(s, stability=False)
            nm = integrate_newmark(s, steps_per_mesh=256, tolerance=1e-9)
            r_hb, r_nm = float(np.std(hb.dte)), float(np.std(nm.dte))
            _, a = amplitude_spectrum(hb.dte, hb.time[1] - hb.time[0], period=s.period_time, remove_mean=True)
            _, b = amplitude_spectrum(nm.dte, nm.time[1] - nm.time[0], period=s.period_time, remove_mean=True)
            m = min(a.size, b.size)
            top = np.argsort(-a[:m])[:10]
            lines = float(np.max(np.abs(a[top] - b[top]) / a[top]))
            rows.append(f"| {errors}, {t:g} N m | {r_hb * 1e6:.5f} | {r_nm * 1e6:.5f} | {abs(r_hb - r_nm) / r_hb:.1e} "
                        f"| {lines:.1e} |")
    return "\n".join(rows)


@table("solvers-h-convergence", slow=True)
def h_convergence():
    """docs/dynamics-solvers.md: the series truncated at H (and the response at the same H), 300 N m, 5000 r/min."""
    from helixdyn.dynamics.run import run_dynamics
    rows = ["| set | H | energy of the k_m / e_m fluctuation left out | RMS DTE [µm] | change | RMS bearing-1 y "
            "acceleration change |", "|---|---|---|---|---|---|"]
    for errors, hs in (("short", (31, 24, 16)), ("long", (319, 160, 80))):
        ref = None
        for h in hs:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                d = run_dynamics(_case(), speed_rpm=SPEED, torques=[300.0], errors=errors, harmonics=h,
                                 stability=False, error_estimate=False).sel(torque=300.0)
            rms = float(d.dte_rms)
            acc = float(d.acceleration_rms.sel(node="bearing1", direction="y"))
            left = f"{float(d.series_truncation_stiffness):.2g} / {float(d.series_truncation_error):.2g}"
            if ref is None:
                ref = (rms, acc)
                rows.append(f"| {errors} | {h} | {left} | {rms * 1e6:.6f} | — | — |")
            else:
                rows.append(f"| {errors} | {h} | {left} | {rms * 1e6:.6f} | {rms / ref[0] - 1:+.1e} "
                            f"| {acc / ref[1] - 1:+.1e} |")
    return "\n".join(rows)


@functools.cache
def _paper_runs():
    """The long-term set at 5000 r/min on the paper-findings test's coarse LTCA (16 positions, 20 points) and on
    the case's (32, 40)."""
    from helixdyn.dynamics.run import run_dynamics
    from helixdyn.pipeline import run_ltca
    coarse = run_ltca(_case(), torques=(100, 200, 300, 400, 500, 600, 2500), errors="long", positions_per_mesh=16,
                      points_per_line=20)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return (run_dynamics(_case(), speed_rpm=SPEED, torques=list(TORQUES), ltca=coarse, error_estimate=False),
                _dynamics("long"))


def _amp(ds, torque, signal):
    from helixdyn.dynamics.spectrum import line_amplitude
    d = ds.sel(torque=torque)
    a = d.dte_spectrum.values if signal == "dte" else \
        d.acceleration_spectrum.sel(node=ds.attrs["reference_bearing_node"], direction="y").values
    fr, fm = ds.attrs["shaft_frequency_pinion_Hz"], ds.attrs["mesh_frequency_Hz"]
    return (lambda h, j=0: line_amplitude(d.frequency.values, a, h * fm + j * fr)), a


def _paper_figures(ds):
    out = {}
    for t in TORQUES:
        amp, a = _amp(ds, t, "dte")
        out[t, "shaft/next"] = amp(0, 1) / sorted(a[2:])[-1]
        out[t, "mesh/sideband"] = amp(1) / max(amp(1, j) for j in (-3, -2, -1, 1, 2, 3))
        out[t, "sb1"] = [amp(1, j) * 1e6 for j in (-1, 1)]
        out[t, "sb2"] = [amp(2, j) * 1e6 for j in (-1, 1)]
        acc, b = _amp(ds, t, "acc")
        out[t, "acc shaft"] = acc(0, 1)
        out[t, "acc shaft/largest"] = acc(0, 1) / b[1:].max()
        out[t, "mesh/side acc"] = sum(acc(h) for h in (1, 2, 3, 4)) / sum(acc(h, j) for h in (1, 2, 3, 4)
                                                                          for j in (-1, 1))
        d = ds.sel(torque=t)
        out[t, "top acc"] = [(str(lab), float(x)) for lab, x in zip(d.reference_acceleration_line_label.values[:3],
                                                                     d.reference_acceleration_line_amplitude.values)]
    return out


@table("paper-findings", slow=True)
def paper_findings():
    """docs/dynamics.md: the paper's section 4.2.3 statements against the model; coarse LTCA (16, 20), the case's
    (32, 40) in parentheses."""
    c, f = (_paper_figures(ds) for ds in _paper_runs())
    lo, hi = TORQUES
    sb1 = [x for t in TORQUES for x in c[t, "sb1"]]
    sb2 = [x for t in TORQUES for x in c[t, "sb2"]]
    top = c[lo, "top acc"]
    rows = ["| paper | model | holds |", "|---|---|---|",
            f"| DTE: the shaft-frequency line is the predominant component | f_r1 is the largest line at both torques, "
            f"{c[hi, 'shaft/next']:.1f}× (300 N m: {c[lo, 'shaft/next']:.0f}×) the next | yes |",
            f"| DTE: sidebands at both sides of f_m and its harmonics | f_m ± f_r1 {min(sb1):.2f}–{max(sb1):.2f} µm, "
            f"2f_m ± f_r1 {min(sb2):.2f}–{max(sb2):.2f} µm at both torques | yes |",
            f"| DTE at 300 N m: the mesh line is less than the (largest) sideband | analytic compliance: mesh line "
            f"{c[lo, 'mesh/sideband']:.2f}× ({f[lo, 'mesh/sideband']:.2f}×) the largest sideband; **FE compliance: "
            f"below 1 (slow test)** | no with the default analytic compliance (strict xfail); yes with FE compliance |",
            "| DTE at 2500 N m: the mesh line increases relative to the sidebands | ratio "
            f"{c[lo, 'mesh/sideband']:.2f} → {c[hi, 'mesh/sideband']:.1f} ({f[lo, 'mesh/sideband']:.2f} → "
            f"{f[hi, 'mesh/sideband']:.1f}) | yes |",
            f"| bearing 1 y: the shaft frequency is very weak | f_r1 line {c[lo, 'acc shaft']:.1e} m/s², "
            f"{c[lo, 'acc shaft/largest']:.0e} of the largest | yes |",
            "| bearing 1 y at 300 N m: the predominant component is a sideband | the largest lines are "
            + ", ".join(f"{lab} {x:.2f}" for lab, x in top) + f" m/s² ({f[lo, 'top acc'][0][0]} in the case's LTCA); "
            f"summed over h = 1–4 the mesh harmonics / sidebands h f_m ± f_r1 = {c[lo, 'mesh/side acc']:.2f} | yes |",
            f"| bearing 1 y at 2500 N m: mesh frequency and harmonics enhanced significantly | mesh harmonics / "
            f"sidebands {c[hi, 'mesh/side acc']:.1f} ({f[hi, 'mesh/side acc']:.1f}) | yes |"]
    return "\n".join(rows)
