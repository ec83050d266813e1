"""Time integration: Newmark average acceleration (HHT-α optional) with one factorisation per run.

HHT-α form (α ∈ [−1/3, 0]; α = 0 is the average-acceleration / trapezoidal rule, unconditionally stable,
second order, no numerical damping), with β = (1 − α)²/4, γ = (1 − 2α)/2:

    M a_{n+1} + (1+α)(C_t v_{n+1} + K_{n+1} q_{n+1}) − α (C_t v_n + K_n q_n) = (1+α) f_{n+1} − α f_n,
    K_n = K̄ + κ_n V Vᵀ,  f_n = F τ_n + V (k_m e_m)_n   (mesh force W = k_m (δ − e_m) + c_m δ̇).

Eliminating a_{n+1}, v_{n+1} leaves (K_eff + (1+α) κ_{n+1} V Vᵀ) q_{n+1} = R [q_n; v_n; a_n] + (scalars along V
and F), with the constant K_eff = a₀ M + (1+α) γ/(βΔt) C_t + (1+α) K̄. K_eff is inverted once; the
time-varying mesh stiffness is a rank-one term handled by Sherman–Morrison each step:
q_{n+1} = y − z c (Vᵀy)/(1 + c Vᵀz), z = K_eff⁻¹ V, c = (1+α) κ_{n+1}, y = K_eff⁻¹ (right-hand side).
K_eff⁻¹ R is precomputed, so a step is one dense (n × 3n) matrix–vector product and a few vector operations
(the model is small: ~200 free DOFs for yuan2018). BLAS runs single-threaded inside the loop.

Periodic mode (default): start from the static solution at θ = 0 (or from rest, or a given state), integrate
whole excitation periods until the period-to-period change of the mesh deflection and of the state falls below
``tolerance``, then record ``record_periods`` more periods. Transient mode (``duration``): integrate from the
start for that long and return the whole history (with ``torque_history`` a run-up or a load change).
"""
from __future__ import annotations

import time
import warnings

import numpy as np
import scipy.linalg as sla

from ..errors import InputError
from ..threads import single_blas_thread
from .solution import PeriodicResponse

__all__ = ["integrate_newmark", "integrate_newmark_direct", "newmark_coefficients"]


def newmark_coefficients(step, alpha=0.0):
    """(β, γ, a₀, a₂, a₃) of HHT-α with time step ``step`` [s]; α = 0 is average acceleration."""
    if not -1.0 / 3.0 - 1e-12 <= alpha <= 0.0:
        raise InputError("alpha", f"HHT-α needs −1/3 ≤ α ≤ 0, got {alpha:g}")
    beta = (1.0 - alpha) ** 2 / 4.0
    gamma = (1.0 - 2.0 * alpha) / 2.0
    return beta, gamma, 1.0 / (beta * step**2), 1.0 / (beta * step), 1.0 / (2.0 * beta) - 1.0


def _torque_ratio(system, torque_history):
    """τ(t) = applied output torque / system.torque, and the load vector per that ratio."""
    s = system
    if torque_history is None:
        return (lambda t: np.ones_like(np.asarray(t, float))), s.load
    if s.torque:
        F1 = s.load / s.torque
    elif s.model is not None:
        F1 = s.model.torque_load(1.0)[s.free]
    else:
        raise InputError("torque_history", "the system has no torque to scale its load by")
    if callable(torque_history):
        f = torque_history
    else:
        tt, TT = (np.asarray(a, float) for a in torque_history)
        if tt.ndim != 1 or tt.shape != TT.shape or tt.size < 2 or np.any(np.diff(tt) <= 0):
            raise InputError("torque_history", "needs increasing times [s] and torques [N m] of equal length")
        f = lambda t: np.interp(t, tt, TT)  # noqa: E731
    return (lambda t: np.asarray(f(np.asarray(t, float)), float)), F1


def _extra_force(s, force):
    """(free-DOF vector, history callable) of an extra load vector · g(t); zero when None."""
    if force is None:
        return np.zeros(s.n_free), (lambda t: 0.0)
    vec, hist = force
    vec = np.asarray(vec, float)
    if vec.shape == (s.n_dof,):
        vec = vec[s.free]
    if vec.shape != (s.n_free,):
        raise InputError("force", f"the load vector needs {s.n_dof} (all) or {s.n_free} (free) DOF values")
    if not callable(hist):
        tt, gg = (np.asarray(a, float) for a in hist)
        hist = (lambda t, tt=tt, gg=gg: np.interp(t, tt, gg))  # noqa: E731
    return vec, hist


