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
from types import SimpleNamespace

import numpy as np
import scipy.linalg as sla

from ..errors import InputError
from ..threads import single_blas_thread
from .newmark_march import march
from .newmark_periods import PeriodWatch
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
    N = _step_count(s, steps_per_mesh, steps_per_period)
    h = s.period_time / N
    transient = duration is not None
    if transient and not duration > 0:
        raise InputError("duration", f"must be > 0 s, got {duration!r}")
    beta, gamma, *_ = newmark_coefficients(h, alpha)
    ratio, F1 = _torque_ratio(s, torque_history)
    fvec, fhist = _extra_force(s, force)
    static = s.gauged_solver()
    with single_blas_thread():
        op = _step_operator(s, N, h, alpha, F1, fvec, _mesh_tables(s, N, h, duration))
        tau0, g0 = float(ratio(0.0)), float(fhist(0.0))
        x, q_ref, d_ref = _start_state(s, op, start, F1 * tau0, fvec * g0, static)
        op.fe_tab = op.fe_tab - op.kap_tab * d_ref  # K_n q_ref = F + κ_n V δ_ref: its mesh part joins the scalars
        loads = (ratio if torque_history is not None else None, tau0, fhist if force is not None else None, g0)
        periods = PeriodWatch(static, N, tolerance, max_periods, record_periods, 0 if transient else extrapolate, x)
        periods.converged = transient
        total = int(np.ceil(duration / h - 1e-9)) if transient else N * int(max_periods + record_periods)
        t_loop = time.perf_counter()
        rec, rd, record_from, steps = march(op, x, loads, total, periods, transient)
        t_loop = time.perf_counter() - t_loop
    elapsed = time.perf_counter() - t_start
    t, rq, rv, ra, rd, k, em, W, W_positions = _recorded(s, rec, rd, q_ref, d_ref, record_from, h, N, transient,
                                                         static)
    conv = _convergence(periods, tolerance, W if W_positions is None else W_positions, steps, t_loop,
                        elapsed - t_loop)
    if not periods.converged:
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


def _step_count(s, steps_per_mesh, steps_per_period) -> int:
    """Time steps per excitation period (``steps_per_period``, else ``steps_per_mesh`` × meshes per period)."""
    if steps_per_period is None:
        meshes = s.mesh.period / s.mesh_period
        steps_per_period = int(round(steps_per_mesh * meshes))
    N = int(steps_per_period)
    if N < 4:
        raise InputError("steps_per_period", f"needs at least 4 steps per excitation period, got {N}")
    return N


def _mesh_tables(s, N, h, duration):
    """(k_m, e_m) on the step grid: one period (index j mod N), or only the steps a short transient needs."""
    if duration is not None and duration / h + 2 < N:
        k_tab, e_tab, _ = s.mesh.evaluate(s.speed * h * np.arange(int(np.ceil(duration / h)) + 2))
    else:
        k_tab, e_tab, _ = s.mesh.sample(N)
    return k_tab, e_tab


def _step_operator(s, N, h, alpha, F1, fvec, tables) -> SimpleNamespace:
    """One HHT-α step as dense matrices (K_eff factorised once), with the mesh excitation per step: the step
    q' = S [U q; U v; U a; scalars] with the Sherman–Morrison correction along z = K_eff⁻¹ V, and the state
    update C [q', q, v, a] -> [q', v', a']."""
    beta, gamma, a0, a2, a3 = newmark_coefficients(h, alpha)
    k_tab, e_tab = tables
    V = s.V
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
    z = sla.lu_solve(lu, V, check_finite=False)
    zF = sla.lu_solve(lu, F1, check_finite=False)
    zf = sla.lu_solve(lu, fvec, check_finite=False)
    S = np.ascontiguousarray(np.hstack([sla.lu_solve(lu, np.hstack(blocks), check_finite=False),
                                        z[:, None], zF[:, None], zf[:, None]]))
    # new state [q', v', a'] from [q', q, v, a]: a' = a₀(q' − q) − a₂v − a₃a, v' = v + Δt((1−γ)a + γa')
    hg = h * gamma
    Cmat = np.array([[1.0, 0.0, 0.0, 0.0],
                     [hg * a0, -hg * a0, 1.0 - hg * a2, h * (1 - gamma) - hg * a3],
                     [a0, -a0, -a2, -a3]])
    return SimpleNamespace(S=S, Ucoef=Ucoef, Cmat=Cmat, z=z, sz=float(V @ z), V=V, nb=len(blocks), M=M, Ct=Ct,
                         Kb=Kb, F1=F1, N=N, h=h, alpha=alpha, n=s.n_free, k_tab=k_tab, e_tab=e_tab,
                         kap_tab=k_tab - s.mean_stiffness,
                         fe_tab=k_tab * e_tab)  # the mesh error's load V k_m e_m (the damping acts on δ̇ only)


