"""The engine's update hook: equations re-stated mid-run without stopping and restarting.

References independent of the code: closed forms of the solution curves (a rescaled line; the
eigenpair of a rotated matrix, whose eigenvalue is constant and whose eigenvector turns with the
parameter, so the eigen-branch's normalisation must be renewed as it goes).
"""

from __future__ import annotations

import numpy as np

import pathfollow as pf
from pathfollow.continuation import renormalised


def test_the_hook_restates_the_equations_and_the_run_goes_on():
    """``F(x, p) = x / s - p`` with ``s`` halved whenever ``x > 1``: each update returns the point in the new
    unknowns (``x`` halved); the branch is ``x = s p`` piecewise (refreshed near p = 1, 2, 4, 8) and reaches
    p = 10 in one run, at ``x = 10 / 16``."""
    scale, log = [1.0], []

    def update(run):
        if run.x[0] <= 1.0:
            return None
        scale[0] /= 2
        log.append(run.p)
        return run.x / 2

    jac = lambda x, p: (np.array([[1 / scale[0]]]), np.array([-1.0]))  # (read at call time, as F)
    run = pf.Continuation(
        lambda x, p: x / scale[0] - p, [0.0], 0.0, (0.0, 10.0), jac=jac, ds=0.05, ds_max=0.2, update=update
    )
    branch = run.run()
    assert branch.status == "completed" and len(log) == 4
    assert np.allclose(log, [1, 2, 4, 8], atol=0.25)
    assert abs(branch.x[-1, 0] - 10 / 16) <= 1e-12
    assert np.all(np.diff(branch.p) > 0)  # no step back after a refresh


def test_an_eigenvector_turning_half_a_circle_is_followed_in_one_segment():
    """``A(p) = R(p) diag(1, 2) R(p)^T``: the eigenvalue 1 stays, its eigenvector turns by ``p`` radians. Over
    ``p`` in [0, 3] it turns past 60 degrees from any fixed normalisation twice: the branch completes, with
    lam = 1 and u parallel to (cos p, sin p) at every point."""

    def A(p):
        R = np.array([[np.cos(p), -np.sin(p)], [np.sin(p), np.cos(p)]])
        return R @ np.diag([1.0, 2.0]) @ R.T

    fam = pf.PolynomialFamily([lambda p: -A(p), np.eye(2)])
    br = pf.follow_eigenvalue(fam, "p", (0.0, 3.0), 1.0, np.array([1.0, 0.0]))
    assert br.status == "completed"
    assert np.max(np.abs(br.eigenvalue - 1.0)) <= 1e-10
    along = np.abs(br.eigenvector[:, 0] * np.cos(br.p) + br.eigenvector[:, 1] * np.sin(br.p))
    assert np.min(along / np.linalg.norm(br.eigenvector, axis=1)) >= 1 - 1e-10


def test_the_refresh_rule():
    c = np.array([1.0, 0.0])
    assert renormalised(c, np.array([1.0, 1.0])) is None  # 45 degrees
    new = renormalised(c, np.array([1.0, 2.0]))  # 63 degrees: a new c with c^H u = 1
    assert new is not None and abs(np.vdot(new, [1.0, 2.0]) - 1) <= 1e-15
