"""Issue #22 point 3: every figure of helixdyn.figures stays readable on three unlike cases — the paper's pair
(yuan2018, z 20/20 β 25°), a spur pair z 25/50 and the automotive pair z 31/67 over its hunting cycle — with no
two texts (tick labels, axis labels, titles, legends, annotations) overlapping and none outside the figure
(`conftest.text_problems`). The LTCA and sweep grids are coarse: the layout, not the numbers, is under test.
The hunting-cycle LTCA figures of the automotive pair (2077 mesh periods) run with -m slow."""
import numpy as np
import pytest
from conftest import CASES, SETTINGS, case_of, text_problems

from helixdyn import run_ltca
from helixdyn.figures import dynamics as dynamics_figures
from helixdyn.figures import ltca as ltca_figures
from helixdyn.figures import sweep as sweep_figures
from helixdyn.figures import system as system_figures
from helixdyn.figures.contact_pattern import plot_contact_pattern
from helixdyn.figures.measurement import plot_conventions
from helixdyn.figures.tolerance import plot_tolerance_study

LIGHT = {"positions_per_mesh": 6, "points_per_line": 8}


@pytest.fixture(scope="module", params=CASES)
def case(request):
    return request.param, case_of(request.param)


@pytest.fixture(scope="module")
def dynamics_ltca(case):
    """The coarse LTCA of the dynamics' error set (shared by the sweep and the operating points)."""
    name, c = case
    s = SETTINGS[name]
    return run_ltca(c, torques=s["torques"], errors=s["dynamics_errors"], **LIGHT)


@pytest.fixture(scope="module")
def sweep(case, dynamics_ltca):
    from helixdyn.dynamics.sweep import run_sweep
    name, c = case
    s = SETTINGS[name]
    return run_sweep(c, s["sweep"], s["torques"], errors=s["dynamics_errors"], ltca=dynamics_ltca)


def _ltca_figures(ds):
    out = [(f"curves {v}", ltca_figures.plot_curves(ds, v)) for v in ("mesh_stiffness", "lste", "lcme")]
    out += [("contact pattern", plot_contact_pattern(ds)), ("face load", ltca_figures.plot_face_load(ds)),
            ("separation", ltca_figures.plot_separation(ds))]
    return out


def test_ltca_figures_are_readable(case, dynamics_ltca, readable):
    name, c = case
    if name == "automotive":
        pytest.skip("the hunting cycle's LTCA figures: test_hunting_cycle_ltca_figures_are_readable (-m slow)")
    s = SETTINGS[name]
    ds = dynamics_ltca if s["errors"] == s["dynamics_errors"] else run_ltca(c, torques=s["torques"],
                                                                             errors=s["errors"], **LIGHT)
    for what, fig in _ltca_figures(ds):
        readable(fig, f"{name} {what}")


@pytest.mark.slow
def test_hunting_cycle_ltca_figures_are_readable(readable):
    c = case_of("automotive")
    ds = run_ltca(c, torques=[150.0, 400.0, 600.0], errors="grade6", positions_per_mesh=4, points_per_line=8)
    assert ds.attrs["mesh_periods"] == 2077
    for what, fig in _ltca_figures(ds):
        readable(fig, f"automotive {what}")


def test_sweep_figures_are_readable(case, sweep, readable):
    name, _ = case
    for file, fig in sweep_figures.figures(sweep):
        readable(fig, f"{name} {file}")


