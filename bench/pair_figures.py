"""Child of bench/bench_pairs.py (not run by hand): the in-process figures of one source tree, as JSON on stdout.

    python bench/pair_figures.py TREE

Imports helixdyn from TREE/src (an older tree too: the LTCA entry is looked up where that tree has it) and times,
CPU on one BLAS thread, the best of a few calls: `run_ltca(yuan2018)` (the default short-term run), the harmonic
balance at 5000 r/min (short-term 2500 N m, long-term 2500 and 300 N m, no Floquet) with its H, and one Newmark
step with its set-up (256 steps per cycle, 4000 steps).
"""
import json
import sys
import time

sys.path.insert(0, sys.argv[1] + "/src")
from timing import best  # noqa: E402 (this script's folder, bench/)

from helixdyn.case import load_case  # noqa: E402
from helixdyn.dynamics.equations import DynamicSystem  # noqa: E402
from helixdyn.dynamics.harmonic_balance import solve_harmonic_balance  # noqa: E402
from helixdyn.dynamics.newmark import integrate_newmark  # noqa: E402
from helixdyn.pipeline import system_model  # noqa: E402
from helixdyn.system.excitation import MeshExcitation  # noqa: E402
from helixdyn.threads import single_blas_thread  # noqa: E402

try:
    from helixdyn.pipeline import run_ltca
except ImportError:  # a tree from before run_ltca moved to the pipeline
    from helixdyn.contact.ltca import run_ltca


def cpu(fn, repeat):
    """(shortest CPU time of `repeat` calls [s], the last result)."""
    return best(fn, repeat, clock=time.process_time)


def main():
    case = load_case("yuan2018")
    run_ltca(case, cycle="mesh", torques=(500,))  # imports and one-off caches
    out = {}
    with single_blas_thread():
        out["ltca-short-cpu"] = dict(value=cpu(lambda: run_ltca(case), 5)[0], unit="s")
        ltca = {es: run_ltca(case, torques=[300.0, 2500.0], errors=es) for es in ("short", "long")}

        def system(es, torque):
            return DynamicSystem.build(system_model(case, torque), MeshExcitation.from_ltca(ltca[es], torque), 5000.0)
        for es, torque, repeat in (("short", 2500.0, 7), ("long", 2500.0, 3), ("long", 300.0, 2)):
            s = system(es, torque)
            t, r = cpu(lambda: solve_harmonic_balance(s, stability=False), repeat)
            out[f"hb-{es}-{torque:g}"] = dict(value=1e3 * t, unit="ms", harmonics=int(r.settings["harmonics"]))
        s = system("short", 2500.0)
        t, _ = cpu(lambda: integrate_newmark(s, steps_per_period=256, duration=4000 * s.period_time / 256), 3)
        out["newmark-step"] = dict(value=1e6 * t / 4000, unit="µs")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
