"""Pseudo-arclength continuation of ``F(x, p) = 0``: the engine, as an iterator and as a function."""

from __future__ import annotations

import logging
import math
import numbers
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.optimize as so
from tqdm.auto import tqdm

from .branch import Branch, SpecialPoint
from .checks import real_number
from .corrector import Corrector, Point, StepFailure
from .derivatives import Derivatives
from .errors import InvalidInputError, PathfollowError, PathfollowWarning, SingularStartError
from .linalg import bordered, null_vector
from .progress import progress_bar
from .settings import ContinuationSettings
from .stability import hopf_sign, locate_hopf, unstable_count
from .system import System

__all__ = ["Event", "Continuation", "continuation", "switch_branch", "other_branch_start"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Event:
    """A user event ``fun(x, p) = 0`` located along the branch.

    Parameters
    ----------
    fun : callable
        ``fun(x, p) -> float``; every sign change along the branch is an event.
    name : str
        Kind recorded on the special point (default: the function's name).
    terminal : bool
        Stop the continuation at the first occurrence (default False).

    Examples
    --------
    >>> import pathfollow as pf
    >>> half = pf.Event(lambda x, p: x[0] - 0.5, name="x = 1/2")
    >>> br = pf.continuation(lambda x, p: x**2 - p, [1.0], 1.0, (0.1, 2.0), events=[half], direction=-1)
    >>> point = br.points("x = 1/2")[0]              # x = sqrt(p) = 1/2 at p = 1/4
    >>> point.status, round(point.p, 10)
    ('located', 0.25)
    """

    fun: Callable[[np.ndarray, float], float]
    name: str = ""
    terminal: bool = False

    def __post_init__(self) -> None:
        if not callable(self.fun):
            raise InvalidInputError(f"an event must be callable g(x, p) -> float, got {self.fun!r}")
        if not self.name:
            object.__setattr__(self, "name", getattr(self.fun, "__name__", "event"))


@dataclass(frozen=True)
class _Origin:
    """What a branch was computed from, so that :func:`switch_branch` can go on from it."""

    system: System
    p_span: tuple[float, float] | None  # None: a branch read from a file, F given to switch_branch
    settings: ContinuationSettings
    events: tuple[Event, ...] = field(default=())
    weights: np.ndarray | None = None


class Continuation:
    """Pseudo-arclength continuation of ``F(x, p) = 0`` from ``(x0, p0)``, one step per iteration.

    Iterating advances one accepted step at a time and yields the run itself (its
    :attr:`p`, :attr:`x`, :attr:`ds`, :attr:`status`); :attr:`branch` builds the
    :class:`~pathfollow.Branch` computed so far and :meth:`run` goes to the end. The
    arguments are those of :func:`continuation`; ``tangent`` fixes the first tangent
    ``(dx, dp)`` instead of computing it, ``system`` reuses an existing :class:`System`, and
    ``step_check(X_old, X_new) -> reason or None`` rejects (and halves) steps it objects to,
    ``weights`` replaces the ``theta`` arclength norm by ``sum(weights * X^2)``, and
    ``update(run) -> x or None``, called after every accepted step, may re-state the equations
    there (a new normalisation vector, say: BifurcationKit's ``update!``) and return the point ``x``
    in them: its tangent and factorisation are then recomputed, and the secant predictor restarts
    (``F`` and ``jac`` must read what ``update`` changes when called: pass ``jac``, a traced one is fixed).

    Examples
    --------
    >>> import pathfollow as pf
    >>> run = pf.Continuation(lambda x, p: x - p**2, [0.0], 0.0, (0.0, 1.0), ds=0.1)
    >>> for step in run:                               # one accepted step per iteration
    ...     if step.p > 0.5:
    ...         break
    >>> bool(0.5 < run.p < 1), run.status
    (True, 'running')
    >>> br = run.run()                                 # on to the end of the span
    >>> print(br.status, round(br.p[-1], 12), round(br.x[-1, 0], 12))
    completed 1.0 1.0
    """

    def __init__(
        self,
        F: Callable[[np.ndarray, float], np.ndarray],
        x0,
        p0: float,
        p_span: tuple[float, float],
        *,
        jac=None,
        jac_sparsity=None,
        events: Sequence[Event | Callable] = (),
        callback: Callable[[Continuation], Any] | None = None,
        settings: ContinuationSettings | None = None,
        tangent: np.ndarray | None = None,
        system: System | None = None,
        step_check: Callable[[np.ndarray, np.ndarray], str | None] | None = None,
        weights: np.ndarray | None = None,
        update: Callable[[Continuation], np.ndarray | None] | None = None,
        **changes: Any,
    ) -> None:
        self.step_check, self.update = step_check, update
        self.settings = (settings or ContinuationSettings()).updated(**changes)
        if not callable(F):
            raise InvalidInputError(f"F must be a callable F(x, p) -> residuals, got {type(F).__name__}")
        x0 = _real_vector(x0, "x0")
        if x0.ndim != 1 or x0.size == 0:
            raise InvalidInputError(f"x0 must be a non-empty 1-D array, got shape {x0.shape}")
        if not np.all(np.isfinite(x0)):
            raise InvalidInputError(f"x0 contains NaN or inf at index {int(np.flatnonzero(~np.isfinite(x0))[0])}")
        self.p_span = _checked_span(p_span, p0)
        self.events = tuple(e if isinstance(e, Event) else Event(e) for e in events)
        self.callback = callback
        self.system = system or System(F, x0.size, jac=jac, jac_sparsity=jac_sparsity, x_check=x0, p_check=float(p0))
        if self.system.n != x0.size:
            raise InvalidInputError(f"x0 has {x0.size} entries but the system has {self.system.n} unknowns")
        self.corrector = Corrector(self.system, self.settings, [_checked_event(e) for e in self.events], weights)
        self.status, self.message = "running", ""
        self.n_steps = self.n_rejected = 0
        self._points: list[Point] = []
        self._special: list[SpecialPoint] = []
        self._start = self._first_point(x0, float(p0), tangent)
        self._points.append(self._start)
        self.ds = self.settings.ds
        self._previous: Point | None = None
        self._bar: tqdm | None = None
        self._derivatives: Derivatives | None = None  # (second derivatives of F, for Hopf points)

    # ----------------------------------------------------------------- start
    def _first_point(self, x0: np.ndarray, p0: float, tangent: np.ndarray | None) -> Point:
        X0 = np.r_[x0, p0]
        try:
            r0 = self.system.residual(x0, p0)
        except InvalidInputError:
            raise
        except Exception as exc:
            raise InvalidInputError(f"F raised {exc!r} at the starting point; F must be defined at (x0, p0)") from exc
        if not np.all(np.isfinite(r0)):
            raise InvalidInputError("F(x0, p0) contains NaN or inf; start from a point where F is finite")
        for g in self.corrector.events:
            try:
                g(x0, p0)
            except EventError as exc:
                raise InvalidInputError(
                    f"{exc} at the start (x0, p0 = {p0:.12g}); an event must be a finite real number there"
                ) from exc
        iterations = 0
        if np.max(np.abs(r0)) > self.settings.newton_tol:
            try:
                X0, iterations, _ = self.corrector.newton_at_p(X0[:-1], p0)
            except StepFailure as exc:
                raise InvalidInputError(
                    f"x0 is not close enough to a solution of F(x, p0) = 0 (max|F| = {np.max(np.abs(r0)):.3g}); "
                    f"Newton at fixed p0 failed: {exc}. Pass a better x0."
                ) from exc
        if tangent is None:
            t = self._initial_tangent(X0)
        else:
            t = np.asarray(tangent, dtype=float)
            if t.shape != X0.shape:
                raise InvalidInputError(f"tangent must have {X0.size} entries (dx, dp), got shape {t.shape}")
        try:
            return self.corrector.point(X0, t / self.corrector.norm(t), iterations)
        except StepFailure as exc:
            raise SingularStartError(f"the tangent at the start could not be computed: {exc}") from exc

    def _initial_tangent(self, X: np.ndarray) -> np.ndarray:
        """Null vector of ``[F_x F_p]``, oriented by ``settings.direction``."""
        n = self.system.n
        try:
            Fx, Fp = self.corrector.jacobian(X)
        except StepFailure as exc:
            raise InvalidInputError(f"{exc} (the start); start where F is differentiable") from exc
        e_last = np.r_[np.zeros(n), 1.0]
        size = float(abs(bordered(Fx, Fp, e_last)).max())  # the border row as large as the matrix's entries:
        for border in (e_last, np.r_[np.cos(np.arange(1, n + 1)) / n, 1.0]):  # (else F's units would set rcond)
            border = size * border
            lu = self.corrector.factor(Fx, Fp, border, full=True)
            if lu.rcond(bordered(Fx, Fp, border)) > 1e-13:
                t = lu.solve(e_last)
                break
        else:
            raise SingularStartError(
                "the start is a singular point: [F_x F_p] has rank < n there (a branch point?), so the "
                "tangent is not unique. Start a little away from it, or use switch_branch from a located point."
            )
        t = t / self.corrector.norm(t)
        return _oriented(t, self.settings.direction)

    # ----------------------------------------------------------------- stepping
    def __iter__(self) -> Iterator[Continuation]:
        return self

    def __next__(self) -> Continuation:
        if self.status != "running":
            self._close_bar()
            raise StopIteration
        try:
            self._step()
        except Exception as exc:  # keep everything computed; say why it ended
            log.debug("continuation failed", exc_info=True)
            self._finish("failed", f"{type(exc).__name__}: {exc} (last point at p = {self.p:.12g})")
        if self.status == "running" and self.update is not None:
            self._refresh()
        if self.status == "running" and self.callback is not None and self.callback(self):
            self._finish("callback", "stopped by the callback")
        if self.status == "running" and self.n_steps >= self.settings.max_steps:
            self._finish("max_steps", f"the step budget max_steps={self.settings.max_steps} is spent")
        self._update_bar()
        return self

    def run(self) -> Branch:
        """Continue to the end and return the branch."""
        for _ in self:
            pass
        return self.branch

    def _step(self) -> None:
        cfg, corr = self.settings, self.corrector
        A = self._points[-1]
        while True:
            ds = self.ds
            if cfg.predictor == "secant" and self._previous is not None:
                d = (A.X - self._previous.X) / corr.norm(A.X - self._previous.X)
            else:
                d = A.t
            row = corr.weights * d
            try:
                X, iterations, residual = corr.newton(A.X + ds * d, row, row @ A.X + ds, chord=A)
                if corr.norm(X - A.X - ds * d) > cfg.max_correction * ds:
                    raise StepFailure(f"the corrector moved more than max_correction={cfg.max_correction} * ds")
                B = corr.point(X, A.t, iterations, residual)
                reason = self._rejection(A, B)
                if reason is None:
                    B.s, B.ds = A.s + ds, ds
                    reason = self._accept(A, B, d, ds, retry=ds / 2 >= cfg.ds_min)
            except StepFailure as exc:
                reason = str(exc)
            if reason is None:
                break
            self.n_rejected += 1
            self.ds = ds / 2
            log.debug("step rejected (%s); ds -> %.3g", reason, self.ds)
            if self.ds < cfg.ds_min:
                self._finish("failed", f"step size fell below ds_min={cfg.ds_min:g} at p = {A.p:.12g}: {reason}")
                return
        self.n_steps += 1
        A.lu = None  # only the newest point's factorisation is reused
        if iterations < cfg.newton_target:
            factor = cfg.max_growth
        elif iterations == cfg.newton_target:
            factor = math.sqrt(cfg.max_growth)
        else:
            factor = max(0.5, cfg.newton_target / iterations)
        self.ds = min(cfg.ds_max, max(cfg.ds_min, ds * factor))

    def _refresh(self) -> None:
        """The newest point in the equations as ``update`` re-states them (if it does): the stale
        factorisation is dropped with the old point, the tangent recomputed oriented as before."""
        x = self.update(self) if self.update is not None else None
        if x is None:
            return
        A = self._points[-1]
        try:
            B = self.corrector.point(np.r_[np.asarray(x, dtype=float), A.p], A.t, A.iterations)
        except StepFailure as exc:
            self._finish("failed", f"the updated equations are singular at p = {A.p:.12g}: {exc}")
            return
        B.s, B.ds = A.s, A.ds
        self._points[-1], self._previous = B, None

    def _rejection(self, A: Point, B: Point) -> str | None:
        """Why the step from A to B must be retried smaller, or None to accept it."""
        cfg = self.settings
        if math.acos(min(1.0, max(-1.0, self.corrector.dot(A.t, B.t)))) > cfg.max_angle:
            return f"the tangent turned by more than max_angle={cfg.max_angle}"
        if self.step_check is not None:
            reason = self.step_check(A.X, B.X)
            if reason:
                return reason
        singular = [k for k in self._sign_changes(A, B) if k in ("fold", "branch_point", "hopf")]
        if len(singular) > 1 and self.ds / 2 >= cfg.ds_min:
            return "two singularities in one step"
        return None

    def _tests(self, P: Point, reference: Point) -> dict[str, float]:
        """Test-function values at P; the branch-point test is scaled by ``reference``'s determinant."""
        values: dict[str, float] = {}
        if self.settings.detect_folds:
            values["fold"] = float(P.t[-1])
        if self.settings.detect_branch_points:
            values["branch_point"] = P.det_sign * math.exp(min(700.0, P.det_log - reference.det_log))
        if self.settings.stability:
            values["hopf"] = hopf_sign(_spectrum(P))
        for i, value in enumerate(P.events):
            values[f"event:{i}"] = float(value)
        values["closure"] = self.corrector.dot(self._start.t, P.X - self._start.X)
        return values

    def _sign_changes(self, A: Point, B: Point) -> list[str]:
        a, b = self._tests(A, A), self._tests(B, A)
        changes = [k for k in a if k != "closure" and a[k] * b[k] < 0]
        if "hopf" in changes and abs(unstable_count(_spectrum(B)) - unstable_count(_spectrum(A))) != 2:
            changes.remove("hopf")  # a complex pair turned real (an EP) off the axis: no Hopf point
        if len(self._points) > 1 and a["closure"] < 0 <= b["closure"]:
            changes.append("closure")
        return changes

    def _accept(self, A: Point, B: Point, d: np.ndarray, ds: float, retry: bool = False) -> str | None:
        """Take the step to B, locating what it brackets; with ``retry``, a failed location
        rejects the step instead (returns why), so a smaller step brackets it more tightly."""
        cfg = self.settings
        lo, hi = self.p_span
        found = [self._locate(A, B, d, ds, key) for key in self._sign_changes(A, B)]
        failed = [key for _, key, P in found if P is None]
        if failed and retry:
            return f"could not locate the {failed[0]} in the step"
        if not lo <= B.p <= hi:
            found.append(self._locate(A, B, d, ds, "end", bound=hi if B.p > hi else lo))
        found.sort(key=lambda item: item[0])
        B_appended = False
        for sigma, key, P in found:
            if key == "closure":
                start = self._start.X
                if P is not None and self.corrector.norm(P.X - start) <= cfg.close_tol * (
                    1 + self.corrector.norm(start)
                ):
                    P.s, P.ds = A.s + sigma, sigma
                    self._points.append(P)
                    self._finish("closed", f"the branch closed on itself after arclength {P.s:.6g}")
                    return None
                continue
            if key == "end":
                P = self._on_bound(P, hi if B.p > hi else lo)
                P.s, P.ds = A.s + sigma, sigma
                self._points.append(P)
                self._finish("completed", f"reached the end of p_span at p = {P.p:.12g}")
                return None
            event = self.events[int(key[6:])] if key.startswith("event:") else None
            kind = event.name if event else key
            if P is None:  # location failed: the step's end stands in for the point it brackets
                point = B
                if not B_appended:
                    self._points.append(B)
                    B_appended = True
            else:
                point, point.s, point.ds = P, A.s + sigma, 0.0
                self._points.append(point)
            status = "located" if P is not None else "bracketed"
            self._special.append(
                SpecialPoint(
                    kind,
                    point.p,
                    point.X[:-1].copy(),
                    len(self._points) - 1,
                    status,
                    (A.p, B.p),
                    point.t.copy(),
                    dict(P.data) if P is not None else {},
                )
            )
            log.info("%s at p = %.12g (%s)", kind, point.p, status)
            if key in cfg.stop_at or (event is not None and event.terminal):
                self._finish("stopped", f"stopped at the {kind} at p = {point.p:.12g}")
                return None
        self._previous = A
        if not B_appended:
            self._points.append(B)
        return None

    def _on_bound(self, P: Point, bound: float) -> Point:
        """P moved onto ``p = bound`` exactly (it is there to the location tolerance already, or is)."""
        try:
            return self._onto_bound(P, bound)
        except StepFailure:
            return P

    def _onto_bound(self, P: Point, bound: float) -> Point:
        """P corrected by Newton at ``p = bound`` (StepFailure if that fails)."""
        if P.p == bound:
            return P
        X, iterations, residual = self.corrector.newton_at_p(P.X[:-1], bound)
        X[-1] = bound
        return self.corrector.point(X, P.t, P.iterations + iterations, residual, events=False)

    def _locate(self, A: Point, B: Point, d: np.ndarray, ds: float, key: str, bound: float = 0.0):
        """Locate the zero of one test function between A (sigma = 0) and B (sigma = ds).

        Points in between solve ``F = 0, <d, X - X_A>_w = sigma``, each Newton started from
        the nearest point already computed. Returns ``(sigma, key, point)``, with ``point``
        None if the location failed.
        """
        corr = self.corrector
        row = corr.weights * d
        if key == "hopf":
            return self._locate_hopf(A, B, row, ds)
        cache: dict[float, Point] = {0.0: A, ds: B}

        def solve(sigma: float) -> Point:
            near = min(cache, key=lambda s: abs(s - sigma))
            P = cache[near]
            guess = P.X + (sigma - near) / float(row @ P.t) * P.t
            X, iterations, residual = corr.newton(
                guess, row, row @ A.X + sigma, 3 * self.settings.max_newton, guard=False
            )
            if corr.norm(X - guess) > 2 * ds:  # converged onto another branch crossing the hyperplane
                raise StepFailure(f"the corrector left the step between p = {A.p:.12g} and {B.p:.12g}")
            return corr.point(X, P.t, iterations, residual, events=key != "end")  # (the end: no test follows)

        def point_at(sigma: float) -> Point:
            # a bisection can land exactly on the singular point; then step off it by a hair
            nudge = max(self.settings.locate_tol, 1e-14 * ds)
            for offset in (0.0, nudge, -nudge, 10 * nudge):
                if sigma in cache:
                    break
                try:
                    cache[sigma] = solve(sigma + offset)
                except StepFailure:
                    if offset == 10 * nudge:
                        raise
            return cache[sigma]

        def value(sigma: float) -> float:
            P = point_at(sigma)
            return P.p - bound if key == "end" else self._tests(P, A)[key]

        if key == "end":  # Newton at p = bound from the point at the interpolated sigma; a root search if it fails
            sigma = ds * (bound - A.p) / (B.p - A.p)
            try:
                P = point_at(sigma)
                return sigma, key, self._onto_bound(P, bound)
            except StepFailure:
                pass
        try:
            if key == "fold":  # the extremum of p: well conditioned even where the fold is singular (a real EP)
                sign = 1.0 if self._tests(A, A)["fold"] > 0 else -1.0
                xatol = max(self.settings.locate_tol, 1e-12 * ds)
                result = so.minimize_scalar(
                    lambda sg: -sign * point_at(sg).p, bounds=(0.0, ds), method="bounded", options={"xatol": xatol}
                )
                sigma = float(result.x)
            else:
                sigma = so.brentq(value, 0.0, ds, xtol=self.settings.locate_tol, maxiter=200)
            return sigma, key, point_at(sigma)
        except (StepFailure, ValueError, RuntimeError) as exc:
            if key == "end":
                raise PathfollowError(f"could not locate the end of p_span between p = {A.p} and {B.p}: {exc}") from exc
            log.warning("could not locate %s between p = %.12g and %.12g: %s", key, A.p, B.p, exc)
            return ds, key, None

    def _locate_hopf(self, A: Point, B: Point, row: np.ndarray, ds: float):
        """The Hopf point between A and B, by Newton on the minimally augmented system from the end whose
        complex pair is nearer the axis; ``(sigma, "hopf", point)`` with point None if that fails."""
        if self._derivatives is None:
            self._derivatives = Derivatives(self.system.F, self.system.n, 1)

        def nearest(P: Point) -> complex:
            lam = _spectrum(P)
            upper = lam[lam.imag > 0]
            return complex(upper[np.argmin(np.abs(upper.real))]) if upper.size else complex(np.inf)

        start = min((A, B), key=lambda P: abs(nearest(P).real))
        found = None
        if np.isfinite(nearest(start)):
            try:
                found = locate_hopf(self._derivatives, start.X[:-1], start.p, nearest(start).imag)
            except (np.linalg.LinAlgError, ArithmeticError, ValueError) as exc:
                log.warning("Hopf location failed between p = %.12g and %.12g: %s", A.p, B.p, exc)
        if found is not None:
            X = np.r_[found["x"], found["p"]]
            sigma = float(row @ (X - A.X))
            lo, hi = min(A.p, B.p), max(A.p, B.p)
            slack = 1e-9 * (hi - lo) + 1e-12 * max(1.0, abs(found["p"]))
            if -1e-9 * ds <= sigma <= ds * (1 + 1e-9) and lo - slack <= found["p"] <= hi + slack:
                try:
                    P = self.corrector.point(X, A.t, 0)
                except StepFailure:
                    return ds, "hopf", None
                P.data = {"frequency": found["frequency"], "lyapunov": found["lyapunov"]}
                return sigma, "hopf", P
        log.warning("could not locate the Hopf point between p = %.12g and %.12g", A.p, B.p)
        return ds, "hopf", None

    # ----------------------------------------------------------------- bookkeeping
    def _finish(self, status: str, message: str) -> None:
        self.status, self.message = status, message
        log.info("continuation ended (%s): %s", status, message)

    def _update_bar(self) -> None:
        if self._bar is None:
            self._bar = progress_bar(desc="continuation", unit="pt", progress=self.settings.progress)
        self._bar.update(1)
        self._bar.set_postfix(p=f"{self.p:.6g}", ds=f"{self.ds:.2g}", refresh=False)
        if self.status != "running":
            self._close_bar()

    def _close_bar(self) -> None:
        if self._bar is not None:
            self._bar.close()

    @property
    def x(self) -> np.ndarray:
        """State of the latest point."""
        return self._points[-1].X[:-1]

    @property
    def p(self) -> float:
        """Parameter of the latest point."""
        return self._points[-1].p

    @property
    def branch(self) -> Branch:
        """The branch computed so far."""
        pts = self._points
        return Branch(
            p=np.array([q.p for q in pts]),
            x=np.array([q.X[:-1] for q in pts]),
            s=np.array([q.s for q in pts]),
            ds=np.array([q.ds for q in pts]),
            newton_iterations=np.array([q.iterations for q in pts]),
            residual=np.array([q.residual for q in pts]),
            tangent=np.array([q.t for q in pts]),
            eigenvalues=_padded([_spectrum(q) for q in pts]) if self.settings.stability else None,
            special_points=list(self._special),
            status=self.status,
            message=self.message,
            stats={
                "residuals": self.system.n_residuals,
                "jacobians": self.system.n_jacobians,
                "factorizations": self.corrector.n_factorizations,
                "steps": self.n_steps,
                "rejected_steps": self.n_rejected,
                "jacobian": self.system.jacobian_kind,
            },
            origin=_Origin(self.system, self.p_span, self.settings, self.events, self.corrector.weights),
        )


def renormalised(c: np.ndarray, u: np.ndarray) -> np.ndarray | None:
    """The one refresh rule of the bordered eigenvector systems (eigenvalue branches, EP curves, branch
    cuts): a new normalisation vector ``u / (u^H u)`` once ``u`` has turned more than 60 degrees from
    ``c`` (``|c^H u| < |c| |u| / 2``), for the ``update`` hook of :class:`Continuation`; else None."""
    if abs(np.vdot(c, u)) < 0.5 * np.linalg.norm(c) * np.linalg.norm(u):
        return u / np.vdot(u, u)
    return None


def _spectrum(P: Point) -> np.ndarray:
    """P's eigenvalues (computed at every point of a run with ``stability``)."""
    assert P.eigenvalues is not None
    return P.eigenvalues


def _padded(rows: list[np.ndarray]) -> np.ndarray:
    """Rows of different lengths as one complex array, padded with NaN."""
    out = np.full((len(rows), max((len(r) for r in rows), default=0)), np.nan, complex)
    for i, r in enumerate(rows):
        out[i, : len(r)] = r
    return out


class EventError(PathfollowError):
    """An event function raised or returned something other than one finite real number."""


def _checked_event(event: Event) -> Callable[[np.ndarray, float], float]:
    """``event.fun`` returning a float; NaN, inf, a non-scalar or an exception is an :class:`EventError`.

    A NaN event value is never a sign change, so it used to hide the events it should have
    found. At the start it is an :class:`~pathfollow.InvalidInputError` (the event is wrong
    for this problem); midway it ends the branch with status "failed" and a message naming
    the event and the point, keeping every point computed before (like any failure midway).
    """

    def g(x: np.ndarray, p: float) -> float:
        try:
            value = event.fun(x, p)
        except Exception as exc:
            raise EventError(f"the event {event.name!r} raised {exc!r} at p = {p:.12g}") from exc
        return real_number(value, f"the value of the event {event.name!r} at p = {p:.12g}", EventError)

    return g


def _real_vector(value, name: str) -> np.ndarray:
    """``value`` as a 1-D float array; complex or non-numeric entries are an error naming ``name``."""
    try:
        a = np.array(value, ndmin=1)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be a 1-D array of real numbers, got {value!r:.80}") from exc
    if a.dtype.kind == "c" or (
        a.dtype == object and any(isinstance(v, (complex, np.complexfloating)) for v in a.ravel())
    ):
        raise InvalidInputError(
            f"{name} has complex entries; pathfollow continues real systems: write the real and imaginary "
            "parts as separate unknowns"
        )
    if a.dtype.kind in "USV":
        raise InvalidInputError(f"{name} must hold real numbers, got text or bytes ({value!r:.80})")
    if a.dtype.kind not in "biuf":
        try:
            a = a.astype(float)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"{name} must hold real numbers, got {a.dtype} entries ({value!r:.80})") from exc
    return a.astype(float)


