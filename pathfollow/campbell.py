"""Campbell diagrams: every eigenvalue branch of a family followed over one parameter."""

from __future__ import annotations

import json
import logging
import warnings
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import scipy.linalg as sla
import scipy.optimize as so
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .corrector import StepFailure
from .eigenbranch import (
    EigenBranch, EigenSystem, _clusters, _continuous_phase, _fixed_p, degenerate_slopes, follow_eigenvalue,
)
from .branchep import BranchEP
from .eigsweep import krein_signs, sweep_dense
from .errors import InvalidInputError, PathfollowError, PathfollowWarning
from .progress import progress_bar
from .settings import ContinuationSettings
from .families import PolynomialFamily
from .tracking import EigenpairCorrector, track_branches

__all__ = ["Crossing", "StabilityEvent", "CriticalSpeed", "CampbellDiagram", "campbell", "initial_eigenpairs"]

log = logging.getLogger(__name__)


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


_CSV_META = "# pathfollow-campbell "
"""Prefix of the CSV comment line holding the diagram's metadata as JSON."""


class CampbellDiagram:
    """Eigenvalue branches of a family over ``param``, with their crossings and stability events.

    Examples
    --------
    The shaft (e1) with stiffness anisotropy ``kappa``: divergence between ``Omega = 2`` and
    ``sqrt(4 + kappa)``, bounded by two real EPs:

    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import shaft
    >>> cd = pf.campbell(shaft.family(), "Omega", (0.0, 3.0), fixed={"kappa": 0.2}, p_eval=np.linspace(0.0, 3.0, 31))
    >>> print(cd.summary())
    Campbell diagram over Omega in [0, 3]: 4 branches, 4 completed; 2 EPs (2 exact)
    crossings: 2 (0 DPs, 2 at EPs); stability events: 2
    >>> [round(ep.p, 8) for ep in cd.exceptional_points], round(4.2 ** 0.5, 8)
    ([2.0, 2.04939015], 2.04939015)
    """

    def __init__(self, family, param: str, span, fixed: Mapping[str, float], branches: list[EigenBranch]) -> None:
        self.family, self.param, self.span, self.fixed = family, param, tuple(span), dict(fixed)
        self.branches = branches
        self._crossings: list[Crossing] | None = None
        self._events: list[StabilityEvent] | None = None
        self._share_eps()

    @property
    def status(self) -> str:
        """"completed" when every branch spans the interval, else "failed" (see :attr:`message`)."""
        return "completed" if all(br.status == "completed" for br in self.branches) else "failed"

    @property
    def success(self) -> bool:
        return self.status == "completed"

    @property
    def message(self) -> str:
        """How many branches failed, and why (each branch's label and message); empty when none did."""
        failed = [br for br in self.branches if br.status != "completed"]
        if not failed:
            return ""
        why = "; ".join(f"{br.label or 'a branch'}: {br.message}" for br in failed[:5])
        more = f"; and {len(failed) - 5} more" if len(failed) > 5 else ""
        return f"{len(failed)} of {len(self.branches)} branches failed: {why}{more}"

    def summary(self) -> str:
        """A few lines: the branches, how many completed, the EPs, crossings and stability events."""
        ok = sum(br.status == "completed" for br in self.branches)
        eps = self.exceptional_points
        lines = [f"Campbell diagram over {self.param} in [{self.span[0]:g}, {self.span[1]:g}]: {len(self.branches)} "
                 f"branches, {ok} completed; {len(eps)} EPs ({sum(ep.success for ep in eps)} exact)"]
        if self.family is not None:
            kinds = [c.kind for c in self.crossings]
            lines.append(f"crossings: {len(kinds)} ({kinds.count('crossing')} DPs, {kinds.count('exceptional_point')} at EPs); "
                         f"stability events: {len(self.stability_events)}")
        if self.message:
            lines.append(self.message)
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"<CampbellDiagram {self.param} in [{self.span[0]:g}, {self.span[1]:g}], {len(self.branches)} branches, " \
               f"status {self.status!r}>"

    @property
    def exceptional_points(self) -> list[BranchEP]:
        """The EPs on the branches, one record each (shared by the branches that meet there), by ``p``."""
        unique = {id(ep): ep for br in self.branches for ep in br.exceptional_points}
        return sorted(unique.values(), key=lambda ep: (ep.p, ep.branches))

    def _scale(self) -> float:
        """The eigenvalues' scale: the largest modulus on the branches (1 when all vanish)."""
        return max((float(np.max(np.abs(b.eigenvalue))) for b in self.branches if len(b.p)), default=0.0) or 1.0

    def _share_eps(self) -> None:
        """One record per EP: the branches that meet at an EP hold the same :class:`BranchEP`, the best
        refined of theirs, with ``branches`` naming them."""
        scale, width = self._scale(), abs(self.span[1] - self.span[0])
        groups: list[list[tuple[int, BranchEP]]] = []
        for i, br in enumerate(self.branches):
            for ep in br.exceptional_points:
                for group in groups:
                    ref = group[0][1]
                    exact = ref.success and ep.success
                    tol_p = (1e-9 * max(1.0, abs(ep.p))) if exact else 1e-6 * width
                    tol_lam = (1e-7 if exact else 1e-3) * scale
                    if i not in (j for j, _ in group) and abs(ref.p - ep.p) <= tol_p and abs(
                            ref.eigenvalue - ep.eigenvalue) <= tol_lam:
                        group.append((i, ep))
                        break
                else:
                    groups.append([(i, ep)])
        for group in groups:
            keep = min((ep for _, ep in group), key=lambda ep: (not ep.success, ep.residual if ep.success else 0.0))
            keep.branches = tuple(sorted(i for i, _ in group))
            for i, ep in group:
                eps = self.branches[i].exceptional_points
                eps[next(k for k, e in enumerate(eps) if e is ep)] = keep

    # ----------------------------------------------------------------- evaluation of a branch at any p
    def eigenpair(self, i: int, p: float) -> tuple[complex, np.ndarray]:
        """Branch ``i`` at ``p``: its own point there, else predicted from its points and corrected.

        For a sparse polynomial family the corrector is the tracker's
        (:class:`~pathfollow.tracking.EigenpairCorrector`: nonlinear Arnoldi from the prediction,
        with one band or sparse LU of the ``n x n`` matrix ``L`` at the predicted eigenvalue), from
        the cubic through the branch's four nearest points (fewer where an EP of the branch lies
        between them and ``p``, whose square-root law no polynomial follows). Otherwise, and where
        that corrector fails or turns away from the prediction, Newton at fixed ``p`` on the
        real-ified ``(2n + 2)``-sized eigenpair system: small for a dense or a nonlinear family,
        but a sparse LU of twice the size per iteration for a sparse one, which is what the fast
        path avoids. The eigenvector has unit norm and the phase of the branch's neighbouring points.
        """
        return self._evaluate(i, p)

    def _evaluate(self, i: int, p: float, known: Sequence[tuple[float, complex, np.ndarray]] = ()):
        """:meth:`eigenpair`, with ``known`` exact points ``(q, lam, u)`` of the branch from earlier
        evaluations joining its own in the prediction (a root search's iterates: each the best
        predictor of the next)."""
        br = self.branches[i]
        j, w = self._bracket(br, p)
        if w in (0.0, 1.0):
            k = j - 1 if w == 0.0 else j
            return complex(br.eigenvalue[k]), br.eigenvector[k]
        fast = self._corrector()
        prediction = _prediction(br, j, p, known) if fast is not None else None
        if prediction is not None:
            got = fast(p, *prediction)
            if got is not None:
                return got
            lam, u = prediction  # Newton from the same prediction
        else:
            lam = (1 - w) * br.eigenvalue[j - 1] + w * br.eigenvalue[j]
            u = (1 - w) * br.eigenvector[j - 1] + w * br.eigenvector[j]
        values = self.family.resolve(self.fixed, free=(self.param,))
        system = EigenSystem(self.family, self.param, values, u / np.vdot(u, u))
        x = system.pack(u / np.vdot(system.c, u), lam)
        nudge = 1e-11 * (1 + abs(p))
        for q in (p, p + nudge, p - nudge):  # exactly on a DP the fixed-p Newton matrix is singular
            try:
                X = _fixed_p(system, x, q, max_iter=40, guard=False)
                break
            except StepFailure:
                continue
        else:
            raise PathfollowError(f"branch {i} could not be evaluated at {self.param} = {p:.15g}")
        v, lam = system.unpack(X[:-1])
        return lam, v / np.linalg.norm(v)

    @staticmethod
    def _bracket(br: EigenBranch, p: float) -> tuple[int, float]:
        """``(j, w)``: ``p`` lies between the branch's points ``j - 1`` and ``j``, at the fraction ``w`` (either order of ``br.p``)."""
        step = 1.0 if br.p[-1] >= br.p[0] else -1.0
        j = int(np.clip(np.searchsorted(step * br.p, step * p), 1, len(br.p) - 1))
        return j, float((p - br.p[j - 1]) / (br.p[j] - br.p[j - 1]))

    def _corrector(self):
        """The tracker's corrector for a sparse polynomial family (built once), else None."""
        if not hasattr(self, "_fast"):
            fast = None
            if isinstance(self.family, PolynomialFamily) and self.family.sparse:
                values = self.family.resolve(self.fixed, free=(self.param,))
                a, b = self.span
                # between two points of a branch the prediction may be off by more than the tracker allows itself per
                # step (it halves the step there); half a radian still tells a neighbour apart, whose eigenvector
                # lies near the orthogonal complement of the branch's
                fast = EigenpairCorrector(self.family, self.param, values, samples=(a, (a + b) / 2, b), max_angle=0.5)
            self._fast = fast
        return self._fast

    def _locate(self, f, a: float, b: float) -> float:
        return so.brentq(f, a, b, xtol=1e-13, rtol=4 * np.finfo(float).eps, maxiter=100)

    # ----------------------------------------------------------------- crossings
    @property
    def crossings(self) -> list[Crossing]:
        """Coincidences of two branches, located to about 1e-12 in the parameter (to the eigenvalues' rounding
        noise, 1e-12 of their scale, over the difference's slope, where that is larger)."""
        if self._crossings is None:
            self._crossings = self._find_crossings()
        return self._crossings

    def _common_grid(self, i: int, j: int):
        lo = max(self.branches[i].p[0], self.branches[j].p[0])
        hi = min(self.branches[i].p[-1], self.branches[j].p[-1])
        grid = np.union1d(self.branches[i].p, self.branches[j].p)
        return grid[(grid >= lo) & (grid <= hi)]

    def _interp(self, i: int, grid: np.ndarray) -> np.ndarray:
        br = self.branches[i]
        return np.interp(grid, br.p, br.eigenvalue.real) + 1j * np.interp(grid, br.p, br.eigenvalue.imag)

    def _find_crossings(self) -> list[Crossing]:
        """Sign changes of ``Im`` and ``Re`` of each pair's interpolated difference on their common grid,
        each located by :meth:`_crossing_at`; pairs meeting at their shared EP are listed from its record."""
        out: list[Crossing] = [self._ep_crossing(ep) for ep in self.exceptional_points if len(ep.branches) == 2]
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
                # (deadbands: a frequency a millionth of the scale from another's is a crossing still near, e.g.
                # a torsional mode beside a lateral doublet at rest; real parts of an undamped model are noise)
                for part, kind_if_alone, deadband in ((np.imag, "frequency", 1e-8), (np.real, "decay_rate", 1e-6)):
                    for a, b in _sign_changes(part(d), grid, deadband * scale):
                        if any(min(a, b) - 1e-9 * width <= q <= max(a, b) + 1e-9 * width for q in shared):
                            continue  # the pair meets at its EP there (listed from the EP record)
                        guess = _cubic_root(grid, part(d), a, b)
                        found = self._crossing_at(i, j, a, b, part, kind_if_alone, tiny, guess)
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

    def _crossing_at(self, i, j, a, b, part, kind_if_alone, tiny, guess=None) -> Crossing | None:
        """The crossing of branches ``i`` and ``j`` in the bracket ``[a, b]`` of the difference's ``part``
        (None when the exact difference does not change sign there: interpolation noise).

        Located by :func:`_bracketed_root` from ``guess`` (the interpolating cubic's root). Each
        evaluation of the pair is kept: it predicts the branches at the next iterate (far better than
        their points do, from the second iterate on), and the crossing is recorded from the eigenpairs
        at the last one.
        """
        seen: dict[float, tuple[tuple[complex, np.ndarray], tuple[complex, np.ndarray]]] = {}
        known: tuple[list, list] = ([], [])

        def f(q: float) -> float:
            if q not in seen:
                seen[q] = tuple(self._evaluate(k, q, known[m]) for m, k in enumerate((i, j)))
                for m in (0, 1):
                    known[m].append((q, *seen[q][m]))
            return float(part(seen[q][0][0] - seen[q][1][0]))

        try:
            fa, fb = f(a), f(b)
            if min(abs(fa), abs(fb)) <= tiny or fa * fb > 0:  # interpolation noise, not a crossing
                return None
            p = _bracketed_root(f, a, fa, b, fb, guess, ftol=1e-3 * tiny)
        except Exception as exc:
            log.info("could not locate a crossing of branches %d and %d: %s", i, j, exc)
            return None
        (li, ui), (lj, uj) = seen[p]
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

    # ----------------------------------------------------------------- stability
    @property
    def stability_events(self) -> list[StabilityEvent]:
        """Where a branch enters or leaves ``Re lam > 0``, each located to about 1e-12 in the parameter
        (at the EP itself where it leaves or reaches the imaginary axis there), once per conjugate pair."""
        if self._events is None:
            band = 1e-9 * self._scale()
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
        runs = []  # [sign, first, last]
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
            k = next((m for m in range(len(ps)) if ps[m] == p and is_ep[m]), None)
            lam = lams[k] if k is not None else self._eigenvalue_at(i, p, ps, lams)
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
        for h in harmonics:
            for i, br in enumerate(self.branches):
                g = br.eigenvalue.imag - h * br.p
                for k in np.flatnonzero(g[:-1] * g[1:] < 0):
                    p = self._locate(lambda q, i=i: self.eigenpair(i, q)[0].imag - h * q, br.p[k], br.p[k + 1])
                    out.append(CriticalSpeed(float(p), self.eigenpair(i, p)[0], i, float(h)))
                for k in np.flatnonzero(g == 0):
                    out.append(CriticalSpeed(float(br.p[k]), complex(br.eigenvalue[k]), i, float(h)))
        return sorted(out, key=lambda c: (c.harmonic, c.p, c.branch))


    # ----------------------------------------------------------------- output
    def to_records(self) -> list[dict[str, Any]]:
        """One record per branch point: branch, label, p, re, im, krein (0 where undefined)."""
        return [
            {"branch": i, "label": br.label, self.param: float(p), "re": float(z.real), "im": float(z.imag), "krein": int(k or 0)}
            for i, br in enumerate(self.branches)
            for p, z, k in zip(br.p, br.eigenvalue, br.krein)
        ]

    def to_dataframe(self):
        """The branch points as a pandas DataFrame (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as exc:  # pandas is optional
            raise InvalidInputError("to_dataframe needs pandas: pip install pandas (or use to_records / save)") from exc
        return pd.DataFrame.from_records(self.to_records())

    def save(self, path) -> None:
        """Write the branches to ``.npz`` (everything, exactly) or ``.csv`` (p, eigenvalues, Krein signs, exactly)."""
        path = Path(path)
        meta = {
            "param": self.param, "span": list(self.span), "fixed": self.fixed,
            "branches": [
                {"label": b.label, "status": b.status, "message": b.message,
                 "exceptional_points": [ep.to_dict() for ep in b.exceptional_points]}
                for b in self.branches
            ],
        }
        if path.suffix == ".npz":
            arrays = {}
            for i, b in enumerate(self.branches):
                arrays[f"p{i}"], arrays[f"lam{i}"], arrays[f"u{i}"] = b.p, b.eigenvalue, b.eigenvector
                arrays[f"krein{i}"] = np.array([k or 0 for k in b.krein], dtype=int)
            np.savez(path, meta=np.array(json.dumps(meta)), **arrays)
        elif path.suffix == ".csv":
            # the header first, the metadata in a comment line after it: genfromtxt(names=True) takes the
            # first line (commented or not) as the names, and read_csv(comment="#") skips the comment
            lines = [f"branch,{self.param},re,im,krein", f"{_CSV_META}{json.dumps(meta)}"]
            for r in self.to_records():
                lines.append(f"{r['branch']},{r[self.param]!r},{r['re']!r},{r['im']!r},{r['krein']}")
            path.write_text("\n".join(lines) + "\n")
        else:
            raise InvalidInputError(f"cannot save a Campbell diagram as {path.suffix!r}; use .npz or .csv")

    @classmethod
    def load(cls, path, family=None) -> CampbellDiagram:
        """Read a diagram written by :meth:`save` (``family`` is needed for crossings and events)."""
        path = Path(path)
        if path.suffix == ".npz":
            with np.load(path) as data:
                meta = json.loads(str(data["meta"]))
                columns = [(data[f"p{i}"], data[f"lam{i}"], data[f"u{i}"], data[f"krein{i}"]) for i in range(len(meta["branches"]))]
        elif path.suffix == ".csv":
            text = path.read_text().splitlines()
            comments = [line for line in text if line.startswith("#")]
            data = [line for line in text if line and not line.startswith("#")]
            # the metadata line (before the header in files written before the header came first)
            meta_line = next((c for c in comments if c.startswith(_CSV_META)), comments[0] if comments else "# {}")
            meta = json.loads(meta_line[len(_CSV_META):] if meta_line.startswith(_CSV_META) else meta_line[2:])
            rows = [line.split(",") for line in data[1:]]
            columns = []
            for i in range(len(meta["branches"])):
                mine = [r for r in rows if int(r[0]) == i]
                p = np.array([float(r[1]) for r in mine])
                lam = np.array([complex(float(r[2]), float(r[3])) for r in mine])
                columns.append((p, lam, np.empty((len(mine), 0), dtype=complex), np.array([int(r[4]) for r in mine])))
        else:
            raise InvalidInputError(f"cannot load a Campbell diagram from {path.suffix!r}; use .npz or .csv")
        branches = []
        for entry, (p, lam, u, krein) in zip(meta["branches"], columns):
            eps = [BranchEP.from_dict(ep) for ep in entry["exceptional_points"]]
            kr = np.array([int(k) or None for k in krein], dtype=object)
            branches.append(EigenBranch(p, lam, u, kr, eps, entry["status"], entry["message"], entry["label"]))
        return cls(family, meta["param"], tuple(meta["span"]), meta["fixed"], branches)

    def plot(self, fig=None, frequencies: str = "positive"):
        """The Campbell diagram (``Im lam``) above the decay-rate plot (``Re lam``), in the style of Fig. 1.

        Colours are consistent per branch across both panels; DPs (crossings) are marked by
        dots, stability events by triangles. ``frequencies="positive"`` shows the branches
        with ``Im lam >= 0`` somewhere; "all" shows every branch.
        """
        import matplotlib.pyplot as plt

        fig = fig or plt.figure(figsize=(7, 7))
        top, bottom = fig.subplots(2, 1, sharex=True)
        marks = self.family is not None
        self.panel("imag", top, frequencies, marks)
        self.panel("real", bottom, frequencies, marks)
        top.set_xlabel("")
        return fig

    def panel(self, part: str, ax, frequencies: str = "positive", marks: bool = True, colours=None, **line):
        """Draw ``Im lam`` (``part="imag"``, crossings marked) or ``Re lam`` (``"real"``, stability
        events marked) of the branches against the parameter into ``ax``, one colour per branch."""
        import matplotlib.pyplot as plt

        f = np.imag if part == "imag" else np.real
        cmap = plt.get_cmap("tab20")
        shown = [i for i, b in enumerate(self.branches) if frequencies == "all" or np.any(b.eigenvalue.imag >= -1e-9)]
        for i in shown:
            b = self.branches[i]
            ax.plot(b.p, f(b.eigenvalue), color=colours[i] if colours is not None else cmap(i % 20), **{"lw": 1.2, **line})
        if marks and part == "imag":
            for c in self.crossings:
                if c.kind == "crossing" and set(c.branches) <= set(shown):
                    ax.plot(c.p, c.eigenvalue.imag, "o", color="k", ms=3)
        if marks and part == "real":
            for e in self.stability_events:
                if e.branch in shown:
                    ax.plot(e.p, e.eigenvalue.real, "^" if e.direction > 0 else "v", color="r", ms=5)
            ax.axhline(0, color="grey", lw=0.5)
        ax.set_xlabel(self.param)
        ax.set_ylabel("Im λ" if part == "imag" else "Re λ")
        return ax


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
            if not used[b] and f.direction == e.direction and abs(f.eigenvalue - np.conj(e.eigenvalue)) <= 1e3 * band \
                    and abs(e.eigenvalue.imag) > band:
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


def _prediction(br: EigenBranch, j: int, p: float, known=()) -> tuple[complex, np.ndarray] | None:
    """The eigenpair of ``br`` at ``p`` (between its points ``j - 1`` and ``j``) by Lagrange interpolation
    through the four points nearest ``p`` among the branch's own ``j - 2 .. j + 1`` and the exact ones
    ``known`` (``(q, lam, u)``, phase-aligned with the branch), leaving out those an EP of the branch
    separates from ``p``; None when an EP lies on that interval itself (near it the branch follows a
    square-root law, not a polynomial)."""
    eps = [ep.p for ep in br.exceptional_points]
    lo, hi = sorted((float(br.p[j - 1]), float(br.p[j])))
    if any(lo <= e <= hi for e in eps):
        return None
    points = [(float(br.p[k]), br.eigenvalue[k], br.eigenvector[k]) for k in range(max(0, j - 2), min(len(br.p), j + 2))]
    points += [(float(q), lam, u) for q, lam, u in known]
    chosen: list = []
    # (points bunched much closer together than to p, a root search's last iterates, would extrapolate their noise)
    for x, lam, u in sorted(points, key=lambda point: abs(point[0] - p)):
        if len(chosen) < 4 and x != p and all(abs(x - c[0]) > 0.1 * abs(x - p) for c in chosen) and not any(
                min(p, x) <= e <= max(p, x) for e in eps):
            chosen.append((x, lam, u))
    x = np.array([c[0] for c in chosen])
    weights = np.array([np.prod([(p - x[m]) / (x[k] - x[m]) for m in range(len(x)) if m != k]) for k in range(len(x))])
    # sums of scaled vectors, not a matrix product: a BLAS call this small costs more in waking its threads
    return complex(sum(w * c[1] for w, c in zip(weights, chosen))), sum(w * c[2] for w, c in zip(weights, chosen))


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
    roots = roots[(np.abs(roots.imag) <= 1e-12) & (roots.real >= (a - x_lin) / (b - a)) & (roots.real <= (b - x_lin) / (b - a))]
    if roots.size == 0:
        return x_lin
    return x_lin + float(roots.real[np.argmin(np.abs(roots.real))]) * (b - a)


def _bracketed_root(f, a: float, fa: float, b: float, fb: float, guess: float | None = None,
                 xtol: float = 1e-13, ftol: float = 0.0, max_iter: int = 100) -> float:
    """A root of ``f`` in the bracket ``[a, b]`` (``fa fb < 0``), to ``xtol + 4 eps |x|``, from ``guess``;
    a point where ``|f| <= ftol`` (the noise of ``f``, below which its sign means nothing) is one.

    Brent's method started inside the bracket: inverse quadratic interpolation through the
    last three points (the bracket's ends and the guess to begin with), a secant step where
    two values coincide; the bracket shrinks to the last points of either sign, and a step
    that leaves it, or is not below half the step before the last, is replaced by bisection
    (never much slower than bisection). From a guess a tenth of the bracket off, the
    README's FD string needs six evaluations on average, where ``brentq`` from the ends
    spends about twelve. Returns the last point evaluated, once the next step is below the
    tolerance (the error of superlinear iterates is about their next step) or the bracket
    is: the caller keeps its evaluations.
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
        if f0 != f1 and f0 != f2 and f1 != f2:
            step = x0 * f1 * f2 / ((f0 - f1) * (f0 - f2)) + x1 * f0 * f2 / ((f1 - f0) * (f1 - f2)) \
                + x2 * f0 * f1 / ((f2 - f0) * (f2 - f1)) - x
        elif f1 != f2:
            step = -f2 * (x2 - x1) / (f2 - f1)
        else:
            step = (lo + hi) / 2 - x
        if not inside(x + step) or abs(step) >= steps[-2] / 2:
            step = (lo + hi) / 2 - x
        elif abs(step) <= tol:
            return x
        steps.append(abs(step))
        x = x + step
    raise PathfollowError(f"no root to {xtol:g} in [{a:.15g}, {b:.15g}] after {max_iter} evaluations")


_DENSE_LIMIT = 200
"""Companion sizes up to which a sparse model's starting eigenpairs are computed dense (ARPACK cannot return them all)."""
_EIG_LIMIT = 200
"""Companion sizes up to which method="eig" (every eigenvalue at every value) is the default, and allowed."""


def _lowest_modes(family, values: Mapping[str, float], n_modes: int, k_needed: bool):
    """``(window, k, shift)`` selecting the ``n_modes`` lowest positive frequencies at ``values``: every
    eigenvalue of a dense family, else the ones nearest a small negative shift (``K`` may be singular:
    rigid-body modes), more of them until the ``n_modes``-th frequency and a gap above it are in."""
    if not isinstance(family, PolynomialFamily):
        raise InvalidInputError("n_modes needs a polynomial family (its eigenvalues are computed); pass start= instead")
    mats = family.matrices(values)
    scale = np.sqrt(_norm1(mats[0]) / max(_norm1(mats[-1]), 1e-300)) or 1.0  # (a frequency of the model's order)
    shift = -1e-3 * scale
    size = family.degree * family.n
    arpack = family.sparse and size > _DENSE_LIMIT
    k = min(2 * n_modes + 6, size - 2) if arpack else None
    while True:
        lam = initial_eigenpairs(family, values, None, k, shift)[0]
        # (a rigid-body mode's double zero splits by rounding into +-sqrt(eps) times the model's frequencies)
        tol = 1e-6 * max(scale, float(np.max(np.abs(lam), initial=0.0)))
        f = np.sort(lam.imag[lam.imag > tol])
        complete = not arpack or k >= size - 2
        if f.size > n_modes or (complete and f.size >= n_modes):
            break
        if complete:
            raise InvalidInputError(f"the model has only {f.size} oscillating modes at the start; n_modes={n_modes} asks for more")
        k = min(2 * k, family.degree * family.n - 2)
    top = f[min(n_modes, f.size) - 1]
    above = f[f > top * (1 + 1e-7)]
    upper = (top + above[0]) / 2 if above.size else 2 * top
    return (tol, upper), (k if (arpack and k_needed) else None), (shift if arpack else 0.0)


def initial_eigenpairs(family, values: Mapping[str, float], window=None, k: int | None = None, shift: complex = 0.0):
    """Eigenpairs of a polynomial family at ``values``: all (dense), in a frequency window, or ``k`` nearest ``shift``."""
    if not isinstance(family, PolynomialFamily):
        if getattr(family, "guesses", None) is None:
            raise InvalidInputError("this family has no eigenvalue guesses: pass start=[(lam, u), ...] to campbell")
        return _refined_guesses(family, values, family.guesses(values, window))
    mats = family.matrices(values)
    n, d = family.n, family.degree
    if (family.sparse and d * n > _DENSE_LIMIT) or k is not None:  # (ARPACK; a small sparse model is solved dense)
        A, B = _companion(mats, sparse=True)
        k = k or min(20, d * n - 2)
        # complex operators: for a real family ARPACK would otherwise take the real part of the
        # shift-inverted operator and return eigenvalues near conj(shift) as well
        # a fixed start vector: ARPACK's default is random, and its result (which of nearly equal eigenvalues,
        # which basis of a multiple one) would differ from run to run
        v0 = np.cos(0.7 * np.arange(1, A.shape[0] + 1)) + 1j * np.sin(0.3 * np.arange(1, A.shape[0] + 1))
        try:
            lam, Z = spla.eigs(A.tocsc().astype(complex), k=k, M=B.tocsc().astype(complex), sigma=shift, v0=v0)
        except RuntimeError as exc:  # "Factor is exactly singular": the shift is an eigenvalue (rigid-body modes at 0)
            if "singular" not in str(exc):
                raise
            moved = shift + 1e-8 * max(1.0, abs(shift)) * (1 + 1j) * np.sqrt(_norm1(mats[0]) / max(_norm1(mats[-1]), 1e-300))
            log.info("the shift %s is an eigenvalue; shifting to %s", shift, moved)
            lam, Z = spla.eigs(A.tocsc().astype(complex), k=k, M=B.tocsc().astype(complex), sigma=moved, v0=v0)
    else:
        A, B = _companion(mats, sparse=False)
        lam, Z = sla.eig(A, B)
    keep = np.isfinite(lam)
    if window is not None:
        keep &= (lam.imag >= window[0]) & (lam.imag <= window[1])
    lam, U = lam[keep], Z[:n, keep]
    order = np.lexsort((lam.real, lam.imag))
    return lam[order], U[:, order]


def _has_rigid_body_modes(family, values) -> bool:
    """Whether a small polynomial family has eigenvalues at 0 at ``values`` (a singular ``K``)."""
    mats = family.matrices(values)
    K = np.asarray(mats[0].toarray() if sp.issparse(mats[0]) else mats[0])
    s = np.linalg.svd(K, compute_uv=False)
    return bool(s[-1] <= 1e-10 * max(s[0], 1e-300))


def _without_rigid_body_modes(family, values, lam: np.ndarray, U: np.ndarray):
    """The start without the eigenvalues at 0 of a singular ``K`` (rigid-body modes: a double zero eigenvalue,
    defective, that no branch can follow; by rounding it splits into ``+-sqrt(eps)`` times the model's
    frequencies), with a log message saying how many were left out."""
    if not isinstance(family, PolynomialFamily):
        return lam, U
    mats = family.matrices(values)
    scale = np.sqrt(_norm1(mats[0]) / max(_norm1(mats[-1]), 1e-300)) or 1.0
    rigid = np.abs(lam) <= 1e-6 * max(scale, float(np.max(np.abs(lam), initial=0.0)))
    if np.any(rigid):
        log.info("%d rigid-body eigenvalue(s) at 0 are not followed", int(rigid.sum()))
    return lam[~rigid], U[:, ~rigid]


def _norm1(A) -> float:
    return float(abs(A).sum(axis=0).max()) if sp.issparse(A) else float(np.abs(A).sum(axis=0).max())


def _refined_guesses(family, values, guesses, tol: float = 1e-10):
    """Eigenpairs of a nonlinear family from approximate eigenvalues (multiple ones repeated).

    Guesses that converge onto an eigenvalue found already are dropped. Each guess is refined by Newton on ``det T(lam)`` (``det' = det tr(T^-1 T_lam)``), whose
    basins are wide for analytic characteristic functions; eigenvectors span the null space.
    """
    lams, vectors = [], []
    for z in np.unique(np.round(np.asarray(guesses, dtype=complex), 12)):
        lam = complex(z)
        for _ in range(60):
            T = family.matrix(lam, values)
            _, sigma, vh = np.linalg.svd(T)
            if sigma[-1] <= tol * max(1.0, sigma[0]):
                break
            step = 1.0 / np.trace(np.linalg.solve(T, family.dlam(lam, values)))
            lam -= step
            if abs(step) <= 1e-14 * (1 + abs(lam)):
                break
        else:
            raise PathfollowError(f"no eigenvalue found near the guess {z}")
        if any(abs(lam - z0) <= 1e-8 * max(1.0, abs(lam)) for z0 in lams):
            log.info("the guess %s converged onto the eigenvalue %s, found already", z, lam)
            continue  # (its multiplicity is counted from the null space below, once)
        _, sigma, vh = np.linalg.svd(family.matrix(lam, values))
        k = max(1, int(np.sum(sigma <= 1e-8 * max(1.0, sigma[0]))))
        for row in vh[-k:]:
            lams.append(lam)
            vectors.append(row.conj())
    lam = np.array(lams)
    U = np.array(vectors).T.reshape(family.n, -1)
    order = np.lexsort((lam.real, lam.imag))
    return lam[order], U[:, order]


def _companion(mats, sparse: bool):
    """First companion linearisation ``A z = lam B z``, ``z = (u, lam u, ..., lam^(d-1) u)``."""
    d, n = len(mats) - 1, mats[0].shape[0]
    lib = sp if sparse else None
    to = (lambda M: sp.csr_matrix(M)) if sparse else (lambda M: M.toarray() if sp.issparse(M) else np.asarray(M))
    I = sp.identity(n, format="csr") if sparse else np.eye(n)
    Z = None if sparse else np.zeros((n, n))
    A_blocks = [[(I if j == i + 1 else Z) for j in range(d)] for i in range(d - 1)]
    A_blocks.append([-to(mats[j]) for j in range(d)])
    B_blocks = [[(I if (i == j and i < d - 1) else (to(mats[d]) if i == j else Z)) for j in range(d)] for i in range(d)]
    if lib is not None:
        return sp.bmat(A_blocks, format="csr"), sp.bmat(B_blocks, format="csr")
    return np.block(A_blocks), np.block(B_blocks)


def _smooth_start(family, param, values, lam: np.ndarray, U: np.ndarray, tol: float):
    """Replace the eigenvector bases of multiple eigenvalues by those that continue smoothly."""
    U = U.copy()
    for cluster in _clusters(lam, tol):
        pairs = degenerate_slopes(family, param, values, complex(np.mean(lam[cluster])))
        for idx, (u, _) in zip(cluster, pairs):
            U[:, idx] = u
    return U


def _checked_p_eval(p_eval, a: float, b: float) -> np.ndarray:
    """``p_eval`` as floats, strictly monotone from ``a`` towards ``b`` and inside the span, else an error."""
    try:
        raw = np.asarray(p_eval)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"p_eval must be a sequence of real numbers: {exc}") from exc
    if raw.size and raw.dtype.kind not in "biuf":
        raise InvalidInputError(f"p_eval must hold real numbers, got {raw.dtype.name} values such as {raw.flat[0]!r}")
    q = raw.astype(float)
    if q.ndim != 1 or q.size == 0 or not np.all(np.isfinite(q)):
        raise InvalidInputError(f"p_eval must be a non-empty 1-D sequence of finite numbers, got shape {q.shape}")
    lo, hi = min(a, b), max(a, b)
    outside = q[(q < lo) | (q > hi)]
    if outside.size:
        raise InvalidInputError(f"p_eval has values outside the span ({a:g}, {b:g}): {outside[:3].tolist()}")
    steps = np.diff(q) * np.sign(b - a)
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0])
        what = "repeats" if steps[k] == 0 else "goes back"
        raise InvalidInputError(
            f"p_eval {what} at index {k + 1} ({q[k]!r} then {q[k + 1]!r}): give it strictly "
            f"{'increasing' if b > a else 'decreasing'}, from span[0] towards span[1]"
        )
    return q


