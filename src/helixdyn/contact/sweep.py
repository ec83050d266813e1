"""Error-free mesh stiffness of standard gear pairs against ISO 6336-1 method B and the FE compliance: the sweep
behind the analytic compliance's validation (docs/ltca.md, tests/validation/test_compliance_sweep.py,
bench/compliance_sweep.py).

Pairs: solid blanks, x = 0, ISO 53 basic rack (h_fP = 1.25 m_n, ρ_fP = 0.38 m_n), α_n = 20°, steel (the built-in
case's material and LTCA settings otherwise), a tangential line load of 300 N/mm at the reference circle, face
width 10 m_n, error-free flanks, mean of k_m cos²β_b over one mesh cycle on 16 positions × 64 points per line
(face step b/64). ISO: c_γα·b of `helixdyn.gear.iso6336.mesh_stiffness` (C_M = 0.8, C_R = 1, C_B = 0.975,
z_n = z/(cos²β_b cos β)), transverse, N/m.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..gear.geometry import Gear, GearPair
from ..gear.iso6336 import mean_mesh_stiffness_n_per_m, mesh_stiffness
from .compliance import slice_compliance
from .local import LocalContact
from .ltca import solve_ltca
from .model import LtcaModel

LINE_LOAD = 300e3  # N/m of face width, tangential at the reference circle


def sweep_pair(teeth_pinion, teeth_wheel, normal_module_mm, helix_angle_deg, face_width_mm=None):
    """GearPair of the sweep (solid blanks, x = 0, ISO 53 rack, α_n 20°); face width 10 m_n unless given [mm]."""
    spur = helix_angle_deg == 0
    b = face_width_mm if face_width_mm is not None else 10.0 * normal_module_mm
    return GearPair(Gear(teeth_pinion, "spur" if spur else "right"), Gear(teeth_wheel, "spur" if spur else "left"),
                    normal_module_mm * 1e-3, math.radians(20.0), math.radians(helix_angle_deg), b * 1e-3)


def sweep_model(compliance="analytic", positions=16, points=64, **settings) -> LtcaModel:
    """The sweep's LTCA model (other `settings` override its defaults)."""
    return LtcaModel(compliance=compliance, positions_per_mesh=positions, points_per_line=points, **settings)


def output_torque(pair: GearPair, line_load=LINE_LOAD):
    """Output torque [N m] on the wheel for a tangential line load [N/m] at the reference circle."""
    return line_load * pair.face_width * pair.reference_radius(pair.wheel)


def iso_stiffness(pair: GearPair):
    """ISO 6336-1 method B c_γα·b [N/m], transverse (C_M = 0.8, solid blanks)."""
    iso = mesh_stiffness(pair.pinion.teeth, pair.wheel.teeth, pair.normal_module * 1e3, 20.0,
                         math.degrees(pair.helix_angle), 0.0, 0.0, pair.transverse_contact_ratio,
                         dedendum_coefficient=pair.pinion.dedendum_coefficient)
    return mean_mesh_stiffness_n_per_m(iso["c_gamma_alpha"], pair.face_width * 1e3)


def iso_theoretical_single_stiffness(pair: GearPair):
    """ISO 6336-1 theoretical single stiffness c'_th·C_B [N/(mm·µm)] (no C_M, C_R, cos β; x = 0)."""
    iso = mesh_stiffness(pair.pinion.teeth, pair.wheel.teeth, pair.normal_module * 1e3, 20.0,
                         math.degrees(pair.helix_angle), 0.0, 0.0, pair.transverse_contact_ratio,
                         dedendum_coefficient=pair.pinion.dedendum_coefficient)
    return iso["c_th_prime"] * iso["basic_rack_factor"]


def _spur_only(pair: GearPair):
    if pair.helix_angle != 0:
        raise ValueError("the single-pair decomposition is defined for spur pairs (helix_angle 0)")


def pitch_rolls(pair: GearPair):
    """Transverse roll distances [m] of the pitch point on the pinion and on the wheel."""
    roll = pair.reference_radius(pair.pinion) * math.sin(pair.transverse_pressure_angle)
    return roll, pair.line_of_action_length - roll


