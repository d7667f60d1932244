"""Surveys on an executor: find_eps over many windows / fixed values, singularity graphs over fixed values,
Campbell diagrams over a grid of a second parameter -- in input order and identical to serial, number for
number, on a ThreadPoolExecutor, a ProcessPoolExecutor and a dask LocalCluster with two worker processes.

The windows are the string's n = 1 DPs (1, +1) x (m, -1) (eq. s11), the wings of its EP butterfly, each
searched from the exact eigenpairs of its two branches (``string.crossing_window``).
"""

import multiprocessing
import sys
from collections.abc import Mapping
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import networkx as nx
import numpy as np
import pytest

import pathfollow as pf
from pathfollow.families import NonlinearFamily, PolynomialFamily
from problems import rotor6, string

PLANE = ("Omega", "k")
D = {"d": 0.01}
MS = (8, 2, 5, 3)  # the slowest first: completion order differs from input order


def butterfly(ms=MS):
    windows, per_task = [], []
    for m in ms:
        window, start = string.crossing_window(1, 1, m, -1)
        windows.append(window)
        per_task.append({"start": start})
    return windows, per_task


def assert_same(a, b, path="result", seen=None):
    """``a`` and ``b`` equal bit for bit, recursively (arrays, numbers, containers, objects' attributes);
    families are compared by type only (a task's result holds the copy of the family it ran on)."""
    seen = set() if seen is None else seen
    if (id(a), id(b)) in seen:
        return
    assert type(a) is type(b), f"{path}: {type(a).__name__} != {type(b).__name__}"
    if isinstance(a, np.ndarray):
        assert a.shape == b.shape and a.dtype == b.dtype, f"{path}: {a.shape} {a.dtype} != {b.shape} {b.dtype}"
        assert np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"), f"{path}: arrays differ"
        return
    if isinstance(a, (float, complex, np.floating, np.complexfloating)):
        assert a == b or (np.isnan(a) and np.isnan(b)), f"{path}: {a!r} != {b!r}"
        return
    if a is None or isinstance(a, (bool, int, str, bytes, np.integer, np.bool_)):
        assert a == b, f"{path}: {a!r} != {b!r}"
        return
    if isinstance(a, (PolynomialFamily, NonlinearFamily)):
        return
    seen.add((id(a), id(b)))
    if isinstance(a, nx.Graph):
        assert_same(dict(a.graph), dict(b.graph), f"{path}.graph", seen)
        assert_same(list(a.nodes(data=True)), list(b.nodes(data=True)), f"{path}.nodes", seen)
        assert_same(list(a.edges(keys=True, data=True)), list(b.edges(keys=True, data=True)), f"{path}.edges", seen)
        return
    if isinstance(a, Mapping):
        assert list(a) == list(b), f"{path}: keys {list(a)} != {list(b)}"
        for k in a:
            assert_same(a[k], b[k], f"{path}[{k!r}]", seen)
        return
    if isinstance(a, (list, tuple)):
        assert len(a) == len(b), f"{path}: length {len(a)} != {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{i}]", seen)
    if hasattr(a, "__dict__"):
        assert_same(vars(a), vars(b), f"{path}.", seen)
    elif not isinstance(a, (list, tuple)):
        assert a == b, f"{path}: {a!r} != {b!r}"


def run_all(executor=None):
    """One survey of each kind, on ``executor``."""
    windows, per_task = butterfly()
    eps = pf.survey_eps(string.family(), PLANE, D, windows, per_task=per_task, executor=executor)
    graphs = pf.survey_graphs(
        string.family(),
        PLANE,
        [{"d": 0.01}, {"d": 0.02}],
        windows[1],
        per_task=[per_task[1]] * 2,
        labels=string.indices,
        executor=executor,
    )
    diagrams = pf.campbell_grid(
        rotor6.family(),
        "Omega",
        (0.0, 2.0),
        {"kappa": [0.1, 0.0, 0.05]},
        {"delta": 0.01},
        window=(0.0, 4.0),
        executor=executor,
    )
    for cd in diagrams:
        _ = cd.crossings, cd.stability_events  # computed on first access: compare them too
    return eps, graphs, diagrams


ROTOR = (("Omega", "kappa"), {"delta": 0.02, "nu": 0.04}, {"Omega": (0.0, 1.0), "frequency": (0.0, 4.0)})


