"""Modal analysis of the geared system with the mean mesh stiffness, and the damping models.

Undamped, non-rotating normal modes of (K̄, M) on the free DOFs: dense LAPACK for small models, sparse
shift-invert Lanczos (ARPACK) otherwise. Rigid-body modes (the rigid rotation of the gear train when there is
no torsional boundary, unrestrained axial motion of a spur shaft, ...) are identified exactly as zero-strain
shaft motions (`SystemModel.rigid_modes`) and filtered out.

Each mode gets the share of kinetic energy in lateral (x, y, θx, θy), axial (z) and torsional (θz) DOFs and a
classification (a share > 0.8 names it, otherwise "coupled"), and the fraction of its strain energy stored in
the mesh spring, k̄ (Vᵀφ)² / (φᵀKφ), which marks the modes the mesh excitation drives.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..threads import single_blas_thread
from .components import AXIAL, LATERAL, TORSIONAL

DENSE_LIMIT = 800  # free DOFs up to which a dense solve is used
CLASS_THRESHOLD = 0.8
#: a mode is a mesh mode when at least this share of its strain energy is in the mesh spring
MESH_MODE_SHARE = 0.2
#: modes computed by the shift-invert search near the estimated mesh frequency (large models)
MESH_SEARCH_MODES = 8


def _eig(K, M, n, method):
    nf = K.shape[0]
    if method == "dense" or (method == "auto" and nf <= DENSE_LIMIT) or n >= nf - 1:
        w, X = sla.eigh(K.toarray(), M.toarray(), subset_by_index=[0, min(n, nf) - 1])
        return w, X
    # shift below zero, scaled to the model: K − σM is positive definite even with rigid modes
    sigma = -1e-6 * float(np.mean(K.diagonal()) / np.mean(M.diagonal()))
    try:
        w, X = spla.eigsh(K.tocsc(), k=n, M=M.tocsc(), sigma=sigma, which="LM")
    except spla.ArpackNoConvergence:
        return _eig(K, M, n, "dense")
    order = np.argsort(w)
    return w[order], X[:, order]


@dataclass
class ModalResult:
    """Natural frequencies [Hz], mass-normalised mode shapes and energy shares of a system (`solve_modes`)."""
    model: object
    frequencies: np.ndarray  # [Hz]
    shapes: np.ndarray  # (n_dof, n) mass-normalised, zeros on fixed DOFs
    energy_shares: np.ndarray  # (n, 3) kinetic-energy share lateral, axial, torsional
    mesh_energy: np.ndarray  # (n,) fraction of strain energy in the mesh
    rigid_modes_removed: int
    mesh_stiffness: float
    #: the search for the dominant mesh modes (`find_mesh_modes`): estimate_Hz, equivalent_mass_kg, frequencies
    #: [Hz] and mesh_energy of the modes holding at least `MESH_MODE_SHARE`, modes_to_reach
    mesh_search: dict | None = None

    @property
    def kinds(self):
        """Per mode: 'lateral', 'axial', 'torsional' (kinetic-energy share > 0.8) or 'coupled a-b'."""
        names = np.array(["lateral", "axial", "torsional"])
        best = np.argmax(self.energy_shares, axis=1)
        top = self.energy_shares[np.arange(len(best)), best]
        out = []
        for b, t, e in zip(best, top, self.energy_shares):
            if t > CLASS_THRESHOLD:
                out.append(str(names[b]))
            else:
                two = names[np.argsort(e)[::-1][:2]]
                out.append(f"coupled {two[0]}-{two[1]}")
        return out

    def mesh_modes(self, share=None):
        """Indices of the computed modes that are mesh modes: at least `share` (default `MESH_MODE_SHARE`) of
        their strain energy in the mesh spring."""
        share = MESH_MODE_SHARE if share is None else share
        return np.flatnonzero(np.asarray(self.mesh_energy) >= share)

    def mesh_mode_report(self) -> list[str]:
        """Lines for the user: the rule a mode is marked by, the dominant mesh modes (from `find_mesh_modes`,
        whether or not the computed modes reach them) and their crossing speeds."""
        s = self.mesh_search
        if s is None:
            return []
        z1 = self.pinion_teeth
        lines = [f"mesh modes (marked <- mesh): >= {MESH_MODE_SHARE:.0%} of the mode's strain energy in the mesh; "
                 f"search started at sqrt(k/m_e)/2pi = {s['estimate_Hz']:.0f} Hz (free-mass m_e = "
                 f"{s['equivalent_mass_kg']:.3g} kg: the gears' own nodes only, exact for a lumped pair)"]
        top = float(max(self.frequencies)) if len(self.frequencies) else 0.0
        for f, e in zip(s["frequencies"], s["mesh_energy"]):
            where = [i for i, g in enumerate(self.frequencies) if abs(g - f) <= 1e-6 * max(f, 1.0)]
            name = f"mode {where[0] + 1}" if where else "beyond the computed modes"
            speeds = (f"; mesh frequency crosses it at {crossing_speed(f, z1, 1):.0f} rpm, 2x mesh at "
                      f"{crossing_speed(f, z1, 2):.0f} rpm (pinion speed)") if z1 else ""
            weak = "" if e >= MESH_MODE_SHARE else " (no mode reaches the share: this is the largest)"
            lines.append(f"  dominant mesh mode {f:.1f} Hz ({name}): {e:.0%} of its strain energy in the mesh"
                         f"{weak}{speeds}")
        missing = [(f, e) for f, e in zip(s["frequencies"], s["mesh_energy"])  # strongest first
                   if f > top * (1 + 1e-9) and e >= MESH_MODE_SHARE]
        if missing:
            f, e = missing[0]
            lines.append(f"  the {len(self.frequencies)} computed modes (up to {top:.0f} Hz) do not reach the dominant "
                         f"mesh mode at {f:.0f} Hz ({e:.0%}); --modes {s['modes_to_reach']} would include it")
        return lines

    @property
    def pinion_teeth(self) -> int | None:
        """z1 of the model's mesh (None without a mesh or tooth count)."""
        m = self.model
        z1 = m.mesh.pinion_teeth if m.mesh is not None else None
        return z1 or m.description.get("pinion_teeth")  # hand-built models of earlier versions set description

    def crossing_speeds(self, harmonic=1):
        """Pinion speeds [rpm] at which ``harmonic`` × mesh frequency z1 n/60 equals each natural frequency."""
        z1 = self.pinion_teeth
        if not z1:
            raise ValueError("the model does not know the pinion tooth count (add_mesh(..., pinion_teeth=z1))")
        return crossing_speed(self.frequencies, z1, harmonic)

    def table(self) -> str:
        """The modes as a text table (frequency, type, energy shares, mesh strain energy, crossing speeds) and
        the dominant mesh modes (`mesh_mode_report`)."""
        z1 = self.pinion_teeth
        width = max([22] + [len(k) + 1 for k in self.kinds])  # "coupled lateral-torsional" keeps alignment
        head = f"{'mode':>4} {'f [Hz]':>10}  {'type':<{width}}{'lat':>5}{'ax':>5}{'tor':>5} {'mesh SE':>8}"
        if z1:
            head += f" {'1x rpm':>9} {'2x rpm':>9}"
        lines = [head]
        top = set(self.mesh_modes().tolist())
        for i, (f, kind, e, me) in enumerate(zip(self.frequencies, self.kinds, self.energy_shares, self.mesh_energy)):
            row = f"{i + 1:>4} {f:10.2f}  {kind:<{width}}{e[0]:5.2f}{e[1]:5.2f}{e[2]:5.2f} {me:8.3f}"
            if z1:
                row += f" {crossing_speed(f, z1, 1):9.0f} {crossing_speed(f, z1, 2):9.0f}"
            lines.append(row + ("  <- mesh" if i in top else ""))
        if self.rigid_modes_removed:
            lines.append(f"({self.rigid_modes_removed} rigid-body mode(s) filtered)")
        return "\n".join(lines + self.mesh_mode_report())

    def to_dataset(self):
        """The modes as an xarray Dataset (frequency, shapes, energy shares, crossing speeds; units)."""
        import xarray as xr
        m = self.model
        n = len(self.frequencies)
        shapes = self.shapes.T.reshape(n, -1, 6)
        z1 = self.pinion_teeth
        data = {
            "frequency": (("mode",), self.frequencies, {"units": "Hz", "long_name": "natural frequency"}),
            "shape_translation": (("mode", "node", "axis"), shapes[:, :, :3],
                                  {"units": "m", "long_name": "mode shape, translation",
                                                 "description": "mode shape, translation x y z (modal mass 1 kg)"}),
            "shape_rotation": (("mode", "node", "axis"), shapes[:, :, 3:],
                               {"units": "rad", "long_name": "mode shape, rotation",
                                                "description": "mode shape, rotation θx θy θz (modal mass 1 kg)"}),
            "energy_share": (("mode", "group"), self.energy_shares,
                             {"units": "1", "long_name": "kinetic energy share by DOF group"}),
            "mesh_energy": (("mode",), self.mesh_energy,
                            {"units": "1", "long_name": "mesh strain-energy share",
                                           "description": "fraction of modal strain energy in the mesh"}),
            "kind": (("mode",), np.array(self.kinds, dtype=object).astype(str), {"units": "1"}),
        }
        if z1:
            data["mesh_crossing_speed"] = (("mode", "harmonic"), np.stack(
                [self.crossing_speeds(1), self.crossing_speeds(2)], axis=1),
                {"units": "rpm", "long_name": "crossing speed",
                                 "description": "pinion speed at which harmonic x mesh frequency = frequency"})
        return xr.Dataset(data, coords={
            "mode": np.arange(1, n + 1), "node": [nd.name for nd in m.nodes], "axis": ["x", "y", "z"],
            "group": ["lateral", "axial", "torsional"], "harmonic": [1, 2],
            "node_z": ("node", np.array([nd.position[2] for nd in m.nodes]), {"units": "m"})},
            attrs={"title": "helixdyn modal analysis (mean mesh stiffness, non-rotating)",
                   "mesh_stiffness_N_per_m": self.mesh_stiffness,
                   "rigid_modes_removed": self.rigid_modes_removed, "mesh_mode_share": MESH_MODE_SHARE,
                   **({} if self.mesh_search is None else {
                       "mesh_frequency_estimate_Hz": self.mesh_search["estimate_Hz"],
                       "dominant_mesh_mode_frequencies_Hz": list(self.mesh_search["frequencies"]),
                       "dominant_mesh_mode_energy": list(self.mesh_search["mesh_energy"])})})

    def plot(self, modes=None):
        """Mode shapes along the shafts (`helixdyn.figures.system.plot_mode_shapes`); returns the matplotlib Figure."""
        from ..figures.system import plot_mode_shapes
        return plot_mode_shapes(self, modes)


