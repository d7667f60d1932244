"""Checks of user-supplied numbers, shared by the engine and the families."""

from __future__ import annotations

import math
import numbers

import numpy as np

from .errors import InvalidInputError

__all__ = ["real_number"]


def real_number(value, what: str, error: type[Exception] = InvalidInputError) -> float:
    """``value`` as a finite float; complex, non-numeric and non-finite values are an ``error`` naming ``what``."""
    if isinstance(value, (complex, np.complexfloating)) or (isinstance(value, np.ndarray) and value.dtype.kind == "c"):
        raise error(f"{what} must be a real number, got the complex value {value!r}")
    if isinstance(value, (str, bytes)) or not isinstance(value, (numbers.Real, np.ndarray, np.generic)):
        raise error(f"{what} must be a real number, got {value!r:.80} ({type(value).__name__})")
    try:
        out = float(np.asarray(value, dtype=float).reshape(()))
    except (TypeError, ValueError) as exc:
        raise error(f"{what} must be one real number, got {value!r:.80}") from exc
    if not math.isfinite(out):
        raise error(f"{what} is {out}; it must be finite")
    return out