def rotor_search(executor=None):
    """find_eps splitting its own work per DP: complex DPs (Newton, verification, homotopies) and a real one."""
    return pf.find_eps(rotor6.family(), *ROTOR, executor=executor, progress=False)


@pytest.fixture(scope="module")
def serial():
    return run_all()


@pytest.fixture(scope="module")
def rotor_serial():
    search = rotor_search()
    assert search.success and {dp.kind for dp in search.diabolical_points} == {"complex", "real"}
    assert {ep.found_by for ep in search} == {"newton", "homotopy"} and search.real_eps
    return search


def test_serial_survey_is_the_plain_loop_in_input_order(serial):
    eps, graphs, diagrams = serial
    windows, per_task = butterfly()
    assert [i["window"] for i in eps.inputs] == windows and [list(i) for i in eps.inputs] == [["window", "start"]] * 4
    for m, window, task, result in zip(MS, windows, per_task, eps):
        assert result.success and len(result) == 2, result.message
        dp = result.diabolical_points[0]
        assert string.indices(dp) == {"n": 1, "epsilon": 1, "m": m, "delta": -1}
        assert_same(result, pf.find_eps(string.family(), PLANE, D, window, start=task["start"], progress=False))
    assert [g.graph["fixed"] for g in graphs] == [{"d": 0.01}, {"d": 0.02}]
    assert all(sum(a["kind"] == "EP" for _, a in g.nodes(data=True)) == 2 for g in graphs)
    assert diagrams.inputs == [{"kappa": 0.1}, {"kappa": 0.0}, {"kappa": 0.05}]
    assert [cd.fixed for cd in diagrams] == [{"delta": 0.01, "kappa": k} for k in (0.1, 0.0, 0.05)]


def test_thread_pool_gives_the_serial_results(serial, rotor_serial):
    with ThreadPoolExecutor(2) as executor:
        assert_same(run_all(executor), serial)
        assert_same(rotor_search(executor), rotor_serial)


def test_process_pool_gives_the_serial_results(serial):
    pytest.importorskip("cloudpickle")  # the families of problems/ hold closures: plain pickle cannot carry them
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as executor:
        assert_same(run_all(executor), serial)


def test_dask_local_cluster_with_two_workers_gives_the_serial_results(serial, rotor_serial):
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        assert_same(run_all(client), serial)
        assert_same(rotor_search(client), rotor_serial)
        windows, per_task = butterfly()
        windows[2] = {"Omega": (0.7, 0.6)}  # a bad window: its task fails, named
        with pytest.raises(pf.SurveyError, match=r"task 2 of 4 \(window=\{'Omega': \(0.7, 0.6\)\}") as info:
            pf.survey_eps(string.family(), PLANE, D, windows, per_task=per_task, executor=client)
        assert info.value.index == 2 and info.value.input["window"] == {"Omega": (0.7, 0.6)}
        assert isinstance(info.value.__cause__, pf.InvalidInputError) and "find_eps" in info.value.remote_traceback


@pytest.mark.parametrize("kind", ["serial", "threads"])
def test_a_failing_task_is_reported_with_its_input(kind):
    windows, per_task = butterfly((2, 3, 5))
    windows[1] = {"Omega": (0.7, 0.6)}
    executor = ThreadPoolExecutor(2) if kind == "threads" else None
    try:
        with pytest.raises(
            pf.SurveyError,
            match=r"task 1 of 3 \(window=\{'Omega': \(0.7, 0.6\)\}.*failed: "
            r"InvalidInputError: window ranges must be increasing",
        ) as info:
            pf.survey_eps(string.family(), PLANE, D, windows, per_task=per_task, executor=executor)
        assert info.value.index == 1 and isinstance(info.value.__cause__, pf.InvalidInputError)
        with pytest.raises(pf.SurveyError, match=r"task 1 of 2 \(kappa=nan\) failed"):
            pf.campbell_grid(
                rotor6.family(),
                "Omega",
                (0.0, 1.0),
                {"kappa": [0.0, float("nan")]},
                window=(0.0, 4.0),
                executor=executor,
            )
    finally:
        if executor is not None:
            executor.shutdown()


class NoFutures:
    def submit(self, fn, *args):
        return None


@pytest.mark.parametrize(
    "executor", [object(), 3, "dask", True, NoFutures()], ids=["object", "int", "str", "bool", "no-futures"]
)
def test_a_bad_executor_is_a_clear_error(executor):
    windows, per_task = butterfly((2,))
    with pytest.raises(pf.InvalidInputError, match="executor"):
        pf.survey_eps(string.family(), PLANE, D, windows, per_task=per_task, executor=executor)


