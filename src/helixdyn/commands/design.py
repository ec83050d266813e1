"""``helixdyn design [CASE]``: the tooth modifications of the case's ``[design]`` table that minimise the
objective over its load spectrum (and tolerance band); writes design.nc, candidates.csv, summary.csv,
best.toml (the case with the best modifications), the Harris map and the other figures."""
from __future__ import annotations

import argparse

from .common import (
    add_budget_arguments,
    add_case_argument,
    add_dask_arguments,
    add_out_argument,
    csv_text,
    jsonable,
    out_dir,
    print_table,
    run_output,
)

#: figures written: file name -> DesignResult.plot kind
FIGURE_FILES = {"harris-map.png": "harris", "tradeoff.png": "tradeoff", "sensitivity.png": "sensitivity",
                "contact-pattern.png": "contact"}


def register(sub) -> None:
    """Add the ``design`` command to the subparsers."""
    p = sub.add_parser("design", help="microgeometry design: the modifications that keep the pair quiet over its "
                                      "load spectrum (the case's [design] table)",
                       description="Searches the free modification parameters of the case's [design] table (tip "
                                   "and root relief, crowning, end relief, helix slope modification) for the "
                                   "smallest objective (PPTE, mesh harmonics, RMS DTE, K_v) over the load "
                                   "spectrum under the limits (face load factor, line load, contact pressure, "
                                   "edge contact), on the nominal flanks or over pairs drawn inside a tolerance "
                                   "grade ([design.robust]). A space-filling design, then COBYQA; see "
                                   "docs/design.md.")
    add_case_argument(p)
    p.add_argument("--candidates", type=int, metavar="N", help="evaluations of the search (default: the case's)")
    p.add_argument("--starts", type=int, metavar="N", help="local refinements (default: the case's)")
    p.add_argument("--seed", type=int, help="seed of the space-filling design (default: the case's)")
    p.add_argument("--draws", type=int, metavar="N", help="robust mode: pairs drawn per candidate")
    p.add_argument("--nominal", action="store_true", help="leave out [design.robust]: the design on its own flanks")
    p.add_argument("--positions", type=int, metavar="N", help="LTCA positions per mesh period (default: the case's)")
    p.add_argument("--points", type=int, metavar="N", help="points per full-width contact line")
    p.add_argument("--system-deflection", action=argparse.BooleanOptionalAction, default=None,
                   help="solve every candidate coupled to the [system] model's deflection, so a lead correction "
                        "compensates it; --no-system-deflection: uncoupled (default: ltca.system_deflection of "
                        "the case; docs/deflection.md)")
    add_dask_arguments(p, "1")
    add_budget_arguments(p)
    p.add_argument("--no-figures", action="store_true", help="write the data files only")
    add_out_argument(p)
    p.set_defaults(run=run)


def _problem(case, args):
    from dataclasses import replace

    from ..design.case_table import design_problem
    from ..errors import InputError, renamed
    from .sweep import MAX_WORKERS
    changes = {k: getattr(args, k) for k in ("candidates", "starts", "seed") if getattr(args, k) is not None}
    if args.system_deflection is not None:
        with renamed({"system_deflection": "--system-deflection"}):
            case = case.with_settings(system_deflection=args.system_deflection)
    model = {}
    for flag, key in (("positions", "positions_per_mesh"), ("points", "points_per_line")):
        if getattr(args, flag) is not None:
            model[key] = getattr(args, flag)
    if model:
        with renamed({"positions_per_mesh": "--positions", "points_per_line": "--points"}):
            changes["model"] = case.ltca.model.replace(**model)
    with renamed({f"design.{k}": f"--{k}" for k in ("candidates", "starts", "seed")}):
        problem = design_problem(case, **changes)
    if args.nominal:
        problem = replace(problem, robust=None)
    if args.draws is not None:
        if problem.robust is None:
            raise InputError("--draws", "robust mode needs a [design.robust] table (and no --nominal)")
        with renamed({"robust.draws": "--draws"}):
            problem = replace(problem, robust=replace(problem.robust, draws=args.draws))
    if args.workers is not None and not 1 <= args.workers <= MAX_WORKERS:
        raise InputError("--workers", f"must be 1 .. {MAX_WORKERS}, got {args.workers}")
    return problem


