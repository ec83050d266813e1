"""The sweep's error estimate (`accuracy`): the parts of its figures per speed, and ``<figure>_error`` and
``error_flagged`` from the blocks' coarse solutions a and b.

The parts are what `accuracy.rms_error` and `accuracy.extreme_error` compare between the levels: the harmonic
energies of the DTE, of the mesh force and of every bearing's acceleration, and W at the LTCA positions. The sweep's
figures are made of them (`sweep_point.figures`): the RMS values are the roots of the energies' sums (Parseval), the
extremes are read at the positions.
"""
from __future__ import annotations

import numpy as np

from .accuracy import add_errors, add_flagged, extreme_error, harmonic_energies, rms_error
from .coarse import SWEEP_FIGURES

__all__ = ["figure_parts", "kept_parts", "add_sweep_errors"]


def figure_parts(ctx, delta, r, U, w0, W) -> dict:
    """The parts of a block's figures, speed first: ``dte`` (S, H+1) and ``mesh_force`` (S, n_t // 2 + 1) harmonic
    energies, ``acceleration`` (S, H+1, n_b, 3) energies, ``positions`` (S, N) W at the LTCA positions; from the
    DTE harmonics δ_{−H..H} and r_n (`sweep_point.balance`), the output rows U (`sweep_point.receptances`), the
    fundamental ω₀ per speed and the sampled W (S, n_t)."""
    H = ctx.harmonics
    e_dte = 2.0 * np.abs(delta[:, H:]) ** 2
    e_dte[:, 0] = 0.0
    hw = np.arange(H + 1)[None, :] * np.asarray(w0, float)[:, None]
    acc = (hw ** 2)[:, :, None, None] * U * r[:, :, None, None]  # a_n = (nω₀)² u_n r_n, as `sweep_point.figures`
    e_acc = 2.0 * np.abs(acc) ** 2
    e_acc[:, 0] = 0.0
    return {"dte": e_dte, "mesh_force": harmonic_energies(np.asarray(W, float).T).T, "acceleration": e_acc,
            "positions": np.asarray(W, float)[:, ctx.position_index]}


def _block_errors(fine, a, b, static_force):
    """name -> estimate over a block's speeds from the parts (`figure_parts`) of the run, a and b (b may be
    None)."""
    def rms(key):
        levels = [np.moveaxis(p[key], 1, 0) for p in (fine, a) + (() if b is None else (b,))]
        return rms_error(*levels)

    def extreme(fn):
        levels = [p["positions"].T for p in (fine, a) + (() if b is None else (b,))]
        return extreme_error(*levels, extreme=fn)

    out = {"rms_dte": rms("dte"), "mesh_force_rms": rms("mesh_force"), "bearing_acceleration_rms": rms("acceleration"),
           "max_mesh_force": extreme(np.max), "min_mesh_force": extreme(np.min)}
    out["dynamic_factor"] = out["max_mesh_force"] / static_force
    return out


def kept_parts(parts, static_force):
    """What the caller keeps of a block's error-estimate parts [parts of the run, (scalars, acc, parts) of a, of b;
    each None without it]: [the block's estimates (name -> array over its speeds; None without a), (scalars, acc)
    of a, of b]. Reduced where the block is solved (a worker), so only these travel back, not the parts."""
    fine, *coarse = parts
    errors = None
    if fine is not None and coarse and coarse[0] is not None:
        b = coarse[1][2] if len(coarse) > 1 and coarse[1] is not None else None
        errors = _block_errors(fine, coarse[0][2], b, static_force)
    return [errors] + [None if c is None else tuple(c[:2]) for c in coarse]


def add_sweep_errors(ds, speeds, tasks, results):
    """``<figure>_error`` of `coarse.SWEEP_FIGURES`, ``rms_dte_coarse`` and ``error_flagged`` in the sweep Dataset
    ``ds``, in place, from the blocks' ``results`` (`sweep_point._block`: its last item as `kept_parts` reduced it:
    [the block's estimates, (scalars, acc) of a, of b or None])."""
    import xarray as xr
    pos = {float(s): j for j, s in enumerate(speeds)}
    solved, parts = [], {}
    for which in (1, 2):
        if any(r[3][which] is None for r in results):
            solved.append(None)
            continue
        data = {k: np.full(ds.rms_dte.shape, np.nan) for k in results[0][3][which][0]}
        acc = np.full(ds.bearing_acceleration_rms.shape, np.nan)
        for (i, (block, _)), r in zip(tasks, results):
            out, a = r[3][which][:2]
            cols = [pos[float(s)] for s in block]
            for k in data:
                data[k][i, cols] = out[k]
            acc[i, cols] = a
        dims = ds.rms_dte.dims
        solved.append(xr.Dataset({**{k: (dims, v) for k, v in data.items()},
                                  "bearing_acceleration_rms": (ds.bearing_acceleration_rms.dims, acc)}))
    if solved[0] is not None:
        for (i, (block, _)), r in zip(tasks, results):
            cols = [pos[float(s)] for s in block]
            for name, err in r[3][0].items():
                if name not in parts:
                    parts[name] = np.full(ds[name].shape, np.nan)
                parts[name][i, cols] = err
    add_errors(ds, solved[0], solved[1], SWEEP_FIGURES, parts_errors=parts)
    kept = [(k, x) for k, x in zip(("a", "b"), solved) if x is not None]  # the coarse maps, for the peaks' estimates
    if kept:
        ds["rms_dte_coarse"] = (("coarse",) + ds.rms_dte.dims, np.stack([x.rms_dte.values for _, x in kept]), {
            "units": "m", "long_name": "RMS DTE of the coarse solutions",
                          "description": "RMS DTE of the error estimate's coarse solutions (a: every other LTCA "
                                       "position; b: also half the points per line)"})
        ds.coords["coarse"] = ("coarse", [k for k, _ in kept])
    add_flagged(ds, SWEEP_FIGURES)
