"""Predicted RMS-DTE peaks of a speed sweep: the response of the time-invariant mean system.

The sweep solves M q'' + C q' + (K_s + k_m(θ) V Vᵀ) q = F + V k_m(θ) e_m(θ) with periodic k_m. Writing
k_m = k̄ + κ(θ) and q = q̄ + x (q̄ the static solution of K̄ = K_s + k̄ V Vᵀ, δ̄ = Vᵀq̄) and dropping the parametric
term κ Vᵀx, what is left is a time-invariant system driven along the mesh vector,

    M x'' + (C + Ω G + c_m V Vᵀ) x' + K̄ x = V g(θ),   g = k_m e_m − κ δ̄,

whose DTE is a sum over the harmonics g_j of g (order h = j / mesh periods of the mesh frequency f_m):

    d_j(Ω) = Vᵀ (K̄ − ω_j² M + i ω_j C(Ω))⁻¹ V g_j,   ω_j = h z1 Ω,   RMS DTE ≈ √(Σ_j |d_j|² / 2).

Its peaks are the *predicted peaks* (`resonance.predicted_peaks`): each one lies where an order h meets a branch
of the rotating system (the Campbell diagram of `resonance`), so each predicted peak is listed with its speed,
its height, the order and the branch. A single mode's share of the mesh strain energy s_i = k̄ (Vᵀφ_i)² / ω_i²
and its damping ratio ζ_i give the resonant term's height ≈ s_i |g_j| / (2 ζ_i k̄): what decides a peak is that
product over the background of the other harmonics, not the share alone — a weakly driven branch under a strong
order makes a peak that a threshold on the share misses (yuan2018's peak near 7500 r/min: the half order on a
forward-whirl branch near 1250 Hz of mesh share about 0.01, docs/sweep.md).

A linear sweep's D_j is exactly this mean system's, so its receptances Vᵀ D_j⁻¹ V give d_j with no solve of
its own (``mean_response(..., receptances)``: exact, no modal truncation). Otherwise the solve is on a Ritz
basis: the modes of (K̄, M) below ``MODE_MARGIN`` × the highest excitation frequency of the sweep plus the static
shape K̄⁻¹V (which carries the quasi-static part of the modes left out), projected, so each speed costs a few small
dense solves; the gyroscopic term follows the speed. Every harmonic of g up to
order ``HIGHEST_ORDER`` = 4 is kept. What the prediction leaves out is the parametric coupling κ Vᵀx
(the side-band and parametric resonances of the periodic system).

The claim, ``PREDICTION_CLAIM``: for a pair whose mesh stiffness fluctuates by at most ±10 % about its mean
(``SCOPE_FLUCTUATION``; helical pairs), every peak of the swept RMS-DTE curve of a torque whose prominence is at
least 5 % of the curve's highest value lies within 1 % in speed of a predicted peak (of prominence at least 2.5 %);
every predicted peak of prominence at least 10 % is such a swept peak unless a taller predicted peak lies within 2
ζ_m of its speed (the half-power band of a mesh mode: the parametric coupling raises the mesh modes' peaks and can
swallow a smaller one there); a matched peak's height is 0.85–1.4 times the predicted one. Spur pairs are outside
it: their k_m fluctuates by ±20 % and more, and the parametric coupling adds peaks of its own and raises heights by
up to 1.9 times (measured, tests/validation/test_dynamics_families.py). It is tested over those gear families and
the paper case (docs/sweep.md, "Predicted peaks").
"""
from __future__ import annotations

import numpy as np

__all__ = ["PROMINENCE", "PREDICTION_CLAIM", "CLAIM_PROMINENCE", "CLAIM_SPEED", "CLAIM_HEIGHT", "SCOPE_FLUCTUATION",
           "mean_response", "stiffness_fluctuation", "forcing_harmonics"]

