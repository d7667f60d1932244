"""pathfollow: continuation of solution and eigenvalue branches, and the singularities where they meet."""

from __future__ import annotations

import logging

from .branch import Branch, SpecialPoint
from .campbell import CampbellDiagram, Crossing, StabilityEvent, campbell
from .continuation import Continuation, Event, continuation, switch_branch
from .eigenbranch import EigenBranch, follow_eigenvalue
from .errors import InvalidInputError, PathfollowError, SingularStartError
from .families import NonlinearFamily, PolynomialFamily, QuadraticFamily
from .settings import ContinuationSettings
from .system import System

__all__ = [
    "Branch",
    "CampbellDiagram",
    "Crossing",
    "EigenBranch",
    "NonlinearFamily",
    "PolynomialFamily",
    "QuadraticFamily",
    "StabilityEvent",
    "campbell",
    "follow_eigenvalue",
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
