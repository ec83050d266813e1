"""``helixdyn tolerance [CASE]``: Monte Carlo tolerance study, the LTCA of gear pairs drawn inside ISO 1328
tolerances; writes tolerance.nc, samples.csv, summary.csv, sensitivity.csv and figures."""
from __future__ import annotations

import math

from .common import (
    add_budget_arguments,
    add_case_argument,
    add_dask_arguments,
    add_out_argument,
    csv_text,
    jsonable,
    measured_gears,
    out_dir,
    print_table,
    run_output,
    torque_values,
)

#: the most --samples of one study (counted before any is drawn)
MAX_SAMPLES = 1_000_000
#: outputs printed and drawn, with their display unit: name -> (factor, unit label)
SHOWN = {"rms_dte": (1e6, "um"), "bearing_acceleration_rms_max": (1.0, "m/s^2"),
         "lste_peak_to_peak": (1e6, "um"), "lste_mesh_peak_to_peak": (1e6, "um"), "mesh_stiffness_mean": (1e-6, "N/um"),
         "lcme_peak_to_peak": (1e6, "um"), "face_load_factor": (1.0, "1"), "lste_non_mesh_rms": (1e6, "um")}


def register(sub) -> None:
    """Add the ``tolerance`` command to the subparsers."""
    from ..tolerance.sampling import DISTRIBUTIONS, KINDS
    p = sub.add_parser("tolerance", help="Monte Carlo tolerance study: LTCA of pairs drawn inside ISO 1328 "
                                         "tolerances",
                       description="Draws gear pairs that pass inspection to the ISO 1328-1:1995 tolerances of "
                                   "a grade (profile and helix slope and form, single and cumulative pitch, "
                                   "runout, misalignment), solves the LTCA of each and reports the spread of "
                                   "PPTE, mesh stiffness, LCME and face load factor with the share of each deviation. "
                                   "The case's own error sets are not used. See docs/tolerance.md.")
    add_case_argument(p)
    p.add_argument("--grade", type=int, default=6, metavar="Q", help="ISO 1328-1:1995 grade of both gears "
                                                                      "(default 6)")
    p.add_argument("--pinion-grade", type=int, metavar="Q", help="grade of the pinion (default: --grade)")
    p.add_argument("--wheel-grade", type=int, metavar="Q", help="grade of the wheel (default: --grade)")
    p.add_argument("--samples", type=int, default=100, metavar="N", help="drawn pairs (default 100)")
    p.add_argument("--seed", type=int, default=0, help="seed of the draws (default 0)")
    p.add_argument("--torque", nargs="+", metavar="T", help="output torques [N m] (default: the case's)")
    p.add_argument("--distribution", choices=DISTRIBUTIONS, default="uniform",
                   help="uniform inside each tolerance (default) or normal with the tolerance at 3 sigma")
    p.add_argument("--no-inspection", action="store_true",
                   help="keep every draw (default: only gears that meet f_pt, F_p, F_alpha and F_beta as ISO 1328 "
                        "evaluates them on the drawn flanks; the others are drawn again)")
    p.add_argument("--vary", nargs="+", metavar="KIND", choices=KINDS, default=None,
                   help=f"deviations that vary (default: all): {', '.join(KINDS)}")
    p.add_argument("--misalignment-um", nargs=2, type=float, metavar=("IN_PLANE", "OUT_OF_PLANE"),
                   default=(0.0, 0.0), help="bounds of f_Sigma_delta and f_Sigma_beta over the face width [um] "
                                            "(default 0 0: none)")
    p.add_argument("--measured", metavar="SET",
                   help="an error set of the case with a measured gear (docs/measurement.md): that gear keeps its "
                        "measured flanks in every sample and only the other gear is drawn (at its grade)")
    p.add_argument("--keep", choices=("pinion", "wheel"), default=None,
                   help="with --measured: the measured gear to keep (needed when both gears of SET are measured)")
    p.add_argument("--speed-rpm", nargs="+", type=float, metavar="S",
                   help="pinion speeds [r/min] at which each sample's steady-state dynamics is solved too (RMS "
                        "DTE, dynamic factor, RMS bearing accelerations; needs the case's [system] table)")
    p.add_argument("--positions", type=int, metavar="N", help="positions per mesh period (default: the case's)")
    p.add_argument("--points", type=int, metavar="N", help="points per full-width contact line")
    p.add_argument("--compliance", choices=("analytic", "fe"), help="global compliance model")
    add_dask_arguments(p, "one per core when the samples take more than 20 s in one process")
    p.add_argument("--no-figures", action="store_true", help="write the data files only")
    add_out_argument(p)
    add_budget_arguments(p)
    p.set_defaults(run=run)


