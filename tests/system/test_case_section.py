"""The [system] table: the built-in examples parse, bad input gives one-line errors naming the field."""
import copy
from dataclasses import replace
from importlib import resources

import numpy as np
import pytest

from helixdyn.case import load_case
from helixdyn.errors import InputError
from helixdyn.pipeline import system_model
from helixdyn.system import solve_modes, solve_static


def textbook():
    return load_case(str(resources.files("helixdyn.cases").joinpath("textbook_spur_rotor.toml")))


def yuan_system_raw():
    return copy.deepcopy(load_case("yuan2018").raw["system"])


def parse(raw, case):
    """The `SystemModel` of `case` with its ``[system]`` table replaced by `raw`."""
    return system_model(replace(case, raw=dict(case.raw, system=raw)))


def given_stiffness(raw, k=9e8):
    raw = copy.deepcopy(raw)
    raw["mesh"]["stiffness"] = "given"
    raw["mesh"]["stiffness_N_per_m"] = k
    return raw


def test_textbook_spur_rotor():
    case = textbook()
    m = system_model(case)
    assert m.n_dof == 6 * (21 + 21)  # 400 mm in 20 mm elements on each shaft (nodes at multiples of 20 mm)
    r = solve_modes(m, 10)
    # rigid rotation of the gear train + free axial translation of each shaft (spur mesh, radial bearings)
    assert r.rigid_modes_removed == 3
    assert m.mesh.element.normal[2] == 0.0
    s = solve_static(m, 200.0)
    rb2 = case.pair.base_radius(case.pair.wheel)
    assert s.mesh_force == pytest.approx(200.0 / rb2, rel=1e-9)
    # symmetric layout: each bearing takes half of the mesh force
    for f in s.bearing_forces.values():
        assert np.hypot(f[0], f[1]) == pytest.approx(s.mesh_force / 2, rel=1e-9)


def test_yuan2018_fragment_parses_with_the_builtin_pair():
    case = load_case("yuan2018")
    m = parse(given_stiffness(yuan_system_raw()), case)
    assert {"input", "bearing1", "pinion", "bearing2", "bearing3", "wheel", "bearing4", "output"} <= set(m.node_names)
    assert m.node("pinion").position[2] == pytest.approx(m.node("wheel").position[2])
    assert np.hypot(*m.node("wheel").position[:2]) == pytest.approx(case.pair.operating_centre_distance)
    assert m.dof("bearing1", "y") == 6 * m.node("bearing1").index + 1
    r = solve_modes(m, 20)
    assert r.rigid_modes_removed == 1  # only the rigid rotation: axial bearings hold both shafts
    assert r.mesh_energy.max() > 0.5


def bad(raw, case, field):
    with pytest.raises(InputError) as exc:
        parse(raw, case)
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith(field), msg
    return msg


@pytest.fixture
def yuan():
    return load_case("yuan2018"), given_stiffness(yuan_system_raw())


def test_zero_length_segment(yuan):
    case, raw = yuan
    raw["shafts"]["shaft1"]["segments"][1]["length_mm"] = 0
    msg = bad(raw, case, "system.shafts.shaft1.segments[1].length_mm")
    assert "> 0" in msg and "got 0" in msg


def test_overlapping_segments(yuan):
    case, raw = yuan
    raw["shafts"]["shaft1"]["segments"][1]["start_mm"] = 60
    msg = bad(raw, case, "system.shafts.shaft1.segments[1].start_mm")
    assert "overlaps" in msg and "80" in msg


def test_bearing_at_missing_node(yuan):
    case, raw = yuan
    raw["bearings"]["bearing2"]["node"] = "bearing22"
    msg = bad(raw, case, "system.bearings.bearing2.node")
    assert "bearing22" in msg and "did you mean" in msg


def test_gear_at_missing_node(yuan):
    case, raw = yuan
    raw["gears"]["wheel"]["node"] = "whel"
    assert "did you mean 'wheel'" in bad(raw, case, "system.gears.wheel.node")


def test_centre_distance_contradiction(yuan):
    case, raw = yuan
    raw["mesh"]["centre_distance_mm"] = 225
    msg = bad(raw, case, "system.mesh.centre_distance_mm")
    assert "225.0000" in msg and "220.6756" in msg  # 2 r m_t / 2 = 20 x 11.0338 mm


def test_negative_stiffness(yuan):
    case, raw = yuan
    raw["bearings"]["bearing3"]["radial_stiffness_N_per_m"] = -1e8
    msg = bad(raw, case, "system.bearings.bearing3.radial_stiffness_N_per_m")
    assert ">= 0" in msg
    raw = given_stiffness(yuan_system_raw(), k=-5e8)
    bad(raw, case, "system.mesh.stiffness_N_per_m")


def test_node_outside_shaft_and_misaligned_gears(yuan):
    case, raw = yuan
    raw["shafts"]["shaft2"]["nodes_mm"]["output"] = 400
    assert "outside the shaft" in bad(raw, case, "system.shafts.shaft2.nodes_mm.output")
    raw = given_stiffness(yuan_system_raw())
    raw["shafts"]["shaft2"]["axial_offset_mm"] = 70
    assert "mid-planes" in bad(raw, case, "system.shafts.shaft2.axial_offset_mm")


def test_unknown_key_did_you_mean(yuan):
    case, raw = yuan
    raw["bearings"]["bearing1"]["radial_stifness_N_per_m"] = 1e8
    msg = bad(raw, case, "system.bearings.bearing1.radial_stifness_N_per_m")
    assert "did you mean 'radial_stiffness_N_per_m'" in msg


def test_torsional_boundary_removes_the_rigid_rotation(yuan):
    case, raw = yuan
    raw["power"]["torsional_boundary"] = "motor"
    raw["power"]["motor_inertia_kg_m2"] = 0.5
    raw["power"]["input_coupling_Nm_per_rad"] = 2e4
    m = parse(raw, case)
    r = solve_modes(m, 5)
    assert r.rigid_modes_removed == 0
    free = solve_modes(parse(given_stiffness(yuan_system_raw()), case), 5)
    # holding the motor side through a soft coupling adds a low torsional mode below the free system's first
    assert r.frequencies[0] < free.frequencies[0]
    assert r.kinds[0] == "torsional"
