"""Numerical error estimates of the dynamic headline figures: one mechanism for `dynamics`, `sweep`, `tolerance`
and the report.

A dynamic result is computed at the case's resolution: N LTCA positions per excitation cycle, the LTCA's points
per contact line, and the solver's own resolution (the harmonic balance keeps harmonics in proportion to the
table, Newmark and the nonlinear mesh take a number of time steps per mesh period). Two coarser solutions of the
same operating point are computed with it:

- **a** — the LTCA table at every other position: the LTCA at N/2 uniform positions from θ = 0 *is* every other
  position of the N-position run (`contact.grid.positions`), so no LTCA is run; the solver's resolution is
  halved with the table (the harmonic balance's harmonics follow from it, a time step doubles);
- **b** — as a, with the LTCA at half the points per contact line as well (an LTCA at N/2 positions and half
  the points: a few per cent of the run's LTCA time).

The estimate compares the figures' *parts* between the levels, not only the figures, so that errors of different
harmonics or instants cannot cancel in it. With the Richardson factor r = F_s / (2^p − 1), p = ORDER = 2,
F_s = SAFETY = 1.25 (the safety factor of Roache's grid convergence index for an order verified by three-level
refinement studies; Roache, J. Fluids Eng. 116:405, 1994):

- an **RMS** (mean removed: DTE, mesh force, accelerations) is the root of the sum of its harmonics' energies
  e_n = 2|X_n|² (Parseval). Each harmonic's energy converges on its own, so the estimate bounds the change of the
  mean square by E = r Σ_n (|e_n − e_a,n| + |e_a,n − e_b,n|) and gives ε = f − √max(f² − E, 0), the larger of the
  two deviations of √(f² ± E) from f (≈ E / 2f when small). A harmonic that a coarse solution lacks (beyond its
  Nyquist limit or its retained harmonics) counts with its whole energy;
- an **extreme** of the mesh force over the LTCA positions (largest and least W, K_v = max W / P) changes by no
  more than the largest change of W at any position: ε = r (max_j |W_j − W_a,j| + max_j |W_a,j − W_b,j|) over the
  positions the levels share (a's, every other of the run's);
- any other figure (fractions of the period) by its own change: ε = r (|f − f_a| + |f_a − f_b|).

The first two are at least the third (the larger is taken), so the estimate is never below the figure's own
Richardson estimate. `run.run_dynamics` (harmonic balance and Newmark) and the linear sweep (`sweep_errors`)
estimate from the parts; the nonlinear sweep (`nonlinear_sweep`) and the resonance speeds compare the figures
themselves. Why not the figure's change alone: on the paper case at 5000 r/min and 300 N m the positions'
sequence 16 → 32 → 64 → 128 changes K_v by 0.10, 0.45 and 0.05 % — the figure is outside its asymptotic range,
and the changes of its harmonics cancel in it at the halved level (tests/validation/test_error_estimates.py,
docs/dynamics.md). Not covered either way: an error that grows from the halved solutions to the run, which they
share (docs/dynamics.md: the 30/60 m_n 3 pair at the default resolution).

Second order is what the figures show (tests/validation/test_ltca_refinement.py, 32 → 64 → 128 positions per
mesh and 40 → 80 → 160 points per line: median observed orders 1.99 and 1.80 on the paper case, 2.10 in the points
on a 20/40 β 15° pair): a face slice crossing an end of the zone of action is in contact with the share of its
segment inside the zone (`contact.grid`), so k_m and e_m are continuous in the pinion angle. On that 20/40 pair the
positions' share converges at about first order (median 1.25): a point entering contact adds its stiffness as its
load's tenth power, steep near the entry. The second term is measured at the coarse positions, so that it costs two
half-resolution solves, not one at full resolution. The estimate does not cover model errors (compliance model,
damping values): only what refining the discretisation would change.

Stored next to each figure as ``<name>_error`` in the figure's unit. A figure is *flagged* when its estimate
exceeds `THRESHOLD` (5 %) of its reference: the figure itself, the static mesh force for the least mesh force
(which may be near zero), and the estimate itself for fractions of the period (contact loss, separation).
"""
from __future__ import annotations

import numpy as np

__all__ = ["ORDER", "SAFETY", "THRESHOLD", "DESCRIPTION", "coarse_excitation", "coarse_settings", "estimate",
           "harmonic_energies", "rms_error", "extreme_error", "add_errors", "add_flagged", "relative_error", "flags",
           "flagged", "with_error"]

ORDER = 2  # order of convergence in each halved resolution (measured: module docstring)
SAFETY = 1.25  # safety factor on the Richardson estimate (Roache's GCI, order verified by refinement)
THRESHOLD = 0.05  # relative estimate above which a figure is flagged
#: reference of the relative estimate: a variable of the same Dataset; None: the estimate itself (a fraction)
REFERENCE = {"min_mesh_force": "static_mesh_force", "contact_loss_fraction": None, "separation_fraction": None}
DESCRIPTION = ("Richardson, second order, safety factor 1.25, on the figure's parts: an RMS from its harmonics' "
               "energies, an extreme of W from W at every shared LTCA position, else 1.25 (|f - f_a| + |f_a - f_b|) "
               "/ 3; f_a with every other LTCA position (and the solver's resolution halved with it), f_b also with "
               "half the LTCA points per contact line")


