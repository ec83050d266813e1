"""Command-line interface: ``helixdyn <command> [CASE] [options]``.

Each command lives in ``helixdyn.commands.<name>`` and defines ``register(subparsers)``, which adds its parser
and ``set_defaults(run=function)``. User errors (`HelixdynError`) print one line and exit with code 2; a write
that fails (a full disk, no permission: `OSError`) or memory that runs out prints one line and exits with 1;
Ctrl-C, SIGTERM and SIGHUP stop the run the same way (nothing half-written; exit 128 + the signal's number).
Warnings print as one line each (``helixdyn ltca: warning: ...``), each distinct message once. See
docs/reliability.md.
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import signal
import sys
import warnings

from .budget import EstimateShown
from .errors import HelixdynError, WriteError

COMMANDS = ("init", "ltca", "iso", "static", "modes", "compliance", "cache", "dynamics", "sweep")
COMMANDS += ("tolerance", "design", "study")  # the whole study as one HTML report (helixdyn.report)
COMMANDS += ("inspect",)  # ISO 1328-1 evaluation of a measured gear (helixdyn.measurement)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``helixdyn ltca: error: ...`` and exit code 2, no usage block."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The ``helixdyn`` argument parser with every installed command."""
    from . import __version__

    parser = _Parser(prog="helixdyn", description="Helical gear LTCA and system dynamics with "
                     "manufacturing errors (Yuan et al. 2018).")
    parser.add_argument("--version", action="version", version=f"helixdyn {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"helixdyn.commands.{name}")
        except ModuleNotFoundError as exc:  # a command whose module is not installed (optional part)
            if exc.name != f"helixdyn.commands.{name}":
                raise
            continue
        module.register(sub)
    return parser


class _PipeSafe:
    """stdout that keeps the run going when its reader has gone (``helixdyn ltca | head``): results are
    still written; only the printing stops."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text):
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            return len(text)

    def flush(self):
        try:
            self._stream.flush()
        except BrokenPipeError:
            pass

    def __getattr__(self, name):
        return getattr(self._stream, name)


def main(argv=None) -> int:
    """Run the command line with `argv` (default: ``sys.argv[1:]``); returns the exit code (2 on bad input)."""
    stdout = sys.stdout
    sys.stdout = stdout if isinstance(stdout, _PipeSafe) else _PipeSafe(stdout)
    try:
        from .dask_guard import defer_dask
        defer_dask()  # xarray would import dask (0.5-1 s) in commands that never use it
        return _main(argv)
    except KeyboardInterrupt:  # Ctrl-C before the command ran (imports, parsing): nothing was started
        print("interrupted; nothing was written", file=sys.stderr)
        return 130
    finally:
        sys.stdout = stdout


def _figure_style(args):
    """The one figure style (`helixdyn.figures.style.STYLE`) while a command that draws figures runs."""
    # ltca and modes draw through `commands.render.FigureJobs`, which sets the style in its worker: their main
    # process does not import matplotlib
    drawing = ("dynamics", "sweep", "design", "study")
    if args.command not in drawing or getattr(args, "no_figures", False):
        return contextlib.nullcontext()
    from .figures.style import style
    return style()


class Stopped(KeyboardInterrupt):
    """SIGTERM or SIGHUP: stops a run the way Ctrl-C does (the same clean-up runs), with its own exit code."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


@contextlib.contextmanager
def _signals():
    """SIGTERM and SIGHUP raise `Stopped` in the main thread while a command runs (as SIGINT raises
    KeyboardInterrupt), so output folders, locks and workers are cleaned up as for Ctrl-C."""
    def stop(signum, frame):
        raise Stopped(signum)

    names = [n for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n)]
    try:
        previous = {n: signal.signal(getattr(signal, n), stop) for n in names}
    except ValueError:  # not the main thread (helixdyn.cli.main called from a thread): leave signals alone
        yield
        return
    try:
        yield
    finally:
        for n, handler in previous.items():
            signal.signal(getattr(signal, n), handler)


