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

__all__ = [
    "K1",
    "D1",
    "N1",
    "FIG1",
    "family",
    "matrices",
    "UnperturbedBranch",
    "unperturbed_branches",
    "crossing",
    "coefficients",
    "sensitivity",
    "c_coefficient",
    "bubble_boundaries",
    "cf2",
    "exceptional_points",
    "exceptional_points_at_rest",
    "circulatory_real_parts",
    "dissipative_eigenvalues",
    "branch_cut",
    "indices",
]

FIG1 = {"kappa": 0.2, "delta": 0.1, "nu": 0.2}
"""The perturbation of the paper's Fig. 1 (d)-(f)."""

K1 = np.zeros((6, 6))
for (i, j), value in {
    (1, 1): 1,
    (1, 2): 2,
    (1, 3): 1,
    (1, 4): 2,
    (2, 2): 1,
    (2, 3): 3,
    (2, 4): 4,
    (3, 3): -3,
    (4, 4): -2.5,
    (5, 5): 4,
    (6, 6): 2,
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
        """ "forward", "backward" or "reflected" (a backward wave seen travelling forward)."""
        if self.alpha * self.epsilon > 0:
            return "forward"
        return (
            "reflected" if self.alpha * (self.alpha * self.omega_s + self.epsilon * self.s * Omega) < 0 else "backward"
        )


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


def _node(b1: UnperturbedBranch, b2: UnperturbedBranch) -> tuple[float, float]:
    """:func:`crossing`, where the formulas need one (an error names parallel branches)."""
    node = crossing(b1, b2)
    if node is None:
        raise pf.InvalidInputError(f"the branches {b1} and {b2} are parallel: they do not cross")
    return node


def indices(dp, n: int = 3, omega=(1.0, 3.0, 6.0), tol: float = 1e-6) -> dict:
    """The indices ``s, t, alpha, beta, epsilon, sigma`` of eq. (p5) of the unperturbed crossing at a
    DP (anything with ``params["Omega"]`` and ``eigenvalue``, e.g. a :class:`pathfollow.DiabolicalPoint`);
    empty if no two branches of (i5) cross there."""
    Omega, lam = dp.params["Omega"], complex(dp.eigenvalue)
    branches = unperturbed_branches(n, omega)
    for i, b1 in enumerate(branches):
        for b2 in branches[i + 1 :]:
            node = crossing(b1, b2)
            if node is not None and abs(node[0] - Omega) <= tol and abs(1j * node[1] - lam) <= tol * max(1.0, abs(lam)):
                return {
                    "s": b1.s,
                    "t": b2.s,
                    "alpha": b1.alpha,
                    "beta": b2.alpha,
                    "epsilon": b1.epsilon,
                    "sigma": b2.epsilon,
                }
    return {}


# --------------------------------------------------------------------------------------------- the paper's closed forms
def _block(A: np.ndarray, s: int, t: int) -> np.ndarray:
    """The 2 x 2 block ``A_st`` of eq. (p6)."""
    return A[2 * s - 2 : 2 * s, 2 * t - 2 : 2 * t]


def _IJ(eps: int, sig: int):
    """``I_{eps sigma}`` and ``J_{eps sigma}`` of eq. (p10)."""
    return np.diag([eps, sig]).astype(float), np.array([[0.0, -sig], [eps, 0.0]])


def _perturbation(K, D, N, n: int):
    default = lambda A, A0: (A0 if n == 3 else np.zeros((2 * n, 2 * n))) if A is None else np.asarray(A, float)
    return default(K, K1), default(D, D1), default(N, N1)


def coefficients(
    b1: UnperturbedBranch, b2: UnperturbedBranch, delta=0.0, kappa=0.0, nu=0.0, K=None, D=None, N=None, n=3
):
    """``(A1, A2, B1, B2)`` of eq. (p13) at the crossing of ``b1`` (s, alpha, epsilon) and ``b2`` (t, beta, sigma)."""
    K, D, N = _perturbation(K, D, N, n)
    s, t, eps, sig = b1.s, b2.s, b1.epsilon, b2.epsilon
    lam0 = 1j * _node(b1, b2)[1]
    I, J = _IJ(eps, sig)
    tr = np.trace
    Dst, Kst, Nst = _block(D, s, t), _block(K, s, t), _block(N, s, t)
    A1 = delta * lam0 * tr(_block(D, s, s)) + kappa * tr(_block(K, s, s)) + eps * 2j * nu * N[2 * s - 2, 2 * s - 1]
    A2 = sig * nu * tr(Nst @ I) + 1j * (delta * lam0 * tr(Dst @ J) + kappa * tr(Kst @ J))
    B1 = delta * lam0 * tr(_block(D, t, t)) + kappa * tr(_block(K, t, t)) + sig * 2j * nu * N[2 * t - 2, 2 * t - 1]
    B2 = sig * nu * tr(Nst @ J) - 1j * (delta * lam0 * tr(Dst @ I) + kappa * tr(Kst @ I))
    return A1, A2, B1, B2


def c_coefficient(b1, b2, Omega, kappa=0.0, delta=0.0, nu=0.0, K=None, D=None, N=None, n=3) -> complex:
    """The complex coefficient ``c`` of eq. (p12a) near the crossing of ``b1`` and ``b2``."""
    K, D, N = _perturbation(K, D, N, n)
    s, t, alpha, beta, eps, sig, ws, wt = b1.s, b2.s, b1.alpha, b2.alpha, b1.epsilon, b2.epsilon, b1.omega_s, b2.omega_s
    Omega0, _ = _node(b1, b2)
    dO = Omega - Omega0
    A1, A2, B1, B2 = coefficients(b1, b2, delta, 0.0, nu, K, D, N, n)
    I, J = _IJ(eps, sig)
    Kst = _block(K, s, t)
    trKss, trKtt = np.trace(_block(K, s, s)), np.trace(_block(K, t, t))
    tKJ, tKI = np.trace(Kst @ J), np.trace(Kst @ I)
    mix = alpha * ws * B1.imag - beta * wt * A1.imag
    im = (
        (alpha * wt * A1.imag - beta * ws * B1.imag) / (8 * ws * wt) * (s * eps - t * sig) * dO
        + kappa * (alpha * ws * trKtt - beta * wt * trKss) * mix / (32 * ws**2 * wt**2)
        - alpha * beta * kappa * (A2.real * tKJ - B2.real * tKI) / (8 * ws * wt)
    )
    re = (
        ((t * sig - s * eps) / 2 * dO + kappa * (beta * ws * trKtt - alpha * wt * trKss) / (8 * ws * wt)) ** 2
        + alpha * beta * (tKJ**2 + tKI**2) / (16 * ws * wt) * kappa**2
        - (mix**2 + 4 * alpha * beta * ws * wt * (A2.real**2 + B2.real**2)) / (64 * ws**2 * wt**2)
    )
    return complex(re, im)


def sensitivity(b1, b2, Omega, kappa=0.0, delta=0.0, nu=0.0, K=None, D=None, N=None, n=3) -> np.ndarray:
    """The two eigenvalues of eq. (p12) near the crossing of ``b1`` and ``b2``: ``center +- i sqrt(c)``."""
    K, D, N = _perturbation(K, D, N, n)
    s, t, alpha, beta, eps, sig, ws, wt = b1.s, b2.s, b1.alpha, b2.alpha, b1.epsilon, b2.epsilon, b1.omega_s, b2.omega_s
    Omega0, omega0 = _node(b1, b2)
    A1, _, B1, _ = coefficients(b1, b2, delta, 0.0, nu, K, D, N, n)
    trKss, trKtt = np.trace(_block(K, s, s)), np.trace(_block(K, t, t))
    re = -(A1.imag / (alpha * ws) + B1.imag / (beta * wt)) / 8
    im = omega0 + (Omega - Omega0) / 2 * (s * eps + t * sig) + kappa / 8 * (trKss / (alpha * ws) + trKtt / (beta * wt))
    root = 1j * np.sqrt(c_coefficient(b1, b2, Omega, kappa, delta, nu, K, D, N, n))
    return np.array([re + 1j * im + root, re + 1j * im - root])


def bubble_boundaries(b1, b2, K=None, n=3) -> tuple[float, float] | None:
    """The slopes ``dkappa/dOmega`` of the two lines (c5) bounding the instability bubble at a mixed
    crossing (``kappa = slope * (Omega - Omega_0)``), or None at a definite crossing."""
    K, _, _ = _perturbation(K, None, None, n)
    s, t, alpha, beta, eps, sig, ws, wt = b1.s, b2.s, b1.alpha, b2.alpha, b1.epsilon, b2.epsilon, b1.omega_s, b2.omega_s
    if alpha * beta > 0:
        return None
    k = lambda i, j: K[i - 1, j - 1]
    root = 2 * np.sqrt(
        (
            (eps * k(2 * s - 1, 2 * t - 1) + sig * k(2 * s, 2 * t)) ** 2
            + (eps * k(2 * s - 1, 2 * t) - sig * k(2 * s, 2 * t - 1)) ** 2
        )
        / (-alpha * beta * ws * wt)
    )
    base = (k(2 * t - 1, 2 * t - 1) + k(2 * t, 2 * t)) / (beta * wt) - (k(2 * s - 1, 2 * s - 1) + k(2 * s, 2 * s)) / (
        alpha * ws
    )
    return tuple(sorted(4 * (s * eps - t * sig) / (base + r) for r in (root, -root)))


def cf2(b1, b2, delta=0.0, nu=0.0, K=None, D=None, N=None, n=3) -> tuple[float, float, float]:
    """``(U, D, N)`` of eq. (cf2) at the crossing of ``b1`` and ``b2``: EPs exist iff ``N/D > 0``."""
    K, D, N = _perturbation(K, D, N, n)
    s, t, alpha, beta, eps, sig, ws, wt = b1.s, b2.s, b1.alpha, b2.alpha, b1.epsilon, b2.epsilon, b1.omega_s, b2.omega_s
    A1, A2, B1, B2 = coefficients(b1, b2, delta, 0.0, nu, K, D, N, n)
    I, J = _IJ(eps, sig)
    Kst = _block(K, s, t)
    tKJ, tKI = np.trace(Kst @ J), np.trace(Kst @ I)
    mix = alpha * ws * B1.imag - beta * wt * A1.imag
    U = (A2.real * tKJ - B2.real * tKI) / mix
    Dn = U**2 + alpha * beta * ((tKJ / (2 * np.sqrt(ws * wt))) ** 2 + (tKI / (2 * np.sqrt(ws * wt))) ** 2)
    Nn = (mix / (4 * ws * wt)) ** 2 + alpha * beta * (
        (A2.real / (2 * np.sqrt(ws * wt))) ** 2 + (B2.real / (2 * np.sqrt(ws * wt))) ** 2
    )
    return float(U), float(Dn), float(Nn)


def exceptional_points(b1, b2, delta=0.0, nu=0.0, K=None, D=None, N=None, n=3) -> list[tuple[float, float]]:
    """The EPs ``(Omega_EP, kappa_EP)`` of eq. (cf1)-(cf2) unfolding from the crossing of ``b1`` and ``b2``
    (empty when ``N/D < 0`` or ``D = 0``: the crossing produces no EP)."""
    U, Dn, Nn = cf2(b1, b2, delta, nu, K, D, N, n)
    if Dn == 0 or Nn / Dn < 0:
        return []  # a vanishing coupling block (D = 0) or N/D < 0: no EP
    K = _perturbation(K, None, None, n)[0]
    s, t, alpha, beta, eps, sig, ws, wt = b1.s, b2.s, b1.alpha, b2.alpha, b1.epsilon, b2.epsilon, b1.omega_s, b2.omega_s
    Omega0, _ = _node(b1, b2)
    trKss, trKtt = np.trace(_block(K, s, s)), np.trace(_block(K, t, t))
    r = np.sqrt(Nn / Dn)
    slope = (4 * ws * wt * U - beta * ws * trKtt + alpha * wt * trKss) / (4 * ws * wt * (t * sig - s * eps))
    return [(Omega0 + slope * r, r), (Omega0 - slope * r, -r)]


def exceptional_points_at_rest(s: int, delta=0.0, nu=0.0, K=None, D=None, N=None, n=3):
    """Eq. (cf3): the EPs from the doublet ``i omega_s`` at ``Omega = 0`` under a purely circulatory
    (``delta = 0``: ``Omega = 0, kappa = +-2 nu n_{2s-1,2s} / (rho1 - rho2)``) or purely dissipative
    (``nu = 0``: ``Omega = +-delta (mu1 - mu2) / (4 s), kappa = 0``) perturbation; ``rho``, ``mu`` the
    eigenvalues of the blocks ``K_ss``, ``D_ss`` (in descending order)."""
    K, D, N = _perturbation(K, D, N, n)
    if delta != 0 and nu != 0:
        raise pf.InvalidInputError(
            "eq. (cf3) holds for a purely circulatory (delta = 0) or purely dissipative (nu = 0) perturbation"
        )
    if delta == 0:
        rho = np.sort(np.linalg.eigvalsh(_block(K, s, s)))[::-1]
        k = 2 * nu * N[2 * s - 2, 2 * s - 1] / (rho[0] - rho[1])
        return [(0.0, k), (0.0, -k)]
    mu = np.sort(np.linalg.eigvalsh(_block(D, s, s)))[::-1]
    w = delta * (mu[0] - mu[1]) / (4 * s)
    return [(w, 0.0), (-w, 0.0)]


def circulatory_real_parts(s: int, Omega, kappa, nu, K=None, N=None, n=3, omega=(1.0, 3.0, 6.0)) -> np.ndarray:
    """Eqs. (cf4)-(cf6): ``Re lam`` of the two eigenvalues from the doublet ``i omega_s`` under
    ``kappa K + nu N`` at small ``Omega``: crossing linearly in ``Omega`` on the branch cut
    (cf4, ``kappa^2 > kappa_EP^2``), avoided crossing (cf5, ``kappa^2 < kappa_EP^2``), touching
    like ``sqrt(Omega)`` at the EP (cf6, ``kappa = kappa_EP``)."""
    K, _, N = _perturbation(K, None, N, n)
    ws, n12 = float(omega[s - 1]), N[2 * s - 2, 2 * s - 1]
    rho = np.sort(np.linalg.eigvalsh(_block(K, s, s)))[::-1]
    gap = kappa**2 - (2 * nu * n12 / (rho[0] - rho[1])) ** 2
    if gap > 0:
        re = 2 * nu * s * n12 / ((rho[0] - rho[1]) * np.sqrt(gap)) * Omega
    elif gap < 0:
        re = (rho[0] - rho[1]) / (4 * ws) * np.sqrt(-gap)
    else:
        re = 0.5 * np.sqrt(abs(2 * nu * s * n12 * Omega / ws))
    return np.array([re, -re])


def dissipative_eigenvalues(s: int, Omega, kappa, delta, K=None, D=None, n=3, omega=(1.0, 3.0, 6.0)) -> np.ndarray:
    """Eqs. (cf7)-(cf9): the two eigenvalues from the doublet ``i omega_s`` under
    ``kappa K + delta D`` at small ``kappa``: real parts crossing on the branch cut
    ``Omega^2 > Omega_EP^2`` (cf7), imaginary parts crossing for ``Omega^2 < Omega_EP^2`` (cf8),
    both touching like ``sqrt(kappa)`` at ``Omega = Omega_EP`` (cf9)."""
    K, D, _ = _perturbation(K, D, None, n)
    ws, Kss, Dss = float(omega[s - 1]), _block(K, s, s), _block(D, s, s)
    mu = np.sort(np.linalg.eigvalsh(Dss))[::-1]
    gamma = 2 * np.trace(Kss @ Dss) - np.trace(Kss) * np.trace(Dss)
    gap = Omega**2 - (delta * (mu[0] - mu[1]) / (4 * s)) ** 2
    decay = -delta * np.trace(Dss) / 4
    if gap > 0:
        re = gamma * delta * kappa / (16 * s * ws * np.sqrt(gap))
        return decay + 1j * ws + np.array([-re + 1j * s * np.sqrt(gap), re - 1j * s * np.sqrt(gap)])
    shift = 1j * (ws + np.trace(Kss) * kappa / (4 * ws))
    if gap < 0:
        im = gamma * delta * kappa / (16 * s * ws * np.sqrt(-gap))
        return decay + shift + np.array([s * np.sqrt(-gap) - 1j * im, -s * np.sqrt(-gap) + 1j * im])
    root = (1 + 1j) / 4 * np.sqrt(complex(-delta * kappa * gamma / ws))
    return decay + shift + np.array([root, -root])


def branch_cut(b1, b2, Omega, delta=0.0, nu=0.0, K=None, D=None, N=None, n=3) -> float:
    """``kappa`` on the line ``Im c = 0`` (eq. p12a) through the EPs, at ``Omega``."""
    c0 = c_coefficient(b1, b2, Omega, 0.0, delta, nu, K, D, N, n).imag
    c1 = c_coefficient(b1, b2, Omega, 1.0, delta, nu, K, D, N, n).imag
    return -c0 / (c1 - c0)
