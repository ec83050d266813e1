"""Periodic mode of the Newmark integration: when the response has become periodic, and the reduced-rank
extrapolation that skips the slow decay of lightly damped transients.

At each period end `PeriodWatch.end` compares the period with the one before (mesh deflection relative to its
peak-to-peak, state relative to its norm, rigid-body motion removed); below the tolerance (or after
``max_periods``) the integration records ``record_periods`` more. Every ``extrapolate`` + 2 periods the state is
replaced by `reduced_rank_extrapolation` of the period-start states, and convergence is judged again on two
unmodified periods.
"""
from __future__ import annotations

import numpy as np

__all__ = ["PeriodWatch", "reduced_rank_extrapolation"]


class PeriodWatch:
    """Periodic mode's bookkeeping at each period end: the period-to-period change, when to start recording, and
    the reduced-rank extrapolation of the period-start states every ``extrapolate`` + 2 periods."""

    def __init__(self, static, N, tolerance, max_periods, record_periods, extrapolate, x):
        self.static, self.N, self.tolerance = static, N, tolerance
        self.max_periods, self.record_periods, self.extrapolate = max_periods, record_periods, int(extrapolate)
        self.prev_state, self.prev_delta = x.copy(), None
        self.changes, self.starts = [], []
        self.converged, self.record_from = False, None
        self.periods_run = self.extrapolations = 0

    def end(self, x, d_period, step) -> bool:
        """Book the period ending at ``step`` (state ``x``, mesh deflections ``d_period``); True when ``x`` was
        replaced by its extrapolation."""
        n = x.size // 3
        self.periods_run += 1
        if self.prev_delta is not None:
            ptp = max(np.ptp(d_period), 1e-300)
            dch = float(np.max(np.abs(d_period - self.prev_delta)) / ptp)
            dx = x - self.prev_state
            dx[:n] = self.static.remove_rigid(dx[:n])
            xr = x.copy()
            xr[:n] = self.static.remove_rigid(xr[:n])
            sch = float(np.linalg.norm(dx) / max(np.linalg.norm(xr), 1e-300))
            self.changes.append(max(dch, sch))
            if self.changes[-1] < self.tolerance or self.periods_run >= self.max_periods:
                self.converged = self.changes[-1] < self.tolerance
                self.record_from = step
        self.prev_delta = d_period.copy()
        self.prev_state = x.copy()
        # extrapolate the slow transient; near round-off (change < 1e-9) it would only add noise
        if self.extrapolate and self.record_from is None and (not self.changes or self.changes[-1] > 1e-9):
            self.starts.append(x.copy())
            if len(self.starts) == self.extrapolate + 2:
                x[:] = reduced_rank_extrapolation(np.array(self.starts), n)
                self.extrapolations += 1
                self.starts = [x.copy()]
                self.prev_delta = None  # judge convergence on two unmodified periods
                return True
        return False


def reduced_rank_extrapolation(starts, n):
    """Reduced-rank extrapolation of period-start states x_0..x_{k+1} (rows) towards the periodic fixed point.

    With u_j = x_{j+1} − x_j, minimise ‖Σ γ_j u_j‖ subject to Σ γ_j = 1 and return Σ γ_j x_j (exact for an
    affine map whose transient lives in a k-dimensional invariant subspace). Displacement, velocity and
    acceleration blocks are scaled to equal weight.
    """
    U = np.diff(starts, axis=0)
    w = np.ones(starts.shape[1])
    for blk in (slice(0, n), slice(n, 2 * n), slice(2 * n, 3 * n)):
        nrm = np.linalg.norm(U[:, blk])
        if nrm > 0:
            w[blk] = 1.0 / nrm
    Uw = U * w
    G = Uw @ Uw.T
    G /= max(np.abs(G).max(), 1e-300)
    k = G.shape[0]
    kkt = np.block([[G, np.ones((k, 1))], [np.ones((1, k)), np.zeros((1, 1))]])
    rhs = np.zeros(k + 1)
    rhs[-1] = 1.0
    g = np.linalg.lstsq(kkt, rhs, rcond=1e-13)[0][:k]  # min γᵀGγ subject to Σγ = 1 (G may be singular)
    if not np.all(np.isfinite(g)) or np.abs(g).max() > 1e4:  # ill-conditioned: keep the integrated state
        return starts[-1]
    return g @ starts[:-1]
