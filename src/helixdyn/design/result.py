"""`DesignResult`: the result of `run_design` — the dataset of every candidate, the best design (its values, its
`ErrorSet`, a ready case file), tables, `to_pandas` and figures."""
from __future__ import annotations

import numpy as np

from ..errors import InputError, choose
from .metrics import QUANTITIES

FIGURES = ("harris", "tradeoff", "sensitivity", "contact", "robust")


class DesignResult:
    """What `run_design` found: ``dataset`` (xarray, written as ``design.nc``) and the `DesignProblem`."""

    def __init__(self, dataset, problem=None):
        self.dataset = dataset
        self.problem = problem
        self._patterns = None

    def __repr__(self):
        a = self.dataset.attrs
        return (f"DesignResult({a.get('evaluations')} candidates, best {self.best} -> {a.get('objective_name')} "
                f"{self.objective_display(self.best_objective)})")

    @property
    def variables(self) -> list[str]:
        """The design variables' names."""
        return [str(v) for v in self.dataset.variable.values]

    @property
    def best_index(self) -> int:
        """Index of the best feasible candidate."""
        return int(self.dataset.attrs["best"])

    @property
    def best_x(self) -> np.ndarray:
        """The best design's variables [m]."""
        return self.dataset.x.values[self.best_index]

    @property
    def best(self) -> dict:
        """The best design: variable label (with its unit) -> value in that unit."""
        return {label: value for label, value in zip(self._labels(), self._display(self.best_x))}

    @property
    def best_objective(self) -> float:
        """The best design's objective (SI)."""
        return float(self.dataset.objective.values[self.best_index])

    @property
    def feasible(self) -> np.ndarray:
        """Per candidate: meets every limit."""
        return self.dataset.violation.values <= 0

    def objective_display(self, value) -> str:
        """An objective value in its display unit (``1.234 um``)."""
        _, f, unit, _ = QUANTITIES[self.dataset.attrs["objective_name"]]
        return f"{value * f:.4g} {unit}"

    def _labels(self):
        space = self.problem.space if self.problem is not None else None
        if space is None:
            return self.variables
        return [v.label for v in space.variables]

    def _display(self, x):
        if self.problem is None:
            return list(np.asarray(x) * 1e6)
        return [float(v * var.scale) for v, var in zip(x, self.problem.space.variables)]

    def best_errors(self):
        """The `ErrorSet` of the best design (the base error set with the best modifications)."""
        self._need_problem()
        return self.problem.errors(self.best_x, name="best design")

    def _need_problem(self):
        if self.problem is None:
            raise InputError("problem", "this result was loaded without its DesignProblem (rerun the design)")

    def summary(self) -> list[dict]:
        """Rows for the baseline and the best design: the objective, the gain, and each limited quantity."""
        ds = self.dataset
        name = ds.attrs["objective_name"]
        _, f, unit, _ = QUANTITIES[name]
        base, best = float(ds.attrs["baseline_objective"]), self.best_objective
        rows = [{"quantity": f"{name} [{unit}] (objective)", "baseline": base * f, "best": best * f,
                 "limit": float("nan")}]
        for key in (k for k in ds.data_vars if k.startswith("limit_")):
            q = key[len("limit_"):]
            _, fq, uq, _ = QUANTITIES[q]
            rows.append({"quantity": f"{q} [{uq}] (largest over the torques)",
                         "baseline": float(ds.attrs[f"baseline_limit_{q}"]) * fq,
                         "best": float(ds[key].values[self.best_index]) * fq, "limit": ds.attrs[key] * fq})
        return rows

    def comparison(self) -> list[dict]:
        """Robust mode: the robust and the nominal optimum on fresh draws (not used by either search) — their
        variables, the robust statistic and the mean of the objective over the draws; empty otherwise."""
        ds = self.dataset
        if "validation_objective" not in ds:
            return []
        name = ds.attrs["objective_name"]
        _, f, unit, _ = QUANTITIES[name]
        stat = "mean" if ds.attrs["robust_statistic"] == "mean" else f"q{100 * ds.attrs['robust_quantile']:g}"
        rows = []
        for label, x, key in (("robust best", self.best_x, "robust"), ("nominal best", ds.nominal_best_x.values,
                                                                       "nominal")):
            row = {"design": label}
            row.update({k: v for k, v in zip(self._labels(), self._display(x))})
            row[f"{stat} {name} [{unit}]"] = ds.attrs[f"validation_{key}"] * f
            row[f"mean {name} [{unit}]"] = ds.attrs[f"validation_{key}_mean"] * f
            rows.append(row)
        return rows

    @property
    def robust_gain(self) -> tuple[float, float]:
        """Robust mode: (the nominal optimum's statistic minus the robust optimum's, its standard error) on the
        fresh draws, in the objective's SI unit; (nan, nan) otherwise."""
        a = self.dataset.attrs
        return (float(a["robust_gain"]), float(a["robust_gain_std_error"])) if "robust_gain" in a else (np.nan,
                                                                                                        np.nan)

    def refinable(self) -> list[str]:
        """The steps of the sensitivity check (± 5 % of a variable's range) that give a feasible design with a
        smaller objective than the best found, as lines (empty: the best is stationary at that resolution)."""
        ds = self.dataset
        name = ds.attrs["objective_name"]
        _, f, unit, _ = QUANTITIES[name]
        lines = []
        for k, label in enumerate(self._labels()):
            for j, side in enumerate(("-", "+")):
                value, violation = ds.sensitivity_objective.values[k, j], ds.sensitivity_violation.values[k, j]
                if violation <= 0 and value < self.best_objective and ds.sensitivity_step.values[k, j] != 0:
                    lines.append(f"{side}5 % of {label} lowers {name} by {(self.best_objective - value) * f:.3g} "
                                 f"{unit}")
        return lines

    def to_pandas(self):
        """One row per candidate: the variables (display units), stage, objective, nominal objective,
        violation, feasibility and each constrained quantity."""
        import pandas as pd
        ds = self.dataset
        rows = {"candidate": ds.candidate.values, "stage": ds.stage.values}
        for label, column in zip(self._labels(), np.array([self._display(x) for x in ds.x.values]).T):
            rows[label] = column
        name = ds.attrs["objective_name"]
        _, f, unit, _ = QUANTITIES[name]
        rows[f"objective {name} [{unit}]"] = ds.objective.values * f
        rows[f"nominal {name} [{unit}]"] = ds.nominal.values * f
        if "second" in ds:
            s = ds.attrs["second_objective_name"]
            rows[f"second {s} [{QUANTITIES[s][2]}]"] = ds.second.values * QUANTITIES[s][1]
        for key in (k for k in ds.data_vars if k.startswith("limit_")):
            q = key[len("limit_"):]
            rows[f"{q} [{QUANTITIES[q][2]}]"] = ds[key].values * QUANTITIES[q][1]
        rows["violation [1]"] = ds.violation.values
        rows["feasible"] = self.feasible
        return pd.DataFrame(rows)

    def contact_patterns(self):
        """The best design's LTCA (`run_ltca`) at the lightest and the heaviest spectrum torque, on its own
        flanks, coupled to the system's deflection when the design was (computed on first use)."""
        self._need_problem()
        if self._patterns is None:
            from ..pipeline import run_ltca
            p = self.problem
            torques = sorted({min(p.torques), max(p.torques)})
            model = p.ltca_model.replace(cycle=int(self.dataset.attrs["mesh_periods"]))
            if p.system_deflection:
                self._patterns = run_ltca(p.case, self.best_errors(), torques, model, system_deflection=True)
            else:
                self._patterns = run_ltca(p.gear_pair, self.best_errors(), torques, model)
            self._patterns.attrs["case"] = self.dataset.attrs.get("case", "")
        return self._patterns

    def case_text(self, case) -> str:
        """The best design as a ready case file (TOML text): `case` with its ``[modifications]`` replaced by the
        best design's and without its ``[design]`` table."""
        from .case_file import design_case_text
        self._need_problem()
        return design_case_text(case, self.problem, self.best_x, self.dataset)

    def plot(self, kind: str = "harris"):
        """A figure: ``harris`` (PPTE against torque of the baseline, the best and a few candidates, with their
        design loads), ``tradeoff`` (objective against each limited quantity, the Pareto front), ``sensitivity``
        (objective at ± a step of each variable), ``contact`` (the best design's contact patterns) or ``robust``
        (robust mode: both optima on the fresh draws)."""
        from ..figures import design as figures
        choose("kind", kind, FIGURES, "figure")
        if kind == "contact":
            from ..figures.contact_pattern import plot_contact_pattern
            return plot_contact_pattern(self.contact_patterns())
        return getattr(figures, f"plot_{kind}")(self)


__all__ = ["DesignResult", "FIGURES"]
