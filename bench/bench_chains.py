"""The chains' elimination (`dynamics.chain`) measured alone, optionally paired against another checkout.

    python bench/bench_chains.py [--against DIR] [--rounds 3] [--fig8]

Rows (CPU time, one BLAS thread, best of the repeats in each round):
- per (ω, Ω) pair for all of yuan2018's six chains (its 2500 N m short-term context, 40 speeds × 31 harmonics =
  1240 pairs as a sweep block solves them), the compiled kernel and the numpy elimination;
- the chain part of the harmonic-balance point (yuan2018, 2500 N m, 5000 r/min, its H harmonics): `solve_chains`
  alone and the whole `harmonic_balance._chain_receptances` (with its full residual), warm, compiled kernel; and
  the whole point (`solve_harmonic_balance`, no Floquet) warm on the chains and as it runs by default (SuperLU
  per harmonic): with numba's warm load (below) they give the points a process must solve to repay the load;
- numba's load in a fresh process (import of `chain_kernel` and its first call): cold (an empty numba cache:
  compile) and warm (the cache the cold run wrote);
- with ``--fig8``: the Fig. 8 map as bench_floors.py's row times it (`run_sweep` of yuan2018, 1 worker, error
  estimate on, in a process warmed by its LTCA and a 2-speed sweep, so numba's load falls inside the timed run),
  CPU [s] of the run alone (without the full-LU peer).

``--interleave DIR``: the per-pair and harmonic-balance `solve_chains` rows of this tree and of ``DIR``'s
`dynamics/chain.py` and `chain_kernel.py` (loaded beside this tree's, under other names) alternated call by call
in one process, best of each: the pairing that the load disturbs least.

``--against DIR``: the same rows measured with ``DIR/src`` on the path (a second checkout, e.g.
``git worktree add /tmp/base 24acf22``), each round running this tree and that one one after the other in fresh
processes, and the ratios (this / that) of each round's rows; pairs measured at the same moment of the load.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
LOAD = """
import time, numpy as np
c = time.process_time()
from helixdyn.dynamics import chain
ch = chain.chains(*[__import__('scipy.sparse', fromlist=['x']).identity(2, format='csc')] * 4, np.ones(2))
import os; os.environ['HELIXDYN_CHAIN_SOLVER'] = 'compiled'
c1 = time.process_time()
chain.solve_chains(ch, np.ones(3), np.ones(3))
print(time.process_time() - c1)
"""


def _best(fn, repeat):
    times = []
    for _ in range(repeat):
        c = time.process_time()
        fn()
        times.append(time.process_time() - c)
    return min(times)


def fig8():
    """CPU [s] of the default Fig. 8 map, timed as `floors_sweep.fig8_row` times it."""
    from helixdyn.case import load_case
    from helixdyn.dynamics.sweep import DEFAULT_TORQUES, run_sweep
    from helixdyn.pipeline import run_ltca
    case = load_case("yuan2018")
    run_ltca(case, torques=list(DEFAULT_TORQUES), errors="short")
    run_sweep(case, [1000.0, 1025.0], [100.0], workers=1)
    c = time.process_time()
    run_sweep(case, workers=1)
    return time.process_time() - c


def measure(repeat=5):
    """The rows of this process's helixdyn (a dict of numbers)."""
    from helixdyn.case import load_case
    from helixdyn.dynamics import base_receptance, chain, harmonic_balance
    from helixdyn.dynamics.run import operating_point
    from helixdyn.dynamics.sweep_point import build_context
    from helixdyn.pipeline import run_ltca
    from helixdyn.threads import single_blas_thread
    case = load_case("yuan2018")
    op = operating_point(case, 2500.0, run_ltca(case, torques=[2500.0], errors="short"), speed_rpm=5000.0)
    ctx = build_context(op)
    chains = chain.chains(*base_receptance.base_matrices(ctx), ctx.V)
    om = np.linspace(1000.0, 10000.0, 40) * 2 * np.pi / 60
    w = (np.arange(1, 32)[None, :] * (ctx.order * om)[:, None]).ravel()
    o = np.repeat(om, 31)
    out = {}
    s = op["system"]
    H = s.mesh.response_harmonics()
    wh = np.arange(1, H + 1) * s.fundamental
    with single_blas_thread():
        for kernel in ("compiled", "numpy"):
            os.environ["HELIXDYN_CHAIN_SOLVER"] = kernel
            chain.solve_chains(chains, w[:64], o[:64])
            out[f"pair_us_{kernel}"] = 1e6 * _best(lambda: chain.solve_chains(chains, w, o), repeat) / w.size
        os.environ["HELIXDYN_CHAIN_SOLVER"] = "compiled"
        u = np.zeros((wh.size, s.n_free), complex)
        harmonic_balance._chain_receptances(s, wh, u)
        hb = s.derived("receptance_chains", None)[0]
        out["hb_solve_chains_ms"] = 1e3 * _best(lambda: chain.solve_chains(hb, wh, s.speed), 5 * repeat)
        out["hb_chain_receptances_ms"] = 1e3 * _best(lambda: harmonic_balance._chain_receptances(s, wh, u),
                                                     5 * repeat)
        out["hb_point_compiled_ms"] = 1e3 * _best(lambda: harmonic_balance.solve_harmonic_balance(
            s, stability=False), 3 * repeat)
        os.environ["HELIXDYN_CHAIN_SOLVER"] = "auto"  # a point's H pairs: SuperLU per harmonic
        lu = s.with_speed(s.speed)
        out["hb_point_default_ms"] = 1e3 * _best(lambda: harmonic_balance.solve_harmonic_balance(
            lu, stability=False), 3 * repeat)
    os.environ.pop("HELIXDYN_CHAIN_SOLVER")
    out["hb_harmonics"] = H
    out["pairs"] = w.size
    return out


