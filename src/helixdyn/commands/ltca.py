"""``helixdyn ltca [CASE]``: loaded tooth contact analysis; writes ltca.nc and figures."""
from __future__ import annotations

import argparse
import sys

from .common import (
    add_budget_arguments,
    add_case_argument,
    add_out_argument,
    csv_text,
    format_torque,
    measured_gears,
    out_dir,
    print_table,
    run_output,
    torque_values,
)

#: the laws of ``--local-contact`` (`helixdyn.contact.local.LAWS`, not imported: the parser stays light)
LOCAL_CONTACT_LAWS = ("palmgren", "weber", "lundberg")


def register(sub) -> None:
    """Add the ``ltca`` command to the subparsers."""
    p = sub.add_parser("ltca", help="loaded tooth contact analysis: TVMS, LSTE, LCME over the mesh cycle",
                       description="Loaded tooth contact analysis of the case's gear pair: TVMS k_m (Eq. 2), LSTE, "
                                   "LCME e_m (Eq. 6) and contact pattern per torque and position. Writes ltca.nc "
                                   "and PNG figures into the output folder.")
    add_case_argument(p)
    p.add_argument("--torque", nargs="+", metavar="T", help="output torques [N m]")
    p.add_argument("--errors", metavar="SET", help="error set: none, short, long or any set of the case")
    p.add_argument("--compliance", choices=("analytic", "fe"), help="global compliance model")
    p.add_argument("--local-contact", choices=LOCAL_CONTACT_LAWS, metavar="LAW",
                   help="local contact law: palmgren, weber or lundberg (default: the case's ltca.local_contact; "
                        "docs/ltca.md recommends weber with --compliance fe)")
    p.add_argument("--positions", type=int, metavar="N", help="positions per mesh period")
    p.add_argument("--points", type=int, metavar="N", help="points per full-width contact line")
    p.add_argument("--cycle", metavar="CYCLE",
                   help="span of the analysis: auto (period of the tooth-dependent errors), mesh (one mesh period), "
                        "hunting (lcm of the tooth numbers) or N mesh periods; see docs/ltca.md")
    p.add_argument("--system-deflection", action=argparse.BooleanOptionalAction, default=None,
                   help="couple the LTCA to the deflection of the case's [system] model (shafts, bearings, gear "
                        "bodies), iterated to consistency; --no-system-deflection: the paper's model (default: "
                        "ltca.system_deflection of the case; see docs/deflection.md)")
    p.add_argument("--fields", choices=("all", "mesh"), default="all",
                   help="all: every field, the per-contact-point ones (load, separation, roll distances) in single "
                        "precision and compressed (default); mesh: the mesh quantities only (k_m, LSTE, LCME, face "
                        "load, ...), a file of a few MB also over a long hunting cycle")
    p.add_argument("--no-figures", action="store_true", help="write ltca.nc only")
    add_out_argument(p)
    add_budget_arguments(p)
    p.set_defaults(run=run)


def run_name(errors: str, model, coupled: bool = False) -> str:
    """The run folder's name: what it holds (``ltca-short-analytic``, ``ltca-none-fe-coarse``,
    ``ltca-grade6-analytic-coupled``, ...)."""
    parts = ["ltca", errors, model.compliance]
    if model.compliance == "fe" and model.fe_resolution != "default":
        parts.append(model.fe_resolution)
    if model.local_contact != "palmgren":
        parts.append(model.local_contact)
    if str(model.cycle) != "auto":
        parts.append(f"cycle-{model.cycle}")
    if coupled:
        parts.append("coupled")
    return "-".join(str(p) for p in parts)


def run(args) -> int:
    """Run ``helixdyn ltca`` with parsed arguments; returns the exit code."""
    from ..budget import ltca_cost
    from .render import FigureJobs

    case, pair, errors, torques, model = _inputs(args)  # every input error, before any process starts
    coupled = case.ltca.system_deflection
    folder = out_dir(args, case, run_name(errors.name, model, coupled))
    with run_output(folder, args, {"command": "ltca", "case": case.name, "case_source": case.source,
                                   "errors": errors.name, "torques_Nm": list(torques), "fields": args.fields,
                                   "model": model.attrs(), "system_deflection": coupled,
                                   **measured_gears(case, errors)},
                    estimate=ltca_cost(pair, errors, torques, model),
                    note=file_note(pair, errors, torques, model, args.fields)) as out:
        # the folder is claimed and the budget checked (--estimate has stopped above): the figure worker forks
        # now, before the LTCA's heavy imports (xarray, scipy), which its import of matplotlib overlaps
        with FigureJobs(enabled=not args.no_figures) as figures:
            # xarray first (the worker, forked without it, imports matplotlib meanwhile): imported after scipy
            # and the LTCA's set-up instead, as the LTCA's first use would, the process took ~7700 more page
            # faults (getrusage ru_minflt) and ~0.05 s more CPU, with or without figures
            import xarray  # noqa: F401
            _run(args, out, figures, case, pair, errors, torques, model)
    print(f"results written to {folder}/ (ltca.nc, summary.csv{'' if args.no_figures else ', figures'})")
    return 0


