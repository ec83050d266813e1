"""What a cycle shorter than the errors' period costs in accuracy, estimated before the run.

Errors that differ from tooth to tooth (random or listed pitch, runout, measured flanks) repeat only after the
period `cycle_mesh_periods(..., "auto")` — up to a hunting cycle, lcm(z1, z2) mesh periods. A shorter ``cycle``
(``mesh`` or a number of mesh periods) analyses only the teeth that meet in it, so its mean mesh stiffness and
its LSTE are those of those teeth. `short_cycle_check` solves a stratified sample of the full cycle — every
phase of the mesh period at mesh periods spread evenly over the cycle — and compares its mean k_m with the
short cycle's: the number the user sees before choosing.
"""
from __future__ import annotations

import numpy as np

#: rounds of the mesh period's phases in the sample of the full cycle (positions: rounds × positions_per_mesh)
ROUNDS = 4


def short_cycle_check(pair, errors, torques, model) -> dict | None:
    """``{"periods", "full_periods", "sampled", "change"}`` — the model's cycle and the errors' period in mesh
    periods, the positions sampled and per torque the relative change of the mean k_m (short over full,
    minus 1) — or None when the model's cycle covers the errors' period."""
    from ..gear.deviations import separation
    from .grid import contact_grid, positions
    from .ltca import mesh_force, model_compliance
    from .model import cycle_mesh_periods
    from .positions import PositionBuilder, solve_positions

    periods = cycle_mesh_periods(pair, errors, model.cycle)
    full = cycle_mesh_periods(pair, errors, "auto")
    if periods >= full:
        return None
    per_mesh = model.positions_per_mesh
    theta_full = positions(pair, per_mesh, full)
    count = ROUNDS * per_mesh
    meshes = np.linspace(0, full, count, endpoint=False).astype(int)  # spread over the cycle
    phases = np.arange(count) % per_mesh  # every phase ROUNDS times
    sample = np.sort(theta_full[meshes * per_mesh + phases])
    short = positions(pair, per_mesh, periods)
    forces = np.array([mesh_force(pair, t) for t in torques])
    means = []
    for theta in (short, sample):
        grid = contact_grid(pair, theta, model.points_per_line)
        builder = PositionBuilder(pair, grid, separation(pair, grid, errors), model_compliance(pair, model, grid),
                                  model.local_contact)
        _, out = solve_positions(builder, forces, np.asarray(torques, float), model.tolerance, workers=1)
        means.append(np.asarray(out["mesh_stiffness"], float).mean(axis=1))
    return {"periods": periods, "full_periods": full, "sampled": int(sample.size),
            "change": means[0] / means[1] - 1.0}


def describe_check(check: dict, torques) -> str:
    """The warning: what the short cycle leaves out and the estimated change of the mean k_m."""
    changes = ", ".join(f"{100 * c:+.1f} % at {float(t):g} N m" for c, t in zip(check["change"], torques))
    p = check["periods"]
    return (f"the cycle spans {p} mesh period{'s' if p != 1 else ''} of the {check['full_periods']} over which "
            f"these errors repeat (cycle auto): it cannot represent errors that differ from tooth to tooth, only "
            f"the teeth that meet in it; estimated from {check['sampled']} positions spread over the full cycle, "
            f"its mean k_m differs by {changes}")
