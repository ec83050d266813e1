"""The contact solver's Newton loop compiled with numba: every torque of one engagement position in one call.

The same primal–dual active-set iteration as `solver.solve_contact` (its docstring has the method and the
stopping rules), written as loops over the points so that the interpreter is out of the loop: one call per
position solves every torque — the water-filling start (`solver.rigid_guess`), the Newton iterations with the
Palmgren local law, the clean-up of round-off loads, the secant stiffnesses F_i/(ξ − ε_i) that warm-start
the next position and the mesh stiffness k_m of the loaded set (`mesh_stiffness.mesh_quantities`). The
factorisation and the triangular solves are loops.
Both paths take the same steps, so their loads agree to round-off (tests/unit/test_compiled_solver.py).

Used by `positions.solve_positions` for the Palmgren law, on the whole active set or block by block as
`solve_contact` factorises it (tooth pairs that do not interact, each below `solver.CHORD_THRESHOLD` points:
no chord steps), when numba is installed (``pip install
helixdyn[fast]``) and the run is long enough to repay numba's start (`positions.COMPILED_MIN_SOLVES`). The
compiled code is cached next to this file (``cache=True``): the first run of a new installation compiles it.
"""
from __future__ import annotations

import numpy as np
from numba import njit

#: status codes of `solve_torques` per torque
CONVERGED, NOT_CONVERGED, NOT_POSITIVE_DEFINITE = 0, 1, 2
_ROUND_OFF = 1e-9  # solver.ROUND_OFF


@njit(cache=True)
def _water_filling(eps, stiffness, total_load, out):  # solver.rigid_guess
    order = np.argsort(eps, kind="mergesort")
    n = eps.size
    ck = 0.0
    cke = 0.0
    m = n - 1
    xi_m = 0.0
    for i in range(n):
        k = stiffness[order[i]]
        ck += k
        cke += k * eps[order[i]]
        xi = (total_load + cke) / ck
        if i == n - 1 or xi <= eps[order[i + 1]]:
            m, xi_m = i, xi
            break
    out[:] = 0.0
    for i in range(m + 1):
        out[order[i]] = stiffness[order[i]] * (xi_m - eps[order[i]])


@njit(cache=True)
def _palmgren(force, coef, slope_coef, u, du):  # local.LocalContact.approach_and_slope, solver._local_approach
    top = 0.0
    for i in range(force.size):
        if force[i] > top:
            top = force[i]
    floor = 1e-9 * max(top, 1e-6)
    for i in range(force.size):
        f = max(force[i], 0.0)
        u[i] = coef[i] * f ** 0.9
        du[i] = 0.0 if force[i] < 0 else slope_coef[i] * max(f, floor) ** -0.1


#: reassociation lets LLVM vectorise the short dot products (round-off level changes only)
_FAST = {"reassoc", "contract", "nsz"}


@njit(cache=True, fastmath=_FAST)
def _cholesky(k, m, lo):
    """Cholesky factor L (L Lᵀ = k) of the leading m × m block of `k`, in place in its lower triangle
    (row by row; only the lower triangle of `k` is read). Row i starts at column lo[i]: a block-diagonal k
    (lo[i] the first row of i's block) is factorised block by block. False when a pivot is not positive."""
    for i in range(m):
        first = lo[i]
        for j in range(first, i + 1):
            s = k[i, j]
            for q in range(first, j):
                s -= k[i, q] * k[j, q]
            if i == j:
                if not s > 0:
                    return False
                k[i, i] = np.sqrt(s)
            else:
                k[i, j] = s / k[j, j]
    return True


@njit(cache=True, fastmath=_FAST)
def _cholesky_solve(chol, y0, y1, m, lo):
    """Solve L Lᵀ z = y in place for the two right-hand sides y0, y1 (L and lo from `_cholesky`)."""
    for i in range(m):
        s0, s1 = y0[i], y1[i]
        first = lo[i]
        for q in range(first, i):
            s0 -= chol[i, q] * y0[q]
            s1 -= chol[i, q] * y1[q]
        y0[i], y1[i] = s0 / chol[i, i], s1 / chol[i, i]
    for i in range(m - 1, -1, -1):
        y0[i] /= chol[i, i]
        y1[i] /= chol[i, i]
        a0, a1 = y0[i], y1[i]
        first = lo[i]
        for q in range(first, i):
            y0[q] -= a0 * chol[i, q]
            y1[q] -= a1 * chol[i, q]


