"""Continuation of one eigenvalue branch ``L(lam(p); p) u(p) = 0`` in a real parameter.

The eigenpair is continued by pseudo-arclength on the real-ified system
``Re/Im L(lam) u = 0, Re/Im (c^H u - 1) = 0`` in ``x = (Re u, Im u, Re lam, Im lam)``.
The branch passes through semisimple crossings (DPs) keeping its identity. Where two
eigenvalues coalesce with a square-root singularity on the path (a real EP of a real
family, or a Krein collision on the imaginary axis of a Hamiltonian one) both branches of
the real-ified system fold in ``p`` there and are analytic in ``z = sqrt(p - p_EP)``: one
for real ``z``, the other for imaginary ``z``. The branch goes on along the other one, by
this convention: it leaves the EP in the direction ``i (lam_before - lam_EP)``, ``i`` times
the displacement it arrived from. So a real eigenvalue arriving from above leaves with
``Im lam > 0``, one arriving from below with ``Im lam < 0``; a complex one arriving from
``Im lam > 0`` leaves to the real eigenvalue below the EP.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import ArrayLike

from .band import Band
from .branch import Branch
from .branchep import BranchEP, refine
from .continuation import Continuation, other_branch_start, renormalised
from .corrector import Corrector, StepFailure
from .eigenjacobian import EigenJacobian
from .errors import InvalidInputError, PathfollowError, SingularStartError
from .families import Family
from .linalg import null_spaces, real_form
from .results import Result
from .settings import ContinuationSettings
from .system import System

__all__ = ["EigenBranch", "EigenSystem", "follow_eigenvalue", "degenerate_slopes", "rounding_scale"]


class EigenSystem:
    """The real-ified eigenpair system of a family in one parameter, with its exact Jacobian."""

    def __init__(self, family: Family, param: str, values: Mapping[str, float], c: np.ndarray) -> None:
        self.family, self.param, self.values = family, param, dict(values)
        self.n = family.n
        self.c = np.asarray(c, dtype=complex)
        self.weight: float | None = None  # of the normalisation rows, fixed at the first evaluation
        self._band: Band | None = None  # (a narrow band of L's pattern, looked for at the first sparse jac)
        self._band_sought = False

    def _weight(self, L) -> float:
        """The normalisation rows' weight: the largest entry of ``L``, so that in SI units (stiffness 1e12) the
        rows ``c^H u = 1`` are not a 1e-12 of the others (the start's singularity test and LU pivoting would
        see the units, not the problem)."""
        if self.weight is None:
            self.weight = float(abs(L).max()) or 1.0
        return self.weight

    def unpack(self, x: np.ndarray) -> tuple[np.ndarray, complex]:
        n = self.n
        return x[:n] + 1j * x[n : 2 * n], complex(x[2 * n], x[2 * n + 1])

    def pack(self, u: np.ndarray, lam: complex) -> np.ndarray:
        return np.r_[u.real, u.imag, lam.real, lam.imag]

    def at(self, p: float) -> dict[str, float]:
        values = dict(self.values)
        values[self.param] = float(p)
        return values

    def F(self, x: np.ndarray, p: float) -> np.ndarray:
        u, lam = self.unpack(x)
        L = self.family.matrix(lam, self.at(p))
        r = L @ u
        s = self._weight(L) * (np.vdot(self.c, u) - 1.0)
        return np.concatenate([r.real, r.imag, [s.real, s.imag]])

    def jac(self, x: np.ndarray, p: float):
        u, lam = self.unpack(x)
        values = self.at(p)
        L, L_lam, L_p = self.family.evaluate(lam, values, self.param)
        a, b = L_lam @ u, L_p @ u
        n = self.n
        Fp = np.zeros(2 * n + 2)
        Fp[:n], Fp[n : 2 * n] = b.real, b.imag
        c = self._weight(L) * self.c
        if not sp.issparse(L):
            ch = c.conj()[None, :]
            return np.block([[real_form(L), real_form(a[:, None])], [real_form(ch), np.zeros((2, 2))]]), Fp
        return EigenJacobian(L, L_lam, a, c, lam, self._banded(L, L_lam)), Fp

    def _banded(self, L, L_lam):
        """``(band, entries)``: a narrow band of ``L``'s pattern and ``L``, ``L_lam`` on it, or None. The band is
        widened where the pattern grows (a gyroscopic matrix switched on at ``Omega > 0``)."""
        mats = [L, L_lam]
        if self._band is not None:
            entries = self._band.entries(mats)
            if entries is not None:
                return self._band, entries
        elif self._band_sought:
            return None
        band = Band([mats] if self._band is None else [[self._band.pattern], mats])
        self._band, self._band_sought = (band if band.narrow else None), True
        entries = band.entries(mats) if band.narrow else None
        return None if entries is None else (band, entries)


@dataclass(eq=False)
class EigenBranch(Result):
    """One eigenvalue branch over a parameter.

    Attributes
    ----------
    p : ndarray (m,)
        Parameter values (exactly ``p_eval`` when it was given).
    eigenvalue : complex ndarray (m,)
    eigenvector : complex ndarray (m, n)
        Unit 2-norm eigenvectors, phase continuous along the branch.
    krein : object ndarray (m,)
        +1 / -1 where the eigenvalue is imaginary and the family gyroscopic, else None.
    exceptional_points : list of BranchEP
        Exceptional points passed, located exactly by the Jordan-chain Newton
        (:mod:`pathfollow.branchep`); a diagram's branches that meet at one share the record.
    status, message : str
        "completed" when the branch spans the interval; else why it stopped.
    label : str

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> cd = pf.campbell(rotor6.family(), "Omega", (0.0, 1.0), p_eval=np.linspace(0.0, 1.0, 11), window=(0.0, 4.0))
    >>> br = next(b for b in cd.branches if abs(b.eigenvalue[-1] - 2j) < 1e-8)   # lam = i (1 + Omega) (i5)
    >>> br.status, br.p.shape, br.eigenvector.shape, set(br.krein)
    ('completed', (11,), (11, 6), {1})
    >>> bool(np.allclose(br.eigenvalue, 1j * (1 + br.p)))
    True
    """

    p: np.ndarray
    eigenvalue: np.ndarray
    eigenvector: np.ndarray
    krein: np.ndarray
    exceptional_points: list[BranchEP] = field(default_factory=list)
    status: str = "completed"
    message: str = ""
    label: str = ""

    def __repr__(self) -> str:
        """A short summary: label, status, points, parameter and eigenvalue ranges, EPs passed (not the arrays)."""
        head = f"EigenBranch({self.label!r}, " if self.label else "EigenBranch("
        if len(self.p) == 0:
            return f"{head}status={self.status!r}, no points)"
        lam = self.eigenvalue
        return (
            f"{head}status={self.status!r}, {len(self.p)} points, p in [{np.min(self.p):.6g}, {np.max(self.p):.6g}], "
            f"lambda from {complex(lam[0]):.6g} to {complex(lam[-1]):.6g}, exceptional points: "
            f"{len(self.exceptional_points)})"
        )

    __str__ = __repr__

    @property
    def frequency(self) -> np.ndarray:
        """``Im lam``."""
        return self.eigenvalue.imag

    @property
    def decay_rate(self) -> np.ndarray:
        """``Re lam``."""
        return self.eigenvalue.real

    @property
    def damping_ratio(self) -> np.ndarray:
        """``-Re lam / |lam|`` (nan at ``lam = 0``)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return -self.eigenvalue.real / np.abs(self.eigenvalue)

    @property
    def log_decrement(self) -> np.ndarray:
        """``-2 pi Re lam / |Im lam|`` (inf where the branch does not oscillate)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return -2 * np.pi * self.eigenvalue.real / np.abs(self.eigenvalue.imag)

    def whirl(self, pairs, rotation: int = 1, mixed: float = 0.1) -> np.ndarray:
        """ "forward", "backward" or "mixed" at each point, from the orbits of the nodes.

        ``pairs`` are the ``(x, y)`` indices of the lateral displacements of each node; ``rotation`` the sense
        of the shaft's spin (+1: from ``x`` towards ``y``, positive ``Omega`` in the usual models). A node's
        orbit ``x = Re(a e^{lam t})``, ``y = Re(b e^{lam t})`` encloses the signed area ``-pi Im(conj(a) b)``
        times the sign of ``Im lam`` (positive: from ``x`` towards ``y``); the mode whirls forward where the
        nodes' areas add up to the spin's sense, backward where against it, and is "mixed" where nodes whirling
        the other way hold more than ``mixed`` of the total area; "" where the branch does not oscillate.
        """
        pairs = np.asarray(pairs, dtype=int).reshape(-1, 2)
        n = self.eigenvector.shape[1]
        if pairs.size == 0 or pairs.min() < 0 or pairs.max() >= n:
            raise InvalidInputError(f"pairs must hold (x, y) indices of the {n} unknowns, got {pairs.tolist()!r}")
        if rotation not in (1, -1):
            raise InvalidInputError(f"rotation must be +1 or -1, got {rotation!r}")
        a, b = self.eigenvector[:, pairs[:, 0]], self.eigenvector[:, pairs[:, 1]]
        areas = -rotation * np.imag(np.conj(a) * b) * np.sign(self.eigenvalue.imag)[:, None]  # (points, nodes)
        total = areas.sum(axis=1)
        against = np.where(areas * np.sign(total)[:, None] < 0, np.abs(areas), 0.0).sum(axis=1)
        out = np.where(total > 0, "forward", "backward").astype(object)
        out[against > mixed * np.abs(areas).sum(axis=1)] = "mixed"
        out[np.abs(self.eigenvalue.imag) <= 1e-12 * np.maximum(1.0, np.abs(self.eigenvalue))] = ""
        return out


def follow_eigenvalue(
    family: Family,
    param: str,
    span: tuple[float, float],
    lam0: complex,
    u0: np.ndarray,
    fixed: Mapping[str, float] | None = None,
    *,
    p_eval: ArrayLike | None = None,
    max_angle: float = 0.2,
    max_segments: int = 50,
    label: str = "",
    **changes: Any,
) -> EigenBranch:
    """Follow the eigenpair ``(lam0, u0)`` at ``p = span[0]`` to ``p = span[1]``.

    Parameters
    ----------
    family : PolynomialFamily, QuadraticFamily or NonlinearFamily
    param : str
        The continuation parameter.
    span : (float, float)
        Start and end values of ``param`` (the branch starts at ``span[0]``).
    lam0, u0 :
        An eigenpair at ``span[0]`` (corrected by Newton first).
    fixed : mapping, optional
        Values of the other parameters (defaults otherwise).
    p_eval : sequence of float, optional
        Return the branch at exactly these parameter values.
    max_angle : float
        Largest angle (radians) between consecutive eigenvectors and tangents (default 0.2).
    **changes
        Continuation settings (``ds``, ``ds_max``, ...).

    Examples
    --------
    The shaft (e1) with ``kappa = 0.2`` from its eigenvalue ``2i`` at rest; along the branch the
    characteristic polynomial ``(lam^2 + 4 - Omega^2)(lam^2 + 4.2 - Omega^2) + 4 Omega^2 lam^2`` vanishes:

    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import shaft
    >>> br = pf.follow_eigenvalue(shaft.family(), "Omega", (0.0, 1.0), 2j, np.array([1.0, 0.0]), {"kappa": 0.2},
    ...                                                 p_eval=np.linspace(0.0, 1.0, 11))
    >>> lam, Omega = br.eigenvalue, br.p
    >>> br.status, bool(np.allclose((lam**2 + 4 - Omega**2) * (lam**2 + 4.2 - Omega**2) + 4 * Omega**2 * lam**2, 0))
    ('completed', True)
    """
    a, b = (float(v) for v in span)
    if a == b:
        raise InvalidInputError(f"the span must have two different ends, got {span!r}")
    fixed = dict(fixed or {})
    if param in fixed:
        raise InvalidInputError(f"{param!r} is the continuation parameter; do not also give it in fixed")
    values = family.resolve(fixed, free=(param,))
    u0 = np.asarray(u0, dtype=complex).ravel()
    if u0.size != family.n or not np.all(np.isfinite(u0)) or not np.any(u0):
        raise InvalidInputError(f"u0 must be a finite non-zero vector of {family.n} entries")
    direction = 1 if b > a else -1
    width = abs(b - a)
    # the residual of a unit eigenvector cannot drop below rounding in ||L||: large stiff
    # matrices (a fine mesh, ||L|| ~ 1/h^2) need a tolerance relative to it
    scale = rounding_scale(family, complex(lam0), {**values, param: a})
    settings = ContinuationSettings(
        ds=max(min(0.02, width / 40), 1e-9 * width),
        ds_min=1e-10 * max(1.0, width),
        ds_max=width / 20,
        max_angle=max_angle,
        detect_branch_points=False,
        newton_tol=max(1e-10, 1e3 * np.finfo(float).eps * scale),
    )
    settings = settings.updated(direction=direction, stop_at=("fold",), **changes)

    follow = _Follow(family, param, values, (a, b), settings, max_angle)
    follow.run(complex(lam0), u0 / np.linalg.norm(u0), max_segments)
    return _assemble(family, param, values, follow.segments, p_eval, follow.eps, follow.status, follow.message, label)


class _Follow:
    """The segments of one eigenvalue branch (:func:`follow_eigenvalue`): arclength continuation of the
    eigenpair system, a new segment off a multiple eigenvalue and through each real EP."""

    def __init__(
        self,
        family: Family,
        param: str,
        values: Mapping[str, float],
        span: tuple[float, float],
        settings: ContinuationSettings,
        max_angle: float,
    ) -> None:
        self.family, self.param, self.values, self.span = family, param, values, span
        self.settings, self.max_angle = settings, max_angle
        self.direction = 1 if span[1] > span[0] else -1
        # arclength weighs the eigenvalue and the parameter fully and the eigenvector (|u| ~ 1) lightly: where it
        # turns fast (near an EP) the eigenvector-angle check limits the step, not the arclength
        n = family.n
        self.weights = np.r_[np.full(2 * n, 0.01 / (2 * n)), 1.0, 1.0, 1.0]
        self.segments: list = []
        self.eps: list[BranchEP] = []
        self.reach = 1e-5  # the step off a multiple eigenvalue
        self.status, self.message = "completed", ""

    def run(self, lam: complex, u: np.ndarray, max_segments: int) -> None:
        p, tangent = self.span[0], None
        for _ in range(max_segments):
            system = EigenSystem(self.family, self.param, self.values, u / np.vdot(u, u))
            try:
                run = self._continuation(system, system.pack(u / np.vdot(system.c, u), lam), p, tangent)
            except SingularStartError:
                state = self._off_multiple(system, p, lam, u)
            except Exception as exc:
                state = None
                self._fail(f"could not start a segment at {self.param} = {p:.12g}: {exc}")
            else:
                branch = run.run()
                self.segments.append((system, branch.p, branch.x, branch.tangent))
                if branch.status == "completed":
                    return
                if branch.status != "stopped":
                    self.status, self.message = branch.status, branch.message
                    return
                state = self._through(system, run, branch)  # a real EP: on along the other branch through it
            if state is None:
                return
            lam, u, p, tangent = state
        self._fail(f"more than max_segments={max_segments} segments")

    def _fail(self, message: str) -> None:
        self.status, self.message = "failed", message

    def _continuation(self, system: EigenSystem, x: np.ndarray, p: float, tangent) -> Continuation:
        cos_max = np.cos(self.max_angle)

        def renormalise(run) -> np.ndarray | None:
            c = renormalised(system.c, system.unpack(run.x)[0])
            if c is None:
                return None
            system.c = c  # (u keeps c^H u = 1: the point stands as it is)
            return run.x

        def eigenvector_turn(XA, XB) -> str | None:
            ua, ub = system.unpack(XA[:-1])[0], system.unpack(XB[:-1])[0]
            cos = abs(np.vdot(ua, ub)) / (np.linalg.norm(ua) * np.linalg.norm(ub))
            return "the eigenvector turned too much" if cos < cos_max else None

        return Continuation(
            system.F,
            x,
            p,
            (min(self.span), max(self.span)),
            jac=system.jac,
            settings=self.settings,
            update=renormalise,
            step_check=eigenvector_turn,
            tangent=tangent,
            direction=self.direction,
            weights=self.weights,
        )

    def _off_multiple(self, system: EigenSystem, p: float, lam: complex, u: np.ndarray):
        """A start on a multiple eigenvalue: a stub segment off it (by the degenerate perturbation problem).
        A hair beyond may still be too close for the branch to start (an FE model's doublet, split by less
        than its rounding): the step off it then grows tenfold, up to 1 %."""
        segments = self.segments
        if segments and not (len(segments) == 1 and segments[0][3] is None and self.reach < 1e-2):
            return self._fail(f"singular point at {self.param} = {p:.12g}")
        if segments:
            (_, ps, xs, _), self.reach = segments.pop(), 10 * self.reach
            p, (u, lam) = float(ps[0]), system.unpack(xs[0])
        try:
            stub = _off_degenerate_start(
                self.family,
                system,
                self.param,
                self.values,
                p,
                lam,
                u,
                self.settings,
                self.direction,
                self.span,
                self.reach,
            )
        except (StepFailure, PathfollowError) as exc:
            return self._fail(f"could not leave the multiple eigenvalue at {self.param} = {p:.12g}: {exc}")
        segments.append(stub)
        u, lam = system.unpack(stub[2][-1])
        return lam, u, float(stub[1][-1]), None

    def _through(self, system: EigenSystem, run: Continuation, branch: Branch):
        """The EP that stopped ``branch`` (a fold of the real-ified system), refined; the state to go on from
        past it, or None where the span ends there (or the branch cannot pass it)."""
        b, direction, param = self.span[1], self.direction, self.param
        u, lam = system.unpack(branch.x[-1])
        p = float(branch.p[-1])
        lam_before = system.unpack(branch.x[-2])[1] if len(branch) > 1 else lam
        before = float(branch.p[-2]) if len(branch) > 1 else p
        # the fold is located to ~1e-9 in p, the eigenvalue to its square root: refine it first, and leave
        # from the exact EP (a location that strayed onto the departing branch is corrected there too)
        ep = refine(self.family, param, self.values, p, lam, u, bracket=(before, p + (p - before)))
        _place_ep(system, branch, ep)
        u, lam = system.unpack(branch.x[-1])
        p = float(branch.p[-1])
        if direction * (b - p) <= 1e-12 * max(1.0, abs(b)):  # the EP ends the span, or lies just beyond it
            if direction * (p - b) <= 1e-12 * max(1.0, abs(b)):
                self.eps.append(ep)
            else:  # the arriving branch at the end, between its last regular point and the EP
                branch.x[-1] = _near_ep(system, branch.x[-1], p, branch.x[-2], before, b)
            branch.p[-1] = b
            return None
        start = _through_ep(system, run, branch, lam, lam_before, self.settings, direction)
        if start is None:
            return self._fail(f"could not continue through the EP at {param} = {p:.12g}")
        self.eps.append(ep)
        if direction * (start.p - b) > 0:  # the EP lies within the first step of the end
            x_end = _near_ep(system, branch.x[-1], p, start.X[:-1], start.p, b)
            self.segments.append((system, np.array([p, b]), np.array([branch.x[-1], x_end]), None))
            return None
        u, lam = system.unpack(start.X[:-1])
        return lam, u, start.p, start.t


def rounding_scale(family: Family, lam: complex, values: Mapping[str, float]) -> float:
    """The size of the terms of ``L(lam) u`` for a unit ``u`` (``sum_j |lam|^j ||A_j||`` for a polynomial
    family, else ``||L|| + |lam| ||L_lam||``; infinity norms): the residual cannot drop below rounding in it.
    (``||L(lam)||`` itself vanishes at an eigenvalue of a scalar or diagonal model.)"""
    norm = lambda A: float(abs(A).sum(axis=1).max()) if sp.issparse(A) else float(np.abs(A).sum(axis=1).max())
    mats = getattr(family, "matrices", None)
    if mats is not None:
        return sum(abs(lam) ** j * norm(A) for j, A in enumerate(mats(values)))
    return norm(family.matrix(lam, values)) + abs(lam) * norm(family.dlam(lam, values))


def _near_ep(system: EigenSystem, x_ep: np.ndarray, p_ep: float, x_ref: np.ndarray, p_ref: float, q: float):
    """The eigenpair at ``q``, between an EP at ``p_ep`` and a point ``p_ref`` of the same half-branch: the
    square-root law ``x - x_ep ~ sqrt(q - p_ep)`` as the guess, then Newton at fixed ``q``."""
    w = np.sqrt(abs(q - p_ep) / abs(p_ref - p_ep)) if p_ref != p_ep else 0.0
    guess = x_ep + w * (x_ref - x_ep)
    try:
        return newton_at_fixed_p(system, guess, q, max_iter=30, guard=False)[:-1]
    except StepFailure:
        return guess if w == 0.0 else newton_at_fixed_p(system, x_ep, q, max_iter=30, guard=False)[:-1]


def _place_ep(system: EigenSystem, branch, ep: BranchEP) -> None:
    """Put the refined EP in place of the located fold, the arriving segment's last point (in place)."""
    if not ep.success or ep.point is None:
        return
    u = ep.point.eigenvector
    scale = np.vdot(system.c, u)
    if abs(scale) < 1e-3 * np.linalg.norm(system.c) * np.linalg.norm(u):  # the normalisation has lost u
        return
    branch.p[-1] = ep.p
    branch.x[-1] = system.pack(u / scale, ep.eigenvalue)


