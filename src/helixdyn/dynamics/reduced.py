"""Reduced-order dynamics: the geared system projected on its lowest modes plus a Krylov residual correction.

The harmonic balance needs, for every harmonic n and speed Ω, the receptance to the mesh vector u = D⁻¹ V with
D(ω, Ω) = K̄ − ω² M + i ω (C₀ + Ω G) (C₀: structural, bearing, modal and mesh damping). The full solve is one
sparse LU of D per harmonic and speed. Here, with the modes Φ of (K̄, M) (mass-normalised, computed once per
torque: `modal_basis`), the system is projected (Galerkin) on

    T = Φ S,   S = [ I_c ,  Q ],   Q = orth( Λ_r⁻¹ v_r, Λ_r⁻² v_r, …, Λ_r⁻ᵖ v_r ),   v = Φᵀ V,

the modes c up to a cut-off ω_c (rigid modes included) and, in the modes r left out, the static
(residual-flexibility) correction of the mesh vector K̄⁺V with p − 1 higher Krylov moments (K̄⁺M)ʲ K̄⁺V. The reduced
receptance is exact on the kept modes and matches the first p moments of the rest, so below the cut-off its
error falls like (ω / ω_c)^(2p). Damping and gyroscopic couplings (mesh damping c_m V Vᵀ, bearing dampers,
modal damping) are projected exactly: D_r = K_r − ω² I + iω (C_r + Ω G_r) is dense m × m, and every harmonic of
a block of speeds is solved in one batched LAPACK call.

A reduction is only worth it when m is well below the number of DOFs, i.e. when the excitation's highest harmonic
(H ν Ω) lies well below the top of the model's spectrum. `reduce_for_speeds` picks the smallest basis of a short
ladder whose receptances agree with the full sparse solve at the block's lowest and highest speed (the
a-posteriori check) and returns None — the caller keeps the full solve, the reference — when none passes or
none is small enough.

When the excitation cycle is long (a pinion revolution of a hunting pair: H in the hundreds) the harmonics are
many per speed and `state_space` is cheaper and exact: one eigendecomposition of the first-order form per speed,
then every harmonic is a sum over the poles, checked per speed against the full solve at the lowest and highest
harmonic.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

__all__ = ["ModalBasis", "ReducedSystem", "StateSpace", "modal_basis", "reduce_on_modes", "reduce_for_speeds",
           "state_space", "state_space_pays", "REDUCTION_TOLERANCE"]

#: largest relative error of the reduced receptances the a-posteriori check lets through (the sweep's figures
#: are linear in them, so they follow the full solve to about this)
REDUCTION_TOLERANCE = 1e-9
#: (ω_c / highest excitation frequency, Krylov vectors p), tried in turn
LADDER = ((2.0, 4), (3.0, 6), (4.0, 8))
#: a reduction is used only when its size is at most this fraction of the DOFs (else the sparse LU is cheaper)
MAX_SIZE_FRACTION = 0.4
#: the modal basis is a dense eigendecomposition: models with more free DOFs keep the full solve
MAX_DENSE_DOFS = 1500


@dataclass
class ModalBasis:
    """All modes of (K̄, M) and the damping, gyroscopic, mesh and output matrices in modal coordinates."""

    eigenvalues: np.ndarray  # λ = ω² (n,) [rad²/s²], ascending
    C: np.ndarray  # Φᵀ C₀ Φ (n, n)
    G: np.ndarray  # Φᵀ G Φ (n, n), per unit pinion speed
    V: np.ndarray  # Φᵀ V (n,)
    out: np.ndarray  # Φ at the output DOFs (k, n)


@dataclass
class ReducedSystem:
    """D_r(ω, Ω) = K_r − ω² I + iω (C_r + Ω G_r) on m generalised coordinates (M_r = I)."""

    K: np.ndarray  # (m, m)
    C: np.ndarray
    G: np.ndarray
    V: np.ndarray  # (m,) Tᵀ V
    out: np.ndarray  # (k, m) T at the output DOFs
    cutoff: float  # ω_c [rad/s]
    modes: int  # modes kept; the rest of the basis is the Krylov correction
    error: float = float("nan")  # relative receptance error found by the check

    @property
    def size(self) -> int:
        """m, the number of generalised coordinates."""
        return self.V.size

    def coordinates(self, frequencies, speeds):
        """y = D_r⁻¹ Tᵀ V, complex (S, H, m), for frequencies (S, H) and pinion speeds (S,) [rad/s]; the
        receptance to the mesh is Vᵀu = y·V_r, the output DOFs' u = out·y."""
        w = np.asarray(frequencies, float)[..., None, None]
        om = np.asarray(speeds, float)[:, None, None, None]
        D = self.K - (w * w) * np.eye(self.size) + (1j * w) * (self.C + om * self.G)
        rhs = np.broadcast_to(self.V.astype(complex), D.shape[:-1])[..., None]
        return np.linalg.solve(D, rhs)[..., 0]


