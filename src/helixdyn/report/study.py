"""The whole study of a case, stage by stage: LTCA per error set → system (static, modes) → dynamics at the
operating points → speed × torque sweep → one HTML report.

`run_study` runs each stage once and hands its result to the stages after it (the LTCA of an error set feeds
the system model, the dynamics and the sweep; nothing is computed twice). A stage that fails is recorded with
its one-line reason and the stages that do not depend on it still run; the report says so in the section
concerned. Bad input (an unknown error set, a negative speed, ...) is refused before any work, as everywhere
in helixdyn.
"""
from __future__ import annotations

import math
import sys
import time
import traceback
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import HelixdynError, InputError, distinct_positive_values

#: Gear pairs of the report's tolerance study (at the lightest and heaviest LTCA torque of the system's set)
TOLERANCE_SAMPLES = 40
#: contact solves (positions x torques x pairs) the report's tolerance study may take (~0.2 ms each, ~40 s);
#: beyond it (a long hunting cycle) the report says so and points to ``helixdyn tolerance``
TOLERANCE_BUDGET = 200_000


@dataclass
class StudyOptions:
    """What to compute. Every field has the full-study default; smaller values give a quicker study.

    Parameters
    ----------
    torques : sequence of float, optional
        LTCA output torques [N m] for every error set (default: each set's own list, else ``[ltca]``'s).
    error_sets : sequence of str, optional
        Error sets analysed by the LTCA (default: every set of the case but ``none``; ``none`` if it has no other).
    dynamics_errors, sweep_errors : str, optional
        Error set of the dynamics and of the sweep (default: the case's ``[dynamics]`` errors and sweep_errors,
        else its ``[ltca].errors``; `helixdyn.run_defaults`).
    speed_rpm : float, optional
        Pinion speed of the dynamics [r/min] (default: ``[system.power].speed_rpm``).
    dynamics_torques : sequence of float, optional
        Output torques of the dynamics [N m] (default: the case's ``[dynamics].torques_Nm``, else the LTCA
        torques of the dynamics' error set).
    sweep_speeds : (start, stop, step), optional
        Sweep grid [r/min] (default: the case's ``[dynamics].sweep_speed_rpm``, else 1000:10000:25).
    sweep_torques : sequence of float, optional
        Sweep torques [N m] (default: `torques` when given, else the case's ``[dynamics].sweep_torques_Nm``,
        else the LTCA torques of the sweep's error set).
    positions_per_mesh : int, optional
        LTCA engagement positions per mesh period (default: the case's).
    workers : int
        Sweep worker processes (1: in this process).
    grade : int
        ISO 1328-1:1995 accuracy grade of the tolerance table and of the tolerance study.
    tolerance_samples : int
        Gear pairs drawn inside the grade's tolerances for the Monte Carlo tolerance study (0: none).
    """

    torques: tuple | None = None
    error_sets: tuple | None = None
    dynamics_errors: str | None = None
    sweep_errors: str | None = None
    speed_rpm: float | None = None
    dynamics_torques: tuple | None = None
    sweep_speeds: tuple | None = None
    sweep_torques: tuple | None = None
    positions_per_mesh: int | None = None
    workers: int = 1
    grade: int = 6
    tolerance_samples: int = TOLERANCE_SAMPLES


@dataclass
class Stage:
    """The outcome of one stage: its result or the one-line reason it failed, and its run time [s]."""

    name: str
    result: object = None
    error: str | None = None
    seconds: float = 0.0
    detail: str = ""

    @property
    def ok(self) -> bool:
        """True when the stage produced a result."""
        return self.error is None and self.result is not None


@dataclass
class Study:
    """Everything `run_study` computed; `stages` in the order they ran."""

    case: object
    options: StudyOptions
    stages: dict = field(default_factory=dict)
    command: str = ""
    seconds: float = 0.0
    ltca_sets: tuple = ()
    dynamics_set: str = ""
    sweep_set: str = ""
    system_set: str = ""

    def get(self, name):
        """The result of stage `name`, or None when it failed or did not run."""
        s = self.stages.get(name)
        return s.result if s is not None and s.ok else None

    def reason(self, name) -> str:
        """Why stage `name` has no result (one line; empty when it has one)."""
        s = self.stages.get(name)
        if s is None:
            return "not run"
        return s.error or ""


def _positive_list(field_name, values):
    """None, or distinct torques > 0 [N m] as a sorted tuple."""
    return None if values is None else tuple(sorted(distinct_positive_values(field_name, values)))


