"""The exceptions pathfollow raises; all derive from :class:`PathfollowError`."""

from __future__ import annotations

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
