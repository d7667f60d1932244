"""Fold and Hopf curves in two parameters, with their codimension-two points.

A fold (or Hopf) point of the equilibria of ``x' = F(x, p, q)`` found on a branch at ``q = q0``
is continued in ``(p, q)`` by the engine's pseudo-arclength continuation of its minimally
augmented system (:mod:`pathfollow.augmented`): unknowns ``(x, p)`` (and ``omega``), the
continuation parameter ``q``; the borders are refreshed to the null vectors after every step.
Codimension-two points are zeros of test functions along the curve (MatCont's set, Govaerts
ch. 4), located by the engine as events and then confirmed:

* fold curve: cusp ``<w, B(v, v)> = 0``; Bogdanov-Takens ``<w, v> = 0`` (the null vectors
  orthogonal: a Jordan block at 0); zero-Hopf: a pair of the other eigenvalues crosses the axis
  (the parity of the unstable pairs changes; confirmed by a pair ``+-i omega`` on the axis).
* Hopf curve: Bautin ``l1 = 0``; zero-Hopf: a real eigenvalue crosses 0; double Hopf: a second
  pair crosses the axis; Bogdanov-Takens: ``omega`` reaches 0, where the Hopf curve ends (beyond it,
  neutral saddles).

The eigenvalue test functions count unstable eigenvalues (:func:`~pathfollow.stability.pair_crossing_test`,
:func:`~pathfollow.stability.real_crossing_test`) instead of taking the bialternate sign over the
computed ones: a sparse system computes a few eigenvalues near its shifts, and a stable one entering or
leaving that set flipped the bialternate sign (a double Hopf point that is not there, on the Brusselator
grid). A real pair ``+-r`` (a neutral saddle) changes no count.

Normal-form coefficients (:mod:`pathfollow.normalforms`): ``c`` at a cusp, ``(a, b)`` at a
Bogdanov-Takens point, ``l2`` at a Bautin point, ``b, c, Re d, theta`` at a zero-Hopf point,
``p11, p12, p21, p22`` at a double-Hopf point; ``l1`` along the Hopf curve.

A Newton step of a curve factors only the bordered matrix ``M`` its residual needs; the engine's
Jacobian is solved from that LU (fold) or by GMRES on an LU kept from an earlier point (Hopf), see
:mod:`pathfollow.augmented`. ``benchmarks/hopf_curve_rd.py`` times a sparse Hopf curve against
re-locating its points by bisection on the eigenvalues.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import scipy.optimize as so
from threadpoolctl import threadpool_limits

from .augmented import Augmented
from .branch import Branch, SpecialPoint
from .continuation import Continuation, Event, continuation, warn_if_failed
from .derivatives import Derivatives
from .errors import InvalidInputError, PathfollowError
from .linalg import Factorization
from .normalforms import (
    bogdanov_takens_coefficients,
    cusp_coefficient,
    double_hopf_coefficients,
    first_lyapunov,
    second_lyapunov,
    zero_hopf_coefficients,
)
from .results import Result, record
from .stability import critical_eigenvalues, eigenvectors, newton, pair_crossing_test, real_crossing_test

__all__ = ["BifurcationCurve", "CurvePoint", "track_fold", "track_hopf"]

_FOLD_KINDS = ("cusp", "bogdanov_takens", "zero_hopf")
_HOPF_KINDS = ("bautin", "bogdanov_takens", "zero_hopf", "double_hopf")


@record
@dataclass(frozen=True)
class CurvePoint:
    """A codimension-two point of a fold or Hopf curve: ``kind``, ``p``, ``q``, the state ``x``,
    ``index`` (its row in the curve), ``status`` ("located" or "bracketed") and ``data`` (frequencies and
    normal-form coefficients: ``c`` at a cusp, ``a, b`` at a Bogdanov-Takens point, ``l2`` at a Bautin point,
    ``b, c, d_real, theta`` at a zero-Hopf point, ``p11, p12, p21, p22`` at a double-Hopf point).

    Examples
    --------
    >>> import pathfollow as pf
    >>> F = lambda x, p, q: p + q * x - x**3
    >>> fold = pf.continuation(lambda x, p: F(x, p, 1.0), [1.5], 2.0, (-2.0, 2.0), direction=-1).points("fold")[0]
    >>> cusp = pf.track_fold(F, fold, (-0.5, 1.5), q0=1.0, direction=-1).points("cusp")[0]
    >>> cusp.kind, cusp.status, sorted(cusp.data), bool(abs(cusp.x[0]) < 1e-8)
    ('cusp', 'located', ['c'], True)
    """

    kind: str
    p: float
    q: float
    x: np.ndarray
    index: int
    status: str
    data: dict = field(default_factory=dict)


@dataclass(eq=False)
class BifurcationCurve(Result):
    """A fold or Hopf curve in ``(p, q)``: arrays ``p``, ``q``, ``x`` (and ``omega`` on a Hopf curve) per
    point, its codimension-two points, ``status`` and ``message`` (those of the continuation).

    Examples
    --------
    >>> import pathfollow as pf
    >>> F = lambda x, p, q: p + q * x - x**3
    >>> fold = pf.continuation(lambda x, p: F(x, p, 1.0), [1.5], 2.0, (-2.0, 2.0), direction=-1).points("fold")[0]
    >>> curve = pf.track_fold(F, fold, (-0.5, 1.5), q0=1.0, direction=-1)
    >>> curve.kind, curve.x.shape[1], [c.kind for c in curve.special_points]
    ('fold', 1, ['cusp'])
    >>> print(round(curve.q[0], 12), round(curve.q[-1], 12))     # from q = 1 through the cusp to q = 1.5
    1.0 1.5
    """

    kind: str
    branch: Branch
    n: int
    special_points: list[CurvePoint]

    @property
    def p(self) -> np.ndarray:
        return self.branch.x[:, self.n]

    @property
    def q(self) -> np.ndarray:
        return self.branch.p

    @property
    def x(self) -> np.ndarray:
        return self.branch.x[:, : self.n]

    @property
    def omega(self) -> np.ndarray | None:
        """The Hopf frequency at each point (None on a fold curve)."""
        return self.branch.x[:, self.n + 1] if self.kind == "hopf" else None

    @property
    def status(self) -> str:
        return self.branch.status

    @property
    def message(self) -> str:
        return self.branch.message

    @property
    def success(self) -> bool:
        return self.branch.success

    def __len__(self) -> int:
        return len(self.branch)

    def points(self, kind: str) -> list[CurvePoint]:
        """The codimension-two points of one kind (an unknown kind is an error listing the known ones)."""
        known = _FOLD_KINDS if self.kind == "fold" else _HOPF_KINDS
        if kind not in known:
            raise InvalidInputError(f"a {self.kind} curve has no points of kind {kind!r}; known kinds: {list(known)}")
        return [q for q in self.special_points if q.kind == kind]

    def __repr__(self) -> str:
        counts: dict[str, int] = {}
        for q in self.special_points:
            counts[q.kind] = counts.get(q.kind, 0) + 1
        special = ", ".join(f"{k}: {v}" for k, v in counts.items()) or "none"
        return (
            f"BifurcationCurve({self.kind!r}, status={self.status!r}, {len(self)} points, "
            f"q in [{np.min(self.q):.6g}, {np.max(self.q):.6g}], special points: {special})"
        )

    def save(self, path: str | Path) -> None:
        """Write the curve (``.npz`` or ``.json``); :meth:`load` reads it back exactly."""
        records = [
            SpecialPoint(
                c.kind,
                c.q,
                np.r_[c.x, self.branch.x[c.index, self.n :]],
                c.index,
                c.status,
                (c.q, c.q),
                self.branch.tangent[c.index],
                dict(c.data),
            )
            for c in self.special_points
        ]
        b = self.branch
        stats = {**b.stats, "curve": self.kind, "n": self.n}
        Branch(
            b.p, b.x, b.s, b.ds, b.newton_iterations, b.residual, b.tangent, None, records, b.status, b.message, stats
        ).save(path)

    @classmethod
    def load(cls, path: str | Path) -> BifurcationCurve:
        b = Branch.load(path)
        kind, n = b.stats.get("curve"), b.stats.get("n")
        if kind not in ("fold", "hopf") or not isinstance(n, int):
            raise InvalidInputError(f"{str(path)!r} holds a branch, not a fold or Hopf curve")
        points = [
            CurvePoint(r.kind, float(r.x[n]), r.p, r.x[:n], r.index, r.status, dict(r.data)) for r in b.special_points
        ]
        return cls(kind, b, n, points)

    def plot(self, ax=None, **line_kwargs):
        """The curve in the ``(p, q)`` plane with its codimension-two points marked."""
        import matplotlib.pyplot as plt

        ax = ax if ax is not None else plt.figure().add_subplot()
        ax.plot(self.p, self.q, **line_kwargs)
        markers = {"cusp": "v", "bogdanov_takens": "s", "zero_hopf": "D", "bautin": "o", "double_hopf": "*"}
        for c in self.special_points:
            ax.plot(c.p, c.q, markers[c.kind], color="k", label=c.kind)
        handles, labels = ax.get_legend_handles_labels()
        if labels:
            unique = dict(zip(labels, handles))
            ax.legend(unique.values(), unique.keys())
        ax.set_xlabel("p")
        ax.set_ylabel("q")
        return ax


# ----------------------------------------------------------------------------- test functions
def _others(lam: np.ndarray, drop: list[complex]) -> np.ndarray:
    """``lam`` without the eigenvalue nearest each of ``drop``, and without any other as near it as rounding
    (``1e-8`` of the spectrum's scale: a value found from two shifts that did not merge)."""
    keep = np.ones(len(lam), bool)
    scale = max(1.0, float(np.max(np.abs(lam), initial=0.0)))
    for z in drop:
        if not keep.any():
            break
        candidates = np.where(keep, np.abs(lam - z), np.inf)
        nearest = int(np.argmin(candidates))
        keep &= np.abs(lam - lam[nearest]) > 1e-8 * scale
        keep[nearest] = False
    return lam[keep]


def _on_axis(lam: np.ndarray, kind: str) -> complex | None:
    """The eigenvalue of ``lam`` of ``kind`` ("pair": ``Im != 0``, "real": ``Im = 0``) nearest the imaginary
    axis if it lies on it (``|Re| <= 1e-6 max(1, |lam|)``); None otherwise. A sign change of a count-based
    test function without such an eigenvalue is a pair turning real (or the computed set changing), not a
    codimension-two point."""
    size = np.maximum(1.0, np.abs(lam))
    real = np.abs(lam.imag) <= 1e-6 * size
    wanted = np.flatnonzero(~real if kind == "pair" else real)
    if not wanted.size:
        return None
    i = wanted[np.argmin(np.abs(lam[wanted].real))]
    return complex(lam[i]) if abs(lam[i].real) <= 1e-6 * size[i] else None


class _Tracker:
    """The augmented system of one curve, evaluated once per point (the engine asks for the residual, the
    Jacobian and every test function at the same points).

    One evaluation (:meth:`Augmented.evaluate`: one CasADi call and one LU of the bordered ``M``) serves the
    residual, the Jacobian (a :class:`~pathfollow.linalg.StructuredJacobian` solving with ``M``'s LU, see
    :mod:`pathfollow.augmented`), the null vectors and ``F_x`` for the test functions: a Newton step of the
    curve makes one LU, that of ``M`` (a sparse Hopf curve refreshes the LU that preconditions its Jacobian's
    GMRES every few points)."""

    _KEEP = 4  # evaluations kept (a location revisits the last few points)

    def __init__(self, derivs: Derivatives, kind: str, n: int, v: np.ndarray, w: np.ndarray, k_eig: int) -> None:
        self.derivs = derivs
        self.aug = Augmented(self.derivs, kind, (0,), v, w)
        self.kind, self.n, self.k_eig = kind, n, k_eig
        self.omega_scale = 1.0  # (the starting frequency, on a Hopf curve)
        self._cache: dict[str, dict[bytes, Any]] = {}

    def P(self, q: float) -> np.ndarray:
        return np.array([0.0, q])

    def _cached(self, name: str, key: bytes, compute: Callable[[], Any]):
        store = self._cache.setdefault(name, {})
        if key not in store:
            if len(store) >= self._KEEP:
                del store[next(iter(store))]
            store[key] = compute()
        return store[key]

    @staticmethod
    def _key(y, q) -> bytes:
        return np.r_[np.asarray(y, float), q].tobytes()

    def _with_borders(self, y, q) -> bytes:
        return self._key(y, q) + bytes(str(self.aug.version), "ascii")

    def evaluation(self, y, q):
        """The :class:`~pathfollow.augmented.Evaluation` at ``(y, q)`` with the current borders."""
        return self._cached(
            "evaluation", self._with_borders(y, q), lambda: self.aug.evaluate(np.asarray(y, float), self.P(q))
        )

    def residual(self, y, q):
        return self.aug.residual_of(self.evaluation(y, q))

    def jacobian(self, y, q):
        """``(J_y, J_q)``: ``J_y`` structured (it solves the engine's bordered matrices with ``M``'s LU)."""
        J, Jq = self._cached(
            "jacobian", self._with_borders(y, q), lambda: self.aug.linearization(self.evaluation(y, q), (1,))
        )
        return J, Jq.ravel()

    def state(self, y, q):
        x, P, omega = self.aug.split(np.asarray(y, float), self.P(q))
        return x, P, omega

    def A(self, y, q):
        """``F_x`` at ``(y, q)``."""
        return self.evaluation(y, q).Fx

    def eigenvalues(self, y, q):
        """The eigenvalues of ``F_x`` nearest 0 and ``i omega`` (all when dense). The shifts lie beside the
        critical eigenvalue (``0`` on a fold curve, ``i omega`` on a Hopf curve), not on it, where ``A - s I``
        is singular and the other eigenvalues would lose their accuracy (see
        :func:`~pathfollow.stability.critical_eigenvalues`)."""

        def compute():
            omega = self.state(y, q)[2]
            beside = 1e-4 * (1.0 + abs(omega))
            shifts = (beside, 1j * omega + beside) if self.kind == "hopf" else (beside,)
            return critical_eigenvalues(self.A(y, q), self.k_eig, shifts, zero=False)

        return self._cached("eig", self._key(y, q), compute)

    def unit_null_vectors(self, y, q):
        ev = self.evaluation(y, q)
        return ev.v / np.linalg.norm(ev.v), ev.w / np.linalg.norm(ev.w)

    def lyapunov(self, y, q):
        def compute():
            x, P, omega = self.state(y, q)
            if abs(omega) <= 1e-9 * self.omega_scale:  # (a trial point on the omega = 0 solutions: no l1 there)
                return 0.0
            v, w = self.unit_null_vectors(y, q)
            A = self.A(y, q)
            return (
                first_lyapunov(self.derivs, x, P, abs(omega), A, v, w)
                if omega > 0
                else first_lyapunov(self.derivs, x, P, -omega, A, v.conj(), w.conj())
            )

        return self._cached("l1", self._key(y, q), compute)

    # test functions, each a function of the engine's (y, q)
    def events(self) -> list[Event]:
        if self.kind == "fold":

            def cusp(y, q):
                x, P, _ = self.state(y, q)
                v, w = self.unit_null_vectors(y, q)
                return float(np.real(np.vdot(w, self.derivs.B(x, P, v, v))))

            def fold_bogdanov_takens(y, q):
                v, w = self.unit_null_vectors(y, q)
                return float(np.real(np.vdot(w, v)))

            def fold_zero_hopf(y, q):  # a pair of the other eigenvalues crosses the axis
                return pair_crossing_test(_others(self.eigenvalues(y, q), [0.0]))

            return [
                Event(cusp),
                Event(fold_bogdanov_takens, name="bogdanov_takens"),
                Event(fold_zero_hopf, name="zero_hopf"),
            ]

        def bautin(y, q):
            # l1 has poles where F_x is singular (zero-Hopf, Bogdanov-Takens) and is 0/0 past a BT point, where
            # the pair is real: no value there (0 is never half of a sign change; a zero found at such a point has
            # omega ~ 0 or l1 ~ 0 against its neighbours' poles, and _run drops it)
            l1 = self.lyapunov(y, q)
            return l1 if np.isfinite(l1) else 0.0

        def bogdanov_takens(y, q):
            return float(self.state(y, q)[2])

        def zero_hopf(y, q):  # a real eigenvalue crosses 0
            omega = self.state(y, q)[2]
            return real_crossing_test(_others(self.eigenvalues(y, q), [1j * omega, -1j * omega]))

        def double_hopf(y, q):  # another pair crosses the axis
            omega = self.state(y, q)[2]
            return pair_crossing_test(_others(self.eigenvalues(y, q), [1j * omega, -1j * omega]))

        # (past a Bogdanov-Takens point omega < 0 retraces the same curve: it ends there)
        return [Event(bautin), Event(bogdanov_takens, terminal=True), Event(zero_hopf), Event(double_hopf)]

    def step_check(self, X_old: np.ndarray, X_new: np.ndarray) -> str | None:
        """A Hopf curve's step that lands on the solutions with ``omega = 0`` (the augmented system has them
        too, next to a Bogdanov-Takens point) is retried smaller."""
        if self.kind == "hopf" and abs(X_new[self.n + 1]) < 1e-3 * abs(X_old[self.n + 1]):
            return "omega dropped a thousandfold in one step (onto the omega = 0 solutions)"
        return None

    def refresh(self, cont: Continuation) -> bool:
        """New borders: the null vectors at the latest point (a continuation callback: never stops it)."""
        ev = self.evaluation(cont.x, cont.p)
        self.aug.set_borders(ev.v, ev.w)
        return False

    def confirm(self, kind: str, y: np.ndarray, q: float) -> dict | None:
        """The point's data if it is of ``kind`` indeed (None for a neutral saddle taken for a zero-Hopf or
        double-Hopf point), with its normal-form coefficients."""
        x, P, omega = self.state(y, q)
        A = self.A(y, q)
        if kind in ("zero_hopf", "double_hopf"):
            rest = _others(self.eigenvalues(y, q), [0.0] if self.kind == "fold" else [1j * omega, -1j * omega])
            z = _on_axis(rest, "real" if kind == "zero_hopf" and self.kind == "hopf" else "pair")
            if z is None:
                return None
            v, w = self.unit_null_vectors(y, q)
            if self.kind == "hopf" and omega < 0:
                v, w = v.conj(), w.conj()
            if kind == "zero_hopf":
                w_hopf = abs(omega) if self.kind == "hopf" else abs(z.imag)
                zero, hopf = (
                    ((v.real, w.real), eigenvectors(A, 1j * w_hopf))
                    if self.kind == "fold"
                    else (tuple(np.real(u) for u in eigenvectors(A, 0.0)), (v, w))
                )
                return {
                    "frequency": w_hopf,
                    **zero_hopf_coefficients(self.derivs, x, P, A, zero[0], zero[1], w_hopf, hopf[0], hopf[1]),
                }
            w2 = abs(z.imag)
            second = eigenvectors(A, 1j * w2)
            return {
                "frequency_1": abs(omega),
                "frequency_2": w2,
                **double_hopf_coefficients(self.derivs, x, P, A, [(abs(omega), v, w), (w2, second[0], second[1])]),
            }
        v, w = self.unit_null_vectors(y, q)
        if kind == "cusp":
            return {"c": cusp_coefficient(self.derivs, x, P, A, v.real, w.real)}
        if kind == "bogdanov_takens":
            if self.kind == "hopf":
                v, w = eigenvectors(A, 0.0)
            a, b = bogdanov_takens_coefficients(self.derivs, x, P, A, np.real(v), np.real(w))
            return {"a": abs(a), "b": float(b * np.sign(a))}  # (defined up to one common sign: a > 0)
        if omega < 0:
            v, w = v.conj(), w.conj()
        return {"frequency": abs(omega), "l2": second_lyapunov(self.derivs, x, P, abs(omega), A, v, w)}  # bautin


def _run(tracker: _Tracker, y0: np.ndarray, q0: float, q_span, settings: dict) -> BifurcationCurve:
    """The curve through ``y0`` at ``q0``, its codimension-two points confirmed.

    The engine's folds and branch points are not detected: a fold of the curve is a turning point in ``q``
    and a branch point of its defining system is not generic along a curve of codimension-one points
    (MatCont tests neither), so neither is a bifurcation of the equilibria and both used to be located to
    be dropped here; and a Hopf curve's Newton solves are preconditioned GMRES, which gives no determinant
    for the branch-point test (:mod:`pathfollow.augmented`).

    ``stats`` counts the LUs (every matrix, :attr:`Factorization.made <pathfollow.linalg.Factorization>`):
    ``factorizations`` all of them, ``factorizations_bordered`` those of ``M`` (one per residual evaluation,
    that is per Newton step and point), ``factorizations_jacobian`` those of the engine's bordered Jacobian
    (a Hopf curve's preconditioner and any fallback), ``factorizations_tests`` the rest (eigenvalues and
    normal forms for the test functions, and the confirmations); ``gmres_iterations`` on a Hopf curve.
    """
    settings = {**settings, "detect_folds": False, "detect_branch_points": False}
    made, bordered, kept = Factorization.made, tracker.aug.n_lu, tracker.aug.kept.n_lu
    cont = Continuation(
        tracker.residual,
        y0,
        q0,
        q_span,
        jac=tracker.jacobian,
        events=tracker.events(),
        callback=tracker.refresh,
        step_check=tracker.step_check,
        **settings,
    )
    branch = cont.run()
    n = tracker.n
    points = []
    for r in branch.special_points:
        if r.kind in ("fold", "branch_point"):
            continue  # turning points of the curve in q: not bifurcations of the equilibria
        y, q, status = r.x, r.p, r.status
        if r.kind == "bogdanov_takens" and tracker.kind == "hopf":
            y, q, status = _bt_on_fold_curve(tracker, y, q)
        data = tracker.confirm(r.kind, y, q)
        omega_scale = float(np.max(np.abs(branch.x[:, n + 1]))) if tracker.kind == "hopf" else 0.0
        if r.kind == "bautin" and (abs(y[n + 1]) <= 1e-6 * omega_scale or not _zero_not_pole(tracker, branch, r.index)):
            data = None
        if data is not None:
            points.append(CurvePoint(r.kind, float(y[n]), q, y[:n].copy(), r.index, status, data))
    if tracker.kind == "hopf" and branch.status == "failed" and not any(c.kind == "bogdanov_takens" for c in points):
        omega = branch.x[:, n + 1]
        if abs(omega[-1]) <= 1e-3 * np.max(np.abs(omega)):  # the step control gave up as omega -> 0: a BT point
            y, q, status = _bt_on_fold_curve(tracker, branch.x[-1], branch.p[-1])
            if status == "located":
                points.append(
                    CurvePoint(
                        "bogdanov_takens",
                        float(y[n]),
                        q,
                        y[:n].copy(),
                        len(branch) - 1,
                        status,
                        tracker.confirm("bogdanov_takens", y, q) or {},
                    )
                )
                branch.status = "stopped"
                branch.message = f"the Hopf curve ends at a Bogdanov-Takens point (omega -> 0) at q = {q:.12g}"
    counts = {
        "factorizations": Factorization.made - made,
        "factorizations_bordered": tracker.aug.n_lu - bordered,
        "factorizations_jacobian": tracker.aug.kept.n_lu - kept + cont.corrector.n_factorizations,
    }
    counts["factorizations_tests"] = (
        counts["factorizations"] - counts["factorizations_bordered"] - counts["factorizations_jacobian"]
    )
    if tracker.kind == "hopf":
        counts["gmres_iterations"] = tracker.aug.kept.iterations
    branch.stats.update(counts)
    warn_if_failed(branch)
    return BifurcationCurve(tracker.kind, branch, n, points)


def _bt_on_fold_curve(tracker: _Tracker, y: np.ndarray, q: float) -> tuple[np.ndarray, float, str]:
    """A Bogdanov-Takens point met by a Hopf curve (where ``omega -> 0`` makes its system ill-conditioned),
    located again on the fold curve through it: the zero of ``<w, v>`` in ``q`` by the secant method, each
    value corrected onto the fold curve by Newton at fixed ``q``."""
    n, derivs = tracker.n, tracker.derivs
    x, p = y[:n], float(y[n])
    A = derivs.jacobian(x, np.array([p, q]))[0]
    v, w = eigenvectors(A, 0.0)
    aug = Augmented(derivs, "fold", (0,), np.real(v), np.real(w))
    state = {"y": np.r_[x, p]}

    def tau(qq: float) -> float:
        z, ok, message = newton(aug, state["y"], np.array([0.0, qq]))
        if not ok:
            raise PathfollowError(message)
        state["y"] = z
        _, v, w = aug.bordered(*aug.split(z, np.array([0.0, qq])))
        return float(np.vdot(w, v) / (np.linalg.norm(w) * np.linalg.norm(v)))

    try:
        q_bt = float(so.newton(tau, q, x1=q + 1e-4 * max(1.0, abs(q)), tol=1e-14, maxiter=50))
        tau(q_bt)
    except (PathfollowError, RuntimeError, ArithmeticError):
        return y, q, "bracketed"
    return np.r_[state["y"], 0.0], q_bt, "located"


def _zero_not_pole(tracker: _Tracker, branch: Branch, k: int) -> bool:
    """Whether ``l1`` passes through zero at row ``k`` (a Bautin point), not through infinity (where ``F_x``
    is singular: a zero-Hopf or Bogdanov-Takens point, where ``l1`` has a pole)."""
    steps = np.flatnonzero(branch.ds > 0)  # (rows of regular points: located special points have ds = 0)
    around = [j for j in (steps[steps < k][-1:].tolist() + steps[steps > k][:1].tolist())]
    here = abs(tracker.lyapunov(branch.x[k], branch.p[k]))
    return bool(around) and here <= 1e-3 * max(abs(tracker.lyapunov(branch.x[j], branch.p[j])) for j in around)


def _checked_start(F, point, q0, kind: str) -> tuple[np.ndarray, float]:
    if not callable(F):
        raise InvalidInputError(f"F must be a callable F(x, p, q), got {type(F).__name__}")
    if not isinstance(point, (SpecialPoint, CurvePoint)):
        raise InvalidInputError(
            f"point must be a special point of a branch (branch.points({kind!r})[0]), got {point!r:.80}"
        )
    try:
        q0 = float(q0)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"q0 must be the real value of q at which the point was found, got {q0!r}") from exc
    return np.asarray(point.x, float), q0


