"""Independent references for the identity tests: fine dense sweeps matched step to step."""

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.optimize import linear_sum_assignment


def fine_tracks(fam, fixed, grid, keep=None, shift=0.0):
    """numpy eig of the companion matrix at every value of a fine grid, matched by the Hungarian method
    on eigenvalue distance plus (1 - MAC); ``keep`` eigenvalues nearest ``shift`` (all by default)."""
    base = fam.resolve(fixed, free=("Omega",))
    tracks, previous = [], None
    for p in grid:
        K, C, M = (A.toarray() if sp.issparse(A) else A for A in fam.matrices({**base, "Omega": p}))
        n = len(K)
        lam, Z = sla.eig(np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]]))
        order = np.argsort(np.abs(lam - shift))[:keep]
        lam, U = lam[order], Z[:n, order] / np.linalg.norm(Z[:n, order], axis=0)
        if previous is not None:
            cost = np.abs(previous[0][:, None] - lam[None, :]) + 1 - np.abs(previous[1].conj().T @ U) ** 2
            col = linear_sum_assignment(cost)[1]
            lam, U = lam[col], U[:, col]
        tracks.append(lam)
        previous = (lam, U)
    return np.array(tracks)