def _arclength(family, param, values, span, p_eval, starts, progress=None, **options) -> list[EigenBranch]:
    a, b = span
    fixed = {k: v for k, v in values.items() if k != param}
    if progress is not None:
        options["progress"] = progress
    return [
        follow_eigenvalue(family, param, (a, b), lam0, u0, fixed, p_eval=p_eval, label=f"branch {i}", **options)
        for i, (lam0, u0) in enumerate(progress_bar(starts, desc="branches", unit="branch", progress=progress))
    ]


def _track(family, param, values, span, p_eval, starts, **options) -> list[EigenBranch]:
    if p_eval is None:
        raise InvalidInputError('method="track" needs p_eval (the values to track the branches to)')
    return track_branches(family, param, values, span[0], p_eval, starts, **options)


def _eig(family, param, values, span, p_eval, window, progress=None, **options) -> list[EigenBranch]:
    if not isinstance(family, PolynomialFamily):
        raise InvalidInputError('method="eig" needs a polynomial family; use method="arclength"')
    if family.degree * family.n > _EIG_LIMIT:
        raise InvalidInputError(f'method="eig" computes every eigenvalue: {family.degree * family.n} of them at each value '
                                f'is too many (at most {_EIG_LIMIT}); use method="track" (with p_eval) or "arclength"')
    grid = np.linspace(span[0], span[1], 401) if p_eval is None else p_eval
    # every branch is swept (an EP's partner may lie outside the window), those in it kept; rigid-body modes not
    lam, U, eps, failure = sweep_dense(family, param, values, grid, progress=progress,
                                       rigid=_has_rigid_body_modes(family, values), **options)
    grid = grid[: len(lam)]
    krein = krein_signs(family, param, values, grid, lam, U)
    inside = np.ones(lam.shape[1], dtype=bool) if window is None else (
        (lam[0].imag >= window[0]) & (lam[0].imag <= window[1]))
    branches = []
    for i in np.flatnonzero(inside):
        mine = [ep for ep in eps if i in ep.branches]
        p, z, u, kr = grid.copy(), lam[:, i].copy(), U[:, :, i].copy(), krein[:, i].copy()
        if p_eval is None:  # its own points: the EPs among them
            for ep in (e for e in mine if e.success and not np.any(grid == e.p)):
                k = int(np.searchsorted(np.sign(span[1] - span[0]) * p, np.sign(span[1] - span[0]) * ep.p))
                p, z = np.insert(p, k, ep.p), np.insert(z, k, ep.eigenvalue)
                u = np.insert(u, k, ep.point.eigenvector / np.linalg.norm(ep.point.eigenvector), axis=0)
                kr = np.insert(kr, k, None)
        _continuous_phase(u)
        status = "completed" if failure is None else "failed"
        branches.append(EigenBranch(p, z, u, kr, mine, status, failure or "", f"branch {len(branches)}"))
    return branches


