"""Speed × torque sweeps of the periodic steady state: RMS DTE maps (paper Fig. 8), resonances, contact loss.

``run_sweep(case, speeds_rpm, torques)`` runs the LTCA once for all torques, builds the equation of motion once
per torque (`run.operating_point`) and, for every pinion speed, only what depends on the speed: the dynamic
stiffness D_n = K̄ − (nω₀)² M + i nω₀ (C + Ω G + c_m V Vᵀ) of each retained harmonic n = 1..H, its receptance to
the mesh vector, and the (2H+1) harmonic-balance system on the mesh coordinate (the same algebra as
`harmonic_balance.solve_harmonic_balance`, which it reproduces to round-off). The static part (n = 0: K̄ on the
rigid-mode gauge) does not depend on the speed and is solved once per torque.

Each (speed, torque) point is reduced at once to

- ``rms_dte``, ``peak_to_peak_dte`` — the DTE δ = Vᵀq along the contact normal (RMS with the mean removed,
  from the harmonics by Parseval; peak-to-peak from the sampled period);
- ``dynamic_factor`` = max W / P, ``max_mesh_force``, ``min_mesh_force`` — the mesh force
  W = k_m(δ − e_m) + c_m δ̇ at the LTCA positions (where k_m, e_m are the LTCA's values), ``mesh_force_rms``;
- ``contact_loss_fraction`` — the fraction of the LTCA positions at which the linear model's W < 0 (the teeth would
  separate; the linear model then is no longer valid, see `nonlinear`);
- ``bearing_acceleration_rms`` — RMS acceleration (mean removed) of every bearing node in x, y, z.

Full time histories (one period of DTE and mesh force) are kept only for the speeds in ``history_speeds_rpm``.
With ``mesh="nonlinear"`` the sweep integrates the mesh with contact loss instead (`nonlinear_sweep.sweep_nonlinear`),
upwards and downwards in speed. ``mesh_stiffness="tangent"`` replaces the paper's secant k_m, e_m of the linear
mesh by the tangent k_t, e_t of the LTCA relation at the load (`linearisation`), the linearisation of the
nonlinear mesh.

Work is split into blocks of (torque, consecutive speeds); `parallel.map_blocks` runs them in-process or on
Dask. Every point is computed by the same deterministic code whatever the block it falls in, so the result does
not depend on the number of workers.
"""
from __future__ import annotations

import math
import time as _time

import numpy as np

from ..errors import SPEED_LIMITS_RPM, InputError, distinct_positive_values
from ..threads import single_blas_thread
from .sweep_point import QUANTITIES, SWEEP_SAMPLES_PER_MESH, build_context

__all__ = ["run_sweep", "speed_grid"]

DEFAULT_SPEEDS = (1000.0, 10000.0, 25.0)  # r/min: start, stop, step (Fig. 8 range)
DEFAULT_TORQUES = (100.0, 300.0, 500.0, 1000.0, 1500.0, 2000.0, 2500.0)  # N m, the short-term set
BLOCK_SPEEDS = 16  # speeds per task (a block of one torque)

#: the most speeds one sweep takes (a grid is counted before it is made)
MAX_SPEEDS = 100_000


