"""Closed solution curves come back to their start without drift."""

import numpy as np

import pathfollow as pf


def test_circle_closes():
    br = pf.continuation(lambda x, p: x**2 + p**2 - 1, [0.6], 0.8, (-2, 2), ds=0.05)
    assert br.status == "closed"
    assert np.allclose(br.x[-1], br.x[0], atol=1e-9) and abs(br.p[-1] - br.p[0]) <= 1e-9
    assert np.max(np.abs(br.x[:, 0] ** 2 + br.p**2 - 1)) <= 1e-10
    folds = sorted(q.p for q in br.points("fold"))
    assert np.allclose(folds, [-1, 1], atol=1e-10)


def test_ellipse_in_two_unknowns_closes_with_exact_folds():
    # x1^2/4 + x2^2 + p^2 = 1 on the plane x1 = x2 + 0.3 p
    F = lambda x, p: np.array([x[0] ** 2 / 4 + x[1] ** 2 + p**2 - 1, x[0] - x[1] - 0.3 * p])
    x0 = 2 / np.sqrt(5)
    br = pf.continuation(F, [x0, x0], 0.0, (-2, 2), ds=0.05, max_steps=2000)
    assert br.status == "closed"
    assert np.linalg.norm(br.x[-1] - br.x[0]) + abs(br.p[-1] - br.p[0]) <= 1e-9
    # without x1 the curve is the ellipse z^T Q z = 1 in z = (x2, p), whose extreme p is sqrt(Q^-1[1, 1])
    Q = np.array([[1 / 4 + 1, 0.3 / 4], [0.3 / 4, 0.09 / 4 + 1]])
    p_max = np.sqrt(np.linalg.inv(Q)[1, 1])
    folds = sorted(q.p for q in br.points("fold"))
    assert np.allclose(folds, [-p_max, p_max], atol=1e-10)
