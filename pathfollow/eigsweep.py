"""Eigenvalue branches of small dense polynomial families at given parameter values, by
predictor-corrector tracking: the corrector is a full eigensolve at each value, the
predictor the first-order Taylor step ``lam + dp dlam/dp`` from left and right eigenvectors.

Consecutive values are matched by the Hungarian method on the distance to the predicted
eigenvalues plus ``1 - MAC``; a match that is not clear-cut (second-best cost within a
factor of the best) is refined by inserting midpoints, so identity is decided where the
prediction is accurate. Refinement stops where halving the step no longer sharpens the
match: near an exceptional point, where two eigenvectors are nearly parallel and identity
is a convention. Values on a multiple eigenvalue get the eigenvector basis that continues
smoothly.

Exceptional points on the path are found where a pair of branches reaches or leaves a
symmetry axis of the spectrum together (a conjugate pair becoming two real eigenvalues, a
Krein collision on the imaginary axis), located by the discriminant ``(lam_i - lam_j)^2`` of
the pair (it changes sign linearly there), refined exactly by the Jordan-chain Newton
(:mod:`pathfollow.branchep`), and passed by the arclength method's convention (the branch
leaves the EP in the direction ``i (lam_before - lam_EP)``), so every method agrees on them.

The coefficients are evaluated once for all values where they are polynomials in the
parameter (traced exactly, :meth:`PolynomialFamily.expansion`), and the eigensolves are one
batched LAPACK call: about the cost of the eigensolves themselves.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from .branchep import BranchEP, refine
from .eigenbranch import _clusters, degenerate_slopes
from .errors import InvalidInputError, PathfollowError
from .progress import progress_bar

__all__ = ["sweep_dense", "krein_signs"]


class _Coefficients:
    """The dense coefficient matrices of a polynomial family at any values of one parameter."""

    def __init__(self, family, param: str, values: Mapping[str, float]) -> None:
        self.family, self.param, self.values = family, param, dict(values)
        self.n, self.d = family.n, family.degree
        self.terms = family.expansion(param, values)
        self.real = self.terms is not None and not any(np.iscomplexobj(t) for t in self.terms)

    def at(self, ps: np.ndarray) -> np.ndarray:
        """``(len(ps), d + 1, n, n)``; where the model cannot be evaluated, the values before it, and
        :attr:`failure` says why (None when all could)."""
        self.failure = None
        if self.terms is not None:
            out = np.empty((len(ps), self.d + 1, self.n, self.n), dtype=complex if not self.real else float)
            for j, B in enumerate(self.terms):
                out[:, j] = np.tensordot(ps[:, None] ** np.arange(len(B)), B, axes=1)
            return out
        dense = lambda A: A.toarray() if hasattr(A, "toarray") else np.asarray(A)
        out = []
        for p in ps:
            try:
                out.append([dense(A) for A in self.family.matrices({**self.values, self.param: p})])
            except PathfollowError as exc:
                self.failure = f"the model could not be evaluated at {self.param} = {p:.12g}: {exc}"
                break
        return np.array(out).reshape(len(out), self.d + 1, self.n, self.n)


def _spectra(coefs: _Coefficients, ps: np.ndarray):
    """Every eigenpair at each of ``ps``: eigenvalues ``(N, d n)`` and unit eigenvectors ``(N, n, d n)``, from
    one batched eigensolve of the companion matrices (monic after dividing by the leading coefficient)."""
    mats = coefs.at(ps)
    N, n, d = len(mats), coefs.n, coefs.d
    lead = mats[:, d]
    rcond = 1 / np.linalg.cond(lead)
    if not np.all(rcond > 1e3 * np.finfo(float).eps):
        k = int(np.argmin(rcond))
        raise InvalidInputError(
            f"the leading coefficient A_{d} is singular at {coefs.param} = {ps[k]:.12g} (infinite eigenvalues): "
            'method="eig" needs an invertible one; use method="arclength" for this family'
        )
    if N == 0:
        raise PathfollowError(coefs.failure)
    A = np.zeros((N, d * n, d * n), dtype=mats.dtype)
    A[:, : (d - 1) * n, n:] = np.eye((d - 1) * n)
    lower = -np.linalg.solve(lead, np.concatenate(list(mats[:, :d].transpose(1, 0, 2, 3)), axis=2))
    A[:, (d - 1) * n :] = lower
    lam, Z = np.linalg.eig(A)  # (real arrays when every eigenvalue is real)
    lam, U = lam.astype(complex, copy=False), Z[:, :n].astype(complex, copy=False)
    return lam, U / np.linalg.norm(U, axis=1, keepdims=True), mats


class _Spectrum:
    """All eigenpairs at one value of ``p`` (``slope``: ``dlam/dp``, when asked for)."""

    def __init__(self, p: float, lam: np.ndarray, U: np.ndarray, mats: np.ndarray) -> None:
        self.p, self.lam, self.U, self.mats, self.slope = p, lam, U, mats, None

    def smooth(self, family, param: str, values: Mapping[str, float], tol: float = 1e-7) -> _Spectrum:
        """Multiple eigenvalues get the eigenvector basis (and slopes) that continue smoothly."""
        for cluster in _clusters(self.lam, tol):
            try:
                pairs = degenerate_slopes(family, param, {**values, param: self.p}, complex(np.mean(self.lam[cluster])))
            except (PathfollowError, np.linalg.LinAlgError):  # not semisimple (an EP on this value): as it is
                continue
            for idx, (u, slope) in zip(cluster, pairs):
                self.U[:, idx] = u / np.linalg.norm(u)
                if self.slope is not None:
                    self.slope[idx] = slope
        return self

    def with_slopes(self, coefs: _Coefficients) -> _Spectrum:
        """First-order slopes ``-v^H L_p u / v^H L_lam u`` from left eigenvectors (of ``L^H``)."""
        n, d, mats = coefs.n, coefs.d, self.mats
        V = np.empty_like(self.U)
        for k, lam in enumerate(self.lam):  # the left null vector of L(lam): smallest singular vector of L^H
            L = sum(lam**j * mats[j] for j in range(d + 1))
            V[:, k] = np.linalg.svd(L)[0][:, -1]
        derivs = coefs.family.coefficients
        at = {**coefs.values, coefs.param: self.p}
        D = [derivs[j].derivative(coefs.param, at) for j in range(d + 1)]
        D = [np.zeros((n, n)) if x is None else (x.toarray() if hasattr(x, "toarray") else x) for x in D]
        powers = self.lam[None, :] ** np.arange(d + 1)[:, None]
        vLpu = sum(powers[j] * np.einsum("in,ij,jn->n", V.conj(), D[j], self.U) for j in range(d + 1))
        vLlu = sum(j * powers[j - 1] * np.einsum("in,ij,jn->n", V.conj(), mats[j], self.U) for j in range(1, d + 1))
        with np.errstate(all="ignore"):
            self.slope = np.where(np.abs(vLlu) > 1e-14 * np.abs(vLpu).max(initial=1.0), -vLpu / vLlu, 0.0)
        return self

    def take(self, cols: np.ndarray) -> None:
        self.lam, self.U = self.lam[cols], self.U[:, cols]
        if self.slope is not None:
            self.slope = self.slope[cols]


def _match(predicted: np.ndarray, a: _Spectrum, b: _Spectrum, scale: float) -> tuple[np.ndarray, float]:
    """Assignment of ``b``'s eigenpairs to the predicted eigenvalues of ``a``'s branches, and its
    ambiguity: the largest ratio of a branch's assigned cost to its second-best one."""
    mac = np.abs(a.U.conj().T @ b.U)
    cost = np.abs(predicted[:, None] - b.lam[None, :]) / scale + (1 - mac * mac)
    best = np.argmin(cost, axis=1)
    if len(set(best.tolist())) == len(best):  # row minima in distinct columns: that is the assignment
        cols = best
    else:
        cols = linear_sum_assignment(cost)[1]
    if cost.shape[1] < 2:
        return cols, 0.0
    rows = np.arange(len(cols))
    chosen = cost[rows, cols]
    cost[rows, cols] = np.inf
    second = cost.min(axis=1)
    return cols, float(np.max(chosen / np.maximum(second, 1e-300)))


