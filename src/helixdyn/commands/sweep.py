"""``helixdyn sweep [CASE]``: steady-state response over pinion speed × output torque (paper Fig. 8)."""
from __future__ import annotations

from .common import (
    WORKERS_DEFAULT,
    add_budget_arguments,
    add_case_argument,
    add_dask_arguments,
    add_out_argument,
    auto_workers,
    csv_text,
    jsonable,
    measured_gears,
    out_dir,
    print_table,
    run_output,
    torque_values,
    write_figures,
)

#: the most --workers of a local cluster (four per core of a large machine)
MAX_WORKERS = 256


def register(sub) -> None:
    """Add the ``sweep`` command to the subparsers."""
    p = sub.add_parser("sweep", help="RMS DTE and more over speed x torque, predicted resonances (paper Fig. 8)",
                       description="Periodic steady state of the gear-shaft-bearing system on a grid of pinion "
                                   "speeds and output torques: RMS and peak-to-peak DTE, dynamic factor, RMS "
                                   "bearing accelerations, max mesh force, contact-loss fraction; resonance speeds "
                                   "predicted from the modes with the mesh stiffness of each torque. Writes "
                                   "sweep.nc, a Fig. 8-style plot and an interference (Campbell-type) diagram.")
    add_case_argument(p)
    p.add_argument("--errors", metavar="SET",
                   help="error set of the LTCA (default: the case's [dynamics] sweep_errors, else [ltca] errors)")
    p.add_argument("--speed-rpm", metavar="A:B:STEP",
                   help="pinion speeds from A to B by STEP [r/min] (default: the case's [dynamics] "
                        "sweep_speed_rpm, else 1000:10000:25)")
    p.add_argument("--torque", nargs="+", metavar="T",
                   help="output torques [N m] (default: the case's [dynamics] sweep_torques_Nm, else the LTCA "
                        "torques of the error set)")
    p.add_argument("--mesh", choices=("linear", "nonlinear"), default="linear",
                   help="linear time-varying mesh (harmonic balance, default) or nonlinear mesh with contact "
                        "loss (time integration, up- and down-sweeps)")
    p.add_argument("--mesh-stiffness", choices=("secant", "tangent"), default="secant",
                   help="linear mesh: the paper's secant k_m, e_m (default) or the tangent k_t = dW/d(delta) of "
                        "the LTCA force-approach relation at the load, the linearisation of the nonlinear mesh")
    add_dask_arguments(p, WORKERS_DEFAULT)
    p.add_argument("--no-error-estimate", action="store_true",
                   help="skip the numerical error estimates (the sweep then takes about half as long)")
    p.add_argument("--no-figures", action="store_true", help="write sweep.nc only")
    add_out_argument(p)
    add_budget_arguments(p)
    p.set_defaults(run=run)


def parse_speed_range(text):
    """``A:B:STEP`` (or a single speed ``A``) → array of pinion speeds [r/min]; InputError naming --speed-rpm."""
    from ..dynamics.sweep import speed_grid
    from ..errors import InputError
    parts = str(text).split(":")
    try:
        values = [float(x) for x in parts]
    except ValueError:
        raise InputError("--speed-rpm", f"{text!r} is not A:B:STEP in r/min (e.g. 1000:10000:25)") from None
    if len(values) == 1:
        values = [values[0], values[0], 1.0]
    if len(values) != 3:
        raise InputError("--speed-rpm", f"{text!r} is not A:B:STEP in r/min (e.g. 1000:10000:25)")
    try:
        return speed_grid(*values)
    except InputError as exc:
        raise InputError("--speed-rpm", str(exc).split(": ", 1)[-1]) from None


def run_name(errors: str, mesh: str, mesh_stiffness: str = "secant") -> str:
    """The run folder's name: what it holds (``sweep-short-linear``, ``sweep-short-linear-tangent``,
    ``sweep-long-nonlinear``)."""
    return f"sweep-{errors}-{mesh}" + ("-tangent" if mesh == "linear" and mesh_stiffness == "tangent" else "")


