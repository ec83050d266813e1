"""Small analytic systems for the solver tests, built directly from matrices (no FE model)."""
import numpy as np
import scipy.sparse as sp

from helixdyn.dynamics.equations import DynamicSystem
from helixdyn.dynamics.series import MeshSeries

# two rigid gears on the mesh spring: polar inertias [kg m²], base radii [m]
I1, I2, R1, R2 = 0.02, 0.08, 0.05, 0.10
ME = I1 * I2 / (I1 * R2**2 + I2 * R1**2)  # equivalent mass along the mesh coordinate = 4 kg


def two_gears(k=1e8, zeta=0.05, error=1e-6, speed=400.0, period=2 * np.pi / 20, mean_force=1000.0, series=None):
    """δ = r1 θ1 + r2 θ2 with constant k and e(θ) = error · sin(2π θ / period); balanced torques T1 = r1 W0,
    T2 = r2 W0 (static mesh force W0 = ``mean_force``). Free rigid rotation of the pair."""
    c = 2 * zeta * np.sqrt(k * ME)
    if series is None:
        series = MeshSeries.from_harmonics(period, [k], [0.0, -0.5j * error])
    M = sp.diags([I1, I2])
    Z = sp.csr_matrix((2, 2))
    return DynamicSystem(M, Z, Z, np.array([R1, R2]), c, np.array([R1, R2]) * mean_force, series, speed)


def frf(k, c, omega):
    """δ/e of m_e δ'' + c δ' + k δ = k e at angular frequency ω (closed form; the mesh force W = k (δ − e) + c δ',
    damping on the motion only, paper Eq. 7)."""
    return k / (k - ME * omega**2 + 1j * c * omega)


def mathieu(k=1e6, mass=1.0, modulation=0.1, damping=0.0, speed=1.0):
    """m x'' + c x' + k (1 + μ cos ω t) x = 0 with ω = speed (period 2π of 'pinion angle')."""
    series = MeshSeries.from_harmonics(2 * np.pi, [k, 0.5 * k * modulation], [0.0])
    one = sp.csr_matrix(np.array([[mass]]))
    return DynamicSystem(one, sp.csr_matrix(np.array([[damping]])), sp.csr_matrix((1, 1)), np.array([1.0]), 0.0,
                         np.zeros(1), series, speed)
