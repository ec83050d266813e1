"""Newmark on a reduced basis: the lowest modes of (K̄, M) plus the static corrections of the mesh and the load.

The step of `integrate_newmark` is a dense (n × 2n+3) product; on the basis T (n × m, M-orthonormal) the same
step runs on m ≪ n coordinates, q = T q_r. T holds the rigid modes and the lowest elastic modes of the mean
system and the residual flexibility of the two loads that vary in time, K̄⁺V (the mesh coordinate, through
which k_m(t) and e_m(t) act) and K̄⁺F (the torque), so the quasi-static part of the truncated modes is kept.
The full solve stays the reference. `integrate_newmark_checked` (what ``run_dynamics(solver="newmark")`` runs)
checks the basis a posteriori before it integrates: the steady RMS DTE and peak mesh force of the harmonic
balance from the reduced mesh receptances against those from the full sparse solve (`basis_check`), grows the
basis when the check fails and falls back to the full Newmark when no basis passes. `reduced_newmark_error` runs both
integrations and returns the relative difference of the RMS dynamic transmission error.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from ..errors import InputError
from .equations import GaugedSolver
from .newmark import integrate_newmark

__all__ = ["modal_basis", "ReducedSystem", "integrate_newmark_reduced", "integrate_newmark_checked", "basis_check",
           "basis_error", "reduced_newmark_error", "BASIS_TOLERANCE", "BASIS_MODES"]

#: largest relative error of the steady RMS DTE and peak mesh force on the reduced basis (`basis_error`) let through
BASIS_TOLERANCE = 1e-6
#: lowest modes of the bases tried in turn (each plus the static corrections of the mesh and the load)
BASIS_MODES = (32, 64)


def modal_basis(system, modes: int) -> np.ndarray:
    """M-orthonormal basis (n_free × modes + 2): the ``modes`` lowest modes of (K̄, M), then K̄⁺V and K̄⁺F made
    M-orthogonal to them (a correction that is already in the span is dropped)."""
    s = system
    if not 1 <= int(modes) <= s.n_free - 2:
        raise InputError("modes", f"must be between 1 and {s.n_free - 2} (free DOF − 2), got {modes!r}")
    M = s.M.toarray()
    _, phi = sla.eigh(s.K_mean.toarray(), M, subset_by_index=[0, int(modes) - 1], check_finite=False)
    static = s.gauged_solver()
    cols = [phi]
    for b in (static.solve(s.V), static.solve(s.load)):
        size = float(np.sqrt(b @ (M @ b)))
        T = np.hstack(cols)
        for _ in range(2):  # Gram–Schmidt twice in the M inner product
            b = b - T @ (T.T @ (M @ b))
        norm = float(np.sqrt(b @ (M @ b)))
        if norm > 1e-8 * size:
            cols.append((b / norm)[:, None])
    return np.hstack(cols)


class ReducedSystem:
    """A `DynamicSystem` seen on the basis T: the matrices, mesh vector, load and rigid modes projected, the
    mesh and everything else the full system's. ``expand`` returns full-DOF arrays."""

    def __init__(self, full, T):
        self.full, self.T = full, T
        MT = full.M @ T
        self.M = sp.csr_matrix(T.T @ MT)
        self.C_total = sp.csr_matrix(T.T @ (full.C_total @ T))
        self.K_mean = sp.csr_matrix(T.T @ (full.K_mean @ T))
        self.V, self.load = T.T @ full.V, T.T @ full.load
        self.rigid = MT.T @ full.rigid if full.rigid.shape[1] else np.zeros((T.shape[1], 0))
        self.n_free = T.shape[1]

    def __getattr__(self, name):  # the full system's mesh, speed, model ...; never its private state or cache
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(self.full, name)

    def derived(self, key, build):
        """``build(self)``, not kept: a projection has no cache, and never reads the full system's."""
        return build(self)

    def gauged_solver(self, K=None) -> GaugedSolver:
        """A factorisation of the reduced K (default the reduced K̄) on the reduced rigid-mode gauge."""
        return GaugedSolver(self.K_mean if K is None else K, self.M, self.rigid)

    def expand(self, q_reduced):
        """Full-DOF array (fixed DOFs = 0) from reduced coordinates along the last axis."""
        return self.full.expand(np.asarray(q_reduced) @ self.T.T)

    def project(self, q_free):
        """Reduced coordinates of a free-DOF vector (its M-projection on the basis)."""
        return self.T.T @ (self.full.M @ np.asarray(q_free, float))


