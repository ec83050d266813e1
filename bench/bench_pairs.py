"""The in-process solver figures of this tree against those of the tree of 2026-12-20, paired in one run.

    python bench/bench_pairs.py [--baseline COMMIT] [--rounds 3]

A hand-written row of 2026-12-20 was often measured days before (on an idle machine), so a figure measured now
at another load says little about a regression. This script checks the baseline commit (default: the one
bench/extract_baseline.py reads, docs/benchmarks.md's last version of 2026-12-20) out into a temporary worktree
and runs bench/pair_figures.py on both trees alternately, `rounds` times each, in fresh processes: the same
work on the same machine at the same load. Written to bench/measurements/pairs/<UTC time>.json and rendered by
``python docs/doctables.py --write benchmarks-pairs``.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from extract_baseline import COMMIT
from timing import write_measurements

ROOT = Path(__file__).resolve().parents[1]


def figures(tree: Path) -> dict:
    run = subprocess.run([sys.executable, str(ROOT / "bench" / "pair_figures.py"), str(tree)], cwd=tree,
                         capture_output=True, text=True, check=True)
    return json.loads(run.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default=COMMIT, help="the commit to pair against (default: %(default)s)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "base"
        subprocess.run(["git", "worktree", "add", "--detach", str(base), args.baseline], cwd=ROOT, check=True,
                       capture_output=True)
        try:
            runs = {"baseline": [], "this": []}
            for i in range(args.rounds):
                for name, tree in (("baseline", base), ("this", ROOT)):
                    runs[name].append(figures(tree))
                    print(f"round {i + 1} {name}: {json.dumps(runs[name][-1], ensure_ascii=False)}", flush=True)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(base)], cwd=ROOT, check=False)
    path = write_measurements("pairs", dict(load0=load0, baseline=args.baseline, rounds=args.rounds, runs=runs),
                              args.out)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
