"""The gear body's part of one gear's flank compliance: what the disc on its hub adds to the tooth and its near-field
foundation, the rim's rigid motion excluded (that is the system model's gear-body element, `system.body`).

`BodyTerms(pair, gear)` evaluates `gear.body.BodyKernel` for LTCA points: the own tooth (φ = 0) and every other tooth
(φ = ±2πk/z; the pinion's tooth entering next is its +angle neighbour, the wheel's its −angle one, as in the FE
tables). The kernel is of the transverse section of the real gear; a normal force F_n acts there with its transverse
part F_n cos β_b and its deflection is read back along the normal, hence × cos² β_b. The body responds to the
tooth's load as a whole (its deformation spreads over a region of the size of the gear, not of the module): it is
uniform across the face, 1/b per unit face width: every transverse section carries the same 2D deformation under
all the tooth loads projected into one plane, each at its own angle — its tooth's plus the helix's turn of the
section at its face position, tan β / r per unit of face (right hand; a left-hand gear is the mirror image).
At a point on the flank at roll distance ρ the contact force has the components (radial, tangential) =
(−sin ψ, cos ψ) in the frame of the tooth's centre line, ψ = ρ/r_b − θ_b the
angle of its base-circle tangent point (θ_b the tooth's half angle on the base circle).

The near field of the own tooth: the half-plane sum Σ cos(nφ)/n is replaced at φ = 0 by L(0) = ln(r_f/(κ S_f)), S_f
the transverse root chord between the fillets' junctions with the root circle; κ = `BODY_NEAR_FIELD` was fitted
once to the package's whole-gear FE (`bench/gear_body.py --fit`; docs/gear-body.md): the one constant that turns
Weber–Banaschek's half-plane foundation into the foundation on a disc of the gear's own size.

A gear without a bore is solid with its shaft: its kernel is the solid disc's (held on a hub of 2 % of the root
radius, where the kernel has converged to 0.1 %); the shaft's radius enters the system model's body element only.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ..gear.blank import blank_layers
from ..gear.body import BodyKernel
from ..gear.geometry import Gear, GearPair
from ..gear.tooth import tooth_outline

#: κ of the own tooth's near field L(0) = ln(r_f/(κ S_f)) (module docstring); fitted once to the whole-gear FE
BODY_NEAR_FIELD = math.exp(1.72)
#: hub radius / root radius of the solid disc used for a gear without a bore
SOLID_HUB = 0.02
#: intervals of the kernel's table over one turn, −π .. π (linear interpolation between them)
TABLE = 4096


@lru_cache(maxsize=64)
def _kernel(radii: tuple, widths: tuple, offsets: tuple, face_width: float, youngs_modulus: float,
            poisson_ratio: float) -> BodyKernel:
    from ..gear.blank import BlankLayers
    layers = BlankLayers(np.array(radii), np.array(widths), np.array(offsets), face_width)
    return BodyKernel(layers, youngs_modulus, poisson_ratio)


def body_kernel(pair: GearPair, gear: Gear) -> BodyKernel:
    """The `BodyKernel` of `gear`'s blank (cached per blank and material)."""
    hub = None if gear.bore_diameter > 0 else SOLID_HUB * pair.root_radius(gear)
    layers = blank_layers(pair, gear, hub)
    m = gear.material
    return _kernel(tuple(layers.radii), tuple(layers.widths), tuple(layers.offsets), layers.face_width,
                   m.youngs_modulus, m.poisson_ratio)


class BodyTerms:
    """The body part of `gear`'s flank influence (see module docstring); ``influence`` as `FlankCompliance`."""

    def __init__(self, pair: GearPair, gear: Gear, role: str, near_field: float = BODY_NEAR_FIELD):
        self.kernel = body_kernel(pair, gear)
        self.teeth = gear.teeth
        self.sign = 1.0 if role == "pinion" else -1.0
        rb, rf = pair.base_radius(gear), pair.root_radius(gear)
        self.base_radius = rb
        self.base_half_angle = float(pair.transverse_tooth_half_angle(gear, rb))
        root_chord = 2 * rf * tooth_outline(pair, gear)[2]
        self.near_field_log = math.log(rf / (near_field * root_chord))
        self.scale = math.cos(pair.base_helix_angle) ** 2 / pair.face_width
        self.axial_scale = math.sin(pair.base_helix_angle) ** 2 / pair.face_width
        self.teeth_angle = self.sign * 2 * math.pi / gear.teeth
        self.twist = math.tan(pair.helix_angle) / pair.reference_radius(gear)  # transverse section turn per m of face
        self.mirror = gear.hand == "left"
        self.face_width = pair.face_width
        self._grid = np.linspace(-math.pi, math.pi, TABLE + 1)
        spread = root_chord / rf  # the root chord's angle: where the near field joins the half-plane sum
        # the terms' tables side by side, own tooth's then the other teeth's: one gather interpolates them all
        self._tables = np.hstack([np.stack(self.kernel.table(TABLE, self.near_field_log, spread, own=own))
                                  for own in (True, False)])

    def components(self, roll):
        """(radial, tangential) components of the unit contact force at transverse roll distance `roll`."""
        psi = np.asarray(roll) / self.base_radius - self.base_half_angle
        return -np.sin(psi), np.cos(psi)

    def angle(self, tooth_offset, face_i, face_j):
        """Angle φ in the transverse plane from the loaded point j to the point i (tooth offset and helix twist)."""
        dy = np.asarray(face_i, float) - np.asarray(face_j, float)
        phi = self.teeth_angle * np.asarray(tooth_offset) + self.twist * (-dy if self.mirror else dy)
        return (phi + math.pi) % (2 * math.pi) - math.pi

    def influence(self, tooth_offset, roll_i, face_i, roll_j, face_j):
        """Normal displacement at points i per unit normal force at points j [m/N] from the body."""
        phi = self.angle(tooth_offset, face_i, face_j)
        step = self._grid[1] - self._grid[0]
        x = (phi + math.pi) / step
        k = np.clip(np.floor(x).astype(int), 0, TABLE - 1)
        t = x - k
        k = np.where(np.asarray(tooth_offset) == 0, k, k + (TABLE + 1))  # another tooth: the other teeth's table
        terms = (1 - t) * self._tables[:, k] + t * self._tables[:, k + 1]
        s_i, c_i = self.components(roll_i)
        s_j, c_j = self.components(roll_j)
        value = self.kernel.combine(terms, s_i, c_i, s_j, c_j) * self.scale
        return value + self.kernel.combine_axial(terms) * self.axial_scale if self.axial_scale else value
