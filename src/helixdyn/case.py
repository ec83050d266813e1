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

from .case_deviations import parse_error_sets, parse_modifications
from .contact.local import LAWS
from .contact.model import (
    COMPLIANCE_MODELS,
    FE_RESOLUTIONS,
    GEAR_BODIES,
    INTEGER_LIMITS,
    TOLERANCE_LIMITS,
    LtcaModel,
)
from .errors import InputError, choose, positive_values, renamed, unknown_key
from .gear.deviations import ErrorSet, GearErrors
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
    is coupled to the deflection of the ``[system]`` model (the model's settings: ``case.ltca.model``)."""

    torques: tuple
    errors: str
    model: LtcaModel = field(default_factory=LtcaModel)
    system_deflection: bool = False  # couple the LTCA to the [system] model's deflection
    coupling: object = None  # deflection.iteration.CouplingSettings (None: the defaults)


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
                raise InputError("system_deflection", f"case {self.name!r} has no [system] table to couple to")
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
        raise InputError("", f"{source}: not valid TOML ({exc})") from None
    return parse_case(raw, source)


def _read(name_or_path):
    s = str(name_or_path)
    path = Path(s)
    if path.suffix == ".toml" or path.exists() or "/" in s:
        if not path.is_file():
            raise InputError("case", f"file not found: {s}")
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
        raise InputError(f"{path}.dedendum_coefficient", "give either dedendum_coefficient or "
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

def _helical_hands(raw, pinion: Gear, wheel: Gear):
    """Hands of a helical pair: both given and opposite, or one given (the other is the opposite one)."""
    given = {g: raw[g].get("hand") for g in ("pinion", "wheel")}
    opposite = {"right": "left", "left": "right"}
    if given["pinion"] is None and given["wheel"] is None:
        raise InputError("pinion.hand", "is required for a helical pair (helix_angle_deg > 0): 'right' or 'left' "
                                       "(the wheel gets the opposite hand unless wheel.hand is given)")
    for g in ("pinion", "wheel"):
        if given[g] == "spur" and None in given.values():
            raise InputError(f"{g}.hand", "'spur' needs pair.helix_angle_deg = 0; give 'right' or 'left'")
    if given["pinion"] is None:
        return replace(pinion, hand=opposite[wheel.hand]), wheel
    if given["wheel"] is None:
        return pinion, replace(wheel, hand=opposite[pinion.hand])
    if pinion.hand == wheel.hand or "spur" in (pinion.hand, wheel.hand):
        raise InputError("wheel.hand", f"an external helical pair needs opposite hands, got pinion {pinion.hand!r} "
                                      f"and wheel {wheel.hand!r}")
    return pinion, wheel


def parse_case(raw: dict, source: str = "") -> Case:
    """Validate a case read from TOML (a dict) and build its objects; `source` names it in messages."""
    for key in raw:
        if key not in TOP:
            raise unknown_key("", key, TOP)
    for key in ("pair", "pinion", "wheel"):
        if key not in raw:
            raise InputError(key, "table is required")
    for key, value in raw.items():
        if not isinstance(value, dict):
            raise InputError(key, f"must be a table ([{key}]), got {value!r}"[:200])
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
        raise InputError("ltca.system_deflection", "true needs a [system] table (the shafts and bearings whose "
                                                  "deflection the LTCA is coupled to)")
    from .deflection.iteration import CouplingSettings
    with renamed(_LTCA_KEYS):
        settings = LtcaSettings(torques=torques, errors=errors, model=LtcaModel(**s),
                                system_deflection="system" in raw if coupled is None else coupled,
                                coupling=CouplingSettings(tolerance=tolerance))
    mods = parse_modifications(raw.get("modifications"), pair)
    sets = parse_error_sets(raw.get("errors"), pair, _folder(source))
    choose("ltca.errors", settings.errors, sorted(sets), "error set")
    name = meta["name"] or Path(source).stem.replace("builtin:", "")
    if not is_plain_name(name):
        raise InputError("case.name", f"the file name {name!r} is not a plain name (it would name the results "
                                     f"folder); give [case] name = \"...\" (letters, digits, _ - .)")
    return Case(name=name, title=meta["title"],
                citation=meta["citation"], assumptions=tuple(meta["assumptions"] or ()), pair=pair,
                ltca=settings, error_sets=sets, modifications=mods, raw=raw, source=source,
                defaults=parse_defaults(raw.get("dynamics"), sets))
