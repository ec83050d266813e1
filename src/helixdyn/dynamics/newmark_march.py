"""The time steps of `newmark.integrate_newmark`: runs of steps up to each period end, on a compiled loop
(`newmark_compiled`, numba) or an interpreted numpy step.

A run of steps needs no decision in Python: the periodic mode's bookkeeping (`PeriodWatch`: the period-to-period
change, when to record, the extrapolation) acts only at period ends, and a transient records every step. So the
interpreter runs once per period (or once for a whole transient), and the steps between are one call of
`newmark_compiled.run_steps` when numba is there and the run is long enough to repay loading it
(`COMPILED_MIN_STEPS`, or numba already loaded in this process); otherwise `_numpy_steps`, the same arithmetic
one numpy step at a time. ``HELIXDYN_NEWMARK_LOOP`` = ``auto`` / ``numpy`` / ``compiled`` chooses.
"""
from __future__ import annotations

import sys

import numpy as np

from ..kernel_choice import choose_kernel

#: steps from which the compiled loop is used when numba is not loaded yet: loading it costs ~0.5-1 s, which an
#: interpreted step (~25-40 µs) repays after some 20,000-40,000 steps
COMPILED_MIN_STEPS = 30_000


def step_kernel(total: int):
    """`newmark_compiled.run_steps`, or `_numpy_steps` (see the module docstring)."""
    def load():
        from .newmark_compiled import run_steps
        return run_steps

    kernel = choose_kernel("HELIXDYN_NEWMARK_LOOP", total >= COMPILED_MIN_STEPS or "numba" in sys.modules, load)
    return _numpy_steps if kernel is None else kernel


def _history_terms(history, previous, first, count, h, kp, alpha, offset):
    """The step scalars kp·g(t₁) − α·g(t₀) − offset of `count` steps from step `first` ((count,) array, empty when
    there is no history), and g at the last step."""
    if history is None:
        return np.empty(0), previous
    times = (first + 1 + np.arange(count)) * h
    try:
        g = np.asarray(history(times), float)
        if g.shape != times.shape:
            raise ValueError
    except (TypeError, ValueError):  # a history written for one time at a time
        g = np.array([float(history(t)) for t in times])
    before = np.concatenate([[previous], g[:-1]])
    return kp * g - alpha * before - offset, float(g[-1])


def march(op, x0, loads, total, periods, transient):
    """The time steps from the state ``x0`` = [q, v, a] until ``total`` (periodic mode: until ``periods`` has
    seen convergence and the recorded periods are done); ``loads``: (torque ratio τ(t) or None, τ(0), extra
    force history g(t) or None, g(0)). Returns the recorded states [q, v, a] and mesh deflections, the step the
    record starts at and the steps run."""
    n, N, h, alpha = op.n, op.N, op.h, op.alpha
    ratio, tau_prev, fhist, g_prev = loads
    kernel = step_kernel(total)
    B = np.zeros(4 * n)  # [q', q, v, a]
    x = B[n:]
    x[:] = x0
    U2 = np.zeros(op.nb * n + 3)  # U2[-2] = (τ − 1) F: zero for the constant torque
    delta = float(op.V @ x[:n])
    rec = rd = None
    record_from = 0 if transient else None
    d_period = np.empty(N)
    kp = 1.0 + alpha
    step = 0
    while step < total:
        if record_from is not None and rec is None:
            rec, rd = np.empty((total - record_from + 1, 3 * n)), np.empty(total - record_from + 1)
            rec[0], rd[0] = x, delta
        count = total - step if transient else min(N - step % N, total - step)
        torque_terms, tau_prev = _history_terms(ratio, tau_prev, step, count, h, kp, alpha, 1.0)
        force_terms, g_prev = _history_terms(fhist, g_prev, step, count, h, kp, alpha, 0.0)
        row = -1 if rec is None else step - record_from
        delta = kernel(op.S, op.Ucoef, op.Cmat, op.z, float(op.sz), op.V, op.kap_tab, op.fe_tab, kp, float(alpha),
                       B, U2, delta, step, count, N, torque_terms, force_terms,
                       np.empty((0, 3 * n)) if rec is None else rec, row, np.empty(0) if rd is None else rd, d_period)
        step += count
        if rec is None and not transient and step % N == 0:  # end of a period
            if periods.end(x, d_period, step):
                delta = float(op.V @ x[:n])
            if periods.record_from is not None:
                record_from = step
                total = step + N * int(periods.record_periods)
    return rec, rd, record_from, step


def _numpy_steps(S, Ucoef, Cmat, z, sz, V, kap_tab, fe_tab, kp, alpha, B, U2, delta, step, count, N, torque_terms,
                 force_terms, rec, row, rd, d_period):
    """`newmark_compiled.run_steps` one numpy step at a time (same arguments, same arithmetic)."""
    n, nb = z.size, Ucoef.shape[0]
    B4 = B.reshape(4, n)
    qn, X3 = B[:n], B[n:].reshape(3, n)
    U2v = U2[:nb * n].reshape(nb, n)
    new, tmp = np.empty((3, n)), np.empty(n)
    for i in range(count):
        j, j1 = (step + i) % N, (step + i + 1) % N
        np.matmul(Ucoef, X3, out=U2v)
        U2[nb * n] = kp * fe_tab[j1] - alpha * fe_tab[j] + alpha * kap_tab[j] * delta
        if torque_terms.size:
            U2[nb * n + 1] = torque_terms[i]
        if force_terms.size:
            U2[nb * n + 2] = force_terms[i]
        np.matmul(S, U2, out=qn)
        c = kp * kap_tab[j1]
        d_star = float(V @ qn)
        coef = c * d_star / (1.0 + c * sz)
        np.subtract(qn, np.multiply(z, coef, out=tmp), out=qn)  # Sherman–Morrison
        np.matmul(Cmat, B4, out=new)
        np.copyto(X3, new)
        delta = d_star - coef * sz
        if row >= 0:
            rec[row + 1 + i], rd[row + 1 + i] = B[n:], delta
        else:
            d_period[j] = delta
    return delta
