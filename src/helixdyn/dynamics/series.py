"""The periodic mesh excitation k_m(θ), e_m(θ) as a truncated Fourier series over the excitation cycle.

``MeshSeries`` is the trigonometric interpolant of the LTCA's tables at one torque (flank-normal direction):
smooth, exactly periodic and adding no spectral content (a piecewise-linear interpolant adds images of every
harmonic around multiples of the table's sampling rate). The number of harmonics H is chosen from the energy of
the k_m and e_m spectra left out (``truncation_error``) or given. `helixdyn.dynamics.equations` re-exports it.

The largest and smallest mesh force are read at the LTCA positions (`MeshSeries.position_angles`), where the
series takes the LTCA's own values (to its Nyquist component): k_m and e_m jump where a tooth pair enters or
leaves contact, and between the positions the interpolant of a jump overshoots by about 9 % of it (Gibbs)
however fine the table, so a peak read between them would carry that overshoot and not converge.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

__all__ = ["MeshSeries"]

#: the response's harmonics (`MeshSeries.response_harmonics`): largest ringing of the truncated quasi-static mesh
#: force, relative to P, and the most harmonics kept, in multiples of the series' H
RESPONSE_TOLERANCE = 1e-3
RESPONSE_MOST = 4


# ---- periodic mesh excitation ---------------------------------------------------------------------------------
def _two_sided(one_sided, H):
    """Coefficients c_{-H..H} of f(θ) = Σ c_n e^{i n ν θ} from the one-sided c_0..c_H (real f)."""
    c = np.zeros(2 * H + 1, complex)
    m = min(H, len(one_sided) - 1)
    c[H:H + m + 1] = one_sided[:m + 1]
    c[H - m:H][::-1] = np.conj(one_sided[1:m + 1])
    return c


def _tail_energy(c):
    """Relative energy of the fluctuating part left out when truncating after harmonic h, for every h."""
    p = np.abs(c[1:]) ** 2
    total = p.sum()
    if total <= 0.0:
        return np.zeros(len(c))
    tail = np.concatenate([np.cumsum(p[::-1])[::-1], [0.0]])  # tail[h] = Σ_{n > h} |c_n|²
    return tail / total


@dataclass(frozen=True)
class MeshSeries:
    """Mesh stiffness k_m(θ) [N/m] and composite mesh error e_m(θ) [m] (flank normal) as Fourier series.

    ``stiffness_coefficients[n]``, ``error_coefficients[n]`` (n = 0..H) are the complex amplitudes c_n of
    f(θ) = Σ_{n=-H}^{H} c_n e^{i n ν θ}, ν = 2π/period, c_{-n} = conj(c_n).
    """

    period: float  # [rad] pinion angle of one excitation cycle
    harmonics: int  # H
    stiffness_coefficients: np.ndarray  # (H+1,) complex [N/m]
    error_coefficients: np.ndarray  # (H+1,) complex [m]
    truncation_error: dict = field(default_factory=dict)  # relative energy of the fluctuation left out
    samples: int = 0  # table points per period the series was made from (0: analytic)
    torque: float = 0.0  # output torque [N m] of the LTCA tables
    table_angle: np.ndarray | None = None  # pinion angles [rad] of the LTCA table it was made from (None: analytic)

    @property
    def order(self) -> float:
        """ν = 2π/period: the fundamental in harmonics per pinion radian."""
        return 2.0 * np.pi / self.period

    @property
    def mean_stiffness(self) -> float:
        """k̄ [N/m]: the mean of k_m(θ) over the cycle (the series' zeroth coefficient)."""
        return float(self.stiffness_coefficients[0].real)

    def stiffness_harmonics(self, H=None):
        """Two-sided c_{-H..H} of k_m [N/m] (zero beyond the series' own H)."""
        return _two_sided(self.stiffness_coefficients, self.harmonics if H is None else H)

    def error_harmonics(self, H=None):
        """Two-sided c_{-H..H} of e_m [m]."""
        return _two_sided(self.error_coefficients, self.harmonics if H is None else H)

    def evaluate(self, angle):
        """(k_m [N/m], e_m [m], de_m/dθ [m/rad]) at pinion angle(s) [rad]."""
        a = np.asarray(angle, float)
        n = np.arange(self.harmonics + 1)
        w = np.where(n == 0, 1.0, 2.0)
        ce = w * self.error_coefficients
        c = np.stack([w * self.stiffness_coefficients, ce, 1j * self.order * n * ce], axis=-1)  # (H+1, 3)
        flat = a.ravel()
        out = np.empty((flat.size, 3))
        chunk = max(1, 2**22 // n.size)  # angles per block: e^{i n ν θ} held for ~4M terms at a time
        for i in range(0, flat.size, chunk):
            out[i:i + chunk] = (np.exp(1j * self.order * np.multiply.outer(flat[i:i + chunk], n)) @ c).real
        k, e, de = (out[:, j].reshape(a.shape) for j in range(3))
        return k, e, de

    def position_angles(self) -> np.ndarray:
        """Pinion angles [rad] of the LTCA positions the series was made from (an analytic series: 2H+2 uniform
        angles). The peak mesh force is read at them (see the module doc)."""
        if self.table_angle is not None:
            return self.table_angle
        return np.arange(2 * self.harmonics + 2) * self.period / (2 * self.harmonics + 2)

    def response_harmonics(self, tolerance=RESPONSE_TOLERANCE, most=RESPONSE_MOST):
        """H of the periodic response: at least the series' own H, more where k_m ripples strongly.

        The quasi-static mesh deflection δ = P/k_m + e_m has harmonics beyond the series' H (1/k_m has all of them);
        a response cut at H then carries a mesh force k_m (δ_H − e_m) that rings about P (Gibbs), ±6 % for spur
        pairs whose k_m jumps between single and double contact. The smallest H of H_s·(1, 1.25, 1.5, 2, 2.5, 3,
        4, …) up to `most`·H_s (H_s: the series' H) at which max_θ |k_m (1/k_m − [1/k_m]_H)| ≤ `tolerance`, i.e. the
        truncated quasi-static force is within `tolerance`·P of P everywhere; `most`·H_s if none is.
        """
        h0 = int(self.harmonics)
        if h0 == 0:
            return 0
        n = 8 * most * h0
        k = self.sample(n)[0]
        coefficients = np.fft.rfft(1.0 / k)
        for factor in (1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0):
            if factor > most:
                break
            h = int(np.ceil(factor * h0))
            tail = coefficients.copy()
            tail[:h + 1] = 0.0
            if np.max(np.abs(k * np.fft.irfft(tail, n))) <= tolerance:
                return h
        return int(most * h0)

    def sample(self, n):
        """(k_m, e_m, de_m/dθ) on the uniform grid θ_j = j·period/n, j = 0..n−1 (by inverse FFT; n ≥ 2H+2)."""
        n = int(n)
        if n < 2 * self.harmonics + 2:
            return self.evaluate(np.arange(n) * self.period / n)
        h = np.arange(self.harmonics + 1)
        out = []
        for c in (self.stiffness_coefficients, self.error_coefficients,
                  1j * self.order * h * self.error_coefficients):
            y = np.zeros(n // 2 + 1, complex)
            y[:h.size] = c * n
            out.append(np.fft.irfft(y, n))
        return tuple(out)

    @classmethod
    def from_samples(cls, angle, stiffness, error, *, harmonics=None, tolerance=1e-6, torque=0.0):
        """Series from a uniform table over one cycle (the trigonometric interpolant of the table).

        Parameters
        ----------
        angle : array (N,)
            Pinion angles [rad], uniform over one cycle, end point excluded.
        stiffness, error : array (N,)
            k_m [N/m] (> 0) and e_m [m], flank-normal direction.
        harmonics : int, optional
            H. None: the smallest H for which the relative energy of the fluctuation of k_m and of e_m above
            H is ≤ ``tolerance`` (both reported in ``truncation_error``); at most (N−1)//2, the highest
            harmonic the table resolves without aliasing.
        tolerance : float
            Relative energy left out, for the automatic H.
        torque : float
            Output torque [N m] the tables belong to (carried along).

        Returns
        -------
        MeshSeries
        """
        th = np.asarray(angle, float)
        k = np.asarray(stiffness, float)
        e = np.asarray(error, float)
        N = th.size
        if N < 3 or k.shape != (N,) or e.shape != (N,):
            raise InputError("mesh excitation", f"needs ≥ 3 uniform samples of k_m and e_m per cycle, got {N}")
        if not np.all(np.isfinite(k)) or not np.all(np.isfinite(e)):
            raise InputError("mesh excitation", "k_m or e_m contains NaN (LTCA did not converge at some position)")
        if np.any(k <= 0):
            raise InputError("mesh excitation", f"k_m must be > 0 at every angle, minimum {k.min():.4g} N/m")
        step = th[1] - th[0]
        if np.max(np.abs(np.diff(th) - step)) > 1e-9 * abs(step) * N:
            raise InputError("mesh excitation", "pinion angles must be uniform")
        period = step * N
        # c_n of the trigonometric interpolant, referred to θ = 0 (the table may start elsewhere)
        Hmax = (N - 1) // 2
        n = np.arange(Hmax + 1)
        shift = np.exp(-1j * 2 * np.pi / period * n * th[0])
        ck = np.fft.rfft(k)[:Hmax + 1] / N * shift
        ce = np.fft.rfft(e)[:Hmax + 1] / N * shift
        tk, te = _tail_energy(ck), _tail_energy(ce)
        if harmonics is None:
            ok = np.flatnonzero((tk <= tolerance) & (te <= tolerance))
            H = int(ok[0]) if ok.size else Hmax
        else:
            H = int(harmonics)
            if not 0 <= H <= Hmax:
                raise InputError("harmonics", f"{H} is outside 0 .. {Hmax} (the table has {N} points per cycle)")
        return cls(float(period), H, ck[:H + 1], ce[:H + 1],
                   {"stiffness": float(tk[H]), "error": float(te[H]), "tolerance": float(tolerance),
                    "max_harmonics": Hmax}, N, float(torque), th.copy())

    @classmethod
    def from_excitation(cls, excitation, harmonics=None, tolerance=1e-6) -> MeshSeries:
        """Series from a `helixdyn.system.excitation.MeshExcitation` (LTCA tables at one torque)."""
        return cls.from_samples(excitation.pinion_angle, excitation.stiffness, excitation.error,
                                harmonics=harmonics, tolerance=tolerance, torque=excitation.torque)

    @classmethod
    def from_harmonics(cls, period, stiffness, error):
        """Analytic series from one-sided coefficient lists c_0..c_H of k_m and e_m (padded to one H)."""
        H = max(len(stiffness), len(error)) - 1
        ck = np.zeros(H + 1, complex)
        ce = np.zeros(H + 1, complex)
        ck[:len(stiffness)] = stiffness
        ce[:len(error)] = error
        return cls(float(period), H, ck, ce, {"stiffness": 0.0, "error": 0.0}, 0, 0.0)
