"""Contact solver for one engagement position (paper Eq. 1).

Find loads F ≥ 0, gaps d ≥ 0 with F·d = 0, ΣF = P and the rigid approach ξ such that

    λ F + u(F) + ε − ξ = d,

λ the global flexibility (symmetric positive definite), u the local contact approach (increasing in F),
ε the initial separation. This is the KKT system of the convex problem
min ½FᵀλF + Σ U_i(F_i) + εᵀF subject to F ≥ 0, ΣF = P (U_i' = u_i), so the solution is unique. It is solved by
a primal–dual active-set (semismooth Newton) iteration: the active set is {i : F_i − c d_i > 0}; on it the
equalities are linearised in u and solved with a Cholesky factorisation (bordered by ΣF = P). It stops when the
load update is below ``tolerance`` × P (a point whose membership of the active set changes then carries less than
that), when the active set cycles at round-off level, or, in the quadratic Newton regime, when the next update
predicted from the last two is below 1e-3 × the tolerance (`_converged`).
The solver is written for many small problems (tens to hundreds of points): few numpy calls per iteration, one
LAPACK call per factorisation; callers that solve many of them wrap the loop in `helixdyn.threads.single_blas_thread`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg.lapack import dposv, dpotrs

from ..errors import ConvergenceError

# the ufunc reductions and counting without the ndarray-method wrappers (a few µs each in the hot path)
_add, _max, _min, _count = np.add.reduce, np.maximum.reduce, np.minimum.reduce, np.count_nonzero


@dataclass
class ContactSolution:
    load: np.ndarray  # F [N]
    approach: float  # ξ [m]
    gap: np.ndarray  # d [m]
    deflection: np.ndarray  # λF + u = ξ − ε + d [m]
    iterations: int

    @property
    def loaded(self):
        return self.load > 0


# Measured with bench/bench_ltca.py --thresholds (one BLAS thread, the rigid gear body: λ block diagonal by tooth
# pair, the only case where blocks are used): factorising per block (tooth pair) pays from about this many points
# (0.57x at 219 points); below it one factorisation of the whole active set is cheaper than several small ones plus
# their bookkeeping (1.18x at 59 points, 1.02x at 117).
BLOCK_THRESHOLD = 120
# Full Newton steps (a new factorisation every iteration: ~1.5 fewer iterations) below this many points in a
# factorised block; above it the factor of λ + D is reused while the active set stays the same and the
# iteration contracts well (a chord step: D changes little, since du/dF ∝ F^-0.1), as factorising dominates.
CHORD_THRESHOLD = 100
MAX_ITERATIONS = 100
#: solves (positions x torques) in one run from which the compiled Newton loop (`compiled_solver`) is used when
#: numba is installed: below it numba's import and its first call (~1 s of CPU with the compiled code cached,
#: bench/bench_contact.py) cost more than the loop saves (~0.2 ms a solve).
#: ``HELIXDYN_CONTACT_SOLVER=numpy|compiled`` chooses the path for every run.
COMPILED_MIN_SOLVES = 5000


def solve_contact(flexibility, separation, local, total_load: float, initial=None, tolerance: float = 1e-10,
                  max_iterations: int = MAX_ITERATIONS, blocks=None) -> ContactSolution:
    """Solve Eq. 1 for one position. ``local`` provides ``approach_and_slope(F) -> (u, du/dF)`` or is None.

    ``initial``: starting loads (a warm start, see `rigid_guess`); its positive entries are also the starting
    active set. ``blocks``: optional label per point; when λ is block diagonal by these labels (tooth pairs
    that do not interact, as in the analytic compliance) and the problem has at least `BLOCK_THRESHOLD` points,
    each block is factorised on its own.
    """
    lam = np.asarray(flexibility, float)
    eps = np.asarray(separation, float)
    n = eps.size
    if n == 0:
        raise ConvergenceError("no potential contact points in this position")
    if total_load <= 0:
        raise ValueError(f"total_load: must be > 0 N, got {total_load}")
    scale = n / float(lam.trace())  # stiffness scale for the active-set test
    force = _starting_loads(lam, eps, total_load, initial)
    groups = _groups(blocks, n) if blocks is not None and n >= BLOCK_THRESHOLD else None
    if groups is not None and (len(groups) == 1 or not _decoupled(lam, groups, blocks)):
        groups = None
    xi = 0.0
    active = force > 0
    u = du = np.zeros(n)
    factors: dict = {}  # group -> (active indices, Cholesky factor of λ + D, D used)
    whole = (None, None)  # (Cholesky factor of λ + D, D used) of the whole active set
    contracting, last_change = False, np.inf
    newton_before = False
    older = None  # the active set before the last one (a cycle between two sets at round-off level)
    for it in range(1, max_iterations + 1):
        if local is not None:
            u, du = _local_approach(local, force)
        if it > 1:
            new_active, same = _next_active_set(lam, eps, force, u, xi, scale, active)
        else:
            new_active = active if active.any() else eps <= eps.min()
            same = False
        if groups is None:
            f_new, xi_new, refactor, whole = _solve_active(lam, eps, force, u, du, new_active, total_load, whole,
                                                           same and contracting)
        else:
            f_new, xi_new, refactor = _solve_active_blocks(lam, eps, force, u, du, new_active, total_load, groups,
                                                           factors, contracting)
        change = float(_max(np.abs(f_new - force))) / total_load
        converged = _converged(change, tolerance, it, same, refactor and same, newton_before, last_change,
                               older is not None and not same and not _count(new_active ^ older))
        newton_before = refactor and same
        contracting = change < 0.1 * last_change
        last_change = change
        older = active
        force, xi, active = f_new, xi_new, new_active
        if converged:
            break
    else:
        raise ConvergenceError(f"contact solver did not converge in {max_iterations} iterations "
                               f"(last load change {change:.2e} of P)")
    return _solution(lam, eps, local, force, xi, active, total_load, it)


def compiled_kernel(law: str, solves: int):
    """The module of the compiled Newton loop (`compiled_solver`) for a run of `solves` contact problems with the
    local law `law`, or None for `solve_contact` (numpy): see `COMPILED_MIN_SOLVES`; only the Palmgren law is
    compiled."""
    from ..kernel_choice import choose_kernel

    def load():
        from . import compiled_solver
        return compiled_solver

    if law != "palmgren":
        return None
    return choose_kernel("HELIXDYN_CONTACT_SOLVER", solves >= COMPILED_MIN_SOLVES, load)


def _starting_loads(lam, eps, total_load, initial):
    """The first loads: ``initial`` (clipped at 0, scaled to ΣF = P) when it loads a point, else `rigid_guess`."""
    if initial is None or not np.any(initial > 0):
        return rigid_guess(lam, eps, total_load)
    force = np.maximum(np.asarray(initial, float), 0.0)
    force *= total_load / force.sum()
    return force


def _local_approach(local, force):
    """The local approach u(F) and its slope, the slope 0 where F < 0 (where u is 0)."""
    u, du = local.approach_and_slope(force)
    if _min(force) < 0:  # u is 0 for F < 0: its tangent there is 0, not the (steep) slope near F = 0+,
        du = np.where(force < 0, 0.0, du)  # which made a point stuck at F < 0 creep by ~1 % a step
    return u, du


def _next_active_set(lam, eps, force, u, xi, scale, active):
    """The active set {F − c d > 0} at the current loads (at least the point of smallest gap), and whether it
    is the same as ``active``."""
    gap = lam @ force
    gap += u
    gap += eps
    gap -= xi
    new_active = force > scale * gap  # F − c d > 0
    if not _count(new_active):
        new_active[np.argmin(gap)] = True
    return new_active, not _count(new_active ^ active)


def _linear_rhs(d, force, u, eps, part, m):
    """Right-hand sides [D F_old − u_old − ε, 1] of the linearised equalities on ``part``, Fortran-ordered."""
    rhs = np.empty((m, 2), order="F")
    r0 = rhs[:, 0]
    np.multiply(d, force[part], out=r0)  # (λ+D)F − ξ1 = D F_old − u_old − ε
    r0 -= u[part]
    r0 -= eps[part]
    rhs[:, 1] = 1.0
    return rhs


def factor_and_solve(lam, d, a, lo, hi, rhs):
    """Cholesky factor of λ + D on the points ``a`` (``lo:hi`` when contiguous; D a vector or a scalar) and the
    solution for ``rhs`` (m × k, Fortran-ordered; overwritten)."""
    m = a.size
    k = lam[lo:hi, lo:hi].copy() if hi - lo == m else lam.take(a, 0).take(a, 1)
    k.ravel()[::m + 1] += d
    # k is symmetric, so its C-ordered buffer is the Fortran-ordered matrix: no copy by LAPACK
    chol, z, info = dposv(k.T, rhs, lower=1, overwrite_a=1, overwrite_b=1)
    if info != 0:
        raise _not_positive_definite(info)
    return chol, z


def _solve_active(lam, eps, force, u, du, new_active, total_load, whole, may_reuse):
    """One linearised solve on the whole active set: new loads, approach ξ, whether λ + D was factorised anew,
    and the (factor, D) kept for the next step. The factor is reused (a chord step) when ``may_reuse`` (same
    set, contracting) and the set has at least `CHORD_THRESHOLD` points."""
    a = new_active.nonzero()[0]
    m = a.size
    lo, hi = int(a[0]), int(a[-1]) + 1
    part = slice(lo, hi) if hi - lo == m else a  # contiguous points: slices are much cheaper
    refactor = not (may_reuse and m >= CHORD_THRESHOLD)
    chol, d_used = whole
    if refactor:
        d_used = du[part]
    rhs = _linear_rhs(d_used, force, u, eps, part, m)
    if refactor:
        chol, z = factor_and_solve(lam, d_used, a, lo, hi, rhs)
    else:
        z, info = dpotrs(chol, rhs, lower=1, overwrite_b=1)
    s0, s1 = _add(z, axis=0)
    xi_new = (total_load - s0) / s1
    f_new = np.zeros(force.size)
    f_new[part] = z[:, 0] + xi_new * z[:, 1]
    return f_new, xi_new, refactor, (chol, d_used)


def _solve_active_blocks(lam, eps, force, u, du, new_active, total_load, groups, factors, contracting):
    """One linearised solve with λ + D factorised per block (``factors``, updated in place): new loads,
    approach ξ and whether every block was factorised anew."""
    n = force.size
    z_rhs, z_one = np.zeros(n), np.zeros(n)
    refactor = True
    for g, group in enumerate(groups):
        ag = group[new_active[group]]
        m = ag.size
        if m == 0:
            continue
        lo, hi = int(ag[0]), int(ag[-1]) + 1
        part = slice(lo, hi) if hi - lo == m else ag
        old = factors.get(g)
        renew = (old is None or not contracting or m < CHORD_THRESHOLD
                 or old[0].size != m or not (old[0] == ag).all())
        d_g = du[part] if renew else old[2]
        rhs = _linear_rhs(d_g, force, u, eps, part, m)
        if renew:
            chol_g, z = factor_and_solve(lam, d_g, ag, lo, hi, rhs)
            factors[g] = (ag, chol_g, d_g)
        else:
            refactor = False
            z, info = dpotrs(old[1], rhs, lower=1, overwrite_b=1)
        z_rhs[part], z_one[part] = z[:, 0], z[:, 1]
    xi_new = (total_load - z_rhs.sum()) / z_one.sum()
    z_rhs += xi_new * z_one
    return np.where(new_active, z_rhs, 0.0), xi_new, refactor


def _solution(lam, eps, local, force, xi, active, total_load, iterations) -> ContactSolution:
    """The converged loads with their gaps and deflections (a load at round-off below 0 set to 0, ΣF = P kept)."""
    n = force.size
    if _min(force) < 0:  # a point taken in at the round-off level of its load: F = 0 there, ΣF = P kept
        force = np.maximum(force, 0.0)
        force *= total_load / _add(force)
    u = local.approach(force) if local is not None else np.zeros(n)
    deflection = lam @ force
    deflection += u
    gap = deflection + eps
    gap -= xi
    gap[active & (np.abs(gap) < 1e-12)] = 0.0
    return ContactSolution(load=force, approach=float(xi), gap=gap, deflection=deflection, iterations=iterations)


#: a load update below this share of P is round-off: an active set that cycles with such updates has converged
ROUND_OFF = 1e-9


def _converged(change, tolerance, it, same, newton, newton_before, last_change, cycling) -> bool:
    """The convergence test of `solve_contact` after an update of `change` × P.

    * After the first active-set test, an update below `tolerance` is convergence even when the active set
      changed: a point that left or joined it carried (or now carries) less than the update itself, so its
      load is below the tolerance too. (Requiring an unchanged set failed on points at the boundary, F ≈ 0 and
      d ≈ 0, whose membership flips with round-off: load changes of 1e-17 to 1e-11 for 100 iterations.)
    * An active set that returns to the one before the last with an update below `ROUND_OFF` has converged
      whatever the tolerance (a tolerance below round-off cannot be met by any update).
    * After two full Newton steps on the same set (quadratic convergence, e_k+1 ≈ C e_k²), when the next update
      predicted from the last two, change³ / last_change², is below 1e-3 of the tolerance: the loads are then
      closer to the solution than the standard test guarantees, one solve earlier. (The margin is wide because
      k_m = Σ F_i/(ξ − ε_i) amplifies load errors on barely loaded points: with 0.1 instead of 1e-3, k_m moved
      by 4e-9.)
    """
    if it > 1 and change < tolerance:
        return True
    if cycling and change < ROUND_OFF:
        return True
    return newton and newton_before and change < 1e-4 and change**3 < 1e-3 * tolerance * last_change**2


def _not_positive_definite(info):
    return ConvergenceError(f"flexibility matrix not positive definite on the active set (LAPACK info {info})")


def _decoupled(lam, groups, blocks) -> bool:
    """Whether λ is exactly zero between points of different ``groups`` (block diagonal by them)."""
    if np.all(np.diff(blocks) >= 0):  # sorted labels, contiguous groups: the strip right of each diagonal block
        return not any(lam[g[0]:g[-1] + 1, g[-1] + 1:].any() for g in groups)  # (λ symmetric)
    labels = np.asarray(blocks)
    return not lam[labels[:, None] != labels[None, :]].any()


def _groups(blocks, n):
    labels = np.asarray(blocks)
    steps = np.diff(labels)
    if np.all(steps >= 0):  # sorted labels (as the LTCA builds them): split at the changes
        return np.split(np.arange(n), np.flatnonzero(steps) + 1)
    return [np.flatnonzero(labels == g) for g in np.unique(labels)]


def rigid_guess(flexibility, separation, total_load: float, stiffness=None) -> np.ndarray:
    """Starting loads by water-filling: every point a spring, the approach ξ0 with Σ κ_i max(ξ0 − ε_i, 0) = P
    found by sorting ε. Springs ``stiffness`` κ [N/m] if given (a warm start: the previous position's secant
    stiffnesses F_i/(ξ − ε_i), carried along the contact lines), else 1/(row sum of λ) (exact for a uniform
    deflection), local law ignored."""
    separation = np.asarray(separation, float)
    if stiffness is None:
        stiffness = row_stiffness(flexibility)
    order = separation.argsort()
    e, k = separation[order], stiffness[order]
    ck, cke = k.cumsum(), (k * e).cumsum()
    # with the first m points loaded: ξ0 = (P + Σk e) / Σk; valid while ξ0 <= e[m]
    xi = (total_load + cke) / ck
    valid = xi[:-1] <= e[1:]
    m = int(valid.argmax()) if valid.size else 0
    if valid.size and not valid[m]:
        m = e.size - 1
    force = np.zeros(separation.size)
    force[order[: m + 1]] = k[: m + 1] * (xi[m] - e[: m + 1])
    return force


def row_stiffness(flexibility) -> np.ndarray:
    """1/(row sum of λ) per point (the row's diagonal where negative couplings (FE) make the sum small)."""
    rows, diag = flexibility.sum(axis=1), np.diag(flexibility)
    return 1.0 / np.where(rows > 0.1 * diag, rows, diag)


def check_complementarity(solution: ContactSolution, total_load: float, tolerance: float = 1e-8) -> dict:
    """Residuals of F ≥ 0, d ≥ 0, F·d = 0, ΣF = P, relative to P and to the mean deflection."""
    f, d = solution.load, solution.gap
    loaded = f > 0
    count = int(_count(loaded))
    ref = max(float(_add(solution.deflection[loaded])) / count, 1e-30) if count else 1e-30
    res = {
        "min_load": float(_min(f)) / total_load,
        "min_gap": float(_min(d)) / ref,
        "gap_on_loaded": float(_max(np.abs(d[loaded]))) / ref if count else 0.0,
        "load_sum": abs(float(_add(f)) - total_load) / total_load,
    }
    res["ok"] = (res["min_load"] >= 0 and res["min_gap"] >= -tolerance and res["gap_on_loaded"] <= tolerance
                 and res["load_sum"] <= tolerance)
    return res
