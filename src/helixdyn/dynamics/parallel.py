"""Run independent sweep blocks in-process or on Dask (`dask.distributed`), from a laptop to a cluster.

``map_blocks(function, shared, tasks, workers=..., scheduler=...)`` calls ``function(shared[i], *args)`` for
every task ``(i, args)`` and returns the results in task order:

- ``workers=1`` and no scheduler: a plain loop in this process, no Dask imported at all;
- ``workers=N`` (N > 1): N single-threaded worker processes on this machine (`local_pool.LocalPool`: forked
  from a preloaded fork server, fed over pipes, no Dask);
- ``scheduler="tcp://host:8786"``: an existing Dask cluster (`connect` also makes a local Dask `LocalCluster`).

The shared objects (per-torque matrices, LTCA tables) enter the graph as tasks of their own, once each, and
the tasks depend on them, so they travel once per worker that needs them, not once per task. They are not
scattered: the scheduler keeps their recipe, so a worker lost with its copies (killed, out of memory, its
machine gone) is replaced by recomputing them on another worker, and every task is retried (`RETRIES`). Each
task is pure and deterministic, so the results do not depend on the number of workers, the order in which
they finish or the workers lost on the way. A ``KeyboardInterrupt`` cancels the outstanding tasks and closes
the cluster before it propagates: the caller writes nothing; a cluster that fails as a whole (its scheduler
gone, local workers that keep dying) is a one-line `ClusterError`. Dask is an optional dependency (``pip install
helixdyn[parallel]``), needed for a scheduler only.
"""
from __future__ import annotations

import pickle
import threading

from ..errors import HelixdynError, InputError
from ..threads import usable_cores

__all__ = ["map_blocks", "default_workers", "worker_count", "ClusterError", "CONNECT_TIMEOUT", "Connection",
           "open_workers", "prepare_workers", "PRELOAD"]


class ClusterError(HelixdynError):
    """The Dask cluster failed as a whole during a run (its scheduler gone, no worker left)."""

CONNECT_TIMEOUT = 3.0  # [s] to reach a given scheduler

#: glibc settings of the local worker processes. Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=64 KiB
#: (to hand memory back to the system), which also freezes glibc's mmap threshold at 128 KiB: every sparse LU of a
#: sweep then maps, zeroes and unmaps its work arrays — a third of a worker's CPU time in the kernel, and the reason
#: two workers were slower than one. These keep blocks up to 32 MiB on the heap and trim only above 256 MiB.
WORKER_MALLOC = {"MALLOC_TRIM_THRESHOLD_": str(256 << 20), "MALLOC_MMAP_THRESHOLD_": str(32 << 20)}
#: the environment of the local workers without Dask (`local_pool`; their fork server's): one BLAS and OpenMP
#: thread each, as Dask's nanny sets them, and `WORKER_MALLOC`
WORKER_ENVIRON = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", **WORKER_MALLOC}
#: Dask settings of the local workers: no statistical profiler (it samples the task thread's stack from the
#: worker's event loop every 10 ms, work no result needs; a tolerance study's worker spent 2.4 s of CPU on its
#: event-loop thread against 4 s on its tasks, most of it the worker's start)
WORKER_CONFIG = {"distributed.worker.profile.enabled": False}
#: how the local workers start: forked from one server process that imported the tasks' modules (`connect`'s
#: `preload`) once, instead of Dask's default ``spawn``, where every worker imports them anew (bench/bench_workers.py:
#: ~2.4 s of imports and ~0.9 s loading numba's compiled contact solver, per worker)
WORKER_START = "forkserver"
#: what the local workers' fork server imports before forking them, per kind of run: the tasks' code and the
#: compiled kernels' machine code, loaded (`chain_start`, `nonlinear_start`, `contact.compiled_start`); for the
#: nonlinear mesh its tasks' code and step loop (not the linear sweep's modules and chain kernel). Named here, so
#: that a command can start the server (`prepare_workers`) before it imports any of them.
PRELOAD = {
    "sweep": ("helixdyn.dynamics.sweep", "helixdyn.dynamics.base_receptance", "helixdyn.dynamics.nonlinear_sweep",
              "helixdyn.dynamics.chain_start"),
    "nonlinear": ("helixdyn.dynamics.nonlinear_sweep", "helixdyn.dynamics.nonlinear_start"),
    "tolerance": ("helixdyn.tolerance.study", "helixdyn.contact.compiled_start"),
}


