"""helixdyn — loaded tooth contact analysis and dynamics of helical gears with manufacturing errors.

Domain objects, then runners, then the case file:

* `GearPair` / `Gear` / `Material` (geometry, SI), `ErrorSet` (deviations), `LtcaModel` (how the LTCA is
  computed) and ``run_ltca(pair, errors, torques, model)`` → an `xarray.Dataset`;
* `SystemModel` (gear–shaft–bearing FE model, built with its ``add_*`` methods), `solve_static`, `solve_modes`;
* `load_case` reads a case file into these objects; `helixdyn.pipeline` runs the LTCA → system chain of a case.

    >>> import helixdyn
    >>> case = helixdyn.load_case("yuan2018")
    >>> ds = helixdyn.run_ltca(case, torques=[100, 1500])   # the case's error set and LTCA model
    >>> ds.mesh_stiffness.attrs["units"]
    'N/m'
    >>> dyn = helixdyn.run_dynamics(case, speed_rpm=5000, torques=[300, 2500], errors="long")  # doctest: +SKIP

The import is light: numerical modules load on first use.
"""
__version__ = "0.1.0"

from .lazy import lazy_exports  # noqa: E402 (after the version and docs above)

#: public name -> module that defines it (imported on first use)
_EXPORTS = {
    "load_case": "case", "builtin_cases": "case",
    "run_ltca": "pipeline", "LtcaModel": "contact.model",
    "Gear": "gear.geometry", "GearPair": "gear.geometry", "Material": "gear.geometry",
    "ErrorSet": "gear.deviations", "GearErrors": "gear.deviations", "Component": "gear.deviations",
    "Misalignment": "gear.deviations",
    "SystemModel": "system.model", "solve_static": "system.static", "solve_modes": "system.modal",
    "MeshExcitation": "system.excitation",
    "run_dynamics": "dynamics.run", "run_sweep": "dynamics.sweep",
    "run_study": "report.study", "StudyOptions": "report.study",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


__getattr__ = lazy_exports(__name__, _EXPORTS)


def __dir__():
    return sorted(set(globals()) | set(__all__))
