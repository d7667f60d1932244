"""The crossing search's root finder (:func:`pathfollow.crossings.bracketed_root`) against roots known exactly."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from pathfollow.crossings import bracketed_root


def _search(f, guess, extrapolate, ftol=0.0):
    calls = []

    def counted(x):
        calls.append(x)
        return f(x)

    x = bracketed_root(counted, 0.0, f(0.0), 1.0, f(1.0), guess, ftol=ftol, extrapolate=extrapolate)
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