def check_options(case, options: StudyOptions) -> StudyOptions:
    """Validate `options` against `case` before any work; returns them with the defaults resolved.

    Raises `InputError` naming the option, the value and what is allowed.
    """
    from dataclasses import replace

    from ..contact.model import INTEGER_LIMITS
    from ..dynamics.sweep import check_speeds, speed_grid
    sets = [s for s in case.error_sets if s != "none"] or ["none"]
    chosen = tuple(options.error_sets) if options.error_sets else tuple(sets)
    for name in chosen:
        case.errors(name)
    from ..run_defaults import choose_errors, choose_speeds, choose_torques
    names = {}
    for fld, given, sweep in (("dynamics_errors", options.dynamics_errors, False),
                              ("sweep_errors", options.sweep_errors, True)):
        try:
            names[fld] = choose_errors(case, given, sweep=sweep)[0]
        except InputError as exc:
            raise InputError(fld, str(exc).split(": ", 1)[-1]) from None
    dyn, swp = names["dynamics_errors"], names["sweep_errors"]
    dynamics_torques = choose_torques(case, dyn, options.dynamics_torques)[0]
    sweep_torques = choose_torques(case, swp, options.sweep_torques or options.torques, sweep=True)[0]
    if options.speed_rpm is not None:
        v = float(options.speed_rpm)
        if not (math.isfinite(v) and v > 0):
            raise InputError("speed_rpm", f"must be a finite pinion speed > 0 r/min, got {v:g}")
    try:
        start, stop, step = (float(x) for x in choose_speeds(case, options.sweep_speeds)[0])
    except (TypeError, ValueError):
        raise InputError("sweep_speeds", f"must be start, stop, step in r/min, got {options.sweep_speeds!r}") from None
    try:
        check_speeds(speed_grid(start, stop, step))
    except InputError as exc:
        raise InputError("sweep_speeds", str(exc).split(": ", 1)[-1]) from None
    if options.positions_per_mesh is not None:
        lo, hi = INTEGER_LIMITS["positions_per_mesh"]
        n = options.positions_per_mesh
        if int(n) != n or not lo <= n <= hi:
            raise InputError("positions_per_mesh", f"must be an integer in {lo}..{hi}, got {n!r}")
    if int(options.workers) != options.workers or options.workers < 1:
        raise InputError("workers", f"must be an integer >= 1, got {options.workers!r}")
    if not 0 <= int(options.grade) <= 12:
        raise InputError("grade", f"ISO 1328-1:1995 grade must be 0..12, got {options.grade!r}")
    n = options.tolerance_samples
    if isinstance(n, bool) or int(n) != n or n < 0 or n in (1, 2, 3):
        raise InputError("tolerance_samples", f"must be 0 (no tolerance study) or a whole number >= 4, got {n!r}")
    return replace(options, torques=_positive_list("torques", options.torques), error_sets=chosen,
                   dynamics_errors=dyn, sweep_errors=swp,
                   dynamics_torques=_positive_list("dynamics_torques", dynamics_torques),
                   sweep_torques=_positive_list("sweep_torques", sweep_torques),
                   sweep_speeds=(start, stop, step))


def _power(case) -> dict:
    raw = (case.raw.get("system") or {}).get("power") or {}
    return {"torque": raw.get("torque_Nm"), "speed": raw.get("speed_rpm")}


def _ltca_torques(case, options, name) -> tuple:
    """Torques of the LTCA of set `name`: its list plus every torque a later stage needs from it."""
    base = options.torques or case.torques(name)
    need = set(float(t) for t in base)
    if name == options.dynamics_errors:
        need |= set(options.dynamics_torques)
    if name == options.sweep_errors and options.sweep_torques:
        need |= set(options.sweep_torques)
    power = _power(case)["torque"]
    if name == case.ltca.errors and power and "system" in case.raw:
        need.add(float(power))
    return tuple(sorted(need))


def _one_line(exc) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if isinstance(exc, HelixdynError) else f"{type(exc).__name__}: {text}"


class _Runner:
    def __init__(self, study, progress):
        self.study, self.progress = study, progress

    def run(self, name, label, function, *needs):
        """Run one stage unless a stage it needs failed; record its result or its one-line reason."""
        missing = [n for n in needs if self.study.get(n) is None]
        if missing:
            stage = Stage(name, error=f"needs the {missing[0].replace(':', ' ')} stage, which failed "
                                      f"({self.study.reason(missing[0])})")
            self.study.stages[name] = stage
            if self.progress:
                self.progress("skip", name, label, stage)
            return stage
        if self.progress:
            self.progress("start", name, label, None)
        t0 = time.perf_counter()
        stage = Stage(name)
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                stage.result = function()
            notes = sorted({" ".join(str(w.message).split()) for w in caught
                            if issubclass(w.category, (RuntimeWarning, UserWarning))})
            stage.detail = "; ".join(notes[:3])
        except KeyboardInterrupt:
            raise
        except Exception as exc:  # a failed analysis is reported in its section; the study goes on
            stage.error = _one_line(exc)
            if not isinstance(exc, HelixdynError):
                stage.detail = traceback.format_exc(limit=-3)
        stage.seconds = time.perf_counter() - t0
        self.study.stages[name] = stage
        if self.progress:
            self.progress("end", name, label, stage)
        return stage