def solve_modes(model, n_modes=20, *, mesh_stiffness=None, rolling_stiffness=None, method="auto",
                mesh_search=True) -> ModalResult:
    """First flexible modes of the system (rigid-body modes removed) with the mean mesh stiffness.

    Parameters
    ----------
    model : SystemModel
        The system.
    n_modes : int
        Number of flexible modes.
    mesh_stiffness : float, optional
        Mesh stiffness [N/m] along the flank normal (default: the model's mean k̄).
    rolling_stiffness : dict, optional
        Tangent 6×6 stiffness of each geometric rolling bearing (from `solve_static`).
    method : {"auto", "dense", "sparse"}
        Eigensolver: dense LAPACK, sparse shift-invert ARPACK, or by size.
    mesh_search : bool
        Also search the whole spectrum for the dominant mesh modes (`find_mesh_modes`, ``mesh_search`` of the
        result; most of the cost on a small model); False: only the first ``n_modes`` (``mesh_search`` None).

    Returns
    -------
    ModalResult
        Frequencies [Hz], mass-normalised shapes, kinetic-energy shares, mesh strain-energy fractions.
    """
    mats = model.assemble(mesh_stiffness=mesh_stiffness, rolling_stiffness=rolling_stiffness)
    free = model.free
    B = model.rigid_modes(mats)
    r = B.shape[1]
    Kf, Mf = mats.K[free][:, free], mats.M[free][:, free]
    nf = Kf.shape[0]
    n = min(n_modes + r, nf)
    with single_blas_thread():  # dense ~200-DOF eigenproblems: a second BLAS thread only costs, under load
        w, X = _eig(Kf, Mf, n, method)
    w, X = w[r:], X[:, r:]
    # mass normalisation (ARPACK and LAPACK already do this; keep it explicit and cheap)
    X = X / np.sqrt(np.einsum("ij,ij->j", X, Mf @ X))
    shapes = np.zeros((model.n_dof, X.shape[1]))
    shapes[free] = X
    MX = mats.M @ shapes
    kinetic = shapes * MX  # per-DOF share of φᵀMφ = 1
    per = kinetic.reshape(-1, 6, X.shape[1])
    groups = np.stack([per[:, LATERAL].sum(axis=(0, 1)), per[:, AXIAL].sum(axis=(0, 1)),
                       per[:, TORSIONAL].sum(axis=(0, 1))], axis=1)
    groups = np.clip(groups, 0.0, None)
    groups /= groups.sum(axis=1, keepdims=True)
    k = 0.0
    mesh = np.zeros(X.shape[1])
    search = None
    freqs = np.sqrt(np.clip(w, 0.0, None)) / (2.0 * np.pi)
    if model.mesh is not None:
        k = model.mesh.element.stiffness if mesh_stiffness is None else mesh_stiffness
        mesh = _mesh_energy(model, mats, shapes, k)
    if model.mesh is not None and mesh_search:
        search = find_mesh_modes(model, mats, k, r, method, Kf, Mf)
        top = freqs.max() if freqs.size else 0.0
        beyond = [f for f, e in zip(search["frequencies"], search["mesh_energy"])  # strongest first
                  if e >= MESH_MODE_SHARE and f > top * (1 + 1e-9)]
        search["modes_to_reach"] = _modes_below(Kf, Mf, beyond[0], r, method) if beyond else len(freqs)
    return ModalResult(model, freqs, shapes, groups, mesh, r, float(k), search)


