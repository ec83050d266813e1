"""Figures of a dynamic response laid out like the paper's Figs 14–17.

Each figure shows one signal at one torque: on top its time history over one pinion revolution (a shorter
excitation cycle is repeated, the response being periodic), below its amplitude spectrum on exact FFT bins with
the largest lines labelled by their order (f_r1, h·f_m, h·f_m ± j·f_r1, ...). `dte_figure` is Figs 14–15 (DTE),
`acceleration_figure` Figs 16–17 (bearing-1 y acceleration). The functions take the `run_dynamics` Dataset
and return matplotlib Figures; they do not choose a backend (the command line uses Agg).
"""
from __future__ import annotations

import numpy as np

LABELLED = 6  # lines labelled per spectrum
MESH_HARMONICS_SHOWN = 4.5  # spectrum axis up to this many mesh frequencies (or Nyquist)


def _one_revolution(ds, values):
    """Time [s] and values over one pinion revolution from a record of whole excitation periods."""
    t = ds.time.values
    dt = float(t[1] - t[0])
    rev = 60.0 / float(ds.attrs["speed_rpm"])
    n_rev = int(round(rev / dt))
    reps = int(np.ceil(n_rev / t.size))
    v = np.tile(values, reps)[:n_rev]
    return np.arange(n_rev) * dt, v


def _spectrum_panel(ax, f, a, labels, fmax, unit, *, fmin=0.0, title=None):
    """Lines as stems, the largest ``LABELLED`` labelled with order and amplitude; close labels are stacked."""
    shown = (f > fmin) & (f <= fmax)
    ax.vlines(f[shown], 0, a[shown], color="C3", lw=1.0)
    peak = a[shown].max() if shown.any() else 1.0
    top = np.flatnonzero(shown)[np.argsort(-a[shown])[:LABELLED]]
    top = top[a[top] > 1e-6 * peak]
    width = fmax - fmin
    top_y = 1.25 * peak if peak > 0 else 1.0
    height = 0.075 * top_y  # one line of 7-pt text on a ~2-inch axis, in data units
    placed = []  # (x, y) of the labels so far; the largest lines are labelled first, right above the line
    for i in top:
        x = f[i]
        near = shown & (np.abs(f - x) < 0.065 * width)  # the lines under the text: start above them
        y = a[near].max() + 0.01 * top_y
        moved = True
        while moved:
            moved = False
            for xp, yp in placed:
                if abs(x - xp) < 0.13 * width and abs(y - yp) < height:
                    y, moved = yp + 1.001 * height, True  # strictly above: no float ping-pong
        placed.append((x, y))
        ax.text(x, y, f"{labels[i]}: {a[i]:.3g}", ha="center", va="bottom", fontsize=7)
        if y > a[i] + 0.02 * top_y:
            ax.plot([x, x], [a[i], y], color="0.7", lw=0.5, ls=":")
    ax.set_ylim(0, max(top_y, max((y for _, y in placed), default=0) + 1.3 * height))
    ax.set_xlim(fmin, fmax)
    ax.set_ylabel(f"Amplitude [{unit}]")
    ax.grid(alpha=0.3)
    if title:
        ax.set_title(title, fontsize=8, loc="left")


