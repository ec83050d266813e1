"""The analytic compliance against the FE compliance, ISO 6336-1 and a published spur tooth-pair stiffness, over
helix angle, tooth numbers and module (pairs, load and conventions: `helixdyn.contact.sweep`).

Tolerances:
- FE: ±6 % on the mean k_m (the acceptance of the analytic model). The fast subset uses the coarse FE mesh, which
  is 3.7 % stiffer than the default one on these pairs (measured: 1.037–1.039 at β = 0/15/25/35° for 20/20,
  m_n 5), so the default-mesh reference lies inside the same band; the slow test uses the default tables.
- ISO: the ratio to c_γα·b must not depend on the helix angle (max/min ≤ 1.10 over β = 0–35° for every tooth
  pair and module): ISO's fit already contains β through z_n and cos β.
- Published spur reference: ±8 % against ISO's theoretical single stiffness c'_th·C_B, a third of the 25 % that
  separates it from measurements (C_M = 0.8); the former transverse-slice model was 27 % too soft there.
"""
import math

import numpy as np
import pytest

from helixdyn.contact.compliance import slice_compliance
from helixdyn.contact.local import LocalContact
from helixdyn.contact.sweep import (
    FE_BETAS,
    FE_PAIRS,
    ISO_GRID,
    compliance_only_mean_stiffness,
    iso_ratio_decomposition,
    iso_stiffness,
    iso_theoretical_single_stiffness,
    mean_transverse_stiffness,
    single_pair_stiffness,
    sweep_pair,
)
from helixdyn.gear.iso6336 import mesh_stiffness

FE_TOLERANCE = 0.06


def analytic_over_fe(z1, z2, beta, resolution):
    """The teeth and their near field, analytic against the FE sector: the analytic model on a rigid body (the FE
    sector's clamped cuts hold its rim; the gear body is checked against the whole-gear FE, test_tooth_on_body.py)."""
    pair = sweep_pair(z1, z2, 5.0, beta)
    return (mean_transverse_stiffness(pair, gear_body="rigid")
            / mean_transverse_stiffness(pair, "fe", fe_resolution=resolution, gear_body="rigid"))


@pytest.mark.parametrize("beta", [0.0, 35.0])
def test_analytic_mean_stiffness_matches_coarse_fe_spur_and_35_degrees(beta):
    """Fast subset (20/20, m_n 5, b 50 mm, spur and 35°; two coarse tables, a few seconds each from an empty cache):
    the analytic mean k_m is within ±6 % of the FE's at both ends of the helix-angle range."""
    pytest.importorskip("skfem")
    ratio = analytic_over_fe(20, 20, beta, "coarse")
    print(f"beta {beta:g}: analytic / coarse FE = {ratio:.3f}")
    assert abs(ratio - 1.0) <= FE_TOLERANCE


@pytest.mark.slow
def test_analytic_mean_stiffness_matches_fe_over_the_sweep():
    """Acceptance: 20/20 and 20/40, β = 0/15/25/35°, default FE tables: analytic within ±6 % of FE everywhere, and no
    trend with the helix angle beyond the FE's own (max/min of the ratio ≤ 1.06)."""
    pytest.importorskip("skfem")
    ratios = {(z1, z2, b): analytic_over_fe(z1, z2, b, "default") for z1, z2 in FE_PAIRS for b in FE_BETAS}
    print({k: round(v, 3) for k, v in ratios.items()})
    values = np.array(list(ratios.values()))
    assert np.all(np.abs(values - 1.0) <= FE_TOLERANCE)
    for z1, z2 in FE_PAIRS:
        per_pair = [ratios[(z1, z2, b)] for b in FE_BETAS]
        assert max(per_pair) / min(per_pair) <= 1.06


#: the default run's subset of `ISO_GRID` (12 of its 84 pairs): the smallest and the largest tooth pairs (z1 = z2
#: and z1 ≠ z2), the smallest and the largest module and three helix angles; the whole grid runs with -m slow
FAST_GRID = {"helix_angle": (0.0, 20.0, 35.0), "teeth": ((20, 20), (30, 60)), "normal_module": (3.0, 10.0)}


@pytest.fixture(scope="module", params=[pytest.param(FAST_GRID, id="subset"),
                                        pytest.param(ISO_GRID, id="grid", marks=pytest.mark.slow)])
def iso_ratios(request):
    """(grid, analytic / ISO c_γα·b over it): one error-free LTCA per pair (~3 s each on a loaded 2-core machine)."""
    grid = request.param
    return grid, {(z, m, b): mean_transverse_stiffness(sweep_pair(*z, m, b)) / iso_stiffness(sweep_pair(*z, m, b))
                  for z in grid["teeth"] for m in grid["normal_module"] for b in grid["helix_angle"]}


