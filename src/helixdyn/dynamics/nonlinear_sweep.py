"""Up- and down-sweeps in speed with the nonlinear mesh (`nonlinear`) over torques: the driver and the Dataset.

Each torque's reduced structure and the force–approach table are built once; one task per (torque, direction)
integrates the speeds in sweep order (`nonlinear.sweep_direction`). With the error estimate (`accuracy`) every
speed is integrated again at half the time steps with the LTCA table at every other position (a) and with the
LTCA at half the positions and points per line (b), each from the state the run reached at that speed.
"""
from __future__ import annotations

import time as _time

import numpy as np

from ..errors import InputError
from .mesh_force import MeshForceTable, table_torques
from .nonlinear import CUTOFF_HZ, NL_QUANTITIES, STEPS_PER_MESH, coarse_reduced, reduce_system, sweep_direction

__all__ = ["sweep_nonlinear"]


def _direction_task(shared, speeds, direction, kwargs):
    red, table, coarse = shared
    order = speeds if direction == "up" else speeds[::-1]
    res = sweep_direction(red, table, order, coarse=coarse, **kwargs)
    if direction == "down":  # back to ascending speed
        for part in [res] + res["coarse"]:
            for k in NL_QUANTITIES + ("bearing_acceleration_rms",):
                part[k] = part[k][::-1]
    return res


