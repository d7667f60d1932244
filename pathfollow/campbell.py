"""Campbell diagrams: every eigenvalue branch of a family followed over one parameter."""

from __future__ import annotations

import contextlib
import json
import logging
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np
import scipy.optimize as so
from numpy.typing import ArrayLike

from .branchep import BranchEP
from .corrector import StepFailure
from .crossings import DiagramAnalysis
from .eigenbranch import EigenBranch, EigenSystem, eigen_branch, follow_eigenvalue, newton_at_fixed_p
from .eigsweep import krein_signs, sweep_dense
from .errors import InvalidInputError, PathfollowError, PathfollowWarning
from .families import Family, PolynomialFamily
from .interpolation import interval, prediction
from .progress import progress_bar
from .settings import ContinuationSettings
from .starts import has_rigid_body_modes, initial_eigenpairs, lowest_modes, smooth_start, without_rigid_body_modes
from .tracking import EigenpairCorrector, one_blas_thread, track_branches

__all__ = ["CampbellDiagram", "campbell"]

log = logging.getLogger(__name__)


_CSV_META = "# pathfollow-campbell "
"""Prefix of the CSV comment line holding the diagram's metadata as JSON."""


class CampbellDiagram(DiagramAnalysis):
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

    def __init__(
        self, family: Family, param: str, span, fixed: Mapping[str, float], branches: list[EigenBranch]
    ) -> None:
        self.family, self.param, self.span, self.fixed = family, param, tuple(span), dict(fixed)
        self.branches = branches
        self._crossings = None
        self._events = None
        self._share_eps()

    @property
    def status(self) -> str:
        """ "completed" when every branch spans the interval, else "failed" (see :attr:`message`)."""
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
        lines = [
            f"Campbell diagram over {self.param} in [{self.span[0]:g}, {self.span[1]:g}]: {len(self.branches)} "
            f"branches, {ok} completed; {len(eps)} EPs ({sum(ep.success for ep in eps)} exact)"
        ]
        if self.family is not None:
            kinds = [c.kind for c in self.crossings]
            lines.append(
                f"crossings: {len(kinds)} ({kinds.count('crossing')} DPs, {kinds.count('exceptional_point')} at EPs); "
                f"stability events: {len(self.stability_events)}"
            )
        if self.message:
            lines.append(self.message)
        return "\n".join(lines)

    def __repr__(self) -> str:
        return (
            f"<CampbellDiagram {self.param} in [{self.span[0]:g}, {self.span[1]:g}], {len(self.branches)} branches, "
            f"status {self.status!r}>"
        )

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
                    if (
                        i not in (j for j, _ in group)
                        and abs(ref.p - ep.p) <= tol_p
                        and abs(ref.eigenvalue - ep.eigenvalue) <= tol_lam
                    ):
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
        j, w = interval(br, p)
        if w in (0.0, 1.0):
            k = j - 1 if w == 0.0 else j
            return complex(br.eigenvalue[k]), br.eigenvector[k]
        fast = self._corrector()
        predicted = prediction(br, p, known) if fast is not None else None
        if predicted is not None:
            got = fast(p, *predicted)
            if got is not None:
                return got
            lam, u = predicted  # Newton from the same prediction
        else:
            lam = (1 - w) * br.eigenvalue[j - 1] + w * br.eigenvalue[j]
            u = (1 - w) * br.eigenvector[j - 1] + w * br.eigenvector[j]
        values = self.family.resolve(self.fixed, free=(self.param,))
        system = EigenSystem(self.family, self.param, values, u / np.vdot(u, u))
        x = system.pack(u / np.vdot(system.c, u), lam)
        nudge = 1e-11 * (1 + abs(p))
        for q in (p, p + nudge, p - nudge):  # exactly on a DP the fixed-p Newton matrix is singular
            try:
                X = newton_at_fixed_p(system, x, q, max_iter=40, guard=False)
                break
            except StepFailure:
                continue
        else:
            raise PathfollowError(f"branch {i} could not be evaluated at {self.param} = {p:.15g}")
        v, lam = system.unpack(X[:-1])
        v = v / np.linalg.norm(v)
        if abs(np.vdot(u, v)) < 0.5 * np.linalg.norm(u):  # never another branch's eigenpair in this one's name
            raise PathfollowError(
                f"branch {i} could not be evaluated at {self.param} = {p:.15g}: Newton from its "
                "prediction converged to another eigenpair"
            )
        return lam, v

    def _interpolated(self, i: int, p: float, known: Sequence[tuple[float, complex, np.ndarray]]):
        """Branch ``i`` at ``p`` interpolated through its points and the exact ones ``known`` nearest ``p`` (a
        root search's iterates, the nearest within its last step: closer than their rounding noise), with a unit
        eigenvector; evaluated where an EP of the branch lies in the way."""
        br = self.branches[i]
        predicted = prediction(br, p, known)
        if predicted is None:
            return self._evaluate(i, p, known)
        lam, u = predicted
        return lam, u / np.linalg.norm(u)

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

    def _evaluations(self):
        """The context of many branch evaluations: one BLAS thread when they are the sparse corrector's (small
        products and solves, which more threads slow down), none for Newton on a dense family (whose LU they
        may speed up)."""
        return one_blas_thread() if self._corrector() is not None else contextlib.nullcontext()

    def _locate(self, f, a: float, b: float) -> float:
        return so.brentq(f, a, b, xtol=1e-13, rtol=4 * np.finfo(float).eps, maxiter=100)

    # ----------------------------------------------------------------- output
    def to_records(self) -> list[dict[str, Any]]:
        """One record per branch point: branch, label, p, re, im, krein (0 where undefined)."""
        return [
            {
                "branch": i,
                "label": br.label,
                self.param: float(p),
                "re": float(z.real),
                "im": float(z.imag),
                "krein": int(k or 0),
            }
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
            "param": self.param,
            "span": list(self.span),
            "fixed": self.fixed,
            "branches": [
                {
                    "label": b.label,
                    "status": b.status,
                    "message": b.message,
                    "exceptional_points": [ep.to_dict() for ep in b.exceptional_points],
                }
                for b in self.branches
            ],
        }
        if path.suffix == ".npz":
            arrays: dict[str, Any] = {}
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
                columns = [
                    (data[f"p{i}"], data[f"lam{i}"], data[f"u{i}"], data[f"krein{i}"])
                    for i in range(len(meta["branches"]))
                ]
        elif path.suffix == ".csv":
            text = path.read_text().splitlines()
            comments = [line for line in text if line.startswith("#")]
            data = [line for line in text if line and not line.startswith("#")]
            # the metadata line (before the header in files written before the header came first)
            meta_line = next((c for c in comments if c.startswith(_CSV_META)), comments[0] if comments else "# {}")
            meta = json.loads(meta_line[len(_CSV_META) :] if meta_line.startswith(_CSV_META) else meta_line[2:])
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
            ax.plot(
                b.p, f(b.eigenvalue), color=colours[i] if colours is not None else cmap(i % 20), **{"lw": 1.2, **line}
            )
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