def integrate_newmark_reduced(system, *, modes=32, start="static", force=None, basis=None, **options):
    """`integrate_newmark` on `modal_basis`(system, modes) (or on ``basis``, a `ReducedSystem` of it): same
    arguments (``start`` and ``force`` in the full free DOFs), same response in the full DOFs;
    ``settings["modes"]`` and ``["basis_size"]`` record the basis. A torque history only scales the load, whose
    static correction the basis holds."""
    r = ReducedSystem(system, modal_basis(system, modes)) if basis is None else basis
    if not isinstance(start, str):
        q, v = start
        start = (r.project(q), r.project(v))
    if force is not None:
        vec, hist = force
        vec = np.asarray(vec, float)
        force = (r.project(vec[system.free] if vec.shape == (system.n_dof,) else vec), hist)
    out = integrate_newmark(r, start=start, force=force, **options)
    out.settings.update(modes=int(modes), basis_size=r.n_free)
    return out


def basis_check(system, harmonics=None):
    """``error(reduced)``: the larger relative difference of the RMS DTE and of the largest mesh force W (the
    dynamic factor's) of the periodic steady state that the harmonic balance (`mesh_balance`) gives from the
    reduced mesh receptances g_r,n = V_rᵀ D_r,n⁻¹ V_r and from the full sparse solve g_n = Vᵀ D_n⁻¹ V, n = 0..H
    (H: the mesh series' response harmonics; the full solve is done once, here): the basis's own error on the
    steady state, weighted by what the excitation drives. The two Newmark responses differ by the time step's
    error on the modes left out as well, so this is not a bound of their difference (z 23/57: 2.5e-8 against
    8.8e-10, both below `BASIS_TOLERANCE`; tests/dynamics/test_solver_newmark_reduced.py)."""
    from .harmonic_balance import excitation_harmonics, mesh_receptances
    from .mesh_balance import solve_balance
    from .solution import position_force
    s = system
    H = max(int(s.mesh.response_harmonics() if harmonics is None else harmonics), 1)
    _, g, static, _ = mesh_receptances(s, H)
    w = np.arange(1, H + 1) * s.fundamental
    kappa, ke = excitation_harmonics(s.mesh, H)
    static_delta = float(s.V @ static.solve(s.load))

    def figures(gn):  # RMS DTE and the largest mesh force at the LTCA positions
        delta = solve_balance(gn, kappa, ke[H:], static_delta)[0]
        return np.array([np.sqrt(2.0 * np.sum(np.abs(delta[1:]) ** 2)),
                         position_force(s.mesh, delta, s.fundamental, s.mesh_damping).max()])

    full = figures(g)
    scale = np.where(full != 0, np.abs(full), 1.0)

    def error(reduced: ReducedSystem) -> float:
        Kr, Mr, Cr = (A.toarray() for A in (reduced.K_mean, reduced.M, reduced.C_total))
        g_r = g.copy()
        for i in range(0, H, 256):  # 256 harmonics at a time: a long cycle's (H, m, m) batch would not fit
            wi = w[i:i + 256, None, None]
            D = Kr - (wi * wi) * Mr + (1j * wi) * Cr
            rhs = np.broadcast_to(reduced.V.astype(complex), D.shape[:-1])[..., None]
            g_r[i + 1:i + 1 + wi.shape[0]] = np.linalg.solve(D, rhs)[..., 0] @ reduced.V
        return float(np.max(np.abs(figures(g_r) - full) / scale))

    return error


def basis_error(system, reduced: ReducedSystem, harmonics=None) -> float:
    """`basis_check`(system, harmonics)(reduced): the reduced basis's error on the steady RMS DTE and peak W."""
    return basis_check(system, harmonics)(reduced)


def integrate_newmark_checked(system, *, modes=BASIS_MODES, tolerance_basis=BASIS_TOLERANCE, **options):
    """`integrate_newmark` on the smallest basis of ``modes`` (lowest modes each, plus the static corrections)
    whose `basis_check` error is at most ``tolerance_basis``; the full Newmark (the reference) when none passes or
    the model is too small to reduce. ``settings["reduced"]`` says which ran, ``["basis_size"]`` its coordinates
    (the free DOFs for the full solve), ``convergence["basis_error"]`` the check's figure (NaN: not checked)."""
    error, check = float("nan"), None
    for m in modes:
        if int(m) > system.n_free // 2:  # no gain left: the reduced step would cost what the full one does
            break
        check = check or basis_check(system)
        r = ReducedSystem(system, modal_basis(system, m))
        error = check(r)
        if error <= tolerance_basis:
            out = integrate_newmark_reduced(system, modes=m, basis=r, **options)
            out.settings["reduced"] = True
            out.convergence["basis_error"] = error
            return out
    out = integrate_newmark(system, **options)
    out.settings.update(reduced=False, modes=0, basis_size=int(system.n_free))
    out.convergence["basis_error"] = error
    return out


def reduced_newmark_error(system, *, modes=32, **options) -> float:
    """|RMS DTE reduced − RMS DTE full| / RMS DTE full of the periodic Newmark response (the a-posteriori check
    against the full solve)."""
    def rms(resp):
        d = resp.mesh_deflection - resp.mesh_deflection.mean()
        return float(np.sqrt(np.mean(d * d)))
    full = rms(integrate_newmark(system, **options))
    return abs(rms(integrate_newmark_reduced(system, modes=modes, **options)) - full) / full
