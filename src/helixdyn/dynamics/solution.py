"""The periodic (or transient) response of the geared system, as both solvers return it."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["PeriodicResponse", "ParametricInstabilityWarning", "position_force", "position_grid"]


class ParametricInstabilityWarning(UserWarning):
    """The operating point is parametrically unstable (a Floquet multiplier of modulus > 1)."""


@dataclass
class PeriodicResponse:
    """Response sampled uniformly over whole excitation periods (SI; mesh quantities along the flank normal).

    ``time`` starts at 0 and excludes the end point, so an FFT over it puts every harmonic of the excitation
    cycle on an exact bin. Displacements are full-DOF (fixed DOFs 0), with the rigid motion of an unrestrained
    gear train removed (M-orthogonal to the rigid modes). ``mesh_force`` > 0 is the teeth pressed together.
    For a transient run (``settings["transient"]``) the arrays hold the whole history from t = 0 and
    ``periods`` may be fractional.
    """

    time: np.ndarray  # (n_t,) [s]
    pinion_angle: np.ndarray  # (n_t,) [rad] θ = Ω t
    displacement: np.ndarray  # (n_t, n_dof) [m, rad]
    velocity: np.ndarray  # (n_t, n_dof) [m/s, rad/s]
    acceleration: np.ndarray  # (n_t, n_dof) [m/s², rad/s²]
    mesh_deflection: np.ndarray  # (n_t,) δ = Vᵀq [m]
    mesh_stiffness: np.ndarray  # (n_t,) k_m(θ) [N/m]
    mesh_error: np.ndarray  # (n_t,) e_m(θ) [m]
    mesh_force: np.ndarray  # (n_t,) W = k_m (δ − e_m) + c_m δ̇ [N]
    periods: float  # excitation periods covered by ``time``
    speed: float  # pinion speed [rad/s]
    solver: str  # "harmonic_balance" | "newmark"
    settings: dict = field(default_factory=dict)
    convergence: dict = field(default_factory=dict)
    stability: dict | None = None  # {"floquet_max_abs": float, "stable": bool, ...}
    elapsed: float = 0.0  # [s] solver wall time
    # HB only: {"n": (H+1,), "frequency": [rad/s], "displacement": (H+1, n_dof) complex, "mesh_deflection": (H+1,)}
    harmonics: dict | None = None
    #: W [N] at the LTCA positions of one excitation period, where the series takes the LTCA's values (the peak
    #: and least mesh force are read here; between the positions the series of a jump overshoots, Gibbs)
    position_force: np.ndarray | None = None

    @property
    def period_time(self) -> float:
        """Duration of one excitation period [s]."""
        return float(self.time.size * (self.time[1] - self.time[0]) / self.periods) if self.time.size > 1 else 0.0

    @property
    def dte(self) -> np.ndarray:
        """Dynamic transmission error along the flank normal [m]: the mesh deflection δ = Vᵀq."""
        return self.mesh_deflection

    @property
    def peak_force(self) -> tuple[float, float]:
        """(largest, smallest) mesh force W [N]: at the LTCA positions when known, else over the record."""
        w = self.mesh_force if self.position_force is None else self.position_force
        return float(np.max(w)), float(np.min(w))

    @property
    def contact_loss(self) -> bool:
        """True when the linear model's mesh force drops below zero somewhere (teeth would separate)."""
        return self.peak_force[1] < 0.0


def position_grid(series, harmonics):
    """What `position_force` needs of ``series`` for H = ``harmonics`` when its positions are on the uniform grid
    j·period/N (an LTCA table): (step, k_m, e_m at the positions), the inverse-FFT grid being N·step; None otherwise."""
    angle = np.asarray(series.position_angles(), float)
    N = angle.size
    if not (N and np.allclose(angle, np.arange(N) * (series.period / N), rtol=0.0, atol=1e-9 * series.period)):
        return None
    step = max(-(-(2 * (int(harmonics) + 1)) // N), -(-(2 * series.harmonics + 2) // N))
    k, e, _ = (x[::step] for x in series.sample(N * step))
    return step, k, e


def position_force(series, delta, rate_factor, damping, *, grid=False, record=None):
    """W = k_m (δ − e_m) + c_m δ̇ [N] at the LTCA positions of `series` (`MeshSeries.position_angles`) from the
    one-sided harmonics δ_n (n = 0..H, e^{i n ω₀ t}) of the mesh deflection [m]; ``rate_factor`` = ω₀ [rad/s]
    (δ̇_n = i n ω₀ δ_n), ``damping`` c_m [N s/m]. Positions on the uniform grid j·period/N (an LTCA table) are
    read from an inverse FFT on a multiple of that grid (O(H log H)); other angles are summed directly.
    ``grid``: `position_grid` (series, H) when the caller keeps it (default: computed here). ``record``: (δ, δ̇)
    sampled uniformly over one period from the same harmonics, as this inverse FFT makes them (`irfft` of δ_n and
    i n ω₀ δ_n): read at the positions, not transformed again, when its length is the grid's."""
    n = np.arange(len(delta))
    if grid is False:
        grid = position_grid(series, n.size - 1)
    if grid is not None:
        step, k, e = grid
        M = k.size * step
        if record is not None and len(record[0]) == M:
            d, dd = record[0][::step], record[1][::step]
        else:
            y = np.zeros((2, M // 2 + 1), complex)
            y[:, :n.size] = np.asarray(delta) * M
            y[1, :n.size] *= 1j * rate_factor * n
            d, dd = np.fft.irfft(y, M, axis=1)[:, ::step]
        return k * (d - e) + damping * dd
    angle = np.asarray(series.position_angles(), float)
    w = np.where(n == 0, 1.0, 2.0) * np.asarray(delta)
    k, e, _ = series.evaluate(angle)
    z = np.exp(1j * series.order * np.multiply.outer(angle, n))
    return k * (z @ w).real - k * e + damping * (z @ (w * (1j * rate_factor * n))).real
