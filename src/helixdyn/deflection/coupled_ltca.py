"""The LTCA coupled to the deflection of the case's gear–shaft–bearing system (docs/deflection.md).

For each torque: the LTCA with the case's deviations (the uncoupled solve, the paper's model) → the resultant of
its load → the static solution of the ``[system]`` model with the mesh force there → the relative rotation of
the gears at the mesh → the separation it adds on the plane of action (`MeshFrame.separation`, zero at the
resultant) → the LTCA again, warm-started from the previous loads, until the misalignment is consistent
(`iteration.couple`). One contact grid, one set of λ for every torque and iteration; only ε changes.

The Dataset is `run_ltca`'s with, per torque, the misalignment from the system and its history, the face load
distribution and factor with and without the coupling, ISO 6336-1's face load factors beside the LTCA's, and
the uncoupled k_m, LSTE, LCME and contact pattern (variables ``*_uncoupled``).
"""
from __future__ import annotations

import copy
import math
import time

import numpy as np

from ..contact.ltca import (
    face_load_factor,
    face_load_variables,
    load_position,
    ltca_dataset,
    ltca_grid,
    ltca_inputs,
    mesh_force,
)
from ..contact.positions import PositionBuilder, solve_positions
from ..errors import InputError
from .iteration import CouplingSettings, Iterate, LoadModel, couple
from .mesh_motion import SystemResponse
from .outputs import case_face_misalignment, coupling_variables

#: the λ of positions that do not repeat per mesh phase are kept between iterations up to this many bytes
KEEP_BYTES = 256 * 2**20
#: a change of the misalignment f with k̄ f / (2W) below this starts the next solve from the previous loads
SMALL_CHANGE = 0.05


def system_model(case, pair, stiffness: float = 1e9, gear_body: str | None = None):
    """The `SystemModel` of `case`'s ``[system]`` table for `pair` (the coupling's answer does not depend on its
    mesh stiffness), with the gear bodies of `gear_body` (default: the case's LTCA model's, `LtcaModel.gear_body`:
    elastic bodies are elements between the shaft and a rim node that carries the mesh)."""
    from ..system.case_section import build_system, system_table
    return build_system(system_table(case), pair, stiffness, gear_body or case.ltca.model.gear_body)


def run_coupled_ltca(case, errors=None, torques=None, model=None, *, system=None, progress=None,
                     check: bool = True, coupling: CouplingSettings | None = None, **settings):
    """The LTCA coupled to the deflection of a gear–shaft–bearing system (what `run_ltca(case, ...)` runs when the
    case's ``[ltca].system_deflection`` is on).

    Parameters
    ----------
    case : Case or GearPair
        A case (its pair, error sets, LTCA model and, unless `system` is given, its ``[system]`` table), or a
        `GearPair` with `system`.
    errors, torques, model, progress, check, **settings
        As `helixdyn.pipeline.run_ltca`.
    system : SystemModel, optional
        The system to couple to, its mesh built with `SystemModel.add_gear_mesh` for the same pair (default:
        the case's ``[system]`` model).
    coupling : CouplingSettings, optional
        Tolerances and iteration limit (default: the case's, ``[ltca].system_deflection_tolerance_um``, or
        `CouplingSettings()`).

    Returns
    -------
    xarray.Dataset
        `run_ltca`'s variables for the coupled state, plus the coupling's (docs/deflection.md): ``system_
        misalignment`` and its parts, ``relative_tilt``, ``centre_distance_change``, the iteration history
        (``coupling_*``), ``face_load_factor_iso``, ``face_load_factor_iso_c`` and the uncoupled solution
        (``*_uncoupled``); attribute ``system_deflection = "coupled"``.
    """
    from ..gear.geometry import GearPair
    if isinstance(case, GearPair) and system is None:
        raise InputError("system", "a GearPair needs the SystemModel to couple to (or pass a Case with [system])")
    ltca_settings = None if isinstance(case, GearPair) else case.ltca
    coupling = coupling or getattr(ltca_settings, "coupling", None) or CouplingSettings()
    label, pair, es, torques, s = ltca_inputs(case, errors, torques, model, settings)
    periods, grid, eps, compliance = ltca_grid(pair, es, s)
    forces = np.array([mesh_force(pair, t) for t in torques])
    start = time.perf_counter()
    n_p = grid.shape[0]
    report = _Progress(progress, n_p)
    builder = PositionBuilder(pair, grid, eps, compliance, s.local_contact, s.positions_per_mesh,
                              keep=_keep(grid))
    load0, out0 = solve_positions(builder, forces, torques, s.tolerance, check, report.part(0))
    system = SystemResponse(system_model(case, pair, gear_body=s.gear_body) if system is None else system)
    load, out, runs = couple_torques(builder, system, eps, forces, torques, load0, out0, coupling,
                                     case_face_misalignment(pair, es), s.tolerance, check, report)
    ds = ltca_dataset(pair, es, s, label, grid, eps, torques, forces, load, out, periods,
                      time.perf_counter() - start)
    width = grid.slice_width / math.cos(pair.base_helix_angle)  # contact-line length of a point
    uncoupled = {"mesh_stiffness": out0["mesh_stiffness"], "lste": out0["lste"], "lcme": out0["lcme"],
                 "load_intensity": load0 / width, **{k: v[1] for k, v in face_load_variables(grid, load0).items()}}
    ds.attrs.update(system_deflection="coupled", coupling_tolerance_m=coupling.tolerance,
                    coupling_face_load_factor_tolerance=coupling.face_load_factor_tolerance,
                    coupling_max_iterations=coupling.max_iterations)
    return ds.assign(coupling_variables(case, pair, es, ds, uncoupled, runs, system)).assign_coords(
        tilt_axis=("tilt_axis", ["x", "y"]))


