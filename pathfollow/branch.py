"""Results of a continuation: :class:`Branch` and its :class:`SpecialPoint` records."""

from __future__ import annotations

import json
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InvalidInputError, read_checked
from .results import Result, record

__all__ = ["SpecialPoint", "Branch"]

_ARRAYS = ("p", "x", "s", "ds", "newton_iterations", "residual", "tangent")
_EIGENVALUES = ("eigenvalues_real", "eigenvalues_imag")
_FORMAT = "pathfollow-branch"
_KINDS = ("fold", "branch_point", "hopf")
"""Kinds of special point the engine itself detects (events add their own names)."""


@record
@dataclass(frozen=True)
class SpecialPoint:
    """A located special point of a branch.

    Attributes
    ----------
    kind : str
        "fold", "branch_point", or the name of a user event.
    p : float
        Parameter value.
    x : ndarray
        State.
    index : int
        Row of this point in the branch arrays.
    status : str
        "located" when found to the location tolerance, else "bracketed" (the true point
        lies between ``bracket[0]`` and ``bracket[1]``).
    bracket : tuple of float
        Parameter values of the two accepted points on either side.
    tangent : ndarray
        Unit tangent ``(dx, dp)`` there (ill-determined at a branch point).
    data : dict
        Numbers of the point: a Hopf point's ``frequency`` (omega) and ``lyapunov`` (the first
        Lyapunov coefficient ``l1``: negative supercritical, positive subcritical).

    Examples
    --------
    >>> import pathfollow as pf
    >>> br = pf.continuation(lambda x, p: x**2 - p, [1.0], 1.0, (-1.0, 2.0), direction=-1)
    >>> fold = br.points("fold")[0]                    # x = +-sqrt(p) turns at p = 0
    >>> fold.kind, fold.status, bool(abs(fold.p) < 1e-10)
    ('fold', 'located', True)
    """

    kind: str
    p: float
    x: np.ndarray
    index: int
    status: str
    bracket: tuple[float, float]
    tangent: np.ndarray
    data: dict = field(default_factory=dict)

    @property
    def frequency(self) -> float | None:
        """A Hopf point's angular frequency ``omega`` (None for other kinds)."""
        return self.data.get("frequency")

    @property
    def lyapunov(self) -> float | None:
        """A Hopf point's first Lyapunov coefficient ``l1`` (None for other kinds)."""
        return self.data.get("lyapunov")

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SpecialPoint):
            return NotImplemented
        return (
            (self.kind, self.p, self.index, self.status, tuple(self.bracket), self.data)
            == (other.kind, other.p, other.index, other.status, tuple(other.bracket), other.data)
            and np.array_equal(self.x, other.x)
            and np.array_equal(self.tangent, other.tangent)
        )


