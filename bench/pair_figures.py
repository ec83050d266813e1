"""Child of bench/bench_pairs.py (not run by hand): the in-process figures of one source tree, as JSON on stdout.

    python bench/pair_figures.py TREE GROUP

Imports helixdyn from TREE/src (an older tree too: an entry is looked up where that tree has it) and times one
group of figures, CPU time (of this process and the processes it waits for) on one BLAS thread unless a figure
says otherwise, the best of a few calls after one untimed call (imports and one-off caches). Each figure comes
with its unit, its clock and the work it did (positions, torques, harmonics H, free DOF, iterations, ...): a
figure whose work differs between the two trees is not a like-for-like pair; one a tree cannot compute has the
value null and its error. The groups:

- ``ltca``: `run_ltca(yuan2018)` (the default short-term run) and `run_ltca(yuan2018, errors="long")`, whole calls;
- ``contact``: one contact solve (default grid and n ≈ 320; cold and warm-started as `run_ltca` starts it; 500 and
  1500 N m) over one `scipy.linalg.cho_factor` of the same n timed interleaved (as bench/bench_ltca.py row (a));
- ``stalls``: 10 × `run_ltca(yuan2018)` beside one busy process, wall: slowest / median (bench_ltca.py row (d));
- ``hb``: the harmonic balance at 5000 r/min (short-term 2500 N m, long-term 2500 and 300 N m) without Floquet,
  and the Floquet check (`stability_summary`) of short 2500 and long 300 apart (bench/bench_dynamics.py);
- ``newmark``: one Newmark step with its set-up (256 steps per cycle, 4000 steps; CPU) and the loop alone (wall, as
  `integrate_newmark` times it), short-term 2500 N m, 5000 r/min;
- ``sweep-point``: the linear sweep's CPU per speed point at one torque, as `run_sweep` runs it on 1 worker with the
  LTCA given and no error estimate nor resonance search (yuan2018 short 2500 N m, 73 speeds; the z 31/67
  `webbed_wheel` grade 6 at 300 N m, 19 speeds), and the second over the first;
- ``fig8``: the Fig. 8 map by `run_sweep(yuan2018, workers=1)` (its own LTCA, error estimate on) on every fourth
  speed of the default grid (91 speeds × the default torques: the same work per speed as 361).
"""
import json
import resource
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, sys.argv[1] + "/src")
from timing import best, times_beside_busy_process  # noqa: E402 (this script's folder, bench/)

from helixdyn.case import load_case  # noqa: E402
from helixdyn.threads import single_blas_thread  # noqa: E402

try:
    from helixdyn.pipeline import run_ltca
except ImportError:  # a tree from before run_ltca moved to the pipeline
    from helixdyn.contact.ltca import run_ltca


