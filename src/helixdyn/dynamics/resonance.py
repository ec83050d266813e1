"""Resonance prediction for speed sweeps and the interference (Campbell-type) diagram data.

With the mean mesh stiffness k̄ of each torque the undamped, non-rotating modes of (K̄, M) are those of
``helixdyn modes --torque T``. The mesh drives a mode in proportion to the share of its strain energy stored in
the mesh spring, k̄ (Vᵀφ)² / (φᵀK̄φ) (`system.modal`); a mode counts as *mesh-driven* when that share is at
least ``SHARE_THRESHOLD`` = 0.02. For yuan2018 the two coupled lateral–torsional mesh modes hold 0.38–0.5, a
torsional–axial, a lateral and an axial–lateral mode 0.06, 0.05 and 0.02, the purely lateral or axial modes 0;
the 0.02–0.06 modes have little damping (2 % Rayleigh against the mesh modes' 5 % mesh damping) and make peaks
as tall as the mesh modes' in the swept RMS DTE, so the threshold sits just below them. The excitation repeats
over the LTCA cycle of ``mesh_periods`` mesh periods (two for the short-term set's alternating pitch), so its
orders are h = j / mesh_periods of the mesh frequency f_m = z1 n / 60, j = 1, 2, ... up to h = 4. The order h
meets mode i at the pinion speed

    n_{h,i} = 60 f_i / (h z1)   [r/min],

the predicted resonance speeds. Gyroscopic stiffening is left out of the prediction (the sweep itself includes
it); at the speeds of interest it moves the mesh modes by well under 1 % for this geometry (see docs/sweep.md).
`find_peaks` locates the maxima of a swept response for comparison.

A crossing says where an order *can* resonate, not whether it makes a peak. Which peaks the sweep will show is
predicted by `peak_prediction` (the time-invariant mean system's response: the product of a branch's mesh share,
the harmonic's amplitude and the damping decides, not the share alone); `add_predicted_peaks` stores those peaks
and `compare_peaks` checks its claim (`peak_prediction.PREDICTION_CLAIM`) against a swept curve.
"""
from __future__ import annotations

import numpy as np

from .peak_prediction import CLAIM_HEIGHT, CLAIM_PROMINENCE, CLAIM_SPEED  # the claim's thresholds
from .peaks import prominent_maxima

__all__ = ["SHARE_THRESHOLD", "HARMONICS", "modal_table", "crossing_speeds", "find_peaks", "match_peaks",
           "add_resonances", "peaks_with_errors", "compare_peaks"]

SHARE_THRESHOLD = 0.01  # mesh strain-energy share of a mode for it to count as mesh-driven
HARMONICS = (1, 2, 3, 4)  # h of h·f_m


def orders(mesh_periods=1, highest=4):
    """Orders h of the mesh frequency in an excitation that repeats every ``mesh_periods`` mesh periods."""
    m = int(mesh_periods)
    return tuple(j / m for j in range(1, int(highest) * m + 1))
MODES = 20


def modal_table(op, n_modes=MODES):
    """(frequencies [Hz], mesh strain-energy shares, kinds) of the first flexible modes at one torque.

    ``op`` is an `run.operating_point` result; the mean mesh stiffness is the one of its excitation (the
    LTCA's k̄ at this torque), the rolling bearings are linearised at its static load.
    """
    from ..system.modal import solve_modes
    s = op["system"]
    res = solve_modes(op["model"], n_modes, mesh_stiffness=s.mean_stiffness,
                      rolling_stiffness=op.get("rolling_stiffness"), mesh_search=False)
    return np.asarray(res.frequencies, float), np.asarray(res.mesh_energy, float), list(res.kinds)


def crossing_speeds(frequencies, pinion_teeth, harmonics=HARMONICS):
    """n_{h,i} = 60 f_i / (h z1) [r/min], shape (len(harmonics), len(frequencies))."""
    f = np.asarray(frequencies, float)
    h = np.asarray(harmonics, float)
    return 60.0 * f[None, :] / (h[:, None] * float(pinion_teeth))


def find_peaks(speeds, values, prominence=0.05):
    """Speeds [same unit as ``speeds``] and heights of the local maxima of ``values`` whose prominence is at
    least ``prominence`` × the largest value (`prominent_maxima`), refined by a parabola through the
    maximum and its two neighbours (exact for a quadratic top; grid step ≪ peak width here)."""
    x, y, _ = _peaks(speeds, values, prominence)
    return x, y


