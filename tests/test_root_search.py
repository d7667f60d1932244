"""The crossing search's root finder (:func:`pathfollow.crossings.bracketed_root`) against roots known exactly."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from pathfollow.crossings import bracketed_root


def _search(f, guess, extrapolate, ftol=0.0, propose=None):
    calls = []

    def counted(x):
        calls.append(x)
        return f(x)

    x = bracketed_root(counted, 0.0, f(0.0), 1.0, f(1.0), guess, ftol=ftol, extrapolate=extrapolate, propose=propose)
    return x, calls


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.floats(0.05, 0.95), st.floats(0.2, 20.0), st.floats(-0.5, 0.5), st.floats(-0.3, 0.3))
def test_extrapolated_root_is_as_close_and_costs_no_more(root, rate, bend, offset):
    # f(x) = sinh(rate (x - root)) + bend (x - root)^2 rate: one root in [0, 1], curved and steep or flat
    f = lambda x: np.sinh(rate * (x - root)) + bend * rate * (x - root) ** 2
    guess = float(np.clip(root + offset, 0.01, 0.99))
    plain, plain_calls = _search(f, guess, extrapolate=False)
    early, early_calls = _search(f, guess, extrapolate=True)
    assert abs(plain - root) <= 1e-12 and abs(early - root) <= 1e-12
    assert len(early_calls) <= len(plain_calls)
    if early not in early_calls:  # returned a step beyond its last evaluation: that evaluation is saved
        assert len(early_calls) < len(plain_calls)


def test_extrapolation_stops_at_the_noise_of_f():
    # f known to 1e-9 only (ftol), slope 1e-2: the root is located to 1e-9 / 1e-2 = 1e-7, and no closer is asked
    root = 0.3141592653589793
    noise = lambda x: 1e-9 * np.sin(1e9 * x)
    f = lambda x: 1e-2 * (x - root) + noise(x)
    x, calls = _search(f, 0.35, extrapolate=True, ftol=1e-9)
    assert abs(x - root) <= 2e-7
    assert len(calls) <= 6


@settings(max_examples=80, deadline=None, derandomize=True)
@given(
    st.floats(0.05, 0.95),
    st.floats(0.2, 20.0),
    st.floats(-0.5, 0.5),
    st.lists(st.one_of(st.none(), st.floats(-50.0, 50.0)), min_size=1, max_size=12),
)
# (where the error estimate from the last step ratio alone extrapolated to 6e-7 off)
@example(
    0.1457597811, 0.5528899773, -0.2612011923, [38.88, 43.8, 41.24, None, 36.06, None, 43.11, 27.61, 3.58, 3.07, None]
)
def test_a_model_of_the_wrong_curvature_costs_evaluations_never_the_root(root, rate, bend, curvatures):
    # the proposals of models that interpolate f at the last two points (as the crossing search's cubics do at
    # its last iterates), with arbitrary curvature, or none: they converge like the secant method or better, to
    # the tolerance (1e-13 here); with extrapolation, whose error estimate a model converging only linearly at
    # the end can fool, to a few tolerances
    f = lambda x: np.sinh(rate * (x - root)) + bend * rate * (x - root) ** 2
    for extrapolate, tol in ((False, 1e-12), (True, 1e-11)):
        turn, last = iter(range(10**6)), [0.5]

        def propose(x, lo, hi, turn=turn, last=last):
            c, previous = curvatures[next(turn) % len(curvatures)], last[-1]
            last.append(x)
            if c is None or previous == x:
                return None
            # q(t) = f(x) + s (t - x) + c (t - x) (t - previous), with q(previous) = f(previous)
            s = (f(x) - f(previous)) / (x - previous)
            roots = np.roots([c, s - c * (x - previous), f(x)]) if abs(c) > 1e-9 else np.array([-f(x) / s])
            roots = x + roots[np.abs(roots.imag) <= 1e-12].real
            return float(roots[np.argmin(np.abs(roots - x))]) if roots.size else None

        x, calls = _search(f, 0.5, extrapolate, propose=propose)
        assert abs(x - root) <= tol and len(calls) <= 30


@settings(max_examples=80, deadline=None, derandomize=True)
@given(
    st.floats(0.05, 0.95),
    st.lists(
        st.tuples(st.floats(0.01, 100.0), st.sampled_from([1, 1, 1, -1])).map(lambda t: t[0] * t[1]),
        min_size=1,
        max_size=8,
    ),
)
def test_a_wild_model_is_overruled_by_the_safeguards(root, slopes):
    # models through f at the last point only, with slopes 0.01 to 100 times f's, some of the wrong sign: their
    # steps overshoot (towards f's second root, at 1.05), turn back out of the bracket or crawl, and bisection takes
    # over; the root is found to the tolerance times the slope error, with no more evaluations than bisection's
    # (45) three times over (no extrapolation: its estimate takes the step for the error, which such a model's is not)
    f = lambda x: (x - root) * (x - 1.05)
    df = lambda x: 2 * x - root - 1.05
    turn = iter(range(10**6))
    propose = lambda x, lo, hi: x - f(x) / (df(x) * slopes[next(turn) % len(slopes)])
    x, calls = _search(f, 0.5, False, propose=propose)
    assert abs(x - root) <= 1e-11 and len(calls) <= 3 * 45


def test_an_exact_model_needs_two_evaluations():
    # proposals at the root itself: one evaluation at the guess, one at the proposed root, which is returned
    root = 0.3141592653589793
    f = lambda x: np.tanh(3 * (x - root))
    calls = []
    counted = lambda x: calls.append(x) or f(x)
    x = bracketed_root(counted, 0.0, f(0.0), 1.0, f(1.0), 0.6, extrapolate=True, propose=lambda x, lo, hi: root)
    assert x == root and len(calls) == 2


LO, HI = 2.0, 2.5  # the bracket of the model tests (not [0, 1]: the models' scaling to it counts)


def _polynomial_branches(root, a, b, sizes, part):
    """Two branches that are polynomials of ``(q - root) / (HI - LO)``, of degree one below their numbers of points
    (their models are then exact), whose ``part`` is equal at ``root`` (the other part is not); and those models, on
    points spread over the bracket (shifted by a fiftieth of it)."""

    def branch(coefs, degree, at_root):
        return lambda q: at_root + sum(c * ((q - root) / (HI - LO)) ** (k + 1) for k, c in enumerate(coefs[:degree]))

    other = 0.7 if part is np.imag else 0.7j
    one, two = branch(a, sizes[0] - 1, 2.0 + 1.0j), branch(b, sizes[1] - 1, 2.0 + 1.0j + other)
    nodes = lambda n: LO + (HI - LO) * (np.linspace(0.0, 1.0, n) + 0.02)
    models = [[(q, f(q), None) for q in nodes(n)] for f, n in zip((one, two), sizes)]
    return one, two, models


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    st.floats(0.1, 0.9),
    st.lists(st.complex_numbers(max_magnitude=3.0), min_size=3, max_size=3),
    st.lists(st.complex_numbers(max_magnitude=3.0), min_size=3, max_size=3),
    st.sampled_from([np.real, np.imag]),
    st.sampled_from([(4, 4), (4, 3), (2, 4)]),
)
def test_model_root_is_a_root_of_the_difference(fraction, a, b, part, sizes):
    # Newton on the difference of the models may leave the bracket (None), but what it returns is a root
    from pathfollow.crossings import _model_root

    root = LO + fraction * (HI - LO)
    one, two, models = _polynomial_branches(root, a, b, sizes, part)
    found = _model_root(models, part, float(np.clip(root + 0.05 * (HI - LO), LO, HI)), LO, HI)
    if found is not None:
        assert LO < found < HI
        assert abs(part(one(found) - two(found))) <= 1e-13  # (a multiple root is located only as well as that)


@pytest.mark.parametrize("part", [np.real, np.imag])
@pytest.mark.parametrize("sizes", [(4, 4), (4, 3), (3, 2), (2, 2)])
def test_model_root_of_a_simple_root_nearby(part, sizes):
    from pathfollow.crossings import _model_root

    root = LO + 0.4142135623730951 * (HI - LO)
    one, two, models = _polynomial_branches(
        root, [1 + 2j, 0.5 - 1j, 0.3 + 0.2j], [-0.2 - 0.5j, 0.1j, -0.4], sizes, part
    )
    assert abs(_model_root(models, part, root + 0.05 * (HI - LO), LO, HI) - root) <= 1e-14
