"""Arguments and helpers shared by the commands."""
from __future__ import annotations

import contextlib
import math
from pathlib import Path


def add_case_argument(parser) -> None:
    """Add the optional CASE argument (built-in name or path, default yuan2018)."""
    parser.add_argument("case", nargs="?", default="yuan2018",
                        help="built-in case name or path to a case file (default: yuan2018)")


def add_out_argument(parser) -> None:
    """Add ``--out DIR``."""
    parser.add_argument("--out", metavar="DIR", default=None,
                        help="results folder (default: results); each run writes into DIR/<case>/<run name>, "
                             "e.g. results/yuan2018/ltca-short-analytic, so cases and variants never mix")
    parser.add_argument("--force", action="store_true",
                        help="replace a run folder that holds the results of another case file of the same name")


def add_dask_arguments(parser, default_workers: str) -> None:
    """Add ``--workers N`` (local worker processes; `default_workers` says what happens without it) and
    ``--scheduler ADDR`` (an existing cluster)."""
    parser.add_argument("--workers", type=int, metavar="N",
                        help=f"N local worker processes; 1 runs in this process "
                             f"(default: {default_workers})")
    parser.add_argument("--scheduler", metavar="ADDR",
                        help="address of an existing Dask scheduler (tcp://host:8786)")


#: what ``--workers`` does when it is not given, in every command that has it (`auto_workers`)
WORKERS_DEFAULT = "one per core when the work takes more than 20 s in one process, else 1"


def auto_workers(serial_seconds: float) -> int:
    """The default of ``--workers`` (`WORKERS_DEFAULT`): local workers (~1 s to start) only for work that takes
    longer than `helixdyn.tolerance.study.AUTO_PARALLEL_SECONDS` in one process."""
    from ..dynamics.parallel import default_workers
    from ..tolerance.study import AUTO_PARALLEL_SECONDS
    return default_workers() if serial_seconds > AUTO_PARALLEL_SECONDS else 1


def add_budget_arguments(parser) -> None:
    """Add ``--max-time``, ``--max-memory`` and ``--estimate`` (see `helixdyn.budget`)."""
    from ..budget import DEFAULT_MAX_TIME, MEMORY_SHARE, format_duration
    parser.add_argument("--max-time", metavar="T",
                        help=f"refuse the run when its estimate exceeds T: 90s, 30min, 2h, 1d (default "
                             f"{format_duration(DEFAULT_MAX_TIME)})")
    parser.add_argument("--max-memory", metavar="SIZE",
                        help=f"refuse the run when its memory estimate exceeds SIZE: 500MB, 4GB (default "
                             f"{100 * MEMORY_SHARE:.0f}%% of the memory available)")
    parser.add_argument("--estimate", action="store_true",
                        help="print the time and memory estimate and stop (nothing is computed or written)")


def ltca_estimate(case, torques=None, errors=None, **settings):
    """`helixdyn.budget.ltca_cost` of the case's LTCA (its defaults, changed by the arguments)."""
    from ..budget import ltca_cost
    pair, es, torques, model = case.ltca_inputs(torques=torques, errors=errors, **settings)
    return ltca_cost(pair, es, torques, model)


def excitation_cycle(case, torques=None, errors=None, ltca=None, **settings) -> tuple[int, int]:
    """(mesh periods, LTCA positions) of the excitation cycle a dynamics run will see: those of the ltca.nc
    `ltca` when given, else those the case's LTCA with `errors` (and LTCA `settings`, e.g. positions_per_mesh)
    will compute."""
    if ltca is not None:
        periods = int(ltca.attrs.get("mesh_periods", 1))
        return periods, int(ltca.sizes.get("pinion_angle", periods * int(ltca.attrs.get("positions_per_mesh", 1))))
    from ..contact.model import cycle_mesh_periods
    pair, es, _, model = case.ltca_inputs(torques=torques, errors=errors, **settings)
    periods = cycle_mesh_periods(pair, es, model.cycle)
    return periods, periods * model.positions_per_mesh


def system_estimate(case, what: str, torques=(None,), errors=None):
    """`helixdyn.budget.system_cost`, with the LTCA a ``stiffness = "ltca"`` mesh needs (counted as not cached)."""
    from ..budget import system_cost
    est = system_cost(case, what)
    system = case.raw.get("system")
    mesh = system.get("mesh") if isinstance(system, dict) else None
    if isinstance(mesh, dict) and mesh.get("stiffness") == "ltca":
        power = system.get("power") if isinstance(system.get("power"), dict) else {}
        torque = [t if t is not None else power.get("torque_Nm") for t in torques]
        if all(isinstance(t, (int, float)) for t in torque):
            est = ltca_estimate(case, torque, errors) + est
    return est


