"""The coarse solutions a and b of an operating point, for the error estimates of `accuracy`.

a: the run's LTCA table at every other position (no new LTCA); b: an LTCA at half the positions per mesh and half
the points per contact line (computed, or reused from the result cache, or given). `run.run_dynamics` and
`sweep.run_sweep` solve both as they solve the run itself, with the solver's resolution halved.
"""
from __future__ import annotations

import time
import warnings

import numpy as np

from .accuracy import add_errors, coarse_excitation, coarse_settings, extreme_error, harmonic_energies, rms_error

__all__ = ["coarse_excitations", "coarse_ltca_b", "add_dynamics_errors", "DYNAMIC_FIGURES", "coarse_points",
           "SWEEP_FIGURES"]

#: the headline figures of `sweep.run_sweep` that carry an error estimate (`accuracy`)
SWEEP_FIGURES = ("rms_dte", "dynamic_factor", "max_mesh_force", "min_mesh_force", "mesh_force_rms",
                 "contact_loss_fraction", "separation_fraction", "bearing_acceleration_rms")
#: the headline figures of `run.run_dynamics` that carry an error estimate (`accuracy`)
DYNAMIC_FIGURES = ("dte_rms", "dynamic_factor", "max_mesh_force", "min_mesh_force", "mesh_force_rms",
                   "acceleration_rms")


def coarse_ltca_b(case, torques, errors, model, ltca_settings=None, tangent=False):
    """LTCA Dataset of solution b at ``torques`` (half the positions per mesh and the points per line of the
    `LtcaModel` ``model``), or None when the model cannot be halved; with ``tangent`` also at T(1 ± h) and turned
    into the tangent mesh (`linearisation.tangent_ltca`)."""
    from ..pipeline import run_ltca
    from .linearisation import tangent_ltca, tangent_torques
    half = None if model is None else coarse_settings(model)
    if half is None:
        return None
    settings = {**(ltca_settings or {}), **half}
    at = tangent_torques(torques) if tangent else list(torques)
    ds = run_ltca(case, torques=at, errors=errors, **settings)
    return tangent_ltca(ds, torques) if tangent else ds


def coarse_excitations(ops, case=None, errors=None, *, cache=None, ltca_settings=None, ltca_b=None, tangent=False):
    """Per operating point (`run.operating_point` results): (excitation of a or None, excitation of b or None).

    b comes from ``ltca_b`` (an LTCA Dataset at half positions and points) when given; otherwise from the case's
    LTCA at half the run's positions and points (result cache ``cache``), when the run's LTCA model is known
    (a given LTCA Dataset without ``ltca_b``: a only).
    """
    from ..pipeline import ltca_excitation
    from ..system.excitation import MeshExcitation
    a = [coarse_excitation(op["excitation"]) for op in ops]
    model = ops[0]["point"].ltca_model
    if ltca_b is None and tangent and case is not None and model is not None:
        ltca_b = coarse_ltca_b(case, [op["excitation"].torque for op in ops], errors, model, ltca_settings, True)
    if ltca_b is not None:
        b = [MeshExcitation.from_ltca(ltca_b, op["excitation"].torque) for op in ops]
    elif case is not None and model is not None and coarse_settings(model) is not None:
        settings = {**(ltca_settings or {}), **coarse_settings(model)}
        b = [ltca_excitation(case, op["excitation"].torque, errors, cache=cache, ltca_settings=settings)[0]
             for op in ops]
    else:
        b = [None] * len(ops)
    return list(zip(a, b))