def _peaks(speeds, values, prominence, spread=1):
    """(speeds, heights, indices) of the peaks, each refined by the parabola through the points ``spread`` grid
    steps either side."""
    x = np.asarray(speeds, float)
    y = np.asarray(values, float)
    idx = prominent_maxima(y, prominence * float(np.nanmax(y)))
    out_x, out_y = [], []
    for i in idx:
        d = int(spread)
        if d <= i < y.size - d:
            y0, y1, y2 = y[i - d], y[i], y[i + d]
            den = y0 - 2 * y1 + y2
            t = float(np.clip(0.5 * (y0 - y2) / den, -1.0, 1.0)) if den != 0 else 0.0
            out_x.append(x[i] + t * 0.5 * (x[i + d] - x[i - d]))
            out_y.append(y1 - 0.25 * (y0 - y2) * t)
        else:
            out_x.append(x[i])
            out_y.append(y[i])
    return np.array(out_x), np.array(out_y), idx


def peaks_with_errors(speeds, values, coarse=(), prominence=0.05, window=0.05):
    """(speed, height, speed error, height error) arrays of the peaks of ``values`` (`find_peaks`), with their
    estimated numerical errors [same units]: the speed grid's, |n − n₂|/3 with n₂ the vertex of the parabola
    through the points two steps away (the parabola's error is second order in the step), plus the LTCA
    resolution's from the error estimate's coarse curves ``coarse`` = (a, b): `accuracy.estimate` of n from n_a,
    n_b, the nearest peaks of a and b within ``window`` × n (NaN when a coarse curve has none there), the heights
    alike."""
    from .accuracy import estimate
    x, y, idx = _peaks(speeds, values, prominence)
    x2, y2, _ = _peaks(speeds, values, prominence, spread=2)
    ds, dy = np.abs(x - x2) / 3.0, np.abs(y - y2) / 3.0
    nearest = []
    for curve in coarse:
        cx, cy = find_peaks(speeds, curve, prominence)
        nx, ny = np.full(x.size, np.nan), np.full(x.size, np.nan)
        for k, s in enumerate(x):
            if cx.size:
                j = int(np.argmin(np.abs(cx - s)))
                if abs(cx[j] - s) <= window * s:
                    nx[k], ny[k] = cx[j], cy[j]
        nearest.append((nx, ny))
    if nearest:
        b = nearest[1] if len(nearest) > 1 else (None, None)
        ds, dy = ds + estimate(x, nearest[0][0], b[0]), dy + estimate(y, nearest[0][1], b[1])
    return x, y, ds, dy


def match_peaks(peak_speeds, predicted):
    """For each peak, the nearest predicted speed and the relative distance |peak − predicted| / predicted."""
    p = np.asarray(predicted, float).ravel()
    p = p[np.isfinite(p)]
    rows = []
    for s in np.asarray(peak_speeds, float):
        j = int(np.argmin(np.abs(p - s)))
        rows.append((float(s), float(p[j]), float(abs(s - p[j]) / p[j])))
    return rows


CAMPBELL_MODES = 40  # modes of (K̄, M) spanning the gyroscopic eigenproblem
CAMPBELL_SPEEDS = 12  # speeds of the Campbell grid over the swept range (natural frequencies vary smoothly)