def _signal_figure(ds, torque, series, spectrum, *, quantity, unit, scale, title, static=None):
    import matplotlib.pyplot as plt

    d = ds.sel(torque=torque)
    f = ds.frequency.values
    a = spectrum(d).values * scale
    labels = ds.line_label.values
    f_m = float(ds.attrs["mesh_frequency_Hz"])
    fmax = min(MESH_HARMONICS_SHOWN * f_m, f[-1])
    low, high = (f > 0) & (f < 0.5 * f_m), (f >= 0.5 * f_m) & (f <= fmax)
    detail = low.any() and high.any() and a[low].max() > 3 * a[high].max()
    fig, axes = plt.subplots(3 if detail else 2, 1, figsize=(8.0, 8.6 if detail else 6.4),
                             gridspec_kw={"height_ratios": [1.1, 1, 1] if detail else [1.1, 1]})
    ax_t = axes[0]
    t, v = _one_revolution(ds, series(d).values * scale)
    ax_t.plot(t * 1e3, v, lw=0.9, color="C0", label="dynamic")
    if static is not None:
        _, s = _one_revolution(ds, static(d).values * scale)
        ax_t.plot(t * 1e3, s, lw=0.8, color="0.45", ls="--", label="quasi-static (LSTE)")
        ax_t.legend(fontsize=8, ncol=2, loc="lower right", bbox_to_anchor=(1.0, 1.0), frameon=False)
    ax_t.set_xlabel("Time [ms] (one revolution of the driving gear)")
    ax_t.set_ylabel(f"{quantity} [{unit}]")
    ax_t.set_xlim(0, t[-1] * 1e3)
    ax_t.grid(alpha=0.3)
    spec_title = "amplitude spectrum (exact bins, mean removed)"
    beyond = f > fmax
    if beyond.any() and high.any() and a[beyond].max() > 0.1 * a[(f > 0) & (f <= fmax)].max():
        j = np.flatnonzero(beyond)[np.argmax(a[beyond])]
        spec_title += f"; largest line beyond the axis: {labels[j]} at {f[j]:.5g} Hz, {a[j]:.3g} {unit}"
    _spectrum_panel(axes[1], f, a, labels, fmax, unit, title=spec_title)
    if detail:
        _spectrum_panel(axes[2], f, a, labels, fmax, unit, fmin=0.5 * f_m,
                        title="the same above f_m/2 (mesh harmonics and sidebands), own scale")
    same = ds.attrs["pinion_teeth"] == ds.attrs["wheel_teeth"]
    axes[-1].set_xlabel(f"Frequency [Hz]   (f_r1 = {ds.attrs['shaft_frequency_pinion_Hz']:.4g} Hz"
                        + (" = f_r2" if same else f", f_r2 = {ds.attrs['shaft_frequency_wheel_Hz']:.4g} Hz")
                        + f", f_m = {f_m:.5g} Hz)")
    fig.suptitle(f"{title} at {torque:g} N·m output torque, {ds.attrs['speed_rpm']:g} r/min\n"
                 f"case {ds.attrs.get('case', '')}, errors: {ds.attrs.get('error_set', '')}, "
                 f"solver: {ds.attrs.get('solver', '').replace('_', ' ')}", fontsize=10)
    fig.tight_layout()
    return fig


def dte_figure(ds, torque):
    """DTE over one revolution and its spectrum (paper Figs 14–15), in µm along the contact normal."""
    return _signal_figure(ds, torque, lambda d: d.dte - d.dte.mean(), lambda d: d.dte_spectrum,
                          quantity="DTE − mean, contact normal", unit="µm", scale=1e6,
                          title="Dynamic transmission error", static=lambda d: d.static_dte - d.dte.mean())


def acceleration_figure(ds, torque, node=None, direction="y"):
    """Acceleration of a bearing node (default: the reference bearing, paper Figs 16–17) and its spectrum."""
    node = node or ds.attrs["reference_bearing_node"]
    name = ds.attrs["reference_bearing"] if node == ds.attrs["reference_bearing_node"] else node
    return _signal_figure(ds, torque, lambda d: d.acceleration.sel(node=node, direction=direction),
                          lambda d: d.acceleration_spectrum.sel(node=node, direction=direction),
                          quantity=f"{direction} acceleration", unit="m/s²", scale=1.0,
                          title=f"Vibration acceleration of {name} in {direction}")


def figures(ds):
    """Yield (file name, Figure) for every paper-style figure of the Dataset: the DTE and the reference
    bearing's y acceleration per torque (close each figure after use)."""
    bearing = ds.attrs["reference_bearing"]
    for t in ds.torque.values:
        tag = f"{float(t):g}Nm"
        yield f"dte_{tag}.png", dte_figure(ds, float(t))
        yield f"{bearing}_y_acceleration_{tag}.png", acceleration_figure(ds, float(t))