def test_ratio_to_iso_does_not_depend_on_the_helix_angle(iso_ratios):
    """max/min over β = 0–35° ≤ 1.03 for every tooth pair (20/20 … 30/60) and module (3, 5, 10 mm), with the gear
    body (measured 1.006–1.023). (Before the normal-section slices: 1.45–1.52.)"""
    grid, ratios = iso_ratios
    for z in grid["teeth"]:
        for m in grid["normal_module"]:
            r = [ratios[(z, m, b)] for b in grid["helix_angle"]]
            assert max(r) / min(r) <= 1.03, (z, m, r)


def test_ratio_to_iso_within_10_percent_over_helix_angle_and_module_per_tooth_pair(iso_ratios):
    """For each tooth-number pair the ratio varies by less than 10 % over β = 0–35° and m_n = 3–10 mm together
    (measured 1.06–1.07: the module part is the local law's size effect). Across tooth numbers it does not, and is
    not meant to: ISO's tooth-number trend is a fit (docs/gear-body.md); the gear body's coupling of neighbouring
    teeth, which the whole-gear FE confirms, grows with z."""
    grid, ratios = iso_ratios
    for z in grid["teeth"]:
        r = [ratios[(z, m, b)] for m in grid["normal_module"] for b in grid["helix_angle"]]
        print(z, f"max/min {max(r) / min(r):.3f}")
        assert max(r) / min(r) <= 1.10, (z, r)


def test_compliance_alone_does_not_depend_on_the_module():
    """Decomposition of the ratio to ISO, module part: the global compliance per unit face width (teeth and body,
    no local contact) is a function of the shape only, so with b = 10 m_n the single-pair and the mean mesh
    stiffness per unit width are the same at m_n 3, 5 and 10 mm; the ratio's module trend (4.5 % for 20/20) is
    therefore entirely the local contact law's."""
    for teeth in ((20, 20), (30, 60)):
        single = [single_pair_stiffness(sweep_pair(*teeth, m, 0.0), None) for m in ISO_GRID["normal_module"]]
        mean = [compliance_only_mean_stiffness(sweep_pair(*teeth, m, 0.0)) for m in ISO_GRID["normal_module"]]
        assert max(single) / min(single) == pytest.approx(1.0, abs=1e-6)
        assert max(mean) / min(mean) == pytest.approx(1.0, abs=1e-6)
        law = [single_pair_stiffness(sweep_pair(*teeth, m, 0.0), "palmgren") for m in ISO_GRID["normal_module"]]
        assert law[0] > law[1] > law[2]  # the local approach at a fixed line load grows with size


def test_iso_single_stiffness_rises_faster_with_tooth_number_than_the_analytic_pair():
    """Decomposition, tooth-number part (spur, m_n 5): from 20/20 to 30/60 ISO's theoretical single stiffness
    c'_th C_B rises by 19.7 %; the analytic single pair rises by 12.6 % without local contact and by 7 % with the
    Palmgren approach (which hardly depends on z). (The FE with a 13-tooth sector follows ISO's trend within ~1 %,
    the package's 5-tooth FE does not: docs/ltca.md.) Asserted: ISO's rise exceeds the analytic pair's by more than
    5 %, and the contact-ratio part (LTCA k_mean/k_1 against 0.75 ε_α + 0.25) is within ±3 % of ISO at both ends."""
    lo, hi = sweep_pair(20, 20, 5.0, 0.0), sweep_pair(30, 60, 5.0, 0.0)
    iso_rise = iso_theoretical_single_stiffness(hi) / iso_theoretical_single_stiffness(lo)
    global_rise = single_pair_stiffness(hi, None) / single_pair_stiffness(lo, None)
    law_rise = single_pair_stiffness(hi) / single_pair_stiffness(lo)
    print(f"rise 20/20 -> 30/60: ISO {iso_rise:.3f}, global {global_rise:.3f}, with Palmgren {law_rise:.3f}")
    assert iso_rise / global_rise > 1.05
    assert global_rise > law_rise > 1.0
    for teeth in ((20, 20), (30, 60)):
        d = iso_ratio_decomposition(*teeth, 5.0, laws=("palmgren",))
        factor = d["mean_palmgren"] / d["single_palmgren"] / d["iso_factor"]
        assert abs(factor - 1.0) <= 0.03, (teeth, factor)


def test_ratio_to_iso_level(iso_ratios):
    """The level band documented in docs/ltca.md: with the gear body the analytic mean stiffness lies at 0.81–1.04
    of ISO's c_γα·b (which contains the empirical C_M = 0.8) over the whole grid; the low end is the large pairs
    (30/60), whose neighbouring teeth share the body's deformation (the whole-gear FE's coupling,
    test_tooth_on_body.py),
    the module trend is the local law's size effect. Asserted: inside [0.80, 1.05], and 30/60 below 20/20 at every
    module and helix angle."""
    grid, ratios = iso_ratios
    values = np.array(list(ratios.values()))
    print(f"analytic / ISO: {values.min():.3f} .. {values.max():.3f}")
    assert np.all((values >= 0.80) & (values <= 1.05))
    for m in grid["normal_module"]:
        for b in grid["helix_angle"]:
            assert ratios[((30, 60), m, b)] < ratios[((20, 20), m, b)]