def _through_ep(system, run, branch, lam, lam_before, settings, direction):
    """First point past an EP on the branch that leaves it, in the direction ``i (lam_before - lam)``.

    The other branch leaves along ``i`` times the ``(u, lam)`` part of the arriving
    branch's tangent (taken at the last regular point), tried with shrinking steps until
    the first point lies beyond the EP and within a few steps of it.
    """
    n = system.n
    outgoing = 1j * (lam_before - lam)

    def orient(phi):
        dlam = complex(phi[2 * n], phi[2 * n + 1])
        return phi if (np.conj(outgoing) * dlam).real >= 0 else -phi

    # the arriving branch is vertical at the EP; its last regular tangent, without dp, approximates it
    # (the tangent computed at the EP itself is not used: the singular tangent system makes it arbitrary)
    t = branch.tangent[-2] if len(branch) > 1 else branch.tangent[-1]
    arriving = np.r_[t[:-1], 0.0] / run.corrector.norm(np.r_[t[:-1], 0.0])
    du, dlam = system.unpack(arriving[:-1])
    phi = np.r_[system.pack(1j * du, 1j * dlam), 0.0]  # orthogonal to ``arriving`` in the weighted norm
    X = np.r_[branch.x[-1], branch.p[-1]]
    for ds in (1e-3, 1e-4, 1e-5):  # a smaller step when the first landed back on the arriving branch or far away
        step = min(settings.ds, ds)
        try:
            first = other_branch_start(
                run.system, settings.updated(ds=step), X, arriving, orient, phi, run.corrector.weights
            )
        except PathfollowError:
            continue
        near = run.corrector.norm(first.X - X) <= 3 * step  # not a point of some other branch on the hyperplane
        if near and direction * (first.p - X[-1]) >= 0:  # the other branch goes on in the same direction
            return first
    return None