def modal_basis(K, M, C, G, V, out_dofs) -> ModalBasis | None:
    """`ModalBasis` of the (sparse) K̄, M, C₀, G and mesh vector V; None above `MAX_DENSE_DOFS` DOFs."""
    n = K.shape[0]
    if n > MAX_DENSE_DOFS:
        return None
    dense = lambda A: A.toarray() if sp.issparse(A) else np.asarray(A, float)  # noqa: E731
    lam, phi = sla.eigh(dense(K), dense(M))
    return ModalBasis(lam, phi.T @ dense(C) @ phi, phi.T @ dense(G) @ phi, phi.T @ np.asarray(V, float),
                      phi[np.asarray(out_dofs, int).ravel()])


def reduce_on_modes(basis: ModalBasis, cutoff, krylov) -> ReducedSystem:
    """`ReducedSystem` on the modes below ``cutoff`` [rad/s] plus ``krylov`` residual-flexibility vectors."""
    lam = basis.eigenvalues
    kept = lam <= cutoff * cutoff
    rest = np.flatnonzero(~kept)
    columns = []
    if rest.size:
        a = basis.V[rest] / lam[rest]
        moments = []
        for _ in range(min(int(krylov), rest.size)):
            moments.append(a / np.linalg.norm(a))  # each moment scaled to one, so that QR keeps the small ones
            a = a / lam[rest]
        q, r = np.linalg.qr(np.column_stack(moments))
        q = q[:, np.abs(np.diag(r)) > 1e-13 * np.abs(r[0, 0])]  # drop exhausted moments
        columns.append((rest, q))
    idx = np.flatnonzero(kept)
    n, m = lam.size, idx.size + sum(q.shape[1] for _, q in columns)
    S = np.zeros((n, m))
    S[idx, np.arange(idx.size)] = 1.0
    for rows, q in columns:
        S[np.ix_(rows, np.arange(idx.size, m))] = q
    return ReducedSystem(S.T @ (lam[:, None] * S), S.T @ basis.C @ S, S.T @ basis.G @ S, S.T @ basis.V,
                         basis.out @ S, float(cutoff), int(idx.size))


def receptance_error(red: ReducedSystem, full, frequencies, speeds, V, rows) -> float:
    """Largest relative error of the reduced receptances against ``full(ω, Ω)`` (D⁻¹V by the full solve) at
    frequencies (S, H) and speeds (S,): max |Δ| / max |·| per speed, on Vᵀu and on u at the output ``rows``."""
    y = red.coordinates(frequencies, speeds)
    worst = 0.0
    for i, om in enumerate(np.asarray(speeds, float)):
        exact = np.array([full(w, om) for w in np.asarray(frequencies, float)[i]])  # (H, n)
        for e, a in ((exact @ V, y[i] @ red.V), (exact[:, rows], y[i] @ red.out.T)):
            scale = np.abs(e).max()
            if scale > 0:
                worst = max(worst, float(np.abs(a - e).max() / scale))
    return worst


