"""Eigenvalue branches of small dense polynomial families at given parameter values, by
predictor-corrector tracking: the corrector is a full eigensolve at each value, the
predictor the first-order Taylor step ``lam + dp dlam/dp`` from left and right eigenvectors.

Consecutive values are matched by the Hungarian method on the distance to the predicted
eigenvalues plus ``1 - MAC``; a match that is not clear-cut (second-best cost within a
factor of the best) is refined by inserting midpoints, so identity is decided where the
prediction is accurate. Refinement stops where halving the step no longer sharpens the
match: near an exceptional point, where two eigenvectors are nearly parallel and identity
is a convention. Values on a multiple eigenvalue get the eigenvector basis that continues
smoothly. The clear-cut matches of all intervals are found at once (:func:`_clear_cut`, in
the eigensolves' column order), and only the others are matched one by one.

Exceptional points on the path are found where a pair of branches reaches or leaves a
symmetry axis of the spectrum together (a conjugate pair becoming two real eigenvalues, a
Krein collision on the imaginary axis), located by the discriminant ``(lam_i - lam_j)^2`` of
the pair (analytic, changing sign linearly there: the zero of its cubic through four values),
refined exactly by the Jordan-chain Newton
(:mod:`pathfollow.branchep`), and passed by the arclength method's convention (the branch
leaves the EP in the direction ``i (lam_before - lam_EP)``), so every method agrees on them.

The coefficients are evaluated once for all values where they are polynomials in the
parameter (traced exactly, :meth:`PolynomialFamily.expansion`), and the eigensolves are one
batched LAPACK call: about the cost of the eigensolves themselves.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import linear_sum_assignment

from .branchep import BranchEP, refine
from .eigenbranch import clusters, degenerate_slopes
from .errors import InvalidInputError, PathfollowError
from .families import PolynomialFamily
from .linalg import companion_matrix
from .progress import progress_bar

__all__ = ["sweep_dense", "krein_signs"]


class Coefficients:
    """The dense coefficient matrices of a polynomial family at any values of one parameter."""

    def __init__(self, family: PolynomialFamily, param: str, values: Mapping[str, float]) -> None:
        self.family, self.param, self.values = family, param, dict(values)
        self.n, self.d = family.n, family.degree
        self.terms = family.expansion(param, values)
        self.real = self.terms is not None and not any(np.iscomplexobj(t) for t in self.terms)
        self.failure: str | None = None
        self.lower = self._companion()

    def _companion(self) -> np.ndarray | None:
        """``-A_d^{-1} [A_0 ... A_{d-1}]`` (the companion matrix's last block row) as a polynomial in the
        parameter, ``(degree + 1, n, d n)``, when ``A_d`` is constant; None otherwise."""
        if self.terms is None or len(self.terms[self.d]) != 1:
            return None
        n, d = self.n, self.d
        lead = self.terms[d][0]
        _check_lead(lead[None], self, None)
        blocks = np.zeros((max(len(B) for B in self.terms[:d]), n, d * n), dtype=np.result_type(*self.terms))
        for j, B in enumerate(self.terms[:d]):
            blocks[: len(B), :, j * n : (j + 1) * n] = B
        return -np.linalg.solve(lead[None], blocks)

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
        rows: list[list[np.ndarray]] = []
        for p in ps:
            try:
                rows.append([dense(A) for A in self.family.matrices({**self.values, self.param: p})])
            except PathfollowError as exc:
                self.failure = f"the model could not be evaluated at {self.param} = {p:.12g}: {exc}"
                break
        return np.array(rows).reshape(len(rows), self.d + 1, self.n, self.n)


def _check_lead(lead: np.ndarray, coefs: Coefficients, ps: np.ndarray | None) -> None:
    """The leading coefficients ``(N, n, n)`` (at ``ps``; constant for None) are invertible, or an error."""
    rcond = 1 / np.linalg.cond(lead)
    if not np.all(rcond > 1e3 * np.finfo(float).eps):
        at = "" if ps is None else f" at {coefs.param} = {ps[int(np.argmin(rcond))]:.12g}"
        raise InvalidInputError(
            f"the leading coefficient A_{coefs.d} is singular{at} (infinite eigenvalues): "
            'method="eig" needs an invertible one; use method="arclength" for this family'
        )


def spectra(coefs: Coefficients, ps: np.ndarray):
    """Every eigenpair at each of ``ps``: eigenvalues ``(N, d n)`` and unit eigenvectors ``(N, n, d n)``, from
    one batched eigensolve of the companion matrices (monic after dividing by the leading coefficient)."""
    n, d = coefs.n, coefs.d
    if coefs.lower is not None:  # (Horner's rule in the parameter; for one value on one matrix, not a batch)
        x = ps[0] if len(ps) == 1 else ps[:, None, None]
        lower = coefs.lower[-1] + 0 * x
        for B in coefs.lower[-2::-1]:
            lower = lower * x + B
        lower = lower[None] if len(ps) == 1 else lower
    else:
        mats = coefs.at(ps)
        if len(mats) == 0:
            raise PathfollowError(coefs.failure)
        _check_lead(mats[:, d], coefs, ps)
        lower = -np.linalg.solve(mats[:, d], np.concatenate(list(mats[:, :d].transpose(1, 0, 2, 3)), axis=2))
    C = companion_matrix(lower)
    # (real arrays when every eigenvalue is real; one matrix is faster unbatched)
    lam, Z = np.linalg.eig(C) if len(C) > 1 else (x[None] for x in np.linalg.eig(C[0]))
    lam, U = lam.astype(complex, copy=False), Z[:, :n].astype(complex, copy=False)
    return lam, U / np.linalg.norm(U, axis=1, keepdims=True)


class _Spectrum:
    """All eigenpairs at one value of ``p`` (``slope``: ``dlam/dp``, when asked for)."""

    def __init__(self, p: float, lam: np.ndarray, U: np.ndarray, cols: np.ndarray | None = None) -> None:
        self.p, self.lam, self.U = p, lam, U
        self.cols = np.arange(len(lam)) if cols is None else cols  # (each branch's column in the eigensolve)
        self.slope: np.ndarray | None = None

    def smooth(
        self, family, param: str, values: Mapping[str, float], zero: float = 0.0, tol: float = 1e-7
    ) -> _Spectrum:
        """Multiple eigenvalues (other than the rigid-body modes' within ``zero`` of 0) get the eigenvector
        basis (and slopes) that continue smoothly."""
        self.U = self.U.copy()
        for cluster in clusters(self.lam, tol):
            if zero and np.all(np.abs(self.lam[cluster]) <= zero):
                continue
            try:
                pairs = degenerate_slopes(family, param, {**values, param: self.p}, complex(np.mean(self.lam[cluster])))
            except (PathfollowError, np.linalg.LinAlgError):  # not semisimple (an EP on this value): as it is
                continue
            for idx, (u, slope) in zip(cluster, pairs):
                self.U[:, idx] = u / np.linalg.norm(u)
                if self.slope is not None:
                    self.slope[idx] = slope
        return self

    def with_slopes(self, coefs: Coefficients) -> _Spectrum:
        """First-order slopes ``-v^H L_p u / v^H L_lam u`` from left eigenvectors (of ``L^H``)."""
        n, d, mats = coefs.n, coefs.d, coefs.at(np.array([self.p]))[0]
        # the left null vectors of L(lam) for every eigenvalue at once: the smallest singular vectors of L^H
        Ls = np.einsum("jk,jab->kab", self.lam[None, :] ** np.arange(d + 1)[:, None], mats)
        V = np.linalg.svd(Ls)[0][:, :, -1].T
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
        self.lam, self.U, self.cols = self.lam[cols], self.U[:, cols], self.cols[cols]
        if self.slope is not None:
            self.slope = self.slope[cols]


def _match(
    predicted: np.ndarray, a: _Spectrum, b: _Spectrum, scale: float, zero: float = 0.0
) -> tuple[np.ndarray, float]:
    """Assignment of ``b``'s eigenpairs to the predicted eigenvalues of ``a``'s branches, and its
    ambiguity: the largest ratio of a branch's assigned cost to its second-best one, over the branches
    not at 0 (within ``zero``) at both ends: rigid-body modes, whose identity is rounding."""
    mac = np.abs(a.U.conj().T @ b.U)
    cost = np.abs(predicted[:, None] - b.lam[None, :])
    cost *= 1 / scale
    cost += 1 - mac * mac
    best = cost.argmin(axis=1)
    if cost.shape[1] < 2:
        return best, 0.0
    if len(set(best.tolist())) == len(best):  # row minima in distinct columns: that is the assignment
        cols = best
        two = np.partition(cost, 1, axis=1)
        ratio = two[:, 0] / np.maximum(two[:, 1], 1e-300)
    else:
        cols = linear_sum_assignment(cost)[1]
        rows = np.arange(len(cols))
        chosen = cost[rows, cols]
        cost[rows, cols] = np.inf
        ratio = chosen / np.maximum(cost.min(axis=1), 1e-300)
    if zero:
        ratio = ratio[(np.abs(predicted) > zero) | (np.abs(b.lam[cols]) > zero)]
    return cols, float(ratio.max()) if ratio.size else 0.0


def _clear_cut(
    lam: np.ndarray, U: np.ndarray, p: np.ndarray, scale: float, zero: float, margin: float, rounds: int = 2
):
    """The matches of :func:`_sweep` for all intervals at once, in the eigensolves' column order:
    ``sigma[i]``, the column at ``p[i + 1]`` of each column at ``p[i]``, and ``clear[i]``, whether that match is
    the one the sweep makes without refining (row minima in distinct columns, ambiguity below ``1 / margin``)
    given ``sigma[i - 1]``. The secant prediction needs the previous match: it starts from the zeroth-order one
    and is redone with the result, up to ``rounds`` times; where a match is still unsettled it is not clear."""
    mac = np.swapaxes(U[:-1], 1, 2).conj() @ U[1:]
    base = 1 - (mac.real**2 + mac.imag**2)  # (N - 1, m, m)
    cost = np.abs(lam[:-1, :, None] - lam[1:, None, :]) / scale + base
    sigma = cost.argmin(axis=2)
    clear = np.zeros(len(sigma), dtype=bool)
    if len(sigma) < 2 or lam.shape[1] < 2:
        return sigma, clear
    ratio = ((p[2:] - p[1:-1]) / (p[1:-1] - p[:-2]))[:, None]
    for _ in range(rounds):
        before = np.take_along_axis(lam[:-2], np.argsort(sigma[:-1], axis=1), axis=1)  # (each column's at p[i - 1])
        predicted = lam[1:-1] + (lam[1:-1] - before) * ratio
        cost = np.abs(predicted[:, :, None] - lam[2:, None, :]) / scale + base[1:]
        new = cost.argmin(axis=2)
        settled = np.ones(len(new), dtype=bool)  # (computed from the final sigma[i - 1])
        settled[1:] = np.all(new[:-1] == sigma[1:-1], axis=1)
        sigma[1:] = new
        if settled.all():
            break
    best = np.take_along_axis(cost, new[:, :, None], axis=2)[:, :, 0]
    np.put_along_axis(cost, new[:, :, None], np.inf, axis=2)
    worst = best / np.maximum(cost.min(axis=2), 1e-300)  # (each branch's cost over its second-best one)
    if zero:
        worst = np.where(
            (np.abs(predicted) > zero) | (np.abs(np.take_along_axis(lam[2:], new, axis=1)) > zero), worst, 0
        )
    distinct = np.all(np.diff(np.sort(new, axis=1), axis=1) != 0, axis=1)
    clear[1:] = settled & distinct & (worst.max(axis=1) * margin <= 1)
    return sigma, clear


def sweep_dense(
    family: PolynomialFamily,
    param: str,
    values: Mapping[str, float],
    p_eval: ArrayLike,
    max_depth: int = 12,
    margin: float = 2.0,
    progress: bool | None = None,
    max_rounds: int = 4,
    rigid: bool = False,
):
    """Matched branches at ``p_eval``: eigenvalues ``(N, m)``, unit eigenvectors ``(N, n, m)``, the EPs on the
    path (each with ``branches``), columns in branch order, the start sorted by ``(Im, Re)``, and None or why
    the sweep stopped early (a model that cannot be evaluated beyond some value: ``N`` is then the values before).

    The prediction is the first-order Taylor step at the start and the secant through the two previous
    values afterwards (both second-order accurate). A match is clear-cut when every branch's
    second-best cost is at least ``margin`` times its assigned one.

    Fewer than 99 intervals are matched on their even subdivision into 200 or more. The result is checked
    against the spectrum's symmetry: in a real family the branch holding the
    conjugate of a branch's eigenvalue can change only at an EP of the pair. An interval where it does
    otherwise was matched wrongly (a grid too coarse for the EPs in it): the sweep is redone with three
    more values in each such interval, up to ``max_rounds`` times, and the result says so if it still fails.
    """
    wanted = np.asarray(p_eval, dtype=float)
    # identity is decided on at least 200 intervals when fewer than 99 are asked for (their even subdivision)
    parts = int(np.ceil(200 / (len(wanted) - 1))) if 1 < len(wanted) < 100 else 1
    grid = (
        wanted
        if parts == 1
        else np.r_[(wanted[:-1, None] + np.outer(np.diff(wanted), np.arange(parts) / parts)).ravel(), wanted[-1]]
    )
    for _ in range(max_rounds):
        lam, U, eps, failure = _sweep(family, param, values, grid, max_depth, margin, progress, rigid)
        bad = _unsymmetric(lam, grid[: len(lam)], eps)
        if not bad:
            break
        extra = [grid[k] + (grid[k + 1] - grid[k]) * f for k in bad for f in (0.25, 0.5, 0.75)]
        grid = np.array(sorted({*grid.tolist(), *extra}, reverse=bool(wanted[-1] < wanted[0])))
    else:
        where = ", ".join(f"({grid[k]:.6g}, {grid[k + 1]:.6g})" for k in bad[:3])
        failure = failure or (
            f"identity uncertain between {param} = {where}: the conjugate pairs change without an EP "
            "(use a finer wanted, or method='arclength')"
        )
    rows = np.flatnonzero(np.isin(grid[: len(lam)], wanted))
    return lam[rows], U[rows], eps, failure


def _unsymmetric(lam: np.ndarray, p: np.ndarray, eps: list[BranchEP]) -> list[int]:
    """Intervals where, for a real family (eigenvalues in conjugate pairs at every value), the branch holding
    the conjugate of a complex branch's eigenvalue changes without an EP of it in between."""
    if len(lam) < 2:
        return []
    tol = 1e-6 * max(1.0, float(np.max(np.abs(lam))))
    dist = np.abs(lam[:, :, None] - lam[:, None, :].conj())  # (N, m, m): |lam_i - conj(lam_j)|
    if np.any(dist.min(axis=2) > tol):
        return []  # the branches are not closed under conjugation (a complex family): nothing to check
    partner = np.argmin(dist, axis=2)
    # a complex eigenvalue whose conjugate one branch alone holds (not a doublet's: there either would do)
    complex_ = (np.abs(lam.imag) > tol) & (np.sum(dist <= tol, axis=2) == 1)
    bad = []
    for k in np.flatnonzero(np.any((partner[1:] != partner[:-1]) & complex_[1:] & complex_[:-1], axis=1)):
        lo, hi = min(p[k], p[k + 1]), max(p[k], p[k + 1])
        changed = np.flatnonzero((partner[k + 1] != partner[k]) & complex_[k + 1] & complex_[k])
        explained = {i for ep in eps if lo <= ep.p <= hi for i in ep.branches}
        if not set(changed.tolist()) <= explained:
            bad.append(int(k))
    return bad


def _sweep(family: PolynomialFamily, param, values, p_eval, max_depth, margin, progress, rigid):
    """One predictor-corrector sweep (:func:`sweep_dense` without the symmetry check)."""
    coefs = Coefficients(family, param, values)
    lam_all, U_all = spectra(coefs, p_eval)
    failure = coefs.failure
    p_eval = p_eval[: len(lam_all)]  # (up to where the model could be evaluated)
    scale = max(1.0, float(np.max(np.abs(lam_all))))
    # rigid-body modes: eigenvalues at 0 (defective; rounding splits them by about sqrt(eps) of the scale)
    zero = 1e-6 * scale if rigid else 0.0

    # the values with a (numerically) multiple eigenvalue, all at once: only they need a smooth basis
    gaps = np.abs(lam_all[:, :, None] - lam_all[:, None, :]) + np.where(np.eye(lam_all.shape[1], dtype=bool), np.inf, 0)
    close = gaps <= 1e-7 * np.maximum(1.0, np.abs(lam_all))[:, :, None]
    if rigid:
        close &= (np.abs(lam_all) > zero)[:, :, None]
    multiple = np.any(close, axis=(1, 2))
    for k in np.flatnonzero(multiple):
        U_all[k] = _Spectrum(p_eval[k], lam_all[k], U_all[k]).smooth(family, param, values, zero).U

    # the clear-cut matches, found for all intervals at once, are taken as they are; the others are matched one
    # by one, refined where ambiguous: their midpoints and quarter points are solved for at once beforehand
    sigma, clear = _clear_cut(lam_all, U_all, p_eval, scale, zero, margin)
    ends = np.flatnonzero(~clear[1:]) + 1
    mids = (p_eval[ends] + p_eval[ends + 1]) / 2
    points = np.r_[mids, (p_eval[ends] + mids) / 2, (mids + p_eval[ends + 1]) / 2]
    solved = dict(zip(points.tolist(), zip(*spectra(coefs, points)))) if points.size and coefs.terms is not None else {}

    def spectrum(k: int | None, p: float = np.nan, slopes: bool = False) -> _Spectrum:
        if k is None:
            s = _Spectrum(p, *(solved[p] if p in solved else (x[0] for x in spectra(coefs, np.array([p])))))
        else:
            s = _Spectrum(p_eval[k], lam_all[k], U_all[k])  # (take and smooth make new arrays)
        s = s.with_slopes(coefs) if slopes else s
        return s.smooth(family, param, values, zero) if k is None or (slopes and multiple[k]) else s

    first = spectrum(0, slopes=True)
    first.take(np.lexsort((first.lam.real, first.lam.imag)))
    out, trail = [first], [first]  # the output values' spectra; all matched ones (refinements included), in order

    band = 1e-8 * scale
    on_axes = lambda lam: np.stack([np.abs(lam.imag) <= band, np.abs(lam.real) <= band])

    def tangent(a: _Spectrum, b: _Spectrum) -> np.ndarray:
        """The first-order prediction from ``a``'s slopes (computed, in ``a``'s branch order, if it has none)."""
        if a.slope is None:
            b0 = spectrum(None, a.p, slopes=True)
            cost = np.abs(a.lam[:, None] - b0.lam[None, :]) + (1 - np.abs(a.U.conj().T @ b0.U) ** 2)
            b0.take(linear_sum_assignment(cost)[1])
            a.slope = b0.slope
        assert a.slope is not None
        return a.lam + (b.p - a.p) * a.slope

    def advance(
        prev: _Spectrum | None, a: _Spectrum, b: _Spectrum, depth: int, parent: float, stalls: int = 0
    ) -> _Spectrum:
        if prev is not None:
            predicted = a.lam + (a.lam - prev.lam) * (b.p - a.p) / (a.p - prev.p)
        else:
            predicted = tangent(a, b)
        cols, ambiguity = _match(predicted, a, b, scale, zero)
        # refine while the match is not clear-cut and halving sharpens it (the ratio drops ~4x per halving); where
        # it does not, three levels more unless a branch reaches or leaves an axis (an EP on the path, where
        # identity is a convention): a sharp veering needs a step below its width before the ratio drops
        sharper = ambiguity < 0.8 * parent
        if (
            ambiguity * margin > 1
            and depth < max_depth
            and (sharper or stalls < 3 and not np.any(on_axes(a.lam) != on_axes(b.lam[cols])))
        ):
            stalls = 0 if sharper else stalls + 1
            mid = advance(prev, a, spectrum(None, (a.p + b.p) / 2), depth + 1, ambiguity, stalls)
            return advance(a, mid, b, depth + 1, ambiguity, stalls)
        b.take(cols)
        trail.append(b)
        return b

    settled = False  # whether the last match was sigma's (the one its successor's prediction assumed)
    for k in progress_bar(range(1, len(p_eval)), desc="eig sweep", unit="value", progress=progress):
        cols = sigma[k - 1][out[-1].cols]
        if settled and clear[k - 1]:
            b = _Spectrum(p_eval[k], lam_all[k, cols], U_all[k][:, cols], cols)
            trail.append(b)
        else:
            b = advance(out[-2] if k > 1 else None, out[-1], spectrum(k), 0, np.inf)
        out.append(b)
        settled = b.cols is cols or bool(np.all(b.cols == cols))
    # EPs are sought on every matched value, the refinements too (where the match was ambiguous: near them)
    rows = {id(s): r for r, s in enumerate(trail)}
    lam, U = np.array([s.lam for s in trail]), np.array([s.U for s in trail])
    if rigid:  # the branches from 0 are rigid-body modes, not followed
        moving = np.abs(lam[0]) > zero
        lam, U = lam[:, moving], U[:, :, moving]
    sample = lambda q: spectra(coefs, np.array([q]))[0][0]
    eps = _path_eps(family, param, values, np.array([s.p for s in trail]), lam, U, scale, sample)
    keep = [rows[id(s)] for s in out]
    return lam[keep], U[keep], eps, failure


def _path_eps(
    family: PolynomialFamily, param, values, p, lam: np.ndarray, U: np.ndarray, scale: float, sample
) -> list[BranchEP]:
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
                partners = [
                    int(j)
                    for j in changing
                    if j > i
                    and (int(i), int(j)) not in done
                    and abs(lam[side, j] - mirror[axis](lam[side, i])) <= 1e3 * band
                ]
                if partners:
                    done.add((int(i), partners[0]))
                    ep = _ep_between(family, param, values, p, lam, U, on, k, int(i), partners[0], found)
                    found += [ep] if ep is not None else []
    for ep in list(found):  # an EP on an output value and a second one of the pair beside it
        second = _beside(family, param, values, p, lam, U, on, ep, found)
        if second is not None:
            found.append(second)
    return found + _bubbles(family, param, values, p, lam, U, on, scale, sample)


def _beside(family: PolynomialFamily, param, values, p, lam, U, on, ep: BranchEP, found) -> BranchEP | None:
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


def _rematch(lam, U, on, p, k: int, ep: BranchEP, param: str) -> None:
    """The columns from ``p[k + 1]`` on re-assigned past ``ep`` (between ``p[k]`` and ``p[k + 1]``): the pair's
    eigenvalues predicted there by the square-root law ``lam_EP +- sqrt(gamma (p - p_EP))`` of the EP, the
    other branches' by the secant, matched by the Hungarian method. (The predictor of the sweep extrapolates
    across the EP, where it is wrong; the pair's order within itself is the convention's business.)"""
    a, (i, j) = k + 1, ep.branches
    gamma = complex(ep.point.splitting.get(param, np.nan)) if ep.point is not None else np.nan
    if not np.isfinite(gamma) or a >= len(p):
        return
    predicted = lam[k] + ((lam[k] - lam[k - 1]) * (p[a] - p[k]) / (p[k] - p[k - 1]) if k >= 1 else 0.0)
    root = np.sqrt(gamma * (p[a] - ep.p))
    predicted[[i, j]] = ep.eigenvalue + root, ep.eigenvalue - root
    perm = linear_sum_assignment(np.abs(predicted[:, None] - lam[a][None, :]))[1]
    pair = {int(perm[i]), int(perm[j])}
    others = np.ones(len(perm), dtype=bool)
    others[[i, j]] = False
    if pair != {i, j} or np.any(perm[others] != np.flatnonzero(others)):
        lam[a:], U[a:], on[:, a:] = lam[a:, perm], U[a:, :, perm], on[:, a:, perm]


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


def _bubbles(family: PolynomialFamily, param, values, p, lam, U, on, scale, sample) -> list[BranchEP]:
    """Pairs of EPs between two values: a pair on one axis at both (or off it, mirror images) whose
    discriminant ``D = (lam_i - lam_j)^2`` changes sign and back in between. Candidates are where a parabola
    through three values around the interval dips through zero; the spectrum at its vertex
    (``sample(q)``, every eigenvalue at ``q``) decides, and each EP is refined in its half. Across the two
    the branches exchange their order along the axis (the convention, applied twice)."""
    found: list[BranchEP] = []
    N, m = lam.shape
    if N < 3:
        return found
    iu, ju = np.triu_indices(m, 1)
    D_all = ((lam[:, iu] - lam[:, ju]) ** 2).real  # (N, pairs)
    sign = np.sign(D_all[:-1])
    # intervals where a near pair keeps the sign of D at both ends: only they are looked at further
    ks, cs = np.nonzero((np.abs(D_all[:-1]) <= (0.1 * scale) ** 2) & (sign == np.sign(D_all[1:])) & (sign != 0))
    lo, hi = np.maximum(ks - 1, 0), np.minimum(ks + 2, N - 1)  # the values around each interval
    s_ = sign[ks, cs]
    e_m, e_0, e_1, e_2 = (s_ * D_all[idx, cs] for idx in (lo, ks, ks + 1, hi))
    h = p[ks + 1] - p[ks]  # in units of the interval: t = (p - p[k]) / h
    t_m, t_2 = (p[lo] - p[ks]) / h, (p[hi] - p[ks]) / h
    vertex = np.full(ks.shape, np.nan)
    for (x0, y0), (x1, y1), (x2, y2) in (((t_m, e_m), (0.0, e_0), (1.0, e_1)), ((0.0, e_0), (1.0, e_1), (t_2, e_2))):
        with np.errstate(all="ignore"):  # the parabola through three values (divided differences)
            f01, f12 = (y1 - y0) / (x1 - x0), (y2 - y1) / (x2 - x1)
            a = (f12 - f01) / (x2 - x0)
            b = f01 - a * (x0 + x1)
            c = y0 - a * x0**2 - b * x0
            t = -b / (2 * a)
            dips = (a > 0) & (c - b**2 / (4 * a) < 0) & (t > 0) & (t < 1)
        vertex = np.where(dips & np.isnan(vertex), t, vertex)
    dipping = np.isfinite(vertex)
    for k, c, t in zip(ks[dipping], cs[dipping], vertex[dipping]):
        i, j = int(iu[c]), int(ju[c])
        if not any(on[a, k, i] == on[a, k, j] == on[a, k + 1, i] == on[a, k + 1, j] for a in (0, 1)):
            continue
        t = float(np.clip(t, 0.1, 0.9))
        q = p[k] + t * (p[k + 1] - p[k])
        mean = (1 - t) * (lam[k, i] + lam[k, j]) / 2 + t * (lam[k + 1, i] + lam[k + 1, j]) / 2
        z = sample(q)
        z = z[np.argsort(np.abs(z - mean))[:2]]
        D_q = ((z[0] - z[1]) ** 2).real
        if np.sign(D_q) == sign[k, c]:
            continue  # no bubble there
        # the pair's discriminant and mean at the values around and at q, p increasing
        rows = sorted({max(k - 1, 0), k, k + 1, min(k + 2, N - 1)}, key=lambda r: p[r])
        order = np.argsort(np.r_[p[rows], q])
        x = np.r_[p[rows], q][order]
        D = np.r_[D_all[rows, c], D_q][order]
        means = np.r_[(lam[rows, i] + lam[rows, j]) / 2, z.mean()][order]
        middle = int(np.flatnonzero(order == len(rows))[0])
        pair = []
        for left in (middle - 1, middle):  # (the halves on either side of q)
            guess, lam_guess = _discriminant_zero(x, D, means, left)
            ep = refine(family, param, values, guess, lam_guess, None, bracket=(float(x[left]), float(x[left + 1])))
            ep.branches = (i, j)
            pair.append(ep)
        if not all(ep.success for ep in pair) or abs(pair[0].p - pair[1].p) <= 1e-9 * abs(p[k + 1] - p[k]):
            continue
        found += pair
        last = max(pair, key=lambda ep: ep.p * np.sign(p[-1] - p[0]))
        for kk in (k, k + 1):
            _rematch(lam, U, on, p, kk, last, param)
        _reverse_order(lam, U, on, k, k + 1, i, j)
    return found


def _discriminant_zero(x: np.ndarray, D: np.ndarray, mean: np.ndarray, lo: int) -> tuple[float, complex]:
    """The zero of a pair's discriminant ``D = Re (lam_i - lam_j)^2`` between ``x[lo]`` and ``x[lo + 1]`` and
    the pair's mean there, from their values at ``x`` around it (increasing): both are analytic at an EP, ``D``
    linear through zero, so the zero of their interpolating polynomial (Newton from the linear estimate) is
    accurate to a power of the spacing where the linear one is not; the linear one where that leaves the
    interval, and the mean's polynomial at the zero."""
    a, b = x[lo], x[lo + 1]
    z = float(np.clip(a + D[lo] / (D[lo] - D[lo + 1]) * (b - a), a, b)) if D[lo] != D[lo + 1] else (a + b) / 2
    t, root = (x - a) / (b - a), (z - a) / (b - a)
    try:
        poly, mean_poly = np.linalg.solve(np.vander(t), np.stack([D, mean], axis=1)).T.tolist()
    except np.linalg.LinAlgError:  # (two values at one x)
        return z, complex((1 - root) * mean[lo] + root * mean[lo + 1])
    size, value = float(np.abs(D).max()), np.inf
    for _ in range(8):  # (Horner's rule on floats, with the derivative)
        value = slope = 0.0
        for coefficient in poly:
            slope, value = slope * root + value, value * root + coefficient.real
        if slope == 0 or abs(value) <= 1e-13 * size:
            break
        root -= value / slope
    if not (0.0 <= root <= 1.0 and abs(value) <= 1e-12 * size):
        root = (z - a) / (b - a)
    mean_at = 0j
    for coefficient in mean_poly:
        mean_at = mean_at * root + coefficient
    return float(a + root * (b - a)), complex(mean_at)


def _ep_between(family: PolynomialFamily, param, values, p, lam, U, on, k, i, j, found) -> BranchEP | None:
    """The EP of branches ``i, j`` between ``p[k]`` and ``p[k + 1]``: the zero of the discriminant
    ``(lam_i - lam_j)^2`` (:func:`_discriminant_zero`) as the estimate, Newton on the Jordan chain, the columns past it
    re-matched (:func:`_rematch`) and the convention applied (the branches' tails exchanged in place where
    the matching went the other way). None for no EP, or one in ``found`` already (an EP on an output
    value is seen from both sides)."""
    h = p[k + 1] - p[k]
    rows = np.arange(max(k - 1, 0), min(k + 3, len(p)))[:: 1 if h > 0 else -1]  # (p increasing)
    lo = int(np.flatnonzero(rows == (k if h > 0 else k + 1))[0])
    z, lam_z = _discriminant_zero(
        p[rows], ((lam[rows, i] - lam[rows, j]) ** 2).real, (lam[rows, i] + lam[rows, j]) / 2, lo
    )
    w = (z - p[k]) / h
    mean = (lam[k : k + 2, i] + lam[k : k + 2, j]) / 2
    known = lambda ep: any(abs(e.p - ep.p) <= 1e-9 * max(1.0, abs(ep.p)) and {i, j} == set(e.branches) for e in found)
    # from the discriminant's zero, then across the interval (another EP may be near); in the interval, then in
    # one interval's width beside it (values next to an EP may sit on the wrong side of the axis by rounding)
    for bracket in ((p[k], p[k + 1]), (p[k] - h, p[k + 1] + h)):
        side = min((k, k + 1), key=lambda m: min(abs(lam[m, i].real), abs(lam[m, i].imag)))
        for t, u in ((w, None), (w, U[side, :, i]), (0.5, None), (0.15, None), (0.85, None)):
            # (the null vectors at the estimate, a step closer than an eigenvector beside it, which is off by the
            # square root of the distance; then the eigenvector on the axis' side: one from the side off the axis
            # is no start for a real EP)
            guess = lam_z if t == w else mean[0] + t * (mean[1] - mean[0])
            ep = refine(family, param, values, p[k] + t * h, guess, u, bracket=bracket)
            if ep.success and not known(ep):
                break
        if ep.success and not known(ep):
            break
    if not ep.success or known(ep):
        return None  # no EP (the pair crossed the axis at a value: a DP, or transversally), or a known one
    ep.branches = (int(i), int(j))
    tol = 1e-9 * max(1.0, abs(ep.p))
    # the arclength convention: the branch leaves the EP in the direction i (lam_before - lam_EP)
    step = np.sign(p[-1] - p[0])
    at = np.flatnonzero(np.abs(p - ep.p) <= tol)  # an EP exactly at an output value: both branches hold it
    before = np.flatnonzero(step * (p - ep.p) < -tol)
    after = np.flatnonzero(step * (p - ep.p) > tol)
    if before.size and after.size:
        b, a = before[-1], after[0]
        for kk in (a - 1, a):  # the interval with the EP, and the next (whose prediction extrapolated across it)
            _rematch(lam, U, on, p, kk, ep, param)
        away = 1j * (lam[b, i] - ep.eigenvalue)
        stay = (np.conj(away) * (lam[a, i] - ep.eigenvalue)).real
        if (np.conj(away) * (lam[a, j] - ep.eigenvalue)).real > stay:  # the matching went the other way
            lam[a:, [i, j]], U[a:, :, [i, j]], on[:, a:, [i, j]] = lam[a:, [j, i]], U[a:, :, [j, i]], on[:, a:, [j, i]]
    for m in at:
        assert ep.point is not None  # (converged: it has its Jordan chain)
        lam[m, [i, j]] = ep.eigenvalue
        U[m, :, i] = U[m, :, j] = ep.point.eigenvector / np.linalg.norm(ep.point.eigenvector)
    return ep


def krein_signs(
    family: PolynomialFamily, param: str, values: Mapping[str, float], p: np.ndarray, lam: np.ndarray, U: np.ndarray
):
    """Krein signs ``sign Im(u^H L_lam u)`` of the imaginary eigenvalues of a gyroscopic family (an object
    array ``(N, m)``, None elsewhere), all at once."""
    out = np.full(lam.shape, None, dtype=object)
    gyroscopic = getattr(family, "is_gyroscopic", None)
    if gyroscopic is None or not all(gyroscopic({**values, param: q}) for q in (p[0], p[-1])):
        return out
    mats = Coefficients(family, param, values).at(p)
    on_axis = np.abs(lam.real) <= 1e-9 * np.maximum(1.0, np.abs(lam))
    d = mats.shape[1] - 1
    quad = np.einsum("kni,kjnm,kmi->kji", U.conj(), mats, U)  # u^H A_j u for every value, coefficient, branch
    L_lam = sum(j * lam ** (j - 1) * quad[:, j] for j in range(1, d + 1))
    signs = np.sign(L_lam.imag).astype(int)
    out[on_axis & (signs != 0)] = signs[on_axis & (signs != 0)]
    return out
