"""The sweep's receptances from the structure without its mesh, solved once for every torque (exact).

D_n = S_n + a_n V Vᵀ with S_n = K_s − ω² M + i ω (C₀ + Ω G) the same for every torque of a sweep (the mesh enters
only by k̄ and c_m: a_n = k̄ + i ω c_m) and ω = n ν Ω the same wherever the torques share the excitation order ν.
With x = S_n⁻¹ V and g⁰ = Vᵀ x, Sherman–Morrison gives each torque's receptances exactly:

    g_n = g⁰ / (1 + a_n g⁰),   u_n = x / (1 + a_n g⁰),

so a speed costs max H base solves instead of Σ H sparse LUs over the torques (and the error estimate's coarse
solutions), each on the short chains V touches (`chain`). An a-posteriori check takes the full D_n residual of the
Sherman–Morrison answer at the lowest and highest harmonic of each torque at the block's lowest and highest
speed; a torque that fails it, or whose structure or order differs, is solved by the full sparse solve
(`sweep_point.receptances`, the reference).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..threads import single_blas_thread
from .chain import Chain, chains, solve_chains
from .parallel import map_blocks
from .sweep_errors import figure_parts, kept_parts
from .sweep_point import TorqueContext, _block, balance, block_reduction, figures, receptances

__all__ = ["SharedSweep", "share", "solve_shared_block", "solve_tasks", "sweep_receptances", "CHECK_TOLERANCE"]

#: largest ‖D_n u_n − V‖ / ‖V‖ of a Sherman–Morrison answer the check lets through (as the full solve's own check)
CHECK_TOLERANCE = 1e-10
#: relative difference up to which two torques' structures without the mesh count as the same
SAME_STRUCTURE = 1e-12


def base_matrices(ctx: TorqueContext):
    """K_s, M, C₀ − c_m-free damping and G of ``ctx`` without its mesh (CSC, the context's order)."""
    V = ctx.V
    cols = np.repeat(np.arange(ctx.n), np.diff(ctx.indptr))
    vv = V[ctx.indices] * V[cols]
    data = (ctx.k_data - ctx.mean_stiffness * vv, ctx.m_data, ctx.c_data - ctx.mesh_damping * vv, ctx.g_data)
    return [sp.csc_matrix((d, ctx.indices, ctx.indptr), shape=(ctx.n, ctx.n)) for d in data]


@dataclass
class SharedSweep:
    """Every torque's contexts of a sweep (``contexts[i]`` = (run, coarse a, coarse b)), the chains of their
    common structure and which contexts share it."""

    contexts: list
    chains: list[Chain]
    order: float
    shared: set = field(default_factory=set)  # (torque index, slot) of the contexts solved from the base
    full: bool = False  # every context by the full sparse solve (the reference)
    run_pairs: int = 0  # (harmonic, speed) pairs of the whole run (chooses the chains' kernel)
    kept_receptances: int | None = None  # harmonics of the run's receptances sent back (None: all)
    cache: dict = field(default_factory=dict, repr=False)  # per process: lookups and matrices (not pickled)

    def __getstate__(self):
        return {**self.__dict__, "cache": {}}


def _same(a: TorqueContext, b: TorqueContext, base_a, base_b) -> bool:
    if a.n != b.n or a.order != b.order or not np.array_equal(a.indptr, b.indptr) \
            or not np.array_equal(a.indices, b.indices) or not np.array_equal(a.V, b.V):
        return False
    for x, y in zip(base_a, base_b):
        scale = np.abs(x.data).max() if x.nnz else 0.0
        if np.abs(x.data - y.data).max(initial=0.0) > SAME_STRUCTURE * scale:
            return False
    return True


def share(contexts, full=False) -> SharedSweep:
    """`SharedSweep` of the sweep's contexts: the first run context's structure and the contexts equal to it."""
    ref = contexts[0][0]
    base = base_matrices(ref)
    group = SharedSweep(list(contexts), chains(*base, ref.V), ref.order, full=bool(full))
    if full or ref.harmonics == 0:
        return group
    for i, slots in enumerate(contexts):
        for j, ctx in enumerate(slots):
            if ctx is not None and ctx.harmonics > 0 and _same(ref, ctx, base, base_matrices(ctx)):
                group.shared.add((i, j))
    return group


def _output_rows(group: SharedSweep, ctx: TorqueContext):
    """Per chain (positions in the flattened output rows of ``ctx``, the chain's rows that hold them): the lookup
    of `_from_base`, the same for every block, made once per output-row set and kept on ``group``."""
    key = ctx.out_dofs.tobytes()
    found = group.cache.get(("rows", key))
    if found is None:
        rows = ctx.out_dofs.ravel()
        found = []
        for ch in group.chains:
            order = np.argsort(ch.rows)
            at = np.minimum(np.searchsorted(ch.rows[order], rows), ch.rows.size - 1)
            hit = ch.rows[order][at] == rows
            found.append((np.flatnonzero(hit), order[at[hit]]))
        group.cache[("rows", key)] = found
    return found


def _mesh_parts(xs, chains, S, H_max):
    """Vᵀ x per chain (S, H_max) of a block's base solutions ``xs``: the part of g⁰ each chain holds."""
    return [x.reshape(S, H_max, -1) @ ch.v for x, ch in zip(xs, chains)]


def _from_base(group: SharedSweep, ctx: TorqueContext, omegas, xs, H_max, parts=None):
    """g (S, H+1), U (S, H+1, n_b, 3) of ``ctx`` from the base solutions ``xs`` (per chain (S·H_max, m)); ``parts``:
    their `_mesh_parts` (made once per block for every context)."""
    H = ctx.harmonics
    S = omegas.size
    w = np.arange(1, H + 1)[None, :] * (ctx.order * omegas)[:, None]
    xh = [x.reshape(S, H_max, -1)[:, :H] for x in xs]
    parts = _mesh_parts(xs, group.chains, S, H_max) if parts is None else parts
    g0 = sum(p[:, :H] for p in parts)
    den = 1.0 + (ctx.mean_stiffness + 1j * w * ctx.mesh_damping) * g0
    g = np.empty((S, H + 1), complex)
    g[:, 0] = ctx.g0
    g[:, 1:] = g0 / den
    U = np.zeros((S, H + 1) + ctx.out_dofs.shape, complex)
    flat = U[:, 1:].reshape(S, H, -1)
    for x, (hit, at) in zip(xh, _output_rows(group, ctx)):
        flat[:, :, hit] = x[:, :, at] / den[:, :, None]
    U[:, 1:] = flat.reshape(U[:, 1:].shape)
    return g, U, den, xh, w


def _check(group, ctx, omegas, den, xh, w) -> float:
    """Largest full residual ‖D_n u_n − V‖ / ‖V‖ at the block's lowest and highest speed, harmonics 1 and H, with
    D_n u = K̄u − ω²Mu + iω(C₀u + Ω Gu) (the context's matrices, made once per worker and context)."""
    probes = [(i, h) for i in sorted({0, omegas.size - 1}) for h in sorted({0, ctx.harmonics - 1})]
    ii, hh = np.array(probes).T
    wp, om = w[ii, hh][:, None], omegas[ii][:, None]
    mats = group.cache.get(("KMCG", id(ctx)))
    if mats is None:
        mats = group.cache[("KMCG", id(ctx))] = [
            sp.csr_matrix(sp.csc_matrix((d.astype(complex), ctx.indices, ctx.indptr), shape=(ctx.n, ctx.n)))
            for d in (ctx.k_data, ctx.m_data, ctx.c_data, ctx.g_data)]
    u = np.zeros((ctx.n, len(probes)), complex)
    for x, ch in zip(xh, group.chains):
        u[ch.rows] = (x[ii, hh] / den[ii, hh][:, None]).T
    K, M, C, G = (A @ u for A in mats)
    r = (K - (wp * wp).T * M + (1j * wp).T * (C + om.T * G)) - ctx.V[:, None]
    return float(np.linalg.norm(r, axis=0).max() / np.linalg.norm(ctx.V))


def solve_shared_block(group: SharedSweep, speeds, history_speeds):
    """Every torque's (and coarse solution's) steady state at a block of speeds: for each torque the
    `sweep_point._block` result (scalars, acc, histories, [the run's figure parts, coarse a, coarse b]); and the
    number of contexts that the check sent to the full solve."""
    speeds = np.asarray(speeds, float).ravel()
    omegas = speeds * 2.0 * np.pi / 60.0
    fallbacks = 0
    with single_blas_thread():
        H_max = max((group.contexts[i][j].harmonics for i, j in group.shared), default=0)
        xs = []
        if H_max:
            w = (np.arange(1, H_max + 1)[None, :] * (group.order * omegas)[:, None]).ravel()
            xs, _ = solve_chains(group.chains, w, np.repeat(omegas, H_max), solves=group.run_pairs or None)
        mesh_parts = _mesh_parts(xs, group.chains, omegas.size, H_max) if H_max else None
        out = []
        for i, slots in enumerate(group.contexts):
            solved, estimate = [], any(c is not None for c in slots[1:])  # the error estimate's parts only with it
            for j, ctx in enumerate(slots):
                if ctx is None:
                    solved.append(None)
                    continue
                pair = None
                if (i, j) in group.shared:
                    g, U, den, xh, w = _from_base(group, ctx, omegas, xs, H_max, mesh_parts)
                    if _check(group, ctx, omegas, den, xh, w) <= CHECK_TOLERANCE:
                        pair = g, U
                    else:
                        fallbacks += 1
                if pair is None:
                    pair = receptances(ctx, omegas, block_reduction(ctx, speeds))
                delta, r = balance(ctx, pair[0])
                figs = figures(ctx, delta, r, pair[1], omegas * ctx.order)
                if j == 0:  # the run's receptances: its predicted peaks' mean system (`sweep_receptances`)
                    figs[0]["mesh_receptance"] = pair[0][:, 1:][:, :group.kept_receptances].copy()
                solved.append((figs, figure_parts(ctx, delta, r, pair[1], omegas * ctx.order, figs[3])
                               if estimate else None))
            (o, acc, dte, W), parts = solved[0]
            hist = {float(x) for x in history_speeds[i]}
            histories = {float(s): (dte[k], W[k]) for k, s in enumerate(speeds) if float(s) in hist}
            coarse = [None if c is None else (*c[0][:2], c[1]) for c in solved[1:]]
            out.append((o, acc, histories, kept_parts([parts] + coarse, slots[0].static_force)))
    return out, fallbacks


def solve_tasks(contexts, tasks, speeds, step, n_torques, receptances, progress, client, kept_receptances=None):
    """The blocks' results in the order of ``tasks`` ((torque, block of speeds)) and the number of contexts that
    the shared solve's check sent to the full solve. ``receptances="shared"``: one task per block of speeds for
    every torque, the receptances from the structure without the mesh (`base_receptance`); ``"full"``: one task
    per torque and block, a sparse LU per harmonic (the reference). ``kept_receptances``: the harmonics of each
    run's mesh receptances that the blocks send back (the predicted peaks' `peak_prediction.forcing_harmonics`;
    None: all)."""
    if receptances == "full":
        return map_blocks(_block, contexts, tasks, progress=progress, client=client), 0
    group = share(contexts)
    group.run_pairs = speeds.size * max((contexts[i][j].harmonics for i, j in group.shared), default=0)
    group.kept_receptances = kept_receptances
    starts = list(range(0, speeds.size, step))
    hist = {(i, j): h for i, (block, h) in tasks for j in [int(np.searchsorted(speeds, block[0]))]}
    jobs = [(0, (speeds[j:j + step], [hist[(i, j)] for i in range(n_torques)])) for j in starts]
    done = map_blocks(solve_shared_block, [group], jobs, progress=progress, client=client)
    by = {(i, j): res for j, (per, _) in zip(starts, done) for i, res in enumerate(per)}
    return [by[(i, int(np.searchsorted(speeds, block[0])))] for i, (block, _) in tasks], sum(f for _, f in done)


def sweep_receptances(nt, speeds, tasks, results):
    """Each torque's receptances Vᵀ D_n⁻¹ V (torque, speed, n = 1..H) [m/N] as the blocks solved them (NaN past a
    torque's H): the mean system's, which `peak_prediction.mean_response` takes instead of its own solve."""
    H = max(out["mesh_receptance"].shape[1] for out, *_ in results)
    rec = np.full((nt, speeds.size, H), np.nan, complex)
    pos = {float(s): j for j, s in enumerate(speeds)}
    for (i, (block, _)), (out, *_) in zip(tasks, results):
        rec[i, [pos[float(s)] for s in block], :out["mesh_receptance"].shape[1]] = out["mesh_receptance"]
    return rec