def stage_names(case, options: StudyOptions) -> list:
    """Names of the stages `run_study` runs, in order (for progress totals)."""
    tolerance = ["tolerance"] if options.tolerance_samples else []
    design = ["design"] if "design" in case.raw else []
    return ([f"ltca:{s}" for s in _ltca_sets(case, options)] + tolerance + design
            + ["system", "dynamics", "sweep", "interference", "report"])


def _ltca_sets(case, options) -> list:
    """The error sets the LTCA runs for: those asked for, then those the dynamics, sweep and system need."""
    sets = list(options.error_sets)
    for extra in (options.dynamics_errors, options.sweep_errors, case.ltca.errors):
        if extra not in sets:
            sets.append(extra)
    return sets


def run_study(case, options: StudyOptions | None = None, *, progress=None, command: str = ""):
    """Run every analysis of the study of `case` (no report is written; see `write_report`).

    Parameters
    ----------
    case : Case or str
        The case or a built-in case name.
    options : StudyOptions, optional
        What to compute (default: the full study).
    progress : callable, optional
        ``progress(event, name, label, stage)`` with event ``"start"``, ``"end"`` or ``"skip"``.
    command : str
        The command line that reproduces the study (for the provenance section).

    Returns
    -------
    Study
    """
    from ..case import load_case
    if isinstance(case, str):
        case = load_case(case)
    options = check_options(case, options or StudyOptions())
    study = Study(case, options, command=command, ltca_sets=tuple(options.error_sets),
                  dynamics_set=options.dynamics_errors, sweep_set=options.sweep_errors,
                  system_set=case.ltca.errors)
    start = time.perf_counter()
    run = _Runner(study, progress).run
    from ..threads import single_blas_thread  # small dense problems: one BLAS thread is fastest

    with single_blas_thread():
        ltca_sets = _ltca_sets(case, options)
        study.ltca_sets = tuple(ltca_sets)
        for name in ltca_sets:
            run(f"ltca:{name}", f"LTCA, errors {name}", lambda n=name: _ltca(case, options, n))
        if options.tolerance_samples:
            run("tolerance", f"tolerance study, grade {options.grade}, {options.tolerance_samples} pairs",
                lambda: _tolerance(case, options))
        if "design" in case.raw:
            from .design_part import design_stage
            run("design", "microgeometry design", lambda: design_stage(case, options))
        has_system = "system" in case.raw
        if has_system:
            run("system", "system: static and modes", lambda: _system(case, study.get(f"ltca:{study.system_set}")),
                f"ltca:{study.system_set}")
            run("dynamics", f"dynamics, errors {options.dynamics_errors}",
                lambda: _dynamics(case, options, study.get(f"ltca:{options.dynamics_errors}")),
                f"ltca:{options.dynamics_errors}")
            run("sweep", f"sweep, errors {options.sweep_errors}",
                lambda: _sweep(case, options, study.get(f"ltca:{options.sweep_errors}")),
                f"ltca:{options.sweep_errors}")
            run("interference", "interference diagram",
                lambda: _interference(case, options, study), f"ltca:{options.sweep_errors}")
        else:
            for name in ("system", "dynamics", "sweep", "interference"):
                study.stages[name] = Stage(name, error="the case has no [system] table (shafts, bearings, power "
                                                       "flow), so there is no system model")
    study.seconds = time.perf_counter() - start
    return study


def _tolerance(case, options):
    """The Monte Carlo tolerance study at the grade: the LTCA of pairs drawn inside its tolerances, at the
    lightest and the heaviest torque of the system's error set."""
    from ..tolerance import ToleranceModel, run_tolerance_study
    from ..tolerance.study import study_cycle
    torques = _ltca_torques(case, options, case.ltca.errors)
    torques = sorted({min(torques), max(torques)})
    settings = {"positions_per_mesh": options.positions_per_mesh} if options.positions_per_mesh else {}
    model = case.ltca.model.replace(**settings) if settings else case.ltca.model
    tolerances = ToleranceModel.from_grades(case.pair, options.grade)
    periods = study_cycle(case.pair, tolerances, model)
    solves = periods * model.positions_per_mesh * len(torques) * (options.tolerance_samples + 2)
    if solves > TOLERANCE_BUDGET:
        return (f"Not run in this report: pitch errors need the whole hunting cycle of {periods} mesh periods, so "
                f"{options.tolerance_samples} pairs at {len(torques)} torques take {solves:,} contact solves, more "
                f"than the report's budget of {TOLERANCE_BUDGET:,}. `helixdyn tolerance` runs it (its estimate "
                f"comes first), or give --tolerance-samples 0 to leave this out.")
    return run_tolerance_study(case, tolerances, torques, options.tolerance_samples, model=model, seed=0,
                               workers=options.workers)


