"""pathfollow: continuation of solution and eigenvalue branches, and the singularities where they meet."""

from __future__ import annotations

import logging

from .branch import Branch, SpecialPoint
from .continuation import Continuation, Event, continuation, switch_branch
from .errors import InvalidInputError, PathfollowError, SingularStartError
from .settings import ContinuationSettings
from .system import System

__all__ = [
    "Branch",
    "Continuation",
    "ContinuationSettings",
    "Event",
    "InvalidInputError",
    "PathfollowError",
    "SingularStartError",
    "SpecialPoint",
    "System",
    "continuation",
    "load_branch",
    "switch_branch",
]

__version__ = "0.1.0"

load_branch = Branch.load

logging.getLogger(__name__).addHandler(logging.NullHandler())