def default_workers() -> int:
    """As many workers as this process may use cores."""
    return usable_cores()


def check_workers(workers) -> int:
    """The number of workers as a whole number ≥ 1, or an `InputError` naming ``--workers``."""
    try:
        w = int(workers)
    except (TypeError, ValueError):
        raise InputError("workers", f"must be a whole number >= 1, got {workers!r}") from None
    if w != workers or w < 1:
        raise InputError("workers", f"must be a whole number >= 1, got {workers!r}")
    return w


def _distributed():
    try:
        import distributed
    except ImportError:
        raise InputError("workers", "parallel runs need dask.distributed: pip install 'helixdyn[parallel]' "
                                   "(or use workers=1)") from None
    return distributed


def prepare_workers(workers, scheduler, preload) -> None:
    """Start the local workers' fork server with `preload` now, for a run of `workers` > 1 local workers (nothing
    otherwise): it imports the tasks' code on the second core while this process imports its own and sets up the
    run, and `open_workers` later forks the workers at once (~1 s of imports sooner than from `Connection`)."""
    import multiprocessing
    if scheduler is None and workers is not None and workers > 1 \
            and WORKER_START in multiprocessing.get_all_start_methods():
        _start_server(list(preload), WORKER_ENVIRON)


def open_workers(workers=1, scheduler=None, preload=()):
    """(client, cluster) of a run: (None, None) in-process; a `local_pool.LocalPool` of `workers` processes forked
    from the fork server with `preload` imported, and None, for local workers; a Dask client of the `scheduler`
    (`connect`)."""
    if scheduler is not None or check_workers(workers) == 1:
        return connect(workers, scheduler, preload)
    import multiprocessing

    from .local_pool import LocalPool
    method = WORKER_START if WORKER_START in multiprocessing.get_all_start_methods() else "spawn"
    if method == WORKER_START:
        _start_server(list(preload), WORKER_ENVIRON)
        return LocalPool(workers, multiprocessing.get_context(method)), None
    with _Environ(WORKER_ENVIRON):  # spawned workers start with it
        return LocalPool(workers, multiprocessing.get_context(method)), None


def connect(workers=1, scheduler=None, preload=()):
    """(client, cluster) for the settings; (None, None) for an in-process run. `preload`: modules the local
    workers' fork server imports before it forks them (`WORKER_START`; a module that fails to import is
    skipped), so every worker starts with them."""
    if scheduler is None and check_workers(workers) == 1:
        return None, None
    distributed = _distributed()
    import logging
    if scheduler is not None:
        address = str(scheduler)
        try:
            client = distributed.Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
        except Exception as exc:  # OSError / TimeoutError / ValueError for a malformed address
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise InputError("scheduler", f"cannot reach the Dask scheduler at {address!r} within "
                                         f"{CONNECT_TIMEOUT:g} s ({reason})") from None
        return client, None
    import dask
    settings = {f"distributed.nanny.pre-spawn-environ.{k}": v for k, v in WORKER_MALLOC.items()}
    environ = {**dask.config.get("distributed.nanny.pre-spawn-environ", {}), **WORKER_MALLOC}
    start = _worker_start(preload, {k: str(v) for k, v in environ.items()})
    with dask.config.set({**settings, **WORKER_CONFIG, "distributed.worker.multiprocessing-method": start}):
        # the scheduler's HTTP server always starts: on port 0 (any free port) it never warns that 8787, the
        # default, is taken by another cluster (that warning reached the user's stderr after a good sweep)
        cluster = distributed.LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                                           dashboard_address=":0", scheduler_kwargs={"dashboard": False},
                                           silence_logs=logging.ERROR)
    client = distributed.Client(cluster, set_as_default=False)
    return client, cluster


class Connection:
    """A run's client (`open_workers`), made so that the caller can work meanwhile: a given scheduler is
    connected at once (an unreachable one fails before any work); local workers are started in a thread, so their
    fork server imports the `preload` and forks them while the caller computes what the tasks need (on two cores,
    at the same time); in-process (one worker): no client."""

    def __init__(self, workers=1, scheduler=None, preload=()):
        self._future, self._pair = None, (None, None)
        if scheduler is None and check_workers(workers) > 1:
            from concurrent.futures import ThreadPoolExecutor
            pool = ThreadPoolExecutor(1)
            self._future = pool.submit(open_workers, workers, None, preload)
            pool.shutdown(wait=False)  # the thread ends with open_workers; the future keeps its result
        else:
            self._pair = open_workers(workers, scheduler, preload=preload)

    def client(self):
        """The client, once the workers are up (None in-process); a failed start raises here."""
        if self._future is not None:
            self._pair, self._future = self._future.result(), None
        return self._pair[0]

    def close(self) -> None:
        """Close the client and its cluster; one still starting (the caller stopped early) once it is up."""
        if self._future is not None:
            try:
                self.client()
            except Exception:  # noqa: BLE001 - a start that failed has nothing to close
                pass
        close(*self._pair)