#: a peak counts when its prominence is at least this fraction of the curve's largest value (as `find_peaks`)
PROMINENCE = 0.05
#: modes of (K̄, M) kept up to this multiple of the highest excitation frequency of the sweep
MODE_MARGIN = 1.5
#: harmonics of the equivalent excitation g kept: every one up to this order of f_m
HIGHEST_ORDER = 4.0
#: the claim's scope: the mesh stiffness's fluctuation (max − min) / (2 k̄) at most this (helical pairs: 0.03–0.08
#: over the validation families; spur pairs 0.2 and more, where the parametric coupling adds and moves peaks)
SCOPE_FLUCTUATION = 0.1
#: the claim's thresholds (`resonance.compare_peaks`): swept peaks of prominence >= CLAIM_PROMINENCE of the highest
#: within CLAIM_SPEED of a predicted one (of prominence >= CLAIM_PROMINENCE / 2), predicted ones of prominence >=
#: 2 CLAIM_PROMINENCE found (unless a taller predicted peak lies within 2 ζ_m), matched heights swept / predicted
#: within CLAIM_HEIGHT
CLAIM_PROMINENCE, CLAIM_SPEED, CLAIM_HEIGHT = 0.05, 0.01, (0.85, 1.4)
#: what the prediction promises (tested over gear families: tests/validation/test_dynamics_families.py and
#: tests/sweep/test_sweep_fig8.py through `resonance.compare_peaks`)
PREDICTION_CLAIM = (
    f"for a pair whose mesh stiffness fluctuates by at most ±{100 * SCOPE_FLUCTUATION:g} % about its mean (helical "
    f"pairs), every peak of the swept RMS-DTE curve of a torque whose prominence is at least "
    f"{100 * CLAIM_PROMINENCE:g} % of the curve's highest value lies within {100 * CLAIM_SPEED:g} % in speed of a "
    f"predicted peak (of prominence at least {50 * CLAIM_PROMINENCE:g} %); every predicted peak of prominence at "
    f"least {200 * CLAIM_PROMINENCE:g} % is such a swept peak unless a taller predicted peak lies within 2 ζ_m of "
    f"its speed (ζ_m the mesh damping ratio); a matched peak's height is {CLAIM_HEIGHT[0]:g}-{CLAIM_HEIGHT[1]:g} "
    "times the predicted one. Left out: the parametric coupling of the time-varying mesh stiffness, which raises "
    "the mesh modes' peaks (up to 1.3 times over the validation families) and, for spur pairs (±20 % and more), "
    "adds peaks of its own; the nonlinear mesh's contact loss")
_ELEMENTS = 4_000_000  # complex matrix entries per batched solve


def stiffness_fluctuation(s, samples=1024):
    """(max − min) / (2 k̄) of the mesh stiffness series of a `DynamicSystem`: the size of the parametric term the
    prediction leaves out."""
    k, _, _ = s.mesh.evaluate(np.arange(samples) * s.mesh.period / samples)
    return float((k.max() - k.min()) / (2 * s.mesh.mean_stiffness))


def forcing_harmonics(mesh_periods) -> int:
    """The highest harmonic j of the excitation cycle that `mean_response` keeps (order j / mesh_periods ≤
    ``HIGHEST_ORDER``): the sweep's receptances beyond it are not needed."""
    m = round(mesh_periods)
    return int(max((j for j in range(1, int(HIGHEST_ORDER * m) + 2) if j / m <= HIGHEST_ORDER + 1e-9), default=0))


def _forcing(s, samples=1024):
    """One-sided complex amplitudes g_j [N] (j = 1 .. H of the excitation cycle) of g = k_m e_m − κ δ̄."""
    series = s.mesh
    q = s.gauged_solver().solve(s.load)
    mean_deflection = float(s.V @ q)
    k, e, _ = series.evaluate(np.arange(samples) * series.period / samples)
    g = k * e - (k - series.mean_stiffness) * mean_deflection
    c = 2.0 * np.fft.rfft(g)[1:series.harmonics + 1] / samples
    return c


