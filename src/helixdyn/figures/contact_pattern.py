"""The contact pattern of an LTCA: the peak load intensity over the cycle on the pinion flank (roll distance ×
face), one panel per torque on one colour scale, as a matplotlib Figure (`plot_contact_pattern`) or as the same
picture drawn with one panel axes (`contact_pattern_picture`). Both draw from `pattern_arrays`, the plain
arrays of the dataset that the pattern shows: the command line takes them in its main process and its figure
worker draws them (`draw_pattern_picture`) without importing xarray.

matplotlib is imported on first use with whatever backend the user has.
"""
from __future__ import annotations

import numpy as np


def _plt():
    import matplotlib.pyplot as plt
    return plt


def plot_contact_pattern(ds, torque=None, variable: str = "load_intensity"):
    """Peak load intensity over the cycle on the pinion flank (roll distance × face), one panel per torque.

    Parameters
    ----------
    ds : xarray.Dataset
        An LTCA result.
    torque : float or sequence of float, optional
        Torques [N m] to show (default: all).
    variable : str
        ``load_intensity``, or ``load_intensity_uncoupled`` (a coupled LTCA's pattern without the system's
        deflection).

    Returns
    -------
    matplotlib.figure.Figure
    """
    arrays = pattern_arrays(ds, torque, variable)
    torques, pattern = _pattern(arrays)
    fig = _plt().figure(figsize=pattern["figsize"])
    fig.subplots_adjust(**pattern["margins"])
    rows, cols = pattern["grid"]
    # one axes per panel and none for the empty places of the grid; not shared: every panel has the same limits
    # and ticks anyway, and sharing costs a callback per change
    axes = [fig.add_subplot(rows, cols, k + 1) for k in range(len(torques))]
    for k, (ax, t) in enumerate(zip(axes, torques)):
        mesh = _pattern_panel(ax, k, t, pattern)
    _pattern_frame(fig, arrays["title"], mesh, [ax.get_position() for ax in axes])
    return fig


def contact_pattern_picture(ds, torque=None, variable: str = "load_intensity", dpi: float | None = None):
    """The picture of `plot_contact_pattern` drawn on an Agg canvas (an RGBA pixel array, height × width × 4) at
    `dpi` (default: the figure's) with a single panel axes drawn at each panel's place in turn: its ticks, spines
    and texts are built once instead of once per panel — the same pixels as `plot_contact_pattern`'s figure
    (tested) at about 0.6x its CPU time. The array is the canvas itself.

    Returns
    -------
    numpy.ndarray
    """
    return draw_pattern_picture(pattern_arrays(ds, torque, variable), dpi)


def pattern_arrays(ds, torque=None, variable: str = "load_intensity") -> dict:
    """What the contact pattern of `ds` is drawn from, as numpy arrays and plain values (no xarray): the torques
    [N m], the variable's values per torque (torque × the dims of ``pinion_roll``) [N/m], the pinion roll distance
    and face position of each contact point [m], the face width [m] and the title. Arguments as
    `plot_contact_pattern`'s."""
    torques = ds.torque.values if torque is None else np.atleast_1d(torque)
    roll = ds.pinion_roll
    values = ds[variable] if torque is None else ds[variable].sel(torque=torques)
    coupling = {"coupled": ", with the system's deflection"}.get(ds.attrs.get("system_deflection"), "")
    coupling = ", without the system's deflection" if variable.endswith("_uncoupled") else coupling
    title = (f"Contact pattern on the pinion flank: peak load intensity over the cycle (grey: never loaded)\n"
             f"{ds.attrs.get('case', '')}, errors: {ds.attrs.get('error_set', '')}{coupling}")
    return {"torque": np.asarray(torques), "values": values.transpose("torque", *roll.dims).values,
            "pinion_roll": roll.values, "face": ds.face.values, "face_width": float(ds.attrs["face_width_m"]),
            "title": title}


