"""The shared grid of a tolerance study or a design: one contact grid, compliance and flexibility λ per process,
on which many error sets are solved (`StudyGrid.solve`: the outputs a study keeps; `StudyGrid.ltca`: the LTCA
Dataset), optionally coupled to the system's deflection and with the steady-state dynamics at given speeds."""
from __future__ import annotations

import copy
import threading

import numpy as np

from ..contact.ltca import face_load_factor, mesh_force
from ..gear.deviations import ErrorSet

HARMONICS = 3  # mesh harmonics of the LSTE kept per sample


class StudyGrid:
    """What every sample shares: pair, LTCA model, torques, cycle; the grid, compliance and λ are built on
    first use, once per process, and travel with the object once built (a Dask worker then unpickles ~6 MB for
    the paper's hunting cycle in ~10 ms instead of building them again in ~1.4 s). With `coupling` (a
    `deflection.CouplingSettings`; needs `case` with ``[system]``) every solve is coupled to the system's
    deflection, torque by torque (`deflection.coupled_ltca.couple_torques`), as `run_ltca` couples.
    `samples`: how many error sets the run solves on this grid (chooses the contact solver's path once for them
    all, `contact.solver.compiled_kernel`)."""

    def __init__(self, pair, model, torques, periods, case=None, speeds=None, coupling=None, samples=1):
        self.pair, self.model, self.torques, self.periods = pair, model, np.asarray(torques, float), int(periods)
        self.forces = np.array([mesh_force(pair, t) for t in self.torques])
        self.case, self.speeds = case, None if speeds is None else np.asarray(speeds, float)
        self.coupling = coupling
        self.samples = int(samples)
        self._built = None
        self._coarse = None  # the grid at half the positions and points per line (the dynamics' error estimate)
        self._lock = threading.Lock()

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_coarse"] = None
        del state["_lock"]
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._lock = threading.Lock()

    def built(self):
        """(grid, PositionBuilder) of this process, built once (the threads of a Dask worker share it)."""
        with self._lock:
            return self._build()

    def _build(self):
        if self._built is None:
            from ..contact.grid import contact_grid, positions
            from ..contact.ltca import model_compliance
            from ..contact.positions import PositionBuilder
            s, pair = self.model, self.pair
            grid = contact_grid(pair, positions(pair, s.positions_per_mesh, self.periods), s.points_per_line)
            compliance = model_compliance(pair, s, grid)
            builder = PositionBuilder(pair, grid, np.zeros(grid.shape), compliance, s.local_contact,
                                      s.positions_per_mesh, keep=True)
            for p in range(grid.pinion_angle.size):  # every λ now, once: the samples only change ε
                builder.model(p)
            system = None
            if self.coupling is not None:
                from ..deflection.coupled_ltca import system_model
                from ..deflection.mesh_motion import SystemResponse
                system = SystemResponse(system_model(self.case, pair, gear_body=s.gear_body))
            self._built = (grid, builder, system)
        return self._built

    def at_torques(self, torques) -> StudyGrid:
        """A copy for other torques [N m] that shares this one's grid, compliance and λ once built."""
        other = copy.copy(self)
        other.torques = np.asarray(torques, float)
        other.forces = np.array([mesh_force(self.pair, t) for t in other.torques])
        return other

    def solve(self, errors: ErrorSet, extra=None) -> dict:
        """The outputs of one error set: arrays (torque,) and ``lste_mesh_harmonic`` (torque, harmonic); with
        `extra`, also what ``extra(grid, eps, point_load, outputs)`` returns (a dict) from the solution."""
        from ..contact.positions import solve_positions
        from ..gear.deviations import separation
        grid, shared, system = self.built()
        s = self.model
        # a shallow copy with this sample's ε: the λ it holds are built and only read, but ε is this solve's
        # own (threads of one worker solve different samples on the same grid at once)
        builder = copy.copy(shared)
        builder.eps = separation(self.pair, grid, errors)
        load, out = solve_positions(builder, self.forces, self.torques, s.tolerance, check=False, workers=1,
                                    run_solves=self._run_solves(grid))
        if system is not None:
            load, out = self._couple(builder, system, errors, load, out)
        lste, km, lcme = out["lste"], out["mesh_stiffness"], out["lcme"]
        n_t, ppm = self.torques.size, s.positions_per_mesh
        mesh_part = lste.reshape(n_t, self.periods, ppm).mean(axis=1)  # projection on the mesh harmonics
        rest = lste - np.tile(mesh_part, (1, self.periods))
        spectrum = np.fft.rfft(mesh_part, axis=1) / ppm
        harmonics = np.zeros((n_t, HARMONICS))
        h = min(HARMONICS, spectrum.shape[1] - 1)
        harmonics[:, :h] = 2.0 * np.abs(spectrum[:, 1:h + 1])
        if ppm % 2 == 0 and h >= ppm // 2:  # the Nyquist bin holds the whole amplitude, not half of it
            harmonics[:, ppm // 2 - 1] *= 0.5
        res = {"lste_peak_to_peak": np.ptp(lste, axis=1), "lste_mesh_peak_to_peak": np.ptp(mesh_part, axis=1),
               "mesh_stiffness_mean": km.mean(axis=1),
               "mesh_stiffness_peak_to_peak": np.ptp(km, axis=1), "lcme_peak_to_peak": np.ptp(lcme, axis=1),
               "face_load_factor": face_load_factor(load),
               "lste_non_mesh_rms": np.sqrt(np.mean(rest ** 2, axis=1)), "lste_mesh_harmonic": harmonics}
        if self.speeds is not None:
            res.update(self._dynamics(errors, grid, builder.eps, load, out))
        if extra is not None:
            res.update(extra(grid, builder.eps, load, out))
        return res

    def _run_solves(self, grid) -> int:
        """The contact problems of the whole run on this grid (positions x torques x samples)."""
        return grid.pinion_angle.size * self.torques.size * self.samples

    def _dynamics(self, errors, grid, eps, load, out) -> dict:
        """Steady state of the case's gear-shaft-bearing system on this sample's LTCA (`run_sweep` at the
        study's speeds, the paper's secant mesh, harmonic balance) with the estimated numerical errors
        (`dynamics.accuracy`; solution b on this sample's LTCA at half the positions and points per line, solved on
        a second shared grid): arrays (torque, speed[, bearing, direction])."""
        from ..dynamics.accuracy import coarse_settings
        from ..dynamics.sweep import run_sweep
        ltca = self._ltca(errors, grid, eps, load, out)
        half = coarse_settings(self.model)
        coarse = None
        if half is not None:
            with self._lock:
                if self._coarse is None:
                    self._coarse = StudyGrid(self.pair, self.model.replace(**half), self.torques, self.periods,
                                             case=self.case, coupling=self.coupling, samples=self.samples)
            coarse = self._coarse.ltca(errors)
        sw = run_sweep(self.case, self.speeds, self.torques, errors=errors, ltca=ltca, workers=1, resonances=False,
                       block_speeds=self.speeds.size, coarse_ltca=coarse)
        acc = sw.bearing_acceleration_rms.values  # (torque, speed, bearing, direction)
        acc_err = sw.bearing_acceleration_rms_error.values
        worst = acc.reshape(acc.shape[:2] + (-1,)).argmax(axis=-1)  # the largest acceleration and its estimate
        return {"rms_dte": sw.rms_dte.values, "dynamic_factor": sw.dynamic_factor.values,
                "bearing_acceleration_rms": acc, "bearing_acceleration_rms_max": acc.max(axis=(2, 3)),
                "rms_dte_error": sw.rms_dte_error.values, "dynamic_factor_error": sw.dynamic_factor_error.values,
                "bearing_acceleration_rms_max_error": np.take_along_axis(
                    acc_err.reshape(acc.shape[:2] + (-1,)), worst[..., None], axis=-1)[..., 0],
                "error_estimate_parts": sw.attrs["error_estimate_parts"],
                "bearings": [str(b) for b in sw.bearing.values]}

    def _ltca(self, errors, grid, eps, load, out):
        """The LTCA Dataset of one solved sample (as `run_ltca` returns it)."""
        from ..contact.ltca import ltca_dataset
        label = {"case": getattr(self.case, "name", ""), "citation": getattr(self.case, "citation", "")}
        ltca = ltca_dataset(self.pair, errors, self.model, label, grid, eps, self.torques, self.forces, load, out,
                            self.periods, 0.0)
        if self.coupling is not None:  # the system's mesh element acts where the coupled load does
            ltca.attrs["system_deflection"] = "coupled"
        return ltca

    def _couple(self, builder, system, errors, load, out):
        """The uncoupled solution (load, out) iterated with the system's deflection (`couple_torques`)."""
        from ..deflection.coupled_ltca import couple_torques
        from ..deflection.outputs import case_face_misalignment
        load, out, _ = couple_torques(builder, system, builder.eps, self.forces, self.torques, load, out,
                                      self.coupling, case_face_misalignment(self.pair, errors), self.model.tolerance,
                                      workers=1)
        return load, out

    def ltca(self, errors: ErrorSet):
        """The LTCA Dataset of an error set on this grid (the coarse grid of the error estimate uses it)."""
        from ..contact.positions import solve_positions
        from ..gear.deviations import separation
        grid, shared, system = self.built()
        builder = copy.copy(shared)
        builder.eps = separation(self.pair, grid, errors)
        load, out = solve_positions(builder, self.forces, self.torques, self.model.tolerance, check=False,
                                    workers=1, run_solves=self._run_solves(grid))
        if system is not None:
            load, out = self._couple(builder, system, errors, load, out)
        return self._ltca(errors, grid, builder.eps, load, out)


__all__ = ["StudyGrid", "HARMONICS"]