def _ltca(case, options, name):
    from ..pipeline import run_ltca
    settings = {}
    if options.positions_per_mesh is not None:
        settings["positions_per_mesh"] = int(options.positions_per_mesh)
    return run_ltca(case, torques=_ltca_torques(case, options, name), errors=name, **settings)


def _system(case, ltca):
    from ..pipeline import system_model
    from ..system import solve_modes, solve_static
    model, k = system_model(case, ltca=ltca, study=True)
    torque = model.settings.torque
    static = solve_static(model, torque) if torque else None
    rolling = static.rolling_stiffness if (static is not None and model.rolling_bearings) else None
    modes = solve_modes(model, model.settings.modes, rolling_stiffness=rolling)
    return {"model": model, "stiffness": k, "static": static, "modes": modes}


def _dynamics(case, options, ltca):
    from ..dynamics.run import run_dynamics
    speed = options.speed_rpm if options.speed_rpm is not None else _power(case)["speed"]
    if not speed:
        raise InputError("speed_rpm", "give a pinion speed (system.power.speed_rpm or --speed-rpm)")
    torques = list(options.dynamics_torques)
    return run_dynamics(case, speed_rpm=float(speed), torques=torques, ltca=ltca, on_unstable="warn",
                        coarse_ltca=_coarse_ltca(case, ltca, torques, options.dynamics_errors))


def _sweep(case, options, ltca):
    from ..dynamics.sweep import run_sweep, speed_grid
    torques = options.sweep_torques or tuple(float(t) for t in (options.torques or case.torques(options.sweep_errors)))
    return run_sweep(case, speeds_rpm=speed_grid(*options.sweep_speeds), torques=list(torques),
                     errors=options.sweep_errors, ltca=ltca, workers=int(options.workers),
                     coarse_ltca=_coarse_ltca(case, ltca, torques, options.sweep_errors))


def _coarse_ltca(case, ltca, torques, errors):
    """The LTCA at half the study's positions per mesh and points per line (the error estimate's solution b)."""
    from ..dynamics.coarse import coarse_ltca_b
    model = case.ltca.model.replace(positions_per_mesh=int(ltca.attrs.get("positions_per_mesh",
                                                                           case.ltca.model.positions_per_mesh)))
    return coarse_ltca_b(case, list(torques), errors, model)


def _interference(case, options, study):
    """Natural frequencies and mesh strain-energy shares per sweep torque (the sweep's own when it ran)."""
    from ..dynamics import resonance as rz
    sweep = study.get("sweep")
    if sweep is not None and "natural_frequency" in sweep:
        return {"torques": sweep.torque.values, "frequencies": sweep.natural_frequency.values,
                "shares": sweep.mesh_energy.values, "source": "the sweep's resonance prediction",
                "mesh_periods": int(sweep.attrs.get("excitation_mesh_periods", 1))}
    from ..dynamics.run import operating_point
    ltca = study.get(f"ltca:{options.sweep_errors}")
    torques = options.sweep_torques or tuple(float(t) for t in ltca.torque.values)
    speed = float(options.sweep_speeds[0])
    tables = [rz.modal_table(operating_point(case, t, ltca, speed_rpm=speed)) for t in torques]
    m = min(len(t[0]) for t in tables)
    return {"torques": np.asarray(torques, float), "frequencies": np.array([t[0][:m] for t in tables]),
            "shares": np.array([t[1][:m] for t in tables]), "source": "modes at each torque's LTCA stiffness",
            "mesh_periods": int(ltca.attrs.get("mesh_periods", 1))}


def versions() -> dict:
    """Versions of helixdyn, Python and the scientific libraries the study used."""
    import importlib.metadata as md
    import platform

    from .. import __version__
    out = {"helixdyn": __version__, "python": sys.version.split()[0], "platform": platform.platform()}
    for name in ("numpy", "scipy", "xarray", "matplotlib", "h5netcdf", "threadpoolctl", "dask", "distributed"):
        try:
            out[name] = md.version(name)
        except md.PackageNotFoundError:
            continue
    return out
