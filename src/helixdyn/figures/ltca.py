"""Figures of the LTCA: results in the layout of the paper (Figs. 5–7 and 11–13), the face load and the separation
(the contact pattern: `helixdyn.figures.contact_pattern`).

Every ``plot_*`` function takes the LTCA `xarray.Dataset` and returns a matplotlib Figure. Each draws from the
plain numpy arrays of the dataset that it shows (`curve_arrays`, `separation_arrays`, `face_load_arrays`): the
command line takes them in its main process and its figure worker draws them (`draw_curve_pictures`,
`draw_separation`, `draw_face_load`) without importing xarray.
matplotlib is imported on first use with whatever backend the user has; the command line chooses a
non-interactive one for itself.
"""
from __future__ import annotations

import numpy as np


def _plt():
    import matplotlib.pyplot as plt
    return plt


_VARS = {
    "mesh_stiffness": ("Mesh stiffness k_m [N/µm]", 1e-6, "TVMS"),
    "lste": ("LSTE ξ [µm]", 1e6, "LSTE"),
    "lcme": ("LCME e_m [µm]", 1e6, "LCME"),
}


def envelope(x, y, bins: int):
    """Reduce a curve to at most ``2 bins`` points keeping each bin's minimum and maximum (what a line drawn
    at `bins` pixel columns shows), so a hunting cycle of 40 000 positions draws as fast as one mesh period.

    Parameters
    ----------
    x, y : numpy.ndarray
        The curve, `x` increasing.
    bins : int
        Columns to keep (about the width of the plot in pixels).

    Returns
    -------
    tuple of numpy.ndarray
        The reduced curve (every extreme of `y` is kept).
    """
    n = x.size
    if n <= 2 * bins:
        return x, y
    edges = np.linspace(0, n, bins + 1).astype(int)
    idx = []
    for a, b in zip(edges[:-1], edges[1:]):
        seg = y[a:b]
        i, j = a + int(np.nanargmin(seg)), a + int(np.nanargmax(seg))
        idx.extend(sorted((i, j)))
    idx = np.asarray(idx)
    return x[idx], y[idx]


#: cycles longer than this many mesh periods draw their mesh periods overlaid (median and 5-95 % band)
BANDED_PERIODS = 24


def plot_curves(ds, variable: str, ax=None):
    """One curve per torque of `variable` versus pinion angle in degrees.

    A cycle of more than `BANDED_PERIODS` mesh periods (a hunting cycle) is drawn as its mesh periods overlaid
    on one: per torque the median over the periods and the band from the 5 % to the 95 % quantile at each
    position in the mesh period; below it (on a new figure) each period's mean along the cycle, the slow part
    that the tooth-to-tooth errors add.

    Parameters
    ----------
    ds : xarray.Dataset
        An LTCA result (`run_ltca`).
    variable : {"mesh_stiffness", "lste", "lcme"}
        What to plot (shown in N/µm or µm).
    ax : matplotlib.axes.Axes, optional
        Axes to draw in (default: a new figure, legend to the right of the curves).

    Returns
    -------
    matplotlib.figure.Figure
    """
    return _draw_curves(curve_arrays(ds, [variable]), variable, ax)


def curve_arrays(ds, variables=("mesh_stiffness", "lste", "lcme")) -> dict:
    """What `plot_curves` draws of each of `variables`, as numpy arrays and plain values (no xarray): the torques
    [N m], the pinion angles [rad], each variable's values (torque × pinion angle, its unit), the mesh periods and
    the case's and error set's names."""
    return {"torque": ds.torque.values, "pinion_angle": ds.pinion_angle.values,
            "values": {v: ds[v].transpose("torque", "pinion_angle").values for v in variables},
            "mesh_periods": int(ds.attrs.get("mesh_periods", 1)), "case": ds.attrs.get("case", ""),
            "error_set": ds.attrs.get("error_set", "")}