def couple_torques(builder, system, eps, forces, torques, load, out, coupling, case_misalignment, tolerance,
                   check=False, report=None, workers=None):
    """Every torque from its uncoupled solve (`load` (torque, ...), `out`: `solve_positions`'s) to the coupled
    state on `builder`'s grid and λ, with the error set's separation `eps` and its linear face misalignment
    `case_misalignment` [m]; returns the coupled (load, out) and the iteration of each torque (`couple`'s
    results; `workers`: `solve_positions`'). What `run_coupled_ltca` and a design's `StudyGrid` share."""
    report = report or _Progress(None, builder.grid.shape[0])
    runs = []
    for t, torque in enumerate(torques):
        torque_case = _TorqueCoupling(builder, system, builder.grid, eps, forces[t], torque, tolerance, check,
                                      report, workers)
        runs.append(torque_case.run(load[t], {k: v[t] for k, v in out.items()}, coupling, case_misalignment))
    coupled_load = np.stack([r.final.state["load"] for r in runs])
    return coupled_load, {k: np.stack([r.final.state["out"][k] for r in runs]) for k in out}, runs


class _TorqueCoupling:
    """The iteration of one torque: LTCA solves with the system's separation added, and the system's answer."""

    def __init__(self, builder, system, grid, eps, force, torque, tolerance, check, report, workers=None):
        self.builder, self.system, self.grid, self.eps = builder, system, grid, eps
        self.force, self.torque, self.tolerance = force, float(torque), tolerance
        self.check, self.report, self.workers = check, report, workers
        self.frame = system.frame

    def state(self, seen, load, out, reference) -> Iterate:
        """The `Iterate` of an LTCA solve that saw the misalignment `seen` (the system's part zero at
        `reference`)."""
        roll, face = (float(v[0]) for v in load_position(self.grid, load[None]))
        point = self.frame.point(roll, face)
        motion = self.system.motion(self.torque, point)
        mis = self.system.misalignment(motion)
        along = float(self.frame.along(roll, face))
        return Iterate(seen, mis["face"], float(face_load_factor(load[None])[0]),
                       {"load": load, "out": out, "roll": roll, "face": face, "along": along, "motion": motion,
                        "misalignment": mis, "reference": along if reference is None else reference})

    def separation(self, seen, reference):
        """ε of the case plus the system's separation for the face misalignment `seen`, zero at `reference`."""
        f = self.frame
        kappa = seen / (f.sense * f.face_width * f.contact_direction[2])
        return self.eps + f.separation(kappa, self.grid.pinion_roll, self.grid.face, reference)

    def solve(self, seen, previous: Iterate) -> Iterate:
        """The LTCA with the system's misalignment `seen`, warm-started from `previous`."""
        reference = previous.state["along"]
        builder = copy.copy(self.builder)  # shares the λ of the phases; its own ε
        builder.eps = self.separation(seen, reference)
        # a small change of the separation (k̄ Δf / (2W) < SMALL_CHANGE) starts from the previous solve's loads;
        # after a larger one the warm-start chains along the mesh do better (measured: 4.0 against 4.3 Newton
        # iterations per solve from the previous loads' springs, overhung pinion)
        small = abs(seen - previous.seen) * self.stiffness < SMALL_CHANGE * 2 * self.force
        start = {"loads": previous.state["load"][None]} if small else {}
        load, out = solve_positions(builder, np.array([self.force]), np.array([self.torque]), self.tolerance,
                                    self.check, self.report.part(1), workers=self.workers, **start)
        new = self.state(seen, load[0], {k: v[0] for k, v in out.items()}, reference)
        for key in ("load", "out"):  # only the newest solve's loads are used again (memory of long cycles)
            previous.state.pop(key, None)
        return new

    def run(self, load, out, settings, case_misalignment: float = 0.0):
        """Iterate from the uncoupled solve (`load`, `out`) to the coupled state; the final LSTE and LCME are
        referred to the final resultant (a constant shift of ε, which leaves the loads unchanged)."""
        first = self.state(0.0, load, out, None)
        self.stiffness = float(np.mean(out["mesh_stiffness"]))
        f = self.frame
        step = 1e-4 * f.face_width  # dF/da: exact for linear bearings, a local slope with rolling ones
        point = f.point(first.state["roll"], first.state["face"]) + step * f.contact_direction
        moved = self.system.misalignment(self.system.motion(self.torque, point))
        model = LoadModel(self.stiffness, self.force, f.face_width,
                          f.sense * f.contact_direction[2], case_misalignment, (moved["face"] - first.system) / step)
        result = couple(first, self.solve, model.predict, settings, label=f"at {self.torque:g} N m")
        final = result.final.state
        shift = (final["along"] - final["reference"]) * final_gradient(f, result.final.seen)
        for name in ("lste", "lcme"):
            final["out"][name] = final["out"][name] + shift
        return result