def _assemble(family: Family, param, values, segments, p_eval, eps, status, message, label) -> EigenBranch:
    if p_eval is not None:
        p, lams, us, status, message = _dense(segments, np.asarray(p_eval, dtype=float), status, message)
    else:
        p, lams, us = [], [], []
        for k, (system, ps, xs, _) in enumerate(segments):
            first = 1 if k > 0 and p and ps[0] == p[-1] else 0
            for pv, x in zip(ps[first:], xs[first:]):
                u, lam = system.unpack(x)
                p.append(float(pv))
                lams.append(lam)
                us.append(u)
    vectors = np.array([u / np.linalg.norm(u) for u in us], dtype=complex).reshape(-1, family.n)
    branch = eigen_branch(p, lams, vectors, None, eps, status, message, label)
    set_krein_signs(family, param, values, [branch])
    return branch


def eigen_branch(p, lam, vectors: np.ndarray, krein, eps, status: str, message: str, label: str) -> EigenBranch:
    """The :class:`EigenBranch` of these points: ``p`` and ``lam`` as float and complex arrays, the unit
    eigenvectors ``(m, n)`` rotated to a continuous phase (in place, :func:`continuous_phase`); ``krein``
    None leaves every sign unset (for :func:`set_krein_signs`)."""
    p = np.asarray(p, dtype=float)
    continuous_phase(vectors)
    krein = np.full(len(p), None, dtype=object) if krein is None else krein
    return EigenBranch(p, np.asarray(lam, dtype=complex), vectors, krein, eps, status, message, label)