def _mesh_energy(model, mats, shapes, k):
    """k̄ (Vᵀφ)² / (φᵀKφ) of each mode shape (columns of `shapes`)."""
    strain = np.einsum("ij,ij->j", shapes, mats.K @ shapes)
    return k * (model.mesh_vector() @ shapes) ** 2 / strain


def mesh_frequency_estimate(model, mats, mesh_stiffness) -> tuple[float, float]:
    """``(f, m_e)``: f = √(k̄/m_e)/2π [Hz] with m_e = 1/(Vᵀ M⁻¹ V) [kg], the free-mass effective mass of the mesh
    deflection δ = Vᵀq: the mass the mesh spring would see if the nodes it acts on were free of everything else.

    It is the mesh mode only for two rigid gears with nothing else attached — the lumped torsional pair
    (`system.lumped`), where it is m_e = J₁J₂/((J₁r_b2² + J₂r_b1²) cos²β_b). On shafts (and gear bodies) it leaves
    out the inertia carried beyond the nodes the mesh acts on and takes their lateral freedom at face value, so it
    is the starting point of the search for the mesh modes (`find_mesh_modes`; within 8 % of yuan2018's dominant,
    elastic one), not a result: on rigid shafts and supports (E × 1000) the mesh mode lies 1.6 times below it
    (tests/system/test_lumped.py).

    Parameters
    ----------
    model : SystemModel
        A model with a mesh.
    mats : Matrices
        Its assembled matrices.
    mesh_stiffness : float
        k̄ [N/m].

    Returns
    -------
    tuple of float
        Frequency [Hz] and effective mass [kg].
    """
    free = model.free
    v = model.mesh_vector()[free]
    y = spla.spsolve(mats.M[free][:, free].tocsc(), v)
    m_e = 1.0 / float(v @ y)
    return float(np.sqrt(mesh_stiffness / m_e) / (2 * np.pi)), m_e


