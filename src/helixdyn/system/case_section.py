"""The ``[system]`` table of a case file → `SystemSettings` and `SystemModel` (see docs/system.md for every key).

This module parses and validates; it runs nothing. The mean mesh stiffness is an input of `build_system`
(a number or a `MeshExcitation`); where it comes from — a given value, ISO 6336 or an LTCA — is decided in
`helixdyn.pipeline`, which the commands use.

Layout (two parallel shafts along +z, the pinion shaft's axis through the origin, the wheel shaft's at
a·(cos φ, sin φ) with a the pair's operating centre distance and φ ``mesh.line_of_centres_angle_deg``)::

    [system.shafts.<name>]     segments = [{length_mm, outer_diameter_mm, inner_diameter_mm}, ...],
                               nodes_mm = {node_name = position from the shaft's start, ...}
    [system.bearings.<name>]   node = "...", diagonal stiffness/damping or 6x6 matrices, or rolling geometry
    [system.gears.pinion|wheel] node = "...", blank = "geometry" | "given" (mass_kg, ..._inertia_kg_m2)
    [system.mesh]              line of centres, pinion rotation, loaded flank, mean stiffness, damping ratio
    [system.power]             input/output nodes, output torque, speed, motor/load inertia, torsional boundary
    [system.damping]           structural damping model for the dynamics
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import InputError, choose, renamed
from ..schema import MATERIAL, parse_table
from .bearing import RollingBearing
from .case_schema import _DIAG, BEARING, DAMPING, GEAR_BLANK, LUMPED, MESH, POWER, SEGMENT, SHAFT, SYSTEM
from .model import SystemModel
from .settings import StructuralDamping, SystemSettings


def _table(raw, path):
    if not isinstance(raw, dict):
        raise InputError(path, f"must be a table, got {raw!r}")
    return raw


def _shaft(raw, path, default_len):
    s = parse_table(raw, path, SHAFT)
    segs = s["segments"]
    if not isinstance(segs, list) or not segs:
        raise InputError(f"{path}.segments", "must be a non-empty list of {length_mm, outer_diameter_mm, ...}")
    rows, end = [], 0.0
    for i, seg in enumerate(segs):
        p = f"{path}.segments[{i}]"
        g = parse_table(_table(seg, p), p, SEGMENT)
        if g["start"] is not None:
            if g["start"] < end - 1e-9:
                raise InputError(f"{p}.start_mm", f"{g['start'] * 1e3:g} mm overlaps the previous segment, which "
                                                 f"ends at {end * 1e3:g} mm (segments must be contiguous)")
            if g["start"] > end + 1e-9:
                raise InputError(f"{p}.start_mm", f"{g['start'] * 1e3:g} mm leaves a gap after the previous "
                                                 f"segment, which ends at {end * 1e3:g} mm")
        if g["inner_diameter"] >= g["outer_diameter"]:
            raise InputError(f"{p}.inner_diameter_mm", f"{g['inner_diameter'] * 1e3:g} mm must be < outer diameter "
                                                      f"{g['outer_diameter'] * 1e3:g} mm")
        rows.append((g["length"], g["outer_diameter"], g["inner_diameter"]))
        end += g["length"]
    nodes = _table(s["nodes_mm"], f"{path}.nodes_mm")
    pos = {}
    for name, z in nodes.items():
        if isinstance(z, bool) or not isinstance(z, (int, float)) or not math.isfinite(z):
            raise InputError(f"{path}.nodes_mm.{name}", f"must be a position in mm, got {z!r}")
        if not -1e-9 <= z * 1e-3 <= end + 1e-9:
            raise InputError(f"{path}.nodes_mm.{name}", f"{z:g} mm lies outside the shaft (0 .. {end * 1e3:g} mm)")
        pos[name] = z * 1e-3
    return s, np.array(rows), pos, s["max_element_length"] or default_len


def _six(raw, path):
    a = np.asarray(raw, float) if isinstance(raw, list) else None
    if a is None or a.shape != (6, 6) or not np.all(np.isfinite(a)):
        raise InputError(path, "must be a 6x6 list of lists of numbers (rows x y z θx θy θz)")
    sym = 0.5 * (a + a.T)
    lo = np.linalg.eigvalsh(sym).min()
    if lo < -1e-9 * max(np.abs(sym).max(), 1.0):
        raise InputError(path, f"must be positive semi-definite (symmetric part has eigenvalue {lo:.4g})")
    return a


def _bearing(model, name, raw, path):
    b = parse_table(_table(raw, path), path, BEARING)
    node = b["node"]
    choose(f"{path}.node", node, [n for n in model.node_names if "#" not in n], "node")
    damping = np.diag([b["radial_damping_Ns_per_m"]] * 2 + [b["axial_damping_Ns_per_m"]]
                      + [b["tilt_damping_Nms_per_rad"]] * 2 + [0.0])
    if b["damping_matrix_SI"] is not None:
        damping = _six(b["damping_matrix_SI"], f"{path}.damping_matrix_SI")
    ball = b["type"] == "ball"
    if b["type"] != "linear":
        need = ["elements", "pitch_diameter_mm", "contact_stiffness_SI"] + (["ball_diameter_mm"] if ball else [])
        for key in need:
            if b[key.removesuffix("_mm")] is None:
                raise InputError(f"{path}.{key}", f"is required for a {b['type']} bearing")
        rb = RollingBearing(b["type"], b["elements"], b["pitch_diameter"] / 2, b["contact_stiffness_SI"],
                            b["contact_angle"] if ball else 0.0, b["radial_clearance"],
                            (2 * b["raceway_conformity"] - 1) * b["ball_diameter"] if ball else 0.0)
        model.add_rolling_bearing(name, node, rb, damping)
        return
    if b["stiffness_matrix_SI"] is not None:
        k = _six(b["stiffness_matrix_SI"], f"{path}.stiffness_matrix_SI")
    else:
        d = np.array([b["radial_stiffness_N_per_m"]] * 2 + [b["axial_stiffness_N_per_m"]]
                     + [b["tilt_stiffness_Nm_per_rad"]] * 2 + [0.0])
        for key, i in _DIAG:
            if b[key] is not None:
                d[i] = b[key]
        if not np.any(d > 0):
            raise InputError(path, "has no stiffness: give radial_stiffness_N_per_m (and axial/tilt), kxx_N_per_m ..., "
                                  "stiffness_matrix_SI or a rolling-bearing type")
        k = np.diag(d)
    model.add_bearing(name, node, k, damping)


def system_settings(raw: dict) -> SystemSettings:
    """The system-level settings of a ``[system]`` table (validated; SI units).

    Parameters
    ----------
    raw : dict
        The ``[system]`` table as read from TOML.

    Returns
    -------
    SystemSettings
        Torque [N m], pinion speed [rad/s], number of modes, mesh-stiffness source, damping, ...
    """
    top = parse_table(_table(raw, "system"), "system", SYSTEM)
    mesh = parse_table(_table(top["mesh"], "system.mesh"), "system.mesh", MESH)
    power = parse_table(_table(top["power"], "system.power"), "system.power", POWER)
    damping = parse_table(top["damping"], "system.damping", DAMPING)
    if mesh["stiffness"] == "given" and mesh["stiffness_N_per_m"] is None:
        raise InputError("system.mesh.stiffness_N_per_m", "is required when stiffness = 'given'")
    f = damping["frequencies_Hz"]
    if damping["structural"] == "rayleigh" and not (len(f) == 2 and f[0] < f[1]):
        raise InputError("system.damping.frequencies_Hz", f"rayleigh damping needs two rising frequencies > 0 Hz "
                                                         f"(where ζ holds), got {list(f)}")
    return SystemSettings(
        torque=power["torque"], speed=power["speed"], modes=top["modes"], mesh_stiffness=mesh["stiffness"],
        given_mesh_stiffness=mesh["stiffness_N_per_m"],
        damping=StructuralDamping(damping["structural"], damping["damping_ratio"], tuple(damping["frequencies_Hz"])),
        pinion_rotation=mesh["pinion_rotation"], loaded_flank=mesh["loaded_flank"],
        description=top["description"], assumptions=tuple(top["assumptions"] or ()))


def build_system(raw: dict, pair, mesh_stiffness, gear_body: str = "elastic") -> SystemModel:
    """Build the `SystemModel` of a ``[system]`` table for the gear pair `pair` (SI inside).

    Parameters
    ----------
    raw : dict
        The ``[system]`` table as read from TOML.
    pair : GearPair
        The gear pair (radii, helix, tooth counts; blanks from geometry).
    mesh_stiffness : float or MeshExcitation
        Mean mesh stiffness k̄ [N/m] along the flank normal, or the LTCA's excitation (its mean is used).
    gear_body : {"elastic", "rigid"}
        The LTCA model's gear body (`LtcaModel.gear_body`): elastic adds a gear-body element per gear between its
        node and a rim node carrying the mesh (`SystemModel.add_gear_body`); rigid keeps rigid blanks.

    Returns
    -------
    SystemModel
        With ``settings`` (`SystemSettings`) from the table.
    """
    with renamed(_case_path):
        return _build(raw, pair, mesh_stiffness, gear_body)


def _case_path(field: str):
    """Case-file path of a `SystemModel` quantity (``bearings.b1.stiffness`` → ``system.bearings.b1``...)."""
    head = field.split(".")[0]
    return f"system.{field}" if head in ("bearings", "power", "nodes") else None


def _build(raw, pair, mesh_stiffness, gear_body="elastic") -> SystemModel:
    settings = system_settings(raw)
    top, mat, mesh, power, gears = _tables(raw, pair)
    if top["model"] != "shafts":  # a lumped gear pair on rigid supports (`system.lumped`)
        return _lumped(top, settings, pair, mesh_stiffness, mesh, gears)
    _check_shafts_model(top, power, mesh, pair)
    rotation = 1 if mesh["pinion_rotation"] == "ccw" else -1
    flank = 1 if mesh["loaded_flank"] == "drive" else -1
    s_geo = rotation * flank  # the loaded flank's line of action is the drive line of the opposite rotation
    model, owner, (sp_name, sw_name) = _shafts(top, mat, gears, pair, rotation, mesh["line_of_centres_angle"])
    inertia = {key: _gear_blank(model, pair, gear, gears[key], f"system.gears.{key}", gear_body)
               for key, gear in (("pinion", pair.pinion), ("wheel", pair.wheel))}
    bearings_raw = _table(top["bearings"], "system.bearings")
    if not bearings_raw:
        raise InputError("system.bearings", "needs at least one bearing per shaft")
    for name, r in bearings_raw.items():
        _bearing(model, name, r, f"system.bearings.{name}")
    _power(model, power, owner, sp_name, sw_name)
    with renamed({"stiffness": "system.mesh.stiffness_N_per_m"}):
        model.add_gear_mesh(pair, gears["pinion"]["node"], gears["wheel"]["node"], stiffness=mesh_stiffness,
                            rotation=s_geo, damping_ratio=mesh["damping_ratio"],
                            pinion_polar_inertia=inertia["pinion"], wheel_polar_inertia=inertia["wheel"])
    model.settings = settings
    model.description.update(  # provenance for outputs (kept for compatibility; the analyses read `settings`)
        pinion_teeth=pair.pinion.teeth, wheel_teeth=pair.wheel.teeth, torque=settings.torque, speed=settings.speed,
        modes=settings.modes, mesh_stiffness_source=settings.mesh_stiffness, pinion_rotation=settings.pinion_rotation,
        loaded_flank=settings.loaded_flank, damping=parse_table(top["damping"], "system.damping", DAMPING),
        description=settings.description)
    return model


def _tables(raw, pair):
    """The ``[system]`` table's parts, each checked: (top, material, mesh, power, {pinion, wheel: gear})."""
    top = parse_table(_table(raw, "system"), "system", SYSTEM)
    mat = parse_table(top["material"], "system.material", MATERIAL) if top["material"] is not None else {
        "youngs_modulus": pair.pinion.material.youngs_modulus, "poisson_ratio": pair.pinion.material.poisson_ratio,
        "density": pair.pinion.material.density}
    mesh = parse_table(_table(top["mesh"], "system.mesh"), "system.mesh", MESH)
    power = parse_table(_table(top["power"], "system.power"), "system.power", POWER)
    gears_raw = _table(top["gears"], "system.gears")
    for key in gears_raw:
        choose(f"system.gears.{key}", key, ("pinion", "wheel"), "gear")
    gears = {}
    for key in ("pinion", "wheel"):
        if key not in gears_raw:
            raise InputError(f"system.gears.{key}", "is required (node and blank of the gear)")
        gears[key] = parse_table(_table(gears_raw[key], f"system.gears.{key}"), f"system.gears.{key}", GEAR_BLANK)
    return top, mat, mesh, power, gears


