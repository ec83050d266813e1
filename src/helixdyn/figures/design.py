"""Figures of a design run: the Harris map, the objective/constraint trade-off with its Pareto front, and the
sensitivities at the best design."""
from __future__ import annotations

import numpy as np

from ..design.metrics import QUANTITIES, pareto_front


def _plt():
    import matplotlib.pyplot as plt
    return plt


def plot_harris(result):
    """PPTE against torque (the Harris map) of the baseline, the best design and a few candidates, with each
    one's design load (smallest PPTE) and the spectrum's torques."""
    plt = _plt()
    ds = result.dataset
    fig, ax = plt.subplots(figsize=(7.5, 4.4))
    t = ds.map_torque.values
    others = iter(["C0", "C2", "C4", "C1", "C5", "C6"])
    for k, label in enumerate(ds.shown.values):
        style = {"baseline": ("k", "--", 2.0), "best": ("C3", "-", 2.4)}.get(str(label)) or (next(others), "-", 1.2)
        ppte = ds.map_ppte.values[k] * 1e6
        ax.plot(t, ppte, color=style[0], ls=style[1], lw=style[2], label=str(label))
        load = float(ds.design_load.values[k])
        if np.isfinite(load):
            ax.plot([load], [float(ds.design_load_ppte.values[k]) * 1e6], "o", color=style[0], ms=5)
    for torque in ds.torque.values:
        ax.axvline(float(torque), color="0.8", lw=0.8, zorder=0)
    ax.set_xlabel("output torque [N·m] (grey: the load spectrum)")
    ax.set_ylabel("peak-to-peak LSTE [µm]")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.set_title(f"Harris map: PPTE against torque (dots: design loads)\n{ds.attrs.get('case', '')}", fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return fig


def plot_tradeoff(result):
    """The objective against each limited quantity (and the second objective), every candidate, the feasible
    ones coloured, the limit, the best design and the Pareto front of the feasible candidates."""
    plt = _plt()
    ds = result.dataset
    name = ds.attrs["objective_name"]
    _, f, unit, _ = QUANTITIES[name]
    others = [(k[len("limit_"):], ds[k].values) for k in ds.data_vars if k.startswith("limit_")]
    if "second" in ds:
        others.append((ds.attrs["second_objective_name"], ds.second.values))
    if not others:
        others = [("face_load_factor", ds.face_load_factor.values[:, 0].max(axis=1))]
    fig, axes = plt.subplots(1, len(others), figsize=(4.2 * len(others), 3.8), squeeze=False)
    y = ds.objective.values * f
    feasible = result.feasible
    for ax, (q, values) in zip(axes[0], others):
        _, fq, uq, _ = QUANTITIES[q]
        x = values * fq
        ax.scatter(x[~feasible], y[~feasible], s=8, color="0.7", label="infeasible")
        ax.scatter(x[feasible], y[feasible], s=10, color="C0", label="feasible")
        idx = np.flatnonzero(feasible)
        if idx.size:
            front = idx[pareto_front(x[idx], y[idx])]
            ax.plot(x[front], y[front], "-", color="C1", lw=1.4, label="Pareto front")
        b = result.best_index
        ax.plot([x[b]], [y[b]], "*", color="C3", ms=12, label="best")
        limit = ds.attrs.get(f"limit_{q}")
        if limit is not None:
            ax.axvline(limit * fq, color="C3", ls=":", lw=1.2, label="limit")
        ax.set_xlabel(f"{q} [{uq}]")
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel(f"objective: {name} [{unit}]")
    axes[0, -1].legend(fontsize=7, loc="best")
    fig.suptitle("Objective against the limited quantities over every candidate", fontsize=10)
    fig.tight_layout()
    return fig


def plot_sensitivity(result):
    """The objective at the best design and at ± a step (5 % of the range) of each variable."""
    plt = _plt()
    ds = result.dataset
    name = ds.attrs["objective_name"]
    _, f, unit, _ = QUANTITIES[name]
    labels = result._labels()
    best = result.best_objective * f
    fig, ax = plt.subplots(figsize=(6.5, 0.6 + 0.55 * len(labels)))
    for k in range(len(labels)):
        lo, hi = ds.sensitivity_objective.values[k] * f
        ax.plot([lo, best, hi], [k, k, k], "-", color="0.6")
        ax.plot([lo], [k], "<", color="C0")
        ax.plot([hi], [k], ">", color="C3")
    ax.axvline(best, color="k", lw=0.8)
    ax.set_yticks(range(len(labels)), labels, fontsize=8)
    ax.set_xlabel(f"objective {name} [{unit}] (◀ variable − 5 % of its range, ▶ + 5 %)")
    ax.grid(alpha=0.3, axis="x")
    ax.set_title("Sensitivity at the best design", fontsize=10)
    fig.tight_layout()
    return fig


def plot_robust(result):
    """Robust mode: the objective of the robust and of the nominal optimum on each fresh draw (histograms, the
    robust statistic of each marked)."""
    from ..errors import InputError
    plt = _plt()
    ds = result.dataset
    if "validation_objective" not in ds:
        raise InputError("kind", "the robust figure needs a robust design ([design.robust])")
    name = ds.attrs["objective_name"]
    _, f, unit, _ = QUANTITIES[name]
    values = ds.validation_objective.values * f
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    bins = np.linspace(np.nanmin(values), np.nanmax(values), 25)
    for k, (label, key, color) in enumerate((("robust optimum", "robust", "C3"), ("nominal optimum", "nominal",
                                                                                   "C0"))):
        ax.hist(values[k], bins=bins, alpha=0.5, color=color, label=label)
        ax.axvline(ds.attrs[f"validation_{key}"] * f, color=color, lw=2)
    stat = "mean" if ds.attrs["robust_statistic"] == "mean" else f"{100 * ds.attrs['robust_quantile']:g} % quantile"
    ax.set_xlabel(f"{name} over the load spectrum [{unit}] (lines: the {stat})")
    ax.set_ylabel("fresh draws")
    ax.set_title(f"Robust against nominal optimum on {ds.attrs['validation_draws']} fresh draws", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


__all__ = ["plot_harris", "plot_tradeoff", "plot_sensitivity", "plot_robust"]
