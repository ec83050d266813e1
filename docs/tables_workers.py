"""Generated tables of docs/benchmarks.md: the main job's cold start and the parallel commands' worker scaling
(see docs/doctables.py).

Both are whole-process timings that cannot be re-run in a test, so each table is rendered from the newest
checked-in measurements file of its script (``bench/bench_cold_start.py`` → bench/measurements/cold_start/,
``bench/bench_workers.py`` → bench/measurements/workers/); the test checks that the doc says what the file says.
"""
from __future__ import annotations

import statistics

from doctables import newest_measurements, table


def _spread(values) -> str:
    return f"{min(values):.2f} / {statistics.median(values):.2f}"


@table("benchmarks-cold-start")
def cold_start() -> str:
    d = newest_measurements("cold_start")
    base = f", against the tree of commit {d['baseline']} in the same run" if d["baseline"] else ""
    head = (f"Measured {d['date']} by `python bench/bench_cold_start.py` (`{d['file']}`), {d['repeat']} runs of "
            f"each process interleaved{base}; 1-minute load {d['load'][0]:g} before and {d['load'][1]:g} after, "
            f"{d['machine']}. Whole processes; CPU includes the figure worker and its forked copy.\n\n")
    lines = ["| process | wall min / median [s] | CPU min / median [s] |", "|---|---|---|"]
    for name, runs in d["runs"].items():
        lines.append(f"| {name} | {_spread([r['wall_s'] for r in runs])} | {_spread([r['cpu_s'] for r in runs])} |")
    lines += ["", "| paired figure (median of the runs' pairs) | value | target |", "|---|---|---|"]
    targets = {"figures / no figures (wall)": "≤ 1.3", "ltca - bare imports (wall) [s]": "≤ 1.5 s"}
    for name, value in d["ratios"].items():
        lines.append(f"| {name} | {value:.2f} | {targets.get(name, '—')} |")
    if "overlap" in d:  # the timeline of one run with figures (bench/cold_start_timeline.py)
        lines += ["", "| one run with figures: its timeline | value [s] |", "|---|---|"]
        lines += [f"| {name.removesuffix(' [s]')} | {value:.2f} |" for name, value in d["overlap"].items()]
        lines += ["", "| t [s] | process | its CPU [s] | event |", "|---|---|---|---|"]
        lines += [f"| {r['t_s']:.3f} | {r['process']} | {r['cpu_s']:.3f} | {r['event']} |" for r in d["timeline"]]
    return head + "\n".join(lines)


@table("benchmarks-workers")
def workers() -> str:
    d = newest_measurements("workers")
    head = (f"Measured {d['date']} by `python bench/bench_workers.py` (`{d['file']}`); 1-minute load "
            f"{d['load'][0]:g} before and {d['load'][1]:g} after, {d['machine']}. Whole processes, interleaved; "
            "CPU of the command and every process under it. Speed-up = wall with 1 worker / wall with 2, "
            "efficiency = speed-up / 2.\n\n")
    lines = ["| worker start (2 workers, first task imports the study and calls the compiled solver) | wall [s] | "
             "CPU per worker [s] |", "|---|---|---|"]
    for r in d["start"]:
        lines.append(f"| {r['method']} | {r['wall_s']:.2f} | {r['worker_cpu_s']:.2f} |")
    own = any("default" in r for r in d["rows"])  # the command's own choice without --workers (its budget's)
    lines += ["", "| command | 1 worker: wall / CPU [s] | 2 workers: wall / CPU [s] | speed-up | efficiency |"
              + (" without --workers: workers, wall / CPU [s] |" if own else ""),
              "|---|---|---|---|---|" + ("---|" if own else "")]
    for r in d["rows"]:
        one = "; ".join(f"{x['wall_s']:.1f} / {x['cpu_s']:.1f}" for x in r["one"])
        two = "; ".join(f"{x['wall_s']:.1f} / {x['cpu_s']:.1f}" for x in r["two"])
        speed = statistics.median(r["speedup"])
        chosen = "; ".join(f"{x['workers']}, {x['wall_s']:.1f} / {x['cpu_s']:.1f}" for x in r.get("default", []))
        lines.append(f"| `{r['command']}` | {one} | {two} | {speed:.2f} | {speed / 2:.2f} |"
                     + (f" {chosen or '—'} |" if own else ""))
    return head + "\n".join(lines)
