"""The deviations and modifications of a case file: their tables (``[errors.NAME]``, ``[errors.NAME.pinion|wheel]``
with profile, helix, pitch, accumulated_pitch, runout, measurement; ``[modifications.pinion|wheel]``), the shapes'
reference (`SHAPES_DOC`) and the parsers that build `GearErrors` and `ErrorSet` objects from them. Every error
names the case-file key, the value and what is allowed.
"""
from __future__ import annotations

from pathlib import Path

from .errors import InputError, positive_values, renamed, unknown_key
from .gear.deviations import Component, ErrorSet, GearErrors, Misalignment
from .gear.geometry import Gear, GearPair
from .schema import Field, parse_table

#: the schema's bound on any deviation or modification [µm]; a value beyond the normal module is refused on
#: load (`_deviation_sizes`)
DEVIATION_LIMIT_UM = 100_000
_DEVIATION = {"ge": -DEVIATION_LIMIT_UM, "le": DEVIATION_LIMIT_UM}
_SIZE = {"ge": 0, "le": DEVIATION_LIMIT_UM}
DIRECTIONS = ("normal", "transverse", "reference")
PROFILE = {
    "shape": Field("parabolic A(2u−1)² (0 at mid-profile, A at both ends) | linear A(u−½) (A from start to tip) | "
                   "table", "str", choices=("parabolic", "linear", "table")),
    "amplitude_um": Field("amplitude A (see shapes; > 0: material missing where the shape is positive)", unit="um",
                          **_DEVIATION, default=None),
    "grade": Field("ISO 1328-1:1995 grade 0..12: amplitude from the tolerance (see shapes); not with amplitude_um",
                                     "int", ge=0, le=12, default=None),
    "position": Field("table: positions u along the active profile, 0 = start, 1 = tip", "floats", ge=0, le=1,
                       default=None),
    "values_um": Field("table: deviation at each position", "floats", unit="um", **_DEVIATION, default=None),
    "direction": Field("measuring direction (default: normal; transverse with a grade)", "str", choices=DIRECTIONS,
                       default=None),
}
HELIX = dict(PROFILE, shape=Field("linear A(v−½) (A from face I to face II) | crowning A(2v−1)² (0 at mid-face, A "
                                  "at both ends) | table", "str", choices=("linear", "crowning", "table")),
             position=Field("table: positions v across the face, 0 = face I, 1 = face II", "floats", ge=0, le=1,
                            default=None))