@dataclass(eq=False)
class Branch(Result):
    """A computed solution branch of ``F(x, p) = 0``.

    Attributes
    ----------
    p : ndarray, shape (m,)
        Parameter values of the points, in the order computed.
    x : ndarray, shape (m, n)
        States.
    s : ndarray, shape (m,)
        Pseudo-arclength from the first point.
    ds : ndarray, shape (m,)
        Step that reached each point (0 for the first and for located special points).
    newton_iterations : ndarray, shape (m,)
        Newton iterations of the corrector at each point.
    residual : ndarray, shape (m,)
        ``max|F(x, p)|`` at each point.
    tangent : ndarray, shape (m, n + 1)
        Unit tangent ``(dx, dp)`` at each point, oriented along the direction of travel.
    eigenvalues : ndarray, shape (m, k), complex, or None
        With ``stability=True``: the eigenvalues of ``F_x`` nearest the imaginary axis at each point,
        rightmost first (NaN-padded where fewer were computed); see :attr:`n_unstable`.
    special_points : list of SpecialPoint
    status : str
        "completed" (reached an end of ``p_span``), "closed" (a closed curve came back to its
        start), "stopped" (at a requested special point or terminal event), "callback",
        "max_steps", or "failed".
    message : str
        Why the continuation ended, in words.
    stats : dict
        Counts of residual and Jacobian evaluations, factorisations, and rejected steps.
    origin : object or None
        What computed the branch (not saved; lets :func:`switch_branch` continue from it).

    Examples
    --------
    >>> import pathfollow as pf
    >>> br = pf.continuation(lambda x, p: x**2 + p**2 - 1, [1.0], 0.0, (-2.0, 2.0), ds=0.1)  # the unit circle
    >>> br.status, [round(q.p, 10) for q in br.points("fold")]
    ('closed', [1.0, -1.0])
    """

    p: np.ndarray
    x: np.ndarray
    s: np.ndarray
    ds: np.ndarray
    newton_iterations: np.ndarray
    residual: np.ndarray
    tangent: np.ndarray
    eigenvalues: np.ndarray | None = None
    special_points: list[SpecialPoint] = field(default_factory=list)
    status: str = "completed"
    message: str = ""
    stats: dict[str, Any] = field(default_factory=dict)
    origin: Any = field(default=None, repr=False)
    _unsaved = ("origin",)  # (the continuation it came from: code, not data)

    @property
    def arclength(self) -> np.ndarray:
        """Pseudo-arclength of each point from the first (the same array as ``s``)."""
        return self.s

    @property
    def success(self) -> bool:
        """True unless the continuation failed."""
        return self.status != "failed"

    @property
    def n_unstable(self) -> np.ndarray | None:
        """Number of eigenvalues with ``Re lam > 0`` at each point (with ``stability=True``, else None)."""
        return None if self.eigenvalues is None else np.sum(self.eigenvalues.real > 0, axis=1)

    def __len__(self) -> int:
        return len(self.p)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Branch):
            return NotImplemented
        return (
            all(np.array_equal(getattr(self, a), getattr(other, a)) for a in _ARRAYS)
            and _same(self.eigenvalues, other.eigenvalues)
            and self.special_points == other.special_points
            and (self.status, self.message, self.stats) == (other.status, other.message, other.stats)
        )

    def kinds(self) -> list[str]:
        """Every kind of special point this branch can hold: "fold", "branch_point", its events' names,
        and any other kind present."""
        events = [e.name for e in getattr(self.origin, "events", ())]
        present = [q.kind for q in self.special_points]
        return list(dict.fromkeys([*_KINDS, *events, *present]))

    def points(self, kind: str) -> list[SpecialPoint]:
        """The special points of one kind ("fold", "branch_point" or an event's name).

        Raises
        ------
        InvalidInputError
            For a kind this branch cannot hold (a typo such as "folds"); the message lists the
            kinds present and the known ones.
        """
        if kind not in self.kinds():
            present = sorted({q.kind for q in self.special_points})
            raise InvalidInputError(
                f"no special points of kind {kind!r} can exist on this branch; kinds present: {present or 'none'}; "
                f"known kinds: {self.kinds()}"
            )
        return [sp for sp in self.special_points if sp.kind == kind]

    def __repr__(self) -> str:
        """A short summary: status, points, parameter range and special points by kind (not the arrays)."""
        counts: dict[str, int] = {}
        for q in self.special_points:
            counts[q.kind] = counts.get(q.kind, 0) + 1
        special = ", ".join(f"{k}: {v}" for k, v in counts.items()) or "none"
        span = f"p in [{np.min(self.p):.6g}, {np.max(self.p):.6g}]" if len(self.p) else "no points"
        n = self.x.shape[1] if self.x.ndim == 2 else 0
        return f"Branch(status={self.status!r}, {len(self)} points of {n} unknowns, {span}, special points: {special})"

    __str__ = __repr__

    def save(self, path: str | Path) -> None:
        """Write the branch to ``path`` (``.npz`` or ``.json``); :meth:`load` reads it back exactly."""
        path = Path(path)
        meta: dict[str, Any] = {
            "format": _FORMAT,
            "version": 1,
            "status": self.status,
            "message": self.message,
            "stats": self.stats,
            "special_points": [
                {
                    "kind": q.kind,
                    "p": q.p,
                    "index": q.index,
                    "status": q.status,
                    "bracket": list(q.bracket),
                    "data": {k: float(v).hex() for k, v in q.data.items()},
                }
                for q in self.special_points
            ],
        }
        arrays = {a: getattr(self, a) for a in _ARRAYS}
        if self.eigenvalues is not None:
            arrays["eigenvalues_real"], arrays["eigenvalues_imag"] = self.eigenvalues.real, self.eigenvalues.imag
        if path.suffix == ".json":
            meta["arrays"] = {a: _array_to_json(v) for a, v in arrays.items()}
            for entry, q in zip(meta["special_points"], self.special_points):
                entry["x"], entry["tangent"] = _array_to_json(q.x), _array_to_json(q.tangent)
            path.write_text(json.dumps(meta))
        elif path.suffix == ".npz":
            sp_x = np.array([q.x for q in self.special_points]).reshape(-1, self.x.shape[1])
            sp_t = np.array([q.tangent for q in self.special_points]).reshape(-1, self.tangent.shape[1])
            np.savez(path, meta=np.array(json.dumps(meta)), sp_x=sp_x, sp_tangent=sp_t, **arrays)
        else:
            raise InvalidInputError(f"cannot save a branch as {path.suffix!r}; use a .npz or .json file name")

    @classmethod
    def load(cls, path: str | Path) -> Branch:
        """Read a branch written by :meth:`save`.

        Raises
        ------
        InvalidInputError
            When the file is missing, truncated, not a branch file, or lacks a field; the
            message names the file and what is wrong.

        Examples
        --------
        >>> import tempfile
        >>> import pathfollow as pf
        >>> br = pf.continuation(lambda x, p: x**3 - p, [1.0], 1.0, (0.0, 2.0))
        >>> with tempfile.TemporaryDirectory() as folder:
        ...     br.save(f"{folder}/branch.npz")
        ...     same = pf.load_branch(f"{folder}/branch.npz") == br
        >>> same
        True
        """
        path = Path(path)
        if path.suffix not in (".json", ".npz"):
            raise InvalidInputError(f"cannot load a branch from {path.suffix!r}; use a .npz or .json file")
        if not path.is_file():
            raise InvalidInputError(f"no branch file {str(path)!r}")
        return read_checked(cls._read, path, "branch", "Branch.save", (EOFError, zipfile.BadZipFile))

    @classmethod
    def _read(cls, path: Path) -> Branch:
        if path.suffix == ".json":
            meta = _checked_meta(json.loads(path.read_text()))
            if not isinstance(meta.get("arrays"), dict):
                raise InvalidInputError("no 'arrays' table")
            arrays = {a: _array_from_json(v) for a, v in meta["arrays"].items() if a in (*_ARRAYS, *_EIGENVALUES)}
            sp_x = [_array_from_json(e["x"]) for e in meta["special_points"]]
            sp_t = [_array_from_json(e["tangent"]) for e in meta["special_points"]]
        else:
            with np.load(path, allow_pickle=False) as data:
                meta = _checked_meta(json.loads(str(data["meta"])))
                arrays = {a: data[a] for a in (*_ARRAYS, *_EIGENVALUES) if a in data}
                sp_x, sp_t = list(data["sp_x"]), list(data["sp_tangent"])
        missing = [a for a in _ARRAYS if a not in arrays]
        if missing:
            raise InvalidInputError(f"no array {missing[0]!r}")
        eigenvalues = None
        if all(a in arrays for a in _EIGENVALUES):
            eigenvalues = arrays.pop("eigenvalues_real") + 1j * arrays.pop("eigenvalues_imag")
        m = arrays["p"].shape[0] if arrays["p"].ndim == 1 else -1
        n = arrays["x"].shape[1] if arrays["x"].ndim == 2 else -1
        shapes = {
            "p": (m,),
            "x": (m, n),
            "s": (m,),
            "ds": (m,),
            "newton_iterations": (m,),
            "residual": (m,),
            "tangent": (m, n + 1),
        }
        for a, shape in shapes.items():
            if m < 1 or n < 1 or arrays[a].shape != shape or arrays[a].dtype.kind not in "iuf":
                raise InvalidInputError(
                    f"array {a!r} has shape {arrays[a].shape} and dtype {arrays[a].dtype}, expected {shape} numbers"
                )
        if len(sp_x) != len(meta["special_points"]) or len(sp_t) != len(sp_x):
            raise InvalidInputError("the special points' states and tangents do not match their records")
        special = []
        for e, x, t in zip(meta["special_points"], sp_x, sp_t):
            x, t = np.asarray(x), np.asarray(t)
            if x.shape != (n,) or t.shape != (n + 1,) or not 0 <= e["index"] < m:
                raise InvalidInputError(f"special point {e['kind']!r} does not fit the branch (index {e['index']})")
            data = {k: float.fromhex(v) for k, v in e.get("data", {}).items()}
            special.append(SpecialPoint(e["kind"], e["p"], x, e["index"], e["status"], tuple(e["bracket"]), t, data))
        if eigenvalues is not None and eigenvalues.shape[0] != m:
            raise InvalidInputError(f"the eigenvalues have {eigenvalues.shape[0]} rows for {m} points")
        return cls(
            **arrays,
            eigenvalues=eigenvalues,
            special_points=special,
            status=meta["status"],
            message=meta["message"],
            stats=meta["stats"],
        )

    def plot(self, y: int | Callable[[np.ndarray], float] | None = None, ax=None, **line_kwargs):
        """Plot the branch against ``p`` with its special points marked.

        Parameters
        ----------
        y : int, callable or None
            Component of ``x`` to plot, or a function of ``x``; None plots ``x[0]`` for a
            scalar problem and the rms of ``x`` otherwise.
        ax : matplotlib Axes, optional
        """
        import matplotlib.pyplot as plt

        if ax is None:
            ax = plt.figure().add_subplot()
        if y is None:
            y, label = (0, "x") if self.x.shape[1] == 1 else ((lambda x: np.sqrt(np.mean(x**2))), "rms(x)")
        else:
            label = f"x[{y}]" if isinstance(y, int) else getattr(y, "__name__", "y(x)")
        values = self.x[:, y] if isinstance(y, int) else np.array([y(x) for x in self.x])
        ax.plot(self.p, values, **line_kwargs)
        markers = {"fold": "o", "branch_point": "s"}
        for q in self.special_points:
            ax.plot(q.p, values[q.index], markers.get(q.kind, "^"), color="k", label=q.kind)
        handles, labels = ax.get_legend_handles_labels()
        unique = dict(zip(labels, handles))
        if unique:
            ax.legend(unique.values(), unique.keys())
        ax.set_xlabel("p")
        ax.set_ylabel(label)
        return ax