def sweep_dense(family, param: str, values: Mapping[str, float], p_eval: Sequence[float], keep=None,
                max_depth: int = 12, margin: float = 2.0, progress: bool | None = None):
    """Matched branches at ``p_eval``: eigenvalues ``(N, m)``, unit eigenvectors ``(N, n, m)``, the EPs on the
    path (each with ``branches``), columns in branch order, the start sorted by ``(Im, Re)``, and None or why
    the sweep stopped early (a model that cannot be evaluated beyond some value: ``N`` is then the values before).

    ``keep(lam) -> bool mask`` selects the branches by their starting eigenvalues (all by default). The
    prediction is the first-order Taylor step at the start and the secant through the two previous
    values afterwards (both second-order accurate). A match is clear-cut when every branch's
    second-best cost is at least ``margin`` times its assigned one.
    """
    p_eval = np.asarray(p_eval, dtype=float)
    coefs = _Coefficients(family, param, values)
    lam_all, U_all, mats_all = _spectra(coefs, p_eval)
    failure = coefs.failure
    p_eval = p_eval[: len(lam_all)]  # (up to where the model could be evaluated)
    scale = max(1.0, float(np.max(np.abs(lam_all))))

    def spectrum(k: int | None, p: float | None = None, slopes: bool = False) -> _Spectrum:
        if k is None:
            s = _Spectrum(p, *(x[0] for x in _spectra(coefs, np.array([p]))))
        else:
            s = _Spectrum(p_eval[k], lam_all[k].copy(), U_all[k].copy(), mats_all[k])
        return (s.with_slopes(coefs) if slopes else s).smooth(family, param, values)

    first = spectrum(0, slopes=True)
    order = np.lexsort((first.lam.real, first.lam.imag))
    if keep is not None:
        order = order[np.asarray(keep(first.lam[order]), dtype=bool)]
    first.take(order)
    out = [first]

    def advance(prev: _Spectrum | None, a: _Spectrum, b: _Spectrum, depth: int, parent: float) -> _Spectrum:
        if prev is not None:
            predicted = a.lam + (a.lam - prev.lam) * (b.p - a.p) / (a.p - prev.p)
        else:
            if a.slope is None:  # (a midpoint's): its slopes, its branch order kept
                b0 = spectrum(None, a.p, slopes=True)
                cost = np.abs(a.lam[:, None] - b0.lam[None, :]) + (1 - np.abs(a.U.conj().T @ b0.U) ** 2)
                b0.take(linear_sum_assignment(cost)[1])
                a = b0
            predicted = a.lam + (b.p - a.p) * a.slope
        cols, ambiguity = _match(predicted, a, b, scale)
        # refine while halving sharpens the match (second-order prediction: the ratio drops ~4x per halving)
        if ambiguity * margin > 1 and depth < max_depth and ambiguity < 0.8 * parent:
            mid = advance(prev, a, spectrum(None, (a.p + b.p) / 2), depth + 1, ambiguity)
            return advance(a, mid, b, depth + 1, ambiguity)
        b.take(cols)
        return b

    for k in progress_bar(range(1, len(p_eval)), desc="eig sweep", unit="value", progress=progress):
        out.append(advance(out[-2] if k > 1 else None, out[-1], spectrum(k), 0, np.inf))
    lam = np.array([s.lam for s in out])
    U = np.array([s.U for s in out])
    eps = _path_eps(family, param, values, p_eval, lam, U, scale)
    return lam, U, eps, failure