PITCH = {
    "shape": Field("alternating A(−1)^k | list | random (uniform in ±A, seeded): flank offset of tooth k", "str",
                   choices=("alternating", "list", "random")),
    "amplitude_um": Field("± amplitude A of the flank offsets (alternating, random)", unit="um", **_DEVIATION,
                          default=None),
    "values_um": Field("list: one value per tooth", "floats", unit="um", **_DEVIATION, default=None),
    "grade": Field("ISO 1328-1:1995 grade 0..12: amplitude from the tolerance (see shapes); not with amplitude_um",
                                     "int", ge=0, le=12, default=None),
    "seed": Field("random: seed", "int", ge=0, lt=2**63, default=0),
    "cumulative": Field("values are single pitch deviations; flanks move by their running sum", "bool",
                        default=False),
    "direction": Field("measuring direction", "str", choices=DIRECTIONS, default=None),
}
ACCUMULATED = {
    "shape": Field("sinusoid A sin(2πk/z + φ) (peak-to-peak 2A over a revolution) | list", "str",
                   choices=("sinusoid", "list")),
    "amplitude_um": Field("sinusoid amplitude A", unit="um", **_DEVIATION, default=None),
    "grade": Field("ISO 1328-1:1995 grade 0..12: amplitude from the tolerance (see shapes); not with amplitude_um",
                                     "int", ge=0, le=12, default=None),
    "phase_deg": Field("sinusoid phase at tooth 0", unit="deg", ge=-360, le=360, default=0.0),
    "values_um": Field("list: F_p per tooth", "floats", unit="um", **_DEVIATION, default=None),
    "direction": Field("measuring direction (default: normal; reference with a grade)", "str", choices=DIRECTIONS,
                       default=None),
}
RUNOUT = {
    "amount_um": Field("radial runout F_r (twice the eccentricity); not with grade", unit="um", **_SIZE,
                       default=None),
    "grade": Field("ISO 1328-1:1995 grade 0..12: amplitude from the tolerance (see shapes); not with amplitude_um",
                                     "int", ge=0, le=12, default=None),
    "phase_deg": Field("angle of the eccentricity at pinion angle 0", unit="deg", ge=-360, le=360, default=0.0),
    "direction": Field("measuring direction", "str", choices=DIRECTIONS, default="normal"),
}
RELIEF = {
    "amount_um": Field("relief at the tip / root / face end", unit="um", **_SIZE),
    "length_mm": Field("length of the relief: roll length (profile) or face length (end relief)", unit="mm", gt=0,
                       le=100_000),
    "shape": Field("linear | parabolic", "str", choices=("linear", "parabolic"), default="linear"),
}
CROWNING = {"amount_um": Field("crowning height at each face end", unit="um", **_SIZE)}
HELIX_SLOPE = {"amount_um": Field("helix slope modification (lead correction) A (v − ½): material removed "
                                  "at face II minus face I (negative: more at face I)", unit="um", **_DEVIATION)}
MEASUREMENT = {
    "file": Field("the gear's measurement: its header (TOML, docs/measurement.md), relative to the case file", "str"),
    "unmeasured_teeth": Field("flanks of the teeth without traces: mean (the measured teeth's mean flank) or "
                              "interpolate (between the nearest measured teeth)", "str",
                              choices=("mean", "interpolate"), default="mean"),
    "drive_flank": Field("the file's flank that the case loads, when the file names its flanks left/right", "str",
                         choices=("left", "right"), default=None),
    "first_tooth": Field("the file's number of the tooth that enters mesh first (helixdyn's tooth 0)", "int", ge=0,
                         le=100_000, default=0),
    "numbering": Field("mesh: the file numbers its teeth in the order they enter mesh; reverse: against it", "str",
                       choices=("mesh", "reverse"), default="mesh"),
    "reference_face": Field("the file's face that is the case's face I", "str", choices=("I", "II"), default="I"),
}
GEAR_ERRORS = {"profile": PROFILE, "helix": HELIX, "pitch": PITCH, "accumulated_pitch": ACCUMULATED, "runout": RUNOUT,
               "measurement": MEASUREMENT}
MODIFICATIONS = {"tip_relief": RELIEF, "root_relief": RELIEF, "crowning": CROWNING, "end_relief": RELIEF,
                 "helix_slope": HELIX_SLOPE}
ERROR_SET = {
    "description": Field("what this error set represents", "str", default=""),
    "torques_Nm": Field("torques for this set (overrides ltca.torques_Nm)", "torques", unit="Nm", default=None),
    "pinion": Field("deviations of the pinion (tables profile, helix, pitch, accumulated_pitch, runout, "
                    "measurement)", "table", default=None),
    "wheel": Field("deviations of the wheel", "table", default=None),
    "misalignment": Field("misalignment (in_plane_um f_Σδ, out_of_plane_um f_Σβ)", "table", default=None),
}
MISALIGNMENT = {
    "in_plane_um": Field("f_Σδ: axis deviation in the plane of the axes, over the face width", unit="um",
                         **_DEVIATION, default=0.0),
    "out_of_plane_um": Field("f_Σβ: axis deviation normal to the plane of the axes", unit="um", **_DEVIATION,
                             default=0.0),
}