# one BLAS thread, as in tracking.track_branches: the dense products here (ARPACK's vectors, GMRES, the small
# solves) are small, and a second thread only spins (the Brusselator grid's Hopf curve at 2000 unknowns took
# 4.2 s with two threads, 1.3 s with one, on two cores with one of them busy)
@threadpool_limits.wrap(limits=1, user_api="blas")
def track_fold(
    F: Callable, point: SpecialPoint, q_span: tuple[float, float], *, q0: float, **settings: Any
) -> BifurcationCurve:
    """Continue a fold of the equilibria of ``x' = F(x, p, q)`` in ``(p, q)``.

    Parameters
    ----------
    F : callable
        ``F(x, p, q) -> residuals``.
    point : SpecialPoint
        A fold of a branch of ``F(., ., q0)`` (``branch.points("fold")[0]``).
    q_span : (float, float)
        The curve stops where ``q`` leaves this interval.
    q0 : float
        The value of ``q`` on that branch.
    **settings
        Continuation settings for the curve (``ds``, ``max_steps``, ...; ``n_eigenvalues`` for sparse
        systems).

    Returns
    -------
    BifurcationCurve
        With "cusp", "bogdanov_takens" and "zero_hopf" points.

    Examples
    --------
    The cusp ``x' = p + q x - x^3``: its folds lie on ``27 p^2 = 4 q^3`` and meet at the cusp ``(0, 0)``
    (normal-form coefficient ``c = -1``):

    >>> import numpy as np
    >>> import pathfollow as pf
    >>> F = lambda x, p, q: p + q * x - x**3
    >>> br = pf.continuation(lambda x, p: F(x, p, 1.0), [1.5], 2.0, (-2.0, 2.0), direction=-1)
    >>> fold = br.points("fold")[0]                    # p = -2 / (3 sqrt(3)) at q = 1
    >>> curve = pf.track_fold(F, fold, (-0.5, 1.5), q0=1.0, direction=-1)
    >>> curve.status, bool(np.allclose(27 * curve.p**2, 4 * curve.q**3))
    ('completed', True)
    >>> cusp = curve.points("cusp")[0]
    >>> cusp.status, bool(abs(cusp.p) + abs(cusp.q) < 1e-10), round(cusp.data["c"], 6)
    ('located', True, -1.0)
    """
    if getattr(point, "kind", "fold") != "fold":
        raise InvalidInputError(f"track_fold needs a point of kind 'fold', got {point.kind!r}")
    x, q0 = _checked_start(F, point, q0, "fold")
    n = x.size
    derivs = Derivatives(F, n, 2)
    A = derivs.jacobian(x, np.array([point.p, q0]))[0]
    v, w = eigenvectors(A, 0.0)
    tracker = _Tracker(derivs, "fold", n, np.real(v), np.real(w), settings.pop("n_eigenvalues", 6))
    return _run(tracker, np.r_[x, point.p], q0, q_span, settings)


