"""What every result of pathfollow shares: ``status``, ``message``, ``success``, exact save and load.

A result is a dataclass deriving from :class:`Result`. :meth:`Result.save` writes it to a ``.npz``
file, every array as itself and everything else (numbers, strings, complex numbers, tuples, lists,
dicts, nested records) in one JSON document beside them: loading gives back equal values to the
last bit. Fields that hold code rather than data (a callable, the continuation a branch came
from) are listed in ``_unsaved`` and come back as their defaults. Records nested in results (the
special points of a branch, the EPs on an eigenvalue branch) are dataclasses registered with
:func:`record`, so that a file names only types pathfollow knows.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, TypeVar

import numpy as np

from .errors import InvalidInputError

__all__ = ["Result", "record"]

_TYPES: dict[str, type] = {}
T = TypeVar("T")


def record(cls: type[T]) -> type[T]:
    """Register a dataclass that results hold, so that it can be saved and loaded inside them."""
    _TYPES[cls.__name__] = cls
    return cls


class Result:
    """The base of result dataclasses: ``status`` and ``message`` fields, ``success``, :meth:`save`, :meth:`load`.

    ``SUCCESS`` lists the statuses that count as a success (a subclass may define ``success`` itself).
    """

    SUCCESS: ClassVar[tuple[str, ...]] = ("completed",)
    _unsaved: ClassVar[tuple[str, ...]] = ()
    if TYPE_CHECKING:  # read-only here: a field of most subclasses, a property of others (BifurcationCurve, ...)

        @property
        def status(self) -> str: ...

        @property
        def message(self) -> str: ...

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        record(cls)

    @property
    def success(self) -> bool:
        return self.status in self.SUCCESS

    def save(self, path: str | Path) -> None:
        """Write the result to ``path`` (``.npz``), exactly."""
        path = Path(path)
        if path.suffix != ".npz":
            raise InvalidInputError(f"{type(self).__name__}.save writes .npz files, got {str(path)!r}")
        arrays: dict[str, Any] = {}  # Any: numpy's savez stub would take a key allow_pickle for its flag
        meta = json.dumps(_to_tree(self, arrays))
        np.savez(path, __meta__=np.array(meta), **arrays)

    @classmethod
    def load(cls, path: str | Path):
        """Read a result written by :meth:`save`."""
        try:
            with np.load(Path(path), allow_pickle=False) as data:
                arrays = {k: data[k] for k in data.files}
        except (OSError, ValueError) as exc:
            raise InvalidInputError(f"cannot read {str(path)!r} as a saved result (.npz): {exc}") from exc
        try:
            obj = _from_tree(json.loads(str(arrays.pop("__meta__"))), arrays)
        except (KeyError, TypeError, ValueError) as exc:
            raise InvalidInputError(f"{str(path)!r} is not a saved pathfollow result: {exc!r}") from exc
        if not isinstance(obj, cls):
            raise InvalidInputError(f"{str(path)!r} holds a {type(obj).__name__}, not a {cls.__name__}")
        return obj


def _to_tree(value: Any, arrays: dict[str, np.ndarray]) -> Any:
    """A JSON-ready tree of ``value``, its arrays moved to ``arrays`` (the ``.npz`` format of :meth:`Result.save`;
    graphio's and :meth:`Branch.save`'s JSON encodings are file formats of their own)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        kind = type(value).__name__
        if _TYPES.get(kind) is not type(value):
            raise InvalidInputError(f"cannot save a {kind}: it is not a registered pathfollow record")
        skip = getattr(value, "_unsaved", ())
        fields = {
            f.name: _to_tree(getattr(value, f.name), arrays) for f in dataclasses.fields(value) if f.name not in skip
        }
        return {"__record__": kind, "fields": fields}
    if isinstance(value, np.ndarray):
        if value.dtype == object:
            return {"__objects__": _to_tree(value.ravel().tolist(), arrays), "shape": list(value.shape)}
        key = f"a{len(arrays)}"
        arrays[key] = value
        return {"__array__": key}
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    if isinstance(value, (complex, np.complexfloating)):
        return {"__complex__": [float(value.real), float(value.imag)]}
    if isinstance(value, tuple):
        return {"__tuple__": [_to_tree(v, arrays) for v in value]}
    if isinstance(value, list):
        return [_to_tree(v, arrays) for v in value]
    if isinstance(value, dict):
        if not all(isinstance(k, str) for k in value):
            raise InvalidInputError(f"cannot save a dict with keys {list(value)[:3]}: only str keys")
        return {"__dict__": {k: _to_tree(v, arrays) for k, v in value.items()}}
    if value is None or isinstance(value, str):
        return value
    raise InvalidInputError(f"cannot save a value of type {type(value).__name__}")


def _from_tree(tree: Any, arrays: dict[str, np.ndarray]) -> Any:
    """The value of a tree written by :func:`_to_tree`."""
    if isinstance(tree, list):
        return [_from_tree(v, arrays) for v in tree]
    if not isinstance(tree, dict):
        return tree
    if "__record__" in tree:
        cls = _TYPES[tree["__record__"]]
        fields = {k: _from_tree(v, arrays) for k, v in tree["fields"].items()}
        return cls(**fields)
    if "__array__" in tree:
        return arrays[tree["__array__"]]
    if "__objects__" in tree:
        out = np.empty(len(tree["__objects__"]), dtype=object)
        out[:] = _from_tree(tree["__objects__"], arrays)
        return out.reshape(tree["shape"])
    if "__complex__" in tree:
        return complex(*tree["__complex__"])
    if "__tuple__" in tree:
        return tuple(_from_tree(v, arrays) for v in tree["__tuple__"])
    return {k: _from_tree(v, arrays) for k, v in tree["__dict__"].items()}
