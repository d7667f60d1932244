"""Exceptional points met on eigenvalue branches over one parameter, located exactly.

On a parameter line an EP is codimension one where symmetry makes it so: a real double
eigenvalue of a real family (a complex-conjugate pair becoming two real eigenvalues), a Krein
collision on the imaginary axis of a gyroscopic family, the EP of a PT-symmetric family. The
branch methods estimate where they meet one — the fold of the real-ified eigenpair system
(arclength), an interval in which a pair reaches or leaves a symmetry axis (sweeps) — and
:func:`refine` solves the Jordan-chain system there with the swept parameter free (the
codimension-one case of :func:`~pathfollow.locate_ep`): ``p`` to rounding, and the double
eigenvalue to rounding too, where the branch methods only get it to the square root of their
error in ``p``. The branches that meet there share one :class:`BranchEP`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .exceptional import ExceptionalPoint, locate_ep
from .families import Family
from .results import Result

__all__ = ["BranchEP", "refine"]


@dataclass(eq=False)
class BranchEP(Result):
    """An exceptional point on the branches of a one-parameter diagram.

    Attributes
    ----------
    p : float
        The swept parameter's value there.
    eigenvalue : complex
        The double eigenvalue.
    status : str
        "converged" when the Jordan-chain Newton confirmed it (``p`` and ``eigenvalue`` exact to
        rounding), else "estimate": the branch method's location, with ``message`` saying why
        the refinement failed.
    message : str
    residual : float
        Relative residual of the Jordan chain at ``(p, eigenvalue)`` (nan for an estimate).
    point : ExceptionalPoint or None
        The full Newton result (eigenvector, generalised eigenvector, splitting coefficients).
    branches : tuple of int
        The branches of the diagram that meet here (set by :class:`~pathfollow.CampbellDiagram`).

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import shaft
    >>> cd = pf.campbell(shaft.family(), "Omega", (0.0, 3.0), fixed={"kappa": 0.2}, p_eval=np.linspace(0.0, 3.0, 31))
    >>> ep = cd.exceptional_points[1]                  # where the divergence ends, Omega = sqrt(4.2)
    >>> ep.status, round(ep.p, 8), ep.branches, bool(abs(ep.eigenvalue) < 1e-8)
    ('converged', 2.04939015, (1, 2), True)
    """

    p: float
    eigenvalue: complex
    status: str
    message: str = ""
    residual: float = float("nan")
    point: ExceptionalPoint | None = field(default=None, repr=False)
    branches: tuple[int, ...] = ()

    SUCCESS = ("converged",)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready record (without ``point``); :meth:`from_dict` reads it back."""
        return {
            "p": self.p,
            "eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag],
            "status": self.status,
            "message": self.message,
            "residual": self.residual,
            "branches": list(self.branches),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> BranchEP:
        return cls(
            float(d["p"]),
            complex(*d["eigenvalue"]),
            d["status"],
            d["message"],
            float(d["residual"]),
            None,
            tuple(d["branches"]),
        )


def refine(
    family: Family,
    param: str,
    values: Mapping[str, float],
    p: float,
    lam: complex,
    u: np.ndarray | None = None,
    bracket: tuple[float, float] | None = None,
) -> BranchEP:
    """The EP near ``(p, lam)`` on the ``param`` line (other parameters at ``values``), by Newton on the
    Jordan-chain system from that estimate (and eigenvector ``u``, if given). A solution outside
    ``bracket`` (the interval the branch method placed it in) is another EP: the estimate is kept."""
    guess: dict[str, Any] = {param: float(p), "lambda": complex(lam)}
    if u is not None:
        guess["eigenvector"] = np.asarray(u)
    fixed = {k: v for k, v in values.items() if k != param}
    estimate = BranchEP(float(p), complex(lam), "estimate")
    try:
        ep = locate_ep(family, guess, (param,), fixed)
    except Exception as exc:  # a model that cannot be evaluated there: the estimate stands, with why
        estimate.message = f"the Jordan-chain refinement failed: {exc}"
        return estimate
    if not ep.success:
        estimate.message = f"the Jordan-chain refinement did not converge ({ep.status}: {ep.message})"
        return estimate
    q = ep.params[param]
    if bracket is not None:
        lo, hi = min(bracket), max(bracket)
        slack = 1e-6 * (hi - lo) + 1e-12 * max(1.0, abs(q))
        if not lo - slack <= q <= hi + slack:
            estimate.message = f"the Jordan-chain Newton converged to another EP, at {param} = {q:.12g}"
            return estimate
    return BranchEP(float(q), complex(ep.eigenvalue), "converged", ep.message, float(ep.residual), ep)