def _real_number(value, name: str) -> float:
    """``value`` as a float; complex, boolean-free non-numbers and strings are an error naming ``name``."""
    if isinstance(value, (complex, np.complexfloating)) or (isinstance(value, np.ndarray) and value.dtype.kind == "c"):
        raise InvalidInputError(f"{name} must be a real number, got the complex value {value!r}")
    if isinstance(value, (str, bytes)) or not isinstance(value, (numbers.Real, np.ndarray, np.generic)):
        raise InvalidInputError(f"{name} must be a real number, got {value!r:.80} ({type(value).__name__})")
    try:
        return float(np.asarray(value, dtype=float).reshape(()))
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be a real number, got {value!r:.80}") from exc


def _oriented(t: np.ndarray, direction: int) -> np.ndarray:
    """``t`` or ``-t``: ``direction * dp > 0``, or, when ``dp`` vanishes, its largest entry signed so."""
    pivot = -1 if abs(t[-1]) > 1e-10 * np.max(np.abs(t)) else int(np.argmax(np.abs(t)))
    return t * np.sign(t[pivot]) * direction


def _checked_span(p_span, p0) -> tuple[float, float]:
    try:
        lo, hi = (_real_number(v, "p_span") for v in p_span)
    except (TypeError, ValueError) as exc:  # InvalidInputError included
        raise InvalidInputError(f"p_span must be a pair of real numbers (a, b), got {p_span!r:.80}") from exc
    p0 = _real_number(p0, "p0")
    lo, hi = min(lo, hi), max(lo, hi)
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo == hi:
        raise InvalidInputError(f"p_span must be two different finite numbers, got {p_span!r}")
    if not (math.isfinite(p0) and lo <= p0 <= hi):
        raise InvalidInputError(f"p0 = {p0!r} lies outside p_span = ({lo}, {hi}); choose p0 inside the span")
    return lo, hi


