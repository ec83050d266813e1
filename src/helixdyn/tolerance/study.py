"""Monte Carlo tolerance study: the LTCA of many gear pairs drawn inside their ISO 1328 tolerances.

``run_tolerance_study(pair, tolerances, torques, samples)`` draws the samples (`sampling.sample_error_sets`),
solves the LTCA of each on one contact grid and returns a `ToleranceStudy`: per sample and torque the
peak-to-peak LSTE over the cycle and that of its mean mesh period (the mesh-order transmission error), the
mean and peak-to-peak TVMS, the peak-to-peak LCME, the face load factor (the largest over the mean of the
cycle-averaged load per unit face width: the contact pattern's K_Hβ), the first mesh harmonics of the LSTE
and the RMS of its part that is not periodic with the mesh (the long-term content that makes sidebands), next
to the same quantities for error-free flanks.

The face load factor is reported rather than the largest load intensity: at a contact line's corner (the
pinion tip at a face end) a single loaded point carries the line's load over a slice width, and its intensity
depends on the slice width under refinement, while the face load factor stays within about 0.5 % (docs/ltca.md,
generated table ``ltca-corner-intensity``).

The grid, the compliance and the flexibility λ of every position depend on the geometry only, so they are
built once per process and only the initial separation ε changes from sample to sample (for the analytic
compliance this saves little: `run_ltca` builds λ once per mesh phase already, and the solves dominate).
Every sample is solved exactly as `run_ltca` solves its `ErrorSet` (same grid, same warm-start chains), so
any sample can be rerun alone and gives the same numbers. Samples run in blocks, in-process or on
Dask workers (``workers``, ``scheduler``), with identical results.

The cycle is the whole hunting cycle when a tooth-dependent deviation (pitch, accumulated pitch, runout)
varies, and one mesh period otherwise, unless the `LtcaModel` asks for a cycle itself.
"""
from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..contact.ltca import ltca_inputs
from ..contact.model import cycle_mesh_periods
from ..errors import InputError
from ..gear.deviations import ErrorSet
from ..gear.geometry import GearPair
from .grid import HARMONICS, StudyGrid
from .result import DYNAMIC_OUTPUTS, LABELS, OUTPUTS, ToleranceStudy
from .sampling import ToleranceModel, on_design, sample_error_sets

#: samples per task: small enough that N workers finish within about one block of each other (a sample of the
#: paper's hunting cycle is ~0.5 s with the compiled contact solver), large enough to outlast a task's overhead
BLOCK_SAMPLES = 2
#: ``workers="auto"`` starts local workers only for work longer than this in one process [s]
AUTO_PARALLEL_SECONDS = 20.0
#: positions of the cycle beyond which the dynamics are refused: the response keeps up to 4 x N/2 harmonics,
#: and the dense harmonic balance of 2048 positions is ~1 GiB
MAX_DYNAMIC_POSITIONS = 2048


def _solve_block(grid: StudyGrid, error_sets):
    """One task: the outputs of consecutive samples (module level, so Dask can ship it)."""
    from ..threads import single_blas_thread
    with single_blas_thread():
        return [grid.solve(es) for es in error_sets]


def study_cycle(pair, tolerances: ToleranceModel, model, design: ErrorSet | None = None) -> int:
    """Mesh periods of the study: the model's own cycle if it names one, else the hunting cycle when a
    tooth-dependent deviation varies, and otherwise the period of the design's own (one mesh period without
    tooth-dependent design errors; a measured gear's flanks differ from tooth to tooth)."""
    if str(model.cycle) != "auto":
        return cycle_mesh_periods(pair, ErrorSet(), model.cycle)
    if tolerances.tooth_dependent:
        return pair.hunting_mesh_periods
    return 1 if design is None else cycle_mesh_periods(pair, design, "auto")