def _draw_curves(arrays: dict, variable: str, ax=None):
    """`plot_curves` of the `curve_arrays` `arrays`."""
    plt = _plt()
    label, scale, title = _VARS[variable]
    deg = np.degrees(arrays["pinion_angle"])
    periods = arrays["mesh_periods"]
    banded = _banded(arrays)
    fig = None
    if ax is None and banded:
        fig, (ax, slow) = plt.subplots(2, 1, figsize=(8.4, 5.6), gridspec_kw={"height_ratios": [2.2, 1.0]})
        fig.subplots_adjust(left=0.09, right=0.80, bottom=0.09, top=0.90, hspace=0.42)
    elif ax is None:
        fig, ax = plt.subplots(figsize=(8.4, 4.2))
        fig.subplots_adjust(left=0.09, right=0.80, bottom=0.13, top=0.89)
    cmap = plt.get_cmap("viridis")
    n = arrays["torque"].size
    columns = int(ax.figure.dpi * ax.figure.get_figwidth())  # never more points than pixel columns
    for i, (t, values) in enumerate(zip(arrays["torque"], arrays["values"][variable])):
        y = values * scale
        colour = cmap(0.9 * i / max(n - 1, 1))
        if banded:  # the mesh periods overlaid: median and 5-95 % band at each position in the period
            per = y.reshape(periods, -1)
            x = deg[:per.shape[1]] - deg[0]
            low, mid, high = np.nanquantile(per, (0.05, 0.5, 0.95), axis=0)
            ax.fill_between(x, low, high, color=colour, alpha=0.3, lw=0)
            ax.plot(x, mid, color=colour, lw=1.4, label=f"{t:g} N·m")
            if fig is not None:
                slow.plot(deg.reshape(periods, -1)[:, 0], per.mean(axis=1), color=colour, lw=0.9)
        else:
            x, y = envelope(deg, y, columns)
            ax.plot(x, y, color=colour, lw=1.3, label=f"{t:g} N·m")
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
    what = _what(arrays, title)
    if banded:
        ax.set_xlabel("pinion angle within the mesh period [deg]")
        ax.set_xlim(0, x[-1])
        ax.set_title(f"{what}\n{periods} mesh periods overlaid: median, band 5-95 % (normal direction)",
                     fontsize=10, y=1.0)
        if fig is not None:
            slow.set_xlabel("Pinion angle [deg]")
            slow.set_ylabel(f"mean per period\n[{label.split(' [')[-1]}")
            slow.set_title("each mesh period's mean over the cycle", fontsize=9, y=1.0)
            slow.set_xlim(deg[0], deg[-1])
            slow.grid(alpha=0.3)
    else:
        ax.set_xlabel("Pinion angle [deg]")
        ax.set_xlim(deg[0], deg[-1])
        ax.set_title(_cycle_title(what, periods), fontsize=10, y=1.0)
    if fig is not None:  # outside the axes: a legend never covers a curve
        ax.legend(fontsize=8, title="output torque", title_fontsize=8, loc="upper left",
                  bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    else:
        ax.legend(fontsize=8, ncol=2 if n > 4 else 1, title="output torque", loc="best")
    return fig if fig is not None else ax.figure


def curve_figures(ds, variables=("mesh_stiffness", "lste", "lcme")):
    """`plot_curves` of each of `variables` in turn (a generator), drawn on one figure: the axes, the legend and
    the layout are built once, and each next variable replaces the curves, the y label and the title (the same
    picture as its own `plot_curves` figure at about 0.6x the CPU time for three). A banded cycle
    (`BANDED_PERIODS`) gets a new figure per variable. Save each figure before asking for the next.

    Yields
    ------
    matplotlib.figure.Figure
    """
    return _draw_curve_figures(curve_arrays(ds, variables), variables)


def _draw_curve_figures(arrays: dict, variables):
    """`curve_figures` of the `curve_arrays` `arrays`."""
    fig = _draw_curves(arrays, variables[0])
    yield fig
    for variable in variables[1:]:
        if _banded(arrays):
            _plt().close(fig)
            fig = _draw_curves(arrays, variable)
        else:
            _replace_curves(fig.axes[0], arrays, variable)
        yield fig


def curve_pictures(ds, variables=("mesh_stiffness", "lste", "lcme"), dpi: float | None = None):
    """The pictures of `curve_figures` drawn on an Agg canvas (a generator of RGBA pixel arrays, height × width
    × 4) at `dpi` (default: the figure's): what stays from one variable to the next (the backgrounds, the x axis,
    the legend) is drawn once and copied, and only the y axis, the curves, the spines and the title are drawn
    again — the same pixels as each variable's own `plot_curves` figure (tested) in about 0.6x the drawing.
    A banded cycle (`BANDED_PERIODS`) draws each figure whole. Each array is the canvas itself: write it before
    asking for the next.

    Yields
    ------
    numpy.ndarray
    """
    return draw_curve_pictures(curve_arrays(ds, variables), variables, dpi)


def draw_curve_pictures(arrays: dict, variables=("mesh_stiffness", "lste", "lcme"), dpi: float | None = None):
    """`curve_pictures` of the `curve_arrays` `arrays` (a generator of RGBA pixel arrays)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    figures = _draw_curve_figures(arrays, variables)
    fig = next(figures)
    dpi = fig.dpi if dpi is None else dpi
    try:
        if _banded(arrays):  # a new figure per variable: nothing to keep
            while True:
                fig.set_dpi(dpi)
                canvas = FigureCanvasAgg(fig)
                canvas.draw()
                yield np.asarray(canvas.buffer_rgba())
                after = next(figures, None)
                if after is None:  # the last figure stays `fig`, closed below
                    return
                fig = after
        fig.set_dpi(dpi)
        canvas = FigureCanvasAgg(fig)
        ax = fig.axes[0]
        # what `_replace_curves` changes, in the order Axes.draw draws it (by z-order, stable); the rest is drawn
        # before it (the x axis has the y axis' z-order and comes first; the legend is outside the axes)
        changing = sorted([ax.yaxis, *ax.lines, *ax.spines.values(), ax.title], key=lambda a: a.get_zorder())
        for a in changing:
            a.set_animated(True)  # left out of canvas.draw(), which draws the background
        canvas.draw()
        background = canvas.copy_from_bbox(fig.bbox)
        renderer = canvas.get_renderer()
        while True:
            for a in changing:
                a.draw(renderer)
            yield np.asarray(canvas.buffer_rgba())
            if next(figures, None) is None:
                return
            canvas.restore_region(background)
    finally:
        figures.close()
        _plt().close(fig)


def _replace_curves(ax, arrays: dict, variable: str) -> None:
    """Redraw `plot_curves`' axes `ax` (not banded) with the curves, y label and title of `variable` (of the
    `curve_arrays` `arrays`)."""
    label, scale, title = _VARS[variable]
    deg = np.degrees(arrays["pinion_angle"])
    columns = int(ax.figure.dpi * ax.figure.get_figwidth())
    for line, values in zip(ax.lines, arrays["values"][variable]):  # one line per torque, in plot_curves' order
        line.set_data(*envelope(deg, values * scale, columns))
    ax.set_ylabel(label)
    ax.set_title(_cycle_title(_what(arrays, title), arrays["mesh_periods"]), fontsize=10, y=1.0)
    ax.relim()
    ax.autoscale_view(scalex=False)


def _banded(arrays: dict) -> bool:
    """Whether `plot_curves` draws the mesh periods of the `curve_arrays` `arrays` overlaid (more than
    `BANDED_PERIODS` of them)."""
    periods = arrays["mesh_periods"]
    return periods > BANDED_PERIODS and arrays["pinion_angle"].size % periods == 0


def _what(arrays: dict, title: str) -> str:
    return f"{title} — {arrays['case']}, errors: {arrays['error_set']}"


def _cycle_title(what: str, periods: int) -> str:
    return f"{what}\n({periods} mesh period{'s' if periods != 1 else ''}; normal direction)"


def plot_face_load(ds):
    """The cycle-averaged load per unit face width across the face, one curve per torque; a coupled LTCA's
    also without the system's deflection (dashed), with the face load factors in the legend.

    Parameters
    ----------
    ds : xarray.Dataset
        An LTCA result.

    Returns
    -------
    matplotlib.figure.Figure
    """
    return draw_face_load(face_load_arrays(ds))


#: the variables of `plot_face_load` per torque: always, and of a coupled LTCA also
FACE_LOAD = ("face_load", "face_load_factor")
FACE_LOAD_COUPLED = ("face_load_uncoupled", "face_load_factor_uncoupled", "system_misalignment")


def face_load_arrays(ds) -> dict:
    """What `plot_face_load` draws, as numpy arrays and plain values (no xarray): the face positions [m], the
    torques [N m], the face width [m], the names of the case and the error set, and the variables of `FACE_LOAD`
    (and of a coupled LTCA `FACE_LOAD_COUPLED`) with the torque first."""
    names = FACE_LOAD + (FACE_LOAD_COUPLED if "face_load_uncoupled" in ds else ())
    return {"face": ds.face.values, "torque": ds.torque.values, "face_width": float(ds.attrs["face_width_m"]),
            "case": ds.attrs.get("case", ""), "error_set": ds.attrs.get("error_set", ""),
            **{v: ds[v].transpose("torque", ...).values for v in names}}


def draw_face_load(arrays: dict):
    """`plot_face_load` of the `face_load_arrays` `arrays`."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(10.0, 4.2))
    fig.subplots_adjust(left=0.08, right=0.68, bottom=0.13, top=0.87)
    face = arrays["face"] * 1e3
    cmap = plt.get_cmap("viridis")
    n = arrays["torque"].size
    coupled = "face_load_uncoupled" in arrays
    for i, t in enumerate(arrays["torque"]):
        color = cmap(i / max(n - 1, 1))
        label = f"{t:g} N·m: K_Hβ {float(arrays['face_load_factor'][i]):.3f}"
        if coupled:
            label += (f" ({float(arrays['face_load_factor_uncoupled'][i]):.3f}), "
                      f"f {float(arrays['system_misalignment'][i]) * 1e6:.2f} µm")
            ax.plot(face, arrays["face_load_uncoupled"][i] * 1e-3, color=color, ls="--", lw=1.0)
        ax.plot(face, arrays["face_load"][i] * 1e-3, color=color, label=label)
    ax.set_xlabel("face position from face I [mm]")
    ax.set_ylabel("load per unit face width [N/mm]")
    ax.set_xlim(0, arrays["face_width"] * 1e3)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    what = "solid: with the system's deflection, dashed: without; f: its misalignment"
    ax.legend(fontsize=7.5, title="K_Hβ with (without) the deflection" if coupled else "K_Hβ: largest over mean",
              title_fontsize=7.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.set_title(f"Face load distribution (cycle average) — {arrays['case']}, errors: "
                 f"{arrays['error_set']}" + (f"\n{what}" if coupled else ""), fontsize=10, y=1.0)
    return fig


def plot_separation(ds):
    """The initial separation ε on the plane of action over the first mesh period (the paper's Fig. 4).

    Parameters
    ----------
    ds : xarray.Dataset
        An LTCA result.

    Returns
    -------
    matplotlib.figure.Figure
    """
    return draw_separation(separation_arrays(ds))


def separation_arrays(ds) -> dict:
    """What `plot_separation` draws, as numpy arrays and plain values (no xarray): over the first mesh period the
    initial separation [m] and the pinion roll distance from the start of contact [m] of each contact point
    (pinion angle × line × face), the face positions [m] and the error set's name."""
    n_mesh = int(round(ds.attrs["mesh_angle_rad"] / float(ds.pinion_angle[1] - ds.pinion_angle[0])))
    sub = ds.isel(pinion_angle=slice(0, max(n_mesh, 1)))
    return {"separation": sub.separation.values, "path": sub.pinion_roll.values - ds.attrs["pinion_roll_start_m"],
            "face": ds.face.values, "error_set": ds.attrs.get("error_set")}


def draw_separation(arrays: dict):
    """`plot_separation` of the `separation_arrays` `arrays`."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.2, 3.8))
    fig.subplots_adjust(left=0.1, right=0.98, bottom=0.14, top=0.9)
    path = arrays["path"] * 1e3
    face = np.broadcast_to(arrays["face"][None, None, :] * 1e3, path.shape)
    eps = arrays["separation"] * 1e6
    ok = np.isfinite(eps)
    from matplotlib.colors import TwoSlopeNorm

    low, high = (float(eps[ok].min()), float(eps[ok].max())) if ok.any() else (0.0, 0.0)
    tiny = 1e-9 + 1e-6 * max(abs(low), abs(high))
    norm = TwoSlopeNorm(vcenter=0.0, vmin=min(low, -tiny), vmax=max(high, tiny))  # white is ε = 0
    # filled dots without an outline (an outline stroked round each of ~2000 dots cost twice the fill), 3.45 pt
    # across: as much colour on the page as the former 2.45 pt dots with their 1.3 pt outline of the same colour
    sc = ax.scatter(face[ok], path[ok], c=eps[ok], s=3.45 ** 2, linewidths=0, cmap="coolwarm", norm=norm)
    fig.colorbar(sc, ax=ax, label="separation ε [µm] (normal; white = 0)")
    ax.set_xlabel("face position [mm]")
    ax.set_ylabel("path of contact [mm]")
    ax.set_title(f"Initial separation on the plane of action (one mesh period), errors: {arrays['error_set']}",
                 fontsize=10, y=1.0)
    return fig
