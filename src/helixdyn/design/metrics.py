"""What a design is judged by: per torque quantities from one LTCA solution, and the objective and constraint
values of a candidate over the load spectrum (and, in robust mode, over the drawn gear pairs).

Per torque (`QUANTITIES`):

- ``ppte``: peak-to-peak LSTE over the cycle; ``harmonic_1`` … ``harmonic_3``: amplitudes of the LSTE at the
  first mesh orders (of the mean mesh period); ``harmonics``: their root sum of squares;
- ``face_load_factor``: the contact pattern's K_Hβ (largest over mean cycle-averaged load per unit face width);
- ``line_load``: the largest load per unit length of contact line, averaged over `WINDOW_MODULES` normal
  modules of the line (a point's own intensity does not converge at a line's corner, where it grows as
  1/√(slice width); the average over a fixed length does); ``contact_pressure``: the Hertzian line-contact
  pressure p0 = √(w E* / (π ρ)) of that averaged line load w at each point's reduced radius of curvature ρ;
- ``edge_load_share``: share of the cycle's load carried within `EDGE_BAND` of the active profile at either
  gear's tip (edge contact);
- ``rms_dte``, ``dynamic_factor`` (with the dynamics): RMS over the speed range of the RMS DTE, and the
  largest dynamic factor over it.

A candidate's objective is the weighted mean (or the largest) over the spectrum's torques of its quantity;
a constraint holds at every torque (the largest over the torques is compared with the limit). In robust mode
each is evaluated per drawn pair and then summarised over the draws by their mean or a quantile.
"""
from __future__ import annotations

import math

import numpy as np

#: quantities per torque: name -> (SI units, display factor, display unit, description)
QUANTITIES = {
    "ppte": ("m", 1e6, "um", "peak-to-peak LSTE over the cycle"),
    "harmonic_1": ("m", 1e6, "um", "LSTE amplitude at the mesh frequency"),
    "harmonic_2": ("m", 1e6, "um", "LSTE amplitude at twice the mesh frequency"),
    "harmonic_3": ("m", 1e6, "um", "LSTE amplitude at three times the mesh frequency"),
    "harmonics": ("m", 1e6, "um", "root sum of squares of the LSTE's first three mesh harmonics"),
    "face_load_factor": ("1", 1.0, "1", "face load factor K_Hbeta of the contact pattern"),
    "line_load": ("N/m", 1e-3, "N/mm", f"largest line load (averaged over {1:g} normal module of contact line)"),
    "contact_pressure": ("Pa", 1e-6, "MPa", "largest Hertzian contact pressure of the averaged line load"),
    "edge_load_share": ("1", 1.0, "1", "share of the load within the edge band at either gear's tip"),
    "rms_dte": ("m", 1e6, "um", "RMS dynamic transmission error, RMS over the speed range"),
    "dynamic_factor": ("1", 1.0, "1", "largest dynamic factor K_v over the speed range"),
}
#: quantities a design may minimise
OBJECTIVES = ("ppte", "harmonic_1", "harmonic_2", "harmonic_3", "harmonics", "rms_dte", "dynamic_factor")
#: quantities a design may bound from above, with the case-file key of the limit
CONSTRAINTS = {"face_load_factor": "max_face_load_factor", "line_load": "max_line_load_N_per_mm",
               "contact_pressure": "max_contact_pressure_MPa", "edge_load_share": "max_edge_load_share",
               "ppte": "max_ppte_um"}
DYNAMIC = ("rms_dte", "dynamic_factor")
#: length of contact line the line load is averaged over [normal modules]
WINDOW_MODULES = 1.0
#: edge band at each gear's tip, as a share of the active profile's roll length
EDGE_BAND = 0.05


