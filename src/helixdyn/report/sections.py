"""The content of the ``helixdyn study`` report: one function per section, from a `Study` to a `Section`.

Sections, in order: the case (gear data in the layout of the paper's Table 1, errors and modifications, the
system layout sketch, every assumption with its reasoning), ISO 1328 tolerances, ISO 6336 stiffness and a
Monte Carlo tolerance study (`tolerance_part.py`), the LTCA (Figs 5-7 and 11-13 equivalents, contact patterns,
per-torque table), the system (static reactions,
modes with mesh strain-energy shares, mesh mode shapes, interference diagram), the dynamics (Figs 14-17
equivalents, the Fig. 8 RMS DTE map) and the provenance (model choices, solver settings, convergence,
versions, run times, the command line). Each part whose analysis failed says so in one line with the reason.

The system and dynamics sections' content is in `system_part.py` and `dynamics_part.py`.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .html import Document, Section

SECTIONS = ("case", "iso", "ltca", "system", "dynamics", "provenance")

#: Paper figure numbers of the LTCA curves per error set of yuan2018
_LTCA_FIGURES = {"short": {"mesh_stiffness": 5, "lste": 6, "lcme": 7},
                 "long": {"mesh_stiffness": 11, "lste": 12, "lcme": 13}}
_QUANTITY = {"mesh_stiffness": "Time-varying mesh stiffness k_m", "lste": "Loaded static transmission error (LSTE)",
             "lcme": "Loaded composite mesh error e_m (LCME)"}


def _paper(case) -> bool:
    return case.name == "yuan2018"


def _guard(section: Section, what: str, function, ident: str | None = None):
    """Run `function(section)`; a failure while drawing or tabulating becomes one 'failed' line."""
    try:
        function(section)
    except Exception as exc:  # the rest of the report is still written
        text = " ".join(str(exc).split()) or type(exc).__name__
        section.failed(what, f"{type(exc).__name__}: {text}", ident)


# ---- 1. the case ---------------------------------------------------------------------------------------------
def _signed_helix(pair, gear) -> float:
    deg = math.degrees(pair.helix_angle)
    return {"right": deg, "left": -deg}.get(gear.hand, 0.0)


def gear_table(pair) -> list[dict]:
    """Rows of the paper's Table 1 (parameter, driving gear, driven gear) plus the data helixdyn also uses."""
    p, w = pair.pinion, pair.wheel

    def row(name, f, fmt="{:g}"):
        return {"Parameter": name, "Driving gear (pinion)": fmt.format(f(p)), "Driven gear (wheel)": fmt.format(f(w))}
    return [
        row("Tooth number", lambda g: g.teeth),
        row("Normal module (mm)", lambda g: pair.normal_module * 1e3),
        row("Normal pressure angle (°)", lambda g: math.degrees(pair.normal_pressure_angle)),
        row("Helix angle (°)", lambda g: _signed_helix(pair, g)),
        row("Addendum coefficient", lambda g: g.addendum_coefficient),
        row("Bottom clearance coefficient", lambda g: g.dedendum_coefficient - g.addendum_coefficient, "{:.4g}"),
        row("Tooth width (mm)", lambda g: pair.face_width * 1e3),
        row("Profile shift coefficient", lambda g: g.profile_shift),
        row("Basic rack root radius / m_n", lambda g: g.root_radius_coefficient),
        row("Bore diameter (mm)", lambda g: g.bore_diameter * 1e3),
        row("Young's modulus (GPa), Poisson's ratio", lambda g: (g.material.youngs_modulus / 1e9,
                                                                 g.material.poisson_ratio), "{0[0]:g}, {0[1]:g}"),
        row("Density (kg/m³)", lambda g: g.material.density),
    ]


_COMPONENTS = ("profile", "helix", "pitch", "accumulated_pitch", "runout", "tip_relief", "root_relief",
               "crowning", "end_relief")


