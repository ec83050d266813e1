"""The time steps of the nonlinear mesh's integration (`nonlinear`): one excitation period per call.

**The step.** Newmark average acceleration (β = 1/4, γ = 1/2, step h, a₀ = 4/h², a₂ = 4/h) on the reduced
structure M q'' + C q' + K q = F − V W with the whole mesh force W_{n+1} on the right-hand side. With
K̂ = a₀M + (2/h)C + K (constant at a speed, inverted once) the new displacement is

    q₁ = A [u; u₂] + K̂⁻¹F − z W,   u = a₀q + a₂v + a,   u₂ = (2/h)q + v,   A = K̂⁻¹[M  C],   z = K̂⁻¹V,

and a₁ = a₀(q₁ − q) − a₂v − a,  v₁ = v + (h/2)(a + a₁). So the state [q, v, a] after a step is the state
without mesh force ("y") plus W_{n+1} times a fixed direction, and the mesh deflection δ = Vᵀq₁ and its rate
are δ = δ_y − s_q W, δ̇ = δ̇_y − s_v W (s_q = Vᵀz, s_v = (h/2)a₀s_q): a scalar equation for W
(`mesh_equation.solve_mesh`).
A step costs one product of the m × 2m matrix A (m reduced coordinates) and a few vectors of m.

**The loop.** `period_kernel` gives the loop over one period's steps compiled with numba
(`nonlinear_compiled.run_period`, the ``fast`` extra) when numba is installed and the run is long enough to
repay loading it (`COMPILED_MIN_STEPS`, or numba already loaded in this process); otherwise `run_period`, the
same step one numpy step at a time, written as one affine map of the state (`affine_map`: a (3m + 2) × 3m
product, but the fewest interpreter calls a step). Both agree to round-off (tests/sweep/test_sweep_nonlinear_loop.py).
``HELIXDYN_NONLINEAR_LOOP`` = ``auto`` / ``numpy`` / ``compiled`` chooses.
"""
from __future__ import annotations

import functools
import sys
from dataclasses import dataclass

import numpy as np

from ..kernel_choice import choose_kernel
from .mesh_equation import solve_mesh

__all__ = ["StepMap", "MeshLaw", "step_map", "mesh_law", "run_period", "affine_map", "period_kernel",
           "COMPILED_MIN_STEPS"]

#: steps from which the compiled loop is used when numba is not loaded yet: loading it costs ~0.5-1 s, which an
#: interpreted step (~15-25 µs) repays after some 30,000-60,000 steps
COMPILED_MIN_STEPS = 50_000


@dataclass
class StepMap:
    """One speed's Newmark step (see the module doc): A^T (2m, m), K̂⁻¹F, z = K̂⁻¹V, V, and the scalars."""

    At: np.ndarray  # (2m, m) transpose of A = K̂⁻¹[M C], C-contiguous: the step's product runs down its rows
    qF: np.ndarray  # (m,) K̂⁻¹F
    z: np.ndarray  # (m,) K̂⁻¹V
    V: np.ndarray  # (m,) reduced mesh direction
    a0: float  # 4/h² [1/s²]
    a2: float  # 4/h [1/s]
    c2: float  # 2/h [1/s]
    half_h: float  # h/2 [s]
    sq: float  # Vᵀz: δ = δ_y − s_q W [m/N]
    sv: float  # (h/2) a₀ s_q: δ̇ = δ̇_y − s_v W [m/(N s)]

    @functools.cached_property
    def affine(self):
        """`affine_map` of this step (built once, for the interpreted loop)."""
        return affine_map(self)


@dataclass
class MeshLaw:
    """The mesh force law of a run at the step angles: the force table's arrays (``start`` .. ``end_slope``,
    empty for a linear law) or a linear law's (k, e) per step (``k``, ``e``, empty for the table), and the
    same as Python lists for the interpreted step."""

    start: np.ndarray  # (N,) δ at first contact [m]
    step: np.ndarray  # (N,) δ grid spacing [m]
    force: np.ndarray  # (N, GRID) W_e on the grid [N]
    end_slope: np.ndarray  # (N,) dW/dδ beyond the grid [N/m]
    k: np.ndarray  # (N,) linear law's stiffness [N/m]
    e: np.ndarray  # (N,) linear law's error [m]

    @property
    def linear(self) -> bool:
        """Whether the law is linear (k, e given) rather than the force table."""
        return self.k.size > 0

    @functools.cached_property
    def lists(self):
        """(start, step, force, end_slope, k, e) as lists: `solve_mesh`'s operands for the interpreted step."""
        return tuple(a.tolist() for a in (self.start, self.step, self.force, self.end_slope, self.k, self.e))


