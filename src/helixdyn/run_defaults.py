"""A case's own operating points: the ``[dynamics]`` table and the defaults that ``dynamics``, ``sweep`` and
``study`` take from the case when an option is not given, each with the reason it was chosen.

Without a ``[dynamics]`` table a case's defaults are its ``[ltca]`` error set and that set's LTCA torques (its
own list, else ``[ltca].torques_Nm``); the paper case names its figures' operating points there (Figs 14-17:
long-term errors at 300 and 2500 N m; Fig. 8: short-term errors, 100 .. 2500 N m, 1000 .. 10000 r/min).
"""
from __future__ import annotations

from dataclasses import dataclass

from .errors import InputError, choose, positive_values
from .schema import Field, parse_table

#: the sweep's speed grid when neither ``--speed-rpm`` nor ``[dynamics].sweep_speed_rpm`` gives one [r/min]
SWEEP_SPEEDS = (1000.0, 10000.0, 25.0)

DYNAMICS = {
    "errors": Field("error set of `helixdyn dynamics` (default: ltca.errors)", "str", default=None),
    "torques_Nm": Field("output torques of `helixdyn dynamics` (default: the LTCA torques of its error set)",
                        "torques", unit="Nm", default=None),
    "sweep_errors": Field("error set of `helixdyn sweep` (default: ltca.errors)", "str", default=None),
    "sweep_torques_Nm": Field("output torques of `helixdyn sweep` (default: the LTCA torques of its error set)",
                              "torques", unit="Nm", default=None),
    "sweep_speed_rpm": Field("pinion speeds of `helixdyn sweep`: [start, stop, step] in r/min (default: "
                             "[1000, 10000, 25]); each > 0 and <= 1e6", "floats", gt=0, le=1e6, default=None),
}


@dataclass(frozen=True)
class RunDefaults:
    """The ``[dynamics]`` table, validated (None: not given; see `choose_errors` and friends)."""

    errors: str | None = None
    torques: tuple | None = None
    sweep_errors: str | None = None
    sweep_torques: tuple | None = None
    sweep_speeds: tuple | None = None


def parse_defaults(raw, error_sets) -> RunDefaults:
    """Validate the ``[dynamics]`` table against the case's error sets (names) and build its `RunDefaults`."""
    d = parse_table(raw, "dynamics", DYNAMICS)
    for key in ("errors", "sweep_errors"):
        if d[key] is not None:
            choose(f"dynamics.{key}", d[key], sorted(error_sets), "error set")
    speeds = d["sweep_speed_rpm"]
    if speeds is not None:
        if len(speeds) != 3:
            raise InputError("dynamics.sweep_speed_rpm", f"must be [start, stop, step] in r/min, got {speeds}")
        positive_values("dynamics.sweep_speed_rpm", speeds, "r/min", "a speed")
        if speeds[1] < speeds[0]:
            raise InputError("dynamics.sweep_speed_rpm", f"stop must be >= start, got {speeds}")
    return RunDefaults(errors=d["errors"], torques=_tuple(d["torques"]), sweep_errors=d["sweep_errors"],
                       sweep_torques=_tuple(d["sweep_torques"]), sweep_speeds=_tuple(speeds))


def _tuple(values):
    return None if values is None else tuple(float(v) for v in values)


def choose_errors(case, given: str | None, sweep: bool = False) -> tuple[str, str]:
    """``(error set, why)`` of a dynamics run (or a sweep): `given` (an option), else the case's
    ``[dynamics]`` choice, else ``[ltca].errors``."""
    key = "sweep_errors" if sweep else "errors"
    if given:
        return case.errors(given).name, "given"
    named = getattr(case.defaults, key)
    if named:
        return named, f"[dynamics] {key}"
    return case.ltca.errors, "[ltca] errors"


def choose_torques(case, errors: str, given, sweep: bool = False) -> tuple[tuple, str]:
    """``(torques [N m], why)``: `given`, else the case's ``[dynamics]`` list, else the LTCA torques of the
    error set `errors`."""
    if given:
        return tuple(float(t) for t in given), "given"
    key = "sweep_torques" if sweep else "torques"
    named = getattr(case.defaults, key)
    if named:
        return named, f"[dynamics] {key}_Nm"
    es = case.error_sets.get(errors)
    own = es is not None and es.torques
    return case.torques(errors), (f"the LTCA torques of error set {errors}" if own else "[ltca] torques_Nm")


def choose_speeds(case, given) -> tuple[tuple, str]:
    """``((start, stop, step) [r/min], why)`` of a sweep: `given`, else ``[dynamics].sweep_speed_rpm``, else
    `SWEEP_SPEEDS`."""
    if given is not None:
        return tuple(given), "given"
    if case.defaults.sweep_speeds:
        return case.defaults.sweep_speeds, "[dynamics] sweep_speed_rpm"
    return SWEEP_SPEEDS, "the default grid"


def describe_choices(command: str, choices: dict) -> str:
    """One line saying what a command chose by default and why (``helixdyn sweep: errors grade6 ([ltca]
    errors), torques 100 300 600 N m (the LTCA torques of error set grade6)``); empty when every value was
    given. `choices` maps a label to ``(text, why)``."""
    parts = [f"{label} {text} ({why})" for label, (text, why) in choices.items() if why != "given"]
    return f"helixdyn {command}: from the case: {', '.join(parts)}" if parts else ""


def torque_text(torques) -> str:
    """'300 2500 N m'."""
    return " ".join(f"{float(t):g}" for t in torques) + " N m"