def flank_loads(grid, eps, load, out) -> dict:
    """Per torque: the largest averaged line load [N/m], its largest contact pressure [Pa] and the tip edge
    load share, from the point loads (torque, position, line, face) of one solution on `grid`. Module level,
    so that it travels to Dask workers (it is the `StudyGrid.solve` ``extra``)."""
    pair = grid.pair
    cb = math.cos(pair.base_helix_angle)
    width = grid.slice_width / cb  # contact-line length of a slice
    n = max(1, int(round(WINDOW_MODULES * pair.normal_module / width)))
    half = n // 2
    active = grid.active.astype(float)  # (P, J, K)
    pad = ((0, 0),) * 3 + ((half + 1, half),)
    loads = np.cumsum(np.pad(load, pad), axis=3)
    k = np.arange(load.shape[3])
    in_window = loads[..., k + 2 * half + 1] - loads[..., k]
    w = np.where(active[None] > 0, in_window / ((2 * half + 1) * width), 0.0)
    r1, r2 = grid.pinion_roll, grid.wheel_roll
    rho = np.where(grid.active, r1 * r2 / np.where(grid.active, r1 + r2, 1.0) / cb, np.inf)
    m1, m2 = pair.pinion.material, pair.wheel.material
    e_star = 1.0 / ((1 - m1.poisson_ratio ** 2) / m1.youngs_modulus + (1 - m2.poisson_ratio ** 2) / m2.youngs_modulus)
    pressure = np.sqrt(w * e_star / (math.pi * rho[None]))
    band = EDGE_BAND * pair.path_length
    tips = grid.active & ((r1 >= pair.pinion_roll_end - band) | (r1 <= pair.pinion_roll_start + band))
    total = load.sum(axis=(1, 2, 3))
    edge = (load * tips[None]).sum(axis=(1, 2, 3))
    return {"line_load": w.max(axis=(1, 2, 3)), "contact_pressure": pressure.max(axis=(1, 2, 3)),
            "edge_load_share": edge / total}


def per_torque(solution: dict) -> dict:
    """The `QUANTITIES` per torque (arrays (torque,)) from one `StudyGrid.solve` result with `flank_loads`."""
    h = np.asarray(solution["lste_mesh_harmonic"])
    out = {"ppte": solution["lste_peak_to_peak"], "face_load_factor": solution["face_load_factor"],
           "harmonic_1": h[:, 0], "harmonic_2": h[:, 1], "harmonic_3": h[:, 2],
           "harmonics": np.sqrt((h ** 2).sum(axis=1)),
           **{k: solution[k] for k in ("line_load", "contact_pressure", "edge_load_share")}}
    if "rms_dte" in solution:
        out["rms_dte"] = np.sqrt(np.mean(np.asarray(solution["rms_dte"]) ** 2, axis=1))
        out["dynamic_factor"] = np.asarray(solution["dynamic_factor"]).max(axis=1)
    return {k: np.asarray(v, float) for k, v in out.items()}


def over_spectrum(values, weights, how: str = "mean"):
    """A quantity (..., torque) over the load spectrum: the weighted mean (weights summing to 1) or the largest."""
    values = np.asarray(values, float)
    return values @ np.asarray(weights, float) if how == "mean" else values.max(axis=-1)


def over_draws(values, statistic: str = "mean", quantile: float = 0.9):
    """Values over the drawn pairs (draw, ...): their mean or their `quantile` (linear interpolation)."""
    values = np.asarray(values, float)
    return values.mean(axis=0) if statistic == "mean" else np.quantile(values, quantile, axis=0)


def pareto_front(first, second) -> np.ndarray:
    """Indices of the points not dominated in (first, second), both minimised, ordered by `first`."""
    first, second = np.asarray(first, float), np.asarray(second, float)
    order = np.lexsort((second, first))
    front, best = [], np.inf
    for i in order:
        if second[i] < best:
            front.append(int(i))
            best = second[i]
    return np.array(front, dtype=int)


__all__ = ["pareto_front", "QUANTITIES", "OBJECTIVES", "CONSTRAINTS", "DYNAMIC", "WINDOW_MODULES", "EDGE_BAND",
           "flank_loads",
           "per_torque", "over_spectrum", "over_draws"]
