"""Case files (TOML): a thin loader that validates a file and builds the domain objects from it.

``load_case("yuan2018")`` loads a built-in case from ``helixdyn/cases``; any other argument is a path. A
`Case` holds the objects the runners take — the `GearPair`, the named `ErrorSet` objects (with the gears'
modifications merged in), the `LtcaModel` with the default torques and error set — and the raw ``[system]``
table, which `helixdyn.pipeline` turns into a `SystemModel`. The schema lives in this module (`PAIR`, `GEAR`,
`LTCA`, ...); ``docs/case-file.md`` is generated from it. Every error names the case-file key, the value and what
is allowed; errors raised by the domain objects name their quantity and are renamed here to the key.
(The module is long because the whole case-file schema, with the shape definitions, lives here.)
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path

from .contact.local import LAWS
from .contact.model import (
    COMPLIANCE_MODELS,
    FE_RESOLUTIONS,
    GEAR_BODIES,
    INTEGER_LIMITS,
    TOLERANCE_LIMITS,
    LtcaModel,
)
from .errors import CaseError, choose, positive_values, renamed, unknown_key
from .gear.deviations import Component, ErrorSet, GearErrors, Misalignment
from .gear.geometry import Gear, GearPair, Material
from .run_defaults import RunDefaults, parse_defaults
from .schema import MATERIAL, Field, is_plain_name, parse_table

META = {
    "name": Field("short name of the case (a plain name: it names the results folder)", "name", default=None),
    "title": Field("one-line description", "str", default=""),
    "citation": Field("where the data come from", "str", default=""),
    "assumptions": Field("values not taken from the source, each with its reasoning", "strs", default=()),
}
PAIR = {
    "normal_module_mm": Field("normal module m_n", unit="mm", ge=0.01, le=100),
    "normal_pressure_angle_deg": Field("normal pressure angle α_n", unit="deg", ge=5, lt=45),
    "helix_angle_deg": Field("reference helix angle β (hand set per gear)", unit="deg", ge=0, lt=45),
    "face_width_mm": Field("common face width b", unit="mm", ge=0.01, le=5000),
    "centre_distance_mm": Field("operating centre distance; default: zero backlash from the profile shifts",
                                unit="mm", gt=0, le=100_000, default=None),
}
GEAR = {
    "teeth": Field("number of teeth z", "int", ge=6, le=2000),
    "hand": Field("helix hand; helical pair: required on the pinion or the wheel (the other gets the opposite "
                  "hand); ignored on a spur pair", "str", choices=("right", "left", "spur"), default=None),
    "profile_shift": Field("profile shift coefficient x", ge=-1.5, le=2.5, default=0.0),
    "addendum_coefficient": Field("addendum h_a/m_n", gt=0, le=2, default=1.0),
    "bottom_clearance_coefficient": Field("bottom clearance c/m_n; dedendum = addendum + clearance", ge=0, le=1,
                                          default=None),
    "dedendum_coefficient": Field("basic rack dedendum h_fP/m_n (alternative to bottom clearance)", gt=0, le=3,
                                  default=None),
    "root_radius_coefficient": Field("basic rack root radius ρ_fP/m_n (ISO 53 profile A: 0.38)", gt=0, le=0.8,
                                     default=0.38),
    "bore_diameter_mm": Field("bore (shaft) diameter; 0 = solid with its shaft (see docs/gear-body.md)", unit="mm",
                              ge=0, le=100_000, default=0.0),
    "web_thickness_mm": Field("webbed blank: axial thickness of the web between hub and rim; 0 = solid blank "
                              "(full face width from the bore to the root circle)", unit="mm", ge=0, le=100_000,
                              default=0.0),
    "web_offset_mm": Field("webbed blank: web mid-plane from the face mid-plane, towards face II", unit="mm",
                           ge=-100_000, le=100_000, default=0.0),
    "hub_diameter_mm": Field("webbed blank: outer diameter of the hub (as wide as the face); 0 = the web starts at "
                             "the bore", unit="mm", ge=0, le=100_000, default=0.0),
    "rim_diameter_mm": Field("webbed blank: inner diameter of the rim carrying the teeth", unit="mm", ge=0,
                             le=100_000, default=0.0),
    **MATERIAL,
}
_POS, _PTS = INTEGER_LIMITS["positions_per_mesh"], INTEGER_LIMITS["points_per_line"]
LTCA = {
    "torques_Nm": Field("output torques on the driven wheel", "torques", unit="Nm", default=(100, 500, 1500)),
    "errors": Field("error set used by default (a name under [errors], or 'none')", "str", default="none"),
    "positions_per_mesh": Field("engagement positions per mesh period", "int", ge=_POS[0], le=_POS[1], default=32),
    "points_per_line": Field("face slices: points on a full-width contact line", "int", ge=_PTS[0], le=_PTS[1],
                             default=40),
    "compliance": Field("global compliance model", "str", choices=COMPLIANCE_MODELS, default="analytic"),
    "local_contact": Field("local contact law", "str", choices=LAWS, default="palmgren"),
    "face_coupling_mm": Field("analytic model: coupling length across the face (default: 0.4 normal module, "
                              "fitted to the FE compliance)",
                              unit="mm", gt=0, le=1000, default=None),
    "cycle": Field("span of positions: auto (period of the tooth-dependent errors), mesh, hunting (lcm of the "
                   "tooth numbers) or a number of mesh periods such as \"4\" (see docs/ltca.md)", "str",
                   default="auto"),
    "tolerance": Field("contact solver: load update / P at convergence", gt=TOLERANCE_LIMITS[0],
                       lt=TOLERANCE_LIMITS[1], default=1e-10),
    "fe_resolution": Field("FE compliance mesh resolution", "str", choices=FE_RESOLUTIONS, default="default"),
    "gear_body": Field("elastic: the gear bodies' local deformation in the mesh compliance and a gear-body element "
                       "per gear in [system]; rigid: rigid bodies and blanks (docs/gear-body.md)", "str",
                       choices=GEAR_BODIES, default="elastic"),
    "system_deflection": Field("couple the LTCA to the deflection of the [system] model: the shafts', bearings' "
                               "and gear bodies' misalignment under each torque, iterated with the load "
                               "distribution (docs/deflection.md); default: true with a [system] table, false "
                               "without one (false: the paper's model)", "bool", default=None),
    "system_deflection_tolerance_um": Field("coupling: largest change of the misalignment at convergence",
                                            unit="um", gt=0, lt=1, default=0.01),
}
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
TOP = ("case", "pair", "pinion", "wheel", "ltca", "modifications", "errors", "system", "dynamics", "design")


#: LtcaModel attribute -> [ltca] key, for error messages
_LTCA_KEYS = {k: f"ltca.{k}" for k in LtcaModel.__dataclass_fields__} | {"face_coupling": "ltca.face_coupling_mm"}
#: GearPair quantities -> case-file keys, for error messages
_PAIR_KEYS = {"centre_distance": "pair.centre_distance_mm", "transverse_contact_ratio": "pair",
              **{f"{g}.{k}": f"{g}.{k}_mm" for g in ("pinion", "wheel")
                 for k in ("bore_diameter", "rim_diameter", "web_thickness", "web_offset", "hub_diameter")}}


@dataclass(frozen=True)
class LtcaSettings:
    """The ``[ltca]`` table: default torques [N m] and error set, the `LtcaModel` and whether (and how) the LTCA
    is coupled to the deflection of the ``[system]`` model.

    The model's attributes read through (``case.ltca.compliance``)."""

    torques: tuple
    errors: str
    model: LtcaModel = field(default_factory=LtcaModel)
    system_deflection: bool = False  # couple the LTCA to the [system] model's deflection
    coupling: object = None  # deflection.iteration.CouplingSettings (None: the defaults)

    def __getattr__(self, name):
        if name != "model" and name in LtcaModel.__dataclass_fields__:
            return getattr(self.model, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")


@dataclass(frozen=True)
class Case:
    """A loaded case file: its gear pair, error sets, LTCA settings and raw tables (see `load_case`)."""

    name: str
    title: str
    citation: str
    assumptions: tuple
    pair: GearPair
    ltca: LtcaSettings
    error_sets: dict
    modifications: dict  # "pinion"/"wheel" -> GearErrors with modifications only
    raw: dict = field(repr=False, default_factory=dict)
    defaults: RunDefaults = field(default_factory=RunDefaults)  # the [dynamics] table
    source: str = ""

    def errors(self, name: str | None = None) -> ErrorSet:
        """The error set `name` (default: ltca.errors) with the gears' modifications merged in."""
        name = self.ltca.errors if name is None else name  # an empty name is an error, not the default
        choose("errors", name, sorted(self.error_sets), "error set")
        es = self.error_sets[name]
        return replace(es, **{g: _with_modifications(self.modifications[g], getattr(es, g))
                              for g in ("pinion", "wheel")})

    def torques(self, error_set: str | None = None) -> tuple:
        """The torques [N m] of an error set (its own list, else ``[ltca].torques_Nm``)."""
        es = self.error_sets.get(error_set or self.ltca.errors)
        return tuple(es.torques) if es is not None and es.torques else tuple(self.ltca.torques)

    def with_settings(self, **changes) -> Case:
        """A copy with some `LtcaModel` settings changed (``compliance="fe"``, ``points_per_line=20``, ...), or the
        coupling to the system's deflection (``system_deflection=False``; ``coupling=CouplingSettings(...)``)."""
        ltca = self.ltca
        if "system_deflection" in changes:
            coupled = changes.pop("system_deflection")
            if coupled and "system" not in self.raw:
                raise CaseError("system_deflection", f"case {self.name!r} has no [system] table to couple to")
            ltca = replace(ltca, system_deflection=bool(coupled))
        if "coupling" in changes:
            ltca = replace(ltca, coupling=changes.pop("coupling"))
        return replace(self, ltca=replace(ltca, model=ltca.model.replace(**changes)))

    def ltca_inputs(self, torques=None, errors=None, model: LtcaModel | None = None, **settings):
        """What `run_ltca` needs, with the case's defaults: ``(pair, error set, torques, model)``.

        Parameters
        ----------
        torques : sequence of float, optional
            Output torques [N m]; default: the error set's list, else ``[ltca].torques_Nm``.
        errors : str or ErrorSet, optional
            Error-set name (default ``[ltca].errors``) or an `ErrorSet`.
        model : LtcaModel, optional
            Replaces the case's model.
        **settings
            Changes to the model (``points_per_line=20``, ...).

        Returns
        -------
        tuple of (GearPair, ErrorSet, tuple of float, LtcaModel)
            The error set has the gears' modifications merged in; torques in N m.
        """
        es = errors if isinstance(errors, ErrorSet) else self.errors(errors)
        model = (model or self.ltca.model).replace(**settings) if settings else (model or self.ltca.model)
        torques = tuple(torques) if torques is not None else self.torques(es.name)
        return self.pair, es, torques, model

    @property
    def system(self):
        """The gear–shaft–bearing model of the `[system]` table (see docs/system.md and `helixdyn.pipeline`)."""
        from .pipeline import system_model
        return system_model(self)


def _with_modifications(modifications: GearErrors, errors: GearErrors) -> GearErrors:
    """A gear's deviations with the case's modifications, unless they are measured flanks as made (which have the
    modifications in them already)."""
    if errors.flanks is not None and errors.flanks.includes_modifications:
        return errors
    return modifications.merged(errors)


def builtin_cases() -> list[str]:
    """Names of the built-in cases (``helixdyn/cases/*.toml``)."""
    return sorted(p.name[:-5] for p in resources.files("helixdyn.cases").iterdir() if p.name.endswith(".toml"))


def load_case(name_or_path) -> Case:
    """Load a built-in case by name or a case file by path.

    Parameters
    ----------
    name_or_path : str or path-like
        A built-in case (`builtin_cases`: "yuan2018", ...) or a TOML file.

    Returns
    -------
    Case
        The validated case: gear pair, error sets, LTCA settings (SI units) and the raw tables.

    Examples
    --------
    >>> case = load_case("yuan2018")
    >>> case.pair.pinion.teeth, case.ltca.errors, round(case.pair.normal_module, 6)
    (20, 'short', 0.01)
    """
    text, source = _read(name_or_path)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError("", f"{source}: not valid TOML ({exc})") from None
    return parse_case(raw, source)


def _read(name_or_path):
    s = str(name_or_path)
    path = Path(s)
    if path.suffix == ".toml" or path.exists() or "/" in s:
        if not path.is_file():
            raise CaseError("case", f"file not found: {s}")
        return path.read_text(encoding="utf-8"), str(path)
    choose("case", s, builtin_cases(), "built-in case", "or give a path to a .toml file")
    return resources.files("helixdyn.cases").joinpath(f"{s}.toml").read_text(encoding="utf-8"), f"builtin:{s}"


def _folder(source: str) -> Path:
    """The folder that files named in a case (measurements) are relative to: the case file's (the built-in cases'
    folder for a built-in case)."""
    if source.startswith("builtin:"):
        return Path(str(resources.files("helixdyn.cases")))
    return Path(source).parent if source else Path.cwd()


def _gear(raw, path) -> Gear:
    g = parse_table(raw, path, GEAR)
    if g["bottom_clearance_coefficient"] is not None and g["dedendum_coefficient"] is not None:
        raise CaseError(f"{path}.dedendum_coefficient", "give either dedendum_coefficient or "
                        "bottom_clearance_coefficient, not both")
    if g["dedendum_coefficient"] is not None:
        dedendum = g["dedendum_coefficient"]
    else:
        dedendum = g["addendum_coefficient"] + (0.25 if g["bottom_clearance_coefficient"] is None
                                                else g["bottom_clearance_coefficient"])
    mat = Material(g["youngs_modulus"], g["poisson_ratio"], g["density"])
    return Gear(teeth=g["teeth"], hand=g["hand"] or "spur", profile_shift=g["profile_shift"],
                addendum_coefficient=g["addendum_coefficient"], dedendum_coefficient=dedendum,
                root_radius_coefficient=g["root_radius_coefficient"], bore_diameter=g["bore_diameter"],
                rim_diameter=g["rim_diameter"], web_thickness=g["web_thickness"], web_offset=g["web_offset"],
                hub_diameter=g["hub_diameter"], material=mat)


def _grade_amplitude(c: dict, path: str, kind: str, pair: GearPair, gear: Gear):
    """(amplitude [m], direction) from ``grade`` (`iso1328.deviation_amplitude`), or (None, None) without one."""
    if c.get("grade") is None:
        return None, None
    value_key = "amount" if kind == "runout" else "amplitude"
    if c.get(value_key) is not None:
        raise CaseError(f"{path}.grade", f"give either {value_key}_um or grade, not both")
    from .gear.iso1328 import deviation_amplitude
    with renamed({"shape": f"{path}.grade"}):
        return deviation_amplitude(kind, c.get("shape", "") if kind != "runout" else "", c["grade"],
                                   pair.normal_module, 2 * pair.reference_radius(gear), pair.face_width)


def _component(raw, path, fields, pair: GearPair, gear: Gear) -> Component:
    comp = _parse_component(raw, path, fields, pair, gear)
    values = [abs(comp.amplitude), *map(abs, comp.values)]
    if max(values) > pair.normal_module:  # a deviation that removes more than a module is no longer a gear
        given = next((k for k in ("amplitude_um", "amount_um", "values_um", "grade") if k in (raw or {})), "")
        raise CaseError(f"{path}.{given}" if given else path,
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
        raise CaseError(f"{path}.values_um", "is required for shape 'list'")
    if fields is PITCH:
        amplitude = graded if graded is not None else c["amplitude"]
        if shape == "random" and amplitude is None:
            raise CaseError(path, "random pitch needs amplitude_um or grade")
        if shape == "alternating" and amplitude is None:
            raise CaseError(f"{path}.amplitude_um", "is required for shape 'alternating' (or give grade)")
        return Component(shape=shape, amplitude=amplitude or 0.0, values=tuple(c["values"] or ()),
                         seed=c["seed"], cumulative=c["cumulative"], direction=direction)
    if shape == "table":
        if c.get("grade") is not None:
            raise CaseError(f"{path}.grade", "a table gives its values itself; remove grade")
        pos, vals = c.get("position"), c.get("values")
        if pos is None or vals is None or len(pos) != len(vals) or len(pos) < 2:
            raise CaseError(path, "a table needs 'position' and 'values_um' lists of equal length >= 2")
        if any(b <= a for a, b in zip(pos, pos[1:])) or pos[0] < 0 or pos[-1] > 1:
            raise CaseError(f"{path}.position", f"must increase strictly within [0, 1], got {pos}")
        return Component(shape=shape, position=tuple(pos), values=tuple(vals), direction=direction)
    if "amount_um" in fields:
        amount = graded if graded is not None else c["amount"]
        if amount is None:
            raise CaseError(f"{path}.amount_um", "is required" + (" (or give grade)" if "grade" in fields else ""))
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


def _gear_errors(raw, path, spec, pair: GearPair, gear: Gear, folder: Path | None = None) -> GearErrors:
    if raw is None:
        return GearErrors()
    if not isinstance(raw, dict):
        raise CaseError(path, f"must be a table, got {raw!r}")
    for key in raw:
        if key not in spec:
            raise unknown_key(path, key, spec)
    comps = {k: _component(v, f"{path}.{k}", spec[k], pair, gear) for k, v in raw.items() if k != "measurement"}
    if "measurement" in raw:
        name = path.rsplit(".", 1)[-1]  # errors.NAME.pinion | wheel
        comps["flanks"] = _measured(raw["measurement"], f"{path}.measurement", pair, name, folder or Path.cwd())
    if "pitch" in comps and comps["pitch"].shape == "list" and len(comps["pitch"].values) != gear.teeth:
        raise CaseError(f"{path}.pitch.values_um", f"needs one value per tooth ({gear.teeth}), got "
                                                   f"{len(comps['pitch'].values)}")
    if "accumulated_pitch" in comps and comps["accumulated_pitch"].shape == "list" and len(
            comps["accumulated_pitch"].values) != gear.teeth:
        raise CaseError(f"{path}.accumulated_pitch.values_um", f"needs one value per tooth ({gear.teeth})")
    for k in ("tip_relief", "root_relief", "end_relief"):
        if k in comps:
            limit = pair.path_length if k != "end_relief" else pair.face_width / 2
            if comps[k].length > limit * (1 + 1e-9):
                raise CaseError(f"{path}.{k}.length_mm", f"must be <= {limit * 1e3:.3f} mm, got "
                                                         f"{comps[k].length * 1e3:g} mm")
    return GearErrors(**comps)


def _helical_hands(raw, pinion: Gear, wheel: Gear):
    """Hands of a helical pair: both given and opposite, or one given (the other is the opposite one)."""
    given = {g: raw[g].get("hand") for g in ("pinion", "wheel")}
    opposite = {"right": "left", "left": "right"}
    if given["pinion"] is None and given["wheel"] is None:
        raise CaseError("pinion.hand", "is required for a helical pair (helix_angle_deg > 0): 'right' or 'left' "
                                       "(the wheel gets the opposite hand unless wheel.hand is given)")
    for g in ("pinion", "wheel"):
        if given[g] == "spur" and None in given.values():
            raise CaseError(f"{g}.hand", "'spur' needs pair.helix_angle_deg = 0; give 'right' or 'left'")
    if given["pinion"] is None:
        return replace(pinion, hand=opposite[wheel.hand]), wheel
    if given["wheel"] is None:
        return pinion, replace(wheel, hand=opposite[pinion.hand])
    if pinion.hand == wheel.hand or "spur" in (pinion.hand, wheel.hand):
        raise CaseError("wheel.hand", f"an external helical pair needs opposite hands, got pinion {pinion.hand!r} "
                                      f"and wheel {wheel.hand!r}")
    return pinion, wheel


def parse_case(raw: dict, source: str = "") -> Case:
    """Validate a case read from TOML (a dict) and build its objects; `source` names it in messages."""
    for key in raw:
        if key not in TOP:
            raise unknown_key("", key, TOP)
    for key in ("pair", "pinion", "wheel"):
        if key not in raw:
            raise CaseError(key, "table is required")
    for key, value in raw.items():
        if not isinstance(value, dict):
            raise CaseError(key, f"must be a table ([{key}]), got {value!r}"[:200])
    meta = parse_table(raw.get("case"), "case", META)
    p = parse_table(raw["pair"], "pair", PAIR)
    pinion, wheel = _gear(raw["pinion"], "pinion"), _gear(raw["wheel"], "wheel")
    if p["helix_angle"] == 0:
        pinion, wheel = replace(pinion, hand="spur"), replace(wheel, hand="spur")
    else:
        pinion, wheel = _helical_hands(raw, pinion, wheel)
    keys = dict(_PAIR_KEYS)
    for g in ("pinion", "wheel"):
        if "bottom_clearance_coefficient" in raw[g]:
            keys[f"{g}.dedendum_coefficient"] = f"{g}.bottom_clearance_coefficient"
    with renamed(keys):
        pair = GearPair(pinion, wheel, p["normal_module"], p["normal_pressure_angle"], p["helix_angle"],
                        p["face_width"], p["centre_distance"])
        pair.validate()
    s = parse_table(raw.get("ltca"), "ltca", LTCA)
    torques = positive_values("ltca.torques_Nm", s.pop("torques"))
    errors = s.pop("errors")
    coupled, tolerance = s.pop("system_deflection"), s.pop("system_deflection_tolerance")
    if coupled and "system" not in raw:
        raise CaseError("ltca.system_deflection", "true needs a [system] table (the shafts and bearings whose "
                                                  "deflection the LTCA is coupled to)")
    from .deflection.iteration import CouplingSettings
    with renamed(_LTCA_KEYS):
        settings = LtcaSettings(torques=torques, errors=errors, model=LtcaModel(**s),
                                system_deflection="system" in raw if coupled is None else coupled,
                                coupling=CouplingSettings(tolerance=tolerance))
    mods_raw = raw.get("modifications") or {}
    for key in mods_raw:
        if key not in ("pinion", "wheel"):
            raise unknown_key("modifications", key, ("pinion", "wheel"))
    mods = {g: _gear_errors(mods_raw.get(g), f"modifications.{g}", MODIFICATIONS, pair, getattr(pair, g))
            for g in ("pinion", "wheel")}
    sets = {"none": ErrorSet(name="none", description="error-free flanks (modifications only)")}
    folder = _folder(source)
    for name, body in (raw.get("errors") or {}).items():
        path = f"errors.{name}"
        e = parse_table(body, path, ERROR_SET)
        if e["torques"] is not None:
            positive_values(f"{path}.torques_Nm", e["torques"])
        mis = parse_table(e["misalignment"], f"{path}.misalignment", MISALIGNMENT)
        sets[name] = ErrorSet(
            name=name, description=e["description"],
            pinion=_gear_errors(e["pinion"], f"{path}.pinion", GEAR_ERRORS, pair, pair.pinion, folder),
            wheel=_gear_errors(e["wheel"], f"{path}.wheel", GEAR_ERRORS, pair, pair.wheel, folder),
            misalignment=Misalignment(mis["in_plane"], mis["out_of_plane"]),
            torques=tuple(e["torques"] or ()))
    choose("ltca.errors", settings.errors, sorted(sets), "error set")
    name = meta["name"] or Path(source).stem.replace("builtin:", "")
    if not is_plain_name(name):
        raise CaseError("case.name", f"the file name {name!r} is not a plain name (it would name the results "
                                     f"folder); give [case] name = \"...\" (letters, digits, _ - .)")
    return Case(name=name, title=meta["title"],
                citation=meta["citation"], assumptions=tuple(meta["assumptions"] or ()), pair=pair,
                ltca=settings, error_sets=sets, modifications=mods, raw=raw, source=source,
                defaults=parse_defaults(raw.get("dynamics"), sets))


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


def schema_markdown() -> str:
    """The case-file reference (docs/case-file.md): every table and key, the deviation shapes, `[system]`."""
    from .schema import describe
    from .system import case_schema as sy
    parts = ["# Case file reference", "",
             "Generated from `helixdyn/case.py` and `helixdyn/system/case_schema.py` "
             "(`python -m helixdyn.case > docs/case-file.md`). Units are in the key names; values are converted to "
             "SI on load. Pinion = gear 1 = driving gear. `helixdyn init` writes a documented example case.", ""]
    from .run_defaults import DYNAMICS
    for title, spec in (("[case]", META), ("[pair]", PAIR), ("[pinion] and [wheel]", GEAR), ("[ltca]", LTCA),
                        ("[dynamics]", DYNAMICS),
                        ("[errors.NAME]", ERROR_SET), ("[errors.NAME.misalignment]", MISALIGNMENT),
                        ("[errors.NAME.pinion|wheel].profile", PROFILE), ("….helix", HELIX), ("….pitch", PITCH),
                        ("….accumulated_pitch", ACCUMULATED), ("….runout", RUNOUT), ("….measurement", MEASUREMENT),
                        ("[modifications.pinion|wheel].tip_relief / root_relief / end_relief", RELIEF),
                        ("[modifications.pinion|wheel].crowning", CROWNING),
                        ("[modifications.pinion|wheel].helix_slope", HELIX_SLOPE)):
        parts.append(describe(spec, title))
    parts.append(SHAPES_DOC)
    from .design import case_table as de
    parts += ["## Microgeometry design: `[design]`", "",
              "Read by `helixdyn design` (docs/design.md): the modifications to design, each parameter a number "
              "(fixed) or a range `[low, high]` (free), the load spectrum, the objective and the limits.", ""]
    for title, spec in (("[design]", de.DESIGN), ("[design.robust]", de.ROBUST),
                        ("[design.pinion|wheel|both].tip_relief / root_relief / end_relief / crowning / helix_slope",
                         de.MODIFICATION)):
        parts.append(describe(spec, title))
    parts += ["## The gear–shaft–bearing system: `[system]`", "",
              "Needed by `helixdyn static` and `helixdyn modes` (the model is described in docs/system.md).", ""]
    for title, spec in (("[system]", sy.SYSTEM), ("[system.shafts.NAME]", sy.SHAFT),
                        ("[system.shafts.NAME].segments[]", sy.SEGMENT), ("[system.bearings.NAME]", sy.BEARING),
                        ("[system.gears.pinion|wheel]", sy.GEAR_BLANK), ("[system.mesh]", sy.MESH),
                        ("[system.power]", sy.POWER), ("[system.damping]", sy.DAMPING),
                        ("[system.lumped]", sy.LUMPED)):
        parts.append(describe(spec, title))
    return "\n".join(parts)


if __name__ == "__main__":
    print(schema_markdown())