def add_dynamics_errors(ds, ops, solve, case=None, errors=None, *, harmonics=None, cache=None, ltca_settings=None,
                        coarse_ltca=None, tangent=False, responses=None):
    """``<figure>_error`` of `DYNAMIC_FIGURES` in the `run_dynamics` Dataset ``ds``, in place: each operating point
    of ``ops`` solved again with the excitations of a and b (`coarse_excitations`) by ``solve(system)`` (the run's
    solver at half its resolution; warnings are the run's own and are not repeated). The RMS figures and the
    extremes of W are estimated from their parts (`accuracy.rms_error`, `accuracy.extreme_error`): the records
    in ``ds`` and the mesh force at the LTCA positions of the run's ``responses`` (one per torque)."""
    import xarray as xr

    from .outputs import response_outputs
    t0 = time.perf_counter()
    pairs = coarse_excitations(ops, case, errors, cache=cache, ltca_settings=ltca_settings, ltca_b=coarse_ltca,
                               tangent=tangent)
    solved, records = [], []
    for which in (0, 1):
        outs, recs = [], []
        for op, ex in zip(ops, (p[which] for p in pairs)):
            if ex is None:
                outs = None
                break
            system = op["system"].with_mesh(ex, harmonics=harmonics)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                resp = solve(system)
            out = response_outputs(resp, op["model"], system.torque, rolling_stiffness=op["rolling_stiffness"],
                                   static_bearing_forces=op["static"].bearing_forces if op["static"] else None,
                                   excitation_period=system.period_time)
            outs.append(out[[n for n in DYNAMIC_FIGURES + ("static_mesh_force",) if n in out]])
            recs.append(_records(out, resp))
        solved.append(None if outs is None else xr.concat(outs, dim="torque").assign_coords(torque=ds.torque))
        records.append(None if outs is None else recs)
    parts = None
    if responses is not None and records[0] is not None:
        fine = [_records(ds.isel(torque=i), r) for i, r in enumerate(responses)]
        parts = _parts_errors(ds, fine, records[0], records[1])
    add_errors(ds, solved[0], solved[1], DYNAMIC_FIGURES, parts_errors=parts)
    ds.attrs["error_estimate_seconds"] = time.perf_counter() - t0
    return ds


def _records(out, resp):
    """The parts of one torque's figures: harmonic energies of the DTE, the mesh force and the accelerations
    (`accuracy.harmonic_energies`), and W at the LTCA positions (the record's W without them)."""
    periods = int(out.attrs.get("record_periods", 1))
    at = getattr(resp, "position_force", None)
    return {"dte_rms": harmonic_energies(out.dte.values, periods),
            "mesh_force_rms": harmonic_energies(out.mesh_force.values, periods),
            "acceleration_rms": harmonic_energies(out.acceleration.values, periods),
            "W": np.asarray(out.mesh_force.values if at is None else at, float)}


def _parts_errors(ds, fine, a, b):
    """name -> estimate (torque-first array of the figure's shape) of the RMS figures and the extremes of W from
    the per-torque parts of the run (``fine``) and of the coarse solutions a and b (b may be None)."""
    out = {}
    for name in ("dte_rms", "mesh_force_rms", "acceleration_rms"):
        out[name] = np.array([rms_error(f[name], x[name], None if b is None else b[i][name])
                              for i, (f, x) in enumerate(zip(fine, a))])
    for name, extreme in (("max_mesh_force", np.max), ("min_mesh_force", np.min)):
        out[name] = np.array([extreme_error(f["W"], x["W"], None if b is None else b[i]["W"], extreme)
                              for i, (f, x) in enumerate(zip(fine, a))])
    out["dynamic_factor"] = out["max_mesh_force"] / np.asarray(ds.static_mesh_force.values, float)
    return out


def coarse_points(ops, ltca_b=None):
    """Per operating point the two coarse `run.operating_point` dicts (a, b) of the error estimate: the same
    structure with the excitation at every other LTCA position (a) and from ``ltca_b`` (b; None without it).
    None where the table cannot be halved."""
    from ..system.excitation import MeshExcitation
    out = []
    for op in ops:
        ex_a = coarse_excitation(op["excitation"])
        ex_b = None if ltca_b is None else MeshExcitation.from_ltca(ltca_b, op["excitation"].torque)
        out.append(tuple(None if ex is None else {**op, "excitation": ex, "system": op["system"].with_mesh(ex)}
                         for ex in (ex_a, ex_b)))
    return out
