"""Campbell diagrams: every eigenvalue branch of a family followed over one parameter."""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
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
from .eigsweep import sweep_dense
from .errors import InvalidInputError, PathfollowError
from .families import PolynomialFamily
from .tracking import track_branches

__all__ = ["Crossing", "StabilityEvent", "CriticalSpeed", "CampbellDiagram", "campbell", "initial_eigenpairs"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Crossing:
    """Where two branches meet.

    ``kind`` is "crossing" (the eigenvalues coincide: a DP of the unperturbed mesh),
    "exceptional_point" (they coincide at an EP on the path), "frequency" (only ``Im lam``
    coincide) or "decay_rate" (only ``Re lam``).
    ``signature`` is "definite" / "mixed" from the two Krein signs when both exist, else None.
    """

    kind: str
    p: float
    eigenvalue: complex
    branches: tuple[int, int]
    krein: tuple[Any, Any]
    signature: str | None


@dataclass(frozen=True)
class StabilityEvent:
    """``Re lam`` of a branch crossing zero: "flutter" (complex pair) or "divergence" (real eigenvalue)."""

    kind: str
    p: float
    eigenvalue: complex
    branch: int
    direction: int  # +1: becomes unstable as p grows, -1: becomes stable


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
    """Eigenvalue branches of a family over ``param``, with their crossings and stability events."""

    def __init__(self, family, param: str, span, fixed: Mapping[str, float], branches: list[EigenBranch]) -> None:
        self.family, self.param, self.span, self.fixed = family, param, tuple(span), dict(fixed)
        self.branches = branches
        self._crossings: list[Crossing] | None = None
        self._events: list[StabilityEvent] | None = None

    # ----------------------------------------------------------------- evaluation of a branch at any p
    def eigenpair(self, i: int, p: float) -> tuple[complex, np.ndarray]:
        """Branch ``i`` at ``p``: interpolated from its points, then corrected by Newton."""
        br = self.branches[i]
        j = int(np.clip(np.searchsorted(br.p, p), 1, len(br.p) - 1))
        w = (p - br.p[j - 1]) / (br.p[j] - br.p[j - 1])
        if w in (0.0, 1.0):
            k = j - 1 if w == 0.0 else j
            return complex(br.eigenvalue[k]), br.eigenvector[k]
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

    def _locate(self, f, a: float, b: float) -> float:
        return so.brentq(f, a, b, xtol=1e-13, rtol=4 * np.finfo(float).eps, maxiter=100)

    # ----------------------------------------------------------------- crossings
    @property
    def crossings(self) -> list[Crossing]:
        """Coincidences of two branches, located to about 1e-12 in the parameter."""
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
        out: list[Crossing] = []
        scale = max(1.0, max(np.max(np.abs(b.eigenvalue)) for b in self.branches if len(b.p)))
        tiny = 1e-9 * scale
        for i in range(len(self.branches)):
            for j in range(i + 1, len(self.branches)):
                grid = self._common_grid(i, j)
                if grid.size < 2:
                    continue
                d = self._interp(i, grid) - self._interp(j, grid)
                for part, kind_if_alone in ((np.imag, "frequency"), (np.real, "decay_rate")):
                    for a, b in _sign_changes(part(d), grid, 1e-6 * scale):
                        found = self._crossing_at(i, j, a, b, part, kind_if_alone, tiny)
                        if found is not None:
                            out.append(found)
                for k in np.flatnonzero(np.abs(d) <= tiny):  # exactly at a computed point (a DP start)
                    out.append(self._record(i, j, float(grid[k]), "crossing"))
        unique: list[Crossing] = []
        for c in sorted(out, key=lambda c: (c.p, c.branches)):
            if not any(u.branches == c.branches and abs(u.p - c.p) < 1e-9 for u in unique):
                unique.append(c)
        return unique

    def _crossing_at(self, i, j, a, b, part, kind_if_alone, tiny) -> Crossing | None:
        f = lambda q: float(part(self.eigenpair(i, q)[0] - self.eigenpair(j, q)[0]))
        try:
            fa, fb = f(a), f(b)
            if min(abs(fa), abs(fb)) <= tiny or fa * fb > 0:  # interpolation noise, not a crossing
                return None
            p = self._locate(f, a, b)
        except Exception as exc:
            log.info("could not locate a crossing of branches %d and %d: %s", i, j, exc)
            return None
        li, lj = self.eigenpair(i, p)[0], self.eigenpair(j, p)[0]
        kind = "crossing" if abs(li - lj) <= 1e3 * tiny else kind_if_alone
        if part is np.real and kind == "crossing":
            return None  # reported through the imaginary parts
        if kind == "frequency" and max(abs(li.imag), abs(lj.imag)) <= 1e3 * tiny:
            return None  # two real eigenvalues: their (zero) frequencies do not cross
        if kind == "crossing" and any(abs(ep["p"] - p) <= 1e-8 for ep in self.branches[i].exceptional_points):
            kind = "exceptional_point"
        return self._record(i, j, p, kind)

    def _record(self, i: int, j: int, p: float, kind: str) -> Crossing:
        (li, ui), (lj, uj) = self.eigenpair(i, p), self.eigenpair(j, p)
        values = {**self.family.resolve(self.fixed, free=(self.param,)), self.param: p}
        ki, kj = self.family.krein(li, ui, values), self.family.krein(lj, uj, values)
        signature = None if ki is None or kj is None else ("definite" if ki == kj else "mixed")
        return Crossing(kind, float(p), complex((li + lj) / 2), (i, j), (ki, kj), signature)

    # ----------------------------------------------------------------- stability
    @property
    def stability_events(self) -> list[StabilityEvent]:
        """Where ``Re lam`` of a branch changes sign (located to about 1e-12) or leaves zero at an EP."""
        if self._events is None:
            events = []
            for i, br in enumerate(self.branches):
                re = br.eigenvalue.real
                tiny = 1e-10 * max(1.0, np.max(np.abs(br.eigenvalue), initial=0.0))
                for k in np.flatnonzero((re[:-1] * re[1:] < 0) & (np.abs(re[:-1]) > tiny) & (np.abs(re[1:]) > tiny)):
                    p = self._locate(lambda q, i=i: self.eigenpair(i, q)[0].real, br.p[k], br.p[k + 1])
                    lam = self.eigenpair(i, p)[0]
                    kind = "divergence" if abs(lam.imag) <= 1e-8 * max(1.0, abs(lam)) else "flutter"
                    events.append(StabilityEvent(kind, float(p), lam, i, int(np.sign(re[k + 1]))))
                for ep in br.exceptional_points:  # Re lam leaving (or reaching) zero at an EP on the path
                    before, after = ep["before"].real, ep["after"].real
                    if (abs(before) <= tiny) != (abs(after) <= tiny):
                        lam = ep["eigenvalue"]
                        side = ep["after"] if abs(after) > tiny else ep["before"]  # the eigenvalue off the axis
                        kind = "divergence" if abs(side.imag) <= 1e-8 * max(1.0, abs(side)) else "flutter"
                        sign = np.sign(after) if abs(after) > tiny else -np.sign(before)
                        events.append(StabilityEvent(kind, float(ep["p"]), lam, i, int(sign)))
            self._events = sorted(events, key=lambda e: (e.p, e.branch))
        return self._events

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
                 "exceptional_points": [{k: [v.real, v.imag] if isinstance(v, complex) else v for k, v in ep.items()}
                                        for ep in b.exceptional_points]}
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
            eps = [{k: complex(*v) if isinstance(v, list) else v for k, v in ep.items()} for ep in entry["exceptional_points"]]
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


