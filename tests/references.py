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


def companion_eigenvalues(fam, values):
    """Every eigenvalue of a quadratic family at ``values``: numpy eig of its companion matrix."""
    K, C, M = (A.toarray() if sp.issparse(A) else np.asarray(A) for A in fam.matrices(fam.resolve(values)))
    n = len(K)
    return sla.eigvals(np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]]))


def ep_on_line(fam, param, fixed, p0, lam0, h=2e-4):
    """An EP on a parameter line from companion eigenvalues alone: near it the two coalescing eigenvalues
    have an analytic discriminant ``D(p) = (lam1 - lam2)^2`` with a simple zero at the EP and an analytic
    mean. Both are sampled at ``p0 + h k`` (``k = -2..2``, where the pair is well separated and eig
    accurate), fitted by quartics, and evaluated at ``D``'s root: ``(p_EP, lam_EP)`` to about ``h^5``."""
    ks = np.arange(-2, 3)
    D, mean = [], []
    for k in ks:
        z = companion_eigenvalues(fam, {**fixed, param: p0 + h * k})
        pair = z[np.argsort(np.abs(z - lam0))[:2]]
        D.append((pair[0] - pair[1]) ** 2)
        mean.append(pair.sum() / 2)
    d = (
        np.polyfit(ks, np.real(D), 4)
        if np.allclose(np.imag(D), 0, atol=1e-12 * np.abs(D).max())
        else np.polyfit(ks, D, 4)
    )
    roots = np.roots(d)
    k_ep = roots[np.argmin(np.abs(roots))].real
    return p0 + h * k_ep, complex(np.polyval(np.polyfit(ks, mean, 4), k_ep))
