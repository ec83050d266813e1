"""`LtcaModel`: the model choices and numerical settings of the LTCA, independent of any case file.

The LTCA of a gear pair with an error set at some torques is ``run_ltca(pair, errors, torques, model)``;
`LtcaModel` says *how* it is computed — global compliance, local contact law, the discretisation (positions
per mesh period, points per contact line), the span of positions and the contact solver's tolerance.
Invalid values raise `InputError` naming the attribute (a case file's ``[ltca]`` table maps it to its key).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, choose
from ..gear.deviations import ErrorSet, tooth_pattern_period
from ..gear.geometry import GearPair
from .local import LAWS

#: global compliance models (`contact.compliance.make_compliance`)
COMPLIANCE_MODELS = ("analytic", "fe")
#: gear bodies: elastic (the body's local part in λ, the rim's rigid motion in the system model's gear-body
#: element) or rigid (teeth and their near field on a rigid body, rigid gear blanks in the system model)
GEAR_BODIES = ("elastic", "rigid")
#: spans of positions (`cycle_mesh_periods`)
CYCLES = ("auto", "mesh", "hunting")


def _is_mesh_resolution(value) -> bool:
    from .fe.mesh import MeshResolution  # numpy only; imported here to keep the model light
    return isinstance(value, MeshResolution)


def parse_cycle(value, field: str = "cycle"):
    """Validate a span of positions: "auto", "mesh", "hunting" or a number of mesh periods N ≥ 1.

    Parameters
    ----------
    value : str or int
        One of `CYCLES`, a whole number, or a string of digits ("4").
    field : str
        Quantity named in the error (``"--cycle"``, ``"ltca.cycle"``).

    Returns
    -------
    str or int
        The lower-case name or the number of mesh periods.

    >>> parse_cycle("Hunting"), parse_cycle("4")
    ('hunting', 4)
    """
    if isinstance(value, str) and value.strip().lower() in CYCLES:
        return value.strip().lower()
    number = value
    if isinstance(value, str):
        try:
            number = int(value.strip())
        except ValueError:
            number = None
    if isinstance(number, bool) or not isinstance(number, (int, np.integer)) or number < 1:
        raise InputError(field, f"must be auto, mesh, hunting or a number of mesh periods >= 1, got {value!r}")
    return int(number)


def cycle_mesh_periods(pair: GearPair, errors: ErrorSet, cycle="auto") -> int:
    """Number of mesh periods to analyse: 1 (mesh), lcm(z1, z2) (hunting), N (a number), or the error pattern's
    period (auto)."""
    cycle = parse_cycle(cycle)
    if not isinstance(cycle, str):
        return cycle
    if cycle == "mesh":
        return 1
    if cycle == "hunting":
        return pair.hunting_mesh_periods
    z1, z2 = pair.pinion.teeth, pair.wheel.teeth
    p1 = tooth_pattern_period(pair, errors.pinion, z1)
    p2 = tooth_pattern_period(pair, errors.wheel, z2)
    if errors.pinion.runout is not None:
        p1 = z1
    if errors.wheel.runout is not None:
        p2 = z2
    return math.lcm(p1, p2)


#: FE mesh resolutions (`contact.fe.mesh.RESOLUTIONS`)
FE_RESOLUTIONS = ("coarse", "default", "fine")
#: integer settings: name -> (smallest, largest)
INTEGER_LIMITS = {"positions_per_mesh": (4, 4096), "points_per_line": (4, 1000)}
#: solver tolerance: exclusive bounds
TOLERANCE_LIMITS = (0.0, 1e-3)


@dataclass(frozen=True)
class LtcaModel:
    """How the LTCA is computed.

    Parameters
    ----------
    compliance : {"analytic", "fe"}
        Global tooth compliance: potential-energy slices with face coupling, or FE influence tables.
    local_contact : {"palmgren", "weber", "lundberg"}
        Local contact law (flattening of the contact line).
    positions_per_mesh : int
        Engagement positions per mesh period (4 .. 4096).
    points_per_line : int
        Face slices: points on a full-width contact line (4 .. 1000).
    cycle : {"auto", "mesh", "hunting"} or int
        Span of positions: the period of the tooth-dependent errors, one mesh period, the hunting cycle
        (lcm of the tooth numbers), or a number of mesh periods.
    tolerance : float
        Contact solver: relative load update at convergence (0 .. 1e-3, exclusive).
    face_coupling : float or None
        Analytic model: coupling length across the face [m]; None = the fitted default,
        `contact.compliance.COUPLING_LENGTH_MODULES` normal modules.
    fe_resolution : {"coarse", "default", "fine"} or MeshResolution
        FE model: mesh resolution of the influence tables; a `contact.fe.mesh.MeshResolution` (e.g. a wider
        sector) for studies from Python.
    gear_body : {"elastic", "rigid"}
        Analytic model: the gear body's local deformation in λ (elastic; the system model then joins each gear's
        rim to its shaft by a gear-body element) or none (rigid body, rigid blanks). See docs/gear-body.md.

    Examples
    --------
    >>> LtcaModel(points_per_line=20).replace(compliance="analytic").points_per_line
    20
    """

    compliance: str = "analytic"
    local_contact: str = "palmgren"
    positions_per_mesh: int = 32
    points_per_line: int = 40
    cycle: str | int = "auto"
    tolerance: float = 1e-10
    face_coupling: float | None = None
    fe_resolution: object = "default"
    gear_body: str = "elastic"

    def __post_init__(self):
        choose("compliance", self.compliance, COMPLIANCE_MODELS, "compliance model")
        choose("gear_body", self.gear_body, GEAR_BODIES, "gear body")
        choose("local_contact", self.local_contact, LAWS, "local contact law")
        object.__setattr__(self, "cycle", parse_cycle(self.cycle))
        if isinstance(self.fe_resolution, str) or not _is_mesh_resolution(self.fe_resolution):
            choose("fe_resolution", self.fe_resolution, FE_RESOLUTIONS, "FE resolution")
        for name, (low, high) in INTEGER_LIMITS.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
                raise InputError(name, f"must be an integer {low} .. {high}, got {value!r}")
        lo, hi = TOLERANCE_LIMITS
        if not (isinstance(self.tolerance, (int, float)) and lo < self.tolerance < hi):
            raise InputError("tolerance", f"must be > {lo:g} and < {hi:g}, got {self.tolerance!r}")
        if self.face_coupling is not None and not (math.isfinite(self.face_coupling) and self.face_coupling > 0):
            raise InputError("face_coupling", f"must be > 0 m (or None: the default), got {self.face_coupling!r}")

    def replace(self, **changes) -> LtcaModel:
        """A copy with some settings changed (unknown names are an `InputError`)."""
        for key in changes:
            if key not in self.__dataclass_fields__:
                choose(key, key, self.__dataclass_fields__, "LTCA setting")
        return dataclasses.replace(self, **changes)

    def attrs(self) -> dict:
        """The settings as Dataset attributes (``face_coupling`` in m, "default" when None)."""
        from .compliance import COUPLING_LENGTH_MODULES
        out = dataclasses.asdict(self)
        out["face_coupling_m"] = out.pop("face_coupling") or f"default ({COUPLING_LENGTH_MODULES:g} normal module)"
        if not isinstance(self.fe_resolution, str):
            out["fe_resolution"] = self.fe_resolution.name
        return out