def _sign_changes(values: np.ndarray, grid: np.ndarray, deadband: float) -> list[tuple[float, float]]:
    """Brackets where ``values`` changes sign, ignoring values within ``deadband`` of zero.

    The deadband absorbs interpolation noise (two branches sampled on different grids, or a
    conjugate pair whose real parts are equal); a sign change across it is still bracketed.
    """
    big = np.flatnonzero(np.abs(values) > deadband)
    flips = np.flatnonzero(np.sign(values[big[:-1]]) != np.sign(values[big[1:]]))
    return [(float(grid[big[k]]), float(grid[big[k + 1]])) for k in flips]


def initial_eigenpairs(family, values: Mapping[str, float], window=None, k: int | None = None, shift: complex = 0.0):
    """Eigenpairs of a polynomial family at ``values``: all (dense), in a frequency window, or ``k`` nearest ``shift``."""
    if not isinstance(family, PolynomialFamily):
        if getattr(family, "guesses", None) is None:
            raise InvalidInputError("this family has no eigenvalue guesses: pass start=[(lam, u), ...] to campbell")
        return _refined_guesses(family, values, family.guesses(values, window))
    mats = family.matrices(values)
    n, d = family.n, family.degree
    if family.sparse or k is not None:
        A, B = _companion(mats, sparse=True)
        k = k or min(20, d * n - 2)
        # complex operators: for a real family ARPACK would otherwise take the real part of the
        # shift-inverted operator and return eigenvalues near conj(shift) as well
        lam, Z = spla.eigs(A.tocsc().astype(complex), k=k, M=B.tocsc().astype(complex), sigma=shift)
    else:
        A, B = _companion(mats, sparse=False)
        lam, Z = sla.eig(A, B)
    keep = np.isfinite(lam)
    if window is not None:
        keep &= (lam.imag >= window[0]) & (lam.imag <= window[1])
    lam, U = lam[keep], Z[:n, keep]
    order = np.lexsort((lam.real, lam.imag))
    return lam[order], U[:, order]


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
    method: str = "auto",
    **changes: Any,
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
        Each branch holds its values at exactly these parameter values, in order.
    window : (f0, f1), optional
        Only branches starting with ``f0 <= Im lam <= f1``.
    k, shift : optional
        The ``k`` eigenvalues nearest ``shift`` (shift-invert ARPACK; large sparse families).
    start : list of (lam, u), optional
        Starting eigenpairs (required for a :class:`NonlinearFamily` without guesses).
    method : {"auto", "arclength", "track", "eig"}
        "auto" (default): "track" for a sparse polynomial family with ``p_eval``, else
        "arclength". "arclength": pseudo-arclength continuation of each branch, through
        crossings, veerings and exceptional points, which it records. "track": for
        polynomial families with ``p_eval``, above all large sparse ones: each branch steps
        from value to value by a nonlinear Arnoldi corrector with a reused shift-invert
        factorisation (a band LU for one-dimensional meshes), halving where its eigenvector
        strays from the prediction, and hands intervals with an EP to the arclength method,
        so EPs are passed by the same convention and recorded (:mod:`pathfollow.tracking`). "eig": for
        small dense polynomial families with ``p_eval``, a full eigensolve at each value
        matched to the first-order prediction from the previous one, refined where the
        match is not clear-cut (:mod:`pathfollow.eigsweep`); the fastest for them, but EPs
        on the path are not recorded (nor the stability onsets at them).
    **changes
        Continuation settings for each branch (for "track": ``max_angle``, ``progress``,
        and the settings of the intervals handed to the arclength method).
    """
    fixed = dict(fixed or {})
    if param not in family.params:
        raise InvalidInputError(f"unknown parameter {param!r}; this family has {list(family.params)}")
    a, b = (float(v) for v in span)
    if not (np.isfinite(a) and np.isfinite(b)) or a == b:
        raise InvalidInputError(f"span must be two different finite numbers, got {span!r}")
    values = {**family.resolve({k2: v for k2, v in fixed.items() if k2 != param}, free=(param,)), param: a}
    if start is None:
        lam, U = initial_eigenpairs(family, values, window, k, shift)
        U = _smooth_start(family, param, values, lam, U, 1e-7)
        start = [(complex(lam[i]), U[:, i]) for i in range(len(lam))]
    fixed_others = {k2: v for k2, v in fixed.items() if k2 != param}
    if method == "auto":
        method = "track" if p_eval is not None and isinstance(family, PolynomialFamily) and family.sparse else "arclength"
    if method == "eig":
        return _eig_campbell(family, param, (a, b), fixed_others, p_eval)
    if method == "track":
        if p_eval is None:
            raise InvalidInputError('method="track" needs p_eval (the values to track the branches to)')
        outside = [q for q in np.ravel(p_eval) if not min(a, b) <= q <= max(a, b)]
        if outside:
            raise InvalidInputError(f"p_eval has values outside the span {span!r}: {outside[:3]}")
        branches = track_branches(family, param, values, a, p_eval, start, **changes)
        return CampbellDiagram(family, param, (a, b), fixed_others, branches)
    if method != "arclength":
        raise InvalidInputError(f"method must be 'auto', 'arclength', 'track' or 'eig', got {method!r}")
    branches = [
        follow_eigenvalue(family, param, (a, b), lam0, u0, fixed_others, p_eval=p_eval, label=f"branch {i}", **changes)
        for i, (lam0, u0) in enumerate(start)
    ]
    for br in branches:
        if br.status != "completed":
            log.warning("%s: %s", br.label, br.message)
    return CampbellDiagram(family, param, (a, b), fixed_others, branches)


def _eig_campbell(family, param, span, fixed, p_eval) -> CampbellDiagram:
    if not isinstance(family, PolynomialFamily) or family.sparse or p_eval is None:
        raise InvalidInputError('method="eig" needs a dense polynomial family and p_eval; use method="arclength"')
    p_eval = np.asarray(p_eval, dtype=float)
    values = family.resolve(fixed, free=(param,))
    lam, U = sweep_dense(family, param, values, p_eval)
    branches = []
    for i in range(lam.shape[1]):
        krein = np.array(
            [family.krein(lam[k, i], U[k, :, i], {**values, param: p}) for k, p in enumerate(p_eval)], dtype=object
        )
        vectors = U[:, :, i].copy()
        _continuous_phase(vectors)
        branches.append(EigenBranch(p_eval.copy(), lam[:, i].copy(), vectors, krein, [], "completed", "", f"branch {i}"))
    return CampbellDiagram(family, param, span, fixed, branches)