def _other_chain(src):
    """``src``'s `chain` module, loaded beside this tree's (its compiled kernel under another name)."""
    import importlib.util
    import types
    base = Path(src) / "src" / "helixdyn" / "dynamics"
    spec = importlib.util.spec_from_file_location("other_chain_kernel", base / "chain_kernel.py")
    kernel = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(kernel)
    text = (base / "chain.py").read_text().replace("from ..kernel_choice import", "from helixdyn.kernel_choice import")
    text = text.replace("from . import chain_kernel", "import sys; chain_kernel = sys.modules['other_chain_kernel']")
    module = types.ModuleType("other_chain")
    sys.modules["other_chain_kernel"] = kernel
    sys.modules["other_chain"] = module  # its dataclass looks its module up
    exec(compile(text, str(base / "chain.py"), "exec"), module.__dict__)
    return module


def interleaved(src, repeat=15):
    """{row: (this, that)} of the per-pair (compiled, numpy) and the harmonic-balance point's `solve_chains` [µs a
    pair, ms], this tree's chain module and ``src``'s alternated in one process."""
    from helixdyn.case import load_case
    from helixdyn.dynamics import base_receptance, chain
    from helixdyn.dynamics.run import operating_point
    from helixdyn.dynamics.sweep_point import build_context
    from helixdyn.pipeline import run_ltca
    from helixdyn.threads import single_blas_thread
    other = _other_chain(src)
    case = load_case("yuan2018")
    op = operating_point(case, 2500.0, run_ltca(case, torques=[2500.0], errors="short"), speed_rpm=5000.0)
    ctx = build_context(op)
    mats = base_receptance.base_matrices(ctx)
    ours, theirs = chain.chains(*mats, ctx.V), other.chains(*mats, ctx.V)
    om = np.linspace(1000.0, 10000.0, 40) * 2 * np.pi / 60
    w = (np.arange(1, 32)[None, :] * (ctx.order * om)[:, None]).ravel()
    o = np.repeat(om, 31)
    s = op["system"]
    wh = np.arange(1, s.mesh.response_harmonics() + 1) * s.fundamental
    cases = {"pair_us_compiled": ("compiled", w, o, 1e6 / w.size), "pair_us_numpy": ("numpy", w, o, 1e6 / w.size),
             "hb_solve_chains_ms": ("compiled", wh, np.full(wh.size, s.speed), 1e3)}
    best = {k: [np.inf, np.inf] for k in cases}
    with single_blas_thread():
        for r in range(repeat):
            for key, (kernel, ww, oo, unit) in cases.items():
                if key == "pair_us_numpy" and r >= max(3, repeat // 5):
                    continue
                os.environ["HELIXDYN_CHAIN_SOLVER"] = kernel
                for j, (module, chs) in enumerate(((chain, ours), (other, theirs))):
                    if r == 0:
                        module.solve_chains(chs, ww[:40], oo[:40])
                    c = time.process_time()
                    module.solve_chains(chs, ww, oo)
                    best[key][j] = min(best[key][j], (time.process_time() - c) * unit)
    os.environ.pop("HELIXDYN_CHAIN_SOLVER")
    return best


def load_times(src=None):
    """numba's load [s CPU] in fresh processes: (cold: an empty cache, warm: the cache the cold run wrote)."""
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = str(Path(src) / "src")
    with tempfile.TemporaryDirectory() as cache:
        env["NUMBA_CACHE_DIR"] = cache
        run = [sys.executable, "-c", LOAD]
        cold, warm = (float(subprocess.run(run, env=env, capture_output=True, text=True, check=True).stdout)
                      for _ in range(2))
    return cold, warm


def one(src=None, repeat=5, with_fig8=False):
    """The rows of a fresh process on this tree (or on ``src``'s)."""
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = str(Path(src) / "src")

    def inner(*flag):
        got = subprocess.run([sys.executable, __file__, *flag], env=env, capture_output=True, text=True, check=True)
        return json.loads(got.stdout.strip().splitlines()[-1])
    row = inner("--inner", str(repeat))
    if with_fig8:
        row["fig8_cpu_s"] = inner("--inner-fig8")["fig8_cpu_s"]
    row["load_cold_s"], row["load_warm_s"] = load_times(src)
    return row


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--against", help="a second checkout to pair against (its src/ on the path)")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--fig8", action="store_true", help="also the Fig. 8 map's CPU in a fresh process")
    p.add_argument("--interleave", help="a second checkout whose chain module runs alternated with this one's")
    p.add_argument("--inner", type=int, help=argparse.SUPPRESS)
    p.add_argument("--inner-fig8", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.inner:
        print(json.dumps(measure(a.inner)))
        return
    if a.inner_fig8:
        print(json.dumps({"fig8_cpu_s": fig8()}))
        return
    print(f"load average at start: {os.getloadavg()}")
    if a.interleave:
        for key, (this, that) in interleaved(a.interleave).items():
            print(f"interleaved {key}: this {this:.3f}, that {that:.3f}, ratio {this / that:.3f}")
        print(f"load average at end: {os.getloadavg()}")
        return
    for r in range(a.rounds):
        this = one(repeat=a.repeat, with_fig8=a.fig8)
        print(f"round {r + 1} this:  {json.dumps(this)}")
        if a.against:
            that = one(a.against, a.repeat, a.fig8)
            print(f"round {r + 1} that:  {json.dumps(that)}")
            print(f"round {r + 1} ratio: " + ", ".join(f"{k} {this[k] / that[k]:.3f}" for k in this
                                                       if k not in ("pairs", "hb_harmonics")))
    print(f"load average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