def coarse_excitation(excitation):
    """The `MeshExcitation` at every other LTCA position (half the resolution, same cycle), or None when the
    table has an odd number of positions per cycle (no uniform half table)."""
    from ..system.excitation import MeshExcitation
    th = np.asarray(excitation.pinion_angle, float)
    if th.size % 2 or th.size < 8:
        return None
    return MeshExcitation(th[::2].copy(), np.asarray(excitation.stiffness)[::2].copy(),
                          np.asarray(excitation.error)[::2].copy(), float(excitation.torque))


def coarse_ltca(ltca):
    """An LTCA Dataset at every other position (all torques), or None (odd number of positions)."""
    n = ltca.pinion_angle.size
    if n % 2 or n < 8:
        return None
    out = ltca.isel(pinion_angle=slice(None, None, 2))
    out.attrs = dict(ltca.attrs, positions_per_mesh=int(ltca.attrs.get("positions_per_mesh", 0)) // 2)
    return out


def coarse_settings(model) -> dict | None:
    """LTCA settings of solution b (half the positions per mesh and half the points per line of the
    `LtcaModel`), or None when a half would fall below the LTCA's limits or the positions are odd."""
    from ..contact.model import INTEGER_LIMITS
    ppm, ppl = int(model.positions_per_mesh), int(model.points_per_line)
    if ppm % 2 or ppm // 2 < INTEGER_LIMITS["positions_per_mesh"][0] or ppl // 2 < INTEGER_LIMITS["points_per_line"][0]:
        return None
    return {"positions_per_mesh": ppm // 2, "points_per_line": ppl // 2}


def estimate(fine, a, b=None):
    """ε = F_s (|f − f_a| + |f_a − f_b|) / (2^p − 1), p = `ORDER`, F_s = `SAFETY`; the second term is left out
    when b is None.

    Works on numbers, numpy arrays and xarray objects alike (NaN where a coarse solution is missing)."""
    scale = SAFETY / (2.0 ** ORDER - 1.0)
    out = abs(fine - a) * scale
    if b is not None:
        out = out + abs(a - b) * scale
    return out


def harmonic_energies(x, periods=1):
    """Energies e_n = 2|X_n|² of the harmonics n = 1, 2, ... of the excitation cycle (axis 0; n = 0, the mean,
    is 0) of a record ``x`` of ``periods`` whole cycles sampled uniformly along axis 0: Σ_n e_n is the mean square
    of x with its mean removed (Parseval; the Nyquist bin once)."""
    x = np.asarray(x, float)
    periods = max(int(periods), 1)
    if periods > 1 and x.shape[0] % periods == 0:  # a periodic record: one cycle, the periods averaged
        x = x.reshape((periods, x.shape[0] // periods) + x.shape[1:]).mean(axis=0)
    n = x.shape[0]
    e = 2.0 * np.abs(np.fft.rfft(x, axis=0) / n) ** 2
    e[0] = 0.0
    if n % 2 == 0:
        e[-1] /= 2.0
    return e


def _padded(*arrays):
    n = max(a.shape[0] for a in arrays)
    return [np.concatenate([a, np.zeros((n - a.shape[0],) + a.shape[1:])]) for a in arrays]


def rms_error(fine, a, b=None):
    """ε of an RMS from the harmonic energies (`harmonic_energies`, axis 0; a harmonic missing from a shorter
    array has none) of the run and of the coarse solutions a and b (b may be None): E = r Σ_n (|e_n − e_a,n| +
    |e_a,n − e_b,n|), ε = f − √max(f² − E, 0) with f² = Σ_n e_n (module doc), at least the figure's own
    `estimate`."""
    parts = _padded(*[np.asarray(e, float) for e in (fine, a) + (() if b is None else (b,))])
    scale = SAFETY / (2.0 ** ORDER - 1.0)

    def total(x):  # Σ over the harmonics as a contiguous last axis: the same sums whatever the other axes hold
        return np.ascontiguousarray(np.moveaxis(x, 0, -1)).sum(axis=-1)

    E = scale * sum(total(np.abs(p - q)) for p, q in zip(parts[:-1], parts[1:]))
    f, rms = np.sqrt(total(parts[0])), [np.sqrt(total(p)) for p in parts]
    own = estimate(rms[0], rms[1], None if b is None else rms[2])
    return np.maximum(f - np.sqrt(np.maximum(f ** 2 - E, 0.0)), own)


def _shared(x, y):
    """x and y at the samples they share: the longer every k-th sample when its length is k times the
    shorter's, else None."""
    long_, short = (x, y) if x.shape[0] >= y.shape[0] else (y, x)
    if short.shape[0] == 0 or long_.shape[0] % short.shape[0]:
        return None
    step = long_.shape[0] // short.shape[0]
    return (x[::step], y) if long_ is x else (x, y[::step])


def extreme_error(fine, a, b=None, extreme=np.max):
    """ε of an extreme (``extreme`` over axis 0) of a record sampled at the LTCA positions, from the run's record
    and the coarse solutions' (b may be None): r (max_j |W_j − W_a,j| + max_j |W_a,j − W_b,j|) over the positions
    each pair shares, at least the figure's own `estimate`; the figure's own alone where a pair shares none."""
    levels = [np.asarray(w, float) for w in (fine, a) + (() if b is None else (b,))]
    values = [extreme(w, axis=0) for w in levels]
    own = estimate(values[0], values[1], None if b is None else values[2])
    scale, change = SAFETY / (2.0 ** ORDER - 1.0), 0.0
    for x, y in zip(levels[:-1], levels[1:]):
        pair = _shared(x, y)
        if pair is None:
            return own
        change = change + np.max(np.abs(pair[0] - pair[1]), axis=0)
    return np.maximum(scale * change, own)


def add_errors(ds, a, b, names, parts=("positions", "points per line"), parts_errors=None):
    """``<name>_error`` for every name in ``names`` from the coarse Datasets ``a`` and ``b`` (b may be None), in
    place: same dims and unit as the figure; ``parts_errors`` (name -> array of the figure's shape) holds the
    estimates from the figures' parts (`rms_error`, `extreme_error`), used for those names. Returns ``ds``."""
    parts_errors = parts_errors or {}
    for name in names:
        if name not in ds or a is None or name not in a:
            continue
        err = parts_errors.get(name)
        if err is None:
            err = estimate(ds[name], a[name], None if b is None or name not in b else b[name])
        unit = ds[name].attrs.get("units", "1")
        ds[f"{name}_error"] = (ds[name].dims, np.asarray(err, float), {
            "units": unit, "long_name": f"error of {name}",
                           "description": f"estimated numerical error of {name}: {DESCRIPTION}"})
    ds.attrs.update(error_estimate=DESCRIPTION, error_estimate_order=ORDER, error_threshold=THRESHOLD,
                    error_estimate_parts=", ".join(parts if b is not None else parts[:1]))
    return ds


def relative_error(ds, name):
    """ε / |reference| of a figure (see the module doc); NaN where there is no estimate."""
    err = ds[f"{name}_error"]
    ref = REFERENCE.get(name, name)
    if ref is None:
        return err
    value = abs(ds[ref])
    return err / value.where(value > 0)


def flags(ds, names):
    """Per figure in ``names`` that has an estimate: True where its relative estimate exceeds `THRESHOLD`
    (a dict name -> bool array of the figure's shape)."""
    return {n: np.asarray(relative_error(ds, n) > THRESHOLD) for n in names if f"{n}_error" in ds}


def flagged(ds, names) -> list[str]:
    """The figures of ``names`` flagged anywhere in ``ds``."""
    return [n for n, f in flags(ds, names).items() if bool(np.any(f))]


def add_flagged(ds, names, reference="rms_dte"):
    """``error_flagged`` in ``ds``, in place, on the dims of ``ds[reference]``: True where the relative estimate of
    any figure of ``names`` exceeds `THRESHOLD` (a figure with more dims: any of its further entries)."""
    shape = ds[reference].shape
    flag = np.zeros(shape, bool)
    names = [n for n in names if f"{n}_error" in ds]
    for n in names:
        rel = np.asarray(relative_error(ds, n) > THRESHOLD)
        flag |= rel if rel.ndim == len(shape) else rel.reshape(rel.shape[:len(shape)] + (-1,)).any(axis=-1)
    ds["error_flagged"] = (ds[reference].dims, flag, {
        "units": "1", "long_name": "error estimate above the limit",
        "description": f"a headline figure's estimated numerical error exceeds {THRESHOLD:.0%} ({', '.join(names)})"})
    return ds


def with_error(value, error, scale=1.0, spec=".4g", reference=None, error_spec=".2g") -> str:
    """``"1.170 ± 0.012"``: value (format ``spec``) and estimate (format ``error_spec``) times ``scale``; ``" !"``
    appended when the estimate exceeds `THRESHOLD` of ``reference`` (default: the value); the value alone when there
    is no estimate."""
    v = float(value) * scale
    if error is None or not np.isfinite(float(error)):
        return f"{v:{spec}}"
    e = float(error) * scale
    ref = abs(v) if reference is None else abs(float(reference) * scale)
    mark = " !" if (ref > 0 and e > THRESHOLD * ref) or (ref == 0 and e > THRESHOLD) else ""
    return f"{v:{spec}} ± {e:{error_spec}}{mark}"