def campbell(op, speeds_rpm, n_modes=CAMPBELL_MODES, n_out=MODES):
    """Natural frequencies of the rotating (gyroscopic, undamped) system against pinion speed at one torque.

    The gyroscopic eigenproblem (K̄ − ω² M + i ω Ω G) φ = 0 is solved on the first ``n_modes`` flexible modes
    of (K̄, M) (Φᵀ K̄ Φ = Λ = W², Φᵀ M Φ = I, G_r = ΦᵀGΦ skew): in the state z = (y', W y) the motion is
    z' = A z with A = [[−Ω G_r, −W], [W, 0]] real and skew, so its eigenvalues are iω with ω the eigenvalues of the
    Hermitian −iA (real, in ± pairs; one LAPACK call for every speed), and y = z₂ / W. At Ω = 0 it gives the
    non-rotating frequencies exactly. Branches are sorted by frequency at every speed.

    Returns
    -------
    frequencies : ndarray (n_speed, n_out) [Hz]
    mesh_energy : ndarray (n_speed, n_out)
        k̄ |Vᵀφ|² / (φᴴ K̄ φ) of each branch.
    """
    from ..system.modal import solve_modes
    s = op["system"]
    res = solve_modes(op["model"], n_modes, mesh_stiffness=s.mean_stiffness,
                      rolling_stiffness=op.get("rolling_stiffness"), mesh_search=False)
    free = op["model"].free
    Phi = res.shapes[free]
    w = 2 * np.pi * np.asarray(res.frequencies, float)
    m = w.size
    Gr = Phi.T @ (s.G @ Phi) if s.G is not None else np.zeros((m, m))
    vr = Phi.T @ s.V
    speeds = np.asarray(speeds_rpm, float)
    n_out = min(int(n_out), m)
    omega = speeds * 2 * np.pi / 60
    A = np.zeros((speeds.size, 2 * m, 2 * m), complex)  # −iA per speed
    A[:, :m, :m] = 1j * omega[:, None, None] * Gr
    A[:, :m, m:] = 1j * np.diag(w)
    A[:, m:, :m] = -1j * np.diag(w)
    lam, Z = np.linalg.eigh(A)  # ascending: −ω_max .. −ω_min, ω_min .. ω_max
    x = Z[:, m:, m:m + n_out] / w[None, :, None]  # y = z₂ / W of the n_out lowest ω > 0
    strain = np.einsum("sij,i,sij->sj", x.conj(), w ** 2, x).real
    share = s.mean_stiffness * np.abs(np.einsum("i,sij->sj", vr, x)) ** 2 / strain
    return lam[:, m:m + n_out] / (2 * np.pi), share


def crossings_on_branches(speeds_rpm, frequencies, shares, pinion_teeth, harmonics):
    """Speeds where h·f_m = f_k(n) on each branch of a Campbell grid (linear interpolation between grid
    speeds; NaN where the order line does not meet the branch inside the grid) and the branch's mesh share
    there. Returns (speed (n_harmonic, n_branch) [rpm], share (n_harmonic, n_branch))."""
    n = np.asarray(speeds_rpm, float)
    f = np.asarray(frequencies, float)
    sh = np.asarray(shares, float)
    out = np.full((len(harmonics), f.shape[1]), np.nan)
    out_share = np.full_like(out, np.nan)
    for a, h in enumerate(harmonics):
        line = h * float(pinion_teeth) * n / 60.0
        for k in range(f.shape[1]):
            g = f[:, k] - line  # decreasing through the crossing
            idx = np.flatnonzero((g[:-1] > 0) & (g[1:] <= 0))
            if idx.size:
                j = idx[0]
                t = g[j] / (g[j] - g[j + 1])
                out[a, k] = n[j] + t * (n[j + 1] - n[j])
                out_share[a, k] = sh[j, k] + t * (sh[j + 1, k] - sh[j, k])
    return out, out_share


