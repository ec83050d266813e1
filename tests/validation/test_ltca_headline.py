"""docs/ltca.md's headline tables as regression tests: the built-in case (analytic compliance, 32 positions per
mesh, 40 points per line) must reproduce every number the page prints, to half a unit of its last printed digit
(plus 1e-6 relative for round-off). A change of the model that moves any of them must update the page.

The values are copied from docs/ltca.md (section "Results for the built-in case"); `python -m pytest
tests/validation/test_ltca_headline.py -s` prints the measured ones in the page's format.
"""
import numpy as np
import pytest

from helixdyn.contact.ltca import summarize
from helixdyn.gear.iso6336 import mean_mesh_stiffness_n_per_m, mesh_stiffness
from helixdyn.pipeline import run_ltca

# error-free pair: k_m [N/µm] at 100 / 500 / 1500 / 2500 N m, transverse k_m at 1500 N m [N/µm],
# ratio to ISO c_γα·b, ripple p-p at 1500 N m [%]
ERROR_FREE = {
    "palmgren": ((932, 1003, 1050, 1072), 885, 1.026, 12.0),
    "weber": ((1104, 1170, 1219, 1244), 1027, 1.191, 11.0),
    "lundberg": ((1222, 1262, 1290, 1304), 1087, 1.260, 10.9),
}
# short-term errors, per torque 100 … 2500 N m: mean k_m [N/µm], LSTE mean [µm], LCME p-p [µm], contact [%]
SHORT_TORQUES = (100, 300, 500, 1000, 1500, 2000, 2500)
SHORT = {
    "k_m mean [N/um]": ((419, 641, 769, 931, 1010, 1046, 1063), 0.5),
    "LSTE mean [um]": ((0.38, 4.23, 7.08, 12.86, 17.97, 22.85, 27.65), 0.005),
    "LCME p-p [um]": ((9.82, 9.40, 8.91, 8.97, 8.90, 7.34, 7.14), 0.005),
    "contact share [%]": ((43.2, 64.1, 76.3, 91.9, 98.8, 100.0, 100.0), 0.05),
}
# long-term errors: share of the potential contact points carrying load [%] at 100 … 600 N m
LONG = {100: 71.9, 200: 86.4, 300: 93.9, 400: 98.25, 500: 99.8, 600: 100.0}
LONG_STEP = {100: 0.05, 200: 0.05, 300: 0.05, 400: 0.005, 500: 0.05, 600: 0.05}


def close(value, printed, half_step):
    return abs(value - printed) <= half_step + 1e-6 * abs(printed)


@pytest.fixture(scope="module")
def error_free(case):
    p = case.pair
    iso = mesh_stiffness(20, 20, 10, 20, 25, 0.0, 0.0, p.transverse_contact_ratio)
    k_iso = mean_mesh_stiffness_n_per_m(iso["c_gamma_alpha"], 60)
    out = {}
    for law in ERROR_FREE:
        ds = run_ltca(case, torques=[100, 500, 1500, 2500], errors="none", local_contact=law)
        km = ds.mesh_stiffness.mean("pinion_angle").values * 1e-6
        kt = float(ds.mesh_stiffness_transverse.sel(torque=1500).mean())
        k1500 = ds.mesh_stiffness.sel(torque=1500).values
        out[law] = (tuple(km), kt * 1e-6, kt / k_iso, 100 * np.ptp(k1500) / k1500.mean())
        print(law, " / ".join(f"{k:.0f}" for k in km), f"{kt * 1e-6:.0f}", f"{kt / k_iso:.3f}",
              f"{out[law][3]:.1f} %")
    return out


@pytest.mark.parametrize("law", list(ERROR_FREE))
def test_error_free_table(error_free, law):
    (km, kt, ratio, ripple), (km_doc, kt_doc, ratio_doc, ripple_doc) = error_free[law], ERROR_FREE[law]
    for value, printed in zip(km, km_doc):
        assert close(value, printed, 0.5), (law, km, km_doc)
    assert close(kt, kt_doc, 0.5)
    assert close(ratio, ratio_doc, 0.0005)
    assert close(ripple, ripple_doc, 0.05)


def test_short_term_table(ltca_short):
    rows = summarize(ltca_short)
    assert tuple(r["torque [N m]"] for r in rows) == SHORT_TORQUES
    for key, (printed, half_step) in SHORT.items():
        values = [r[key] for r in rows]
        print(key, " | ".join(f"{v:.4g}" for v in values))
        for value, doc in zip(values, printed):
            assert close(value, doc, half_step), (key, values)


def test_long_term_contact_shares(case):
    rows = {r["torque [N m]"]: r["contact share [%]"] for r in summarize(run_ltca(case, errors="long"))}
    print({t: round(v, 3) for t, v in rows.items()})
    for torque, printed in LONG.items():
        assert close(rows[torque], printed, LONG_STEP[torque]), (torque, rows[torque])