def process_and_children() -> float:
    """CPU seconds of this process and of its children waited for (forked LTCA workers)."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)  # µs resolution (os.times: clock ticks, 10 ms)
    return time.process_time() + r.ru_utime + r.ru_stime


def cpu(fn, repeat):
    """(shortest CPU time of `repeat` calls [s], with the processes they wait for, the last result)."""
    return best(fn, repeat, clock=process_and_children)


def fig(value, unit, clock="cpu", **work):
    return dict(value=value, unit=unit, clock=clock, work=work)


def ltca_group(case):
    run_ltca(case, cycle="mesh", torques=(500,))
    out = {}
    with single_blas_thread():
        for key, es, repeat in (("ltca-short", "short", 5), ("ltca-long", "long", 2)):
            t, ds = cpu(lambda: run_ltca(case, errors=es), repeat)
            out[key] = fig(t, "s", positions=ds.sizes["pinion_angle"], torques=ds.sizes["torque"],
                           iterations=round(float(ds.solver_iterations.mean()), 2))
    return out


def contact_group(case):
    import scipy.linalg

    import helixdyn.pipeline
    if not hasattr(helixdyn.pipeline, "run_ltca"):  # bench_ltca imports it from there (an older tree: elsewhere)
        helixdyn.pipeline.run_ltca = run_ltca
    from bench_ltca import batch_times, position, spd, warm_guess

    from helixdyn.contact.ltca import mesh_force
    from helixdyn.contact.solver import solve_contact
    from helixdyn.errors import ConvergenceError
    def failed(error, n):  # a solve this tree cannot do: no value, the solver's message
        return dict(value=None, unit="×", clock="wall", work=dict(n=int(n)), error=str(error))

    out = {}
    for slices, grid in ((case.ltca.model.points_per_line, "default"), (220, "fine")):
        prev, pm = position(case, slices)
        n = pm.separation.size
        a = spd(n)
        for torque in (500.0, 1500.0):
            force = mesh_force(case.pair, torque)
            try:
                psol = solve_contact(prev.flexibility, prev.separation, prev.local, force, blocks=prev.line)
            except ConvergenceError as error:  # both starts fail: written as failed, with the solver's message
                for start in ("cold", "warm"):
                    out[f"contact-{grid}-{start}-{torque:g}"] = failed(error, n)
                continue
            guess = warm_guess(prev, psol, pm, force)
            for start, initial in (("cold", None), ("warm", guess)):
                try:
                    sol = solve_contact(pm.flexibility, pm.separation, pm.local, force, initial, blocks=pm.line)
                except ConvergenceError as error:
                    out[f"contact-{grid}-{start}-{torque:g}"] = failed(error, n)
                    continue
                with single_blas_thread():
                    ts, tr = batch_times([lambda: solve_contact(pm.flexibility, pm.separation, pm.local, force,
                                                                initial, blocks=pm.line),
                                          lambda: scipy.linalg.cho_factor(a)], 9)
                out[f"contact-{grid}-{start}-{torque:g}"] = fig(min(ts) / min(tr), "×", "wall", n=int(n),
                                                               iterations=int(sol.iterations))
    return out


def stalls_group(case):
    run_ltca(case)
    times = times_beside_busy_process(lambda: run_ltca(case), 10)
    return {"ltca-stalls": fig(max(times) / statistics.median(times), "×", "wall", runs=10)}


def _systems(case):
    from helixdyn.dynamics.equations import DynamicSystem
    from helixdyn.pipeline import system_model
    from helixdyn.system.excitation import MeshExcitation
    ltca = {es: run_ltca(case, torques=[300.0, 2500.0], errors=es) for es in ("short", "long")}

    def system(es, torque):
        return DynamicSystem.build(system_model(case, torque), MeshExcitation.from_ltca(ltca[es], torque), 5000.0)
    return system


def hb_group(case):
    from helixdyn.dynamics.floquet import stability_summary
    from helixdyn.dynamics.harmonic_balance import solve_harmonic_balance
    system, out = _systems(case), {}
    with single_blas_thread():
        for es, torque, repeat in (("short", 2500.0, 7), ("long", 2500.0, 3), ("long", 300.0, 2)):
            s = system(es, torque)
            solve_harmonic_balance(s, stability=False)
            t, r = cpu(lambda: solve_harmonic_balance(s, stability=False), repeat)
            out[f"hb-{es}-{torque:g}"] = fig(1e3 * t, "ms", harmonics=int(r.settings["harmonics"]), dof=int(s.n_free))
            if (es, torque) != ("long", 2500.0):
                t, st = cpu(lambda: stability_summary(s), repeat)
                out[f"floquet-{es}-{torque:g}"] = fig(1e3 * t, "ms", modes=int(st["modes"]),
                                                      steps=int(st["steps_per_period"]), dof=int(s.n_free))
    return out


def newmark_group(case):
    from helixdyn.dynamics.newmark import integrate_newmark
    s = _systems(case)("short", 2500.0)
    N, steps = 256, 4000
    with single_blas_thread():
        run = lambda: integrate_newmark(s, steps_per_period=N, duration=steps * s.period_time / N)  # noqa: E731
        run()
        t, _ = cpu(run, 3)
        loop = min(run().convergence["step_time_us"] for _ in range(3))
    return {"newmark-step": fig(1e6 * t / steps, "µs", steps=steps, dof=int(s.n_free)),
            "newmark-loop": fig(loop, "µs", "wall", steps=steps, dof=int(s.n_free))}


def _harmonics(ds):
    return int(ds["harmonics"].max()) if "harmonics" in ds else None


def sweep_point_group(case):
    from helixdyn.dynamics.sweep import run_sweep
    out = {}
    for key, name, errors, torque, count in (("sweep-point", "yuan2018", "short", 2500.0, 73),
                                             ("sweep-point-pair", "webbed_wheel", "grade6", 300.0, 19)):
        c = load_case(name)
        ltca = run_ltca(c, torques=[torque], errors=errors)
        speeds = np.linspace(1000.0, 10000.0, count)
        sweep = lambda: run_sweep(c, speeds, [torque], errors=errors, workers=1, ltca=ltca,  # noqa: E731
                                  error_estimate=False, resonances=False)
        sweep()
        t, ds = cpu(sweep, 2)
        out[key] = fig(1e3 * t / count, "ms", speeds=count, harmonics=_harmonics(ds))
    out["sweep-point-pair-ratio"] = fig(out["sweep-point-pair"]["value"] / out["sweep-point"]["value"], "×",
                                        harmonics=[out["sweep-point"]["work"]["harmonics"],
                                                   out["sweep-point-pair"]["work"]["harmonics"]])
    return out


def fig8_group(case):
    from helixdyn.dynamics.sweep import run_sweep
    speeds = np.arange(1000.0, 10000.0 + 1, 100.0)
    run_sweep(case, [1000.0, 1025.0], [100.0], workers=1)
    t = process_and_children()
    ds = run_sweep(case, speeds, workers=1)
    return {"fig8": fig(process_and_children() - t, "s", speeds=int(ds.sizes["speed"]),
                        torques=int(ds.sizes["torque"]))}


GROUPS = {"ltca": ltca_group, "contact": contact_group, "stalls": stalls_group, "hb": hb_group,
          "newmark": newmark_group, "sweep-point": sweep_point_group, "fig8": fig8_group}


def main():
    group = sys.argv[2]
    out = GROUPS[group](load_case("yuan2018"))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
