"""One dynamic operating point end to end: LTCA → system model → steady state → `dynamics.nc` Dataset.

``run_dynamics(case, speed_rpm, torques, errors, solver)`` runs (or takes) the LTCA at the operating torques,
builds the gear–shaft–bearing model at each torque (`operating_point`), solves the periodic steady state by
harmonic balance or Newmark time integration and reduces it with `outputs.response_outputs`. Everything that
turns a case into the equation of motion is in `operating_point`, so another driver (a speed sweep, a
pipeline) can reuse it unchanged.

The LTCA is run at exactly the operating torques (no interpolation in torque). A given ``ltca`` Dataset (e.g.
a saved ``ltca.nc``) is used as it is: operating torques between its torques are interpolated linearly, torques
outside are refused. The excitation period is the LTCA cycle: two mesh periods for yuan2018's short-term set,
one revolution for the long-term set, lcm(z1, z2) mesh periods for errors on both gears.
"""
from __future__ import annotations

import math
import time as _time
import warnings

import numpy as np

from ..errors import ConvergenceError, HelixdynError, InputError, distinct_positive_values, positive_values

SOLVERS = {"hb": "harmonic_balance", "harmonic_balance": "harmonic_balance", "newmark": "newmark",
           "newmark-full": "newmark_full"}
SAMPLES_PER_MESH = 64  # harmonic balance: time samples per mesh period of the reported record
STEPS_PER_MESH = 128  # Newmark: time steps per mesh period


class InstabilityError(HelixdynError):
    """The operating point is parametrically unstable: no bounded periodic steady state exists."""


def operating_point(case, torque, ltca=None, *, speed_rpm, harmonics=None, tolerance=1e-6, errors=None, cache=None,
                    ltca_settings=None):
    """The equation of motion of ``case`` at one output torque and pinion speed.

    The case → model part is `helixdyn.pipeline.operating_point`: the LTCA's k_m(θ), e_m(θ) at this torque
    (from ``ltca``, else from the result cache, else computed), the `SystemModel` of the ``[system]`` table at
    this torque (with ``mesh.stiffness = "ltca"`` its k̄, hence c_m = 2ζ_m√(k̄ m_e), is the mean of that
    excitation, so k̄ belongs to the same error set), and the static solution where geometric rolling bearings
    need their tangent stiffness. Here the damping of ``model.settings.damping`` is added (bearing + coupling +
    structural through `system.modal.damping_matrix`; modal structural damping as its low-rank factors, see
    `DynamicSystem.build`; the mesh damping is carried by the `DynamicSystem` itself).

    Parameters
    ----------
    case : Case
    torque : float
        Output torque on the wheel [N m].
    ltca : xarray.Dataset, optional
        LTCA results whose torques include or bracket ``torque``; None: cache or a new LTCA.
    speed_rpm : float
        Pinion speed [r/min].
    harmonics : int, optional
        Harmonics of the excitation cycle kept in the k_m, e_m series (None: automatic at ``tolerance``).
    tolerance : float
        Relative energy of the k_m, e_m fluctuation left out by the automatic H.
    errors : str or ErrorSet, optional
        Error set of the LTCA when ``ltca`` is None (default: the case's).
    cache : str or path-like, optional
        LTCA result cache (`helixdyn.pipeline.ltca_excitation`); None: no cache.
    ltca_settings : dict, optional
        Changes to the case's LTCA model.

    Returns
    -------
    dict
        ``model`` (SystemModel), ``excitation`` (MeshExcitation), ``system`` (DynamicSystem), ``damping``
        (sparse, all DOFs, structural included), ``rolling_stiffness`` and ``static`` (the static solution, only
        with geometric rolling bearings), ``point`` (`pipeline.OperatingPoint`: where the LTCA came from),
        ``choices`` (model choices for the Dataset's attributes).
    """
    from ..pipeline import operating_point as pipeline_point
    from ..system import damping_matrix, solve_modes
    from .equations import DynamicSystem

    if ltca is not None:
        t = np.asarray(ltca["torque"].values, float)
        if not t.min() * (1 - 1e-9) <= torque <= t.max() * (1 + 1e-9):
            raise InputError("torque", f"{torque:g} N m is outside the LTCA torques {t.min():g} .. {t.max():g} N m")
    point = pipeline_point(case, torque, errors=errors, ltca=ltca, cache=cache, ltca_settings=ltca_settings)
    model, excitation, rolling = point.model, point.excitation, point.rolling_stiffness
    d = model.settings.damping
    kind, zeta, freqs = d.model, float(d.damping_ratio), tuple(float(f) for f in d.frequencies)
    modes = solve_modes(model, int(model.settings.modes), rolling_stiffness=rolling) if kind == "modal" else None
    damping = damping_matrix(model, structural=kind, damping_ratio=zeta, frequencies=freqs, modes=modes,
                             rolling_stiffness=rolling)
    modal = None
    if modes is not None:  # C_modal = M Φ diag(2ζω) Φᵀ M, kept as its factors (rank = number of modes)
        modal = (modes.shapes, 2.0 * zeta * 2.0 * np.pi * np.asarray(modes.frequencies, float))
        base = damping_matrix(model, structural="none", rolling_stiffness=rolling)
    system = DynamicSystem.build(model, excitation, speed_rpm, damping=damping if modal is None else base,
                                 modal_damping=modal, rolling_stiffness=rolling, static=point.static,
                                 harmonics=harmonics,
                                 tolerance=tolerance)
    source = model.settings.mesh_stiffness
    choices = {
        "structural_damping": kind, "structural_damping_ratio": zeta,
        "structural_damping_frequencies_Hz": list(freqs) if kind == "rayleigh" else [],
        "structural_damping_modes": int(model.settings.modes) if kind == "modal" else 0,
        "mesh_damping_ratio": float(model.mesh.damping_ratio),
        "mesh_stiffness_source": source if source != "ltca" else "ltca (mean k_m of this LTCA at the torque)",
        "dof": int(model.n_dof), "free_dof": int(model.free.sum()),
        "torsional_boundary": model.torsional_boundary,
    }
    return {"model": model, "excitation": excitation, "system": system, "damping": damping,
            "rolling_stiffness": rolling, "static": point.static, "point": point, "choices": choices}