def continuation(
    F: Callable[[np.ndarray, float], np.ndarray],
    x0,
    p0: float,
    p_span: tuple[float, float],
    *,
    jac=None,
    jac_sparsity=None,
    events: Sequence[Event | Callable] = (),
    callback: Callable[[Continuation], Any] | None = None,
    settings: ContinuationSettings | None = None,
    **changes: Any,
) -> Branch:
    """Follow the solution branch of ``F(x, p) = 0`` through ``(x0, p0)`` by pseudo-arclength continuation.

    Parameters
    ----------
    F : callable
        ``F(x, p) -> residuals``, ``x`` a 1-D array of n unknowns, ``p`` a float.
    x0 : array_like
        Approximate solution at ``p0`` (corrected by Newton at fixed ``p0``).
    p0 : float
        Starting parameter, inside ``p_span``.
    p_span : (float, float)
        The branch stops where it leaves this interval (the last point lies on its end).
    jac : callable, optional
        ``jac(x, p) -> (F_x, F_p)``, ``F_x`` dense or ``scipy.sparse``; sparse matrices select
        sparse LU. Without it: CasADi's exact Jacobian if ``F`` is traceable, else central
        finite differences (sparse ones with ``jac_sparsity``).
    jac_sparsity : array or sparse matrix, optional
        Nonzero pattern of ``F_x`` for finite differences.
    events : sequence of Event or callable
        Functions ``g(x, p)`` whose zeros are located and recorded as special points.
    callback : callable, optional
        ``callback(cont)`` after every accepted step; a true return value stops the run.
    settings : ContinuationSettings, optional
        Defaults for every setting; ``**changes`` override single ones (``ds=0.05``, ...).

    Returns
    -------
    Branch
        Every point computed, the special points (folds, branch points, events) located to
        ``locate_tol`` in arclength, and ``status`` / ``message`` saying why it ended.

    Examples
    --------
    The fold of the Bratu problem ``u'' + p exp(u) = 0`` on 20 interior nodes
    (:mod:`problems.bratu`; the continuous problem's fold is at ``p = 3.5138...``):

    >>> import pathfollow as pf
    >>> from problems.bratu import bratu
    >>> problem = bratu(20)
    >>> br = pf.continuation(problem.F, problem.x0, 0.0, (0.0, 4.0), jac=problem.jac, ds=0.1, ds_max=0.5,
    ...                                       stop_at=("fold",))
    >>> fold = br.points("fold")[0]
    >>> br.status, fold.status, round(fold.p, 2)
    ('stopped', 'located', 3.51)
    """
    branch = Continuation(
        F,
        x0,
        p0,
        p_span,
        jac=jac,
        jac_sparsity=jac_sparsity,
        events=events,
        callback=callback,
        settings=settings,
        **changes,
    ).run()
    warn_if_failed(branch)
    return branch