def error_rows(case, names) -> list[dict]:
    """One row per deviation or modification of each error set (amplitudes along the stated direction)."""
    rows = []

    def add(set_name, gear_name, errs):
        for comp in _COMPONENTS:
            c = getattr(errs, comp)
            if c is None:
                continue
            extra = []
            if c.length:
                extra.append(f"length {c.length * 1e3:g} mm")
            if c.phase:
                extra.append(f"phase {math.degrees(c.phase):g}°")
            if c.values:
                extra.append(f"{len(c.values)} tabulated values")
            rows.append({"set": set_name, "gear": gear_name, "component": comp.replace("_", " "), "shape": c.shape,
                         "amplitude [µm]": c.amplitude * 1e6, "direction": c.direction, "notes": ", ".join(extra)})
    for g in ("pinion", "wheel"):
        add("modifications (all sets)", g, case.modifications[g])
    for name in names:
        es = case.error_sets[name]
        before = len(rows)
        for g in ("pinion", "wheel"):
            add(name, g, getattr(es, g))
            f = getattr(es, g).flanks
            if f is not None:
                rows.append({"set": name, "gear": g, "component": "measured flanks", "shape": "measurement",
                             "amplitude [µm]": float(np.ptp(f.offset)) * 1e6, "direction": "normal",
                             "notes": f.note.split(": ", 1)[-1].replace(f.source, Path(f.source).name)})
        if len(rows) == before and not (es.misalignment.in_plane or es.misalignment.out_of_plane):
            rows.append({"set": name, "gear": "both", "component": "none (error-free flanks)", "shape": "",
                         "amplitude [µm]": 0.0, "direction": "", "notes": ""})
        mis = es.misalignment
        if mis.in_plane or mis.out_of_plane:
            rows.append({"set": name, "gear": "pair", "component": "misalignment", "shape": "linear",
                         "amplitude [µm]": mis.across_face(case.pair) * 1e6, "direction": "across the face",
                         "notes": f"f_Σδ {mis.in_plane * 1e6:g} µm, f_Σβ {mis.out_of_plane * 1e6:g} µm"})
    return rows


