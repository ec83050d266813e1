"""The coupling against closed forms: gear pairs on simply supported Euler–Bernoulli shafts of known EI — spur
z 23/41 (contact over the face and, on a thinner shaft, over part of it) and a family of helical pairs (15° and
30°, modules 3, 4 and 6, z 19/37, 23/41, 31/67), the pinion 60 mm into a 200 mm span, the wheel mid-span.

* The tilt of each gear is beam theory's: a force P at a from the first of two supports of span L turns the
  shaft there by P a b (b − a) / (3EIL) (b = L − a), a couple M by M (L² − 3aL + 3a²) / (3EIL), and radial
  bearing springs k add the rigid tilt of the deflected supports, P (a − b)/(L² k) and 2M/(L² k); the mesh
  force −W n acts at the resultant p̄, so each gear carries the couple (p̄ − node) × force (the axial force's too).
  The elastic gear body adds the rim's rotation on it, K_body⁻¹ [F; M] (the body element's 6×6 stiffness): the
  coupling reads the nodes the mesh attaches to, the rims.
* The misalignment in the plane of action is the approach the relative rotation Δθ makes from face I to face II:
  f = s b n·(Δθ × e_z), the same as `Misalignment(f_Σδ, f_Σβ).across_face` with the system's f_Σδ, f_Σβ.
* The coupled state is the fixed point of f_sys = A + B Δz (Δz the resultant's axial offset, A and B from beam
  theory) with the load distribution of a mesh of stiffness k_m across the face: linear while it covers the face
  (Δz = s k_m f b / (12 W)), a triangle of length √(2 W b² / (k_m |f|)) when it does not; and the face load factor
  is ISO 6336-1's for a linear f_ma: 1 + k_m f / (2W), or √(2 k_m f / W) — the LTCA's own mean mesh stiffness in
  place of c_γβ b, as in tests/validation/test_face_load_factor.py, plus its error-free edge excess K₀ − 1 where
  the contact covers the face. (For a helical pair the system's separation varies along the contact lines, not
  only across the face; the closed form keeps the face part.)
"""
import math

import numpy as np
import pytest
from deflection_cases import coupled_case
from scipy.optimize import brentq

from helixdyn.deflection.coupled_ltca import system_model
from helixdyn.deflection.mesh_motion import SystemResponse
from helixdyn.gear.deviations import Misalignment
from helixdyn.pipeline import run_ltca

E = 206e9
K_BEARING = 1e14
EZ = np.array([0.0, 0.0, 1.0])
TORQUES = [200.0, 500.0, 1000.0]
# (a from the first bearing, span L) [m] of the pinion (60 mm into a 200 mm span) and the wheel (mid-span, 180 mm)
PINION, WHEEL = (0.06, 0.2), (0.09, 0.18)


def beam_rotation(gear, diameter, force, couple):
    """Rotation vector of a gear on a simply supported shaft under a force and a couple (3,) at it."""
    a, span = gear
    b = span - a
    ei = E * math.pi * diameter**4 / 64
    by_force = a * b * (b - a) / (3 * ei * span) + (a - b) / (span**2 * K_BEARING)
    by_couple = (span**2 - 3 * a * span + 3 * a**2) / (3 * ei * span) + 2 / (span**2 * K_BEARING)
    # dx/dz = θy, dy/dz = −θx
    return np.array([-force[1] * by_force + couple[0] * by_couple, force[0] * by_force + couple[1] * by_couple, 0.0])


def closed_rotation(response, diameter, torque, dz, roll=None):
    """θ_pinion − θ_wheel from beam theory, the mesh force at the pitch point (or at pinion roll distance `roll`)
    moved by dz along the axes."""
    frame = response.frame
    w, n = response.mesh_force(torque), frame.normal
    point = frame.point(frame.pitch_roll if roll is None else roll, frame.face_width / 2) + dz * EZ
    force = -w * n  # on the pinion; the wheel gets −force
    turns = []
    for gear, d, f in ((PINION, diameter, force), (WHEEL, 0.06, -force)):
        name = "pinion" if gear is PINION else "wheel"
        couple = np.cross(point - response.model.node(name).position, f)
        turns.append(beam_rotation(gear, d, f, couple) + body_rotation(response.model, name, f, couple))
    return turns[0] - turns[1]


def body_rotation(model, name, force, couple):
    """The rim's rotation on its elastic gear body (the 6×6 body element between the shaft station and the rim
    node that carries the mesh) under the mesh force and couple: K_body⁻¹ [F; M], rotational part; 0 for a rigid
    blank."""
    body = model.bodies.get(name)
    if body is None:
        return np.zeros(3)
    return np.linalg.solve(body.stiffness, np.concatenate([force, couple]))[3:]


def closed_face(response, rotation):
    f = response.frame
    return f.sense * f.face_width * float(f.normal @ np.cross(rotation, EZ))


#: (helix angle [deg], module [mm], z1, z2, pinion shaft diameter [mm]); face width 10 modules
PAIRS = {"spur": (0, 4, 23, 41, 40), "spur-thin": (0, 4, 23, 41, 32), "helical-15": (15, 6, 19, 37, 45),
         "helical-30": (30, 3, 31, 67, 40), "helical-30-thin": (30, 4, 23, 41, 32)}


def pair_case(name, **changes):
    helix, module, z1, z2, d1 = PAIRS[name]
    return coupled_case(name=name, helix=helix, module=module, z1=z1, z2=z2, d1=d1, face=10 * module, **changes)


