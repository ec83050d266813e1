"""The report's system section (4): static reactions, the mode table with mesh strain-energy shares, the mesh
mode shapes, the interference diagram and the predicted crossing speeds."""
from __future__ import annotations

import numpy as np


def system_part(section, study, guard) -> None:
    """Add section 4's content to `section` (a line saying why where an analysis failed)."""
    system = study.get("system")
    if system is None:
        section.failed("The system analysis (static, modes)", study.reason("system"), "failed-system")
    else:
        model, k, static, modes = system["model"], system["stiffness"], system["static"], system["modes"]
        section.paragraph(f"{model.n_dof} DOF; mean mesh stiffness {k.value:.4g} N/m along the contact normal "
                          f"({k.detail}).")
        _static(section, static)
        _modes(section, modes)
        guard(section, "The mode shapes", lambda sec: _mode_shapes(sec, modes), "failed-mode-shapes")
    section.heading("Interference diagram", "interference-heading")
    data = study.get("interference")
    if data is None:
        section.failed("The interference diagram", study.reason("interference"), "failed-interference")
    else:
        guard(section, "The interference diagram", lambda sec: _interference(sec, study, data),
              "failed-interference")


def _static(section, static) -> None:
    section.heading("Static reactions", "static-heading")
    if static is None:
        section.paragraph("No torque in [system.power]: no static load case.", "muted")
        return
    rows = [{"bearing": name, "node": static._bearing_node(name), "F_x [N]": f[0], "F_y [N]": f[1], "F_z [N]": f[2],
             "M_x [N·m]": f[3], "M_y [N·m]": f[4]} for name, f in static.bearing_forces.items()]
    section.table("static-reactions", rows, f"Bearing reactions on the shafts at {static.output_torque:g} N·m "
                  "output torque (static solution K x = F, paper Eq. 8, mean mesh stiffness)")
    w = static.mesh_force_on_wheel
    section.paragraph(f"Mesh force W = {static.mesh_force:.1f} N along the flank normal (on the wheel: x {w[0]:.1f}, "
                      f"y {w[1]:.1f}, z {w[2]:.1f} N); static mesh deflection {static.mesh_deflection * 1e6:.3f} µm; "
                      f"static transmission error {static.transmission_error * 1e6:.3f} µm (normal direction).")


def mode_rows(modes) -> list[dict]:
    """Per mode: frequency, type, kinetic-energy shares, mesh strain-energy share, the pinion speeds at which the
    mesh frequency and its second harmonic meet it, and whether it is a mesh mode."""
    top = set(modes.mesh_modes().tolist())
    crossing = [modes.crossing_speeds(1), modes.crossing_speeds(2)] if modes.pinion_teeth else None
    rows = []
    for i, (f, kind, e, me) in enumerate(zip(modes.frequencies, modes.kinds, modes.energy_shares, modes.mesh_energy)):
        r = {"mode": i + 1, "f [Hz]": float(f), "type": kind, "lateral KE": float(e[0]), "axial KE": float(e[1]),
             "torsional KE": float(e[2]), "mesh strain-energy share": float(me)}
        if crossing is not None:
            r["1×f_m crossing [r/min]"] = float(crossing[0][i])
            r["2×f_m crossing [r/min]"] = float(crossing[1][i])
        r["mesh mode"] = "yes" if i in top else ""
        rows.append(r)
    return rows


def _modes(section, modes) -> None:
    section.heading("Natural frequencies", "modes-heading")
    section.table("modes", mode_rows(modes), "Modes of the non-rotating system with the mean mesh stiffness: "
                  "kinetic-energy shares by DOF group, share of the strain energy in the mesh spring, pinion speeds at "
                  "which the mesh frequency and its 2nd harmonic meet the mode"
                  + (f" ({modes.rigid_modes_removed} rigid-body mode(s) filtered)" if modes.rigid_modes_removed
                     else ""))


def _mode_shapes(section, modes) -> None:
    from ..figures.system import MAJOR_SHARE, plot_mode_shapes
    order = np.argsort(-modes.mesh_energy)
    chosen = sorted(int(i) for i in order[:3] if modes.mesh_energy[i] >= MAJOR_SHARE) or \
        sorted(modes.mesh_modes().tolist())[:3]
    fig = plot_mode_shapes(modes, chosen)
    fig.suptitle("Mode shapes of the mesh modes along the shafts (normalised; dotted: gear nodes)", fontsize=10)
    for ax in fig.axes:
        if ax.get_subplotspec().is_first_col():
            ax.set_ylabel("normalised amplitude [1]")
    fig.tight_layout()
    section.figure("fig-mode-shapes", fig, "Mode shapes of the modes with the largest mesh strain energy "
                   f"(share ≥ {MAJOR_SHARE:.0%}, at most three): "
                   "lateral x, y, axial z and torsion as the displacement θz·r_b at the base circle.")


def crossing_rows(data, z1: int, speeds) -> list[dict]:
    """Predicted resonance speeds h·f_m = f_i of the mesh-driven modes (whole orders) within `speeds` (lo, hi)."""
    from ..dynamics import resonance as rz
    from ..system.modal import crossing_speed
    lo, hi = speeds
    f, sh, t = data["frequencies"], data["shares"], data["torques"]
    rows = []
    for i in np.flatnonzero(np.any(sh >= rz.SHARE_THRESHOLD, axis=0)):
        for h in rz.orders(data["mesh_periods"]):
            if abs(h - round(h)) > 1e-9:
                continue
            at = crossing_speed(f[:, i], z1, h)
            if np.any((at >= lo) & (at <= hi)):
                rows.append({"mode": int(i + 1), "h": f"{h:g}", "mesh SE share (max torque)": float(sh[-1, i]),
                             f"f at {t[0]:g} N·m [Hz]": float(f[0, i]), f"f at {t[-1]:g} N·m [Hz]": float(f[-1, i]),
                             f"crossing at {t[0]:g} N·m [r/min]": float(at[0]),
                             f"crossing at {t[-1]:g} N·m [r/min]": float(at[-1])})
    return rows


def _interference(section, study, data) -> None:
    from ..dynamics import resonance as rz
    from ..figures.system import interference_diagram
    z1 = study.case.pair.pinion.teeth
    lo, hi = study.options.sweep_speeds[:2]
    fig = interference_diagram(data["frequencies"], data["shares"], data["torques"], z1, (lo, hi),
                               rz.orders(data["mesh_periods"]), rz.SHARE_THRESHOLD)
    section.figure("fig-interference", fig, f"Natural frequencies of the modes with a mesh strain-energy share "
                   f"≥ {rz.SHARE_THRESHOLD:g} ({data['source']}) against the excitation orders h·f_m "
                   f"(f_m = z1 n / 60, z1 = {z1}; dotted: the half orders of a two-mesh-period cycle).")
    section.table("crossings", crossing_rows(data, z1, (lo, hi)), "Predicted resonance speeds h·f_m = f_i within the "
                  "sweep range (mesh-driven modes, whole orders)")
