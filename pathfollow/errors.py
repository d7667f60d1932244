"""The exceptions pathfollow raises; all derive from :class:`PathfollowError`."""

from __future__ import annotations

__all__ = ["PathfollowError", "InvalidInputError", "SingularStartError"]


class PathfollowError(Exception):
    """Base class of every error raised by pathfollow."""


class InvalidInputError(PathfollowError, ValueError):
    """An argument has the wrong shape, type or value; the message says what to change."""


class SingularStartError(PathfollowError):
    """The starting point is singular (for instance a branch point): no unique tangent exists."""
