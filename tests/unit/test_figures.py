"""Points 10 and 12 of issue #11: what the figures show, and that they stay cheap."""
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from helixdyn import load_case, run_ltca  # noqa: E402
from helixdyn.figures import contact_pattern as pattern  # noqa: E402
from helixdyn.figures import ltca as plots  # noqa: E402
from helixdyn.figures.system import plot_mode_shapes  # noqa: E402
from helixdyn.pipeline import system_model  # noqa: E402


@pytest.fixture(scope="module")
def ds():
    return run_ltca(load_case("yuan2018"), torques=[100, 500, 2500], positions_per_mesh=8, points_per_line=12)


def test_separation_map_is_centred_on_zero(ds):
    fig = plots.plot_separation(ds)
    norm = fig.axes[0].collections[0].norm
    assert norm(0.0) == pytest.approx(0.5)  # the neutral colour of the diverging map is eps = 0
    plt.close(fig)


@pytest.mark.parametrize("variable", ["mesh_stiffness", "lste", "lcme"])
def test_legend_is_outside_the_curves(ds, variable):
    fig = plots.plot_curves(ds, variable)
    fig.canvas.draw()
    ax = fig.axes[0]
    legend = ax.get_legend().get_window_extent()
    assert legend.x0 >= ax.get_window_extent().x1  # right of the axes: it covers no curve
    assert legend.x1 <= fig.bbox.x1  # and inside the figure (not cut off)
    assert ax.get_xlabel() == "Pinion angle [deg]"
    plt.close(fig)


def test_contact_pattern_panels_share_one_colour_scale(ds):
    fig = pattern.plot_contact_pattern(ds)
    panels = [a for a in fig.axes if a.get_title().endswith("N·m")]
    meshes = [c for a in panels for c in a.collections]
    assert len(panels) == 3 and len(meshes) == 3
    assert len({m.get_clim() for m in meshes}) == 1
    peak = float(np.nanmax(ds.load_intensity.values)) * 1e-3
    assert meshes[0].get_clim() == pytest.approx((0.0, peak), rel=0.05)  # the scale spans the largest peak
    assert sum("one scale for all panels" in a.get_ylabel() for a in fig.axes) == 1  # one colour bar, said so
    plt.close(fig)


def test_mode_shapes_have_labels_and_title():
    res = __import__("helixdyn.system", fromlist=["solve_modes"]).solve_modes(
        system_model(load_case("textbook_spur_rotor")), 4)
    fig = plot_mode_shapes(res)
    assert fig._suptitle is not None and "Mode shapes" in fig._suptitle.get_text()
    assert all(a.get_ylabel() for a in np.asarray(fig.axes).reshape(-1, 2)[:, 0])
    plt.close(fig)


def test_no_more_points_than_pixel_columns():
    x = np.linspace(0, 1, 100_000)
    y = np.sin(40 * x) + 0.01 * np.cos(5000 * x)
    xr, yr = plots.envelope(x, y, 800)
    assert xr.size <= 1600 and np.all(np.diff(xr) >= 0)
    assert yr.max() == y.max() and yr.min() == y.min()  # the extremes survive
    assert plots.envelope(x[:50], y[:50], 800)[0].size == 50


def test_progress_uses_tqdm_on_a_terminal(monkeypatch, capsys):
    import sys

    from helixdyn.commands import progress
    created = []

    class FakeTqdm:
        def __init__(self, **kw):
            created.append(kw)
            self.n, self.total = 0, kw["total"]

        def update(self, k):
            self.n += k

        def set_postfix_str(self, *a, **k):
            pass

        def close(self):
            pass

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    monkeypatch.setitem(sys.modules, "tqdm", type(sys)("tqdm"))
    sys.modules["tqdm"].tqdm = FakeTqdm
    with progress.progress_bar("ltca", unit="position") as bar:
        for i in range(5):
            bar(i + 1, 5)
    assert created and created[0]["total"] == 5 and created[0]["desc"] == "ltca"


def test_a_long_cycle_overlays_its_mesh_periods_not_a_solid_block():
    """k_m of the 31/67 pair over 30 mesh periods: beyond `BANDED_PERIODS` mesh periods the periods are overlaid
    on one (the median over the periods at each position, the 5-95 % band around it), and below each period's
    mean along the cycle (one point per period)."""
    case = load_case("automotive").with_settings(system_deflection=False)
    long = run_ltca(case, torques=[300], positions_per_mesh=4, points_per_line=8, cycle=30)
    assert long.attrs["mesh_periods"] > plots.BANDED_PERIODS
    fig = plots.plot_curves(long, "mesh_stiffness")
    top, below = fig.axes[:2]
    k = long.mesh_stiffness.sel(torque=300).values.reshape(30, -1) * 1e-6
    (line,) = top.get_lines()
    assert line.get_ydata() == pytest.approx(np.median(k, axis=0))  # one mesh period: 4 positions
    band = top.collections[0].get_paths()[0].vertices[:, 1]
    assert band.max() == pytest.approx(np.quantile(k, 0.95, axis=0).max())
    assert band.min() == pytest.approx(np.quantile(k, 0.05, axis=0).min())
    (mean,) = below.get_lines()
    assert mean.get_ydata() == pytest.approx(k.mean(axis=1))  # 30 periods, 30 points
    plt.close(fig)
    short = plots.plot_curves(run_ltca(case, torques=[300], positions_per_mesh=4, points_per_line=8, cycle=2),
                              "mesh_stiffness")
    assert not short.axes[0].collections and len(short.axes) == 1  # a short cycle: the curve itself
    plt.close(short)
    # the pictures of a banded cycle: each variable's own figure, drawn whole
    variables = ["mesh_stiffness", "lcme"]
    open_before = plt.get_fignums()  # figures another test of this process left open are not this test's
    pictures = [p.copy() for p in plots.curve_pictures(long, variables, dpi=100)]
    for variable, picture in zip(variables, pictures, strict=True):
        own = plots.plot_curves(long, variable)
        own.set_dpi(100)
        own.canvas.draw()
        assert np.array_equal(picture, np.asarray(own.canvas.buffer_rgba())), variable
        plt.close(own)
    assert plt.get_fignums() == open_before  # curve_pictures leaves no figure open


