"""The Brusselator: the ODE ``u' = A - (B + 1) u + u^2 v, v' = B u - u^2 v`` and its 1-D reaction-diffusion
discretisation on ``N`` interior nodes of ``(0, 1)`` with Dirichlet values at the equilibrium.

The homogeneous state ``(A, B / A)`` is an equilibrium of both. The ODE has its Hopf point at
``B = 1 + A^2`` with frequency ``A``. On the grid, mode ``j`` of the discrete Laplacian (eigenvalue
``mu_j = -(4 / h^2) sin^2(j pi h / 2)``, ``h = 1 / (N + 1)``) sees the Jacobian
``[[B - 1 + d1 mu_j, A^2], [-B, -A^2 + d2 mu_j]]``; it loses stability in a Hopf bifurcation where its
trace vanishes with a positive determinant, first for ``j = 1``:
``B_H = 1 + A^2 - (d1 + d2) mu_1`` (:func:`hopf_reaction_diffusion`), an exact reference for the
discretised problem.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.sparse as sp

__all__ = ["ode", "reaction_diffusion", "hopf_reaction_diffusion", "laplacian_eigenvalue"]


def ode(x, B, A=1.0):
    """The Brusselator ODE's right-hand side (``F(x, B)``, ``A`` as a second parameter)."""
    u, v = x[0], x[1]
    return [A - (B + 1) * u + u**2 * v, B * u - u**2 * v]


def laplacian_eigenvalue(N: int, j: int = 1) -> float:
    h = 1.0 / (N + 1)
    return -4.0 / h**2 * np.sin(j * np.pi * h / 2) ** 2


def reaction_diffusion(N: int, d1: float = 0.008, d2: float = 0.004):
    """``F(x, B, A=1)`` with ``x = (u_1, v_1, ..., u_N, v_N)`` (interleaved: a banded Jacobian), written with
    sparse matrix products only, so that CasADi traces it (exact sparse Jacobians and derivatives)."""
    h2 = (1.0 / (N + 1)) ** 2
    L = sp.diags([np.ones(N - 1), -2 * np.ones(N), np.ones(N - 1)], [-1, 0, 1]) / h2
    ends = np.zeros(N)
    ends[[0, -1]] = 1.0 / h2  # the Dirichlet values enter the end rows
    eye = sp.identity(2 * N, format="csr")
    Su, Sv = eye[0::2], eye[1::2]  # u = Su x, v = Sv x; x = Su^T u + Sv^T v
    mats = {"L": L, "Su": Su, "Sv": Sv, "SuT": Su.T.tocsr(), "SvT": Sv.T.tocsr()}
    traced = {
        k: ca.DM(
            ca.Sparsity(M.shape[0], M.shape[1], M.tocsc().indptr.tolist(), M.tocsc().indices.tolist()), M.tocsc().data
        )
        for k, M in mats.items()
    }

    def F(x, B, A=1.0):
        m = traced if isinstance(x, (ca.SX, ca.MX)) else mats
        mul = ca.mtimes if m is traced else (lambda M, z: M @ z)
        u, v = mul(m["Su"], x), mul(m["Sv"], x)
        fu = d1 * (mul(m["L"], u) + A * ends) + A - (B + 1) * u + u**2 * v
        fv = d2 * (mul(m["L"], v) + B / A * ends) + B * u - u**2 * v
        return mul(m["SuT"], fu) + mul(m["SvT"], fv)

    return F


def hopf_reaction_diffusion(N: int, A: float = 1.0, d1: float = 0.008, d2: float = 0.004) -> tuple[float, float]:
    """``(B_H, omega)`` of the discretised problem's first Hopf point (mode 1)."""
    mu = laplacian_eigenvalue(N, 1)
    B = 1 + A**2 - (d1 + d2) * mu
    a11, a22 = B - 1 + d1 * mu, -(A**2) + d2 * mu
    det = a11 * a22 + B * A**2
    return B, float(np.sqrt(det))