def run_name(model, measured: str | None = None) -> str:
    """The run folder's name: ``tolerance-grade6`` (``tolerance-grade5-7`` for two grades,
    ``tolerance-measured-grade6`` against the measured gears of error set ``measured``)."""
    a = model.attrs()
    drawn = [a[f"{g}_grade"] for g in ("pinion", "wheel") if a[f"{g}_grade"] >= 0]
    grades = "-".join(str(q) for q in dict.fromkeys(drawn)) if drawn else "none"
    return f"tolerance-{measured + '-' if measured else ''}grade{grades}"


def run(args) -> int:
    """Run ``helixdyn tolerance`` with parsed arguments; returns the exit code. The steps: the inputs
    (`_inputs`: torques, model, tolerances, design), the checks of the counts, the study (`_solve`) and the
    files (`_write`)."""
    from ..case import load_case
    from ..dynamics.parallel import PRELOAD, prepare_workers
    # the workers' fork server imports the study's code on the other core while this process imports its own
    prepare_workers(args.workers, args.scheduler, PRELOAD["tolerance"])

    case = load_case(args.case)
    pair, torques, model, tolerances, design = _inputs(case, args)
    _check_counts(args)
    folder = out_dir(args, case, run_name(tolerances, args.measured))
    manifest = {"command": "tolerance", "case": case.name, "case_source": case.source, "samples": args.samples,
                "seed": args.seed, "torques_Nm": list(torques), "tolerances": tolerances.attrs(),
                "model": model.attrs(), "scheduler": args.scheduler, **measured_gears(case, design)}
    from ..budget import dynamics_cost, tolerance_cost
    estimate = tolerance_cost(pair, model, tolerances, len(torques), args.samples,
                              workers=args.workers or 2, design=design)
    if args.speed_rpm:  # each sample's response at the study's own excitation cycle (its harmonics grow with it)
        from ..tolerance.study import study_cycle
        periods = study_cycle(pair, tolerances, model, design)
        estimate = estimate + dynamics_cost(case, [0.0] * (args.samples * len(torques) * len(args.speed_rpm)),
                                            cycle_samples=periods * model.positions_per_mesh, mesh_periods=periods)
    with run_output(folder, args, manifest, estimate) as out:
        study = _solve(case, args, pair, torques, model, tolerances, design)
        names = _write(out, study, args, case)
    print(f"results written to {folder}/ (tolerance.nc, samples.csv, summary.csv"
          + (f", {', '.join(names)}" if names else "") + ")")
    return 0


def _inputs(case, args):
    """``(pair, torques, model, tolerances, design)`` of the options, each checked (errors name the option)."""
    from ..errors import InputError, renamed
    from ..gear.deviations import ErrorSet
    from ..tolerance import ToleranceModel

    overrides = {key: getattr(args, name) for name, key in (("positions", "positions_per_mesh"),
                                                             ("points", "points_per_line"),
                                                             ("compliance", "compliance"))
                 if getattr(args, name) is not None}
    with renamed({"positions_per_mesh": "--positions", "points_per_line": "--points"}):
        pair, _, torques, model = case.ltca_inputs(torques=torque_values(args.torque), errors=ErrorSet(),
                                                   **overrides)
    pinion = args.grade if args.pinion_grade is None else args.pinion_grade
    wheel = args.grade if args.wheel_grade is None else args.wheel_grade
    for value, flag in ((pinion, "--pinion-grade" if args.pinion_grade is not None else "--grade"),
                        (wheel, "--wheel-grade" if args.wheel_grade is not None else "--grade")):
        if not 0 <= value <= 12:
            raise InputError(flag, f"ISO 1328-1:1995 grade must be 0..12, got {value}")
    for value in args.misalignment_um:
        if not (math.isfinite(value) and value >= 0):
            raise InputError("--misalignment-um", f"bounds must be >= 0 um, got {value:g}")
    mis = [x * 1e-6 for x in args.misalignment_um]
    vary = tuple(args.vary) if args.vary else None
    if vary is None:
        from ..tolerance.sampling import KINDS
        vary = tuple(k for k in KINDS if k != "misalignment" or any(mis))
    elif "misalignment" in vary and not any(mis):
        raise InputError("--misalignment-um", "give the bounds of the misalignment to vary it (e.g. "
                                             "--misalignment-um 10 10), got 0 0")
    flags = {"in_plane_misalignment": "--misalignment-um", "out_of_plane_misalignment": "--misalignment-um",
             "vary": "--vary", "distribution": "--distribution", "speeds_rpm": "--speed-rpm"}
    with renamed(flags):
        tolerances = ToleranceModel.from_grades(pair, pinion, wheel, distribution=args.distribution, vary=vary,
                                                in_plane_misalignment=mis[0], out_of_plane_misalignment=mis[1],
                                                inspect=not args.no_inspection)
    design = ErrorSet(name="design", pinion=case.modifications["pinion"], wheel=case.modifications["wheel"])
    if args.measured:
        design, tolerances = _measured(case, args.measured, args.keep, tolerances)
    elif args.keep:
        raise InputError("--keep", "names the measured gear of --measured SET; give --measured too")
    return pair, torques, model, tolerances, design


