"""Branch identity of the perturbed Fig. 1 rotor against an independent fine dense sweep."""

import numpy as np
import pytest
from references import fine_tracks
from scipy.optimize import linear_sum_assignment

import pathfollow as pf
from problems import rotor6


def test_fig1_branches_follow_the_reference_without_jumps():
    fam = rotor6.family()
    fine = np.linspace(0.0, 8.0, 8001)
    reference = fine_tracks(fam, rotor6.FIG1, fine)
    p_eval = fine[::20]
    cd = pf.campbell(fam, "Omega", (0.0, 8.0), fixed=rotor6.FIG1, p_eval=p_eval)
    ours = np.array([br.eigenvalue for br in cd.branches]).T  # (points, branches)
    assert ours.shape == (len(p_eval), 12)
    for br in cd.branches:
        assert np.array_equal(br.p, p_eval) and br.status == "completed"
    ref = reference[::20]
    for k in range(len(p_eval)):
        # at every speed our twelve eigenvalues are exactly the twelve eigenvalues (a permutation: no branch on
        # another's)
        distance = np.abs(ours[k][:, None] - ref[k][None, :])
        rows, cols = linear_sum_assignment(distance)
        assert distance[rows, cols].max() <= 1e-8
    # identity: each branch keeps its reference track, except where it passes an EP (identity there is a convention)
    for i, br in enumerate(cd.branches):
        track = [int(np.argmin(np.abs(ref[k] - ours[k, i]))) for k in range(len(p_eval))]
        changes = [k for k in range(1, len(track)) if track[k] != track[k - 1]]
        ep_ps = [ep.p for ep in br.exceptional_points]
        for k in changes:
            assert any(p_eval[k - 1] - 1e-9 <= q <= p_eval[k] + 1e-9 for q in ep_ps), (
                f"branch {i} jumped near Omega = {p_eval[k]}"
            )


@pytest.mark.parametrize("m", [161, 102, 101, 77, 21])
def test_eig_method_agrees_with_arclength_through_the_eps(m):
    # both pass the EPs by one convention: the same branches along the whole span, and the same EPs
    fam = rotor6.family()
    p_eval = np.linspace(0.0, 8.0, m)
    slow = pf.campbell(fam, "Omega", (0.0, 8.0), fixed=rotor6.FIG1, p_eval=p_eval, method="arclength")
    fast = pf.campbell(fam, "Omega", (0.0, 8.0), fixed=rotor6.FIG1, p_eval=p_eval, method="eig")
    for a, b in zip(slow.branches, fast.branches):
        assert np.abs(b.eigenvalue - a.eigenvalue).max() <= 1e-8
    assert len(fast.exceptional_points) == len(slow.exceptional_points) == 6
    for e, f in zip(slow.exceptional_points, fast.exceptional_points):
        assert abs(e.p - f.p) <= 1e-12 * e.p and e.branches == f.branches
    for br in fast.branches:
        for p, lam, u in zip(br.p, br.eigenvalue, br.eigenvector):
            L = fam.matrix(lam, {"Omega": p, **rotor6.FIG1})
            assert np.linalg.norm(L @ u) <= 1e-10 * np.linalg.norm(L)
