"""Errors raised for bad input and for numerical failures, and the helpers that word them.

`InputError` is what a user sees: one line naming the quantity, the value and what is allowed. Domain objects
(`GearPair`, `LtcaModel`, `SystemModel`, ...) name the quantity as a Python user knows it (``centre_distance``,
``bearings.b1.stiffness``); the case-file layer renames it to the case-file path (``pair.centre_distance_mm``)
with `renamed`. The CLI turns any `HelixdynError` into a message and exit code 2, without a traceback.

"""
from __future__ import annotations

import contextlib
import difflib
import math


class HelixdynError(Exception):
    """Base class of all helixdyn errors."""


class InputError(HelixdynError, ValueError):
    """Invalid input: names the quantity (or case-file path) in ``field``, the value and what is allowed.

    Parameters
    ----------
    field : str
        The quantity (``"torques"``) or case-file path (``"ltca.torques_Nm"``); empty for a whole-input error.
    message : str
        What is wrong and what is allowed.
    """

    def __init__(self, field: str, message: str):
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}" if field else message)

    def __reduce__(self):  # pickled whole: a worker's error reaches the caller as it was raised
        return type(self), (self.field, self.message)


class ConvergenceError(HelixdynError, RuntimeError):
    """A numerical solver did not reach its tolerance."""


class WriteError(HelixdynError, OSError):
    """Results could not be written (a full disk, no permission): one line; nothing of the run was kept."""


def did_you_mean(word: str, choices) -> str:
    """Return ``"; did you mean 'x'?"`` for the closest choice, or ``""``.

    A choice also matches through its parts, so 'modul' finds 'normal_module_mm'.

    >>> did_you_mean("modul", ["normal_module_mm", "face_width_mm"])
    "; did you mean 'normal_module_mm'?"
    """
    variants = {}
    for choice in choices:
        choice = str(choice)
        parts = choice.split("_")
        for v in [choice] + parts + ["_".join(parts[:-1])] + ["_".join(parts[i:i + 2]) for i in range(len(parts) - 1)]:
            if len(v) >= 3:
                variants.setdefault(v, choice)
    close = difflib.get_close_matches(str(word), list(variants), n=1, cutoff=0.75)
    return f"; did you mean '{variants[close[0]]}'?" if close else ""


def unknown_key(field: str, key: str, allowed) -> InputError:
    """The error for a key that a table does not have (with a did-you-mean)."""
    allowed = sorted(allowed)
    return InputError(f"{field}.{key}" if field else key,
                      f"unknown key{did_you_mean(key, allowed)} (allowed: {', '.join(allowed)})")


def choose(field: str, value, choices, what: str = "", note: str = ""):
    """Return `value` if it is one of `choices`, else raise a one-line `InputError` with a did-you-mean.

    Parameters
    ----------
    field : str
        Quantity or case-file path named in the message.
    value : object
        The value given.
    choices : iterable
        What is allowed.
    what : str
        What the value is ("error set", "node", ...), to start the message.
    note : str
        Appended in parentheses (e.g. "or give a path to a .toml file").

    Returns
    -------
    object
        `value`, when allowed.

    >>> choose("law", "weber", ("palmgren", "weber"))
    'weber'
    >>> choose("law", "webber", ("palmgren", "weber"), "contact law")
    Traceback (most recent call last):
    helixdyn.errors.InputError: law: contact law must be one of palmgren, weber, got 'webber'; did you mean 'weber'?
    """
    choices = list(choices)
    if value in choices:
        return value
    names = [str(c) for c in choices]
    head = f"{what} must" if what else "must"
    raise InputError(field, f"{head} be one of {', '.join(names)}, got {value!r}{did_you_mean(str(value), names)}"
                            + (f" ({note})" if note else ""))


#: the range of every torque [N m] (output torque on the driven wheel) and pinion speed [r/min] helixdyn accepts:
#: far beyond any gear drive (ISO 6336 load warnings flag what steel cannot carry), far above round-off
TORQUE_LIMITS = (1e-3, 1e10)
SPEED_LIMITS_RPM = (1e-3, 1e6)
_LIMITS = {"N m": TORQUE_LIMITS, "r/min": SPEED_LIMITS_RPM}


def positive_values(field: str, values, unit: str = "N m", what: str = "torques") -> tuple[float, ...]:
    """Check a non-empty list of finite numbers > 0 (torques, speeds) inside their range (`TORQUE_LIMITS`,
    `SPEED_LIMITS_RPM` by `unit`); return it as a tuple of floats.

    Parameters
    ----------
    field : str
        Quantity or case-file path named in the message.
    values : float or sequence of float
        The values given (in `unit`).
    unit : str
        Unit of the values, for the message.
    what : str
        What the values are, for the message.

    Returns
    -------
    tuple of float
        The values, in `unit`.

    >>> positive_values("torques", [100, 2500])
    (100.0, 2500.0)
    """
    lo, hi = _LIMITS.get(unit, (0.0, math.inf))
    unit = f" {unit}" if unit else ""
    seq = [values] if isinstance(values, (int, float)) else list(values)
    if not seq:
        raise InputError(field, f"needs at least one value ({what} > 0{unit})")
    for v in seq:
        if isinstance(v, bool) or not isinstance(v, (int, float)) and not hasattr(v, "__float__"):
            raise InputError(field, f"{what} must be numbers > 0{unit}, got {v!r}")
        try:
            number = float(v)
        except OverflowError:  # an integer beyond the float range
            raise InputError(field, f"{what} must be finite numbers > 0{unit}, got an integer of "
                                    f"{len(str(abs(int(v))))} digits") from None
        if not math.isfinite(number):
            raise InputError(field, f"{what} must be finite numbers > 0{unit}, got {float(v):g}")
        if not float(v) > 0:
            raise InputError(field, f"{what} must be > 0{unit}, got {float(v):g}")
        if not lo <= float(v) <= hi:
            raise InputError(field, f"{what} must be within {lo:g} .. {hi:g}{unit}, got {float(v):g}")
    return tuple(float(v) for v in seq)


def distinct_positive_values(field: str, values, unit: str = "N m", what: str = "torques") -> tuple[float, ...]:
    """`positive_values` that also rejects repeated values (operating points of one run); order kept.

    >>> distinct_positive_values("torque", [300, 2500])
    (300.0, 2500.0)
    """
    out = positive_values(field, values, unit, what)
    if len(set(out)) != len(out):
        raise InputError(field, f"{what} must be distinct, got {[f'{x:g}' for x in out]}")
    return out


@contextlib.contextmanager
def renamed(mapping):
    """Re-raise `InputError` with its field translated by `mapping` (e.g. quantity → case-file path).

    ``mapping`` is a dict of field → new field (a field ``a.b`` also matches the key ``a`` and keeps its tail)
    or a callable field → new field (or None to keep it).

    >>> with renamed({"centre_distance": "pair.centre_distance_mm"}):
    ...     raise InputError("centre_distance", "too small")
    Traceback (most recent call last):
    helixdyn.errors.InputError: pair.centre_distance_mm: too small
    """
    try:
        yield
    except InputError as exc:
        new = _rename(exc.field, mapping)
        if new is None or new == exc.field:
            raise
        raise InputError(new, exc.message) from None


def _rename(field: str, mapping):
    if callable(mapping):
        return mapping(field)
    if field in mapping:
        return mapping[field]
    head, _, tail = field.partition(".")
    if tail and head in mapping:
        return f"{mapping[head]}.{tail}"
    return None