def speed_grid(start, stop, step) -> np.ndarray:
    """Pinion speeds start, start+step, ..., stop [r/min] (stop included when on the grid).

    Raises `InputError` (field ``speed_rpm``) for an empty or reversed range, a step ≤ 0 and speeds ≤ 0.
    """
    try:
        a, b, h = (float(x) for x in (start, stop, step))
    except (TypeError, ValueError):
        raise InputError("speed_rpm",
                         f"start, stop and step must be numbers, got {start!r}:{stop!r}:{step!r}") from None
    if not all(math.isfinite(x) for x in (a, b, h)):
        raise InputError("speed_rpm", f"start, stop and step must be finite, got {a:g}:{b:g}:{h:g}")
    if a <= 0:
        raise InputError("speed_rpm", f"speeds must be > 0 r/min, the range starts at {a:g}")
    if h <= 0:
        raise InputError("speed_rpm", f"the step must be > 0 r/min, got {h:g}")
    if b < a:
        raise InputError("speed_rpm", f"reversed range {a:g}:{b:g} (stop must be >= start)")
    lo, hi = SPEED_LIMITS_RPM
    if a < lo or b > hi:
        raise InputError("speed_rpm", f"speeds must be within {lo:g} .. {hi:g} r/min, got {a:g}:{b:g}")
    n = int(math.floor((b - a) / h * (1 + 1e-12) + 1e-9)) + 1  # counted before anything is allocated
    if n > MAX_SPEEDS:
        raise InputError("speed_rpm", f"{a:g}:{b:g}:{h:g} is {n:.3g} speeds, more than the {MAX_SPEEDS} of one sweep; "
                                     f"use a larger step (e.g. {(b - a) / 400:.3g} r/min for 400 speeds)")
    return a + h * np.arange(n)


def check_speeds(speeds_rpm) -> np.ndarray:
    """Validated 1-D array of distinct, increasing pinion speeds > 0 [r/min]."""
    try:
        s = np.atleast_1d(np.asarray(speeds_rpm, float)).ravel()
    except (TypeError, ValueError):
        raise InputError("speed_rpm", f"speeds must be numbers in r/min, got {speeds_rpm!r}") from None
    if s.size == 0:
        raise InputError("speed_rpm", "no speeds given (empty range)")
    if not np.all(np.isfinite(s)):
        raise InputError("speed_rpm", f"speeds must be finite, got {s[~np.isfinite(s)][0]:g}")
    if np.any(s <= 0):
        raise InputError("speed_rpm", f"speeds must be > 0 r/min, got {s[s <= 0][0]:g}")
    if s.size > 1 and np.any(np.diff(s) <= 0):
        raise InputError("speed_rpm", "speeds must be distinct and increasing")
    return s


def _torques(torques):
    """Distinct output torques > 0 [N m], sorted."""
    return sorted(distinct_positive_values("torque", list(np.atleast_1d(np.asarray(torques, dtype=object)))))


