"""Equation of motion of the geared system at constant pinion speed, and the periodic mesh excitation.

With the pinion angle θ = Ω t the system is linear with periodic coefficients (paper Eq. 7 with the mesh
element of docs/system.md), on the free DOFs:

    M q'' + (C + Ω G + c_m V Vᵀ) q' + (K_s + k_m(θ) V Vᵀ) q = F + V k_m(θ) e_m(θ)

**Mesh force law.** The mesh force along the contact normal is W = k_m (δ − e_m) + c_m δ̇ (δ = Vᵀq): the paper's
Eq. 7, M ẍ + C ẋ + K(t)[x − e] = F, with the mesh damping acting on the motion of the flanks only. The loaded
composite mesh error e_m is a static, geometric quantity of the LTCA (the approach at which the mesh spring
would carry no load); it jumps by micrometres where a tooth pair enters or leaves contact. A damping force on
its rate, c_m ė_m, would turn each jump into a spike whose height grows without bound as the LTCA resolution
is refined (its impulse c_m Δe_m stays fixed), so the peak mesh force and the dynamic factor would never
converge. Damping in the mesh (lubricant squeeze film, hysteresis in the contacts) dissipates with the rate
of approach of the flanks, δ̇, which is continuous; the nonlinear mesh uses the same law (W_e(θ, δ) + c_m δ̇
while the teeth touch). Every output that derives from W then converges under refinement of the LTCA
positions, the harmonics and the time step.

``MeshSeries`` holds k_m(θ) and e_m(θ) (flank-normal direction, from the LTCA at one torque) as a truncated
Fourier series over the LTCA cycle: the trigonometric interpolant of the tabulated cycle, which is smooth,
exactly periodic and adds no spectral content (a piecewise-linear interpolant adds images of every harmonic
around multiples of the table's sampling rate). ``DynamicSystem`` collects the matrices on the free DOFs.

Damping. ``C`` holds structural, bearing and coupling damping (and ``Ω G``) but *not* the mesh damping: that is
``mesh_damping`` c_m, carried separately as the rank-one term c_m V Vᵀ, and its value is taken at the mean
stiffness of the excitation (c_m = 2 ζ_m √(k̄ m_e), so it is the model's c_m scaled by √(k̄/k̄_model)). A
damping matrix from ``system.modal.damping_matrix`` contains the model's c_m V Vᵀ; ``build`` removes it, so the
mesh damping is counted exactly once. Rayleigh structural damping uses the structure's stiffness without the
mesh, so it does not follow the time-varying k_m.

Rigid motions. Without a torsional boundary the gear train can turn freely (and a spur shaft on radial
bearings can slide). These rigid modes B (on the free DOFs) strain nothing: K_s B = 0 and Vᵀ B = 0, and the
power-flow loads do no work on them. The static part of the solution is solved on a gauge (as the static
solver does) and all displacements are reported with their rigid part removed, M-orthogonal to B (the
centre-of-mass frame); mesh deflection, forces, velocities and accelerations do not depend on that choice.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import InputError
from .series import MeshSeries

__all__ = ["DynamicSystem"]

# ---- equation of motion ----------------------------------------------------------------------------------------
class GaugedSolver:
    """Solves K x = b on the free DOFs when K is singular on the rigid modes B (b must do no work on B).

    K is factored once on all DOFs but one gauge DOF per rigid mode; the answer is returned M-orthogonal to B.
    """

    def __init__(self, K, M, B):
        from ..system.static import _gauge
        n = K.shape[0]
        self.B = B
        self.keep = np.ones(n, bool)
        if B.shape[1]:
            self.keep[_gauge(B, np.ones(n, bool))] = False
        K = sp.csc_matrix(K)
        self.lu = spla.splu(K[self.keep][:, self.keep].tocsc())
        self.MB = M @ B if B.shape[1] else B
        self.BMB = B.T @ self.MB if B.shape[1] else None

    def remove_rigid(self, x):
        """x minus its rigid part, so that Bᵀ M x = 0 (x: (n,) or (n, m), DOFs along axis 0)."""
        if self.B.shape[1] == 0:
            return x
        return x - self.B @ np.linalg.solve(self.BMB, self.MB.T @ x)

    def solve(self, b):
        """Solution x of K x = b, M-orthogonal to the rigid modes.

        Parameters
        ----------
        b : ndarray (n,) or (n, m), real or complex
            Right-hand side on the free DOFs [N, N m]; it must do no work on the rigid modes (Bᵀ b = 0),
            otherwise the gauge DOFs absorb the unbalance silently.

        Returns
        -------
        ndarray, same shape as `b`
            Displacements [m, rad] with the rigid part removed (Bᵀ M x = 0).
        """
        x = np.zeros(b.shape, np.result_type(b, float))
        bk = b[self.keep]
        if np.iscomplexobj(bk):
            x[self.keep] = self.lu.solve(np.ascontiguousarray(bk.real)) + 1j * self.lu.solve(
                np.ascontiguousarray(bk.imag))
        else:
            x[self.keep] = self.lu.solve(np.ascontiguousarray(bk))
        return self.remove_rigid(x)


@dataclass
class DynamicSystem:
    """Linear time-periodic equation of motion at constant pinion speed Ω on the free DOFs (see module doc).

    Matrices are ``scipy.sparse`` on the free DOFs; ``C`` includes Ω G, not the mesh damping.

    ``low_rank_damping`` = (C_sparse, U, c), when given, says that C = C_sparse + U diag(c) Uᵀ with U (n_free, r)
    dense and r small: modal structural damping M Φ diag(2ζω) Φᵀ M is such a term and fills C. Solvers that
    factor matrices containing C (the harmonic balance) use it to keep their factorisations sparse.
    """

    M: sp.csr_matrix
    C: sp.csr_matrix  # structural + bearing + coupling damping + Ω G  [N s/m, ...]
    K_structure: sp.csr_matrix  # everything but the mesh [N/m, ...]
    V: np.ndarray  # (n_free,) mesh vector, δ = Vᵀq [m]
    mesh_damping: float  # c_m [N s/m]
    load: np.ndarray  # F (n_free,) [N, N m], at the output torque ``torque``
    mesh: MeshSeries
    speed: float  # pinion speed Ω [rad/s]
    torque: float = 0.0  # output torque [N m]
    model: object = None  # SystemModel or None
    free: np.ndarray | None = None  # (n_dof,) bool
    rigid: np.ndarray | None = None  # (n_free, r) rigid-mode basis
    G: sp.csr_matrix | None = None  # gyroscopic per unit pinion speed (already included in C)
    mesh_period: float | None = None  # [rad] pinion angle of one mesh period (2π/z1), for step counts
    description: dict = field(default_factory=dict)
    low_rank_damping: tuple | None = None  # (C_sparse, U (n_free, r), c (r,)): C = C_sparse + U diag(c) Uᵀ
    _derived: dict = field(default_factory=dict, init=False, repr=False, compare=False)  # `derived`'s values

    def __post_init__(self):
        n = self.M.shape[0]
        self.M, self.C, self.K_structure = (sp.csr_matrix(a) for a in (self.M, self.C, self.K_structure))
        self.V = np.asarray(self.V, float).reshape(n)
        self.load = np.asarray(self.load, float).reshape(n)
        if self.free is None:
            self.free = np.ones(n, bool)
        if self.rigid is None:
            self.rigid = _rigid_modes_dense(self.K_structure + self.mesh.mean_stiffness * sp.csr_matrix(
                np.outer(self.V, self.V)), self.M)
        if self.mesh_period is None:
            self.mesh_period = self.mesh.period
        if not self.speed > 0:
            raise InputError("speed", f"pinion speed must be > 0 rad/s, got {self.speed!r}")

    def __getstate__(self):  # a copy or a pickle (a Dask worker) starts with an empty cache (SuperLU does not pickle)
        return dict(self.__dict__, _derived={})

    # ---- derived quantities -------------------------------------------------------------------------------
    @property
    def n_free(self) -> int:
        """Number of free (unconstrained) DOFs: the size of every matrix of the system."""
        return self.M.shape[0]

    @property
    def n_dof(self) -> int:
        """Number of DOFs of the full model (free and fixed, 6 per node)."""
        return self.free.size

    @property
    def fundamental(self) -> float:
        """ω₀ = Ω ν [rad/s]: angular frequency of the excitation cycle."""
        return self.speed * self.mesh.order

    @property
    def period_time(self) -> float:
        """Duration of one excitation cycle [s]."""
        return self.mesh.period / self.speed

    @property
    def mean_stiffness(self) -> float:
        """k̄ [N/m]: mean mesh stiffness of the excitation (flank-normal direction)."""
        return self.mesh.mean_stiffness

    def derived(self, key, build):
        """``build(self)``, computed once per system and kept on it under ``key`` (any hashable): the system's
        explicit cache of what its fields determine (K̄, a factorisation, the excitation's samples). A value is
        rebuilt when a field it may depend on (the matrices, vectors, mesh, speed and damping) has been given
        another object since, so a field replaced by assignment never reads a value of other matrices; a copy or
        a pickle (`__getstate__`), `dataclasses.replace`, `with_speed` and `with_mesh` start with an empty cache.
        Keep the values read-only: every caller shares them."""
        sources = (self.M, self.C, self.K_structure, self.V, self.mesh_damping, self.load, self.mesh, self.speed,
                   self.free, self.rigid, self.G, self.low_rank_damping)
        ids = tuple(map(id, sources))  # the entry keeps its sources alive: their ids are not reused meanwhile
        hit = self._derived.get(key)
        if hit is not None and hit[1] == ids:
            return hit[2]
        value = build(self)
        self._derived[key] = (sources, ids, value)
        return value

    @property
    def K_mean(self) -> sp.csr_matrix:
        """K̄ = K_s + k̄ V Vᵀ (built once per system, read-only: copy it to change it)."""
        return self.derived("K_mean", lambda s: _read_only((s.K_structure + s.mean_stiffness * s._VVt).tocsr()))

    @property
    def C_total(self) -> sp.csr_matrix:
        """C + c_m V Vᵀ, everything multiplying q' (built once per system, read-only: copy it to change it)."""
        return self.derived("C_total", lambda s: _read_only((s.C + s.mesh_damping * s._VVt).tocsr()))

    @property
    def _VVt(self):  # noqa: N802 - the matrix V Vᵀ
        def build(s):
            idx = np.flatnonzero(s.V)
            v = s.V[idx]
            n = s.n_free
            return _read_only(sp.coo_matrix((np.outer(v, v).ravel(), (np.repeat(idx, idx.size),
                                                                       np.tile(idx, idx.size))), shape=(n, n)).tocsr())
        return self.derived("VVt", build)

    def gauged_solver(self, K=None) -> GaugedSolver:
        """A factorisation of K (default K̄ = K_s + k̄ V Vᵀ) on the rigid-mode gauge.

        Parameters
        ----------
        K : scipy.sparse matrix (n_free, n_free), optional
            Stiffness [N/m, N m/rad] singular at most on the system's rigid modes.

        Returns
        -------
        GaugedSolver
            ``.solve(b)`` returns static displacements [m, rad] M-orthogonal to the rigid modes; that of K̄ is
            factored once per system (`derived`).
        """
        if K is not None:
            return GaugedSolver(K, self.M, self.rigid)
        return self.derived("gauged_solver", lambda s: GaugedSolver(s.K_mean, s.M, s.rigid))

    def expand(self, q_free):
        """Full-DOF array from free-DOF values along the last axis (fixed DOFs = 0)."""
        q_free = np.asarray(q_free)
        if self.free.all():
            return q_free
        out = np.zeros(q_free.shape[:-1] + (self.n_dof,), q_free.dtype)
        idx = np.flatnonzero(self.free)
        out.reshape(-1, self.n_dof)[:, idx] = q_free.reshape(-1, idx.size)
        return out

    def excitation_at(self, time):
        """(k_m [N/m], e_m [m]) at time(s) [s], with θ = Ω t."""
        k, e, _ = self.mesh.evaluate(self.speed * np.asarray(time, float))
        return k, e

    # ---- construction -------------------------------------------------------------------------------------
    @classmethod
    def build(cls, model, excitation, speed_rpm, *, damping=None, modal_damping=None, rolling_stiffness=None,
              static=None, harmonics=None, tolerance=1e-6) -> DynamicSystem:
        """Equation of motion of ``model`` at pinion speed ``speed_rpm`` [r/min] with the LTCA ``excitation``.

        Parameters
        ----------
        model : SystemModel
        excitation : MeshExcitation or MeshSeries
            k_m(θ), e_m(θ) at the operating (output) torque; a MeshExcitation is turned into a series with
            ``harmonics`` (None: automatic at ``tolerance``).
        speed_rpm : float
            Pinion speed [r/min], > 0.
        damping : scipy.sparse matrix (n_dof, n_dof), optional
            Structural + bearing damping on all DOFs as from `system.modal.damping_matrix` (which contains the
            model's mesh damping c_m V Vᵀ; it is removed here and c_m is re-applied at the excitation's mean
            stiffness). None: `damping_matrix` with ``model.settings.damping`` (Rayleigh by default; modal
            damping on ``model.settings.modes`` modes, passed as ``modal_damping``).
        modal_damping : tuple (shapes, coefficients), optional
            Modal structural damping to add to ``damping``: full-DOF mode shapes Φ (n_dof, r), mass-normalised,
            and 2ζω [1/s] per mode; C += M Φ diag(2ζω) Φᵀ M, also kept as its factors (``low_rank_damping``).
        rolling_stiffness : dict, optional
            Tangent 6×6 of each geometric rolling bearing (from `solve_static`).
        static : StaticResult, optional
            The nonlinear static solution q_s at the torque (geometric rolling bearings only; computed when
            None). The rolling-bearing forces are linearised about it, f(q) ≈ f(q_s) + K_t (q − q_s), so the
            load becomes F − f(q_s) + K_t q_s and the mean displacement is q_s (not K̄_t⁻¹F: Hertzian
            contact has K_t q_s ≠ f(q_s), 1.5 f for a pure power 1.5 law).
        harmonics : int, optional
            H of the k_m, e_m series made from a MeshExcitation (None: automatic at ``tolerance``).
        tolerance : float
            Relative energy of the fluctuation left out by the automatic H.

        Returns
        -------
        DynamicSystem
        """
        from ..system.modal import damping_matrix, solve_modes
        speed_rpm = float(speed_rpm)
        if not np.isfinite(speed_rpm) or speed_rpm <= 0:
            raise InputError("speed_rpm", f"pinion speed must be > 0 r/min, got {speed_rpm:g}")
        if model.mesh is None:
            raise InputError("system.mesh", "the dynamics need a mesh")
        series = excitation if isinstance(excitation, MeshSeries) else \
            MeshSeries.from_excitation(excitation, harmonics=harmonics, tolerance=tolerance)
        torque = float(series.torque if isinstance(excitation, MeshSeries) else excitation.torque)
        if model.rolling_bearings and static is None:
            from ..system import solve_static
            static = solve_static(model, torque)
        if rolling_stiffness is None and model.rolling_bearings:
            rolling_stiffness = static.rolling_stiffness
        mats = model.assemble(rolling_stiffness=rolling_stiffness)
        el = model.mesh.element
        v_full = model.mesh_vector()
        if damping is None:
            from ..system.settings import StructuralDamping
            settings = getattr(model, "settings", None)
            d = settings.damping if settings is not None else StructuralDamping()
            if d.model == "modal":
                if modal_damping is None:
                    modes = solve_modes(model, settings.modes if settings is not None else 20,
                                        rolling_stiffness=rolling_stiffness)
                    modal_damping = (modes.shapes, 2.0 * d.damping_ratio * 2.0 * np.pi * modes.frequencies)
                damping = damping_matrix(model, structural="none", rolling_stiffness=rolling_stiffness)
            else:
                damping = damping_matrix(model, structural=d.model, damping_ratio=d.damping_ratio,
                                         frequencies=d.frequencies, rolling_stiffness=rolling_stiffness)
        C_full = sp.csr_matrix(damping) - el.damping * sp.csr_matrix(np.outer(v_full, v_full))
        k_model = el.stiffness
        c_m = el.damping * np.sqrt(series.mean_stiffness / k_model) if k_model > 0 else 0.0
        omega = speed_rpm * 2.0 * np.pi / 60.0
        free = model.free
        sel = lambda A: sp.csr_matrix(A)[free][:, free]  # noqa: E731
        C = sel(C_full + omega * mats.G)
        C.eliminate_zeros()
        low_rank = None
        if modal_damping is not None:
            shapes, coef = np.asarray(modal_damping[0], float), np.asarray(modal_damping[1], float)
            U = (mats.M @ shapes)[free]
            low_rank = (C, U, coef)
            C = (C + sp.csr_matrix((U * coef) @ U.T)).tocsr()
        B = model.rigid_modes(mats)[free]
        F = model.torque_load(torque) if model.input_node and model.output_node else np.zeros(model.n_dof)
        F = F + _linearisation_load(model, static, rolling_stiffness)
        F = F[free]
        z1 = model.description.get("pinion_teeth")
        return cls(sel(mats.M), C, sel(mats.K_structure), v_full[free], float(c_m), F, series, omega, torque,
                   model, free, B, sel(mats.G), 2 * np.pi / z1 if z1 else None,
                   {"speed_rpm": speed_rpm, "mesh_damping_ratio": model.mesh.damping_ratio}, low_rank)

    def with_mesh(self, excitation, harmonics=None, tolerance=1e-6) -> DynamicSystem:
        """The same structure with another mesh excitation (a MeshExcitation or MeshSeries: e.g. the LTCA at half
        the resolution, for an error estimate); c_m follows its mean stiffness (c_m ∝ √k̄)."""
        series = excitation if isinstance(excitation, MeshSeries) else \
            MeshSeries.from_excitation(excitation, harmonics=harmonics, tolerance=tolerance)
        c_m = self.mesh_damping * np.sqrt(series.mean_stiffness / self.mean_stiffness)
        return DynamicSystem(self.M, self.C, self.K_structure, self.V, float(c_m), self.load, series, self.speed,
                             self.torque, self.model, self.free, self.rigid, self.G, self.mesh_period,
                             dict(self.description), self.low_rank_damping)

    def with_speed(self, speed_rpm) -> DynamicSystem:
        """The same system at another pinion speed (gyroscopic term rescaled)."""
        omega = float(speed_rpm) * 2 * np.pi / 60
        shift = (lambda A: A) if self.G is None else (lambda A: A + (omega - self.speed) * self.G)
        low_rank = None if self.low_rank_damping is None else (shift(self.low_rank_damping[0]),
                                                               *self.low_rank_damping[1:])
        return DynamicSystem(self.M, shift(self.C), self.K_structure, self.V, self.mesh_damping, self.load, self.mesh,
                             omega, self.torque, self.model, self.free, self.rigid, self.G, self.mesh_period,
                             dict(self.description, speed_rpm=float(speed_rpm)), low_rank)


def _read_only(A):
    """The sparse matrix ``A`` with its arrays made read-only (a cached value shared by every caller)."""
    for a in (A.data, A.indices, A.indptr):
        a.flags.writeable = False
    return A


def _linearisation_load(model, static, rolling_stiffness):
    """−f(q_s) + K_t q_s of every geometric rolling bearing (full DOFs): the load that makes the tangent-linear
    system's static solution the nonlinear one. ``bearing_forces`` is the force on the shaft, −f(q_s)."""
    out = np.zeros(model.n_dof)
    for name, (node, _, _) in model.rolling_bearings.items():
        d = model.dof(node, 0) + np.arange(6)
        out[d] += static.bearing_forces[name] + np.asarray(rolling_stiffness[name]) @ static.displacement[d]
    return out


def _rigid_modes_dense(K, M):
    """Null space of K (small models built from matrices, without a SystemModel)."""
    import scipy.linalg as sla
    Kd = K.toarray()
    Md = M.toarray()
    w, X = sla.eigh(Kd, Md)
    scale = max(np.abs(w).max(), 1.0)
    return X[:, np.abs(w) < 1e-10 * scale]