def _grade_amplitude(c: dict, path: str, kind: str, pair: GearPair, gear: Gear):
    """(amplitude [m], direction) from ``grade`` (`iso1328.deviation_amplitude`), or (None, None) without one."""
    if c.get("grade") is None:
        return None, None
    value_key = "amount" if kind == "runout" else "amplitude"
    if c.get(value_key) is not None:
        raise InputError(f"{path}.grade", f"give either {value_key}_um or grade, not both")
    from .gear.iso1328 import deviation_amplitude
    with renamed({"shape": f"{path}.grade"}):
        return deviation_amplitude(kind, c.get("shape", "") if kind != "runout" else "", c["grade"],
                                   pair.normal_module, 2 * pair.reference_radius(gear), pair.face_width)


def _component(raw, path, fields, pair: GearPair, gear: Gear) -> Component:
    comp = _parse_component(raw, path, fields, pair, gear)
    values = [abs(comp.amplitude), *map(abs, comp.values)]
    if max(values) > pair.normal_module:  # a deviation that removes more than a module is no longer a gear
        given = next((k for k in ("amplitude_um", "amount_um", "values_um", "grade") if k in (raw or {})), "")
        raise InputError(f"{path}.{given}" if given else path,
                        f"{max(values) * 1e6:g} um exceeds the normal module {pair.normal_module * 1e3:g} mm: a "
                        f"deviation (or modification) is a small fraction of it")
    return comp


def _parse_component(raw, path, fields, pair: GearPair, gear: Gear) -> Component:
    c = parse_table(raw, path, fields)
    shape = c.get("shape", "")
    kind = next((k for k, spec in GEAR_ERRORS.items() if spec is fields), None)
    graded, graded_direction = _grade_amplitude(c, path, kind, pair, gear) if kind else (None, None)
    direction = c.get("direction") or graded_direction or "normal"
    if shape == "list" and c.get("values") is None:
        raise InputError(f"{path}.values_um", "is required for shape 'list'")
    if fields is PITCH:
        amplitude = graded if graded is not None else c["amplitude"]
        if shape == "random" and amplitude is None:
            raise InputError(path, "random pitch needs amplitude_um or grade")
        if shape == "alternating" and amplitude is None:
            raise InputError(f"{path}.amplitude_um", "is required for shape 'alternating' (or give grade)")
        return Component(shape=shape, amplitude=amplitude or 0.0, values=tuple(c["values"] or ()),
                         seed=c["seed"], cumulative=c["cumulative"], direction=direction)
    if shape == "table":
        if c.get("grade") is not None:
            raise InputError(f"{path}.grade", "a table gives its values itself; remove grade")
        pos, vals = c.get("position"), c.get("values")
        if pos is None or vals is None or len(pos) != len(vals) or len(pos) < 2:
            raise InputError(path, "a table needs 'position' and 'values_um' lists of equal length >= 2")
        if any(b <= a for a, b in zip(pos, pos[1:])) or pos[0] < 0 or pos[-1] > 1:
            raise InputError(f"{path}.position", f"must increase strictly within [0, 1], got {pos}")
        return Component(shape=shape, position=tuple(pos), values=tuple(vals), direction=direction)
    if "amount_um" in fields:
        amount = graded if graded is not None else c["amount"]
        if amount is None:
            raise InputError(f"{path}.amount_um", "is required" + (" (or give grade)" if "grade" in fields else ""))
        return Component(shape=c.get("shape", "parabolic"), amplitude=amount, phase=c.get("phase", 0.0),
                         length=c.get("length", 0.0) or 0.0, direction=c.get("direction") or direction)
    amplitude = graded if graded is not None else c.get("amplitude")
    return Component(shape=shape, amplitude=amplitude or 0.0, phase=c.get("phase", 0.0),
                     values=tuple(c.get("values") or ()), direction=direction)


