"""Behaviour pinned on the built-in cases: LTCA tables (short- and long-term errors, error-free, coarse FE),
modes and static solutions must match ``reference.npz`` (written by ``make_reference.py``) to 1e-9.

A mismatch means the numbers changed. If that was the intention (a corrected model), regenerate the reference
with ``python tests/regression/make_reference.py`` and say so in the commit; otherwise it is a regression.
"""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).parent
RTOL = 1e-9
#: an absolute floor for the LCME [m]: on error-free flanks it is zero up to round-off (~1e-19 m, e_m = ξ − P/k_m),
#: which a relative check against its own largest value would pin to its noise; 1e-15 m is 1e-9 of a micrometre
LCME_FLOOR = 1e-15


def _generator():
    spec = importlib.util.spec_from_file_location("make_reference", HERE / "make_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def reference():
    with np.load(HERE / "reference.npz") as data:
        return {k: data[k] for k in data.files}


def _have_fe() -> bool:
    return importlib.util.find_spec("skfem") is not None


@pytest.fixture(scope="module")
def current():
    return _generator().compute(fe=_have_fe())


def test_same_quantities(reference, current):
    expected = [k for k in reference if _have_fe() or "fe_coarse" not in k]
    assert sorted(current) == sorted(expected)


@pytest.mark.parametrize("group", ["ltca.short", "ltca.long", "ltca.none", "ltca.fe_coarse", "ltca.rigid_solid",
                                   "yuan2018.modes", "yuan2018.static", "textbook_spur_rotor.modes",
                                   "textbook_spur_rotor.static"])
def test_numbers_unchanged(reference, current, group):
    if "fe_" in group and not _have_fe():
        pytest.skip("FE tables need scikit-fem")
    keys = [k for k in reference if group in k]
    assert keys
    for key in keys:
        ref, new = reference[key], current[key]
        assert new.shape == ref.shape, key
        # relative to the array's own scale, so entries that are zero by symmetry do not demand 1e-9 of nothing
        scale = float(np.max(np.abs(ref), initial=0.0))
        atol = max(RTOL * scale, LCME_FLOOR if ".lcme." in key else 0.0)
        np.testing.assert_allclose(new, ref, rtol=RTOL, atol=atol, err_msg=key)
