"""Exceptional points of large sparse families: Newton on a minimally augmented system.

With borders ``b``, ``c`` (``n x 2``: the two-dimensional left and right near-null spaces of ``L`` at the
guess) the bordered matrix

    B = [[L(lam, p), b], [c^H, 0]],     B [V; G] = [0; I],     [W; H]^T B = [0, I]

is nonsingular near the EP, and ``det L = +-det B det G``: the eigenvalues are the zeros of ``f = det G``
(2 x 2), and an EP is a double one, ``f = f_lam = 0``, where ``G`` has rank one. Two borders, not one: near
the DP an EP unfolds from, ``L`` has two small singular values, and a singly bordered ``g`` has a pole
between its two zeros. The derivatives are ``G_z = -W^T L_z V`` (Govaerts' bordering, as in
:mod:`pathfollow.augmented`), and by the bordered identities ``W_p^T L' V = W^T L_p V_lam`` and
``W^T L' V_p = W_lam^T L_p V``

    G_lamlam = -(W^T L'' V + 2 W^T L' V_lam),     G_lamp = -(W^T L_p V_lam + W^T L'_p V + W_lam^T L_p V),

with ``B [V_lam; G_lam] = -[L' V; 0]`` and ``[W_lam; .]^T B = -[W^T L', 0]``; ``f``'s derivatives follow from
the adjugate (``f_lam = tr(adj G G_lam)``, ``f_lamlam = 2 det G_lam + tr(adj G G_lamlam)``, ...), analytic in
``lam`` (transposes, not conjugates). A Newton step is one sparse LU of ``B`` (size ``n + 2``, complex) and
four solves with two right-hand sides each, where the Jordan-chain system of :mod:`pathfollow.jordan`
factors a real matrix of size ``4n + 4``: at 20,000 degrees of freedom some 60 ms instead of 600 ms. The
Jordan chain is ``u = V a`` with ``G a = 0`` and ``v = V_lam a + V beta``. Newton stops on the size of its
step in ``(lam, p)``, not on the residual: for a stiff finite-element model the relative residual of a
point a thousandth away from the EP is already 1e-12, and only the step (which shrinks quadratically) says
how far the iterate is from the EP.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .families import Family
from .jordan import chain_norms, chain_residual, norm1
from .linalg import BORDERED_ORDERING, BORDERED_PIVOTING, Factorization, null_spaces, real_direction

__all__ = ["BorderedChain", "BorderedNewton", "border_scale", "borders", "bordered_newton", "renewed_borders"]


@dataclass
class BorderedNewton:
    """Where :func:`bordered_newton` ended: the Jordan chain ``(u, v)`` at ``lam`` and ``values``, normalised
    by ``c`` (``c^H u = 1``, ``c^H v = 0``), the relative residual of the chain at each iterate, the status
    ("converged", "not_converged", "diverged") and why, and the unit left eigenvector ``w`` (``w^H L = 0``)."""

    u: np.ndarray
    v: np.ndarray
    lam: complex
    values: dict[str, float]
    c: np.ndarray
    history: list[float]
    status: str
    message: str
    w: np.ndarray | None = None


def _adj(X: np.ndarray) -> np.ndarray:
    """The adjugate of a 2 x 2 matrix (linear in ``X``)."""
    return np.array([[X[1, 1], -X[0, 1]], [-X[1, 0], X[0, 0]]])


class BorderedChain:
    """The bordered solves at one point ``(lam, values)`` with borders ``b``, ``c``: ``f = det G`` and its
    derivatives in ``lam`` and the parameters ``names``, and the Jordan chain."""

    def __init__(self, family: Family, lam: complex, values: Mapping[str, float], b, c, names: Sequence[str]) -> None:
        self.L, self.L1 = family.matrix(lam, values), family.dlam(lam, values)
        n = self.L.shape[0]
        B = sp.bmat([[self.L, b], [c.conj().T, None]], format="csc")
        lu = Factorization(B, BORDERED_ORDERING, BORDERED_PIVOTING)
        self.singular = lu.singular
        if lu.singular:
            return
        E = np.zeros((n + 2, 2), complex)
        E[n:] = np.eye(2)
        Y, Z = lu.solve(E), lu.solve(E, transpose=True)
        V, W = Y[:n], Z[:n]  # L V = -b G, W^T L = -G h^T
        self.V, self.W, self.G = V, W, Y[n:]
        L1V = self.L1 @ V
        self.G_lam = -W.T @ L1V
        Y = lu.solve(-np.r_[L1V, np.zeros((2, 2))])
        self.V_lam = Y[:n]
        W_lam = lu.solve(-np.r_[(W.T @ self.L1).T, np.zeros((2, 2))], transpose=True)[:n]
        G_ll = -(W.T @ (family.dlam2(lam, values) @ V) + 2 * W.T @ (self.L1 @ self.V_lam))
        adj = _adj(self.G)
        self.f = np.linalg.det(self.G)
        self.f_lam = np.trace(adj @ self.G_lam)
        self.f_ll = 2 * np.linalg.det(self.G_lam) + np.trace(adj @ G_ll)
        self.f_p, self.f_lp = [], []
        for k in names:
            Lp = family.dparam(k, lam, values)
            LpV = Lp @ V
            G_p = -W.T @ LpV
            G_lp = -(W.T @ (Lp @ self.V_lam) + W.T @ (family.dlam_dparam(k, lam, values) @ V) + W_lam.T @ LpV)
            self.f_p.append(np.trace(adj @ G_p))
            self.f_lp.append(np.trace(_adj(G_p) @ self.G_lam) + np.trace(adj @ G_lp))

    def jordan_chain(self) -> tuple[np.ndarray, np.ndarray]:
        """``(u, v)``: ``u = V a`` with ``G a = 0`` (``a`` the smallest right singular vector of ``G``), and
        ``v = V_lam a + V beta`` with ``G beta = -G_lam a`` (least squares): then ``L u = -b G a`` and
        ``L v + L' u = -b (G_lam a + G beta)``, both zero at an EP."""
        a = np.linalg.svd(self.G)[2][-1].conj()
        beta = np.linalg.lstsq(self.G, -self.G_lam @ a, rcond=None)[0]
        return self.V @ a, self.V_lam @ a + self.V @ beta

    def left_vector(self) -> np.ndarray:
        """The unit ``w`` with ``w^H L = 0`` where ``G`` has rank one: ``W^T L = -G c^H``, so ``(W a)^T L = 0``
        for ``a^T G = 0`` (``a`` the conjugate of ``G``'s smallest left singular vector)."""
        w = (self.W @ np.linalg.svd(self.G)[0][:, -1].conj()).conj()
        return w / np.linalg.norm(w)

    def system(self, real: bool) -> tuple[np.ndarray, np.ndarray]:
        """``(F, J)`` real, ``F = (f, f_lam)``: in the unknowns ``(Re lam[, Im lam], p...)``."""
        F = np.array([self.f, self.f_lam])
        J = np.column_stack([[self.f_lam, self.f_ll], *zip(self.f_p, self.f_lp)])
        if real:
            return F.real, np.column_stack([J[:, 0].real, J[:, 1:].real])
        J = np.column_stack([J[:, 0], 1j * J[:, 0], J[:, 1:]])  # d/d(Im lam) = i d/dlam
        return np.r_[F.real, F.imag], np.r_[J.real, J.imag]


