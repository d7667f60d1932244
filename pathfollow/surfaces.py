"""Eigenvalue surfaces over a parameter plane, with sheets kept by continuation (not by sorting)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import linear_sum_assignment

from .eigenbranch import follow_eigenvalue
from .eigsweep import sweep_dense
from .errors import InvalidInputError
from .families import Family, PolynomialFamily
from .starts import initial_eigenpairs

__all__ = ["EigenvalueSurfaces", "eigenvalue_surfaces"]


@dataclass
class EigenvalueSurfaces:
    """``eigenvalues[j, i, s]``: sheet ``s`` at ``(x[i], y[j])`` in the plane ``plane``.

    Each sheet is continued from a start node along its column, then from the column along every
    row, both ways, so neighbouring values belong to the same analytic branch (through crossings,
    veerings and EPs on the path, which the continuation passes). ``status`` is "completed" or
    says which rows failed (their values are NaN from the failure on).

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> fam = rotor6.family()
    >>> eps = pf.find_eps(fam, ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02},
    ...                   {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)})
    >>> s = pf.eigenvalue_surfaces(fam, ("Omega", "kappa"), np.linspace(0.6, 0.74, 8), np.linspace(-0.03, 0.03, 7),
    ...                                                   eps[0].eigenvalue, {"delta": 0.01, "nu": 0.02})
    >>> s.plane, s.x.shape, s.y.shape, s.imag.shape == s.eigenvalues.shape
    (('Omega', 'kappa'), (8,), (7,), True)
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
    family: Family,
    plane: tuple[str, str],
    x: ArrayLike,
    y: ArrayLike,
    center: complex,
    fixed: Mapping[str, float] | None = None,
    sheets: int = 2,
    method: str = "auto",
    start: tuple[int, int] = (0, 0),
    pairs=None,
    **changes,
) -> EigenvalueSurfaces:
    """The ``sheets`` eigenvalues nearest ``center`` at a grid node, continued over the grid ``x`` by ``y``.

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
    method : {"auto", "arclength", "eig"}
        "arclength": pseudo-arclength continuation of each sheet along the column and the rows;
        "eig": predictor-corrector sweeps with a full eigensolve per grid point
        (:mod:`pathfollow.eigsweep`), for small dense polynomial families; "auto" picks "eig"
        for those (at most 400 eigenvalues) and "arclength" otherwise.
    start : (i, j)
        The grid node ``(x[i], y[j])`` the sheets start from (default the first corner): one near
        the DP or EP of interest, where the interacting eigenvalues are easy to pick, but not on
        it (there the guesses of a nonlinear family coincide).
    pairs : sequence of (complex, ndarray), optional
        The starting eigenpairs at the start node, one sheet each in this order (then ``center``
        and ``sheets`` are not used; method "arclength"), e.g. continued there from an
        unperturbed problem.
    **changes
        Continuation settings for :func:`follow_eigenvalue`.

    Examples
    --------
    The two sheets of the rotor that meet at its EPs (see :func:`~pathfollow.find_eps`) over a grid around them:

    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> fam = rotor6.family()
    >>> eps = pf.find_eps(fam, ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02},
    ...                   {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)})
    >>> s = pf.eigenvalue_surfaces(fam, ("Omega", "kappa"), np.linspace(0.6, 0.74, 8), np.linspace(-0.03, 0.03, 7),
    ...                                                   eps[0].eigenvalue, {"delta": 0.01, "nu": 0.02})
    >>> s.status, s.eigenvalues.shape                  # (kappa, Omega, sheet)
    ('completed', (7, 8, 2))
    >>> bool(np.all(np.abs(s.eigenvalues - eps[0].eigenvalue) < 0.2))
    True
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    for name, g in (("x", x), ("y", y)):
        if g.ndim != 1 or g.size < 2 or not (np.all(np.diff(g) > 0) or np.all(np.diff(g) < 0)):
            raise InvalidInputError(f"{name} must be a strictly monotonic grid of at least two values")
    fixed = {k: float(v) for k, v in (fixed or {}).items() if k not in plane}
    small = isinstance(family, PolynomialFamily) and not family.sparse and family.n * family.degree <= 400
    if method not in ("auto", "arclength", "eig") or (method == "eig" and (not small or pairs is not None)):
        raise InvalidInputError(
            f"method must be 'arclength', or 'eig' for a small dense polynomial family (or 'auto'), got {method!r}"
        )
    i0, j0 = start
    if not (0 <= i0 < x.size and 0 <= j0 < y.size):
        raise InvalidInputError(f"start must index a grid node, got {start!r} on a {x.size} x {y.size} grid")
    if method == "eig" or (method == "auto" and small and pairs is None):
        return _by_sweeps(family, tuple(plane), x, y, center, fixed, sheets, i0, j0)
    values = family.resolve({**fixed, plane[0]: x[i0], plane[1]: y[j0]})
    if pairs is not None:
        lam, U = np.array([complex(z) for z, _ in pairs]), np.array([np.asarray(u) for _, u in pairs]).T
        sheets = lam.size
    else:
        lam, U = initial_eigenpairs(family, values, k=max(sheets, 6) if family.sparse else None, shift=center)
    order = np.arange(lam.size) if pairs is not None else np.argsort(np.abs(lam - center))[:sheets]
    if order.size < sheets:
        raise InvalidInputError(f"found only {order.size} eigenvalues near {center}; ask for fewer sheets")
    out = np.full((y.size, x.size, sheets), np.nan + 0j)
    failures = []

    def both_ways(param, grid, k, lam0, u0, others, where):
        """The branch at every ``grid`` value, followed from ``grid[k]`` to either end."""
        lams, vecs = np.full(grid.size, np.nan + 0j), np.full((grid.size, family.n), np.nan + 0j)
        for part in (np.arange(k, grid.size), np.arange(k, -1, -1)):
            if part.size < 2:
                continue
            b = follow_eigenvalue(
                family, param, (grid[part[0]], grid[part[-1]]), lam0, u0, others, p_eval=grid[part], **changes
            )
            lams[part[: len(b.p)]], vecs[part[: len(b.p)]] = b.eigenvalue, b.eigenvector
            if b.status != "completed":
                failures.append(f"{where}: {b.message}")
        return lams, vecs

    for s, k in enumerate(order):
        col, vec = both_ways(
            plane[1], y, j0, lam[k], U[:, k], {**fixed, plane[0]: x[i0]}, f"sheet {s} along x = {x[i0]:.6g}"
        )
        for j in range(y.size):
            if np.isfinite(col[j]):
                out[j, :, s] = both_ways(
                    plane[0], x, i0, col[j], vec[j], {**fixed, plane[1]: y[j]}, f"sheet {s}, row y = {y[j]:.6g}"
                )[0]
    status = "completed" if not failures else "failed"
    return EigenvalueSurfaces(tuple(plane), x, y, out, fixed, status, "; ".join(failures))


def _by_sweeps(family: Family, plane, x, y, center, fixed, sheets, i0, j0) -> EigenvalueSurfaces:
    """The sheets by :func:`sweep_dense` along the column ``x[i0]`` and every row, both ways from the
    start node, each row's branches matched to the column's at ``x[i0]`` (eigenvalue and eigenvector)."""

    def both_ways(param, grid, k, values):
        up = sweep_dense(family, param, values, grid[k:])
        down = sweep_dense(family, param, values, grid[k::-1])  # the same start, sorted the same way
        return (np.concatenate([down[i][:0:-1], up[i]]) for i in (0, 1))

    lam_col, U_col = both_ways(plane[1], y, j0, family.resolve({**fixed, plane[0]: x[i0]}, free=(plane[1],)))
    if lam_col.shape[1] < sheets:
        raise InvalidInputError(f"the family has only {lam_col.shape[1]} eigenvalues; ask for fewer sheets")
    chosen = np.argsort(np.abs(lam_col[j0] - center))[:sheets]
    out = np.empty((y.size, x.size, sheets), dtype=complex)
    for j, yj in enumerate(y):
        lam_row, U_row = both_ways(plane[0], x, i0, family.resolve({**fixed, plane[1]: yj}, free=(plane[0],)))
        cost = np.abs(lam_col[j][:, None] - lam_row[i0][None, :]) + 1 - np.abs(U_col[j].conj().T @ U_row[i0]) ** 2
        rows, cols = linear_sum_assignment(cost)
        match = dict(zip(rows, cols))
        out[j] = lam_row[:, [match[k] for k in chosen]]
    return EigenvalueSurfaces(plane, x, y, out, fixed, "completed", "")
