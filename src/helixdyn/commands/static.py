"""``helixdyn static [CASE] [--torque T]``: static solution of the system model (paper Eq. 8)."""
from __future__ import annotations

import math
import sys

from .common import (
    add_budget_arguments,
    add_case_argument,
    add_out_argument,
    out_dir,
    run_output,
    system_estimate,
    system_for_command,
    torque_values,
)


def register(sub) -> None:
    """Add the ``static`` command to the subparsers."""
    p = sub.add_parser("static", help="static deflection, mesh force and bearing reactions of the system model",
                       description="Static solution K [x − e] = F (paper Eq. 8) under the power-flow torques: "
                                   "bearing reactions (incl. the axial thrust of the helical mesh), mesh force and "
                                   "static mesh deflection, with the mean mesh stiffness or, with --angle, the "
                                   "LTCA's k_m and e_m at that pinion angle. Writes static.nc.")
    add_case_argument(p)
    p.add_argument("--torque", metavar="T", help="output torque [N m] (default: system.power.torque_Nm)")
    p.add_argument("--angle", type=float, metavar="DEG",
                   help="pinion angle [deg]: use k_m(θ), e_m(θ) from the LTCA at this angle")
    p.add_argument("--errors", metavar="SET", help="error set for the LTCA with --angle (default: the case's)")
    add_out_argument(p)
    add_budget_arguments(p)
    p.set_defaults(run=run)


def run(args) -> int:
    """Run ``helixdyn static`` with parsed arguments; returns the exit code."""
    from ..case import load_case
    from ..errors import InputError
    from ..pipeline import DEFAULT_CACHE, ltca_excitation
    from ..system import solve_static

    case = load_case(args.case)
    if args.errors is not None:
        case.errors(args.errors)  # validates the name before any work
    torque = torque_values(args.torque)
    if args.angle is not None and not math.isfinite(args.angle):
        raise InputError("--angle", f"must be a finite angle in degrees, got {args.angle:g}")
    name = "static" if args.angle is None else f"static-{args.errors or case.ltca.errors}-{args.angle:g}deg"
    folder = out_dir(args, case, name)
    with run_output(folder, args, {"command": "static", "case": case.name, "case_source": case.source},
                    estimate=system_estimate(case, "static", [torque[0] if torque else None])) as out:
        model, k_source = system_for_command(case, torque[0] if torque else None)
        torque = model.settings.torque
        if not torque:
            raise InputError("--torque", "give --torque T or system.power.torque_Nm")
        from ..gear.load import load_warnings
        for message in load_warnings(case.pair, [torque]):
            print(f"helixdyn static: warning: {message}", file=sys.stderr)
        k = e = None
        source = k_source.detail
        if args.angle is not None:
            ex, source = ltca_excitation(case, torque, args.errors, cache=DEFAULT_CACHE)
            k, e = (float(v) for v in ex.at(math.radians(args.angle)))
        res = solve_static(model, torque, mesh_stiffness=k, mesh_error=0.0 if e is None else e)
        print(f"helixdyn static — case {case.name}: {model.n_dof} DOF"
              + (f", pinion angle {args.angle:g} deg (k_m, e_m of the {source})" if args.angle is not None
                 else f", mean mesh stiffness ({source})"))
        print(res.table())
        out.manifest.update({"torque_Nm": torque, "pinion_angle_deg": args.angle,
                             "errors": args.errors or case.ltca.errors if args.angle is not None else None,
                             "mesh_stiffness_source": k_source.source, "mesh_stiffness": source})
        ds = res.to_dataset()
        ds.attrs["case"] = case.name
        ds.attrs["mesh_stiffness_source"] = source
        if args.angle is not None:
            ds.attrs["pinion_angle_deg"] = args.angle
        out.write_dataset(ds, "static.nc")
    print(f"results written to {folder}/ (static.nc)")
    return 0