def set_krein_signs(family: Family, param: str, values: Mapping[str, float], branches: list[EigenBranch]) -> None:
    """Every branch's Krein signs, value by value (the family evaluated once per value for all the branches;
    branch by branch, a callable coefficient would run once per branch and value)."""
    for q in dict.fromkeys(float(x) for b in branches for x in b.p):
        at = {**values, param: q}
        for b in branches:
            for k in np.flatnonzero(b.p == q):
                b.krein[k] = family.krein(complex(b.eigenvalue[k]), b.eigenvector[k], at)


def continuous_phase(vectors: np.ndarray) -> None:
    """Rotate each unit eigenvector's phase to align with its predecessor (in place)."""
    if not len(vectors):
        return
    k = int(np.argmax(np.abs(vectors[0])))
    if vectors.shape[1] > 256:  # long vectors: no conjugated copy of them all (a FE model's is 30 MB, 40 ms)
        overlaps = np.array([np.vdot(a, b) for a, b in zip(vectors[:-1], vectors[1:])], dtype=complex)
    else:
        overlaps = np.einsum("ij,ij->i", vectors[:-1].conj(), vectors[1:])
    steps = np.ones(len(vectors), dtype=complex)
    nonzero = overlaps != 0
    steps[1:][nonzero] = np.conj(overlaps[nonzero]) / np.abs(overlaps[nonzero])
    vectors *= (np.exp(-1j * np.angle(vectors[0, k])) * np.cumprod(steps))[:, None]


