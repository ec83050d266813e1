"""Global tooth compliance: the flexibility matrix λ of paper Eq. 1 (normal direction, m/N).

Interface (shared with the FE tables of `fe.compliance`): a *flank compliance* of one gear answers
``influence(tooth_offset, roll_i, face_i, roll_j, face_j)`` — the normal displacement of that gear's flank at
point i per unit normal force at point j, global deformation only (bending, shear, axial compression,
fillet/rim), local contact flattening excluded. The pair's flexibility is the sum over both gears
(`pair_flexibility`).

Analytic model (`SliceCompliance`):
1. Normal-section slices. A helical tooth is a prism along the helix: its bending, shear and compression act in
   the normal section. Each slice is therefore the tooth of the virtual spur gear (`virtual_spur_pair`: z_n =
   z/(cos²β_b cos β) teeth, module m_n, pressure angle α_n, the gear's rack coefficients — ISO 21771, the z_n of
   ISO 6336), loaded along its line of action at the normal-section roll distance ρ_n = ρ_t/cos β_b (the real
   flank's normal curvature radius; exact at the reference and form circles, within 0.3 % at the tip for
   β ≤ 35°). Potential energy of that tooth as a variable-section cantilever on its real rack-generated outline
   (trochoid fillet + involute, `gear.tooth`) from the fillet's junction with the root circle: bending and axial
   compression with the plane-strain modulus, shear with factor 1.2. A slice's compliance c_v is per unit
   length of the tooth; one unit of face width holds 1/cos β of tooth length, each carrying cos β of the load,
   so the compliance per unit face width along the contact normal is c' = c_v cos β.
   (The earlier transverse slice, scaled by cos²β_b, grew too stiff as β rose: the transverse section of a
   helical tooth is about 1/cos β wider than its normal section, and bending goes with the thickness cubed.)
2. Near-field foundation below the root circle, with S_f = 2 r_f θ_f the root thickness between the fillets'
   junctions with the root circle (θ_f their half angle) and u_f the distance from the root circle to where the
   load line crosses the centre line: the elastic half-plane of Weber & Banaschek (1953), `weber_foundation`.
   What a finite disc on its hub adds to the half-plane is the body part (4.); the rim's rigid motion is not
   in λ at all but in the system model's gear-body element (`system.body`). Sainsot, Velex & Duverger's fitted
   formula for a rim clamped at its bore (J. Mech. Des. 126:748, 2004; `sainsot_foundation`, used with an
   explicit ``rim_radius``) includes that rigid motion (its bore is held) and is kept as a reference only.
   The previous version took θ_f as the half angle at the base circle and continued the flank radially below
   it (ignoring the fillet): S_f was ≈ 0.62 of the real root thickness, the foundation term ≈ 61 % of the slice
   compliance at the pitch point, and with the fillet-less beam the spur mesh ≈ 25 % softer than the FE.
3. Face coupling: a slice does not carry its load alone. Points of the same tooth are coupled across the face
   with the Green's function of a Pasternak strip (shear-coupled springs, free ends),
   G(y, y') = cosh(y_</ℓ) cosh((b − y_>)/ℓ) / (ℓ sinh(b/ℓ)), which integrates to 1 over the face (a uniform
   load deflects exactly as the slice model says), decays as e^{−|y−y'|/ℓ}/(2ℓ) in the interior and doubles at a
   free end. λ_ij = √(c'_i c'_j) G(y_i, y_j): symmetric positive definite by construction. With the LTCA's
   face step h (``face_step``) a point stands for a strip of width h and the kernel is averaged over the source
   strip: × (1 − e^{−x})/x on the same strip, × sinh(x)/x elsewhere, x = h/(2ℓ) (exact for the exponential
   kernel), so that a uniform load deflects as the slice model says on any grid (the point kernel's sums are
   (h/2ℓ) coth(h/2ℓ), 3 % too compliant at h = 0.65 ℓ).
   ℓ is the one free parameter: ℓ = COUPLING_LENGTH_MODULES · m_n = 0.4 m_n, fitted once to the FE compliance
   (default tables) — the ℓ on a 0.05 m_n grid that minimises the largest |ln(k_m analytic/k_m FE)| over
   z₁/z₂ = 20/20 and 20/40, m_n = 5 mm, b = 10 m_n, β = 0/15/25/35°, solid blanks, 300 N/mm, error-free,
   Palmgren (`bench/compliance_sweep.py --fit`; table in docs/ltca.md). The optimum is flat: 0.3–0.5 m_n all
   agree with the FE within 2.2–3 %.
   Outside the fitted face width the FE's helical pairs depend more on b than this kernel does (analytic/FE 1.07
   at b = 6 m_n and 0.95 at 20 m_n for β = 25°, 1.16 at ε_β = 1 for β = 35°; docs/ltca.md): for narrow helical
   faces prefer the FE compliance.
4. Gear body (``body=True``, the default): the disc's deflection beyond the half-plane's, own tooth and every
   other tooth, the rim's rigid motion removed — Michell's solution of the blank's annuli order by order
   (`gear.body.BodyKernel`, evaluated by `contact.body_terms.BodyTerms`), uniform across the face; one constant,
   the near-field κ, fitted once to the package's whole-gear FE. It couples neighbouring teeth (``couples_teeth``).
   With ``body=False`` the teeth stand on a rigid body with their near-field foundation only (the model before
   the gear body; the system model then needs rigid gear blanks too).

Validation: docs/ltca.md and docs/gear-body.md (tooth + body against the whole-gear FE over z = 20–100 and hubs
0.3–0.7 r_f; neighbour coupling; the mesh against ISO 6336-1 and the FE sector).
"""
from __future__ import annotations