def pair_global_compliance(pair: GearPair, pinion_roll):
    """Global compliance of one spur tooth pair per unit face width [m²/N] (c'_1 + c'_2, no local contact) at the
    pinion roll distances `pinion_roll` [m]; a uniform load along the face deflects exactly this much."""
    _spur_only(pair)
    roll = np.atleast_1d(np.asarray(pinion_roll, float))
    return (slice_compliance(pair, pair.pinion, roll)["total"]
            + slice_compliance(pair, pair.wheel, pair.line_of_action_length - roll)["total"])


def single_pair_stiffness(pair: GearPair, law: str | None = "palmgren", line_load=LINE_LOAD):
    """Stiffness of one spur tooth pair at the pitch point carrying the whole load, per unit face width
    [N/(mm·µm)]: 1/(c'_1 + c'_2 + u/q) with u the approach of local law `law` (None: no local contact) under the
    normal line load q = line_load/cos α [N/m] along the full face width."""
    _spur_only(pair)
    roll = pitch_rolls(pair)[0]
    compliance = float(pair_global_compliance(pair, roll)[0])
    if law is not None:
        q = line_load / math.cos(pair.normal_pressure_angle)
        length = pair.face_width
        radius = roll * (pair.line_of_action_length - roll) / pair.line_of_action_length
        depth = np.array([[pair.reference_radius(g) * math.sin(float(pair.transverse_tooth_half_angle(
            g, pair.reference_radius(g))))] for g in pair.gears])
        e = (pair.pinion.material.youngs_modulus, pair.wheel.material.youngs_modulus)
        local = LocalContact(law, e, pair.pinion.material.poisson_ratio, [length], [length], radius=[radius],
                             depth=depth)
        compliance += float(local.approach(np.array([q * length]))[0]) / q
    return 1e-9 / compliance


def compliance_only_mean_stiffness(pair: GearPair, samples=256):
    """Mean mesh stiffness per unit face width [N/(mm·µm)] of an error-free spur pair without local contact:
    the pairs in contact at one position deflect alike, so k = Σ_j 1/(c'_1 + c'_2)_j, averaged over one base
    pitch (`samples` positions)."""
    _spur_only(pair)
    start, pitch = pair.pinion_roll_start, pair.base_pitch
    s = start + pitch * (np.arange(samples) + 0.5) / samples
    total = np.zeros(samples)
    for n in range(math.ceil(pair.transverse_contact_ratio) + 1):
        roll = s + n * pitch
        inside = roll <= pair.pinion_roll_end
        if inside.any():
            total[inside] += 1.0 / pair_global_compliance(pair, roll[inside])
    return 1e-9 * float(total.mean())


def iso_ratio_decomposition(teeth_pinion, teeth_wheel, normal_module_mm, laws=("palmgren", "weber", "lundberg")):
    """The parts of the ratio of the analytic mean mesh stiffness to ISO's c_γα·b for a spur pair of the sweep.

    analytic/ISO = [k_1/(c'_th C_B)] · [(k_mean/k_1)/(0.75 ε_α + 0.25)] / C_M exactly, with k_1 the single-pair
    stiffness at the pitch point and k_mean the LTCA's mean mesh stiffness per unit width — both of the teeth on a
    rigid body (``gear_body = "rigid"``; the decomposition is of the tooth model, the body comes on top).
    Returned (dict): ``iso_single`` c'_th C_B, ``global_single`` k_1 without local contact, ``global_mean`` k_mean
    without local contact (both analytic, [N/(mm·µm)]), ``iso_factor`` 0.75 ε_α + 0.25, ``global_factor`` =
    global_mean /
    global_single; per law: ``single_<law>`` k_1, ``mean_<law>`` LTCA k_mean [N/(mm·µm)], ``ratio_<law>`` the LTCA
    analytic/ISO c_γα·b.
    """
    pair = sweep_pair(teeth_pinion, teeth_wheel, normal_module_mm, 0.0)
    eps = pair.transverse_contact_ratio
    out = {"iso_single": iso_theoretical_single_stiffness(pair), "iso_factor": 0.75 * eps + 0.25,
           "global_single": single_pair_stiffness(pair, None), "global_mean": compliance_only_mean_stiffness(pair)}
    out["global_factor"] = out["global_mean"] / out["global_single"]
    iso = iso_stiffness(pair)
    for law in laws:
        mean = mean_transverse_stiffness(pair, local_contact=law, gear_body="rigid")
        out[f"single_{law}"] = single_pair_stiffness(pair, law)
        out[f"mean_{law}"] = mean / pair.face_width * 1e-9
        out[f"ratio_{law}"] = mean / iso
    return out


