"""Units audit of the user-facing tables: every column whose header names a unit (``LSTE p-p [um]``) equals its
dataset variable converted from that variable's ``units`` attribute to the header's unit.

The tables audited are the LTCA summary (``helixdyn ltca``'s summary.csv and the report's LTCA tables,
`contact.ltca.summarize`) and the dynamics summary (``helixdyn dynamics``'s summary.csv and the report's
dynamics table, `dynamics.summary.summary_rows`), on the z 23/57 ``example`` case. A column with a unit that the
audit does not know fails, so a new column is audited from the day it appears.
"""
import re

import numpy as np
import pytest

from helixdyn.case import load_case
from helixdyn.contact.ltca import summarize
from helixdyn.dynamics.run import run_dynamics
from helixdyn.dynamics.summary import summary_rows
from helixdyn.pipeline import run_ltca

#: a unit as written in a header or a ``units`` attribute -> its value in SI
SI = {"m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "N": 1.0, "N m": 1.0, "N·m": 1.0, "N/m": 1.0, "N/um": 1e6,
      "N/µm": 1e6, "m/s2": 1.0, "m/s^2": 1.0, "m/s²": 1.0, "%": 1e-2, "1": 1.0}
COARSE = {"positions_per_mesh": 8, "points_per_line": 12}

#: LTCA summary column -> (variable, reduction over the positions); "contact share" is a count ratio (no variable)
LTCA_COLUMNS = {
    "torque [N m]": ("torque", None), "k_m mean [N/um]": ("mesh_stiffness", np.mean),
    "k_m min [N/um]": ("mesh_stiffness", np.min), "k_m max [N/um]": ("mesh_stiffness", np.max),
    "LSTE mean [um]": ("lste", np.mean), "LSTE p-p [um]": ("lste", np.ptp), "LCME p-p [um]": ("lcme", np.ptp),
    "misalignment [um]": ("system_misalignment", None),
}
NOT_A_VARIABLE = {"contact share [%]"}
#: dynamics summary column -> variable (its value at the torque; per bearing node its y direction)
DYNAMICS_COLUMNS = {
    "torque [N m]": "torque", "RMS DTE [um]": "dte_rms", "RMS DTE error [um]": "dte_rms_error",
    "p-p DTE [um]": "dte_peak_to_peak", "min W [N]": "min_mesh_force", "min W error [N]": "min_mesh_force_error",
    "RMS W [N]": "mesh_force_rms", "RMS W error [N]": "mesh_force_rms_error",
    r"RMS a_y (?P<node>\S+) \[m/s2\]": "acceleration_rms",
    r"RMS a_y (?P<node>\S+) error \[m/s2\]": "acceleration_rms_error",
}


def _unit(header):
    found = re.search(r"\[([^\]]+)\]$", header)
    return found.group(1) if found else None


def _in(value, variable, header):
    """`value` of `variable` (in its ``units``) expressed in the unit of `header`."""
    units = variable.attrs.get("units")
    assert units in SI, f"{variable.name}: units attribute {units!r} unknown to the audit"
    return value * SI[units] / SI[_unit(header)]


@pytest.fixture(scope="module")
def case():
    return load_case("example")


def test_ltca_summary_columns_carry_their_variables_units(case):
    ds = run_ltca(case, torques=[150.0, 600.0], **COARSE)
    rows = summarize(ds)
    assert len(rows) == 2
    for t, row in zip(ds.torque.values, rows):
        for header, value in row.items():
            if _unit(header) is None or header in NOT_A_VARIABLE:
                continue
            assert header in LTCA_COLUMNS, f"column {header!r}: add it to the units audit"
            name, reduce = LTCA_COLUMNS[header]
            var = ds[name] if name == "torque" else ds[name].sel(torque=t)
            raw = float(t) if name == "torque" else float(reduce(var.values) if reduce else var)
            assert value == pytest.approx(_in(raw, ds[name], header), rel=1e-12), header


def test_dynamics_summary_columns_carry_their_variables_units(case):
    ds = run_dynamics(case, speed_rpm=3000.0, torques=[150.0], stability=False, harmonics=16, ltca_settings=COARSE)
    (row,) = summary_rows(ds)
    audited = 0
    for header, value in row.items():
        if _unit(header) is None:
            continue
        match = next(((pattern, re.fullmatch(pattern, header)) for pattern in DYNAMICS_COLUMNS
                      if re.fullmatch(pattern, header) or pattern == header), None)
        assert match is not None, f"column {header!r}: add it to the units audit"
        pattern, found = match
        name = DYNAMICS_COLUMNS[pattern]
        sel = {"node": found["node"], "direction": "y"} if found is not None and "node" in found.groupdict() else {}
        var = ds[name].sel(torque=150.0, **sel) if name != "torque" else ds[name].sel(torque=150.0)
        assert value == pytest.approx(_in(float(var), ds[name], header), rel=1e-12), header
        audited += 1
    assert audited >= 10  # torque, DTE (3), W (4), and two columns per bearing