def warn_if_failed(branch: Branch) -> None:
    """A :class:`~pathfollow.PathfollowWarning` for a failed branch, seen without logging set up."""
    if branch.status == "failed":
        warnings.warn(
            f"the continuation failed after {len(branch)} point(s): {branch.message}", PathfollowWarning, stacklevel=3
        )


def switch_branch(
    branch: Branch,
    point: SpecialPoint | int,
    p_span: tuple[float, float] | None = None,
    *,
    direction: int = 1,
    F: Callable[[np.ndarray, float], np.ndarray] | None = None,
    jac=None,
    callback: Callable[[Continuation], Any] | None = None,
    **changes: Any,
) -> Branch:
    """Follow the other branch through a simple branch point of ``branch``.

    The new branch starts on the other branch one step ``ds`` from the branch point,
    along the null direction of ``[[F_x, F_p], [w t]]`` there (``t`` the tangent of
    ``branch``), as AUTO does; ``direction=+1`` takes the side of increasing ``p`` (where the
    other branch is vertical, the side where its largest state component grows).

    Parameters
    ----------
    branch : Branch
        A branch computed by :func:`continuation` (or loaded from a file; then pass ``F``).
    point : SpecialPoint or int
        The branch point, or its index in ``branch.special_points``.
    p_span : (float, float), optional
        Span of the new branch; defaults to that of ``branch``.
    direction : {+1, -1}
        Which half of the other branch to follow.
    F, jac : optional
        The system, needed only for a branch read from a file.
    callback : callable, optional
        As in :func:`continuation`.
    **changes
        Continuation settings for the new branch (``ds``, ``max_steps``, ...).

    Raises
    ------
    PathfollowError
        When the first point found lies on ``branch`` itself (advice: a smaller ``ds``).

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> F = lambda x, p: x * (p - x**2)                 # a pitchfork at (0, 0)
    >>> trivial = pf.continuation(F, [0.0], -1.0, (-1.0, 1.0), ds=0.05)
    >>> bp = trivial.points("branch_point")[0]
    >>> upper = pf.switch_branch(trivial, bp)           # x = +sqrt(p)
    >>> upper.status, bool(np.allclose(upper.x[:, 0] ** 2, upper.p))
    ('completed', True)
    """
    if isinstance(point, (int, np.integer)) and not isinstance(point, bool):
        count = len(branch.special_points)
        if not -count <= point < count:
            listing = (
                ", ".join(f"{i}: {q.kind} at p = {q.p:.6g}" for i, q in enumerate(branch.special_points)) or "none"
            )
            raise InvalidInputError(
                f"special point index {point} is out of range: the branch has {count} special point(s) ({listing}); "
                "pass one of these indices or a SpecialPoint from branch.points('branch_point')"
            )
        point = branch.special_points[point]
    if not isinstance(point, SpecialPoint):
        raise InvalidInputError(
            f"point must be a SpecialPoint or an index into branch.special_points, got {point!r:.80}"
        )
    if point.kind != "branch_point":
        raise InvalidInputError(f"switch_branch needs a special point of kind 'branch_point', got {point.kind!r}")
    if direction not in (1, -1):
        raise InvalidInputError(f"direction must be +1 or -1, got {direction!r}")
    if F is not None:
        origin = _Origin(System(F, point.x.size, jac=jac), p_span, ContinuationSettings())
    elif branch.origin is not None:
        origin = branch.origin
    else:
        raise InvalidInputError("this branch was read from a file: pass F (and jac, if any) to switch_branch")
    span = p_span or origin.p_span
    if span is None:
        raise InvalidInputError("pass p_span for the new branch")
    settings = origin.settings.updated(direction=1, **changes)
    first = other_branch_start(
        origin.system,
        settings,
        np.r_[point.x, point.p],
        point.tangent,
        lambda phi: _oriented(phi, direction),
        weights=origin.weights,
    )
    new = Continuation(
        origin.system.F,
        first.X[:-1],
        first.p,
        span,
        system=origin.system,
        settings=settings,
        events=origin.events,
        callback=callback,
        tangent=first.t,
        weights=origin.weights,
    ).run()
    warn_if_failed(new)
    return new