def borders(family: Family, lam: complex, values: Mapping[str, float], u: np.ndarray | None, real: bool):
    """``(b, c)``: the two-dimensional left and right near-null spaces of ``L`` at ``(lam, values)`` (``u``
    first among the right ones, when given), ``b`` in units of ``L`` so that ``B`` is balanced."""
    L = family.matrix(lam, values)
    right, left = null_spaces(L, 2)
    if u is not None:
        right = np.linalg.qr(np.column_stack([u, right]))[0][:, :2]
    if real:
        right, left = (np.linalg.qr(np.column_stack([real_direction(x) for x in X.T]))[0] for X in (right, left))
    return border_scale(family, lam, values, right) * left, right


def border_scale(family: Family, lam: complex, values: Mapping[str, float], right: np.ndarray) -> float:
    """The border's size: ``|L|`` per row, or ``|L' u|`` where that is larger."""
    L = family.matrix(lam, values)
    return max(norm1(L) / L.shape[0], float(np.linalg.norm(family.dlam(lam, values) @ right[:, 0])))


def renewed_borders(chain: BorderedChain, scale: float, real: bool):
    """Borders from a chain's own ``V`` and ``W`` (the near-null spaces where it was evaluated), for the next
    point of a curve: no new factorisation."""
    right, left = chain.V, chain.W.conj()
    if real:
        right, left = right.real, left.real
    return scale * np.linalg.qr(left)[0], np.linalg.qr(right)[0]


