"""The lumped gear pair: two rigid gears on rigid supports, the model of the lumped gear-dynamics literature.

``[system] model`` chooses the system model of a case:

- ``"shafts"`` (default): the gear–shaft–bearing FE model of the ``[system]`` tables (docs/system.md);
- ``"torsional"``: each gear a rigid disk turning about its axis (θz only), the mesh spring k_m(θ) and damper c_m
  between them, nothing else: two inertias J₁, J₂ and one relative coordinate, the mesh deflection
  δ = (r_b1 θ₁ + r_b2 θ₂) cos β_b (normal direction). Its equation of motion is m_e δ̈ + c_m δ̇ + k_m(δ − e_m) = P
  with m_e = J₁J₂ / ((J₁ r_b2² + J₂ r_b1²) cos² β_b), the free rigid rotation of the pair filtered;
- ``"line-of-action"``: as torsional, with each gear's centre also moving along the transverse line of action
  on a support spring (k_s, c_s): the translational–torsional model (4 DOF; the axial component of the helical
  mesh force goes to ground).

Both are built in the mesh's own frame: the line of centres is turned so that the line of action lies along
global y (x, z and the tilts of both gears are held). The gear blanks are cylinders from the reference circle to
the bore (``[system.gears]``, or given masses and inertias); there are no shafts, so no shaft inertia. The mean
mesh stiffness, the mesh damping ratio, the loaded flank and the power flow (torque, speed) come from the case's
``[system.mesh]`` and ``[system.power]`` tables, the structural damping from ``[system.damping]``.
``[system.lumped]`` gives the supports of the line-of-action model (by default each gear's support is the sum of
the radial stiffness and damping of the bearings of its shaft in ``[system.bearings]``).

From Python: ``lumped_pair(pair, "torsional", mesh_stiffness=...)`` builds the `SystemModel`;
``lumped_case(case, "torsional")`` is the case with its ``[system]`` model replaced, for `run_dynamics` and
`run_sweep`.
"""
from __future__ import annotations

import math

from ..errors import InputError

__all__ = ["MODELS", "lumped_pair", "lumped_case"]

MODELS = ("shafts", "torsional", "line-of-action")


def lumped_pair(pair, kind, *, mesh_stiffness, rotation=1, damping_ratio=0.05, blanks=None, support_stiffness=None,
                support_damping=(0.0, 0.0)):
    """The lumped `SystemModel` of a gear pair: nodes ``pinion`` (input) and ``wheel`` (output).

    Parameters
    ----------
    pair : GearPair
    kind : {"torsional", "line-of-action"}
    mesh_stiffness : float or MeshExcitation
        Mean mesh stiffness k̄ [N/m] along the flank normal, or the LTCA's excitation.
    rotation : int
        s = ±1 of the loaded flank's line of action (pinion counter-clockwise, drive flank: +1).
    damping_ratio : float
        Mesh damping ratio ζ_m; c_m = 2ζ_m √(k̄ m_e).
    blanks : ((mass [kg], polar inertia [kg m²]) of the pinion, of the wheel), optional
        Default: cylinders from the reference circle to the bore over the face width.
    support_stiffness, support_damping : (pinion, wheel) [N/m], [N s/m]
        Line-of-action model: the supports along the line of action (required there).

    Returns
    -------
    SystemModel
    """
    import numpy as np

    from .elements import Disk
    from .model import SystemModel
    if kind not in MODELS[1:]:
        raise InputError("system.model", f"'{kind}' is not a lumped model (allowed: {', '.join(MODELS[1:])})")
    if blanks is None:
        blanks = []
        for gear in (pair.pinion, pair.wheel):
            d = Disk.cylinder(0, gear.material.density, pair.reference_radius(gear), gear.bore_diameter / 2,
                              pair.face_width)
            blanks.append((d.mass, d.polar_inertia))
    phi = rotation * pair.working_pressure_angle  # the line of action along global y (ψ = α_wt − s φ = 0)
    a = pair.operating_centre_distance
    free = ("θz",) if kind == "torsional" else ("y", "θz")
    model = SystemModel()
    for name, position in (("pinion", (0.0, 0.0, 0.0)), ("wheel", (a * math.cos(phi), a * math.sin(phi), 0.0))):
        model.add_point(name, position, free)
    for name, (mass, inertia) in zip(("pinion", "wheel"), blanks):
        model.add_disk(name, mass, 0.0, inertia)
    if kind == "line-of-action":
        if support_stiffness is None:
            raise InputError("system.lumped.support_stiffness_N_per_m", "is required for the line-of-action model")
        for name, k, c in zip(("pinion", "wheel"), support_stiffness, support_damping):
            model.add_bearing(f"support_{name}", name, np.array([0.0, k, 0, 0, 0, 0]), np.array([0.0, c, 0, 0, 0, 0]))
    model.input_node, model.output_node = "pinion", "wheel"
    model.add_gear_mesh(pair, "pinion", "wheel", stiffness=mesh_stiffness, rotation=rotation,
                        damping_ratio=damping_ratio, pinion_polar_inertia=blanks[0][1],
                        wheel_polar_inertia=blanks[1][1])
    model.description.update(pinion_teeth=pair.pinion.teeth, wheel_teeth=pair.wheel.teeth, model=kind)
    return model


def lumped_case(case, kind="torsional", **lumped):
    """``case`` with ``[system] model = kind`` (and ``[system.lumped]`` keys ``lumped``, case-file names)."""
    import dataclasses
    if kind not in MODELS:
        raise InputError("system.model", f"'{kind}' (allowed: {', '.join(MODELS)})")
    system = dict(case.raw.get("system", {}), model=kind)
    if lumped:
        system["lumped"] = dict(system.get("lumped", {}), **lumped)
    return dataclasses.replace(case, raw=dict(case.raw, system=system))