def _check_counts(args) -> None:
    """--samples, --seed, --workers and --speed-rpm in range (a one-line `InputError` naming the option)."""
    from ..errors import InputError
    if not 1 <= args.samples <= MAX_SAMPLES:
        raise InputError("--samples", f"must be a whole number 1 .. {MAX_SAMPLES}, got {args.samples}")
    if not 0 <= args.seed < 2**63:
        raise InputError("--seed", f"must be a whole number 0 .. 2**63 - 1, got {args.seed}")
    if args.workers is not None and not 1 <= args.workers <= 256:
        raise InputError("--workers", f"must be 1 .. 256, got {args.workers}")
    if args.speed_rpm:
        from ..errors import positive_values
        positive_values("--speed-rpm", args.speed_rpm, "r/min", "speeds")


def _solve(case, args, pair, torques, model, tolerances, design):
    """The tolerance study of the options, with its announcements and a progress bar."""
    import warnings

    from ..errors import InputError
    from ..gear.load import load_warnings
    from ..tolerance import run_tolerance_study
    from .progress import progress_bar
    for message in load_warnings(pair, torques):
        warnings.warn(message, stacklevel=1)
    from ..tolerance.study import study_cycle
    periods = study_cycle(pair, tolerances, model, design)
    print(f"helixdyn tolerance: {periods} mesh period(s) x {model.positions_per_mesh} positions per sample; "
          f"building the contact grid and solving the first sample for the estimate ...", flush=True)

    def announce(e):
        workers = e["workers"]
        on = "a Dask scheduler" if workers == "scheduler" else \
            f"{workers} process{'es' if workers != 1 else ''}"
        print(f"helixdyn tolerance: {e['samples']} samples x {len(torques)} torque(s), "
              f"{e['positions']} positions each ({e['mesh_periods']} mesh periods); "
              f"{e['seconds_per_sample']:.2f} s per sample, about {e['seconds']:.0f} s on {on}", flush=True)

    try:
        with progress_bar("tolerance", unit="sample") as bar:
            study = run_tolerance_study(case, tolerances, torques, args.samples, model=model, seed=args.seed,
                                        workers="auto" if args.workers is None else args.workers,
                                        scheduler=args.scheduler, progress=bar, announce=announce,
                                        design=design,
                                        speeds_rpm=args.speed_rpm)
    except InputError as exc:
        if exc.field in ("workers", "scheduler", "speeds_rpm", "speed_rpm"):
            flag = "--speed-rpm" if exc.field.startswith("speed") else f"--{exc.field}"
            raise InputError(flag, str(exc).split(": ", 1)[-1]) from None
        raise
    return study


def _write(out, study, args, case) -> list[str]:
    """Print the study's tables and write its files into the run folder; returns the names beyond the three
    tables."""
    ds = study.dataset
    ds.attrs["case"] = case.name
    ds.attrs["citation"] = case.citation or ""
    rows = study.summary()
    interval = study.sensitivity_interval() if args.samples >= 4 and study.features() else None
    _print(study, rows, interval)
    if "face_load_factor" in ds:
        from ..tolerance.face_load import explain_face_load
        print("\n".join(explain_face_load(study, case.pair, interval)))
    out.manifest["mesh_periods"] = int(ds.attrs["mesh_periods"])
    out.manifest["workers"] = jsonable(ds.attrs["workers"])
    out.write_dataset(ds, "tolerance.nc")
    out.write_text("samples.csv", study.to_pandas().to_csv(index=False, float_format="%.6g"))
    out.write_text("summary.csv", csv_text(rows))
    names = []
    if interval is not None:
        table = interval[["share", "share_low", "share_high"]].to_dataframe().reset_index()
        table = table.rename(columns={"share": "variance_share", "share_low": f"low_{interval.level:.0%}",
                                      "share_high": f"high_{interval.level:.0%}"})
        stable = interval.stable_samples.to_dataframe().reset_index()
        out.write_text("sensitivity.csv", table.merge(stable, on=["output", "torque"])
                       .to_csv(index=False, float_format="%.4f"))
        names.append("sensitivity.csv")
    if not args.no_figures:
        from .common import write_figures
        shown = ("lste_peak_to_peak", "lste_mesh_peak_to_peak", "face_load_factor") + \
            (("rms_dte",) if args.speed_rpm else ())
        figs = [(f"{name}.png", study.plot(name)) for name in shown]
        names += write_figures(out, figs)
    return names


