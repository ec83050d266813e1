"""MeshSeries: the Fourier (trigonometric) interpolant of the LTCA cycle, automatic H, no spurious content."""
import numpy as np
import pytest

from helixdyn.dynamics.series import MeshSeries
from helixdyn.errors import InputError


def table(N=64, start=0.013):
    period = 2 * np.pi / 10
    th = start + np.arange(N) * period / N
    nu = 2 * np.pi / period
    k = 9e8 * (1 + 0.08 * np.cos(nu * th) + 0.02 * np.sin(3 * nu * th) + 1e-3 * np.cos(7 * nu * th))
    e = 2e-6 * np.sin(nu * th + 0.3) + 0.3e-6 * np.cos(2 * nu * th)
    return th, k, e, period


def test_series_reproduces_the_table_and_its_derivative():
    th, k, e, period = table()
    s = MeshSeries.from_samples(th, k, e, harmonics=31)
    kk, ee, de = s.evaluate(th)
    assert s.period == pytest.approx(period)
    assert np.max(np.abs(kk - k)) / 9e8 < 1e-13 and np.max(np.abs(ee - e)) / 2e-6 < 1e-12
    # band-limited input: the series is the function itself between the samples, derivative included
    x = np.linspace(0, 3 * period, 301)
    nu = 2 * np.pi / period
    exact_de = 2e-6 * nu * np.cos(nu * x + 0.3) - 0.6e-6 * nu * np.sin(2 * nu * x)
    assert np.max(np.abs(s.evaluate(x)[2] - exact_de)) / (2e-6 * nu) < 1e-11
    assert np.allclose(s.evaluate(x + period)[0], s.evaluate(x)[0], rtol=1e-13)  # periodic


def test_automatic_harmonics_and_reported_truncation():
    th, k, e, _ = table()
    s = MeshSeries.from_samples(th, k, e, tolerance=1e-6)
    # the 7th harmonic holds 1e-6 / (0.08² + 0.02² + 1e-6) = 1.5e-4 of the k fluctuation energy: H = 7
    assert s.harmonics == 7
    assert s.truncation_error["stiffness"] < 1e-25 and s.truncation_error["error"] < 1e-25
    s3 = MeshSeries.from_samples(th, k, e, tolerance=1e-3)
    assert s3.harmonics == 3
    left = 1e-6 / (0.08**2 + 0.02**2 + 1e-6)  # relative energy of the dropped 7th harmonic
    assert s3.truncation_error["stiffness"] == pytest.approx(left, rel=1e-9)
    with pytest.raises(InputError, match="harmonics"):
        MeshSeries.from_samples(th, k, e, harmonics=40)


def test_linear_interpolation_pollutes_the_spectrum_the_series_does_not():
    """Resampling the cycle finely (as a time integrator does): the piecewise-linear interpolant puts images
    of the mesh harmonics around multiples of the table rate (N ± n); the series has none."""
    from helixdyn.system.excitation import MeshExcitation
    th, k, e, period = table(N=32, start=0.0)
    ex = MeshExcitation(th, k, e, 1000.0)
    s = MeshSeries.from_excitation(ex)
    fine = np.arange(32 * 16) * period / (32 * 16)
    lin = np.abs(np.fft.rfft(ex.at(fine)[0])) / fine.size
    fou = np.abs(np.fft.rfft(s.evaluate(fine)[0])) / fine.size
    # above the table's Nyquist harmonic (16): spurious lines of the linear interpolant, nothing in the series
    spurious_lin = lin[17:].max() / 9e8
    spurious_fou = fou[17:].max() / 9e8
    # images of the 1st and 3rd harmonics at 32 − 1 and 32 − 3: c_n sinc²((32 − n)/32)
    assert lin[31] / 9e8 == pytest.approx(0.04 * np.sinc(31 / 32) ** 2, rel=0.02)
    assert lin[29] / 9e8 == pytest.approx(0.01 * np.sinc(29 / 32) ** 2, rel=0.02)
    assert spurious_lin > 1e-4
    assert spurious_fou < 1e-14
    # and inside the band the linear interpolant attenuates the harmonics (sinc²), the series is exact
    assert lin[3] / 9e8 == pytest.approx(0.01 * np.sinc(3 / 32) ** 2, rel=1e-3)
    assert fou[3] / 9e8 == pytest.approx(0.01, rel=1e-12)


def test_response_harmonics_closed_form():
    """k = k0 (1 + a cos νθ): 1/k = (1/k0)(1/√(1−a²)) [1 + 2 Σ (−r)^n cos nνθ], r = (1 − √(1−a²))/a, so the ringing
    of the truncated quasi-static force, max |k (1/k − [1/k]_H)|, is known in closed form (largest at νθ = 0 or
    π). The response keeps the first candidate H (series H × 1, 1.25, 1.5, 2, ...) whose ringing is ≤ 1e-3."""
    period = 2 * np.pi / 10
    th = np.arange(64) * period / 64

    def ringing(a, H):
        r = (1 - np.sqrt(1 - a * a)) / a
        scale = 2 * r ** (H + 1) / np.sqrt(1 - a * a)
        return max((1 + a) * scale / (1 + r), (1 - a) * scale / (1 - r))

    strong = MeshSeries.from_samples(th, 9e8 * (1 + 0.6 * np.cos(10 * th)), 0 * th, harmonics=4)
    assert ringing(0.6, 6) > 1e-3 >= ringing(0.6, 8)  # candidates 4, 5, 6, 8: the answer is 8
    assert strong.response_harmonics() == 8
    mild = MeshSeries.from_samples(th, 9e8 * (1 + 0.05 * np.cos(10 * th)), 0 * th, harmonics=4)
    assert ringing(0.05, 4) < 1e-3 and mild.response_harmonics() == 4
    assert strong.response_harmonics(tolerance=1e-30) == 16  # capped at 4 × the series' H