import math
from dataclasses import replace
from typing import Protocol

import numpy as np

from ..gear.geometry import Gear, GearPair
from ..gear.tooth import tooth_outline

# Sainsot et al. (2004) Table 1: rows L*, M*, P*, Q*; columns A..F of X = A/θf² + B h² + C h/θf + D/θf + E h + F
_SAINSOT = np.array([
    [-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045],
    [60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086],
    [-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236],
    [-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904],
])


#: default face-coupling length ℓ in normal modules: fitted once to the FE compliance (module docstring)
COUPLING_LENGTH_MODULES = 0.4


class FlankCompliance(Protocol):
    def influence(self, tooth_offset, roll_i, face_i, roll_j, face_j) -> np.ndarray: ...


def pair_flexibility(pinion: FlankCompliance, wheel: FlankCompliance, pinion_tooth, wheel_tooth,
                     pinion_roll, wheel_roll, face, groups=None) -> np.ndarray:
    """Flexibility matrix λ (n×n) of the points given by 1-D arrays (one entry per point).

    When neither gear couples different teeth (``couples_teeth`` False), only the diagonal blocks of points on
    the same tooth pair are evaluated (``groups``: optional index arrays of those blocks, e.g. one per contact
    line; found from the tooth numbers otherwise); the rest is zero.

    Compliances other than the analytic `SliceCompliance` (which is symmetric by construction, so left as it
    is) are symmetrised. Exact compliances are reciprocal (Maxwell–Betti) and stay unchanged; the FE
    tables of neighbouring teeth come from one load case in a finite, non-cyclic sector, where the influence of
    tooth k+1 on k and that of k on k+1 differ by about 12 % of that coupling (under 1 % of a tooth's own
    compliance, the same on coarse and default meshes), and their symmetric part is the reciprocal approximation. An
    unsymmetric λ would break the energy principle behind Eq. 1 (and, in practice, the solver's convergence).
    """
    n = pinion_tooth.size
    coupled = getattr(pinion, "couples_teeth", True) or getattr(wheel, "couples_teeth", True)
    if coupled:
        groups = [np.arange(n)]
    elif groups is None:
        key = pinion_tooth.astype(np.int64) * (int(wheel_tooth.max(initial=0)) + 1) + wheel_tooth
        groups = [np.flatnonzero(key == g) for g in np.unique(key)]
    lam = np.zeros((n, n))
    for g in groups:
        if g.size == 0:
            continue
        if coupled:
            i, j = g[:, None], g[None, :]
            lam[i, j] = (pinion.influence(pinion_tooth[i] - pinion_tooth[j], pinion_roll[i], face[i],
                                          pinion_roll[j], face[j])
                         + wheel.influence(wheel_tooth[i] - wheel_tooth[j], wheel_roll[i], face[i], wheel_roll[j],
                                           face[j]))
            continue
        # same tooth pair by construction: tooth offset 0, no masking needed
        r1, r2, y = pinion_roll[g], wheel_roll[g], face[g]
        block = pinion.influence(0, r1[:, None], y[:, None], r1[None, :], y[None, :])
        block += wheel.influence(0, r2[:, None], y[:, None], r2[None, :], y[None, :])
        if g[-1] - g[0] + 1 == g.size:
            lam[g[0]:g[-1] + 1, g[0]:g[-1] + 1] = block
        else:
            lam[g[:, None], g[None, :]] = block
    if not coupled and isinstance(pinion, SliceCompliance) and isinstance(wheel, SliceCompliance):
        return lam  # exactly symmetric already: √(c'_i c'_j) G(y_i, y_j) with G symmetric in its arguments
    return positive_definite(0.5 * (lam + lam.T))