def reduce_for_speeds(basis: ModalBasis, full, V, rows, harmonics, order, speeds_rpm,
                      tolerance=REDUCTION_TOLERANCE) -> ReducedSystem | None:
    """The smallest `ReducedSystem` of `LADDER` that passes the check at the lowest and highest of
    ``speeds_rpm``, or None (keep the full solve) when none passes or none is below `MAX_SIZE_FRACTION` of the
    DOFs. ``full(ω, Ω)`` is the full D⁻¹V; harmonics H and order ν give the frequencies n ν Ω, n = 1..H."""
    speeds = np.asarray(speeds_rpm, float) * 2 * np.pi / 60
    probe = np.unique([speeds.min(), speeds.max()])
    n = np.arange(1, int(harmonics) + 1)
    freqs = n[None, :] * order * probe[:, None]
    limit = MAX_SIZE_FRACTION * basis.eigenvalues.size
    for factor, p in LADDER:
        red = reduce_on_modes(basis, factor * n[-1] * order * probe[-1], p)
        if red.size > limit:
            return None
        red.error = receptance_error(red, full, freqs, probe, V, rows)
        if red.error <= tolerance:
            return red
    return None


# ---- exact diagonal form: many harmonics per speed -------------------------------------------------------------
#: a state-space receptance whose check against the full solve is worse than this falls back to the full solve
STATE_SPACE_TOLERANCE = 1e-8


@dataclass
class StateSpace:
    """Poles μ and residues of the first-order form of D(ω, Ω) on the elastic modes at one pinion speed:
    Vᵀu(ω) = Σ_j a_j / (iω − μ_j), u_out(ω) = Σ_j b_j / (iω − μ_j) (exact up to the eigenvectors' conditioning)."""

    poles: np.ndarray  # μ (2m,)
    mesh: np.ndarray  # a (2m,)
    out: np.ndarray  # b (k, 2m)

    def receptances(self, frequencies):
        """(Vᵀu (H,), u at the output DOFs (H, k)) at the frequencies (H,) [rad/s]."""
        R = 1.0 / (1j * np.asarray(frequencies, float)[:, None] - self.poles[None, :])
        return R @ self.mesh, R @ self.out.T


def state_space(basis: ModalBasis, omega) -> StateSpace:
    """`StateSpace` at pinion speed ``omega`` [rad/s]: the eigendecomposition of [[0, I], [−Λ, −(C + ΩG)]] on the
    elastic modes (rigid modes, which the mesh does not excite and a Rayleigh or modal damping does not couple,
    left out; the check against the full solve guards that)."""
    lam = basis.eigenvalues
    e = np.flatnonzero(lam > 1e-9 * max(lam.max(), 1.0))
    m = e.size
    A = np.zeros((2 * m, 2 * m))
    A[:m, m:] = np.eye(m)
    A[m:, :m] = -np.diag(lam[e])
    A[m:, m:] = -(basis.C[np.ix_(e, e)] + omega * basis.G[np.ix_(e, e)])
    mu, X = np.linalg.eig(A)
    weights = np.linalg.solve(X, np.concatenate([np.zeros(m), basis.V[e]]))
    return StateSpace(mu, (basis.V[e] @ X[:m]) * weights, (basis.out[:, e] @ X[:m]) * weights)


def state_space_pays(n, harmonics) -> bool:
    """Whether one eigendecomposition of the 2n state matrix per speed (≈ 10 (2n)³ flops: 0.16 s at n = 192, one
    BLAS thread) costs clearly less than H sparse LUs (≈ 0.6 ms each at n ≈ 200, most of it SuperLU's overhead):
    measured on the 2-core development machine, the break-even is H ≈ 250 at n ≈ 200; this asks for 1.3 × that."""
    eig_seconds = 10.0 * (2 * n) ** 3 / 4e9
    lu_seconds = 6e-4 * n / 200
    return harmonics * lu_seconds > 1.3 * eig_seconds