def draw_pattern_picture(arrays: dict, dpi: float | None = None):
    """`contact_pattern_picture` of the `pattern_arrays` `arrays` (an RGBA pixel array)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    torques, pattern = _pattern(arrays)
    fig = Figure(figsize=pattern["figsize"])
    fig.subplots_adjust(**pattern["margins"])
    rows, cols = pattern["grid"]
    grid = fig.add_gridspec(rows, cols)
    places = [grid[k].get_position(fig) for k in range(len(torques))]  # where add_subplot puts each panel
    ax = fig.add_axes(places[0])
    mesh = _pattern_panel(ax, 0, torques[0], pattern)
    _pattern_frame(fig, arrays["title"], mesh, places)
    if dpi is not None:
        fig.set_dpi(dpi)
    canvas = FigureCanvasAgg(fig)
    ax.set_animated(True)  # left out of canvas.draw(), which draws the title and the colour bar
    canvas.draw()
    renderer = canvas.get_renderer()
    for k, (t, place) in enumerate(zip(torques, places)):
        if k:
            mesh.remove()
            ax.set_position(place)
            mesh = _pattern_panel(ax, k, t, pattern)
        ax.draw(renderer)
    return np.asarray(canvas.buffer_rgba())


def _pattern(arrays: dict):
    """The torques of the contact pattern (`pattern_arrays`) and what its panels need: the binned images [N/mm]
    (roll × face), the cell edges [mm], the top of the colour scale, the fixed ticks, the grid, the figure size and
    margins."""
    torques = arrays["torque"]
    n = len(torques)
    cols = min(n, 4)
    rows = int(np.ceil(n / cols))
    roll = arrays["pinion_roll"] * 1e3  # (P, J, K)
    face = np.broadcast_to(arrays["face"][None, None, :] * 1e3, roll.shape)
    ok = np.isfinite(roll)
    # bin the flank into a regular roll × face grid and keep the peak intensity of each cell
    r_edges = np.linspace(np.nanmin(roll), np.nanmax(roll), 41)
    f_edges = np.concatenate([[0.0], 0.5 * (arrays["face"][1:] + arrays["face"][:-1]) * 1e3,
                              [arrays["face_width"] * 1e3]])
    ri = np.clip(np.digitize(roll[ok], r_edges) - 1, 0, r_edges.size - 2)
    fi = np.clip(np.digitize(face[ok], f_edges) - 1, 0, f_edges.size - 2)
    images = [_fill_between_samples(_binned_peak(values[ok] * 1e-3, ri, fi, (r_edges.size - 1, f_edges.size - 1)))
              for values in arrays["values"]]  # N/mm
    top = max([float(np.nanmax(i)) for i in images if np.isfinite(i).any()] or [1.0])
    from matplotlib.ticker import MaxNLocator
    ticks = [[v for v in MaxNLocator(5).tick_values(e[0], e[-1]) if e[0] <= v <= e[-1]] for e in (f_edges, r_edges)]
    margins = {"left": 0.07 if cols > 2 else 0.12, "right": 0.84, "bottom": 0.16 if rows == 1 else 0.09,
               "top": 0.80 if rows == 1 else 0.88, "wspace": 0.12, "hspace": 0.25}
    return torques, {"images": images, "edges": (f_edges, r_edges), "top": top, "ticks": ticks, "cmap": _LOAD_CMAP(),
                     "grid": (rows, cols), "figsize": (3.6 * cols, 2.9 * rows), "margins": margins}


def _pattern_panel(ax, k: int, t, pattern):
    """Draw panel `k` (torque `t`) of the contact pattern in `ax`; returns its QuadMesh."""
    from matplotlib.ticker import FixedLocator

    n, cols = len(pattern["images"]), pattern["grid"][1]
    # light load light, heavy load dark, never loaded grey: a light-load panel on the common scale stays
    # readable (a map starting in black blacked it out)
    mesh = ax.pcolormesh(*pattern["edges"], pattern["images"][k], cmap=pattern["cmap"], vmin=0, vmax=pattern["top"],
                         shading="flat")
    ax.set_title(f"{t:g} N·m", fontsize=9, y=1.0)
    ax.set_facecolor("#dde3ea")
    # the same fixed ticks (computed once) on the outer panels only: an inner panel has no tick objects to
    # build and draw (most of a panel's cost), its frame lines up with the labelled panels beside it
    bottom, left = k + cols >= n, k % cols == 0  # the lowest panel of its column, the first of its row
    ax.xaxis.set_major_locator(FixedLocator(pattern["ticks"][0] if bottom else []))
    ax.yaxis.set_major_locator(FixedLocator(pattern["ticks"][1] if left else []))
    ax.set_xlabel("face position [mm]" if bottom else "")
    ax.set_ylabel("pinion roll distance [mm]" if left else "")
    return mesh


def _pattern_frame(fig, title: str, mesh, places) -> None:
    """The contact pattern's colour bar (of `mesh`, beside the panels at `places`) and `title`."""
    cax = fig.add_axes((0.86, places[-1].y0, 0.015, places[0].y1 - places[-1].y0))
    fig.colorbar(mesh, cax=cax, label="peak load [N/mm]\n(one scale for all panels)")
    fig.suptitle(title, fontsize=10)


def _binned_peak(q, ri, fi, shape):
    """The largest of the samples `q` in each roll × face cell (row `ri`, column `fi`); NaN where none fell."""
    img = np.full(shape, -np.inf)
    np.maximum.at(img, (ri, fi), q)
    return np.where(np.isfinite(img), img, np.nan)


def _fill_between_samples(img):
    """Each face column's cells that no contact point fell in, between two that one did, interpolated along the
    roll (a coarse grid leaves such gaps between its contact lines: drawn empty they make a checkerboard);
    the never-loaded (zero) cells become NaN (drawn grey)."""
    out = img.copy()
    rows = np.arange(img.shape[0])
    for k in range(img.shape[1]):
        have = np.isfinite(img[:, k])
        if have.sum() >= 2:
            inside = (rows > rows[have][0]) & (rows < rows[have][-1]) & ~have
            out[inside, k] = np.interp(rows[inside], rows[have], img[have, k])
    return np.where(out > 0, out, np.nan)


def _LOAD_CMAP():  # noqa: N802 - a constant built on first use (matplotlib is imported lazily)
    """YlOrRd without its near-white end: the lightest load is a clear yellow on the grey of the unloaded flank."""
    from matplotlib.colors import ListedColormap
    return ListedColormap(_plt().get_cmap("YlOrRd")(np.linspace(0.12, 1.0, 256)), name="load")
