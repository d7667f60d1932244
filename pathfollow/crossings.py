"""Where the branches of a Campbell diagram meet or change: crossings (DPs; frequencies or decay rates
that coincide; EPs, from their records), stability events (a branch entering or leaving ``Re lam > 0``)
and critical speeds (a frequency on an excitation line ``h x`` speed), each located by a root search on
the branches evaluated between their points. :class:`DiagramAnalysis` is the half of
:class:`~pathfollow.CampbellDiagram` that finds them; the diagram holds the data and evaluates branches.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.sparse as sp

from .branchep import BranchEP
from .eigenbranch import EigenBranch
from .errors import PathfollowError, PathfollowWarning
from .interpolation import interval, nearest_points

__all__ = ["Crossing", "StabilityEvent", "CriticalSpeed", "DiagramAnalysis", "bracketed_root"]


@dataclass(frozen=True)
class Crossing:
    """Where two branches meet.

    ``kind`` is "crossing" (the eigenvalues coincide: a DP of the unperturbed mesh),
    "exceptional_point" (they coincide at an EP on the path), "frequency" (only ``Im lam``
    coincide) or "decay_rate" (only ``Re lam``).
    ``signature`` is "definite" / "mixed" from the two Krein signs when both exist, else None.

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> cd = pf.campbell(rotor6.family(), "Omega", (0.0, 1.0), p_eval=np.linspace(0.0, 1.0, 11), window=(0.0, 4.0))
    >>> dp = max(cd.crossings, key=lambda c: c.p)      # the DP at Omega = 2/3 (p5)
    >>> dp.kind, round(dp.p, 6), dp.krein, dp.signature, dp.ep
    ('crossing', 0.666667, (1, 1), 'definite', None)
    """

    kind: str
    p: float
    eigenvalue: complex
    branches: tuple[int, int]
    krein: tuple[Any, Any]
    signature: str | None
    ep: BranchEP | None = None


@dataclass(frozen=True)
class StabilityEvent:
    """A branch entering (``direction`` +1, as the parameter grows) or leaving (-1) the unstable
    half-plane ``Re lam > 0``: "flutter" (``Im lam != 0`` there) or "divergence" (``lam`` real).

    For a real family, whose eigenvalues come in conjugate pairs, the pair's two branches cross
    together: the event is listed once, with ``Im lam >= 0``, and ``conjugate`` is the other
    branch (None otherwise).

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import shaft
    >>> cd = pf.campbell(shaft.family(), "Omega", (0.0, 3.0), fixed={"kappa": 0.2}, p_eval=np.linspace(0.0, 3.0, 31))
    >>> [(e.kind, round(e.p, 6), e.direction) for e in cd.stability_events]
    [('divergence', 2.0, 1), ('divergence', 2.04939, -1)]
    """

    kind: str
    p: float
    eigenvalue: complex
    branch: int
    direction: int
    conjugate: int | None = None


@dataclass(frozen=True)
class CriticalSpeed:
    """A branch frequency meeting the excitation line ``Im lam = harmonic * p``."""

    p: float
    eigenvalue: complex
    branch: int
    harmonic: float


class DiagramAnalysis:
    """Crossings, stability events and critical speeds of a diagram (the base of
    :class:`~pathfollow.CampbellDiagram`, which provides ``branches``, ``family``, ``eigenpair`` and the
    evaluation between points)."""

    # what the diagram provides
    family: Any
    param: str
    span: tuple[float, float]
    fixed: dict[str, float]
    branches: list[EigenBranch]
    _crossings: list[Crossing] | None
    _events: list[StabilityEvent] | None
    if TYPE_CHECKING:

        @property
        def exceptional_points(self) -> list[BranchEP]: ...
        def _scale(self) -> float: ...
        def eigenpair(self, i: int, p: float) -> tuple[complex, np.ndarray]: ...
        def _evaluate(
            self, i: int, p: float, known: Sequence[tuple[float, complex, np.ndarray]] = ()
        ) -> tuple[complex, np.ndarray]: ...
        def _interpolated(
            self, i: int, p: float, known: Sequence[tuple[float, complex, np.ndarray]]
        ) -> tuple[complex, np.ndarray]: ...
        def _locate(self, f: Callable[[float], float], a: float, b: float) -> float: ...
        def _evaluations(self) -> AbstractContextManager: ...

    @property
    def crossings(self) -> list[Crossing]:
        """Coincidences of two branches, each located to the larger of ``1e-13``, the search's noise level
        (``1e-12`` of the eigenvalues' scale) and the branches' eigenvalue error, over the slope of their
        difference. On the README's 2000-node string, where the tracker's residual tolerance leaves the
        differences of decay rates at the crossings up to 5e-10 of their size off, the parameter is 8e-11
        off typically and 6e-8 at worst (two decay rates crossing at a slope of 1e-3), against roots of the
        pairs evaluated to a residual 50 times smaller."""
        if self._crossings is None:
            with self._evaluations():
                self._crossings = self._find_crossings()
        return self._crossings

    def _common_grid(self, i: int, j: int):
        """The union of two branches' values where both are defined, ascending (either direction of the span)."""
        pi, pj = self.branches[i].p, self.branches[j].p
        lo, hi = max(pi.min(), pj.min()), min(pi.max(), pj.max())
        grid = np.union1d(pi, pj)
        return grid[(grid >= lo) & (grid <= hi)]

    def _interp(self, i: int, grid: np.ndarray) -> np.ndarray:
        br = self.branches[i]
        order = np.argsort(br.p)
        return np.interp(grid, br.p[order], br.eigenvalue.real[order]) + 1j * np.interp(
            grid, br.p[order], br.eigenvalue.imag[order]
        )

    def _find_crossings(self) -> list[Crossing]:
        """Sign changes of ``Im`` and ``Re`` of each pair's interpolated difference on their common grid,
        each located by :meth:`_crossing_at`; pairs meeting at their shared EP are listed from its record."""
        out: list[Crossing] = [self._ep_crossing(ep) for ep in self.exceptional_points if len(ep.branches) == 2]
        # the exact points of each branch evaluated in a bracket, shared by every search there: a branch whose decay
        # rate swings between two of its points is crossed by many others' on both flanks
        known: dict[tuple[int, float, float], list] = {}
        scale = self._scale()
        tiny = 1e-9 * scale
        width = abs(self.span[1] - self.span[0])
        for i in range(len(self.branches)):
            for j in range(i + 1, len(self.branches)):
                grid = self._common_grid(i, j)
                if grid.size < 2:
                    continue
                shared = [ep.p for ep in self.branches[i].exceptional_points if j in ep.branches]
                d = self._interp(i, grid) - self._interp(j, grid)
                # (the discriminant d^2 is analytic through a veering, where d is not; where d's imaginary part
                # or its real part crosses zero and the other does not, Im d^2 = 2 Re d Im d crosses too)
                square = (d * d).imag
                # (deadbands: a frequency a millionth of the scale from another's is a crossing still near, e.g.
                # a torsional mode beside a lateral doublet at rest; real parts of an undamped model are noise)
                for part, kind_if_alone, deadband in ((np.imag, "frequency", 1e-8), (np.real, "decay_rate", 1e-6)):
                    for a, b in _sign_changes(part(d), grid, deadband * scale):
                        if any(min(a, b) - 1e-9 * width <= q <= max(a, b) + 1e-9 * width for q in shared):
                            continue  # the pair meets at its EP there (listed from the EP record)
                        ka, kb = np.searchsorted(grid, (a, b))
                        smooth = square if square[ka] * square[kb] < 0 else part(d)
                        guess = _cubic_root(grid, smooth, a, b)
                        evaluated = tuple(known.setdefault((k, a, b), []) for k in (i, j))
                        found = self._crossing_at(i, j, a, b, part, kind_if_alone, tiny, guess, evaluated)
                        if found is not None:
                            out.append(found)
                for k in np.flatnonzero(np.abs(d) <= tiny):  # exactly at a computed point (a DP start)
                    if not any(abs(grid[k] - q) <= 1e-9 * width for q in shared):
                        out.append(self._record(i, j, float(grid[k]), "crossing"))
        unique: list[Crossing] = []
        for c in sorted(out, key=lambda c: (c.p, c.branches)):
            if not any(u.branches == c.branches and abs(u.p - c.p) < 1e-9 * max(1.0, width) for u in unique):
                unique.append(c)
        return unique

    def _ep_crossing(self, ep: BranchEP) -> Crossing:
        """The crossing of the two branches that meet at ``ep``, with their Krein signs on arrival."""
        i, j = ep.branches
        krein = tuple(_on_arrival(self.branches[k], ep.p) for k in (i, j))
        signature = None if None in krein else ("definite" if krein[0] == krein[1] else "mixed")
        return Crossing("exceptional_point", ep.p, ep.eigenvalue, (i, j), krein, signature, ep)

    def _crossing_at(self, i, j, a, b, part, kind_if_alone, tiny, guess, known) -> Crossing | None:
        """The crossing of branches ``i`` and ``j`` in the bracket ``[a, b]`` of the difference's ``part``
        (None when the exact difference does not change sign there: interpolation noise).

        Located by :func:`bracketed_root`, each step to a root (Newton's, from the last iterate; from
        ``guess`` first) of the difference of the two branches' cubics through their four points nearest
        it (:func:`~pathfollow.interpolation.nearest_points`), among their own and the exact ones ``known``
        (a list per branch, which the search extends, shared with the searches of other pairs in the same
        bracket). A branch's own points alone model it badly where its decay rate swings between two of
        them, and each exact point models it better near the root: on the README's FD string three
        evaluations of the pair per crossing where Brent's method from the cubic's root spent five. The
        crossing is recorded from the eigenpairs at the last iterate, or, where the search ends a step
        beyond it (closer to the root than the rounding noise tells apart), interpolated through them.
        """
        seen: dict[float, tuple[tuple[complex, np.ndarray], ...]] = {}
        branches = (self.branches[i], self.branches[j])

        def f(q: float) -> float:
            if q not in seen:
                seen[q] = tuple(self._evaluate(k, q, known[m]) for m, k in enumerate((i, j)))
                for m, br in enumerate(branches):
                    if interval(br, q)[1] not in (0.0, 1.0):  # (not one of the branch's own points)
                        known[m].append((q, *seen[q][m]))
            return float(part(seen[q][0][0] - seen[q][1][0]))

        def propose(x: float, lo: float, hi: float) -> float | None:
            models = [nearest_points(br, x, known[m]) for m, br in enumerate(branches)]
            return _model_root(models, part, x, lo, hi)

        try:
            fa, fb = f(a), f(b)
            if min(abs(fa), abs(fb)) <= tiny or fa * fb > 0:  # interpolation noise, not a crossing
                return None
            modelled = propose(guess, a, b)
            guess = guess if modelled is None else modelled
            p = bracketed_root(f, a, fa, b, fb, guess, ftol=1e-3 * tiny, extrapolate=True, propose=propose)
            if p not in seen:
                seen[p] = tuple(self._interpolated(k, p, known[m]) for m, k in enumerate((i, j)))
        except Exception as exc:  # (the other crossings still count: one lost is said, not raised)
            warnings.warn(
                f"could not locate a crossing of branches {i} and {j} between {a:.12g} and {b:.12g}: {exc}; "
                "it is not listed",
                PathfollowWarning,
                stacklevel=2,
            )
            return None
        (li, _), (lj, _) = seen[p]
        kind = "crossing" if abs(li - lj) <= 1e3 * tiny else kind_if_alone
        # (a crossing seen in both parts is found twice and listed once; two real eigenvalues, or two with equal
        # imaginary parts, cross in the real parts only)
        if kind == "frequency" and max(abs(li.imag), abs(lj.imag)) <= 1e3 * tiny:
            return None  # two real eigenvalues: their (zero) frequencies do not cross
        return self._record(i, j, p, kind, seen[p])

    def _record(self, i: int, j: int, p: float, kind: str, pairs=None) -> Crossing:
        """The crossing at ``p``, from the branches' eigenpairs there (``pairs``, evaluated when not given)."""
        (li, ui), (lj, uj) = pairs if pairs is not None else (self.eigenpair(i, p), self.eigenpair(j, p))
        values = {**self.family.resolve(self.fixed, free=(self.param,)), self.param: p}
        ki, kj = self.family.krein(li, ui, values), self.family.krein(lj, uj, values)
        signature = None if ki is None or kj is None else ("definite" if ki == kj else "mixed")
        return Crossing(kind, float(p), complex((li + lj) / 2), (i, j), (ki, kj), signature)

    @property
    def stability_events(self) -> list[StabilityEvent]:
        """Where a branch enters or leaves ``Re lam > 0``, each located to about 1e-12 in the parameter
        (at the EP itself where it leaves or reaches the imaginary axis there), once per conjugate pair."""
        if self._events is None:
            band = 1e-9 * self._scale()
            with self._evaluations():
                events = [e for i in range(len(self.branches)) for e in self._branch_events(i, band)]
            self._events = _merge_conjugates(events, self._real_family(), band, abs(self.span[1] - self.span[0]))
        return self._events

    def _real_family(self) -> bool:
        if self.family is None:
            return False
        values = {**self.family.resolve(self.fixed, free=(self.param,)), self.param: self.span[0]}
        L = self.family.matrix(0.5772156649, values)  # (at a real lam of no particular significance)
        return not np.any((L.data if sp.issparse(L) else np.asarray(L)).imag)

    def _branch_events(self, i: int, band: float) -> list[StabilityEvent]:
        """The events of branch ``i``, from the signs of ``Re lam`` at its points and EPs (a sign within
        ``band`` of zero is 0): runs of one sign, where a run of zeros is a neutral stretch if it holds an
        EP or ends the branch (more than one point), a sign change exactly at the branch's end if it is
        that end alone, and is crossed otherwise."""
        br = self.branches[i]
        ps, lams, is_ep = list(br.p), list(br.eigenvalue), [False] * len(br.p)
        step = 1.0 if len(ps) < 2 or ps[-1] >= ps[0] else -1.0
        for ep in br.exceptional_points:
            k = int(np.searchsorted(step * np.asarray(ps), step * ep.p))
            same = [m for m in (k - 1, k) if 0 <= m < len(ps) and abs(ps[m] - ep.p) <= 1e-12 * max(1.0, abs(ep.p))]
            if same:
                lams[same[0]], is_ep[same[0]] = ep.eigenvalue, True
            else:
                ps.insert(k, ep.p)
                lams.insert(k, ep.eigenvalue)
                is_ep.insert(k, True)
        for k in range(len(ps) - 2, 0, -1):  # two EPs with no point between: the side the branch leaves to
            if is_ep[k] and is_ep[k + 1] and lams[k - 1] != lams[k]:
                away = 1j * (lams[k - 1] - lams[k])  # the convention of pathfollow.eigenbranch
                ps.insert(k + 1, (ps[k] + ps[k + 1]) / 2)
                lams.insert(k + 1, lams[k] + 2 * band * away / abs(away))
                is_ep.insert(k + 1, False)
        re = np.array([z.real for z in lams])
        sign = np.where(np.abs(re) <= band, 0, np.sign(re)).astype(int)
        runs: list[list[int]] = []  # [sign, first, last]
        for k, s_k in enumerate(sign):
            if runs and runs[-1][0] == s_k:
                runs[-1][2] = k
            else:
                runs.append([int(s_k), k, k])
        states = []
        for r, (s_r, a, b) in enumerate(runs):
            at_end = r in (0, len(runs) - 1)
            neutral = any(is_ep[a : b + 1]) or (at_end and b > a) or len(runs) == 1
            if s_r == 0 and at_end and not neutral:  # a sign change exactly at an end: the sign beyond it
                s_r = -runs[1 if r == 0 else r - 1][0]
            if s_r != 0 or neutral:
                states.append((s_r, a, b))
        out = []
        for (s0, a0, b0), (s1, a1, b1) in zip(states, states[1:]):
            if (s0 == 1) == (s1 == 1):
                continue
            direction = 1 if s1 == 1 else -1
            if s0 == 0:  # out of a neutral stretch: where it ends (at its EP)
                p = ps[b0] if is_ep[b0] or b0 == a0 else self._crossing_or(i, ps[b0], ps[a1], ps[b0])
            elif s1 == 0:  # into a neutral stretch
                p = ps[a1] if is_ep[a1] or b1 == a1 else self._crossing_or(i, ps[b0], ps[a1], ps[a1])
            elif sign[b0] == 0 or sign[a1] == 0:  # the sign changes exactly at the first or last point
                p = ps[b0] if sign[b0] == 0 else ps[a1]
            else:  # a sign change between two points (through crossed zeros)
                p = self._crossing_or(i, ps[b0], ps[a1], None)
            at_ep = next((m for m in range(len(ps)) if ps[m] == p and is_ep[m]), None)
            lam = lams[at_ep] if at_ep is not None else self._eigenvalue_at(i, p, ps, lams)
            kind = "divergence" if abs(lam.imag) <= band else "flutter"
            out.append(StabilityEvent(kind, float(p), complex(lam), i, direction))
        return out

    def _crossing_or(self, i: int, a: float, b: float, fallback: float | None) -> float:
        """Where ``Re lam`` of branch ``i`` vanishes between ``a`` and ``b``; ``fallback`` when it keeps its
        sign there (a neutral stretch's noise)."""
        f = lambda q: self.eigenpair(i, q)[0].real
        fa, fb = f(a), f(b)
        if fa == 0 or fb == 0:
            return a if fa == 0 else b
        if fa * fb > 0 and fallback is not None:
            return fallback
        return self._locate(f, min(a, b), max(a, b))

    def _eigenvalue_at(self, i: int, p: float, ps, lams) -> complex:
        exact = [z for q, z in zip(ps, lams) if q == p]
        return complex(exact[0]) if exact else self.eigenpair(i, p)[0]

    def critical_speeds(self, harmonics: Sequence[float] = (1,)) -> list[CriticalSpeed]:
        """Where branch frequencies meet the excitation lines ``Im lam = h * p``."""
        out = []
        with self._evaluations():
            for h in harmonics:
                for i, br in enumerate(self.branches):
                    g = br.eigenvalue.imag - h * br.p

                    def excess(q: float, i: int = i, h: float = h) -> float:  # the frequency above the line
                        return self.eigenpair(i, q)[0].imag - h * q

                    for k in np.flatnonzero(g[:-1] * g[1:] < 0):
                        p = self._locate(excess, br.p[k], br.p[k + 1])
                        out.append(CriticalSpeed(float(p), self.eigenpair(i, p)[0], i, float(h)))
                    for k in np.flatnonzero(g == 0):
                        out.append(CriticalSpeed(float(br.p[k]), complex(br.eigenvalue[k]), i, float(h)))
        return sorted(out, key=lambda c: (c.harmonic, c.p, c.branch))


def _on_arrival(br: EigenBranch, p: float):
    """The Krein sign of ``br`` at its last point before ``p`` (in its direction), None if undefined."""
    step = 1.0 if len(br.p) < 2 or br.p[-1] >= br.p[0] else -1.0
    before = np.flatnonzero(step * br.p < step * p - 1e-9 * max(1.0, abs(p)))  # not at the EP, where u^H L_lam u = 0
    return br.krein[before[-1]] if before.size else None


def _merge_conjugates(events: list[StabilityEvent], real: bool, band: float, width: float) -> list[StabilityEvent]:
    """Events sorted by ``p``; for a real family, an event and its conjugate branch's twin listed once."""
    events = sorted(events, key=lambda e: (e.p, e.branch))
    if not real:
        return events
    out: list[StabilityEvent] = []
    used = [False] * len(events)
    for a, e in enumerate(events):
        if used[a]:
            continue
        for b in range(a + 1, len(events)):
            f = events[b]
            if f.p - e.p > 1e-9 * max(1.0, width):
                break
            if (
                not used[b]
                and f.direction == e.direction
                and abs(f.eigenvalue - np.conj(e.eigenvalue)) <= 1e3 * band
                and abs(e.eigenvalue.imag) > band
            ):
                used[b] = True
                keep, other = (e, f) if e.eigenvalue.imag >= 0 else (f, e)
                e = StabilityEvent(keep.kind, keep.p, keep.eigenvalue, keep.branch, keep.direction, other.branch)
                break
        out.append(e)
    return out


def _sign_changes(values: np.ndarray, grid: np.ndarray, deadband: float) -> list[tuple[float, float]]:
    """Brackets where ``values`` changes sign, ignoring values within ``deadband`` of zero.

    The deadband absorbs interpolation noise (two branches sampled on different grids, or a
    conjugate pair whose real parts are equal); a sign change across it is still bracketed.
    """
    big = np.flatnonzero(np.abs(values) > deadband)
    flips = np.flatnonzero(np.sign(values[big[:-1]]) != np.sign(values[big[1:]]))
    return [(float(grid[big[k]]), float(grid[big[k + 1]])) for k in flips]


def _model_root(models, part, x: float, lo: float, hi: float) -> float | None:
    """A root in ``(lo, hi)`` of ``part`` of the difference of two branches' interpolating polynomials through
    ``models`` (their points, from :func:`~pathfollow.interpolation.nearest_points`): Newton's from ``x``; None
    where it leaves. (Scalar arithmetic throughout: for four points far cheaper than numpy's calls.)"""
    if any(points is None or len(points) < 2 for points in models):
        return None
    width = hi - lo
    diff = [0j] * 4  # in powers of (q - x) / width, the lowest first
    for sign, points in zip((1, -1), models):
        poly = _interpolant([(q - x) / width for q, _, _ in points], [complex(lam) for _, lam, _ in points])
        for k, c in enumerate(poly):
            diff[k] += sign * c
    c0, c1, c2, c3 = (c.imag for c in diff) if part is np.imag else (c.real for c in diff)
    t = 0.0
    for _ in range(30):  # (from the nearest point; a few scalar steps)
        slope = (3 * c3 * t + 2 * c2) * t + c1
        if slope == 0 or not abs(t) < 2:
            return None
        dt = (((c3 * t + c2) * t + c1) * t + c0) / slope
        t -= dt
        if abs(dt) <= 1e-15:
            break
    else:
        return None
    root = x + width * t
    return root if min(lo, hi) < root < max(lo, hi) else None


def _interpolant(nodes: list[float], values: list[complex]) -> list[complex]:
    """The coefficients (the lowest power first) of the polynomial through ``(nodes, values)``: Newton's divided
    differences, expanded."""
    coefs = list(values)
    for k in range(1, len(nodes)):
        for m in range(len(nodes) - 1, k - 1, -1):
            coefs[m] = (coefs[m] - coefs[m - 1]) / (nodes[m] - nodes[m - k])
    poly = [coefs[-1]]
    for node, c in zip(nodes[-2::-1], coefs[-2::-1]):  # poly (t - node) + c
        poly = [c - node * poly[0]] + [a - node * b for a, b in zip(poly, poly[1:])] + [poly[-1]]
    return poly


def _cubic_root(grid: np.ndarray, values: np.ndarray, a: float, b: float) -> float:
    """A first guess of the root of the sampled ``values`` in the bracket ``[a, b]`` (points of the ascending
    ``grid``): the root of the cubic through the four samples nearest the secant's root (its real root in
    the bracket nearest that), else the secant's. Where the difference is smooth on the grid's scale the
    cubic's error is the fourth power of the spacing; at a veering it is not, and the guess is merely a
    point inside the bracket (about a tenth of the spacing off on the README's FD string)."""
    ka, kb = int(np.searchsorted(grid, a)), int(np.searchsorted(grid, b))
    fa, fb = float(values[ka]), float(values[kb])
    x_lin = a - fa * (b - a) / (fb - fa)
    if grid.size < 4:
        return x_lin
    k = int(np.clip(np.searchsorted(grid, x_lin) - 2, 0, grid.size - 4))
    t = (grid[k : k + 4] - x_lin) / (b - a)
    roots = np.roots(np.polyfit(t, values[k : k + 4], 3))
    roots = roots[
        (np.abs(roots.imag) <= 1e-12) & (roots.real >= (a - x_lin) / (b - a)) & (roots.real <= (b - x_lin) / (b - a))
    ]
    if roots.size == 0:
        return x_lin
    return x_lin + float(roots.real[np.argmin(np.abs(roots.real))]) * (b - a)


def bracketed_root(
    f,
    a: float,
    fa: float,
    b: float,
    fb: float,
    guess: float | None = None,
    xtol: float = 1e-13,
    ftol: float = 0.0,
    max_iter: int = 150,
    extrapolate: bool = False,
    propose=None,
) -> float:
    """A root of ``f`` in the bracket ``[a, b]`` (``fa fb < 0``), to ``xtol + 4 eps |x|``, from ``guess``;
    a point where ``|f| <= ftol`` (the noise of ``f``, below which its sign means nothing) is one.

    Brent's method started inside the bracket: inverse quadratic interpolation through the
    last three points (the bracket's ends and the guess to begin with), a secant step where
    two values coincide; the bracket shrinks to the last points of either sign, and a step
    that leaves it, or is not below half the step before the last, is replaced by bisection
    (Brent's safeguard: at worst about three times bisection's evaluations, for proposals that
    crawl at a ratio near 1/sqrt(2) a step). ``propose(x, lo, hi)``, if given, replaces the
    interpolation: the root in the bracket ``(lo, hi)`` of a model of ``f`` that interpolates it
    at the last points, ``x`` the latest (the crossing search's cubics through the branches'
    points), or None to interpolate, under the same safeguards.

    Returns the last point evaluated, once the next step is below the tolerance (the error of
    superlinear iterates is about their next step) or the bracket is: the caller keeps its
    evaluations. With ``extrapolate``, the point one step on instead, not evaluated, once that
    step's error is below the tolerance widened by the noise (``ftol`` over the slope):
    estimated as the step times the larger of its ratio to the step before and that one's to the
    step before it (neither a lucky step nor one after a bisection is taken for the rate). That
    overestimates it while the convergence is superlinear; a model converging only linearly at
    the end can leave the point a few tolerances off, and one whose slope at the last point is
    wrong (interpolating ``f`` there alone) further.
    """
    lo, flo, hi, fhi = a, fa, b, fb
    inside = lambda x: min(lo, hi) < x < max(lo, hi)
    x = guess if guess is not None and np.isfinite(guess) and inside(guess) else lo - flo * (hi - lo) / (fhi - flo)
    steps, points = [abs(hi - lo), abs(hi - lo)], [(a, fa), (b, fb)]
    for _ in range(max_iter):
        fx = f(x)
        if abs(fx) <= ftol:
            return x
        if np.sign(fx) == np.sign(flo):
            lo, flo = x, fx
        else:
            hi, fhi = x, fx
        tol = xtol + 4 * np.finfo(float).eps * abs(x)
        if abs(hi - lo) <= 2 * tol:
            return x
        points.append((x, fx))
        (x0, f0), (x1, f1), (x2, f2) = points[-3:]
        proposed = propose(x, lo, hi) if propose is not None else None
        if proposed is not None:
            step = proposed - x
        elif f0 != f1 and f0 != f2 and f1 != f2:
            step = (
                x0 * f1 * f2 / ((f0 - f1) * (f0 - f2))
                + x1 * f0 * f2 / ((f1 - f0) * (f1 - f2))
                + x2 * f0 * f1 / ((f2 - f0) * (f2 - f1))
                - x
            )
        elif f1 != f2:
            step = -f2 * (x2 - x1) / (f2 - f1)
        else:
            step = (lo + hi) / 2 - x
        if not inside(x + step) or abs(step) >= steps[-2] / 2:
            step = (lo + hi) / 2 - x
        elif abs(step) <= tol:
            return x
        elif extrapolate and abs(step) * max(abs(step) / steps[-1], steps[-1] / steps[-2]) <= tol + ftol * abs(
            step / fx
        ):
            return x + step
        steps.append(abs(step))
        x = x + step
    raise PathfollowError(f"no root to {xtol:g} in [{a:.15g}, {b:.15g}] after {max_iter} evaluations")