def add_resonances(ds, ops, threshold=None, harmonics=None, coarse_stiffness=None, receptances=None):
    """Natural frequencies, mesh strain-energy shares and predicted resonance speeds per torque, in place.

    Adds ``natural_frequency`` (torque, mode) [Hz] and ``mesh_energy`` (non-rotating modes, as ``helixdyn
    modes --torque``), the Campbell grid ``campbell_frequency`` / ``campbell_mesh_energy`` (torque,
    campbell_speed, mode) of the rotating system, ``crossing_speed`` (torque, harmonic, mode) [rpm] where the
    order h·f_m meets each branch, and ``resonance_speed`` (the same, NaN unless the branch's mesh
    strain-energy share there is at least the threshold).

    With ``coarse_stiffness`` — per torque the mean mesh stiffness k̄ [N/m] of the error estimate's coarse
    solutions a and b (`accuracy`) — also ``resonance_speed_error`` [rpm]: a branch's frequency moves as
    k̄^(share/2) (the share is d ln ω²/d ln k̄), so the LTCA's resolution moves the speed by
    n · share/2 · (|k̄ − k̄_a| + |k̄_a − k̄_b|)/k̄; plus the Campbell interpolation, |n − n_2|/3 with n_2 the crossing
    on every other grid speed (linear interpolation: second order). ``receptances`` (torque, speed, n) [m/N]: the
    sweep's Vᵀ D_n⁻¹ V, from which the predicted peaks are taken (`peak_prediction.mean_response`).
    """
    threshold = SHARE_THRESHOLD if threshold is None else threshold
    harmonics = orders(ds.attrs.get("excitation_mesh_periods", 1)) if harmonics is None else tuple(harmonics)
    lo, hi = float(ds.speed.values[0]), float(ds.speed.values[-1])
    grid = np.unique(np.concatenate([[0.0], np.linspace(0.0, hi * 1.05, CAMPBELL_SPEEDS)]))
    # dense eigenproblems of ~200 DOFs: a second BLAS thread on a busy 2-core machine made this 10-30x slower
    from ..threads import single_blas_thread
    with single_blas_thread():
        tables = [modal_table(op) for op in ops]
        m = min(len(t[0]) for t in tables)
        camp = [campbell(op, grid, n_out=m) for op in ops]
    f = np.array([t[0][:m] for t in tables])
    share = np.array([t[1][:m] for t in tables])
    cf = np.array([c[0] for c in camp])
    cs = np.array([c[1] for c in camp])
    z1 = ds.attrs["pinion_teeth"]
    cross, cshare = zip(*[crossings_on_branches(grid, cf[i], cs[i], z1, harmonics) for i in range(len(ops))])
    cross, cshare = np.array(cross), np.array(cshare)
    driven = cshare >= threshold
    ds.coords["mode"] = ("mode", np.arange(1, m + 1))
    ds.coords["harmonic"] = ("harmonic", np.asarray(harmonics, float), {
        "long_name": "order h of the mesh frequency",
        "description": "order h of the mesh frequency (multiples of 1/mesh periods per excitation cycle)"})
    ds.coords["campbell_speed"] = ("campbell_speed", grid, {"units": "rpm"})
    ds["natural_frequency"] = (("torque", "mode"), f, {"units": "Hz", "long_name": "natural frequency",
                                                                      "description": "natural frequency with the "
                                                       "torque's mean mesh stiffness (non-rotating, undamped)"})
    ds["mesh_energy"] = (("torque", "mode"), share, {"units": "1", "long_name": "mesh strain-energy share",
                                                                   "description": "share of the mode's strain "
                                                     "energy in the mesh spring (non-rotating)"})
    ds["mesh_driven"] = (("torque", "mode"), share >= threshold, {"units": "1", "long_name": "mesh-driven mode",
                                                                                "description": f"mesh strain-energy "
                                                                  f"share >= {threshold:g} (non-rotating)"})
    ds["campbell_frequency"] = (("torque", "campbell_speed", "mode"), cf, {
        "units": "Hz", "long_name": "natural frequency (rotating)",
                       "description": "natural frequency of the rotating system (gyroscopic, undamped), sorted"})
    ds["campbell_mesh_energy"] = (("torque", "campbell_speed", "mode"), cs,
                                  {"units": "1", "long_name": "mesh strain-energy share (rotating)"})
    ds["crossing_speed"] = (("torque", "harmonic", "mode"), cross, {
        "units": "rpm", "long_name": "crossing speed",
                        "description": "pinion speed where order h of the mesh frequency meets the branch"})
    ds["crossing_mesh_energy"] = (("torque", "harmonic", "mode"), cshare,
                                  {"units": "1", "long_name": "mesh strain-energy share at the crossing"})
    inside = (cross >= lo) & (cross <= hi)
    ds["resonance_speed"] = (("torque", "harmonic", "mode"), np.where(driven & inside, cross, np.nan), {
        "units": "rpm", "long_name": "predicted resonance speed",
                        "description": f"predicted resonance speed (branches with mesh strain-energy share >= "
                                     f"{threshold:g}, inside the swept range)"})
    ds.attrs["mesh_energy_threshold"] = float(threshold)
    add_predicted_peaks(ds, ops, grid, cf, cs, receptances)
    if coarse_stiffness is not None:
        k = np.array([op["system"].mean_stiffness for op in ops])
        ka, kb = (np.array([c[j] if c[j] is not None else np.nan for c in coarse_stiffness]) for j in (0, 1))
        part = (np.abs(k - ka) + np.where(np.isfinite(kb), np.abs(ka - kb), 0.0)) / k
        every = np.unique(np.append(np.arange(0, grid.size, 2), grid.size - 1))  # every other speed, both ends
        half = np.array([crossings_on_branches(grid[every], cf[i][every], cs[i][every], z1, harmonics)[0]
                         for i in range(len(ops))])
        err = cross * cshare / 2 * part[:, None, None] + np.abs(cross - half) / 3
        ds["resonance_speed_error"] = (("torque", "harmonic", "mode"), np.where(driven & inside, err, np.nan), {
            "units": "rpm", "long_name": "resonance speed error",
                            "description": "estimated numerical error of resonance_speed: the LTCA resolution through "
                                         "k̄ (speed ∝ k̄^(share/2)) and the Campbell grid's interpolation"})
    return ds


