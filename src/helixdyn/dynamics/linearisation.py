"""Secant or tangent linear mesh: which stiffness the linear model's small vibrations see.

The paper's linear mesh (Eqs. 2, 5, 7) is W = k_m(θ)(δ − e_m(θ)) with the LTCA's k_m and e_m = ξ − P/k_m
(Eq. 6), so that W = P at the loaded static approach δ = ξ(θ, P) (the LSTE). k_m is a *secant* stiffness:
the stiffness 1ᵀ(λ_A + diag(u_i/F_i))⁻¹1 of the loaded points with each point's local law at its secant u_i/F_i
(`contact.mesh_stiffness.mesh_quantities`; the paper's Σ F_i/(ξ − ε_i) for independent points). Small vibrations
about the loaded static state, however, see the *tangent* k_t(θ) = ∂W/∂δ of the LTCA's force–approach relation
at the operating load, which is what the nonlinear mesh (`nonlinear`) reduces to for small vibrations (for
yuan2018 within 1 % of RMS DTE wherever the mesh force stays within ±20 % of P; larger swings reach the curved
part of the force–approach relation, docs/sweep.md).

At a fixed loaded set k_t = 1ᵀ(λ_A + diag(du_i/dF_i))⁻¹1. The Palmgren local contact (u ∝ F^0.9, in series
with linear bending and shear) is concave, du/dF = 0.9 u/F < u/F, so k_t ≥ k_m, and points coming into
contact as the load grows add to k_t only: k_t > k_m by ≈ 4 % for yuan2018 (error-free 4.7 % at 300 N m and
4.1 % at 2500 N m; short-term errors 4.9 % and 4.1 %).

The tangent mesh keeps static consistency by its own error term

    e_t(θ) = ξ(θ, P) − P / k_t(θ),   so that   k_t (ξ − e_t) = P,

and k_t comes from central differences of LTCAs at P(1 ± h): k_t = (P₊ − P₋) / (ξ(θ, P₊) − ξ(θ, P₋)). The
step h = `TANGENT_STEP` = 5 % is justified by the error terms: the truncation error is ~h²/6 · |ξ'''/ξ'| P²,
measured ≈ 1e-5 relative between h = 2 % and 5 % for yuan2018 (`tests/sweep/test_sweep_tangent.py`), while a
smaller h would amplify the LTCA solver's convergence error by 1/(2h).

The mesh damping c_m = 2ζ_m √(k̄ m_e) is a case input defined with the paper's mean mesh stiffness k̄ = mean k_m;
the tangent mesh keeps that same c_m (as the nonlinear mesh does), so secant, tangent and nonlinear models differ
only in the stiffness law.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import InputError

__all__ = ["MESH_STIFFNESS", "TANGENT_STEP", "check_mesh_stiffness", "tangent_torques", "tangent_ltca",
           "tangent_inputs", "keep_secant_damping"]

MESH_STIFFNESS = ("secant", "tangent")
TANGENT_STEP = 0.05  # relative load step h of the central difference for k_t


def check_mesh_stiffness(value) -> str:
    """``"secant"`` or ``"tangent"``; `InputError` (field ``mesh_stiffness``) otherwise."""
    if value not in MESH_STIFFNESS:
        raise InputError("mesh_stiffness", f"{value!r} (allowed: secant, tangent)")
    return value


def tangent_torques(torques, step=TANGENT_STEP) -> np.ndarray:
    """LTCA torques for the tangent mesh: every operating torque T and T(1 ± step) [N m], sorted, unique."""
    t = np.asarray(torques, float)
    return np.unique(np.round(np.concatenate([t * (1.0 - step), t, t * (1.0 + step)]), 9))


def _index(values, x, field):
    j = int(np.argmin(np.abs(values - x)))
    if not np.isclose(values[j], x, rtol=1e-9, atol=0.0):
        raise InputError(field, f"{x:g} N m is not an LTCA torque (the tangent mesh needs T and T(1 ± h), "
                               f"h = {TANGENT_STEP:g}; run the LTCA at `tangent_torques`)")
    return j


def tangent_ltca(ltca, torques, step=TANGENT_STEP):
    """The LTCA Dataset at ``torques`` with ``mesh_stiffness`` = k_t(θ) and ``lcme`` = e_t(θ) (tangent mesh).

    Parameters
    ----------
    ltca : xarray.Dataset
        LTCA results containing every T and T(1 ± step) (see `tangent_torques`).
    torques : sequence of float
        Operating output torques T [N m].
    step : float
        Relative load step h of the central difference, 0 < h < 1.

    Returns
    -------
    xarray.Dataset
        ``ltca.sel(torque=torques)`` with k_t [N/m] in ``mesh_stiffness`` and e_t [m] in ``lcme`` (both along
        the flank normal), the secant k_m, e_m kept as ``secant_mesh_stiffness``, ``secant_lcme``;
        attribute ``mesh_stiffness_model = "tangent"``. It can be passed as ``ltca`` wherever an LTCA Dataset
        is taken (`run.operating_point`, `run.run_dynamics`).
    """
    if not (isinstance(step, (int, float)) and math.isfinite(step) and 0 < step < 1):
        raise InputError("tangent_step", f"must be a number in (0, 1), got {step!r}")
    lt = np.asarray(ltca.torque.values, float)
    P = np.asarray(ltca.mesh_force.values, float)
    xi = np.asarray(ltca.lste.values, float)
    rows = []
    for T in np.asarray(torques, float):
        j = _index(lt, T, "torque")
        a = _index(lt, T * (1.0 - step), "torque")
        b = _index(lt, T * (1.0 + step), "torque")
        k = (P[b] - P[a]) / (xi[b] - xi[a])
        if not np.all(np.isfinite(k) & (k > 0)):
            raise InputError("torque", f"{T:g} N m: the LTCA approach does not increase with the load "
                                      "(no positive tangent mesh stiffness)")
        rows.append((j, k, xi[j] - P[j] / k))
    out = ltca.isel(torque=[r[0] for r in rows]).copy()
    k_t = np.array([r[1] for r in rows])
    e_t = np.array([r[2] for r in rows])
    dims = out.mesh_stiffness.dims
    if dims != ("torque", "pinion_angle"):
        k_t, e_t = k_t.T, e_t.T
    out["secant_mesh_stiffness"] = (dims, out.mesh_stiffness.values.copy(), {
        **out.mesh_stiffness.attrs, "long_name": "secant mesh stiffness k_m",
                                    "description": "secant mesh stiffness k_m of the LTCA "
                                                   "(Eq. 2 on the coupled compliance)"})
    out["secant_lcme"] = (dims, out.lcme.values.copy(), {**out.lcme.attrs, "long_name": "secant LCME e_m"})
    out["mesh_stiffness"] = (dims, k_t, {**ltca.mesh_stiffness.attrs, "long_name": "tangent mesh stiffness k_t",
                                                                      "description": "tangent mesh stiffness "
                                         "k_t = dW/d(delta) of the LTCA force-approach relation at P"})
    out["lcme"] = (dims, e_t, {**ltca.lcme.attrs, "long_name": "tangent mesh error e_t",
                                                  "description": "tangent mesh error e_t = xi(P) - P/k_t "
                               "(k_t (xi - e_t) = P)"})
    out.attrs.update(mesh_stiffness_model="tangent", tangent_step=float(step))
    return out


def tangent_inputs(case, torques, errors=None, ltca=None, ltca_settings=None):
    """The `tangent_ltca` at ``torques`` and the secant mean stiffness k̄_m per torque, for `run.run_dynamics`.

    Parameters
    ----------
    case : Case
    torques : sequence of float
        Operating output torques [N m].
    errors : str or ErrorSet, optional
        Error set of the LTCA when ``ltca`` is None (default: the case's).
    ltca : xarray.Dataset, optional
        LTCA results containing every T and T(1 ± h); None: run at `tangent_torques`.
    ltca_settings : dict, optional
        Overrides of the case's LTCA settings.

    Returns
    -------
    (xarray.Dataset, dict)
        The tangent LTCA Dataset and {torque: mean k_m [N/m]}.
    """
    if ltca is None:
        from ..pipeline import run_ltca
        es = case.errors(errors) if not hasattr(errors, "pinion") else errors
        ltca = run_ltca(case, torques=tangent_torques(torques), errors=es, **(ltca_settings or {}))
    tab = tangent_ltca(ltca, torques)
    return tab, {float(t): float(tab.secant_mesh_stiffness.sel(torque=t).mean()) for t in torques}


def keep_secant_damping(op, secant_mean_stiffness):
    """Rescale the mesh damping of an `run.operating_point` built from a `tangent_ltca` to the secant model's
    c_m = 2ζ_m √(k̄_m m_e) (c_m ∝ √k̄ in `DynamicSystem.build`), in place; returns ``op``."""
    s = op["system"]
    s.mesh_damping = float(s.mesh_damping) * math.sqrt(float(secant_mean_stiffness) / float(s.mean_stiffness))
    return op
