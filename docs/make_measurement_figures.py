"""Figures and numbers of docs/measurement.md, from the code: ``python docs/make_measurement_figures.py``.

Writes docs/figures/measurement-conventions.png (the conventions, drawn on the yuan2018 pinion's own geometry),
docs/figures/measurement-inspection.png (the shipped example pinion's inspection chart) and the generated
parts of docs/measurement.md between their ``<!-- generated: NAME -->`` and ``<!-- end: NAME -->`` markers
(the header and column reference, the case-file keys, the worked example's tables).
tests/measurement/test_measurement_docs.py checks that the document holds what this script writes.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS.parent / "src"))

TORQUES = (300.0, 2500.0)


def _markdown(rows: list[dict], formats: dict | None = None) -> str:
    formats = formats or {}
    keys = list(rows[0])
    cell = lambda k, v: formats.get(k, "{:.2f}").format(v) if isinstance(v, float) else str(v)  # noqa: E731
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    lines += ["| " + " | ".join(cell(k, r[k]) for k in keys) + " |" for r in rows]
    return "\n".join(lines)


def reference() -> str:
    """The header tables, the data files' columns and the case file's measurement keys."""
    from helixdyn.case_deviations import MEASUREMENT
    from helixdyn.measurement.header import describe_header
    from helixdyn.measurement.tables import COLUMNS, KINDS
    from helixdyn.schema import describe
    rows = []
    for kind, (required, groups, _) in KINDS.items():
        cols = [f"`{c}`" for c in required] + [" or ".join(f"`{c}`" for c in g) for g in groups]
        rows.append({"file": kind, "columns": ", ".join(cols)})
    units = [{"column": f"`{c}`", "units": ", ".join(u for u in COLUMNS[c] if u) or "—"} for c in COLUMNS]
    return "\n\n".join([describe_header().strip(), "Data files (one row per point or tooth, a header row first):",
                        _markdown(rows), "Units (the suffix of the column name):", _markdown(units),
                        describe(MEASUREMENT, "[errors.NAME.pinion|wheel].measurement (case file)").strip()])


def inspection_table() -> str:
    """The example pinion's ISO 1328-1 summary (drive flank, the gear's values and grades)."""
    from helixdyn.measurement import example_measurement, inspect_measurement, read_measurement
    result = inspect_measurement(read_measurement(example_measurement("pinion")))
    rows = [{"quantity": r["quantity"], "value [µm]": r["value [um]"], "grade": r["grade"] or "—",
             "teeth": r["teeth"]} for r in result.summary() if r["flank"] in ("drive", "both")]
    grade, what = result.grade()
    return _markdown(rows) + f"\n\nGrade of the gear (its worst quantity): **{grade}**, set by {what}."


def comparison_table(ltca=None) -> str:
    """The LTCA of yuan2018_measured, measured against shapes, at `TORQUES` (`ltca`: {set: Dataset}, computed
    when not given)."""
    import numpy as np

    from helixdyn.case import load_case
    from helixdyn.pipeline import run_ltca
    case = load_case("yuan2018_measured")
    ltca = ltca or {n: run_ltca(case, torques=TORQUES, errors=n) for n in ("measured", "shapes")}
    a, b = ltca["measured"], ltca["shapes"]
    deps = float(np.nanmax(np.abs(a.separation.values - b.separation.values))) * 1e6
    rows = []
    for t in TORQUES:
        x, y = a.sel(torque=t), b.sel(torque=t)
        rows.append({"torque [N·m]": f"{t:g}", "PPTE measured [µm]": float(np.ptp(x.lste.values)) * 1e6,
                     "PPTE shapes [µm]": float(np.ptp(y.lste.values)) * 1e6,
                     "LCME p-p measured [µm]": float(np.ptp(x.lcme.values)) * 1e6,
                     "LCME p-p shapes [µm]": float(np.ptp(y.lcme.values)) * 1e6,
                     "mean k_m measured [N/µm]": float(x.mesh_stiffness.mean()) * 1e-6,
                     "mean k_m shapes [N/µm]": float(y.mesh_stiffness.mean()) * 1e-6,
                     "max abs ΔLSTE [µm]": float(np.abs(x.lste.values - y.lste.values).max()) * 1e6,
                     "max abs Δε [µm]": deps})
    return _markdown(rows, {k: "{:.1f}" for k in rows[0] if "k_m" in k})


def roundtrip_table() -> str:
    """Error sets exported to the format and read back: the largest flank difference on the case's grid over the
    cycle, and for the tolerance draw and the measured pair the largest LTCA difference (relative to each
    output's largest value)."""
    import tempfile

    import numpy as np

    from helixdyn.case import load_case
    from helixdyn.contact.grid import contact_grid, positions
    from helixdyn.contact.model import LtcaModel
    from helixdyn.gear.deviations import separation
    from helixdyn.measurement import measured_error_set, write_error_set
    from helixdyn.pipeline import run_ltca
    from helixdyn.tolerance import ToleranceModel
    from helixdyn.tolerance.sampling import sample_error_sets
    case = load_case("yuan2018")
    pair = case.pair
    grid = contact_grid(pair, positions(pair, 32, 20), 40)
    draw = sample_error_sets(pair, ToleranceModel.from_grades(pair, 6, in_plane_misalignment=5e-6,
                                                              out_of_plane_misalignment=5e-6), 1, seed=4)[0].errors
    measured = load_case("yuan2018_measured").errors("measured")
    rows = []
    folder = tempfile.mkdtemp()
    for label, errors, points in (("tolerance draw (grade 6, seed 4, with misalignment)", draw, 201),
                                  ("yuan2018 short: parabolic profile, N = 201", case.errors("short"), 201),
                                  ("yuan2018 short: parabolic profile, N = 2001", case.errors("short"), 2001),
                                  ("yuan2018 long: accumulated pitch", case.errors("long"), 201),
                                  ("yuan2018_measured: the shipped measured pair", measured, 201)):
        out = write_error_set(pair, errors, folder, points=points)
        back = measured_error_set(pair, out["pinion"], out["wheel"], misalignment=errors.misalignment)
        d = float(np.abs(separation(pair, grid, errors) - separation(pair, grid, back))[grid.active].max())
        row = {"error set": label, "max abs Δε [m]": f"{d:.2g}", "largest LTCA difference (relative)": "—"}
        if errors is draw or errors is measured:
            model = LtcaModel(positions_per_mesh=8, points_per_line=16, cycle="6" if errors is draw else "auto")
            ra, rb = run_ltca(pair, errors, [500], model), run_ltca(pair, back, [500], model)
            worst = max(float(np.abs(ra[v].values - rb[v].values).max() / np.abs(ra[v].values).max())
                        for v in ("lste", "mesh_stiffness", "lcme"))
            row["largest LTCA difference (relative)"] = f"{worst:.1g}"
        rows.append(row)
    return _markdown(rows)


def generated(ltca=None) -> dict:
    """{marker name: markdown} of every generated part of docs/measurement.md."""
    return {"reference": reference(), "inspection": inspection_table(), "comparison": comparison_table(ltca),
            "roundtrip": roundtrip_table()}


def fill(text: str, parts: dict) -> str:
    """`text` with each generated part replaced."""
    for name, body in parts.items():
        pattern = re.compile(rf"(<!-- generated: {name} -->\n)(.*?\n)?(<!-- end: {name} -->)", re.S)
        if not pattern.search(text):
            raise SystemExit(f"docs/measurement.md has no markers for {name}")
        text = pattern.sub(lambda m, body=body: m.group(1) + body + "\n" + m.group(3), text)
    return text


def figures() -> None:
    import matplotlib
    matplotlib.use("Agg")

    from helixdyn.case import load_case
    from helixdyn.figures.measurement import plot_conventions
    from helixdyn.figures.style import style
    from helixdyn.measurement import example_measurement, inspect_measurement, read_measurement
    out = DOCS / "figures"
    out.mkdir(exist_ok=True)
    with style():
        plot_conventions(load_case("yuan2018").pair).savefig(out / "measurement-conventions.png", dpi=110,
                                                             bbox_inches="tight")
        inspection = inspect_measurement(read_measurement(example_measurement("pinion")))
        inspection.plot("drive").savefig(out / "measurement-inspection.png", dpi=110, bbox_inches="tight")


if __name__ == "__main__":
    figures()
    doc = DOCS / "measurement.md"
    doc.write_text(fill(doc.read_text(encoding="utf-8"), generated()), encoding="utf-8")
    print(f"wrote {DOCS / 'figures'}/measurement-*.png and the generated parts of {doc}")