def _checked_meta(meta: Any) -> dict[str, Any]:
    """The metadata of a saved branch, its fields checked (files before the "format" field are accepted)."""
    if not isinstance(meta, dict):
        raise InvalidInputError(f"the metadata is a {type(meta).__name__}, not a table")
    if meta.get("format", _FORMAT) != _FORMAT:
        raise InvalidInputError(f"it is a {meta.get('format')!r} file, not a {_FORMAT!r}")
    fields = {"status": str, "message": str, "stats": dict, "special_points": list}
    for key, kind in fields.items():
        if not isinstance(meta.get(key), kind):
            raise InvalidInputError(f"field {key!r} is missing or not a {kind.__name__}")
    for e in meta["special_points"]:
        ok = (
            isinstance(e, dict)
            and isinstance(e.get("kind"), str)
            and isinstance(e.get("status"), str)
            and isinstance(e.get("p"), (int, float))
            and not isinstance(e.get("p"), bool)
            and isinstance(e.get("index"), int)
            and not isinstance(e.get("index"), bool)
            and isinstance(e.get("bracket"), list)
            and len(e["bracket"]) == 2
            and all(isinstance(b, (int, float)) and not isinstance(b, bool) for b in e["bracket"])
            and isinstance(e.get("data", {}), dict)
            and all(isinstance(k, str) and isinstance(v, str) for k, v in e.get("data", {}).items())
        )
        if not ok:
            raise InvalidInputError(f"a special point record is malformed: {str(e):.120}")
    return meta