def add_predicted_peaks(ds, ops, grid, campbell_frequency, campbell_share, receptances=None):
    """The predicted peaks of `peak_prediction` per torque, in place: ``predicted_rms_dte`` (torque, speed) [m]
    and per predicted peak (torque, predicted_peak; NaN-padded) its ``predicted_peak_speed`` [rpm],
    ``predicted_peak_height`` [m], ``predicted_peak_order`` h, ``predicted_peak_frequency`` h·f_m [Hz] and the
    branch it meets, ``predicted_peak_mode`` (the Campbell branch nearest h·f_m at that speed, numbered from 1;
    0 where none) with that branch's ``predicted_peak_mesh_energy``."""
    from .peak_prediction import PROMINENCE, SCOPE_FLUCTUATION, mean_response, stiffness_fluctuation
    z1 = ds.attrs["pinion_teeth"]
    speeds = ds.speed.values
    curves, lists = [], []
    from ..threads import single_blas_thread
    for i, op in enumerate(ops):
        with single_blas_thread():  # many small dense solves: a second BLAS thread only costs
            r = mean_response(op, speeds, z1, None if receptances is None else receptances[i])
        curves.append(r["rms"])
        rows = []
        for n, height, h in predicted_peaks(speeds, r, PROMINENCE):
            f = h * z1 * n / 60.0
            branches = np.array([np.interp(n, grid, campbell_frequency[i][:, k])
                                 for k in range(campbell_frequency.shape[2])])
            k = int(np.argmin(np.abs(branches - f)))
            rows.append((n, height, h, f, k + 1, float(np.interp(n, grid, campbell_share[i][:, k]))))
        lists.append(rows)
    width = max([len(r) for r in lists] + [1])
    table = np.full((len(ops), width, 6), np.nan)
    for i, rows in enumerate(lists):
        if rows:
            table[i, :len(rows)] = rows
    ds.coords["predicted_peak"] = ("predicted_peak", np.arange(1, width + 1))
    dims = ("torque", "predicted_peak")
    ds["predicted_rms_dte"] = (("torque", "speed"), np.array(curves), {
        "units": "m", "long_name": "predicted RMS DTE",
        "description": "RMS DTE of the time-invariant mean system (mean mesh stiffness, no parametric coupling) "
                       "driven by the mesh excitation's harmonics up to order 4"})
    for j, (name, units, long_name, text) in enumerate((
            ("speed", "rpm", "predicted peak speed", "speed of a predicted peak (peak of predicted_rms_dte)"),
            ("height", "m", "predicted peak RMS DTE", "predicted RMS DTE at a predicted peak"),
            ("order", "1", "predicted peak mesh order",
             "order h of the mesh frequency that resonates at a predicted peak"),
            ("frequency", "Hz", "predicted peak frequency", "h·f_m at a predicted peak"),
            ("mode", "1", "Campbell branch",
             "Campbell branch (mode number) nearest h·f_m at a predicted peak, 0 where none"),
            ("mesh_energy", "1", "mesh strain-energy share of that branch",
             "mesh strain-energy share of that branch (rotating)"))):
        v = table[..., j]
        if name == "mode":
            v = np.nan_to_num(v).astype(int)
        ds[f"predicted_peak_{name}"] = (dims, v, {"units": units, "long_name": long_name, "description": text})
    ds["mesh_stiffness_fluctuation"] = ("torque", [stiffness_fluctuation(op["system"]) for op in ops], {
        "units": "1", "long_name": "mesh stiffness fluctuation",
        "description": "(max - min) / (2 mean) of k_m: the parametric term the predicted peaks leave out; their "
                       f"claim holds up to {SCOPE_FLUCTUATION:g}"})
    ds.attrs["predicted_peak_prominence"] = PROMINENCE
    ds.attrs["mesh_damping_ratio"] = float(ops[0]["system"].description.get("mesh_damping_ratio", 0.0))
    return ds




