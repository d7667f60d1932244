"""Simple branch points: location against closed forms, and switching to the other branch."""

import numpy as np
import pytest

import pathfollow as pf


def test_pitchfork_located_and_switched():
    br = pf.continuation(lambda x, p: x * (p - x**2), [0.0], -1.0, (-1, 1), ds=0.05)
    assert br.status == "completed"
    (bp,) = br.special_points
    assert bp.kind == "branch_point" and abs(bp.p) <= 1e-10 and abs(bp.x[0]) <= 1e-10
    for direction in (1, -1):
        other = pf.switch_branch(br, bp, direction=direction)
        assert other.status == "completed" and other.p[-1] == 1.0
        assert np.all(np.sign(other.x[:, 0]) == direction)
        assert np.max(np.abs(other.x[:, 0] ** 2 - other.p)) <= 1e-10


def test_transcritical_switch_lands_on_the_diagonal():
    br = pf.continuation(lambda x, p: x * (p - x), [0.0], -1.0, (-1, 1), ds=0.1)
    (bp,) = br.points("branch_point")
    assert abs(bp.p) <= 1e-10
    other = pf.switch_branch(br, 0)
    assert np.max(np.abs(other.x[:, 0] - other.p)) <= 1e-10
    assert other.p[0] > 0 and other.p[-1] == 1.0


def test_branch_point_off_the_axes_in_two_unknowns():
    # x = 0 is a branch; the other is p = 1 + x1^2, x2 = x1^2; the branch point sits at p = 1.
    def F(x, p):
        return np.array([(p - 1) * x[0] - 2 * x[0] ** 3 + x[1] * x[0], x[1] - x[0] ** 2])

    br = pf.continuation(F, [0.0, 0.0], 0.0, (0, 3), ds=0.1)
    (bp,) = br.points("branch_point")
    assert abs(bp.p - 1) <= 1e-10
    other = pf.switch_branch(br, bp, ds=0.05)
    assert np.max(np.abs(other.p - 1 - other.x[:, 0] ** 2)) <= 1e-9
    assert np.max(np.abs(other.x[:, 1] - other.x[:, 0] ** 2)) <= 1e-9
    assert other.p[-1] == 3.0


def test_loaded_branch_needs_F_to_switch(tmp_path):
    F = lambda x, p: x * (p - x**2)
    br = pf.continuation(F, [0.0], -1.0, (-1, 1), ds=0.05)
    br.save(tmp_path / "b.npz")
    loaded = pf.load_branch(tmp_path / "b.npz")
    with pytest.raises(pf.InvalidInputError, match="pass F"):
        pf.switch_branch(loaded, 0)
    other = pf.switch_branch(loaded, 0, (-1, 1), F=F)
    assert np.max(np.abs(other.x[:, 0] ** 2 - other.p)) <= 1e-10


def test_switch_needs_a_branch_point():
    br = pf.continuation(lambda x, p: x**2 - p, [1.0], 1.0, (-1, 2), direction=-1)
    with pytest.raises(pf.InvalidInputError, match="branch_point"):
        pf.switch_branch(br, 0)
