"""Stability boundaries of an eigenvalue family in a parameter plane.

The unstable count (eigenvalues with ``Re lam > 0``) is sampled on a grid of the window (all
eigenvalues of the companion matrix at every node, one batched solve per grid row). Every grid
edge along which it changes and that no curve traced so far crosses holds a new boundary point;
bisection on the count brackets it, the eigenvalue that leaves the left half-plane there says
which boundary it is, and the boundary is continued through the window in both directions by
the continuation engine:

* **divergence** (``lam = 0``): ``g(0; p1, p2) = 0``, one real equation in the plane;
* **flutter** (``lam = i omega``, a simple eigenvalue crossing the axis, generic families):
  ``g(i omega; p1, p2) = 0``, two real equations in ``(omega, p1, p2)``;
* **flutter at an EP** (gyroscopic families, whose stable eigenvalues all lie on the axis: the
  boundary is where two of them collide, a Krein collision): ``g = 0`` and ``g_omega = 0``, both
  real because ``L(i omega)`` is Hermitian and the borders are symmetric.

``g`` is the bordered scalar of :mod:`pathfollow.augmented` for ``L(lam) = sum_j lam^j A_j``
(``M = [[L, b], [c^H, 0]]``, ``M [v; g] = [0; 1]``), borders refreshed to the null vectors after
every step. On the curves: a flutter curve ends where ``omega`` reaches 0, an EP at zero where it
meets a divergence curve; a divergence curve holds that EP where its null vectors become
orthogonal through ``L_lam`` (``w^H L_lam v = 0``: the zero eigenvalue is double). Curves crossing
each other or themselves are marked, and so are their ends at the window.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.optimize as so
import scipy.sparse as sp

from .continuation import Continuation, Event
from .eigsweep import Coefficients, spectra
from .errors import InvalidInputError, PathfollowError
from .families import PolynomialFamily
from .linalg import Factorization, bordered_singular
from .progress import progress_bar

__all__ = ["BoundaryCurve", "BoundaryPoint", "StabilityBoundary", "stability_boundary"]


@dataclass(frozen=True)
class BoundaryPoint:
    """A singular point of a boundary curve: ``kind`` "exceptional_point" (flutter meets divergence, or a
    double zero eigenvalue), "diabolical_point" (a Krein-collision curve reaches the DP it unfolds from;
    located to where the double eigenvalue is 1e-4 from semisimple, ``exact=False``), "intersection"
    (two boundary curves, or one with itself, cross) or "window_end"; ``params`` in the plane, ``eigenvalue`` there,
    ``index`` its row in the curve; ``exact``
    False for a crossing of two curves located only as the crossing of their chords (at a DP).

    Examples
    --------
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> sb = pf.stability_boundary(rotor6.family(), ("Omega", "kappa"), None,
    ...                            {"Omega": (0.8, 1.2), "kappa": (-0.1, 0.1)},
    ...                           grid=(9, 5))
    >>> q = sb.curves[0].points("intersection")[0]     # the two curves cross at the DP (1, 0)
    >>> print(q.kind, round(q.params["Omega"], 4), round(abs(q.params["kappa"]), 4), q.eigenvalue)
    intersection 1.0 0.0 0j
    """

    kind: str
    params: dict
    eigenvalue: complex
    index: int
    exact: bool = True


@dataclass(eq=False)
class BoundaryCurve:
    """A curve of the stability boundary: ``params`` (dict of arrays of the two plane parameters),
    ``kind`` "flutter" or "divergence", ``eigenvalue`` (``i omega`` or 0) per point, ``mode``
    ("crossing": a simple eigenvalue crosses the axis; "exceptional": a Krein collision), its special
    points, ``status`` and ``message``.

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> sb = pf.stability_boundary(rotor6.family(), ("Omega", "kappa"), None,
    ...                            {"Omega": (0.8, 1.2), "kappa": (-0.1, 0.1)},
    ...                           grid=(9, 5))
    >>> curve = sb.curves[0]
    >>> curve.kind, curve.mode, curve.status, bool(np.all(curve.eigenvalue == 0))
    ('divergence', 'crossing', 'completed', True)
    >>> [q.kind for q in curve.special_points]
    ['window_end', 'window_end', 'intersection']
    """

    kind: str
    mode: str
    params: dict
    eigenvalue: np.ndarray
    special_points: list[BoundaryPoint] = field(default_factory=list)
    status: str = "completed"
    message: str = ""

    def __len__(self) -> int:
        return len(self.eigenvalue)

    def points(self, kind: str) -> list[BoundaryPoint]:
        return [q for q in self.special_points if q.kind == kind]


@dataclass(eq=False)
class StabilityBoundary:
    """The result of :func:`stability_boundary`: its ``curves``, the sampling ``grid`` (``(x, y, counts)``:
    the two parameters' grid values and the unstable count at each node, ``counts[j, i]`` at
    ``(x[i], y[j])``), ``status`` and ``message``.

    Examples
    --------
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> sb = pf.stability_boundary(rotor6.family(), ("Omega", "kappa"), None,
    ...                            {"Omega": (0.8, 1.2), "kappa": (-0.1, 0.1)},
    ...                           grid=(9, 5))
    >>> x, y, counts = sb.grid
    >>> sb.success, x.round(6).tolist(), y.round(6).tolist(), counts.shape
    (True, [0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15, 1.2], [-0.1, -0.05, 0.0, 0.05, 0.1], (5, 9))
    """

    plane: tuple[str, str]
    fixed: dict
    window: dict
    curves: list[BoundaryCurve]
    grid: tuple[np.ndarray, np.ndarray, np.ndarray]
    status: str = "completed"
    message: str = ""

    @property
    def success(self) -> bool:
        return self.status == "completed"

    def __repr__(self) -> str:
        kinds = ", ".join(f"{k}: {sum(c.kind == k for c in self.curves)}" for k in ("flutter", "divergence"))
        return f"StabilityBoundary(plane={self.plane}, {len(self.curves)} curves ({kinds}), status={self.status!r})"

    def plot(self, ax=None):
        """The plane shaded by the unstable count, with the boundary curves and their singular points."""
        from .plots import plot_stability

        return plot_stability(self, ax)


class _Bordered:
    """``g(lam)`` of ``L(lam; values)`` with borders ``b, c`` (``c = b`` keeps ``g`` real where ``L`` is Hermitian)."""

    def __init__(self, family: PolynomialFamily, values: Mapping[str, float], lam: complex, symmetric: bool) -> None:
        self.family, self.symmetric = family, symmetric
        self.set_borders(*_null_vectors(family.matrix(lam, values)))

    def set_borders(self, v: np.ndarray, w: np.ndarray) -> None:
        v = v / np.linalg.norm(v)
        self.c = v
        self.b = v if self.symmetric else w / np.linalg.norm(w)

    def solve(self, values, lam):
        L = self.family.matrix(lam, values)
        n = L.shape[0]
        M = bordered_singular(L, self.b, self.c)
        lu = Factorization(M)
        e = np.zeros(n + 1, dtype=M.dtype)
        e[-1] = 1.0
        vg = lu.solve(e)
        wh = np.conj(lu.solve(e, transpose=True))
        g, v, w = vg[-1], vg[:n], wh[:n]
        g_lam = -np.vdot(w, self.family.dlam(lam, values) @ v)  # dg/dlam
        return complex(g), complex(g_lam), v, w


def _equations(bordered: _Bordered, values, omega: float, kind: str, exceptional: bool) -> np.ndarray:
    """The defining equations of a boundary point: ``g = 0`` (real at ``lam = 0``; complex at ``i omega``), and
    for a Krein collision ``g = 0``, ``dg/domega = i g_lam = 0``, both real on the axis of a gyroscopic family."""
    g, g_lam, _, _ = bordered.solve(values, 1j * omega)
    if kind == "divergence":
        return np.array([g.real])
    if exceptional:
        return np.array([g.real, (1j * g_lam).real])
    return np.array([g.real, g.imag])


def _dense(L) -> np.ndarray:
    return L.toarray() if sp.issparse(L) else np.asarray(L)


def _null_vectors(L) -> tuple[np.ndarray, np.ndarray]:
    left, _, right = np.linalg.svd(_dense(L))
    return right[-1].conj(), left[:, -1]


def _count(lam: np.ndarray, scale: float) -> int:
    return int(np.count_nonzero(lam.real > 1e-9 * scale))


class _Plane:
    """Eigenvalues and unstable counts of the family anywhere in the plane."""

    def __init__(self, family: PolynomialFamily, plane, fixed) -> None:
        self.family, self.plane, self.fixed = family, plane, dict(fixed)

    def values(self, a: float, b: float) -> dict:
        return self.family.resolve({**self.fixed, self.plane[0]: float(a), self.plane[1]: float(b)})

    def row(self, xs: np.ndarray, y: float) -> np.ndarray:
        coefs = Coefficients(self.family, self.plane[0], self.values(xs[0], y))
        return spectra(coefs, np.asarray(xs, float))[0]

    def eigenvalues(self, a: float, b: float) -> np.ndarray:
        return self.row(np.array([a]), b)[0]


def stability_boundary(
    family: PolynomialFamily,
    plane: Sequence[str],
    fixed: Mapping[str, float] | None = None,
    window: Mapping[str, tuple[float, float]] | None = None,
    *,
    grid: tuple[int, int] = (41, 41),
    max_steps: int = 2000,
    progress: bool | None = None,
) -> StabilityBoundary:
    """The curves in the ``plane`` where an eigenvalue of ``family`` crosses the imaginary axis.

    Parameters
    ----------
    family : PolynomialFamily (QuadraticFamily)
        A dense polynomial family (its eigenvalues are sampled by the companion matrix).
    plane : (str, str)
        The two parameters, e.g. ``("Omega", "kappa")``.
    fixed : mapping, optional
        Values of the other parameters (defaults otherwise).
    window : mapping
        ``{plane[0]: (a, b), plane[1]: (c, d)}``: the rectangle sampled and the curves stay in.
    grid : (int, int)
        Grid nodes along each parameter; a boundary piece that crosses no grid edge (a closed curve
        inside one cell) is not seen: refine the grid to find small ones.
    max_steps : int
        Continuation steps allowed per curve and direction.

    Returns
    -------
    StabilityBoundary
        ``curves`` (:class:`BoundaryCurve`), the sampling grid with its unstable counts, ``status`` and ``message``.

    Examples
    --------
    The rotor (i1) without damping near its critical speed Omega = 1: two divergence curves cross at
    the DP lambda = 0 there, leaving the lines (c5), and bound the instability bubbles between them:

    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> sb = pf.stability_boundary(rotor6.family(), ("Omega", "kappa"), None,
    ...                            {"Omega": (0.8, 1.2), "kappa": (-0.1, 0.1)},
    ...                           grid=(9, 5))
    >>> sb
    StabilityBoundary(plane=('Omega', 'kappa'), 2 curves (flutter: 0, divergence: 2), status='completed')
    >>> x, y, counts = sb.grid
    >>> counts[0].tolist()                             # unstable eigenvalues on kappa = -0.1, Omega = 0.8 ... 1.2
    [0, 1, 1, 1, 1, 0, 0, 0, 0]
    """
    if not isinstance(family, PolynomialFamily):
        raise InvalidInputError("stability_boundary needs a PolynomialFamily or QuadraticFamily (dense coefficients)")
    if family.sparse:
        raise InvalidInputError(
            "stability_boundary samples every eigenvalue: it needs dense coefficients (a small model)"
        )
    plane = tuple(plane)
    if len(plane) != 2 or len(set(plane)) != 2 or any(k not in family.params for k in plane):
        raise InvalidInputError(
            f"plane must name two different parameters of the family {list(family.params)}, got {plane!r}"
        )
    if window is None or any(k not in window for k in plane):
        raise InvalidInputError(
            f"window must give a range for each of {plane}, e.g. {{{plane[0]!r}: (0, 8), {plane[1]!r}: (-1, 1)}}"
        )
    box = {}
    for k in plane:
        lo, hi = (float(v) for v in window[k])
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise InvalidInputError(f"window[{k!r}] must be an increasing pair of finite numbers, got {window[k]!r}")
        box[k] = (lo, hi)
    if len(grid) != 2 or not all(isinstance(m, int) and m >= 2 for m in grid):
        raise InvalidInputError(f"grid must be two integers >= 2, got {grid!r}")
    fixed = {k: v for k, v in (fixed or {}).items() if k not in plane}
    P = _Plane(family, plane, fixed)
    xs, ys = np.linspace(*box[plane[0]], grid[0]), np.linspace(*box[plane[1]], grid[1])
    spectra = np.array([P.row(xs, y) for y in ys])  # (ny, nx, eigenvalues)
    scale = max(1.0, float(np.max(np.abs(spectra))))
    counts = np.sum(spectra.real > 1e-9 * scale, axis=2)
    curves: list[BoundaryCurve] = []
    unstarted = []
    edges = _edges(xs, ys, counts)
    for a, b, axis in progress_bar(edges, desc="stability boundary", unit="edge", progress=progress):
        if any(_crosses(curve, plane, a, b) for curve in curves):
            continue  # (an edge a traced curve crosses: no new seed there)
        seed = _seed(P, a, b, axis, scale)
        if any(_on(curve, seed["point"], xs, ys) for curve in curves if curve.kind == seed["kind"]):
            continue
        try:
            curves.append(_trace(family, P, box, seed, scale, max_steps))
        except PathfollowError as exc:
            unstarted.append((seed, exc))
    # a seed at a singular point of the boundary (an EP, a DP) cannot start a curve; one that no curve
    # passes through is a boundary missed
    missed = [
        (seed, exc)
        for seed, exc in unstarted
        if not any(_on(c, seed["point"], xs, ys) or _near_dp(c, seed["point"], xs, ys) for c in curves)
    ]
    message = "; ".join(
        f"no boundary curve could be continued from {plane[0]} = {seed['point'][0]:.6g}, "
        f"{plane[1]} = {seed['point'][1]:.6g}: {exc}"
        for seed, exc in missed[:3]
    )
    _mark_intersections(curves, family, P)
    failed = [c for c in curves if c.status == "failed"]
    status = "failed" if message or failed else "completed"
    if failed and not message:
        message = f"{len(failed)} of {len(curves)} curves failed: {failed[0].message}"
    return StabilityBoundary(plane, fixed, box, curves, (xs, ys, counts), status, message or "every seed traced")


def _edges(xs, ys, counts) -> list[tuple[np.ndarray, np.ndarray, int]]:
    """The grid edges whose ends differ in the unstable count: ``(a, b, axis)``, ``axis`` 0 along ``xs``."""
    out = []
    for j in range(len(ys)):
        for i in range(len(xs)):
            for di, dj in ((1, 0), (0, 1)):
                if i + di < len(xs) and j + dj < len(ys) and counts[j, i] != counts[j + dj, i + di]:
                    out.append((np.array([xs[i], ys[j]]), np.array([xs[i + di], ys[j + dj]]), dj))
    return out


def _seed(P: _Plane, a: np.ndarray, b: np.ndarray, axis: int, scale: float) -> dict:
    """The boundary point on the edge ``a b`` (bisection on the unstable count to 2^-45 of the edge), with the
    eigenvalue that crosses there."""
    ca = _count(P.eigenvalues(*a), scale)
    for _ in range(45):
        m = (a + b) / 2
        if _count(P.eigenvalues(*m), scale) == ca:
            a = m
        else:
            b = m
    la, lb = P.eigenvalues(*a), P.eigenvalues(*b)
    side = lb if _count(lb, scale) > _count(la, scale) else la  # the unstable side
    lam = side[np.argmin(np.where(side.real > 1e-9 * scale, side.real, np.inf))]
    kind = "divergence" if abs(lam) <= 1e-6 * scale else "flutter"
    return {
        "point": (a + b) / 2,
        "lam": complex(0.0 if kind == "divergence" else 1j * abs(lam.imag)),
        "kind": kind,
        "axis": axis,
    }


def _crosses(curve: BoundaryCurve, plane, a: np.ndarray, b: np.ndarray) -> bool:
    """Whether the curve's polyline crosses the segment ``a b``."""
    X = np.column_stack([curve.params[plane[0]], curve.params[plane[1]]])
    p, r = X[:-1], np.diff(X, axis=0)
    s = b - a
    den = r[:, 0] * s[1] - r[:, 1] * s[0]
    with np.errstate(all="ignore"):
        t = ((a - p)[:, 0] * s[1] - (a - p)[:, 1] * s[0]) / den
        u = ((a - p)[:, 0] * r[:, 1] - (a - p)[:, 1] * r[:, 0]) / den
    return bool(np.any((den != 0) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)))


