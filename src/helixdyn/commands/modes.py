"""``helixdyn modes [CASE]``: natural frequencies and mode shapes of the gear–shaft–bearing system."""
from __future__ import annotations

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
    """Add the ``modes`` command to the subparsers."""
    p = sub.add_parser("modes", help="natural frequencies, mode types and mesh strain energy of the system model",
                       description="Modal analysis of the case's [system] model with the mean mesh stiffness: "
                                   "first N natural frequencies, mode type (lateral, axial, torsional, coupled), "
                                   "share of strain energy in the mesh and the pinion speeds at which the mesh "
                                   "frequency and its 2nd harmonic cross each mode. Writes modes.nc and modes.png.")
    add_case_argument(p)
    p.add_argument("--modes", type=int, metavar="N", help="number of modes (default: system.modes)")
    p.add_argument("--torque", metavar="T",
                   help="output torque [N m] for an LTCA mesh stiffness and rolling-bearing linearisation")
    p.add_argument("--no-figures", action="store_true", help="write modes.nc only")
    add_out_argument(p)
    add_budget_arguments(p)
    p.set_defaults(run=run)


def load_system(case, torque=None, *, cache=None, study: bool = False):
    """The case's SystemModel, optionally at another output torque (kept for callers of earlier versions; see
    `helixdyn.pipeline.system_model`)."""
    from ..errors import renamed
    from ..pipeline import system_model
    with renamed({"torque": "--torque"}):
        return system_model(case, torque, cache=cache, study=study)


def run(args) -> int:
    """Run ``helixdyn modes`` with parsed arguments; returns the exit code."""
    from ..case import load_case
    from ..errors import InputError
    from ..system import solve_modes, solve_static
    from .render import FigureJobs

    case = load_case(args.case)
    torque = torque_values(args.torque)
    if args.modes is not None and not 1 <= args.modes <= 500:
        raise InputError("--modes", f"must be 1 .. 500, got {args.modes}")
    folder = out_dir(args, case, "modes")
    import xarray  # noqa: F401  (the command needs it: imported before the figure worker forks, the worker shares it)
    with FigureJobs(enabled=not (args.no_figures or args.estimate)) as figures, \
            run_output(folder, args, {"command": "modes", "case": case.name, "case_source": case.source},
                       estimate=system_estimate(case, "modes", [torque[0] if torque else None])) as out:
        model, k_source = system_for_command(case, torque[0] if torque else None)
        settings = model.settings
        n = args.modes or settings.modes
        rolling = None
        if model.rolling_bearings:
            if not settings.torque:
                raise InputError("--torque", "rolling bearings from geometry need a torque to linearise at "
                                            "(give --torque T or system.power.torque_Nm)")
            rolling = solve_static(model, settings.torque).rolling_stiffness
        res = solve_modes(model, n, rolling_stiffness=rolling)
        k = res.mesh_stiffness
        print(f"helixdyn modes — case {case.name}: {model.n_dof} DOF, mean mesh stiffness {k:.4g} N/m (normal; "
              f"{k_source.detail})")
        print(res.table())
        out.manifest.update({"modes": n, "torque_Nm": settings.torque, "mesh_stiffness_N_per_m": k,
                             "mesh_stiffness_source": k_source.source, "mesh_stiffness": k_source.detail,
                             "rolling_bearings_linearised": bool(rolling), "mesh_search": res.mesh_search})
        ds = res.to_dataset()
        ds.attrs["case"] = case.name
        ds.attrs["mesh_stiffness_source"] = k_source.detail
        figures.submit(out, "modes.png", "system.plot_mode_shapes", res)
        out.write_dataset(ds, "modes.nc")
        figures.wait()
    print(f"results written to {folder}/ (modes.nc{'' if args.no_figures else ', modes.png'})")
    return 0