def _check_shafts_model(top, power, mesh, pair) -> None:
    """What the shaft model needs, and the mesh table agreeing with the gear geometry."""
    for key, where in (("shafts", top), ("bearings", top), ("input_node", power), ("output_node", power)):
        if where[key] is None:
            table = "system" if where is top else "system.power"
            raise InputError(f"{table}.{key}", "is required for model = 'shafts'")
    a = pair.operating_centre_distance
    if mesh["centre_distance"] is not None and abs(mesh["centre_distance"] - a) > 1e-6:
        raise InputError("system.mesh.centre_distance_mm",
                        f"{mesh['centre_distance'] * 1e3:.4f} mm contradicts the gear geometry, whose operating "
                        f"centre distance is {a * 1e3:.4f} mm (set pair.centre_distance_mm to change it)")
    if mesh["hand"] is not None and pair.helix_angle > 0 and mesh["hand"] != pair.pinion.hand:
        raise InputError("system.mesh.hand", f"'{mesh['hand']}' contradicts [pinion].hand = '{pair.pinion.hand}'")


def _shafts(top, mat, gears, pair, rotation, phi):
    """A `SystemModel` with the two shafts (the pinion's on the z axis, the wheel's at the operating centre
    distance in the direction `phi`, each spinning with its gear), the node owners and (pinion's, wheel's)."""
    shafts_raw = _table(top["shafts"], "system.shafts")
    parsed = {name: _shaft(_table(r, f"system.shafts.{name}"), f"system.shafts.{name}", top["max_element_length"])
              for name, r in shafts_raw.items()}
    if len(parsed) != 2:
        raise InputError("system.shafts", f"needs exactly two shafts (pinion's and wheel's), got {len(parsed)}")
    owner = {}
    for name, (_, _, pos, _) in parsed.items():
        for n in pos:
            if n in owner:
                raise InputError(f"system.shafts.{name}.nodes_mm.{n}", f"node name also used on shaft '{owner[n]}'")
            owner[n] = name
    for key in ("pinion", "wheel"):
        choose(f"system.gears.{key}.node", gears[key]["node"], owner, "node")
    sp_name, sw_name = owner[gears["pinion"]["node"]], owner[gears["wheel"]["node"]]
    if sp_name == sw_name:
        raise InputError("system.gears.wheel.node", f"pinion and wheel are both on shaft '{sp_name}'")
    a = pair.operating_centre_distance
    ratio = pair.base_radius(pair.pinion) / pair.base_radius(pair.wheel)
    centres = {sp_name: (0.0, 0.0), sw_name: (a * math.cos(phi), a * math.sin(phi))}
    speed = {sp_name: float(rotation), sw_name: -float(rotation) * ratio}
    model = SystemModel()
    for name in (sp_name, sw_name):
        s, rows, pos, emax = parsed[name]
        model.add_shaft(name, rows, pos, youngs_modulus=mat["youngs_modulus"], poisson_ratio=mat["poisson_ratio"],
                        density=mat["density"], origin=(*centres[name], s["axial_offset"]),
                        max_element_length=emax, speed_ratio=speed[name], shear=s["shear"],
                        rotary_inertia=s["rotary_inertia"])
    zp, zw = (model.node(gears[k]["node"]).position[2] for k in ("pinion", "wheel"))
    if abs(zp - zw) > 1e-6:
        raise InputError(f"system.shafts.{sw_name}.axial_offset_mm",
                        f"the gears' mid-planes must coincide: pinion at z = {zp * 1e3:.3f} mm, wheel at "
                        f"z = {zw * 1e3:.3f} mm")
    return model, owner, (sp_name, sw_name)