def _initial_state(s, start, k0, e0, F0, static):
    n = s.n_free
    if isinstance(start, str) and start == "static":
        # (K̄ + κ0 V Vᵀ) q = F + V k0 e0 on the gauge, rank-one update of K̄'s solution
        x = static.solve(F0 + s.V * (k0 * e0))
        u0 = static.solve(s.V)
        kap0 = k0 - s.mean_stiffness
        q = x - u0 * (kap0 * (s.V @ x) / (1.0 + kap0 * (s.V @ u0)))
        v = np.zeros(n)
    elif isinstance(start, str) and start == "rest":
        q, v = np.zeros(n), np.zeros(n)
    elif isinstance(start, str):
        raise InputError("start", f"'{start}' (allowed: static, rest, or a (displacement, velocity) pair)")
    else:
        q, v = (np.asarray(a, float).copy() for a in start)
        if q.shape != (n,) or v.shape != (n,):
            raise InputError("start", f"initial displacement and velocity need {n} free-DOF values")
    return q, v


def integrate_newmark(system, *, steps_per_mesh=128, steps_per_period=None, alpha=0.0, start="static",
                      tolerance=1e-6, max_periods=500, record_periods=1, torque_history=None,
                      duration=None, extrapolate=12, force=None) -> PeriodicResponse:
    """Newmark / HHT-α integration of a `DynamicSystem` with a rank-one Sherman–Morrison mesh update.

    Parameters
    ----------
    system : DynamicSystem
    steps_per_mesh : int
        Time steps per mesh period (the period of one tooth pair, 2π/z1 of pinion angle).
    steps_per_period : int, optional
        Time steps per excitation cycle; overrides ``steps_per_mesh``.
    alpha : float
        HHT-α parameter in [−1/3, 0]; 0 = average acceleration (no numerical damping).
    start : "static" | "rest" | (displacement, velocity)
        Initial state: static solution at θ = 0 (velocity 0), rest (all zero, loads applied suddenly), or
        free-DOF arrays [m, rad], [m/s, rad/s].
    tolerance : float
        Periodic mode: stop when the largest period-to-period change of the mesh deflection (relative to its
        peak-to-peak) and of the state vector (relative to its norm) is below this.
    max_periods : int
        Periodic mode: give up (with a warning, ``convergence["converged"] = False``) after this many periods.
    record_periods : int
        Periodic mode: whole periods recorded after convergence.
    torque_history : callable t [s] -> output torque [N m], or (times, torques), optional
        Applied output torque over time (the load scales with it; k_m and e_m stay those of the system's
        torque). Default: the system's torque throughout.
    duration : float, optional
        Transient mode: integrate this long [s] from the start and return the whole history.
    force : (vector, history), optional
        An extra load f(t) = vector · g(t): ``vector`` on all DOFs (n_dof) or the free DOFs [N, N m], ``history``
        a callable t [s] -> g or (times, values) interpolated linearly (e.g. a harmonic force at a node).
    extrapolate : int
        Periodic mode: every ``extrapolate`` + 2 periods, replace the state by the reduced-rank extrapolation
        of the period-start states (the fixed point of the affine period map on the span of the last
        differences), which removes the slowly decaying transients of lightly damped modes. Convergence is
        still judged on two consecutive unmodified periods. 0 switches it off.

    Returns
    -------
    PeriodicResponse
    """
    t_start = time.perf_counter()
    s = system
    if steps_per_period is None:
        meshes = s.mesh.period / s.mesh_period
        steps_per_period = int(round(steps_per_mesh * meshes))
    N = int(steps_per_period)
    if N < 4:
        raise InputError("steps_per_period", f"needs at least 4 steps per excitation period, got {N}")
    T = s.period_time
    h = T / N
    beta, gamma, a0, a2, a3 = newmark_coefficients(h, alpha)
    ratio, F1 = _torque_ratio(s, torque_history)
    V = s.V
    c_m = s.mesh_damping
    kbar = s.mean_stiffness
    # mesh excitation on the step grid over one period (periodic: index j mod N)
    if duration is not None and duration / h + 2 < N:  # short transient: only the steps it needs
        k_tab, e_tab, _ = s.mesh.evaluate(s.speed * h * np.arange(int(np.ceil(duration / h)) + 2))
    else:
        k_tab, e_tab, _ = s.mesh.sample(N)
    kap_tab = k_tab - kbar
    fe_tab = k_tab * e_tab  # the mesh error's load V k_m e_m (the damping acts on δ̇ only)
    static = s.gauged_solver()
    with single_blas_thread():
        M = s.M.toarray()
        Ct = s.C_total.toarray()
        Kb = s.K_mean.toarray()
        Keff = a0 * M + (1 + alpha) * gamma / (beta * h) * Ct + (1 + alpha) * Kb
        lu = sla.lu_factor(Keff, check_finite=False)
        # right-hand side = M (a₀q + a₂v + a₃a) + C_t (c_q q + c_v v + c_a a) + α K̄ q + z·(scalar) + z_F·(scalar)
        cq = (1 + alpha) * gamma / (beta * h)
        cv = -(1 + alpha) * (1 - gamma / beta) + alpha
        ca = -(1 + alpha) * h * (1 - gamma / (2 * beta))
        blocks = [M, Ct] + ([Kb] if alpha else [])
        Ucoef = np.array([[a0, a2, a3], [cq, cv, ca]] + ([[alpha, 0.0, 0.0]] if alpha else []))
        nb = len(blocks)
        z = sla.lu_solve(lu, V, check_finite=False)
        zF = sla.lu_solve(lu, F1, check_finite=False)
        fvec, fhist = _extra_force(s, force)
        zf = sla.lu_solve(lu, fvec, check_finite=False)
        S = np.ascontiguousarray(np.hstack([sla.lu_solve(lu, np.hstack(blocks), check_finite=False),
                                            z[:, None], zF[:, None], zf[:, None]]))
        sz = float(V @ z)
        # new state [q', v', a'] from [q', q, v, a]: a' = a₀(q' − q) − a₂v − a₃a, v' = v + Δt((1−γ)a + γa')
        hg = h * gamma
        Cmat = np.array([[1.0, 0.0, 0.0, 0.0],
                         [hg * a0, -hg * a0, 1.0 - hg * a2, h * (1 - gamma) - hg * a3],
                         [a0, -a0, -a2, -a3]])
        Mlu = sla.cho_factor(M, check_finite=False)
        n = s.n_free
        tau0 = float(ratio(0.0))
        q, v = _initial_state(s, start, k_tab[0], e_tab[0], F1 * tau0, static)
        g_prev = float(fhist(0.0))
        acc = sla.cho_solve(Mlu, F1 * tau0 + fvec * g_prev + V * fe_tab[0] - Ct @ v - Kb @ q
                            - V * (kap_tab[0] * (V @ q)), check_finite=False)
        # integrate the deviation from the mean static deflection q_ref = K̄⁺F (K̄ q_ref = F): the large static
        # part then does not enter the a₀(q' − q) cancellation, and K_n q_ref = F + κ_n V δ_ref moves to the scalars
        q_ref = static.solve(F1)
        d_ref = float(V @ q_ref)
        q = q - q_ref
        fe_tab = fe_tab - kap_tab * d_ref
        B = np.zeros(4 * n)  # [q', q, v, a]
        B4 = B.reshape(4, n)
        qn = B[:n]
        x = B[n:]
        X3 = x.reshape(3, n)
        x[:] = np.concatenate([q, v, acc])
        qs = x[:n]
        U2 = np.zeros(nb * n + 3)
        U2v = U2[:nb * n].reshape(nb, n)
        U2[-2] = 0.0  # (τ − 1) F: zero for the constant torque
        has_force = force is not None
        new = np.empty((3, n))
        tmp = np.empty(n)
        transient = duration is not None
        if transient:
            if not duration > 0:
                raise InputError("duration", f"must be > 0 s, got {duration!r}")
            total = int(np.ceil(duration / h - 1e-9))
        else:
            total = N * int(max_periods + record_periods)
        has_history = torque_history is not None
        tau_prev = tau0
        delta = float(V @ qs)
        rec = None
        record_from = 0 if transient else None
        prev_state = x.copy()
        prev_delta = None
        d_period = np.empty(N)
        changes = []
        converged = transient
        step = 0
        periods_run = 0
        kp = 1.0 + alpha
        extrapolate = int(extrapolate) if not transient else 0
        starts, extrapolations = [], 0
        t_loop = time.perf_counter()
        while step < total:
            if record_from is not None and rec is None:
                n_rec = total - record_from
                rec = np.empty((n_rec + 1, 3 * n))
                rd = np.empty(n_rec + 1)
                rec[0], rd[0] = x, delta
            j = step % N
            j1 = (step + 1) % N
            np.matmul(Ucoef, X3, out=U2v)
            U2[-3] = kp * fe_tab[j1] - alpha * fe_tab[j] + alpha * kap_tab[j] * delta
            if has_history:
                tau1 = float(ratio((step + 1) * h))
                U2[-2] = kp * tau1 - alpha * tau_prev - 1.0
                tau_prev = tau1
            if has_force:
                g1 = float(fhist((step + 1) * h))
                U2[-1] = kp * g1 - alpha * g_prev
                g_prev = g1
            np.matmul(S, U2, out=qn)
            c = kp * kap_tab[j1]
            d_star = float(V @ qn)
            coef = c * d_star / (1.0 + c * sz)
            np.subtract(qn, np.multiply(z, coef, out=tmp), out=qn)  # Sherman–Morrison
            np.matmul(Cmat, B4, out=new)
            np.copyto(X3, new)
            delta = d_star - coef * sz
            step += 1
            if rec is not None:
                i = step - record_from
                rec[i], rd[i] = x, delta
            elif not transient:
                d_period[j] = delta
                if j1 == 0:  # end of a period
                    periods_run += 1
                    if prev_delta is not None:
                        ptp = max(np.ptp(d_period), 1e-300)
                        dch = float(np.max(np.abs(d_period - prev_delta)) / ptp)
                        dx = x - prev_state
                        dx[:n] = static.remove_rigid(dx[:n])
                        xr = x.copy()
                        xr[:n] = static.remove_rigid(xr[:n])
                        sch = float(np.linalg.norm(dx) / max(np.linalg.norm(xr), 1e-300))
                        changes.append(max(dch, sch))
                        if changes[-1] < tolerance or periods_run >= max_periods:
                            converged = changes[-1] < tolerance
                            record_from = step
                            total = step + N * int(record_periods)
                    prev_delta = d_period.copy()
                    prev_state = x.copy()
                    # extrapolate the slow transient; near round-off (change < 1e-9) it would only add noise
                    if extrapolate and record_from is None and (not changes or changes[-1] > 1e-9):
                        starts.append(x.copy())
                        if len(starts) == extrapolate + 2:
                            x[:] = _rre(np.array(starts), n)
                            extrapolations += 1
                            starts = [x.copy()]
                            prev_delta = None  # judge convergence on two unmodified periods
                            delta = float(V @ qs)
        t_loop = time.perf_counter() - t_loop
    elapsed = time.perf_counter() - t_start
    rq, rv, ra = rec[:, :n] + q_ref, rec[:, n:2 * n], rec[:, 2 * n:]
    rd = rd + d_ref
    if not transient:  # whole periods, end point excluded
        rq, rv, ra, rd = rq[:-1], rv[:-1], ra[:-1], rd[:-1]
    t = (record_from + np.arange(rd.size)) * h
    k, em = s.excitation_at(t)
    ddelta = rv @ V
    W = k * (rd - em) + c_m * ddelta
    W_positions = None if transient else _position_force(s, s.speed * t[-N:], rd[-N:], ddelta[-N:])
    if s.rigid.shape[1]:  # report displacements with the mean rigid motion removed (as the HB does)
        mean = rq.mean(axis=0)
        rq = rq - (mean - static.remove_rigid(mean))
    rate = None
    if len(changes) >= 3 and changes[-2] > 0:
        rate = float((changes[-1] / changes[-3]) ** 0.5) if changes[-3] > 0 else None
    conv = {"converged": bool(converged), "periods_to_converge": periods_run, "tolerance": tolerance,
            "extrapolations": extrapolations,
            "last_change": changes[-1] if changes else None, "contraction_per_period": rate,
            "min_mesh_force": float((W if W_positions is None else W_positions).min()),
            "contact_loss": bool((W if W_positions is None else W_positions).min() < 0),
            "step_time_us": t_loop / max(step, 1) * 1e6, "steps": step, "setup_time": elapsed - t_loop}
    if not converged:
        warnings.warn(f"Newmark did not reach a periodic state to {tolerance:g} in {max_periods} periods "
                      f"(last period-to-period change {conv['last_change']}); "
                      "lightly damped or parametrically unstable system", RuntimeWarning, stacklevel=2)
    return PeriodicResponse(
        time=t if transient else t - t[0], pinion_angle=s.speed * t, displacement=s.expand(rq),
        velocity=s.expand(rv), acceleration=s.expand(ra), mesh_deflection=rd, mesh_stiffness=k, mesh_error=em,
        mesh_force=W, periods=(rd.size - 1) / N if transient else int(record_periods), speed=s.speed,
        solver="newmark",
        settings={"steps_per_period": N, "time_step": h, "alpha": alpha, "beta": beta, "gamma": gamma,
                  "start": start if isinstance(start, str) else "given", "transient": transient,
                  "steps_per_mesh": N * s.mesh_period / s.mesh.period},
        convergence=conv, elapsed=elapsed, position_force=W_positions)


