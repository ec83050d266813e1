"""What a run will cost before it starts: an estimate of its wall time and peak memory from the problem size,
and the limits it must stay within.

Every long command prints its `Estimate` first (``estimate: ~40 s, peak memory ~0.4 GB (LTCA: 1280 positions x
3 torques ...)``) and refuses a run whose estimate exceeds ``--max-time`` (default `DEFAULT_MAX_TIME`),
``--max-memory`` (default: `MEMORY_SHARE` of the memory available now) or the memory available now, with the
figure and how to shrink the run; ``--estimate`` prints it and stops (`helixdyn.commands.common.preflight`).

The cost models are counts (positions, contact points, degrees of freedom, time steps, samples) times rates
measured on a 2-core machine (`RATES`, bench/ and docs/benchmarks.md); they aim at the right order of
magnitude — a factor 2 either way — which is what refusing a run that would take weeks or eat the machine
needs. Memory is counted from the arrays a run holds at once (results, the in-memory copy written at the end,
the largest matrix), plus the interpreter (`BASE_MEMORY`).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

#: the interpreter with numpy, scipy, xarray loaded [bytes]
BASE_MEMORY = 160e6
#: default --max-time [s]: one day
DEFAULT_MAX_TIME = 86400.0
#: default --max-memory: this share of the memory available when the run starts
MEMORY_SHARE = 0.8
#: measured rates (2 cores, one BLAS thread per process) [s]
RATES = {
    "contact_solve": 1.5e-4,  # one contact solve of 160 points (tolerance study: 0.17 ms), grows as points^1.5
    "design_solve": 5.8e-4,  # the same with the design's flank loads and metrics (CPU time: 0.58 ms)
    "position_build": 1.0e-3,  # building one position's flexibility, 160 points; grows as points^2
    "flop": 1 / 1e10,  # dense factorisation [s per flop]
    "hb_point": 0.013,  # one harmonic-balance operating point of ~200 DOF at H ~ 30 (`run_dynamics`)
    # one point of a linear sweep, ~200 DOF, whose receptances are shared by its torques, at the H that
    # `response_harmonics` counts for the paper case (SWEEP_POINT_HARMONICS; the Fig. 8 map: 3.7 s CPU for 7 x 361
    # points, its LTCA, error estimate and predicted peaks included; bench_floors.py)
    "sweep_point": 1.5e-3,
    "chain_solve": 1.0e-4,  # the structure without its mesh at one (harmonic, speed), ~200 DOF (numpy: 150 µs)
    "newmark_step_dof": 2.0e-8,  # one Newmark step per DOF (rank-one update)
    "start": 3.0,  # process start, imports, writing [s]
    # local workers (`dynamics.local_pool`) beyond the run's own start: their fork server imports the tasks' code on
    # the other core while the run sets up, and the run waited 0.1-0.3 s for them (7 x 3601 map)
    "workers_start": 0.5,
}
#: the H at which RATES["sweep_point"] was measured (`response_harmonics` of the paper case's short-term set)
SWEEP_POINT_HARMONICS = 62
#: how to shorten the excitation cycle of a dynamics run (its harmonics grow with the cycle's mesh periods)
SHORTER_CYCLE = ('a shorter excitation cycle: --errors with a set that repeats per mesh, or cycle = "mesh" in the '
                 "case's [ltca] table (helixdyn ltca --cycle mesh)")


class EstimateShown(Exception):
    """``--estimate``: the estimate was printed; the command stops there (exit code 0)."""


@dataclass(frozen=True)
class Estimate:
    """The cost of a run: wall time [s], peak memory [bytes], what it counts and how to shrink it."""

    seconds: float
    memory: float
    what: str
    shrink: str = ""

    def __add__(self, other: Estimate) -> Estimate:
        what = "; ".join(w for w in (self.what, other.what) if w)
        shrink = "; ".join(s for s in (self.shrink, other.shrink) if s)
        return Estimate(self.seconds + other.seconds, max(self.memory, other.memory), what, shrink)

    def line(self) -> str:
        """One line for the user: ``estimate: ~12 s, peak memory ~0.3 GB (what)``."""
        return f"estimate: ~{format_duration(self.seconds)}, peak memory ~{format_size(self.memory)} ({self.what})"


def format_duration(seconds: float) -> str:
    """'12 s', '8.0 min', '3.2 h', '41 days'."""
    if not math.isfinite(seconds):
        return "forever"
    if seconds < 100:
        return f"{seconds:.2g} s" if seconds < 10 else f"{seconds:.0f} s"
    if seconds < 6000:
        return f"{seconds / 60:.1f} min"
    if seconds < 3 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.3g} days"


def format_size(size: float) -> str:
    """'340 MB', '2.1 GB', '1.6e+04 GB'."""
    if not math.isfinite(size):
        return "unbounded"
    return f"{size / 1e6:.0f} MB" if size < 1e9 else f"{size / 1e9:.3g} GB"


_UNITS_TIME = {"s": 1, "sec": 1, "min": 60, "m": 60, "h": 3600, "d": 86400}
_UNITS_SIZE = {"k": 1e3, "m": 1e6, "g": 1e9, "t": 1e12, "ki": 2**10, "mi": 2**20, "gi": 2**30, "ti": 2**40}


def parse_duration(text, field: str = "--max-time") -> float:
    """'90s', '30min', '2h', '1d' (or a number of seconds) → seconds; a one-line `InputError` otherwise."""
    from .errors import InputError
    m = re.fullmatch(r"\s*([0-9.eE+]+)\s*([a-zA-Z]*)\s*", str(text))
    unit = m and m[2].lower() or "s"
    try:
        value = float(m[1]) * _UNITS_TIME[unit] if m else math.nan
    except (KeyError, ValueError):
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise InputError(field, f"must be a duration > 0 such as 90s, 30min, 2h or 1d, got {text!r}")
    return value


def parse_size(text, field: str = "--max-memory") -> float:
    """'500MB', '4GB', '2GiB' → bytes; a one-line `InputError` otherwise (the unit is required)."""
    from .errors import InputError
    m = re.fullmatch(r"\s*([0-9.eE+]+)\s*([kKmMgGtT]i?)[bB]?\s*", str(text))
    try:
        value = float(m[1]) * _UNITS_SIZE[m[2].lower()] if m else math.nan
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise InputError(field, f"must be a size > 0 with its unit such as 500MB, 4GB or 2GiB, got {text!r}")
    return value


def available_memory() -> float:
    """Memory available to a new run now [bytes] (psutil; /proc/meminfo; else unbounded)."""
    try:
        import psutil
        return float(psutil.virtual_memory().available)
    except Exception:  # noqa: BLE001 - no psutil: read the kernel's figure, else do not limit
        try:
            with open("/proc/meminfo") as f:
                for line in f:
                    if line.startswith("MemAvailable:"):
                        return float(line.split()[1]) * 1024
        except OSError:
            pass
    return math.inf


def check(estimate: Estimate, max_time: float | None = None, max_memory: float | None = None) -> None:
    """Raise a one-line `InputError` (naming ``--max-time`` or ``--max-memory``) when `estimate` exceeds the
    limits: `max_time` (default `DEFAULT_MAX_TIME`), `max_memory` and the memory available now."""
    from .errors import InputError
    shrink = f"; shrink it: {estimate.shrink}" if estimate.shrink else ""
    free = available_memory()
    memory = MEMORY_SHARE * free if max_memory is None else min(max_memory, free)
    if not estimate.memory <= memory:  # memory first: a run beyond it cannot finish at all
        source = ("--max-memory" if max_memory is not None and max_memory <= free else
                  f"{'the default limit, ' if max_memory is None else ''}{format_size(free)} available now")
        raise InputError("--max-memory", f"the run would need about {format_size(estimate.memory)} of memory "
                                         f"({estimate.what}), above {format_size(memory)} ({source}){shrink}")
    limit = DEFAULT_MAX_TIME if max_time is None else max_time
    if not estimate.seconds <= limit:
        raise InputError("--max-time", f"the run would take about {format_duration(estimate.seconds)} "
                                       f"({estimate.what}), above the limit of {format_duration(limit)}{shrink}, "
                                       f"or raise --max-time")


def contact_rates(points: int) -> tuple[float, float]:
    """(seconds of one contact solve, seconds to build one position's flexibility) at `points` points."""
    per = points / 160.0
    # a solve factorises its active set (about half the points) a few times, per tooth pair where it can
    return RATES["contact_solve"] * per**1.5 + (points / 2) ** 3 / 3 * RATES["flop"], RATES["position_build"] * per**2


def contact_cost(positions: int, torques: int, points: int, workers: int = 1) -> tuple[float, float]:
    """(seconds, bytes) of `positions` × `torques` contact solves of `points` points each (one position's
    flexibility built once per position), on `workers` processes."""
    solve, build = contact_rates(points)
    seconds = positions * (torques * solve + build) / max(1, min(workers, 2)) ** 0.75
    memory = positions * points * 8.0 * (10 + 6 * torques) + 3 * points**2 * 8.0
    return seconds, memory


def ltca_cost(pair, errors, torques, model) -> Estimate:
    """The cost of ``run_ltca(pair, errors, torques, model)`` (and of writing its ltca.nc)."""
    from .contact.model import cycle_mesh_periods

    periods = cycle_mesh_periods(pair, errors, model.cycle)
    positions = model.positions_per_mesh * periods
    lines = math.ceil(pair.total_contact_ratio) + 1
    points = lines * model.points_per_line
    n_t = len(torques)
    seconds, memory = contact_cost(positions, n_t, points, workers=2)
    return Estimate(seconds + RATES["start"], BASE_MEMORY + memory,
                    f"LTCA: {positions:,} positions ({periods:,} mesh period{'s' * (periods != 1)}) x {n_t} "
                    f"torque{'s' * (n_t != 1)}, "
                    f"{points} contact points each",
                    "a shorter --cycle (mesh, or a number of mesh periods), fewer --positions or --points, fewer "
                    "torques")


def _number(value, default: float = 0.0) -> float:
    """A number from a raw case table inside ±1e9, `default` for anything else (the table's own check, which
    runs when the model is built, names the key)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not -1e9 <= value <= 1e9:
        return default
    return float(value)


def system_dofs(system: dict) -> int:
    """Degrees of freedom of the system model a raw ``[system]`` table describes, counted without building it:
    6 per node, the nodes of every shaft element (segment length / max_element_length_mm) and named node."""
    if not isinstance(system, dict):
        return 0
    default = _number(system.get("max_element_length_mm"), 20.0) or 20.0
    nodes = 0
    shafts = system.get("shafts") if isinstance(system.get("shafts"), dict) else {}
    for shaft in shafts.values():
        if not isinstance(shaft, dict):
            continue
        le = _number(shaft.get("max_element_length_mm"), default) or default
        segments = shaft.get("segments") if isinstance(shaft.get("segments"), list) else []
        length = sum(_number(s.get("length_mm")) for s in segments if isinstance(s, dict))
        named = shaft.get("nodes_mm") if isinstance(shaft.get("nodes_mm"), dict) else {}
        nodes += math.ceil(length / max(le, 1e-9)) + len(named) + len(segments) + 1
    return 6 * nodes


def system_cost(case, what: str = "modes") -> Estimate:
    """The cost of building and solving the `case`'s system model once (``modes``: dense eigenproblem;
    ``static``: one factorisation)."""
    n = system_dofs(case.raw.get("system"))
    flops = (10.0 if what == "modes" else 1 / 3) * float(n) ** 3
    return Estimate(flops * RATES["flop"] + RATES["start"], BASE_MEMORY + 8.0 * n**2 * (8 if what == "modes" else 3),
                    f"system model: {n:,} DOF", "fewer shaft elements (a larger system.max_element_length_mm)")


def dynamics_cost(case, torques, *, solver="hb", harmonics=None, steps_per_mesh=None, mesh_periods=2,
                  cycle_samples=None) -> Estimate:
    """The cost of the dynamic response of `case` at `torques` (the LTCA of each torque not included).

    `cycle_samples` is the LTCA table's length over the excitation cycle (positions per mesh x `mesh_periods`);
    the harmonic balance is counted at `response_harmonics`, with the balance on the mesh coordinate
    (`balance_cost`) at that H."""
    n = max(system_dofs(case.raw.get("system")), 6)
    n_t = len(torques)
    if str(solver).startswith("newmark"):
        steps = (steps_per_mesh or 128) * mesh_periods
        periods = 50  # to a periodic state, typically (at most 500)
        seconds = n_t * steps * periods * n * RATES["newmark_step_dof"]
        memory = steps * n * 8.0 * 6 + 8.0 * n**2 * 4
        what = f"Newmark: {steps:,} steps per excitation period x ~{periods} periods x {n:,} DOF x {n_t} torque(s)"
        return Estimate(seconds + RATES["start"], BASE_MEMORY + memory, what, "fewer --steps-per-mesh")
    h = response_harmonics(harmonics, cycle_samples)
    receptances = h * 6e-4 * n / 200  # one sparse LU per harmonic (`reduced.state_space_pays`)
    seconds = n_t * (RATES["hb_point"] * (n / 200.0) * 3 + 3 * receptances)  # the run and its two coarse checks
    memory = 200.0 * n * (h + 1) + 8.0 * n**2 * 4  # receptances, harmonics, the sampled motion (n x 2H)
    what = f"harmonic balance: {n:,} DOF x {n_t} torque(s)"
    return Estimate(seconds + RATES["start"], BASE_MEMORY + memory, what) + balance_cost(h)


def balance_cost(harmonics: int) -> Estimate:
    """The cost of the harmonic-balance system on the mesh coordinate at H harmonics
    (`helixdyn.dynamics.mesh_balance`: dense O(H²) memory and O(H³) time up to its dense limit, FFT-iterative
    beyond)."""
    from .dynamics.mesh_balance import DENSE_HARMONICS, balance_memory, balance_seconds
    h = int(harmonics)
    how = "dense" if h <= DENSE_HARMONICS else "iterative"
    return Estimate(balance_seconds(h, RATES["flop"]), BASE_MEMORY + balance_memory(h),
                    f"mesh balance: {2 * h + 1:,} harmonic terms, {how}",
                    f"fewer --harmonics, or {SHORTER_CYCLE}")


def sweep_cost(case, speeds: int, torques: int, mesh: str = "linear", workers: int = 1, cycle_samples=None,
               mesh_periods: int = 1, error_estimate: bool = True) -> Estimate:
    """The cost of a speed x torque sweep of `case` (the LTCA of each torque not included); `cycle_samples` and
    `mesh_periods` as in `dynamics_cost` (a long excitation cycle: H sparse LUs or one eigendecomposition and a
    mesh balance of H harmonics per speed). The memory counts what the sweep holds while it solves: the LTCA
    tables (with the error estimate also its coarse LTCA at half the positions and points) and, per worker, a
    block of speeds, the mesh balance and, where the poles pay (`dynamics.reduced.state_space_pays`), the
    (H, 2n) pole-residue products of one speed."""
    from .dynamics.reduced import state_space_pays
    n = max(system_dofs(case.raw.get("system")), 6)
    h = response_harmonics(None, cycle_samples)
    per = RATES["sweep_point"] * (n / 200.0) if mesh == "linear" else RATES["hb_point"] * (n / 200.0) * 6.0
    if h > SWEEP_POINT_HARMONICS:  # beyond the rate's own H: the receptances (shared by a speed's torques), balance
        ref = SWEEP_POINT_HARMONICS
        per += ((h - ref) * RATES["chain_solve"] * (n / 200.0) / max(torques, 1)
                + balance_cost(h).seconds - balance_cost(ref).seconds)
    seconds = speeds * torques * per / max(1, min(workers, 2)) ** 0.75
    samples = max(64 * int(mesh_periods), 2 * h + 2)  # `sweep_point.sample_count`
    per_block = min(speeds, 16)  # speeds in one block (the sweep's default block_speeds)
    block = per_block * ((h + 1) * 16.0 * 30 + samples * 8.0 * 8)  # receptances, records of a block of speeds
    from .dynamics.mesh_balance import DENSE_HARMONICS, SWEEP_DENSE_HARMONICS, lockstep_memory
    if h <= SWEEP_DENSE_HARMONICS:  # the block's dense balances at once
        balance = per_block * 48.0 * (2 * h + 1) ** 2
    elif h <= DENSE_HARMONICS:  # dense, one speed at a time
        balance = balance_cost(h).memory - BASE_MEMORY
    else:  # iterative, the block's balances in lockstep
        balance = lockstep_memory(h, per_block)
    poles = 2 * 16.0 * h * 2 * n if state_space_pays(n, h) else 0.0  # 1/(iω − μ) and its operand, complex
    points = (math.ceil(case.pair.total_contact_ratio) + 1) * case.ltca.model.points_per_line
    positions = int(cycle_samples or 64)
    # measured: 86 bytes per position and contact point at one torque with the coarse LTCA (automotive, 33 232
    # positions x 120 points: 342 MB), ~60 without it
    tables = positions * points * 8.0 * (5 + 6 * torques) * (1.0 if error_estimate else 0.7)
    memory = (speeds * torques * 8.0 * 400 + torques * 8.0 * n**2 * 30 + tables
              + (block + balance + poles) * max(1, min(workers, 2)))
    return Estimate(seconds + RATES["start"] + RATES["workers_start"] * (workers > 1),
                    BASE_MEMORY * (1 + (workers > 1)) + memory,
                    f"sweep: {speeds:,} speeds x {torques} torque(s), {n:,} DOF, {mesh} mesh, {2 * h + 1:,} "
                    "harmonic terms",
                    f"a larger --speed-rpm step or fewer torques; {SHORTER_CYCLE}")


def response_harmonics(harmonics, cycle_samples) -> int:
    """H of the harmonic balance counted by the estimates: `harmonics` when given, else twice the most harmonics
    an LTCA table of `cycle_samples` positions holds (the response keeps 1 to 4 times the series' H, which
    reaches the table's limit on a long cycle), at least 30."""
    if harmonics:
        return int(harmonics)
    return max(30, 2 * ((int(cycle_samples or 0) - 1) // 2))


def tolerance_cost(pair, model, tolerances, torques: int, samples: int, workers: int = 1, design=None) -> Estimate:
    """The cost of a tolerance study: `samples` LTCAs of drawn error sets (on `design`) on one shared grid."""
    from .tolerance.study import study_cycle

    periods = study_cycle(pair, tolerances, model, design)
    positions = model.positions_per_mesh * periods
    points = (math.ceil(pair.total_contact_ratio) + 1) * model.points_per_line
    seconds, memory = contact_cost(positions, torques, points)
    memory -= positions * points * 8.0 * 6 * torques  # the loads of a sample are not kept, only its curves
    per_sample = 8.0 * (torques * positions * 6 + (pair.pinion.teeth + pair.wheel.teeth) * 10)
    return Estimate(samples * seconds / max(1, min(workers, 2)) ** 0.75 + RATES["start"],
                    BASE_MEMORY + memory + samples * per_sample,
                    f"tolerance: {samples:,} samples x {torques} torque(s) x {positions:,} positions",
                    "fewer --samples, fewer --positions")


def design_cost(problem, workers: int = 1) -> Estimate:
    """The cost of ``run_design(problem)``: the contact grid built once, every candidate's contact solves
    (positions x torques x (1 + draws)), in robust mode the same search on the nominal flanks and both optima on
    fresh draws, and the report (the Harris map of a few candidates, the sensitivities)."""
    from .contact.model import cycle_mesh_periods
    from .design.comparison import VALIDATION_FACTOR
    from .design.report_data import MAP_POINTS
    from .design.search import budget
    from .tolerance.study import study_cycle

    pair, model, robust = problem.gear_pair, problem.ltca_model, problem.robust
    periods = cycle_mesh_periods(pair, problem.errors(None), model.cycle)
    if robust is not None:
        periods = math.lcm(periods, study_cycle(pair, robust.tolerances, model))
    positions = model.positions_per_mesh * periods
    points = (math.ceil(pair.total_contact_ratio) + 1) * model.points_per_line
    d, n_t = len(problem.space.variables), len(problem.torques)
    first, per_start = budget(problem.candidates, problem.starts, d)
    candidates = first + problem.starts * per_start
    sets = 1 + (robust.draws if robust else 0)  # error sets solved per candidate
    evaluated = candidates * sets + (candidates + 2 * VALIDATION_FACTOR * (sets - 1) if robust else 0)
    evaluated += (2 * d + 1) * sets  # the sensitivities around the best design
    solves = evaluated * n_t + 6 * MAP_POINTS  # per position: the Harris map of the baseline, best and a few
    solve, build = contact_rates(points)
    solve *= RATES["design_solve"] / contact_rates(160)[0]
    parallel = max(1, min(workers, 2)) ** 0.75
    seconds = positions * (solves * solve + build) / parallel
    grid_memory = contact_cost(positions, n_t, points)[1]
    speeds = "" if problem.speeds_rpm is None else f" x {len(problem.speeds_rpm)} speeds"
    if problem.speeds_rpm is not None:  # the dynamic objectives: a sweep of every evaluated error set
        seconds += evaluated * sweep_cost(problem.case, len(problem.speeds_rpm), n_t).seconds / parallel
    memory = (BASE_MEMORY + grid_memory) * (1 + max(workers, 1) * (workers > 1)) + evaluated * n_t * 8.0 * 40
    return Estimate(seconds + RATES["start"] + RATES["workers_start"] * (workers > 1), memory,
                    f"design: {candidates:,} candidates x {sets:,} error set{'s' * (sets != 1)} x {n_t} torque(s)"
                    f"{speeds} x {positions:,} positions, {points} contact points each",
                    "fewer --candidates, --draws or --positions, or --nominal")