def _gear_blank(model, pair, gear, g, path, gear_body) -> float:
    """Add a gear's blank (rigid disk, or an elastic body between the gear node and its rim node); its polar
    inertia [kg m²]."""
    given = g["blank"] == "given"
    for k in ("mass_kg", "polar_inertia_kg_m2", "diametral_inertia_kg_m2"):
        if given and g[k] is None:
            raise InputError(f"{path}.{k}", "is required when blank = 'given'")
        if not given and g[k] is not None:
            raise InputError(f"{path}.{k}", "is only used with blank = 'given'")
    with renamed({"node": f"{path}.node"}):
        if gear_body == "elastic":
            before = len(model.disks)
            model.add_gear_body(g["node"], pair, gear)
            if given:  # the given totals, split as the geometry splits them
                _scale_disks(model.disks[before:], g)
            return sum(d.polar_inertia for d, _ in model.disks[before:])
        if given:
            model.add_disk(g["node"], g["mass_kg"], g["diametral_inertia_kg_m2"], g["polar_inertia_kg_m2"])
            return g["polar_inertia_kg_m2"]
        return model.add_gear_blank(g["node"], pair, gear).polar_inertia


def _power(model, power, owner, sp_name, sw_name) -> None:
    """The power flow: input and output nodes, the torsional boundary, motor and load inertias and couplings."""
    for key, shaft in (("input_node", sp_name), ("output_node", sw_name)):
        nd = choose(f"system.power.{key}", power[key], owner, "node")
        if owner[nd] != shaft:
            raise InputError(f"system.power.{key}", f"'{nd}' is on shaft '{owner[nd]}', expected shaft '{shaft}'")
    model.input_node, model.output_node = power["input_node"], power["output_node"]
    model.torsional_boundary = power["torsional_boundary"]
    for side, node, inertia_key, coupling_key in (("motor", power["input_node"], "motor_inertia_kg_m2",
                                                   "input_coupling_Nm_per_rad"),
                                                  ("load", power["output_node"], "load_inertia_kg_m2",
                                                   "output_coupling_Nm_per_rad")):
        held = power["torsional_boundary"] == side
        if power[coupling_key] is not None:
            extra = model.add_point(side, model.node(node).position)
            model.add_coupling(node, extra.name, power[coupling_key])
            if power[inertia_key] > 0:
                model.add_inertia(extra.name, power[inertia_key])
            elif not held:
                raise InputError(f"system.power.{inertia_key}", f"must be > 0 when {coupling_key} is given and the "
                                                               f"{side} is not the torsional boundary")
            if held:
                model.fix(extra.name, ["θz"])
        else:
            if power[inertia_key] > 0:
                model.add_inertia(node, power[inertia_key])
            if held:
                model.fix(node, ["θz"])


