"""pathfollow: continuation of solution and eigenvalue branches, and the singularities where they meet."""

from __future__ import annotations

import logging

from . import units
from .boundary import BoundaryCurve, BoundaryPoint, StabilityBoundary, stability_boundary
from .branch import Branch, SpecialPoint
from .branchcuts import BranchCut, branch_cuts
from .branchep import BranchEP
from .campbell import CampbellDiagram, campbell
from .codim2 import BifurcationCurve, CurvePoint, track_fold, track_hopf
from .continuation import Continuation, Event, continuation, switch_branch
from .crossings import Crossing, StabilityEvent
from .eigenbranch import EigenBranch, follow_eigenvalue
from .epcurves import EPCurve, track_ep
from .epsearch import DiabolicalPoint, EPSearch, find_eps
from .errors import InvalidInputError, PathfollowError, PathfollowWarning, SingularStartError
from .exceptional import ExceptionalPoint, locate_ep
from .families import Family, Linear, NonlinearFamily, PolynomialFamily, QuadraticFamily
from .graph import add_stability_boundary, singularity_graph
from .graphio import read_graph, write_graph
from .interop import RotorFamily, load_rotor, rotor_family
from .plots import plot_campbell, plot_plane, plot_rotor_campbell, plot_stability, plot_surfaces, plot_trajectories
from .settings import ContinuationSettings
from .surfaces import EigenvalueSurfaces, eigenvalue_surfaces
from .surveys import Survey, SurveyError, campbell_grid, survey_eps, survey_graphs
from .system import System
from .unfolding import Unfolding, unfold

__all__ = [
    "BifurcationCurve",
    "BoundaryCurve",
    "BoundaryPoint",
    "StabilityBoundary",
    "stability_boundary",
    "plot_stability",
    "plot_rotor_campbell",
    "units",
    "CurvePoint",
    "track_fold",
    "track_hopf",
    "BranchCut",
    "BranchEP",
    "EigenvalueSurfaces",
    "branch_cuts",
    "eigenvalue_surfaces",
    "DiabolicalPoint",
    "EPCurve",
    "EPSearch",
    "ExceptionalPoint",
    "Unfolding",
    "find_eps",
    "locate_ep",
    "track_ep",
    "unfold",
    "singularity_graph",
    "Survey",
    "SurveyError",
    "survey_eps",
    "survey_graphs",
    "campbell_grid",
    "add_stability_boundary",
    "read_graph",
    "write_graph",
    "plot_campbell",
    "plot_plane",
    "plot_surfaces",
    "plot_trajectories",
    "Branch",
    "CampbellDiagram",
    "Crossing",
    "EigenBranch",
    "Family",
    "Linear",
    "NonlinearFamily",
    "PolynomialFamily",
    "QuadraticFamily",
    "RotorFamily",
    "load_rotor",
    "rotor_family",
    "StabilityEvent",
    "campbell",
    "follow_eigenvalue",
    "Continuation",
    "ContinuationSettings",
    "Event",
    "InvalidInputError",
    "PathfollowError",
    "PathfollowWarning",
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
