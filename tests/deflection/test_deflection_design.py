"""The design sees the system's deflection: with ``system_deflection`` every candidate's LTCA is coupled, torque by
torque, so a lead correction designed for a torque compensates the real deflection there (docs/deflection.md)."""
import json
import tomllib

import numpy as np
import pytest
from deflection_cases import OVERHUNG, coupled_case, coupled_case_text

from helixdyn import cli
from helixdyn.contact.model import cycle_mesh_periods
from helixdyn.deflection.coupled_ltca import system_model
from helixdyn.deflection.mesh_motion import SystemResponse
from helixdyn.deflection.outputs import case_face_misalignment
from helixdyn.design import DesignProblem, DesignSpace, Modification, run_design
from helixdyn.design.case_table import design_problem
from helixdyn.errors import InputError
from helixdyn.gear.deviations import ErrorSet
from helixdyn.pipeline import run_ltca
from helixdyn.tolerance.grid import StudyGrid

UM = 1e-6
TORQUE = 300.0
SMALL = dict(OVERHUNG, positions=16, points=20, torques=[TORQUE], torque=TORQUE)


@pytest.fixture(scope="module")
def case():
    return coupled_case(**SMALL)


def lead_design(case, coupled):
    space = DesignSpace([Modification("pinion", "helix_slope", (-60 * UM, 60 * UM))], ErrorSet())
    problem = DesignProblem(case, space, torques=[TORQUE], objective="ppte", limits={"face_load_factor": 1.15},
                            candidates=16, starts=1, system_deflection=coupled)
    return run_design(problem)


@pytest.fixture(scope="module")
def designs(case):
    return {coupled: lead_design(case, coupled) for coupled in (True, False)}


def test_a_coupled_study_solve_is_the_coupled_ltca(case):
    es = DesignSpace([Modification("pinion", "helix_slope", (-60 * UM, 60 * UM))], ErrorSet()).errors([20 * UM])
    ds = run_ltca(case, errors=es)
    grid = StudyGrid(case.pair, case.ltca.model, [TORQUE], cycle_mesh_periods(case.pair, es, case.ltca.model.cycle),
                     case, coupling=case.ltca.coupling)
    out = grid.solve(es)
    assert out["lste_peak_to_peak"][0] == pytest.approx(float(np.ptp(ds.lste.values[0])), rel=1e-9)
    assert out["face_load_factor"][0] == pytest.approx(float(ds.face_load_factor[0]), rel=1e-9)
    assert out["mesh_stiffness_mean"][0] == pytest.approx(float(ds.mesh_stiffness.values[0].mean()), rel=1e-9)
    assert float(ds.face_load_factor[0]) != pytest.approx(float(ds.face_load_factor_uncoupled[0]), rel=1e-3)


def test_a_lead_correction_designed_coupled_compensates_the_deflection(case, designs):
    coupled, uncoupled = designs[True], designs[False]
    assert coupled.dataset.attrs["system_deflection"] == "coupled"
    assert uncoupled.dataset.attrs["system_deflection"] == "off"
    # the system's misalignment with the load centred on the face (what a lead correction has to cancel)
    response = SystemResponse(system_model(case, case.pair))
    frame = response.frame
    centred = response.misalignment(response.motion(TORQUE, frame.point(frame.pitch_roll, frame.face_width / 2)))
    assert abs(centred["face"]) > 30 * UM  # a large deflection: tens of µm
    lead = case_face_misalignment(case.pair, coupled.best_errors())
    # the reference with the load centred is 1.6 % off the coupled state's own misalignment (the resultant sits
    # off-centre there) and the search's answer lies within the PPTE minimum's flat bottom: 3 % here, the exact
    # statement is the cancellation below
    assert lead == pytest.approx(-centred["face"], rel=0.03)
    # in the coupled state of the best design the lead correction and the system's misalignment cancel
    best = run_ltca(case, errors=coupled.best_errors())
    net = lead + float(best.system_misalignment[0])
    assert abs(net) < 0.02 * abs(centred["face"])
    base = run_ltca(case)
    off = run_ltca(case, errors=uncoupled.best_errors())
    def state(ds):
        return f"K_Hb {float(ds.face_load_factor[0]):.3f}, system {float(ds.system_misalignment[0]) / UM:.2f} um"
    print(f"\nas made: {state(base)}; coupled design: lead {lead / UM:.2f} um, {state(best)}, net {net / UM:.2f} um "
          f"(centred {centred['face'] / UM:.2f}); uncoupled design: lead "
          f"{case_face_misalignment(case.pair, uncoupled.best_errors()) / UM:.2f} um, coupled {state(off)}")
    assert float(best.face_load_factor[0]) <= 1.15 * (1 + 1e-6)
    assert coupled.dataset.attrs["baseline_violation"] > 2.0  # the flanks as made: K_Hβ ≈ 4 against 1.15
    # the design that does not see the deflection grinds almost no correction, and meets the limit only uncoupled
    assert abs(case_face_misalignment(case.pair, uncoupled.best_errors())) < 0.05 * abs(centred["face"])
    assert float(off.face_load_factor[0]) > 3.0


def test_the_design_couples_as_the_case_does_and_names_a_missing_system(case):
    space = DesignSpace([Modification("pinion", "helix_slope", (-10 * UM, 10 * UM))], ErrorSet())
    assert DesignProblem(case, space, torques=[TORQUE]).coupling is not None
    assert DesignProblem(case, space, torques=[TORQUE], system_deflection=False).coupling is None
    assert DesignProblem(case.pair, space, torques=[TORQUE]).system_deflection is False
    with pytest.raises(InputError, match="system_deflection: true needs a Case with a \\[system\\] table"):
        DesignProblem(case.pair, space, torques=[TORQUE], system_deflection=True)
    from helixdyn.case import load_case
    assert design_problem(load_case("yuan2018")).system_deflection is False  # the paper's model


DESIGN_TABLE = """
[design]
torques_Nm = [300]
objective = "ppte"
max_face_load_factor = 1.3
candidates = 12
starts = 1
[design.pinion.helix_slope]
amount_um = [-60, 60]
"""


def test_design_command_couples_as_the_case_does(tmp_path, capsys):
    path = tmp_path / "overhung.toml"
    path.write_text(coupled_case_text(**dict(SMALL, positions=8, points=12)) + DESIGN_TABLE)
    assert cli.main(["design", str(path), "--no-figures", "--out", str(tmp_path)]) == 0
    [out] = tmp_path.glob("*/design-coupled")  # DIR/<case>/<run name>
    assert json.loads((out / "run.json").read_text())["system_deflection"] == "coupled"
    best = tomllib.loads((out / "best.toml").read_text())
    assert best["ltca"]["system_deflection"] is True and "design" not in best
    assert best["modifications"]["pinion"]["helix_slope"]["amount_um"] > 30  # compensates the −47 µm
    # a case without [system]: the flag is a one-line error naming it
    bare = tmp_path / "bare.toml"
    bare.write_text("[pair]\nnormal_module_mm = 4\nnormal_pressure_angle_deg = 20\nhelix_angle_deg = 0\n"
                    "face_width_mm = 40\n[pinion]\nteeth = 23\n[wheel]\nteeth = 41\n" + DESIGN_TABLE)
    capsys.readouterr()
    assert cli.main(["design", str(bare), "--system-deflection", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "--system-deflection" in err and "[system]" in err and "Traceback" not in err
