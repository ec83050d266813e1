"""Rolling-bearing load–deflection against published values typed in here (not taken from the code).

* Palmgren's line-contact deflection of a roller, δ = 3.84·10⁻⁵ Q^0.9 / l^0.8 (δ in mm, Q in N, l the effective
  roller length in mm; Harris & Kotzalas, Rolling Bearing Analysis, ch. 6), i.e. Q = K_n δ^(10/9). For l = 10 mm:
  K_n = (10³ l^0.8 / 3.84·10⁻⁵)^(10/9) = 1.34438·10⁹ N/m^(10/9), and Q = 1731.76 N at δ = 5 µm, 3740.81 N at
  10 µm (hand values).
* Stribeck's radial load integral of a bearing without clearance, half the rollers loaded (ε = 0.5):
  F_r = Z Q_max J_r with J_r = (1/2π) ∫ cos^(n+1) ψ dψ over |ψ| < π/2 = Γ(n/2 + 1) / (2√π Γ(n/2 + 3/2)):
  0.2288 for a ball (n = 3/2, Harris's Table 7.1; Stribeck's Z Q_max / F_r = 4.37) and 0.2448 for a roller
  (n = 10/9; Harris tabulates 0.2453 for n = 1.1).
"""
import pytest

from helixdyn.system.bearing import RollingBearing

PALMGREN_K = 1.34438e9  # N/m^(10/9), l = 10 mm


@pytest.mark.parametrize(("deflection", "load"), [(5e-6, 1731.76), (10e-6, 3740.81)])
def test_roller_follows_palmgren(deflection, load):
    one = RollingBearing("roller", 1, 0.05, PALMGREN_K)  # one roller at ψ = 0, loaded along x
    assert one.force([deflection, 0, 0, 0, 0, 0])[0] == pytest.approx(load, rel=2e-5)
    assert one.force([-deflection, 0, 0, 0, 0, 0])[0] == 0.0  # a roller does not pull


@pytest.mark.parametrize(("kind", "j_r"), [("ball", 0.2288), ("roller", 0.2448)])
def test_radial_load_follows_stribeck(kind, j_r):
    z, k, delta = 400, 1e10, 4e-6
    b = RollingBearing(kind, z, 0.05, k, 0.0, 0.0, 1e-3 if kind == "ball" else 0.0)
    f = b.force([delta, 0, 0, 0, 0, 0])
    # Q_max: the element at ψ = 0 takes the whole radial deflection (a ball's A₀ + δ along its contact line)
    q_max = k * delta ** (1.5 if kind == "ball" else 10 / 9)
    assert f[0] / (z * q_max) == pytest.approx(j_r, rel=1e-3)
    assert abs(f[1]) < 1e-9 * f[0]


def test_radial_clearance_is_taken_up_before_a_roller_carries():
    """With a radial clearance r_L the roller deflects by δ − r_L: no load up to the clearance, then Palmgren's."""
    clearance = 20e-6
    one = RollingBearing("roller", 1, 0.05, PALMGREN_K, 0.0, clearance)
    assert one.force([0.9 * clearance, 0, 0, 0, 0, 0])[0] == 0.0
    assert one.force([clearance + 5e-6, 0, 0, 0, 0, 0])[0] == pytest.approx(1731.76, rel=2e-5)