def _position_force(s, angle, delta, rate):
    """W = k_m (δ − e_m) + c_m δ̇ at the LTCA positions from one recorded period (angles [rad] ascending,
    δ [m], δ̇ [m/s]); at a position between steps δ and δ̇ are interpolated linearly (second order, as Newmark)."""
    th = s.mesh.position_angles()
    k, e, _ = s.mesh.evaluate(th)
    period = s.mesh.period
    a = np.mod(angle, period)
    order = np.argsort(a)
    d = np.interp(np.mod(th, period), a[order], delta[order], period=period)
    v = np.interp(np.mod(th, period), a[order], rate[order], period=period)
    return k * (d - e) + s.mesh_damping * v


def _rre(starts, n):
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


def integrate_newmark_direct(system, steps, *, steps_per_period, alpha=0.0, start="static"):
    """Reference Newmark/HHT-α that assembles K(t_{n+1}) and re-solves the full sparse system every step.

    Slow by design (one sparse LU per step); used by the tests to check the Sherman–Morrison update and by the
    benchmark as the straightforward baseline. Returns (q, v, a) histories (steps+1, n_free).
    """
    import scipy.sparse.linalg as spla
    s = system
    N = int(steps_per_period)
    h = s.period_time / N
    beta, gamma, a0, a2, a3 = newmark_coefficients(h, alpha)
    M, Ct, Ks = s.M.tocsc(), s.C_total.tocsc(), s.K_structure.tocsc()
    VV = s._VVt.tocsc()

    def K_at(i):
        k, _ = s.excitation_at(i * h)
        return Ks + float(k) * VV

    def f_at(i):
        k, e = s.excitation_at(i * h)
        return s.load + s.V * float(k * e)

    static = s.gauged_solver()
    k0, e0 = s.excitation_at(0.0)
    q, v = _initial_state(s, start, float(k0), float(e0), s.load, static)
    a = spla.spsolve(M, f_at(0) - Ct @ v - K_at(0) @ q)
    out = [np.empty((steps + 1, s.n_free)) for _ in range(3)]
    out[0][0], out[1][0], out[2][0] = q, v, a
    for i in range(steps):
        K1, K0 = K_at(i + 1), K_at(i)
        Keff = a0 * M + (1 + alpha) * gamma / (beta * h) * Ct + (1 + alpha) * K1
        rhs = ((1 + alpha) * f_at(i + 1) - alpha * f_at(i) + M @ (a0 * q + a2 * v + a3 * a)
               + (1 + alpha) * (Ct @ (gamma / (beta * h) * q - (1 - gamma / beta) * v
                                      - h * (1 - gamma / (2 * beta)) * a))
               + alpha * (Ct @ v + K0 @ q))
        q1 = spla.spsolve(Keff.tocsc(), rhs)
        a1 = a0 * (q1 - q) - a2 * v - a3 * a
        v = v + h * ((1 - gamma) * a + gamma * a1)
        q, a = q1, a1
        out[0][i + 1], out[1][i + 1], out[2][i + 1] = q, v, a
    return tuple(out)
