"""The weakly anisotropic rotor, eq. (i1) of the paper:

``x'' + (2 Omega G + delta D) x' + (P + Omega^2 G^2 + kappa K + nu N) x = 0``, ``x`` in R^(2n),
``P = diag(w1^2, w1^2, ..., wn^2, wn^2)``, ``G = blockdiag(J, 2J, ..., nJ)``, ``J = [[0, -1], [1, 0]]``.

Defaults: n = 3, omega = (1, 3, 6) and the paper's K1, D1, N1; all perturbation
parameters (``kappa``, ``delta``, ``nu``) default to 0 and ``Omega`` to 0. The Fig. 1
perturbation is :data:`FIG1`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

import pathfollow as pf

__all__ = ["K1", "D1", "N1", "FIG1", "family", "matrices", "UnperturbedBranch", "unperturbed_branches", "crossing"]

FIG1 = {"kappa": 0.2, "delta": 0.1, "nu": 0.2}
"""The perturbation of the paper's Fig. 1 (d)-(f)."""

K1 = np.zeros((6, 6))
for (i, j), value in {
    (1, 1): 1, (1, 2): 2, (1, 3): 1, (1, 4): 2, (2, 2): 1, (2, 3): 3, (2, 4): 4, (3, 3): -3, (4, 4): -2.5, (5, 5): 4, (6, 6): 2,
}.items():
    K1[i - 1, j - 1] = K1[j - 1, i - 1] = value

D1 = np.array(
    [
        [-1, 2, 1, 7, 2, -2],
        [2, 3, -2, -4, 3, 1],
        [1, -2, 1, 8, 2, 1],
        [7, -4, 8, 3, -2, 3],
        [2, 3, 2, -2, 5, 5],
        [-2, 1, 1, 3, 5, 6],
    ],
    dtype=float,
)

N1 = np.array(
    [
        [0, -1, 1, -1, -3, 8],
        [1, 0, 2, 3, 2, 4],
        [-1, -2, 0, 7, 1, 3],
        [1, -3, -7, 0, 8, 2],
        [3, -2, -1, -8, 0, 2],
        [-8, -4, -3, -2, -2, 0],
    ],
    dtype=float,
)


def matrices(n: int = 3, omega=(1.0, 3.0, 6.0)):
    """``(P, G)`` of the isotropic rotor with ``n`` doublets of frequencies ``omega``."""
    omega = np.asarray(omega, dtype=float)
    if omega.shape != (n,) or np.any(omega <= 0):
        raise pf.InvalidInputError(f"omega must hold n = {n} positive frequencies, got {omega.tolist()}")
    J = np.array([[0.0, -1.0], [1.0, 0.0]])
    G = sla.block_diag(*[(s + 1) * J for s in range(n)])
    P = np.diag(np.repeat(omega**2, 2))
    return P, G


def family(n: int = 3, omega=(1.0, 3.0, 6.0), K=None, D=None, N=None) -> pf.QuadraticFamily:
    """The rotor (i1) as a :class:`pathfollow.QuadraticFamily` in ``Omega, kappa, delta, nu``.

    ``K``, ``D``, ``N`` default to the paper's K1, D1, N1 for n = 3 (zero for other n).
    """
    P, G = matrices(n, omega)
    size = 2 * n
    default = lambda A: A if n == 3 else np.zeros((size, size))
    K, D, N = (default(A0) if A is None else np.asarray(A, dtype=float) for A, A0 in ((K, K1), (D, D1), (N, N1)))
    for name, A in (("K", K), ("D", D), ("N", N)):
        if A.shape != (size, size):
            raise pf.InvalidInputError(f"{name} must be {size} x {size} for n = {n}, got {A.shape}")
    return pf.QuadraticFamily(
        np.eye(size),
        lambda Omega=0.0, delta=0.0: 2 * Omega * G + delta * D,
        lambda Omega=0.0, kappa=0.0, nu=0.0: P + Omega**2 * (G @ G) + kappa * K + nu * N,
    )


@dataclass(frozen=True)
class UnperturbedBranch:
    """``lam = i (alpha w_s + epsilon s Omega)`` of eq. (i5), with its eigenvector (i7)."""

    s: int
    alpha: int
    epsilon: int
    omega_s: float

    def eigenvalue(self, Omega):
        return 1j * (self.alpha * self.omega_s + self.epsilon * self.s * Omega)

    def eigenvector(self, n: int) -> np.ndarray:
        """``u_s^+ = (.., -i, 1, ..)`` for ``alpha = epsilon``, its conjugate ``u_s^-`` otherwise."""
        u = np.zeros(2 * n, dtype=complex)
        u[2 * self.s - 2], u[2 * self.s - 1] = -1j, 1.0
        return u if self.alpha == self.epsilon else u.conj()

    def wave(self, Omega: float) -> str:
        """"forward", "backward" or "reflected" (a backward wave seen travelling forward)."""
        if self.alpha * self.epsilon > 0:
            return "forward"
        return "reflected" if self.alpha * (self.alpha * self.omega_s + self.epsilon * self.s * Omega) < 0 else "backward"


def unperturbed_branches(n: int = 3, omega=(1.0, 3.0, 6.0)) -> list[UnperturbedBranch]:
    """The 4n branches of eq. (i5)."""
    return [UnperturbedBranch(s, a, e, float(omega[s - 1])) for s in range(1, n + 1) for a in (1, -1) for e in (1, -1)]


def crossing(b1: UnperturbedBranch, b2: UnperturbedBranch) -> tuple[float, float] | None:
    """``(Omega_0, omega_0)`` of eq. (p5) where two branches cross, or None if they are parallel."""
    s, t, alpha, beta, eps, sig = b1.s, b2.s, b1.alpha, b2.alpha, b1.epsilon, b2.epsilon
    if sig * t - eps * s == 0:
        return None
    Omega0 = (alpha * b1.omega_s - beta * b2.omega_s) / (sig * t - eps * s)
    omega0 = (alpha * sig * b1.omega_s * t - beta * eps * b2.omega_s * s) / (sig * t - eps * s)
    return Omega0, omega0