_EIG_LIMIT = 200
"""Companion sizes up to which method="eig" (every eigenvalue at every value) is the default, and allowed."""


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


def _arclength(family: Family, param, values, span, p_eval, starts, progress=None, **options) -> list[EigenBranch]:
    a, b = span
    fixed = {k: v for k, v in values.items() if k != param}
    if progress is not None:
        options["progress"] = progress
    return [
        follow_eigenvalue(family, param, (a, b), lam0, u0, fixed, p_eval=p_eval, label=f"branch {i}", **options)
        for i, (lam0, u0) in enumerate(progress_bar(starts, desc="branches", unit="branch", progress=progress))
    ]


def _track(family: Family, param, values, span, p_eval, starts, **options) -> list[EigenBranch]:
    if p_eval is None:
        raise InvalidInputError('method="track" needs p_eval (the values to track the branches to)')
    return track_branches(family, param, values, span[0], p_eval, starts, **options)


def _eig(family: Family, param, values, span, p_eval, window, progress=None, **options) -> list[EigenBranch]:
    if not isinstance(family, PolynomialFamily):
        raise InvalidInputError('method="eig" needs a polynomial family; use method="arclength"')
    if family.degree * family.n > _EIG_LIMIT:
        raise InvalidInputError(
            f'method="eig" computes every eigenvalue: {family.degree * family.n} of them at each value '
            f'is too many (at most {_EIG_LIMIT}); use method="track" (with p_eval) or "arclength"'
        )
    grid = np.linspace(span[0], span[1], 401) if p_eval is None else p_eval
    # every branch is swept (an EP's partner may lie outside the window), those in it kept; rigid-body modes not
    lam, U, eps, failure = sweep_dense(
        family, param, values, grid, progress=progress, rigid=has_rigid_body_modes(family, values), **options
    )
    grid = grid[: len(lam)]
    krein = krein_signs(family, param, values, grid, lam, U)  # batched over the sweep (not set_krein_signs' per point)
    inside = (
        np.ones(lam.shape[1], dtype=bool)
        if window is None
        else ((lam[0].imag >= window[0]) & (lam[0].imag <= window[1]))
    )
    branches: list[EigenBranch] = []
    for i in np.flatnonzero(inside):
        mine = [ep for ep in eps if i in ep.branches]
        p, z, u, kr = grid.copy(), lam[:, i].copy(), U[:, :, i].copy(), krein[:, i].copy()
        if p_eval is None:  # its own points: the EPs among them
            for ep in (e for e in mine if e.success and not np.any(grid == e.p)):
                k = int(np.searchsorted(np.sign(span[1] - span[0]) * p, np.sign(span[1] - span[0]) * ep.p))
                p, z = np.insert(p, k, ep.p), np.insert(z, k, ep.eigenvalue)
                u = np.insert(u, k, ep.point.eigenvector / np.linalg.norm(ep.point.eigenvector), axis=0)
                kr = np.concatenate([kr[:k], np.array([None], dtype=object), kr[k:]])
        status = "completed" if failure is None else "failed"
        branches.append(eigen_branch(p, z, u, kr, mine, status, failure or "", f"branch {len(branches)}"))
    return branches


