"""Whole-gear 2D FE: every tooth of a spur gear on its full body, held at a hub circle (plane strain, scikit-fem).

The gear-defined reference for the compliance of a tooth on its body: no sector cuts, no clamp at an arbitrary
depth, only the hub (the shaft fit) held. One tooth is loaded on its −angle flank by a hat-shaped unit normal
traction around a roll distance (half width ``hat`` in profile arc length s = ρ²/(2 r_b)); the work-conjugate
normal displacement is read on the same flank patch of every tooth k = 0, ±1, ... The local indentation under
the load is removed exactly as in the 3D tables (`fe.tables`): the same hat's compliance of the local
sub-structure (the loaded tooth between its flank and its centre line, clamped there and on the foot arc, the
same elements) is subtracted from the own tooth's.

Mesh (`whole_gear_mesh`): per pitch a structured tooth block from the junction radius r_c (half-way up the root
fillet) to the tip, a rim band below the fillets down to r_1 = r_f − ``band`` (default one module), both split
into quadratic triangles; below r_1 concentric rings of nodes whose radial step grows by ``grading`` per ring and
whose node count falls so the triangles stay near-equilateral, zipped ring to ring, down to the hub circle.

The rim's rigid motion is read on the ring r_1 (below the root circle the body is a full annulus): its mean
rotation (Fourier order 0 of u_θ/r) and translation (order 1 of u). For the order 0 part the annulus gives it
exactly, θ = T (1/r_h² − 1/r_1²)/(4πG) per unit face width for the torque T of the load about the centre
(`body.annulus_torsion_compliance`), which the tests use to check the mesh.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...gear.geometry import Gear, GearPair
from ...gear.tooth import tooth_profile
from .flank import flank_normal


@dataclass(frozen=True)
class DiscResolution:
    """Element counts of the whole-gear mesh (see module docstring)."""

    name: str
    tooth_rows: int = 8
    tooth_columns: int = 4  # even: a node line on the tooth centre
    fillet_columns: int = 2
    rim_rows: int = 3
    grading: float = 1.3  # growth of the radial step per body ring
    ring_nodes: int = 24  # fewest nodes on a body ring (the hub circle's polygon)

    def refined(self, factor: int) -> DiscResolution:
        """Every count × `factor` (and the grading's root), for refinement studies."""
        return DiscResolution(f"{self.name}x{factor}", self.tooth_rows * factor, self.tooth_columns * factor,
                              self.fillet_columns * factor, self.rim_rows * factor, self.grading ** (1 / factor),
                              self.ring_nodes * factor)


#: coarse: 1–5 % stiff (tests of trends only); default: within 0.1–0.2 % of fine (the reference); fine: the
#: refinement check (bench/gear_body.py --refine)
DISC_RESOLUTIONS = {
    "coarse": DiscResolution("coarse", 8, 4, 2, 3, 1.3, 24),
    "default": DiscResolution("default", 16, 8, 4, 6, 1.3**0.5, 48),
    "fine": DiscResolution("fine", 32, 16, 8, 12, 1.3**0.25, 96),
}


@dataclass
class DiscMesh:
    """The triangle mesh of a whole gear with its tags (node indices; tooth a centred on the angle a·2π/z)."""

    mesh: object  # skfem.MeshTri
    flank: dict  # a -> nodes of the −angle flank of tooth a (tooth block), root to tip
    centre: np.ndarray  # nodes on the centre line of tooth 0
    foot: np.ndarray  # nodes of tooth 0's foot arc from its −angle flank to the centre line
    local: np.ndarray  # triangles of tooth 0 between its −angle flank and its centre line
    hub: np.ndarray  # nodes on the hub circle
    rim: np.ndarray  # nodes on the ring r_1 (increasing angle)
    rim_radius: float  # r_1 [m]


def _fillet_nodes(profile, junction: float, count: int):
    """(radius, angle) of count + 1 nodes on the root fillet from the space centre up to the junction radius."""
    below = profile.fillet_radius < junction
    r = np.concatenate([profile.fillet_radius[below], [junction]])
    a = np.concatenate([profile.fillet_angle[below], [float(profile.half_angle_at(junction))]])
    x, y = r * np.cos(a), r * np.sin(a)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    target = np.linspace(0.0, arc[-1], count + 1)
    return np.interp(target, arc, r), np.interp(target, arc, a)


def _split(idx):
    """Two triangles per quad of a structured block idx[j, i] (j outwards)."""
    v0, v1, v2, v3 = idx[:-1, :-1], idx[:-1, 1:], idx[1:, 1:], idx[1:, :-1]
    return np.hstack([np.stack([v0, v1, v2]).reshape(3, -1), np.stack([v0, v2, v3]).reshape(3, -1)])


def _zip(outer, outer_angle, inner, inner_angle):
    """Triangles joining two closed rings of nodes (angles increasing, each spanning one turn)."""
    a = np.append(outer_angle, outer_angle[0] + 2 * math.pi)
    b = np.append(inner_angle, inner_angle[0] + 2 * math.pi)
    na, nb = outer.size, inner.size
    i = j = 0
    tris = []
    while i < na or j < nb:
        if j == nb or (i < na and a[i + 1] <= b[j + 1]):
            tris.append((outer[i % na], outer[(i + 1) % na], inner[j % nb]))
            i += 1
        else:
            tris.append((outer[i % na], inner[(j + 1) % nb], inner[j % nb]))
            j += 1
    return np.array(tris).T


def whole_gear_mesh(pair: GearPair, gear: Gear, hub_radius: float, resolution="default",
                    band: float | None = None) -> DiscMesh:
    """Triangle mesh of the whole transverse section of `gear` from the hub circle to the tips."""
    import skfem
    res = resolution if isinstance(resolution, DiscResolution) else DISC_RESOLUTIONS[resolution]
    prof = tooth_profile(pair, gear)
    z, pitch, mn = gear.teeth, 2 * math.pi / gear.teeth, pair.normal_module
    rf, ra = prof.root_radius, prof.tip_radius
    band = mn if band is None else band
    r1 = rf - band
    if not 0 < hub_radius < r1 - 0.2 * mn:
        raise ValueError(f"hub radius {hub_radius * 1e3:.2f} mm must lie below the rim band at {r1 * 1e3:.2f} mm")
    junction = rf + 0.5 * (prof.form_radius - rf)
    jha = float(prof.half_angle_at(junction))
    nf, ns, nh = res.fillet_columns, res.tooth_columns, res.tooth_rows
    fr, fa = _fillet_nodes(prof, junction, nf)
    s = np.linspace(-1.0, 1.0, ns + 1)
    top_r, top_a = [], []
    for a in range(z):
        c = a * pitch
        top_r += list(fr) + [junction] * (ns - 1) + list(fr[::-1][:-1])
        top_a += list(c - fa) + list(c + jha * s[1:-1]) + list(c + fa[::-1][:-1])
    top_r, top_a = np.array(top_r), np.array(top_a)
    per = 2 * nf + ns
    n_top = top_r.size
    uniform = top_a[0] + np.arange(n_top) * 2 * math.pi / n_top
    bottom_a = 0.5 * (top_a + uniform)
    points, count = [], 0

    def add(r, ang):
        nonlocal count
        points.append(np.vstack([r * np.cos(ang), r * np.sin(ang)]))
        count += np.size(r)
        return np.arange(count - np.size(r), count)

    rows = np.empty((res.rim_rows + 1, n_top + 1), dtype=int)
    for j in range(res.rim_rows + 1):
        t = j / res.rim_rows
        ring = add(r1 + (top_r - r1) * t, bottom_a + (top_a - bottom_a) * t)
        rows[j] = np.append(ring, ring[0])
    tris = [_split(rows)]
    flank, local = {}, None
    radii = np.linspace(junction, ra, nh + 1)
    for a in range(z):
        c = a * pitch
        block = np.empty((nh + 1, ns + 1), dtype=int)
        block[0] = rows[-1][a * per + nf:a * per + nf + ns + 1]
        for j in range(1, nh + 1):
            block[j] = add(np.full(ns + 1, radii[j]), c + float(prof.half_angle_at(radii[j])) * s)
        flank[a] = block[:, 0].copy()
        if a == 0:
            half = _split(block[:, :ns // 2 + 1])
            start = sum(t.shape[1] for t in tris)
            local = (start + np.arange(half.shape[1]), block[:, ns // 2].copy(), block[0, :ns // 2 + 1].copy())
            tris.append(half)
            tris.append(_split(block[:, ns // 2:]))
        else:
            tris.append(_split(block))
    # body rings from r_1 down to the hub
    outer, outer_a, r, h = rows[0][:-1], bottom_a, r1, band / res.rim_rows
    while r > hub_radius + 1e-12:
        h *= res.grading
        r_next = hub_radius if r - h < hub_radius + 0.5 * h else r - h
        n_next = int(min(outer.size, max(res.ring_nodes, math.ceil(2 * math.pi * r_next / h))))
        ang = top_a[0] + np.arange(n_next) * 2 * math.pi / n_next
        inner = add(np.full(n_next, r_next), ang)
        tris.append(_zip(outer, outer_a, inner, ang))
        outer, outer_a, r = inner, ang, r_next
    p = np.hstack(points)
    t = np.hstack(tris)
    x, y = p[0, t], p[1, t]
    area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0])
    t[:, area < 0] = t[::-1][:, area < 0]
    if np.any(np.abs(area) <= 0):
        raise ValueError("degenerate whole-gear mesh")
    mesh = skfem.MeshTri(np.ascontiguousarray(p), np.ascontiguousarray(t))
    return DiscMesh(mesh, flank, local[1], local[2], local[0], outer, rows[0][:-1], r1)


def _facets_on(mesh, nodes):
    flag = np.zeros(mesh.p.shape[1], dtype=bool)
    flag[np.asarray(nodes)] = True
    return np.nonzero(np.all(flag[mesh.facets], axis=0))[0]


def _hat_loads(mesh, basis_element, flank_nodes, pair, gear, roll, hat, tooth_angle):
    """Load vector of the unit hat traction around `roll` on the flank of the tooth at `tooth_angle`."""
    import skfem
    fb = skfem.FacetBasis(mesh, basis_element, facets=_facets_on(mesh, flank_nodes), intorder=8)
    rb = pair.base_radius(gear)
    s0 = roll**2 / (2 * rb)

    def weight(x):
        rho = np.sqrt(np.maximum(x[0] ** 2 + x[1] ** 2 - rb**2, 0.0))
        return np.maximum(0.0, 1.0 - np.abs(rho**2 / (2 * rb) - s0) / hat), rho

    @skfem.Functional
    def area(w):
        return weight(w.x)[0]

    @skfem.LinearForm
    def load(v, w):
        h, rho = weight(w.x)
        n = flank_normal(pair, gear, rho, 0.0, tooth_angle)
        return h * (n[0] * v[0] + n[1] * v[1])

    return skfem.asm(load, fb) / skfem.asm(area, fb)


@dataclass
class ToothOnBody:
    """Compliances of a tooth on its whole body per unit face width [m²/N] (normal direction, see
    `whole_gear_compliance`)."""

    offsets: np.ndarray  # tooth k (+: the +angle side)
    deflection: np.ndarray  # (rolls, offsets) raw FE: tooth k under the load on tooth 0
    local: np.ndarray  # (rolls,) local sub-structure of the loaded tooth (removed from k = 0)
    rim_rotation: np.ndarray  # (rolls,) mean rotation of the ring r_1 per unit load [rad m/N]
    rim_translation: np.ndarray  # (rolls, 2) translation of the ring r_1 per unit load [m²/N]
    rim_radius: float
    dofs: int

    @property
    def own(self):
        """The loaded tooth's global compliance (FE minus the local sub-structure), per roll."""
        return self.deflection[:, list(self.offsets).index(0)] - self.local


def whole_gear_compliance(pair: GearPair, gear: Gear, hub_radius: float, rolls, offsets=(0, 1, -1, 2, -2, 3, -3),
                          resolution="default", hat: float | None = None) -> ToothOnBody:
    """Tooth deflections of `gear` (spur, plane strain, the gear's material) on its body held at `hub_radius`.

    Parameters
    ----------
    pair, gear :
        The pair and the gear (a spur gear; for a helical gear use its virtual spur gear).
    hub_radius : float
        Radius of the held hub circle [m].
    rolls : sequence of float
        Roll distances [m] of the load centres on tooth 0's flank.
    offsets : sequence of int
        Teeth whose deflection is read.
    resolution : str or DiscResolution
        Mesh resolution.
    hat : float, optional
        Half width of the hat in profile arc length [m] (default: 1/8 of the active profile's).

    Returns
    -------
    ToothOnBody
    """
    import skfem
    from scipy.sparse.linalg import splu
    from skfem.models.elasticity import lame_parameters, linear_elasticity
    dm = whole_gear_mesh(pair, gear, hub_radius, resolution)
    mesh = dm.mesh
    element = skfem.ElementVector(skfem.ElementTriP2())
    basis = skfem.Basis(mesh, element, intorder=4)
    mat = gear.material
    lam_mu = lame_parameters(mat.youngs_modulus, mat.poisson_ratio)  # plane strain
    K = skfem.asm(linear_elasticity(*lam_mu), basis)
    rb = pair.base_radius(gear)
    s_lo = max(pair.form_roll_distance(gear), 0.0) ** 2 / (2 * rb)
    s_hi = (pair.tip_radius(gear) ** 2 - rb**2) / (2 * rb)
    hat = hat or (s_hi - s_lo) / 8
    pitch = 2 * math.pi / gear.teeth
    z = gear.teeth
    rolls = np.atleast_1d(np.asarray(rolls, float))
    loads = {k: np.stack([_hat_loads(mesh, element, dm.flank[k % z], pair, gear, r, hat, k * pitch) for r in rolls],
                         axis=1) for k in offsets}
    held = basis.get_dofs(_facets_on(mesh, dm.hub)).all()
    free = np.setdiff1d(np.arange(K.shape[0]), held)
    lu = splu(K[free][:, free].tocsc())
    u = np.zeros((K.shape[0], rolls.size))
    u[free] = lu.solve(loads[0][free])
    deflection = np.stack([np.einsum("ij,ij->j", loads[k], u) for k in offsets], axis=1)
    # rim motion on the ring r_1 (nodal DOFs of its vertices)
    ring = dm.rim
    ux, uy = u[basis.nodal_dofs[0, ring]], u[basis.nodal_dofs[1, ring]]
    ang = np.arctan2(mesh.p[1, ring], mesh.p[0, ring])
    wts = np.gradient(np.unwrap(ang))
    wts = wts / wts.sum()
    rotation = ((-np.sin(ang)[:, None] * ux + np.cos(ang)[:, None] * uy) * wts[:, None]).sum(0) / dm.rim_radius
    translation = np.stack([(ux * wts[:, None]).sum(0), (uy * wts[:, None]).sum(0)], axis=1)
    # local sub-structure of tooth 0
    t_loc = mesh.t[:, dm.local]
    used, inverse = np.unique(t_loc, return_inverse=True)
    sub = skfem.MeshTri(mesh.p[:, used], inverse.reshape(t_loc.shape))
    renum = -np.ones(mesh.p.shape[1], dtype=int)
    renum[used] = np.arange(used.size)
    sb = skfem.Basis(sub, element, intorder=4)
    ks = skfem.asm(linear_elasticity(*lam_mu), sb)
    clamp = renum[np.concatenate([dm.centre, dm.foot])]
    fixed = sb.get_dofs(_facets_on(sub, clamp)).all()
    gs = np.stack([_hat_loads(sub, element, renum[dm.flank[0]], pair, gear, r, hat, 0.0) for r in rolls], axis=1)
    sfree = np.setdiff1d(np.arange(ks.shape[0]), fixed)
    us = np.zeros_like(gs)
    us[sfree] = splu(ks[sfree][:, sfree].tocsc()).solve(gs[sfree])
    local = np.einsum("ij,ij->j", gs, us)
    return ToothOnBody(np.array(offsets), deflection, local, rotation, translation, dm.rim_radius, int(K.shape[0]))