def find_mesh_modes(model, mats, mesh_stiffness, rigid: int = 0, method: str = "auto", Kf=None, Mf=None) -> dict:
    """The dominant mesh modes of the model, wherever they lie in the spectrum.

    Small models (up to `DENSE_LIMIT` free DOFs): every mode, dense. Larger ones: `MESH_SEARCH_MODES` modes by
    shift-invert Lanczos around the estimate of `mesh_frequency_estimate`.

    Parameters
    ----------
    model : SystemModel
        A model with a mesh.
    mats : Matrices
        Its assembled matrices.
    mesh_stiffness : float
        k̄ [N/m].
    rigid : int
        Number of rigid-body modes (dropped from the bottom of a dense spectrum).
    method : {"auto", "dense", "sparse"}
        Eigen-solver.
    Kf, Mf : sparse matrix, optional
        K and M on the free DOFs (taken from `mats` when not given).

    Returns
    -------
    dict
        ``estimate_Hz``, ``equivalent_mass_kg`` and, strongest first, ``frequencies`` [Hz] and
        ``mesh_energy`` of the modes holding at least `MESH_MODE_SHARE` (the strongest one when none does).
    """
    free = model.free
    if Kf is None:
        Kf, Mf = mats.K[free][:, free], mats.M[free][:, free]
    estimate, m_e = mesh_frequency_estimate(model, mats, mesh_stiffness)
    nf = Kf.shape[0]
    if method == "dense" or (method == "auto" and nf <= DENSE_LIMIT):
        w, X = sla.eigh(Kf.toarray(), Mf.toarray())
        w, X = w[rigid:], X[:, rigid:]
    else:
        sigma = (2 * np.pi * estimate) ** 2
        w, X = spla.eigsh(Kf.tocsc(), k=min(MESH_SEARCH_MODES, nf - 2), M=Mf.tocsc(), sigma=sigma, which="LM")
        keep = w > 1e-9 * sigma
        w, X = w[keep], X[:, keep]
    shapes = np.zeros((model.n_dof, X.shape[1]))
    shapes[free] = X
    energy = _mesh_energy(model, mats, shapes, mesh_stiffness)
    freqs = np.sqrt(np.clip(w, 0.0, None)) / (2 * np.pi)
    pick = np.flatnonzero(energy >= MESH_MODE_SHARE)
    if pick.size == 0 and energy.size:
        pick = np.array([int(np.argmax(energy))])
    order = pick[np.argsort(-energy[pick])]
    return {"estimate_Hz": estimate, "equivalent_mass_kg": m_e, "frequencies": freqs[order].tolist(),
            "mesh_energy": energy[order].tolist()}