def _start_state(s, op, start, load, extra, static):
    """The starting state [q − q_ref, v, a] (``start``, its acceleration from the equation of motion under the
    torque's ``load`` and the ``extra`` force at t = 0), the mean static deflection q_ref = K̄⁺F and its mesh
    deflection δ_ref.

    The integration follows the deviation from q_ref (K̄ q_ref = F): the large static part then does not enter
    the a₀(q' − q) cancellation."""
    V, kap_tab = op.V, op.kap_tab
    q, v = _initial_state(s, start, op.k_tab[0], op.e_tab[0], load, static)
    Mlu = sla.cho_factor(op.M, check_finite=False)
    acc = sla.cho_solve(Mlu, load + extra + V * op.fe_tab[0] - op.Ct @ v - op.Kb @ q - V * (kap_tab[0] * (V @ q)),
                        check_finite=False)
    q_ref = static.solve(op.F1)
    return np.concatenate([q - q_ref, v, acc]), q_ref, float(V @ q_ref)


def _recorded(s, rec, rd, q_ref, d_ref, record_from, h, N, transient, static):
    """Times, displacements (mean rigid motion removed), velocities, accelerations, mesh deflection, stiffness,
    error and force of the record, and the mesh force at the LTCA positions (periodic mode)."""
    n = s.n_free
    rq, rv, ra = rec[:, :n] + q_ref, rec[:, n:2 * n], rec[:, 2 * n:]
    rd = rd + d_ref
    if not transient:  # whole periods, end point excluded
        rq, rv, ra, rd = rq[:-1], rv[:-1], ra[:-1], rd[:-1]
    t = (record_from + np.arange(rd.size)) * h
    k, em = s.excitation_at(t)
    ddelta = rv @ s.V
    W = k * (rd - em) + s.mesh_damping * ddelta
    W_positions = None if transient else _position_force(s, s.speed * t[-N:], rd[-N:], ddelta[-N:])
    if s.rigid.shape[1]:  # report displacements with the mean rigid motion removed (as the HB does)
        mean = rq.mean(axis=0)
        rq = rq - (mean - static.remove_rigid(mean))
    return t, rq, rv, ra, rd, k, em, W, W_positions


def _convergence(periods, tolerance, force, steps, t_loop, setup_time) -> dict:
    """The response's ``convergence`` record (``force``: the mesh force the contact-loss check reads)."""
    changes = periods.changes
    rate = None
    if len(changes) >= 3 and changes[-2] > 0:
        rate = float((changes[-1] / changes[-3]) ** 0.5) if changes[-3] > 0 else None
    return {"converged": bool(periods.converged), "periods_to_converge": periods.periods_run, "tolerance": tolerance,
            "extrapolations": periods.extrapolations,
            "last_change": changes[-1] if changes else None, "contraction_per_period": rate,
            "min_mesh_force": float(force.min()), "contact_loss": bool(force.min() < 0),
            "step_time_us": t_loop / max(steps, 1) * 1e6, "steps": steps, "setup_time": setup_time}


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
