"""Structure a reader relies on (the import and length rules are in `test_rules.py`): a light ``import helixdyn``,
no forced plotting backend, domain errors that name the quantity and case errors that name the case-file key."""
import math
import subprocess
import sys
from pathlib import Path

import pytest

import helixdyn
from helixdyn.errors import InputError

SRC = Path(helixdyn.__file__).parent


def test_import_is_light_and_sets_no_backend():
    code = ("import sys, helixdyn; helixdyn.load_case('yuan2018'); "
            "print(sorted(m for m in ('matplotlib', 'scipy', 'xarray', 'skfem') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_the_command_line_parser_is_light():
    """Building the parser of every command imports none of the heavy parts, so `helixdyn ltca` forks its figure
    worker (`commands.render.FigureJobs`) before scipy and the LTCA are imported, while they still can overlap."""
    code = ("import sys; from helixdyn.cli import build_parser; build_parser(); "
            "print(sorted(m for m in ('matplotlib', 'scipy', 'xarray', 'skfem', 'helixdyn.contact.ltca') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_plotting_keeps_the_users_backend():
    code = ("import matplotlib; matplotlib.use('svg'); import helixdyn, helixdyn.figures.ltca as p; "
            "ds = helixdyn.run_ltca(helixdyn.load_case('yuan2018'), torques=[500], positions_per_mesh=4, "
            "points_per_line=8); p.plot_curves(ds, 'lste'); print(matplotlib.get_backend())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "svg"


def test_domain_error_names_the_quantity_and_the_case_names_the_key():
    from helixdyn import Gear, GearPair
    from helixdyn.case import load_case, parse_case
    small = GearPair(Gear(20, "right"), Gear(20, "left"), 10e-3, math.radians(20), math.radians(25), 60e-3,
                     centre_distance=0.2)
    with pytest.raises(InputError) as info:
        small.validate()
    assert info.value.field == "centre_distance"
    raw = dict(load_case("yuan2018").raw)
    raw["pair"] = dict(raw["pair"], centre_distance_mm=200.0)
    with pytest.raises(InputError) as info:
        parse_case(raw)
    assert info.value.field == "pair.centre_distance_mm" and "200.000 mm" in str(info.value)


def test_ltca_model_names_its_attribute_and_the_case_its_key():
    from helixdyn import LtcaModel
    from helixdyn.case import load_case, parse_case
    with pytest.raises(InputError, match=r"^local_contact: .*did you mean 'weber'"):
        LtcaModel(local_contact="webber")
    raw = dict(load_case("yuan2018").raw)
    raw["ltca"] = dict(raw["ltca"], local_contact="webber")
    with pytest.raises(InputError, match=r"^ltca\.local_contact: .*did you mean 'weber'"):
        parse_case(raw)


def test_system_model_errors_name_the_quantity_and_the_case_names_the_key():
    from helixdyn import SystemModel
    m = SystemModel()
    m.add_shaft("s", [(0.1, 0.05, 0.0)], {"a": 0.0})
    with pytest.raises(InputError) as info:
        m.add_bearing("b", "a", [1.0, 2.0])
    assert info.value.field == "bearings.b.stiffness"
    from helixdyn.case import load_case
    from helixdyn.system.case_section import _case_path
    assert _case_path(info.value.field) == "system.bearings.b.stiffness"
    case = load_case("textbook_spur_rotor")
    raw = dict(case.raw["system"])
    raw["mesh"] = dict(raw["mesh"], stiffness_N_per_m=-1.0)
    from dataclasses import replace

    from helixdyn.pipeline import system_model
    with pytest.raises(InputError, match=r"^system\.mesh\.stiffness_N_per_m"):
        system_model(replace(case, raw=dict(case.raw, system=raw)))


def test_run_ltca_without_a_case_gives_the_case_numbers():
    from helixdyn import LtcaModel, run_ltca
    case = helixdyn.load_case("yuan2018")
    model = LtcaModel(positions_per_mesh=8, points_per_line=16)
    ds = run_ltca(case.pair, case.errors("short"), [500, 1500], model)
    same = run_ltca(case, torques=[500, 1500], errors="short", positions_per_mesh=8, points_per_line=16)
    assert ds.mesh_stiffness.equals(same.mesh_stiffness) and ds.lcme.equals(same.lcme)
    assert ds.attrs["case"] == "" and same.attrs["case"] == "yuan2018"
    assert ds.attrs["positions_per_mesh"] == 8 and ds.attrs["cycle"] == "auto"
    with pytest.raises(InputError, match="needs a Case"):
        run_ltca(case.pair, "short", [500], model)
    with pytest.raises(InputError, match="torques"):
        run_ltca(case.pair, None, [500, -1], model)


def test_case_file_reference_is_generated_from_the_schema():
    from helixdyn.case_doc import schema_markdown
    doc = (Path(__file__).resolve().parents[2] / "docs" / "case-file.md").read_text(encoding="utf-8")
    assert doc.strip() == schema_markdown().strip(), "regenerate: python -m helixdyn.case_doc > docs/case-file.md"
