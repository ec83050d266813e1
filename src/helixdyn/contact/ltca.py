"""Loaded tooth contact analysis over a mesh cycle or a hunting cycle, for many torques.

``solve_ltca(pair, errors, torques, model)`` (or ``solve_ltca(case, torques=..., errors=...)`` with a case
file's defaults; `helixdyn.pipeline.run_ltca` is the entry that also couples it to the system's deflection)
returns an `xarray.Dataset` with coordinates ``torque`` [N m] (output
torque on the driven wheel) and ``pinion_angle`` [rad], and per torque and position the LSTE ξ, the TVMS k_m
(paper Eq. 2 on the coupled compliance: the loaded points' secant stiffness, `mesh_stiffness.mesh_quantities`), the
LCME e_m (from Eq. 6, e_m = ξ − P/k_m; Eq. 5 for uncoupled points), the load on every contact point and the
contact pattern. All mesh quantities are along the contact normal (flank normal in the plane of action,
inclined by β_b); the transverse line-of-action stiffness is k_m cos²β_b (``mesh_stiffness_transverse``).
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..cache_entry import object_digest
from ..errors import InputError, positive_values
from ..gear.deviations import ErrorSet, separation
from ..gear.geometry import GearPair
from ..threads import single_blas_thread
from .compliance import make_compliance
from .grid import contact_grid, positions
from .model import LtcaModel, cycle_mesh_periods
from .positions import WARM_CHAIN, PositionBuilder, ltca_workers, solve_positions

NORMAL = "contact normal (flank normal in the plane of action, inclined by the base helix angle)"


def model_compliance(pair: GearPair, model: LtcaModel, grid):
    """The (pinion, wheel) compliances of `model` for a contact grid: the FE tables at the model's resolution, or
    the analytic slices with the grid's face step."""
    body = model.gear_body == "elastic"
    options = ({"resolution": model.fe_resolution, "body": body} if model.compliance == "fe"
               else {"face_step": grid.slice_width, "body": body})
    return make_compliance(pair, model.compliance, model.face_coupling, **options)


def mesh_force(pair: GearPair, torque: float) -> float:
    """Normal mesh force [N] for an output torque [N m] on the wheel: W = T2 / (r_b2 cos β_b)."""
    return torque / (pair.base_radius(pair.wheel) * math.cos(pair.base_helix_angle))


def solve_ltca(pair, errors=None, torques=None, model: LtcaModel | None = None, *, progress=None,
               check: bool = True, **settings):
    """The loaded tooth contact analysis itself, the paper's model (no coupling to the system's deflection):
    parameters and result as `helixdyn.pipeline.run_ltca`, which calls it, or couples it to the system's
    deflection when the case asks for that."""
    label, pair, es, torques, s = ltca_inputs(pair, errors, torques, model, settings)
    with single_blas_thread():  # small dense blocks: BLAS's threads only spin (1.2-1.4 s of CPU at load 9, not 0.3)
        periods, grid, eps, compliance = ltca_grid(pair, es, s)
    forces = np.array([mesh_force(pair, t) for t in torques])
    start = time.perf_counter()
    builder = PositionBuilder(pair, grid, eps, compliance, s.local_contact, s.positions_per_mesh)
    load, out = solve_positions(builder, forces, torques, s.tolerance, check, progress)
    elapsed = time.perf_counter() - start
    return ltca_dataset(pair, es, s, label, grid, eps, torques, forces, load, out, periods, elapsed)


def ltca_grid(pair: GearPair, errors: ErrorSet, model: LtcaModel):
    """What an LTCA of `pair` with `errors` solves on: (mesh periods, contact grid, initial separation ε,
    compliance)."""
    periods = cycle_mesh_periods(pair, errors, model.cycle)
    grid = contact_grid(pair, positions(pair, model.positions_per_mesh, periods), model.points_per_line)
    return periods, grid, separation(pair, grid, errors), model_compliance(pair, model, grid)


