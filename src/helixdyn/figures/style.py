"""The one figure style of helixdyn: matplotlib rcParams for the commands and the ``helixdyn study`` report."""
from __future__ import annotations

#: The one figure style of helixdyn (commands and the ``helixdyn study`` report): matplotlib rcParams, applied
#: with `use_style` (the command line does it for the commands that draw figures).
STYLE = {
    "figure.dpi": 110, "savefig.dpi": 130, "figure.facecolor": "white", "savefig.facecolor": "white",
    "font.size": 9.5, "axes.titlesize": 10, "axes.labelsize": 9.5, "legend.fontsize": 8, "legend.title_fontsize": 8,
    "xtick.labelsize": 8.5, "ytick.labelsize": 8.5, "figure.titlesize": 10.5,
    "grid.alpha": 0.3, "grid.linewidth": 0.6, "axes.spines.top": False, "axes.spines.right": False,
    "lines.linewidth": 1.3, "legend.framealpha": 0.85, "image.cmap": "viridis",
    # glyphs unhinted: FreeType's hinting of every glyph laid out and drawn cost about a sixth of the CPU time of
    # the ltca command's figures; unhinted text is as readable, a little softer and about 2 % wider
    "text.hinting": "no_hinting",
}


def use_style() -> None:
    """Apply `STYLE` to matplotlib's rcParams (for programs; the library functions do not change rcParams)."""
    import matplotlib
    matplotlib.rcParams.update(STYLE)


def style():
    """Context manager drawing with `STYLE` and restoring the caller's rcParams afterwards."""
    import matplotlib
    return matplotlib.rc_context(STYLE)