def run_sweep(case, speeds_rpm=None, torques=None, errors="short", mesh="linear", workers=1, scheduler=None, *,
              harmonics=None, ltca=None, history_speeds_rpm=(), samples_per_mesh=SWEEP_SAMPLES_PER_MESH,
              resonances=True, block_speeds=BLOCK_SPEEDS, progress=None, nonlinear=None, mesh_stiffness="secant",
              error_estimate=True, coarse_ltca=None, receptances="shared"):
    """Steady-state response of ``case`` over a grid of pinion speeds and output torques (paper Fig. 8).

    Parameters
    ----------
    case : Case or str
        Case or built-in case name.
    speeds_rpm : array_like, optional
        Pinion speeds [r/min], > 0, increasing (default 1000, 1025, ..., 10000).
    torques : sequence of float, optional
        Output torques on the wheel [N m] (default: 100, 300, 500, 1000, 1500, 2000, 2500).
    errors : str
        Error set of the LTCA (default ``"short"``, the paper's Fig. 8).
    mesh : {"linear", "nonlinear"}
        ``linear``: the paper's time-varying mesh k_m(θ), e_m(θ), harmonic balance per point;
        ``nonlinear``: mesh force from the LTCA's force–approach relation with contact loss, integrated in
        time upwards and downwards in speed (`nonlinear_sweep.sweep_nonlinear`).
    workers : int
        1: in this process; N > 1: N local worker processes (`parallel.open_workers`, no Dask).
    scheduler : str, optional
        Address of an existing Dask scheduler; overrides ``workers``.
    harmonics : int, optional
        Harmonics H of the excitation cycle kept (default: those of the k_m, e_m series, as `run_dynamics`).
    ltca : xarray.Dataset, optional
        LTCA results to use (torques must include or bracket the sweep's).
    history_speeds_rpm : sequence of float
        Speeds of the grid at which one period of DTE and mesh force is kept.
    samples_per_mesh : int
        Time samples per mesh period for max/min mesh force, p-p DTE and the contact-loss fraction.
    resonances : bool
        Add the modal table and the predicted resonance speeds (`resonance`).
    block_speeds : int
        Speeds per task (a task is one torque × a block of consecutive speeds).
    progress : callable, optional
        ``progress(done, total)`` after each task.
    nonlinear : dict, optional
        Settings of the nonlinear sweep (see `nonlinear_sweep.sweep_nonlinear`).
    mesh_stiffness : {"secant", "tangent"}
        Stiffness law of the linear mesh (`linearisation`): ``secant``, the paper's k_m, e_m (Eqs. 2, 5, 7);
        ``tangent``, k_t = ∂W/∂δ of the LTCA force–approach relation at the operating load with
        e_t = ξ − P/k_t, the consistent linearisation of the nonlinear mesh (LTCAs also at T(1 ± h)). The mesh
        damping c_m is the same in both. Only with ``mesh="linear"``.
    error_estimate : bool
        Add ``<figure>_error`` for the headline figures of every point, ``resonance_speed_error`` and
        ``error_flagged`` (`accuracy`): each point solved again at every other LTCA position and, with the LTCA
        at half the positions and points per line (``coarse_ltca``, run when the sweep runs its own LTCA), the
        harmonics halved with the table.
    coarse_ltca : xarray.Dataset, optional
        The LTCA at half the positions per mesh and half the points per line, with ``ltca`` given.
    receptances : {"shared", "full"}
        ``shared``: each speed's receptances solved once without the mesh for all torques, each torque's by
        Sherman–Morrison (exact, checked: `base_receptance`); ``full``: a sparse LU per D_n (the reference).

    Returns
    -------
    xarray.Dataset
        ``sweep.nc``: dims ``torque`` × ``speed`` (× ``bearing`` × ``direction``; ``sweep`` up/down for the
        nonlinear mesh); see the module doc for the variables.
    """
    from ..case import load_case
    from .parallel import PRELOAD, Connection, check_workers

    if isinstance(case, str):
        case = load_case(case)
    if mesh not in ("linear", "nonlinear"):
        raise InputError("mesh", f"{mesh!r} (allowed: linear, nonlinear)")
    if receptances not in ("shared", "full"):
        raise InputError("receptances", f"{receptances!r} (allowed: shared, full)")
    from .linearisation import check_mesh_stiffness
    check_mesh_stiffness(mesh_stiffness)
    if mesh == "nonlinear" and mesh_stiffness != "secant":
        raise InputError("mesh_stiffness", f"{mesh_stiffness!r} applies to the linear mesh only (mesh='nonlinear' "
                                          "takes the whole force-approach relation)")
    speeds = check_speeds(speed_grid(*DEFAULT_SPEEDS) if speeds_rpm is None else speeds_rpm)
    torques = _torques(DEFAULT_TORQUES if torques is None else torques)
    if scheduler is None:
        check_workers(workers)
    if harmonics is not None and (int(harmonics) != harmonics or harmonics < 1):
        raise InputError("harmonics", f"must be an integer >= 1, got {harmonics!r}")
    if int(samples_per_mesh) != samples_per_mesh or samples_per_mesh < 8:
        raise InputError("samples_per_mesh", f"must be an integer >= 8, got {samples_per_mesh!r}")
    hist = [float(x) for x in history_speeds_rpm]
    missing = [x for x in hist if not np.any(speeds == x)]
    if missing:
        raise InputError("history_speeds_rpm", f"{missing[0]:g} r/min is not a speed of the sweep grid")
    es = case.errors(errors) if not hasattr(errors, "pinion") else errors
    # before any work: an unreachable scheduler fails at once; local workers fork with the blocks' code imported,
    # started in a thread while this process runs the LTCA and builds the contexts (`parallel.Connection`)
    cluster = Connection(workers, scheduler, PRELOAD["nonlinear" if mesh == "nonlinear" else "sweep"])
    try:
        if mesh == "nonlinear":
            from .nonlinear_sweep import sweep_nonlinear
            return sweep_nonlinear(case, speeds, torques, es, workers=workers, scheduler=scheduler, ltca=ltca,
                                   progress=progress, resonances=resonances, client=cluster.client(),
                                   history_speeds_rpm=hist, error_estimate=error_estimate, coarse_ltca=coarse_ltca,
                                   **(nonlinear or {}))
        return _sweep_linear(case, speeds, torques, es, ltca, harmonics, samples_per_mesh, hist, block_speeds,
                             resonances, workers, scheduler, cluster, progress, mesh_stiffness, error_estimate,
                             coarse_ltca, receptances)
    finally:
        cluster.close()


