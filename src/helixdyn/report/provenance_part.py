"""The report's provenance section (6): model choices, convergence figures, the study's settings, run times,
software versions and the command line that reproduces the report."""
from __future__ import annotations

import numpy as np


def provenance_part(s, study, report_seconds: float | None = None) -> None:
    """Add section 6's content to the section `s`."""
    s.table("model-choices", model_choices(study), "Model choices")
    conv = convergence_rows(study)
    if conv:
        s.table("convergence", conv, "Convergence figures")
    settings = [{"setting": k.replace("_", " "), "value": ", ".join(_text(x) for x in v) if isinstance(v, tuple)
                 else _text(v)} for k, v in vars(study.options).items()]
    s.table("solver-settings", settings, "Study settings (options of helixdyn study)")
    times = [{"stage": name, "status": "ok" if st.ok else f"failed: {st.error}", "time [s]": st.seconds}
             for name, st in study.stages.items()]
    times.append({"stage": "analyses in total", "status": "", "time [s]": study.seconds})
    if report_seconds is not None:
        times.append({"stage": "figures and tables of the report", "status": "", "time [s]": report_seconds})
    s.table("run-times", times, "Run time per stage (wall clock)")
    from .study import versions
    s.table("versions", [{"package": k, "version": v} for k, v in versions().items()], "Software versions")
    s.heading("Command line that reproduces this report", "command-heading")
    s.code(study.command or "helixdyn study " + study.case.name)


def model_choices(study) -> list[dict]:
    """The LTCA model, the system's mesh stiffness, the dynamics' and the sweep's settings, one row each."""
    case, o = study.case, study.options
    m = case.ltca.model
    choices = [{"item": "case source", "value": case.source or case.name},
               {"item": "LTCA error sets", "value": ", ".join(study.ltca_sets)},
               {"item": "LTCA model", "value": f"compliance {m.compliance}, local contact {m.local_contact}, "
                f"{o.positions_per_mesh or m.positions_per_mesh} positions per mesh, {m.points_per_line} points per "
                f"line, cycle {m.cycle}, tolerance {m.tolerance:g}"},
               {"item": "system mean mesh stiffness", "value": (study.get("system") or {}).get("stiffness").detail
                if study.get("system") else study.reason("system")}]
    ds = study.get("dynamics")
    if ds is not None:
        a = ds.attrs
        for key in ("solver", "structural_damping", "structural_damping_ratio", "structural_damping_frequencies_Hz",
                    "mesh_damping_ratio", "mesh_stiffness_source", "torsional_boundary", "dof", "free_dof",
                    "samples_per_mesh"):
            if key in a:
                v = a[key]
                text = ", ".join(_text(float(x)) for x in np.ravel(v)) if np.ndim(v) else _text(v)
                choices.append({"item": f"dynamics: {key.replace('_', ' ')}", "value": text})
    sw = study.get("sweep")
    if sw is not None:
        choices.append({"item": "sweep", "value": f"errors {sw.attrs.get('error_set')}, "
                        f"mesh {sw.attrs.get('mesh_model')}, "
                        f"solver {sw.attrs.get('solver')}, {sw.speed.size} speeds {float(sw.speed[0]):g}..."
                        f"{float(sw.speed[-1]):g} r/min × {sw.torque.size} torques, workers {sw.attrs.get('workers')}"})
    return choices


def convergence_rows(study) -> list[dict]:
    """Per LTCA error set, dynamics torque and the sweep: the figures that show the solutions converged."""
    ds, sw = study.get("dynamics"), study.get("sweep")
    conv = []
    for name in study.ltca_sets:
        d = study.get(f"ltca:{name}")
        if d is None:
            continue
        res = float(np.nanmax(d.complementarity_residual.values)) if "complementarity_residual" in d else float("nan")
        conv.append({"analysis": f"LTCA {name}", "figure": "largest complementarity residual / largest "
                     "solver iterations", "value": f"{res:.3g} / {int(np.nanmax(d.solver_iterations.values))}"})
    if ds is not None:
        for t in ds.torque.values:
            d = ds.sel(torque=t)
            parts = [f"H = {int(d.series_harmonics)}"]
            for var, label in (("series_truncation_stiffness", "k_m series truncation"),
                               ("series_truncation_error", "e_m series truncation"),
                               ("convergence_last_harmonic_ratio", "|δ_H| / max |δ_n|"),
                               ("convergence_residual", "HB residual"),
                               ("stability_floquet_max_abs", "max |Floquet multiplier|")):
                if var in d:
                    parts.append(f"{label} {float(d[var]):.4g}")
            conv.append({"analysis": f"dynamics {float(t):g} N·m", "figure": "harmonics, truncation, residual, "
                         "stability",
                         "value": ", ".join(parts)})
    if sw is not None and "last_harmonic_ratio" in sw:
        conv.append({"analysis": "sweep", "figure": "largest |δ_H| / max |δ_n| over the map",
                     "value": f"{float(sw.last_harmonic_ratio.max()):.3g}"})
    return conv


def _text(v) -> str:
    if v is None:
        return "default"
    return f"{v:g}" if isinstance(v, float) else str(v)