def _measured(case, name: str, keep: str | None, tolerances):
    """(design, tolerances) against the measured gear of error set `name` (`keep`, or its only one): it keeps its
    flanks (zero tolerances), the other gear is drawn from its modifications."""
    from dataclasses import replace

    from ..errors import InputError, renamed
    from ..tolerance import GearTolerances
    with renamed({"errors": "--measured"}):
        es = case.errors(name)
    measured = [g for g in ("pinion", "wheel") if getattr(es, g).flanks is not None]
    if not measured:
        raise InputError("--measured", f"error set {name!r} has no measured gear (a [errors.{name}.pinion|wheel]"
                                      ".measurement table)")
    if keep is None and len(measured) == 2:
        raise InputError("--keep", f"both gears of error set {name!r} are measured: say which one to keep (--keep "
                                  "pinion or --keep wheel); the other is drawn")
    keep = keep or measured[0]
    if keep not in measured:
        raise InputError("--keep", f"the {keep} of error set {name!r} is not measured (measured: {measured[0]})")
    drawn = "wheel" if keep == "pinion" else "pinion"
    design = replace(es, name=f"{name} (measured {keep})", **{drawn: case.modifications[drawn]})
    return design, replace(tolerances, **{keep: GearTolerances()})


def _print(study, rows, interval=None) -> None:
    import numpy as np

    ds = study.dataset
    a = ds.attrs
    grades = "/".join(str(a[f"{g}_grade"]) if a[f"{g}_grade"] >= 0 else "measured" for g in ("pinion", "wheel"))
    print(f"helixdyn tolerance — case {a['case']}, grades {grades} "
          f"({a['distribution']}), varied: {a['vary']}; {a['samples']} samples solved in {a['solve_seconds']:.1f} s")
    drawn = [g for g in ("pinion", "wheel") if a[f"{g}_grade"] >= 0 or a[f"{g}_single_pitch_um"] > 0]
    if a["inspect"]:
        rates = " and ".join(f"{100 * a[f'{g}_inspection_pass_rate']:.0f} % of the drawn {g}s" for g in drawn)
        print(f"inspection: {rates} met f_pt, F_p, F_alpha, F_beta")
    if len(drawn) == 1:
        kept = "wheel" if drawn[0] == "pinion" else "pinion"
        print(f"the {kept} is the measured one in every sample; 'error-free' is the measured {kept} with an "
              f"error-free {drawn[0]}")
    table = []
    for r in rows:
        if r["output"] not in SHOWN:
            continue
        f, unit = SHOWN[r["output"]]
        at = f" at {r['speed [rpm]']:g} rpm" if r["speed [rpm]"] != "" else ""
        table.append({"torque [N m]": f"{r['torque [N m]']:g}", "output": f"{r['output']}{at} [{unit}]",
                      "error-free": r["error-free"] * f, "mean": r["mean"] * f, "p5": r["p5"] * f,
                      "p50": r["p50"] * f, "p95": r["p95"] * f, "max": r["max"] * f})
    print_table(table)
    if interval is not None:
        t0 = float(ds.torque.values[0])
        d = interval.sel(output="lste_peak_to_peak", torque=t0)
        top = d.share.to_series().sort_values(ascending=False)
        top = top[top > 0].head(4)
        if len(top):
            print(f"largest shares of the PPTE variance at {t0:g} N m ({interval.level:.0%} bootstrap intervals): "
                  + ", ".join(f"{k.replace('_', ' ')} {v:.2f} ({float(d.share_low.sel(input=k)):.2f}-"
                              f"{float(d.share_high.sel(input=k)):.2f})" for k, v in top.items()))
            need = float(d.stable_samples)
            n = interval.samples
            if all(float(d.share_low.sel(input=k)) <= 0 for k in top.index):
                print("  no drawn value stands out alone: every interval reaches 0 (the variance comes from many "
                      "deviations together or from their interactions)")
            verdict = "stable" if need <= n else (
                f"not stable: about {need:.0f} samples would make it so" if np.isfinite(need)
                else "not stable: two leading shares are equal")
            print(f"ranking of the three largest shares with {n} samples: {verdict} (--samples)")