def _same(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return bool(np.array_equal(a, b, equal_nan=True))


def _array_to_json(a: np.ndarray) -> dict[str, Any]:
    """Exact JSON form of a float or integer array (floats by ``float.hex``: the branch ``.json`` format of version 1,
    kept so that its files load; not graphio's attribute encoding)."""
    a = np.asarray(a)
    values = [float(v).hex() for v in a.ravel()] if a.dtype.kind == "f" else a.ravel().tolist()
    return {"dtype": a.dtype.str, "shape": list(a.shape), "values": values}


def _array_from_json(d: dict[str, Any]) -> np.ndarray:
    """The array written by :func:`_array_to_json`, checked."""
    if (
        not isinstance(d, dict)
        or not isinstance(d.get("values"), list)
        or not isinstance(d.get("dtype"), str)
        or not isinstance(d.get("shape"), list)
        or not all(isinstance(k, int) and k >= 0 for k in d["shape"])
    ):
        raise InvalidInputError(f"an encoded array is malformed: {str(d):.80}")
    dtype = np.dtype(d["dtype"])
    if dtype.str != d["dtype"] or dtype.kind not in "biuf":
        raise InvalidInputError(f"an encoded array has dtype {dtype}, not numbers")
    values = [float.fromhex(v) for v in d["values"]] if dtype.kind == "f" else d["values"]
    return np.array(values, dtype=dtype).reshape(d["shape"])
