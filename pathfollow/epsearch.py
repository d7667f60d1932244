"""Every EP unfolding from the DPs of a base family: enumeration, first-order prediction, Newton, homotopy."""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

from .campbell import campbell
from .epcurves import follow_ep
from .errors import InvalidInputError, PathfollowError
from .exceptional import ExceptionalPoint, locate_ep, refine_ep
from .executors import check_executor, run_tasks
from .families import Family
from .progress import progress_bar
from .projectedep import refined_predictions
from .settings import ContinuationSettings
from .unfolding import Unfolding, unfold

__all__ = ["DiabolicalPoint", "EPSearch", "find_eps"]

log = logging.getLogger(__name__)


DP_STATUSES = ("ok", "no_ep_predicted", "not_found", "not_unfolded")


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
        First-order EP locations in the plane (with ``"lambda"``). For a real DP: the predicted
        real EPs on the lines from which its real-EP curves were followed (see :func:`find_eps`).
    starts : list of dict
        Where Newton started for each prediction of a complex DP: the prediction refined on the family
        projected onto the DP's eigenvectors and their first-order responses
        (:func:`~pathfollow.projectedep.refined_predictions`), or the prediction itself.
    eps : list of ExceptionalPoint
        The EPs attributed to this DP. For a complex DP the isolated EPs in the plane (two free
        parameters); for a real DP the real EPs of its real-EP curves that :func:`find_eps` returns
        (one free parameter, ``plane[0]``; ``found_by`` "newton" where a curve crosses the base
        line, "fold" where it turns back in ``plane[1]``).
    note : str
        Why no EP, or fewer EPs than predicted, unfold from this DP (empty when all do): no real
        first-order solution, a vanishing coupling, or an amplitude path that folds back. For a
        real DP it always says that its EPs form curves and which points of them are returned.
    kind : str
        "complex" (the 2 x 2 model is complex: isolated EPs) or "real" (a real double eigenvalue of a
        real family: the model is real and its EPs form curves of real EPs).
    vanished : list of float
        Amplitudes (fractions of the perturbation) at which a predicted EP, continued from the DP,
        meets another EP and vanishes: its path in amplitude folds back there, so it does not exist
        at full amplitude (an outcome, not a failure).
    perturbed_dp : dict or None
        For a real DP whose real-EP curves run into a DP of the perturbed family (a perturbation that does not
        split it): that DP, located (``plane`` values and ``"lambda"``); None otherwise.
    status : str
        "ok" (every predicted EP found or vanished; a DP for which first order predicts some), "no_ep_predicted"
        (first order predicts none: no EP exists near it), "not_found" (some predicted EP was not
        found: a failure, see ``note``) or "not_unfolded" (no 2 x 2 model: not a semisimple double
        eigenvalue, see ``note``).

    Examples
    --------
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> eps = pf.find_eps(rotor6.family(), ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02},
    ...                   {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)})
    >>> dp = eps.diabolical_points[0]                  # the crossing (p5) at Omega = 2/3, lambda = 5i/3
    >>> round(dp.params["Omega"], 6), round(dp.eigenvalue.imag, 6), dp.kind, dp.signature, dp.status
    (0.666667, 1.666667, 'complex', 'definite', 'ok')
    >>> [(round(g["Omega"], 4), round(g["kappa"], 4)) for g in dp.predictions], len(dp.eps)
    ([(0.6607, 0.0162), (0.6726, -0.0162)], 2)
    """

    params: dict
    eigenvalue: complex
    branches: tuple
    krein: tuple
    signature: str | None
    unfolding: Unfolding | None = None
    predictions: list = field(default_factory=list)
    starts: list = field(default_factory=list)
    eps: list = field(default_factory=list)
    note: str = ""
    kind: str = "complex"
    status: str = "ok"
    vanished: list = field(default_factory=list)
    perturbed_dp: dict | None = None

    @property
    def message(self) -> str:
        """The ``note`` (scipy-style name)."""
        return self.note

    @property
    def success(self) -> bool:
        """No failure: every predicted EP was found, or none is predicted."""
        return self.status in ("ok", "no_ep_predicted")

    def _add_note(self, text: str) -> None:
        self.note += f"{'; ' if self.note else ''}{text}"

    def __repr__(self) -> str:
        coords = ", ".join(f"{k}={v:.8g}" for k, v in self.params.items())
        return (
            f"DiabolicalPoint({coords}, lambda={self.eigenvalue:.8g}, kind={self.kind!r}, status={self.status!r}, "
            f"eps={len(self.eps)}, note={self.note!r})"
        )


class EPSearch(list):
    """The EPs found by :func:`find_eps` (a list), with the DPs they unfold from.

    The list holds the isolated EPs in the plane (two free parameters, complex ``lambda``); the
    real EPs returned for real DPs are in ``real_eps`` (and in their DP's ``eps``).

    Attributes
    ----------
    diabolical_points : list of DiabolicalPoint
        Every DP in the window, including those that produce no EP (with a ``note`` and ``status``).
    real_eps : list of ExceptionalPoint
        The real EPs returned for the real DPs (one free parameter, ``plane[0]``).
    flagged : list of ExceptionalPoint
        EPs found by Newton whose continuation to zero amplitude reaches no DP in the window.
    status : str
        "ok" when no DP failed (each found all its predicted EPs or has none predicted),
        "incomplete" when some DP has status "not_found" or "not_unfolded".
    message : str
        One line: how many DPs of each status, and which failed.
    plane, fixed, base : the search's arguments, resolved
    campbell : CampbellDiagram
        The base family's diagram over the window.

    Examples
    --------
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> eps = pf.find_eps(rotor6.family(), ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02},
    ...                   {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)})
    >>> len(eps), len(eps.diabolical_points), eps.real_eps, eps.flagged, eps.success
    (2, 1, [], [], True)
    >>> all(ep.parent is eps.diabolical_points[0] for ep in eps)
    True
    """

    def __init__(self, eps, dps, flagged, plane, fixed, base, diagram, real_eps=()) -> None:
        super().__init__(eps)
        self.diabolical_points, self.flagged, self.real_eps = dps, flagged, list(real_eps)
        self.plane, self.fixed, self.base, self.campbell = plane, fixed, base, diagram
        counts = {k: sum(dp.status == k for dp in dps) for k in DP_STATUSES}
        failed = [dp for dp in dps if not dp.success]
        self.status = "incomplete" if failed else "ok"
        summary = ", ".join(f"{v} {k}" for k, v in counts.items() if v) or "no DP in the window"
        self.message = f"{len(dps)} DPs ({summary}): {len(eps)} EPs, {len(self.real_eps)} real EPs"
        if failed:
            where = "; ".join(
                f"{plane[0]} = {dp.params[plane[0]]:.8g}, lambda = {dp.eigenvalue:.6g}: {dp.note}" for dp in failed
            )
            self.message += f"; failed at {where}"

    @property
    def success(self) -> bool:
        return self.status == "ok"

    def summary(self) -> list[dict[str, Any]]:
        """One record per DP: ``params``, ``eigenvalue``, ``kind``, ``status``, ``message``, ``eps``
        (how many were found), ``predicted``."""
        return [
            {
                "params": dict(dp.params),
                "eigenvalue": complex(dp.eigenvalue),
                "kind": dp.kind,
                "status": dp.status,
                "message": dp.note,
                "eps": len(dp.eps),
                "predicted": len(dp.predictions),
            }
            for dp in self.diabolical_points
        ]


def find_eps(
    family: Family,
    plane: Sequence[str],
    fixed: Mapping[str, float] | None = None,
    window: Mapping[str, tuple[float, float]] | None = None,
    *,
    base: Mapping[str, float] | None = None,
    start_amplitude: float = 1e-2,
    verify: bool = True,
    progress: bool | None = None,
    executor=None,
    **campbell_options: Any,
) -> EPSearch:
    """Every EP in ``plane`` unfolding from the DPs of the base family in ``window``.

    Each DP (a crossing of the base Campbell diagram, the window's edges included) is unfolded
    (:func:`unfold`) in the plane and the perturbed parameters. What unfolds depends on the
    2 x 2 model ``M(dp)``:

    * **Complex DP** (the model is complex: a non-real double eigenvalue, or a complex family).
      The discriminant ``(tr M)^2 - 4 det M`` is a complex quadratic in the plane: two real
      equations, so its zeros are isolated points (eq. cf1), at most four. Each predicted EP is
      refined by Newton on the Jordan-chain system in both plane parameters (:func:`locate_ep`),
      or continued from the DP in the perturbation amplitude when Newton fails.
    * **Real DP** (a real double eigenvalue of a real family, e.g. ``lambda = 0`` at a critical
      speed of a rotor). With real eigenvectors ``Q`` and every ``R_i`` are real, so the
      discriminant is *real*: its zero set in the plane is a conic, and each of its points is a
      real EP (a real double eigenvalue with a Jordan block, ``lambda = lam0 + tr M / 2`` real):
      one real equation, codimension one. A real DP unfolds into *curves* of real EPs, never into
      isolated complex EPs: a non-real EP of a real family comes with its conjugate, four
      eigenvalues, and only two meet at the DP. (A double eigenvalue at exactly ``lambda = 0`` is
      codimension two once damping breaks the symmetry ``lambda -> -lambda``, so the curves are
      not pinned to ``lambda = 0``.) At the rotor's critical speeds (``lambda = 0``) first order
      gives a degenerate conic: the two lines (c5) through the DP, the bubble boundaries, whatever
      the damping (it enters at second order), so no point of them but the DP is singled out at
      first order. What is returned per curve is the real EP where it comes nearest the base line
      ``plane[1] = base[plane[1]]`` (the line of the base Campbell diagram): where it crosses that
      line (a real EP of the perturbed Campbell diagram over ``plane[0]``), or else where it turns
      back in ``plane[1]`` (its extremum: the threshold of ``plane[1]`` beyond which the perturbed
      Campbell diagram at fixed ``plane[1]`` has a pair of real EPs near the DP, bounding an
      interval of real eigenvalues). These points are isolated and do not depend on how
      ``plane[0]`` is parametrised. They are found by following each curve (Jordan chain in real
      arithmetic, ``plane[0]`` free, continuation in ``plane[1]``) from real EPs located by Newton
      (:func:`locate_ep` with one free parameter) on the lines ``plane[1] = base +- h``, where the
      first-order curves cross them transversally (and on ``plane[1] = base +- h / 2``), and directly
      on the base line (from the first-order crossings, or, where first order is tangent to it at
      the DP as at the critical speeds, from the DP and either side of it); ``h`` is the change of
      ``plane[1]`` that moves the eigenvalues as much as the fixed perturbation does at first
      order. Curves that run into a DP of the perturbed family (a perturbation that does not split
      the DP, e.g. damping alone at ``lambda = 0``, or the shaft's circulatory force beta, which moves
      its critical-speed DP to ``lambda = beta / (2 Omega)``) end there: that DP is located
      (``perturbed_dp``). On the base line it is where the curves cross it, a DP and not an EP: no EP
      (status "no_ep_predicted"). Off the base line the curves through it cross the base line on its
      other side, so their real EPs there must be found (status "not_found" otherwise).

    Every DP gets a ``status`` and, unless all its predicted EPs were found, a ``note`` with the
    reason; the result's ``status`` / ``message`` summarise them, so that "no EP exists" (status
    "no_ep_predicted") is told apart from a failure ("not_found", "not_unfolded").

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
        ``Im lam`` in ``[f0, f1]`` (closed; the frequency bounds are optional). A DP exactly on an
        edge ``a`` or ``b`` is found (the diagram starts or ends there).
    base : mapping, optional
        The base family: by default ``plane[1]`` and every parameter in ``fixed`` are 0.
    start_amplitude : float
        Fraction of the perturbation at which a homotopy from a DP starts (first-order guess).
    verify : bool
        Continue each EP found by Newton back to small amplitude to confirm its parent DP.
    progress : bool, optional
        A progress bar over the DPs on stderr (default: only on a terminal; False: never).
    executor : optional
        Where the work per DP runs: a ``concurrent.futures`` executor or a dask ``distributed.Client``
        (see :mod:`pathfollow.surveys` for which work with which families); None (default): here, in
        turn. The base diagram is computed here; then each DP's Newton solves, their verification and
        the homotopies (a real DP's curves) run as one task per DP, and the EPs are attributed to the
        DPs here, in order, exactly as without an executor: the result is identical. (A homotopy that
        only the attribution calls for, where Newton lands on an EP found before, is computed here.)
        Over many windows or fixed values, :func:`pathfollow.survey_eps` splits the work by window.
    **campbell_options
        Passed to :func:`campbell` for the base diagram (``k``, ``shift`` for large sparse families).

    Returns
    -------
    EPSearch
        A list of :class:`ExceptionalPoint` (each with ``parent``), plus ``diabolical_points``,
        ``real_eps``, ``status`` and ``message``.

    Examples
    --------
    The rotor (i1) with damping ``delta`` and circulatory forces ``nu``: two EPs unfold in
    ``(Omega, kappa)`` from the DP at ``Omega = 2/3``, near their first-order places (cf1),
    ``(0.6607, 0.0162)`` and ``(0.6726, -0.0162)`` (``rotor6.exceptional_points``):

    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> eps = pf.find_eps(rotor6.family(), ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02},
    ...                   {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)})
    >>> eps.status, eps.message
    ('ok', '1 DPs (1 ok): 2 EPs, 0 real EPs')
    >>> [(ep.status, round(ep.params["Omega"], 4), round(ep.params["kappa"], 4)) for ep in eps]
    [('converged', 0.6601, 0.0162), ('converged', 0.6719, -0.0162)]
    """
    plane, fixed, (a, b), (f0, f1) = _checked_search(family, plane, fixed, window)
    check_executor(executor)
    target = family.resolve(fixed, free=plane)
    base_values = {**target, plane[1]: 0.0, **{k: 0.0 for k in fixed}}
    base_values.update({k: float(v) for k, v in (base or {}).items()})
    base_values = family.resolve({k: v for k, v in base_values.items() if k != plane[0]}, free=plane)
    others = [k for k in family.params if k not in plane]

    ctx = _Context(family, plane, base_values, target, others, start_amplitude)
    diagram = campbell(
        family, plane[0], (a, b), {k: base_values[k] for k in others}, progress=progress, **campbell_options
    )
    dps = _diabolical_points(family, diagram, plane, base_values, (a, b), (f0, f1))
    _predict(ctx, dps)
    # The work per DP (Newton from each prediction, its verification, the homotopies; a real DP's curves) is
    # done by pure functions of the DP, looked up in ``done`` when computed ahead on an executor, else computed
    # here when first needed: the loop is the same either way, so the result is too.
    done = _ahead(ctx, dps, verify, executor) if executor is not None else {}
    attribution = _Attribution(ctx, dps, done, 1.0 + max(abs(a), abs(b)))
    for j in progress_bar(range(len(dps)), desc="EPs from DPs", unit="DP", progress=progress):
        attribution.dp(j, verify)
    for dp in dps:
        if dp.kind == "complex" and dp.status == "ok" and len(dp.eps) + len(dp.vanished) < len(dp.predictions):
            dp.status = "not_found"
            if not dp.note:
                dp.note = (
                    f"{len(dp.predictions) - len(dp.eps)} of {len(dp.predictions)} predicted EPs not found "
                    "(Newton converged to EPs attributed to other DPs)"
                )
    return EPSearch(
        attribution.found, dps, attribution.flagged, plane, fixed, base_values, diagram, attribution.real_found
    )


def _checked_search(family: Family, plane, fixed, window) -> tuple[tuple[str, ...], dict, tuple[float, float], tuple]:
    """``(plane, fixed, (a, b), (f0, f1))`` of a :func:`find_eps` call, or a clear error."""
    plane = tuple(plane)
    if len(plane) != 2 or plane[0] == plane[1] or any(k not in family.params for k in plane):
        raise InvalidInputError(
            f"plane must name two different parameters of the family {list(family.params)}, got {plane!r}"
        )
    fixed = {k: float(v) for k, v in (fixed or {}).items()}
    if any(k in fixed for k in plane):
        raise InvalidInputError(f"the plane's parameters {plane} are free; do not give them in fixed")
    if not window or plane[0] not in window:
        raise InvalidInputError(
            f"window must give the range of {plane[0]!r}: window={{{plane[0]!r}: (a, b), 'frequency': (f0, f1)}}"
        )
    unknown = set(window) - {plane[0], "frequency"}
    if unknown:
        raise InvalidInputError(f"window keys must be {plane[0]!r} and 'frequency', got {sorted(unknown)}")
    a, b = (float(v) for v in window[plane[0]])
    f0, f1 = (float(v) for v in window.get("frequency", (-np.inf, np.inf)))
    if not a < b or not f0 <= f1:
        raise InvalidInputError(f"window ranges must be increasing, got {dict(window)}")
    return plane, fixed, (a, b), (f0, f1)


def _predict(ctx: _Context, dps: list[DiabolicalPoint]) -> None:
    """Each DP's first-order unfolding and predicted EPs (a real DP's curves are followed later)."""
    family, plane = ctx.family, ctx.plane
    perturbed = [k for k in ctx.others if ctx.rate[k] != 0]
    for dp in dps:
        try:
            dp.unfolding = unfold(family, dp.params, dp.eigenvalue)
        except PathfollowError as exc:
            dp.status, dp.note = "not_unfolded", str(exc)
            continue
        if dp.unfolding.is_real([*plane, *perturbed]):
            dp.kind = "real"
            continue
        dp.predictions = dp.unfolding.exceptional_points(plane, ctx.path(1.0))
        if not dp.predictions:
            dp.status = "no_ep_predicted"
            H = dp.unfolding.form(plane)
            dp.note = (
                "the plane's parameters do not couple the two modes at first order (a vanishing coupling "
                "block, D = 0 in eq. cf1): no EP"
                if abs(np.linalg.det(H)) <= 1e-10 * np.abs(H).max() ** 2
                else "the first-order EP conditions have no real solution (N/D < 0 in eq. cf1): no EP"
            )


class _Attribution:
    """The EPs of each DP in turn: Newton from its predictions, each EP attributed to its parent DP (by
    continuation to zero amplitude, with ``verify``), the homotopy where Newton fails or finds another DP's
    EP; the work looked up in ``done`` where computed ahead (:func:`_ahead`)."""

    def __init__(self, ctx: _Context, dps: list[DiabolicalPoint], done: dict, scale: float) -> None:
        self.ctx, self.dps, self.done, self.scale = ctx, dps, done, scale
        self.found: list[ExceptionalPoint] = []
        self.flagged: list[ExceptionalPoint] = []
        self.real_found: list[ExceptionalPoint] = []

    def newton(self, j: int, i: int) -> ExceptionalPoint:
        if ("newton", j, i) in self.done:
            return self.done.pop(("newton", j, i))
        return locate_ep(self.ctx.family, _starts(self.ctx, self.dps[j])[i], self.ctx.plane, self.ctx.path(1.0))

    def parent_of(self, j: int, i: int, ep: ExceptionalPoint) -> DiabolicalPoint | None:
        key = ("parent", j, i)
        k = self.done.pop(key) if key in self.done else _parent_index(self.ctx, self.dps, ep)
        return None if k is None else self.dps[k]

    def homotopy(self, j: int, i: int) -> ExceptionalPoint | None:
        key = ("homotopy", j, i)
        ep, notes, vanished = self.done.pop(key) if key in self.done else _homotopy(self.ctx, self.dps[j], i)
        for note in notes:
            self.dps[j]._add_note(note)
        self.dps[j].vanished += vanished
        return ep

    def known(self, ep: ExceptionalPoint) -> bool:
        plane = self.ctx.plane
        return any(
            sum(abs(ep.params[k] - e.params[k]) for k in plane) + abs(ep.eigenvalue - e.eigenvalue) <= 1e-8 * self.scale
            for e in self.found + self.flagged
        )

    def dp(self, j: int, verify: bool) -> None:
        dp = self.dps[j]
        if dp.kind == "real":
            if ("real", j) in self.done:  # computed on a copy of the DP: take its results
                vars(dp).update(vars(self.done.pop(("real", j))))
                for real_ep in dp.eps:
                    real_ep.parent = dp
                self.real_found += dp.eps
            else:
                self.real_found += _real_dp_eps(self.ctx.family, dp, self.ctx.plane, self.ctx.path(1.0), _SETTINGS)
            return
        if ("starts", j) in self.done:  # (refined on the copy of the DP that the work ahead ran on)
            dp.starts = self.done.pop(("starts", j))
        for i in range(len(dp.predictions)):
            ep: ExceptionalPoint | None = self.newton(j, i)
            if ep is not None and ep.success and not self.known(ep) and verify:
                parent = self.parent_of(j, i, ep)
                if parent is not dp:
                    if parent is None:
                        ep.message += "; its continuation to zero amplitude reaches no DP in the window"
                        self.flagged.append(ep)
                    else:
                        ep.parent = parent
                        parent.eps.append(ep)
                        self.found.append(ep)
                    ep = None  # this prediction's own EP is still to be found
            if ep is None or not ep.success or self.known(ep):
                ep = self.homotopy(j, i)
                if ep is None or not ep.success or self.known(ep):
                    continue
            ep.parent = dp
            dp.eps.append(ep)
            self.found.append(ep)


_SETTINGS = ContinuationSettings(
    ds=0.05, ds_min=1e-10, ds_max=0.2, max_steps=500, detect_branch_points=False, progress=False
)
_VERIFY = _SETTINGS.updated(ds=0.2, ds_max=0.5)
"""The continuation that takes an EP back to small amplitude for its parent DP: it has only to stay on the EP's
own curve (the sibling's, which it nears, has the same parent), and steps up to half the amplitude take a fifth
fewer LUs (93 where 120 for the 4,000-DOF rotor's two EPs; steps up to the whole, 88)."""


@dataclass
class _Context:
    """What the work per DP of :func:`find_eps` depends on besides the DPs (module-level: it pickles)."""

    family: Any
    plane: tuple
    base_values: dict
    target: dict
    others: list
    start_amplitude: float

    def path(self, t: float) -> dict[str, float]:
        """The parameters off the plane at amplitude ``t`` (0: the base family, 1: the perturbed one)."""
        return {k: self.base_values[k] + t * (self.target[k] - self.base_values[k]) for k in self.others}

    @property
    def rate(self) -> dict[str, float]:
        return {k: self.target[k] - self.base_values[k] for k in self.others}


def _starts(ctx: _Context, dp: DiabolicalPoint) -> list[dict]:
    """Newton's starting points for the DP's predicted EPs (``dp.starts``, refined on first use)."""
    if len(dp.starts) != len(dp.predictions) and dp.unfolding is not None:
        moving = [k for k in ctx.others if ctx.rate[k] != 0]
        values = {**ctx.base_values, **ctx.path(1.0)}
        dp.starts = refined_predictions(ctx.family, dp.unfolding, ctx.plane, values, dp.predictions, moving)
    return dp.starts or dp.predictions


def _predicted_at(ctx: _Context, dp: DiabolicalPoint, index: int, t: float) -> dict[str, complex]:
    """The first-order EP at amplitude ``t``: it moves away from the DP linearly in ``t``."""
    full = {**dp.predictions[index]}
    start = {**{k: dp.params[k] for k in ctx.plane}, "lambda": dp.eigenvalue}
    return {k: start[k] + t * (full[k] - start[k]) for k in start}


def _homotopy(ctx: _Context, dp: DiabolicalPoint, index: int) -> tuple[ExceptionalPoint | None, list[str], list[float]]:
    """The EP of prediction ``index`` continued from the DP in the perturbation's amplitude: ``(ep or None,
    notes for the DP, amplitudes at which it vanished)``."""
    family, plane, path = ctx.family, ctx.plane, ctx.path
    t0 = ctx.start_amplitude
    while t0 >= 1e-5:
        guess = _predicted_at(ctx, dp, index, t0)
        ep = locate_ep(family, guess, plane, path(t0))
        if ep.success:
            points, ts, status, message = follow_ep(
                family, ep, path, ctx.rate, (t0, 1.0), _SETTINGS, gap_stop=0.0, last_only=True
            )
            if len(ts) and abs(ts[-1] - 1.0) <= 1e-12:
                polished = _polish(family, points[-1], plane, path(1.0))
                if polished.success:
                    polished.found_by = "homotopy"
                    return polished, [], []
                message = f"reaches full amplitude but Newton there fails ({polished.message})"
                return None, [f"predicted EP {index}: its continuation in amplitude {message}"], []
            vanished = []
            if not len(ts):
                why = message
            elif status == "completed":
                vanished.append(float(np.max(ts)))
                why = f"folds back at amplitude {float(np.max(ts)):.4g}: it meets another EP there and vanishes"
            else:
                why = f"stops at amplitude {float(ts[-1]):.4g} ({message})"
            return None, [f"predicted EP {index}: its continuation in amplitude {why}"], vanished
        t0 /= 10
    return None, [f"predicted EP {index}: Newton failed even at amplitude 1e-5"], []


def _parent_index(ctx: _Context, dps: list[DiabolicalPoint], ep: ExceptionalPoint) -> int | None:
    """The index of the complex DP that ``ep``, continued back to small amplitude, unfolds from (None: none)."""
    t0 = ctx.start_amplitude
    points, ts, status, _ = follow_ep(
        ctx.family, ep, ctx.path, ctx.rate, (1.0, t0), _VERIFY, gap_stop=0.0, last_only=True
    )
    if status != "completed" or not len(ts) or abs(ts[-1] - t0) > 1e-12:
        return None
    end = points[-1]
    best, best_d = None, np.inf
    for j, dp in enumerate(dps):
        for i in range(len(dp.predictions)):
            if dp.kind == "real":
                continue
            pred = _predicted_at(ctx, dp, i, t0)
            offset = sum(abs(pred[k] - dp.params[k]) for k in ctx.plane) + abs(pred["lambda"] - dp.eigenvalue)
            d = sum(abs(end.params[k] - pred[k]) for k in ctx.plane) + abs(end.eigenvalue - pred["lambda"])
            if d <= 0.25 * offset and d < best_d:
                best, best_d = j, d
    return best


def _dp_ahead(ctx: _Context, dps: list[DiabolicalPoint], verify: bool, j: int) -> dict:
    """The work of DP ``j`` that needs no other DP's results, keyed as :func:`find_eps` looks it up: Newton from
    each prediction's start (and the starts), its parent, and the homotopy where Newton fails or finds another
    DP's EP; a real DP's curves (on this copy of the DP). A computation that raises is left out: :func:`find_eps`
    repeats it in order."""
    dp = dps[j]
    out: dict[tuple, Any] = {}
    if dp.kind == "real":
        try:
            _real_dp_eps(ctx.family, dp, ctx.plane, ctx.path(1.0), _SETTINGS)
        except Exception:
            return {}
        return {("real", j): dp}
    for i in range(len(dp.predictions)):
        try:
            ep = out["newton", j, i] = locate_ep(ctx.family, _starts(ctx, dp)[i], ctx.plane, ctx.path(1.0))
            parent: int | None = j
            if ep.success and verify:
                parent = out["parent", j, i] = _parent_index(ctx, dps, ep)
            if not ep.success or parent != j:
                out["homotopy", j, i] = _homotopy(ctx, dp, i)
        except Exception:
            continue
    if dp.starts:
        out["starts", j] = dp.starts
    return out


def _ahead(ctx: _Context, dps: list[DiabolicalPoint], verify: bool, executor) -> dict:
    """:func:`_dp_ahead` for every DP with work, on ``executor``, merged."""
    jobs = [j for j, dp in enumerate(dps) if dp.kind == "real" or dp.predictions]
    done: dict = {}
    if len(jobs):
        for part in run_tasks(
            _dp_ahead, (ctx, dps, verify), {}, [{"j": j} for j in jobs], executor=executor, desc="DPs", progress=False
        ):
            done.update(part)
    return done


def _diabolical_points(family: Family, diagram, plane, base_values, span, frequencies) -> list[DiabolicalPoint]:
    """The DPs of the base diagram in the window: its crossings, and double eigenvalues on the window's
    edges that no crossing reports (two branches starting or ending together)."""
    a, b = span
    f0, f1 = frequencies
    tol = 1e-9 * max(1.0, abs(a), abs(b))
    lam_scale = max([1.0] + [float(np.max(np.abs(br.eigenvalue))) for br in diagram.branches if len(br.p)])
    ftol = 1e-9 * lam_scale
    dps: list[DiabolicalPoint] = []

    def add(p, lam, branches, krein, signature):
        if not (a - tol <= p <= b + tol) or not (f0 - ftol <= lam.imag <= f1 + ftol):
            return
        for dp in dps:
            if abs(dp.params[plane[0]] - p) <= tol and abs(dp.eigenvalue - lam) <= 1e-7 * lam_scale:
                return
        dps.append(
            DiabolicalPoint({**base_values, plane[0]: float(p)}, complex(lam), tuple(branches), tuple(krein), signature)
        )

    for cr in diagram.crossings:
        if cr.kind == "crossing":
            add(cr.p, cr.eigenvalue, cr.branches, cr.krein, cr.signature)
    for edge in (a, b):  # two branches that meet exactly on an edge (a crossing at the start or the end)
        ends = []
        for i, br in enumerate(diagram.branches):
            if len(br.p) and min(abs(br.p[0] - edge), abs(br.p[-1] - edge)) <= tol:
                k = 0 if abs(br.p[0] - edge) <= abs(br.p[-1] - edge) else -1
                ends.append((i, complex(br.eigenvalue[k]), br.krein[k]))
        for x, (i, li, ki) in enumerate(ends):
            for j, lj, kj in ends[x + 1 :]:
                if abs(li - lj) <= ftol:
                    signature = None if ki is None or kj is None else ("definite" if ki == kj else "mixed")
                    add(edge, (li + lj) / 2, (i, j), (ki, kj), signature)
    return sorted(dps, key=lambda d: (d.params[plane[0]], d.eigenvalue.imag, d.eigenvalue.real))


def _real_dp_eps(family: Family, dp: DiabolicalPoint, plane, values, settings) -> list[ExceptionalPoint]:
    """The real EPs :func:`find_eps` returns for a real DP (see its docstring): for each real-EP curve,
    where it crosses the base line ``plane[1] = y0`` or, failing that, where it turns back in ``plane[1]``."""
    uf = dp.unfolding
    assert uf is not None  # (a real DP's curves are followed from its unfolding)
    offsets = {k: v for k, v in values.items() if k not in plane}
    Ms = {k: -np.linalg.solve(uf.Q, uf.R[k]) for k in uf.R}
    curves = "its EPs form curves of real EPs (a real discriminant), not isolated points"
    dp.note = f"a real double eigenvalue of a real family: {curves}"
    if np.abs(Ms[plane[1]]).max() == 0:
        dp.status = "no_ep_predicted"
        dp._add_note(f"{plane[1]} does not move the two eigenvalues at first order: no curve to follow")
        return []
    search = _RealCurves(family, dp, plane, values, settings, offsets, Ms)
    for side, line in search.lines:
        for pred in search.predictions(side, line):
            search.follow(side, line, pred)
    search.conclude()
    return list(dp.eps)


class _RealCurves:
    """The real-EP curves of a real DP (:func:`_real_dp_eps`), each followed from a first-order prediction on
    a line ``plane[1] = const`` near the base line, and what they lead to."""

    def __init__(self, family: Family, dp: DiabolicalPoint, plane, values, settings, offsets, Ms) -> None:
        uf = dp.unfolding
        assert uf is not None
        self.family, self.dp, self.plane, self.values, self.uf, self.offsets = family, dp, plane, values, uf, offsets
        x, y = plane
        self.y0 = y0 = dp.params[y]
        self.shift = sum((Ms[k] * (v - uf.params[k]) for k, v in offsets.items()), np.zeros((2, 2), complex))
        self.size_x, self.size_y = np.abs(Ms[x]).max(), np.abs(Ms[y]).max()
        L0, L1 = family.matrix(dp.eigenvalue, dp.params), family.dlam(dp.eigenvalue, dp.params)
        lam_scale = (
            max(float(np.abs(L0).sum(axis=0).max()) / max(float(np.abs(L1).sum(axis=0).max()), 1e-300), 1e-300)
            if not sp.issparse(L0)
            else 1.0
        )
        shift_size = np.abs(self.shift).max()
        self.h = h = float(shift_size) / self.size_y if shift_size > 0 else 1e-2 * lam_scale / self.size_y
        self.lines = [(0, y0), (1, y0 + h), (-1, y0 - h), (1, y0 + h / 2), (-1, y0 - h / 2)]
        self.tol = 1e-7 * (abs(y0) + h + abs(dp.params[x]) + h)
        self.gap_stop = 1e-3 * h * self.size_y / max(1.0, abs(dp.eigenvalue))  # the gap ~ size_y * distance to a DP
        self.curve_settings = settings.updated(ds=h / 20, ds_min=1e-9 * h, ds_max=h / 4, max_steps=400)
        self.lam_mid = float(np.real(dp.eigenvalue + np.trace(self.shift) / 2))
        self.out: list[ExceptionalPoint] = []
        self.failures: list[str] = []
        self.failed_at: list[tuple] = []  # (line, plane[0]) of a failed Newton from a prediction, (None, None) else
        self.persisting: list[tuple[dict, float]] = []
        self.traced: list[tuple[np.ndarray, np.ndarray]] = []

    def new(self, ep) -> bool:
        x, y = self.plane
        return not any(abs(ep.params[x] - e.params[x]) + abs(ep.params[y] - e.params[y]) <= self.tol for e in self.out)

    def predictions(self, side: int, line: float) -> list[dict]:
        """First order's real EPs on the line; on the base line, where there are none, Newton's starts at the DP
        and on either side of it."""
        x, y = self.plane
        preds = self.uf.real_exceptional_points(self.plane, self.values, line)
        if side == 0 and not preds and self.size_x > 0:
            # first order is tangent to the base line at the DP (the rotor's critical speeds: the lines c5
            # cross there) or misses it: whether real EPs lie on it is decided at second order; Newton from the
            # DP and from either side of it, by the change of plane[0] as strong as h in plane[1]
            dx = self.h * self.size_y / self.size_x
            preds = [
                {x: self.dp.params[x] + k * dx, y: self.y0, "lambda": self.lam_mid, "probe": True}
                for k in (0.0, -1.0, 1.0)
            ]
        return preds

    def follow(self, side: int, line: float, pred: dict) -> None:
        """Newton from ``pred`` on its line; off the base line, the curve through the EP followed to it."""
        x, y = self.plane
        probe = pred.pop("probe", False)
        if not probe:
            self.dp.predictions.append(pred)
        try:
            ep = locate_ep(self.family, {x: pred[x], "lambda": pred["lambda"]}, (x,), {**self.offsets, y: line})
        except InvalidInputError as exc:  # the family is not real at the perturbation
            self.failures.append(str(exc))
            return
        if not ep.success:
            if not probe:
                self.failures.append(
                    f"Newton from the predicted real EP at {y} = {line:.6g}, {x} = {pred[x]:.6g}: {ep.message}"
                )
                self.failed_at.append((line, pred[x]))
            return
        if side == 0:
            ep.found_by = "newton"
            if self.new(ep):
                self.out.append(ep)
            return
        if any(
            np.min(np.abs(xs - ep.params[x]) + np.abs(ys - ep.params[y])) <= 1e-6 * self.h for xs, ys in self.traced
        ):
            return  # on a curve followed already
        self._along(ep, line)

    def _along(self, ep: ExceptionalPoint, line: float) -> None:
        """The curve through ``ep`` towards the base line: the EP where it crosses it, or where it turns back."""
        x, y = self.plane
        y0, offsets = self.y0, self.offsets
        folds: list = []
        points, ts, status, message = follow_ep(
            self.family,
            ep,
            lambda t: {**offsets, y: t},
            {y: 1.0},
            (line, y0),
            self.curve_settings,
            gap_stop=self.gap_stop,
            folds=folds,
        )
        if len(points):
            self.traced.append((np.array([q.params[x] for q in points]), np.array([q.params[y] for q in points])))
        if status == "dp" and not folds:  # the curve runs into a DP of the perturbed family, not an EP
            end = points[-1] if points else ep
            self.persisting.append((end.params, float(np.real(end.eigenvalue))))
        elif folds:  # the curve turns back before the base line: its extremum in plane[1]
            ep_turn = folds[0][1]
            ep_turn.found_by = "fold"
            if ep_turn.success and self.new(ep_turn):
                self.out.append(ep_turn)
        elif len(ts) and abs(ts[-1] - y0) <= 1e-12 * max(1.0, abs(y0)) + 1e-9 * self.h:
            guess = {x: points[-1].params[x], "lambda": points[-1].eigenvalue.real}
            ep_line = locate_ep(self.family, guess, (x,), {**offsets, y: y0})
            if ep_line.success:
                ep_line.found_by = "newton"
                if self.new(ep_line):
                    self.out.append(ep_line)
            else:
                self.failures.append(
                    f"the curve through {y} = {line:.6g} reaches {y} = {y0:.6g} but Newton fails there"
                )
                self.failed_at.append((None, None))
        else:
            self.failures.append(
                f"the curve through {y} = {line:.6g}, {x} = {ep.params[x]:.6g} was lost ({status}: {message})"
            )
            self.failed_at.append((None, None))

    def conclude(self) -> None:
        """The DP's EPs, notes and status."""
        dp, (x, y), y0 = self.dp, self.plane, self.y0
        for ep in self.out:
            ep.parent = dp
        dp.eps = sorted(self.out, key=lambda e: (e.params[y], e.params[x]))
        if dp.eps:
            kinds = ", ".join(
                f"{x} = {e.params[x]:.8g}, {y} = {e.params[y]:.8g} "
                f"({'turning point' if e.found_by == 'fold' else 'on the base line'})"
                for e in dp.eps
            )
            dp._add_note(f"returned: the real EPs where each curve crosses {y} = {y0:g} or turns back in {y}: {kinds}")
        if self.persisting:
            self._persisting()
        if not dp.predictions:
            dp.status = "no_ep_predicted"
            dp._add_note(
                f"first order predicts no real-EP curve crossing {y} = {y0:g} or {y0:g} +- {self.h:.3g}: no EP near it"
            )
        elif self.failures and not dp.eps:
            dp.status = "not_found"
            dp._add_note("; ".join(self.failures))
        elif self.failures:
            dp._add_note("also: " + "; ".join(self.failures))

    def _persisting(self) -> None:
        """Curves that ran into a DP of the perturbed family: located, and what that means for the DP."""
        dp, (x, y), y0, h, shift, failures = self.dp, self.plane, self.y0, self.h, self.shift, self.failures
        end, lam_end = self.persisting[0]
        split = shift - np.trace(shift) / 2 * np.eye(2)
        how = (
            f" (at first order it only shifts the double eigenvalue, by {np.real(np.trace(shift)) / 2:.6g}, and "
            "leaves it double)"
            if np.abs(split).max() <= 1e-10 * max(np.abs(shift).max(), 1e-300)
            else ""
        )
        located = _locate_dp(self.family, {**end}, lam_end, self.plane)
        if located is None:
            dp._add_note(
                f"the real-EP curves run into a DP of the perturbed family near {x} = {end[x]:.6g}, {y} = "
                f"{end[y]:.6g}: the fixed perturbation does not split this DP{how}, its curves meet there "
                "(a DP, not an EP)"
            )
            if not dp.eps and not failures:
                dp.status = "no_ep_predicted"
            return
        where, lam_dp, _ = located
        dp.perturbed_dp = {x: where[x], y: where[y], "lambda": lam_dp}
        text = (
            f"the real-EP curves run into a DP of the perturbed family at {x} = {where[x]:.10g}, {y} = "
            f"{where[y]:.6g}, lambda = {lam_dp:.10g}: the fixed perturbation does not split this DP{how}, "
            "its curves cross there (a DP, not an EP)"
        )
        if abs(where[y] - y0) <= 1e-9 * (abs(y0) + h):
            # the curves cross the base line at the perturbed DP itself: a Newton from a prediction on the base
            # line as close to it as first order can tell (dx) started at a DP, where no EP is to be found
            dx = h * self.size_y / self.size_x if self.size_x > 0 else h
            keep = [
                i
                for i, (line, px) in enumerate(self.failed_at)
                if not (line is not None and line == y0 and abs(px - where[x]) <= dx)
            ]
            failures[:] = [failures[i] for i in keep]
            text += f", on the base line {y} = {y0:g}"
            if not dp.eps and not failures:
                dp.status = "no_ep_predicted"
                text += (
                    f": no curve crosses {y} = {y0:g} near this DP elsewhere or turns back in {y}, so no real "
                    "EP unfolds from it"
                )
        elif not dp.eps and not failures:
            dp.status = "not_found"
            text += (
                f", off the base line {y} = {y0:g}: the curves through it cross {y} = {y0:g} on its other "
                "side, but no real EP was found there"
            )
        dp._add_note(text)


def _polish(family: Family, point: ExceptionalPoint, plane, values) -> ExceptionalPoint:
    """Newton at full amplitude from the end of a homotopy (its iterations and residual history)."""
    start = {**values, **{k: point.params[k] for k in plane}}
    return refine_ep(family, start, plane, point.eigenvector, point.generalized_eigenvector, point.eigenvalue, False)


def _locate_dp(family: Family, values: Mapping[str, float], lam: float, plane, tol: float = 1e-12, max_iter: int = 30):
    """A real DP of the family near ``(values, lam)``: a real ``lam`` and ``plane`` values where ``L(lam)`` has a
    two-dimensional null space. Returns ``(params, lam, gap)`` (the relative second singular value) or None when
    Gauss-Newton does not converge.

    Method: the bordered matrix ``[[L, B], [C^T, 0]]`` (``B``, ``C`` the left and right singular vectors of the
    two smallest singular values at the start) is regular near the DP, and its solution block ``S`` (2 x 2,
    ``L V + B S = 0``, ``C^T V = I``) vanishes exactly where ``rank L = n - 2`` (Govaerts, *Numerical Methods
    for Bifurcations of Dynamical Equilibria*, 2000, ch. 3); ``dS = -W^T L' V`` with ``W`` from the transposed
    system. Four complex (eight real) equations in three real unknowns (``plane`` and ``lam``): overdetermined
    but consistent where a DP persists (a structured family), so Gauss-Newton converges quadratically; where no
    DP exists it stalls and None is returned.
    """
    x, y = plane
    z = np.array([float(values[x]), float(values[y]), float(np.real(lam))])

    def at(z):
        return {**values, x: float(z[0]), y: float(z[1])}

    def dense(A):
        return np.asarray(A.toarray() if sp.issparse(A) else A, dtype=complex)

    L = dense(family.matrix(z[2], at(z)))
    n = L.shape[0]
    if n < 2:
        return None
    uu, _, vh = np.linalg.svd(L)
    B, C = uu[:, -2:], vh[-2:].conj().T
    scale = max(np.linalg.norm(dense(family.dlam(z[2], at(z))) @ C, 2) * max(1.0, abs(z[2])), 1e-300)
    for _ in range(max_iter):
        v = at(z)
        L = dense(family.matrix(z[2], v))
        big = np.block([[L, B], [C.T, np.zeros((2, 2))]])
        try:
            sol = np.linalg.solve(big, np.vstack([np.zeros((n, 2)), np.eye(2)]))
            solT = np.linalg.solve(big.T, np.vstack([np.zeros((n, 2)), np.eye(2)]))
        except np.linalg.LinAlgError:
            return None
        V, S, W = sol[:n], sol[n:], solT[:n]
        derivs = [dense(family.dparam(x, z[2], v)), dense(family.dparam(y, z[2], v)), dense(family.dlam(z[2], v))]
        J = np.column_stack([(-W.T @ D @ V).ravel() for D in derivs])
        J, r = np.vstack([J.real, J.imag]), np.r_[S.ravel().real, S.ravel().imag]
        step = np.linalg.lstsq(J, -r, rcond=None)[0]
        z = z + step
        if np.abs(step).max() <= tol * (1.0 + np.abs(z).max()):
            break
    else:
        return None
    v = at(z)
    L = dense(family.matrix(z[2], v))
    s = np.linalg.svd(L, compute_uv=False)
    gap = float(s[-2]) / scale
    if not np.isfinite(gap) or gap > 1e-8:
        return None
    return {**v}, float(z[2]), gap