def test_find_eps_checks_its_executor_first():
    with pytest.raises(pf.InvalidInputError, match="executor"):
        pf.find_eps(rotor6.family(), *ROTOR, executor="dask")


def test_a_shut_down_executor_is_a_clear_error():
    executor = ThreadPoolExecutor(1)
    executor.shutdown()
    with pytest.raises(pf.InvalidInputError, match="executor.submit failed.*RuntimeError"):
        pf.campbell_grid(rotor6.family(), "Omega", (0.0, 1.0), {"kappa": [0.0]}, window=(0.0, 4.0), executor=executor)


def test_without_cloudpickle_a_closure_family_cannot_go_to_processes(monkeypatch):
    monkeypatch.setitem(sys.modules, "cloudpickle", None)  # import cloudpickle now fails
    executor = ProcessPoolExecutor(1)  # no task reaches it: no worker is started
    try:
        with pytest.raises(pf.InvalidInputError, match="cannot be pickled.*cloudpickle"):
            pf.campbell_grid(
                rotor6.family(), "Omega", (0.0, 1.0), {"kappa": [0.0]}, window=(0.0, 4.0), executor=executor
            )
    finally:
        executor.shutdown()
    with ThreadPoolExecutor(1) as threads:  # threads copy, they do not pickle
        (cd,) = pf.campbell_grid(
            rotor6.family(), "Omega", (0.0, 1.0), {"kappa": [0.0]}, window=(0.0, 4.0), executor=threads
        )
    assert cd.branches


def test_bad_survey_inputs():
    fam = string.family()
    windows, per_task = butterfly((2, 3))
    with pytest.raises(pf.InvalidInputError, match="one length"):
        pf.survey_eps(fam, PLANE, D, windows, per_task=per_task[:1])
    with pytest.raises(pf.InvalidInputError, match="one length"):
        pf.survey_eps(fam, PLANE, [D] * 3, windows)
    with pytest.raises(pf.InvalidInputError, match="nothing to survey"):
        pf.survey_eps(fam, PLANE, D, [])
    with pytest.raises(pf.InvalidInputError, match="both for every task and per task"):
        pf.survey_eps(fam, PLANE, D, windows, per_task=per_task, start=per_task[0]["start"])
    with pytest.raises(pf.InvalidInputError, match="per_task"):
        pf.survey_eps(fam, PLANE, D, windows, per_task={"start": None})
    with pytest.raises(pf.InvalidInputError, match=r"window\[1\] must be a mapping"):
        pf.survey_eps(fam, PLANE, D, [windows[0], (0.1, 0.2)])
    with pytest.raises(pf.InvalidInputError, match="search="):
        pf.survey_graphs(fam, PLANE, [D, D], windows[0], search=None)
    rotor = rotor6.family()
    for over, text in (
        ({"Kappa": [0.0]}, "unknown parameter"),
        ({"Omega": [0.0]}, "swept"),
        ({"kappa": 0.1}, "sequence"),
        ({"kappa": [0.0], "delta": [0.0, 0.1]}, "one length"),
        ({}, "mapping"),
        ({"kappa": []}, "empty"),
        ({"kappa": ["a"]}, "numbers"),
    ):
        with pytest.raises(pf.InvalidInputError, match=text):
            pf.campbell_grid(rotor, "Omega", (0.0, 1.0), over)
    with pytest.raises(pf.InvalidInputError, match="also in fixed"):
        pf.campbell_grid(rotor, "Omega", (0.0, 1.0), {"kappa": [0.0]}, {"kappa": 0.1})


def test_many_fixed_values_in_one_window_with_a_bar(capsys):
    (window,), (task,) = butterfly((3,))
    fixed = [{"d": 0.01}, {"d": 0.02, "mu": 0.001}]
    with ThreadPoolExecutor(2) as executor:
        result = pf.survey_eps(
            string.family(), PLANE, fixed, window, start=task["start"], executor=executor, progress=True
        )
    assert result.inputs == [{"fixed": f} for f in fixed] and [r.fixed for r in result] == fixed
    for r, f in zip(result, fixed):
        assert_same(r, pf.find_eps(string.family(), PLANE, f, window, start=task["start"], progress=False))
    assert "find_eps" in capsys.readouterr().err
