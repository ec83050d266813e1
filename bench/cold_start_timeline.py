"""The timeline of one ``helixdyn`` command across its processes (main, figure worker, the worker's forked copy).

    python bench/cold_start_timeline.py EVENTS.jsonl ltca [ltca arguments]

Runs the command line in this process with a few of its steps wrapped (nothing else changes): the figure jobs'
start (the worker's fork), the case's load, the LTCA, the write of the dataset, the worker's warm-up and each
figure drawn. Each step's start and end is appended to EVENTS.jsonl as one JSON line: the process, the wall
time since this script started [s] (one monotonic clock for all processes) and the process's own CPU time [s].
`bench_cold_start.py` runs it once and keeps the events with its measurements.
"""
from __future__ import annotations

import gc
import json
import os
import sys
import time

T0 = time.perf_counter()
EVENTS = sys.argv[1]
MAIN = os.getpid()


def log(event: str) -> None:
    role = "main" if os.getpid() == MAIN else f"pid {os.getpid()}"
    line = json.dumps({"t_s": round(time.perf_counter() - T0, 4), "process": role,
                       "cpu_s": round(time.process_time(), 4), "event": event})
    with open(EVENTS, "a", encoding="utf-8") as f:  # one short line per write: appends do not interleave
        f.write(line + "\n")


def wrapped(owner, name: str, label=None):
    """Replace ``owner.name`` by a function that logs its start and end (label(args) names the event)."""
    original = getattr(owner, name)

    def step(*args, **kwargs):
        what = label(args) if label else name
        log(f"{what} start")
        try:
            return original(*args, **kwargs)
        finally:
            log(f"{what} end")
    setattr(owner, name, step)


def main() -> int:
    log("interpreter started")
    from helixdyn.cli import prepare_process
    prepare_process(sys.argv[2:])  # as the program does, before numpy is imported (`helixdyn.cli.run_program`)
    import helixdyn.case
    import helixdyn.commands.ltca  # noqa: F401  (binds its imports of the wrapped functions when it runs)
    import helixdyn.commands.render as render
    import helixdyn.output
    import helixdyn.pipeline
    from helixdyn.cli import main as cli_main

    log("cli imported")
    wrapped(render.FigureJobs, "__init__", lambda a: "FigureJobs (the worker forks)")
    wrapped(render, "_warm", lambda a: "worker warm-up")
    wrapped(render, "_render", lambda a: "figure " + ", ".join(os.path.basename(p) for p in
                                                             ([a[3]] if isinstance(a[3], str) else a[3])))
    wrapped(helixdyn.case, "load_case", lambda a: "load case")
    wrapped(helixdyn.pipeline, "run_ltca", lambda a: "LTCA")
    wrapped(helixdyn.output.OutputFolder, "write_dataset", lambda a: f"write {a[2]}")
    code = cli_main(sys.argv[2:])
    log("command done")
    gc.freeze()  # as `helixdyn.cli.run_program` does before the interpreter's exit
    return code


if __name__ == "__main__":
    sys.exit(main())