def run(args) -> int:
    """Run ``helixdyn sweep`` with parsed arguments; returns the exit code."""
    from ..dynamics.parallel import PRELOAD, prepare_workers
    # the workers' fork server imports the sweep's code on the other core while this process imports its own
    prepare_workers(args.workers, args.scheduler, PRELOAD["nonlinear" if args.mesh == "nonlinear" else "sweep"])
    from ..case import load_case
    from ..dynamics.sweep import run_sweep, speed_grid
    from ..errors import InputError, renamed
    from ..run_defaults import choose_errors, choose_speeds, choose_torques, describe_choices, torque_text
    from .progress import progress_bar

    given_speeds = parse_speed_range(args.speed_rpm) if args.speed_rpm is not None else None
    given_torques = torque_values(args.torque)
    if args.workers is not None and not 1 <= args.workers <= MAX_WORKERS:
        raise InputError("--workers", f"must be 1 .. {MAX_WORKERS} (a local cluster beyond the cores only "
                                     f"competes for them), got {args.workers}")
    case = load_case(args.case)
    with renamed({"errors": "--errors"}):
        errors, why_errors = choose_errors(case, args.errors, sweep=True)  # validates the name before any work
    torques, why_torques = choose_torques(case, errors, given_torques, sweep=True)
    torques = list(torques)
    if given_speeds is None:
        grid, why_speeds = choose_speeds(case, None)
        speeds = speed_grid(*grid)
    else:
        speeds, why_speeds = given_speeds, "given"
    chosen = describe_choices("sweep", {
        "errors": (errors, why_errors), "torques": (torque_text(torques), why_torques),
        "speeds": (f"{speeds[0]:g}..{speeds[-1]:g} r/min ({speeds.size} points)", why_speeds)})
    from ..budget import sweep_cost
    from .common import excitation_cycle
    periods, samples = excitation_cycle(case, torques, errors)
    cycle = {"cycle_samples": samples, "mesh_periods": periods}
    workers = args.workers if args.workers is not None else auto_workers(
        sweep_cost(case, speeds.size, len(torques), args.mesh, 1, **cycle).seconds)
    if args.workers is None:  # chosen now: the server starts while the LTCA runs
        prepare_workers(workers, args.scheduler, PRELOAD["nonlinear" if args.mesh == "nonlinear" else "sweep"])
    folder = out_dir(args, case, run_name(errors, args.mesh, args.mesh_stiffness))
    manifest = {"command": "sweep", "case": case.name, "case_source": case.source, "errors": errors,
                "mesh": args.mesh, "mesh_stiffness": args.mesh_stiffness,
                "speed_rpm": {"start": float(speeds[0]), "stop": float(speeds[-1]), "count": int(speeds.size)},
                "torques_Nm": torques, "workers": workers, "scheduler": args.scheduler,
                "chosen_from_case": chosen, **measured_gears(case, errors)}
    from .common import ltca_estimate
    estimate = ltca_estimate(case, torques, errors) + sweep_cost(case, speeds.size, len(torques), args.mesh, workers,
                                                                 error_estimate=not args.no_error_estimate, **cycle)
    with run_output(folder, args, manifest, estimate, chosen) as out:  # checked and locked before the sweep
        import warnings

        from ..gear.load import load_warnings
        for message in load_warnings(case.pair, torques):
            warnings.warn(message, stacklevel=1)
        try:
            with progress_bar(f"sweep {_count(len(torques), 'torque')} x {_count(speeds.size, 'speed')}",
                              unit="task") as bar:
                ds = run_sweep(case, speeds, torques, errors=errors, mesh=args.mesh, workers=workers,
                               scheduler=args.scheduler, progress=bar, mesh_stiffness=args.mesh_stiffness,
                               error_estimate=not args.no_error_estimate)
        except InputError as exc:
            if exc.field in ("speed_rpm", "torque", "workers", "scheduler", "mesh", "mesh_stiffness"):
                raise InputError(f"--{exc.field.replace('_', '-')}", str(exc).split(": ", 1)[-1]) from None
            raise
        rows = peak_rows(ds)
        print_report(ds, rows)
        out.manifest["model"] = jsonable({k: v for k, v in ds.attrs.items() if k not in _NOT_MODEL})
        out.write_dataset(ds, "sweep.nc")
        names = []
        if not args.no_figures:
            from ..figures.sweep import figures
            names = write_figures(out, figures(ds))
        if rows:
            out.write_text("peaks.csv", csv_text(rows))
    print(f"results written to {folder}/ (sweep.nc" + (", peaks.csv" if rows else "")
          + (f", {', '.join(names)}" if names else "") + ")")
    return 0


#: dataset attributes that describe the file or the run's timing rather than a model choice
_NOT_MODEL = ("title", "software", "citation", "solve_seconds", "setup_seconds", "ltca_seconds", "run_seconds",
              "case")


