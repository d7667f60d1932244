"""Every EP unfolding from the DPs of a base family: enumeration, first-order prediction, Newton, homotopy."""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

from .campbell import campbell
from .epcurves import _follow
from .errors import InvalidInputError, PathfollowError
from .exceptional import ExceptionalPoint, _newton, locate_ep
from .jordan import JordanSystem
from .progress import progress_bar
from .settings import ContinuationSettings
from .unfolding import Unfolding, unfold

__all__ = ["DiabolicalPoint", "EPSearch", "find_eps"]

log = logging.getLogger(__name__)


@dataclass
class DiabolicalPoint:
    """A DP of the base family and what unfolds from it.

    Attributes
    ----------
    params : dict
        All parameter values at the DP (the base family's).
    eigenvalue : complex
    branches : (int, int)
        Indices of the two crossing branches in the base Campbell diagram.
    krein : (int or None, int or None)
        Their Krein signatures; ``signature`` is "definite", "mixed" or None.
    unfolding : Unfolding or None
        The first-order 2 x 2 model (None when it could not be built; see ``note``).
    predictions : list of dict
        First-order EP locations in the plane (with ``"lambda"``).
    eps : list of ExceptionalPoint
        The EPs attributed to this DP.
    note : str
        Why no EP, or fewer EPs than predicted, unfold from this DP (empty when all do): no real
        first-order solution, a vanishing coupling, or an amplitude path that folds back.
    """

    params: dict
    eigenvalue: complex
    branches: tuple
    krein: tuple
    signature: str | None
    unfolding: Unfolding | None = None
    predictions: list = field(default_factory=list)
    eps: list = field(default_factory=list)
    note: str = ""

    def __repr__(self) -> str:
        coords = ", ".join(f"{k}={v:.8g}" for k, v in self.params.items())
        return f"DiabolicalPoint({coords}, lambda={self.eigenvalue:.8g}, eps={len(self.eps)}, note={self.note!r})"


class EPSearch(list):
    """The EPs found by :func:`find_eps` (a list), with the DPs they unfold from.

    Attributes
    ----------
    diabolical_points : list of DiabolicalPoint
        Every DP in the window, including those that produce no EP (with a ``note``).
    flagged : list of ExceptionalPoint
        EPs found by Newton whose continuation to zero amplitude reaches no DP in the window.
    plane, fixed, base : the search's arguments, resolved
    campbell : CampbellDiagram
        The base family's diagram over the window.
    """

    def __init__(self, eps, dps, flagged, plane, fixed, base, diagram) -> None:
        super().__init__(eps)
        self.diabolical_points, self.flagged = dps, flagged
        self.plane, self.fixed, self.base, self.campbell = plane, fixed, base, diagram


def _is_real_family(family, lam: float, values) -> bool:
    L = family.matrix(lam, values)
    imag = abs(L.imag).max() if sp.issparse(L) else np.abs(L.imag).max()
    return bool(imag == 0)