def compare_peaks(d, prominence=CLAIM_PROMINENCE, window=CLAIM_SPEED):
    """The predicted peaks of one torque of a sweep ``d`` against the peaks of its RMS DTE: dict with
    ``computed`` and ``predicted`` [(speed [rpm], height [m])], ``unpredicted`` (swept peaks of prominence >=
    ``prominence`` with no predicted peak of prominence >= ``prominence``/2 within ``window`` × speed: a factor
    2 either way on the prominence, so that a peak both curves have is not lost at the threshold), ``not_found``
    (predicted peaks of prominence >= 2 ``prominence`` with no swept peak within ``window``, but for those within
    2 ζ_m (the sweep's ``mesh_damping_ratio``) of a taller predicted peak: ``masked``), ``speed_deviation``
    (largest relative distance of a matched pair), ``height_ratio`` (smallest, largest swept / predicted height
    of the matched pairs) and ``holds`` (the claim: nothing unpredicted or not found, heights within
    ``CLAIM_HEIGHT``)."""
    speeds = d.speed.values
    cx, cy = find_peaks(speeds, d.rms_dte.values, prominence)
    px, py = find_peaks(speeds, d.predicted_rms_dte.values, prominence / 2)
    sx, sy = find_peaks(speeds, d.predicted_rms_dte.values, 2 * prominence)
    band = 2 * float(d.attrs.get("mesh_damping_ratio", 0.0))
    unpredicted, dev, ratio = [], [0.0], []
    for x, y in zip(cx, cy):
        k = int(np.argmin(np.abs(px - x))) if px.size else -1
        if k < 0 or abs(px[k] / x - 1) > window:
            unpredicted.append(round(float(x)))
            continue
        dev.append(abs(px[k] / x - 1))
        ratio.append(y / py[k])
    missing = [(x, y) for x, y in zip(sx, sy) if not (cx.size and np.min(np.abs(cx / x - 1)) <= window)]
    masked = [round(float(x)) for x, y in missing if np.any((py > y) & (np.abs(px / x - 1) <= band))]
    not_found = [round(float(x)) for x, _ in missing if round(float(x)) not in masked]
    heights = (float(min(ratio)), float(max(ratio))) if ratio else (np.nan, np.nan)
    holds = not unpredicted and not not_found and CLAIM_HEIGHT[0] <= heights[0] and heights[1] <= CLAIM_HEIGHT[1]
    return {"computed": list(zip(cx, cy)), "predicted": list(zip(px, py)), "unpredicted": unpredicted,
            "not_found": not_found, "masked": masked, "speed_deviation": float(max(dev)), "height_ratio": heights,
            "holds": bool(holds)}


def nearest_predicted_peak(d, speed):
    """(speed [rpm], height [m], order h, h·f_m [Hz]) of the predicted peak of one torque of a sweep ``d`` nearest
    ``speed`` [rpm]; None when the sweep has none."""
    if "predicted_peak_speed" not in d:
        return None
    s = d.predicted_peak_speed.values
    ok = np.flatnonzero(np.isfinite(s))
    if not ok.size:
        return None
    k = ok[int(np.argmin(np.abs(s[ok] - speed)))]
    return (float(s[k]), float(d.predicted_peak_height.values[k]), float(d.predicted_peak_order.values[k]),
            float(d.predicted_peak_frequency.values[k]))


ORDER_WINDOW = 0.03  # relative speed window around a predicted peak in which its order is the one that rises most


def predicted_peaks(speeds_rpm, response, prominence=0.05):
    """The peaks of the mean system's RMS DTE (`peak_prediction.mean_response`) on the grid ``speeds_rpm``:
    (speed [rpm], height [m], order h) per peak. The order is the harmonic whose |d_j|² rises most from its lowest value
    within ±``ORDER_WINDOW`` of the peak's speed to the peak: the resonant one, not the background."""
    speeds = np.asarray(speeds_rpm, float)
    x, y = find_peaks(speeds, response["rms"], prominence)
    a2 = response["amplitude"] ** 2
    rows = []
    for s, h in zip(x, y):
        i = int(np.argmin(np.abs(speeds - s)))
        near = np.abs(speeds / s - 1) <= ORDER_WINDOW
        near[max(i - 1, 0):i + 2] = True  # a coarse grid: at least the peak's grid point and its neighbours
        o = int(np.argmax(a2[i] - a2[near].min(axis=0)))
        rows.append((float(s), float(h), float(response["orders"][o])))
    return rows