def run_tolerance_study(pair, tolerances: ToleranceModel, torques=None, samples: int = 100, *, model=None,
                        seed: int = 0, workers=1, scheduler=None, block: int = BLOCK_SAMPLES,
                        progress=None, announce=None, design: ErrorSet | None = None,
                        speeds_rpm=None) -> ToleranceStudy:
    """LTCA of `samples` gear pairs drawn inside `tolerances`, at every torque.

    Parameters
    ----------
    pair : GearPair or Case
        The gear pair (a `Case` supplies its LTCA model and torques). Its own error sets are not used: every
        sample's deviations come from `tolerances`.
    tolerances : ToleranceModel
        What is drawn and how (e.g. ``ToleranceModel.from_grades(pair, 6)``).
    torques : sequence of float
        Output torques on the driven wheel [N m] (default with a `Case`: the case's).
    samples : int
        Number of drawn pairs.
    model : LtcaModel, optional
        Compliance, grid and solver settings (default: the case's, or `LtcaModel()`).
    seed : int
        Seed of the draws (sample i is the same for every number of samples).
    workers : int or "auto"
        1: in-process; N > 1: N local worker processes (`parallel.open_workers`); ``"auto"``: one per core when
        the samples would take more than `AUTO_PARALLEL_SECONDS` in one process (timed on the first drawn sample),
        else 1.
    scheduler : str, optional
        Address of an existing Dask scheduler (then `workers` is not used).
    block : int
        Samples per task.
    progress : callable, optional
        ``progress(done, total)`` in samples.
    design : ErrorSet, optional
        The flanks every sample starts from: tooth modifications (tip and root relief, crowning, end relief) and
        any fixed deviation; a drawn deviation replaces the design's of its kind. Default: a `Case`'s
        modifications, else none. The "error-free" reference is the design itself. A measured gear (its
        flanks from `helixdyn.measurement`) in the design with zero tolerances (`GearTolerances()`) is studied
        as made against drawn mating gears.
    speeds_rpm : sequence of float, optional
        Pinion speeds [r/min] at which each sample's steady-state dynamics is solved as well (needs a `Case`
        with a ``[system]`` table): RMS DTE, dynamic factor and RMS bearing accelerations per sample, torque
        and speed (`helixdyn.dynamics.sweep.run_sweep`, the paper's secant mesh, harmonic balance).
    announce : callable, optional
        Called once before the samples start with a dict: ``samples``, ``mesh_periods``, ``positions``,
        ``seconds_per_sample`` (the first drawn sample's time; that sample is kept), ``workers`` and the
        estimated ``seconds`` for the rest (free cores assumed).

    Returns
    -------
    ToleranceStudy

    Examples
    --------
    >>> import math
    >>> from helixdyn.gear.geometry import Gear, GearPair
    >>> from helixdyn.contact.model import LtcaModel
    >>> pair = GearPair(Gear(20, "right"), Gear(20, "left"), 10e-3, math.radians(20), math.radians(25), 60e-3)
    >>> tol = ToleranceModel.from_grades(pair, 6, vary=("helix_slope",))
    >>> study = run_tolerance_study(pair, tol, [1500], 4, model=LtcaModel(positions_per_mesh=8,
    ...                             points_per_line=16))
    >>> study.dataset.lste_peak_to_peak.dims, study.dataset.lste_peak_to_peak.attrs["units"]
    (('sample', 'torque'), 'm')
    """
    if not isinstance(tolerances, ToleranceModel):
        raise InputError("tolerances", f"must be a ToleranceModel, got {type(tolerances).__name__}")
    if isinstance(block, bool) or not isinstance(block, (int, np.integer)) or block < 1:
        raise InputError("block", f"must be a whole number >= 1, got {block!r}")
    case = pair if not isinstance(pair, GearPair) else None
    if speeds_rpm is not None:
        from ..dynamics.sweep import check_speeds
        if case is None or "system" not in getattr(case, "raw", {}):
            raise InputError("speeds_rpm", "the dynamics of a tolerance study need a Case with a [system] table "
                                           "(the gear-shaft-bearing model)")
        speeds_rpm = check_speeds(speeds_rpm)
    if design is None:
        mods = getattr(pair, "modifications", None)  # a Case
        design = ErrorSet(name="design", pinion=mods["pinion"], wheel=mods["wheel"]) if mods else ErrorSet()
    label, pair, _, torques, s = ltca_inputs(pair, ErrorSet(), torques, model)
    drawn = [replace(d, errors=on_design(design, d.errors, tolerances))
             for d in sample_error_sets(pair, tolerances, samples, seed)]
    periods = study_cycle(pair, tolerances, s, design)
    positions = periods * s.positions_per_mesh
    if speeds_rpm is not None and positions > MAX_DYNAMIC_POSITIONS:
        gib = 16 * (4 * positions + 1) ** 2 / 2 ** 30  # the dense harmonic balance at up to 4 x N/2 harmonics
        raise InputError("speeds_rpm", f"the dynamics of this study's cycle ({periods} mesh periods x "
                                       f"{s.positions_per_mesh} positions = {positions}) would need a harmonic "
                                       f"balance of up to {gib:.0f} GiB per sample; at most "
                                       f"{MAX_DYNAMIC_POSITIONS} positions (fewer positions per mesh, or leave "
                                       "pitch, accumulated pitch and runout out of the study)")
    grid = StudyGrid(pair, s, torques, periods, case, speeds_rpm, samples=len(drawn) + 1)
    if workers != "auto":
        from ..dynamics.parallel import check_workers
        workers = check_workers(workers)
    start = time.perf_counter()
    cluster = _early_cluster(workers, scheduler)
    try:
        results, first, baseline, workers, built = _solve_samples(grid, design, drawn, workers, scheduler, block,
                                                                   progress, announce, periods, s, start, cluster)
    finally:
        if cluster is not None:  # (a failed start was raised by _solve_samples)
            cluster.close()
    elapsed = time.perf_counter() - start
    outputs = [r for block_results in results for r in block_results]
    ds = _dataset(pair, tolerances, s, label, torques, periods, drawn, outputs, baseline, seed, elapsed, speeds_rpm)
    ds.attrs["workers"] = 0 if scheduler is not None else int(workers)
    return ToleranceStudy(ds, error_sets=[d.errors for d in drawn], design=design)