def _dense(segments, p_eval: np.ndarray, status: str, message: str):
    """The branch at exactly ``p_eval``: Hermite-interpolated from the continuation points and
    their tangents (linearly near a fold), then corrected by Newton at fixed ``p``."""
    ps: list[float] = []
    lams: list[complex] = []
    us: list[np.ndarray] = []
    correctors: dict[int, Corrector] = {}
    for pv in p_eval:
        for system, seg_p, seg_x, seg_t in segments:
            if not min(seg_p[0], seg_p[-1]) <= pv <= max(seg_p[0], seg_p[-1]) or len(seg_p) < 2:
                continue
            order = np.argsort(seg_p)
            j = int(np.clip(np.searchsorted(seg_p[order], pv), 1, len(seg_p) - 1))
            i0, i1 = order[j - 1], order[j]
            p0, p1 = seg_p[i0], seg_p[i1]
            w = 0.0 if p1 == p0 else (pv - p0) / (p1 - p0)
            if w in (0.0, 1.0):  # a computed point (perhaps a degenerate one, where Newton is singular)
                X = np.r_[seg_x[i0 if w == 0.0 else i1], pv]
            else:
                guess = _hermite(seg_x[i0], seg_x[i1], None if seg_t is None else (seg_t[i0], seg_t[i1]), p1 - p0, w)
                corr = correctors.setdefault(id(system), _fixed_p_corrector(system))
                try:
                    X = corr.newton_at_p(guess, pv, max_iter=20)[0]
                except StepFailure as exc:
                    X = _on_semisimple(system, guess, pv)  # exactly at a DP the fixed-p system is singular
                    if X is None:
                        return ps, lams, us, "failed", f"dense output failed at p = {pv:.12g}: {exc}"
            u, lam = system.unpack(X[:-1])
            ps.append(pv)
            lams.append(lam)
            us.append(u)
            break
        else:
            if status == "completed":
                status, message = "failed", f"the branch does not reach p = {pv:.12g}"
            return ps, lams, us, status, message
    return ps, lams, us, status, message