def test_resonance_marks_do_not_smother_the_map(case, sweep):
    """Fig. 8's predicted-resonance marks: no two of one torque closer than MARK_SPACING of the speed range,
    at most one per such interval, open (the curve shows through), and only in the swept range."""
    import matplotlib.pyplot as plt
    fig = sweep_figures.rms_dte_figure(sweep)
    lo, hi = float(sweep.speed[0]), float(sweep.speed[-1])
    marks = [line for line in fig.axes[0].lines if line.get_marker() in ("v", "|") and len(line.get_xdata())]
    assert marks, "no resonance marked"
    for line in marks:
        x = np.sort(np.asarray(line.get_xdata(), float))
        assert np.all(np.diff(x) >= sweep_figures.MARK_SPACING * (hi - lo) - 1e-9)
        assert x.min() >= lo and x.max() <= hi
        assert x.size <= 1 / sweep_figures.MARK_SPACING + 1
        if line.get_marker() == "v":
            assert line.get_markerfacecolor() == "none"
    plt.close(fig)


def test_system_figures_are_readable(case, sweep, dynamics_ltca, readable):
    from helixdyn.dynamics import resonance
    from helixdyn.pipeline import system_model
    from helixdyn.system import solve_modes
    name, c = case
    torque = SETTINGS[name]["torques"][-1]
    model = system_model(c, torque, ltca=dynamics_ltca)  # k̄ from the coarse LTCA, not the case's own grid
    readable(system_figures.layout_sketch(model, c.pair, f"System layout of {c.name}"), f"{name} layout")
    modes = solve_modes(model, 12)
    readable(system_figures.plot_mode_shapes(modes, sorted(int(i) for i in np.argsort(-modes.mesh_energy)[:3])),
             f"{name} mode shapes")
    s = SETTINGS[name]
    fig = system_figures.interference_diagram(sweep.natural_frequency.values, sweep.mesh_energy.values,
                                              sweep.torque.values, c.pair.pinion.teeth,
                                              (s["sweep"][0], s["sweep"][-1]),
                                              resonance.orders(int(sweep.attrs.get("excitation_mesh_periods", 1))),
                                              resonance.SHARE_THRESHOLD)
    readable(fig, f"{name} interference diagram")


def test_dynamics_figures_are_readable(case, dynamics_ltca, readable):
    from helixdyn.dynamics.run import run_dynamics
    name, c = case
    s = SETTINGS[name]
    ds = run_dynamics(c, s["speed"], s["torques"], errors=s["dynamics_errors"], ltca=dynamics_ltca,
                      error_estimate=False)
    for file, fig in dynamics_figures.figures(ds):
        readable(fig, f"{name} {file}")


def test_tolerance_figure_is_readable(case, readable):
    from helixdyn.contact.model import LtcaModel
    from helixdyn.tolerance import ToleranceModel, run_tolerance_study
    name, c = case
    tol = ToleranceModel.from_grades(c.pair, 6, vary=("profile_form", "helix_slope", "helix_form"))
    study = run_tolerance_study(c.pair, tol, [SETTINGS[name]["torques"][0]], 8, model=LtcaModel(**LIGHT))
    for output in ("lste_peak_to_peak", "face_load_factor"):
        readable(plot_tolerance_study(study, output), f"{name} tolerance {output}")


def test_measurement_conventions_are_readable(case, readable):
    name, c = case
    for gear in ("pinion", "wheel"):
        readable(plot_conventions(c.pair, gear), f"{name} conventions {gear}")


def test_the_check_finds_overlaps():
    """The check itself: two labels on one spot, a label under a legend and one outside the figure are found;
    the same texts apart are not."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot([0, 1], [0, 1], label="a curve with a long legend entry")
    ax.legend(loc="upper left")
    ax.annotate("first label", (0.5, 0.5))
    ax.annotate("second label", (0.5, 0.5))
    ax.annotate("under the legend", (0.02, 0.97), xycoords="axes fraction", va="top")
    ax.annotate("outside", (1.3, 0.5), xycoords="axes fraction")
    problems = text_problems(fig)
    assert any(p.startswith("overlap: 'first label'") for p in problems)
    assert any("under a legend: 'under the legend'" in p for p in problems)
    assert "outside the figure: 'outside'" in problems
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.annotate("first label", (0.1, 0.2))
    ax.annotate("second label", (0.5, 0.6))
    assert text_problems(fig) == []
    plt.close(fig)
