"""Bad input raises a pathfollow error naming the problem; trouble midway ends the branch with a status."""

import numpy as np
import pytest

import pathfollow as pf

F_fold = lambda x, p: x**2 - p


@pytest.mark.parametrize(
    "args, kwargs, match",
    [
        ((F_fold, [[1.0, 1.0]], 1.0, (0, 2)), {}, "1-D"),
        ((F_fold, [], 1.0, (0, 2)), {}, "non-empty"),
        ((F_fold, [np.nan], 1.0, (0, 2)), {}, "NaN or inf"),
        ((F_fold, [1.0], 5.0, (0, 2)), {}, "outside p_span"),
        ((F_fold, [1.0], 1.0, (1, 1)), {}, "two different"),
        ((F_fold, [1.0], 1.0, (0, np.inf)), {}, "finite"),
        ((F_fold, [1.0], 1.0, "ab"), {}, "p_span"),
        ((lambda x, p: np.r_[x, x], [1.0], 1.0, (0, 2)), {}, "2 value"),
        ((lambda x, p: x * np.nan, [1.0], 1.0, (0, 2)), {}, "NaN or inf"),
        ((F_fold, [1.0], 1.0, (0, 2)), {"ds_typo": 1}, "unknown continuation setting"),
        ((F_fold, [1.0], 1.0, (0, 2)), {"ds": -1}, "positive"),
        ((F_fold, [1.0], 1.0, (0, 2)), {"direction": 0}, "direction"),
        ((F_fold, [1.0], 1.0, (0, 2)), {"stop_at": ("hopf",)}, "stop_at"),
        ((F_fold, [1.0], 1.0, (0, 2)), {"jac": lambda x, p: (np.eye(2), np.ones(2))}, "shape"),
        (("not callable", [1.0], 1.0, (0, 2)), {}, "callable"),
        ((lambda x, p: np.exp(x) + 1, [1.0], 1.0, (0, 2)), {}, "not close enough"),
    ],
)
def test_bad_input_is_named(args, kwargs, match):
    with pytest.raises(pf.InvalidInputError, match=match):
        pf.continuation(*args, **kwargs)


def test_exception_in_F_at_start_is_wrapped():
    def F(x, p):
        raise KeyError("boom")

    with pytest.raises(pf.InvalidInputError, match="boom"):
        pf.continuation(F, [1.0], 1.0, (0, 2))


def test_singular_start_is_refused():
    with pytest.raises(pf.SingularStartError, match="branch point"):
        pf.continuation(lambda x, p: x * (p - x**2), [0.0], 0.0, (-1, 1))
    assert issubclass(pf.SingularStartError, pf.PathfollowError)


def test_overflow_midway_keeps_points():
    # x = p, but exp(800 p) overflows beyond p = log(max float) / 800 = 0.8872...
    F = lambda x, p: x - np.log(np.exp(800 * p)) / 800
    with pytest.warns(pf.PathfollowWarning, match="not finite"):
        br = pf.continuation(F, [0.0], 0.0, (0, 2), ds=0.05)
    assert br.status == "failed" and not br.success
    assert "ds_min" in br.message and "not finite" in br.message
    assert len(br) > 10 and 0.85 < br.p[-1] < np.log(np.finfo(float).max) / 800
    assert np.allclose(br.x[:, 0], br.p, atol=1e-10)


def test_kink_ends_at_ds_min_with_points_kept():
    with pytest.warns(pf.PathfollowWarning, match="ds_min"):
        br = pf.continuation(lambda x, p: x - np.abs(p - 0.5), [0.5], 0.0, (0, 1), ds=0.05)
    assert br.status == "failed" and "ds_min" in br.message
    assert np.all(br.p < 0.5) and br.p[-1] > 0.5 - 1e-6


