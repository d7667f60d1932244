"""Curves of exceptional points: pseudo-arclength continuation of the Jordan-chain system in one more parameter."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

from .borderedep import BorderedChain, border_scale, borders, renewed_borders
from .continuation import Continuation, renormalised
from .corrector import StepFailure
from .errors import InvalidInputError, PathfollowError
from .exceptional import ExceptionalPoint, ep_record, left_and_gap, refine_ep
from .families import Family
from .jordan import JordanSystem, norm1
from .results import Result
from .settings import ContinuationSettings

__all__ = ["EPCurve", "track_ep"]


@dataclass
class EPCurve(Result):
    """A curve of exceptional points traced in one parameter.

    Attributes
    ----------
    param : str
        The parameter the curve is traced in.
    params : dict of ndarray
        Every parameter's values along the curve.
    eigenvalue : ndarray
        The double eigenvalue along the curve.
    residual, geometric_gap : ndarray
        Relative Jordan-chain residual and geometric-multiplicity indicator at each point.
    points : list of ExceptionalPoint
        The full EP at each point (eigenvectors, splitting coefficients, ...).
    status : str
        "completed" (reached the end of the span), "dp" (the EP pair merges into a DP: the
        double eigenvalue becomes semisimple), "higher_order" (the Jordan chain lengthens) or
        a failure reported by the continuation ("failed", "max_steps", ...).
    message : str
    endpoint : dict, optional
        Where the curve was extrapolated to meet a DP (``status == "dp"``).

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import shaft
    >>> fam = shaft.family()
    >>> ep = pf.locate_ep(fam, {"Omega": 0.0, "kappa": 0.4, "lambda": 2.05j}, ("Omega", "kappa"), {"beta": 0.2})
    >>> curve = pf.track_ep(fam, ep, "beta", (0.2, 0.1))
    >>> curve.status, sorted(curve.params), bool(curve.residual.max() < 1e-10)
    ('completed', ['Omega', 'beta', 'kappa', 'mu1', 'mu2'], True)
    >>> print(round(curve.params["beta"][-1], 12), round(curve.params["kappa"][-1], 12))
    0.1 0.2
    """

    param: str
    params: dict
    eigenvalue: np.ndarray
    residual: np.ndarray
    geometric_gap: np.ndarray
    points: list = field(repr=False)
    status: str = "completed"
    message: str = ""
    endpoint: dict | None = None

    SUCCESS = ("completed", "dp")

    def __len__(self) -> int:
        return len(self.eigenvalue)


def follow_ep(
    family: Family,
    ep: ExceptionalPoint,
    path: Callable[[float], dict[str, float]],
    rate: Mapping[str, float] | Callable[[float], Mapping[str, float]],
    t_span: tuple[float, float],
    settings: ContinuationSettings,
    gap_stop: float = 1e-4,
    folds: list | None = None,
    last_only: bool = False,
):
    """Continue ``ep`` along ``t``: the non-free parameters are ``path(t)`` with ``d/dt = rate``.

    Returns ``(points, ts, status, message)``; ``points`` are :class:`ExceptionalPoint` records, of the
    last point alone with ``last_only`` (``points`` and ``ts`` are empty, ``status`` "failed", when the
    continuation cannot start). A ``gap_stop`` of 0 never stops at a DP (and computes no gap).
    With a list ``folds``, the located turning points of ``t`` (``settings.detect_folds``) are
    appended to it as ``(t, ExceptionalPoint)``.
    """
    t0, t1 = t_span
    curve: _CurveEquations | _BorderedCurveEquations
    try:
        if family.sparse:
            curve = _BorderedCurveEquations(family, ep, path, rate, t0)
            settings = settings.updated(newton_tol=max(settings.newton_tol, curve.floor))
        else:
            curve = _CurveEquations(family, ep, path, rate)
        run = Continuation(
            curve.F,
            curve.start,
            t0,
            (min(t_span), max(t_span)),
            jac=curve.jac,
            settings=settings,
            callback=(lambda run: curve.gap(run.x, run.p) < gap_stop) if gap_stop > 0 else None,
            update=curve.renormalise,
            direction=1 if t1 > t0 else -1,
            weights=curve.weights,
        )
    except (PathfollowError, StepFailure) as exc:
        return [], np.array([]), "failed", f"could not continue the EP at t = {t0:.12g}: {exc}"
    branch = run.run()
    every = list(zip(branch.x, branch.p))
    points = [curve.record(x, tt) for x, tt in (every[-1:] if last_only else every)]
    if folds is not None:
        folds += [
            (float(q.p), curve.record(q.x, q.p))
            for q in branch.special_points
            if q.kind == "fold" and q.status == "located"
        ]
    if branch.status == "callback":
        status, message = "dp", "the double eigenvalue becomes semisimple: the EP curve reaches a DP"
    elif branch.status == "completed":
        status, message = "completed", "reached the end of the span"
    else:
        status, message = branch.status, branch.message
    return points, np.asarray(branch.p, dtype=float), status, message


class _CurveEquations:
    """The Jordan-chain system along an EP curve: the non-free parameters ``path(t)`` (``d/dt = rate``), the
    equations relative to the size of ``L`` along the path, the normalisation renewed by the update hook."""

    def __init__(self, family: Family, ep: ExceptionalPoint, path, rate) -> None:
        self.family, self.free, self.path, self.rate = family, ep.free, path, rate
        self.system = JordanSystem(family, len(ep.free) == 1)
        self.lam = ep.eigenvalue
        self.c = ep.eigenvector / np.vdot(ep.eigenvector, ep.eigenvector)
        self.frozen = {k: float(ep.params[k]) for k in ep.free}
        u, v = ep.eigenvector, ep.generalized_eigenvector
        self.start = np.r_[self.system.pack(u, v, ep.eigenvalue), [ep.params[k] for k in ep.free]]
        self.weights = _weights(self.system, len(ep.free))

    def gap(self, x: np.ndarray, t: float) -> float:
        """The geometric gap at ``x`` (:func:`~pathfollow.exceptional.left_and_gap`): zero at a DP."""
        u, _, lam = self.system.unpack(x[: self.system.size])
        values, fam = self.values_at(x, t), self.family
        return left_and_gap(fam.matrix(lam, values), fam.dlam(lam, values) @ u, fam.dlam2(lam, values) @ u, lam, u)[1]

    def values_at(self, x: np.ndarray, t: float) -> dict[str, float]:
        out = dict(self.path(t))
        out.update({k: float(p) for k, p in zip(self.free, x[self.system.size :])})
        return out

    def scale(self, t: float) -> float:
        """(The continuation's tolerances are absolute; ``s`` depends on ``t`` alone, so on solutions (R = 0)
        the tangent of ``R / s`` is exact.)"""
        values = {**self.path(t), **self.frozen}
        fam = self.family
        return max(norm1(fam.matrix(self.lam, values)), norm1(fam.dlam(self.lam, values)), 1e-300)

    def F(self, x: np.ndarray, t: float) -> np.ndarray:
        return self.system.evaluate(x, self.values_at(x, t), self.c, ())[0] / self.scale(t)

    def jac(self, x: np.ndarray, t: float):
        n_free = len(self.free)
        dvalues = self.rate(t) if callable(self.rate) else self.rate
        extra = [k for k in dvalues if dvalues[k] != 0]
        R, Jw, Jp = self.system.evaluate(x, self.values_at(x, t), self.c, list(self.free) + extra)
        Fx = (
            sp.hstack([Jw, sp.csc_matrix(Jp[:, :n_free])], format="csc")
            if sp.issparse(Jw)
            else np.hstack([Jw, Jp[:, :n_free]])
        )
        Ft = Jp[:, n_free:] @ np.array([dvalues[k] for k in extra]) if extra else np.zeros(R.size)
        s = self.scale(t)
        return Fx / s, Ft / s

    def renormalise(self, run) -> np.ndarray | None:
        system = self.system
        uu, vv, ll = system.unpack(run.x[: system.size])
        new = renormalised(self.c, uu)
        if new is None:
            return None
        self.c = new  # (u keeps c^H u = 1; v is moved to c^H v = 0 along u, which keeps it a Jordan vector)
        return np.r_[system.pack(uu, vv - np.vdot(new, vv) * uu, ll), run.x[system.size :]]

    def record(self, x: np.ndarray, t: float) -> ExceptionalPoint:
        return ep_record(self.system, x, self.values_at(x, t), self.free, self.c, 0, [], "converged", "")


class _BorderedCurveEquations:
    """The minimally augmented system of :mod:`pathfollow.borderedep` along an EP curve of a sparse family:
    unknowns ``(Re lam[, Im lam], free parameters)``, equations ``(f, f_lam)`` (rows scaled to relative
    displacements of the unknowns), the borders renewed from the last point's null spaces by the update hook.
    Each evaluation is one LU of size ``n + 2``, where the Jordan-chain system factors one of ``4n + 4``."""

    def __init__(self, family: Family, ep: ExceptionalPoint, path, rate, t0: float) -> None:
        self.family, self.free, self.path, self.rate = family, ep.free, path, rate
        self.real = len(ep.free) == 1
        self.k = 1 if self.real else 2  # real unknowns of lam
        self.system = JordanSystem(family, self.real, traced=False)  # (for the records)
        lam = ep.eigenvalue
        self.start = np.r_[lam.real, [] if self.real else [lam.imag], [ep.params[k] for k in ep.free]]
        self.weights = np.ones(self.start.size + 1)
        self.b, self.c = borders(family, lam, ep.params, ep.eigenvector, self.real)
        self.border_size = border_scale(family, lam, ep.params, self.c)
        self._cache: tuple | None = None
        self.rows = self._rows(self.chain(self.start, t0))
        # the Newton target: f = det G's rounding noise, seen at the converged start (1e-10 to 1e-9 on stiff FE
        # models, growing along the curve some tenfold), with a margin; at least 1e-9
        self.floor = max(1e-9, 30 * float(np.abs(self.F(self.start, t0)).max()))

    def lam_of(self, x: np.ndarray) -> complex:
        return complex(x[0]) if self.real else complex(x[0], x[1])

    def values_at(self, x: np.ndarray, t: float) -> dict[str, float]:
        out = dict(self.path(t))
        out.update({k: float(p) for k, p in zip(self.free, x[self.k :])})
        return out

    def _rates(self, t: float) -> dict[str, float]:
        dvalues = self.rate(t) if callable(self.rate) else self.rate
        return {k: float(r) for k, r in dvalues.items() if r != 0}

    def chain(self, x: np.ndarray, t: float) -> BorderedChain:
        """The bordered solves at ``(x, t)``, for the free and the moving parameters (the last one cached)."""
        key = (x.tobytes(), float(t), id(self.b))
        if self._cache is None or self._cache[0] != key:
            names = [*self.free, *self._rates(t)]
            chain = BorderedChain(self.family, self.lam_of(x), self.values_at(x, t), self.b, self.c, names)
            if chain.singular:  # (a failed step: the engine shortens it)
                raise StepFailure("the bordered matrix of the EP curve is singular here")
            self._cache = (key, chain)
        return self._cache[1]

    def _rows(self, chain: BorderedChain) -> np.ndarray:
        """Row weights that make ``(f, f_lam)`` relative displacements: each row over its derivatives' sizes,
        a column weighed by its unknown's size."""
        _, J = chain.system(self.real)
        size = np.maximum(1.0, np.abs(np.r_[[abs(self.lam_of(self.start))] * self.k, self.start[self.k :]]))
        J = J[:, : self.start.size] * size[None, :]
        return 1.0 / np.maximum(np.abs(J).max(axis=1), 1e-300)

    def F(self, x: np.ndarray, t: float) -> np.ndarray:
        return self.chain(x, t).system(self.real)[0] * self.rows

    def jac(self, x: np.ndarray, t: float):
        F, J = self.chain(x, t).system(self.real)
        m = self.start.size
        rates = np.array(list(self._rates(t).values()))
        Ft = J[:, m:] @ rates if rates.size else np.zeros(F.size)
        return J[:, :m] * self.rows[:, None], Ft * self.rows

    def renormalise(self, run) -> np.ndarray | None:
        """New borders from the accepted point's null spaces (and row weights for them): the equations change."""
        chain = self.chain(run.x, run.p)
        self.b, self.c = renewed_borders(chain, self.border_size, self.real)
        self.rows = self._rows(self.chain(run.x, run.p))
        return np.array(run.x, dtype=float)

    def jordan(self, x: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The Jordan chain ``(u, v)`` at ``x`` normalised by ``c = u / (u^H u)``, and ``c``."""
        u, v = self.chain(x, t).jordan_chain()
        if self.real:
            u, v = u.real, v.real
        c = u / np.vdot(u, u)
        return u, v - np.vdot(c, v) * u, c

    def gap(self, x: np.ndarray, t: float) -> float:
        u, _, _ = self.jordan(x, t)
        lam, values, fam = self.lam_of(x), self.values_at(x, t), self.family
        return left_and_gap(fam.matrix(lam, values), fam.dlam(lam, values) @ u, fam.dlam2(lam, values) @ u, lam, u)[1]

    def record(self, x: np.ndarray, t: float) -> ExceptionalPoint:
        u, v, c = self.jordan(x, t)
        X = np.r_[self.system.pack(u, v, self.lam_of(x)), x[self.k :]]
        return ep_record(self.system, X, self.values_at(x, t), self.free, c, 0, [], "converged", "")


def _weights(system: JordanSystem, n_free: int) -> np.ndarray:
    """The arclength norm of an EP curve: in the eigenvalue, the parameters and ``u``; not in ``v``, which
    grows like 1/distance near a DP."""
    n, m = system.n, 2 * system.n + 1
    weights = np.full(system.size + n_free + 1, 1e-10 / system.size)
    weights[system.size :] = 1.0
    for offset in (0,) if system.real else (0, m):
        weights[offset : offset + n] = 1.0 / (n * (1 if system.real else 2))
        weights[offset + 2 * n] = 1.0
    return weights


def track_ep(
    family: Family,
    ep: ExceptionalPoint,
    param: str,
    span: tuple[float, float],
    fixed: Mapping[str, float] | None = None,
    *,
    gap_stop: float = 1e-4,
    **changes: Any,
) -> EPCurve:
    """Continue an EP in a third parameter ``param`` from ``span[0]`` to ``span[1]``.

    Parameters
    ----------
    family : the family ``ep`` belongs to
    ep : ExceptionalPoint
        A located EP (``pf.locate_ep`` or ``pf.find_eps``); its free parameters stay free.
    param : str
        The parameter to trace the curve in (e.g. the string's damping ``"d"``).
    span : (float, float)
        Start and end of ``param``; the EP is first corrected at ``param = span[0]``.
    fixed : mapping, optional
        Values of the remaining parameters (default: those of ``ep``).
    gap_stop : float
        The curve stops with status "dp" where the geometric gap drops below this (the EP
        pair merging into its parent DP).
    **changes
        Continuation settings (``ds``, ``ds_max``, ``max_steps``, ...).

    Returns
    -------
    EPCurve
        Every point computed; ``status`` and ``message`` say how the curve ended.

    Examples
    --------
    The shaft's EP at ``(Omega, kappa) = (0, 2 beta)`` (cf3) followed as its circulatory force ``beta``
    goes to 0, where it merges into the DP at rest:

    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import shaft
    >>> fam = shaft.family()
    >>> ep = pf.locate_ep(fam, {"Omega": 0.0, "kappa": 0.4, "lambda": 2.05j}, ("Omega", "kappa"), {"beta": 0.2})
    >>> curve = pf.track_ep(fam, ep, "beta", (0.2, 0.0))
    >>> curve.status, bool(np.allclose(curve.params["kappa"], 2 * curve.params["beta"]))
    ('dp', True)
    """
    if not isinstance(ep, ExceptionalPoint) or not ep.success:
        raise InvalidInputError("track_ep needs a located ExceptionalPoint (ep.success); locate it first")
    if param not in family.params:
        raise InvalidInputError(f"unknown parameter {param!r}; this family has {list(family.params)}")
    if param in ep.free:
        raise InvalidInputError(f"{param!r} is a free parameter of the EP; trace the curve in another parameter")
    a, b = (float(s) for s in span)
    if a == b or not (np.isfinite(a) and np.isfinite(b)):
        raise InvalidInputError(f"span must be two different finite numbers, got {span!r}")
    base = {k: v for k, v in ep.params.items() if k not in ep.free}
    base.update({k: float(v) for k, v in (fixed or {}).items() if k not in ep.free})
    base[param] = a
    start = ep
    if ep.params[param] != a:
        values = {**base, **{k: ep.params[k] for k in ep.free}}
        u, v = ep.eigenvector, ep.generalized_eigenvector
        start = refine_ep(family, values, ep.free, u, v, ep.eigenvalue, len(ep.free) == 1)
        if not start.success:
            raise PathfollowError(f"the EP could not be corrected at {param} = {a}: {start.message}")
    width = abs(b - a)
    settings = ContinuationSettings(
        ds=width / 50,
        ds_min=1e-9 * width,
        ds_max=width / 10,
        max_steps=2000,
        detect_branch_points=False,
        progress=False,
    )
    settings = settings.updated(**changes)
    points, ts, status, message = follow_ep(
        family, start, lambda t: {**base, param: t}, {param: 1.0}, (a, b), settings, gap_stop
    )
    names = family.params
    params = {k: np.array([pt.params[k] for pt in points]) for k in names}
    curve = EPCurve(
        param,
        params,
        np.array([pt.eigenvalue for pt in points]),
        np.array([pt.residual for pt in points]),
        np.array([pt.geometric_gap for pt in points]),
        points,
        status,
        message,
    )
    if status == "dp" and len(points) >= 2:  # extrapolate to where the geometric gap vanishes
        g = curve.geometric_gap
        f = g[-1] / (g[-1] - g[-2]) if g[-1] != g[-2] else 0.0
        curve.endpoint = {k: float(params[k][-1] - f * (params[k][-1] - params[k][-2])) for k in (param, *ep.free)}
        curve.message += f" at {param} ~ {curve.endpoint[param]:.6g}"
    return curve