def _on_semisimple(system: EigenSystem, x: np.ndarray, p: float, tol: float = 1e-12) -> np.ndarray | None:
    """Minimum-norm Gauss-Newton at fixed ``p`` from ``x``, for a ``p`` at a semisimple multiple eigenvalue.

    There the eigenpairs with ``c^H u = 1`` form an affine family sharing one eigenvalue, and
    the minimum-norm steps converge to the member nearest the (interpolated) guess: the
    eigenvalue exact, the eigenvector the branch's to the interpolation error.
    """
    for _ in range(20):
        r = system.F(x, p)
        if np.linalg.norm(r) <= tol * max(1.0, float(np.linalg.norm(x))):
            return np.r_[x, p]
        J = system.jac(x, p)[0]
        if isinstance(J, EigenJacobian):
            J = J.matrix()
        step = spla.lsqr(J, r, atol=1e-15, btol=1e-15)[0] if sp.issparse(J) else np.linalg.lstsq(J, r, rcond=None)[0]
        x = x - step
    return None


def _hermite(x0, x1, tangents, h: float, w: float) -> np.ndarray:
    """Cubic Hermite interpolation in ``p`` (linear without usable tangents, e.g. near a fold)."""
    linear = (1 - w) * x0 + w * x1
    if tangents is None or min(abs(tangents[0][-1]), abs(tangents[1][-1])) < 1e-2:
        return linear
    m0, m1 = (t[:-1] / t[-1] for t in tangents)
    h00, h10, h01, h11 = 2 * w**3 - 3 * w**2 + 1, w**3 - 2 * w**2 + w, -2 * w**3 + 3 * w**2, w**3 - w**2
    return h00 * x0 + h10 * h * m0 + h01 * x1 + h11 * h * m1


