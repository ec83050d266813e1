"""Benchmark of the system FE model: assembly and the first 20 modes (a script, not a test).

    PYTHONPATH=src python bench/bench_system.py

Times the yuan2018 system (given mean mesh stiffness, so no LTCA in the loop) at its case resolution
(20 mm elements) and refined to ~1,000 DOF, for assembly, static solution and the first 20 modes
(dense LAPACK below 800 free DOF, sparse shift-invert ARPACK above; both paths are timed on the refined model).
"""
from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
from timing import best

from helixdyn.case import load_case
from helixdyn.pipeline import system_model
from helixdyn.system import solve_modes, solve_static


def main():
    case = load_case("yuan2018")
    raw = copy.deepcopy(case.raw["system"])
    raw["mesh"]["stiffness"] = "given"
    rows = []
    for label, element_mm in (("yuan2018 (case)", 20.0), ("yuan2018 refined", 4.0)):
        r = copy.deepcopy(raw)
        r["max_element_length_mm"] = element_mm
        t_parse, model = best(lambda: system_model(replace(case, raw=dict(case.raw, system=r))))
        t_asm, _ = best(lambda: model.assemble())
        t_static, _ = best(lambda: solve_static(model, 2500.0))
        t_modes, res = best(lambda: solve_modes(model, 20), repeat=3)
        row = {"model": label, "DOF": model.n_dof, "build [ms]": 1e3 * t_parse, "assemble [ms]": 1e3 * t_asm,
               "static [ms]": 1e3 * t_static, "20 modes [ms]": 1e3 * t_modes,
               "f1 [Hz]": res.frequencies[0], "mesh mode [Hz]": res.frequencies[res.mesh_modes()[0]]}
        if model.n_dof > 800:
            t_dense, dense = best(lambda: solve_modes(model, 20, method="dense"), repeat=2)
            row["20 modes dense [ms]"] = 1e3 * t_dense
            row["max |Δf|/f sparse-dense"] = float(np.max(np.abs(res.frequencies / dense.frequencies - 1)))
        rows.append(row)
    for row in rows:
        print("  ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in row.items()))


if __name__ == "__main__":
    main()