def _on(curve: BoundaryCurve, point, xs, ys) -> bool:
    """Whether ``point`` lies on ``curve`` (within a twentieth of a grid cell of its polyline)."""
    hx, hy = xs[1] - xs[0], ys[1] - ys[0]
    keys = list(curve.params)
    X = np.column_stack([curve.params[keys[0]] / hx, curve.params[keys[1]] / hy])
    q = np.array([point[0] / hx, point[1] / hy])
    if len(X) == 1:
        return bool(np.linalg.norm(X[0] - q) <= 0.05)
    a, d = X[:-1], np.diff(X, axis=0)
    t = np.clip(np.einsum("ij,ij->i", q - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0, 1)
    return bool(np.min(np.linalg.norm(a + t[:, None] * d - q, axis=1)) <= 0.05)


def _near_dp(curve: BoundaryCurve, point, xs, ys) -> bool:
    """Whether ``point`` lies within a grid cell of the DP a curve ends at (where no curve can start)."""
    keys = list(curve.params)
    return any(
        abs(q.params[keys[0]] - point[0]) <= xs[1] - xs[0] and abs(q.params[keys[1]] - point[1]) <= ys[1] - ys[0]
        for q in curve.points("diabolical_point")
    )


def _trace(family: PolynomialFamily, P: _Plane, box, seed, scale, max_steps) -> BoundaryCurve:
    """Continue one boundary curve from its seed in both directions; the two halves joined."""
    plane = P.plane
    (p1, p2), lam0 = seed["point"], seed["lam"]
    values0 = P.values(p1, p2)
    gyroscopic = bool(getattr(family, "is_gyroscopic", lambda v: False)(values0))
    exceptional = seed["kind"] == "flutter" and gyroscopic
    kind, mode = seed["kind"], "exceptional" if exceptional else "crossing"
    # the continuation parameter: the plane parameter of the seed's edge direction is an unknown
    free, cont = (0, 1) if seed["axis"] == 0 else (1, 0)
    bordered = _Bordered(family, values0, lam0, symmetric=exceptional)

    def unpack(x, t):
        q = np.empty(2)
        q[free], q[cont] = x[-1], t
        omega = x[0] if kind == "flutter" else 0.0
        return P.values(*q), omega, q

    def F(x, t):
        values, omega, _ = unpack(x, t)
        return _equations(bordered, values, omega, kind, exceptional)

    def refresh(run) -> bool:
        values, omega, q = unpack(run.x, run.p)
        _, _, v, w = bordered.solve(values, 1j * omega)
        bordered.set_borders(v, w)
        if exceptional:  # a Krein-collision curve ends at the DP it unfolds from (the EP becomes semisimple)
            s = np.linalg.svd(_dense(family.matrix(1j * omega, values)), compute_uv=False)
            return bool(s[-2] <= 1e-4 * max(s[0], 1e-300))
        return False

    def inside(x, t):  # (positive inside the window's range of the free parameter)
        lo, hi = box[plane[free]]
        return float((x[-1] - lo) * (hi - x[-1]))

    def ep_test(x, t):
        values, omega, _ = unpack(x, t)
        if kind == "flutter":
            return float(omega)
        if gyroscopic:  # lam = 0 is double all along a divergence curve (lam -> -lam symmetry): no test
            return 1.0
        _, _, v, w = bordered.solve(values, 0.0)
        return float(np.real(np.vdot(w, family.dlam(0.0, values) @ v)) / (np.linalg.norm(v) * np.linalg.norm(w)))

    x0 = np.array([lam0.imag, seed["point"][free]]) if kind == "flutter" else np.array([seed["point"][free]])
    # arclength in units of the window (each parameter by its range; omega by the eigenvalues' scale): a
    # plane of a speed in rad/s and a stiffness in N/m is followed as finely along both
    spans = [box[plane[k]][1] - box[plane[k]][0] for k in (free, cont)]
    weights = np.r_[[1.0 / scale**2] if kind == "flutter" else [], 1.0 / spans[0] ** 2, 1.0 / spans[1] ** 2]
    settings: dict[str, Any] = dict(
        ds=1e-3,
        ds_max=2e-2,
        ds_min=1e-10,
        max_steps=max_steps,
        progress=False,
        detect_branch_points=False,
        detect_folds=False,
    )
    halves = []
    for direction in (1, -1):
        events = [
            Event(ep_test, name="exceptional_point", terminal=kind == "flutter"),
            Event(inside, name="window", terminal=True),
        ]
        run = Continuation(
            F,
            x0,
            seed["point"][cont],
            box[plane[cont]],
            events=events,
            callback=refresh,
            direction=direction,
            weights=weights,
            **settings,
        )
        halves.append(run.run())
        if halves[0].status == "closed":  # (a closed curve: once round is all of it)
            break
        bordered.set_borders(*_null_vectors(family.matrix(lam0, values0)))
    return _joined(halves, unpack, plane, kind, mode, box, bordered, family)


def _joined(halves, unpack, plane, kind, mode, box, bordered, family) -> BoundaryCurve:
    back, forth = halves[0], halves[1] if len(halves) > 1 else None
    rows = [(x, t) for x, t in zip(back.x[::-1], back.p[::-1])]
    rows += [(x, t) for x, t in zip(forth.x[1:], forth.p[1:])] if forth is not None else []
    qs = np.array([unpack(x, t)[2] for x, t in rows])
    lam = np.array([1j * unpack(x, t)[1] for x, t in rows])
    params = {plane[0]: qs[:, 0], plane[1]: qs[:, 1]}
    special = []
    offset = len(back) - 1
    for branch, sign in zip(halves, (-1, 1)):
        for r in branch.special_points:
            if r.kind == "exceptional_point":
                k = offset + sign * r.index
                special.append(
                    BoundaryPoint("exceptional_point", {plane[0]: qs[k, 0], plane[1]: qs[k, 1]}, complex(lam[k]), k)
                )
    for k, branch in zip((0, len(qs) - 1), halves):
        end = {plane[0]: qs[k, 0], plane[1]: qs[k, 1]}
        if branch.status == "completed" or branch.special_points and branch.special_points[-1].kind == "window":
            special.append(BoundaryPoint("window_end", end, complex(lam[k]), k))
        elif branch.status == "callback":
            special.append(BoundaryPoint("diabolical_point", end, complex(lam[k]), k, exact=False))
    bad = [b for b in halves if b.status not in ("completed", "stopped", "closed", "callback")]
    status = "failed" if bad else ("closed" if any(b.status == "closed" for b in halves) else "completed")
    message = bad[0].message if bad else "both ends reached the window, an EP or a DP, or the curve closed"
    return BoundaryCurve(kind, mode, params, lam, special, status, message)


def _mark_intersections(curves: list[BoundaryCurve], family: PolynomialFamily, P: _Plane) -> None:
    """Crossings of the curves' polylines (two curves, or one with itself away from its own neighbours),
    refined by solving both curves' equations at once (``exact``); where that fails (a DP, whose
    bordered system is singular) the crossing of the chords stands, ``exact=False``."""
    plane = P.plane
    for a_i, A in enumerate(curves):
        for B in curves[a_i:]:
            XA = np.column_stack([A.params[plane[0]], A.params[plane[1]]])
            XB = np.column_stack([B.params[plane[0]], B.params[plane[1]]])
            for i in range(len(XA) - 1):
                for j in range(len(XB) - 1):
                    if A is B and abs(i - j) <= 2:
                        continue
                    hit = _segments(XA[i], XA[i + 1], XB[j], XB[j + 1])
                    if hit is None:
                        continue
                    reach = float(max(np.linalg.norm(XA[i + 1] - XA[i]), np.linalg.norm(XB[j + 1] - XB[j])))
                    q, lams, exact = _refined(family, P, (A, B), hit, (A.eigenvalue[i], B.eigenvalue[j]), reach)
                    point = {plane[0]: q[0], plane[1]: q[1]}
                    if any(
                        r.kind == "intersection"
                        and abs(r.params[plane[0]] - q[0]) + abs(r.params[plane[1]] - q[1]) <= 1e-6 * reach
                        for r in A.special_points
                    ):
                        continue
                    A.special_points.append(BoundaryPoint("intersection", point, lams[0], i, exact))
                    if B is not A:
                        B.special_points.append(BoundaryPoint("intersection", point, lams[1], j, exact))


def _refined(family: PolynomialFamily, P: _Plane, pair, q0: np.ndarray, lams, reach: float):
    """The crossing of two boundary curves near ``q0``: both curves' equations in ``(q, omega_A, omega_B)``."""
    flutter = [c.kind == "flutter" for c in pair]
    z0 = np.r_[q0, [abs(lam.imag) for lam, f in zip(lams, flutter) if f]]
    borders = [_Bordered(family, P.values(*q0), lam, c.mode == "exceptional") for c, lam in zip(pair, lams)]

    def fun(z):
        values, k, out = P.values(z[0], z[1]), 2, []
        for c, b, f in zip(pair, borders, flutter):
            omega = z[k] if f else 0.0
            k += f
            out.append(_equations(b, values, omega, c.kind, c.mode == "exceptional"))
        return np.concatenate(out)[: len(z)] if len(np.concatenate(out)) > len(z) else np.concatenate(out)

    try:
        start = fun(z0)
        sol = so.root(fun, z0, method="lm" if len(start) != len(z0) else "hybr", tol=1e-13)
        small = np.max(np.abs(fun(sol.x))) <= 1e-10 * max(1.0, float(np.max(np.abs(start))))  # (MINPACK may stop
        ok = bool(small and np.all(np.isfinite(sol.x)) and np.linalg.norm(sol.x[:2] - q0) <= 2 * reach)  # at rounding)
    except (ValueError, np.linalg.LinAlgError, ArithmeticError):
        ok = False
    if not ok:
        return q0, tuple(complex(x) for x in lams), False
    z, k, out = sol.x, 2, []
    for f in flutter:
        out.append(complex(1j * z[k]) if f else 0j)
        k += f
    return z[:2], tuple(out), True


def _segments(p, p2, q, q2):
    """The crossing point of segments ``p p2`` and ``q q2``, or None."""
    r, s = p2 - p, q2 - q
    den = r[0] * s[1] - r[1] * s[0]
    if den == 0:
        return None
    t = ((q - p)[0] * s[1] - (q - p)[1] * s[0]) / den
    u = ((q - p)[0] * r[1] - (q - p)[1] * r[0]) / den
    return p + t * r if 0 < t < 1 and 0 < u < 1 else None
