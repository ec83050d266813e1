"""The case-file reference, docs/case-file.md, generated from the schemas: ``python -m helixdyn.case_doc >
docs/case-file.md`` (a test keeps it current)."""
from __future__ import annotations

from . import case as ca
from . import case_deviations as dv


def schema_markdown() -> str:
    """The case-file reference (docs/case-file.md): every table and key, the deviation shapes, `[system]`."""
    from .schema import describe
    from .system import case_schema as sy
    parts = ["# Case file reference", "",
             "Generated from `helixdyn/case.py`, `helixdyn/case_deviations.py` and `helixdyn/system/case_schema.py` "
             "(`python -m helixdyn.case_doc > docs/case-file.md`). Units are in the key names; values are converted to "
             "SI on load. Pinion = gear 1 = driving gear. `helixdyn init` writes a documented example case.", ""]
    from .run_defaults import DYNAMICS
    for title, spec in (("[case]", ca.META), ("[pair]", ca.PAIR), ("[pinion] and [wheel]", ca.GEAR),
                        ("[ltca]", ca.LTCA), ("[dynamics]", DYNAMICS),
                        ("[errors.NAME]", dv.ERROR_SET), ("[errors.NAME.misalignment]", dv.MISALIGNMENT),
                        ("[errors.NAME.pinion|wheel].profile", dv.PROFILE), ("….helix", dv.HELIX),
                        ("….pitch", dv.PITCH), ("….accumulated_pitch", dv.ACCUMULATED), ("….runout", dv.RUNOUT),
                        ("….measurement", dv.MEASUREMENT),
                        ("[modifications.pinion|wheel].tip_relief / root_relief / end_relief", dv.RELIEF),
                        ("[modifications.pinion|wheel].crowning", dv.CROWNING),
                        ("[modifications.pinion|wheel].helix_slope", dv.HELIX_SLOPE)):
        parts.append(describe(spec, title))
    parts.append(dv.SHAPES_DOC)
    from .design import case_table as de
    parts += ["## Microgeometry design: `[design]`", "",
              "Read by `helixdyn design` (docs/design.md): the modifications to design, each parameter a number "
              "(fixed) or a range `[low, high]` (free), the load spectrum, the objective and the limits.", ""]
    for title, spec in (("[design]", de.DESIGN), ("[design.robust]", de.ROBUST),
                        ("[design.pinion|wheel|both].tip_relief / root_relief / end_relief / crowning / helix_slope",
                         de.MODIFICATION)):
        parts.append(describe(spec, title))
    parts += ["## The gear–shaft–bearing system: `[system]`", "",
              "Needed by `helixdyn static` and `helixdyn modes` (the model is described in docs/system.md).", ""]
    for title, spec in (("[system]", sy.SYSTEM), ("[system.shafts.NAME]", sy.SHAFT),
                        ("[system.shafts.NAME].segments[]", sy.SEGMENT), ("[system.bearings.NAME]", sy.BEARING),
                        ("[system.gears.pinion|wheel]", sy.GEAR_BLANK), ("[system.mesh]", sy.MESH),
                        ("[system.power]", sy.POWER), ("[system.damping]", sy.DAMPING),
                        ("[system.lumped]", sy.LUMPED)):
        parts.append(describe(spec, title))
    return "\n".join(parts)


if __name__ == "__main__":
    print(schema_markdown())
