"""Field specifications for case-file tables: types, units, ranges, defaults, documentation.

A table is parsed with ``parse_table(raw, path, fields)``: unknown keys are rejected with a did-you-mean,
values are checked against their type and range and converted to SI with the factor of the field's unit, and
returned under their SI name — the key without its unit suffix (``normal_module_mm = 10`` → ``normal_module``
= 0.01). Errors name the field, the value and what is allowed.
"""
from __future__ import annotations

import math
import numbers
import re
from dataclasses import dataclass
from typing import Any

from .errors import TORQUE_LIMITS, InputError, choose, positive_values, unknown_key

_MISSING = object()

#: unit -> factor to SI, for the unit suffixes used in key names
UNITS = {"mm": 1e-3, "um": 1e-6, "deg": math.pi / 180.0, "GPa": 1e9, "Nm": 1.0, "rpm": 2 * math.pi / 60,
         "kg_m3": 1.0, "": 1.0}


#: a plain name (of a case, a run folder): letters, digits, space and ``_ - . + , ( ) =``, not starting with a dot,
#: a dash or a space, at most 100 characters — never a path, never hidden, never an option
PLAIN_NAME = re.compile(r"[^\W_][\w .+,()=-]{0,99}")


def is_plain_name(value) -> bool:
    """True for a plain name (`PLAIN_NAME`): usable as a file or folder name on every system, never a path."""
    return isinstance(value, str) and PLAIN_NAME.fullmatch(value) is not None and value.strip() == value


#: kinds checked by type only: kind -> (test, what the message says is allowed). "tables" (a list of tables or
#: rows) is checked further by the section's own parser.
_PLAIN = {
    "str": (lambda v: isinstance(v, str), "a string"),
    "name": (is_plain_name, "a plain name (letters, digits, space, _ - . + , ( ) =; at most 100 characters; not a "
                            "path)"),
    "bool": (lambda v: isinstance(v, bool), "true or false"),
    "strs": (lambda v: isinstance(v, list) and all(isinstance(x, str) for x in v), "a list of strings"),
    "table": (lambda v: isinstance(v, dict), "a table"),
    "tables": (lambda v: isinstance(v, list), "a list"),
}


@dataclass(frozen=True)
class Field:
    """One key of a case table. ``unit`` is the unit the user writes; values are scaled to SI."""

    doc: str
    kind: str = "float"  # float | int | str | name | bool | floats | torques | strs | table | tables
    unit: str = ""
    default: Any = _MISSING
    gt: float | None = None  # exclusive lower bound (in the user's unit)
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    choices: tuple | None = None

    @property
    def required(self) -> bool:
        """True when the key has no default."""
        return self.default is _MISSING

    def allowed(self) -> str:
        """The range as text ("> 0 mm and <= 45 deg"); empty without bounds."""
        parts = []
        u = f" {self.unit}" if self.unit else ""
        if self.gt is not None:
            parts.append(f"> {self.gt:g}{u}")
        if self.ge is not None:
            parts.append(f">= {self.ge:g}{u}")
        if self.lt is not None:
            parts.append(f"< {self.lt:g}{u}")
        if self.le is not None:
            parts.append(f"<= {self.le:g}{u}")
        return " and ".join(parts)

    def check(self, path: str, value):
        """Validate one value at case-file `path` and return it in SI (unit factor applied)."""
        u = f" {self.unit}" if self.unit else ""
        if self.choices is not None:
            return choose(path, value, self.choices)
        if self.kind in _PLAIN:
            accepts, what = _PLAIN[self.kind]
            if not accepts(value):
                raise InputError(path, f"must be {what}, got {_brief(value)}")
            return value
        if self.kind == "torques":  # the one check (and wording) of every torque list, CLI or file
            if not isinstance(value, (list, tuple)):
                raise InputError(path, f"must be a list of torques > 0 N m, got {value!r}")
            return list(positive_values(path, value))
        if self.kind == "floats":
            if not isinstance(value, (list, tuple)) or not value:
                raise InputError(path, f"must be a non-empty list of numbers, got {value!r}")
            return [self._number(f"{path}[{i}]", v, u) * UNITS[self.unit] for i, v in enumerate(value)]
        number = self._number(path, value, u)
        return number * UNITS[self.unit] if self.kind == "float" else number

    def _number(self, path, value, u):
        integer = self.kind == "int"
        if isinstance(value, bool) or not isinstance(value, numbers.Integral if integer else numbers.Real):
            what = "an integer" if integer else f"a number{u and ' in' + u}"
            raise InputError(path, f"must be {what}{' ' + self.allowed() if integer and self.allowed() else ''}, "
                                  f"got {value!r}")
        # integers of any size compare exactly with the bounds (math.isfinite(10**400) would overflow)
        finite = isinstance(value, numbers.Integral) or math.isfinite(value)
        bad = (not finite or (self.gt is not None and not value > self.gt)
               or (self.ge is not None and not value >= self.ge)
               or (self.lt is not None and not value < self.lt) or (self.le is not None and not value <= self.le))
        if not bad and not integer and not math.isfinite(float(value) * UNITS.get(self.unit, 1.0)):
            bad = True  # beyond the float range in SI
        if bad:
            what = "an integer" if integer else "a finite number"
            raise InputError(path, f"must be {what} {self.allowed()}, got {_shown(value, u)}".replace("  ", " "))
        return int(value) if integer else float(value)


