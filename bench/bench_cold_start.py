"""Cold-start profile of the main job: where ``helixdyn ltca`` spends its time before and around the LTCA.

    python bench/bench_cold_start.py [--repeat 5] [--baseline TREE] [--out FILE] [-- extra ltca arguments]

Runs, interleaved so that they share the machine's load, the console script with and without figures and a bare
``python -c "import numpy, scipy, xarray"`` (the floor of any xarray tool), each as a whole process, and prints
wall and CPU time (the children's ``getrusage``) with the ratios of the acceptance of issue #25: figures / no
figures (≤ 1.3) and ltca − bare imports (≤ 1.5 s). Then one ``python -X importtime`` run of the job without figures:
the largest top-level imports and whether dask, distributed and matplotlib were imported at all; and one run of the
job with figures through `cold_start_timeline.py`: the timeline of its processes (main, figure worker, the worker's
forked copy) — when the worker forks and is warm, the LTCA, the write of ltca.nc and each figure, with each
process's CPU time — and from it how much of the figures' work comes after the LTCA.
Also timed: a refused run (``--out`` a file) with and without figures, which should cost the same (every input
is checked before the figure worker forks). ``--baseline TREE`` adds the same ltca runs with figures and without
and the refused one of another source tree (``TREE/src`` first on the import path, e.g. an exported older
commit), interleaved with the others, and their paired ratios. The figures are written to
bench/measurements/cold_start/<date>T<time>.json, from which docs/benchmarks.md's table ``benchmarks-cold-start`` is
rendered. Both trees' modules are compiled to bytecode first (`_compile`).
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
#: a file given as ``--out``: the refused run (every input is checked before the figure worker forks)
REFUSED = "a-file-not-a-folder"
PROBE = ("import sys; from helixdyn.cli import main; code = main(sys.argv[1:]); "
         "print(*(m in sys.modules for m in ('dask', 'distributed', 'matplotlib')), file=sys.stderr)")


def _commit_of(tree):
    """The short commit of a git checkout ``tree`` (the folder's name when it is not one)."""
    run = subprocess.run(["git", "-C", tree, "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    return run.stdout.strip() if run.returncode == 0 else os.path.basename(os.path.abspath(tree))


def _timed(cmd, env=None):
    """(wall, CPU) of one process; a refused run (its argv ends in the file `REFUSED`) must exit with 2."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    code = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env).returncode
    wall = time.perf_counter() - t0
    if code != (2 if os.path.basename(cmd[-1]) == REFUSED else 0):
        raise SystemExit(f"{' '.join(cmd)} exited with {code}")
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _arguments():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--baseline", metavar="TREE", help="source tree to pair against (TREE/src on the path)")
    today = datetime.datetime.now(datetime.UTC)
    ap.add_argument("--out", default=os.path.join(HERE, "measurements", "cold_start", f"{today:%Y-%m-%dT%H%M}.json"))
    ap.add_argument("extra", nargs="*", help="extra arguments for helixdyn ltca")
    return ap.parse_args(), today


def _import_profile(args, out):
    proc = subprocess.run([sys.executable, "-X", "importtime", "-c", PROBE, "ltca", "--no-figures", *args,
                           "--out", out], capture_output=True, text=True, check=True)
    rows = []
    for line in proc.stderr.splitlines():
        m = re.match(r"import time:\s+(\d+) \|\s+(\d+) \|( *)(\S+)", line)
        if m and len(m.group(3)) == 1:  # imported by the job itself (top level)
            rows.append((int(m.group(2)) / 1e6, m.group(4)))
    flags = proc.stderr.strip().splitlines()[-1].split()
    return sorted(rows, reverse=True), dict(zip(("dask", "distributed", "matplotlib"), flags))


def _timeline(args, tmp):
    """The events of one ``ltca`` run with figures (`cold_start_timeline.py`), in time order, and its summary."""
    events = os.path.join(tmp, "events.jsonl")
    subprocess.run([sys.executable, os.path.join(HERE, "cold_start_timeline.py"), events, "ltca", *args, "--out",
                    os.path.join(tmp, "f"), "--force"], check=True, stdout=subprocess.DEVNULL)
    with open(events, encoding="utf-8") as f:
        rows = sorted((json.loads(line) for line in f), key=lambda r: r["t_s"])
    names = {"main": "main"}  # the other processes in their order of appearance: the figure worker, its copy
    for r in rows:
        r["process"] = names.setdefault(r["process"], ("figure worker", "worker's copy")[min(len(names) - 1, 1)])
    at = {r["event"]: r for r in rows if r["process"] == "main"}
    drawn = [r for r in rows if r["event"].startswith("figure ") and r["event"].endswith(" end")]
    last = {r["process"]: r["cpu_s"] for r in drawn}  # each drawing process's CPU at its last figure
    ltca_end = at["LTCA end"]["t_s"]
    warm = next(r for r in rows if r["event"] == "worker warm-up end")
    summary = {"worker warm before the LTCA's end [s]": ltca_end - warm["t_s"],
               "main: LTCA end to ltca.nc written [s]": at["write ltca.nc end"]["t_s"] - ltca_end,
               "figures: LTCA end to the last figure [s]": max(r["t_s"] for r in drawn) - ltca_end,
               "command: LTCA end to exit [s]": at["command done"]["t_s"] - ltca_end,
               "CPU of the worker and its copy [s]": sum(last.values())}
    return rows, summary


def _commands(a, tmp):
    """{name: (argv, environment)} of the processes to time (every ltca as ``python -m helixdyn.cli``)."""
    job = [sys.executable, "-m", "helixdyn.cli", "ltca", *a.extra]
    cmds = {"bare imports": ([sys.executable, "-c", "import numpy, scipy, xarray"], None),
            "ltca --no-figures": ([*job, "--no-figures", "--out", os.path.join(tmp, "a"), "--force"], None),
            "ltca": ([*job, "--out", os.path.join(tmp, "b"), "--force"], None)}
    blocker = os.path.join(tmp, REFUSED)
    with open(blocker, "w", encoding="utf-8") as f:
        f.write("not a folder\n")
    cmds["refused ltca --no-figures"] = ([*job, "--no-figures", "--out", blocker], None)
    cmds["refused ltca"] = ([*job, "--out", blocker], None)
    if a.baseline:
        env = {**os.environ, "PYTHONPATH": os.path.join(os.path.abspath(a.baseline), "src")}
        cmds["baseline ltca --no-figures"] = ([*job, "--no-figures", "--out", os.path.join(tmp, "c"), "--force"], env)
        cmds["baseline ltca"] = ([*job, "--out", os.path.join(tmp, "d"), "--force"], env)
        cmds["baseline refused ltca"] = ([*job, "--out", blocker], env)
    return cmds


def _compile(trees) -> None:
    """The bytecode of every module of the source trees timed, written before the runs: a fresh checkout (or a
    shell with ``PYTHONDONTWRITEBYTECODE`` set, in which no run writes it) would otherwise compile each module
    of its tree on every run, and that would be timed as the tree's start-up; an installed package has its
    bytecode."""
    import compileall
    for tree in trees:
        compileall.compile_dir(os.path.join(os.path.abspath(tree), "src"), quiet=1)


def main() -> None:
    a, today = _arguments()
    _compile([os.path.dirname(HERE)] + ([a.baseline] if a.baseline else []))
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        cmds = _commands(a, tmp)
        runs = {name: [] for name in cmds}
        for cmd, env in cmds.values():  # warm the caches (files, LTCA cache) once
            _timed(cmd, env)
        for _ in range(a.repeat):
            for name, (cmd, env) in cmds.items():
                runs[name].append(_timed(cmd, env))
        profile, flags = _import_profile(a.extra, os.path.join(tmp, "e"))
        timeline, overlap = _timeline(a.extra, tmp)
    load1 = os.getloadavg()
    print(f"helixdyn ltca {' '.join(a.extra)}: {a.repeat} runs each, interleaved, {os.cpu_count()} cores, "
          f"load average {load0[0]:.2f} before, {load1[0]:.2f} after")
    print(f"{'process':<28}{'wall median [s]':>16}{'wall min':>10}{'CPU median [s]':>16}")
    for name, rs in runs.items():
        walls, cpus = [r[0] for r in rs], [r[1] for r in rs]
        print(f"{name:<28}{statistics.median(walls):16.2f}{min(walls):10.2f}{statistics.median(cpus):16.2f}")

    def paired(a_name, b_name, i=0, how=lambda x, y: x / y):
        return statistics.median(how(x[i], y[i]) for x, y in zip(runs[a_name], runs[b_name]))
    ratios = {"figures / no figures (wall)": paired("ltca", "ltca --no-figures"),
              "ltca - bare imports (wall) [s]": paired("ltca", "bare imports", how=lambda x, y: x - y),
              "ltca - bare imports (CPU) [s]": paired("ltca", "bare imports", 1, lambda x, y: x - y),
              "refused run: figures / no figures (wall)": paired("refused ltca", "refused ltca --no-figures")}
    if a.baseline:
        ratios["baseline: figures / no figures (wall)"] = paired("baseline ltca", "baseline ltca --no-figures")
        ratios["baseline: ltca - bare imports (wall) [s]"] = paired("baseline ltca", "bare imports",
                                                                    how=lambda x, y: x - y)
        ratios["ltca / baseline ltca (wall)"] = paired("ltca", "baseline ltca")
        ratios["ltca / baseline ltca (CPU)"] = paired("ltca", "baseline ltca", 1)
        ratios["refused ltca / baseline (wall)"] = paired("refused ltca", "baseline refused ltca")
    for k, v in ratios.items():
        print(f"{k}: {v:.2f}  (median of pairs)")
    print("targets: figures / no figures <= 1.3, ltca - bare imports <= 1.5 s")
    print("imported by the job without figures: " + ", ".join(f"{k} {v}" for k, v in flags.items()))
    print("largest top-level imports (cumulative, one run):")
    for sec, name in profile[:10]:
        print(f"  {sec:7.3f} s  {name}")
    print("timeline of one run with figures (wall since start, the process's own CPU):")
    for r in timeline:
        print(f"  {r['t_s']:7.3f} s  {r['process']:<14} CPU {r['cpu_s']:6.3f} s  {r['event']}")
    for k, v in overlap.items():
        print(f"{k}: {v:.3f}")
    out = {"date": f"{today:%Y-%m-%d %H:%M} UTC", "load": [round(load0[0], 2), round(load1[0], 2)],
           "machine": f"{platform.machine()}, {os.cpu_count()} CPUs", "repeat": a.repeat,
           "baseline": _commit_of(a.baseline) if a.baseline else None,
           "runs": {k: [{"wall_s": w, "cpu_s": c} for w, c in v] for k, v in runs.items()}, "ratios": ratios,
           "imports": [{"module": name, "cumulative_s": sec} for sec, name in profile[:10]], "imported": flags,
           "timeline": timeline, "overlap": overlap}
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w", encoding="utf-8") as f:
        f.write(json.dumps(out, indent=1) + "\n")
    print(f"written to {a.out}")


if __name__ == "__main__":
    main()