#: eigenvalues of a repaired λ below this share of its largest are raised to it (`positive_definite`)
EIGENVALUE_FLOOR = 1e-6
#: the most negative eigenvalue (share of the largest) `positive_definite` repairs; beyond it λ is refused
REPAIRABLE = 1e-3


def positive_definite(lam: np.ndarray) -> np.ndarray:
    """`lam` itself when it is positive definite; else the nearest positive-definite matrix to it in the spectral
    sense (eigenvalues below `EIGENVALUE_FLOOR` of the largest raised to that floor, Higham 1988).

    Why: the FE path with the gear body adds the analytic body kernel of the real blank, whose own-tooth near-field
    part is negative, to the interpolated FE tooth tables, which are themselves nearly singular (smallest
    eigenvalue about 1e-6 of the largest). On some engagement positions the sum has eigenvalues down to about
    −6e-5 of the largest, and the contact solver's Cholesky factorisation fails. Raising them changes λ by less
    than that share of its norm, far below the tables' interpolation error. A matrix more indefinite than
    `REPAIRABLE` is a modelling error and raises `ConvergenceError`.
    """
    try:
        np.linalg.cholesky(lam)
        return lam
    except np.linalg.LinAlgError:
        pass
    w, v = np.linalg.eigh(lam)
    top = w[-1]
    if not top > 0 or w[0] < -REPAIRABLE * top:
        from ..errors import ConvergenceError
        raise ConvergenceError(f"flexibility matrix indefinite: smallest eigenvalue {w[0]:.3g} against the largest "
                               f"{top:.3g} (more than {REPAIRABLE:g} of it: the compliance model is inconsistent)")
    w = np.maximum(w, EIGENVALUE_FLOOR * top)
    return (v * w) @ v.T


def face_coupling(face_i, face_j, face_width: float, length: float):
    """Pasternak-strip Green's function G(y_i, y_j) [1/m], free ends, ∫G dy' = 1 (stable form)."""
    lo = np.minimum(face_i, face_j) / length
    hi = (face_width - np.maximum(face_i, face_j)) / length
    big = face_width / length
    num = np.exp(lo + hi - big) + np.exp(lo - hi - big) + np.exp(hi - lo - big) + np.exp(-lo - hi - big)
    return num / (2.0 * length * (1.0 - np.exp(-2.0 * big)))


