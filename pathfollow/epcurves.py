"""Curves of exceptional points: pseudo-arclength continuation of the Jordan-chain system in one more parameter."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

from .continuation import Continuation, renormalised
from .errors import InvalidInputError, PathfollowError
from .exceptional import ExceptionalPoint, ep_record, jordan_newton, left_and_gap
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
):
    """Continue ``ep`` along ``t``: the non-free parameters are ``path(t)`` with ``d/dt = rate``.

    Returns ``(points, ts, status, message)``; ``points`` are :class:`ExceptionalPoint` records
    (``points`` and ``ts`` are empty, ``status`` "failed", when the continuation cannot start).
    With a list ``folds``, the located turning points of ``t`` (``settings.detect_folds``) are
    appended to it as ``(t, ExceptionalPoint)``.
    """
    curve = _CurveEquations(family, ep, path, rate)
    system, free = curve.system, ep.free
    u, v, lam = ep.eigenvector, ep.generalized_eigenvector, ep.eigenvalue
    X = np.r_[system.pack(u, v, lam), [ep.params[k] for k in free]]
    t0, t1 = t_span

    def reaches_dp(run) -> bool:
        uu, _, ll = system.unpack(run.x[: system.size])
        values = curve.values_at(run.x, run.p)
        L, L1, L2 = family.matrix(ll, values), family.dlam(ll, values), family.dlam2(ll, values)
        return left_and_gap(L, L1, L2, ll, uu)[1] < gap_stop

    try:
        run = Continuation(
            curve.F,
            X,
            t0,
            (min(t_span), max(t_span)),
            jac=curve.jac,
            settings=settings,
            callback=reaches_dp,
            update=curve.renormalise,
            direction=1 if t1 > t0 else -1,
            weights=_weights(system, len(free)),
        )
    except PathfollowError as exc:
        return [], np.array([]), "failed", f"could not continue the EP at t = {t0:.12g}: {exc}"
    branch = run.run()
    points = [curve.record(x, tt) for x, tt in zip(branch.x, branch.p)]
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
        system = JordanSystem(family, len(ep.free) == 1)
        values = {**base, **{k: ep.params[k] for k in ep.free}}
        c = ep.eigenvector / np.vdot(ep.eigenvector, ep.eigenvector)
        start = jordan_newton(
            system, values, ep.free, ep.eigenvector, ep.generalized_eigenvector, ep.eigenvalue, c, 1e-13, 30
        )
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
