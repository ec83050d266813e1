"""Monte Carlo tolerance studies: gear pairs drawn inside their ISO 1328 tolerances, each solved by the LTCA.

`sampling` draws the deviations (`GearTolerances`, `ToleranceModel`, `sample_error_sets`); `study` solves them
on one contact grid, with the system's dynamics at given speeds if asked (`run_tolerance_study`); `result` is
the `ToleranceStudy` it returns.

Submodules load on first use, so that ``import helixdyn.tolerance.sampling`` (the command line's choices) does not
import the LTCA and scipy.
"""
from __future__ import annotations

from ..lazy import lazy_exports

_EXPORTS = {
    "ToleranceStudy": "result",
    "KINDS": "sampling",
    "GearTolerances": "sampling",
    "ToleranceModel": "sampling",
    "sample_error_sets": "sampling",
    "run_tolerance_study": "study",
}

__all__ = list(_EXPORTS)


__getattr__ = lazy_exports(__name__, _EXPORTS)