def virtual_spur_pair(pair: GearPair, gear: Gear):
    """The normal section of `gear` as a spur gear: (virtual pair, virtual gear).

    z_n = z / (cos²β_b cos β) teeth (ISO 21771 virtual spur gear, the same z_n as `gear.iso6336`), normal module
    m_n, normal pressure angle α_n, and the gear's own rack coefficients, profile shift and material. Its
    involute has, at every roll distance, the normal-section curvature radius of the real flank: ρ_n = ρ_t/cos β_b
    (exact at the reference and form circles, within 0.3 % at the tip for β ≤ 35°). The mate is replaced in the
    same way (only its geometry enters the virtual pair's centre distance, which the slices do not use).
    """
    cbb, cb = math.cos(pair.base_helix_angle), math.cos(pair.helix_angle)

    def virtual(g: Gear) -> Gear:
        return replace(g, teeth=g.teeth / (cbb**2 * cb), hand="spur")

    vp = GearPair(virtual(pair.pinion), virtual(pair.wheel), pair.normal_module, pair.normal_pressure_angle, 0.0,
                  pair.face_width)
    return vp, (vp.pinion if gear is pair.pinion else vp.wheel)


def sainsot_foundation(load_angle, ratio, fillet_angle: float, rim_ratio: float, modulus: float):
    """Fillet-foundation compliance of a tooth on a rim [m²/N per unit length] (Sainsot, Velex & Duverger 2004).

    δ_f/F = cos²α_m/E · [L* (u_f/S_f)² + M* (u_f/S_f) + P* (1 + Q* tan²α_m)], with L*, M*, P*, Q* of their
    Table 1 as functions of the fillet angle θ_f [rad] (fillet junction with the root circle) and
    h_f = r_f / r_int (`rim_ratio`); ratio = u_f/S_f; modulus: the plane-strain modulus (wide teeth).
    """
    basis = np.array([1 / fillet_angle**2, rim_ratio**2, rim_ratio / fillet_angle, 1 / fillet_angle, rim_ratio, 1.0])
    l_s, m_s, p_s, q_s = _SAINSOT @ basis
    tan2 = np.tan(load_angle) ** 2
    return np.cos(load_angle) ** 2 / modulus * (l_s * ratio**2 + m_s * ratio + p_s * (1 + q_s * tan2))


def weber_foundation(load_angle, ratio, youngs_modulus: float, poisson_ratio: float):
    """Fillet-foundation compliance of a tooth on a solid body (elastic half-plane, plane strain) [m²/N per unit
    length], Weber & Banaschek (1953) in the form quoted by Cornell (1981). No primary copy was at hand to check the
    constants; independently, the package's FE model with a 9-tooth sector gives a body term within 4 % of this
    one at the pitch point of a 20/20 spur tooth (docs/ltca.md):

    δ_f/F = cos²α_m/E · [(1−ν²) (16.67/π) (u_f/S_f)² + 2 (1−ν−2ν²)/π (u_f/S_f)
                        + 1.534 (1 + tan²α_m/(2.4 (1+ν)))].
    """
    nu = poisson_ratio
    return np.cos(load_angle) ** 2 / youngs_modulus * (
        (1 - nu**2) * 16.67 / math.pi * ratio**2 + 2 * (1 - nu - 2 * nu**2) / math.pi * ratio
        + 1.534 * (1 + np.tan(load_angle) ** 2 / (2.4 * (1 + nu))))


