"""The figure worker of `helixdyn ltca` and `helixdyn modes` (`helixdyn.commands.render.FigureJobs`): the figures
of one batch are drawn by the worker and a forked copy of it, every file is written, and a failure in either
process reaches the command."""
import os
import subprocess
import sys

import pytest

from helixdyn.case import load_case
from helixdyn.commands.render import FigureJobs
from helixdyn.pipeline import run_ltca

pytestmark = pytest.mark.skipif(not hasattr(os, "fork") or (os.cpu_count() or 1) < 2,
                                reason="the split needs fork and two cores")


class Folder:
    def __init__(self, root):
        self.root = root

    def path(self, name):
        return self.root / name


@pytest.fixture(scope="module")
def ltca():
    ds = run_ltca(load_case("yuan2018"), torques=[500.0], errors="short", positions_per_mesh=4, points_per_line=8)
    return ds[["mesh_stiffness", "lste", "lcme"]]


def test_every_figure_of_a_batch_is_written_by_the_two_processes(tmp_path, ltca):
    names = [f"curve{i}.png" for i in range(5)]
    with FigureJobs(workers=1) as figures:
        for name in names:
            figures.submit(Folder(tmp_path), name, "ltca.plot_curves", ltca, "lste")
        figures.start()
        figures.wait()
    sizes = [(tmp_path / n).stat().st_size for n in names]
    assert min(sizes) > 10_000 and max(sizes) == min(sizes)  # the same figure five times, complete PNG files
    assert all((tmp_path / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for n in names)


def test_a_failed_figure_in_either_process_is_raised(tmp_path, ltca):
    """Every job but the first fails (a variable the dataset does not hold), so both processes meet one:
    `wait` raises with the message."""
    with FigureJobs(workers=1) as figures:
        for i in range(4):
            figures.submit(Folder(tmp_path), f"f{i}.png", "ltca.plot_curves", ltca,
                           "no_such_variable" if i else "lste")
        with pytest.raises(Exception, match="no_such_variable"):
            figures.wait()


@pytest.mark.parametrize("flags, field", [
    (["--out", "{file}"], "--out"),  # a file where the results folder should be
    (["--torque", "-5"], "--torque"),
    (["--cycle", "0"], "--cycle"),
    (["--errors", "no_such_set"], "errors"),
    (["--max-time", "1ms"], "--max-time"),  # the budget, checked from the run's span without the LTCA solver
])
def test_a_refused_ltca_starts_no_figure_worker(tmp_path, monkeypatch, capsys, flags, field):
    """Every input `helixdyn ltca` refuses is refused before the figure worker forks (a refused run waited for
    the worker's matplotlib import: 2.5 s against 1.8 s without figures), with the one-line error and exit 2."""
    from helixdyn import cli
    from helixdyn.commands import render

    started = []
    monkeypatch.setattr(render.FigureJobs, "__init__", lambda self, *a, **k: started.append(1) or None)
    blocker = tmp_path / "a file"
    blocker.write_text("not a folder")
    argv = ["ltca", *(f.format(file=blocker) for f in flags)] + ([] if "--out" in flags else ["--out", str(tmp_path)])
    assert cli.main(argv) == 2
    assert field in capsys.readouterr().err
    assert started == []
    assert [p.name for p in tmp_path.iterdir()] == ["a file"]  # nothing written either


FORK_PROBE = """
import pickle, sys
from helixdyn import cli
from helixdyn.commands import render
forked, payloads = [], []
init, submit = render.FigureJobs.__init__, render.FigureJobs.submit
def recorded_init(self, *args, **kwargs):
    forked.append("xarray" in sys.modules)
    init(self, *args, **kwargs)
def recorded_submit(self, out, name, plot, *args, **kwargs):
    payloads.append(pickle.dumps((args, kwargs)))
    submit(self, out, name, plot, *args, **kwargs)
render.FigureJobs.__init__, render.FigureJobs.submit = recorded_init, recorded_submit
code = cli.main(["ltca", "--torque", "500", "2500", "--positions", "4", "--points", "8", "--out", sys.argv[1]])
print(code, forked, len(payloads), any(b"xarray" in p or b"pandas" in p for p in payloads))
"""


def test_ltca_forks_its_worker_before_xarray_and_sends_it_plain_arrays(tmp_path):
    """`helixdyn ltca` forks the figure worker before xarray is imported (the worker's import of matplotlib
    overlaps the main process's of xarray) and sends it no xarray object, which would make the worker import
    xarray itself to unpickle it: the four jobs (six figures) pickle as numpy arrays and plain values."""
    env = dict(os.environ, HELIXDYN_CACHE=str(tmp_path / "cache"))
    out = subprocess.run([sys.executable, "-c", FORK_PROBE, str(tmp_path / "out")], capture_output=True, text=True,
                         timeout=300, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split()[-4:] == ["0", "[False]", "4", "False"]
    names = sorted(p.name for p in (tmp_path / "out").rglob("*.png"))
    assert names == ["contact_pattern.png", "face_load.png", "lcme.png", "lste.png", "separation.png", "tvms.png"]
