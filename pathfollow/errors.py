"""The exceptions pathfollow raises; all derive from :class:`PathfollowError`. (And :func:`read_checked`, which
turns a malformed file's errors into one that names the file.)"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

__all__ = ["PathfollowError", "InvalidInputError", "SingularStartError", "PathfollowWarning"]


class PathfollowError(Exception):
    """Base class of every error raised by pathfollow.

    Examples
    --------
    >>> import pathfollow as pf
    >>> try:
    ...     pf.continuation(lambda x, p: x - p, [1j], 0.0, (0.0, 1.0))
    ... except pf.PathfollowError as error:
    ...     print(type(error).__name__)
    InvalidInputError
    """


class InvalidInputError(PathfollowError, ValueError):
    """An argument has the wrong shape, type or value; the message says what to change.

    Examples
    --------
    >>> import pathfollow as pf
    >>> pf.continuation(lambda x, p: x - p, [1j], 0.0, (0.0, 1.0))
    Traceback (most recent call last):
        ...
    pathfollow.errors.InvalidInputError: x0 has complex entries; pathfollow continues real systems: ...
    """


class SingularStartError(PathfollowError):
    """The starting point is singular (for instance a branch point): no unique tangent exists.

    Examples
    --------
    >>> import pathfollow as pf
    >>> pf.continuation(lambda x, p: x * (p - x**2), [0.0], 0.0, (-1.0, 1.0))  # the pitchfork's branch point
    Traceback (most recent call last):
        ...
    pathfollow.errors.SingularStartError: the start is a singular point: ...
    """


class PathfollowWarning(UserWarning):
    """A computation ended without its result (for instance a branch with status "failed").

    Issued with :func:`warnings.warn`, so it is seen without any logging set up; the result
    itself still holds every point computed and says why in its ``message``.

    Examples
    --------
    >>> import warnings
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     br = pf.continuation(lambda x, p: x - np.sign(p - 1.5), [-1.0], 1.0, (1.0, 2.0))  # a jump at p = 1.5
    >>> print(caught[0].category.__name__, br.status, round(br.p[-1], 6))
    PathfollowWarning failed 1.5
    """


T = TypeVar("T")

_MALFORMED: tuple[type[Exception], ...] = (
    KeyError,
    IndexError,
    TypeError,
    ValueError,
    AttributeError,
    OverflowError,
    RecursionError,
    OSError,
    SyntaxError,  # np.dtype(",")
)
"""What reading a truncated, foreign or hand-edited file raises, besides the errors of the reader's format."""


def read_checked(read: Callable[[Any], T], path, what: str, writer: str, errors: tuple[type[Exception], ...] = ()) -> T:
    """``read(path)``, its failures on a malformed file (``InvalidInputError``, the common ones, ``errors``) an
    :class:`InvalidInputError` that names the file, the ``what`` it is not and the ``writer`` it should come from."""
    try:
        return read(path)
    except InvalidInputError as exc:
        raise InvalidInputError(f"{str(path)!r} is not a readable pathfollow {what}: {exc}") from None
    except _MALFORMED + errors as exc:
        raise InvalidInputError(
            f"{str(path)!r} is not a readable pathfollow {what} ({type(exc).__name__}: {str(exc):.200}); "
            f"is it complete and written by {writer}?"
        ) from None
