"""The run as an iterator, callbacks, events, stopping rules, step control and results on disk."""

import numpy as np
import pytest

import pathfollow as pf

F_fold = lambda x, p: x**2 - p


def test_iterator_steps_one_point_at_a_time():
    run = pf.Continuation(F_fold, [1.0], 1.0, (-1, 2), direction=-1, ds=0.05)
    seen = [(state.p, len(state.branch)) for state in run]
    lengths = [n for _, n in seen]
    assert lengths == sorted(lengths) and lengths[-1] == len(run.branch)
    assert [p for p, _ in seen] == [run.branch.p[n - 1] for n in lengths]
    assert run.status == "completed" and list(run) == []
    assert run.branch == pf.continuation(F_fold, [1.0], 1.0, (-1, 2), direction=-1, ds=0.05)


def test_callback_stops_and_sees_state():
    seen = []

    def stop_below_half(run):
        seen.append(run.p)
        return run.p < 0.5

    br = pf.continuation(F_fold, [1.0], 1.0, (-1, 2), direction=-1, ds=0.05, callback=stop_below_half)
    assert br.status == "callback" and br.p[-1] < 0.5 <= br.p[-2] and seen[-1] == br.p[-1]


def test_event_located_and_terminal_event_stops():
    # on x^2 = p, x = 0.5 happens at p = 0.25 (and x = -0.5 again on the way back)
    half = pf.Event(lambda x, p: abs(x[0]) - 0.5, name="|x| = 1/2")
    br = pf.continuation(F_fold, [1.0], 1.0, (-1, 2), direction=-1, ds=0.05, events=[half])
    hits = br.points("|x| = 1/2")
    assert len(hits) == 2 and all(abs(q.p - 0.25) <= 1e-10 for q in hits)
    stop = pf.Event(lambda x, p: x[0] - 0.5, terminal=True)
    br = pf.continuation(F_fold, [1.0], 1.0, (-1, 2), direction=-1, ds=0.05, events=[stop])
    assert br.status == "stopped" and abs(br.p[-1] - 0.25) <= 1e-10 and br.special_points[-1].kind == "<lambda>"


def test_stop_at_fold_and_max_steps():
    br = pf.continuation(F_fold, [1.0], 1.0, (-1, 2), direction=-1, ds=0.05, stop_at="fold")
    assert br.status == "stopped" and abs(br.p[-1]) <= 1e-10
    br = pf.continuation(F_fold, [1.0], 1.0, (-1, 2), direction=-1, ds=0.01, ds_max=0.01, max_steps=7)
    assert br.status == "max_steps" and len(br) == 8


def test_direction_and_secant_predictor():
    up = pf.continuation(F_fold, [1.0], 1.0, (-1, 2), ds=0.05)
    assert up.p[-1] == 2.0 and np.all(np.diff(up.p) > 0) and not up.special_points
    sec = pf.continuation(F_fold, [1.0], 1.0, (-1, 2), direction=-1, ds=0.05, predictor="secant")
    assert abs(sec.points("fold")[0].p) <= 1e-10 and sec.x[-1, 0] == pytest.approx(-np.sqrt(2))


def test_step_sizes_stay_in_bounds_and_arclength_adds_up():
    br = pf.continuation(F_fold, [1.0], 1.0, (-1, 2), direction=-1, ds=0.01, ds_max=0.2)
    steps = br.ds[br.ds > 0]
    assert steps.max() <= 0.2 and steps.min() >= 1e-8 and steps.max() > 0.1
    assert np.all(np.diff(br.arclength) > 0) and br.arclength is br.s
    norms = np.linalg.norm(br.tangent, axis=1)
    assert np.allclose(norms, 1.0)  # theta = 0.5 and n = 1: the weighted norm is Euclidean


def test_x0_is_corrected_at_fixed_p():
    br = pf.continuation(F_fold, [1.1], 1.0, (0.5, 2))
    assert br.p[0] == 1.0 and abs(br.x[0, 0] - 1) <= 1e-12


@pytest.mark.parametrize("suffix", [".npz", ".json"])
def test_save_load_round_trip_is_exact(tmp_path, suffix):
    half = pf.Event(lambda x, p: x[0] - 0.5, name="half")
    br = pf.continuation(F_fold, [1.0], 1.0, (-1, 2), direction=-1, ds=0.05, events=[half])
    path = tmp_path / f"branch{suffix}"
    br.save(path)
    back = pf.load_branch(path)
    assert back == br
    assert np.array_equal(back.x, br.x) and back.special_points[0].x.dtype == br.special_points[0].x.dtype
    with pytest.raises(pf.InvalidInputError, match=".npz or .json"):
        br.save(tmp_path / "branch.txt")


def test_plot_marks_special_points():
    br = pf.continuation(F_fold, [1.0], 1.0, (-1, 2), direction=-1, ds=0.05)
    ax = br.plot()
    assert len(ax.lines) == 2 and ax.get_xlabel() == "p"
    ax = br.plot(y=lambda x: x[0] ** 2)
    assert np.allclose(ax.lines[0].get_ydata(), br.p)


def test_the_span_end_is_reached_exactly_on_a_curve():
    """The last point of a run that reaches the end of p_span lies on the bound and on the curve: the circle
    x^2 + p^2 = 1 (closed form), followed up to p = 0.3 from several step sizes."""
    for ds in (0.013, 0.05, 0.1):
        br = pf.continuation(lambda x, p: x**2 + p**2 - 1.0, [np.sqrt(0.75)], -0.5, p_span=(-0.9, 0.3), ds=ds)
        assert br.status == "completed" and br.p[-1] == 0.3
        assert abs(br.x[-1][0] - np.sqrt(1 - 0.09)) <= 1e-10