def _early_cluster(workers, scheduler):
    """The `parallel.Connection` of `workers` local workers, started at once (in its thread) so that the workers
    start while this process builds the grid and times the first sample; None in-process or "auto"."""
    if scheduler is not None or workers == "auto" or workers == 1:
        return None
    from ..dynamics.parallel import PRELOAD, Connection
    return Connection(workers, None, PRELOAD["tolerance"])


def _solve_samples(grid, design, drawn, workers, scheduler, block, progress, announce, periods, s, start, cluster):
    """The baseline, the first sample (timed: the estimate) and the rest in blocks, in-process or on Dask."""
    from ..dynamics.parallel import map_blocks
    grid.built()
    built = time.perf_counter()
    baseline = _solve_block(grid, [design])[0]
    # the estimate times a drawn sample, not the error-free pair: errors make the cycle's spectrum (and with the
    # dynamics, the harmonic balance) much larger; that sample is kept, not solved again
    tick = time.perf_counter()
    first = _solve_block(grid, [drawn[0].errors])
    per_sample = time.perf_counter() - tick
    if progress is not None:
        progress(1, len(drawn))
    serial = per_sample * (len(drawn) - 1)
    if workers == "auto":
        from ..dynamics.parallel import default_workers
        workers = default_workers() if serial > AUTO_PARALLEL_SECONDS and scheduler is None else 1
    if announce is not None:
        n = 1 if scheduler is not None else workers
        announce({"samples": len(drawn), "mesh_periods": periods, "positions": periods * s.positions_per_mesh,
                  "seconds_per_sample": per_sample, "workers": workers if scheduler is None else "scheduler",
                  "seconds": serial if n == 1 else (serial + n * (built - start)) / (0.9 * n) + 3.0})
    rest = drawn[1:]
    blocks = [rest[i:i + block] for i in range(0, len(rest), block)]
    tasks = [(0, ([d.errors for d in b],)) for b in blocks]
    sizes = 1 + np.cumsum([len(b) for b in blocks])

    def report(done, total):
        if progress is not None:
            progress(int(sizes[done - 1]), len(drawn))

    client = None if cluster is None else cluster.client()
    results = [first] + map_blocks(_solve_block, [grid], tasks, workers=workers, scheduler=scheduler,
                                   progress=report, client=client)
    return results, first, baseline, workers, built


