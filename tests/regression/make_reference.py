"""Write the regression reference of the built-in cases: ``python tests/regression/make_reference.py``.

The reference pins what helixdyn computes for its built-in cases (LTCA tables of both error sets and the
error-free flanks, a coarse FE-compliance LTCA, modes and static solution of both system models) so that a
change meant to keep behaviour (a refactoring, a speed-up) can show that it does: `test_reference.py` recomputes
the same quantities and compares them with ``reference.npz`` to about 1e-9 relative.

Only the user-facing API is used here (``helixdyn.load_case``, ``helixdyn.run_ltca(case, ...)``, the case's
``system`` model, ``solve_modes`` and ``solve_static``), so the script runs unchanged on the code before and
after a restructuring. Regenerate the file on purpose only, after a change that is meant to alter the numbers
(for example a corrected compliance model), and say so in the commit message.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

REFERENCE = Path(__file__).with_name("reference.npz")

#: (error set, torques, LTCA settings, torques whose full curves are stored)
LTCA_RUNS = {
    "short": ("short", (100, 300, 500, 1000, 1500, 2000, 2500), {}, (100, 2500)),
    "long": ("long", (100, 200, 300, 400, 500, 600, 2500), {"positions_per_mesh": 16, "points_per_line": 20},
             (300, 2500)),
    "none": ("none", (100, 1500, 2500), {}, (1500,)),
}
#: a coarse FE-compliance LTCA (tables come from the FE cache, built in seconds at this resolution)
FE_RUN = ("none", (500, 2500), {"compliance": "fe", "fe_resolution": "coarse", "positions_per_mesh": 8,
                                "points_per_line": 16}, (2500,))
#: the rigid-body limit: yuan2018 with solid blanks and ``gear_body = "rigid"`` — the model before the gear body (its
#: numbers are the earlier code's to the last bit; they stay pinned here)
RIGID_RUN = ("short", (100, 1500, 2500), {"gear_body": "rigid"}, (1500,))
SYSTEM_CASES = {"yuan2018": 2500.0, "textbook_spur_rotor": 200.0}  # case -> output torque of the static solution
MODES = 12


def _ltca(values: dict, prefix: str, case, run) -> None:
    import helixdyn
    errors, torques, settings, curves = run
    ds = helixdyn.run_ltca(case, torques=list(torques), errors=errors, **settings)
    km, lste, lcme = (ds[v].values for v in ("mesh_stiffness", "lste", "lcme"))
    values[f"{prefix}.torque"] = ds.torque.values.astype(float)
    values[f"{prefix}.pinion_angle"] = ds.pinion_angle.values.astype(float)
    for name, a in (("k_m", km), ("lste", lste), ("lcme", lcme)):
        values[f"{prefix}.{name}.mean"] = a.mean(axis=1)
        values[f"{prefix}.{name}.min"] = a.min(axis=1)
        values[f"{prefix}.{name}.max"] = a.max(axis=1)
    values[f"{prefix}.loaded_pairs.mean"] = ds.loaded_pairs.values.mean(axis=1).astype(float)
    values[f"{prefix}.mesh_force"] = ds.mesh_force.values.astype(float)
    values[f"{prefix}.point_load.max"] = ds.point_load.values.reshape(len(torques), -1).max(axis=1)
    for t in curves:
        i = list(torques).index(t)
        for name, a in (("k_m", km), ("lste", lste), ("lcme", lcme)):
            values[f"{prefix}.{name}.curve_{t:g}"] = a[i]


def _system(values: dict, name: str, torque: float) -> None:
    import helixdyn
    from helixdyn.pipeline import system_model
    from helixdyn.system import solve_modes, solve_static

    model = system_model(helixdyn.load_case(name))
    modes = solve_modes(model, MODES)
    values[f"{name}.modes.frequency"] = np.asarray(modes.frequencies, float)
    values[f"{name}.modes.mesh_energy"] = np.asarray(modes.mesh_energy, float)
    values[f"{name}.modes.energy_share"] = np.asarray(modes.energy_shares, float)
    values[f"{name}.modes.mesh_stiffness"] = np.array([modes.mesh_stiffness])
    st = solve_static(model, torque)
    values[f"{name}.static.bearing_force"] = np.array([st.bearing_forces[b] for b in sorted(st.bearing_forces)])
    values[f"{name}.static.mesh"] = np.array([st.mesh_force, st.mesh_deflection, st.transmission_error,
                                              st.mesh_stiffness])


def compute(fe: bool = True) -> dict[str, np.ndarray]:
    """Every pinned quantity, keyed ``<run>.<quantity>`` (SI units)."""
    import helixdyn
    case = helixdyn.load_case("yuan2018")
    values: dict[str, np.ndarray] = {}
    for prefix, run in LTCA_RUNS.items():
        _ltca(values, f"yuan2018.ltca.{prefix}", case, run)
    if fe:
        _ltca(values, "yuan2018.ltca.fe_coarse", case, FE_RUN)
    from dataclasses import replace
    solid = replace(case.pair, pinion=replace(case.pair.pinion, bore_diameter=0.0),
                    wheel=replace(case.pair.wheel, bore_diameter=0.0))
    _ltca(values, "yuan2018.ltca.rigid_solid", replace(case, pair=solid), RIGID_RUN)
    for name, torque in SYSTEM_CASES.items():
        _system(values, name, torque)
    return values


def main(argv=None) -> int:
    values = compute()
    np.savez_compressed(REFERENCE, **values)
    print(f"{REFERENCE}: {len(values)} arrays, {REFERENCE.stat().st_size / 1e3:.1f} kB")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
