"""FE compliance tables for the command line: a clear message without the ``[fe]`` extra, progress with start and
end lines, one build per distinct table, and a build that Ctrl-C stops at once.

A build runs in a forked child process (where ``fork`` exists): the factorisation of a large FE model is one
long call into compiled code that Python cannot interrupt, so Ctrl-C terminates the child instead of waiting
for it. The child writes the table into the cache (atomically); the parent reads it back from there.
"""
from __future__ import annotations

import multiprocessing
import queue as queue_module
import sys
import time

FE_INSTALL = 'pip install "scikit-fem>=12.0"  (a dependency of helixdyn missing from this environment)'


def require_fe(field: str = "--compliance") -> None:
    """Raise a one-line `InputError` naming what to install when scikit-fem is missing."""
    from ..errors import InputError
    try:
        import skfem  # noqa: F401
    except ModuleNotFoundError:
        raise InputError(field, f"the FE compliance needs scikit-fem: {FE_INSTALL}") from None


def _child(report, pair, gear, resolution, cache_dir) -> None:
    import signal

    from ..lifeline import die_with_parent
    die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    from ..contact.fe import cache
    from ..contact.fe.tables import build_flank_tables
    try:
        cache.load_or_build(pair, gear, resolution, build_flank_tables, cache_dir=cache_dir,
                            progress=lambda done, total, stage="": report.put(("progress", done, total, stage)))
        report.put(("done",))
    except BaseException as exc:  # reported to the parent, which raises it
        report.put(("error", f"{type(exc).__name__}: {exc}"))


def _build(pair, gear, resolution, cache_dir, progress) -> None:
    """Build one table into the cache, in a child process when possible (see module docstring)."""
    from ..contact.fe import cache
    from ..contact.fe.tables import build_flank_tables
    from ..errors import HelixdynError

    if "fork" not in multiprocessing.get_all_start_methods():
        cache.load_or_build(pair, gear, resolution, build_flank_tables, cache_dir=cache_dir, progress=progress)
        return
    ctx = multiprocessing.get_context("fork")
    report = ctx.Queue()
    child = ctx.Process(target=_child, args=(report, pair, gear, resolution, cache_dir), daemon=True)
    child.start()
    try:
        while True:
            try:
                msg = report.get(timeout=0.2)
            except queue_module.Empty:
                if not child.is_alive():
                    raise HelixdynError(f"FE table build stopped (exit code {child.exitcode})") from None
                continue
            if msg[0] == "progress":
                progress(*msg[1:])
            elif msg[0] == "done":
                break
            else:
                raise HelixdynError(f"FE table build failed: {msg[1]}")
    finally:
        if child.is_alive():
            child.terminate()
        child.join()


def fe_tables(pair, resolution, *, cache_dir=None, force: bool = False, quiet: bool = False,
              body: bool = True) -> list:
    """Make sure the FE tables of both gears are in the cache; return ``(role, path, seconds, state)`` per gear,
    state one of "built", "cached", "same table as the pinion's".

    Parameters
    ----------
    pair : GearPair
        The pair.
    resolution : str
        FE mesh resolution.
    cache_dir : path-like, optional
        Cache folder (default: ``$HELIXDYN_CACHE`` or ``~/.cache/helixdyn``).
    force : bool
        Rebuild tables already cached (a table shared by two identical gears is still built once).
    quiet : bool
        No progress output.
    body : bool
        The tables the elastic gear body reads (those of the gears without a bore, `contact.fe.compliance`).
    """
    require_fe()
    from ..cache_entry import DamagedEntry
    from ..contact.fe import cache
    from ..contact.fe.compliance import table_gear
    from ..contact.fe.mesh import resolution_named
    from ..contact.fe.tables import table_key
    from .progress import progress_bar

    out = []
    done = set()
    for role, gear in (("pinion", pair.pinion), ("wheel", pair.wheel)):
        gear = table_gear(gear, body)
        path = cache.cache_path(pair, gear, resolution, cache_dir)
        t0 = time.perf_counter()
        if path in done:
            out.append((role, path, 0.0, "same table as the pinion's"))
            continue
        valid = False
        if path.exists() and not force:
            try:
                cache.load_tables(path, table_key(pair, gear, resolution_named(resolution)))
                valid = True
            except DamagedEntry:
                valid = False
        if not valid:
            if force and path.exists():
                path.unlink()
            with progress_bar(f"FE tables {role} z={gear.teeth} ({resolution})", unit="%", lines=True,
                              enabled=not quiet) as bar:
                _build(pair, gear, resolution, cache_dir, bar)
        done.add(path)
        out.append((role, path, time.perf_counter() - t0, "cached" if valid else "built"))
    sys.stderr.flush()
    return out