# long because: one entry per variable of the tolerance Dataset, each with its units, short name and description
def _dataset(pair, tolerances, s, label, torques, periods, drawn, outputs, baseline, seed, elapsed, speeds=None):
    import xarray as xr
    n = len(drawn)
    coords = {
        "sample": ("sample", np.arange(n), {"long_name": "drawn gear pair"}),
        "torque": ("torque", np.asarray(torques, float), {"units": "N m", "long_name": "output torque on the "
                                                                                     "driven wheel"}),
        "harmonic": ("harmonic", np.arange(1, HARMONICS + 1), {"long_name": "order of the mesh frequency"}),
        "pinion_tooth": ("pinion_tooth", np.arange(pair.pinion.teeth)),
        "wheel_tooth": ("wheel_tooth", np.arange(pair.wheel.teeth)),
    }
    normal = "contact normal (flank normal in the plane of action)"
    data = {}
    if speeds is not None:
        coords["speed"] = ("speed", np.asarray(speeds, float), {"units": "rpm", "long_name": "pinion speed"})
        coords["bearing"] = ("bearing", baseline["bearings"])
        coords["direction"] = ("direction", ["x", "y", "z"])
        for name, (units, long_name) in DYNAMIC_OUTPUTS.items():
            data[name] = (("sample", "torque", "speed"), np.array([o[name] for o in outputs]),
                          {"units": units, "long_name": LABELS[name], "description": long_name})
            data[f"error_free_{name}"] = (("torque", "speed"), baseline[name],
                                          {"units": units, "long_name": f"{LABELS[name]}, error-free",
                                           "description": f"{long_name}, error-free flanks"})
            note = f"estimated numerical error of {name} (dynamics.accuracy: {baseline['error_estimate_parts']} halved)"
            data[f"{name}_error"] = (("sample", "torque", "speed"), np.array([o[f"{name}_error"] for o in outputs]),
                                     {"units": units, "long_name": f"error of {LABELS[name]}", "description": note})
            data[f"error_free_{name}_error"] = (("torque", "speed"), baseline[f"{name}_error"],
                                                {"units": units, "long_name": f"error of {LABELS[name]}, error-free",
                                                 "description": f"{note}, error-free flanks"})
        data["bearing_acceleration_rms"] = (("sample", "torque", "speed", "bearing", "direction"),
                                            np.array([o["bearing_acceleration_rms"] for o in outputs]),
                                            {"units": "m/s^2", "long_name": "RMS bearing acceleration",
                                                               "description": "RMS acceleration of the bearing "
                                                                            "node, mean removed"})
    for name, (units, long_name) in OUTPUTS.items():
        data[name] = (("sample", "torque"), np.array([o[name] for o in outputs]),
                      {"units": units, "long_name": LABELS[name], "description": long_name, "direction": normal})
        data[f"error_free_{name}"] = (("torque",), baseline[name],
                                      {"units": units, "long_name": f"{LABELS[name]}, error-free",
                                       "description": f"{long_name}, error-free flanks"})
    data["lste_mesh_harmonic"] = (("sample", "torque", "harmonic"), np.array([o["lste_mesh_harmonic"]
                                                                              for o in outputs]),
                                  {"units": "m", "long_name": "amplitude of the LSTE at a mesh harmonic"})
    data["error_free_lste_mesh_harmonic"] = (("torque", "harmonic"), baseline["lste_mesh_harmonic"],
                                             {"units": "m", "long_name": "LSTE mesh harmonic, error-free flanks"})
    directions = {"profile": "transverse", "helix": "transverse", "pitch": "reference circle (transverse plane)",
                  "accumulated": "reference circle (transverse plane)", "long_term": "reference circle (transverse "
                  "plane)", "runout": "radial", "misalignment":
                  "over the face width"}
    for key in drawn[0].values:
        values = np.array([d.values[key] for d in drawn])
        gear = key.split("_", 1)[0]
        if key.endswith(("pitch_offset", "single_pitch")):
            dims = ("sample", f"{gear}_tooth")
        else:
            dims = ("sample",)
        kind = next((k for k in directions if k in key), "")
        units = "rad" if key.endswith("phase") else "1" if key.endswith("attempts") else "m"
        long_name = f"drawn {key.replace('_', ' ')}" if units != "1" else f"{gear} draws to pass inspection"
        attrs = {"units": units, "long_name": long_name}
        if units == "m":
            attrs["direction"] = directions.get(kind, "")
        data[key] = (dims, values, attrs)
    for gear in ("pinion", "wheel"):
        offsets = data[f"{gear}_pitch_offset"][1]
        data[f"{gear}_pitch_spread"] = (("sample",), np.ptp(offsets, axis=1),
                                        {"units": "m", "long_name": f"{gear} pitch-offset range",
                                                       "description": f"{gear} flank offsets (pitch part), largest "
                                                                    "minus smallest", "direction": directions["pitch"]})
        data[f"{gear}_single_pitch_max"] = (("sample",), np.abs(data[f"{gear}_single_pitch"][1]).max(axis=1),
                                            {"units": "m", "long_name": f"{gear} largest single pitch deviation",
                                                           "description": f"{gear} largest drawn |single pitch "
                                                                        "deviation|", "direction": directions["pitch"]})
        tries = data[f"{gear}_attempts"][1]
        ds_attr = f"{gear}_inspection_pass_rate"
        data.setdefault("_rates", {})[ds_attr] = float(tries.size / tries.sum())
    rates = data.pop("_rates")
    attrs = {"case": label["case"], "citation": label["citation"], "samples": n, "seed": int(seed), **rates,
             "mesh_periods": periods, **{f"ltca_{k}": v for k, v in s.attrs().items()},
             **tolerances.attrs(), "solve_seconds": elapsed, "software": "helixdyn"}
    return xr.Dataset(data, coords=coords, attrs=attrs)


__all__ = ["run_tolerance_study", "study_cycle"]