def _path_eps(family, param, values, p, lam: np.ndarray, U: np.ndarray, scale: float) -> list[BranchEP]:
    """The EPs between output values, refined; the two branches' tails swapped (in place) where the matching
    passed an EP against the arclength convention."""
    band = 1e-8 * scale
    on = np.stack([np.abs(lam.imag) <= band, np.abs(lam.real) <= band])  # (axis: real, imaginary; value; branch)
    mirror = (np.conj, lambda z: -np.conj(z))
    found: list[BranchEP] = []
    # (a swap of two branches' tails leaves the values where some branch changes sides as they are)
    for k in np.flatnonzero(np.any(on[:, 1:] != on[:, :-1], axis=(0, 2))):
        done = set()
        for axis in (0, 1):
            changing = np.flatnonzero(on[axis, k] != on[axis, k + 1])
            for i in changing:
                side = k if not on[axis, k, i] else k + 1  # where the pair is off the axis: mirror images
                partners = [int(j) for j in changing if j > i and (int(i), int(j)) not in done
                            and abs(lam[side, j] - mirror[axis](lam[side, i])) <= 1e3 * band]
                if partners:
                    i, j = int(i), partners[0]
                    done.add((i, j))
                    ep, swapped = _ep_between(family, param, values, p, lam, U, k, i, j, found)
                    found += [ep] if ep is not None else []
                    if swapped:  # (from the first value past the EP: here, or the next one when it is on p[k + 1])
                        a = k + 1 if abs(p[k + 1] - ep.p) > 1e-9 * max(1.0, abs(ep.p)) else k + 2
                        on[:, a:, [i, j]] = on[:, a:, [j, i]]
    for ep in list(found):  # an EP on an output value and a second one of the pair beside it
        second = _beside(family, param, values, p, lam, U, on, ep, found)
        if second is not None:
            found.append(second)
    return found + _bubbles(family, param, values, p, lam, U, on, scale)


