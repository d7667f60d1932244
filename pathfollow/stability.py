"""Stability of equilibria along a branch, and its Hopf points.

Along a branch of ``F(x, p) = 0`` read as the equilibria of ``x' = F(x, p)``, the eigenvalues of
``A = F_x`` nearest the imaginary axis are kept per point: all of them for a dense Jacobian, the
few nearest ``0`` and the latest critical frequencies ``i omega`` for a sparse one (shift-invert
ARPACK). A Hopf point is bracketed where the number of complex pairs with ``Re lam > 0`` changes
together with the number of unstable eigenvalues by two (a real pair ``+-r``, a neutral saddle,
changes neither; an unstable pair turning real changes only the first), and located by Newton's method on
the minimally augmented system (:class:`~pathfollow.augmented.Augmented`), quadratically, to
rounding in ``p``. Its first Lyapunov coefficient comes from :func:`~pathfollow.normalforms.first_lyapunov`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .augmented import Augmented
from .derivatives import Derivatives
from .linalg import BORDERED_ORDERING, Factorization
from .normalforms import first_lyapunov

__all__ = [
    "critical_eigenvalues",
    "hopf_sign",
    "pair_crossing_test",
    "real_crossing_test",
    "complex_unstable",
    "unstable_count",
    "locate_hopf",
]


def critical_eigenvalues(A, k: int = 6, shifts: Sequence[complex] = (), zero: bool = True) -> np.ndarray:
    """Eigenvalues of ``A`` sorted by decreasing real part: all of them for a dense matrix; for a sparse
    one, the ``k`` nearest each of ``0`` (unless ``zero=False``) and ``shifts`` (shift-invert ARPACK on a
    :class:`~pathfollow.linalg.Factorization` of ``A - s I``, so the LU is counted), merged.

    A shift on an eigenvalue makes ``A - s I`` singular to rounding: the inverse then has one huge
    eigenvalue and the others lose ``log10 |1 / (lam - s)|`` digits (at a Hopf point, shifted to ``i omega``,
    a spurious ``7e-4 - 1.009 i`` came back for the Brusselator grid). Callers that know an eigenvalue (a
    curve of Hopf points) shift beside it."""
    if not sp.issparse(A):
        lam = np.linalg.eigvals(A)
    else:
        n = A.shape[0]
        found = []
        Ac = sp.csc_matrix(A, dtype=complex)
        eye = sp.identity(n, dtype=complex, format="csc")
        for s in dict.fromkeys([0.0, *shifts] if zero else shifts):
            lu = Factorization(Ac - s * eye if s != 0 else Ac)
            if lu.singular:
                continue
            inverse = spla.LinearOperator((n, n), matvec=lu.solve, dtype=complex)
            try:
                found.append(
                    spla.eigs(
                        Ac,
                        k=min(k, n - 2),
                        sigma=s,
                        OPinv=inverse,
                        return_eigenvectors=False,
                        v0=np.cos(np.arange(1, n + 1)).astype(complex),
                    )
                )
            except (spla.ArpackNoConvergence, RuntimeError):
                continue
        lam = np.concatenate(found) if found else np.array([], complex)
        lam = _unique(lam)
    return lam[np.argsort(-lam.real, kind="stable")]


def _unique(lam: np.ndarray) -> np.ndarray:
    keep: list[complex] = []
    scale = max(1.0, float(np.max(np.abs(lam), initial=0.0)))
    for z in lam:
        if all(abs(z - y) > 1e-8 * scale for y in keep):
            keep.append(complex(z))
    return np.array(keep, complex)


def _classify(lam: np.ndarray):
    scale = max(1.0, float(np.max(np.abs(lam), initial=0.0)))
    real = lam[np.abs(lam.imag) <= 1e-9 * scale].real
    upper = lam[lam.imag > 1e-9 * scale]
    return real, upper, scale


def hopf_sign(lam: np.ndarray) -> float:
    """``(-1)^m`` for ``m`` complex pairs with ``Re lam > 0``: changes sign at a Hopf point (and where an
    unstable pair turns real, which the caller tells apart by the number of unstable eigenvalues). It
    needs only the eigenvalues near the axis, so it serves sparse systems, whose spectrum is partial."""
    return -1.0 if complex_unstable(lam) % 2 else 1.0


def pair_crossing_test(lam: np.ndarray) -> float:
    """``(-1)^m min |Re lam|`` over the complex pairs, ``m`` of them with ``Re lam > 0`` (1 without pairs): zero
    where a pair crosses the imaginary axis, and continuous there.

    The sign counts only the unstable pairs, so it serves partial spectra (the few eigenvalues a sparse
    system computes near the axis): a stable eigenvalue entering or leaving the computed set changes
    neither the count nor, unless it is the nearest the axis, the magnitude (the bialternate product's sign,
    one factor per computed pair and pair of real eigenvalues, flips with the computed set). An unstable pair turning
    real (an EP off the axis) changes the count with a
    jump in the magnitude: no point where a pair has ``Re lam = 0`` (callers confirm that), and a real pair
    ``+-r`` (a neutral saddle) changes nothing."""
    _, upper, _ = _classify(lam)
    if not upper.size:
        return 1.0
    sign = -1.0 if np.count_nonzero(upper.real > 0) % 2 else 1.0
    return float(sign * np.min(np.abs(upper.real)))


def real_crossing_test(lam: np.ndarray) -> float:
    """``(-1)^r min |lam|`` over the real eigenvalues, ``r`` of them positive (1 without any): zero where a real
    eigenvalue crosses 0. Like :func:`pair_crossing_test`, the count of unstable ones keeps it for partial
    spectra (a product of the signs of all computed real eigenvalues flips when a stable one enters or
    leaves the set); a pair turning real or complex changes ``r`` by 0 or 2."""
    real, _, _ = _classify(lam)
    if not real.size:
        return 1.0
    sign = -1.0 if np.count_nonzero(real > 0) % 2 else 1.0
    return float(sign * np.min(np.abs(real)))


def complex_unstable(lam: np.ndarray) -> int:
    """The number of complex pairs with ``Re lam > 0``."""
    return int(np.count_nonzero(_classify(lam)[1].real > 0))


def unstable_count(lam: np.ndarray) -> int:
    """The number of eigenvalues with ``Re lam > 0``."""
    return int(np.count_nonzero(lam.real > 0))


def eigenvectors(A, mu: complex) -> tuple[np.ndarray, np.ndarray]:
    """Right and left eigenvectors ``(v, w)`` of ``A`` (``A v = lam v``, ``w^H A = lam w^H``) for the
    eigenvalue nearest ``mu``."""
    if not sp.issparse(A):
        lam, left, right = sla.eig(A, left=True)
        k = int(np.argmin(np.abs(lam - mu)))
        return right[:, k], left[:, k]
    n = A.shape[0]
    v0 = np.cos(np.arange(1, n + 1)).astype(complex)
    v = spla.eigs(A.astype(complex), k=1, sigma=mu, v0=v0)[1][:, 0]
    w = spla.eigs(A.conj().T.astype(complex), k=1, sigma=np.conj(mu), v0=v0)[1][:, 0]
    return v, w


def newton(aug: Augmented, y: np.ndarray, P: np.ndarray, tol: float = 1e-13, max_iter: int = 25):
    """Newton's method on the square augmented system from ``y``: ``(y, converged, message)``.

    Converged: a step below ``tol`` relative to ``y``, or steps that stop shrinking once below ``1e-8``
    (rounding: on the Brusselator grid at 10^4 unknowns, ``|F_x| ~ 2e5``, the steps stall near ``1e-11``
    and the fixed ``1e-13`` was never met, so every Hopf point there failed to be located)."""
    previous = np.inf
    for it in range(max_iter):
        J = aug.jacobian(y, P)[0]
        x, Q, _ = aug.split(y, P)
        r = np.r_[aug.derivs.residual(x, Q), aug.residual(y, P)[aug.n :]]
        if not np.all(np.isfinite(r)):
            return y, False, "the residual became non-finite"
        dy = (Factorization(J, BORDERED_ORDERING) if sp.issparse(J) else Factorization(J)).solve(-r)
        if not np.all(np.isfinite(dy)):
            return y, False, "the augmented Jacobian is singular (a codimension-two point?)"
        size, step = 1 + np.max(np.abs(y)), float(np.max(np.abs(dy)))
        if step >= 0.5 * previous and previous <= 1e-8 * size:
            return y, True, f"converged to rounding in {it} iterations"
        y = y + dy
        if step <= tol * size:
            return y, True, f"converged in {it + 1} iterations"
        previous = step
    return y, False, f"Newton did not converge in {max_iter} iterations"


def locate_hopf(derivs: Derivatives, x: np.ndarray, p: float, omega: float) -> dict | None:
    """The Hopf point near the equilibrium ``(x, p)`` with a pair near ``+-i omega``: a dict of ``x``, ``p``,
    ``frequency``, ``lyapunov``, ``v``, ``w``; None when Newton fails or ends at ``omega = 0`` (no Hopf point)."""
    A = derivs.jacobian(x, np.array([p]))[0]
    v, w = eigenvectors(A, 1j * omega)
    aug = Augmented(derivs, "hopf", (0,), v, w)
    y, ok, _ = newton(aug, np.r_[x, p, omega], np.array([p]))
    if not ok:
        return None
    x, P, omega = aug.split(y, np.array([p]))
    A = derivs.jacobian(x, P)[0]
    _, v, w = aug.bordered(x, P, omega, A)
    scale = float(abs(A).sum(axis=1).max()) if sp.issparse(A) else float(np.abs(A).sum(axis=1).max())
    if abs(omega) <= 1e-8 * max(1.0, scale):
        return None
    if omega < 0:  # the conjugate pair: the same point, omega > 0 by convention
        omega, v, w = -omega, v.conj(), w.conj()
    l1 = first_lyapunov(derivs, x, P, omega, A, v, w)
    return {"x": x, "p": float(P[0]), "frequency": float(omega), "lyapunov": l1, "v": v, "w": w}
