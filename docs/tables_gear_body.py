"""Generated tables of docs/gear-body.md (see docs/doctables.py): the gear-body model against the whole-gear FE."""
from __future__ import annotations

from doctables import table

#: pairs not used in either fit (z, m_n [mm], hub / r_f), then the fit's grid (m_n 5)
CHECKED = [(z, m, h) for z, m in ((25, 3.0), (40, 8.0), (80, 3.0)) for h in (0.4, 0.6)]
FITTED = [(z, 5.0, h) for z in (20, 30, 60, 100) for h in (0.3, 0.5, 0.7)]
#: the FE path's points (tests/validation/test_tooth_on_body.py::test_fe_path_tooth_on_body_matches_the_whole_gear_fe)
FE_PATH = [(20, 5.0, 0.3), (30, 5.0, 0.7), (60, 5.0, 0.5), (100, 5.0, 0.7), (20, 5.0, 0.7), (25, 3.0, 0.4),
           (40, 8.0, 0.6), (80, 3.0, 0.6)]


def validation_rows(path: str = "analytic"):
    """Markdown rows of model / whole-gear FE per gear (`contact.body_reference.compare`), default meshes."""
    from helixdyn.contact.body_reference import compare, ratios
    rows = ["| z | m_n [mm] | hub / r_f | own, pitch point | own, profile mean | k = 1 | k = 2 | own FE [mm·µm/N] |",
            "|---|---|---|---|---|---|---|---|"]
    for z, m, h in CHECKED + FITTED:
        r = compare(z, m, h, path=path)
        pitch, mean = ratios(r)
        p = r["pitch"]
        near = [r["model"][p, j] / r["fe"][p, j] for j in (1, 2)]
        label = f"{z} (fit)" if (z, m, h) in FITTED else f"{z}"
        rows.append(f"| {label} | {m:g} | {h:g} | {pitch:.3f} | {mean:.3f} | {near[0]:.3f} | {near[1]:.3f} | "
                    f"{r['fe'][p, 0] * 1e9:.5f} |")
    return rows


@table("gear-body-validation", slow=True)
def gear_body_validation():
    """The analytic path (tooth slices + body kernel + rim's rigid motion) / whole-gear FE."""
    return "\n".join(validation_rows("analytic"))


@table("gear-body-fe-path", slow=True)
def gear_body_fe_path():
    """The FE path (FE tables' own tooth + body kernel with κ_FE + rim's rigid motion) / whole-gear FE."""
    from helixdyn.contact.body_reference import compare, ratios
    rows = ["| z | m_n [mm] | hub / r_f | own, pitch point | own, profile mean | k = 1 |", "|---|---|---|---|---|---|"]
    for z, m, h in FE_PATH:
        r = compare(z, m, h, path="fe")
        pitch, mean = ratios(r)
        p = r["pitch"]
        label = f"{z} (fit)" if (z, m, h) in FITTED else f"{z}"
        rows.append(f"| {label} | {m:g} | {h:g} | {pitch:.3f} | {mean:.3f} | {r['model'][p, 1] / r['fe'][p, 1]:.3f} |")
    return "\n".join(rows)


#: the blanks of the closed form's comparison: (case, gear)
CLOSED_FORM = [("webbed_wheel", "wheel"), ("webbed_wheel", "pinion"), ("yuan2018", "pinion"), ("yuan2018", "wheel")]
#: a mode is shown when the element changes its frequency by at least this share (or it is the mesh mode)
MODE_CHANGE = 1e-3


def body_elements(case, closed_form: bool, torque: float | None = None):
    """The case's system model (at `torque`: k̄ of its LTCA there; None: a nominal 1e9 N/m mesh, the elements only)
    with the FE gear-body element, or with the closed form (`system.body.plate_stiffness`) in its place."""
    from contextlib import nullcontext
    from unittest import mock

    from helixdyn import pipeline
    from helixdyn.system import body
    from helixdyn.system.case_section import build_system, system_table
    swap = mock.patch.object(body, "body_stiffness", body.plate_stiffness) if closed_form else nullcontext()
    with swap:
        if torque is None:
            return build_system(system_table(case), case.pair, 1e9, "elastic")
        return pipeline.system_model(case, torque)


@table("gear-body-closed-form")
def gear_body_closed_form():
    """The closed form's element / the FE element, diagonal terms, on the cases' blanks (`system.body`)."""
    import helixdyn
    rows = ["| case, gear | torsion | axial | shift | tilt |", "|---|---|---|---|---|"]
    for name, gear in CLOSED_FORM:
        case = helixdyn.load_case(name)
        fe, closed = (body_elements(case, c).bodies[gear].stiffness for c in (False, True))
        ratios = [closed[i, i] / fe[i, i] for i in (5, 2, 0, 3)]
        rows.append(f"| `{name}` {gear} | " + " | ".join(f"{r:.3f}" for r in ratios) + " |")
    return "\n".join(rows)


@table("gear-body-element-modes")
def gear_body_element_modes():
    """yuan2018's modes at 2500 and 300 N m (k̄ of the case's LTCA) with the closed-form and the FE gear-body
    element: every distinct frequency the element moves by at least `MODE_CHANGE`, and the mesh mode (bold)."""
    import numpy as np

    import helixdyn
    from helixdyn.system import solve_modes
    case = helixdyn.load_case("yuan2018")
    rows = ["| torque [N m] | mode | type | closed form [Hz] | FE element [Hz] | change |",
            "|---:|---|---|---:|---:|---:|"]
    for torque in (2500.0, 300.0):
        closed, fe = (solve_modes(body_elements(case, c, torque), 20) for c in (True, False))
        mesh = int(np.argmax(fe.mesh_energy))
        i = 0
        while i < fe.frequencies.size:
            j = i + 1  # a repeated frequency is one row
            while j < fe.frequencies.size and abs(fe.frequencies[j] - fe.frequencies[i]) < 1e-4 * fe.frequencies[i]:
                j += 1
            change = fe.frequencies[i] / closed.frequencies[i] - 1
            if abs(change) >= MODE_CHANGE or i <= mesh < j:
                cells = [f"{i + 1}" if j == i + 1 else f"{i + 1}–{j}", fe.kinds[i].replace("-", "–"),
                         f"{closed.frequencies[i]:.1f}", f"{fe.frequencies[i]:.1f}", f"{100 * change:+.2f} %"]
                if i <= mesh < j:
                    cells = [f"**{c}**" for c in cells]
                rows.append(f"| {torque:g} | " + " | ".join(cells) + " |")
            i = j
    return "\n".join(rows)
