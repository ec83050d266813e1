"""Figures of a command rendered in worker processes, so that matplotlib's import and the drawing overlap the
computation and use both cores.

``FigureJobs()`` forks its worker at once (before the computation): it imports matplotlib and the LTCA and
system figures (`helixdyn.figures`) while the main process computes, then draws the figures while the main
process writes the dataset. The worker imports no more than that: a command whose figures take xarray objects
imports xarray before it creates `FigureJobs` (the worker shares it); ``helixdyn ltca`` sends numpy arrays and
forks before xarray is imported, so the worker's import of matplotlib overlaps the main process's of xarray.
The figures get helixdyn's style (`helixdyn.figures.style`) here, so the main process of a command that draws
only through `FigureJobs` never imports matplotlib.
``submit(out, name, "module.function", *args)`` draws ``helixdyn.figures.<module>.<function>(*args)`` into
the file `name` of an `OutputFolder`'s staging folder;
``start()`` sends the figures submitted so far to the worker, which draws them split between itself and a forked
copy (both cores, once the computation is done); ``wait()`` returns when every figure is written (and re-raises
a worker's error). Without ``fork`` (Windows,
macOS' default) or on one core the figures are drawn in the main process, one after another.
"""
from __future__ import annotations

import gc
import multiprocessing
import os
import signal

from ..threads import usable_cores

#: resolution of the PNG files [dots per inch]
DPI = 110


def _warm() -> None:
    from ..lifeline import die_with_parent

    die_with_parent()  # a killed command takes its figure worker with it
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the main process's to handle
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the command's handler, inherited through fork
    os.environ.setdefault("MPLBACKEND", "Agg")
    import matplotlib.pyplot  # noqa: F401  (the expensive imports, done while the main process computes)

    from ..figures.style import use_style
    use_style()  # this process only draws: the style is set here, and the main process never imports matplotlib

    from ..figures import contact_pattern, ltca, png, system  # noqa: F401

    # no warm-up drawing: a first figure costs what the next ones do (matplotlib 3.11, measured on the ltca
    # figures), and a small one drawn here only cost 0.1 s of CPU and delayed the worker's readiness as much
    gc.freeze()  # what is imported stays: the collector no longer walks it on each drawing (nor the forked copy)


def _render(plot: str, args: tuple, kwargs: dict, path, dpi: int):
    """Draw `plot` into `path`; a list of paths takes the figures of a plot function that yields one per path
    (as `helixdyn.figures.ltca.curve_figures` does), each saved before the next is drawn, or the RGBA pixel arrays
    (`helixdyn.figures.ltca.draw_curve_pictures`, `helixdyn.figures.contact_pattern.draw_pattern_picture`),
    written as PNG."""
    import importlib
    import inspect

    import matplotlib.pyplot as plt
    import numpy as np

    from ..figures.png import encode_png, save_png

    module, function = plot.split(".")
    made = getattr(importlib.import_module(f"helixdyn.figures.{module}"), function)(*args, **kwargs)
    figures = made if inspect.isgenerator(made) else iter([made])
    fig = None
    try:
        for where in [path] if isinstance(path, str) else path:
            fig = next(figures)
            if isinstance(fig, np.ndarray):  # a picture (RGBA pixels)
                with open(where, "wb") as f:
                    f.write(encode_png(fig))
                fig = None
            elif str(where).endswith(".png"):
                save_png(fig, where, dpi)
            else:
                fig.savefig(where, dpi=dpi)
    finally:
        if fig is not None:
            plt.close(fig)
        if inspect.isgenerator(made):
            made.close()
    return path


def _render_uncollected(plot: str, args: tuple, kwargs: dict, path, dpi: int):
    """`_render` with the cyclic garbage collector paused: a figure makes many thousand objects, whose
    collections while it is drawn cost a few % of its CPU time; the cycles it leaves are collected after it."""
    gc.disable()
    try:
        return _render(plot, args, kwargs, path, dpi)
    finally:
        gc.enable()