def _solve(system, solver, *, harmonics, samples, steps_per_mesh, alpha, stability, tolerance, max_periods):
    if solver == "harmonic_balance":
        from .harmonic_balance import solve_harmonic_balance
        return solve_harmonic_balance(system, harmonics=harmonics, samples_per_period=samples, stability=stability)
    from . import newmark, newmark_reduced  # newmark: on the checked reduced basis; newmark_full: the reference
    integrate = newmark.integrate_newmark if solver == "newmark_full" else newmark_reduced.integrate_newmark_checked
    return integrate(system, steps_per_mesh=steps_per_mesh, alpha=alpha, tolerance=tolerance,
                             max_periods=max_periods)


def run_dynamics(case, speed_rpm=None, torques=None, errors=None, solver="hb", harmonics=None, ltca=None, *,
                 mesh_stiffness="secant",
                 samples_per_mesh=SAMPLES_PER_MESH, steps_per_mesh=STEPS_PER_MESH, alpha=0.0, stability=True,
                 tolerance=1e-6, max_periods=500, on_unstable="error", ltca_settings=None, cache=None, progress=None,
                 error_estimate=True, coarse_ltca=None):
    """Dynamic response of ``case`` at one pinion speed and one or more output torques.

    Parameters
    ----------
    case : Case or str
        Case or built-in case name.
    speed_rpm : float, optional
        Pinion speed [r/min] (default: the case's ``[system.power] speed_rpm``).
    torques : sequence of float, optional
        Output torques on the wheel [N m] (default: ``[system.power] torque_Nm``).
    errors : str or ErrorSet, optional
        Error set of the LTCA (default: the case's); with ``ltca`` given it must be that LTCA's set.
    solver : {"hb", "newmark", "newmark-full"}
        Harmonic balance (exact up to the retained harmonics) or Newmark (``alpha`` < 0: HHT-α) from the static
        solution until periodic, on the reduced basis that passes its check (`newmark_reduced`) or, ``newmark-full``,
        on all free DOFs (the reference).
    harmonics : int, optional
        Harmonics of the excitation cycle (None: chosen from the spectrum of k_m and e_m).
    ltca : xarray.Dataset, optional
        LTCA results to use instead of running the LTCA.
    cache : str or path-like, optional
        LTCA result cache (``"default"``: ``$HELIXDYN_CACHE`` or ``~/.cache/helixdyn``; a folder; None: no
        cache): the LTCA at each operating torque is reused from it or computed and stored
        (`helixdyn.pipeline.ltca_excitation`). The Dataset says which (attributes ``ltca`` and ``ltca_detail``).
    samples_per_mesh, steps_per_mesh : int
        Samples per mesh period of the harmonic-balance record; Newmark time steps per mesh period.
    stability : bool
        Compute the Floquet multipliers (harmonic balance).
    on_unstable : {"error", "warn"}
        What a parametrically unstable operating point does: raise `InstabilityError`, or warn and mark it
        (``stable`` = False) in the Dataset.
    ltca_settings : dict, optional
        Changes to the case's LTCA model (positions_per_mesh, points_per_line, compliance, ...).
    progress : callable, optional
        ``progress(done, total)`` after each torque.
    mesh_stiffness : {"secant", "tangent"}
        The paper's k_m, e_m, or the tangent k_t, e_t of the LTCA force–approach relation at the load, with the
        same c_m (`linearisation`; LTCAs also at T(1 ± h)).
    error_estimate : bool
        Add ``<figure>_error`` for the headline figures (`accuracy`): two coarse solutions, at every other LTCA
        position and also at half the points per line, the solver's resolution halved with them.
    coarse_ltca : xarray.Dataset, optional
        The LTCA at half the positions per mesh and half the points per line (solution b of the estimate); by
        default it is computed (or reused from ``cache``) unless ``ltca`` is given, which leaves b out.

    Returns
    -------
    xarray.Dataset
        ``dynamics.nc`` content: dims ``torque`` × ``time`` / ``frequency`` / ``node`` × ``direction`` /
        ``bearing``; see `outputs.response_outputs` for the variables.
    """
    import xarray as xr

    from .linearisation import check_mesh_stiffness, keep_secant_damping, tangent_inputs
    from .outputs import response_outputs

    case, key, speed_rpm, torques = _checked_inputs(case, solver, on_unstable, speed_rpm, torques, harmonics,
                                                    samples_per_mesh, steps_per_mesh)
    start = _time.perf_counter()
    _check_given_ltca(ltca, errors)
    secant_k = None
    if check_mesh_stiffness(mesh_stiffness) == "tangent":
        ltca, secant_k = tangent_inputs(case, torques, errors, ltca, ltca_settings)
    if ltca is None:
        errors = case.errors(errors) if not hasattr(errors, "pinion") else errors  # validated before any work
    # the model at every torque first (LTCA given, reused from the cache or computed), then the solvers
    ops = [operating_point(case, torque, ltca, speed_rpm=speed_rpm, harmonics=harmonics, errors=errors, cache=cache,
                           ltca_settings=ltca_settings) for torque in torques]
    z1, mesh_periods, ltca_info = _ltca_info(case, ltca, ops, errors, torques)
    samples, response_h = _record_length(key, harmonics, ops, samples_per_mesh, mesh_periods)
    solve = dict(steps_per_mesh=int(steps_per_mesh), alpha=alpha, stability=stability, tolerance=tolerance,
                 max_periods=max_periods)
    per_torque, info = [], []
    for i, (torque, op) in enumerate(zip(torques, ops)):
        if secant_k:  # tangent mesh: the secant model's c_m
            keep_secant_damping(op, secant_k[float(torque)])
        resp = _solve_point(op["system"], key, torque, speed_rpm, on_unstable, harmonics=response_h[i],
                            samples=samples, **solve)
        out = response_outputs(resp, op["model"], torque, rolling_stiffness=op["rolling_stiffness"],
                               static_bearing_forces=op["static"].bearing_forces if op["static"] else None,
                               excitation_period=op["system"].period_time)
        per_torque.append(_with_static_dte(out, torque, speed_rpm))
        info.append({"resp": resp, "op": op, "series": op["system"].mesh})
        if progress is not None:
            progress(i + 1, len(torques))

    ds = xr.concat(per_torque, dim="torque", data_vars="all", coords="minimal", compat="override",
                   combine_attrs="override")
    ds = ds.assign_coords(torque=("torque", np.asarray(torques, float),
                                  {"units": "N m", "long_name": "output torque on the driven wheel"}))
    _add_run_info(ds, info, key)
    ds.attrs.update(_run_attrs(case, ltca, info[0]["op"], key, speed_rpm, z1, mesh_periods, ltca_info))
    ds.attrs.update(ltca_seconds=sum(op["point"].ltca_seconds for op in ops), run_seconds=_time.perf_counter() - start)
    if key == "harmonic_balance":
        ds.attrs["samples_per_mesh"] = int(samples_per_mesh)
    else:
        ds.attrs.update(steps_per_mesh=int(steps_per_mesh), newmark_alpha=float(alpha))
    ds.attrs["mesh_stiffness_model"] = mesh_stiffness
    if error_estimate:  # two coarse solutions, the solver's resolution halved with the LTCA's (`accuracy`)
        from .coarse import add_dynamics_errors
        half = None if harmonics is None else max(int(harmonics) // 2, 1)
        add_dynamics_errors(ds, ops, lambda system: _solve(
            system, key, harmonics=half, samples=None, steps_per_mesh=max(int(steps_per_mesh) // 2, 4), alpha=alpha,
            stability=False, tolerance=tolerance, max_periods=max_periods), case, errors, harmonics=half,
            cache=cache, ltca_settings=ltca_settings, coarse_ltca=coarse_ltca, tangent=secant_k is not None,
            responses=[i["resp"] for i in info])
        ds.attrs["run_seconds"] = _time.perf_counter() - start
    return ds


def _checked_inputs(case, solver, on_unstable, speed_rpm, torques, harmonics, samples_per_mesh, steps_per_mesh):
    """The case (loaded by name), the solver's key, the speed and the torques, each checked (`InputError`)."""
    from ..case import load_case
    if isinstance(case, str):
        case = load_case(case)
    key = SOLVERS.get(str(solver).lower())
    if key is None:
        raise InputError("solver", f"unknown solver {solver!r} (allowed: hb, newmark, newmark-full)")
    if on_unstable not in ("error", "warn"):
        raise InputError("on_unstable", f"{on_unstable!r} (allowed: error, warn)")
    from ..system.case_section import system_settings, system_table
    settings = system_settings(system_table(case))  # the validated [system] table: default speed and torque
    if speed_rpm is None:
        speed_rpm = settings.speed_rpm
        if not speed_rpm:
            raise InputError("speed_rpm", "give a pinion speed (system.power.speed_rpm or --speed-rpm)")
    speed_rpm = positive_values("speed_rpm", [speed_rpm], "r/min", "speed")[0]
    if torques is None:
        if settings.torque is None:
            raise InputError("torque", "give output torques (system.power.torque_Nm or --torque)")
        torques = [settings.torque]
    torques = list(distinct_positive_values("torque", list(np.atleast_1d(np.asarray(torques, dtype=object)))))
    if harmonics is not None and (int(harmonics) != harmonics or harmonics < 1):
        raise InputError("harmonics", f"must be an integer >= 1, got {harmonics!r}")
    for name, value in (("samples_per_mesh", samples_per_mesh), ("steps_per_mesh", steps_per_mesh)):
        if int(value) != value or value < 8:
            raise InputError(name, f"must be an integer >= 8, got {value!r}")
    return case, key, speed_rpm, torques


def _check_given_ltca(ltca, errors) -> None:
    """A given LTCA and an error set must agree."""
    if ltca is not None and errors is not None:
        name = errors if isinstance(errors, str) else getattr(errors, "name", None)
        given = ltca.attrs.get("error_set")
        if given is not None and name is not None and name != given:
            raise InputError("errors", f"'{name}' contradicts the error set '{given}' of the given LTCA")


def _ltca_info(case, ltca, ops, errors, torques):
    """(z1, mesh periods of the excitation cycle, the LTCA's attributes for the Dataset)."""
    z1 = int(case.pair.pinion.teeth)
    if ltca is not None:
        mesh_periods = int(ltca.attrs.get("mesh_periods", 1))
        z1 = int(ltca.attrs.get("pinion_teeth", z1))
        info = {"error_set": str(ltca.attrs.get("error_set", "")),
                "ltca_compliance": str(ltca.attrs.get("compliance", "")),
                "ltca_positions_per_mesh": int(ltca.attrs.get("positions_per_mesh", 0))}
    else:
        ex = ops[0]["excitation"]
        cycle = ex.pinion_angle.size * (ex.pinion_angle[1] - ex.pinion_angle[0])
        mesh_periods = int(round(cycle * z1 / (2 * math.pi)))
        lmodel = ops[0]["point"].ltca_model
        info = {"error_set": errors.name, "ltca_compliance": lmodel.compliance,
                "ltca_positions_per_mesh": int(lmodel.positions_per_mesh)}
    how = [op["point"].ltca for op in ops]
    info["ltca"] = how[0] if len(set(how)) == 1 else "; ".join(f"{t:g} N m: {h}" for t, h in zip(torques, how))
    info["ltca_detail"] = "; ".join(dict.fromkeys(op["point"].ltca_detail for op in ops))
    return z1, mesh_periods, info


def _record_length(key, harmonics, ops, samples_per_mesh, mesh_periods):
    """One record length for every torque (so they share the time axis), enough for every harmonic kept, and
    the harmonics of each torque's response (Newmark resolves every harmonic of the series; H is the HB's)."""
    table = max(op["excitation"].pinion_angle.size for op in ops)
    h_max = int(harmonics) if harmonics is not None else (table - 1) // 2
    response_h = [harmonics] * len(ops)
    if key == "harmonic_balance" and harmonics is None:
        response_h = [op["system"].mesh.response_harmonics() for op in ops]
        h_max = max([h_max] + response_h)
    samples = max(int(samples_per_mesh) * mesh_periods, 2 * h_max + 2)
    return -(-samples // table) * table, response_h  # every LTCA position is a sample (the force is read there)


def _solve_point(system, key, torque, speed_rpm, on_unstable, **solve):
    """The response at one operating point; what did not converge raises, an unstable point raises or warns."""
    from .solution import ParametricInstabilityWarning
    with warnings.catch_warnings(record=True) as caught:  # re-issued below once, with the operating point
        warnings.simplefilter("always")
        try:
            resp = _solve(system, key, **solve)
        except ConvergenceError as exc:
            raise ConvergenceError(f"{key} at {torque:g} N m, {speed_rpm:g} r/min did not converge: {exc}") from exc
    for w in caught:
        text = str(w.message)
        if not (issubclass(w.category, ParametricInstabilityWarning) or "did not reach a periodic state" in text
                or "teeth would separate" in text):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    conv = resp.convergence or {}
    if conv.get("converged") is False:
        change = conv.get("last_change") or float("nan")
        raise ConvergenceError(f"newmark at {torque:g} N m, {speed_rpm:g} r/min did not reach a periodic state: "
                               f"period-to-period change {change:.3g} > tolerance {solve['tolerance']:g} after "
                               f"{conv.get('periods_to_converge', solve['max_periods'])} periods (little damping or "
                               "a near-unstable point; raise max_periods or use the harmonic balance)")
    stab = resp.stability or {}
    if stab and not stab.get("stable", True):
        msg = (f"parametrically unstable at {torque:g} N m, {speed_rpm:g} r/min: largest Floquet multiplier "
               f"|mu| = {stab.get('floquet_max_abs', float('nan')):.4f} > 1 (the mesh-stiffness variation "
               "pumps energy into a mode faster than damping removes it; change the speed or add damping)")
        if on_unstable == "error":
            raise InstabilityError(msg)
        warnings.warn(msg, RuntimeWarning, stacklevel=3)
    return resp


def _with_static_dte(out, torque, speed_rpm):
    """One torque's outputs with the quasi-static DTE, warning where the linear mesh force falls below zero."""
    k, e = out["mesh_stiffness"].values, out["mesh_error"].values
    out["static_dte"] = (("time",), float(out.static_mesh_force) / k + e, {
        "units": "m", "direction": out.dte.attrs["direction"], "long_name": "quasi-static DTE",
        "description": "quasi-static DTE P/k_m(θ) + e_m(θ): the static mesh deflection at the same angle "
                       "(equals the LTCA's LSTE, Eqs. 4-6)"})
    if float(out.min_mesh_force) < 0:
        warnings.warn(f"{torque:g} N m, {speed_rpm:g} r/min: the mesh force falls to "
                      f"{float(out.min_mesh_force):.4g} N < 0 — the teeth would separate, which the linear "
                      "model does not follow (results beyond that point are not physical)",
                      RuntimeWarning, stacklevel=3)
    return out


def _run_attrs(case, ltca, op, key, speed_rpm, z1, mesh_periods, ltca_info) -> dict:
    """The Dataset's attributes: case, speed, solver, the LTCA's, the excitation and the model choices."""
    return {
        "title": "helixdyn dynamic response (paper section 3, Figs 14-17)",
        "case": case.name, "speed_rpm": speed_rpm, "solver": key, **ltca_info,
        "excitation_mesh_periods": mesh_periods, "pinion_teeth": z1,
        "wheel_teeth": int(ltca.attrs.get("wheel_teeth", case.pair.wheel.teeth)) if ltca is not None
        else int(case.pair.wheel.teeth),
        "excitation_period_s": op["system"].period_time,
        "dte_definition": "mesh deflection delta = V^T q along the contact normal, relative to the rigid "
                          "kinematics; quasi-statically delta = P/k_m + e_m = the LTCA's LSTE",
        "software": "helixdyn", "citation": getattr(case, "citation", ""),
        **{k: (v if not isinstance(v, list) else np.asarray(v, float)) for k, v in op["choices"].items()},
    }


def _number(v):
    return float(v) if isinstance(v, (bool, np.bool_, int, float, np.integer, np.floating)) else None


def _add_run_info(ds, info, solver):
    """Per-torque solver figures: harmonics, truncation error, convergence, stability, time, c_m, k̄."""
    rows = []
    for it in info:
        r, s = it["resp"], it["series"]
        row = {"series_harmonics": s.harmonics,
               "series_truncation_stiffness": s.truncation_error.get("stiffness", np.nan),
               "series_truncation_error": s.truncation_error.get("error", np.nan),
               "mean_mesh_stiffness": s.mean_stiffness,
               "mesh_damping": it["op"]["system"].mesh_damping,
               "solve_seconds": float(r.elapsed)}
        for group, d in (("setting", r.settings or {}), ("convergence", r.convergence or {}),
                         ("stability", r.stability or {})):
            for k, v in d.items():
                n = _number(v)
                if n is not None:
                    row[f"{group}_{k}"] = n
        rows.append(row)
    keys = sorted({k for row in rows for k in row})
    units = {"mean_mesh_stiffness": "N/m", "mesh_damping": "N s/m", "solve_seconds": "s", "setting_time_step": "s",
             "setting_fundamental_Hz": "Hz", "stability_max_frequency_Hz": "Hz", "stability_highest_mode_Hz": "Hz",
             "stability_growth_rate": "1/s", "convergence_min_mesh_force": "N", "convergence_step_time_us": "us",
             "convergence_setup_time": "s"}
    names = {"series_harmonics": ("harmonics H", "harmonics H of the k_m, e_m Fourier series of the excitation cycle"),
             "series_truncation_stiffness": ("k_m energy above H", "relative energy of the k_m fluctuation above H"),
             "series_truncation_error": ("e_m energy above H", "relative energy of the e_m fluctuation above H"),
             "mean_mesh_stiffness": ("mean mesh stiffness k̄", "mean mesh stiffness k̄ (normal direction)"),
             "mesh_damping": ("mesh damping c_m", "mesh damping c_m = 2 ζ_m sqrt(k̄ m_e)"),
             "solve_seconds": ("solver wall time", "solver wall time")}
    for k in keys:
        what = k.split("_", 1)[-1].replace("_", " ")
        short, sentence = names.get(k, (what, f"{solver} {k.split('_', 1)[0]}: {what}"))
        ds[k] = (("torque",), np.array([row.get(k, np.nan) for row in rows], float),
                 {"units": units.get(k, "1"), "long_name": short, "description": sentence})
    # harmonic balance: the Floquet multipliers; Newmark: reaching a periodic state means the point is stable
    stable = [bool((it["resp"].stability or {}).get("stable", (it["resp"].convergence or {}).get("converged", True)))
              for it in info]
    ds["stable"] = (("torque",), np.array(stable), {"units": "1", "long_name": "parametrically stable",
                                                                  "description": "parametrically stable "
                                                    "(all Floquet multipliers inside the unit circle; Newmark: a "
                                                    "periodic state was reached)"})
    ds["contact_loss"] = (("torque",), ds.min_mesh_force.values < 0, {"units": "1", "long_name": "contact loss",
                          "description": "mesh force falls below zero somewhere in the period"})
