"""The content of the ``helixdyn study`` report: one function per section, from a `Study` to a `Section`.

Sections, in order: the case (gear data in the layout of the paper's Table 1, errors and modifications, the
system layout sketch, every assumption with its reasoning), ISO 1328 tolerances, ISO 6336 stiffness and a
Monte Carlo tolerance study (`tolerance_part.py`), the LTCA (Figs 5-7 and 11-13 equivalents, contact patterns,
per-torque table), the system (static reactions,
modes with mesh strain-energy shares, mesh mode shapes, interference diagram), the dynamics (Figs 14-17
equivalents, the Fig. 8 RMS DTE map) and the provenance (model choices, solver settings, convergence,
versions, run times, the command line). Each part whose analysis failed says so in one line with the reason.

The module is long because it holds the whole text of the report, one function per section, in report order.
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
_DYN_FIGURES = {300.0: (14, 16), 2500.0: (15, 17)}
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
            from .. import plots
            fig = plots.plot_separation(ds)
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
            from .figures import layout_sketch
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
        rows = [{"quantity": names[k], "value": st[k], "unit": "N/(mm·µm)"} for k in names if k in st]
        rows.append({"quantity": "c_γα b, transverse plane of action", "value": st["transverse_N_per_m"],
                     "unit": "N/m"})
        rows.append({"quantity": "c_γα b / cos²β_b, along the contact normal", "value": st["normal_N_per_m"],
                     "unit": "N/m"})
        ltca = study.get(f"ltca:{study.system_set}")
        if ltca is not None:
            t = float(ltca.torque.values[-1])
            km = float(ltca.mesh_stiffness.sel(torque=t).mean())
            rows.append({"quantity": f"for comparison: LTCA mean k_m at {t:g} N·m (errors {study.system_set})",
                         "value": km, "unit": "N/m"})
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
    from .. import plots
    from ..contact.ltca import summarize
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
            fig = plots.plot_contact_pattern(ds, torque=[light, full] if light != full else [full])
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


# ---- 4. system -----------------------------------------------------------------------------------------------
def system_section(doc: Document, study) -> Section:
    """Section 4: static reactions, mode table, mesh mode shapes, interference diagram and crossing speeds."""
    s = doc.section("system", _TITLES["system"])
    system = study.get("system")
    if system is None:
        s.failed("The system analysis (static, modes)", study.reason("system"), "failed-system")
    else:
        model, k, static, modes = system["model"], system["stiffness"], system["static"], system["modes"]
        s.paragraph(f"{model.n_dof} DOF; mean mesh stiffness {k.value:.4g} N/m along the contact normal ({k.detail}).")
        s.heading("Static reactions", "static-heading")
        if static is None:
            s.paragraph("No torque in [system.power]: no static load case.", "muted")
        else:
            rows = []
            for name, f in static.bearing_forces.items():
                rows.append({"bearing": name, "node": static._bearing_node(name), "F_x [N]": f[0], "F_y [N]": f[1],
                             "F_z [N]": f[2], "M_x [N·m]": f[3], "M_y [N·m]": f[4]})
            s.table("static-reactions", rows, f"Bearing reactions on the shafts at {static.output_torque:g} N·m "
                    "output torque (static solution K x = F, paper Eq. 8, mean mesh stiffness)")
            w = static.mesh_force_on_wheel
            s.paragraph(f"Mesh force W = {static.mesh_force:.1f} N along the flank normal (on the wheel: x {w[0]:.1f}, "
                        f"y {w[1]:.1f}, z {w[2]:.1f} N); static mesh deflection {static.mesh_deflection * 1e6:.3f} µm; "
                        f"static transmission error {static.transmission_error * 1e6:.3f} µm (normal direction).")
        s.heading("Natural frequencies", "modes-heading")
        z1 = modes.pinion_teeth
        rows = []
        top = set(modes.mesh_modes().tolist())
        for i, (f, kind, e, me) in enumerate(zip(modes.frequencies, modes.kinds, modes.energy_shares,
                                                  modes.mesh_energy)):
            r = {"mode": i + 1, "f [Hz]": float(f), "type": kind, "lateral KE": float(e[0]), "axial KE": float(e[1]),
                 "torsional KE": float(e[2]), "mesh strain-energy share": float(me)}
            if z1:
                r["1×f_m crossing [r/min]"] = 60 * float(f) / z1
                r["2×f_m crossing [r/min]"] = 30 * float(f) / z1
            r["mesh mode"] = "yes" if i in top else ""
            rows.append(r)
        s.table("modes", rows, "Modes of the non-rotating system with the mean mesh stiffness: kinetic-energy "
                "shares by DOF group, share of the strain energy in the mesh spring, pinion speeds at which the "
                "mesh frequency and its 2nd harmonic meet the mode"
                + (f" ({modes.rigid_modes_removed} rigid-body mode(s) filtered)" if modes.rigid_modes_removed else ""))

        def shapes(sec):
            from .. import plots
            from .figures import MAJOR_SHARE
            order = np.argsort(-modes.mesh_energy)
            chosen = sorted(int(i) for i in order[:3] if modes.mesh_energy[i] >= MAJOR_SHARE) or \
                sorted(modes.mesh_modes().tolist())[:3]
            fig = plots.plot_mode_shapes(modes, chosen)
            fig.suptitle("Mode shapes of the mesh modes along the shafts (normalised; dotted: gear nodes)", fontsize=10)
            for ax in fig.axes:
                if ax.get_subplotspec().is_first_col():
                    ax.set_ylabel("normalised amplitude [1]")
            fig.tight_layout()
            sec.figure("fig-mode-shapes", fig, "Mode shapes of the modes with the largest mesh strain energy "
                       f"(share ≥ {MAJOR_SHARE:.0%}, at most three): "
                       "lateral x, y, axial z and torsion as the displacement θz·r_b at the base circle.")
        _guard(s, "The mode shapes", shapes, "failed-mode-shapes")
    s.heading("Interference diagram", "interference-heading")
    data = study.get("interference")
    if data is None:
        s.failed("The interference diagram", study.reason("interference"), "failed-interference")
    else:
        def diagram(sec):
            from ..dynamics import resonance as rz
            from .figures import interference_diagram
            z1 = study.case.pair.pinion.teeth
            lo, hi = study.options.sweep_speeds[:2]
            orders = rz.orders(data["mesh_periods"])
            fig = interference_diagram(data["frequencies"], data["shares"], data["torques"], z1, (lo, hi),
                                       orders, rz.SHARE_THRESHOLD)
            sec.figure("fig-interference", fig, f"Natural frequencies of the modes with a mesh strain-energy share "
                       f"≥ {rz.SHARE_THRESHOLD:g} ({data['source']}) against the excitation orders h·f_m "
                       f"(f_m = z1 n / 60, z1 = {z1}; dotted: the half orders of a two-mesh-period cycle).")
            rows = []
            f, sh, t = data["frequencies"], data["shares"], data["torques"]
            for i in np.flatnonzero(np.any(sh >= rz.SHARE_THRESHOLD, axis=0)):
                for h in orders:
                    if abs(h - round(h)) > 1e-9:
                        continue
                    speeds = 60 * f[:, i] / (h * z1)
                    if np.any((speeds >= lo) & (speeds <= hi)):
                        rows.append({"mode": int(i + 1), "h": f"{h:g}", "mesh SE share (max torque)": float(sh[-1, i]),
                                     f"f at {t[0]:g} N·m [Hz]": float(f[0, i]),
                                     f"f at {t[-1]:g} N·m [Hz]": float(f[-1, i]),
                                     f"crossing at {t[0]:g} N·m [r/min]": float(speeds[0]),
                                     f"crossing at {t[-1]:g} N·m [r/min]": float(speeds[-1])})
            sec.table("crossings", rows, "Predicted resonance speeds h·f_m = f_i within the sweep range "
                      "(mesh-driven modes, whole orders)")
        _guard(s, "The interference diagram", diagram, "failed-interference")
    return s


# ---- 5. dynamics ---------------------------------------------------------------------------------------------
def dynamics_section(doc: Document, study) -> Section:
    """Section 5: the dynamics at the operating points (tables, Figs 14-17) and the Fig. 8 RMS DTE map."""
    s = doc.section("dynamics", _TITLES["dynamics"])
    case = study.case
    ds = study.get("dynamics")
    s.heading("Operating points", "dynamics-heading")
    if ds is None:
        s.failed("The dynamic response", study.reason("dynamics"), "failed-dynamics")
    else:
        from ..dynamics.summary import summary_rows
        a = ds.attrs
        s.paragraph(f"Errors {a['error_set']}, {a['speed_rpm']:g} r/min pinion speed (f_r1 = "
                    f"{a['shaft_frequency_pinion_Hz']:.4g} Hz, f_m = {a['mesh_frequency_Hz']:.5g} Hz), solver "
                    f"{a['solver'].replace('_', ' ')}; DTE is the mesh deflection along the contact normal.")
        if study.stages["dynamics"].detail:
            s.paragraph(f"Warnings: {study.stages['dynamics'].detail}", "warning")
        rows = summary_rows(ds)
        for r, t in zip(rows, ds.torque.values):
            r["stable"] = "yes" if bool(ds.stable.sel(torque=t)) else "NO"
        s.table("dynamics-table", rows, "Per output torque: RMS (mean removed) and peak-to-peak DTE, dynamic factor "
                "max W / W_static, smallest and RMS mesh force, RMS y acceleration of every bearing, each with its "
                "estimated numerical error (the change when the LTCA's positions per mesh, then its points per line, "
                "are halved; first order), and the figures whose estimate exceeds 5 %")
        flagged = [f"{r['torque [N m]']:g} N·m: {r['flagged (estimate > 5 %)']}" for r in rows
                   if r.get("flagged (estimate > 5 %)")]
        if flagged:
            s.paragraph("Flagged (numerical error estimate above 5 %; raise positions_per_mesh and points_per_line "
                        "in [ltca] to converge them): " + "; ".join(flagged) + ".", "warning")
        lines = []
        for t in ds.torque.values:
            d = ds.sel(torque=t)
            for k in range(min(5, ds.line_rank.size)):
                lines.append({"torque [N·m]": float(t), "rank": k + 1, "DTE line": str(d.dte_line_label.values[k]),
                              "f [Hz]": float(d.dte_line_frequency[k]),
                              "amplitude [µm]": float(d.dte_line_amplitude[k]) * 1e6,
                              f"{a['reference_bearing']} a_y line": str(d.reference_acceleration_line_label.values[k]),
                              "f [Hz] ": float(d.reference_acceleration_line_frequency[k]),
                              "amplitude [m/s²]": float(d.reference_acceleration_line_amplitude[k])})
        s.table("dynamics-lines", lines, "The five largest spectral lines of the DTE and of the reference bearing's "
                "y acceleration, labelled by order")
        from ..dynamics.figures import acceleration_figure, dte_figure
        paper = _paper(case) and a["error_set"] == "long"
        for which, (kind, make) in enumerate((("dte", dte_figure), ("acc", acceleration_figure))):
            for t in ds.torque.values:  # the paper's order: DTE at each torque (14, 15), then acceleration (16, 17)
                t = float(t)
                no = _DYN_FIGURES[t][which] if paper and t in _DYN_FIGURES else None

                def draw(sec, t=t, kind=kind, make=make, no=no):
                    fig = make(ds, t)
                    if no:
                        fig.suptitle(f"Fig. {no} — " + fig._suptitle.get_text(), fontsize=10)
                    what = ("Dynamic transmission error (dynamic and quasi-static)" if kind == "dte" else
                            f"Vibration acceleration of {a['reference_bearing']} in y")
                    sec.figure(f"fig-{kind}-{t:g}", fig, f"{what} at {t:g} N·m over one pinion revolution and its "
                               "amplitude spectrum with the largest lines labelled by order"
                               + (f" (equivalent of the paper's Fig. {no})." if no else "."))
                _guard(s, f"The {kind} figure at {t:g} N·m", draw)
    s.heading("RMS DTE against speed" + (" (paper Fig. 8)" if _paper(case) else ""), "sweep-heading")
    sw = study.get("sweep")
    if sw is None:
        s.failed("The speed × torque sweep", study.reason("sweep"), "failed-sweep")
    else:
        def sweep_map(sec):
            from ..dynamics import resonance as rz
            from ..dynamics.sweep_figures import rms_dte_figure
            fig = rms_dte_figure(sw)
            ax = fig.axes[0]
            paper = _paper(case) and sw.attrs.get("error_set") == "short"
            if paper:
                ax.set_title("Fig. 8 — " + ax.get_title(), fontsize=9.5)
            ax.set_ylabel("RMS DTE [µm] (contact normal, mean removed)")
            leg = ax.get_legend()
            if leg is not None:
                leg.set_title("output torque")
            sec.figure("fig-rms-map", fig, "RMS of the DTE (mean removed, contact normal) against pinion speed, one "
                       "curve per output torque" + (" (the paper's Fig. 8)" if paper else "") + "; markers (see the "
                       "legend) show the predicted resonance speeds "
                       "h·f_m = f_i of the mesh-driven modes at each torque; below, the fraction of the period in "
                       "which the linear mesh force would be negative (contact loss).")
            rows = []
            for k, t in enumerate(sw.torque.values):
                y = sw.rms_dte.isel(torque=k).values
                coarse = [sw.rms_dte_coarse.isel(torque=k, coarse=c).values
                          for c in range(sw.coarse.size)] if "rms_dte_coarse" in sw else []
                px, py, ex, ey = rz.peaks_with_errors(sw.speed.values, y, coarse)
                pred = sw.resonance_speed.isel(torque=k).values if "resonance_speed" in sw else np.array([np.nan])
                order = np.argsort(-py)[:3]
                for j in order:
                    row = {"torque [N·m]": float(t), "peak speed [r/min]": float(px[j]), "± [r/min]": float(ex[j]),
                           "RMS DTE [µm]": float(py[j]) * 1e6, "± [µm]": float(ey[j]) * 1e6,
                           "flag": "" if ey[j] <= 0.05 * py[j] else "!"}
                    if np.isfinite(pred).any():
                        (_, near, dist), = rz.match_peaks([px[j]], pred)
                        row["nearest predicted [r/min]"] = near
                        row["distance [%]"] = 100 * dist
                    rows.append(row)
            sec.table("sweep-peaks", rows, "The three highest RMS DTE peaks per torque with their estimated numerical "
                      "errors (the speed grid's and the LTCA resolution's; ! above 5 %) and the nearest predicted "
                      "resonance speed")
            if "error_flagged" in sw:
                sec.paragraph(f"Numerical error estimates: {float(sw.error_flagged.mean()):.0%} of the "
                              f"{sw.error_flagged.size} points of the map have a headline figure (RMS DTE, dynamic "
                              "factor, mesh force, RMS bearing accelerations, contact loss) whose estimate exceeds 5 % "
                              "(error_flagged in the sweep's data; the band around each curve is ± the RMS DTE's "
                              "estimate).", "warning" if bool(sw.error_flagged.any()) else None)
            frac = sw.contact_loss_fraction.values
            if np.any(frac > 0):
                k, j = np.unravel_index(np.argmax(frac), frac.shape)
                sec.paragraph(f"Contact loss: the linear mesh force falls below zero somewhere in the map (largest "
                              f"fraction of the period {frac.max():.1%} at {float(sw.torque[k]):g} N·m, "
                              f"{float(sw.speed[j]):g} r/min); the linear model is not valid there.", "warning")
        _guard(s, "The RMS DTE map", sweep_map, "failed-sweep")
    return s


# ---- 6. provenance -------------------------------------------------------------------------------------------
def provenance_section(doc: Document, study, report_seconds: float | None = None) -> Section:
    """Section 6: model choices, convergence figures, study settings, run times, versions, the command line."""
    from .study import versions
    s = doc.section("provenance", _TITLES["provenance"])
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
    s.table("model-choices", choices, "Model choices")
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
    if conv:
        s.table("convergence", conv, "Convergence figures")
    settings = [{"setting": k.replace("_", " "), "value": ", ".join(_text(x) for x in v) if isinstance(v, tuple)
                 else _text(v)} for k, v in vars(o).items()]
    s.table("solver-settings", settings, "Study settings (options of helixdyn study)")
    times = [{"stage": name, "status": "ok" if st.ok else f"failed: {st.error}", "time [s]": st.seconds}
             for name, st in study.stages.items()]
    times.append({"stage": "analyses in total", "status": "", "time [s]": study.seconds})
    if report_seconds is not None:
        times.append({"stage": "figures and tables of the report", "status": "", "time [s]": report_seconds})
    s.table("run-times", times, "Run time per stage (wall clock)")
    s.table("versions", [{"package": k, "version": v} for k, v in versions().items()], "Software versions")
    s.heading("Command line that reproduces this report", "command-heading")
    s.code(study.command or "helixdyn study " + case.name)
    return s


def _text(v) -> str:
    if v is None:
        return "default"
    return f"{v:g}" if isinstance(v, float) else str(v)


_TITLES = {"case": "1. The case", "iso": "2. ISO 1328 tolerances, ISO 6336 stiffness, tolerance study",
           "ltca": "3. Loaded tooth contact analysis", "system": "4. Gear–shaft–bearing system",
           "dynamics": "5. Dynamic response", "provenance": "6. Provenance"}


def build_document(study) -> Document:
    """The whole report of a `Study` as a `Document` (figures drawn in `helixdyn.plots.STYLE`)."""
    import datetime
    import time

    from .. import plots
    t0 = time.perf_counter()
    doc = Document(f"helixdyn study — {study.case.name}",
                   f"{study.case.title} · generated "
                   f"{datetime.datetime.now(datetime.UTC).strftime('%Y-%m-%d %H:%M UTC')}"
                   f" by helixdyn")
    builders = {"case": case_section, "iso": iso_section, "ltca": ltca_section, "system": system_section,
                "dynamics": dynamics_section,
                "provenance": lambda d, st: provenance_section(d, st, time.perf_counter() - t0)}
    with plots.style():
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