def run(args) -> int:
    """Run ``helixdyn design`` with parsed arguments; returns the exit code."""
    from ..case import load_case
    from ..design import run_design
    from ..design.case_table import case_key
    from ..errors import renamed
    from .progress import progress_bar

    case = load_case(args.case)
    problem = _problem(case, args)
    name = ("design-robust" if problem.robust is not None else "design") + (
        "-coupled" if problem.system_deflection else "")
    folder = out_dir(args, case, name)
    manifest = {"command": "design", "case": case.name, "case_source": case.source,
                "variables": list(problem.space.names), "torques_Nm": list(problem.torques),
                "weights": list(problem.weights), "objective": problem.objective, "limits_SI": problem.limits,
                "robust": problem.robust.label if problem.robust else None, "model": problem.ltca_model.attrs(),
                "system_deflection": "coupled" if problem.system_deflection else "off",
                "scheduler": args.scheduler}
    from ..budget import design_cost
    estimate = design_cost(problem, workers=args.workers or 1)
    with run_output(folder, args, manifest, estimate) as out:  # checked, locked, estimated first
        print(f"helixdyn design — case {case.name}: {len(problem.space.variables)} variable(s) "
              f"({', '.join(problem.space.names)}), {problem.objective} over {len(problem.torques)} torque(s)"
              + (f", {problem.robust.label}" if problem.robust else "") + "; building the grid ...", flush=True)

        def announce(e):
            on = "a Dask scheduler" if e["scheduler"] else f"{e['workers']} process(es)"
            coupled = " (x 2-4: coupled to the system's deflection)" if problem.system_deflection else ""
            print(f"helixdyn design: {e['candidates']} candidates x {e['solves_per_candidate']} contact solves"
                  f"{coupled}, {e['seconds_per_candidate']:.2f} s each, about {e['seconds']:.0f} s on {on}", flush=True)

        with renamed(lambda f: case_key(f) if f.startswith("limits") else None), \
                progress_bar("design", unit="candidate") as bar:
            result = run_design(problem, workers=args.workers or 1, scheduler=args.scheduler, progress=bar,
                                announce=announce)
        _print(result)
        ds = result.dataset
        out.manifest.update(best=jsonable(result.best), evaluations=int(ds.attrs["evaluations"]),
                            evaluations_per_second=float(ds.attrs["evaluations_per_second"]))
        out.write_dataset(ds, "design.nc")
        out.write_text("candidates.csv", result.to_pandas().to_csv(index=False, float_format="%.6g"))
        out.write_text("summary.csv", csv_text(result.summary()))
        out.write_text("best.toml", result.case_text(case))
        names = ["design.nc", "candidates.csv", "summary.csv", "best.toml"]
        if not args.no_figures:
            from .common import write_figures
            figures = dict(FIGURE_FILES, **({"robust.png": "robust"} if result.comparison() else {}))
            names += write_figures(out, [(f, result.plot(kind)) for f, kind in figures.items()])
    print(f"results written to {folder}/ ({', '.join(names)})")
    return 0


def _print(result) -> None:
    from ..design.metrics import QUANTITIES
    ds = result.dataset
    a = ds.attrs
    print(f"{a['evaluations']} candidates in {a['search_seconds']:.1f} s ({a['evaluations_per_second']:.1f} "
          f"candidates/s, {a['solves_per_second']:.0f} contact solves/s), report {a['report_seconds']:.1f} s")
    if a["failed_candidates"]:
        print(f"note: the contact solver did not converge for {a['failed_candidates']} candidate(s); they are kept "
              "in the results as failed (nan) and never chosen")
    print("best design: " + ", ".join(f"{k} = {v:.3g}" for k, v in result.best.items()))
    print_table(result.summary())
    for line in result.refinable():
        print(f"note: {line}; more --candidates or --starts would refine the design")
    rows = [{"design": str(s), "design load [N m]": float(t), "PPTE there [um]": float(p) * 1e6}
            for s, t, p in zip(ds.shown.values, ds.design_load.values, ds.design_load_ppte.values)]
    print_table(rows)
    if result.comparison():
        gain, error = result.robust_gain
        _, f, unit, _ = QUANTITIES[a["objective_name"]]
        print(f"on {a['validation_draws']} fresh draws (seed {a['validation_seed']}, not used by either search) the "
              f"robust design gains {gain * f:.3g} +- {error * f:.2g} {unit} over the nominal optimum:")
        print_table(result.comparison())