def final_gradient(frame, seen: float) -> float:
    """κ of a face misalignment `seen` (inverse of `MeshFrame.face_misalignment`)."""
    return seen / (frame.sense * frame.face_width * frame.contact_direction[2])


def _keep(grid) -> bool:
    """Keep every position's λ between iterations when that fits in `KEEP_BYTES`."""
    points = grid.active.reshape(grid.shape[0], -1).sum(axis=1).astype(float)
    return float((points**2).sum()) * 8.0 <= KEEP_BYTES


class _Progress:
    """``progress(done, total)`` over the uncoupled solve and the coupling's solves (the total grows as the
    iterations do)."""

    def __init__(self, progress, positions: int):
        self.progress, self.positions = progress, positions
        self.done = 0
        self.total = positions

    def part(self, new: int):
        if self.progress is None:
            return None
        base = self.done
        if new:
            self.total += self.positions
        else:
            base = 0

        def report(done, _total):
            self.done = base + done
            self.progress(self.done, max(self.total, self.done))
        return report


def system_misalignment(case, torque: float, errors=None, *, model=None, coupling=None, **settings) -> dict:
    """The misalignment the system's deflection gives the mesh at one torque, in the coupled state.

    Parameters
    ----------
    case : Case
        A case with a ``[system]`` table.
    torque : float
        Output torque [N m].
    errors : str or ErrorSet, optional
        The flanks' deviations and modifications (default: the case's error set); a lead correction changes
        where the load acts and so the deflection.
    model, coupling, **settings
        As `run_coupled_ltca`.

    Returns
    -------
    dict
        ``misalignment``: a `gear.deviations.Misalignment` (f_Σδ, f_Σβ) whose separation across the face is the
        system's (add it to an error set's to take the deflection into account); ``face`` f_ma [m];
        ``centre_distance`` [m]; ``face_load_factor``; ``iterations``; ``dataset`` (the coupled LTCA).
    """
    from ..gear.deviations import Misalignment
    ds = run_coupled_ltca(case, errors, [torque], model, coupling=coupling, check=False, **settings)
    d = ds.isel(torque=0)
    mis = Misalignment(float(d.system_misalignment_in_plane), float(d.system_misalignment_out_of_plane))
    return {"misalignment": mis,
            "face": float(d.system_misalignment), "centre_distance": float(d.centre_distance_change),
            "face_load_factor": float(d.face_load_factor), "iterations": int(d.coupling_iterations), "dataset": ds}
