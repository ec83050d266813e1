"""The ``[design]`` table of a case file: its schema (documented in docs/case-file.md) and `design_problem`,
which builds the `DesignProblem` from it. Errors name the case-file key (``design.pinion.tip_relief.amount_um``).

A designed modification is a table ``[design.<gear>.<kind>]`` (gear ``pinion``, ``wheel`` or ``both``) with the
keys of ``[modifications]`` (``amount_um``, ``length_mm``, ``shape``), each value a number (fixed) or a range
``[low, high]`` (free). A relief length not given is the case's own (``[modifications]``) if it has one.
"""
from __future__ import annotations

import numbers

from ..errors import InputError, renamed, unknown_key
from ..schema import Field, parse_table
from .metrics import CONSTRAINTS, OBJECTIVES, QUANTITIES
from .problem import ROBUST_VARY, SPECTRUM, STATISTICS
from .variables import GEARS, KINDS, SHAPES, UNITS

DESIGN = {
    "torques_Nm": Field("load spectrum: output torques (default: [ltca].torques_Nm)", "torques", unit="Nm",
                        default=None),
    "weights": Field("time shares or weights of the torques, each > 0 (normalised; default equal)", "floats",
                     gt=0, le=1e12, default=None),
    "objective": Field("quantity minimised", "str", choices=OBJECTIVES, default="ppte"),
    "spectrum": Field("objective over the torques: weighted mean or the largest", "str", choices=SPECTRUM,
                      default="mean"),
    "second_objective": Field("a second quantity: its trade-off with the objective (Pareto front) is reported",
                              "str", choices=tuple(QUANTITIES), default=None),
    "errors": Field("error set the designs start from (its deviations and misalignment; default none)", "str",
                    default="none"),
    "speeds_rpm": Field("pinion speeds [r/min] of the dynamic objectives rms_dte and dynamic_factor", "floats",
                        ge=1e-3, le=1e6, default=None),
    "max_face_load_factor": Field("limit of the face load factor K_Hβ at every torque", ge=1, le=100, default=None),
    "max_line_load_N_per_mm": Field("limit of the line load (averaged over one normal module of contact line)",
                                    gt=0, le=1e6, default=None),
    "max_contact_pressure_MPa": Field("limit of the Hertzian contact pressure of that line load", gt=0,
                                      le=1e6, default=None),
    "max_edge_load_share": Field("limit of the share of the load within 5 % of the active profile at either "
                                 "gear's tip", gt=0, le=1, default=None),
    "max_ppte_um": Field("limit of the PPTE at every torque", unit="um", gt=0, le=1e5, default=None),
    "candidates": Field("evaluations of the search (a space-filling design, then local refinement)", "int", ge=4,
                        le=100000, default=200),
    "starts": Field("local refinements (COBYQA), each from one of the best space-filling candidates", "int", ge=0,
                    le=20, default=2),
    "seed": Field("seed of the space-filling design", "int", ge=0, lt=2**63, default=0),
    "robust": Field("robust mode: evaluate every candidate over pairs drawn inside a tolerance grade", "table",
                    default=None),
    **{g: Field(f"modifications of {'both gears (the same values)' if g == 'both' else 'the ' + g} to design: "
                f"tables {', '.join(KINDS)}", "table", default=None) for g in GEARS},
}
ROBUST = {
    "grade": Field("ISO 1328-1:1995 grade of both gears", "int", ge=0, le=12),
    "wheel_grade": Field("grade of the wheel (default: grade)", "int", ge=0, le=12, default=None),
    "draws": Field("pairs drawn per candidate (the same for every candidate)", "int", ge=2, le=10000, default=20),
    "statistic": Field("over the draws: mean or quantile", "str", choices=STATISTICS, default="quantile"),
    "quantile": Field("the quantile for statistic = quantile", gt=0, lt=1, default=0.9),
    "vary": Field(f"deviations drawn (default {', '.join(ROBUST_VARY)}; tooth-dependent ones need the hunting "
                  "cycle)", "strs", default=list(ROBUST_VARY)),
    "misalignment_um": Field("bounds of f_Σδ and f_Σβ over the face width (with 'misalignment' in vary)",
                             "floats", unit="um", ge=0, le=1e5, default=None),
    "distribution": Field("uniform or normal (tolerance at 3 sigma)", "str", choices=("uniform", "normal"),
                          default="uniform"),
    "seed": Field("seed of the draws", "int", ge=0, lt=2**63, default=1),
}
#: a designed modification: parameter keys (number or [low, high]) and the shape
MODIFICATION = {
    "amount_um": Field("relief / crowning height (>= 0) or signed helix slope modification: a number (fixed) or "
                       "[low, high] (free)", "number or range", unit="um"),
    "length_mm": Field("relief length (tip, root: roll length; end relief: face length): a number or [low, high]; "
                       "default: the case's [modifications] value", "number or range", unit="mm", default=None),
    "shape": Field("relief shape", "str", choices=SHAPES, default="linear"),
}
_LIMITS = {"max_face_load_factor": ("face_load_factor", 1.0), "max_line_load_N_per_mm": ("line_load", 1e3),
           "max_contact_pressure_MPa": ("contact_pressure", 1e6), "max_edge_load_share": ("edge_load_share", 1.0),
           "max_ppte": ("ppte", 1.0)}  # keys: the SI names parse_table returns