def node_rows(model) -> list[dict]:
    """Named nodes of the system model with their role and position."""
    roles = {}
    for name, b in model.bearings.items():
        roles[model.nodes[b.node_dof // 6].name] = f"bearing {name}"
    for name, v in model.rolling_bearings.items():
        roles[v[0]] = f"rolling bearing {name}"
    if model.mesh is not None:
        roles[model.mesh.pinion_node] = "gear (pinion)"
        roles[model.mesh.wheel_node] = "gear (wheel)"
    if model.input_node:
        roles[model.input_node] = "power in"
    if model.output_node:
        roles[model.output_node] = "power out"
    rows = []
    for nd in model.nodes:
        if "#" in nd.name:
            continue
        rows.append({"node": nd.name, "shaft": nd.shaft or "", "role": roles.get(nd.name, "shaft node"),
                     "x [mm]": nd.position[0] * 1e3, "y [mm]": nd.position[1] * 1e3, "z [mm]": nd.position[2] * 1e3})
    return rows


def case_section(doc: Document, study) -> Section:
    """Section 1: gear data (Table 1 layout), derived geometry, errors and modifications, separation maps, the
    system layout sketch and node table, every assumption of the case file."""
    case = study.case
    s = doc.section("case", _TITLES["case"])
    s.paragraph(f"{case.name}: {case.title}" if case.title else case.name)
    if case.citation:
        s.paragraph(f"Source: {case.citation}", "muted")
    s.heading("Gear data (layout of the paper's Table 1)", "gear-data-heading")
    s.table("gear-data", gear_table(case.pair), "Gear data of the case file; helix angle signed by hand "
            "(right-hand positive)", header_column=True)
    summary = [{"quantity": k, "value": ", ".join(f"{x:.4f}" for x in v) if isinstance(v, tuple) else v}
               for k, v in case.pair.summary().items()]
    s.table("derived-geometry", summary, "Derived geometry (pinion, wheel where two values are given)")
    s.heading("Errors and modifications", "errors-heading")
    rows = error_rows(case, study.ltca_sets)
    s.table("errors", rows, "Deviations of each error set and the modifications applied in every set "
            "(amplitude along the measuring direction given in the case file)")
    for name in study.ltca_sets:
        desc = case.error_sets[name].description
        if desc:
            s.paragraph(f"Error set {name}: {desc}", "muted")
    for name in study.ltca_sets:
        ds = study.get(f"ltca:{name}")
        if ds is None:
            continue
        fig_no = " (paper Fig. 4)" if _paper(case) and name == "short" else ""

        def sep(sec, ds=ds, name=name, fig_no=fig_no):
            from ..figures.ltca import plot_separation
            fig = plot_separation(ds)
            fig.axes[0].set_title(f"Initial separation ε on the plane of action, errors: {name}{fig_no}")
            sec.figure(f"fig-separation-{name}", fig, f"Initial separation (errors + modifications) on the plane of "
                       f"action over the first mesh period, error set {name}{fig_no}.")
        _guard(s, f"Separation map of error set {name}", sep)
    s.heading("System layout", "layout-heading")
    system = study.get("system")
    if system is None:
        s.failed("The system layout", study.reason("system"), "failed-layout")
    else:
        model = system["model"]

        def sketch(sec):
            from ..figures.system import layout_sketch
            sec.figure("fig-layout", layout_sketch(model, case.pair, f"System layout of {case.name}, drawn from "
                       f"the system model ({model.n_dof} DOF)" + (" — cf. paper Fig. 3" if _paper(case) else "")),
                       "Shafts (outer diameter to scale), bearings (blue), gears (tip diameter × face width), "
                       "power nodes (red arrows), in the plane of the shaft axes.")
            sec.table("system-nodes", node_rows(model), "Named nodes of the system model")
        _guard(s, "The system layout", sketch)
    s.heading("Assumptions", "assumptions-heading")
    s.paragraph("Every value the source does not give, with its reasoning, as listed in the case file.")
    assumptions = [("case", a) for a in case.assumptions]
    assumptions += [("system", a) for a in ((case.raw.get("system") or {}).get("assumptions") or ())]
    if assumptions:
        s.items([f"[{where}] {a}" for where, a in assumptions], "assumptions", ident="assumptions")
    else:
        s.paragraph("The case file lists no assumptions.", "muted")
    return s


# ---- 2. ISO --------------------------------------------------------------------------------------------------
def iso_section(doc: Document, study) -> Section:
    """Section 2: ISO 1328-1:1995 tolerances of both gears and the ISO 6336-1 method B stiffness."""
    s = doc.section("iso", _TITLES["iso"])
    case, grade = study.case, study.options.grade

    def tolerances(sec):
        from ..gear import iso1328
        pair = case.pair
        rows, values = [], {}
        for name, g in (("pinion", pair.pinion), ("wheel", pair.wheel)):
            d = 2e3 * pair.reference_radius(g)
            values[name] = (iso1328.tolerances_1995(pair.normal_module * 1e3, d, pair.face_width * 1e3, grade,
                                                    tabulated=False),
                            iso1328.tolerances_1995(pair.normal_module * 1e3, d, pair.face_width * 1e3, grade,
                                                    tabulated=True))
        for key in values["pinion"][0]:
            rows.append({"tolerance": key.replace("_um", "").replace("_", " "),
                         "pinion formula [µm]": values["pinion"][0][key],
                         "pinion tabulated [µm]": values["pinion"][1][key],
                         "wheel formula [µm]": values["wheel"][0][key],
                         "wheel tabulated [µm]": values["wheel"][1][key]})
        sec.table("iso1328", rows, f"ISO 1328-1:1995 tolerances, grade {grade} (formula at the actual m_n, d, b; "
                  "tabulated: size-range geometric means, rounded as the standard's tables); F_r per ISO 1328-2")

    def stiffness(sec):
        from ..gear import iso6336
        st = iso6336.pair_mesh_stiffness(case.pair)
        names = {"c_th_prime": "c'_th, theoretical single stiffness", "c_prime": "c', single stiffness",
                 "c_gamma_alpha": "c_γα, mean mesh stiffness per face width",
                 "c_gamma_beta": "c_γβ = 0.85 c_γα"}
        width, whole = "per unit face width [N/(mm·µm)]", "whole face [N/µm]"  # one unit per column
        rows = [{"quantity": names[k], width: st[k],
                 whole: st["transverse_N_per_m"] * 1e-6 if k == "c_gamma_alpha" else ""}
                for k in names if k in st]
        rows[[r["quantity"] for r in rows].index(names["c_gamma_alpha"])]["quantity"] += " (× b: transverse)"
        rows.append({"quantity": "c_γα b / cos²β_b, along the contact normal", width: "",
                     whole: st["normal_N_per_m"] * 1e-6})
        ltca = study.get(f"ltca:{study.system_set}")
        if ltca is not None:
            t = float(ltca.torque.values[-1])
            km = float(ltca.mesh_stiffness.sel(torque=t).mean())
            rows.append({"quantity": f"for comparison: LTCA mean k_m at {t:g} N·m (errors {study.system_set})",
                         width: "", whole: km * 1e-6})
        sec.table("iso6336", rows, "ISO 6336-1 method B reference stiffness (the values `helixdyn iso` prints)")
    _guard(s, "ISO 1328 tolerances", tolerances, "failed-iso1328")
    _guard(s, "ISO 6336 stiffness", stiffness, "failed-iso6336")
    from .tolerance_part import tolerance_part
    tolerance_part(s, study, _guard)
    from .measurement_part import inspection_part
    inspection_part(s, study, _guard)
    return s


# ---- 3. LTCA -------------------------------------------------------------------------------------------------
def ltca_section(doc: Document, study) -> Section:
    """Section 3: per error set the per-torque table, k_m / LSTE / LCME curves, contact patterns."""
    from ..contact.ltca import summarize
    from ..figures import ltca as plots
    from ..figures.contact_pattern import plot_contact_pattern
    s = doc.section("ltca", _TITLES["ltca"])
    case = study.case
    shown = [n for n in study.ltca_sets if n in study.options.error_sets] or list(study.ltca_sets)
    for name in shown:
        s.heading(f"Error set {name}", f"ltca-{name}")
        ds = study.get(f"ltca:{name}")
        if ds is None:
            s.failed(f"The LTCA with error set {name}", study.reason(f"ltca:{name}"), f"failed-ltca-{name}")
            continue
        s.paragraph(f"{ds.pinion_angle.size} engagement positions over {ds.attrs.get('mesh_periods', 1)} mesh "
                    f"period(s) × {ds.torque.size} output torques; compliance {ds.attrs.get('compliance')}, local "
                    f"contact law {ds.attrs.get('local_contact')}; all mesh quantities along the contact normal.")
        s.table(f"ltca-table-{name}", summarize(ds), f"Per output torque, error set {name}")
        numbers = _LTCA_FIGURES.get(name, {}) if _paper(case) else {}
        for var in ("mesh_stiffness", "lste", "lcme"):
            def curves(sec, var=var, ds=ds, name=name, numbers=numbers):
                fig = plots.plot_curves(ds, var)
                n = numbers.get(var)
                tag = f"Fig. {n} — " if n else ""
                fig.axes[0].set_title(f"{tag}{_QUANTITY[var]}, errors: {name}", fontsize=10)
                leg = fig.axes[0].get_legend()
                if leg is not None:
                    leg.set_title("output torque [N·m]")
                sec.figure(f"fig-{var.replace('_', '-')}-{name}", fig,
                           f"{_QUANTITY[var]} against pinion angle, one curve per output torque, error set {name}"
                           + (f" (equivalent of the paper's Fig. {n})." if n else "."))
            _guard(s, f"{_QUANTITY[var]} figure ({name})", curves)
        t = ds.torque.values

        def pattern(sec, ds=ds, name=name, t=t):
            light, full = float(t.min()), float(t.max())
            fig = plot_contact_pattern(ds, torque=[light, full] if light != full else [full])
            if fig._suptitle is not None:  # above the panel titles
                fig._suptitle.set_y(1.03)
            sec.figure(f"fig-contact-{name}", fig, f"Contact pattern at light ({light:g} N·m) and full ({full:g} N·m) "
                       f"load: peak load intensity over the cycle on the pinion flank, error set {name}.")
        _guard(s, f"Contact patterns ({name})", pattern)
    from .measurement_part import comparison_part
    comparison_part(s, study, _guard)
    from .design_part import design_part
    design_part(s, study, _guard)
    return s


# ---- 4. system and 5. dynamics (system_part.py, dynamics_part.py) -----------------------------------------------
def system_section(doc: Document, study) -> Section:
    """Section 4: static reactions, mode table, mesh mode shapes, interference diagram and crossing speeds."""
    from .system_part import system_part
    s = doc.section("system", _TITLES["system"])
    system_part(s, study, _guard)
    return s


def dynamics_section(doc: Document, study) -> Section:
    """Section 5: the dynamics at the operating points (tables, Figs 14-17) and the Fig. 8 RMS DTE map."""
    from .dynamics_part import dynamics_part
    s = doc.section("dynamics", _TITLES["dynamics"])
    dynamics_part(s, study, _guard, _paper(study.case))
    return s


# ---- 6. provenance (provenance_part.py) ---------------------------------------------------------------------
def provenance_section(doc: Document, study, report_seconds: float | None = None) -> Section:
    """Section 6: model choices, convergence figures, study settings, run times, versions, the command line."""
    from .provenance_part import provenance_part
    s = doc.section("provenance", _TITLES["provenance"])
    provenance_part(s, study, report_seconds)
    return s


_TITLES = {"case": "1. The case", "iso": "2. ISO 1328 tolerances, ISO 6336 stiffness, tolerance study",
           "ltca": "3. Loaded tooth contact analysis", "system": "4. Gear–shaft–bearing system",
           "dynamics": "5. Dynamic response", "provenance": "6. Provenance"}


def build_document(study) -> Document:
    """The whole report of a `Study` as a `Document` (figures drawn in `helixdyn.figures.style.STYLE`)."""
    import datetime
    import time

    from ..figures.style import style
    t0 = time.perf_counter()
    doc = Document(f"helixdyn study — {study.case.name}",
                   f"{study.case.title} · generated "
                   f"{datetime.datetime.now(datetime.UTC).strftime('%Y-%m-%d %H:%M UTC')}"
                   f" by helixdyn")
    builders = {"case": case_section, "iso": iso_section, "ltca": ltca_section, "system": system_section,
                "dynamics": dynamics_section,
                "provenance": lambda d, st: provenance_section(d, st, time.perf_counter() - t0)}
    with style():
        for ident in SECTIONS:
            n = len(doc.sections)
            try:
                builders[ident](doc, study)
            except Exception as exc:  # a section that cannot be written says so; the others still are
                del doc.sections[n:]
                text = " ".join(str(exc).split()) or type(exc).__name__
                doc.section(ident, _TITLES[ident]).failed("This section", f"{type(exc).__name__}: {text}",
                                                          f"failed-{ident}")
    return doc