@contextlib.contextmanager
def _one_line_warnings(command: str):
    """Warnings as one line on stderr (``helixdyn ltca: warning: ...``), each distinct message once."""
    seen = set()

    def show(message, category, filename, lineno, file=None, line=None):
        text = " ".join(str(message).split())
        if text not in seen:
            seen.add(text)
            print(f"helixdyn {command}: warning: {text}", file=sys.stderr)

    previous = warnings.showwarning
    warnings.showwarning = show
    try:
        yield
    finally:
        warnings.showwarning = previous


def _main(argv) -> int:
    os.environ.setdefault("MPLBACKEND", "Agg")  # figures go to files; a backend the user chose is kept
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)
    if not getattr(args, "run", None):
        parser.print_help()
        return 2
    name = f"helixdyn {args.command}"
    try:
        with _signals(), _one_line_warnings(args.command), _figure_style(args):
            return int(args.run(args) or 0)
    except EstimateShown:  # --estimate: printed, nothing run
        return 0
    except WriteError as exc:  # the environment, not the input: exit 1
        print(f"{name}: error: {exc}", file=sys.stderr)
        return 1
    except HelixdynError as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        return 2
    except Stopped as exc:
        print(f"{name}: stopped by {signal.Signals(exc.signum).name}; nothing was written", file=sys.stderr)
        return 128 + exc.signum
    except KeyboardInterrupt:
        print("interrupted; nothing was written", file=sys.stderr)
        return 130
    except MemoryError:
        print(f"{name}: error: out of memory; nothing was written (shrink the run: see its estimate)",
              file=sys.stderr)
        return 1
    except OSError as exc:  # a write that failed outside the output folder's own checks
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"{name}: error: {where}{_os_reason(exc)}; nothing was written", file=sys.stderr)
        return 1


def _os_reason(exc: OSError) -> str:
    from .output import os_reason
    return os_reason(exc)


#: commands whose BLAS work all runs on one thread (the LTCA inside `helixdyn.threads.single_blas_thread`, the rest
#: on vectors and small matrices): their process starts OpenBLAS without its thread pool (`prepare_process`)
ONE_BLAS_THREAD = ("ltca",)


def prepare_process(argv) -> None:
    """Settings of the ``helixdyn`` process for the command line `argv`, made before numpy is imported: a command of
    `ONE_BLAS_THREAD` gets ``OPENBLAS_NUM_THREADS=1`` (unless the user set it). Each OpenBLAS that numpy and scipy
    load otherwise starts a pool of threads whose first spin costs ~0.1 s of CPU each, for nothing here: 0.2-0.3 s
    of the main job's CPU on a shared 2-core machine (bench/bench_cold_start.py); its results are the same bits
    (the LTCA's BLAS calls run on one thread either way). FE tables that ``ltca --compliance fe`` builds on a cold
    cache are built on one thread too: ~1e-15 relative from a two-thread build in the LTCA's k_m, with 0.54x the
    CPU (20.6 against 38.1 s at load 4.9, yuan2018)."""
    if argv[:1] and argv[0] in ONE_BLAS_THREAD:
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def run_program() -> int:
    """The ``helixdyn`` program (its console script and ``python -m helixdyn.cli``): `prepare_process`, `main` on
    ``sys.argv``, then every object left is frozen out of the garbage collector (`gc.freeze`), so that the
    interpreter's exit does not walk the hundreds of thousands that numpy, scipy, pandas and xarray made: about
    0.2 s of CPU and wall time of each command's exit (bench/bench_cold_start.py). The process ends right after, so
    nothing frozen is kept; a library or test calling `main` is left as it was."""
    import gc

    prepare_process(sys.argv[1:])
    code = main()
    gc.freeze()
    return code


if __name__ == "__main__":
    sys.exit(run_program())