def test_exception_midway_keeps_points():
    def F(x, p):
        if p > 0.5:
            raise RuntimeError("model undefined here")
        return x - p

    with pytest.warns(pf.PathfollowWarning, match="model undefined here"):
        br = pf.continuation(F, [0.0], 0.0, (0, 1), ds=0.05, jac=lambda x, p: (np.eye(1), -np.ones(1)))
    assert br.status == "failed" and "model undefined here" in br.message
    assert len(br) > 5 and np.all(br.p <= 0.5)


@pytest.mark.parametrize(
    "x0, p0, match",
    [
        ([1.0 + 2.0j], 1.0, "complex"),
        (np.array([1.0], dtype=complex), 1.0, "complex"),
        (["a"], 1.0, "real numbers"),
        ([None, 1.0], 1.0, "NaN or inf"),
        ([[1.0], [1.0, 2.0]], 1.0, "1-D array"),
        ([1.0], 1.0 + 0.5j, "complex"),
        ([1.0], np.complex128(1.0), "complex"),
        ([1.0], "1.0", "real number"),
        ([1.0], None, "real number"),
    ],
)
def test_complex_or_non_numeric_start_is_named(x0, p0, match):
    with pytest.raises(pf.InvalidInputError, match=match):
        pf.continuation(F_fold, x0, p0, (0, 2))


def test_an_event_that_is_nan_at_the_start_is_refused():
    with pytest.raises(pf.InvalidInputError, match="'bad'.*nan"):
        pf.continuation(F_fold, [1.0], 1.0, (0, 2), events=[pf.Event(lambda x, p: np.nan, name="bad")])


def test_an_event_that_turns_nan_midway_fails_the_branch_with_its_name():
    # x = sqrt(p) from p = 1 up; the event is defined only for p < 1.5
    event = pf.Event(lambda x, p: 1.0 if p < 1.5 else np.nan, name="gap")
    with pytest.warns(pf.PathfollowWarning, match="gap"):
        br = pf.continuation(F_fold, [1.0], 1.0, (0, 2), ds=0.05, events=[event])
    assert br.status == "failed" and "'gap'" in br.message and "nan" in br.message
    assert len(br) > 3 and np.all(br.p < 1.5)
    assert np.allclose(br.x[:, 0] ** 2, br.p, atol=1e-10)


def test_switch_branch_names_an_index_out_of_range():
    with _no_warning():  # a completed branch does not warn
        br = pf.continuation(lambda x, p: x * (p - x**2), [0.0], -1.0, (-1, 1), ds=0.05)
    assert len(br.points("branch_point")) == 1
    with pytest.raises(pf.InvalidInputError, match=r"index 99 is out of range.*1 special point.*branch_point"):
        pf.switch_branch(br, 99)
    with pytest.raises(pf.InvalidInputError, match="SpecialPoint"):
        pf.switch_branch(br, "0")


def _no_warning():
    import contextlib
    import warnings

    @contextlib.contextmanager
    def ctx():
        with warnings.catch_warnings():
            warnings.simplefilter("error", pf.PathfollowWarning)
            yield

    return ctx()


def test_a_crossing_that_cannot_be_located_is_a_warning_not_a_silent_loss(monkeypatch):
    """The rotor's unperturbed diagram has three crossings; where the branches cannot be evaluated near one, the
    user is told which pair and where (and the others are still listed)."""
    from problems import rotor6

    cd = pf.campbell(rotor6.family(), "Omega", (0.0, 1.0), p_eval=np.linspace(0.0, 1.0, 11), window=(0.0, 4.0))
    original = type(cd)._evaluate

    def failing(self, k, q, known=()):
        if 0.6 < q < 0.7:
            raise pf.PathfollowError("no eigenpair here")
        return original(self, k, q, known)

    monkeypatch.setattr(type(cd), "_evaluate", failing)
    with pytest.warns(pf.PathfollowWarning, match=r"could not locate a crossing of branches \d and \d between"):
        found = cd.crossings
    assert sorted((round(c.p, 6), round(c.eigenvalue.imag, 6)) for c in found) == [(0.0, 1.0), (0.0, 3.0)]