def slice_compliance(pair: GearPair, gear: Gear, roll, rim_radius: float | None = None, nodes: int = 48):
    """Compliance per unit face width c' [m²/N] of one tooth loaded at transverse roll distance `roll` [m], force
    and displacement along the contact normal (potential energy of the normal-section slice, see the module
    docstring).

    Returns a dict of the parts (bending, shear, axial, foundation) and their sum ``total``.
    rim_radius: only for the Sainsot reference: the foundation of a rim clamped at this inner radius [m] (Sainsot et
    al.); default None, the near-field half-plane (Weber–Banaschek) of the model.
    """
    roll = np.atleast_1d(np.asarray(roll, dtype=float))
    vp, vg = virtual_spur_pair(pair, gear)
    mat = gear.material
    e_mod, g_mod = mat.plane_strain_modulus, mat.shear_modulus
    rb, rf = vp.base_radius(vg), vp.root_radius(vg)
    tip_roll = math.sqrt(vp.tip_radius(vg) ** 2 - rb**2)
    rho = np.minimum(roll / math.cos(pair.base_helix_angle), tip_roll)  # normal-section roll distance
    rc = np.sqrt(rb**2 + rho**2)
    psi_c = vp.transverse_tooth_half_angle(vg, rc)
    load_angle = np.arccos(rb / rc) - psi_c  # between the force and the normal to the tooth centre line
    xc, hc = rc * np.cos(psi_c), rc * np.sin(psi_c)
    xs, ys, theta_f = tooth_outline(vp, vg)
    # Gauss–Legendre nodes along the centre line from the root circle (fillet junction) to the load point
    t, w = np.polynomial.legendre.leggauss(nodes)
    t, w = 0.5 * (t + 1.0), 0.5 * w
    x0 = xs[0]
    x = x0 + (xc[:, None] - x0) * t[None, :]
    jac = (xc - x0)[:, None] * w[None, :]
    h = np.interp(x, xs, ys)
    area = 2.0 * h
    inertia = (2.0 * h) ** 3 / 12.0
    ca, sa = np.cos(load_angle)[:, None], np.sin(load_angle)[:, None]
    arm = ca * (xc[:, None] - x) - sa * hc[:, None]
    bending = np.sum(arm**2 / (e_mod * inertia) * jac, axis=1)
    shear = np.sum(1.2 * ca**2 / (g_mod * area) * jac, axis=1)
    axial = np.sum(sa**2 / (e_mod * area) * jac, axis=1)
    # near-field foundation below the root circle: Weber–Banaschek's half-plane (Sainsot et al. with an explicit
    # rim radius, as a reference; see the module docstring)
    sf = 2.0 * rf * theta_f  # tooth root thickness: arc between the fillets' junctions with the root circle
    uf = xc - hc * np.tan(load_angle) - rf  # load line ∩ centre line, measured from the root circle
    if rim_radius:
        hfi = rf / (rf - (pair.root_radius(gear) - rim_radius))  # same rim depth as the real gear
        foundation = sainsot_foundation(load_angle, uf / sf, theta_f, hfi, e_mod)
    else:
        foundation = weber_foundation(load_angle, uf / sf, mat.youngs_modulus, mat.poisson_ratio)
    # per unit length of the helical tooth -> per unit face width: the tooth is 1/cos β long per unit face width
    # and carries cos β of the load per unit face width on each unit of its length
    per_face = math.cos(pair.helix_angle)
    parts = {"bending": bending, "shear": shear, "axial": axial, "foundation": foundation}
    parts = {k: v * per_face for k, v in parts.items()}
    parts["total"] = parts["bending"] + parts["shear"] + parts["axial"] + parts["foundation"]
    return parts