def _coarse_models(case, ltca, torques, errors, ops, reds, N, coarse_ltca, own_ltca):
    """Per torque the (ReducedSystem, MeshForceTable) of the coarse solutions a and b (half the steps), and per
    torque their mean mesh stiffness (a, b) [N/m] for the resonance speeds' estimate."""
    from .accuracy import coarse_ltca as every_other
    from .coarse import coarse_ltca_b, coarse_points
    if N % 2:
        return [[] for _ in ops], None
    if coarse_ltca is None and own_ltca:
        coarse_ltca = coarse_ltca_b(case, table_torques(torques), errors, case.ltca.model)
    tables = [None if lt is None else MeshForceTable.from_ltca(lt, N // 2) for lt in (every_other(ltca), coarse_ltca)]
    models, stiffness = [], []
    for red, pair in zip(reds, coarse_points(ops, coarse_ltca)):
        models.append([(coarse_reduced(red, c, N // 2), t) for c, t in zip(pair, tables)
                       if c is not None and t is not None])
        stiffness.append(tuple(None if c is None else c["system"].mean_stiffness for c in pair))
    return models, stiffness


def sweep_nonlinear(case, speeds, torques, errors, *, workers=1, scheduler=None, ltca=None, progress=None,
                    resonances=True, steps_per_mesh=STEPS_PER_MESH, tolerance=1e-4, max_periods=300,
                    cutoff_Hz=CUTOFF_HZ, directions=("up", "down"), history_speeds_rpm=(), client=None,
                    error_estimate=True, coarse_ltca=None):
    """Up- and down-sweeps in speed with the nonlinear mesh at each torque (see the module doc).

    Parameters
    ----------
    case : Case
    speeds : ndarray
        Ascending pinion speeds [r/min].
    torques : list of float
        Output torques [N m].
    errors : ErrorSet
    ltca : xarray.Dataset, optional
        LTCA over the force–approach torques (default: run at `table_torques` of ``torques``); must contain
        the operating torques.
    steps_per_mesh : int
        Time steps per mesh period (the steps per cycle must be a multiple of the LTCA positions per cycle).
    tolerance, max_periods : float, int
        Periodicity test per speed (see `nonlinear.sweep_direction`).
    cutoff_Hz : float
        Highest natural frequency kept in the reduced structure.
    directions : tuple
        ``("up", "down")`` or one of them.
    error_estimate : bool
        ``<figure>_error`` of every point (`accuracy`; the coarse solutions at half the steps).
    coarse_ltca : xarray.Dataset, optional
        The LTCA at half the positions and points per line over the same torques, with ``ltca`` given.

    Returns
    -------
    xarray.Dataset
        dims ``sweep`` (up, down) × ``torque`` × ``speed``: the sweep quantities, ``separation_fraction``.
    """
    from .parallel import map_blocks
    from .resonance import add_resonances
    from .run import operating_point
    start = _time.perf_counter()
    for d in directions:
        if d not in ("up", "down"):
            raise InputError("directions", f"{d!r} (allowed: up, down)")
    own_ltca = ltca is None
    if ltca is None:
        from ..pipeline import run_ltca
        ltca = run_ltca(case, torques=table_torques(torques), errors=errors)
    lt = np.asarray(ltca.torque.values, float)
    missing = [t for t in torques if not np.any(np.isclose(lt, t, rtol=1e-9))]
    if missing:
        raise InputError("torque", f"{missing[0]:g} N m is not among the LTCA torques of the force-approach table")
    ltca_seconds = _time.perf_counter() - start
    mesh_periods = int(ltca.attrs.get("mesh_periods", 1))
    N = int(steps_per_mesh) * mesh_periods
    table = MeshForceTable.from_ltca(ltca, N)
    ops = [operating_point(case, t, ltca, speed_rpm=float(speeds[0])) for t in torques]
    reds = [reduce_system(op, N, cutoff_Hz) for op in ops]
    coarse, stiffness = _coarse_models(case, ltca, torques, errors, ops, reds, N, coarse_ltca, own_ltca) \
        if error_estimate else ([[] for _ in ops], None)
    kwargs = {"tolerance": tolerance, "max_periods": max_periods, "record": tuple(history_speeds_rpm)}
    tasks = [(i, (speeds, d, kwargs)) for i in range(len(torques)) for d in directions]
    t_solve = _time.perf_counter()
    results = map_blocks(_direction_task, [(r, table, c) for r, c in zip(reds, coarse)], tasks, workers=workers,
                         scheduler=scheduler, progress=progress, client=client)
    solve_seconds = _time.perf_counter() - t_solve
    ds = _dataset(case, errors, ltca, torques, speeds, directions, ops, reds, tasks, results, history_speeds_rpm, N)
    ds.attrs.update({"steps_per_mesh": int(steps_per_mesh), "tolerance": float(tolerance),
                     "max_periods": int(max_periods), "cutoff_Hz": float(cutoff_Hz), "table_torques_Nm": lt,
                     "ltca_seconds": ltca_seconds, "solve_seconds": solve_seconds,
                     "workers": int(workers) if scheduler is None else -1})
    if error_estimate and all(len(c) for c in coarse):
        _add_errors(ds, directions, tasks, results, len(coarse[0]))
    if resonances:
        add_resonances(ds, ops, coarse_stiffness=stiffness)
    ds.attrs["run_seconds"] = _time.perf_counter() - start
    return ds


def _stack(directions, tasks, results, n_torques, pick):
    """(sweep, torque, speed[, ...]) arrays of ``pick(result)`` per quantity."""
    first = pick(results[0])
    out = {k: np.empty((len(directions), n_torques) + np.shape(v)) for k, v in first.items()}
    for (i, (_, d, _)), res in zip(tasks, results):
        for k, v in pick(res).items():
            out[k][directions.index(d), i] = v
    return out


def _dataset(case, errors, ltca, torques, speeds, directions, ops, reds, tasks, results, history_speeds_rpm, N):
    import xarray as xr

    from .outputs import NORMAL, motion_nodes
    keys = NL_QUANTITIES + ("bearing_acceleration_rms",)
    data = _stack(directions, tasks, results, len(torques), lambda r: {k: r[k] for k in keys})
    nodes = [(nm, role) for nm, role in motion_nodes(ops[0]["model"]) if role.startswith("bearing")]
    dims = ("sweep", "torque", "speed")
    normal = {"direction": NORMAL}
    ds = xr.Dataset(
        {
            "rms_dte": (dims, data["rms_dte"], {"units": "m", "long_name": "RMS DTE (mean removed), nonlinear mesh",
                                                **normal}),
            "peak_to_peak_dte": (dims, data["peak_to_peak_dte"], {"units": "m", **normal}),
            "mean_dte": (dims, data["mean_dte"], {"units": "m", **normal}),
            "dynamic_factor": (dims, data["dynamic_factor"], {"units": "1", "long_name": "max W / P"}),
            "max_mesh_force": (dims, data["max_mesh_force"], {"units": "N", **normal}),
            "min_mesh_force": (dims, data["min_mesh_force"], {"units": "N", **normal}),
            "mesh_force_rms": (dims, data["mesh_force_rms"], {"units": "N", "long_name": "RMS mesh force, mean "
                                                              "removed", **normal}),
            "separation_fraction": (dims, data["separation_fraction"], {
                "units": "1", "long_name": "contact-loss fraction",
                              "description": "fraction of the period with the teeth apart (δ below first contact)"}),
            "contact_loss_fraction": (dims, data["separation_fraction"], {
                "units": "1", "long_name": "contact-loss fraction",
                              "description": "fraction of the period with the teeth apart (nonlinear mesh)"}),
            "bearing_acceleration_rms": (dims + ("bearing", "direction"), data["bearing_acceleration_rms"],
                                         {"units": "m/s^2"}),
            "periods": (dims, data["periods"], {"units": "1", "long_name": "excitation periods integrated"}),
            "converged": (dims, data["converged"].astype(bool), {"units": "1", "long_name": "periodic to tolerance"}),
            "response_periods": (dims, data["response_periods"].astype(int), {
                "units": "1", "long_name": "response period",
                              "description": "excitation periods after which the response repeats (1: periodic, "
                                           "2..: subharmonic, 0: not periodic within the limit: the statistics are "
                                           "those of the last period)"}),
            "static_mesh_force": (("torque",), np.array([r.static_force for r in reds]), {"units": "N", **normal}),
            "mean_mesh_stiffness": (("torque",), np.array([op["system"].mean_stiffness for op in ops]),
                                    {"units": "N/m", **normal}),
            "reduced_modes": (("torque",), np.array([r.modes for r in reds]), {"units": "1"}),
        },
        coords={"sweep": ("sweep", list(directions)),
                "torque": ("torque", np.asarray(torques, float), {"units": "N m"}),
                "speed": ("speed", speeds, {"units": "rpm", "long_name": "pinion speed"}),
                "bearing": ("bearing", [r.split(" ", 1)[1] for _, r in nodes]),
                "direction": ("direction", ["x", "y", "z"])},
        attrs={"title": "helixdyn speed x torque sweep, nonlinear mesh with contact loss", "case": case.name,
               "error_set": errors.name, "mesh_model": "nonlinear", "solver": "newmark (reduced, rank-one mesh)",
               "pinion_teeth": int(ltca.attrs.get("pinion_teeth", case.pair.pinion.teeth)),
               "excitation_mesh_periods": int(ltca.attrs.get("mesh_periods", 1)), "software": "helixdyn"})
    hist = [float(x) for x in history_speeds_rpm]
    if hist:
        nd, nt = len(directions), len(torques)
        dh = np.full((nd, nt, len(hist), N), np.nan)
        wh = np.full_like(dh, np.nan)
        for (i, (_, d, _)), res in zip(tasks, results):
            for j, sp in enumerate(hist):
                if sp in res["records"]:
                    dh[directions.index(d), i, j], wh[directions.index(d), i, j] = res["records"][sp]
        ds = ds.assign_coords(history_speed=("history_speed", np.asarray(hist), {"units": "rpm"}),
                              history_angle=("sample", np.arange(N) * (reds[0].period / N),
                                             {"units": "rad", "long_name": "pinion angle over one excitation cycle"}))
        ds["dte_history"] = (("sweep", "torque", "history_speed", "sample"), dh,
                             {"units": "m", "long_name": "DTE over the last excitation period", **normal})
        ds["mesh_force_history"] = (("sweep", "torque", "history_speed", "sample"), wh,
                                    {"units": "N", "long_name": "mesh force over the last period", **normal})
    return ds


def _add_errors(ds, directions, tasks, results, parts):
    """``<figure>_error``, ``rms_dte_coarse`` and ``error_flagged`` from the coarse solutions of every speed."""
    import xarray as xr

    from .accuracy import add_errors, add_flagged
    from .coarse import SWEEP_FIGURES
    keys = NL_QUANTITIES + ("bearing_acceleration_rms",)
    solved = []
    for which in range(parts):
        data = _stack(directions, tasks, results, ds.torque.size,
                      lambda r, w=which: {k: r["coarse"][w][k] for k in keys})
        solved.append(xr.Dataset({k: (ds[k].dims, data[k]) for k in keys if k in ds}))
    add_errors(ds, solved[0], solved[1] if parts > 1 else None, SWEEP_FIGURES)
    ds["rms_dte_coarse"] = (("coarse",) + ds.rms_dte.dims, np.stack([x.rms_dte.values for x in solved]), {
        "units": "m", "long_name": "RMS DTE of the coarse solutions",
                      "description": "RMS DTE of the error estimate's coarse solutions (a: every other LTCA position "
                                   "and half the steps; b: also half the points per line)"})
    ds.coords["coarse"] = ("coarse", ["a", "b"][:parts])
    add_flagged(ds, SWEEP_FIGURES)