def _worker_start(preload, environ: dict) -> str:
    """The start method of local workers: `WORKER_START` with `preload` set for its server, which starts with
    `environ` (Dask's worker environment: one BLAS thread, glibc's thresholds), where the platform has it (not
    Windows), else ``spawn``."""
    import multiprocessing
    if WORKER_START not in multiprocessing.get_all_start_methods():
        return "spawn"
    import dask
    from distributed.utils import get_mp_context
    with dask.config.set({"distributed.worker.multiprocessing-method": WORKER_START}):
        get_mp_context()  # Dask's own preload list, set once; ours replaces it (the server has not started yet)
    _start_server(["distributed", *preload], environ)
    return WORKER_START


def _start_server(preload: list, environ: dict) -> None:
    """Start the fork server with `preload` (and the modules of the one running, `_server_preload`) and
    `environ`, unless the running one has them all (one thread at a time: `Connection` calls it from its own)."""
    import multiprocessing
    from multiprocessing import forkserver
    with _SERVER_LOCK:
        wanted = _server_preload(preload)
        if wanted is None:  # the running server has imported them all
            return
        multiprocessing.get_context(WORKER_START).set_forkserver_preload(wanted)
        # the server starts now, with the workers' environment: glibc and OpenBLAS read theirs once, when a process
        # starts or numpy loads (in the server: its preload imports numpy), so an environment set in a forked
        # worker would come too late (two BLAS threads per worker, spinning; glibc's default thresholds)
        with _Environ(environ):
            forkserver.ensure_running()


_SERVER_LOCK = threading.Lock()


class _Environ:
    """This process's environment with `environ` set, restored after."""

    def __init__(self, environ: dict):
        self.environ = environ

    def __enter__(self):
        import os
        self.saved = {k: os.environ.get(k) for k in self.environ}
        os.environ.update(self.environ)

    def __exit__(self, *exc):
        import os
        for k, v in self.saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _server_preload(wanted: list):
    """The preload to start the fork server with, or None if the running server already has every module of
    `wanted`. The server's preload is fixed when it starts, so a process that ran one command's workers (a
    study's sweep) and then another's (its tolerance study) would fork the second's workers from a server
    without their code: each worker would import it and load numba's machine code itself (~0.9 s each). Such a
    server is stopped here (its workers, already forked, keep running) and restarted with both lists, while the
    caller builds its work (`tolerance.study` starts its cluster in a thread)."""
    from multiprocessing import forkserver
    server = getattr(forkserver, "_forkserver", None)
    if server is None or getattr(server, "_forkserver_pid", None) is None or not hasattr(server, "_stop"):
        return wanted  # not started yet (or a Python without these internals: the server keeps its first list)
    have = list(getattr(server, "_preload_modules", ()))
    missing = [m for m in wanted if m not in have]
    if not missing:
        return None
    try:
        server._stop()
    except OSError:  # a server that died on its own (already reaped): ensure_running starts a new one
        pass
    return have + missing