def test_contact_pattern_light_load_is_light():
    """Light load maps to a light colour (not black), so a light-load panel on the common scale is readable."""
    fig = pattern.plot_contact_pattern(run_ltca(load_case("yuan2018"), torques=[100], positions_per_mesh=8,
                                              points_per_line=12))
    mesh = fig.axes[0].collections[0]
    low = np.asarray(mesh.cmap(0.05)[:3])
    assert low.mean() > 0.8  # near white at 5 % of the scale
    plt.close(fig)


@pytest.mark.parametrize("torque", [None, [100, 500, 2500, 100, 500]], ids=["one row", "two rows"])
def test_contact_pattern_picture_is_the_pixels_of_its_figure(ds, torque):
    """`contact_pattern_picture` draws one panel axes at each panel's place in turn: pixel for pixel the figure
    of `plot_contact_pattern` (ticks and labels on the outer panels only, one row or two with an empty place)."""
    fig = pattern.plot_contact_pattern(ds, torque)
    fig.set_dpi(100)
    fig.canvas.draw()
    own = np.asarray(fig.canvas.buffer_rgba()).copy()
    plt.close(fig)
    picture = pattern.contact_pattern_picture(ds, torque, dpi=100)
    assert picture.shape == own.shape and np.array_equal(picture, own)
    inner = [a for a in fig.axes[:-1] if not a.get_xticks().size]  # the panels with a panel below them
    assert len(inner) == (0 if torque is None else 1)


def test_curve_figures_redraw_one_figure_into_the_same_pictures_as_their_own_figures(ds):
    """`curve_figures` replaces the curves, label and title on one figure: each picture is pixel for pixel the
    one `plot_curves` draws on a figure of its own (limits, ticks and legend included)."""
    variables = ["mesh_stiffness", "lste", "lcme"]

    def pixels(fig):
        fig.canvas.draw()
        return np.asarray(fig.canvas.buffer_rgba()).copy()

    shared = [pixels(fig) for fig in plots.curve_figures(ds, variables)]
    for variable, picture in zip(variables, shared, strict=True):
        own = plots.plot_curves(ds, variable)
        assert np.array_equal(picture, pixels(own)), variable
        plt.close(own)
    assert not np.array_equal(shared[0], shared[1])  # the figure did change between the variables
    plt.close("all")


def test_a_png_file_holds_the_pixels_of_savefig(ds, tmp_path):
    """`figures.png.save_png`: a PNG file (read back by Pillow) with the RGB pixels that matplotlib's own
    ``savefig`` writes for the same figure (opaque) and of about its size."""
    from PIL import Image

    from helixdyn.figures.png import save_png
    from helixdyn.figures.style import style

    with style():
        fig = pattern.plot_contact_pattern(ds)
        fig.savefig(tmp_path / "savefig.png", dpi=110, pil_kwargs={"compress_level": 1})
        save_png(fig, tmp_path / "own.png", 110)
    plt.close(fig)
    theirs = np.asarray(Image.open(tmp_path / "savefig.png"))
    with Image.open(tmp_path / "own.png") as image:
        assert image.mode == "RGB" and image.format == "PNG"
        ours = np.asarray(image)
    assert (theirs[..., 3] == 255).all()  # savefig's file is opaque: its RGB is the whole picture
    assert np.array_equal(ours, theirs[..., :3])
    assert 0.7 < (tmp_path / "own.png").stat().st_size / (tmp_path / "savefig.png").stat().st_size < 1.3


def test_encode_png_keep_every_pixel_of_a_random_image():
    """The "Up" filter wraps modulo 256: random bytes (the worst case for it) come back exactly."""
    import io

    from PIL import Image

    from helixdyn.figures.png import encode_png

    rgb = np.random.default_rng(3).integers(0, 256, size=(37, 53, 3), dtype=np.uint8)
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(encode_png(rgb)))), rgb)
    with pytest.raises(ValueError, match="rgb"):
        encode_png(rgb.astype(float))


def test_curve_pictures_are_the_pixels_of_each_variables_own_figure(ds):
    """`curve_pictures` draws the x axis, the legend and the backgrounds once and only the rest again: each
    picture is pixel for pixel the `plot_curves` figure of its variable drawn whole."""
    from helixdyn.figures.style import style

    variables = ["mesh_stiffness", "lste", "lcme"]
    open_before = plt.get_fignums()  # figures another test of this process left open are not this test's
    with style():  # the commands' style (a y axis of its own width per variable)
        pictures = [p.copy() for p in plots.curve_pictures(ds, variables, dpi=110)]
        for variable, picture in zip(variables, pictures, strict=True):
            own = plots.plot_curves(ds, variable)
            own.canvas.draw()
            assert np.array_equal(picture, np.asarray(own.canvas.buffer_rgba())), variable
            plt.close(own)
    assert not np.array_equal(pictures[0], pictures[2])
    assert plt.get_fignums() == open_before  # the generator closed its figure
