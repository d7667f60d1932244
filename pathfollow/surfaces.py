"""Eigenvalue surfaces over a parameter plane, with sheets kept by continuation (not by sorting)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .campbell import initial_eigenpairs
from .eigenbranch import follow_eigenvalue
from .errors import InvalidInputError

__all__ = ["EigenvalueSurfaces", "eigenvalue_surfaces"]


@dataclass
class EigenvalueSurfaces:
    """``eigenvalues[j, i, s]``: sheet ``s`` at ``(x[i], y[j])`` in the plane ``plane``.

    Each sheet is continued from ``(x[0], y[0])`` up the first column, then along every row, so
    neighbouring values belong to the same analytic branch (through crossings, veerings and EPs
    on the path, which the continuation passes). ``status`` is "completed" or says which rows
    failed (their values are NaN from the failure on).
    """

    plane: tuple
    x: np.ndarray
    y: np.ndarray
    eigenvalues: np.ndarray
    fixed: dict
    status: str
    message: str

    @property
    def real(self) -> np.ndarray:
        return self.eigenvalues.real

    @property
    def imag(self) -> np.ndarray:
        return self.eigenvalues.imag


def eigenvalue_surfaces(
    family,
    plane: tuple[str, str],
    x: Sequence[float],
    y: Sequence[float],
    center: complex,
    fixed: Mapping[str, float] | None = None,
    sheets: int = 2,
    **changes,
) -> EigenvalueSurfaces:
    """The ``sheets`` eigenvalues nearest ``center`` at ``(x[0], y[0])``, continued over the grid ``x`` by ``y``.

    Parameters
    ----------
    family : QuadraticFamily, PolynomialFamily or NonlinearFamily
    plane : (str, str)
        The two grid parameters.
    x, y : sequence of float
        Strictly monotonic grid values.
    center : complex
        Picks the interacting eigenvalues (e.g. an EP's or a DP's eigenvalue).
    fixed : mapping, optional
        Values of the other parameters.
    sheets : int
        How many eigenvalues to follow (default 2: the interacting pair).
    **changes
        Continuation settings for :func:`follow_eigenvalue`.
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    for name, g in (("x", x), ("y", y)):
        if g.ndim != 1 or g.size < 2 or not (np.all(np.diff(g) > 0) or np.all(np.diff(g) < 0)):
            raise InvalidInputError(f"{name} must be a strictly monotonic grid of at least two values")
    fixed = {k: float(v) for k, v in (fixed or {}).items() if k not in plane}
    values = family.resolve({**fixed, plane[0]: x[0], plane[1]: y[0]})
    lam, U = initial_eigenpairs(family, values, k=max(sheets, 6) if family.sparse else None, shift=center)
    order = np.argsort(np.abs(lam - center))[:sheets]
    if order.size < sheets:
        raise InvalidInputError(f"found only {order.size} eigenvalues near {center}; ask for fewer sheets")
    out = np.full((y.size, x.size, sheets), np.nan + 0j)
    failures = []
    for s, k in enumerate(order):
        column = follow_eigenvalue(family, plane[1], (y[0], y[-1]), lam[k], U[:, k], {**fixed, plane[0]: x[0]}, p_eval=y, **changes)
        if column.status != "completed":
            failures.append(f"sheet {s} up x = {x[0]}: {column.message}")
        for j in range(len(column.p)):
            row = follow_eigenvalue(
                family, plane[0], (x[0], x[-1]), column.eigenvalue[j], column.eigenvector[j],
                {**fixed, plane[1]: y[j]}, p_eval=x, **changes,
            )
            out[j, : len(row.p), s] = row.eigenvalue
            if row.status != "completed":
                failures.append(f"sheet {s}, row y = {y[j]:.6g}: {row.message}")
    status = "completed" if not failures else "failed"
    return EigenvalueSurfaces(tuple(plane), x, y, out, fixed, status, "; ".join(failures))
