"""Every benchmark figure of this tree against the same figure of the tree of 2026-12-20, paired in one run.

    python bench/bench_pairs.py [--only ROW ...] [--rounds 3] [--long-rounds 2] [--baseline COMMIT] [--out FILE]

A hand-written row of 2026-12-20 was often measured days before (on an idle machine), so a figure measured now at
another load says little about a regression. This script checks the baseline commit (default: the one
bench/extract_baseline.py reads, docs/benchmarks.md's last version of 2026-12-20) out into a temporary worktree and
runs each row on both trees alternately (the order turned each round), in fresh processes: the same work on the
same machine at the same load. A row is either

- a whole command in a fresh process, ``python -m helixdyn.cli ...`` with ``PYTHONPATH=<tree>/src``, timed as
  bench/bench_commands.py does (wall, and CPU of the process and every process under it), each run with an empty
  result cache (``HELIXDYN_CACHE``: a first run, as a user sees it); or
- a group of in-process figures, ``bench/pair_figures.py <tree> GROUP`` (CPU time, one BLAS thread; see there).

Rows (``--only`` picks some; the cheap ones run ``--rounds`` rounds, the long ones ``--long-rounds``): ROWS below.
Where a row runs less than its benchmark (fewer speeds, samples or candidates: the same work per unit), its
``scale`` says so. Every figure records the work both trees did (H, DOF, positions, ...). The whole default run
takes about 25 CPU-minutes (~15 min wall on an idle 2-core machine). Written to
bench/measurements/pairs/<UTC time>.json (after each row, so a run stopped keeps its rows; ``--out`` an existing
file of the same baseline runs the rows picked again and keeps the others) and rendered by
``python docs/doctables.py --write benchmarks-pairs benchmarks-regression``.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from extract_baseline import COMMIT
from timing import tree_run, write_measurements

ROOT = Path(__file__).resolve().parents[1]
HUNTING = "tests/data/hunting_23_57.toml"
BARE = ["-c", "import numpy, scipy, xarray"]
DESIGN_CANDIDATES = 100
TOLERANCE_SAMPLES = 25
NONLINEAR_SPEEDS = "1000:10000:100"  # 91 speeds up and down (the benchmark: 361, 1000:10000:25)

#: name: (what, long row?, scale note, processes {figure: helixdyn arguments (None: the bare imports)} or the
#: pair_figures.py group, derived figures {figure: (kind, a, b)}: a / b of two processes or a − b)
ROWS = {
    "cold-start": ("the main job in a fresh process, with and without figures, and the bare imports", False, "",
                   {"bare-imports": None, "ltca-figures": ["ltca"], "ltca-no-figures": ["ltca", "--no-figures"]},
                   {"cold-figures-ratio": ("/", "ltca-figures", "ltca-no-figures"),
                    "cold-over-bare": ("-", "ltca-figures", "bare-imports")}),
    "long-term": ("`helixdyn ltca --errors long --no-figures` (640 positions × 7 torques)", False, "",
                  {"cmd-long": ["ltca", "--errors", "long", "--no-figures"]}, {}),
    "hunting": ("`helixdyn ltca` of the hunting cycle, z 23/57, iso6, 32 positions per mesh, 3 torques", True, "",
                {"cmd-hunting": ["ltca", HUNTING, "--errors", "iso6", "--positions", "32", "--torque", "300", "1000",
                                 "3000", "--no-figures"]}, {}),
    "coupled": ("`helixdyn ltca --system-deflection --no-figures` over the uncoupled `helixdyn ltca --no-figures`",
                False, "", {"cmd-coupled": ["ltca", "--system-deflection", "--no-figures"],
                            "cmd-uncoupled": ["ltca", "--no-figures"]},
                {"cmd-coupled-ratio": ("/", "cmd-coupled", "cmd-uncoupled")}),
    "nonlinear": ("`helixdyn sweep --mesh nonlinear --torque 300`, 2 workers", True,
                  f"--speed-rpm {NONLINEAR_SPEEDS}: 91 speeds up and down instead of the benchmark's 361 "
                  "(1000:10000:25), the same work per speed",
                  {"cmd-nonlinear": ["sweep", "--mesh", "nonlinear", "--torque", "300", "--speed-rpm",
                                     NONLINEAR_SPEEDS, "--workers", "2", "--no-figures"]}, {}),
    "design": ("`helixdyn design` of bench/bench_design.py's case (3 variables, 5 torques), 2 workers, figures",
               True, f"{DESIGN_CANDIDATES} candidates instead of the benchmark's 200, the same work per candidate",
               {"cmd-design": ["design", "{design}", "--workers", "2"]}, {}),
    "tolerance": ("`helixdyn tolerance --no-figures` (yuan2018, grade 6, 7 torques × 640 positions), 2 workers and 1",
                  True, f"--samples {TOLERANCE_SAMPLES} instead of the benchmark's 100, the same work per sample",
                  {"tolerance-2": ["tolerance", "--samples", str(TOLERANCE_SAMPLES), "--no-figures", "--workers", "2"],
                   "tolerance-1": ["tolerance", "--samples", str(TOLERANCE_SAMPLES), "--no-figures", "--workers",
                                   "1"]}, {}),
    "study": ("`helixdyn study` (the whole paper in one report; not in the default run: ~2 CPU-minutes a run)", True,
              "", {"cmd-study": ["study"]}, {}),
    "ltca": ("`run_ltca(yuan2018)`, short- and long-term sets, whole calls", False, "", "ltca", {}),
    "contact": ("one contact solve over one `cho_factor` of the same n (bench/bench_ltca.py row (a))", False, "",
                "contact", {}),
    "stalls": ("10 × `run_ltca` beside a busy process: slowest / median (bench/bench_ltca.py row (d))", False, "",
               "stalls", {}),
    "hb": ("harmonic balance at 5000 r/min and its Floquet check (bench/bench_dynamics.py)", False, "", "hb", {}),
    "newmark": ("one Newmark step (bench/bench_dynamics.py)", False, "", "newmark", {}),
    "sweep-point": ("the linear sweep's CPU per speed point (1 worker, LTCA given, no error estimate)", False,
                    "73 and 19 speeds", "sweep-point", {}),
    "fig8": ("the Fig. 8 map, `run_sweep(yuan2018, workers=1)`", True,
             "every fourth speed (91 of the 361), the same work per speed", "fig8", {}),
}
DEFAULT = [name for name in ROWS if name != "study"]


def design_case(tree: Path, folder: Path) -> Path:
    """bench/bench_design.py's case file built from `tree`'s own yuan2018.toml (each tree reads a case it knows)."""
    sys.path.insert(0, str(ROOT / "bench"))
    from bench_design import DESIGN
    text = (tree / "src" / "helixdyn" / "cases" / "yuan2018.toml").read_text(encoding="utf-8")
    head, _, tail = text.partition("\n[design]")
    rest = tail[tail.index("\n# ---- Gear"):] if tail else ""
    path = folder / "design.toml"
    path.write_text(head + rest + DESIGN.replace("candidates = 200", f"candidates = {DESIGN_CANDIDATES}"),
                    encoding="utf-8")
    return path


def _process(cmd, tree: Path, tmp: Path) -> dict:
    """Wall and CPU [s] of `cmd` and every process under it, run from `tree` with its sources first on the path and
    an empty result cache; the end of its stderr if it fails. CPU: the larger of the processes' times sampled every
    0.1 s (as bench/bench_workers.py does; misses the last 0.1 s of each) and the children's resource usage (exact
    for every process waited for)."""
    import resource
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cache = Path(tempfile.mkdtemp(dir=tmp))
    env = {**os.environ, "PYTHONPATH": str(tree / "src"), "HELIXDYN_CACHE": str(cache)}
    with tempfile.TemporaryFile(dir=tmp) as err:
        wall, sampled, code = tree_run(cmd, cwd=tree, env=env, stderr=err)
        err.seek(0)
        message = err.read().decode(errors="replace").strip().splitlines()
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    waited = r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime  # exact for the processes waited for
    shutil.rmtree(cache, ignore_errors=True)
    if code != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd[2:]))} exited with {code}: {message[-1] if message else ''}")
    return dict(wall=wall, cpu=max(waited, sampled))


def run_row(name: str, tree: Path, tmp: Path) -> dict:
    """{figure: dict(value, unit, clock, work)} of row `name` on `tree` (one round)."""
    _, _, _, processes, derived = ROWS[name]
    if isinstance(processes, str):
        run = subprocess.run([sys.executable, str(ROOT / "bench" / "pair_figures.py"), str(tree), processes],
                             cwd=ROOT / "bench", capture_output=True, text=True)
        if run.returncode != 0:
            raise RuntimeError(run.stderr.strip().splitlines()[-1] if run.stderr.strip() else "failed")
        return json.loads(run.stdout.strip().splitlines()[-1])
    out = {}
    for key, args in processes.items():
        if args is None:
            cmd = [sys.executable, *BARE]
        else:
            folder = Path(tempfile.mkdtemp(dir=tmp))
            args = [str(design_case(tree, folder)) if a == "{design}" else a for a in args]
            cmd = [sys.executable, "-m", "helixdyn.cli", *args, "--out", str(folder / "out")]
        t = _process(cmd, tree, tmp)
        out[key] = dict(value=t["cpu"], unit="s", clock="cpu", wall=t["wall"], work={})
    for key, (kind, a, b) in derived.items():
        value = out[a]["value"] / out[b]["value"] if kind == "/" else out[a]["value"] - out[b]["value"]
        wall = out[a]["wall"] / out[b]["wall"] if kind == "/" else out[a]["wall"] - out[b]["wall"]
        out[key] = dict(value=value, unit="×" if kind == "/" else "s", clock="cpu", wall=wall, work={})
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default=COMMIT, help="the commit to pair against (default: %(default)s)")
    ap.add_argument("--only", nargs="+", choices=sorted(ROWS), help=f"these rows (default: {' '.join(DEFAULT)})")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of the cheap rows (default %(default)s)")
    ap.add_argument("--long-rounds", type=int, default=2, help="rounds of the long rows (default %(default)s)")
    ap.add_argument("--out", type=Path, default=None,
                    help="the file to write (default bench/measurements/pairs/<UTC time>.json); an existing one "
                         "of the same baseline keeps its rows but those run again")
    args = ap.parse_args(argv)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("stopped"))  # the temporary worktree is removed on the way
    load0 = os.getloadavg()[0]
    sys.path.insert(0, str(ROOT / "bench"))
    rows, out = [], args.out
    if out is not None and out.exists():
        kept = json.loads(out.read_text(encoding="utf-8"))
        if kept.get("baseline") != args.baseline or "rows" not in kept:
            sys.exit(f"{out} holds pairs against {kept.get('baseline')}, not {args.baseline}")
        rows = [r for r in kept["rows"] if r["name"] not in (args.only or DEFAULT)]
        load0 = kept["load"][0]  # the load when the file was begun
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        base = tmp / "base"
        subprocess.run(["git", "worktree", "add", "--detach", str(base), args.baseline], cwd=ROOT, check=True,
                       capture_output=True)
        try:
            for name in args.only or DEFAULT:
                what, long, scale = ROWS[name][:3]
                rounds = args.long_rounds if long else args.rounds
                runs = {"baseline": [], "this": []}
                failed = {}
                row_load0, row_t0 = os.getloadavg()[0], time.perf_counter()
                for i in range(rounds):
                    order = (("baseline", base), ("this", ROOT))
                    for tree_name, tree in order if i % 2 == 0 else order[::-1]:
                        if tree_name in failed:
                            continue
                        try:
                            runs[tree_name].append(run_row(name, tree, tmp))
                        except (RuntimeError, json.JSONDecodeError, IndexError) as error:
                            failed[tree_name] = str(error)[-300:]
                            print(f"{name} round {i + 1} {tree_name}: FAILED {failed[tree_name]}", flush=True)
                            continue
                        brief = {k: v["value"] if v["value"] is None else round(v["value"], 4)
                                 for k, v in runs[tree_name][-1].items()}
                        print(f"{name} round {i + 1} {tree_name}: {brief} (load {os.getloadavg()[0]:.2f})",
                              flush=True)
                rows.append(dict(name=name, what=what, scale=scale, rounds=rounds, runs=runs, failed=failed,
                                 load=[round(row_load0, 2), round(os.getloadavg()[0], 2)],
                                 wall_s=round(time.perf_counter() - row_t0, 1)))
                out = write_measurements("pairs", dict(load0=load0, baseline=args.baseline, rows=rows), out)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(base)], cwd=ROOT, check=False)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