def _measured(raw, path, pair: GearPair, gear: str, folder: Path):
    """The `ToothFlanks` of a ``measurement`` table: the measurement file read and aligned to the case's gear."""
    from .measurement import measured_flanks, read_measurement
    m = parse_table(raw, path, MEASUREMENT)
    options = {"unmeasured": m["unmeasured_teeth"], "drive_flank": m["drive_flank"], "first_tooth": m["first_tooth"],
               "numbering": m["numbering"], "reference_face": m["reference_face"]}
    keys = {"unmeasured": "unmeasured_teeth"}
    with renamed(lambda f: f"{path}.{keys.get(f, f)}" if f in options or f == "unmeasured_teeth" else None):
        return measured_flanks(read_measurement(folder / m["file"]), pair, gear, **options)


def gear_errors(raw, path, spec, pair: GearPair, gear: Gear, folder: Path | None = None) -> GearErrors:
    """The `GearErrors` of one gear's table at case-file `path` (deviations with `GEAR_ERRORS`, modifications with
    `MODIFICATIONS` as `spec`; measurement files relative to `folder`), every size checked against the gear."""
    if raw is None:
        return GearErrors()
    if not isinstance(raw, dict):
        raise InputError(path, f"must be a table, got {raw!r}")
    for key in raw:
        if key not in spec:
            raise unknown_key(path, key, spec)
    comps = {k: _component(v, f"{path}.{k}", spec[k], pair, gear) for k, v in raw.items() if k != "measurement"}
    if "measurement" in raw:
        name = path.rsplit(".", 1)[-1]  # errors.NAME.pinion | wheel
        comps["flanks"] = _measured(raw["measurement"], f"{path}.measurement", pair, name, folder or Path.cwd())
    if "pitch" in comps and comps["pitch"].shape == "list" and len(comps["pitch"].values) != gear.teeth:
        raise InputError(f"{path}.pitch.values_um", f"needs one value per tooth ({gear.teeth}), got "
                                                   f"{len(comps['pitch'].values)}")
    if "accumulated_pitch" in comps and comps["accumulated_pitch"].shape == "list" and len(
            comps["accumulated_pitch"].values) != gear.teeth:
        raise InputError(f"{path}.accumulated_pitch.values_um", f"needs one value per tooth ({gear.teeth})")
    for k in ("tip_relief", "root_relief", "end_relief"):
        if k in comps:
            limit = pair.path_length if k != "end_relief" else pair.face_width / 2
            if comps[k].length > limit * (1 + 1e-9):
                raise InputError(f"{path}.{k}.length_mm", f"must be <= {limit * 1e3:.3f} mm, got "
                                                         f"{comps[k].length * 1e3:g} mm")
    return GearErrors(**comps)


def parse_error_sets(raw_errors, pair: GearPair, folder: Path) -> dict:
    """The `ErrorSet` objects of the ``[errors]`` table by name, with ``none`` (error-free flanks) first."""
    sets = {"none": ErrorSet(name="none", description="error-free flanks (modifications only)")}
    for name, body in (raw_errors or {}).items():
        path = f"errors.{name}"
        e = parse_table(body, path, ERROR_SET)
        if e["torques"] is not None:
            positive_values(f"{path}.torques_Nm", e["torques"])
        mis = parse_table(e["misalignment"], f"{path}.misalignment", MISALIGNMENT)
        sets[name] = ErrorSet(
            name=name, description=e["description"],
            pinion=gear_errors(e["pinion"], f"{path}.pinion", GEAR_ERRORS, pair, pair.pinion, folder),
            wheel=gear_errors(e["wheel"], f"{path}.wheel", GEAR_ERRORS, pair, pair.wheel, folder),
            misalignment=Misalignment(mis["in_plane"], mis["out_of_plane"]),
            torques=tuple(e["torques"] or ()))
    return sets