def _basis(op, top_frequency):
    """Ritz basis: mass-normalised modes of (K̄, M) below ``top_frequency`` [Hz] and the static shape K̄⁻¹V."""
    from ..system.modal import solve_modes
    s = op["system"]
    free = op["model"].free
    n = 20
    while True:
        res = solve_modes(op["model"], n, mesh_stiffness=s.mean_stiffness,
                          rolling_stiffness=op.get("rolling_stiffness"))
        f = np.asarray(res.frequencies, float)
        if f[-1] > top_frequency or f.size < n:
            break
        n *= 2
    keep = f <= top_frequency
    phi = res.shapes[free][:, keep]
    static = s.gauged_solver().solve(s.V)
    static = static - phi @ (phi.T @ (s.M @ static))  # M-orthogonal to the kept modes
    static = static / np.sqrt(static @ (s.M @ static))
    return np.column_stack([phi, static]), f[keep], keep.sum()


def mean_response(op, speeds_rpm, pinion_teeth, receptances=None):
    """The mean system's DTE over ``speeds_rpm`` at one torque (module doc).

    ``receptances`` (n_speed, H) [m/N]: the sweep's Vᵀ D_n⁻¹ V at these speeds (harmonic n = j of the excitation
    cycle; D_n is the mean system's dynamic stiffness, so d_j = Vᵀ D_j⁻¹ V g_j exactly, without the Ritz basis).
    Used where it holds every harmonic up to ``HIGHEST_ORDER``; else the Ritz basis is solved.

    Returns
    -------
    dict
        ``rms`` (n_speed,) [m], ``orders`` (n_order,) the orders h of f_m kept, ``amplitude`` (n_speed, n_order)
        [m] the |d_j|, ``modes`` the number of modes in the basis (0: from ``receptances``).
    """
    s = op["system"]
    speeds = np.asarray(speeds_rpm, float)
    periods = s.mesh.period / (2 * np.pi / pinion_teeth)
    g = _forcing(s)
    j = np.arange(1, g.size + 1)
    j = j[j / round(periods) <= HIGHEST_ORDER + 1e-9]
    orders = j / round(periods)
    if receptances is not None and receptances.shape[1] >= j.max() and np.all(np.isfinite(receptances[:, j - 1])):
        amplitude = np.abs(receptances[:, j - 1] * g[j - 1])
        return {"rms": np.sqrt(0.5 * (amplitude ** 2).sum(axis=1)), "orders": orders, "amplitude": amplitude,
                "modes": 0}
    top = MODE_MARGIN * orders.max() * pinion_teeth * speeds.max() / 60.0
    Q, freqs, m = _basis(op, top)
    Mr, Kr = Q.T @ (s.M @ Q), Q.T @ (s.K_mean @ Q)
    Gr = Q.T @ (s.G @ Q) if s.G is not None else np.zeros_like(Mr)
    Cr = Q.T @ (s.C_total @ Q) - s.speed * Gr  # without the gyroscopic term of the operating point's speed
    vr = Q.T @ s.V
    amplitude = np.empty((speeds.size, j.size))
    chunk = max(1, _ELEMENTS // (j.size * Q.shape[1] ** 2))
    for a in range(0, speeds.size, chunk):
        omega = speeds[a:a + chunk] * 2 * np.pi / 60
        w = omega[:, None] * orders[None, :] * pinion_teeth  # (chunk, J) [rad/s]
        A = (Kr[None, None] - (w ** 2)[..., None, None] * Mr[None, None]
             + 1j * w[..., None, None] * (Cr[None, None] + omega[:, None, None, None] * Gr[None, None]))
        x = np.linalg.solve(A, vr[None, None, :, None] * g[j - 1][None, :, None, None])[..., 0]
        amplitude[a:a + chunk] = np.abs(x @ vr)
    rms = np.sqrt(0.5 * (amplitude ** 2).sum(axis=1))
    return {"rms": rms, "orders": orders, "amplitude": amplitude, "modes": int(m)}