def _render_split(jobs: list, dpi: int) -> list:
    """Draw `jobs` [(plot, args, kwargs, path)] in this (warmed) worker and, for two or more, in a forked copy of
    it, which starts with matplotlib imported and its fonts loaded; each takes the next job when it is free, so
    the figures after the computation use both cores (the main process only waits for them). A failure in the
    copy is raised here with its message."""
    if len(jobs) < 2 or not hasattr(os, "fork") or usable_cores() < 2:
        return [_render_uncollected(*job, dpi) for job in jobs]
    taken = multiprocessing.get_context("fork").Value("i", 0)  # the next job's index, shared with the copy

    def draw_free_jobs():
        while True:
            with taken.get_lock():
                i = taken.value
                taken.value += 1
            if i >= len(jobs):
                return
            _render_uncollected(*jobs[i], dpi)

    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the copy: reports a failure through the pipe, never returns
        code = 0
        try:
            os.close(read)
            from ..lifeline import die_with_parent
            die_with_parent()
            draw_free_jobs()
        except BaseException as exc:  # noqa: BLE001 - reported to the parent, which raises it
            os.write(write, f"{type(exc).__name__}: {exc}".encode()[:4000])
            code = 1
        finally:
            os._exit(code)
    os.close(write)
    try:
        draw_free_jobs()
    finally:
        _, status = os.waitpid(pid, 0)
        with os.fdopen(read, "rb") as pipe:
            message = pipe.read().decode(errors="replace")
    if status != 0:
        raise RuntimeError(f"a figure failed: {message or f'drawing process ended with status {status}'}")
    return [job[3] for job in jobs]


def _workers(requested: int | None) -> int:
    if requested is not None:
        return max(0, requested)
    if "fork" not in multiprocessing.get_all_start_methods():
        return 0
    return 1 if usable_cores() >= 2 else 0  # measured (bench/bench_cli.py): a second worker is slower on 2 cores


class FigureJobs:
    """Figures drawn in parallel worker processes (see the module docstring).

    Parameters
    ----------
    enabled : bool
        False: no workers, `submit` does nothing (``--no-figures``).
    workers : int, optional
        Worker processes (default: 1 on a machine with two or more cores and ``fork``, else 0 = draw in the
        main process; two workers measured slower on 2 cores). ``HELIXDYN_FIGURE_WORKERS`` overrides the default.
    """

    def __init__(self, enabled: bool = True, workers: int | None = None):
        self.enabled = enabled
        self._futures = []
        self._queued = []
        self._pool = None
        if workers is None and os.environ.get("HELIXDYN_FIGURE_WORKERS", "").strip().isdigit():
            workers = int(os.environ["HELIXDYN_FIGURE_WORKERS"])
        n = _workers(workers) if enabled else 0
        if n:
            from concurrent.futures import ProcessPoolExecutor

            self._pool = ProcessPoolExecutor(n, mp_context=multiprocessing.get_context("fork"), initializer=_warm)
            for _ in range(n):  # start the workers now: their imports overlap the computation
                self._pool.submit(os.getpid)

    def submit(self, out, name, plot: str, *args, **kwargs) -> None:
        """Draw ``helixdyn.figures.<module>.<function>(*args, **kwargs)`` (`plot` = "module.function") into the
        file `name` of the OutputFolder `out`; a tuple of names takes the figures that the function yields, one
        per name (`_render`)."""
        if not self.enabled:
            return
        path = str(out.path(name)) if isinstance(name, str) else [str(out.path(n)) for n in name]
        if self._pool is not None:  # sent as one batch by `start` (or `wait`)
            self._queued.append((plot, args, kwargs, path))
            return
        import matplotlib
        if not os.environ.get("MPLBACKEND"):
            matplotlib.use("Agg")
        from ..figures.style import style
        with style():
            _render(plot, args, kwargs, path, DPI)

    def start(self) -> None:
        """Send the figures submitted so far to the worker, which draws them on both cores (`_render_split`)."""
        if self._pool is not None and self._queued:
            jobs, self._queued = self._queued, []
            self._futures.append(self._pool.submit(_render_split, jobs, DPI))

    def wait(self) -> None:
        """Block until every submitted figure is written; re-raise the first error."""
        self.start()
        futures, self._futures = self._futures, []
        for f in futures:
            f.result()

    def close(self) -> None:
        """Stop the workers (pending figures are dropped)."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