def parse_modifications(raw_modifications, pair: GearPair) -> dict:
    """``{"pinion": GearErrors, "wheel": GearErrors}`` of the ``[modifications]`` table (modifications only)."""
    raw_modifications = raw_modifications or {}
    for key in raw_modifications:
        if key not in ("pinion", "wheel"):
            raise unknown_key("modifications", key, ("pinion", "wheel"))
    return {g: gear_errors(raw_modifications.get(g), f"modifications.{g}", MODIFICATIONS, pair, getattr(pair, g))
            for g in ("pinion", "wheel")}


SHAPES_DOC = """## Deviation shapes

Every deviation is a departure of the flank from its design form along the measuring `direction`: `normal`
(on the plane of action along the flank normal, the paper's convention), `transverse` (transverse plane, along
the line of action: × cos β_b to the normal) or `reference` (along the reference circle in the transverse
plane, as ISO 1328 measures pitch: × cos α_t cos β_b). A positive value is material missing (clearance: the
point touches later). Coordinates: u ∈ [0, 1] along the active profile (0 = start of active profile near the
root, 1 = tip), v ∈ [0, 1] across the face (0 = reference face I), teeth k = 0 … z−1 in the order they mesh.

| kind | shape | formula | zero at | A is | `grade` gives A = (ISO 1328-1:1995 tolerance), direction |
|---|---|---|---|---|---|
| profile | `parabolic` | A (2u − 1)² | mid-profile u = ½ | peak-to-peak (A at root and tip) | f_fα, transverse |
| profile | `linear` | A (u − ½) | mid-profile | peak-to-peak, start to tip | f_Hα, transverse |
| profile, helix | `table` | `values_um` at `position`, interpolated | where the values are 0 | — | no grade |
| helix | `linear` | A (v − ½) | mid-face v = ½ | peak-to-peak, face I to face II | f_Hβ, transverse |
| helix | `crowning` | A (2v − 1)² | mid-face | peak-to-peak (A at both face ends) | f_fβ, transverse |
| pitch | `alternating` | A (−1)^k per tooth | — | ± flank offset; pitch deviation 2A | f_pt / 2, reference |
| pitch | `random` | uniform in ± A per tooth, `seed` (`cumulative`: see below) | — | ± bound | f_pt, reference |
| pitch | `list` | `values_um` per tooth (`cumulative`: running sum, mean removed) | — | — | no grade |
| accumulated_pitch | `sinusoid` | A sin(2πk/z + φ) | 2πk/z = −φ | amplitude; 2A = F_p | F_p / 2, reference |
| accumulated_pitch | `list` | F_p,k per tooth | — | — | no grade |
| runout | — | e = F_r/2: the flank set moves by e sin(θ + φ) | — | `amount_um` = F_r | F_r, normal |

With a grade, write `random` pitch as `cumulative = true`: the values are then single pitch deviations inside
± f_pt, and tooth k's flank sits at their running sum (closed around the gear), which is how ISO 1328 defines
f_pt. Without it the values are independent flank offsets inside ± f_pt, and adjacent flanks differ by up to
2 f_pt: about a quarter of the pitches would be out of tolerance. (`helixdyn tolerance` draws pitch the
cumulative way and inspects each gear against f_pt and F_p; see docs/tolerance.md.)

A `grade` (0 … 12) replaces `amplitude_um` (`amount_um` for runout), never both; the tolerances are the
tabulated values of ISO 1328-1:1995 for the gear's module, reference diameter and face width (`helixdyn iso`
lists them): f_fα profile form, f_Hα profile slope, f_fβ helix form, f_Hβ helix slope, f_pt single pitch,
F_p total cumulative pitch, F_r radial runout; the direction is the one the standard measures in unless
`direction` is given.

A `measurement` table replaces the shapes by a measured gear: every tooth its own profile, helix and position
as the gear's measurement file gives them (docs/measurement.md; shapes given beside it are added to it). When
the measurement is against the unmodified involute (its header's `deviations_from = "involute"`, the default)
the flanks as measured include their relief and crowning, and the case's `[modifications]` of that gear are
not added again.
"""