def _sweep_linear(case, speeds, torques, es, ltca, harmonics, samples_per_mesh, hist, block_speeds, resonances,
                  workers, scheduler, cluster, progress, mesh_stiffness="secant", error_estimate=True, coarse_ltca=None,
                  receptances="shared"):
    from . import linearisation as lin
    from .parallel import worker_count
    from .run import operating_point
    start = _time.perf_counter()
    tangent = mesh_stiffness == "tangent"
    own_ltca = ltca is None
    if ltca is None:
        from ..pipeline import run_ltca
        ltca = run_ltca(case, torques=lin.tangent_torques(torques) if tangent else torques, errors=es)
    ltca_seconds = _time.perf_counter() - start
    mesh_periods = int(ltca.attrs.get("mesh_periods", 1))
    source = lin.tangent_ltca(ltca, torques) if tangent else ltca
    ops = [operating_point(case, t, source, speed_rpm=float(speeds[0]), harmonics=harmonics) for t in torques]
    if tangent:  # the same mesh damping as the secant model (c_m from the paper's mean k_m)
        for op, t in zip(ops, torques):
            lin.keep_secant_damping(op, float(source.secant_mesh_stiffness.sel(torque=t).mean()))
    coarse = [(None, None)] * len(ops)
    if error_estimate:  # the coarse solutions a and b of the error estimate (`accuracy`), at half resolution
        from .coarse import coarse_ltca_b, coarse_points
        if coarse_ltca is None and own_ltca:
            coarse_ltca = coarse_ltca_b(case, torques, es, case.ltca.model, tangent=tangent)
        elif coarse_ltca is not None and tangent:
            coarse_ltca = lin.tangent_ltca(coarse_ltca, torques)
        coarse = coarse_points(ops, coarse_ltca)
    half = None if harmonics is None else max(int(harmonics) // 2, 1)
    from .sweep_point import sample_count
    # one record length for every torque (their histories share the sample axis); one LTCA table for all
    common = max(sample_count(op, harmonics, samples_per_mesh, mesh_periods) for op in ops)
    with single_blas_thread():  # the same BLAS thread count as the blocks, wherever they run
        contexts = [(build_context(op, harmonics, samples_per_mesh, mesh_periods, samples=common),
                     *(None if c is None else build_context(c, half, samples_per_mesh // 2, mesh_periods)
                       for c in pair)) for op, pair in zip(ops, coarse)]
    setup_seconds = _time.perf_counter() - start - ltca_seconds
    step = max(int(block_speeds), 1)
    tasks = []
    for i in range(len(torques)):
        for j in range(0, speeds.size, step):
            block = speeds[j:j + step]
            tasks.append((i, (block, [h for h in hist if np.any(block == h)])))
    t_solve = _time.perf_counter()
    from .base_receptance import solve_tasks, sweep_receptances
    from .peak_prediction import forcing_harmonics
    kept = forcing_harmonics(mesh_periods) if resonances else 0  # what the predicted peaks take of the receptances
    client = cluster.client()
    results, fallbacks = solve_tasks(contexts, tasks, speeds, step, len(torques), receptances, progress, client,
                                     kept)
    solve_seconds = _time.perf_counter() - t_solve
    ds = _assemble(case, ltca, es, torques, speeds, [c[0] for c in contexts], ops, tasks, results, hist)
    if error_estimate:
        from .sweep_errors import add_sweep_errors
        add_sweep_errors(ds, speeds, tasks, results)
    ds.attrs.update(mesh_stiffness_model=mesh_stiffness, receptances=receptances, receptance_fallbacks=fallbacks)
    if tangent:
        from .outputs import NORMAL
        ds.attrs["tangent_step"] = lin.TANGENT_STEP
        ds["secant_mean_mesh_stiffness"] = (("torque",), np.array(
            [float(source.secant_mesh_stiffness.sel(torque=t).mean()) for t in torques]), {
            "units": "N/m", "direction": NORMAL, "long_name": "mean of the paper's (secant) k_m"})
        ds["mean_mesh_stiffness"].attrs.update(long_name="mean tangent mesh stiffness k_t",
                                               description="mean tangent mesh stiffness k_t = dW/d(delta) at P")
    if resonances:
        from .resonance import add_resonances
        kbar = [tuple(None if c is None else c["system"].mean_stiffness for c in pair) for pair in coarse]
        add_resonances(ds, ops, coarse_stiffness=kbar if error_estimate else None,
                       receptances=sweep_receptances(len(torques), speeds, tasks, results))
    ds.attrs.update({"ltca_seconds": ltca_seconds, "setup_seconds": setup_seconds, "solve_seconds": solve_seconds,
                     "workers": worker_count(client, workers),
                     "scheduler": str(scheduler) if scheduler is not None else "",
                     "run_seconds": _time.perf_counter() - start})
    return ds


def _assemble(case, ltca, es, torques, speeds, contexts, ops, tasks, results, hist):
    import xarray as xr

    from .outputs import NORMAL, motion_nodes
    data, acc, histories = _gather(len(torques), speeds, contexts[0].out_dofs.shape[0], tasks, results)
    model = ops[0]["model"]
    bearings = [role.split(" ", 1)[1] for nm, role in motion_nodes(model) if role.startswith("bearing")]
    bnodes = [nm for nm, role in motion_nodes(model) if role.startswith("bearing")]
    normal = {"direction": NORMAL}
    dims = ("torque", "speed")
    ds = xr.Dataset(
        {
            "rms_dte": (dims, data["rms_dte"], {"units": "m", "long_name": "RMS DTE",
                                                              "description": "RMS of the dynamic transmission error "
                                                "(mesh deflection δ = Vᵀq), mean removed", **normal}),
            "peak_to_peak_dte": (dims, data["peak_to_peak_dte"], {"units": "m", "long_name": "peak-to-peak DTE",
                                                                  **normal}),
            "mean_dte": (dims, data["mean_dte"], {"units": "m", "long_name": "mean DTE", **normal}),
            "dynamic_factor": (dims, data["dynamic_factor"], {"units": "1", "long_name": "dynamic factor max W / P"}),
            "max_mesh_force": (dims, data["max_mesh_force"], {"units": "N", "long_name": "largest mesh force",
                                                                            "description": "largest mesh force "
                                                              "W = k_m(δ − e_m) + c_m δ̇ over the period",
                                                              **normal}),
            "min_mesh_force": (dims, data["min_mesh_force"], {"units": "N", "long_name": "smallest mesh force",
                                                                            "description": "smallest mesh force "
                                                              "(< 0: the teeth would separate)", **normal}),
            "mesh_force_rms": (dims, data["mesh_force_rms"], {"units": "N", "long_name": "RMS of the mesh force, "
                                                              "mean removed", **normal}),
            "contact_loss_fraction": (dims, data["contact_loss_fraction"], {
                "units": "1", "long_name": "contact-loss fraction",
                              "description": "fraction of the period in which the linear mesh force W < 0 (teeth "
                                           "would separate; the linear model is not valid there)"}),
            "bearing_acceleration_rms": (dims + ("bearing", "direction"), acc, {
                "units": "m/s^2", "long_name": "RMS bearing acceleration",
                                  "description": "RMS acceleration of the bearing node, mean removed"}),
            "last_harmonic_ratio": (dims, data["last_harmonic_ratio"], {
                "units": "1", "long_name": "last DTE harmonic ratio",
                              "description": "|δ_H| / max |δ_n|: size of the last retained DTE harmonic"}),
            "mean_mesh_stiffness": (("torque",), np.array([c.mean_stiffness for c in contexts]),
                                    {"units": "N/m", "long_name": "mean mesh stiffness k̄ of the LTCA", **normal}),
            "static_mesh_force": (("torque",), np.array([c.static_force for c in contexts]),
                                  {"units": "N", "long_name": "static normal mesh force P", **normal}),
            "mesh_damping": (("torque",), np.array([c.mesh_damping for c in contexts]),
                             {"units": "N s/m", "long_name": "mesh damping c_m = 2ζ_m√(k̄ m_e)"}),
            "harmonics": (("torque",), np.array([c.harmonics for c in contexts]),
                          {"units": "1", "long_name": "harmonics H of the excitation cycle kept"}),
        },
        coords={
            "torque": ("torque", np.asarray(torques, float), {"units": "N m",
                                                              "long_name": "output torque on the driven wheel"}),
            "speed": ("speed", speeds, {"units": "rpm", "long_name": "pinion speed"}),
            "bearing": ("bearing", bearings),
            "bearing_node": ("bearing", bnodes),
            "direction": ("direction", ["x", "y", "z"]),
        },
        attrs={"title": "helixdyn speed x torque sweep (paper Fig. 8)", "case": case.name,
               "error_set": es.name, "mesh_model": "linear", "solver": "harmonic_balance",
               "pinion_teeth": int(ltca.attrs.get("pinion_teeth", case.pair.pinion.teeth)),
               "wheel_teeth": int(ltca.attrs.get("wheel_teeth", case.pair.wheel.teeth)),
               "excitation_mesh_periods": int(ltca.attrs.get("mesh_periods", 1)),
               "samples_per_period": int(contexts[0].angle_samples.size),
               "ltca_compliance": str(ltca.attrs.get("compliance", "")),
               "software": "helixdyn", "citation": getattr(case, "citation", ""),
               "rms_note": "RMS from the harmonics (Parseval); max/min W, p-p DTE and the contact-loss fraction "
                           "from the sampled period"})
    return _with_histories(ds, hist, histories, contexts[0].angle_samples, len(torques)) if hist else ds


def _gather(nt, speeds, n_b, tasks, results):
    """The blocks' results on the (torque, speed) grid: the scalar figures, the bearing accelerations and the
    {(torque index, speed): (DTE, mesh force)} histories."""
    data = {k: np.empty((nt, speeds.size)) for k in QUANTITIES}
    acc = np.empty((nt, speeds.size, n_b, 3))
    histories = {}
    pos = {float(s): j for j, s in enumerate(speeds)}
    for (i, (block, _)), (out, a, h, _) in zip(tasks, results):
        cols = [pos[float(s)] for s in block]
        for k in QUANTITIES:
            data[k][i, cols] = out[k]
        acc[i, cols] = a
        for s, v in h.items():
            histories[(i, s)] = v
    return data, acc, histories


def _with_histories(ds, hist, histories, angles, nt):
    """``ds`` with the DTE and mesh force over one excitation period at the history speeds ``hist``."""
    from .outputs import NORMAL
    normal = {"direction": NORMAL}
    dh = np.full((nt, len(hist), angles.size), np.nan)
    wh = np.full((nt, len(hist), angles.size), np.nan)
    for (i, s), (d, w) in histories.items():
        dh[i, hist.index(s)] = d
        wh[i, hist.index(s)] = w
    ds = ds.assign_coords(history_speed=("history_speed", np.asarray(hist), {"units": "rpm"}),
                          history_angle=("sample", angles,
                                         {"units": "rad", "long_name": "pinion angle over one excitation cycle"}))
    ds["dte_history"] = (("torque", "history_speed", "sample"), dh, {"units": "m", "long_name": "DTE over one "
                                                                     "excitation period", **normal})
    ds["mesh_force_history"] = (("torque", "history_speed", "sample"), wh,
                                {"units": "N", **normal, "long_name": "mesh force over one period"})
    return ds
