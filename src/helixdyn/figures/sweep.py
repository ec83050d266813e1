"""Figures of a speed × torque sweep: the paper's Fig. 8 layout and an interference (Campbell-type) diagram."""
from __future__ import annotations

import numpy as np

__all__ = ["figures", "rms_dte_figure", "interference_figure"]

STRONG = 0.1  # mesh strain-energy share marked as a main resonance in the figures


def _colors(n):
    import matplotlib.pyplot as plt
    cmap = plt.get_cmap("viridis")
    return [cmap(x) for x in np.linspace(0.0, 0.9, max(n, 1))]


def rms_dte_figure(ds):
    """RMS DTE against pinion speed for every torque (Fig. 8), predicted resonance speeds marked; below, the
    fraction of the period with contact loss (linear: W < 0; nonlinear: teeth apart)."""
    import matplotlib.pyplot as plt
    nonlinear = "sweep" in ds.dims
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(9, 7), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    speeds = ds.speed.values
    for color, t in zip(_colors(ds.torque.size), ds.torque.values):
        d = ds.sel(torque=t)
        if nonlinear:
            for k, style in zip(range(ds.sweep.size), ("-", "--")):
                lab = f"{t:g} N m, {str(ds.sweep.values[k])}" if ds.sweep.size > 1 else f"{t:g} N m"
                yk = d.rms_dte.values[k] * 1e6
                ax.plot(speeds, yk, style, color=color, lw=1.2, label=lab)
                _band(ax, speeds, yk, d.rms_dte_error.values[k] * 1e6 if "rms_dte_error" in d else None, color)
                if "response_periods" in d:  # not periodic within the limit: the last period's statistics
                    off = d.response_periods.values[k] == 0
                    ax.plot(speeds[off], yk[off], "x", color=color, ms=4, mew=0.8)
                bx.plot(speeds, d.contact_loss_fraction.values[k], style, color=color, lw=1.0)
            y = d.rms_dte.values[0] * 1e6
        else:
            y = d.rms_dte.values * 1e6
            ax.plot(speeds, y, color=color, lw=1.2, label=f"{t:g} N m")
            _band(ax, speeds, y, d.rms_dte_error.values * 1e6 if "rms_dte_error" in d else None, color)
            bx.plot(speeds, d.contact_loss_fraction.values, color=color, lw=1.0)
        if "resonance_speed" in d:
            pred = d.resonance_speed.values.ravel()
            share = d.crossing_mesh_energy.values.ravel()
            ok = np.isfinite(pred)
            strong = ok & (share >= STRONG)
            ax.plot(pred[strong], np.interp(pred[strong], speeds, y), "v", color=color, ms=7, mec="k", mew=0.5)
            weak = ok & ~strong
            ax.plot(pred[weak], np.interp(pred[weak], speeds, y), "|", color=color, ms=7, mew=1.2)
    if "rms_dte_error" in ds:
        ax.fill_between([], [], [], color="grey", alpha=0.25, lw=0, label="± estimated numerical error")
    if "response_periods" in ds and bool((ds.response_periods == 0).any()):
        ax.plot([], [], "x", color="grey", ms=4, label="not periodic (last period shown)")
    if "resonance_speed" in ds:
        ax.plot([], [], "v", color="grey", mec="k", mew=0.5, ms=7,
                label=f"predicted resonance, mesh share >= {STRONG:g}")
        ax.plot([], [], "|", color="grey", ms=7, mew=1.2,
                label=f"predicted, share {ds.attrs.get('mesh_energy_threshold', 0):g}..{STRONG:g}")
    ax.set_ylabel("RMS of DTE [µm]")
    title = "RMS dynamic transmission error (contact normal) against pinion speed"
    ax.set_title(f"{title}\n{ds.attrs.get('case', '')}, {ds.attrs.get('error_set', '')} errors, "
                 f"{ds.attrs.get('mesh_model', 'linear')} mesh" + (" (solid: up-sweep, dashed: down)" if nonlinear
                                                                   else ""), fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    bx.set_ylabel("contact loss\n[fraction of period]")
    bx.set_xlabel("pinion speed [r/min]")
    bx.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _band(ax, x, y, err, color):
    """A light band y ± err (the estimated numerical error); nothing without an estimate."""
    if err is not None:
        e = np.nan_to_num(err, nan=0.0)
        ax.fill_between(x, y - e, y + e, color=color, alpha=0.25, lw=0)


def interference_figure(ds):
    """Natural frequencies against pinion speed (each torque's k̄) and the order lines h·f_m, crossings with
    the mesh-driven modes labelled with their speed."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(9, 6.5))
    speeds = np.array([0.0, float(ds.speed.values[-1]) * 1.05])
    z1 = float(ds.attrs["pinion_teeth"])
    orders = ds.harmonic.values
    fmax = 4.2 * z1 * speeds[-1] / 60
    colors = _colors(ds.torque.size)
    label_torques = {float(ds.torque.values[0]), float(ds.torque.values[-1])}
    threshold = ds.attrs.get("mesh_energy_threshold", 0.0)
    grid = ds.campbell_speed.values
    top = 0.0
    for color, t in zip(colors, ds.torque.values):
        d = ds.sel(torque=t)
        f = d.campbell_frequency.values  # (speed, branch)
        share = d.campbell_mesh_energy.values
        for k in range(f.shape[1]):
            mx = float(np.max(share[:, k]))
            if mx < threshold:
                continue
            ax.plot(grid, f[:, k], color=color, lw=1.4 if mx >= STRONG else 0.6, alpha=0.9)
        cross = d.resonance_speed.values  # (harmonic, branch)
        cshare = d.crossing_mesh_energy.values
        for hi, h in enumerate(orders):
            for k in range(cross.shape[1]):
                s = cross[hi, k]
                if np.isfinite(s):
                    fk = h * z1 * s / 60
                    top = max(top, fk)
                    strong = cshare[hi, k] >= STRONG
                    ax.plot(s, fk, "o", color=color, ms=5 if strong else 3, mec="k", mew=0.4)
                    if strong and float(t) in label_torques:
                        ax.annotate(f"{s:.0f}", (s, fk), fontsize=7, xytext=(3, -9), textcoords="offset points")
        ax.plot([], [], color=color, lw=1.4, label=f"{t:g} N m (k̄ = {float(d.mean_mesh_stiffness) / 1e6:.0f} N/µm)")
    fmax = 1.15 * top if top > 0 else fmax
    for h in orders:
        integer = abs(h - round(h)) < 1e-9
        ax.plot(speeds, h * z1 * speeds / 60, color="k" if integer else "0.55", lw=0.9 if integer else 0.6,
                ls="-" if integer else "--")
        x = min(speeds[-1], fmax * 60 / (h * z1))
        ax.annotate(f"{h:g}·f_m", (x, h * z1 * x / 60), fontsize=7, ha="right", va="bottom")
    ax.axvspan(ds.speed.values[0], ds.speed.values[-1], color="0.9", zorder=-1)
    ax.set_xlim(speeds)
    ax.set_ylim(0, fmax)
    ax.set_xlabel("pinion speed [r/min]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("Interference diagram: natural frequencies of the rotating system (branches with mesh "
                 f"strain-energy share >= {threshold:g}; thick >= {STRONG:g})\nand orders h·f_m; crossings in the "
                 "swept range marked, main ones labelled in r/min for the lightest and heaviest torque", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig


def figures(ds):
    """[(file name, Figure)] for a sweep Dataset."""
    out = [("sweep_rms_dte.png", rms_dte_figure(ds))]
    if "natural_frequency" in ds:
        out.append(("interference.png", interference_figure(ds)))
    return out