def other_branch_start(
    system: System,
    settings: ContinuationSettings,
    X_bp: np.ndarray,
    tangent: np.ndarray,
    orient: Callable[[np.ndarray], np.ndarray],
    phi: np.ndarray | None = None,
    weights: np.ndarray | None = None,
) -> Point:
    """First point of the other branch through the branch point ``X_bp = (x, p)``.

    Steps ``settings.ds`` along ``phi`` (by default the null direction of
    ``[[F_x, F_p], [w t]]`` at ``X_bp``, ``t`` the known branch's tangent), oriented by
    ``orient(phi) -> +-phi``, and corrects on the hyperplane through that point orthogonal
    to the direction.
    """
    corr = Corrector(system, settings, weights=weights)
    try:
        if phi is None:
            Fx, Fp = corr.jacobian(X_bp)
            phi = null_vector(bordered(Fx, Fp, corr.weights * tangent))
        phi = phi - corr.dot(phi, tangent) * tangent
        phi = orient(phi / corr.norm(phi))
        row = corr.weights * phi
        X1, iterations, residual = corr.newton(X_bp + settings.ds * phi, row, row @ X_bp + settings.ds)
        first = corr.point(X1, phi, iterations, residual)
    except StepFailure as exc:
        raise PathfollowError(f"no point of the other branch found at ds={settings.ds}: {exc}; try another ds") from exc
    if abs(corr.dot(first.t, tangent)) > 0.99:
        raise PathfollowError(
            f"the branch switch came back to the original branch at p = {first.p:.12g}; try a smaller ds"
        )
    return first