@njit(cache=True, fastmath=_FAST)
def _cholesky_whole(k, m):
    """`_cholesky` with every row from column 0 (the whole active set; a separate loop: the variable start
    costs ~2.5x at n ≈ 50)."""
    for i in range(m):
        for j in range(i + 1):
            s = k[i, j]
            for q in range(j):
                s -= k[i, q] * k[j, q]
            if i == j:
                if not s > 0:
                    return False
                k[i, i] = np.sqrt(s)
            else:
                k[i, j] = s / k[j, j]
    return True


@njit(cache=True, fastmath=_FAST)
def _cholesky_solve_whole(chol, y0, y1, m):
    """`_cholesky_solve` with every row from column 0."""
    for i in range(m):
        s0, s1 = y0[i], y1[i]
        for q in range(i):
            s0 -= chol[i, q] * y0[q]
            s1 -= chol[i, q] * y1[q]
        y0[i], y1[i] = s0 / chol[i, i], s1 / chol[i, i]
    for i in range(m - 1, -1, -1):
        y0[i] /= chol[i, i]
        y1[i] /= chol[i, i]
        a0, a1 = y0[i], y1[i]
        for q in range(i):
            y0[q] -= a0 * chol[i, q]
            y1[q] -= a1 * chol[i, q]


@njit(cache=True)
def _converged(change, tolerance, it, newton, newton_before, last_change, cycling):  # solver._converged
    if it > 1 and change < tolerance:
        return True
    if cycling and change < _ROUND_OFF:
        return True
    return newton and newton_before and change < 1e-4 and change ** 3 < 1e-3 * tolerance * last_change ** 2


@njit(cache=True)
def _active_set(lam, eps, force, u, xi, scale, active, new_active):
    """solver._next_active_set: fills `new_active`, returns whether it equals `active`."""
    n = eps.size
    gap = lam @ force
    best = 0
    count = 0
    for i in range(n):
        gap[i] += u[i] + eps[i] - xi
        new_active[i] = force[i] > scale * gap[i]
        count += new_active[i]
        if gap[i] < gap[best]:
            best = i
    if count == 0:
        new_active[best] = True
    for i in range(n):
        if new_active[i] != active[i]:
            return False
    return True


@njit(cache=True)
def _newton(lam, eps, coef, slope_coef, total_load, force, tolerance, max_iterations, chord_threshold, group):
    """solver.solve_contact (Palmgren law) from the loads `force` (updated in place): returns (ξ, iterations,
    status). `group`: a block label per point (λ block diagonal by them, sorted) to factorise per block as
    `solve_contact` does with ``blocks`` (every block below `chord_threshold` points: no chord steps there), or
    all labels equal for the whole active set."""
    n = eps.size
    trace = 0.0
    for i in range(n):
        trace += lam[i, i]
    scale = n / trace
    u, du = np.zeros(n), np.zeros(n)
    active = force > 0
    new_active = np.zeros(n, np.bool_)
    older = np.zeros(n, np.bool_)
    have_older = False
    xi = 0.0
    contracting, newton_before, last_change = False, False, np.inf
    chol = np.empty((n, n))  # the factor of λ + D on the active set (leading block, lower triangle)
    a, d_used, y0, y1, f_new = np.empty(n, np.int64), np.empty(n), np.empty(n), np.empty(n), np.zeros(n)
    lo = np.zeros(n, np.int64)  # first row of each active row's block
    grouped = group[0] != group[n - 1]  # per block: a new factor every step (blocks below chord_threshold)
    for it in range(1, max_iterations + 1):
        _palmgren(force, coef, slope_coef, u, du)
        if it > 1:
            same = _active_set(lam, eps, force, u, xi, scale, active, new_active)
        else:
            if active.any():
                new_active[:] = active
            else:
                low = eps.min()
                for i in range(n):
                    new_active[i] = eps[i] <= low
            same = False
        m = 0
        for i in range(n):
            if new_active[i]:
                a[m] = i
                lo[m] = m if m == 0 or group[i] != group[a[m - 1]] else lo[m - 1]
                m += 1
        refactor = grouped or not (same and contracting and m >= chord_threshold)
        if refactor:
            for r in range(m):
                d_used[r] = du[a[r]]
            for r in range(m):
                for c in range(lo[r], r + 1):
                    chol[r, c] = lam[a[r], a[c]]
                chol[r, r] += d_used[r]
            if not (_cholesky(chol, m, lo) if grouped else _cholesky_whole(chol, m)):
                return xi, it, NOT_POSITIVE_DEFINITE
        for r in range(m):
            y0[r] = d_used[r] * force[a[r]] - u[a[r]] - eps[a[r]]
            y1[r] = 1.0
        if grouped:
            _cholesky_solve(chol, y0, y1, m, lo)
        else:
            _cholesky_solve_whole(chol, y0, y1, m)
        s0, s1 = y0[:m].sum(), y1[:m].sum()
        xi_new = (total_load - s0) / s1
        f_new[:] = 0.0
        for r in range(m):
            f_new[a[r]] = y0[r] + xi_new * y1[r]
        change = np.abs(f_new - force).max() / total_load
        cycling = have_older and not same and np.array_equal(new_active, older)
        converged = _converged(change, tolerance, it, refactor and same, newton_before, last_change, cycling)
        newton_before = refactor and same
        contracting = change < 0.1 * last_change
        last_change = change
        older[:] = active
        have_older = True
        force[:] = f_new
        active[:] = new_active
        xi = xi_new
        if converged:
            return xi, it, CONVERGED
    return xi, max_iterations, NOT_CONVERGED


