"""The evaluation of candidates: every candidate's LTCA on one shared contact grid and λ (`StudyGrid`: a
modification changes only the initial separation ε), in blocks, in-process or on Dask workers.

An `Evaluator` holds what every evaluation shares — the problem, the grid (built once per process, not
pickled), the robust draws — and turns a candidate ``x`` [m] into its quantities per drawn pair and torque
(`evaluate`, draw 0 being the design on its own flanks) and those into its objective and constraint values
(`score`). The draws are the same for every candidate (common random numbers), so two candidates are compared
on the same gear pairs.
"""
from __future__ import annotations

import math

import numpy as np

from ..contact.model import cycle_mesh_periods
from ..errors import ConvergenceError
from ..tolerance.grid import StudyGrid
from ..tolerance.sampling import on_design, sample_error_sets
from ..tolerance.study import study_cycle
from .metrics import DYNAMIC, QUANTITIES, flank_loads, over_draws, over_spectrum, per_torque

#: candidates per task of a nominal design (a robust candidate is a task of its own)
BLOCK_CANDIDATES = 8


class Evaluator:
    """Evaluates candidates of a `DesignProblem` (see the module notes); picklable."""

    def __init__(self, problem):
        self.problem = problem
        pair, model = problem.gear_pair, problem.ltca_model
        periods = cycle_mesh_periods(pair, problem.errors(None), model.cycle)
        robust = problem.robust
        if robust is not None:
            periods = math.lcm(periods, study_cycle(pair, robust.tolerances, model))
            self.draws = [s.errors for s in sample_error_sets(pair, robust.tolerances, robust.draws, robust.seed)]
        else:
            self.draws = []
        self.periods = periods
        self.grid = StudyGrid(pair, model, problem.torques, periods, problem.case, problem.speeds_rpm,
                              problem.coupling)

    @property
    def solves_per_candidate(self) -> int:
        """Contact solves of one candidate: positions x torques x (1 + draws); coupled to the system's deflection,
        each torque takes that 2-4 times (the iteration's solves)."""
        p = self.problem.ltca_model.positions_per_mesh * self.periods
        return p * len(self.problem.torques) * (1 + len(self.draws))

    def error_sets(self, x):
        """The flanks candidate `x` is solved on: the design itself, then each draw on the design."""
        design = self.problem.errors(x)
        if not self.draws:
            return [design]
        tolerances = self.problem.robust.tolerances
        return [design] + [on_design(design, d, tolerances) for d in self.draws]

    def evaluate(self, x, grid=None) -> dict:
        """Quantity name -> array (draw, torque) of candidate `x` (None: the baseline); draw 0 is the design on
        its own flanks. `grid`: another torque set (`StudyGrid.at_torques`)."""
        grid = grid or self.grid
        sets = self.error_sets(x)
        try:
            rows = [per_torque(grid.solve(es, extra=flank_loads)) for es in sets]
        except ConvergenceError:  # one failed contact solve: the candidate is recorded as failed (nan), not fatal
            names = [k for k in QUANTITIES if k not in DYNAMIC or self.problem.speeds_rpm is not None]
            return {k: np.full((len(sets), len(grid.torques)), np.nan) for k in names}
        return {k: np.array([r[k] for r in rows]) for k in rows[0]}

    def summarise(self, values, how: str | None = None):
        """One quantity (draw, torque) of a candidate as the design judges it: over the spectrum (weighted mean
        or largest, ``how``), then over the draws (the robust statistic; draw 0 without robust mode)."""
        p = self.problem
        per_draw = over_spectrum(values, p.weights, how or p.spectrum)
        if p.robust is None:
            return float(per_draw[0])
        return float(over_draws(per_draw[1:], p.robust.statistic, p.robust.quantile))

    def score(self, quantities: dict) -> dict:
        """``objective``, ``nominal`` (the objective on the design's own flanks), ``second`` (the second
        objective, or nan), each constraint's value (``limit:<name>``) and ``violation`` (largest value / limit − 1,
        <= 0 when feasible)."""
        p = self.problem
        if np.isnan(quantities[p.objective]).any():  # a failed candidate: never the best, never feasible
            out = {"objective": np.nan, "nominal": np.nan, "second": np.nan, "violation": np.inf}
            return out | {f"limit:{name}": np.nan for name in p.limits}
        out = {"objective": self.summarise(quantities[p.objective]),
               "nominal": float(over_spectrum(quantities[p.objective][0], p.weights, p.spectrum)),
               "second": self.summarise(quantities[p.second_objective]) if p.second_objective else math.nan}
        worst = -math.inf
        for name, limit in p.limits.items():
            value = self.summarise(quantities[name], "max")  # a constraint holds at every torque
            out[f"limit:{name}"] = value
            worst = max(worst, value / limit - 1.0)
        out["violation"] = worst if p.limits else -1.0
        return out


def evaluate_block(evaluator: Evaluator, points) -> list[dict]:
    """One task: the quantities of consecutive candidates (module level, so Dask can ship it)."""
    from ..threads import single_blas_thread
    with single_blas_thread():
        return [evaluator.evaluate(x) for x in points]


__all__ = ["Evaluator", "evaluate_block", "BLOCK_CANDIDATES"]
