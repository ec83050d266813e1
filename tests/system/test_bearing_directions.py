"""Each bearing stiffness of a case file acts in its own direction: the strain energy of rigid motions of a shaft.

A rigid motion strains nothing but the supports (and the mesh, uncoupled here), so for a shaft on bearings
i at axial positions z_i with radial k_r,i, axial k_a,i and tilt k_t,i stiffness (z 23/57 ``example`` case, each
bearing given different values):

* an axial translation u_z = 1: uᵀ K u = Σ k_a,i;
* a rotation θ_x = 1 about the point of the shaft's axis at z = z₀: the nodes move by u_y = −(z − z₀), so
  uᵀ K u = Σ (k_t,i + k_r,i (z_i − z₀)²);
* a lateral translation u_x = 1: uᵀ K u = Σ k_r,i.
A swap of the axial and tilt entries (or of radial and axial) changes each of these sums.
"""
import copy
from dataclasses import replace

import numpy as np
import pytest

from helixdyn.case import load_case
from helixdyn.pipeline import system_model

#: bearing -> (radial [N/m], axial [N/m], tilt [N m/rad]), all different
STIFFNESS = {"bearing1": (5.0e8, 2.0e8, 3.0e5), "bearing2": (4.0e8, 1.0e8, 7.0e5),
             "bearing3": (6.0e8, 3.0e8, 2.0e5), "bearing4": (3.0e8, 4.0e8, 9.0e5)}


@pytest.fixture(scope="module")
def model():
    case = load_case("example")
    raw = copy.deepcopy(case.raw["system"])
    for name, (kr, ka, kt) in STIFFNESS.items():
        raw["bearings"][name].update(radial_stiffness_N_per_m=kr, axial_stiffness_N_per_m=ka,
                                     tilt_stiffness_Nm_per_rad=kt)
    m = system_model(replace(case, raw=dict(case.raw, system=raw)))
    m.mesh.element.stiffness = 0.0
    return m


def _rigid(model, shaft, kind, z0=0.0):
    u = np.zeros(model.n_dof)
    for nd in model.nodes:
        if nd.shaft != shaft:
            continue
        i = 6 * nd.index
        if kind == "axial":
            u[i + 2] = 1.0
        elif kind == "lateral":
            u[i] = 1.0
        else:  # unit rotation about x through (axis, z0): u = θ × r
            u[i + 1] = -(nd.position[2] - z0)
            u[i + 3] = 1.0
    return u


@pytest.mark.parametrize(("shaft", "bearings"), [("shaft1", ("bearing1", "bearing2")),
                                                 ("shaft2", ("bearing3", "bearing4"))])
def test_rigid_motions_strain_only_the_bearings_by_their_own_stiffness(model, shaft, bearings):
    K = model.assemble().K
    z = {b: model.node(b).position[2] for b in bearings}
    z0 = float(np.mean(list(z.values()))) + 0.013  # off the mid-point: the radial lever arms differ
    energy = {kind: float(u @ (K @ u)) for kind, u in
              ((k, _rigid(model, shaft, k, z0)) for k in ("axial", "lateral", "tilt"))}
    assert energy["axial"] == pytest.approx(sum(STIFFNESS[b][1] for b in bearings), rel=1e-9)
    assert energy["lateral"] == pytest.approx(sum(STIFFNESS[b][0] for b in bearings), rel=1e-9)
    assert energy["tilt"] == pytest.approx(sum(STIFFNESS[b][2] + STIFFNESS[b][0] * (z[b] - z0) ** 2
                                               for b in bearings), rel=1e-9)