def _beside(family, param, values, p, lam, U, on, ep: BranchEP, found) -> BranchEP | None:
    """For an EP exactly at an output value ``p[k]``, a second EP of the same pair between ``p[k]`` and a
    neighbour: where the discriminant there has not the sign that ``D ~ 4 gamma (p - p_EP)`` (``gamma`` the
    EP's splitting coefficient) gives it just beside the EP. Refined; the pair's order reversed across the two."""
    at = np.flatnonzero(np.abs(p - ep.p) <= 1e-9 * max(1.0, abs(ep.p)))
    if not at.size or at[0] in (0, len(p) - 1) or ep.point is None:
        return None
    k, (i, j) = int(at[0]), ep.branches
    gamma = complex(ep.point.splitting.get(param, np.nan)).real
    D = ((lam[:, i] - lam[:, j]) ** 2).real
    for m in (k + 1, k - 1):
        h = p[m] - p[k]
        if not np.isfinite(gamma) or gamma == 0 or np.sign(D[m]) == np.sign(gamma * h):
            continue
        c = (D[m] - 4 * gamma * h) / h**2  # D = 4 gamma (p - p_k) + c (p - p_k)^2 through the value at p[m]
        t = float(np.clip(-4 * gamma / (c * h), 0.0, 1.0))
        guess = lam[k, i] + t * ((lam[m, i] + lam[m, j]) / 2 - lam[k, i])
        second = refine(family, param, values, p[k] + t * h, guess, None, bracket=(p[k], p[m]))
        tol = 1e-9 * max(1.0, abs(second.p))
        if not second.success or any(abs(e.p - second.p) <= tol and {i, j} == set(e.branches) for e in found):
            return None
        second.branches = (i, j)
        _reverse_order(lam, U, on, min(k, m) - 1 if m > k else m, max(k, m) + 1 if m < k else m, i, j)
        return second
    return None


