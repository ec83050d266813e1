"""Builders for the system-model tests (importable by name from any test folder: ``from system_models import
...``): small two-shaft gear systems built through the public API."""
import math

from helixdyn.gear.geometry import Gear, GearPair
from helixdyn.system import SystemModel


def paper_pair():
    """Table 1 of Yuan et al. 2018: 20/20, m_n 10 mm, α_n 20°, β 25°, b 60 mm."""
    return GearPair(Gear(20, "right"), Gear(20, "left"), 10e-3, math.radians(20), math.radians(25), 60e-3)


def two_shaft_model(pair=None, *, phi=0.3, rotation=1, hand=1, k_mesh=1e9, bearing=(5e8, 5e8, 2e8, 0, 0, 0),
                    torsion="free", elements=0.02):
    """Two uniform Ø70 shafts, 300 mm, bearings at 50/250 mm, gears mid-span, power nodes at the ends."""
    pair = pair or paper_pair()
    a = pair.operating_centre_distance
    m = SystemModel()
    ratio = pair.base_radius(pair.pinion) / pair.base_radius(pair.wheel)
    m.add_shaft("s1", [(0.3, 0.07, 0.0)], {"in": 0.0, "b1": 0.05, "g1": 0.15, "b2": 0.25},
                max_element_length=elements, speed_ratio=rotation)
    m.add_shaft("s2", [(0.3, 0.07, 0.0)], {"b3": 0.05, "g2": 0.15, "b4": 0.25, "out": 0.3},
                origin=(a * math.cos(phi), a * math.sin(phi), 0.0), max_element_length=elements,
                speed_ratio=-rotation * ratio)
    for g in ("g1", "g2"):
        m.add_disk(g, 18.0, 0.06, 0.11)
    for b in ("b1", "b2", "b3", "b4"):
        m.add_bearing(b, b, bearing)
    m.input_node, m.output_node = "in", "out"
    if torsion == "motor":
        m.fix("in", ["θz"])
    m.add_mesh("g1", "g2", stiffness=k_mesh, pinion_base_radius=pair.base_radius(pair.pinion),
               wheel_base_radius=pair.base_radius(pair.wheel), base_helix_angle=pair.base_helix_angle,
               working_pressure_angle=pair.working_pressure_angle, rotation=rotation, hand=hand,
               damping_ratio=0.05, pinion_polar_inertia=0.11, wheel_polar_inertia=0.11,
               pinion_teeth=pair.pinion.teeth, wheel_teeth=pair.wheel.teeth)
    return m
