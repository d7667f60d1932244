"""Property tests: folds and pitchforks hidden in random coordinates are found where they were put."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import pathfollow as pf


def _orthogonal(rng, m):
    q, r = np.linalg.qr(rng.standard_normal((m, m)))
    return q * np.sign(np.diag(r))


problems = st.tuples(st.integers(1, 6), st.floats(-2, 2), st.integers(0, 2**32 - 1), st.sampled_from(["casadi", "fd"]))


def _embedded(first, m, seed, how):
    """``F(x, p) = Q diag(scale) (first(y1, p), y2, ..., ym)`` with ``y = R (x - c)``: random coordinates."""
    rng = np.random.default_rng(seed)
    R, Q = _orthogonal(rng, m), _orthogonal(rng, m)
    c = rng.uniform(-1, 1, m)
    scale = rng.uniform(0.5, 2.0, m)

    def F(x, p):
        y = R @ (x - c)
        g = np.array([first(y[0], p)] + [y[i] for i in range(1, m)], dtype=object if how == "casadi" else float)
        out = Q @ (scale * g)
        return out if how == "casadi" else np.asarray(out, dtype=float)

    return F, R, c


@settings(max_examples=25, deadline=None)
@given(problems)
def test_fold_in_random_coordinates(problem):
    m, p_star, seed, how = problem
    F, R, c = _embedded(lambda y, p: y**2 - (p - p_star), m, seed, how)
    x_start = c + R.T @ np.r_[1.0, np.zeros(m - 1)]
    br = pf.continuation(F, x_start, p_star + 1, (p_star - 1, p_star + 2), direction=-1, ds=0.05)
    assert br.status == "completed" and br.stats["jacobian"] == {"casadi": "casadi"}.get(how, "finite-difference")
    (fold,) = br.points("fold")
    assert abs(fold.p - p_star) <= 1e-10
    assert np.max(np.abs(fold.x - c)) <= 1e-5
    assert np.max(br.residual) <= 1e-9


@settings(max_examples=20, deadline=None)
@given(problems)
def test_pitchfork_in_random_coordinates(problem):
    m, p_star, seed, how = problem
    F, R, c = _embedded(lambda y, p: y * (p - p_star - y**2), m, seed, how)
    br = pf.continuation(F, c, p_star - 1, (p_star - 1, p_star + 1), ds=0.05)
    (bp,) = br.points("branch_point")
    assert abs(bp.p - p_star) <= 1e-10 and np.max(np.abs(bp.x - c)) <= 1e-8
    other = pf.switch_branch(br, bp)
    y = (other.x - c) @ R.T
    assert np.max(np.abs(y[:, 0] ** 2 - (other.p - p_star))) <= 1e-9
    assert np.max(np.abs(y[:, 1:]), initial=0.0) <= 1e-9
