"""Generated tables of docs/benchmarks.md: solver figures against their floor and a peer, and whole commands against
the floor of a bare import of the stack (see docs/doctables.py).

A benchmark cannot be re-timed in a test, so each table is rendered from the newest checked-in measurements file
of its script (``bench/bench_floors.py`` → bench/measurements/<date>.json, ``bench/bench_commands.py`` →
bench/measurements/commands/, with the main job's rows from ``bench/bench_cold_start.py``'s file); the test
checks that the doc says what the files say.
"""
from __future__ import annotations

import re
import statistics

from doctables import newest_measurements, table


def _g(value: float) -> str:
    return f"{value:.3g}"


def _solver_lines(rows) -> list[str]:
    """The table of solver rows: measured, floor and its bound, their ratio, the peer and its ratio to ours (a row
    whose solve failed says so)."""
    lines = ["| what | measured | floor | bound of the floor | measured / floor | peer | peer / measured |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["measured"] is None:
            lines.append(f"| {r['what']} | failed | — | — | — | none run | — |")
            continue
        wall = " (wall)" if r.get("clock") == "wall" else ""
        peer = (f"{r['peer_name']}: {_g(r['peer'])} {r['unit']}" if r["peer"] is not None else
                r.get("peer_name") or "none run")
        ratio = _g(r["peer"] / r["measured"]) if r["peer"] is not None else "—"
        lines.append(f"| {r['what']} | {_g(r['measured'])} {r['unit']}{wall} | {_g(r['floor'])} {r['unit']} | "
                     f"{r['bound']} | {_g(r['measured'] / r['floor'])} | {peer} | {ratio} |")
    return lines


@table("benchmarks-floors")
def floors() -> str:
    d = newest_measurements()
    head = (f"Measured {d['date']} by `python bench/bench_floors.py` (`{d['file']}`), 1-minute load "
            f"{d['load'][0]:g} before and {d['load'][1]:g} after, {d['machine']}; single-thread dgemm "
            f"{d['dgemm_GFLOPs']:.1f} GFLOP/s, DRAM copy bandwidth {d['bandwidth_GBs']:.1f} GB/s, both measured "
            "in the same run. CPU time unless the row says wall. The peer ratio is the peer's time over ours "
            "(above 1: helixdyn is faster).\n\n")
    return head + "\n".join(_solver_lines(d["rows"]))


def _solver_head(d, command, clocks) -> str:
    return (f"Measured {d['date']} by `{command}` (`{d['file']}`, source tree {d['commit']}), 1-minute load "
            f"{d['load'][0]:g} before and {d['load'][1]:g} after, {d['machine']}; single-thread dgemm "
            f"{d['dgemm_GFLOPs']:.1f} GFLOP/s measured in the same run. {clocks} The peer ratio is the peer's time "
            "over ours (above 1: helixdyn is faster).\n\n")


@table("benchmarks-ltca")
def ltca() -> str:
    d = newest_measurements("ltca")
    command = "python bench/bench_ltca.py" + (" --quick" if d.get("quick") else "")
    head = _solver_head(d, command, "Wall time (the best of interleaved batches for one solve, the median of "
                                    "repeated runs for `solve_seconds`); the contact solves on one BLAS thread.")
    return head + "\n".join(_solver_lines(d["rows"]))


@table("benchmarks-dynamics")
def dynamics() -> str:
    d = newest_measurements("dynamics")
    head = _solver_head(d, "python bench/bench_dynamics.py", "CPU time on one BLAS thread (the best of a few "
                                                             "calls) unless the row says wall.")
    return head + "\n".join(_solver_lines(d["rows"]))


def _median(runs, key="cpu_s") -> float:
    return statistics.median(r[key] for r in runs)


#: rows whose peer ratio is a wall-time ratio (the peer is the same work on fewer workers)
WALL_PEERS = ("tolerance",)


def _command_line(r, what, command, target, floor_cpu, peer=None, peer_name="", clock="cpu_s") -> str:
    cpu, wall = _median(r, "cpu_s"), _median(r, "wall_s")
    if peer:
        ratio = f"{_median(peer, clock) / _median(r, clock):.2f}" + (" (wall)" if clock == "wall_s" else "")
        peer_text = f"{peer_name}: {_median(peer, 'cpu_s'):.2f} s CPU, {_median(peer, 'wall_s'):.2f} s wall"
    else:
        ratio, peer_text = "—", "none run"
    return (f"| {what} | `{command}` | {cpu:.2f} s CPU, {wall:.2f} s wall | {floor_cpu:.2f} s CPU | "
            f"{cpu / floor_cpu:.1f} | {peer_text} | {ratio} | {target} |")


@table("benchmarks-commands")
def commands() -> str:
    d = newest_measurements("commands")
    cold = newest_measurements("cold_start")
    head = (f"Measured {d['date']} by `python bench/bench_commands.py` (`{d['file']}`), {d['repeat']} run(s) of each "
            f"command (median), 1-minute load {d['load'][0]:g} before and {d['load'][1]:g} after, {d['machine']}; "
            f"the main job's rows from `{cold['file']}` ({cold['date']}, load {cold['load'][0]:g}–"
            f"{cold['load'][1]:g}; `python bench/bench_cold_start.py`). Whole processes; CPU of the process and "
            "every process under it. The floor is a bare `python -c \"import numpy, scipy, xarray\"` timed next to "
            "the row (the least a command that writes an xarray file costs); the peer ratio is the peer's time "
            "over ours, CPU unless marked wall.\n\n")
    lines = ["| what | command | measured | floor | measured / floor | peer | peer / measured | target |",
             "|---|---|---|---|---|---|---|---|"]
    runs, bare = cold["runs"], _median(cold["runs"]["bare imports"])
    base = "baseline ltca" if "baseline ltca" in runs else None
    lines.append(_command_line(runs["ltca"], "main job, figures included", "helixdyn ltca", "< 3 s wall", bare,
                               runs.get(base) if base else None, f"the tree of commit {cold.get('baseline')}"))
    lines.append(_command_line(runs["ltca --no-figures"], "the same without figures", "helixdyn ltca --no-figures",
                               "—", bare, runs.get("baseline ltca --no-figures"),
                               f"the tree of commit {cold.get('baseline')}"))
    for r in d["rows"]:
        clock = "wall_s" if r["name"] in WALL_PEERS else "cpu_s"
        command = re.sub(r"\S*/tmp\w*/", "", r["command"])  # a case written to a temporary folder: its name
        lines.append(_command_line(r["runs"], r["what"], command, r["target"], _median(r["floor"]), r["peer"],
                                   r["peer_name"], clock))
    return head + "\n".join(lines)
