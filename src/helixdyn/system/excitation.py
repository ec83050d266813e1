"""Mesh excitation tables k_m(θ), e_m(θ) from the LTCA, for the mesh element (static now, dynamics later).

The LTCA Dataset has coords ``torque`` [N m] (output torque) and ``pinion_angle`` [rad] (uniform, one cycle,
end point excluded) and vars ``mesh_stiffness`` [N/m] and ``lcme`` [m], both along the flank normal — the
direction of the mesh element's δ = Vᵀq. Values are periodic in the pinion angle over the LTCA cycle and
interpolated linearly in torque (no extrapolation outside the computed torques).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class MeshExcitation:
    """Mesh stiffness k_m(θ) and composite mesh error e_m(θ) over one LTCA cycle at one torque (normal direction)."""

    pinion_angle: np.ndarray  # [rad], uniform, one period, end point excluded
    stiffness: np.ndarray  # k_m [N/m], normal direction
    error: np.ndarray  # e_m [m], normal direction
    torque: float  # output torque [N m]
    #: (pinion roll distance, face position) [m] of the resultant of the distributed load, when the LTCA was
    #: coupled to the system's deflection: the mesh element acts there (`system.mesh_frame.place_mesh_load`);
    #: None: at the operating pitch point, mid-face (the paper's model)
    load_point: tuple | None = None

    @property
    def period(self) -> float:
        """Span of the pinion-angle table [rad] (the LTCA cycle)."""
        th = self.pinion_angle
        return float(th[-1] - th[0] + (th[1] - th[0])) if th.size > 1 else 2 * np.pi

    @property
    def mean_stiffness(self) -> float:
        """Mean of k_m over the cycle [N/m] (normal direction)."""
        return float(np.mean(self.stiffness))

    def at(self, angle):
        """(k_m, e_m) at pinion angle(s) [rad], periodic linear interpolation."""
        th = self.pinion_angle
        x = np.concatenate([th, [th[0] + self.period]])
        a = th[0] + np.mod(np.asarray(angle, float) - th[0], self.period)
        k = np.interp(a, x, np.concatenate([self.stiffness, self.stiffness[:1]]))
        e = np.interp(a, x, np.concatenate([self.error, self.error[:1]]))
        return k, e

    @classmethod
    def from_ltca(cls, ds, torque: float) -> MeshExcitation:
        """The excitation at output torque [N m] of an LTCA Dataset (interpolated linearly between its torques).

        Parameters
        ----------
        ds : xarray.Dataset
            An LTCA result (`run_ltca`).
        torque : float
            Output torque [N m], within the Dataset's torques.

        Returns
        -------
        MeshExcitation
        """
        t = np.asarray(ds["torque"].values, float)
        if not t.min() - 1e-9 <= torque <= t.max() + 1e-9:
            raise InputError("torque", f"{torque:g} N m is outside the LTCA torques {t.min():g} .. {t.max():g} N m")
        coupled = ds.attrs.get("system_deflection") == "coupled" and "load_roll" in ds
        d = ds[["mesh_stiffness", "lcme"] + (["load_roll", "load_face"] if coupled else [])]
        d = d.sel(torque=torque) if np.any(np.isclose(t, torque)) else d.interp(torque=torque)
        point = (float(d["load_roll"]), float(d["load_face"])) if coupled else None
        return cls(np.asarray(ds["pinion_angle"].values, float), np.asarray(d["mesh_stiffness"].values, float),
                   np.asarray(d["lcme"].values, float), float(torque), point)
