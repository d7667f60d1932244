"""Branch cuts: the curves in a parameter plane where two interacting eigenvalues share their real or imaginary part.

Near an EP the pair is ``lam_EP +- sqrt(z)``, ``z = sum_k gamma_k dp_k``, so both kinds of cut
leave along ``Im z = 0``: where ``z > 0`` the imaginary parts coincide, where ``z < 0`` the real
parts do. Globally a cut is the curve ``Im (lam1 - lam2)^2 = 0`` (real parts coincide where
``(lam1 - lam2)^2 < 0``, imaginary parts where it is positive), continued here by pseudo-arclength
on the two eigenpairs and one plane coordinate, the other being the continuation parameter.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

from .continuation import Continuation, renormalised
from .errors import InvalidInputError, PathfollowError
from .exceptional import ExceptionalPoint
from .families import Family
from .linalg import bordered, bordered_singular, real_form
from .results import Result
from .settings import ContinuationSettings

__all__ = ["BranchCut", "branch_cuts"]


@dataclass
class BranchCut(Result):
    """One branch cut from an EP.

    Attributes
    ----------
    coincide : str
        "Im" (the imaginary parts coincide: a cut of the ``Im lam`` surface) or "Re".
    kind : str
        "segment" (it ends at another EP, ``end``) or "ray" (it leaves the window).
    plane : (str, str)
    params : dict of ndarray
        The plane coordinates along the cut, from ``start``.
    eigenvalues : ndarray (m, 2)
        The two eigenvalues along the cut.
    start, end : ExceptionalPoint or None
    status, message : str
        "completed" when the cut left the window or reached another coalescence of the pair
        (``message`` says which), else the continuation's failure.

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> fam = rotor6.family()
    >>> eps = pf.find_eps(fam, ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02},
    ...                   {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)})
    >>> cuts = pf.branch_cuts(fam, eps[0], window={"Omega": (0.6, 0.75), "kappa": (-0.05, 0.05)}, others=eps)
    >>> cut = next(cut for cut in cuts if cut.coincide == "Im")
    >>> lam = cut.eigenvalues                          # (points, 2): equal imaginary parts along the cut
    >>> cut.plane, lam.shape[1], bool(np.allclose(lam[:, 0].imag, lam[:, 1].imag))
    (('Omega', 'kappa'), 2, True)
    """

    coincide: str
    kind: str
    plane: tuple
    params: dict
    eigenvalues: np.ndarray
    start: ExceptionalPoint
    end: ExceptionalPoint | None
    status: str
    message: str

    def __len__(self) -> int:
        return len(self.eigenvalues)


class _CutSystem:
    """``L(lam_i) u_i = 0, c_i^H u_i = 1`` (i = 1, 2) and ``Im (lam1 - lam2)^2 = 0`` in ``(x, y)``."""

    def __init__(self, family: Family, plane, values, c1, c2) -> None:
        self.family, self.plane, self.values = family, plane, dict(values)
        self.c: tuple[np.ndarray, ...] = (c1, c2)
        self.n = family.n
        self.m = 2 * (self.n + 1)  # complex unknowns (u1, lam1, u2, lam2)

    def unpack(self, X):
        m, n = self.m, self.n
        w = X[:m] + 1j * X[m : 2 * m]
        return w[:n], w[n], w[n + 1 : 2 * n + 1], w[2 * n + 1], float(X[2 * m])

    def at(self, x, y):
        return {**self.values, self.plane[0]: float(x), self.plane[1]: float(y)}

    def F(self, X, x):
        u1, l1, u2, l2, y = self.unpack(X)
        v = self.at(x, y)
        fam = self.family
        r = np.r_[
            fam.matrix(l1, v) @ u1, np.vdot(self.c[0], u1) - 1, fam.matrix(l2, v) @ u2, np.vdot(self.c[1], u2) - 1
        ]
        return np.r_[r.real, r.imag, ((l1 - l2) ** 2).imag]

    def jac(self, X, x):
        fam, n, m = self.family, self.n, self.m
        u1, l1, u2, l2, y = self.unpack(X)
        v = self.at(x, y)
        blocks, dy, dx = [], [], []
        for u, lam, c in ((u1, l1, self.c[0]), (u2, l2, self.c[1])):
            L, L1 = fam.matrix(lam, v), fam.dlam(lam, v)
            blocks.append(bordered_singular(L, L1 @ u, c))
            dy.append(np.r_[fam.dparam(self.plane[1], lam, v) @ u, 0])
            dx.append(np.r_[fam.dparam(self.plane[0], lam, v) @ u, 0])
        sparse = sp.issparse(blocks[0])
        A = (
            sp.block_diag(blocks, format="csc")
            if sparse
            else np.block([[blocks[0], np.zeros((n + 1, n + 1))], [np.zeros((n + 1, n + 1)), blocks[1]]])
        )
        Py, Px = np.r_[dy[0], dy[1]], np.r_[dx[0], dx[1]]
        d2 = 2 * (l1 - l2)  # d (lam1 - lam2)^2 / d lam1
        g = np.zeros(2 * m + 1)
        g[n], g[m + n] = d2.imag, d2.real
        g[2 * n + 1], g[m + 2 * n + 1] = -d2.imag, -d2.real
        return bordered(real_form(A), np.r_[Py.real, Py.imag], g), np.r_[Px.real, Px.imag, 0.0]


def _start(ep: ExceptionalPoint, plane, sign: int, separation: float):
    """A point on the cut near ``ep`` on the side ``sign``: the plane step ``d`` with ``Im(gamma . d) = 0``."""
    gx, gy = ep.splitting[plane[0]], ep.splitting[plane[1]]
    d = np.array([gy.imag, -gx.imag])
    if not np.any(d):
        d = np.array([1.0, 0.0])
    d = sign * d / np.linalg.norm(d)
    z = (gx * d[0] + gy * d[1]).real  # real along d
    if z == 0:
        raise PathfollowError("the EP's splitting coefficients vanish in this plane: no branch cut leaves it")
    eps = (separation / 2) ** 2 / abs(z)  # |lam1 - lam2| = 2 sqrt(|z| eps)
    root = np.sqrt(complex(z * eps))
    point = {k: ep.params[k] + eps * dk for k, dk in zip(plane, d)}
    pairs = [(ep.eigenvalue + s * root, ep.eigenvector + s * root * ep.generalized_eigenvector) for s in (1, -1)]
    return point, pairs, ("Im" if z > 0 else "Re")


def branch_cuts(
    family: Family,
    ep: ExceptionalPoint,
    plane: tuple[str, str] | None = None,
    window: Mapping[str, tuple[float, float]] | None = None,
    others: Sequence[ExceptionalPoint] = (),
    *,
    max_steps: int = 400,
    **changes,
) -> list[BranchCut]:
    """The two branch cuts leaving ``ep`` in ``plane`` (default: its two free parameters).

    Parameters
    ----------
    family : the family of ``ep``
    ep : ExceptionalPoint
        A located complex EP (two free parameters).
    plane : (str, str), optional
    window : mapping, optional
        ``{plane[0]: (a, b), plane[1]: (c, d)}``; a cut that leaves it is a "ray" (default: a box
        of half-width 1 around the EP).
    others : sequence of ExceptionalPoint
        EPs at which a cut may end (a "segment"), e.g. the rest of a ``find_eps`` result.
    max_steps : int
        Continuation steps allowed per cut.
    **changes
        Continuation settings.

    Returns
    -------
    list of BranchCut
        The cut along which the imaginary parts coincide and the one along which the real parts do, in
        either order (``coincide`` says which).

    Examples
    --------
    The cuts of one of the rotor's EPs (see :func:`find_eps`): the one where the imaginary parts
    coincide joins it to its partner (a segment), the other leaves the window (a ray):

    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> fam = rotor6.family()
    >>> eps = pf.find_eps(fam, ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02},
    ...                   {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)})
    >>> cuts = pf.branch_cuts(fam, eps[0], window={"Omega": (0.6, 0.75), "kappa": (-0.05, 0.05)}, others=eps)
    >>> sorted((cut.coincide, cut.kind, cut.status) for cut in cuts)
    [('Im', 'segment', 'completed'), ('Re', 'ray', 'completed')]
    >>> next(cut for cut in cuts if cut.coincide == "Im").end is eps[1]
    True
    """
    if not isinstance(ep, ExceptionalPoint) or not ep.success or len(ep.free) != 2:
        raise InvalidInputError("branch_cuts needs a located complex EP (two free parameters)")
    plane = tuple(plane or ep.free)
    window = dict(window or {k: (ep.params[k] - 1.0, ep.params[k] + 1.0) for k in plane})
    if set(window) != set(plane):
        raise InvalidInputError(f"window must give the ranges of {plane}")
    (x0, x1), (y0, y1) = window[plane[0]], window[plane[1]]
    scale = max(1.0, abs(ep.eigenvalue))
    n, m = family.n, 2 * (family.n + 1)
    weights = np.full(2 * m + 2, 1e-6 / m)  # arclength in the eigenvalues and the plane, hardly in the eigenvectors
    weights[[n, 2 * n + 1, m + n, m + 2 * n + 1, 2 * m, 2 * m + 1]] = 1.0
    settings = ContinuationSettings(
        ds=min(1e-3, 0.02 * max(x1 - x0, y1 - y0)),
        ds_min=1e-10,
        ds_max=0.02 * max(x1 - x0, y1 - y0),
        max_steps=max_steps,
        detect_branch_points=False,
        detect_folds=False,
        progress=False,
    ).updated(**changes)
    size = max(x1 - x0, y1 - y0)

    def near(other: ExceptionalPoint, x: float, y: float, pair) -> bool:
        close = abs(other.params[plane[0]] - x) + abs(other.params[plane[1]] - y) <= 0.05 * size
        return close and np.min(np.abs(np.asarray(pair) - other.eigenvalue)) <= 1e-2 * scale

    cuts = []
    for sign in (1, -1):
        path, coincide, status, message = _trace(
            family,
            ep,
            plane,
            (x0, x1),
            (y0, y1),
            sign,
            settings,
            weights,
            lambda *a: any(near(o, *a) for o in others if o is not ep),
        )
        xs, ys, lams = path
        if message == "reached another coalescence of the pair":  # drop the points past it
            gaps = np.abs(lams[:, 0] - lams[:, 1])
            top = int(np.argmax(gaps))
            stop = top + int(np.argmin(gaps[top:])) + 1
            xs, ys, lams = xs[:stop], ys[:stop], lams[:stop]
        end = None
        if len(xs):
            for other in others:
                if other is not ep and near(other, xs[-1], ys[-1], lams[-1]):
                    end = other
            if end is not None:  # the segment ends exactly at the other EP
                xs, ys = np.r_[xs, end.params[plane[0]]], np.r_[ys, end.params[plane[1]]]
                lams = np.vstack([lams, [end.eigenvalue, end.eigenvalue]])
        keep = (ys >= y0) & (ys <= y1)
        cuts.append(
            BranchCut(
                coincide,
                "segment" if end is not None else "ray",
                plane,
                {plane[0]: xs[keep], plane[1]: ys[keep]},
                lams[keep],
                ep,
                end,
                status,
                message,
            )
        )
    return cuts


def _trace(
    family: Family,
    ep: ExceptionalPoint,
    plane,
    xs: tuple[float, float],
    ys: tuple[float, float],
    sign: int,
    settings: ContinuationSettings,
    weights: np.ndarray,
    near_other,
):
    """The cut leaving ``ep`` on the side ``sign``, by continuation in ``plane[0]`` within the window ``xs`` x
    ``ys``: ``((x, y, eigenvalue pairs), coincide, status, message)``. It stops on leaving the window
    or where the pair's gap passes a minimum at another coalescence (``near_other(x, y, pair)``: at another
    known EP), and renews the normalisations by the engine's update hook."""
    scale = max(1.0, abs(ep.eigenvalue))
    point, pairs, coincide = _start(ep, plane, sign, 1e-5 * scale)
    ahead, _, _ = _start(ep, plane, sign, 2e-5 * scale)
    (l1, u1), (l2, u2) = pairs
    away = np.array([ahead[plane[1]] - point[plane[1]], ahead[plane[0]] - point[plane[0]]])  # (dy, dx) from the EP
    closing = {"start": 1e-5 * scale, "max": 1e-5 * scale, "last": np.inf}
    system = _CutSystem(family, plane, ep.params, u1 / np.vdot(u1, u1), u2 / np.vdot(u2, u2))
    w = np.r_[u1 / np.vdot(system.c[0], u1), l1, u2 / np.vdot(system.c[1], u2), l2]
    X = np.r_[w.real, w.imag, point[plane[1]]]
    why: dict[str, str] = {}

    def monitor(run) -> bool:
        _, l1_, _, l2_, y = system.unpack(run.x)
        gap, last, far = abs(l1_ - l2_), closing["last"], closing["max"]
        closing["max"], closing["last"] = max(far, gap), gap
        if not ys[0] <= y <= ys[1]:
            why["stop"] = "left the window"
        elif far > 3 * closing["start"] and (
            gap < 1.5 * closing["start"]
            or last < min(gap, 0.05 * far)
            or last < min(gap, 0.25 * far)
            and near_other(run.p, y, (l1_, l2_))
        ):  # the gap passed a minimum at a coalescence (the path folds back at it, the labels swapped)
            why["stop"] = "reached another coalescence of the pair"
        return bool(why)

    def renormalise(run) -> np.ndarray | None:
        u1_, _, u2_, _, _ = system.unpack(run.x)
        new = [renormalised(c, u) for c, u in zip(system.c, (u1_, u2_))]
        if all(c is None for c in new):
            return None
        system.c = tuple(c if n is None else n for c, n in zip(system.c, new))  # (each u keeps c^H u = 1)
        return run.x

    options: dict[str, Any] = dict(
        jac=system.jac, settings=settings, callback=monitor, update=renormalise, weights=weights
    )
    try:
        run = Continuation(system.F, X, point[plane[0]], xs, **options)
        if run.branch.tangent[0][-2:] @ away < 0:  # the cut must leave the EP
            run = Continuation(system.F, X, point[plane[0]], xs, tangent=-run.branch.tangent[0], **options)
        branch = run.run()
    except PathfollowError as exc:
        return (np.array([]), np.array([]), np.zeros((0, 2), complex)), coincide, "failed", str(exc)
    if "stop" in why or branch.status == "completed":  # stopped by the monitor, or at an end of the window
        status, message = "completed", why.get("stop", "left the window")
    else:
        status, message = branch.status, branch.message
    unpacked = [system.unpack(x) for x in branch.x]
    path = np.asarray(branch.p, float), np.array([q[4] for q in unpacked]), np.array([(q[1], q[3]) for q in unpacked])
    return path, coincide, status, message