def bordered_newton(
    family: Family,
    values: Mapping[str, float],
    free: Sequence[str],
    u: np.ndarray | None,
    lam: complex,
    real: bool,
    tol: float = 1e-13,
    max_iter: int = 30,
) -> BorderedNewton:
    """Newton on ``(f, f_lam) = 0`` from ``lam`` and ``values`` (the free parameters' starting values among
    them), bordered by the two-dimensional right (``u`` first, when given) and left near-null spaces of ``L``
    there. Converged when the step in ``(lam, p)`` falls below ``tol`` relative to them, or below 1e-8 where
    the chain's residual stops falling (the rounding floor), and the chain's relative residual is at most
    1e-10. One free parameter: a real EP of a real family (``real``: real unknowns, a square system) or a
    codimension-one complex EP (Gauss-Newton)."""
    values, free = dict(values), tuple(free)
    b, c = borders(family, lam, values, u, real)
    k = 1 if real else 2  # real unknowns of lam
    z = np.array([lam.real, *([] if real else [lam.imag]), *(values[p] for p in free)])
    reach = 100 * (1 + np.abs(z).max())  # Newton running off this far from the guess has diverged
    start = z.copy()
    history: list[float] = []
    steps: list[float] = []  # the Newton steps' largest parts, each relative to |lam| or its parameter
    status, message = "not_converged", f"Newton did not converge in {max_iter} iterations"
    norms = chain_norms(family, lam, values)
    for it in range(max_iter + 1):
        chain = BorderedChain(family, lam, values, b, c, free)
        if chain.singular:
            status, message = "diverged", "the bordered matrix is singular here (the borders lost the null vectors)"
            break
        uj, vj = chain.jordan_chain()
        history.append(chain_residual(chain.L @ uj, chain.L @ vj + chain.L1 @ uj, uj, vj, norms))
        if steps and steps[-1] <= tol:
            status, message = "converged", "Newton step below tolerance"
            break
        if steps and steps[-1] <= 1e-8 and history[-1] > 0.5 * history[-2]:
            status, message = (
                "converged",
                f"at the rounding floor (the residual stopped falling; last step {steps[-1]:.1e})",
            )
            break
        if it == max_iter:
            break
        F, J = chain.system(real)
        dz = -np.linalg.lstsq(J, F, rcond=None)[0]
        if not np.all(np.isfinite(dz)):
            status, message = "diverged", "the Newton step is not finite"
            break
        z = z + dz
        steps.append(float(np.max(np.abs(dz) / np.maximum(1.0, np.r_[[np.linalg.norm(z[:k])] * k, np.abs(z[k:])]))))
        lam = complex(z[0]) if real else complex(z[0], z[1])
        values.update(zip(free, map(float, z[k:])))
        if np.abs(z - start).max() > reach:
            status, message = "diverged", "Newton ran far from the guess (no EP near it)"
            break
    if chain.singular:
        return BorderedNewton(c[:, 0], np.zeros_like(c[:, 0]), lam, values, c[:, 0], history, status, message)
    if status == "converged" and history[-1] > 1e-10:
        status, message = "not_converged", f"{message}, but the chain's relative residual is {history[-1]:.1e}"
    uj, vj = chain.jordan_chain()
    cj = uj / np.vdot(uj, uj)
    w = chain.left_vector()
    return BorderedNewton(uj, vj - np.vdot(cj, vj) * uj, lam, values, cj, history, status, message, w)