def mean_transverse_stiffness(pair: GearPair, compliance="analytic", **settings):
    """Mean k_m cos²β_b [N/m] of the error-free pair over one mesh cycle at the sweep's line load."""
    pair.validate()
    ds = solve_ltca(pair, None, [output_torque(pair)], sweep_model(compliance, **settings), check=False)
    return float(ds.mesh_stiffness_transverse.mean())


#: the FE reference points of the fit and of the sweep test: (z1, z2), m_n 5 mm, b = 10 m_n
FE_PAIRS = ((20, 20), (20, 40))
FE_BETAS = (0.0, 15.0, 25.0, 35.0)


def fe_reference(resolution="default"):
    """{(z1, z2, beta): mean k_m cos²β_b [N/m]} with the FE compliance (tables cached in $HELIXDYN_CACHE)."""
    return {(z1, z2, beta): mean_transverse_stiffness(sweep_pair(z1, z2, 5.0, beta), "fe", fe_resolution=resolution)
            for z1, z2 in FE_PAIRS for beta in FE_BETAS}


def fit_coupling_length(fe, lengths=None):
    """The face-coupling length ℓ/m_n of the grid `lengths` that minimises the largest |ln(analytic/FE)| over the
    FE reference points `fe` (default grid 0.30, 0.35 … 1.50); returns (best, {ℓ/m_n: (min, max) of analytic/FE}).
    """
    lengths = np.arange(0.30, 1.501, 0.05) if lengths is None else lengths
    table = {}
    for ell in lengths:
        ratios = [mean_transverse_stiffness(sweep_pair(z1, z2, 5.0, beta), face_coupling=ell * 5e-3) / k
                  for (z1, z2, beta), k in fe.items()]
        table[round(float(ell), 2)] = (min(ratios), max(ratios))
    best = min(table, key=lambda e: max(abs(math.log(v)) for v in table[e]))
    return best, table




#: the ISO sweep: helix angles [deg], tooth-number pairs, normal modules [mm]
ISO_GRID = {
    "helix_angle": (0.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0),
    "teeth": ((20, 20), (20, 40), (25, 25), (30, 60)),
    "normal_module": (3.0, 5.0, 10.0),
}


def held_pair(pair: GearPair, body_depth_modules: float) -> GearPair:
    """`pair` with both blanks held (bored) `body_depth_modules` normal modules below their root circles.

    A solid blank's FE model needs a boundary somewhere: the package's FE holds it 4 m_n below the root circle
    (`contact.fe.mesh`); this moves that boundary, for the body-depth study (docs/ltca.md)."""
    depth = body_depth_modules * pair.normal_module

    def held(g: Gear) -> Gear:
        return replace(g, bore_diameter=2.0 * (pair.root_radius(g) - depth))

    return replace(pair, pinion=held(pair.pinion), wheel=held(pair.wheel))


def fe_tooth_deflections(pair: GearPair, resolution, offsets=range(7)):
    """FE deflection of the teeth of each gear of `pair` per unit load on one tooth at the pitch point.

    A uniform line load along the pitch-point contact line of tooth 0 (spur pairs only); for each gear a tuple
    (gear teeth, array over `offsets` of the mean normal deflection of tooth k at the same roll distance per unit
    load per unit face width [m²/N]); k > 0 and k < 0 are the teeth on either side (not symmetric: the load leans
    towards one side). `resolution`: a name or a `contact.fe.mesh.MeshResolution` (e.g. a wider
    sector). Needs scikit-fem (the FE tables are built or read from the cache)."""
    from .fe.compliance import fe_flank_compliance
    _spur_only(pair)
    n = 41
    y = (np.arange(n) + 0.5) / n * pair.face_width
    yi, yj = np.meshgrid(y, y, indexing="ij")
    out = []
    for gear, roll in zip(pair.gears, pitch_rolls(pair)):
        fe = fe_flank_compliance(pair, gear, resolution=resolution, progress=False)
        r, zero = np.full_like(yi, roll), np.zeros(yi.shape, dtype=int)
        values = [(fe.influence(zero + k, r, yi, r, yj) * pair.face_width / n).sum(1).mean() for k in offsets]
        out.append((gear.teeth, np.array(values)))
    return out