class SliceCompliance:
    """Analytic flank compliance of one gear (see module docstring). Tabulated in roll, interpolated.

    ``body``: add the gear body's part (neighbouring teeth then interact through it); ``role``: "pinion" or "wheel"
    (which side the next tooth in mesh is on; default: found from `pair`)."""

    def __init__(self, pair: GearPair, gear: Gear, coupling_length: float | None = None, samples: int = 96,
                 face_step: float | None = None, body: bool = True, role: str | None = None):
        self.pair, self.gear = pair, gear
        self.body = None
        if body:
            from .body_terms import BodyTerms
            from .fe.compliance import gear_role
            self.body = BodyTerms(pair, gear, role or gear_role(pair, gear))
        self.coupling_length = coupling_length or COUPLING_LENGTH_MODULES * pair.normal_module
        # strip average of the face kernel (module docstring): factors for the same strip and for other strips
        x = 0.5 * face_step / self.coupling_length if face_step else 0.0
        self._same_strip = -math.expm1(-x) / x if x else 1.0
        self._other_strip = math.sinh(x) / x if x else 1.0
        rb = pair.base_radius(gear)
        lo = max(pair.form_roll_distance(gear), 0.0) * 0.5
        hi = math.sqrt(pair.tip_radius(gear) ** 2 - rb**2)
        self._roll = np.linspace(lo, hi, samples)
        self._compliance = slice_compliance(pair, gear, self._roll)["total"]
        self._normal = 1.0  # slice_compliance is already along the contact normal
        self._face_values = np.empty(0)
        self._face_table = np.empty((0, 0))

    @property
    def couples_teeth(self) -> bool:
        """True with the body part: neighbouring teeth interact through the gear body."""
        return self.body is not None

    def slice(self, roll):
        """c'(roll) along the flank normal, per unit face width [m²/N]."""
        return self._normal * np.interp(roll, self._roll, self._compliance)

    def influence(self, tooth_offset, roll_i, face_i, roll_j, face_j):
        c = np.sqrt(self.slice(roll_i) * self.slice(roll_j)) * self._coupling(face_i, face_j)
        if self._same_strip != 1.0:
            c = c * np.where(np.asarray(face_i) == np.asarray(face_j), self._same_strip, self._other_strip)
        if not (np.ndim(tooth_offset) == 0 and tooth_offset == 0):  # one tooth (the LTCA's blocks): no mask
            c = np.where(np.asarray(tooth_offset) == 0, c, 0.0)
        if self.body is not None:
            c = c + self.body.influence(tooth_offset, roll_i, face_i, roll_j, face_j)
        return c

    def _coupling(self, face_i, face_j):
        """G(face_i, face_j), tabulated on the distinct face positions seen so far (the LTCA reuses one face
        grid, so after the first position every call is a table look-up). Tables are shared by every instance
        with the same face width and coupling length (module cache), so a new `run_ltca` call does not rebuild
        them."""
        fi, fj = np.asarray(face_i, float), np.asarray(face_j, float)
        known = self._face_values
        if known.size:
            ii = np.searchsorted(known, fi).clip(0, known.size - 1)
            jj = np.searchsorted(known, fj).clip(0, known.size - 1)
            if np.array_equal(known[ii], fi) and np.array_equal(known[jj], fj):
                return self._face_table[ii, jj]
        known = np.union1d(known, np.union1d(fi.ravel(), fj.ravel()))
        if known.size > 4096:  # not a grid: evaluate directly
            return face_coupling(fi, fj, self.pair.face_width, self.coupling_length)
        key = (float(self.pair.face_width), float(self.coupling_length), known.tobytes())
        table = _FACE_TABLES.get(key)
        if table is None:
            if len(_FACE_TABLES) >= 64:
                _FACE_TABLES.pop(next(iter(_FACE_TABLES)))
            table = _FACE_TABLES[key] = face_coupling(known[:, None], known[None, :], self.pair.face_width,
                                                      self.coupling_length)
        self._face_values, self._face_table = known, table
        return table[np.searchsorted(known, fi), np.searchsorted(known, fj)]


#: face-coupling tables G on a face grid, keyed by (face width, coupling length, face positions)
_FACE_TABLES: dict = {}


def make_compliance(pair: GearPair, model: str = "analytic", coupling_length: float | None = None, **options):
    """Flank compliances (pinion, wheel) for ``model`` = "analytic" or "fe".

    Options: for "fe" those of `fe.compliance.fe_flank_compliance` (``body`` default True: the gear body's
    kernel on the FE tooth, docs/gear-body.md); for "analytic" ``face_step`` [m], the face width
    of the strip each contact point stands for (the LTCA grid's), which makes the face kernel the strip average,
    and ``body`` (default True): the gear body's part (`SliceCompliance`).
    """
    if model == "analytic":
        step, body = options.get("face_step"), options.get("body", True)
        return (SliceCompliance(pair, pair.pinion, coupling_length, face_step=step, body=body, role="pinion"),
                SliceCompliance(pair, pair.wheel, coupling_length, face_step=step, body=body, role="wheel"))
    if model == "fe":
        from .fe.compliance import fe_flank_compliance  # optional part: needs scikit-fem
        options.setdefault("body", True)
        return (fe_flank_compliance(pair, pair.pinion, **options), fe_flank_compliance(pair, pair.wheel, **options))
    from ..errors import InputError
    raise InputError("ltca.compliance", f"must be 'analytic' or 'fe', got {model!r}")


__all__ = ["FlankCompliance", "SliceCompliance", "pair_flexibility", "face_coupling", "slice_compliance",
           "make_compliance"]
