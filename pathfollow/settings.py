"""Settings of the continuation engine."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

from .errors import InvalidInputError

__all__ = ["ContinuationSettings"]


@dataclass(frozen=True)
class ContinuationSettings:
    """Settings of pseudo-arclength continuation.

    Parameters
    ----------
    ds, ds_min, ds_max : float
        Initial, smallest and largest pseudo-arclength step (defaults 0.01, 1e-8, 0.1).
        Arclength is measured in the norm ``|X|^2 = 2*(theta*|x|^2/n + (1-theta)*p^2)``.
    direction : {+1, -1}
        Start towards increasing (+1, default) or decreasing (-1) ``p``.
    max_steps : int
        Step budget: at most this many accepted steps (default 1000).
    theta : float
        Weight of the state against the parameter in the arclength norm, in (0, 1)
        (default 0.5, which weighs the rms of ``x`` and ``p`` equally).
    predictor : {"tangent", "secant"}
        Predictor of each step (default "tangent").
    newton_tol, step_tol : float
        Newton converges when ``max|F| <= newton_tol`` and the last correction satisfies
        ``max|dX| <= step_tol * (1 + max|X|)`` (defaults 1e-10 and 1e-8). Where rounding
        keeps ``max|F|`` above ``newton_tol`` (large terms: a fine mesh, SI units) the
        residual target is the rounding floor ``100 eps (|F_x| |x| + |F_p| |p|)`` instead
        (see :mod:`pathfollow.corrector`), so ``newton_tol`` is the target when reachable.
    max_newton : int
        Newton iterations allowed per step before the step is rejected (default 8).
    newton_target : int
        Newton iterations (the first one a chord step) wanted per step: fewer grow the next
        step by ``max_growth``, exactly as many by ``sqrt(max_growth)``, more shrink it by
        ``newton_target / iterations``, at least by half (default 3).
    max_growth : float
        Largest factor by which one step may grow the step size (default 2).
    max_angle : float
        Largest angle (radians) between consecutive tangents; a step turning more is
        rejected and halved, so it never jumps to a nearby branch (default 0.25, about 14 deg).
    max_correction : float
        Largest distance of the corrected point from the predictor, as a multiple of the
        step; a step whose corrector goes further (onto another branch) is rejected (default 0.5).
    detect_folds, detect_branch_points : bool
        Detect and locate folds / simple branch points (default True).
    locate_tol : float
        Special points and events are located to this arclength tolerance (default 1e-13).
    stop_at : tuple of str
        Kinds of special point ("fold", "branch_point", "hopf") at which to stop (default none).
    close_tol : float
        A branch whose segment passes within ``close_tol`` of its start (in the arclength
        norm) with the start's direction is a closed curve and stops there (default 1e-6).
    progress : bool or None
        Show a tqdm progress bar; None (default) shows it only on a terminal.
    stability : bool
        Read the branch as equilibria of ``x' = F(x, p)``: keep the eigenvalues of ``F_x`` nearest the
        imaginary axis at every point and detect Hopf points (default False).
    n_eigenvalues : int
        For a sparse Jacobian, the eigenvalues computed near ``0`` and near each critical frequency
        (default 6; a dense Jacobian gives all of them).

    Examples
    --------
    >>> import pathfollow as pf
    >>> settings = pf.ContinuationSettings(ds=0.05, ds_max=0.5)
    >>> settings.updated(max_steps=200).max_steps, settings.max_steps
    (200, 1000)
    >>> settings.updated(step=0.1)
    Traceback (most recent call last):
        ...
    pathfollow.errors.InvalidInputError: unknown continuation setting(s) ['step']; known settings are [...]
    """

    ds: float = 0.01
    ds_min: float = 1e-8
    ds_max: float = 0.1
    direction: int = 1
    max_steps: int = 1000
    theta: float = 0.5
    predictor: str = "tangent"
    newton_tol: float = 1e-10
    step_tol: float = 1e-8
    max_newton: int = 8
    newton_target: int = 3
    max_growth: float = 2.0
    max_angle: float = 0.25
    max_correction: float = 0.5
    detect_folds: bool = True
    detect_branch_points: bool = True
    locate_tol: float = 1e-13
    stop_at: tuple[str, ...] = ()
    close_tol: float = 1e-6
    progress: bool | None = None
    stability: bool = False
    n_eigenvalues: int = 6

    def __post_init__(self) -> None:
        positive = ("ds", "ds_min", "ds_max", "newton_tol", "step_tol", "locate_tol", "close_tol", "max_correction")
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InvalidInputError(f"setting {name}={value!r} must be a positive finite number")
        if not self.ds_min <= self.ds <= self.ds_max:
            raise InvalidInputError(
                f"need ds_min <= ds <= ds_max, got ds_min={self.ds_min}, ds={self.ds}, ds_max={self.ds_max}"
            )
        if self.direction not in (1, -1):
            raise InvalidInputError(f"direction must be +1 or -1, got {self.direction!r}")
        if not 0 < self.theta < 1:
            raise InvalidInputError(f"theta must lie in (0, 1), got {self.theta!r}")
        if self.predictor not in ("tangent", "secant"):
            raise InvalidInputError(f"predictor must be 'tangent' or 'secant', got {self.predictor!r}")
        for name in ("max_steps", "max_newton", "newton_target", "n_eigenvalues"):
            if not (isinstance(getattr(self, name), int) and getattr(self, name) >= 1):
                raise InvalidInputError(f"setting {name} must be a positive integer, got {getattr(self, name)!r}")
        if not self.max_growth >= 1:
            raise InvalidInputError(f"max_growth must be >= 1, got {self.max_growth!r}")
        if not 0 < self.max_angle < math.pi / 2:
            raise InvalidInputError(f"max_angle must lie in (0, pi/2) radians, got {self.max_angle!r}")
        unknown = set(self.stop_at) - {"fold", "branch_point", "hopf"}
        if unknown:
            raise InvalidInputError(f"stop_at accepts 'fold', 'branch_point' and 'hopf', not {sorted(unknown)}")
        if "hopf" in self.stop_at and not self.stability:
            raise InvalidInputError("stop_at='hopf' needs stability=True (Hopf points are found from the eigenvalues)")

    def updated(self, **changes: Any) -> ContinuationSettings:
        """Return a copy with the named settings changed; unknown names are an error."""
        known = {f.name for f in fields(self)}
        unknown = set(changes) - known
        if unknown:
            raise InvalidInputError(
                f"unknown continuation setting(s) {sorted(unknown)}; known settings are {sorted(known)}"
            )
        if "stop_at" in changes and isinstance(changes["stop_at"], str):
            changes["stop_at"] = (changes["stop_at"],)
        return replace(self, **changes)