def peak_rows(ds) -> list[dict]:
    """Peaks of the RMS DTE per torque — and per branch of a nonlinear sweep (``up``, ``down``), labelled — with
    their estimated numerical errors (`resonance.peaks_with_errors`; ``!`` above 5 %), the nearest predicted
    resonance speed with its error, and for the nonlinear mesh whether the response at the peak is periodic."""
    import numpy as np

    from ..dynamics.accuracy import THRESHOLD
    from ..dynamics.resonance import peaks_with_errors
    rows = []
    branches = list(ds.sweep.values) if "sweep" in ds.dims else [None]
    for t in ds.torque.values:
        for branch in branches:
            d = ds.sel(torque=t) if branch is None else ds.sel(torque=t, sweep=branch)
            coarse = [d.rms_dte_coarse.sel(coarse=c).values for c in d.coarse.values] if "rms_dte_coarse" in d else []
            x, y, ex, ey = peaks_with_errors(ds.speed.values, d.rms_dte.values, coarse)
            pred = d.resonance_speed.values.ravel() if "resonance_speed" in d else np.array([])
            perr = d.resonance_speed_error.values.ravel() if "resonance_speed_error" in d else np.full(pred.shape,
                                                                                                      np.nan)
            keep = np.isfinite(pred)
            pred, perr = pred[keep], perr[keep]
            for s, h, es, eh in zip(x, y, ex, ey):
                row = {"torque [N m]": float(t)}
                if branch is not None:
                    row["sweep"] = str(branch)
                row.update({"peak speed [rpm]": float(s), "error [rpm]": float(es), "RMS DTE [um]": float(h) * 1e6,
                            "RMS DTE error [um]": float(eh) * 1e6})
                if pred.size:
                    j = int(np.argmin(np.abs(pred - s)))
                    row.update({"predicted [rpm]": float(pred[j]), "predicted error [rpm]": float(perr[j]),
                                "deviation [%]": float(100 * (s - pred[j]) / pred[j])})
                if "response_periods" in d:
                    k = int(np.argmin(np.abs(ds.speed.values - s)))
                    periods = int(d.response_periods.values[k])
                    row["response"] = "not periodic" if periods == 0 else (
                        "periodic" if periods == 1 else f"period {periods}")
                flagged = not (np.isfinite(es) and np.isfinite(eh) and eh <= THRESHOLD * h)
                row["flag"] = "!" if flagged else ""
                rows.append(row)
    return rows


def print_report(ds, rows) -> None:
    """Print the sweep's summary line, the resonance criterion and the table of RMS DTE peaks (`peak_rows`)."""
    a = ds.attrs
    print(f"helixdyn sweep — case {a['case']}, errors {a['error_set']}, mesh {a['mesh_model']}"
          + (f" ({a['mesh_stiffness_model']} stiffness)" if a.get("mesh_stiffness_model") else "") + ", "
          f"{_count(ds.torque.size, 'torque')} x {_count(ds.speed.size, 'speed')} "
          f"({float(ds.speed[0]):g}..{float(ds.speed[-1]):g} r/min); "
          f"solve {a.get('solve_seconds', float('nan')):.1f} s on {_workers(a.get('workers'))}")
    if "resonance_speed" in ds:
        print(f"predicted resonances: order h of f_m meets a mode with mesh strain-energy share >= "
              f"{a.get('mesh_energy_threshold', 0):g}")
    if "predicted_peak_speed" in ds:
        from ..dynamics.peak_prediction import PREDICTION_CLAIM
        print(f"predicted peaks (predicted_peak_* in sweep.nc, the mean system's response): {PREDICTION_CLAIM}")
    if "error_flagged" in ds:
        print(f"errors: estimated numerical errors ({a['error_estimate_parts']} halved); ! = RMS DTE error above "
              f"{a['error_threshold']:.0%}; {int(ds.error_flagged.sum())} of {ds.error_flagged.size} points have a "
              f"headline figure above it (error_flagged in sweep.nc)")
    if "response_periods" in ds:
        off = int((ds.response_periods == 0).sum())
        print(f"{off} of {ds.response_periods.size} points not periodic within {a.get('max_periods', '?')} periods "
              "(response_periods = 0: the last period's statistics; marked x in the figure)")
    if rows:
        print_table(rows)
    else:
        print("no peaks of the RMS DTE in the speed range")


def _count(n: int, noun: str) -> str:
    """'1 torque', '7 torques'."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _workers(count) -> str:
    """'2 worker(s)'; a scheduler's unknown count (-1, 0): 'the Dask scheduler's workers'."""
    return f"{count} worker(s)" if isinstance(count, int) and count > 0 else "the Dask scheduler's workers"
