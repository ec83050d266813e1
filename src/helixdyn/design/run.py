"""``run_design(problem)``: the search, then what is reported of it — the best feasible candidate, the Harris
map (PPTE against torque) of the baseline, the best and a few candidates with the design load of each, the
sensitivities at the best design and its contact patterns at the lightest and heaviest torques."""
from __future__ import annotations

import time

import numpy as np

from ..errors import ConvergenceError, InputError
from .evaluation import BLOCK_CANDIDATES, Evaluator, evaluate_block
from .metrics import QUANTITIES
from .search import budget, initial_radius, refine, space_filling, starting_points


def run_design(problem, *, workers=1, scheduler=None, progress=None, announce=None, map_torques=None):
    """Search the modifications of `problem` and report the best design.

    Parameters
    ----------
    problem : DesignProblem
        Variables, load spectrum, objective, limits, robust mode, search budget.
    workers : int
        1: in this process; N > 1: N local worker processes (`parallel.open_workers`).
    scheduler : str, optional
        Address of an existing Dask scheduler (then `workers` is not used).
    progress : callable, optional
        ``progress(done, total)`` in candidates.
    announce : callable, optional
        Called once before the search with a dict: ``candidates``, ``seconds_per_candidate`` (the baseline's),
        ``solves_per_candidate``, ``workers``, ``seconds`` (estimate).
    map_torques : sequence of float, optional
        Torques [N m] of the Harris map (default: 24 from 5 % to 150 % of the largest spectrum torque).

    Returns
    -------
    DesignResult
    """
    from ..dynamics.parallel import check_workers, close, open_workers
    from .report_data import report_dataset
    from .result import DesignResult

    workers = check_workers(workers) if scheduler is None else 1
    evaluator = Evaluator(problem)
    space = problem.space
    d = len(space.variables)
    points, per_start = budget(problem.candidates, problem.starts, d)
    total = points + problem.starts * per_start
    start = time.perf_counter()
    evaluator.grid.built()
    tick = time.perf_counter()
    baseline = evaluator.evaluate(None)
    per_candidate = time.perf_counter() - tick
    if announce is not None:
        n = 1 if scheduler is None and workers == 1 else workers
        announce({"candidates": total, "seconds_per_candidate": per_candidate, "workers": workers,
                  "solves_per_candidate": evaluator.solves_per_candidate, "scheduler": scheduler,
                  "seconds": total * per_candidate / (0.9 * n if n > 1 else 1) + (3.0 if n > 1 else 0.0)})
    unit = space_filling(points, d, problem.seed)
    client, cluster = open_workers(workers, scheduler)
    try:
        records, stages = _search(evaluator, unit, per_start, client, progress, total)
        elapsed = time.perf_counter() - start
        scores = [evaluator.score(q) for _, q in records]
        best = _best(problem, scores)
        post = time.perf_counter()
        nominal = _against_nominal(problem, records[best][0], unit, per_start, client) if problem.robust else None
    finally:
        close(client, cluster)
    report = report_dataset(evaluator, records, stages, scores, best, baseline, map_torques)
    if nominal is not None:
        from .comparison import add_comparison
        report = add_comparison(report, *nominal)
    report.attrs.update(search_seconds=elapsed, report_seconds=time.perf_counter() - post,
                        evaluations=len(records), evaluations_per_second=len(records) / elapsed,
                        failed_candidates=int(sum(not np.isfinite(s["violation"]) for s in scores)),
                        solves_per_second=len(records) * evaluator.solves_per_candidate / elapsed,
                        workers=0 if scheduler is not None else workers)
    return DesignResult(report, problem)


def _search(evaluator, unit, per_start, client, progress, total):
    """Every evaluation of the search as ``(x, quantities)`` and its stage label."""
    from ..dynamics.parallel import map_blocks
    problem, space = evaluator.problem, evaluator.problem.space
    xs = space.from_unit(unit)
    block = 1 if problem.robust is not None else BLOCK_CANDIDATES
    chunks = [xs[i:i + block] for i in range(0, len(xs), block)]
    done = np.cumsum([len(c) for c in chunks])

    def report(n, _):
        if progress is not None:
            progress(int(done[n - 1]), total)

    results = map_blocks(evaluate_block, [evaluator], [(0, (c,)) for c in chunks], client=client, progress=report)
    records = [(x, q) for c, res in zip(chunks, results) for x, q in zip(c, res)]
    stages = ["space-filling"] * len(records)
    if problem.starts and per_start:
        scores = [evaluator.score(q) for _, q in records]
        objective = np.array([s["objective"] for s in scores])
        violation = np.array([s["violation"] for s in scores])
        radius = initial_radius(len(records), len(space.variables))
        starts = starting_points(unit, objective, violation, problem.starts, 2 * radius)
        tasks = [(0, (unit[i], per_start, radius, records[i][1])) for i in starts]

        def report_local(n, _):
            if progress is not None:
                progress(len(records) + n * per_start, total)

        runs = map_blocks(refine, [evaluator], tasks, client=client, progress=report_local)
        for k, run in enumerate(runs):
            records += run
            stages += [f"refinement {k + 1}"] * len(run)
    if progress is not None:
        progress(total, total)
    return records, stages


def _against_nominal(problem, robust_x, unit, per_start, client):
    """(comparison, nominal optimum) of a robust design: the same search on the nominal flanks, then both optima
    on fresh draws (`comparison.compare`); None when no nominal candidate is feasible."""
    from .comparison import compare, nominal_problem
    nominal = Evaluator(nominal_problem(problem))
    records, _ = _search(nominal, unit, per_start, client, None, 0)
    scores = [nominal.score(q) for _, q in records]
    try:
        x = records[_best(nominal.problem, scores)][0]
    except InputError:
        return None
    return compare(problem, robust_x, x, client), x


def _best(problem, scores) -> int:
    """Index of the feasible candidate with the smallest objective; an `InputError` naming the binding
    constraint when none is feasible."""
    violation = np.array([s["violation"] for s in scores])
    objective = np.array([s["objective"] for s in scores])
    feasible = violation <= 0
    if feasible.any():
        return int(np.flatnonzero(feasible)[np.argmin(objective[feasible])])
    if not np.isfinite(violation).any():
        raise ConvergenceError(f"the contact solver failed on every one of the {len(scores)} candidates")
    ratios = {n: np.nanmin([s[f"limit:{n}"] for s in scores]) / limit for n, limit in problem.limits.items()}
    alone = sorted((r, n) for n, r in ratios.items() if r > 1)
    if alone:
        r, name = alone[-1]
        unit, factor = QUANTITIES[name][2], QUANTITIES[name][1]
        unit = "" if unit == "1" else f" {unit}"
        raise InputError(f"limits.{name}", f"no candidate meets it: the limit is "
                                           f"{problem.limits[name] * factor:.6g}{unit}, the smallest value found "
                                           f"over {len(scores)} candidates is {r * problem.limits[name] * factor:.4g}"
                                           f"{unit} (this constraint binds; relax it or widen the ranges)")
    closest = scores[int(np.argmin(violation))]
    name = max(problem.limits, key=lambda n: closest[f"limit:{n}"] / problem.limits[n])
    others = ", ".join(f"limits.{n}" for n in problem.limits if n != name)
    raise InputError(f"limits.{name}", f"no candidate meets it together with {others} ({len(scores)} candidates; "
                                       "each alone is met by some): it binds at the candidate closest to "
                                       "feasible; relax one of them or widen the ranges")


__all__ = ["run_design"]
