"""The exceptions pathfollow raises; all derive from :class:`PathfollowError`."""

from __future__ import annotations

__all__ = ["PathfollowError", "InvalidInputError", "SingularStartError", "PathfollowWarning"]


class PathfollowError(Exception):
    """Base class of every error raised by pathfollow."""


class InvalidInputError(PathfollowError, ValueError):
    """An argument has the wrong shape, type or value; the message says what to change."""


class SingularStartError(PathfollowError):
    """The starting point is singular (for instance a branch point): no unique tangent exists."""


class PathfollowWarning(UserWarning):
    """A computation ended without its result (for instance a branch with status "failed").

    Issued with :func:`warnings.warn`, so it is seen without any logging set up; the result
    itself still holds every point computed and says why in its ``message``.
    """