@threadpool_limits.wrap(limits=1, user_api="blas")
def track_hopf(
    F: Callable, point, q_span: tuple[float, float], *, q0: float | None = None, **settings: Any
) -> BifurcationCurve:
    """Continue a Hopf point of the equilibria of ``x' = F(x, p, q)`` in ``(p, q)``.

    Parameters
    ----------
    F : callable
        ``F(x, p, q) -> residuals``.
    point : SpecialPoint or CurvePoint
        A Hopf point of a branch of ``F(., ., q0)`` (``branch.points("hopf")[0]``, which carries its
        frequency), or a Bogdanov-Takens point of a fold curve: the Hopf curve that starts there.
    q_span : (float, float)
        The curve stops where ``q`` leaves this interval.
    q0 : float
        The value of ``q`` on that branch (not needed for a point of a fold curve).
    **settings
        Continuation settings for the curve.

    Returns
    -------
    BifurcationCurve
        With "bautin", "bogdanov_takens", "zero_hopf" and "double_hopf" points; ``omega`` per point.

    Examples
    --------
    The Brusselator (:mod:`problems.brusselator`): its Hopf point ``B = 1 + A^2`` (frequency ``A``,
    supercritical) followed in ``(B, A)``:

    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import brusselator
    >>> br = pf.continuation(lambda x, B: brusselator.ode(x, B, 1.0), [1.0, 1.0], 1.0, (1.0, 3.0), stability=True,
    ...                      ds=0.05)
    >>> hopf = br.points("hopf")[0]
    >>> print(round(hopf.p, 10), round(hopf.frequency, 10), round(hopf.lyapunov, 10))
    2.0 1.0 -0.5
    >>> curve = pf.track_hopf(brusselator.ode, hopf, (0.5, 2.0), q0=1.0, ds=0.05)
    >>> curve.status, bool(np.allclose(curve.p, 1 + curve.q**2)), bool(np.allclose(curve.omega, curve.q))
    ('completed', True, True)
    """
    k_eig = settings.pop("n_eigenvalues", 6)
    if isinstance(point, CurvePoint):
        if point.kind != "bogdanov_takens":
            raise InvalidInputError(
                f"a Hopf curve starts from a Bogdanov-Takens point of a fold curve, not a {point.kind!r}"
            )
        x, p, q0, omega = _hopf_near_bt(F, point, k_eig)
        settings.setdefault("direction", 1 if q0 > point.q else -1)  # away from the BT point, where it ends
    else:
        if getattr(point, "kind", None) != "hopf":
            raise InvalidInputError(
                f"track_hopf needs a point of kind 'hopf' (or 'bogdanov_takens'), got {point.kind!r}"
            )
        if q0 is None:
            raise InvalidInputError("pass q0, the value of q on the branch the Hopf point was found on")
        x, q0 = _checked_start(F, point, q0, "hopf")
        p, omega = point.p, point.frequency
        if omega is None:
            raise InvalidInputError(
                f"the Hopf point at p = {p:.12g} is {point.status}, without its frequency: "
                "track_hopf needs a located one (continue the branch near it with a smaller ds)"
            )
    n = x.size
    derivs = Derivatives(F, n, 2)
    A = derivs.jacobian(x, np.array([p, q0]))[0]
    v, w = eigenvectors(A, 1j * omega)
    tracker = _Tracker(derivs, "hopf", n, v, w, k_eig)
    tracker.omega_scale = abs(omega)
    return _run(tracker, np.r_[x, p, omega], q0, q_span, settings)