def out_dir(args, case, run_name: str | None = None) -> Path:
    """The run folder: ``<--out or results>/<case>/<run_name>`` (without a run name: the case's folder). The
    case's name and the run name (what it holds: error set, model, variant) both name it, so two cases or two
    variants given one ``--out`` never share a folder. An empty ``--out`` is an error, not the default."""
    from ..errors import InputError

    if args.out is not None and not str(args.out).strip():
        raise InputError("--out", "must name a folder, got an empty string (leave --out out for results)")
    if args.out and Path(args.out).is_file():
        raise InputError("--out", f"{args.out} is a file, not a folder")
    parent = (Path(args.out) if args.out else Path("results")) / case.name
    return parent / run_name if run_name else parent


def case_file(source: str) -> str:
    """The case file a run came from, as ``run.json`` records it (``case_file``): resolved, so the same file
    named two ways is one case; a built-in case by its name (``builtin:yuan2018``)."""
    if source and not source.startswith("builtin:"):
        return str(Path(source).resolve())
    return source


def check_same_case(folder, source: str, force: bool = False) -> None:
    """Refuse (`InputError` naming ``--out``) to replace a complete run in `folder` that another case file wrote
    (same ``[case] name``, another file), unless `force`: one case's results never silently replace another's."""
    import json

    from ..errors import InputError

    marker = Path(folder) / "run.json"
    if force or not marker.is_file():
        return
    try:
        info = json.loads(marker.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return
    previous = info.get("case_file")
    if previous is not None and previous != case_file(source):
        raise InputError("--out", f"{folder} holds the results of case {info.get('case', '?')!r} from {previous}, "
                                  f"not from {source}; give the case another [case] name, give another --out, or "
                                  f"add --force to replace them")


def system_for_command(case, torque=None):
    """``(SystemModel, MeshStiffness)`` of a case for the system commands: `helixdyn.pipeline.system_model` with
    the LTCA result cache, ``--torque`` named in errors."""
    from ..errors import renamed
    from ..pipeline import DEFAULT_CACHE, system_model
    with renamed({"torque": "--torque"}):
        return system_model(case, torque, cache=DEFAULT_CACHE, study=True)


def torque_values(strings, flag: str = "--torque") -> tuple[float, ...] | None:
    """The torques [N m] of a ``--torque`` option (None when not given); an `InputError` naming `flag` if one
    is not a finite number > 0."""
    from ..errors import InputError, positive_values

    if strings is None:
        return None
    values = []
    for text in ([strings] if isinstance(strings, str) else strings):
        try:
            values.append(float(text))
        except ValueError:
            raise InputError(flag, f"torques must be numbers > 0 N m, got {text!r}") from None
    return positive_values(flag, values)


def measured_gears(case, *error_sets) -> dict:
    """``{"measured_gears": {set: {gear: how its flanks were made}}}`` for the error sets (names or `ErrorSet`
    objects) whose gears are measured (`helixdyn.measurement`: the file, the teeth measured, how the others were
    filled), for ``run.json``; empty when none is."""
    out = {}
    for es in error_sets:
        if isinstance(es, str) and es not in case.error_sets:
            continue  # none, or a set a given LTCA result names
        es = case.errors(es) if isinstance(es, str) else es
        gears = {g: getattr(es, g).flanks.note for g in ("pinion", "wheel") if getattr(es, g).flanks is not None}
        if gears:
            out[es.name] = gears
    return {"measured_gears": out} if out else {}


def jsonable(value):
    """`value` with numpy scalars and arrays (also inside dicts, lists and tuples) as plain Python numbers and
    lists, for ``run.json``."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    tolist = getattr(value, "tolist", None)  # numpy scalar or array
    return jsonable(tolist()) if callable(tolist) and not isinstance(value, (str, bytes)) else value


@contextlib.contextmanager
def run_output(folder, args, manifest: dict, estimate=None, note: str = ""):
    """`helixdyn.output.output_folder` for a command: a bad or busy folder is an error naming ``--out``.

    Enter it before computing: the location is checked (and locked) first. `manifest` gets the helixdyn
    version and the command line; the command adds its model choices through ``out.manifest``. With an
    `estimate` (`helixdyn.budget.Estimate`) the run's cost is printed first and a run above ``--max-time`` /
    ``--max-memory`` / the memory available is refused (the folder is left as it was); with ``--estimate`` the
    estimate is all that happens (`helixdyn.budget.EstimateShown`, exit 0). `note` (e.g. the defaults the command
    took from the case, `helixdyn.run_defaults.describe_choices`) is printed before the estimate. This is the one
    call a command makes for its output and its limits (see docs/reliability.md).
    """
    from .. import __version__
    from ..budget import EstimateShown, check, parse_duration, parse_size
    from ..errors import renamed
    from ..output import output_folder

    limits = (parse_duration(args.max_time) if getattr(args, "max_time", None) else None,
              parse_size(args.max_memory) if getattr(args, "max_memory", None) else None)
    if estimate is not None and getattr(args, "estimate", False):
        if note:
            print(note, flush=True)
        print(estimate.line(), flush=True)
        check(estimate, *limits)
        raise EstimateShown()
    argv = getattr(args, "argv", None)
    info = {"helixdyn_version": __version__, "command_line": ["helixdyn", *(argv or [])], **manifest}
    if manifest.get("case_source"):
        check_same_case(folder, manifest["case_source"], getattr(args, "force", False))
        info["case_file"] = case_file(manifest["case_source"])
    with renamed({"out": "--out"}), output_folder(folder, info, command=" ".join(info["command_line"][:2])) as out:
        if note:
            print(note, flush=True)
        if estimate is not None:
            print(estimate.line(), flush=True)
            check(estimate, *limits)
            out.manifest["estimate"] = {"seconds": round(estimate.seconds, 3), "memory_bytes": int(estimate.memory)}
        yield out


def write_figures(out, figures) -> list[str]:
    """Save ``(name, figure)`` pairs into the run folder `out` (Agg backend) and close them; returns the names."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = []
    for name, fig in figures:
        out.savefig(fig, name)
        plt.close(fig)
        names.append(name)
    return names


def csv_text(rows: list[dict]) -> str:
    """Rows (dicts, the first one's keys are the columns) as CSV text: numbers with six significant digits,
    text as it is, a missing value as nan."""
    keys = list(rows[0])

    def cell(v):
        return v if isinstance(v, str) else f"{v:.6g}"

    lines = [",".join(keys)] + [",".join(cell(r.get(k, float("nan"))) for k in keys) for r in rows]
    return "\n".join(lines) + "\n"


def print_table(rows: list[dict], floatfmt: str | None = None, formats: dict | None = None) -> None:
    """Print rows (dicts with the same keys) as an aligned text table.

    Numbers use `floatfmt` (a format string) or four significant digits; `formats` maps a column to its own
    formatter (a callable). Text columns are left-aligned, numbers right-aligned.
    """
    if not rows:
        return
    keys = list(rows[0])
    formats = formats or {}
    fmt = (lambda v: _no_negative_zero(floatfmt.format(v))) if floatfmt else format_number
    text = {k: all(isinstance(r[k], str) for r in rows) for k in keys}
    cells = [list(keys)] + [[v if isinstance(v, str) else formats.get(k, fmt)(v) for k, v in r.items()]
                            for r in rows]
    widths = [max(len(row[i]) for row in cells) for i in range(len(keys))]
    for n, row in enumerate(cells):
        print("  ".join(c.ljust(w) if text[k] else c.rjust(w) for c, w, k in zip(row, widths, keys)).rstrip())
        if n == 0:
            print("  ".join("-" * w for w in widths))


def _no_negative_zero(text: str) -> str:
    """'-0.000' -> '0.000' (a value that rounds to zero has no sign)."""
    stripped = text.strip()
    if stripped.startswith("-") and not any(c in "123456789" for c in stripped.split("e")[0]):
        return text.replace("-", " " if text.startswith(" ") else "", 1)
    return text


def format_number(v) -> str:
    """Four significant digits without exponents for engineering-sized values; never '-0'."""
    v = float(v)
    if v == 0 or not math.isfinite(v):
        return "0" if v == 0 else str(v)
    if 1e-3 <= abs(v) < 1e7:
        digits = max(0, 3 - int(math.floor(math.log10(abs(v)))))
        return _no_negative_zero(f"{v:.{min(digits, 4)}f}")
    return f"{v:.3e}"


def format_torque(v) -> str:
    """A torque [N m] as the user wrote it: ``100``, ``2500``, ``0.5``, ``1e+09`` (same style in every row)."""
    return f"{float(v):g}"
