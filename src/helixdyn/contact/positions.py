"""The contact problems of the engagement positions and their solution, serial or on forked workers.

`PositionBuilder` turns the contact grid into one problem per position — the potential points, the flexibility
λ of paper Eq. 1, the initial separation ε and the local contact law — building λ once per phase of the mesh
period when the compliance repeats from tooth to tooth. `solve_positions` solves every position for every mesh
force in warm-start chains, on one process or on forked workers writing into shared memory, with BLAS held to
one thread; `mesh_stiffness.mesh_quantities` gives the mesh stiffness k_m and the LCME e_m from the solutions
(the contact set's secant stiffness of docs/ltca.md, "Mesh stiffness and LCME": the paper's Eqs. 2 and 5 with the
coupled λ).
`ltca.solve_ltca` drives them.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import ConvergenceError, InputError
from ..gear.geometry import GearPair
from ..threads import single_blas_thread, usable_cores
from .compliance import pair_flexibility
from .local import LocalContact
from .mesh_stiffness import mesh_quantities
from .solver import (
    BLOCK_THRESHOLD,
    CHORD_THRESHOLD,
    MAX_ITERATIONS,
    ContactSolution,
    check_complementarity,
    compiled_kernel,
    rigid_guess,
    row_stiffness,
    solve_contact,
)


class PositionModel:
    """The contact problem data of one engagement position: potential points, λ, ε, local law."""

    __slots__ = ("index", "ids", "flexibility", "separation", "local", "line", "slice", "stiffness")

    def __init__(self, index, ids, flexibility, sep, local, line, slc, stiffness=None):
        self.index, self.ids, self.flexibility, self.separation = index, ids, flexibility, sep
        self.local, self.line, self.slice = local, line, slc
        self.stiffness = row_stiffness(flexibility) if stiffness is None else stiffness  # water-filling springs


class PositionBuilder:
    """Builds the `PositionModel` of any grid position (the per-grid arrays are computed once, not per position).

    With ``phase_period`` (positions per mesh period) and the analytic compliance (identical teeth, no coupling
    between teeth), λ and the local law depend only on the geometry of the contact lines, which repeats every
    mesh period: they are built once per phase — from the phase's position in the first mesh period, so the
    result does not depend on which positions a process solves — and reused for every mesh period with the same
    potential contact points; only ε changes. Positions whose potential points or line positions differ
    (round-off at a zone boundary) are built on their own. ``phase_period`` needs the grid's angles to be
    ``positions(pair, phase_period, N)`` (position p then has phase p mod phase_period). With ``keep``, the
    problems of positions built on their own are kept too, so that a new ε (`eps` may be replaced between runs
    on the same grid, as a tolerance study does) costs no rebuild of λ, and every position's problem, once
    resolved (its phase's λ or its own), is looked up directly: the phase check is not repeated per error set.
    """

    def __init__(self, pair: GearPair, grid, eps, compliance, law: str, phase_period: int | None = None,
                 keep: bool = False):
        from .compliance import SliceCompliance

        self.pair, self.grid, self.eps, self.compliance, self.law = pair, grid, eps, compliance, law
        self.cb = math.cos(pair.base_helix_angle)
        self.width = grid.slice_width / self.cb
        self.k_slices = grid.face.size
        self.active = grid.active
        self.pinion_tooth, self.wheel_tooth = grid.pinion_tooth, grid.wheel_tooth
        self.pinion_roll, self.wheel_roll = grid.pinion_roll, grid.wheel_roll
        self.line_length = grid.line_length
        self.path = grid.path
        identical = all(isinstance(c, SliceCompliance) for c in compliance)
        self.phase_period = phase_period if identical else None
        self._phase: dict = {}
        self.keep = keep  # keep every position's λ (for many error sets on one grid: only ε changes)
        self._kept: dict = {}

    def _geometry(self, p):
        """(j, k, λ, local law) of position p."""
        grid, pair = self.grid, self.pair
        j, k = np.nonzero(self.active[p])
        if j.size == 0:
            raise InputError("ltca", f"no contact at pinion angle {grid.pinion_angle[p]:.6f} rad (check the geometry)")
        r1, r2 = self.pinion_roll[p, j, k], self.wheel_roll[p, j, k]
        pin, whl = self.compliance
        lam = pair_flexibility(pin, whl, self.pinion_tooth[p, j], self.wheel_tooth[p, j], r1, r2, grid.face[k],
                               groups=_line_groups(j))
        cb = self.cb
        radius = r1 * r2 / (r1 + r2) / cb  # reduced radius of curvature in the normal section
        if self.law == "weber":
            radii = [(g, pair.radius_at_roll(g, r)) for g, r in ((pair.pinion, r1), (pair.wheel, r2))]
            depth = np.stack([rg * np.sin(pair.transverse_tooth_half_angle(g, rg)) * cb for g, rg in radii])
        else:
            depth = None
        e1, e2 = pair.pinion.material.youngs_modulus, pair.wheel.material.youngs_modulus
        nu = 0.5 * (pair.pinion.material.poisson_ratio + pair.wheel.material.poisson_ratio)
        local = LocalContact(self.law, (e1, e2), nu, self.width * self.grid.share[p, j, k], self.line_length[p, j],
                             radius, depth)
        # the water-filling guess's springs: a point with a share s of its slice in the zone is about s times as
        # stiff (its local law sees s times the length), so an entering point starts nearly unloaded
        return j, k, lam, local, row_stiffness(lam) * self.grid.share[p, j, k]

    def model(self, p: int) -> PositionModel:
        """The contact problem of position `p`, reusing the λ of its phase when the geometry repeats."""
        geometry = self._kept.get(p)  # with `keep`: every position resolved before, its phase check included
        if geometry is not None:
            return self._problem(p, geometry)
        q = None if self.phase_period is None else p % self.phase_period
        if q is not None:
            geometry = self._phase.get(q)
            if geometry is None:
                geometry = self._phase[q] = self._geometry(q)
            if q != p:
                j0, k0 = geometry[0][0], geometry[1][0]
                if not (np.array_equal(self.active[p], self.active[q])
                        and abs(self.path[p, j0, k0] - self.path[q, j0, k0]) < 1e-9 * self.pair.base_pitch
                        and float(np.abs(self.grid.share[p] - self.grid.share[q]).max()) <= 1e-9):
                    geometry = None
        if geometry is None:
            geometry = self._geometry(p)
        if self.keep:
            self._kept[p] = geometry
        return self._problem(p, geometry)

    def _problem(self, p: int, geometry) -> PositionModel:
        j, k, lam, local, stiffness = geometry
        ids = self.grid.engagement[p, j] * self.k_slices + k
        return PositionModel(p, ids, lam, self.eps[p, j, k], local, j, k, stiffness)


def _line_groups(j):
    """Index groups of the points of each contact line (j sorted, as `np.nonzero` returns it)."""
    return np.split(np.arange(j.size), np.flatnonzero(np.diff(j)) + 1)


def build_positions(pair: GearPair, grid, eps, compliance, law: str):
    """Yield a `PositionModel` per pinion angle of the grid."""
    builder = PositionBuilder(pair, grid, eps, compliance, law)
    for p in range(grid.pinion_angle.size):
        yield builder.model(p)


#: positions per warm-start chain: each chain starts from the water-filling guess and warm-starts along itself.
#: Fixed (not tied to the number of processes), so a parallel run gives exactly the serial run's numbers.
WARM_CHAIN = 64
#: fewer solves (positions x torques) than this are solved in one process: a forked worker costs ~10-30 ms
#: to start and collect, which pays from about a second of work (bench/bench_ltca.py).
PARALLEL_MIN_SOLVES = 2500
_OUTPUTS = ("lste", "mesh_stiffness", "lcme", "iterations", "residual")


def ltca_workers(solves: int) -> int:
    """Processes `run_ltca` uses for `solves` contact problems: 1 below `PARALLEL_MIN_SOLVES`, else the CPUs
    this process may run on (Linux only: workers are forked). ``HELIXDYN_WORKERS=N`` overrides it."""
    import os
    import sys

    env = os.environ.get("HELIXDYN_WORKERS", "").strip()
    if env:
        try:
            value = int(env)
        except ValueError:
            raise InputError("HELIXDYN_WORKERS", f"must be a whole number >= 1, got {env!r}") from None
        if value < 1:
            raise InputError("HELIXDYN_WORKERS", f"must be a whole number >= 1, got {env!r}")
        wanted = value
    elif solves < PARALLEL_MIN_SOLVES:
        return 1
    else:
        wanted = usable_cores()
    return wanted if sys.platform.startswith("linux") else 1


def solve_positions(builder, forces, torques, tolerance, check=True, progress=None, workers=None, loads=None,
                    run_solves=None):
    """Solve every position of `builder`'s grid for every mesh force; returns (point loads, outputs).

    Positions are solved in warm-start chains of `WARM_CHAIN` positions (the previous position's loads,
    carried along the contact lines by engagement and face slice, start the next solve), or, with `loads`
    (torque, position, line, slice) — the solution of a nearly equal problem, such as the same grid with a
    slightly changed separation — each position starts from its own loads there. With several workers,
    contiguous runs of chains go to forked processes writing into shared memory; BLAS runs single-threaded
    inside (restored afterwards), since the factorisations are small and threads only contend. `run_solves`: the
    contact problems of the whole run this call is part of (a study's samples), which chooses between the
    compiled Newton loop and `solve_contact` (`solver.compiled_kernel`); default this call's.
    """
    n_t = forces.size
    n_p, n_j, n_k = builder.grid.shape
    chains = -(-n_p // WARM_CHAIN)
    workers = min(ltca_workers(n_p * n_t) if workers is None else workers, chains)
    shared = workers > 1
    load = _array((n_t, n_p, n_j, n_k), 0.0, shared)
    out = {k: _array((n_t, n_p), np.nan, shared) for k in _OUTPUTS}
    done = _array((workers,), 0, shared, np.int64)
    bounds = [min(round(w * chains / workers) * WARM_CHAIN, n_p) for w in range(workers + 1)]
    kernel = compiled_kernel(builder.law, n_p * n_t if run_solves is None else run_solves)
    task = (builder, forces, torques, tolerance, check, load, out, done, loads, kernel)

    def report():
        if progress is not None:
            progress(int(done.sum()), n_p)

    with single_blas_thread():
        if workers == 1:
            _solve_range(task, 0, n_p, 0, report)
        else:
            _solve_parallel(task, bounds, report)
    if shared:  # plain arrays for the results (the shared buffers go away with the workers)
        out = {k: np.array(v) for k, v in out.items()}
    return load, out


def _array(shape, fill, shared, dtype=float):
    if not shared:
        return np.full(shape, fill, dtype)
    import mmap

    count = int(np.prod(shape))
    buf = mmap.mmap(-1, max(count * np.dtype(dtype).itemsize, 1))  # anonymous, shared with forked children
    a = np.frombuffer(buf, dtype=dtype, count=count).reshape(shape)
    a[...] = fill
    return a


def _solve_range(task, p0, p1, slot, report=None):
    """Solve positions p0..p1-1 (chains start at multiples of `WARM_CHAIN`), writing into the task's arrays."""
    builder, forces, torques, tolerance, check, load, out, done, start, kernel = task
    theta = builder.grid.pinion_angle
    coupled = any(getattr(c, "couples_teeth", True) for c in builder.compliance)
    lste, stiffness, lcme, iterations, residual = (out[k] for k in _OUTPUTS)
    prev_ids = prev_order = prev_secant = prev_share = None
    for p in range(p0, p1):
        pm = builder.model(p)
        share = builder.grid.share[p, pm.line, pm.slice]
        if start is not None:  # the loads of a nearly equal problem at this position
            initial, warm = start[:, p, pm.line, pm.slice], False
        elif p % WARM_CHAIN and prev_ids is not None:
            # warm start: water-filling with the previous position's secant stiffness of each point, carried
            # along its contact line (same engagement, same face slice); new points: 1/row sum of λ. A point at
            # an end of the zone: its stiffness follows its share of the slice
            pos = np.searchsorted(prev_ids, pm.ids).clip(0, prev_ids.size - 1)
            src = prev_order[pos]
            carried = prev_secant[:, src] * (share / prev_share[src])
            initial, warm = np.where((prev_ids[pos] == pm.ids) & (carried > 0), carried, pm.stiffness), True
        else:
            initial, warm = np.broadcast_to(pm.stiffness, (forces.size, pm.stiffness.size)), True
        blocks = None if coupled else pm.line
        try:
            group = None if kernel is None else _compiled_groups(pm, blocks)
            if group is not None:
                solved = _position_compiled(kernel, pm, forces, initial, warm, tolerance, check, group)
            else:
                solved = _position_numpy(pm, forces, initial, warm, tolerance, check, blocks)
        except ConvergenceError as exc:
            t = exc.args[1] if len(exc.args) > 1 else 0
            raise ConvergenceError(f"position {p} (pinion angle {theta[p]:.6f} rad), torque {torques[t]:g} N m: "
                                   f"{exc.args[0]}") from exc
        sol_load, approach, its, prev_secant, res, k_m = solved  # k_i = F_i/(ξ − ε_i): the next warm start
        stiffness[:, p], lcme[:, p], lste[:, p] = k_m, approach - forces / k_m, approach  # e_m: Eq. 6
        iterations[:, p] = its
        if check:
            residual[:, p] = res
        load[:, p, pm.line, pm.slice] = sol_load
        prev_order = np.argsort(pm.ids)
        prev_ids = pm.ids[prev_order]
        prev_share = share
        done[slot] = p + 1 - p0
        if report is not None:
            report()


def _position_numpy(pm, forces, initial, warm, tolerance, check, blocks):
    """Every force of one position by `solve_contact`: (loads, ξ, iterations, secant stiffnesses, residuals,
    mesh stiffness k_m)."""
    n_t, n = forces.size, pm.separation.size
    loads, secant = np.zeros((n_t, n)), np.zeros((n_t, n))
    approach, its, res = np.zeros(n_t), np.zeros(n_t, int), np.full(n_t, np.nan)
    for t in range(n_t):
        guess = rigid_guess(pm.flexibility, pm.separation, forces[t], initial[t]) if warm else initial[t]
        try:
            sol = solve_contact(pm.flexibility, pm.separation, pm.local, forces[t], guess, tolerance, blocks=blocks)
        except ConvergenceError as exc:
            raise ConvergenceError(str(exc), t) from exc
        loaded = sol.load > 0
        secant[t, loaded] = sol.load[loaded] / (sol.approach - pm.separation[loaded])
        loads[t], approach[t], its[t] = sol.load, sol.approach, sol.iterations
        if check:
            res[t] = _residual(sol, forces[t])
    return loads, approach, its, secant, res, mesh_quantities(pm, loads, approach, forces)[0]


def _compiled_groups(pm, blocks):
    """The block label per point with which the compiled loop takes `solve_contact`'s steps (all 0: the whole
    active set), or None where it cannot (a block of `CHORD_THRESHOLD` points or more, where `solve_contact`
    may reuse a block's factor)."""
    n = pm.separation.size
    if blocks is None or n < BLOCK_THRESHOLD or blocks[0] == blocks[-1]:
        return np.zeros(n, np.int64)
    sizes = np.diff(np.flatnonzero(np.r_[True, np.diff(blocks) != 0, True]))
    return None if sizes.max() >= CHORD_THRESHOLD else np.asarray(blocks, np.int64)


def _position_compiled(kernel, pm, forces, initial, warm, tolerance, check, group):
    """`_position_numpy` by the compiled Newton loop (`compiled_solver.solve_torques`)."""
    coef, slope = pm.local.palmgren_coefficients()
    loads, approach, its, status, secant, k_m = kernel.solve_torques(
        pm.flexibility, pm.separation, coef, slope, forces, np.ascontiguousarray(initial, float), warm, tolerance,
        MAX_ITERATIONS, CHORD_THRESHOLD, group)
    bad = np.flatnonzero(status != kernel.CONVERGED)
    if bad.size:
        t = int(bad[0])
        text = (f"contact solver did not converge in {MAX_ITERATIONS} iterations" if status[t] == kernel.NOT_CONVERGED
                else "flexibility matrix not positive definite on the active set")
        raise ConvergenceError(text, t)
    res = np.full(forces.size, np.nan)
    if check:
        for t in range(forces.size):
            res[t] = _residual(solution_of(pm, loads[t], approach[t], its[t]), forces[t])
    return loads, approach, its, secant, res, k_m


def _residual(sol, force):
    res = check_complementarity(sol, force)
    return max(res["gap_on_loaded"], -min(res["min_gap"], 0.0), res["load_sum"])


def solution_of(pm, load, approach, iterations) -> ContactSolution:
    """The `ContactSolution` of loads solved for position model `pm` (gaps and deflections as `solve_contact`)."""
    deflection = pm.flexibility @ load
    deflection += pm.local.approach(load)
    gap = deflection + pm.separation - approach
    gap[(load > 0) & (np.abs(gap) < 1e-12)] = 0.0
    return ContactSolution(load=load, approach=float(approach), gap=gap, deflection=deflection,
                           iterations=int(iterations))


def _solve_parallel(task, bounds, report):
    """Workers 1.. in forked processes, range 0 in this one; errors in a worker are raised here."""
    import multiprocessing
    import warnings

    context = multiprocessing.get_context("fork")
    procs = []
    try:
        for w in range(1, len(bounds) - 1):
            receive, send = context.Pipe(duplex=False)
            proc = context.Process(target=_worker, args=(task, bounds[w], bounds[w + 1], w, send), daemon=True)
            with warnings.catch_warnings():  # Python >= 3.12 warns about forking with (idle) BLAS threads
                warnings.simplefilter("ignore", DeprecationWarning)
                proc.start()
            send.close()
            procs.append((proc, receive))
        _solve_range(task, bounds[0], bounds[1], 0, report)
        for proc, receive in procs:
            while not receive.poll(0.1):
                report()
            try:
                message = receive.recv()
            except EOFError:  # the worker died without a word (killed, out of memory)
                proc.join()
                raise RuntimeError(f"LTCA worker process ended without a result (exit code {proc.exitcode})") from None
            proc.join()
            if message is not None:
                kind, text = message
                if kind == "ConvergenceError":
                    raise ConvergenceError(text)
                raise RuntimeError(f"LTCA worker process failed: {kind}: {text}")
        report()
    finally:
        for proc, receive in procs:
            if proc.is_alive():
                proc.terminate()
                proc.join()
            receive.close()


def _worker(task, p0, p1, slot, conn):
    from ..lifeline import die_with_parent

    die_with_parent()
    try:
        with single_blas_thread():
            _solve_range(task, p0, p1, slot)
        conn.send(None)
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, which raises it
        try:
            conn.send((type(exc).__name__, str(exc)))
        except (BrokenPipeError, OSError):
            pass
    finally:
        conn.close()