def _parameter(value, path, factor, signed=False):
    """A fixed number or a (low, high) range from the case file, checked in the user's unit, in SI."""
    unit = path.rsplit("_", 1)[-1]
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        values = [float(value)]
    elif (isinstance(value, list) and len(value) == 2
            and all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in value)):
        values = [float(v) for v in value]
        if not values[0] < values[1]:
            raise InputError(path, f"empty range [{values[0]:g}, {values[1]:g}] {unit}: the lower bound must be below "
                                  "the upper one")
    else:
        raise InputError(path, f"must be a number (fixed) or a range [low, high] (free), got {value!r}")
    low = values[0]
    if not signed and (low < 0 or (unit == "mm" and low == 0)):
        raise InputError(path, f"must be {'> 0' if unit == 'mm' else '>= 0'} {unit}, got {low:g}")
    out = [v * factor for v in values]
    return out[0] if len(out) == 1 else tuple(out)


def _modifications(raw, case):
    """The designed modifications in the order the case file gives them."""
    from .variables import Modification
    out = []
    for gear in (k for k in case.raw["design"] if k in GEARS):
        table = raw.get(gear) or {}
        for kind, body in table.items():
            path = f"design.{gear}.{kind}"
            if kind not in KINDS:
                raise unknown_key(f"design.{gear}", kind, KINDS)
            fields = {k: f for k, f in MODIFICATION.items() if k == "shape" or k.split("_")[0] in KINDS[kind]}
            if not isinstance(body, dict):
                raise InputError(path, f"must be a table, got {body!r}")
            for key in body:
                if key not in fields:
                    raise unknown_key(path, key, fields)
            if "amount_um" not in body:
                raise InputError(f"{path}.amount_um", "is required (a number or a range [low, high])")
            values = {p: _parameter(body[f"{p}_{UNITS[p][0]}"], f"{path}.{p}_{UNITS[p][0]}", 1 / UNITS[p][1],
                                    signed=kind == "helix_slope" and p == "amount")
                      for p in KINDS[kind] if f"{p}_{UNITS[p][0]}" in body}
            if "length" in KINDS[kind] and "length" not in values:
                own = [getattr(case.modifications[g], kind) for g in (("pinion", "wheel") if gear == "both"
                                                                      else (gear,))]
                if own[0] is None or any(c is None or c.length != own[0].length for c in own):
                    raise InputError(f"{path}.length_mm", "is required (a number or a range [low, high]): the case "
                                                         f"has no [modifications] {kind} length to take")
                values["length"] = own[0].length
            shape = parse_table({"shape": body.get("shape", "linear")}, path, {"shape": MODIFICATION["shape"]})
            with renamed(case_key):
                out.append(Modification(gear, kind, shape=shape["shape"], **values))
    return out


def case_key(field: str) -> str | None:
    """A `DesignProblem` quantity -> its ``[design]`` key."""
    head, _, tail = field.partition(".")
    if head == "limits" and tail in CONSTRAINTS:
        return f"design.{CONSTRAINTS[tail]}"
    if head in GEARS:
        kind, _, parameter = tail.partition(".")
        unit = UNITS.get(parameter, ("",))[0]
        return f"design.{head}.{kind}" + (f".{parameter}_{unit}" if parameter in UNITS else "")
    if head == "robust":
        return f"design.robust.{tail}"
    names = {"torques": "design.torques_Nm", "modifications": "design", "space": "design"}
    return names.get(head, f"design.{field}")


def design_problem(case, **changes):
    """The `DesignProblem` of the case's ``[design]`` table (`changes`: fields replaced, e.g. ``candidates``)."""
    from ..tolerance.sampling import ToleranceModel
    from .problem import DesignProblem, Robust
    from .variables import DesignSpace
    if "design" not in case.raw:
        raise InputError("design", "the case has no [design] table (see docs/design.md)")
    d = parse_table(case.raw["design"], "design", DESIGN)
    mods = _modifications(d, case)
    if not mods:
        raise InputError("design", f"name a modification to design: a table [design.pinion|wheel|both.<kind>] "
                                  f"({', '.join(KINDS)})")
    with renamed({"errors": "design.errors"}):
        base = case.errors(d["errors"])
    robust = None
    if d["robust"] is not None:
        r = parse_table(d["robust"], "design.robust", ROBUST)
        mis = r["misalignment"] or [0.0, 0.0]
        if len(mis) != 2:
            raise InputError("design.robust.misalignment_um", f"needs two bounds [in_plane, out_of_plane], got {mis}")
        with renamed(lambda f: f"design.robust.{f}"):
            tol = ToleranceModel.from_grades(case.pair, r["grade"], r["wheel_grade"], distribution=r["distribution"],
                                             vary=tuple(r["vary"]), in_plane_misalignment=mis[0],
                                             out_of_plane_misalignment=mis[1])
        robust = Robust(tol, r["draws"], r["statistic"], r["quantile"], r["seed"])
    limits = {name: d[key] * f for key, (name, f) in _LIMITS.items() if d[key] is not None}
    settings = {"torques": tuple(d["torques"] or case.ltca.torques), "weights": d["weights"],
                "objective": d["objective"], "spectrum": d["spectrum"], "limits": limits, "robust": robust,
                "speeds_rpm": d["speeds_rpm"], "second_objective": d["second_objective"],
                "candidates": d["candidates"], "starts": d["starts"], "seed": d["seed"]} | changes
    with renamed(case_key):
        return DesignProblem(case, DesignSpace(mods, base), **settings)


__all__ = ["DESIGN", "ROBUST", "MODIFICATION", "design_problem", "case_key"]
