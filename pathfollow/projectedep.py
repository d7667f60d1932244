"""Where Newton starts for the EPs a DP unfolds into: its first-order predictions, refined on the family
projected onto the DP's eigenvectors and their first-order responses.

First order is exact to the square of the perturbation, which at full amplitude need not be small: on the
20,000-DOF rotor of ``benchmarks/fe_rotor_scale.py`` the predictions are 0.13 rad/s from the EPs, where
bordered Newton overshoots and needs seven LUs. The family projected (Petrov-Galerkin) onto the right and
left null spaces ``U``, ``V`` of ``L`` at the DP and onto their responses ``L(sigma)^{-1} L_z U`` (and
``L(sigma)^{-H} L_z^H V``) to each parameter ``z`` that moves and to ``lam`` keeps the perturbation's
effect inside that space to first order: its EPs there err like the fourth power of the amplitude, 1.3e-5
rad/s at full amplitude, and Newton needs three LUs. The small family costs one LU at the DP and two solves
per response.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .borderedep import bordered_newton
from .errors import PathfollowError
from .families import Family, Linear, PolynomialFamily
from .linalg import Factorization
from .unfolding import Unfolding

__all__ = ["ProjectedFamily", "refined_predictions"]


class ProjectedFamily:
    """``W^H L(lam; p) U`` for a polynomial family and orthonormal bases ``U``, ``W`` (``n x k``): a small dense
    family with the same parameters, for bordered Newton. Coefficients that are constant or
    :class:`~pathfollow.Linear` are projected once (exactly, at every parameter value); callables at each value
    asked for, with their derivatives (the last few cached)."""

    sparse = False

    def __init__(self, family: PolynomialFamily, right: np.ndarray, left: np.ndarray) -> None:
        self.family, self.params, self.defaults, self.n = family, family.params, family.defaults, right.shape[1]
        self._U, self._Wh = right, left.conj().T
        self._fixed: list[tuple[np.ndarray, dict[str, np.ndarray]] | None] = []  # (constant, {name: term})
        for c in family.coefficients:
            if c.fun is None:
                self._fixed.append((self._project(c.value({})), {}))
            elif isinstance(c.fun, Linear):
                terms = {k: self._project(A) for k, A in c.fun.terms.items()}
                self._fixed.append((self._project(c.fun.constant), terms))
            else:
                self._fixed.append(None)
        self._cache: dict[tuple, np.ndarray] = {}

    def _project(self, A) -> np.ndarray:
        return self._Wh @ np.asarray(A @ self._U)

    def _coefficients(self, values: Mapping[str, float], name: str | None = None) -> np.ndarray:
        """The projected coefficients at ``values`` (``d + 1`` of ``k x k``), or their derivatives in ``name``."""
        key = (name, *(float(values[k]) for k in self.params))
        if key not in self._cache:
            if len(self._cache) >= 32:
                self._cache.pop(next(iter(self._cache)))
            out = []
            for c, fixed in zip(self.family.coefficients, self._fixed):
                if fixed is None:
                    A = c.value(values) if name is None else c.derivative(name, values)
                    out.append(np.zeros((self.n, self.n), complex) if A is None else self._project(A))
                elif name is None:
                    out.append(fixed[0] + sum((values[k] * T for k, T in fixed[1].items()), 0 * fixed[0]))
                else:
                    out.append(fixed[1].get(name, 0 * fixed[0]))
            self._cache[key] = np.array(out, dtype=complex)
        return self._cache[key]

    @staticmethod
    def _polynomial(G: np.ndarray, lam: complex, order: int) -> np.ndarray:
        """``d^order/dlam^order sum_j lam^j G[j]``."""
        out = np.zeros(G.shape[1:], complex)
        for j in range(order, len(G)):
            out += np.prod(np.arange(j - order + 1, j + 1), dtype=float) * lam ** (j - order) * G[j]
        return out

    def resolve(self, values: Mapping[str, float] | None = None, free: Sequence[str] = ()) -> dict[str, float]:
        return self.family.resolve(values, free)

    def matrix(self, lam: complex, values: Mapping[str, float]) -> np.ndarray:
        return self._polynomial(self._coefficients(values), lam, 0)

    def dlam(self, lam: complex, values: Mapping[str, float]) -> np.ndarray:
        return self._polynomial(self._coefficients(values), lam, 1)

    def dlam2(self, lam: complex, values: Mapping[str, float]) -> np.ndarray:
        return self._polynomial(self._coefficients(values), lam, 2)

    def dparam(self, name: str, lam: complex, values: Mapping[str, float]) -> np.ndarray:
        return self._polynomial(self._coefficients(values, name), lam, 0)

    def dlam_dparam(self, name: str, lam: complex, values: Mapping[str, float]) -> np.ndarray:
        return self._polynomial(self._coefficients(values, name), lam, 1)

    def evaluate(self, lam: complex, values: Mapping[str, float], param: str):
        return self.matrix(lam, values), self.dlam(lam, values), self.dparam(param, lam, values)

    def krein(self, lam: complex, u: np.ndarray, values: Mapping[str, float]) -> None:
        return None  # (a projection keeps no signature)


def projected_family(family: PolynomialFamily, unfolding: Unfolding, names: Sequence[str]) -> ProjectedFamily:
    """``family`` projected onto the DP's right and left null spaces and their responses to ``lam`` and to the
    parameters ``names``, through one LU of ``L`` beside the double eigenvalue."""
    lam0, values = unfolding.eigenvalue, unfolding.params
    sigma = lam0 + 1e-6 * max(1.0, abs(lam0)) * (1 + 1j) / np.sqrt(2)  # (off the eigenvalue: L is singular there)
    lu = Factorization(family.matrix(sigma, values))
    U, V = unfolding.right, unfolding.left
    right, left = [U], [V]
    for Lz in [family.dlam(lam0, values), *(family.dparam(k, lam0, values) for k in names)]:
        right.append(lu.solve(np.asarray(Lz @ U)))
        left.append(lu.solve(np.asarray(Lz.conj().T @ V).conj(), transpose=True).conj())  # L^-H y = conj(L^-T conj y)
    bases = [np.linalg.qr(np.hstack(X))[0] for X in (right, left)]
    if not all(np.all(np.isfinite(B)) for B in bases):
        raise PathfollowError("the LU beside the double eigenvalue is singular")
    return ProjectedFamily(family, *bases)


def refined_predictions(
    family: Family,
    unfolding: Unfolding,
    plane: tuple[str, str],
    values: Mapping[str, float],
    predictions: Sequence[Mapping[str, complex]],
    moving: Sequence[str] = (),
) -> list[dict]:
    """Each first-order prediction (``{plane[0]: x, plane[1]: y, "lambda": lam}``) replaced by the EP that bordered
    Newton from it finds on the :class:`ProjectedFamily` of the DP (responses to the plane's parameters and to
    ``moving``, the others that differ from the DP at ``values``), where it converges within ten times the
    predictions' distances from the DP (in each parameter) and apart from the EPs already taken; the
    prediction itself otherwise, and for a family that is not polynomial."""
    out = [dict(p) for p in predictions]
    if not isinstance(family, PolynomialFamily) or not predictions:
        return out
    try:
        small = projected_family(family, unfolding, [*plane, *moving])
    except (PathfollowError, np.linalg.LinAlgError, ValueError):
        return out
    dp = np.array([unfolding.params[k] for k in plane])
    starts = [np.array([float(np.real(p[k])) for k in plane]) for p in predictions]
    # (each parameter on the scale of the predictions' distances from the DP)
    scale = np.maximum(np.max([np.abs(x - dp) for x in starts], axis=0), 1e-12 * np.maximum(1.0, np.abs(dp)))
    taken: list[np.ndarray] = []
    for n, (prediction, start) in enumerate(zip(predictions, starts)):
        try:
            found = bordered_newton(
                small, {**values, **dict(zip(plane, start))}, plane, None, complex(prediction["lambda"]), real=False
            )
        except (PathfollowError, np.linalg.LinAlgError, ValueError):
            continue
        point = np.array([found.values[k] for k in plane])
        if (
            found.status == "converged"
            and np.all(np.abs(point - start) <= 10 * scale)
            and not any(np.all(np.abs(point - other) <= 1e-6 * scale) for other in taken)
        ):
            taken.append(point)
            out[n] = {plane[0]: float(point[0]), plane[1]: float(point[1]), "lambda": complex(found.lam)}
    return out