_SETTINGS = frozenset(f.name for f in fields(ContinuationSettings))
_METHODS: dict[str, tuple[Callable[..., list[EigenBranch]], frozenset[str]]] = {
    # name: (implementation, the options it takes)
    "arclength": (_arclength, _SETTINGS | {"max_angle", "max_segments"}),
    "track": (_track, _SETTINGS | {"max_angle", "max_halvings", "renew_after", "labels"}),
    "eig": (_eig, frozenset({"progress", "max_depth", "margin"})),
}


def campbell(
    family: Family,
    param: str,
    span: tuple[float, float],
    fixed: Mapping[str, float] | None = None,
    p_eval: ArrayLike | None = None,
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
    if n_modes is not None and not (
        isinstance(n_modes, (int, np.integer)) and not isinstance(n_modes, bool) and n_modes >= 1
    ):
        raise InvalidInputError(f"n_modes must be a positive integer, got {n_modes!r}")
    if method == "auto":  # chosen by size: every eigenvalue of a small model, shift-invert tracking of a large one
        polynomial = isinstance(family, PolynomialFamily)
        small = isinstance(family, PolynomialFamily) and family.degree * family.n <= _EIG_LIMIT
        method = (
            "eig"
            if small and start is None and k is None
            else ("track" if p_eval is not None and polynomial else "arclength")
        )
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
        window, k, shift, modes = lowest_modes(family, values, n_modes, k_needed=method != "eig")
    if method == "eig":
        if start is not None or k is not None:
            raise InvalidInputError(
                'method="eig" computes every eigenvalue: select branches with window=, not k= or start='
            )
        branches = run(family, param, values, (a, b), p_eval, window, **options)
    else:
        if start is None:
            lam, U = modes if n_modes is not None else initial_eigenpairs(family, values, window, k, shift)
            lam, U = without_rigid_body_modes(family, values, lam, U)
            U = smooth_start(family, param, values, lam, U, 1e-7)
            start = [(complex(lam[i]), U[:, i]) for i in range(len(lam))]
        branches = run(family, param, values, (a, b), p_eval, start, **options)
    cd = CampbellDiagram(family, param, (a, b), fixed, branches)
    failed = [br for br in branches if br.status != "completed"]
    if failed:
        warnings.warn(f"campbell: {cd.message}", PathfollowWarning, stacklevel=2)
    return cd