@njit(cache=True, fastmath=_FAST)
def _set_stiffness(lam, coef, force):
    """k_m = 1ᵀ (λ_A + diag(u_i/F_i))⁻¹ 1 over the loaded points A, u_i/F_i = a_i F_i^−0.1 (mesh_quantities);
    NaN if that matrix is not positive definite."""
    n = force.size
    idx = np.empty(n, np.int64)
    m = 0
    for i in range(n):
        if force[i] > 0:
            idx[m] = i
            m += 1
    k = np.empty((m, m))
    for a in range(m):
        for b in range(a + 1):
            k[a, b] = lam[idx[a], idx[b]]
        k[a, a] += coef[idx[a]] * force[idx[a]] ** -0.1
    if not _cholesky_whole(k, m):
        return np.nan
    y0, y1 = np.ones(m), np.zeros(m)
    _cholesky_solve_whole(k, y0, y1, m)
    return y0.sum()


@njit(cache=True)
def solve_torques(lam, eps, coef, slope_coef, forces, start, warm, tolerance, max_iterations, chord_threshold,
                  group):
    """Every mesh force `forces` (t) of one position: loads (t, n), approach ξ (t), iterations (t), status (t),
    the secant stiffnesses F_i/(ξ − ε_i) (t, n; 0 off contact) and the mesh stiffness k_m (t). `group`: as
    `_newton`'s.

    ``start`` (t, n): the starting loads (``warm`` False: `solver._starting_loads` of them) or the water-filling
    springs κ (``warm`` True: `solver.rigid_guess` with them)."""
    n_t, n = start.shape
    load = np.zeros((n_t, n))
    secant = np.zeros((n_t, n))
    stiffness = np.full(n_t, np.nan)
    approach = np.zeros(n_t)
    iterations = np.zeros(n_t, np.int64)
    status = np.zeros(n_t, np.int64)
    force = np.zeros(n)
    for t in range(n_t):
        total = forces[t]
        if warm:
            _water_filling(eps, start[t], total, force)
        else:
            s = 0.0
            for i in range(n):
                force[i] = max(start[t, i], 0.0)
                s += force[i]
            if s > 0:
                force *= total / s
            else:
                _water_filling(eps, 1.0 / _row_flexibility(lam), total, force)
        xi, it, code = _newton(lam, eps, coef, slope_coef, total, force, tolerance, max_iterations,
                               chord_threshold, group)
        approach[t], iterations[t], status[t] = xi, it, code
        if code != CONVERGED:
            continue
        if force.min() < 0:  # solver._solution: a point taken in at the round-off level of its load
            s = 0.0
            for i in range(n):
                force[i] = max(force[i], 0.0)
                s += force[i]
            force *= total / s
        for i in range(n):
            load[t, i] = force[i]
            if force[i] > 0:
                secant[t, i] = force[i] / (xi - eps[i])
        stiffness[t] = _set_stiffness(lam, coef, force)
    return load, approach, iterations, status, secant, stiffness


@njit(cache=True)
def _row_flexibility(lam):  # 1 / solver.row_stiffness
    n = lam.shape[0]
    out = np.empty(n)
    for i in range(n):
        s = lam[i].sum()
        out[i] = s if s > 0.1 * lam[i, i] else lam[i, i]
    return out


__all__ = ["solve_torques", "CONVERGED", "NOT_CONVERGED", "NOT_POSITIVE_DEFINITE"]
