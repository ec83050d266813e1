"""Rigid-body motions of a `SystemModel` that strain nothing: the null space the static and modal solvers remove."""
from __future__ import annotations

import numpy as np


def rigid_modes(model, mats) -> np.ndarray:
    """Basis (n_dof, r) of the rigid motions that strain nothing (null space of K on the free DOFs).

    Parameters
    ----------
    model : SystemModel
        The system.
    mats : Matrices
        Its assembled matrices (``K_external`` is used).

    Returns
    -------
    numpy.ndarray
        (n_dof, r) basis, zero on fixed DOFs.

    Candidates are the six rigid motions of every shaft (extra torsional nodes turn with the shaft their
    coupling joins, gear rim nodes with their hub station), which strain no shaft element exactly, and every free
    DOF of a node on no shaft (a lumped gear). Among the combinations that respect the fixed DOFs, those storing no
    energy in the bearings, couplings, gear bodies and mesh are the rigid modes. Working with the non-shaft elements
    only keeps the test free of the shafts'
    round-off, whatever the stiffness contrast.
    """
    from scipy.linalg import eigh, null_space, solve_triangular
    cand = []
    for s in model.shafts:
        pos = np.array([model.nodes[i].position for i in s.node_indices])
        centre = np.array([pos[0, 0], pos[0, 1], pos[:, 2].mean()])  # a point on the shaft axis
        dofs = (6 * s.node_indices[:, None] + np.arange(6)).ravel()
        for k in range(6):
            u = np.zeros(model.n_dof)
            blk = np.zeros((len(pos), 6))
            if k < 3:
                blk[:, k] = 1.0
            else:
                w = np.eye(3)[k - 3]
                blk[:, :3] = np.cross(w, pos - centre)
                blk[:, 3:] = w
            u[dofs] = blk.ravel()
            for body in model.bodies.values():  # a gear's rim node moves with its hub station
                if body.hub_dof // 6 in s.node_indices:
                    u[body.rim_dof + np.arange(6)] = u[body.hub_dof + np.arange(6)]
            if k == 5:  # extra torsional nodes coupled to this shaft turn with it
                for _ in range(len(model.couplings)):
                    for t in model.couplings:
                        if t.dof_b is None:
                            continue
                        for a, b in ((t.dof_a, t.dof_b), (t.dof_b, t.dof_a)):
                            if u[a] != 0 and model.nodes[b // 6].shaft is None:
                                u[b] = u[a]
            cand.append(u)
    free = model.free
    for nd in model.nodes:  # a node on no shaft (a lumped gear, a rotor): each of its free DOFs moves alone
        if nd.shaft is None:
            for k in range(6):
                if free[6 * nd.index + k]:
                    u = np.zeros(model.n_dof)
                    u[6 * nd.index + k] = 1.0
                    cand.append(u)
    if not cand:
        return np.zeros((model.n_dof, 0))
    R = np.array(cand).T
    fixed = np.flatnonzero(~model.free)
    if fixed.size:
        R = R @ null_space(R[fixed])
        R[fixed] = 0.0
    if R.shape[1] == 0:
        return R
    Kx = mats.K_external
    A = R.T @ (Kx @ R)
    E = np.abs(R).T @ (abs(Kx) @ np.abs(R))  # the round-off of A's entries is eps × these
    # each candidate scaled to unit energy first: the bearings (up to 10^15 N/m) and the mesh (10^8-10^9) then
    # weigh alike, and the rigid combinations come out to round-off of their own size, whatever the contrast (a
    # plain eigh of A keeps only eps × its largest entry: at 10^7 stiffer supports the gear train's rotation did
    # work on balanced loads at 1e-8 of their size)
    d = np.sqrt(np.abs(np.diag(A)))
    d[d == 0.0] = 1.0
    dd = d[:, None] * d[None, :]
    w, Y = eigh(A / dd)
    tol = max(1e-12, 100.0 * np.finfo(float).eps * float(np.max(np.sum(E / dd, axis=1))))  # a combination whose
    X = Y[:, w < tol] / d[:, None]  # energy is within A's round-off strains nothing
    if X.shape[1] == 0:
        return R @ X
    L = np.linalg.cholesky(X.T @ (R.T @ R) @ X)  # orthonormal columns, as before
    return R @ solve_triangular(L, X.T, lower=True).T
