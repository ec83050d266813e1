"""docs/design.md's yuan2018 example: the built-in case's [design] table (tip relief and crowning on both gears, a
lead correction of the pinion, over the assumed duty cycle, the face load factor below 1.25), the best design
found, its PPTE and face load factor against the paper's unmodified gears (the short-term errors) at the paper's
seven torques, and its effect on the Fig. 8 RMS DTE map. The page's numbers are generated tables
(docs/tables_design.py, kept current by tests/structure/test_doc_tables.py with ``-m slow``); these tests check
what the example claims: ``python -m pytest tests/validation/test_design_yuan2018.py -m slow -s`` prints them.
"""
import tomllib

import numpy as np
import pytest

from helixdyn.case import load_case, parse_case
from helixdyn.contact.ltca import face_load_factor
from helixdyn.design import run_design
from helixdyn.design.case_table import design_problem
from helixdyn.dynamics.sweep import run_sweep, speed_grid
from helixdyn.pipeline import run_ltca

PAPER_TORQUES = (100, 300, 500, 1000, 1500, 2000, 2500)
HEAVY = np.array(PAPER_TORQUES) >= 1500  # where the duty cycle runs most (time shares 4, 2, 1 of 10)
#: the paper's linear helix deviation of the pinion from face I to face II [um] (short-term errors, Fig. 8 set)
PINION_HELIX_SLOPE = 8.903


@pytest.fixture(scope="module")
def example():
    case = load_case("yuan2018")
    result = run_design(design_problem(case))
    best = parse_case(tomllib.loads(result.case_text(case)), "best")
    out = {"result": result, "best_case": best}
    for name, c in (("unmodified", case), ("best", best)):
        ds = run_ltca(c, torques=PAPER_TORQUES, errors="short")
        sweep = run_sweep(c, speed_grid(1000, 10000, 25), PAPER_TORQUES, errors="short", ltca=ds, workers=2,
                          resonances=False)
        out[name] = (np.ptp(ds.lste.values, axis=1) * 1e6, face_load_factor(ds.point_load.values),
                     sweep.rms_dte.values.max(axis=1) * 1e6)
    print("best", [f"{v:.1f}" for v in result.best.values()], "objective", result.dataset.attrs["baseline_objective"]
          * 1e6, "->", result.best_objective * 1e6, "candidates/s", result.dataset.attrs["evaluations_per_second"])
    for name in ("unmodified", "best"):
        print(name, "PPTE", " / ".join(f"{v:.2f}" for v in out[name][0]), "K_Hbeta",
              " / ".join(f"{v:.2f}" for v in out[name][1]), "Fig. 8 peak", " / ".join(f"{v:.2f}" for v in
                                                                                     out[name][2]))
    return out


@pytest.mark.slow
def test_the_best_design(example):
    """The best design is feasible and beats the unmodified flanks on the objective by at least 10 %; its pinion
    lead correction takes out the paper's linear helix deviation of the pinion (to 1.5 µm, a sixth of it)."""
    result = example["result"]
    ds = result.dataset
    lead = list(result.best.values())[3]
    assert ds.violation.values[ds.attrs["best"]] <= 0
    assert result.best_objective < 0.9 * ds.attrs["baseline_objective"]
    assert abs(lead + PINION_HELIX_SLOPE) < 1.5
    print("refinable:", result.refinable())


@pytest.mark.slow
def test_ppte_and_face_load_factor_against_the_unmodified_gears(example):
    """At the paper's torques: the face load factor of the best design is below the unmodified gears' at every
    torque and below the design's limit 1.25 from 300 N m (the lightest torque of the spectrum); the PPTE falls
    at the heavy torques, where the duty cycle runs most, by at least 10 %."""
    (p0, f0, _), (p1, f1, _) = example["unmodified"], example["best"]
    assert (f1 < f0).all() and (f1[1:] <= 1.25).all()
    assert (p1[HEAVY] < 0.9 * p0[HEAVY]).all()


@pytest.mark.slow
def test_effect_on_the_fig8_map(example):
    """The Fig. 8 map follows the PPTE at the heavy torques: its largest RMS DTE falls there too."""
    (_, _, d0), (_, _, d1) = example["unmodified"], example["best"]
    assert (d1[HEAVY] < d0[HEAVY]).all()