def _modes_below(Kf, Mf, frequency, rigid, method) -> int:
    """Number of flexible modes at or below `frequency` [Hz] (the ``--modes`` that includes that mode)."""
    target = (2 * np.pi * frequency) ** 2 * (1 + 1e-6)
    if method == "dense" or (method == "auto" and Kf.shape[0] <= DENSE_LIMIT):
        w = sla.eigh(Kf.toarray(), Mf.toarray(), eigvals_only=True)
        return int(np.sum(w <= target)) - rigid
    # Sylvester's law of inertia: eigenvalues below the shift = negative eigenvalues of D in K − σM = L D Lᵀ
    _, d, _ = sla.ldl((Kf - target * Mf).toarray())
    return int(np.sum(np.linalg.eigvalsh(d) < 0)) - rigid


def crossing_speed(frequency, pinion_teeth: int, harmonic: int = 1):
    """Pinion speed [rpm] at which ``harmonic`` × the mesh frequency z1 n / 60 equals `frequency`.

    Parameters
    ----------
    frequency : float or array_like
        Natural frequency [Hz].
    pinion_teeth : int
        z1.
    harmonic : int
        Mesh-frequency harmonic (1, 2, ...).

    Returns
    -------
    float or numpy.ndarray
        Pinion speed [rpm].

    >>> float(crossing_speed(1000.0, 20))
    3000.0
    """
    return 60.0 * np.asarray(frequency, float) / (harmonic * pinion_teeth)


def rayleigh_coefficients(damping_ratio, low_frequency, high_frequency):
    """(α, β) of C = αM + βK with damping ratio ζ at two frequencies [Hz]."""
    w1, w2 = 2 * np.pi * low_frequency, 2 * np.pi * high_frequency
    alpha = 2 * damping_ratio * w1 * w2 / (w1 + w2)
    beta = 2 * damping_ratio / (w1 + w2)
    return alpha, beta


def damping_matrix(model, *, structural="rayleigh", damping_ratio=0.02, frequencies=(100.0, 5000.0),
                   modes: ModalResult | None = None, rolling_stiffness=None):
    """Global damping matrix for the dynamics: structural part + bearing/coupling damping + mesh c_m VVᵀ.

    structural: "rayleigh" (α M + β K_structure with ζ at ``frequencies`` [Hz], mesh excluded: the mesh
    damping is c_m from its own ζ_m, not proportional to the time-varying k_m), "modal" (ζ on every mode of
    ``modes``, C = M Φ diag(2ζω) Φᵀ M), or "none".
    """
    mats = model.assemble(rolling_stiffness=rolling_stiffness)
    C = mats.C
    if structural == "rayleigh":
        a, b = rayleigh_coefficients(damping_ratio, *frequencies)
        C = C + a * mats.M + b * mats.K_structure
    elif structural == "modal":
        if modes is None:
            raise ValueError("modal damping needs the modes (ModalResult)")
        MP = mats.M @ modes.shapes
        C = C + sp.csr_matrix(MP @ np.diag(2 * damping_ratio * 2 * np.pi * modes.frequencies) @ MP.T)
    elif structural != "none":
        raise ValueError(f"structural damping '{structural}' (allowed: rayleigh, modal, none)")
    return C.tocsr()
