"""Figure of a Monte Carlo tolerance study: an output against each drawn feature."""
from __future__ import annotations

import numpy as np


def _plt():
    import matplotlib.pyplot as plt
    return plt


_DISPLAY = {"m": (1e6, "µm"), "N/m": (1e-6, "N/µm")}


def plot_tolerance_study(study, output: str = "lste_peak_to_peak", torque=None, speed=None):
    """A tolerance study's `output` at one torque (and speed, for a dynamic output): histogram of the samples
    with the error-free value and the 5/50/95 % quantiles, and the first-order variance share of each drawn
    value.

    Parameters
    ----------
    study : helixdyn.tolerance.result.ToleranceStudy
        The result.
    output : str
        One of its outputs (``study.outputs``).
    torque : float, optional
        Torque [N m] (default: the first).
    speed : float, optional
        Pinion speed [r/min] of a dynamic output (default: the first).

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _plt()
    ds = study.dataset
    values, free, target = study.values(output, torque, speed)
    t = float(ds.torque.values[0] if torque is None else torque)
    units = ds[output].attrs["units"]
    factor, label = _DISPLAY.get(units, (1.0, units))
    x = values * factor
    ref = free * factor
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10.0, 3.8), gridspec_kw={"width_ratios": [1.3, 1.0]})
    ax.hist(x, bins=max(5, min(40, x.size // 4)), color="#4c72b0", alpha=0.85)
    ax.axvline(ref, color="black", ls="--", lw=1.2, label=f"error-free {ref:.3g}")
    for q, ls in ((0.05, ":"), (0.5, "-"), (0.95, ":")):
        v = float(np.quantile(x, q))
        ax.axvline(v, color="#c44e52", ls=ls, lw=1.0, label=f"{100 * q:g} % {v:.3g}")
    ax.set_xlabel(f"{ds[output].attrs['long_name']} [{label}]", fontsize=8)
    ax.set_ylabel("samples")
    ax.legend(fontsize=7)
    try:
        share = study.sensitivity().sel(output=target, torque=t)
        order = np.argsort(share.values)
        names = [study.feature_label(str(share.input.values[i])) for i in order]
        bx.barh(names, share.values[order], color="#55a868")
        bx.set_xlim(0, 1)
        bx.set_xlabel("share of the variance explained alone (first order)", fontsize=8)
        bx.tick_params(axis="y", labelsize=7)
    except Exception as exc:  # noqa: BLE001 - too few samples: say so in the panel
        bx.text(0.5, 0.5, str(exc), ha="center", va="center", wrap=True, fontsize=8)
        bx.set_axis_off()
    a = ds.attrs
    at = "" if target == output else f", {target.split(' at ', 1)[1].replace('rpm', 'r/min')}"
    fig.suptitle(f"Tolerance study, {a.get('case', '')}: {a['samples']} samples ({a['distribution']}, grades "
                 f"{a['pinion_grade']}/{a['wheel_grade']}), {t:g} N·m{at}", fontsize=10)
    fig.tight_layout()
    return fig
