"""Exceptional points: double eigenvalues with a Jordan block, located by Newton on the Jordan-chain system."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

from .borderedep import bordered_newton
from .errors import InvalidInputError
from .families import Family
from .jordan import JordanSystem, norm1
from .linalg import (
    BORDERED_ORDERING,
    BORDERED_PIVOTING,
    Factorization,
    bordered_singular,
    least_squares,
    null_space,
    real_direction,
)
from .results import Result

__all__ = ["ExceptionalPoint", "locate_ep"]


@dataclass
class ExceptionalPoint(Result):
    """A located exceptional point (or the record of a failed attempt: see ``status``).

    Attributes
    ----------
    params : dict
        All parameter values.
    eigenvalue : complex
        The double eigenvalue.
    eigenvector, generalized_eigenvector : ndarray
        The Jordan chain ``L u = 0``, ``L v + L_lam u = 0`` (``c^H u = 1``, ``c^H v = 0``).
    left_eigenvector : ndarray
        ``w`` with ``w^H L = 0`` (unit norm).
    residual : float
        Relative residual of the chain equations (1-norms).
    iterations : int
        Newton iterations.
    defective : bool
        The double eigenvalue has geometric multiplicity 1 (a DP is not an EP).
    geometric_gap : float
        ``sigma_{n-1}(L) / (max(1, |lam|) |L_lam u|)`` (``|u| = 1``; a bordered equivalent for
        sparse ``L``): a relative distance in eigenvalue units from a double eigenvalue with
        two eigenvectors, zero at a DP and of the order of the distance to the parent DP nearby.
    splitting : dict
        Square-root splitting coefficients ``gamma_k``: near the EP the two eigenvalues are
        ``lam_EP +- sqrt(sum_k gamma_k (p_k - p_k,EP))``.
    free : tuple of str
        The parameters that were solved for.
    status : str
        "converged", "not_converged", "diverged" or "not_defective".
    message : str
    residual_history : list of float
        Relative residual before each Newton iteration (quadratic convergence shows here).
    parent : optional
        The :class:`~pathfollow.epsearch.DiabolicalPoint` it unfolds from (set by ``find_eps``).
    found_by : str
        "newton" (from a guess) or "homotopy" (continued from its DP in the perturbation amplitude).

    Examples
    --------
    Near the EP the eigenvalues split as the square root of the distance (``splitting``):

    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> ep = pf.locate_ep(rotor6.family(), {"Omega": 0.67, "kappa": 0.016, "lambda": 1.67j}, ("Omega", "kappa"),
    ...                   {"delta": 0.01, "nu": 0.02})
    >>> ep.free, ep.success, ep.residual_history[-1] < 1e-13
    (('Omega', 'kappa'), True, True)
    >>> a, b = ep.eigenvalues_near({**ep.params, "Omega": ep.params["Omega"] + 1e-6})
    >>> print(round(abs(a - b) / (2 * abs(ep.splitting["Omega"] * 1e-6) ** 0.5), 6))
    1.0
    """

    params: dict
    eigenvalue: complex
    eigenvector: np.ndarray
    generalized_eigenvector: np.ndarray
    left_eigenvector: np.ndarray
    residual: float
    iterations: int
    defective: bool
    geometric_gap: float
    splitting: dict
    free: tuple
    status: str
    message: str
    residual_history: list = field(default_factory=list)
    parent: Any = None
    found_by: str = "newton"
    SUCCESS = ("converged",)
    _unsaved = ("parent",)  # (a link to the DP record, which links back)

    def eigenvalues_near(self, values: Mapping[str, float]) -> np.ndarray:
        """The two eigenvalues ``lam_EP +- sqrt(sum_k gamma_k dp_k)`` predicted at ``values``."""
        root = np.sqrt(
            complex(sum(g * (float(values[k]) - self.params[k]) for k, g in self.splitting.items() if k in values))
        )
        return np.array([self.eigenvalue + root, self.eigenvalue - root])

    def __repr__(self) -> str:
        coords = ", ".join(f"{k}={self.params[k]:.10g}" for k in self.free)
        return (
            f"ExceptionalPoint({coords}, lambda={self.eigenvalue:.10g}, status={self.status!r}, "
            f"residual={self.residual:.1e})"
        )


def _start_vectors(L: np.ndarray, L1: np.ndarray, real: bool):
    """Right and left null vectors of a dense ``L`` (one SVD) and the generalized vector from the bordered
    system (sparse families start from :func:`~pathfollow.borderedep.borders` instead)."""
    if real:  # (a real double eigenvalue of a real family: real matrices, real vectors)
        L, L1 = L.real, L1.real
    left, _, right = np.linalg.svd(L)
    u, w = right[-1].conj(), left[:, -1]
    c = u / np.vdot(u, u)
    try:
        v = np.linalg.solve(bordered_singular(L, w, c), np.append(-(L1 @ u), 0.0))[:-1]
    except np.linalg.LinAlgError:
        v = np.full(u.shape, np.nan)
    if not np.all(np.isfinite(v)):
        v = np.zeros_like(u)
    return u, (v.real if real else v), w, c


def left_and_gap(L, L1u, L2u, lam: complex, u: np.ndarray, w=None) -> tuple[np.ndarray, float, float]:
    """The unit left null vector ``w`` of ``L`` and ``(gap, floor)``: the second smallest singular value of
    ``L`` (for sparse ``L``, the smallest of the bordered ``[[L, s w], [s u^H, 0]]``) over
    ``s = max(1, |lam|) (|L_lam u| + |lam| |L_lamlam u|) / |u|`` (``L1u``, ``L2u``: the two products), which
    makes it a relative distance in eigenvalue units (zero at a DP; the second derivative keeps ``s`` positive
    where ``L_lam u`` vanishes, as at the EP of ``lam^2 + c lam + k``); ``floor`` is the noise level. One SVD
    when ``L`` is dense; for a sparse one the left vector ``w``, when known, saves an LU."""
    scale = max(1.0, abs(lam)) * (np.linalg.norm(L1u) + abs(lam) * np.linalg.norm(L2u)) / np.linalg.norm(u)
    if not sp.issparse(L):
        left, s, _ = np.linalg.svd(L)  # (one degree of freedom: one eigenvector at most, no DP)
        return left[:, -1], float(s[-2] / scale) if len(s) > 1 else np.inf, float(s[-1] / scale)
    if w is None:
        w = null_space(L, 1, transpose=True)[:, 0]
    n = L.shape[0]
    lu = Factorization(
        bordered_singular(L, scale * w, scale * u / np.linalg.norm(u)), BORDERED_ORDERING, BORDERED_PIVOTING
    )
    y = np.cos(np.arange(1, n + 2) * 0.7).astype(complex)
    for _ in range(3):  # inverse iteration on B^H B for the smallest singular value of B (from above: an EP's
        # is that of L's second smallest, a DP's rounding beside it, and the iteration tells them apart at once)
        y = lu.solve(y / np.linalg.norm(y))
        y = lu.solve(y.conj(), transpose=True).conj()
    return w, float(1.0 / np.sqrt(np.linalg.norm(y)) / scale), float(np.finfo(float).eps)


def ep_record(
    system: JordanSystem, x, values, free, c, iterations, history, status, message, w=None
) -> ExceptionalPoint:
    u, v, lam = system.unpack(x)
    L, L1, L2u, Lpu = system.operators(x, values)
    residual = history[-1] if history else system.relative_residual(x, values)  # (the last one is at x)
    w, gap, floor = left_and_gap(L, L1 @ u, L2u, lam, u, w)
    defective = bool(gap > max(1e-9, 100 * floor))  # (False for a nan gap)
    denominator = np.vdot(w, L1 @ v + 0.5 * L2u)
    with np.errstate(all="ignore"):  # (infinite at a DP, where the denominator vanishes)
        splitting = {k: complex(-np.vdot(w, Lku) / denominator) for k, Lku in Lpu.items()}
    if status == "converged" and not defective:
        status = "not_defective"
        message = f"converged to a double eigenvalue with two eigenvectors (geometric gap {gap:.1e}): a DP, not an EP"
    return ExceptionalPoint(
        dict(values),
        lam,
        u,
        v,
        w,
        residual,
        iterations,
        defective,
        gap,
        splitting,
        tuple(free),
        status,
        message,
        history,
    )


def locate_ep(
    family: Family,
    guess: Mapping[str, Any],
    free: Sequence[str],
    fixed: Mapping[str, float] | None = None,
    *,
    tol: float = 1e-13,
    max_iter: int = 30,
    traced: bool = True,
) -> ExceptionalPoint:
    """Newton's method on the Jordan-chain system from ``guess`` (for a sparse family, on the doubly bordered
    system of :mod:`pathfollow.borderedep`: one LU of size ``n + 2`` a step, as fast at 20,000 degrees of
    freedom as the factorisations of the Campbell diagram).

    Parameters
    ----------
    family : QuadraticFamily, PolynomialFamily or NonlinearFamily
    guess : mapping
        The free parameters and ``"lambda"``; optionally ``"eigenvector"`` and
        ``"generalized_eigenvector"`` (otherwise from the null vectors of ``L`` at the guess).
    free : sequence of str
        Two parameters for a complex EP of a generic family, e.g. ``("Omega", "kappa")``. One
        parameter for an EP on a parameter line, where symmetry makes EPs codimension one: a real
        double eigenvalue of a real family (``guess["lambda"]`` real: real unknowns, a square
        system), a Krein collision on the imaginary axis of a gyroscopic family, the EP of a
        PT-symmetric family (complex unknowns: the system has one complex equation more than
        unknowns but is consistent there, and Gauss-Newton converges quadratically; at a guess
        where no such EP exists it ends "not_converged").
    fixed : mapping, optional
        Values of the other parameters (defaults otherwise).
    tol : float
        Newton stops when the relative residual is below ``tol`` or the correction below
        ``tol`` relative to the unknowns; ``status`` is "converged" when the residual is then
        at most 1e-10.
    max_iter : int
        Newton iterations allowed.
    traced : bool
        Use the CasADi Jacobian when the family's coefficients can be traced (built once per
        family, then the fastest); False assembles the blocks from the family's derivative
        matrices, cheaper for a few solves.

    Returns
    -------
    ExceptionalPoint
        ``success`` only for a converged, defective double eigenvalue; otherwise ``status``
        and ``message`` say what went wrong (nothing is raised for a guess that leads nowhere).

    Examples
    --------
    One of the rotor's EPs (see :func:`find_eps`) from a rough guess:

    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> ep = pf.locate_ep(rotor6.family(), {"Omega": 0.67, "kappa": 0.016, "lambda": 1.67j}, ("Omega", "kappa"),
    ...                   {"delta": 0.01, "nu": 0.02})
    >>> ep.status, ep.defective, bool(ep.residual < 1e-12)
    ('converged', True, True)
    >>> round(ep.params["Omega"], 6), round(ep.params["kappa"], 6), round(ep.eigenvalue.imag, 6)
    (0.6601, 0.016232, 1.670415)
    """
    free = tuple(free)
    fixed = dict(fixed or {})
    if len(free) not in (1, 2) or len(set(free)) != len(free):
        raise InvalidInputError(
            f"free must name one (an EP on a parameter line) or two (a complex EP) parameters, got {free!r}"
        )
    unknown = [k for k in free if k not in family.params]
    if unknown:
        raise InvalidInputError(f"unknown free parameter(s) {unknown}; this family has {list(family.params)}")
    overlap = [k for k in free if k in fixed]
    if overlap:
        raise InvalidInputError(f"{overlap} are free; do not also give them in fixed")
    missing = [k for k in (*free, "lambda") if k not in guess]
    if missing:
        raise InvalidInputError(f"guess must hold {missing}: the free parameters and 'lambda'")
    values = family.resolve({**fixed, **{k: float(guess[k]) for k in free}})
    lam = complex(guess["lambda"])
    L0 = family.matrix(lam.real, values)
    imag = abs(L0.imag).max() if sp.issparse(L0) else np.abs(L0.imag).max()
    real_family = imag <= 1e-12 * max(1.0, norm1(L0))
    # one free parameter: real unknowns for a real double eigenvalue of a real family (a square system),
    # complex ones otherwise (Krein collisions, PT-symmetric families: one equation more than unknowns)
    real = len(free) == 1 and real_family and abs(lam.imag) <= 1e-12 * max(1.0, abs(lam))
    if real:
        lam = complex(lam.real)
    u = np.asarray(guess["eigenvector"], dtype=complex) if "eigenvector" in guess else None
    v = guess.get("generalized_eigenvector")
    return refine_ep(family, values, free, u, None if v is None else np.asarray(v), lam, real, tol, max_iter, traced)


def refine_ep(
    family: Family,
    values: Mapping[str, float],
    free: Sequence[str],
    u: np.ndarray | None,
    v: np.ndarray | None,
    lam: complex,
    real: bool,
    tol: float = 1e-13,
    max_iter: int = 30,
    traced: bool = True,
) -> ExceptionalPoint:
    """Newton to the EP from ``lam`` at ``values`` (the eigenvector ``u`` and generalised vector ``v`` when
    known): on the minimally augmented system (:mod:`pathfollow.borderedep`, one LU of size ``n + 2`` a step)
    for a sparse family, on the Jordan-chain system (:class:`~pathfollow.jordan.JordanSystem`) for a dense one."""
    if u is not None and real:
        u = real_direction(u)
    if family.sparse:
        end = bordered_newton(family, values, free, u, lam, real, tol, max_iter)
        system = JordanSystem(family, real, traced=False)
        x = np.r_[system.pack(end.u, end.v, end.lam), [end.values[k] for k in free]]
        iterations = len(end.history) - 1
        return ep_record(system, x, end.values, free, end.c, iterations, end.history, end.status, end.message, end.w)
    system = JordanSystem(family, real, traced=traced)
    if u is not None:  # (the generalised vector solves a linear equation: Newton's first step finds it)
        c = u / np.vdot(u, u)
        v = np.zeros_like(u) if v is None else (v.real if real else v.astype(complex))
        v = v - np.vdot(c, v) * u
    else:
        u, v, _, c = _start_vectors(family.matrix(lam, values), family.dlam(lam, values), real)
    return _jordan_newton(system, values, free, u, v, lam, c, tol, max_iter)


def _jordan_newton(system: JordanSystem, values, free, u, v, lam, c, tol, max_iter) -> ExceptionalPoint:
    values = dict(values)
    x = np.concatenate([system.pack(u, v, lam), [values[k] for k in free]])
    start = np.array([*(values[k] for k in free), lam.real, lam.imag])
    reach = 100 * (1 + np.abs(start).max())  # Newton running off this far from the guess has diverged
    history: list[float] = []
    previous = moved = np.inf  # the last step: its norm, and its largest part in (lam, p) relative to them
    status, message = "not_converged", f"Newton did not converge in {max_iter} iterations"
    for it in range(max_iter + 1):
        for k, p in zip(free, x[system.size :]):
            values[k] = float(p)
        R, Jw, Jp = system.evaluate(x, values, c, free)
        if not history:
            norms = system.norms(x, values)
        history.append(system.relative_residual(x, values, R, norms))
        if not np.isfinite(R).all():
            status, message = "diverged", "the residual became non-finite"
            break
        # a small relative residual alone is no proof: in SI units (stiffness 1e12 beside masses of one) it is
        # 1e-12 a thousandth away from the EP; the last step in (lam, p), which shrinks quadratically, must be small
        if history[-1] <= tol and moved <= 1e-7:
            status, message = "converged", "residual below tolerance"
            break
        if len(history) > 1 and 0.5 * history[-2] <= history[-1] <= 1e-10 and moved <= 1e-7:  # rounding
            status, message = "converged", "residual at rounding level"
            break
        if it == max_iter:
            break
        J = sp.hstack([Jw, sp.csc_matrix(Jp)], format="csc") if sp.issparse(Jw) else np.hstack([Jw, Jp])
        if J.shape[0] > J.shape[1]:  # a codimension-one EP of complex unknowns: Gauss-Newton
            dx = -least_squares(J, R)
        elif sp.issparse(J):
            lu = Factorization(J, BORDERED_ORDERING, BORDERED_PIVOTING)  # (dense rows and columns: the borders)
            dx = -lu.solve(R) if not lu.singular else np.full(R.shape, np.nan)
        else:  # (a plain dense solve: no determinant wanted here)
            try:
                dx = -np.linalg.solve(J, R)
            except np.linalg.LinAlgError:
                dx = np.full(R.shape, np.nan)
        step = float(np.linalg.norm(dx))
        if not np.isfinite(step):
            status, message = "diverged", "the Jordan-chain Jacobian is singular here (a curve of EPs or a DP)"
            break
        if it >= 3 and step > 2 * previous and history[-1] > history[-2]:
            if history[-1] <= 1e-10 and moved <= 1e-7:  # rounding noise, not divergence
                status, message = "converged", "residual at rounding level"
            else:
                status, message = "diverged", "Newton corrections grew: the guess is too far from an EP"
            break
        x = x + dx
        previous = step
        u, v, lam = system.unpack(x)
        d_lam, params = system.unpack(dx)[2], x[system.size :]
        moved = max(abs(d_lam) / max(1.0, abs(lam)), float((abs(dx[system.size :]) / np.maximum(1, abs(params))).max()))
        if max(abs(lam.real - start[-2]), abs(lam.imag - start[-1]), float(abs(params - start[:-2]).max())) > reach:
            status, message = "diverged", "Newton ran far from the guess (no EP near it)"
            values.update(zip(free, map(float, x[system.size :])))
            history.append(system.relative_residual(x, values))
            break
        if step <= tol * (1 + np.linalg.norm(x)):
            for k, p in zip(free, x[system.size :]):
                values[k] = float(p)
            history.append(system.relative_residual(x, values))
            ok = history[-1] <= 1e-10
            status = "converged" if ok else "not_converged"
            message = "correction below tolerance" if ok else f"stalled at relative residual {history[-1]:.1e}"
            break
        if abs(np.vdot(c, u)) < 0.3 * np.linalg.norm(c) * np.linalg.norm(u):  # re-choose c before it loses u
            c = u / np.vdot(u, u)
            x[: system.size] = system.pack(u, v - np.vdot(c, v) * u, lam)
    return ep_record(system, x, values, free, c, len(history) - 1, history, status, message)