def _reverse_order(lam, U, on, before: int, after: int, i: int, j: int) -> None:
    """Across two EPs of a pair between ``before`` and ``after`` the convention, applied twice, reverses the
    pair's order along its axis (across it, for mirror images off the axis): their tails exchanged if not."""
    if before < 0 or after >= len(lam):
        return
    a = 0 if on[0, before, i] == on[0, before, j] else 1
    real_part = (a == 0) == bool(on[a, before, i])
    along = (lambda z: z.real) if real_part else (lambda z: z.imag)
    if np.sign(along(lam[before, i] - lam[before, j])) == np.sign(along(lam[after, i] - lam[after, j])):
        lam[after:, [i, j]] = lam[after:, [j, i]]
        U[after:, :, [i, j]] = U[after:, :, [j, i]]
        on[:, after:, [i, j]] = on[:, after:, [j, i]]


def _bubbles(family, param, values, p, lam, U, on, scale) -> list[BranchEP]:
    """Pairs of EPs between two output values: a pair on one axis at both (or off it, mirror images) whose
    discriminant ``D = (lam_i - lam_j)^2`` dips through zero in between (a cubic through the four values
    around the interval has two roots in it; tried where ``|D|`` has a local minimum). Each EP is refined;
    across the two the branches exchange their order along the axis (the convention, applied twice)."""
    found: list[BranchEP] = []
    N, m = lam.shape
    if N < 3:
        return found
    iu, ju = np.triu_indices(m, 1)
    D_all = ((lam[:, iu] - lam[:, ju]) ** 2).real  # (N, pairs)
    size = np.abs(D_all)
    lo, hi = np.r_[0, np.arange(N - 2)], np.r_[np.arange(2, N), N - 1]  # the values around each interval
    sign = np.sign(D_all[:-1])
    e_m, e_0, e_1, e_2 = (sign * D_all[idx] for idx in (lo, slice(0, -1), slice(1, None), hi))
    dips = np.zeros(e_0.shape, dtype=bool)
    for a, b, c, shift in ((e_m, e_0, e_1, 1.0), (e_0, e_1, e_2, 0.0)):  # parabolas through three values
        curve, slope = (a + c - 2 * b) / 2, (c - a) / 2
        with np.errstate(all="ignore"):
            vertex = -slope / (2 * curve)
            dips |= (curve > 0) & (b - slope**2 / (4 * curve) < 0) & (vertex + shift > -0.5) & (vertex + shift < 1.5)
    candidates = (size[:-1] <= (0.1 * scale) ** 2) & (sign == np.sign(D_all[1:])) & (sign != 0) & dips
    for k, c in zip(*np.nonzero(candidates)):
        i, j = int(iu[c]), int(ju[c])
        axes = [a for a in (0, 1) if on[a, k, i] == on[a, k, j] == on[a, k + 1, i] == on[a, k + 1, j]]
        if not axes:
            continue
        D = ((lam[:, i] - lam[:, j]) ** 2).real
        ks = np.arange(max(k - 1, 0), min(k + 2, N - 1) + 1)
        t = (p[ks] - p[k]) / (p[k + 1] - p[k])
        roots = np.roots(np.polyfit(t, D[ks], len(ks) - 1))
        inside = np.sort([r.real for r in roots if abs(r.imag) <= 1e-9 and 0 < r.real < 1])
        if len(inside) != 2:
            continue
        mean = (lam[k, i] + lam[k, j]) / 2, (lam[k + 1, i] + lam[k + 1, j]) / 2
        pair = []
        for r in inside:
            ep = refine(family, param, values, p[k] + r * (p[k + 1] - p[k]), mean[0] + r * (mean[1] - mean[0]), None,
                        bracket=(p[k], p[k + 1]))
            ep.branches = (i, j)
            pair.append(ep)
        if not all(ep.success for ep in pair) or abs(pair[0].p - pair[1].p) <= 1e-9 * abs(p[k + 1] - p[k]):
            continue
        found += pair
        _reverse_order(lam, U, on, k, k + 1, i, j)
    return found