def map_blocks(function, shared, tasks, *, workers=1, scheduler=None, progress=None, client=None):
    """Results of ``function(shared[i], *args)`` for every ``(i, args)`` in ``tasks``, in task order.

    Parameters
    ----------
    function : callable
        Module-level (picklable) function.
    shared : list
        Objects sent once to every worker (e.g. one `sweep_point.TorqueContext` per torque).
    tasks : list of (int, tuple)
        Index into ``shared`` and the further arguments of each task.
    workers : int
        1: in-process; N > 1: a LocalCluster of N worker processes (ignored with ``scheduler``).
    scheduler : str, optional
        Address of an existing Dask scheduler (e.g. ``tcp://host:8786``).
    progress : callable, optional
        ``progress(done, total)`` after each task.
    client : distributed.Client, optional
        An open client to use (kept open); otherwise one is made from ``workers``/``scheduler`` and closed.
    """
    tasks = list(tasks)
    total = len(tasks)
    own = client is None
    cluster = None
    if own:
        client, cluster = open_workers(workers, scheduler)
    if client is None:
        out = []
        for n, (i, args) in enumerate(tasks):
            out.append(function(shared[i], *args))
            if progress is not None:
                progress(n + 1, total)
        return out
    from .local_pool import LocalPool, WorkerLost
    if isinstance(client, LocalPool):
        try:
            return client.map(function, shared, tasks, progress)
        except WorkerLost as exc:
            raise ClusterError(f"the local workers failed during the run ({exc}); nothing was written") from None
        finally:
            if own:
                close(client, cluster)
    distributed = _distributed()
    futures = []
    try:
        # the shared objects enter as tasks of their own, not scattered data: the scheduler keeps each one's
        # recipe, so a worker lost with its copy is rebuilt on another worker, and every task may be retried
        held = [client.submit(_hold, obj, pure=False, retries=RETRIES) for obj in shared]
        futures = [client.submit(_packed, function, held[i], *args, pure=False, retries=RETRIES) for i, args in tasks]
        index = {f.key: n for n, f in enumerate(futures)}
        out = [None] * total
        done = 0
        for fut in distributed.as_completed(futures, loop=client.loop):
            out[index[fut.key]] = pickle.loads(fut.result())
            done += 1
            if progress is not None:
                progress(done, total)
        return out
    except (KeyboardInterrupt, InputError):
        _cancel(client, futures)
        raise
    except Exception as exc:  # the cluster itself failed (scheduler gone, every worker lost): one line
        _cancel(client, futures)
        if not _is_dask_failure(exc):
            raise
        raise ClusterError(f"the Dask cluster failed during the run ({type(exc).__name__}: "
                           f"{str(exc).splitlines()[0] if str(exc) else 'no detail'}); nothing was written") from None
    finally:
        if own:
            close(client, cluster)


#: times a task is run again after its worker was lost
RETRIES = 3


def _packed(function, obj, *args) -> bytes:
    """``function(obj, *args)`` pickled in one piece. Dask would serialise a result's nested lists, dicts and
    arrays element by element (a header and frames per array) and relay them through the scheduler: for a
    sweep's 226 blocks of ~280 small arrays each, ~2 s of CPU per worker and ~6 s in the process that holds the
    scheduler and the client, against ~1.5 ms a block to pickle and unpickle one bytes object (exact)."""
    return pickle.dumps(function(obj, *args), protocol=pickle.HIGHEST_PROTOCOL)


def _hold(obj):
    """A shared object as a task result (the scheduler can recompute it from its recipe)."""
    return obj


def _cancel(client, futures) -> None:
    if futures:
        try:
            client.cancel(futures)
        except Exception:  # noqa: BLE001 - best effort while stopping
            pass


def _is_dask_failure(exc) -> bool:
    """True for the errors of a failing cluster (lost scheduler or workers), not of the task's own code."""
    module = type(exc).__module__ or ""
    return (module.startswith(("distributed", "dask", "tornado", "asyncio")) or isinstance(exc, (OSError, TimeoutError))
            or type(exc).__name__ in ("FutureCancelledError", "CancelledError", "KilledWorker", "CommClosedError"))


def worker_count(client, workers) -> int:
    """The number of workers a run used: `workers` in-process or on a LocalCluster, the cluster's count on a
    given scheduler."""
    if client is None:
        return int(workers)
    from .local_pool import LocalPool
    if isinstance(client, LocalPool):
        return client.size
    try:
        return len(client.scheduler_info().get("workers", {}))
    except Exception:  # noqa: BLE001 - a cluster that stopped answering: unknown
        return 0


def close(client, cluster=None):
    """Close a client and the LocalCluster it was made with (either may be None), quietly: the logs of a
    cluster shutting down (after Ctrl-C, a lost worker) are not the user's to read."""
    import logging

    quiet = [logging.getLogger(n) for n in ("distributed", "tornado", "asyncio")]
    levels = [q.level for q in quiet]
    for q in quiet:
        q.setLevel(logging.CRITICAL)
    try:
        for part in (client, cluster):
            if part is not None:
                try:
                    part.close()
                except Exception:  # noqa: BLE001 - a cluster already gone
                    pass
    finally:
        for q, level in zip(quiet, levels):
            q.setLevel(level)
