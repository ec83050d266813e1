"""A tooth on its body, the model against the package's whole-gear FE (`contact.fe.whole_gear`): the check behind
the gear-body model (docs/gear-body.md, tests/validation/test_tooth_on_body.py, bench/gear_body.py).

Spur gears of the compliance sweep (`contact.sweep.sweep_pair`, solid blank bored to a hub radius h·r_f, held
there); one tooth loaded at a roll distance by a unit normal load per unit face width. Per gear:

* model = tooth slices with their near-field foundation (`contact.compliance.slice_compliance`) + the body's local
  part (`contact.body_terms.BodyTerms`, own tooth) + the rim's rigid motion on the blank (`gear.body`: torsion
  r_b² c_θ and translation 1/k_t, the gear-body element of the system model);
* FE = the whole-gear FE's own-tooth deflection (local indentation removed, as in the FE tables).

For the neighbouring teeth the same with the body part at tooth k and the rigid motion's share there
(r_b² c_θ + n_0·n_k/k_t): the coupling that the analytic model has through the body alone.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..gear.blank import blank_layers
from ..gear.body import torsion_compliance, translation_stiffness
from .body_terms import BodyTerms
from .compliance import slice_compliance
from .sweep import pitch_rolls, sweep_pair


def bored_gear_pair(teeth: int, normal_module_mm: float, hub_ratio: float):
    """The spur sweep pair z/z whose pinion is bored to ``hub_ratio`` × its root radius: (pair, pinion)."""
    base = sweep_pair(teeth, teeth, normal_module_mm, 0.0)
    gear = replace(base.pinion, bore_diameter=2 * hub_ratio * base.root_radius(base.pinion))
    pair = replace(base, pinion=gear)
    return pair, gear


def profile_rolls(pair, gear, count: int = 9):
    """`count` roll distances [m] equally spaced from the form circle to the tip circle, and the pitch point's."""
    rb = pair.base_radius(gear)
    lo, hi = max(pair.form_roll_distance(gear), 0.0), math.sqrt(pair.tip_radius(gear) ** 2 - rb**2)
    return np.linspace(lo, hi, count), pitch_rolls(pair)[0]


def rigid_rim_compliance(pair, gear):
    """(r_b² c_θ, 1/k_t) [m²/N per unit face width]: rotation and translation of the rim on its blank, the
    normal unit load's share of the gear-body element."""
    layers = blank_layers(pair, gear)
    m = gear.material
    widths = layers.widths / layers.face_width
    torsion = torsion_compliance(layers.radii, widths, m.shear_modulus)
    return (pair.base_radius(gear) ** 2 * torsion,
            1 / translation_stiffness(layers.radii, widths, m.youngs_modulus, m.poisson_ratio, 1.0))


def model_tooth_on_body(pair, gear, rolls, offsets=(0,)):
    """Model deflections (rolls, offsets) [m²/N per unit face width] of tooth k under the load on tooth 0."""
    rolls = np.atleast_1d(np.asarray(rolls, float))
    body = BodyTerms(pair, gear, "pinion")
    torsion, translation = rigid_rim_compliance(pair, gear)
    slices = slice_compliance(pair, gear, rolls)["total"]
    out = np.empty((rolls.size, len(offsets)))
    z = gear.teeth
    for j, k in enumerate(offsets):
        local = body.influence(k, rolls, 0.0, rolls, 0.0) * pair.face_width
        phi = 2 * math.pi * k / z
        out[:, j] = local + torsion + math.cos(phi) * translation + (slices if k == 0 else 0.0)
    return out


def fe_path_tooth_on_body(pair, gear, rolls, offsets=(0,), resolution="default", points=41):
    """The same deflections with the loaded tooth from the FE tables (`fe.compliance`, ``body=True``: the sector's
    own tooth and the body kernel): a uniform line load across the face, the mean deflection across it."""
    from .fe.compliance import fe_flank_compliance
    fe = fe_flank_compliance(pair, gear, resolution=resolution, progress=False, role="pinion", body=True)
    y = (np.arange(points) + 0.5) / points * pair.face_width
    yi, yj = np.meshgrid(y, y, indexing="ij")
    torsion, translation = rigid_rim_compliance(pair, gear)
    out = np.empty((np.size(rolls), len(offsets)))
    for i, roll in enumerate(np.atleast_1d(rolls)):
        r = np.full_like(yi, roll)
        for j, k in enumerate(offsets):
            table = (fe.influence(np.full(yi.shape, k), r, yi, r, yj) * pair.face_width / points).sum(1).mean()
            out[i, j] = table + torsion + math.cos(2 * math.pi * k / gear.teeth) * translation
    return out


def compare(teeth: int, normal_module_mm: float, hub_ratio: float, resolution="default", offsets=(0, 1, 2),
            path: str = "analytic"):
    """Model and FE of one gear: dict with rolls, pitch (index), model and fe (rolls, offsets) [m²/N]; ``path``
    "analytic" (the tooth slices) or "fe" (the loaded tooth from the FE tables, `fe_path_tooth_on_body`)."""
    from .fe.whole_gear import whole_gear_compliance
    pair, gear = bored_gear_pair(teeth, normal_module_mm, hub_ratio)
    grid, pitch = profile_rolls(pair, gear)
    rolls = np.append(grid, pitch)
    fe = whole_gear_compliance(pair, gear, hub_ratio * pair.root_radius(gear), rolls, offsets=offsets,
                               resolution=resolution)
    measured = fe.deflection.copy()
    measured[:, list(offsets).index(0)] = fe.own
    model = (fe_path_tooth_on_body(pair, gear, rolls, offsets) if path == "fe"
             else model_tooth_on_body(pair, gear, rolls, offsets))
    return {"rolls": rolls, "pitch": rolls.size - 1, "model": model,
            "fe": measured, "offsets": tuple(offsets), "dofs": fe.dofs}


def ratios(result):
    """(pitch point, profile mean) of model / FE for the own tooth."""
    own = result["offsets"].index(0)
    model, fe, p = result["model"][:, own], result["fe"][:, own], result["pitch"]
    return model[p] / fe[p], model[:p].mean() / fe[:p].mean()