def _hopf_near_bt(F: Callable, bt: CurvePoint, k_eig: int) -> tuple[np.ndarray, float, float, float]:
    """A Hopf point near a Bogdanov-Takens point, where the Hopf curve leaves the fold curve tangentially: a
    few steps along the fold curve to either side reach regular folds (at the BT point itself ``F_x`` has a
    double zero eigenvalue and no Newton at fixed parameters converges); the equilibria through each fold,
    continued in ``p`` with their stability and small first steps (the Hopf point lies within the square of
    the distance to the BT point of the fold), hold the Hopf point; the nearest one found."""
    n = bt.x.size
    derivs = Derivatives(F, n, 2)
    A = derivs.jacobian(bt.x, np.array([bt.p, bt.q]))[0]
    v, w = eigenvectors(A, 0.0)
    scale = max(1.0, abs(bt.p), abs(bt.q))
    found = []
    for direction in (1, -1):
        tracker = _Tracker(derivs, "fold", n, np.real(v), np.real(w), k_eig)
        try:
            side = Continuation(
                tracker.residual,
                np.r_[bt.x, bt.p],
                bt.q,
                (bt.q - scale, bt.q + scale),
                jac=tracker.jacobian,
                callback=tracker.refresh,
                direction=direction,
                ds=1e-3 * scale,
                ds_max=1e-3 * scale,
                max_steps=4,
                progress=False,
                detect_branch_points=False,
            ).run()
        except PathfollowError:
            continue
        x, p, q = side.x[-1, :n], float(side.x[-1, n]), float(side.p[-1])
        reach = 10 * (abs(p - bt.p) + float(np.max(np.abs(x - bt.x)))) + 1e-6 * scale
        G = lambda z, pp, q=q: F(z, pp, q)
        for way in (1, -1):
            try:
                br = continuation(
                    G,
                    x,
                    p,
                    (p - reach, p + reach),
                    stability=True,
                    direction=way,
                    ds=1e-4 * reach,
                    ds_max=reach / 10,
                    max_steps=300,
                    n_eigenvalues=k_eig,
                    progress=False,
                )
            except PathfollowError:
                continue
            found += [
                (abs(h.p - bt.p) + abs(q - bt.q), h, q, h.frequency)
                for h in br.points("hopf")
                if h.frequency is not None
            ]  # (a bracketed one has no frequency)
    if not found:
        raise PathfollowError(
            f"no Hopf point found near the Bogdanov-Takens point at p = {bt.p:.12g}, q = {bt.q:.12g}; "
            "start track_hopf from a Hopf point of a branch instead"
        )
    _, h, q, omega = min(found, key=lambda item: item[0])
    return h.x, h.p, q, omega
