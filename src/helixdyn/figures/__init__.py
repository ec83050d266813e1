"""The figures of helixdyn, one module per kind of result, drawn in one style (`figures.style.STYLE`).

- `ltca` — TVMS, LSTE, LCME curves, contact pattern, face load, separation;
- `dynamics` — the Figs. 14–17 layout (DTE, mesh force, bearing accelerations, spectra);
- `sweep` — the RMS-versus-speed resonance map (paper Fig. 8);
- `system` — the layout sketch, the interference diagram, the mode shapes;
- `tolerance`, `design`, `measurement` — the tolerance study, the design search, the inspection charts.

Results' ``.plot()`` methods hand off to these; matplotlib is imported on first use with the user's backend.
"""