def step_map(red, omega, N) -> StepMap:
    """The `StepMap` of the reduced system ``red`` at pinion speed ``omega`` [rad/s], ``N`` steps per period."""
    V = red.V
    h = red.period / omega / N
    a0, a2 = 4.0 / h ** 2, 4.0 / h
    C = red.C0 + omega * red.G
    Kinv = np.linalg.inv(a0 * red.M + (2.0 / h) * C + red.K)
    At = np.ascontiguousarray(np.hstack([Kinv @ red.M, Kinv @ C]).T)
    z, qF = Kinv @ V, Kinv @ red.F
    sq = float(V @ z)
    return StepMap(At, np.ascontiguousarray(qF), np.ascontiguousarray(z), np.ascontiguousarray(V, float), a0, a2,
                   2.0 / h, 0.5 * h, sq, float(0.5 * h * a0 * sq))


def mesh_law(table=None, k=None, e=None) -> MeshLaw:
    """The `MeshLaw` of a force table (`mesh_force.MeshForceTable`) or of a linear law k (δ − e) per step."""
    empty = np.empty(0)
    if table is not None:
        return MeshLaw(*(np.ascontiguousarray(a, float) for a in (table.start, table.step, table.force,
                                                                   table.end_slope)), empty, empty)
    return MeshLaw(empty, empty, np.empty((0, 0)), empty, np.ascontiguousarray(k, float),
                   np.ascontiguousarray(e, float))


def affine_map(s: StepMap):
    """The step of `StepMap` ``s`` as one affine map, the interpreted step's form (a few numpy calls a step):
    (P, p, w) with [q₁; v₁; a₁; δ_y; δ̇_y] = P x + p for the state x = [q, v, a] without mesh force, and the
    new state y[:3m] + w W."""
    m = s.qF.size
    A1, A2 = s.At[:m].T, s.At[m:].T  # K̂⁻¹M, K̂⁻¹C
    I, Z = np.eye(m), np.zeros((m, m))
    P = np.zeros((3 * m + 2, 3 * m))
    P[:m] = np.hstack([s.a0 * A1 + s.c2 * A2, s.a2 * A1 + A2, A1])
    Pa = s.a0 * (P[:m] - np.hstack([I, Z, Z])) - np.hstack([Z, s.a2 * I, I])
    P[2 * m:3 * m] = Pa
    P[m:2 * m] = np.hstack([Z, I, s.half_h * I]) + s.half_h * Pa
    p = np.zeros(3 * m + 2)
    p[:m], p[2 * m:3 * m], p[m:2 * m] = s.qF, s.a0 * s.qF, s.half_h * s.a0 * s.qF
    w = np.zeros(3 * m)
    w[:m], w[2 * m:], w[m:2 * m] = -s.z, -s.a0 * s.z, -s.half_h * s.a0 * s.z
    P[3 * m], P[3 * m + 1] = s.V @ P[:m], s.V @ P[m:2 * m]
    p[3 * m], p[3 * m + 1] = s.V @ p[:m], s.V @ p[m:2 * m]
    return P, p, w


def run_period(s: StepMap, c, law, x, W, deltas, forces, touch, accel):
    """One period of steps (``deltas.size``) from the state ``x`` = [q, v, a] (updated in place) and the last
    mesh force ``W``, interpreted on `affine_map`; ``law`` = `MeshLaw.lists`. Step j's results go to index
    (j + 1) mod N: δ, W, in contact and a. Returns the last W."""
    N = deltas.size
    m = s.qF.size
    P, p, w = s.affine
    for j in range(N):
        j1 = (j + 1) % N
        y = P @ x
        y += p
        d, W, t = solve_mesh(j1, float(y[3 * m]), float(y[3 * m + 1]), s.sq, s.sv, c, *law, W)
        x = y[:3 * m] + w * W
        deltas[j1], forces[j1], touch[j1], accel[j1] = d, W, t, x[2 * m:]
    return W, x


def period_kernel(total_steps: int):
    """A function ``(s, c, law, x, W, deltas, forces, touch, accel) -> (W, x)`` for one period (the last mesh
    force and the end state; the compiled loop updates ``x`` in place): the compiled loop
    (`nonlinear_compiled.run_period`, ``law`` a `MeshLaw`) or `run_period` with the law's lists (see the module
    doc); ``total_steps``: about how many steps the run will take."""
    def load():
        from .nonlinear_compiled import run_period as compiled

        def run(s, c, law, x, W, deltas, forces, touch, accel):
            W = compiled(s.At, s.qF, s.z, s.V, s.a0, s.a2, s.c2, s.half_h, s.sq, s.sv, c, law.start, law.step,
                         law.force, law.end_slope, law.k, law.e, x, W, deltas, forces, touch, accel)
            return W, x
        return run

    kernel = choose_kernel("HELIXDYN_NONLINEAR_LOOP", total_steps >= COMPILED_MIN_STEPS or "numba" in sys.modules,
                           load)
    if kernel is not None:
        return kernel

    def interpreted(s, c, law, x, W, deltas, forces, touch, accel):
        return run_period(s, c, law.lists, x, W, deltas, forces, touch, accel)
    return interpreted