@pytest.mark.parametrize("teeth", [(20, 20), (20, 40), (30, 60), (50, 50)])
def test_spur_pair_single_stiffness_near_the_published_theoretical_value(teeth):
    """Published absolute reference (spur tooth pair at the pitch point, one pair in contact): ISO 6336-1 method B's
    theoretical single stiffness c'_th (its q' fit for solid steel spur gears, ×C_B = 0.975 for the ISO 53 rack;
    without the empirical C_M). The analytic single-pair stiffness is 1/(c'_1 + c'_2 + u/q): the two teeth's
    slice compliances at the pitch point plus the Weber–Banaschek flattening of the contact line (the local law
    of the same theory), at 300 N/mm. Within ±8 % (module docstring)."""
    pair = sweep_pair(*teeth, 5.0, 0.0)
    roll = pair.reference_radius(pair.pinion) * math.sin(pair.transverse_pressure_angle)
    teeth_part = (slice_compliance(pair, pair.pinion, roll)["total"][0]
                  + slice_compliance(pair, pair.wheel, pair.line_of_action_length - roll)["total"][0])
    q = 300e3 / math.cos(pair.normal_pressure_angle)  # normal load per unit length, one pair
    length = pair.face_width
    radius = roll * (pair.line_of_action_length - roll) / pair.line_of_action_length
    depth = np.array([[pair.reference_radius(g) * math.sin(float(pair.transverse_tooth_half_angle(
        g, pair.reference_radius(g))))] for g in pair.gears])
    law = LocalContact("weber", (206e9, 206e9), 0.3, [length], [length], radius=[radius], depth=depth)
    flattening = law.approach(np.array([q * length]))[0] / q
    analytic = 1e-9 / (teeth_part + flattening)  # N/(mm µm)
    iso = mesh_stiffness(*teeth, 5.0, 20.0, 0.0, 0.0, 0.0, pair.transverse_contact_ratio)
    reference = iso["c_th_prime"] * iso["basic_rack_factor"]
    print(f"{teeth}: analytic {analytic:.2f}, ISO c'_th C_B {reference:.2f} N/(mm um)")
    assert analytic == pytest.approx(reference, rel=0.08)


@pytest.mark.slow
def test_analytic_tooth_tracks_the_fe_tooth_relative_deflection_over_tooth_numbers():
    """Body-depth study (coarse FE, 13-tooth sector, spur, m_n 5; docs/ltca.md). A solid blank's FE needs a
    boundary: holding the body 4 or 8 m_n below the root circle changes a tooth's own deflection by 16–37 % (the
    most for small gears), but its deflection relative to the neighbouring teeth (the mean of both) by less than
    5 %. That relative part is a property of the tooth and its root, and the analytic slice must follow its trend
    with the tooth number (z = 20, 30, 60) within 3 % at either depth; the level differs (the half-plane body
    term, ≈ 1.3×)."""
    pytest.importorskip("skfem")
    import dataclasses

    from helixdyn.contact.fe.mesh import RESOLUTIONS
    from helixdyn.contact.sweep import fe_tooth_deflections, held_pair, pitch_rolls
    res = dataclasses.replace(RESOLUTIONS["coarse"], name="coarse-13-teeth", teeth=13)
    own, relative, ratio = {}, {}, {}
    for teeth in ((20, 20), (30, 60)):
        base = sweep_pair(*teeth, 5.0, 0.0)
        analytic = [slice_compliance(base, g, roll)["total"][0] for g, roll in zip(base.gears, pitch_rolls(base))]
        for depth in (4.0, 8.0):
            for (z, v), an in zip(fe_tooth_deflections(held_pair(base, depth), res, offsets=(-1, 0, 1)), analytic):
                own[z, depth], relative[z, depth] = v[1], v[1] - 0.5 * (v[0] + v[2])
                ratio[z, depth] = an / relative[z, depth]
    print({k: round(v, 3) for k, v in ratio.items()})
    for z in (20, 30, 60):
        assert own[z, 8.0] / own[z, 4.0] > 1.15  # the body boundary matters for the own deflection ...
        assert relative[z, 8.0] / relative[z, 4.0] == pytest.approx(1.0, abs=0.05)  # ... not for the relative one
    for depth in (4.0, 8.0):
        r = [ratio[z, depth] for z in (20, 30, 60)]
        assert max(r) / min(r) <= 1.03