def _brief(value, width: int = 60) -> str:
    """`repr(value)`, cut to `width` characters (a 300-character string is not repeated in a one-line error)."""
    text = repr(value)
    return text if len(text) <= width else f"{text[:width - 1]}… ({len(text)} characters)"


def _shown(value, unit: str = "") -> str:
    """A number as a message shows it, with its unit; a huge integer by its size (never thousands of digits)."""
    if isinstance(value, numbers.Integral) and abs(value) >= 10**20:
        return f"{'a negative' if value < 0 else 'an'} integer of {len(str(abs(value)))} digits"
    return f"{value!r}{unit}"


def check_number(field: str, value, *, integer: bool = False, unit: str = "", gt=None, ge=None, lt=None,
                 le=None, doc: str = ""):
    """Check one number against bounds (in its own unit, no conversion) with the schema's wording.

    Parameters
    ----------
    field : str
        Quantity named in the message.
    value : int or float
        The value.
    integer : bool
        The value must be an integer.
    unit : str
        Unit shown in the message.
    gt, ge, lt, le : float, optional
        Exclusive / inclusive bounds.
    doc : str
        Unused; documents the quantity at the call site.

    Returns
    -------
    int or float

    >>> check_number("teeth", 20, integer=True, ge=5)
    20
    >>> check_number("face_width_mm", 0.0, gt=0, unit="mm")
    Traceback (most recent call last):
    helixdyn.errors.InputError: face_width_mm: must be a finite number > 0 mm, got 0.0 mm
    """
    spec = Field(doc, "int" if integer else "float", unit=unit, gt=gt, ge=ge, lt=lt, le=le)
    return spec._number(field, value, f" {unit}" if unit else "")


#: the material of a gear or of the shafts ([pinion], [wheel], [system.material])
MATERIAL = {
    "youngs_modulus_GPa": Field("Young's modulus E", unit="GPa", ge=0.01, le=2000, default=206.0),
    "poisson_ratio": Field("Poisson's ratio ν", gt=0, lt=0.5, default=0.3),
    "density_kg_m3": Field("density ρ", unit="kg_m3", ge=1, le=30_000, default=7850.0),
}


def si_name(key: str, field: Field) -> str:
    """The key without its unit suffix (``face_width_mm`` → ``face_width``): the value is in SI under it."""
    suffix = f"_{field.unit}"
    return key[:-len(suffix)] if field.unit and key.endswith(suffix) else key


def parse_table(raw, path: str, fields: dict[str, Field]) -> dict:
    """Validate `raw` (a dict from TOML) against `fields`.

    Parameters
    ----------
    raw : dict or None
        The table as read from TOML (None: empty).
    path : str
        Case-file path of the table, for messages (``"pinion"``, ``"system.power"``).
    fields : dict of str to Field
        The schema.

    Returns
    -------
    dict
        Values in SI under their SI names (`si_name`), defaults filled in.
    """
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise InputError(path, f"must be a table, got {raw!r}")
    for key in raw:
        if key not in fields:
            raise unknown_key(path, key, fields)
    out = {}
    for key, field in fields.items():
        sub = f"{path}.{key}" if path else key
        if key in raw:
            out[si_name(key, field)] = field.check(sub, raw[key])
        elif field.required:
            raise InputError(sub, f"is required ({field.doc})")
        else:
            d = field.default
            if d is not None and field.kind == "float":
                d = d * UNITS[field.unit]
            elif d is not None and field.kind in ("floats", "torques"):
                d = [v * UNITS[field.unit] for v in d]
            out[si_name(key, field)] = d
    return out


def describe(fields: dict[str, Field], title: str) -> str:
    """Markdown table documenting a schema (used to generate docs/case-file.md)."""
    lines = [f"### `{title}`", "", "| key | type | default | allowed | meaning |", "|---|---|---|---|---|"]
    for key, f in fields.items():
        default = "required" if f.required else ("—" if f.default is None else f"`{f.default}`")
        allowed = f.allowed() or (", ".join(map(str, f.choices)) if f.choices else "")
        lo, hi = TORQUE_LIMITS
        kind, allowed = ("floats", f"each {lo:g} .. {hi:g}") if f.kind == "torques" else (f.kind, allowed)
        lines.append(f"| `{key}` | {kind} | {default} | {allowed} | {f.doc} |")
    return "\n".join(lines) + "\n"