def _fixed_p_corrector(system: EigenSystem) -> Corrector:
    return Corrector(System(system.F, 2 * system.n + 2, jac=system.jac), ContinuationSettings())


def newton_at_fixed_p(
    system: EigenSystem, x: np.ndarray, p: float, max_iter: int = 20, guard: bool = True
) -> np.ndarray:
    """Newton on the eigenpair system at fixed ``p`` from ``x``; returns ``(x, p)``."""
    return _fixed_p_corrector(system).newton_at_p(x, p, max_iter=max_iter, guard=guard)[0]


def _off_degenerate_start(family: Family, system, param, values, p0, lam0, u0, settings, direction, span, reach=1e-5):
    """Two points, at ``p0`` and ``reach`` of the span beyond, for a start on a semisimple multiple eigenvalue.

    The eigenvalue's first-order slope comes from the degenerate perturbation problem;
    Newton at fixed ``p0 + h`` from ``lam0 + h slope`` then picks the branch of ``u0``.
    """
    slopes = degenerate_slopes(family, param, {**values, param: p0}, lam0)
    _, slope = max(slopes, key=lambda item: abs(np.vdot(item[0], u0)) / np.linalg.norm(item[0]))
    h = direction * reach * max(1.0, abs(span[1] - span[0]))
    x1 = system.pack(u0 / np.vdot(system.c, u0), lam0 + h * slope)
    X1 = newton_at_fixed_p(system, x1, p0 + h, guard=False)
    x0 = system.pack(u0 / np.vdot(system.c, u0), lam0)
    return system, np.array([p0, p0 + h]), np.array([x0, X1[:-1]]), None