def ltca_inputs(pair, errors=None, torques=None, model=None, settings=None):
    """The front matter shared by `solve_ltca`, `estimate_ltca` and the tolerance study: (label, pair, error set,
    torques, model) from a `GearPair` or a `Case` (its defaults and names)."""
    settings = settings or {}
    label = {"case": "", "citation": ""}
    if not isinstance(pair, GearPair):  # a Case: its defaults and names
        label = {"case": pair.name, "citation": pair.citation}
        pair, errors, torques, model = pair.ltca_inputs(torques=torques, errors=errors, model=model, **settings)
    else:
        if isinstance(errors, str):
            raise InputError("errors", f"an error-set name ({errors!r}) needs a Case; pass an ErrorSet")
        errors = ErrorSet() if errors is None else errors
        model = model or LtcaModel()
        model = model.replace(**settings) if settings else model
        if torques is None:
            torques = errors.torques
    if torques is None:
        raise InputError("torques", "are required (output torques on the driven wheel, N m)")
    torques = np.asarray(positive_values("torques", np.ravel(np.asarray(torques, float)).tolist()), float)
    return label, pair, errors, torques, model


def estimate_ltca(pair, errors=None, torques=None, model: LtcaModel | None = None, **settings) -> dict:
    """Cost of ``run_ltca(pair, errors, torques, model, **settings)`` before running it, from a few positions.

    Takes the same arguments as `run_ltca` (a `GearPair` or a `Case`). Returns a dict: ``positions``,
    ``mesh_periods``, ``torques`` (count), ``solves``, ``workers`` (processes the run will use) and ``seconds``:
    the expected build + solve time on this machine now — the CPU time of a sample of positions scaled to the
    run, divided by the share of the cores the workers get beside the other runnable processes (1-minute load
    average). A run of at most `SAMPLED_MIN_SOLVES` solves is not sampled: its CPU time is taken from the
    measured rate `SHORT_RUN_SOLVE_SECONDS`.
    """
    _, pair, es, torques, s = ltca_inputs(pair, errors, torques, model, settings)
    periods = cycle_mesh_periods(pair, es, s.cycle)
    n_p = s.positions_per_mesh * periods
    n_t = torques.size
    workers = min(ltca_workers(n_p * n_t), -(-n_p // WARM_CHAIN))
    if n_p * n_t <= SAMPLED_MIN_SOLVES:  # a short run: its sample would cost about as much as the run itself
        points = (math.ceil(pair.total_contact_ratio) + 1) * s.points_per_line
        cpu = n_p * n_t * SHORT_RUN_SOLVE_SECONDS * (points / 160) ** 1.5
        return {"positions": n_p, "mesh_periods": periods, "torques": n_t, "solves": n_p * n_t, "workers": workers,
                "seconds": cpu / _core_share(workers)}
    sample = min(n_p, max(4, min(17, -(-48 // n_t))))  # ~48 solves: a few per cent of the default run
    theta = positions(pair, s.positions_per_mesh, periods)[:sample]
    forces = np.array([mesh_force(pair, t) for t in torques])
    with single_blas_thread():  # one-off costs (library scan, face tables) outside the timed part
        grid = contact_grid(pair, theta[:1], s.points_per_line)
        compliance = model_compliance(pair, s, grid)
        PositionBuilder(pair, grid, separation(pair, grid, es), compliance, s.local_contact).model(0)
    clock = time.process_time  # CPU time: the machine's load is accounted for below, not by the sample's luck
    t0 = clock()
    grid = contact_grid(pair, theta, s.points_per_line)
    eps = separation(pair, grid, es)
    builder = PositionBuilder(pair, grid, eps, compliance, s.local_contact, s.positions_per_mesh)
    t1 = clock()
    for p in range(sample):
        builder.model(p)
    t2 = clock()
    solve_positions(builder, forces, torques, s.tolerance, workers=1)
    t3 = clock()
    built = min(n_p, s.positions_per_mesh) if builder.phase_period else n_p
    cpu = (t1 - t0) * n_p / sample + (t2 - t1) * built / sample + (t3 - t2) * n_p / sample
    share = _core_share(workers)
    seconds = cpu / share if workers == 1 else cpu / (0.95 * workers * share) + 0.05
    return {"positions": n_p, "mesh_periods": periods, "torques": n_t, "solves": n_p * n_t, "workers": workers,
            "seconds": seconds}


#: runs of up to this many contact solves are estimated without a sample (`estimate_ltca`): the default
#: ``helixdyn ltca`` (448 solves) spent 0.19-0.24 s of CPU on its sample against 0.29-0.36 s on the run itself
SAMPLED_MIN_SOLVES = 1000
#: CPU time per contact solve of a short run [s], its positions' flexibility built included, for 160 points per
#: position (yuan2018's default: 448 solves in 0.29-0.36 s, bench/bench_cold_start.py); grows as points^1.5
SHORT_RUN_SOLVE_SECONDS = 7.5e-4


def _core_share(workers: int) -> float:
    """The share of a core each of `workers` processes gets beside the other runnable processes (the 1-minute
    load average minus this one)."""
    import os

    from ..threads import usable_cores
    others = max(os.getloadavg()[0] - 1.0, 0.0) if hasattr(os, "getloadavg") else 0.0
    return min(1.0, usable_cores() / (others + workers))


def describe_estimate(estimate: dict) -> str:
    """One line for the user: what the LTCA will solve and how long it is expected to take."""
    e = estimate
    periods = f"{e['mesh_periods']} mesh period{'s' if e['mesh_periods'] != 1 else ''}"
    procs = f"{e['workers']} process{'es' if e['workers'] != 1 else ''}"
    seconds = e["seconds"]
    when = f"{seconds:.1f} s" if seconds < 100 else f"{seconds / 60:.0f} min"
    line = (f"LTCA: {e['positions']} positions ({periods}) x {e['torques']} torques = {e['solves']} contact solves, "
            f"expected ~{when} on {procs}")
    if seconds > 60:
        line += "; --cycle mesh (or a number of mesh periods) analyses less, see docs/ltca.md"
    return line


# long because: one entry per variable of the LTCA Dataset, each with its units, short name and description
def ltca_dataset(pair, es, s, label, grid, eps, torques, forces, load, out, periods, elapsed):
    """The LTCA results as an xarray.Dataset with units and directions (`s` the LtcaModel; `load`, `out` from
    `solve_positions`; `label` the case name and citation): what `solve_ltca` returns."""
    import xarray as xr

    theta = grid.pinion_angle
    n_p, n_j = grid.shape[:2]
    cb = math.cos(pair.base_helix_angle)
    active = grid.active
    eps_masked = np.where(active, eps, np.nan)
    width = grid.slice_width / cb
    loaded = load > 0
    lines_loaded = loaded.any(axis=3).sum(axis=2)
    potential = active.sum(axis=(1, 2))
    nlte = np.nanmin(eps_masked.reshape(n_p, -1), axis=1)
    coords = {
        "torque": ("torque", torques, {"units": "N m", "long_name": "output torque on the driven wheel"}),
        "pinion_angle": ("pinion_angle", theta, {"units": "rad", "long_name": "pinion rotation angle"}),
        "line": ("line", np.arange(n_j), {"long_name": "contact line slot",
                                          "description": "contact line slot (0 = newest engagement)"}),
        "face": ("face", grid.face, {"units": "m", "long_name": "face position from reference face I"}),
    }
    normal = {"direction": NORMAL}
    ds = xr.Dataset(
        {
            "mesh_stiffness": (("torque", "pinion_angle"), out["mesh_stiffness"],
                               {"units": "N/m", "long_name": "mesh stiffness k_m",
                                "description": "time-varying mesh stiffness k_m = 1ᵀ(λ_A + diag(u/F))⁻¹1 over the "
                                               "loaded points (Eq. 2 on the coupled compliance)", **normal}),
            "lste": (("torque", "pinion_angle"), out["lste"],
                     {"units": "m", "long_name": "LSTE ξ",
                                    "description": "loaded static transmission error ξ (approach)", **normal}),
            "lcme": (("torque", "pinion_angle"), out["lcme"],
                     {"units": "m", "long_name": "LCME e_m",
                                    "description": "loaded composite mesh error e_m = ξ − P/k_m (Eq. 6)", **normal}),
            "mesh_stiffness_transverse": (("torque", "pinion_angle"), out["mesh_stiffness"] * cb**2,
                                          {"units": "N/m", "long_name": "k_m cos²β_b",
                                           "direction": "transverse line of action"}),
            "lste_angle": (("torque", "pinion_angle"),
                           out["lste"] / cb / pair.base_radius(pair.pinion),
                           {"units": "rad", "long_name": "LSTE as pinion rotation",
                                            "description": "LSTE as pinion rotation (ξ / (r_b1 cos β_b))"}),
            "point_load": (("torque", "pinion_angle", "line", "face"), load,
                     {"units": "N", "long_name": "point load",
                                    "description": "load on each contact point (slice of one face strip)", **normal}),
            "load_intensity": (("torque", "pinion_angle", "line", "face"),
                               load / (width * np.where(active, grid.share, 1.0)),
                               {"units": "N/m", "long_name": "load per unit contact-line length", **normal}),
            "mesh_force": (("torque",), forces, {"units": "N", "long_name": "total normal mesh force P", **normal}),
            "loaded_pairs": (("torque", "pinion_angle"), lines_loaded,
                             {"units": "1", "long_name": "tooth pairs carrying load"}),
            "potential_pairs": (("pinion_angle",), (active.any(axis=2)).sum(axis=1),
                                {"units": "1", "long_name": "tooth pairs inside the zone of action"}),
            "contact_share": (("torque", "pinion_angle"), loaded.sum(axis=(2, 3)) / potential[None, :],
                              {"units": "1", "long_name": "loaded share of contact points",
                                             "description": "share of potential contact points carrying load"}),
            "separation": (("pinion_angle", "line", "face"), eps_masked,
                           {"units": "m", "long_name": "initial separation ε (> 0 clearance)", **normal}),
            "nlte": (("pinion_angle",), nlte,
                     {"units": "m", "long_name": "unloaded transmission error",
                                    "description": "unloaded transmission error (smallest separation)", **normal}),
            "pinion_roll": (("pinion_angle", "line", "face"), np.where(active, grid.pinion_roll, np.nan),
                            {"units": "m", "long_name": "roll distance on the pinion flank"}),
            "wheel_roll": (("pinion_angle", "line", "face"), np.where(active, grid.wheel_roll, np.nan),
                           {"units": "m", "long_name": "roll distance on the wheel flank"}),
            "pinion_tooth": (("pinion_angle", "line"), grid.pinion_tooth, {"units": "1", "long_name": "pinion tooth"}),
            "wheel_tooth": (("pinion_angle", "line"), grid.wheel_tooth, {"units": "1", "long_name": "wheel tooth"}),
            "solver_iterations": (("torque", "pinion_angle"), out["iterations"],
                                  {"units": "1", "long_name": "contact solver iterations"}),
            "complementarity_residual": (("torque", "pinion_angle"), out["residual"],
                                         {"units": "1", "long_name": "complementarity residual",
                                                        "description": "max violation of Eq. 1 (relative)"}),
            **face_load_variables(grid, load),
        },
        coords={k: v for k, v in coords.items()},
        attrs={
            "case": label["case"], "error_set": es.name, **s.attrs(), "system_deflection": "off",
            "pair_sha256": object_digest(pair), "errors_sha256": object_digest(es),
            "mesh_periods": periods, "mesh_angle_rad": pair.mesh_angle, "base_helix_angle_rad": pair.base_helix_angle,
            "pinion_teeth": pair.pinion.teeth, "wheel_teeth": pair.wheel.teeth,
            "pinion_base_radius_m": pair.base_radius(pair.pinion), "face_width_m": pair.face_width,
            "path_length_m": pair.path_length, "pinion_roll_start_m": pair.pinion_roll_start,
            "solve_seconds": elapsed, "software": "helixdyn", "citation": label["citation"],
            **{f"{g}_measured_flanks": getattr(es, g).flanks.note for g in ("pinion", "wheel")
               if getattr(es, g).flanks is not None},
        },
    )
    return ds


def per_point_mesh_quantities(ds):
    """The paper's own Eq. 2 and Eq. 5 from an LTCA Dataset, for comparison and for reproducing the paper:
    (k_m, e_m) per torque and position with k_m = Σ F_i/(ξ − ε_i) over loaded points. Not the package's k_m
    (docs/ltca.md, "Mesh stiffness and LCME": unbounded where the coupled compliance leaves a loaded point barely
    deformed)."""
    load, eps = ds.point_load.values, ds.separation.values[None]
    on = load > 0
    k = np.where(on, load / np.where(on, ds.lste.values[:, :, None, None] - eps, 1.0), 0.0)
    k_m = k.sum(axis=(2, 3))
    return k_m, (k * np.where(on, eps, 0.0)).sum(axis=(2, 3)) / k_m


def face_load_factor(point_load):
    """Largest over mean of the cycle-averaged load per unit face width, per torque: the contact pattern's
    face load factor (ISO 6336's K_Hβ measured on the LTCA), from ``point_load`` (torque, position, line, face)
    on equal face slices."""
    face = np.asarray(point_load).sum(axis=2).mean(axis=1)  # (torque, face slice)
    return face.max(axis=1) / face.mean(axis=1)


def load_position(grid, point_load):
    """(pinion roll distance, face position) [m] of the resultant of the load over the cycle, per torque, from
    ``point_load`` (torque, position, line, face) on `grid`."""
    load = np.asarray(point_load)
    total = load.sum(axis=(1, 2, 3))
    roll = np.einsum("tpjk,pjk->t", load, grid.pinion_roll) / total
    return roll, np.einsum("tpjk,k->t", load, grid.face) / total


def face_load_variables(grid, point_load) -> dict:
    """The Dataset variables of the load across the face: ``face_load`` (torque, face) [N/m],
    ``face_load_factor`` (torque) and the resultant's position ``load_roll``, ``load_face`` (torque) [m]."""
    face = np.asarray(point_load).sum(axis=2).mean(axis=1) / grid.slice_width
    roll, position = load_position(grid, point_load)
    return {
        "face_load": (("torque", "face"), face, {"units": "N/m", "long_name": "face load (cycle average)",
                                                                 "description": "cycle-averaged load per unit "
                                                 "face width (normal direction)"}),
        "face_load_factor": (("torque",), face_load_factor(point_load),
                             {"units": "1", "long_name": "face load factor K_Hβ",
                                            "description": "face load factor K_Hβ: largest over mean face load"}),
        "load_roll": (("torque",), roll, {"units": "m", "long_name": "roll distance of the load resultant",
                                                        "description": "pinion roll distance of the resultant "
                                          "of the load (over the cycle)"}),
        "load_face": (("torque",), position, {"units": "m", "long_name": "face position of the load resultant",
                                                            "description": "face position of the resultant of the "
                                              "load (over the cycle), from face I"}),
    }


def summarize(ds) -> list[dict]:
    """Per torque: mean/min/max k_m, peak-to-peak LSTE and LCME, share of the flank in contact; coupled to the
    system's deflection also its misalignment, the face load factor with and without it, ISO 6336-1's and the
    LTCA iterations."""
    rows = []
    potential = np.isfinite(ds.separation.values).sum()  # potential contact points over the whole cycle
    for t in ds.torque.values:
        d = ds.sel(torque=t)
        km = d.mesh_stiffness.values
        share = float((d.point_load.values > 0).sum() / potential)
        rows.append({
            "torque [N m]": float(t),
            "k_m mean [N/um]": km.mean() * 1e-6, "k_m min [N/um]": km.min() * 1e-6, "k_m max [N/um]": km.max() * 1e-6,
            "LSTE mean [um]": float(d.lste.mean()) * 1e6, "LSTE p-p [um]": float(np.ptp(d.lste.values)) * 1e6,
            "LCME p-p [um]": float(np.ptp(d.lcme.values)) * 1e6, "contact share [%]": 100 * share,
        })
        if ds.attrs.get("system_deflection") == "coupled":
            rows[-1].update({
                "misalignment [um]": float(d.system_misalignment) * 1e6, "K_Hbeta": float(d.face_load_factor),
                "K_Hbeta uncoupled": float(d.face_load_factor_uncoupled),
                "K_Hbeta ISO": float(d.face_load_factor_iso), "K_Hbeta ISO C": float(d.face_load_factor_iso_c),
                "iterations": int(d.coupling_iterations)})
    return rows
