"""Worker processes on this machine without Dask: the local default of `parallel.map_blocks` (``workers=N``).

A `LocalPool` forks N single-threaded processes from one fork server that imported the tasks' modules once
(`parallel.WORKER_START`, its ``preload``) and talks to each over a pipe: the shared objects of a `map` are
pickled once and sent once to every worker, then each task is one message out and one pickled result back. No
scheduler, nanny, event loop or ``import distributed`` (~0.6 s of CPU a process) competes with the tasks for the
two cores of a laptop, and the calling process only waits on the pipes. Each task is pure and deterministic, so
the results do not depend on the number of workers or on the worker that ran a task. A worker that dies (killed,
out of memory) is replaced, sent the shared objects again, and its tasks are run again (`RETRIES` times each);
a task's own error is raised in the caller as it was raised in the worker. Dask stays the way to a cluster
(``scheduler="tcp://..."``, `parallel.connect`).
"""
from __future__ import annotations

import pickle
from collections import deque

__all__ = ["LocalPool", "WorkerLost", "RETRIES", "DEPTH"]

#: times a task is run again after its worker was lost (as `parallel.RETRIES` on Dask)
RETRIES = 3
#: tasks sent ahead to each worker: the next one waits in its pipe while it runs one, so it never waits for the
#: calling process between tasks
DEPTH = 2


class WorkerLost(RuntimeError):
    """The local workers kept dying (a task lost its worker more than `RETRIES` times), or none could start."""


def _serve(conn) -> None:
    """A worker's loop: keep the shared objects sent, run the tasks sent, send back each result pickled."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the caller's to handle: it stops the workers
    shared = {}
    while True:
        try:
            message = pickle.loads(conn.recv_bytes())
        except (EOFError, OSError):  # the caller closed the pipe (or is gone): stop
            return
        kind = message[0]
        if kind == "shared":
            try:
                shared[message[1]] = pickle.loads(message[2])
            except Exception as exc:  # noqa: BLE001 - raised by the tasks that need it
                shared[message[1]] = _Unreadable(exc)
        elif kind == "forget":
            shared.clear()
        elif kind == "task":
            _, n, function, key, args = message
            try:
                if isinstance(shared[key], _Unreadable):
                    raise shared[key].error
                reply = (n, True, pickle.dumps(function(shared[key], *args), protocol=pickle.HIGHEST_PROTOCOL))
            except BaseException as exc:  # noqa: BLE001 - the caller raises it
                reply = (n, False, _pickled_error(exc))
            try:
                conn.send_bytes(pickle.dumps(reply, protocol=pickle.HIGHEST_PROTOCOL))
            except OSError:  # the caller stopped meanwhile (an error, Ctrl-C): nothing to answer
                return


class _Unreadable:
    """A shared object the worker could not unpickle, and why."""

    def __init__(self, error: BaseException):
        self.error = error


def _pickled_error(exc: BaseException) -> bytes:
    """`exc` pickled, or (where it does not pickle) a RuntimeError carrying its traceback."""
    try:
        data = pickle.dumps(exc, protocol=pickle.HIGHEST_PROTOCOL)
        pickle.loads(data)
        return data
    except Exception:  # noqa: BLE001 - an exception that does not pickle (or unpickle): its text instead
        import traceback
        text = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        return pickle.dumps(RuntimeError(f"a worker's task failed:\n{text}"))


class _Worker:
    def __init__(self, context):
        self.conn, child = context.Pipe(duplex=True)
        self.process = context.Process(target=_serve, args=(child,), daemon=True)
        self.process.start()
        child.close()  # the worker holds the other end: its death is an end of file here
        self.tasks = []  # task numbers sent and not answered, in order

    def send(self, message) -> None:
        self.conn.send_bytes(pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL))

    def stop(self) -> None:
        try:
            self.conn.close()
        except OSError:
            pass


class LocalPool:
    """`workers` processes forked from the context `context` (a fork server preloaded by `parallel`)."""

    def __init__(self, workers: int, context):
        self._context = context
        self._workers = [_Worker(context) for _ in range(int(workers))]

    @property
    def size(self) -> int:
        """The number of worker processes."""
        return len(self._workers)

    def map(self, function, shared, tasks, progress=None) -> list:
        """``function(shared[i], *args)`` for every ``(i, args)`` of `tasks`, in task order, on the workers."""
        from multiprocessing.connection import wait

        tasks = list(tasks)
        blobs = [pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL) for obj in shared]  # once, for every worker
        out, got = [None] * len(tasks), [False] * len(tasks)
        queue, tries, done = deque(range(len(tasks))), [0] * len(tasks), 0
        try:
            for w in list(self._workers):
                try:
                    self._send_shared(w, blobs)
                except OSError:  # a worker that died meanwhile
                    self._replace(w, blobs, queue, tries)
            while done < len(tasks):
                for k, w in enumerate(self._workers):
                    while queue and len(w.tasks) < DEPTH:
                        n = queue.popleft()
                        i, args = tasks[n]
                        w.tasks.append(n)
                        try:
                            w.send(("task", n, function, i, args))
                        except OSError:  # the worker died: a new one, the tasks it held again
                            self._replace(w, blobs, queue, tries)
                            w = self._workers[k]
                busy = {w.conn: w for w in self._workers if w.tasks}
                for conn in wait(list(busy)):
                    w = busy[conn]
                    try:
                        n, ok, data = pickle.loads(conn.recv_bytes())
                    except (EOFError, OSError):  # the worker died: a new one, the tasks it held again
                        self._replace(w, blobs, queue, tries)
                        continue
                    w.tasks.remove(n)
                    if not ok:
                        raise pickle.loads(data)
                    if not got[n]:
                        out[n], got[n] = pickle.loads(data), True
                        done += 1
                        if progress is not None:
                            progress(done, len(tasks))
        except BaseException:
            self.close()  # a task's error or Ctrl-C: nothing more runs
            raise
        for w in self._workers:
            w.send(("forget",))
        return out

    def _send_shared(self, w: _Worker, blobs) -> None:
        for key, blob in enumerate(blobs):
            w.send(("shared", key, blob))

    def _replace(self, w: _Worker, blobs, queue, tries) -> None:
        """A new worker in the place of `w`, which died: it gets the shared objects, `w`'s tasks go back first in
        the `queue` (a `WorkerLost` once one of them has lost its worker more than `RETRIES` times)."""
        lost, w.tasks = w.tasks, []
        w.stop()
        w.process.join(timeout=5)
        for n in lost:
            tries[n] += 1
            if tries[n] > RETRIES:
                raise WorkerLost(f"a task lost its local worker {tries[n]} times (killed or out of memory?)")
        queue.extendleft(reversed(lost))
        try:
            fresh = _Worker(self._context)
            self._send_shared(fresh, blobs)
        except (OSError, EOFError) as exc:
            raise WorkerLost(f"no new local worker could start ({exc})") from None
        self._workers[self._workers.index(w)] = fresh

    def close(self) -> None:
        """Stop the workers (each ends when its pipe closes; one that does not within 5 s is terminated)."""
        workers, self._workers = self._workers, []
        for w in workers:
            w.stop()
        for w in workers:
            w.process.join(timeout=5)
            if w.process.is_alive():
                w.process.terminate()
                w.process.join(timeout=5)
