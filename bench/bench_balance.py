"""The harmonic balance outside the chain solves, paired against another revision in the same run (a script).

    python bench/bench_balance.py [--base 24acf22] [--repeats 3] [--point-solves 60]

Each measurement runs in its own process, this tree's and the base revision's (a temporary `git worktree` of
``--base``, run with this venv's Python and its ``src`` first on the path) interleaved, each first in turn,
``--repeats`` times; the
best of each is printed with the pair's ratio and the load. CPU time, one BLAS thread:
- one harmonic-balance point (yuan2018 short-term, 2500 N m, 5000 r/min, no Floquet, warm,
  HELIXDYN_CHAIN_SOLVER=compiled, as bench_floors.py's ``hb`` row): the whole solve, the chain solves inside it
  (`chain.solve_chains`) and the rest (the balance, the excitation, the sampling, the position force);
- the Fig. 8 map (`run_sweep` of yuan2018, 7 torques × 361 speeds, 1 worker, error estimate on, as
  bench_floors.py's ``fig8`` row): the whole map and its real balances (`sweep_point.balance` as
  `base_receptance` calls it, every torque and coarse solution).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _timed(module, name):
    """Replace ``module.name`` by a wrapper adding its CPU time to ``spent[0]``; returns (the original, spent)."""
    import time
    original, spent = getattr(module, name), [0.0]

    def timed(*args, **kw):
        c = time.process_time()
        out = original(*args, **kw)
        spent[0] += time.process_time() - c
        return out

    setattr(module, name, timed)
    return original, spent


def point(solves):
    """CPU [ms] of the HB point: best whole solve, the chain solves of that solve, and the best rest."""
    import time

    import numpy as np

    from helixdyn.case import load_case
    from helixdyn.dynamics import chain
    from helixdyn.dynamics.equations import DynamicSystem
    from helixdyn.dynamics.harmonic_balance import solve_harmonic_balance
    from helixdyn.pipeline import run_ltca, system_model
    from helixdyn.system.excitation import MeshExcitation
    from helixdyn.threads import single_blas_thread
    os.environ["HELIXDYN_CHAIN_SOLVER"] = "compiled"
    case = load_case("yuan2018")
    ltca = run_ltca(case, torques=[2500.0], errors="short")
    s = DynamicSystem.build(system_model(case, 2500.0), MeshExcitation.from_ltca(ltca, 2500.0), 5000.0)
    total, chains = [], []
    with single_blas_thread():
        for _ in range(5):
            solve_harmonic_balance(s, stability=False)
        original, spent = _timed(chain, "solve_chains")
        try:
            for _ in range(solves):
                spent[0] = 0.0
                c = time.process_time()
                solve_harmonic_balance(s, stability=False)
                total.append(time.process_time() - c)
                chains.append(spent[0])
        finally:
            chain.solve_chains = original
    i = int(np.argmin(total))
    return {"point_ms": 1e3 * total[i], "point_chains_ms": 1e3 * chains[i],
            "point_rest_ms": 1e3 * min(t - c for t, c in zip(total, chains))}


def fig8():
    """CPU [s] of the Fig. 8 map and of its real balances."""
    import time

    from helixdyn.case import load_case
    from helixdyn.dynamics import base_receptance
    from helixdyn.dynamics.sweep import DEFAULT_TORQUES, run_sweep
    from helixdyn.pipeline import run_ltca
    from helixdyn.threads import single_blas_thread
    case = load_case("yuan2018")
    run_ltca(case, torques=list(DEFAULT_TORQUES), errors="short")  # warm: imports and the body terms' memo
    run_sweep(case, [1000.0, 1025.0], [100.0], workers=1)
    original, spent = _timed(base_receptance, "balance")
    try:
        with single_blas_thread():
            c = time.process_time()
            run_sweep(case, workers=1)
            cpu = time.process_time() - c
    finally:
        base_receptance.balance = original
    return {"fig8_s": cpu, "fig8_balance_s": spent[0]}


def _measure(src, what, solves):
    env = dict(os.environ, PYTHONPATH=str(src) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    code = (f"import json, sys; sys.path.insert(0, {str(HERE)!r}); import bench_balance as b; "
            f"print(json.dumps(b.point({solves}) if {what!r} == 'point' else b.fig8()))")
    out = subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default="24acf22", help="the revision to pair against (default 24acf22)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--point-solves", type=int, default=60)
    ap.add_argument("--skip-fig8", action="store_true")
    args = ap.parse_args(argv)
    root = HERE.parent
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "base"
        subprocess.run(["git", "-C", str(root), "worktree", "add", "--detach", str(base), args.base], check=True,
                       capture_output=True)
        try:
            trees = {"this tree": root / "src", f"base {args.base}": base / "src"}
            best: dict = {name: {} for name in trees}
            for repeat in range(args.repeats):
                for what in ("point",) + (() if args.skip_fig8 else ("fig8",)):
                    for name, src in list(trees.items())[::1 if repeat % 2 == 0 else -1]:  # each first in turn
                        for key, value in _measure(src, what, args.point_solves).items():
                            best[name][key] = min(value, best[name].get(key, float("inf")))
        finally:
            subprocess.run(["git", "-C", str(root), "worktree", "remove", "--force", str(base)], check=False,
                           capture_output=True)
    head, ref = best.values()
    ratios = {key: head[key] / ref[key] for key in head}
    print(json.dumps({"load": [round(load0, 1), round(os.getloadavg()[0], 1)], "best": best,
                      "ratio this / base": ratios}, indent=1))


if __name__ == "__main__":
    main()
