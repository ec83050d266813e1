"""One operating torque of a speed sweep: the speed-independent part built once, then each speed's periodic
steady state by harmonic balance on the mesh coordinate, reduced to the sweep's quantities.

`build_context` factors what does not depend on the speed (the static part, the sparsity pattern and ordering
of the dynamic stiffness D_n = K̄ − (nω)²M + inω(C + ΩG + c_m VVᵀ)); `solve_speed` then needs one sparse LU per
harmonic n = 1..H and the (2H+1) harmonic-balance system, the same algebra as `harmonic_balance`. `sweep` runs
these over blocks of speeds and torques.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import reverse_cuthill_mckee

from ..errors import InputError
from ..threads import single_blas_thread
from .harmonic_balance import _aligned, excitation_harmonics  # the single-point solver's pattern and excitation
from .mesh_balance import DENSE_HARMONICS, SWEEP_DENSE_HARMONICS, solve_balance, solve_dense, solve_iterative
from .reduced import (
    STATE_SPACE_TOLERANCE,
    ModalBasis,
    ReducedSystem,
    modal_basis,
    reduce_for_speeds,
    state_space,
    state_space_pays,
)
from .sweep_errors import figure_parts, kept_parts

__all__ = ["TorqueContext", "build_context", "solve_speed", "solve_speeds", "QUANTITIES",
           "SWEEP_SAMPLES_PER_MESH"]

SWEEP_SAMPLES_PER_MESH = 64  # time samples per mesh period for max/min W, p-p DTE and the contact-loss fraction


@dataclass
class TorqueContext:
    """Everything a worker needs to solve one torque at any speed (plain arrays; pickled once per worker)."""

    torque: float  # output torque [N m]
    n: int  # free DOFs
    indices: np.ndarray  # common CSC pattern of K̄, M, C0, G, V Vᵀ
    indptr: np.ndarray
    k_data: np.ndarray  # K̄ = K_s + k̄ V Vᵀ
    m_data: np.ndarray
    c_data: np.ndarray  # C at zero speed + c_m V Vᵀ (structural, bearing, mesh damping)
    g_data: np.ndarray  # G per unit pinion speed [rad/s]
    V: np.ndarray  # (n,) mesh vector in the bandwidth-reducing order of the matrices
    mesh_damping: float  # c_m [N s/m]
    order: float  # ν: excitation cycles per pinion radian
    harmonics: int  # H kept in the response
    kappa: np.ndarray  # two-sided κ_{-2H..2H} (mean removed) [N/m]
    ke: np.ndarray  # two-sided (k_m e_m)_{-H..H} [N]
    static_delta: float  # Vᵀ K̄⁺ F [m]
    g0: complex  # Vᵀ K̄⁺ V [m/N] (rigid-mode gauge; speed independent)
    out_dofs: np.ndarray  # positions (in the matrices' order) of the bearing-node x, y, z DOFs (n_bearing, 3)
    static_force: float  # P [N]
    angle_samples: np.ndarray  # (n_t,) θ of the sampled period, one cycle [rad]
    k_samples: np.ndarray  # k_m(θ) of the series at the samples [N/m]
    e_samples: np.ndarray  # e_m(θ) of the series [m]
    mean_stiffness: float  # k̄ [N/m]
    position_index: np.ndarray  # (N,) samples at the LTCA positions (the peak and least W are read there)
    modal: ModalBasis | None = None  # all modes, for the reduced-order solve of a block (None: full solves)
    state_space: bool = False  # solve each speed by the poles of its first-order form (`reduced.state_space`)
    reduced: bool = False  # try a checked reduced-order model per block of speeds (`block_reduction`)

    @property
    def period(self) -> float:
        """One excitation cycle in pinion angle [rad]."""
        return 2.0 * np.pi / self.order


def sample_count(op, harmonics=None, samples_per_mesh=SWEEP_SAMPLES_PER_MESH, mesh_periods=1) -> int:
    """Time samples per excitation period of a `TorqueContext`: at least ``samples_per_mesh`` per mesh period and
    2H+2, a whole multiple of the LTCA table (every LTCA position is a sample), even."""
    s = op["system"]
    H = s.mesh.response_harmonics() if harmonics is None else int(harmonics)
    n_t = max(int(samples_per_mesh) * int(mesh_periods), 2 * H + 2)
    table = s.mesh.position_angles().size
    n_t = table * -(-n_t // table)
    return n_t + n_t % 2


def build_context(op, harmonics=None, samples_per_mesh=SWEEP_SAMPLES_PER_MESH, mesh_periods=1,
                  samples=None, reduced=False, state_space=None) -> TorqueContext:
    """`TorqueContext` from an `run.operating_point` result (any reference speed).

    Parameters
    ----------
    op : dict
        From `run.operating_point` (``system``, ``model``, ``rolling_stiffness``).
    harmonics : int, optional
        H of the response (default: `MeshSeries.response_harmonics`, as the single-point harmonic balance).
    samples_per_mesh : int
        Time samples per mesh period for the sampled quantities (max/min W, p-p DTE, contact loss).
    mesh_periods : int
        Mesh periods per excitation cycle.
    samples : int, optional
        Time samples per excitation period, ≥ `sample_count` (several torques sharing one record length).
    reduced : bool
        Keep the modal basis so that each block of speeds may be solved on a reduced-order model
        (`reduced.reduce_for_speeds`, checked against the full solve at the block's lowest and highest speed);
        False: the full sparse solve per harmonic everywhere (the reference).
    state_space : bool, optional
        Solve every speed by the eigendecomposition of its first-order form (exact, checked per speed against the
        full solve at the lowest and highest harmonic); None: where it is cheaper than H sparse LUs
        (`reduced.state_space_pays`: long excitation cycles, H in the hundreds).
    """
    from .outputs import motion_nodes, static_mesh_force
    s = op["system"]
    model = op["model"]
    H = s.mesh.response_harmonics() if harmonics is None else int(harmonics)
    C0 = s.C - s.speed * s.G if s.G is not None else s.C
    G = s.G if s.G is not None else sp.csr_matrix(s.M.shape)
    mats = [s.K_mean, s.M, s.C_total - (s.C - C0), G]
    # one bandwidth-reducing order for every harmonic and speed (as the single-point harmonic balance uses)
    perm = np.asarray(reverse_cuthill_mckee(sp.csr_matrix(sum(abs(A) for A in mats)), symmetric_mode=True), int)
    indices, indptr, (kd, md, cd, gd) = _aligned([sp.csc_matrix(A)[perm][:, perm] for A in mats])
    position = np.empty_like(perm)
    position[perm] = np.arange(perm.size)
    static = s.gauged_solver()
    wF = static.solve(s.load)
    u0 = static.solve(s.V)
    kappa, ke = excitation_harmonics(s.mesh, H)
    free_index = -np.ones(model.n_dof, int)
    free_index[np.flatnonzero(model.free)] = np.arange(int(model.free.sum()))
    nodes = [nm for nm, role in motion_nodes(model) if role.startswith("bearing")]
    out = np.array([[free_index[model.dof(nm, d)] for d in ("x", "y", "z")] for nm in nodes], int).reshape(-1, 3)
    n_t = max(sample_count(op, H, samples_per_mesh, mesh_periods), int(samples or 0))
    angle_p = s.mesh.position_angles()
    th = np.arange(n_t) * (s.mesh.period / n_t)
    phase = np.mod(np.asarray(angle_p, float), s.mesh.period)
    index = np.round(phase / (s.mesh.period / n_t)).astype(int) % n_t
    if np.max(np.abs(th[index] - phase)) > 1e-9 * s.mesh.period:
        raise InputError("ltca", "the LTCA positions are not on a uniform grid from pinion angle 0")
    k, e, _ = s.mesh.sample(n_t)  # on the uniform grid th, by inverse FFT (a direct sum is O(n_t H))
    ctx = TorqueContext(
        torque=float(s.torque), n=s.n_free, indices=indices, indptr=indptr, k_data=kd, m_data=md, c_data=cd,
        g_data=gd, V=s.V[perm].copy(), mesh_damping=float(s.mesh_damping), order=float(s.mesh.order), harmonics=H,
        kappa=kappa, ke=ke, static_delta=float(s.V @ wF),
        g0=complex(s.V @ u0), out_dofs=position[out], static_force=static_mesh_force(model, s.torque),
        angle_samples=th, k_samples=k, e_samples=e, mean_stiffness=float(s.mean_stiffness), position_index=index)
    ctx.state_space = H > 0 and (state_space_pays(ctx.n, H) if state_space is None else bool(state_space))
    ctx.reduced = bool(reduced) and H > 0
    if (reduced or ctx.state_space) and H > 0:
        shape = (ctx.n, ctx.n)
        ctx.modal = modal_basis(*(sp.csc_matrix((d, indices, indptr), shape=shape) for d in (kd, md, cd, gd)),
                                ctx.V, ctx.out_dofs)
    return ctx



QUANTITIES = ("rms_dte", "peak_to_peak_dte", "mean_dte", "dynamic_factor", "max_mesh_force", "min_mesh_force",
              "mesh_force_rms", "contact_loss_fraction", "last_harmonic_ratio")


def solve_speed(ctx: TorqueContext, speed_rpm: float, *, history=False):
    """Harmonic-balance steady state of one torque context at one pinion speed, reduced to the sweep outputs.

    Returns
    -------
    dict
        scalars of `QUANTITIES` (SI), ``bearing_acceleration_rms`` (n_bearing, 3) [m/s²] and, with
        ``history``, ``dte`` and ``mesh_force`` over one period at ``ctx.angle_samples``.
    """
    out, acc, histories = solve_speeds(ctx, [speed_rpm], [speed_rpm] if history else ())
    res = {k: float(out[k][0]) for k in QUANTITIES}
    res["bearing_acceleration_rms"] = acc[0]
    if history:
        res["dte"], res["mesh_force"] = histories[float(speed_rpm)]
    return res


def receptances(ctx: TorqueContext, omegas, red: ReducedSystem | None = None):
    """Mesh receptances g_n = Vᵀ D_n⁻¹ V (S, H+1) and the output DOFs' rows of u_n = D_n⁻¹ V (S, H+1, n_b, 3) at
    the pinion speeds ``omegas`` (S,) [rad/s]; n = 0 is the speed-independent static part. On the reduced-order model
    ``red`` when given (`reduced`), else one sparse LU per harmonic and speed (the reference)."""
    H = ctx.harmonics
    w = np.arange(1, H + 1)[None, :] * (ctx.order * omegas)[:, None]  # (S, H) [rad/s]
    g = np.zeros((omegas.size, H + 1), complex)
    U = np.zeros((omegas.size, H + 1) + ctx.out_dofs.shape, complex)
    g[:, 0] = ctx.g0
    if red is not None:
        y = red.coordinates(w, omegas)  # (S, H, m)
        g[:, 1:] = y @ red.V
        U[:, 1:] = (y @ red.out.T).reshape(U[:, 1:].shape)
        return g, U
    D = _dynamic_stiffness(ctx, 0.0, 0.0)  # one matrix on the common pattern, its values replaced per harmonic
    V = ctx.V.astype(complex)
    for i, om in enumerate(omegas):
        if ctx.state_space and _state_space_speed(ctx, w[i], om, g[i], U[i]):
            continue
        for h in range(H):
            if h % 256 == 0:  # (256, nnz) values at a time: a long cycle's H x nnz would not fit
                values = _dynamic_stiffness_values(ctx, w[i, h:h + 256], om)
            D.data = values[h % 256]
            u = _solve(D, V)
            g[i, h + 1] = ctx.V @ u
            U[i, h + 1] = u[ctx.out_dofs]
    return g, U


def _state_space_speed(ctx: TorqueContext, w, omega, g, U) -> bool:
    """Fill g[1:], U[1:] of one speed from `reduced.state_space`; False (nothing usable) when the check against the
    full solve at the lowest and highest harmonic exceeds `reduced.STATE_SPACE_TOLERANCE`."""
    gs, us = state_space(ctx.modal, omega).receptances(w)
    rows = ctx.out_dofs.ravel()
    for h in {0, w.size - 1}:
        exact = full_receptance(ctx, w[h], omega)
        for a, e, scale in ((gs[h], ctx.V @ exact, np.abs(gs).max()), (us[h], exact[rows], np.abs(us).max())):
            if not np.all(np.abs(a - e) <= STATE_SPACE_TOLERANCE * max(scale, 1e-300)):
                return False
    g[1:] = gs
    U[1:] = us.reshape(U[1:].shape)
    return True


def _dynamic_stiffness_values(ctx: TorqueContext, w, omega):
    """CSC values of D = K̄ − w² M + i w (C₀ + Ω G) on the context's pattern, for w of any shape (..., nnz)."""
    w = np.asarray(w, float)[..., None]
    return ctx.k_data - (w * w) * ctx.m_data + (1j * w) * (ctx.c_data + omega * ctx.g_data)


def _dynamic_stiffness(ctx: TorqueContext, w, omega):
    return sp.csc_matrix((_dynamic_stiffness_values(ctx, w, omega), ctx.indices, ctx.indptr), shape=(ctx.n, ctx.n))


def full_receptance(ctx: TorqueContext, w, omega):
    """D⁻¹ V at excitation frequency ``w`` and pinion speed ``omega`` [rad/s] by sparse LU (the reference)."""
    return _solve(_dynamic_stiffness(ctx, w, omega), ctx.V.astype(complex))


def balance(ctx: TorqueContext, g):
    """DTE harmonics δ_{−H..H} (S, 2H+1) of the (2H+1) harmonic-balance system on the mesh coordinate,
    δ_n + g_n Σ_m κ_{n−m} δ_m = g_n (k_m e_m)_n + Vᵀ K̄⁺ F δ_{n0}, batched over the speeds; and r_n (S, H+1).
    Since δ_{−n} = conj(δ_n) (a real response) it is solved as the real system of the same size in δ_0 and the real
    and imaginary parts of δ_1..δ_H (4× fewer FLOPs than the complex one; `mesh_balance.solve_dense`, one batched
    LAPACK call for the block). Beyond `SWEEP_DENSE_HARMONICS` (the
    batch of dense matrices, S (2H+1)² complex, would not fit) one speed at a time by `mesh_balance.solve_balance`;
    beyond `mesh_balance.DENSE_HARMONICS` by `mesh_balance.solve_iterative` for the block at once."""
    H = ctx.harmonics
    if H > DENSE_HARMONICS:  # iterative, the block's balances in lockstep (each one's answer its own, bit for bit)
        dn, r, _ = solve_iterative(g, ctx.kappa, ctx.ke[H:], ctx.static_delta)
        return np.concatenate([np.conj(dn[:, :0:-1]), dn], axis=1), r
    if H > SWEEP_DENSE_HARMONICS:  # dense, one speed at a time
        solved = [solve_balance(gi, ctx.kappa, ctx.ke[H:], ctx.static_delta) for gi in g]
        delta = np.array([np.concatenate([np.conj(d[:0:-1]), d]) for d, _, _ in solved])
        return delta, np.array([r for _, r, _ in solved])
    dn, r = solve_dense(g, ctx.kappa, ctx.ke[H:], ctx.static_delta)
    delta = np.concatenate([np.conj(dn[:, :0:-1]), dn], axis=1)
    return delta, r


def figures(ctx: TorqueContext, delta, r, U, w0):
    """The sweep's `QUANTITIES` (arrays over the speeds) and the bearing accelerations from the harmonics;
    also the sampled DTE and mesh force (S, n_t)."""
    H = ctx.harmonics
    hw = np.arange(H + 1)[None, :] * w0[:, None]  # (S, H+1)
    acc = (hw ** 2)[:, :, None, None] * U * r[:, :, None, None]  # a_n = (nω₀)² u_n r_n  (X_n = −u_n r_n)
    acc_rms = np.sqrt(2.0 * np.sum(np.abs(acc[:, 1:]) ** 2, axis=1))
    dn = delta[:, H:]
    n_t = ctx.angle_samples.size
    spec = np.zeros((dn.shape[0], n_t // 2 + 1), complex)
    spec[:, :H + 1] = dn * n_t
    dte = np.fft.irfft(spec, n_t, axis=1)
    spec[:, :H + 1] *= 1j * hw
    ddte = np.fft.irfft(spec, n_t, axis=1)
    W = ctx.k_samples * (dte - ctx.e_samples) + ctx.mesh_damping * ddte  # the series' W (balanced harmonics)
    Wp = W[:, ctx.position_index]  # peak and least W at the LTCA positions (the series overshoots between them)
    amp = np.abs(dn[:, 1:])
    top = amp.max(axis=1) if amp.shape[1] else np.zeros(dn.shape[0])
    last = np.divide(amp[:, -1], top, out=np.zeros_like(top), where=top > 0) if amp.shape[1] else top
    out = {"rms_dte": np.sqrt(2.0 * np.sum(amp ** 2, axis=1)), "peak_to_peak_dte": np.ptp(dte, axis=1),
           "mean_dte": dn[:, 0].real.copy(), "dynamic_factor": Wp.max(axis=1) / ctx.static_force,
           "max_mesh_force": Wp.max(axis=1), "min_mesh_force": Wp.min(axis=1), "mesh_force_rms": np.std(W, axis=1),
           "contact_loss_fraction": np.mean(Wp < 0.0, axis=1), "last_harmonic_ratio": last}
    return out, acc_rms, dte, W


def _solve(D, b):
    """D⁻¹ b by a sparse LU in the matrices' own (reverse Cuthill–McKee) order, preferring diagonal pivots
    (threshold 0.1), checked by the residual, with a fill-reducing order and partial pivoting as the fallback."""
    x = spla.splu(D, permc_spec="NATURAL", diag_pivot_thresh=0.1, options={"SymmetricMode": True}).solve(b)
    if np.all(np.isfinite(x)) and np.linalg.norm(D @ x - b) <= 1e-10 * np.linalg.norm(b):
        return x
    return spla.splu(D, permc_spec="MMD_AT_PLUS_A").solve(b)


def solve_speeds(ctx: TorqueContext, speeds_rpm, history_speeds=(), parts=False):
    """The steady state at each speed of a block, batched over the speeds: (scalars dict of arrays, with the
    receptances ``mesh_receptance`` (n_s, H) Vᵀ D_n⁻¹ V [m/N], acc (n_s, n_b, 3), histories {speed: (dte,
    mesh_force)}); with ``parts`` also the figures' parts of the error estimate (`sweep_errors.figure_parts`)."""
    speeds = np.asarray(speeds_rpm, float).ravel()
    omegas = speeds * 2.0 * np.pi / 60.0
    with single_blas_thread():
        red = block_reduction(ctx, speeds)
        g, U = receptances(ctx, omegas, red)
        delta, r = balance(ctx, g)
        out, acc, dte, W = figures(ctx, delta, r, U, omegas * ctx.order)
        extra = figure_parts(ctx, delta, r, U, omegas * ctx.order, W) if parts else None
    out["mesh_receptance"] = g[:, 1:]
    hist = set(float(x) for x in history_speeds)
    histories = {float(s): (dte[i], W[i]) for i, s in enumerate(speeds) if float(s) in hist}
    return (out, acc, histories, extra) if parts else (out, acc, histories)


def block_reduction(ctx: TorqueContext, speeds_rpm) -> ReducedSystem | None:
    """The checked reduced-order model of ``ctx`` for a block of speeds, or None (full solve). Only for a context
    built with ``reduced``: the modal basis a state-space context keeps for its poles does not start a reduction
    (whose check would cost H full solves and an (H, m, m) batch per probe speed)."""
    if ctx.modal is None or not ctx.reduced:
        return None

    def full(w, omega):
        return full_receptance(ctx, w, omega)

    return reduce_for_speeds(ctx.modal, full, ctx.V, ctx.out_dofs.ravel(), ctx.harmonics, ctx.order, speeds_rpm)


def _block(contexts, speeds, history_speeds):
    """One task (module level, so Dask can ship it): the (run, a, b) contexts of a torque and a run of
    consecutive speeds; a and b — the coarse solutions of the error estimate (`accuracy`), None when absent — are
    solved at the same speeds. Returns (scalars, acc, histories, [the block's error estimates, (scalars, acc) of a,
    of b]; each None without its coarse solution: `sweep_errors.kept_parts`)."""
    ctx, *coarse = contexts
    if all(c is None for c in coarse):
        return (*solve_speeds(ctx, speeds, history_speeds), [None] * (1 + len(coarse)))
    out, acc, histories, parts = solve_speeds(ctx, speeds, history_speeds, parts=True)
    solved = [None if c is None else solve_speeds(c, speeds, parts=True) for c in coarse]
    for x in solved:  # the receptances are the run's only (`base_receptance.sweep_receptances`)
        if x is not None:
            x[0].pop("mesh_receptance")
    return out, acc, histories, kept_parts([parts] + [None if x is None else (x[0], x[1], x[3]) for x in solved],
                                           ctx.static_force)
