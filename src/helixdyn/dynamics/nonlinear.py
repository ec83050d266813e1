"""Nonlinear mesh with contact loss: the mesh force from the LTCA's force–approach relation, integrated in time.

The force law itself lives in `mesh_force`; the up/down sweep driver over torques and the Dataset in
`nonlinear_sweep`.

**Mesh force.** The force–approach relation W_e(θ, δ) of the LTCA, with contact loss, is `mesh_force.MeshForceTable`
(see that module). The mesh damping acts only while the teeth touch.

**Structure.** The linear part M q'' + (C + Ω G) q' + K_s q = F − V W is reduced to the flexible modes of
(K̄, M) up to ``cutoff_Hz`` plus the static deflection shapes K̄⁺V and K̄⁺F (M-orthogonalised), a Galerkin
projection of the free-DOF matrices; rigid modes carry no mesh deflection and no work and are left out.

**Time integration.** Newmark average acceleration with the *whole* mesh force on the right-hand side: the
effective matrix a₀M + γ/(βΔt) C + K_s is constant at a speed and inverted once; the state after a step is an
affine map of the previous state plus a multiple of the single unknown W_{n+1} (the rank-one structure), so
each step is one product of an m × 2m matrix (m reduced coordinates) and a scalar Newton iteration on δ_{n+1}
(`nonlinear_step`; compiled with numba where installed, `nonlinear_compiled`):

    δ = δ_y − s_q W(δ, δ̇(δ)),   δ̇ = δ̇_y − s_v W,

monotone in δ (W_e non-decreasing), piecewise linear on the δ grid, solved by Newton with bisection safeguard.

**Sweeps.** Up and down in speed, each speed starting from the state reached at the previous one, integrated
whole excitation periods until the period-to-period change of δ is below ``tolerance`` (relative to its
peak-to-peak), then one period is recorded. Coexisting periodic branches (contact loss softens the mesh: the
jump phenomenon of Kahraman & Singh 1990, Blankenship & Kahraman 1995) show as different up- and down-sweep
responses over a band of speeds.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..errors import InputError
from ..threads import single_blas_thread
from .mesh_force import MeshForceTable
from .nonlinear_step import mesh_law, period_kernel, step_map

__all__ = ["ReducedSystem", "reduce_system", "sweep_direction", "integrate_speed", "repeat_period", "coarse_reduced",
           "STEPS_PER_MESH"]

STEPS_PER_MESH = 128  # time steps per mesh period
CUTOFF_HZ = 25000.0  # highest natural frequency kept in the reduced structure


@dataclass
class ReducedSystem:
    """Galerkin-reduced structure without the mesh, for one operating torque (plain arrays)."""

    torque: float
    K: np.ndarray  # Φᵀ K_s Φ
    M: np.ndarray  # Φᵀ M Φ
    C0: np.ndarray  # Φᵀ C Φ at zero speed (no mesh damping)
    G: np.ndarray  # Φᵀ G Φ per unit pinion speed
    V: np.ndarray  # Φᵀ V
    F: np.ndarray  # Φᵀ F
    out: np.ndarray  # (n_bearing*3, m) rows of Φ at the bearing-node x, y, z
    mesh_damping: float  # c_m [N s/m]
    error: np.ndarray  # (N,) e_m(θ_i) at the step angles [m] (LCME at this torque)
    k_linear: np.ndarray  # (N,) k_m(θ_i) [N/m] of the linear model (for the linear-law check)
    start: np.ndarray  # reduced static displacement at θ = 0 under the linear mesh
    static_force: float  # P [N]
    period: float  # [rad] one excitation cycle
    modes: int
    cutoff_Hz: float


def reduce_system(op, steps_per_period, cutoff_Hz=CUTOFF_HZ) -> ReducedSystem:
    """`ReducedSystem` from an `run.operating_point` result (``system``, ``model``)."""
    with single_blas_thread():  # a dense ~200-DOF eigenproblem: a second BLAS thread made it ~20x slower under load
        return _reduce(op, steps_per_period, cutoff_Hz)


def _reduce(op, steps_per_period, cutoff_Hz):
    from .outputs import motion_nodes, static_mesh_force
    s = op["system"]
    model = op["model"]
    M = s.M.toarray()
    Kbar = s.K_mean.toarray()
    w2, X = sla.eigh(Kbar, M)
    scale = max(abs(w2).max(), 1.0)
    flexible = w2 > 1e-10 * scale
    keep = flexible & (w2 <= (2 * np.pi * cutoff_Hz) ** 2)
    Phi = X[:, keep]
    static = s.gauged_solver()
    extra = [static.solve(s.V), static.solve(s.load)]
    for x in extra:  # M-orthogonal to the kept modes and to each other, mass-normalised
        x = x - Phi @ (Phi.T @ (M @ x))
        nrm = math.sqrt(max(float(x @ M @ x), 0.0))
        if nrm > 1e-12 * math.sqrt(max(float(extra[0] @ M @ extra[0]), 1e-300)):
            Phi = np.column_stack([Phi, x / nrm])
    C0 = (s.C - s.speed * s.G).toarray() if s.G is not None else s.C.toarray()
    G = s.G.toarray() if s.G is not None else np.zeros_like(M)
    free_index = -np.ones(model.n_dof, int)
    free_index[np.flatnonzero(model.free)] = np.arange(int(model.free.sum()))
    nodes = [nm for nm, role in motion_nodes(model) if role.startswith("bearing")]
    rows = np.array([free_index[model.dof(nm, d)] for nm in nodes for d in ("x", "y", "z")], int)
    N = int(steps_per_period)
    th = np.arange(N) * (s.mesh.period / N)
    k, e, _ = s.mesh.evaluate(th)
    Kr = Phi.T @ s.K_structure.toarray() @ Phi
    Vr = Phi.T @ s.V
    Fr = Phi.T @ s.load
    q0 = np.linalg.solve(Kr + k[0] * np.outer(Vr, Vr), Fr + Vr * (k[0] * e[0]))
    return ReducedSystem(float(s.torque), Kr, Phi.T @ M @ Phi, Phi.T @ C0 @ Phi, Phi.T @ G @ Phi, Vr, Fr,
                         Phi[rows], float(s.mesh_damping), e, k, q0,
                         static_mesh_force(model, s.torque), float(s.mesh.period), int(Phi.shape[1]),
                         float(cutoff_Hz))


NL_QUANTITIES = ("rms_dte", "peak_to_peak_dte", "mean_dte", "dynamic_factor", "max_mesh_force", "min_mesh_force",
                 "mesh_force_rms", "separation_fraction", "periods", "converged", "response_periods")
SUBHARMONICS = 4  # longest response period looked for, in excitation periods
CONTRACTION_MAX = 0.999  # largest contraction per period the periodicity estimate trusts
SUBHARMONIC_SPREAD = 100.0  # a subharmonic differs from period to period by at least this × the tolerance
COARSE_PERIODS = 100  # periods at most for a coarse solution of the error estimate (it starts on the run's orbit)


def repeat_period(history, tolerance, most=SUBHARMONICS):
    """The smallest k ≤ ``most`` after which the last excitation periods of δ repeat, 0 when none does yet.

    ``history`` holds one row of δ per period, oldest first. A repeat after k periods is judged by the distance
    to the periodic limit of the k-period map, not by the last change alone: with c_k = max|δ_n − δ_{n−k}| / p-p δ
    and μ the contraction of that map estimated from its last two steps (projection of δ_n − δ_{n−k} on
    δ_{n−k} − δ_{n−2k}), the remaining distance is c_k |μ| / (1 − μ) (a geometric tail), which must be below
    ``tolerance``. A transient that flips sign every period (multiplier μ ≈ −1) nearly repeats after two periods,
    c₂ ≈ (1 − μ²) c₁, and the last-change test took it for a period-2 response; here its two-period map contracts
    by μ² ≈ 1 and its distance is that of the one-period map. Besides, a subharmonic k is accepted only where the
    response visibly differs from period to period over every divisor d of k, c_d ≥ `SUBHARMONIC_SPREAD` ×
    ``tolerance``; otherwise the integration goes on (0), because a period-1 response whose transient is nearly
    gone can pass a k-period test first by chance (the contraction estimate is noisy). Needs 2k + 1 periods for a
    given k (tests/sweep/test_sweep_periods.py).
    """
    h = np.asarray(history, float)
    ptp = max(float(np.ptp(h[-1])), 1e-300)
    change = {}
    for k in range(1, int(most) + 1):
        if h.shape[0] < 2 * k + 1:
            break
        d1 = h[-1] - h[-1 - k]
        d0 = h[-1 - k] - h[-1 - 2 * k]
        change[k] = c = float(np.max(np.abs(d1))) / ptp
        if c >= tolerance:
            continue
        den = float(d0 @ d0)
        mu = min(float(d1 @ d0) / den, CONTRACTION_MAX) if den > 0 else 0.0
        if c * abs(mu) / (1.0 - mu) < tolerance:
            if all(change[d] >= SUBHARMONIC_SPREAD * tolerance for d in range(1, k) if k % d == 0):
                return k
            return 0
    return 0


def _mesh_law(red, table, linear):
    """The `nonlinear_step.MeshLaw` of a run: the force table, or with ``linear`` the linear law per step."""
    if linear == "tangent":
        kt, et = table.tangent(red.torque)
        return mesh_law(k=kt, e=et)
    if linear:
        return mesh_law(k=red.k_linear, e=red.error)
    if table.steps != red.error.size:
        raise InputError("steps_per_mesh", "the force table and the reduced system use different step grids")
    return mesh_law(table)


def integrate_speed(red, law, x, W, rpm, *, tolerance=1e-4, min_periods=3, max_periods=300, kernel=None):
    """Whole excitation periods at one speed from the state ``x`` (and last mesh force ``W``) until δ repeats
    (`repeat_period`), at most ``max_periods``. Returns (statistics of `NL_QUANTITIES` over the repeating periods
    — over the last 2·SUBHARMONICS + 1 periods when the response did not become periodic —, end state, last W,
    acceleration RMS (n_b, 3), (δ, W) of the last period)."""
    N = red.error.size
    m = red.K.shape[0]
    keep = 2 * SUBHARMONICS + 1
    dbuf, wbuf = np.empty((keep, N)), np.empty((keep, N))
    tbuf, abuf = np.empty((keep, N), bool), np.empty((keep, N, m))
    s = step_map(red, rpm * 2 * np.pi / 60, N)
    run = kernel or period_kernel(max_periods * N)
    x = np.array(x, float)  # the caller's state is left as it was
    W = float(W)
    c_m = float(red.mesh_damping)
    periods, repeat = 0, 0
    while periods < max_periods:
        slot = periods % keep
        W, x = run(s, c_m, law, x, W, dbuf[slot], wbuf[slot], tbuf[slot], abuf[slot])
        periods += 1
        if periods >= min_periods:
            order = [(slot - i) % keep for i in range(min(periods, keep))][::-1]
            repeat = repeat_period(dbuf[order], tolerance)
            if repeat:
                break
    n = repeat or min(periods, keep)  # not periodic: the statistics of the last 2·SUBHARMONICS + 1 periods
    last = [(slot - i) % keep for i in range(n)][::-1]
    deltas, forces, touch = dbuf[last].ravel(), wbuf[last].ravel(), tbuf[last].ravel()
    a_out = abuf[last].reshape(-1, m) @ red.out.T
    stats = {"rms_dte": float(np.std(deltas)), "peak_to_peak_dte": float(np.ptp(deltas)),
             "mean_dte": float(deltas.mean()), "max_mesh_force": float(forces.max()),
             "min_mesh_force": float(forces.min()), "dynamic_factor": float(forces.max() / red.static_force),
             "mesh_force_rms": float(np.std(forces)), "separation_fraction": float(np.mean(~touch)),
             "periods": periods, "converged": float(repeat > 0), "response_periods": repeat}
    acc = np.sqrt(np.mean((a_out - a_out.mean(0)) ** 2, axis=0)).reshape(-1, 3)
    return stats, x, W, acc, (deltas[-N:].copy(), forces[-N:].copy())


def initial_state(red):
    """The reduced static state at θ = 0 under the linear mesh (q, v = 0, a), the start of a sweep."""
    m = red.K.shape[0]
    q = red.start.copy()
    x = np.concatenate([q, np.zeros(m), np.zeros(m)])
    x[2 * m:] = np.linalg.solve(red.M, red.F - red.K @ q - red.V * (red.k_linear[0] * (red.V @ q - red.error[0])))
    return x


def sweep_direction(red: ReducedSystem, table: MeshForceTable | None, speeds_rpm, *, tolerance=1e-4,
                    min_periods=3, max_periods=300, linear=False, record=(), coarse=()):
    """Steady states at ``speeds_rpm`` in the order given, each starting from the previous speed's end state.

    Parameters
    ----------
    red : ReducedSystem
    table : MeshForceTable
        W_e(θ, δ) on the same step angles (ignored with ``linear``).
    speeds_rpm : sequence of float
        Pinion speeds [r/min] in sweep order (ascending: up-sweep; descending: down-sweep).
    tolerance : float
        Distance to the periodic limit of δ, relative to its peak-to-peak, that counts as periodic after
        k = 1..SUBHARMONICS excitation periods (`repeat_period`; k > 1: a subharmonic response, typical with
        contact loss; ``response_periods`` = k, 0 when not periodic within ``max_periods``: the statistics are
        then those of the last period).
    min_periods, max_periods : int
        Periods integrated per speed at least / at most (not converged: ``converged`` = 0).
    linear : bool or "tangent"
        Use the linear mesh k_m(θ)(δ − e_m) + c_m δ̇ instead (True: the paper's k_m, e_m, the check
        against the harmonic balance; "tangent": the table's own linearisation at the static load,
        `MeshForceTable.tangent`).
    record : sequence of float
        Speeds whose last period (δ, W) is returned.
    coarse : sequence of (ReducedSystem, MeshForceTable)
        The error estimate's coarse solutions (`accuracy`; half the steps, on the same reduced basis): at every
        speed each is integrated from the state the run reached there, so that it stays on the same branch (at
        most `COARSE_PERIODS`; NaN where the run or the coarse solution is not periodic).

    Returns
    -------
    dict
        arrays of `NL_QUANTITIES` per speed, ``bearing_acceleration_rms`` (n_speed, n_bearing, 3), ``records``,
        and ``coarse``: the same statistics of each coarse solution.
    """
    speeds = np.asarray(speeds_rpm, float)
    out = {k: np.empty(speeds.size) for k in NL_QUANTITIES}
    acc_rms = np.empty((speeds.size, red.out.shape[0] // 3, 3))
    coarse_out = [{k: np.empty(speeds.size) for k in NL_QUANTITIES} | {"bearing_acceleration_rms": acc_rms.copy()}
                  for _ in coarse]
    records = {}
    rec_set = set(float(x) for x in record)
    law = _mesh_law(red, table, linear)
    laws = [_mesh_law(r, t, linear) for r, t in coarse]
    x, W = initial_state(red), float(red.static_force)
    kernel = period_kernel(speeds.size * (1 + len(coarse)) * min_periods * red.error.size)
    kw = {"tolerance": tolerance, "min_periods": min_periods, "max_periods": max_periods, "kernel": kernel}
    with single_blas_thread():
        for si, rpm in enumerate(speeds):
            stats, x, W, acc_rms[si], last = integrate_speed(red, law, x, W, rpm, **kw)
            for k in NL_QUANTITIES:
                out[k][si] = stats[k]
            for (r, _), claw, co in zip(coarse, laws, coarse_out):
                if not stats["converged"]:  # a response that does not repeat has no discretisation estimate
                    for k in NL_QUANTITIES:
                        co[k][si] = np.nan
                    co["bearing_acceleration_rms"][si] = np.nan
                    continue
                cs, _, _, co["bearing_acceleration_rms"][si], _ = integrate_speed(
                    r, claw, x.copy(), W, rpm, **dict(kw, max_periods=min(max_periods, COARSE_PERIODS)))
                for k in NL_QUANTITIES:
                    co[k][si] = cs[k] if cs["converged"] else np.nan
            if float(rpm) in rec_set:
                records[float(rpm)] = last
    out["bearing_acceleration_rms"] = acc_rms
    out["records"] = records
    out["coarse"] = coarse_out
    return out


def coarse_reduced(red, op, steps_per_period):
    """The `ReducedSystem` ``red`` (same reduced basis, so that states carry over) with the mesh of another
    operating point ``op`` (a coarse excitation, `coarse.coarse_points`) at ``steps_per_period`` steps."""
    import dataclasses
    s = op["system"]
    th = np.arange(int(steps_per_period)) * (s.mesh.period / int(steps_per_period))
    k, e, _ = s.mesh.evaluate(th)
    return dataclasses.replace(red, error=e, k_linear=k, mesh_damping=float(s.mesh_damping))