def _inputs(args):
    """(case, pair, errors, torques, model) of the command line; an `InputError` naming the option for a bad one
    (light imports only: no LTCA solver, no scipy)."""
    from ..case import load_case
    from ..errors import renamed

    case = load_case(args.case)
    overrides = _model_overrides(args)
    torques = torque_values(args.torque)
    errors = case.errors(args.errors)  # validates the name before any work
    if args.system_deflection is not None:
        with renamed({"system_deflection": "--system-deflection"}):
            case = case.with_settings(system_deflection=args.system_deflection)
    with renamed({"positions_per_mesh": "--positions", "points_per_line": "--points", "cycle": "--cycle"}):
        pair, errors, torques, model = case.ltca_inputs(torques=torques, errors=errors, **overrides)
    return case, pair, errors, torques, model


def _run(args, out, figures, case, pair, errors, torques, model) -> None:
    """The LTCA and its files, in the claimed output folder `out`: figures go to the worker of `figures`."""
    from ..contact.ltca import describe_estimate, estimate_ltca, summarize
    from ..gear.load import load_warnings
    from ..pipeline import run_ltca
    from .progress import progress_bar

    coupled = case.ltca.system_deflection
    for message in load_warnings(pair, torques):
        print(f"helixdyn ltca: warning: {message}", file=sys.stderr)
    if model.compliance == "fe":
        _fe_tables(pair, model.fe_resolution, model.gear_body == "elastic")
    if not coupled:
        from ..contact.short_cycle import describe_check, short_cycle_check
        check = short_cycle_check(pair, errors, torques, model)
        if check is not None:
            print(f"helixdyn ltca: warning: {describe_check(check, torques)}", file=sys.stderr, flush=True)
            out.manifest["short_cycle_mean_stiffness_change"] = [float(c) for c in check["change"]]
    # the cost first (a long hunting cycle must not start silently), also when stdout is not a terminal
    estimate = estimate_ltca(case, torques=torques, errors=errors, model=model)
    if coupled:  # about two to three LTCA solves per torque (docs/deflection.md, Cost)
        estimate["seconds"] *= COUPLED_COST
    print(describe_estimate(estimate) + ("; coupled to the system's deflection" if coupled else ""), flush=True)
    with progress_bar("ltca", unit="position") as bar:
        ds = run_ltca(case, torques=torques, errors=errors, model=model, progress=bar)
    rows = summarize(ds)
    periods = ds.attrs["mesh_periods"]
    print(f"helixdyn ltca — case {case.name}, errors {errors.name}, compliance {ds.attrs['compliance']}, "
          f"{ds.pinion_angle.size} positions ({periods} mesh period{'' if periods == 1 else 's'}) x "
          f"{ds.torque.size} torque{'' if ds.torque.size == 1 else 's'}, "
          f"solved in {ds.attrs['solve_seconds']:.2f} s")
    print("mesh quantities along the contact normal (k_m transverse = k_m cos^2(beta_b))")
    print_table(rows, formats={"torque [N m]": format_torque, "iterations": lambda v: f"{int(v)}"})
    out.manifest["mesh_periods"] = periods
    out.manifest["positions"] = int(ds.pinion_angle.size)
    if coupled:
        out.manifest["coupling"] = coupling_manifest(ds)
        print(f"coupled to the system's deflection: {', '.join(str(int(i)) for i in ds.coupling_iterations)} "
              f"LTCA iterations per torque (tolerance {ds.attrs['coupling_tolerance_m'] * 1e6:g} um); "
              f"ISO 6336-1 method C: {ds.attrs['iso_method_c']}")
    if figures.enabled:  # --no-figures: not even the figures' arrays
        _submit_figures(figures, out, ds, coupled)
    figures.start()  # drawn while the dataset is written
    from ..ltca_file import compact_encoding, select_fields
    stored = select_fields(ds, args.fields)
    out.write_dataset(stored, "ltca.nc", compact_encoding(stored))
    out.write_text("summary.csv", csv_text(rows))
    figures.wait()