def _scale_disks(disks, given):
    """Scale the two disks of a gear body to the given mass and inertias (keeping the geometry's split)."""
    for name, total in (("mass", given["mass_kg"]), ("polar_inertia", given["polar_inertia_kg_m2"]),
                        ("diametral_inertia", given["diametral_inertia_kg_m2"])):
        now = sum(getattr(d, name) for d, _ in disks)
        for d, _ in disks:
            setattr(d, name, getattr(d, name) * (total / now if now else 0.0))


def system_table(case) -> dict:
    """The raw ``[system]`` table of a case."""
    if "system" in case.raw:
        return case.raw["system"]
    raise InputError("system", f"case {case.name!r} has no [system] table (see docs/system.md)")


def _lumped(top, settings, pair, mesh_stiffness, mesh, gears):
    """The lumped `SystemModel` of ``[system] model = 'torsional' | 'line-of-action'`` (`system.lumped`)."""
    from .elements import Disk
    from .lumped import lumped_pair
    lumped = parse_table(top["lumped"], "system.lumped", LUMPED)
    blanks = []
    for key, gear in (("pinion", pair.pinion), ("wheel", pair.wheel)):
        g = gears[key]
        if g["blank"] == "given":
            for k in ("mass_kg", "polar_inertia_kg_m2"):
                if g[k] is None:
                    raise InputError(f"system.gears.{key}.{k}", "is required when blank = 'given'")
            blanks.append((g["mass_kg"], g["polar_inertia_kg_m2"]))
        else:
            d = Disk.cylinder(0, gear.material.density, pair.reference_radius(gear), gear.bore_diameter / 2,
                              pair.face_width)
            blanks.append((d.mass, d.polar_inertia))
    support = [lumped["support_stiffness_N_per_m"]] * 2, [lumped["support_damping_Ns_per_m"]] * 2
    if top["model"] == "line-of-action" and (support[0][0] is None or support[1][0] is None):
        sums = _bearing_sums(top, gears)
        if support[0][0] is None:
            if sums is None:
                raise InputError("system.lumped.support_stiffness_N_per_m", "is required for model = 'line-of-action' "
                                                                           "without [system.bearings] and shafts")
            support = ([s[0] for s in sums], support[1])
        if support[1][0] is None:
            support = (support[0], [0.0, 0.0] if sums is None else [s[1] for s in sums])
    rotation = 1 if mesh["pinion_rotation"] == "ccw" else -1
    flank = 1 if mesh["loaded_flank"] == "drive" else -1
    model = lumped_pair(pair, top["model"], mesh_stiffness=mesh_stiffness, rotation=rotation * flank,
                        damping_ratio=mesh["damping_ratio"], blanks=blanks, support_stiffness=support[0],
                        support_damping=support[1])
    model.settings = settings
    model.description.update(torque=settings.torque, speed=settings.speed, modes=settings.modes,
                             mesh_stiffness_source=settings.mesh_stiffness, description=settings.description)
    return model


def _bearing_sums(top, gears):
    """Per gear (pinion, wheel): (summed radial stiffness, summed radial damping) of the bearings on its shaft in
    the ``[system]`` tables, or None without shafts and bearings."""
    if not top["shafts"] or not top["bearings"]:
        return None
    owner = {n: name for name, raw in top["shafts"].items() for n in _table(raw, "system.shafts").get("nodes_mm", {})}
    out = []
    for key in ("pinion", "wheel"):
        shaft = owner.get(gears[key]["node"])
        k = c = 0.0
        for name, raw in top["bearings"].items():
            b = parse_table(_table(raw, f"system.bearings.{name}"), f"system.bearings.{name}", BEARING)
            if owner.get(b["node"]) == shaft:
                k += b["kxx_N_per_m"] if b["kxx_N_per_m"] is not None else b["radial_stiffness_N_per_m"]
                c += b["radial_damping_Ns_per_m"]
        out.append((k, c))
    return out