def _ep_between(family, param, values, p, lam, U, k, i, j, found) -> tuple[BranchEP | None, bool]:
    """The EP of branches ``i, j`` between ``p[k]`` and ``p[k + 1]``: the zero of the discriminant
    ``(lam_i - lam_j)^2`` (linear there) as the estimate, Newton on the Jordan chain, the convention
    (the branches' tails exchanged in place where the matching went the other way: returns whether).
    None for no EP, or one in ``found`` already (an EP on an output value is seen from both sides)."""
    D = (lam[k : k + 2, i] - lam[k : k + 2, j]) ** 2
    w = float(np.clip(D[0].real / (D[0].real - D[1].real), 0.0, 1.0)) if D[0].real != D[1].real else 0.5
    q = p[k] + w * (p[k + 1] - p[k])
    mean = (lam[k : k + 2, i] + lam[k : k + 2, j]) / 2
    guess = mean[0] + w * (mean[1] - mean[0])
    u = U[k + (w > 0.5), :, i]
    lo, hi = p[max(k - 1, 0)], p[min(k + 2, len(p) - 1)]
    ep = refine(family, param, values, q, guess, u, bracket=(lo, hi))
    tol = 1e-9 * max(1.0, abs(ep.p))
    if not ep.success or any(abs(e.p - ep.p) <= tol and {i, j} == set(e.branches) for e in found):
        return None, False  # no EP (the pair crossed the axis at a value: a DP, or transversally), or a known one
    ep.branches = (int(i), int(j))
    # the arclength convention: the branch leaves the EP in the direction i (lam_before - lam_EP)
    step = np.sign(p[-1] - p[0])
    at = np.flatnonzero(np.abs(p - ep.p) <= tol)  # an EP exactly at an output value: both branches hold it
    before = np.flatnonzero(step * (p - ep.p) < -tol)
    after = np.flatnonzero(step * (p - ep.p) > tol)
    swapped = False
    if before.size and after.size:
        b, a = before[-1], after[0]
        away = 1j * (lam[b, i] - ep.eigenvalue)
        stay = (np.conj(away) * (lam[a, i] - ep.eigenvalue)).real
        swapped = bool((np.conj(away) * (lam[a, j] - ep.eigenvalue)).real > stay)
        if swapped:  # the matching went the other way: the branches' tails exchanged
            lam[a:, [i, j]] = lam[a:, [j, i]]
            U[a:, :, [i, j]] = U[a:, :, [j, i]]
    for m in at:
        lam[m, [i, j]] = ep.eigenvalue
        U[m, :, i] = U[m, :, j] = ep.point.eigenvector / np.linalg.norm(ep.point.eigenvector)
    return ep, swapped


def krein_signs(family, param: str, values: Mapping[str, float], p: np.ndarray, lam: np.ndarray, U: np.ndarray):
    """Krein signs ``sign Im(u^H L_lam u)`` of the imaginary eigenvalues of a gyroscopic family (an object
    array ``(N, m)``, None elsewhere), all at once."""
    out = np.full(lam.shape, None, dtype=object)
    gyroscopic = getattr(family, "is_gyroscopic", None)
    if gyroscopic is None or not all(gyroscopic({**values, param: q}) for q in (p[0], p[-1])):
        return out
    mats = _Coefficients(family, param, values).at(p)
    on_axis = np.abs(lam.real) <= 1e-9 * np.maximum(1.0, np.abs(lam))
    d = mats.shape[1] - 1
    quad = np.einsum("kni,kjnm,kmi->kji", U.conj(), mats, U)  # u^H A_j u for every value, coefficient, branch
    L_lam = sum(j * lam ** (j - 1) * quad[:, j] for j in range(1, d + 1))
    signs = np.sign(L_lam.imag).astype(int)
    out[on_axis & (signs != 0)] = signs[on_axis & (signs != 0)]
    return out