def degenerate_slopes(
    family: Family, param: str, values: Mapping[str, float], lam0: complex, tol: float = 1e-7
) -> list[tuple[np.ndarray, complex]]:
    """Smooth eigenvectors and eigenvalue slopes ``dlam/dparam`` at a semisimple multiple eigenvalue.

    With ``U``/``V`` the right/left null spaces of ``L(lam0)``, the slopes are the eigenvalues
    of ``-(V^H L_lam U)^{-1} V^H L_p U``; the returned vectors ``U a`` are the limits of the
    branches' eigenvectors. Returns a list of ``(u, slope)``. The null spaces are those of the
    eigenvalues within ``tol max(1, |lam0|)`` of ``lam0`` (the first-order pencil of the near-null
    singular vectors tells them from a simple eigenvalue close by: in SI units a relative singular
    value cannot): from the SVD when ``L`` is dense, from block inverse iteration on a sparse LU.
    """
    L, L1 = family.matrix(lam0, values), family.dlam(lam0, values)
    U, V, smallest = _null_spaces(L, 1e-6, max(1.0, abs(lam0)) * float(abs(L1).sum(axis=0).max()))
    if U.shape[1]:
        U, V = _within(L, L1, U, V, tol * max(1.0, abs(lam0)))
    if U.shape[1] == 0:
        raise PathfollowError(
            f"lambda = {lam0} is not an eigenvalue at {dict(values)} (smallest singular value {smallest:.3g})"
        )
    Q = V.conj().T @ (L1 @ U)
    R = V.conj().T @ (family.dparam(param, lam0, values) @ U)
    slopes, A = np.linalg.eig(-np.linalg.solve(Q, R))
    return [(U @ A[:, i], complex(slopes[i])) for i in range(U.shape[1])]


def _within(L, L1, U, V, distance: float) -> tuple[np.ndarray, np.ndarray]:
    """The parts of the near-null spaces ``U``, ``V`` of ``L(lam0)`` that belong to eigenvalues within
    ``distance`` of ``lam0``: ``lam0 + mu`` to first order, ``(V^H L U) a = -mu (V^H L_lam U) a``."""
    A, B = V.conj().T @ (L @ U), V.conj().T @ (L1 @ U)
    mu, left, right = sla.eig(A, -B, left=True, right=True)
    keep = np.abs(mu) <= distance
    if np.all(keep):
        return U, V
    return np.linalg.qr(U @ right[:, keep])[0], np.linalg.qr(V @ left[:, keep])[0]


def clusters(lam: np.ndarray, tol: float) -> list[np.ndarray]:
    """Index groups of (numerically) multiple eigenvalues."""
    close = np.abs(lam[:, None] - lam[None, :]) <= tol * np.maximum(1.0, np.abs(lam))[:, None]
    if np.count_nonzero(close) == len(lam):
        return []
    out, used = [], np.zeros(len(lam), dtype=bool)
    for i in np.flatnonzero(close.sum(axis=1) > 1):
        if not used[i]:
            used[close[i]] = True
            out.append(np.flatnonzero(close[i]))
    return out


def _null_spaces(L, tol: float, scale: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Orthonormal right and left null spaces of ``L`` (singular values up to ``tol ||L||``) and the
    smallest singular value. A sparse ``L`` gets block inverse iteration, the block doubled until it
    holds a direction that is not null, null meaning a singular value up to ``tol scale`` (``scale`` in
    eigenvalue units, ``|lam| ||L_lam||``: against ``||L||`` the whole span of an SI model's low modes would
    count, their singular values 1e-8 of the stiffness, and the block would double to the mesh's size)."""
    if not sp.issparse(L):
        left, sigma, right = np.linalg.svd(L)
        k = int(np.sum(sigma <= tol * max(sigma[0], 1.0)))
        return right[len(sigma) - k :].conj().T, left[:, len(sigma) - k :], float(sigma[-1])
    n, scale = L.shape[0], max(min(scale, spla.norm(L, 1)), 1e-300)
    block = min(4, n)
    while True:
        spaces = list(null_spaces(L, block))  # (right and left from one LU)
        fits = [np.linalg.svd((L.conj().T if t else L) @ X, full_matrices=False) for t, X in zip((False, True), spaces)]
        k = min(int(np.sum(sigma <= tol * scale)) for _, sigma, _ in fits)
        if k < block or block == n:
            break
        block = min(2 * block, n)
    U, V = (X @ vh[len(vh) - k :].conj().T for X, (_, _, vh) in zip(spaces, fits))
    return U, V, float(fits[0][1][-1])
