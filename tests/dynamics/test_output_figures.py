"""Paper-style figures (Figs 14-17): one DTE and one bearing-1 y acceleration figure per torque, axes with
quantities and units, the largest lines labelled by order."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from helixdyn.dynamics.run import run_dynamics  # noqa: E402
from helixdyn.figures.dynamics import acceleration_figure, dte_figure, figures  # noqa: E402


@pytest.fixture(scope="module")
def ds(case, ltca_long):
    return run_dynamics(case, 5000.0, [300.0, 2500.0], ltca=ltca_long, stability=False)


def test_one_dte_and_one_acceleration_figure_per_torque(ds):
    made = list(figures(ds))
    names = [n for n, _ in made]
    assert names == ["dte_300Nm.png", "bearing1_y_acceleration_300Nm.png", "dte_2500Nm.png",
                     "bearing1_y_acceleration_2500Nm.png"]
    for _, fig in made:
        plt.close(fig)


def test_dte_figure_readable_alone(ds):
    fig = dte_figure(ds, 300.0)
    axes = fig.axes
    assert len(axes) == 3  # time, spectrum, detail above f_m/2 (the shaft line dwarfs the mesh lines)
    assert "[µm]" in axes[0].get_ylabel() and "[ms]" in axes[0].get_xlabel() and "revolution" in axes[0].get_xlabel()
    assert "[µm]" in axes[1].get_ylabel() and "Frequency [Hz]" in axes[2].get_xlabel()
    title = fig._suptitle.get_text()
    assert "300 N·m" in title and "5000 r/min" in title and "errors: long" in title
    texts = [t.get_text() for ax in axes[1:] for t in ax.texts]
    assert any(t.startswith("f_r1 (= f_r2): 17") for t in texts)
    assert any(t.startswith("f_m+f_r1") for t in texts) and any(t.startswith("f_m: ") for t in texts)
    # one revolution on the time axis
    assert axes[0].get_xlim()[1] == pytest.approx(12.0, rel=0.01)
    plt.close(fig)


def test_acceleration_figure_readable_alone(ds):
    fig = acceleration_figure(ds, 2500.0)
    axes = fig.axes
    assert len(axes) == 2  # no line below f_m/2 dominates: no detail panel
    assert "[m/s²]" in axes[0].get_ylabel() and "[m/s²]" in axes[1].get_ylabel()
    assert "bearing1 in y" in fig._suptitle.get_text()
    texts = [t.get_text() for t in axes[1].texts]
    assert any(t.startswith("4f_m: ") for t in texts) and len(texts) == 6
    plt.close(fig)