_SETTINGS = frozenset(f.name for f in fields(ContinuationSettings))
_METHODS = {
    # name: (implementation, the options it takes)
    "arclength": (_arclength, _SETTINGS | {"max_angle", "max_segments"}),
    "track": (_track, _SETTINGS | {"max_angle", "max_halvings", "renew_after", "labels"}),
    "eig": (_eig, frozenset({"progress", "max_depth", "margin"})),
}


def campbell(
    family,
    param: str,
    span: tuple[float, float],
    fixed: Mapping[str, float] | None = None,
    p_eval: Sequence[float] | None = None,
    *,
    window: tuple[float, float] | None = None,
    k: int | None = None,
    shift: complex = 0.0,
    start: Sequence[tuple[complex, np.ndarray]] | None = None,
    n_modes: int | None = None,
    method: str = "auto",
    **options: Any,
) -> CampbellDiagram:
    """Follow every eigenvalue branch of ``family`` over ``param`` from ``span[0]`` to ``span[1]``.

    Parameters
    ----------
    family : QuadraticFamily, PolynomialFamily or NonlinearFamily
    param : str
        The swept parameter (e.g. "Omega").
    span : (float, float)
    fixed : mapping, optional
        Values of other parameters; the rest take their defaults.
    p_eval : sequence of float, optional
        Each branch holds its values at exactly these parameter values: strictly monotone from
        ``span[0]`` towards ``span[1]``, inside the span.
    window : (f0, f1), optional
        Only branches starting with ``f0 <= Im lam <= f1``.
    k, shift : optional
        The ``k`` eigenvalues nearest ``shift`` (shift-invert ARPACK; large sparse families).
    start : list of (lam, u), optional
        Starting eigenpairs (required for a :class:`NonlinearFamily` without guesses).
    n_modes : int, optional
        The ``n_modes`` lowest modes by frequency at ``span[0]`` (``Im lam > 0``; rigid-body and
        non-oscillating modes excluded; a doublet counts twice and is never split), without a
        shift from the user: instead of ``window``, ``k`` and ``shift``.
    method : {"auto", "arclength", "track", "eig"}
        "auto" (default): "eig" for a dense polynomial family (unless ``k`` or ``start`` is given),
        "track" for a sparse one with ``p_eval``, else "arclength". "arclength": pseudo-arclength
        continuation of each branch, through crossings, veerings and exceptional points.
        "track": for polynomial families with ``p_eval``, above all large sparse ones: each
        branch steps from value to value by a nonlinear Arnoldi corrector with a reused
        shift-invert factorisation (a band LU for one-dimensional meshes), halving where its
        eigenvector strays from the prediction, and hands intervals with an EP to the
        arclength method (:mod:`pathfollow.tracking`). "eig": for small dense polynomial
        families, one batched eigensolve at every value (at 401 values when ``p_eval`` is not
        given, the EPs added to the branches' points), matched to the first-order prediction,
        refined where the match is not clear-cut (:mod:`pathfollow.eigsweep`). Every method
        records the EPs on the path, exactly (:mod:`pathfollow.branchep`), and passes them by
        one convention (:mod:`pathfollow.eigenbranch`).
    **options
        The method's settings, each an error for a method that does not take it: for
        "arclength" the continuation settings and ``max_angle``, ``max_segments``; for "track"
        ``max_angle``, ``max_halvings``, ``renew_after``, ``progress`` and the settings of the
        intervals handed to the arclength method; for "eig" ``progress``, ``max_depth``, ``margin``.

    Examples
    --------
    The rotor (i1) without perturbation: its branches cross at the DPs of the Campbell mesh (p5),
    one of them at ``Omega = 2/3``, ``lambda = 5i/3``:

    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> cd = pf.campbell(rotor6.family(), "Omega", (0.0, 1.0), p_eval=np.linspace(0.0, 1.0, 11), window=(0.0, 4.0))
    >>> cd.status, len(cd.branches)
    ('completed', 4)
    >>> sorted((c.kind, round(c.p, 6), round(c.eigenvalue.imag, 6)) for c in cd.crossings)
    [('crossing', 0.0, 1.0), ('crossing', 0.0, 3.0), ('crossing', 0.666667, 1.666667)]
    """
    fixed = dict(fixed or {})
    if param not in family.params:
        raise InvalidInputError(f"unknown parameter {param!r}; this family has {list(family.params)}")
    if param in fixed:
        raise InvalidInputError(f"{param!r} is swept over the span; do not also give it in fixed")
    try:
        a, b = (float(v) for v in span)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"span must be two numbers (a, b), got {span!r}") from exc
    if not (np.isfinite(a) and np.isfinite(b)) or a == b:
        raise InvalidInputError(f"span must be two different finite numbers, got {span!r}")
    p_eval = None if p_eval is None else _checked_p_eval(p_eval, a, b)
    if n_modes is not None and not (isinstance(n_modes, (int, np.integer)) and not isinstance(n_modes, bool) and n_modes >= 1):
        raise InvalidInputError(f"n_modes must be a positive integer, got {n_modes!r}")
    if method == "auto":  # chosen by size: every eigenvalue of a small model, shift-invert tracking of a large one
        polynomial = isinstance(family, PolynomialFamily)
        small = polynomial and family.degree * family.n <= _EIG_LIMIT
        method = "eig" if small and start is None and k is None else (
            "track" if p_eval is not None and polynomial else "arclength")
    if method not in _METHODS:
        raise InvalidInputError(f"method must be 'auto', {', '.join(map(repr, _METHODS))}, got {method!r}")
    run, accepted = _METHODS[method]
    unknown = sorted(set(options) - accepted)
    if unknown:
        raise InvalidInputError(f"method={method!r} takes no option(s) {unknown}; it takes {sorted(accepted)}")
    values = {**family.resolve(fixed, free=(param,)), param: a}
    if n_modes is not None:
        if window is not None or k is not None or start is not None:
            raise InvalidInputError("n_modes chooses the branches: do not also give window, k or start")
        window, k, shift = _lowest_modes(family, values, n_modes, k_needed=method != "eig")
    if method == "eig":
        if start is not None or k is not None:
            raise InvalidInputError('method="eig" computes every eigenvalue: select branches with window=, not k= or start=')
        branches = run(family, param, values, (a, b), p_eval, window, **options)
    else:
        if start is None:
            lam, U = initial_eigenpairs(family, values, window, k, shift)
            lam, U = _without_rigid_body_modes(family, values, lam, U)
            U = _smooth_start(family, param, values, lam, U, 1e-7)
            start = [(complex(lam[i]), U[:, i]) for i in range(len(lam))]
        branches = run(family, param, values, (a, b), p_eval, start, **options)
    cd = CampbellDiagram(family, param, (a, b), fixed, branches)
    failed = [br for br in branches if br.status != "completed"]
    if failed:
        warnings.warn(f"campbell: {cd.message}", PathfollowWarning, stacklevel=2)
    return cd
