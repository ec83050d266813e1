"""The per-torque summary table of a dynamics Dataset (``summary.csv`` of ``helixdyn dynamics``, the report's
dynamics table): headline figures in the units of their column headers, each with its estimated error."""
from __future__ import annotations

import numpy as np

from .accuracy import flags
from .coarse import DYNAMIC_FIGURES


def summary_rows(ds) -> list[dict]:
    """One row per torque: RMS and p-p DTE, dynamic factor, least mesh force, RMS mesh force, RMS y acceleration of
    every bearing, each headline figure with its estimated numerical error (``... error`` columns, `accuracy`) and
    the figures whose estimate exceeds 5 % (``flagged``)."""
    rows = []
    bearing_nodes = [str(n) for n, r in zip(ds.node.values, ds.node_role.values) if str(r).startswith("bearing")]
    marks = flags(ds, DYNAMIC_FIGURES)

    def err(name, scale=1.0, **sel):
        return float(ds[f"{name}_error"].sel(torque=t, **sel)) * scale if f"{name}_error" in ds else float("nan")

    for k, t in enumerate(ds.torque.values):
        d = ds.sel(torque=t)
        row = {"torque [N m]": float(t), "RMS DTE [um]": float(d.dte_rms) * 1e6,
               "RMS DTE error [um]": err("dte_rms", 1e6), "p-p DTE [um]": float(d.dte_peak_to_peak) * 1e6,
               "dynamic factor": float(d.dynamic_factor), "dynamic factor error": err("dynamic_factor"),
               "min W [N]": float(d.min_mesh_force), "min W error [N]": err("min_mesh_force"),
               "RMS W [N]": float(d.mesh_force_rms), "RMS W error [N]": err("mesh_force_rms")}
        for n in bearing_nodes:
            row[f"RMS a_y {n} [m/s2]"] = float(d.acceleration_rms.sel(node=n, direction="y"))
            row[f"RMS a_y {n} error [m/s2]"] = err("acceleration_rms", node=n, direction="y")
        row["flagged (estimate > 5 %)"] = " ".join(sorted(name for name, f in marks.items() if np.any(f[k])))
        rows.append(row)
    return rows