@pytest.mark.parametrize("body", ["rigid", "elastic"])
@pytest.mark.parametrize("name", list(PAIRS))
def test_gear_tilts_and_misalignment_are_beam_theory(name, body):
    case = pair_case(name, body=body)
    diameter = PAIRS[name][4] * 1e-3
    response = SystemResponse(system_model(case, case.pair))
    frame = response.frame
    for dz, roll in ((0.0, None), (7e-3, None), (-12e-3, frame.pitch_roll + 3e-3)):
        point = frame.point(frame.pitch_roll if roll is None else roll, frame.face_width / 2) + dz * EZ
        motion = response.motion(1000.0, point)
        expected = closed_rotation(response, diameter, 1000.0, dz, roll)
        np.testing.assert_allclose(motion.rotation[:2], expected[:2], rtol=1e-9, atol=1e-12 * np.abs(expected).max())
        mis = response.misalignment(motion)
        assert mis["face"] == pytest.approx(closed_face(response, expected), rel=1e-9)
        assert Misalignment(mis["in_plane"], mis["out_of_plane"]).across_face(case.pair) == pytest.approx(
            mis["face"], rel=1e-12)
    assert abs(mis["face"]) > 1e-6  # microns, not round-off


def closed_fixed_point(response, diameter, torque, k, roll=None):
    """(f_sys, K, k f/(2W), A) of the closed form: the fixed point of f_sys = A + B Δz with the linear or
    triangular load (the resultant at pinion roll distance `roll`, default the pitch point)."""
    f, w = response.frame, response.mesh_force(torque)
    b, s = f.face_width, f.sense
    a0 = closed_face(response, closed_rotation(response, diameter, torque, 0.0, roll))
    slope = (closed_face(response, closed_rotation(response, diameter, torque, 1e-3, roll)) - a0) / 1e-3

    def offset(total):  # Δz of the resultant
        if k * abs(total) / (2 * w) <= 1:
            return s * k * total * b / (12 * w)
        bc = math.sqrt(2 * w * b * b / (k * abs(total)))
        return s * math.copysign(b / 2 - bc / 3, total)

    fs = brentq(lambda x: a0 + slope * offset(x) - x, min(0.0, a0) - 1e-9, max(0.0, a0) + 1e-9, xtol=1e-15)
    ratio = k * abs(fs) / (2 * w)
    return fs, (1 + ratio if ratio <= 1 else math.sqrt(4 * ratio)), ratio, a0


@pytest.fixture(scope="module", params=list(PAIRS))
def coupled(request):
    case = pair_case(request.param, torques=TORQUES)
    return (PAIRS[request.param][4] * 1e-3, case, run_ltca(case),
            run_ltca(case, errors="none", system_deflection=False))


def test_coupled_misalignment_and_face_load_factor_are_the_closed_forms(coupled):
    diameter, case, ds, error_free = coupled
    response = SystemResponse(system_model(case, case.pair))
    k = error_free.mesh_stiffness.mean("pinion_angle").values
    edge = error_free.face_load_factor.values - 1
    for i, torque in enumerate(TORQUES):
        fs, kh, ratio, uncoupled = closed_fixed_point(response, diameter, torque, k[i], float(ds.load_roll[i]))
        full = ratio <= 1
        assert (ds.contact_share.min("pinion_angle").values[i] == 1.0) == full
        # the misalignment the coupled LTCA sees: within 1 % of the closed form's fixed point
        assert float(ds.system_misalignment[i]) == pytest.approx(fs, rel=0.01)
        # the uncoupled LTCA's load gives nearly beam theory's misalignment at mid-face (helical: its resultant
        # sits slightly off mid-face), which the coupling reduces by more than the comparison's tolerance
        assert float(ds.coupling_system_misalignment[i, 0]) == pytest.approx(uncoupled, rel=0.01)
        assert abs(uncoupled - fs) > 0.03 * abs(fs)
        measured = float(ds.face_load_factor[i])
        ratio_k = (measured - 1) / (kh - 1 + edge[i]) if full else measured / kh
        print(f"{ds.attrs['case']} {torque:g} N m: contact {float(ds.contact_share[i].min()):.2f}, f LTCA/closed "
              f"{float(ds.system_misalignment[i]) / fs:.4f}, reduction {1 - fs / uncoupled:.3f}, "
              f"{'(K-1)/(closed+edge-1)' if full else 'K/closed'} {ratio_k:.4f}")
        if full:  # K − 1 within 10 % of the closed form's plus the LTCA's edge excess
            assert measured - 1 == pytest.approx(kh - 1 + edge[i], rel=0.10)
        else:
            assert measured == pytest.approx(kh, rel=0.08)
    assert int(ds.coupling_iterations.min()) >= 2


def test_iso_face_load_factor_uses_the_coupled_misalignment(coupled):
    """`face_load_factor_iso` is ISO 6336-1's formula with the LTCA's misalignment (transverse) and c_γβ."""
    from helixdyn.gear.iso6336 import face_load_factor, pair_mesh_stiffness
    _, case, ds, _ = coupled
    c_beta = pair_mesh_stiffness(case.pair)["c_gamma_beta"]
    cb = math.cos(case.pair.base_helix_angle)
    for i, torque in enumerate(TORQUES):
        line = torque / case.pair.reference_radius(case.pair.wheel) / (case.pair.face_width * 1e3)
        f = abs(float(ds.system_misalignment[i])) / cb * 1e6
        assert float(ds.face_load_factor_iso[i]) == pytest.approx(face_load_factor(f, c_beta, line), rel=1e-12)
        assert float(ds.iso_line_load[i]) == pytest.approx(line * 1e3, rel=1e-12)
    assert "not evaluated" in ds.attrs["iso_method_c"]  # the pinion is off-centre and no K' is given
    assert np.all(np.isnan(ds.face_load_factor_iso_c.values))
