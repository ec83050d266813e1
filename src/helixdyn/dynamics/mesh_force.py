"""The nonlinear mesh law: the mesh force as a function of position and approach, from the LTCA.

**Mesh force.** The LTCA at a set of torques gives, at every pinion angle θ, the approach ξ(θ, P) of the
flanks (the LSTE, flank normal) under the normal mesh force P; the unloaded transmission error ξ(θ, 0) (the
smallest initial separation, ``nlte``) is the approach at first contact. Inverting this monotone relation gives
the elastic mesh force as a function of position and approach,

    W_e(θ, δ) = P such that ξ(θ, P) = δ,   W_e = 0 for δ ≤ ξ(θ, 0)   (teeth apart),

taken as the monotone cubic (PCHIP) interpolant through the knots (ξ(θ, 0), 0), (ξ(θ, P_j), P_j) in δ, and
extended beyond the largest torque with its last chord. It holds the whole LTCA nonlinearity: the contact
pattern growing with load (partial contact at light load), the Palmgren local contact, the errors. The mesh
damping acts only while the teeth touch, on the rate of approach: W = W_e(θ, δ) + c_m δ̇ for δ > ξ(θ, 0), W = 0
otherwise (the Kahraman–Singh form; the same law as the linear mesh, paper Eq. 7). The LTCA is run at
`table_torques`: from 0.5 % to 3 × the largest operating torque, geometrically spaced (dense at light load,
where the relation is most curved and where separation starts; 3 × covers dynamic factors up to 3), plus the
operating torques themselves, so that ξ(θ, P_T) at the operating torque is a knot.

Between LTCA positions ξ(θ, P_j) is interpolated trigonometrically (as the linear model's k_m, e_m series); the
time steps are a whole multiple of the LTCA positions per cycle. At each step angle the relation is tabulated on
a uniform δ grid (``GRID`` points), so an evaluation is an index computation and a linear interpolation.

`MeshForceTable` holds that relation tabulated at the time-step angles; `dynamics.nonlinear` integrates the
gear system with it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = ["MeshForceTable", "table_torques", "GRID", "TABLE_FRACTIONS"]

GRID = 2000  # δ points of the tabulated force–approach relation per step angle
TABLE_FRACTIONS = (0.005, 0.01, 0.02, 0.04, 0.07, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5,
                   3.0)


def table_torques(torques):
    """LTCA torques for the force–approach relation: fractions of the largest torque plus the torques given."""
    t = np.asarray(torques, float)
    grid = float(t.max()) * np.asarray(TABLE_FRACTIONS)
    return np.unique(np.round(np.concatenate([grid, t]), 9))


def _trig_resample(values, n_out):
    """Periodic trigonometric interpolation of samples along the last axis to ``n_out`` points (n_out a
    multiple of the input count)."""
    v = np.asarray(values, float)
    n = v.shape[-1]
    c = np.fft.rfft(v, axis=-1)
    out = np.zeros(v.shape[:-1] + (n_out // 2 + 1,), complex)
    m = n // 2 + 1
    out[..., :m] = c[..., :m]
    if n % 2 == 0:  # split the Nyquist bin
        out[..., n // 2] *= 0.5
    return np.fft.irfft(out, n_out, axis=-1) * (n_out / n)


@dataclass
class MeshForceTable:
    """W_e(θ_i, δ) on N step angles of one excitation cycle: uniform δ grids from first contact."""

    start: np.ndarray  # (N,) δ at first contact ξ(θ_i, 0) [m]
    step: np.ndarray  # (N,) δ grid spacing [m]
    force: np.ndarray  # (N, GRID) W_e on the grid [N]
    end_slope: np.ndarray  # (N,) dW/dδ beyond the grid [N/m]
    knots_approach: np.ndarray  # (N, J+1) ξ(θ_i, P_j), first column ξ(θ_i, 0) [m]
    knots_force: np.ndarray  # (J+1,) P_j [N], first 0
    torques: np.ndarray  # (J,) LTCA torques [N m]
    knots_slope: np.ndarray  # (N, J+1) dW_e/dδ of the interpolant at the knots [N/m] (tangent mesh stiffness)

    @property
    def steps(self) -> int:
        """Time steps per excitation cycle at which the relation is tabulated."""
        return self.start.size

    @classmethod
    def from_ltca(cls, ltca, steps_per_period, grid=GRID):
        """The relation from an LTCA over `table_torques` (Dataset with ``lste``, ``nlte``, ``torque``).

        Parameters
        ----------
        ltca : xarray.Dataset
            LTCA at the table torques [N m], one excitation cycle of pinion angles.
        steps_per_period : int
            Time steps per excitation cycle (a whole multiple of the LTCA positions).
        grid : int
            Approach points δ of the table per step angle.
        """
        th = np.asarray(ltca.pinion_angle.values, float)
        n = th.size
        N = int(steps_per_period)
        if N % n:
            raise InputError("steps_per_mesh", f"{N} steps per cycle is not a multiple of the LTCA's {n} positions")
        if abs(th[0]) > 1e-12 * max(abs(th[1] - th[0]), 1.0):
            raise InputError("ltca", "the LTCA table must start at pinion angle 0")
        P = np.asarray(ltca.mesh_force.values, float)
        order = np.argsort(P)
        P = P[order]
        xi = np.asarray(ltca.lste.values, float)[order]
        nlte = np.asarray(ltca.nlte.values, float)
        knots = _trig_resample(np.vstack([nlte[None, :], xi]), N).T  # (N, J+1)
        # keep the knots strictly increasing in δ (trig interpolation can cross near kinks of nlte)
        tiny = 1e-12
        knots = np.maximum.accumulate(knots + tiny * np.arange(knots.shape[1]), axis=1)
        force = np.concatenate([[0.0], P])
        from scipy.interpolate import PchipInterpolator
        G = int(grid)
        start = knots[:, 0].copy()
        stop = knots[:, -1]
        step = (stop - start) / (G - 1)
        table = np.empty((N, G))
        slopes = np.empty(knots.shape)
        for i in range(N):
            f = PchipInterpolator(knots[i], force)
            table[i] = f(start[i] + step[i] * np.arange(G))
            slopes[i] = f.derivative()(knots[i])
        table[:, 0] = 0.0
        end_slope = (force[-1] - force[-2]) / (knots[:, -1] - knots[:, -2])
        return cls(start, step, table, end_slope, knots, force, np.asarray(ltca.torque.values, float)[order], slopes)

    def tangent(self, torque):
        """Linearisation at the static load of an LTCA torque: (k_t(θ_i) = dW_e/dδ [N/m], e_t(θ_i) [m]) with
        W_e ≈ P + k_t (δ − ξ(θ, P)) = k_t (δ − e_t), e_t = ξ(θ, P) − P / k_t."""
        j = int(np.argmin(np.abs(self.torques - float(torque))))
        if not np.isclose(self.torques[j], torque, rtol=1e-9):
            raise InputError("torque", f"{torque:g} N m is not an LTCA torque of the force table")
        k = self.knots_slope[:, j + 1]
        return k, self.knots_approach[:, j + 1] - self.knots_force[j + 1] / k

    def evaluate(self, i, delta):
        """(W_e [N], dW_e/dδ [N/m]) at step angle index ``i`` (vectorised over arrays)."""
        i = np.asarray(i)
        d = np.asarray(delta, float)
        x = (d - self.start[i]) / self.step[i]
        G = self.force.shape[1]
        g = np.clip(np.floor(x).astype(int), 0, G - 2)
        f0 = self.force[i, g]
        f1 = self.force[i, g + 1]
        w = f0 + (x - g) * (f1 - f0)
        slope = (f1 - f0) / self.step[i]
        beyond = x >= G - 1
        w = np.where(beyond, self.force[i, -1] + self.end_slope[i] * (d - self.start[i] - (G - 1) * self.step[i]), w)
        slope = np.where(beyond, self.end_slope[i], slope)
        apart = x <= 0
        return np.where(apart, 0.0, w), np.where(apart, 0.0, slope)
