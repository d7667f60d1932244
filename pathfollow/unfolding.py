"""First-order unfolding of a diabolical point: the paper's eq. (p8) for any family.

At a semisimple double eigenvalue ``lam0`` of ``L(lam; p0)`` with right eigenvectors
``U = [u1 u2]`` and left eigenvectors ``V`` (``V^H L = 0``), the eigenvalues near
``(lam0, p0)`` solve ``det(Q (lam - lam0) + sum_i R_i dp_i) = 0`` with ``Q = V^H L_lam U``
and ``R_i = V^H L_{p_i} U``; i.e. ``lam - lam0`` are the eigenvalues of
``M(dp) = -sum_i Q^{-1} R_i dp_i``. The two coincide where the discriminant
``(tr M)^2 - 4 det M = dp^T H dp`` vanishes: a complex quadratic form in ``dp``, whose real
zeros in a parameter plane are the predicted exceptional points.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.optimize as so

from .errors import InvalidInputError, PathfollowError
from .families import Family
from .linalg import null_space

__all__ = ["Unfolding", "unfold"]


@dataclass(frozen=True)
class Unfolding:
    """The 2 x 2 first-order model of the eigenvalues near a DP.

    Attributes
    ----------
    params : dict
        All parameter values at the DP.
    eigenvalue : complex
        The double eigenvalue ``lam0``.
    right, left : ndarray (n, 2)
        Orthonormal bases of the right and left eigenspaces.
    Q : ndarray (2, 2)
        ``V^H L_lam U``.
    R : dict
        ``V^H L_{p_i} U`` for each parameter ``p_i``.

    Examples
    --------
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> model = pf.unfold(rotor6.family(), {"Omega": 2 / 3}, 5j / 3)
    >>> model.right.shape, model.Q.shape, sorted(model.R)
    ((6, 2), (2, 2), ['Omega', 'delta', 'kappa', 'nu'])
    >>> bool(abs(model.discriminant({"kappa": 0.0})) < 1e-12)  # the DP itself
    True
    """

    params: dict
    eigenvalue: complex
    right: np.ndarray
    left: np.ndarray
    Q: np.ndarray
    R: dict

    def _dp(self, values: Mapping[str, float]) -> dict[str, float]:
        unknown = set(values) - set(self.R)
        if unknown:
            raise InvalidInputError(f"unknown parameter(s) {sorted(unknown)}; the unfolding has {sorted(self.R)}")
        return {k: float(v) - self.params[k] for k, v in values.items()}

    def matrix(self, values: Mapping[str, float]) -> np.ndarray:
        """``M = -Q^{-1} sum_i R_i dp_i`` at the parameter values ``values`` (absent ones stay at the DP)."""
        dp = self._dp(values)
        return -np.linalg.solve(self.Q, sum((self.R[k] * d for k, d in dp.items()), np.zeros((2, 2), complex)))

    def eigenvalues(self, values: Mapping[str, float]) -> np.ndarray:
        """The two predicted eigenvalues ``lam0 + eig(M)`` at ``values``."""
        return self.eigenvalue + np.linalg.eigvals(self.matrix(values))

    def discriminant(self, values: Mapping[str, float]) -> complex:
        """``(tr M)^2 - 4 det M``: zero where the predicted eigenvalues coincide."""
        M = self.matrix(values)
        return complex(np.trace(M) ** 2 - 4 * np.linalg.det(M))

    def form(self, names: Sequence[str]) -> np.ndarray:
        """The symmetric matrix ``H`` of the discriminant ``dp^T H dp`` in the parameters ``names``."""
        Ms = [-np.linalg.solve(self.Q, self.R[k]) for k in names]
        return np.array([[2 * np.trace(a @ b) - np.trace(a) * np.trace(b) for b in Ms] for a in Ms])

    def coupling(self) -> float:
        """How strongly the perturbations couple the two modes: the largest ``|H|`` entry relative to the
        largest ``|Q^{-1} R_i|`` squared (0 when the discriminant is a perfect square, so no EP unfolds)."""
        names = sorted(self.R)
        H = self.form(names)
        scale = max(np.abs(np.linalg.solve(self.Q, self.R[k])).max() for k in names) ** 2
        if scale == 0:
            return 0.0
        s = np.linalg.svd(H, compute_uv=False)
        return float(s[1] / scale) if s.size > 1 else 0.0

    def exceptional_points(self, plane: tuple[str, str], values: Mapping[str, float]) -> list[dict[str, complex]]:
        """Predicted EPs in ``plane`` with the other parameters at ``values``: the real solutions
        ``(x, y)`` of ``discriminant = 0``, each as ``{plane[0]: x, plane[1]: y, "lambda": lam0 + tr M / 2}``."""
        x_name, y_name = plane
        others = {k: float(v) for k, v in values.items() if k not in plane}
        names = [x_name, y_name] + sorted(others)
        H = self.form(names)
        f = np.array([others[k] - self.params[k] for k in sorted(others)])
        # disc(x, y) = [x, y, 1] G [x, y, 1] with the fixed perturbation folded into the last row and column
        G = np.zeros((3, 3), complex)
        G[:2, :2] = H[:2, :2]
        G[:2, 2] = G[2, :2] = H[:2, 2:] @ f
        G[2, 2] = f @ H[2:, 2:] @ f
        out = []
        for dx, dy in _real_zeros(G):
            point = {x_name: self.params[x_name] + dx, y_name: self.params[y_name] + dy}
            M = self.matrix({**others, **point})
            out.append({**point, "lambda": self.eigenvalue + np.trace(M) / 2})
        return out

    def is_real(self, names: Sequence[str], rtol: float = 1e-10) -> bool:
        """Whether the model in the parameters ``names`` is real: every ``Q^{-1} R_i`` similar to a real
        matrix by one common change of basis (tested through the invariants ``tr M_i`` and ``tr M_i M_j``).

        True for a real double eigenvalue of a real family (``L`` real on the real axis): then the
        discriminant ``dp^T H dp`` is real, its zero set in a plane is a conic of *real* EPs (curves,
        not points), and the two predicted eigenvalues are real or a conjugate pair.
        """
        Ms = [-np.linalg.solve(self.Q, self.R[k]) for k in names]
        invariants = [np.trace(a) for a in Ms] + [np.trace(a @ b) for a in Ms for b in Ms]
        scale = max(max(np.abs(a).max() for a in Ms), 1e-300)
        return all(abs(np.imag(v)) <= rtol * max(scale, scale**2) for v in invariants)

    def real_exceptional_points(
        self, plane: tuple[str, str], values: Mapping[str, float], at: float
    ) -> list[dict[str, float]]:
        """Predicted real EPs of a real model on the line ``plane[1] = at``: where the real conic
        ``discriminant = 0`` crosses it (simple real roots only; a tangency is not reported, its EPs
        are decided at second order), each as ``{plane[0]: x, plane[1]: at, "lambda": lam0 + tr M / 2}``
        with real ``lambda``. See :meth:`is_real`; for a complex model use :meth:`exceptional_points`.
        """
        x_name, y_name = plane
        others = {k: float(v) for k, v in values.items() if k not in plane}
        names = [x_name, y_name] + sorted(others)
        if not self.is_real(names):
            raise InvalidInputError("real_exceptional_points needs a real model (is_real); use exceptional_points")
        H = self.form(names).real
        # drop rounding noise entry by entry, on each parameter's own scale (units differ between parameters):
        # H_ij = 2 tr(M_i M_j) - tr M_i tr M_j is exact to ~eps |M_i| |M_j|. A DP located at lambda0 = 1e-35
        # instead of 0 leaves entries ~1e-35 where the model has exact zeros (a perturbation that only shifts
        # the double eigenvalue), and without this a tangency of the line would read as two simple roots.
        sizes = np.array([np.abs(np.linalg.solve(self.Q, self.R[k])).max() for k in names])
        H = np.where(np.abs(H) > 1e-12 * np.outer(sizes, sizes), H, 0.0)
        z = np.r_[0.0, float(at) - self.params[y_name], [others[k] - self.params[k] for k in sorted(others)]]
        # disc(dx) = H00 dx^2 + 2 (H[0, 1:] z') dx + z'^T H[1:, 1:] z' with z' the rest of the offsets
        a2, a1, a0 = H[0, 0], H[0, 1:] @ z[1:], z[1:] @ H[1:, 1:] @ z[1:]
        # the size of each coefficient's terms, for "is it zero" tests that cancellation cannot fool
        b1, b0 = np.abs(H[0, 1:]) @ np.abs(z[1:]), np.abs(z[1:]) @ np.abs(H[1:, 1:]) @ np.abs(z[1:])
        roots: list[float] = []
        if abs(a2) > 1e-12 * np.abs(H).max():
            q = a1 * a1 - a2 * a0
            if q > 1e-12 * max(b1 * b1 + abs(a2) * b0, 1e-300):  # two simple real roots
                r = -a1 - np.copysign(np.sqrt(q), a1) if a1 != 0 else -np.sqrt(q)
                roots = sorted([r / a2, a0 / r] if r != 0 else [0.0])
        elif abs(a1) > 1e-12 * max(b1, 1e-300):  # the line is parallel to an asymptote: one root
            roots = [-a0 / (2 * a1)]
        out = []
        for dx in roots:
            point = {x_name: self.params[x_name] + float(dx), y_name: float(at)}
            M = self.matrix({**others, **point})
            out.append({**point, "lambda": float(np.real(self.eigenvalue + np.trace(M) / 2))})
        return out


def _real_zeros(G: np.ndarray) -> list[tuple[float, float]]:
    """Real ``(x, y)`` with ``z^T G z = 0``, ``z = (x, y, 1)``, ``G`` complex symmetric: the
    intersections of the conics ``Re`` and ``Im``, from the resultant quartic, polished by Newton."""
    scale = np.abs(G).max()
    if scale == 0:
        return []
    # balance x and y, drop rounding noise (a conic that is exactly a line must stay one), then rotate
    # by a fixed angle so that no leading coefficient of the resultant vanishes by accident
    diag = np.abs(np.diag(G)[:2])
    S = np.diag([1 / np.sqrt(g / scale) if g > 1e-12 * scale else 1.0 for g in diag] + [1.0])
    Gb = S @ (G / scale) @ S
    Gb = Gb / np.abs(Gb).max()
    c, s = np.cos(0.6180339887), np.sin(0.6180339887)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    A, B = (R.T @ np.where(np.abs(M) > 1e-13, M, 0.0) @ R for M in (Gb.real, Gb.imag))
    T = S @ R  # (x, y, 1) = T (x', y', 1)

    def coefficients(C):  # C as a quadratic in y with polynomial coefficients in x (highest power first)
        return C[1, 1], np.array([2 * C[0, 1], 2 * C[1, 2]]), np.array([C[0, 0], 2 * C[0, 2], C[2, 2]])

    a1, b1, c1 = coefficients(A)
    a2, b2, c2 = coefficients(B)
    p = np.polysub(a1 * c2, a2 * c1)
    q = np.polysub(a1 * b2, a2 * b1)
    r = np.polysub(np.polymul(b1, c2), np.polymul(b2, c1))
    resultant = np.polysub(np.polymul(p, p), np.polymul(q, r))
    if np.abs(resultant).max() <= 1e-13:
        return []  # degenerate: the conics share a component (no isolated zeros)
    candidates: list[Any] = []
    for x in np.roots(np.trim_zeros(resultant, "f")):
        if abs(x.imag) > 1e-6 * (1 + abs(x)):
            continue
        x = x.real
        qx = np.polyval(q, x)
        ys = [-np.polyval(p, x) / qx] if abs(qx) > 1e-12 else np.roots([a1, *[np.polyval(b1, x)], np.polyval(c1, x)])
        candidates += [(x, y.real) for y in np.atleast_1d(ys) if abs(np.imag(y)) <= 1e-6 * (1 + abs(y))]

    def residual(z):
        w = np.array([z[0], z[1], 1.0])
        return [w @ A @ w, w @ B @ w]

    # zeros far beyond the scale set by G are roots at infinity of a degenerate conic, not EPs
    quad = np.abs(Gb[:2, :2]).max()
    reach = 1e4 * (1 + max(np.sqrt(abs(Gb[2, 2]) / quad), np.abs(Gb[:2, 2]).max() / quad)) if quad else 0
    out: list[tuple[float, float]] = []
    for z in candidates:
        if np.hypot(*z) > reach:
            continue
        sol = so.root(residual, z, method="hybr", options={"xtol": 1e-15})
        z = sol.x if sol.success else np.asarray(z)
        if max(abs(v) for v in residual(z)) > 1e-10 * (1 + z @ z):
            continue
        x, y = T[:2, :2] @ z
        if not any(abs(x - u) + abs(y - v) <= 1e-9 * (1 + abs(x) + abs(y)) for u, v in out):
            out.append((float(x), float(y)))
    return sorted(out)


def unfold(
    family: Family, params: Mapping[str, float], eigenvalue: complex, names: Sequence[str] | None = None
) -> Unfolding:
    """The first-order unfolding of the semisimple double eigenvalue ``eigenvalue`` of ``family`` at ``params``.

    Parameters
    ----------
    family : QuadraticFamily, PolynomialFamily or NonlinearFamily
    params : mapping
        Parameter values at the DP (the rest take their defaults).
    eigenvalue : complex
        The double eigenvalue.
    names : sequence of str, optional
        Parameters to unfold in (default: all of the family's).

    Raises
    ------
    PathfollowError
        When the eigenvalue is not a semisimple double one there (``L`` has no two-dimensional
        null space, or ``Q`` is singular), so no 2 x 2 model exists.

    Examples
    --------
    The rotor's DP at ``Omega = 2/3``, ``lambda = 5i/3``: the EPs its 2 x 2 model predicts under damping
    and circulatory forces are the paper's (cf1):

    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> model = pf.unfold(rotor6.family(), {"Omega": 2 / 3}, 5j / 3)
    >>> [(round(e["Omega"], 6), round(e["kappa"], 6)) for e in model.exceptional_points(("Omega", "kappa"),
    ...                                                                                  {"delta": 0.01, "nu": 0.02})]
    [(0.66074, 0.016219), (0.672593, -0.016219)]
    >>> b1, b2 = rotor6.UnperturbedBranch(1, 1, 1, 1.0), rotor6.UnperturbedBranch(2, 1, -1, 3.0)
    >>> np.round(rotor6.exceptional_points(b1, b2, delta=0.01, nu=0.02), 6).tolist()    # (cf1)
    [[0.66074, 0.016219], [0.672593, -0.016219]]
    """
    values = family.resolve(params)
    lam0 = complex(eigenvalue)
    L, L1 = family.matrix(lam0, values), family.dlam(lam0, values)
    U = null_space(L, 2)
    V = null_space(L, 2, transpose=True)
    defect = np.linalg.norm(L @ U, 2) / (max(1.0, abs(lam0)) * np.linalg.norm(L1 @ U, 2))
    if defect > 1e-6:
        raise PathfollowError(
            f"{lam0:.10g} at {values} is not a double eigenvalue with two eigenvectors (|L U| / |L_lam U| = "
            f"{defect:.1e}): not a DP; locate the crossing first"
        )
    Q = V.conj().T @ (L1 @ U)
    if np.linalg.cond(Q) > 1e8:
        raise PathfollowError(
            f"the double eigenvalue {lam0:.10g} at {values} is not semisimple (V^H L_lam U is singular): "
            "it is an EP or a higher-order degeneracy, not a DP"
        )
    names = tuple(family.params if names is None else names)
    R = {k: V.conj().T @ (family.dparam(k, lam0, values) @ U) for k in names}
    return Unfolding(values, lam0, U, V, np.asarray(Q), {k: np.asarray(r) for k, r in R.items()})
