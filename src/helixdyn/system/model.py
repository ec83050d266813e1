"""Assembly of the gear–shaft–bearing FE model and its DOF map.

`SystemModel` collects nodes and elements (shafts, disks, bearings, mesh, torsional couplings, point inertias)
and assembles the global ``M``, ``K`` (mean mesh stiffness), ``C`` and ``G`` as ``scipy.sparse`` matrices over
all DOFs, 6 per node in the order ``[x, y, z, θx, θy, θz]``. Fixed DOFs (e.g. the unused DOFs of a motor node,
or a rigid torsional boundary) are listed in ``fixed``; solvers work on the free DOFs and expand back;
``model.dof("bearing1", "y")`` gives the global index of a DOF.

Both shafts are parallel to the global z axis. ``G`` is per unit pinion speed [rad/s]: every shaft's element
gyroscopic matrices are scaled by its signed speed ratio (pinion shaft ``s``, wheel shaft ``-s z1/z2``), so the
equation of motion at pinion speed Ω is ``M q'' + (C + Ω G) q' + K q = F``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, choose
from .components import GearMesh, Matrices, Node, Shaft, shaft_stations
from .components import assemble_blocks as _coo
from .elements import (
    DOF_ALIASES,
    DOF_NAMES,
    Bearing,
    Disk,
    MeshElement,
    PointInertia,
    ShaftElements,
    TorsionalSpring,
    flank_normal,
)
from .rigid import rigid_modes

__all__ = ["SystemModel"]


@dataclass
class SystemModel:
    """Gear–shaft–bearing FE model. Build with ``add_*`` methods (or from a case: `helixdyn.pipeline`)."""

    nodes: list[Node] = field(default_factory=list)
    shafts: list[Shaft] = field(default_factory=list)
    disks: list[tuple[Disk, float]] = field(default_factory=list)  # (disk, speed ratio)
    bearings: dict[str, Bearing] = field(default_factory=dict)
    rolling_bearings: dict = field(default_factory=dict)  # name -> (node, RollingBearing, damping 6x6)
    couplings: list[TorsionalSpring] = field(default_factory=list)
    inertias: list[PointInertia] = field(default_factory=list)
    mesh: GearMesh | None = None
    bodies: dict = field(default_factory=dict)  # gear (rim) node -> GearBody from its shaft station <gear>-hub
    fixed: set[int] = field(default_factory=set)
    input_node: str | None = None
    output_node: str | None = None
    torsional_boundary: str = "free"
    settings: object = None  # SystemSettings (operating point, damping) when built from a case; else None
    description: dict = field(default_factory=dict)  # provenance for outputs only; no analysis reads it

    # ---- nodes and DOF map -------------------------------------------------------------------------------
    @property
    def n_dof(self) -> int:
        """Number of DOFs, 6 per node (fixed ones included)."""
        return 6 * len(self.nodes)

    def node(self, name) -> Node:
        """The `Node` of a name or index (`InputError` with a did-you-mean if absent)."""
        if isinstance(name, (int, np.integer)):
            return self.nodes[int(name)]
        for nd in self.nodes:
            if nd.name == name:
                return nd
        choose("node", str(name), [n for n in self.node_names if "#" not in n], "node")

    @property
    def node_names(self):
        """Names of all nodes (unnamed shaft stations are ``shaft#i``)."""
        return [nd.name for nd in self.nodes]

    def dof(self, node, dof) -> int:
        """Global index of ``dof`` ('x', 'y', 'z', 'θx'/'rx', 'θy'/'ry', 'θz'/'rz' or 0–5) at ``node``."""
        if isinstance(dof, str):
            dof = DOF_ALIASES[choose("dof", dof, DOF_ALIASES, "DOF name")]
        return 6 * self.node(node).index + int(dof)

    @property
    def dof_labels(self):
        """``node.dof`` label of every DOF."""
        return [f"{nd.name}.{d}" for nd in self.nodes for d in DOF_NAMES]

    @property
    def free(self) -> np.ndarray:
        """Boolean mask of the free DOFs."""
        mask = np.ones(self.n_dof, bool)
        mask[list(self.fixed)] = False
        return mask

    def _new_node(self, name, position, shaft=None) -> Node:
        if name in self.node_names:
            raise InputError("nodes", f"node name '{name}' is used twice")
        nd = Node(name, len(self.nodes), np.asarray(position, float), shaft)
        self.nodes.append(nd)
        return nd

    # ---- building ----------------------------------------------------------------------------------------
    def add_shaft(self, name, segments, node_positions=None, *, youngs_modulus=206e9, poisson_ratio=0.3,
                  density=7850.0, origin=(0.0, 0.0, 0.0), max_element_length=0.02, speed_ratio=1.0,
                  shear=True, rotary_inertia=True) -> Shaft:
        """Add a shaft along +z of Timoshenko elements.

        Parameters
        ----------
        name : str
            Shaft name; unnamed stations become nodes ``name#i``.
        segments : sequence of (float, float, float)
            Rows (length, outer diameter, inner diameter) [m], contiguous from the shaft start.
        node_positions : dict of str to float, optional
            Named nodes {name: distance from the shaft start [m]}.
        youngs_modulus, poisson_ratio, density : float
            Material [Pa, 1, kg/m³].
        origin : tuple of float
            Global position of the shaft start [m].
        max_element_length : float
            Longest element [m]; intervals between nodes are split evenly.
        speed_ratio : float
            Signed spin speed per unit pinion speed (gyroscopic matrix).
        shear, rotary_inertia : bool
            Timoshenko shear deformation; rotary inertia and gyroscopic terms.

        Returns
        -------
        Shaft
        """
        node_positions = dict(node_positions or {})
        stations, do, di = shaft_stations(segments, node_positions.values(), max_element_length)
        origin = np.asarray(origin, float)
        named = {int(np.argmin(np.abs(stations - z))): nm for nm, z in node_positions.items()}
        idx = np.array([self._new_node(named.get(i, f"{name}#{i}"), origin + [0.0, 0.0, z], name).index
                        for i, z in enumerate(stations)])
        el = ShaftElements(np.diff(stations), do, di, youngs_modulus, poisson_ratio,
                           density, np.stack([6 * idx[:-1], 6 * idx[1:]], axis=1), shear, rotary_inertia)
        shaft = Shaft(name, el, idx, speed_ratio)
        self.shafts.append(shaft)
        return shaft

    def shaft_of(self, node) -> Shaft:
        """The `Shaft` a node belongs to."""
        nd = self.node(node)
        return next(s for s in self.shafts if s.name == nd.shaft)

    def add_disk(self, node, mass, diametral_inertia, polar_inertia) -> Disk:
        """Rigid disk at a node: mass [kg], diametral and polar inertia [kg m²]."""
        nd = self.node(node)
        disk = Disk(6 * nd.index, mass, diametral_inertia, polar_inertia)
        ratio = self.shaft_of(node).speed_ratio if nd.shaft else 0.0
        self.disks.append((disk, ratio))
        return disk

    def add_bearing(self, name, node, stiffness, damping=None) -> Bearing:
        """Linear bearing from a node to ground.

        Parameters
        ----------
        name : str
            Bearing name.
        node : str
            The node it supports.
        stiffness : array_like
            6×6 matrix or 6-vector diagonal [N/m (x, y, z), N m/rad (θx, θy, θz)].
        damping : array_like, optional
            6×6 or 6-vector [N s/m, N m s/rad].

        Returns
        -------
        Bearing
        """
        def six(a, what):
            a = np.zeros(6) if a is None else np.asarray(a, float)
            a = np.diag(a) if a.ndim == 1 else a
            if a.shape != (6, 6):
                raise InputError(f"bearings.{name}.{what}", f"needs 6 values or a 6x6 matrix, got shape {a.shape}")
            return a
        b = Bearing(6 * self.node(node).index, six(stiffness, "stiffness"), six(damping, "damping"))
        self.bearings[name] = b
        return b

    def add_rolling_bearing(self, name, node, bearing, damping=None):
        """Rolling bearing from geometry (Lim & Singh); linearised at the static load by ``static``."""
        d = np.zeros((6, 6)) if damping is None else np.asarray(damping, float)
        self.rolling_bearings[name] = (self.node(node).name, bearing, np.diag(d) if d.ndim == 1 else d)

    def add_inertia(self, node, inertia) -> PointInertia:
        """Point inertia [kg m²] on a node's θz (motor or load rotor)."""
        p = PointInertia(self.dof(node, "θz"), inertia)
        self.inertias.append(p)
        return p

    def add_point(self, name, position, free=("θz",)) -> Node:
        """A node on no shaft with only the DOFs ``free`` free ('x', 'y', 'z', 'θx', 'θy', 'θz'): a motor or load
        rotor (θz only, the default), or a rigid gear of a lumped model (`system.lumped`)."""
        nd = self._new_node(name, position, None)
        keep = {DOF_ALIASES[choose("free", d, DOF_ALIASES, "DOF name")] for d in free}
        self.fixed.update(6 * nd.index + k for k in range(6) if k not in keep)
        return nd

    def add_coupling(self, node_a, node_b, stiffness, damping=0.0) -> TorsionalSpring:
        """Torsional spring between two nodes' θz, or to ground when ``node_b`` is None."""
        t = TorsionalSpring(self.dof(node_a, "θz"), None if node_b is None else self.dof(node_b, "θz"),
                            stiffness, damping)
        self.couplings.append(t)
        return t

    def add_mesh(self, pinion_node, wheel_node, *, stiffness, pinion_base_radius, wheel_base_radius,
                 base_helix_angle, working_pressure_angle, rotation=1, hand=1, damping_ratio=0.0,
                 pinion_polar_inertia=None, wheel_polar_inertia=None, pinion_teeth=None,
                 wheel_teeth=None, face_width=None) -> GearMesh:
        """Helical mesh element between two gear nodes on parallel shafts.

        Centre distance from the node positions; contact at the operating pitch point at the pinion node's axial
        position, or at a coupled excitation's ``load_point`` (`mesh_frame.place_mesh_load`); c_m = 2ζ√(k̄ m_e).

        Parameters
        ----------
        pinion_node, wheel_node : str
            The gear nodes.
        stiffness : float or MeshExcitation
            Mean mesh stiffness k̄ [N/m] along the flank normal, or the LTCA's excitation (k̄ is its mean; the
            excitation is kept as ``mesh.excitation`` for the dynamics).
        pinion_base_radius, wheel_base_radius : float
            Base radii [m].
        base_helix_angle, working_pressure_angle : float
            [rad].
        rotation : int
            s = ±1: pinion counter-clockwise / clockwise about +z (loaded flank taken into account by the caller).
        hand : int
            h of the pinion: +1 right, −1 left, 0 spur.
        damping_ratio : float
            Mesh damping ratio ζ_m [1].
        pinion_polar_inertia, wheel_polar_inertia : float, optional
            [kg m²], needed when ``damping_ratio`` > 0.
        pinion_teeth, wheel_teeth : int, optional
            Tooth counts (mesh frequency, crossing speeds).
        face_width : float, optional
            b [m]: with it the LTCA's points have a place in the system (`mesh_frame.MeshFrame`).

        Returns
        -------
        GearMesh
        """
        from .elements import mesh_damping
        excitation = stiffness if hasattr(stiffness, "mean_stiffness") else None  # a MeshExcitation
        stiffness = getattr(stiffness, "mean_stiffness", stiffness)
        if not (np.isfinite(stiffness) and stiffness > 0):
            raise InputError("stiffness", f"mean mesh stiffness must be > 0 N/m, got {stiffness!r}")
        p1, p2 = self.node(pinion_node).position, self.node(wheel_node).position
        d = (p2 - p1)[:2]
        a, phi = float(np.hypot(*d)), float(np.arctan2(d[1], d[0]))
        rw1 = a * pinion_base_radius / (pinion_base_radius + wheel_base_radius)
        contact = p1 + np.array([rw1 * np.cos(phi), rw1 * np.sin(phi), 0.0])
        n = flank_normal(base_helix_angle, phi, working_pressure_angle, rotation, hand)
        c = mesh_damping(damping_ratio, stiffness, pinion_polar_inertia, wheel_polar_inertia, pinion_base_radius,
                         wheel_base_radius, base_helix_angle) if damping_ratio else 0.0
        el = MeshElement(6 * self.node(pinion_node).index, 6 * self.node(wheel_node).index, n,
                         contact - p1, contact - p2, stiffness, c)
        self.mesh = GearMesh(el, self.node(pinion_node).name, self.node(wheel_node).name, pinion_base_radius,
                             wheel_base_radius, base_helix_angle, int(rotation), int(hand), damping_ratio,
                             pinion_teeth, wheel_teeth, excitation, face_width,
                             pinion_base_radius * np.tan(working_pressure_angle), contact)
        point = getattr(excitation, "load_point", None)
        if point is not None and face_width is not None:
            from .mesh_frame import place_mesh_load
            self.mesh.element = place_mesh_load(self, *point).mesh.element
        return self.mesh

    def add_gear_blank(self, node, pair, gear) -> Disk:
        """Rigid disk of a gear blank from geometry at `node`: a cylinder from the reference circle to the larger of
        the gear's bore and the shaft under it, over the face width, of the gear's density.

        Parameters
        ----------
        node : str
            The gear's node (its mid-face) on a shaft.
        pair : GearPair
            The pair (reference radius, face width).
        gear : Gear
            ``pair.pinion`` or ``pair.wheel``.

        Returns
        -------
        Disk
        """
        shaft = self.shaft_of(node)
        nd = self.node(node).index
        adj = np.flatnonzero(np.any(shaft.elements.node_dofs == 6 * nd, axis=1))
        inner = max(gear.bore_diameter, float(shaft.elements.outer_diameter[adj].max())) / 2
        outer = pair.reference_radius(gear)
        if inner >= outer:
            raise InputError("node", f"shaft diameter {2e3 * inner:.1f} mm at the gear reaches the reference circle "
                                     f"{2e3 * outer:.1f} mm")
        if gear.web_thickness > 0:  # a webbed blank: hub, web and rim (`system.body.body_masses`), rigid
            from .body import body_masses
            hub, rim, _ = body_masses(pair, gear, inner)
            return self.add_disk(node, hub[0] + rim[0], hub[2] + rim[2], hub[1] + rim[1])
        d = Disk.cylinder(0, gear.material.density, outer, inner, pair.face_width)
        return self.add_disk(node, d.mass, d.diametral_inertia, d.polar_inertia)

    def add_gear_body(self, node, pair, gear, stiffness=None):
        """Elastic gear blank at the shaft node `node`: that station is renamed ``<node>-hub``, a new node `node` at
        the same point is the gear's rim (teeth, mesh), joined to it by the gear-body element (`system.body`; 6×6
        `stiffness` from the blank unless given), the blank's mass split between them. Returns the `GearBody`."""
        from .body import attach_gear_body
        return attach_gear_body(self, node, pair, gear, stiffness)

    def add_gear_mesh(self, pair, pinion_node, wheel_node, *, stiffness, rotation=1, damping_ratio=0.0,
                      pinion_polar_inertia=None, wheel_polar_inertia=None) -> GearMesh:
        """The mesh element of a `GearPair` between its two gear nodes (`add_mesh` with the pair's radii, base
        helix and working pressure angles, pinion hand and tooth counts).

        Parameters
        ----------
        pair : GearPair
            The gear pair; the pinion drives.
        pinion_node, wheel_node : str
            The gear nodes.
        stiffness : float or MeshExcitation
            Mean mesh stiffness [N/m] along the flank normal, or the LTCA's excitation.
        rotation : int
            s = ±1 of the loaded flank's line of action (pinion counter-clockwise about +z, drive flank: +1).
        damping_ratio : float
            Mesh damping ratio ζ_m [1].
        pinion_polar_inertia, wheel_polar_inertia : float, optional
            [kg m²] for the mesh damping; default: the disks at the gear nodes.

        Returns
        -------
        GearMesh
        """
        def polar(node, given):
            if given is not None:
                return given
            body = self.bodies.get(self.node(node).name)
            dofs = {6 * self.node(node).index} | ({body.hub_dof} if body else set())
            return sum(d.polar_inertia for d, _ in self.disks if d.node_dof in dofs) or None

        hand = {"right": 1, "left": -1, "spur": 0}[pair.pinion.hand] if pair.helix_angle > 0 else 0
        return self.add_mesh(pinion_node, wheel_node, stiffness=stiffness,
                             pinion_base_radius=pair.base_radius(pair.pinion),
                             wheel_base_radius=pair.base_radius(pair.wheel), base_helix_angle=pair.base_helix_angle,
                             working_pressure_angle=pair.working_pressure_angle, rotation=rotation, hand=hand,
                             damping_ratio=damping_ratio,
                             pinion_polar_inertia=polar(pinion_node, pinion_polar_inertia),
                             wheel_polar_inertia=polar(wheel_node, wheel_polar_inertia),
                             pinion_teeth=pair.pinion.teeth, wheel_teeth=pair.wheel.teeth, face_width=pair.face_width)

    def fix(self, node, dofs):
        """Fix DOFs of a node (names 'x', 'y', 'z', 'θx' ... or 0–5)."""
        self.fixed.update(self.dof(node, d) for d in dofs)

    # ---- assembly ----------------------------------------------------------------------------------------
    def _linear_bearings(self, rolling_stiffness=None):
        """Linear bearings, rolling bearings replaced by ``rolling_stiffness[name]`` 6×6 when given."""
        out = list(self.bearings.values())
        for name, (node, _, damp) in self.rolling_bearings.items():
            if rolling_stiffness is None or name not in rolling_stiffness:
                raise InputError(f"bearings.{name}",
                                 "rolling-bearing stiffness is only known at a static load: run static first")
            out.append(Bearing(6 * self.node(node).index, rolling_stiffness[name], damp))
        return out

    def assemble(self, mesh_stiffness=None, rolling_stiffness=None) -> Matrices:
        """Global sparse matrices over all DOFs (fixed ones included; see ``free``).

        ``mesh_stiffness`` overrides the mean k̄ (e.g. k_m(θ) at one pinion angle); ``rolling_stiffness`` gives
        the tangent 6×6 of each geometric rolling bearing (from a static solution).
        """
        n = self.n_dof
        bearings = self._linear_bearings(rolling_stiffness)
        s_m = [(s.elements.M(), s.elements.dofs) for s in self.shafts]
        s_k = [(s.elements.K(), s.elements.dofs) for s in self.shafts]
        s_g = [(s.speed_ratio * s.elements.G(), s.elements.dofs) for s in self.shafts]
        point = [d for d, _ in self.disks] + self.inertias
        M = _coo(s_m + [(e.M(), e.dofs) for e in point], n)
        external = bearings + self.couplings + list(self.bodies.values())
        Ks = _coo(s_k + [(e.K(), e.dofs) for e in external], n)
        G = _coo(s_g + [(r * d.G(), d.dofs) for d, r in self.disks], n)
        C = _coo([(e.C(), e.dofs) for e in bearings + self.couplings], n)
        Kx = _coo([(e.K(), e.dofs) for e in external], n)
        K = Ks
        if self.mesh is not None:
            m = self.mesh.element
            Km = _coo([(m.K(mesh_stiffness), m.dofs)], n)
            K, Kx = Ks + Km, Kx + Km
            C = C + _coo([(m.C(), m.dofs)], n)
        return Matrices(M, K.tocsr(), C.tocsr(), G, Ks.tocsr(), Kx.tocsr())

    def mesh_vector(self) -> np.ndarray:
        """Global V (n_dof,): mesh deflection δ = Vᵀq [m], normal direction."""
        v = np.zeros(self.n_dof)
        if self.mesh is not None:
            v[self.mesh.element.dofs] = self.mesh.element.V
        return v

    def rigid_modes(self, mats: Matrices) -> np.ndarray:
        """Basis (n_dof, r) of the rigid motions that strain nothing (`system.rigid.rigid_modes`)."""
        return rigid_modes(self, mats)

    # ---- loads -------------------------------------------------------------------------------------------
    def torque_load(self, output_torque) -> np.ndarray:
        """Balanced power-flow loads for an output torque [N m] on the wheel (the LTCA's ``torque``).

        The input node gets the pinion torque T1 = T2 r_b1/r_b2 in the pinion's sense of rotation s; the output
        node gets the load torque T2 opposing the wheel's rotation (−s), i.e. along +s as well. The loads do no
        work on the rigid rotation of the gear train.
        """
        if self.mesh is None or self.input_node is None or self.output_node is None:
            raise InputError("power", "static loads need a mesh, an input_node and an output_node")
        f = np.zeros(self.n_dof)
        s = self.mesh.rotation
        f[self.dof(self.input_node, "θz")] += s * output_torque * self.mesh.ratio
        f[self.dof(self.output_node, "θz")] += s * output_torque
        return f

