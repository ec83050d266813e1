"""docs/measurement.md holds what docs/make_measurement_figures.py writes: the format reference (from the schema),
the worked example's tables and the round-trip numbers; its figures exist and the conventions figure draws."""
import importlib.util
from pathlib import Path

DOCS = Path(__file__).resolve().parents[2] / "docs"


def _script():
    spec = importlib.util.spec_from_file_location("make_measurement_figures", DOCS / "make_measurement_figures.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_document_holds_the_generated_parts(both):
    script = _script()
    text = (DOCS / "measurement.md").read_text(encoding="utf-8")
    assert script.TORQUES == (300.0, 2500.0)
    assert text == script.fill(text, script.generated(both)), "regenerate: python docs/make_measurement_figures.py"


def test_the_figures_exist_and_the_conventions_draw(case):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from helixdyn.figures.measurement import plot_conventions
    text = (DOCS / "measurement.md").read_text(encoding="utf-8")
    for name in ("measurement-conventions.png", "measurement-inspection.png"):
        assert f"figures/{name}" in text and (DOCS / "figures" / name).stat().st_size > 20_000
    fig = plot_conventions(case.pair)
    assert len(fig.axes) == 3
    plt.close(fig)