def find_eps(
    family,
    plane: tuple[str, str],
    fixed: Mapping[str, float] | None = None,
    window: Mapping[str, tuple[float, float]] | None = None,
    *,
    base: Mapping[str, float] | None = None,
    start_amplitude: float = 1e-2,
    verify: bool = True,
    progress: bool | None = None,
    **campbell_options: Any,
) -> EPSearch:
    """Every EP in ``plane`` unfolding from the DPs of the base family in ``window``.

    Parameters
    ----------
    family : QuadraticFamily, PolynomialFamily or NonlinearFamily
    plane : (str, str)
        The two free parameters, e.g. ``("Omega", "kappa")``; the Campbell diagram of the base
        family runs over ``plane[0]``.
    fixed : mapping, optional
        The perturbation: values of the other parameters (defaults otherwise).
    window : mapping
        ``{plane[0]: (a, b), "frequency": (f0, f1)}``: DPs with ``plane[0]`` in ``[a, b]`` and
        ``Im lam`` in ``[f0, f1]`` (closed; the frequency bounds are optional).
    base : mapping, optional
        The base family: by default ``plane[1]`` and every parameter in ``fixed`` are 0.
    start_amplitude : float
        Fraction of the perturbation at which a homotopy from a DP starts (first-order guess).
    verify : bool
        Continue each EP found by Newton back to small amplitude to confirm its parent DP.
    progress : bool, optional
        A progress bar over the DPs on stderr (default: only on a terminal; False: never).
    **campbell_options
        Passed to :func:`campbell` for the base diagram (``k``, ``shift`` for large sparse families).

    Returns
    -------
    EPSearch
        A list of :class:`ExceptionalPoint` (each with ``parent``), plus ``diabolical_points``.
    """
    plane = tuple(plane)
    if len(plane) != 2 or plane[0] == plane[1] or any(k not in family.params for k in plane):
        raise InvalidInputError(f"plane must name two different parameters of the family {list(family.params)}, got {plane!r}")
    fixed = {k: float(v) for k, v in (fixed or {}).items()}
    if any(k in fixed for k in plane):
        raise InvalidInputError(f"the plane's parameters {plane} are free; do not give them in fixed")
    if not window or plane[0] not in window:
        raise InvalidInputError(f"window must give the range of {plane[0]!r}: window={{{plane[0]!r}: (a, b), 'frequency': (f0, f1)}}")
    unknown = set(window) - {plane[0], "frequency"}
    if unknown:
        raise InvalidInputError(f"window keys must be {plane[0]!r} and 'frequency', got {sorted(unknown)}")
    a, b = (float(v) for v in window[plane[0]])
    f0, f1 = (float(v) for v in window.get("frequency", (-np.inf, np.inf)))
    if not a < b or not f0 <= f1:
        raise InvalidInputError(f"window ranges must be increasing, got {dict(window)}")
    target = family.resolve(fixed, free=plane)
    base_values = {**target, plane[1]: 0.0, **{k: 0.0 for k in fixed}}
    base_values.update({k: float(v) for k, v in (base or {}).items()})
    base_values = family.resolve({k: v for k, v in base_values.items() if k != plane[0]}, free=plane)
    others = [k for k in family.params if k not in plane]

    def path(t: float) -> dict[str, float]:
        return {k: base_values[k] + t * (target[k] - base_values[k]) for k in others}

    rate = {k: target[k] - base_values[k] for k in others}
    diagram = campbell(family, plane[0], (a, b), {k: base_values[k] for k in others}, progress=progress, **campbell_options)
    tol = 1e-9 * max(1.0, abs(a), abs(b))
    dps = []
    for cr in diagram.crossings:
        if cr.kind != "crossing" or not (a - tol <= cr.p <= b + tol) or not (f0 - tol <= cr.eigenvalue.imag <= f1 + tol):
            continue
        params = {**base_values, plane[0]: cr.p}
        dps.append(DiabolicalPoint(params, cr.eigenvalue, cr.branches, cr.krein, cr.signature))

    scale = 1.0 + max(abs(a), abs(b))
    for dp in dps:
        lam0 = dp.eigenvalue
        if abs(lam0.imag) <= 1e-9 * max(1.0, abs(lam0)) and _is_real_family(family, lam0.real, dp.params):
            dp.note = "a real double eigenvalue of a real family: its EPs form curves (e.g. the bubble boundaries, eq. c5), not isolated points"
            continue
        try:
            dp.unfolding = unfold(family, dp.params, lam0)
        except PathfollowError as exc:
            dp.note = str(exc)
            continue
        dp.predictions = dp.unfolding.exceptional_points(plane, path(1.0))
        if not dp.predictions:
            H = dp.unfolding.form(plane)
            dp.note = (
                "the plane's parameters do not couple the two modes at first order (a vanishing coupling "
                "block, D = 0 in eq. cf1): no EP"
                if abs(np.linalg.det(H)) <= 1e-10 * np.abs(H).max() ** 2
                else "the first-order EP conditions have no real solution (N/D < 0 in eq. cf1): no EP"
            )

    settings = ContinuationSettings(ds=0.05, ds_min=1e-10, ds_max=0.2, max_steps=500, detect_branch_points=False,
                                    progress=False)

    def predicted_at(dp: DiabolicalPoint, index: int, t: float) -> dict[str, complex]:
        """The first-order EP at amplitude ``t``: it moves away from the DP linearly in ``t``."""
        full = {**dp.predictions[index]}
        start = {**{k: dp.params[k] for k in plane}, "lambda": dp.eigenvalue}
        return {k: start[k] + t * (full[k] - start[k]) for k in start}

    def homotopy(dp: DiabolicalPoint, index: int) -> ExceptionalPoint | None:
        t0 = start_amplitude
        while t0 >= 1e-5:
            guess = predicted_at(dp, index, t0)
            ep = locate_ep(family, guess, plane, path(t0))
            if ep.success:
                points, ts, status, message = _follow(family, ep, path, rate, (t0, 1.0), settings, gap_stop=0.0)
                if abs(ts[-1] - 1.0) <= 1e-12:
                    polished = _polish(family, points[-1], plane, path(1.0))
                    polished.found_by = "homotopy"
                    return polished
                turn = float(np.max(ts))
                why = f"folds back at amplitude {turn:.4g}" if status == "completed" else message
                dp.note += f"{'; ' if dp.note else ''}predicted EP {index}: its continuation in amplitude {why}"
                return None
            t0 /= 10
        dp.note += f"{'; ' if dp.note else ''}predicted EP {index}: Newton failed even at amplitude 1e-5"
        return None

    def parent_of(ep: ExceptionalPoint) -> DiabolicalPoint | None:
        t0 = start_amplitude
        points, ts, status, _ = _follow(family, ep, path, rate, (1.0, t0), settings, gap_stop=0.0)
        if status != "completed" or abs(ts[-1] - t0) > 1e-12:
            return None
        end = points[-1]
        best, best_d = None, np.inf
        for dp in dps:
            for i in range(len(dp.predictions)):
                pred = predicted_at(dp, i, t0)
                offset = sum(abs(pred[k] - dp.params[k]) for k in plane) + abs(pred["lambda"] - dp.eigenvalue)
                d = sum(abs(end.params[k] - pred[k]) for k in plane) + abs(end.eigenvalue - pred["lambda"])
                if d <= 0.25 * offset and d < best_d:
                    best, best_d = dp, d
        return best

    found: list[ExceptionalPoint] = []
    flagged: list[ExceptionalPoint] = []

    def known(ep: ExceptionalPoint) -> bool:
        return any(
            sum(abs(ep.params[k] - e.params[k]) for k in plane) + abs(ep.eigenvalue - e.eigenvalue) <= 1e-8 * scale
            for e in found + flagged
        )

    for dp in progress_bar(dps, desc="EPs from DPs", unit="DP", progress=progress):
        for i, guess in enumerate(dp.predictions):
            ep = locate_ep(family, guess, plane, path(1.0))
            parent = dp
            if ep.success and not known(ep) and verify:
                parent = parent_of(ep)
                if parent is not dp:
                    if parent is None:
                        ep.message += "; its continuation to zero amplitude reaches no DP in the window"
                        flagged.append(ep)
                    else:
                        ep.parent = parent
                        parent.eps.append(ep)
                        found.append(ep)
                    ep = None  # this prediction's own EP is still to be found
            if ep is None or not ep.success or known(ep):
                ep = homotopy(dp, i)
                if ep is None or not ep.success or known(ep):
                    continue
            ep.parent = dp
            dp.eps.append(ep)
            found.append(ep)
    return EPSearch(found, dps, flagged, plane, fixed, base_values, diagram)


def _polish(family, point: ExceptionalPoint, plane, values) -> ExceptionalPoint:
    """Newton at full amplitude from the end of a homotopy (its iterations and residual history)."""
    system = JordanSystem(family, False)
    u = point.eigenvector
    c = u / np.vdot(u, u)
    start = {**values, **{k: point.params[k] for k in plane}}
    return _newton(system, start, plane, u, point.generalized_eigenvector, point.eigenvalue, c, 1e-13, 30)