def file_note(pair, errors, torques, model, fields: str) -> str:
    """'ltca.nc: ~12 MB (...)': the file's expected size (`helixdyn.ltca_file.file_bytes`), with the estimate."""
    from ..contact.grid import contact_grid, positions
    from ..contact.model import cycle_mesh_periods
    from ..ltca_file import file_bytes, format_bytes
    periods = cycle_mesh_periods(pair, errors, model.cycle)
    lines = contact_grid(pair, positions(pair, model.positions_per_mesh, 1)[:1], model.points_per_line).shape[1]
    n = model.positions_per_mesh * periods
    size = {f: file_bytes(n, lines, model.points_per_line, len(torques), f) for f in ("all", "mesh")}
    if fields == "mesh":
        return f"ltca.nc: ~{format_bytes(size['mesh'])} (mesh quantities only, --fields mesh)"
    return (f"ltca.nc: ~{format_bytes(size['all'])} (per-contact-point fields in single precision, compressed; "
            f"--fields mesh leaves them out: ~{format_bytes(size['mesh'])})")


#: the coupled LTCA's cost over the uncoupled one's, for the estimate (bench/bench_deflection.py: 1.7-2.1)
COUPLED_COST = 2.5


def coupling_manifest(ds) -> dict:
    """What run.json records of the coupling: settings, and per torque the iterations, the misalignment from
    the system [µm] and the face load factors."""
    def per_torque(name, scale=1.0):
        return [float(v) * scale for v in ds[name].values]
    return {"tolerance_um": ds.attrs["coupling_tolerance_m"] * 1e6,
            "face_load_factor_tolerance": ds.attrs["coupling_face_load_factor_tolerance"],
            "max_iterations": ds.attrs["coupling_max_iterations"],
            "iterations": [int(v) for v in ds.coupling_iterations.values],
            "misalignment_um": per_torque("system_misalignment", 1e6),
            "misalignment_history_um": [[float(v) * 1e6 for v in row if v == v]
                                        for row in ds.coupling_misalignment.values],
            "face_load_factor": per_torque("face_load_factor"),
            "face_load_factor_uncoupled": per_torque("face_load_factor_uncoupled"),
            "face_load_factor_iso": per_torque("face_load_factor_iso"),
            "face_load_factor_iso_c": per_torque("face_load_factor_iso_c"),
            "iso_method_c": ds.attrs["iso_method_c"]}


def _model_overrides(args) -> dict:
    """The LTCA model settings given on the command line (positions, points, compliance, local contact, cycle)."""
    overrides = {}
    for name, key in (("positions", "positions_per_mesh"), ("points", "points_per_line")):
        if getattr(args, name) is not None:
            overrides[key] = getattr(args, name)
    for name in ("compliance", "local_contact", "cycle"):
        if getattr(args, name):
            overrides[name] = getattr(args, name)
    return overrides


def _submit_figures(figures, out, ds, coupled: bool) -> None:
    """Queue the LTCA's figures, the costliest first: the two drawing processes take the next one when free, so
    they finish together. Each gets the plain arrays of what it draws (`helixdyn.figures.ltca.curve_arrays`, ...):
    the worker, forked before xarray is imported, never imports it (the data pickle as numpy arrays)."""
    from ..figures.contact_pattern import pattern_arrays
    from ..figures.ltca import curve_arrays, face_load_arrays, separation_arrays
    from .render import DPI

    # pictures drawn with one panel axes (`draw_pattern_picture`): the same pixels as plot_contact_pattern's
    pattern = "contact_pattern.draw_pattern_picture"
    figures.submit(out, "contact_pattern.png", pattern, pattern_arrays(ds), dpi=DPI)
    if coupled:
        figures.submit(out, "contact_pattern_uncoupled.png", pattern,
                       pattern_arrays(ds, variable="load_intensity_uncoupled"), dpi=DPI)
    curves = ["mesh_stiffness", "lste", "lcme"]  # one figure, only its changing parts redrawn (`curve_pictures`)
    figures.submit(out, ("tvms.png", "lste.png", "lcme.png"), "ltca.draw_curve_pictures", curve_arrays(ds, curves),
                   curves, DPI)
    figures.submit(out, "separation.png", "ltca.draw_separation", separation_arrays(ds))
    figures.submit(out, "face_load.png", "ltca.draw_face_load", face_load_arrays(ds))


def _fe_tables(pair, resolution, body: bool) -> None:
    """Load or build (with progress, and start/end lines when not on a terminal) the FE tables of both gears
    before the LTCA needs them."""
    from .fe import fe_tables
    fe_tables(pair, resolution, body=body)
