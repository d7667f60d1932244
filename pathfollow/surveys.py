"""Surveys: many independent searches (windows, fixed values, a grid of a second parameter), run on an executor.

Where one machine is not enough, a survey hands its tasks to an *executor*: anything with
``submit(fn, *args)`` returning a future with ``.result()`` -- a :class:`concurrent.futures.ThreadPoolExecutor`
or :class:`~concurrent.futures.ProcessPoolExecutor`, or a dask ``distributed.Client`` (a ``LocalCluster`` or a
real cluster). ``executor=None`` runs the tasks one after the other in this process.

* :func:`survey_eps` -- :func:`pathfollow.find_eps` over many windows and / or fixed values;
* :func:`survey_graphs` -- :func:`pathfollow.singularity_graph` over many fixed values and / or windows;
* :func:`campbell_grid` -- :func:`pathfollow.campbell` over a grid of a second parameter.

Within one window, ``find_eps(..., executor=...)`` (and so ``singularity_graph(..., executor=...)``) runs
the work per DP as one task per DP, with the same guarantee.

Every survey returns its results **in input order** and **identical to serial**, number for number:
each task is the same call with the same inputs, whichever worker runs it, and the computations are
deterministic. Each task gets its own copy of the family (tasks on threads share no caches).

Which executors work with which families
----------------------------------------
A task travels to a worker process pickled. The families that ``problems/`` builds (``string.family()``,
``rotor6.family()``, ``fe_rotor``, ...) hold lambdas and closures: plain :mod:`pickle` cannot carry them,
``cloudpickle`` can. Tasks are pickled with :mod:`pickle` where it works and with ``cloudpickle`` where
it does not (a task's function is always a module-level one of this module, pickled by reference):

=====================================  ===================================  ==========================================
executor                               family of module-level functions     family with lambdas / closures (problems/)
=====================================  ===================================  ==========================================
``None`` (serial, in this process)     yes                                  yes
``ThreadPoolExecutor``                 yes (a deep copy per task)           yes (a deep copy per task)
``ProcessPoolExecutor``                yes                                  only with cloudpickle installed
dask ``distributed.Client``            yes                                  yes (dask brings cloudpickle)
another one (loky, mpi4py.futures)     yes (its workers import pathfollow)  only with cloudpickle installed
=====================================  ===================================  ==========================================

Without cloudpickle (``pip install "pathfollow[cluster]"`` brings it with dask's ``distributed``), a family
that pickle cannot carry is an :class:`~pathfollow.InvalidInputError` saying so, before any task is
submitted. A worker on another machine must be able to import ``pathfollow`` (and ``problems``, for its
families, whose module-level functions are pickled by reference): install the package there. On a dask
``Client`` the family is scattered to the workers once, not sent with every task.

A task that raises is reported as a :class:`SurveyError` naming the task (its index and input), with the
original exception as its ``__cause__`` when it could be brought back, and the worker's traceback.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from .campbell import campbell
from .epsearch import find_eps
from .errors import InvalidInputError
from .executors import SurveyError, run_tasks
from .families import Family
from .graph import singularity_graph

__all__ = ["Survey", "SurveyError", "survey_eps", "survey_graphs", "campbell_grid"]


class Survey(list):
    """The results of a survey (a list, in input order), with ``inputs``: per result, what its task was
    given that the others were not (a dict).

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import shaft
    >>> grid = pf.campbell_grid(shaft.family(), "Omega", (0.0, 3.0), over={"kappa": [0.2, 0.5]},
    ...                         p_eval=np.linspace(0.0, 3.0, 31))
    >>> isinstance(grid, list), len(grid), grid.inputs
    (True, 2, [{'kappa': 0.2}, {'kappa': 0.5}])
    """

    def __init__(self, results, inputs) -> None:
        super().__init__(results)
        self.inputs = [dict(i) for i in inputs]


# ----------------------------------------------------------------------------------------------- tasks
def _broadcast(name_values: Mapping[str, Any], per_task) -> int:
    """The number of tasks: the common length of the sequence arguments (a mapping or None is one value for all)."""
    lengths = {k: len(v) for k, v in name_values.items() if v is not None and not isinstance(v, Mapping)}
    if per_task is not None:
        lengths["per_task"] = len(per_task)
    if len(set(lengths.values())) > 1:
        raise InvalidInputError(f"the sequence arguments must have one length (one entry per task), got {lengths}")
    if not lengths:
        return 1
    n = next(iter(lengths.values()))
    if n == 0:
        raise InvalidInputError(f"nothing to survey: {', '.join(lengths)} {'is' if len(lengths) == 1 else 'are'} empty")
    return n


def _entry(name: str, value, i: int):
    if value is None or isinstance(value, Mapping):
        return value
    item = value[i]
    if item is not None and not isinstance(item, Mapping):
        raise InvalidInputError(f"{name}[{i}] must be a mapping, got {item!r:.80}")
    return item


def _tasks(named: Mapping[str, Any], per_task, reserved: Sequence[str]) -> tuple[list[dict], list[dict]]:
    """Per task: the keyword arguments, and what distinguishes it (its ``inputs`` entry)."""
    if per_task is not None and (isinstance(per_task, (Mapping, str)) or not isinstance(per_task, Sequence)):
        raise InvalidInputError(
            f"per_task must be a sequence of dicts of keyword arguments (one per task), got {per_task!r:.80}"
        )
    n = _broadcast(named, per_task)
    tasks, inputs = [], []
    for i in range(n):
        task = {k: _entry(k, v, i) for k, v in named.items()}
        own = {k: task[k] for k, v in named.items() if v is not None and not isinstance(v, Mapping)}
        if per_task is not None:
            extra = per_task[i]
            if not isinstance(extra, Mapping):
                raise InvalidInputError(f"per_task[{i}] must be a dict of keyword arguments, got {extra!r:.80}")
            clash = sorted(set(extra) & set(reserved))
            if clash:
                raise InvalidInputError(f"per_task[{i}] gives {clash}: pass them as the survey's own arguments")
            task.update(extra)
            own.update(extra)
        tasks.append(task)
        inputs.append(own)
    return tasks, inputs


def _run(task, args: tuple, options: Mapping[str, Any], tasks, inputs, executor, progress, desc: str) -> Survey:
    """``task(*args, **options, **tasks[i])`` for every task on ``executor`` (the tasks draw no bars of their own:
    ``progress`` is the bar over them), as a :class:`Survey`."""
    options = {**options, "progress": False}
    return Survey(
        run_tasks(task, args, options, tasks, executor=executor, progress=progress, desc=desc, inputs=inputs), inputs
    )


def _find_eps_task(family: Family, plane, fixed=None, window=None, **options):
    return find_eps(family, plane, fixed, window, **options)


def _graph_task(family: Family, plane, fixed=None, window=None, **options):
    return singularity_graph(family, plane, fixed, window, **options)


def _campbell_task(family: Family, param, span, fixed=None, over=None, **options):
    return campbell(family, param, span, {**(fixed or {}), **(over or {})}, **options)


def survey_eps(
    family: Family,
    plane: tuple[str, str],
    fixed=None,
    window=None,
    *,
    per_task: Sequence[Mapping] | None = None,
    executor=None,
    progress: bool | None = None,
    **find_options: Any,
) -> Survey:
    """:func:`pathfollow.find_eps` over many windows and / or fixed values, on ``executor``.

    Parameters
    ----------
    family, plane
        As for :func:`~pathfollow.find_eps`; the same for every task.
    fixed, window
        Each a mapping (the same for every task) or a sequence of mappings (one per task); the
        sequences given must have one length.
    per_task : sequence of dict, optional
        Further keyword arguments of :func:`~pathfollow.find_eps` per task (e.g. ``start=`` pairs
        for the base diagram of each window), one dict per task.
    executor : optional
        ``concurrent.futures`` executor, dask ``distributed.Client``, or None (serial); see the module.
    progress : bool, optional
        A bar over the tasks (the tasks themselves draw none).
    **find_options
        Passed to every :func:`~pathfollow.find_eps` call (``verify``, ``base``, campbell options).

    Returns
    -------
    Survey
        The :class:`~pathfollow.EPSearch` of each task, in input order; ``inputs`` says which.

    Examples
    --------
    The rotor's two EPs near ``Omega = 2/3`` (see :func:`~pathfollow.find_eps`) for two damping levels:

    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> fixed = [{"delta": 0.01, "nu": 0.02}, {"delta": 0.005, "nu": 0.01}]
    >>> survey = pf.survey_eps(rotor6.family(), ("Omega", "kappa"), fixed,
    ...                        {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)})
    >>> [search.status for search in survey], [len(search) for search in survey]
    (['ok', 'ok'], [2, 2])
    >>> survey.inputs[1]
    {'fixed': {'delta': 0.005, 'nu': 0.01}}
    """
    tasks, inputs = _tasks({"fixed": fixed, "window": window}, per_task, ("family", "plane", "progress"))
    return _run(_find_eps_task, (family, tuple(plane)), find_options, tasks, inputs, executor, progress, "find_eps")


def survey_graphs(
    family: Family,
    plane: tuple[str, str],
    fixed=None,
    window=None,
    *,
    per_task: Sequence[Mapping] | None = None,
    executor=None,
    progress: bool | None = None,
    **graph_options: Any,
) -> Survey:
    """:func:`pathfollow.singularity_graph` over many fixed values and / or windows, on ``executor``.

    ``fixed`` and ``window`` are each a mapping (the same for every task) or a sequence of mappings
    (one per task); ``per_task`` gives further keyword arguments per task; ``graph_options`` go to
    every call (``cuts``, ``cut_window``, ``track``, ``labels`` -- a module-level function such as
    ``problems.string.indices`` -- and :func:`~pathfollow.find_eps` options). Returns the graphs in
    input order (a :class:`Survey`).

    Examples
    --------
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> fixed = [{"delta": 0.01, "nu": 0.02}, {"delta": 0.005, "nu": 0.01}]
    >>> graphs = pf.survey_graphs(rotor6.family(), ("Omega", "kappa"), fixed, {"Omega": (0.6, 0.7),
    ...     "frequency": (1.0, 2.0)},
    ...                           cuts=False)
    >>> [sorted(g.nodes) for g in graphs]
    [['DP0', 'EP0', 'EP1'], ['DP0', 'EP0', 'EP1']]
    """
    tasks, inputs = _tasks({"fixed": fixed, "window": window}, per_task, ("family", "plane", "progress"))
    if "search" in graph_options:
        raise InvalidInputError(
            "search= reuses one find_eps result; in a survey give it per task (per_task=[{'search': ...}])"
        )
    args = (family, tuple(plane))
    return _run(_graph_task, args, graph_options, tasks, inputs, executor, progress, "singularity graphs")


def campbell_grid(
    family: Family,
    param: str,
    span: tuple[float, float],
    over: Mapping[str, Sequence[float]],
    fixed=None,
    *,
    executor=None,
    progress: bool | None = None,
    **campbell_options: Any,
) -> Survey:
    """:func:`pathfollow.campbell` over ``param`` in ``span``, once per value of a second parameter, on ``executor``.

    Parameters
    ----------
    family, param, span
        As for :func:`~pathfollow.campbell`.
    over : mapping
        ``{"kappa": values}``: one diagram per value (in order). Several names with sequences of one
        length are zipped: the i-th diagram has every name at its i-th value.
    fixed : mapping, optional
        The other parameters (the same for every diagram).
    executor, progress
        See :func:`survey_eps`.
    **campbell_options
        Passed to every :func:`~pathfollow.campbell` call.

    Returns
    -------
    Survey
        The :class:`~pathfollow.CampbellDiagram` per value, in order; ``inputs`` holds ``{name: value}``.

    Examples
    --------
    The shaft's divergence interval ``2 < Omega < sqrt(4 + kappa)`` for two anisotropies, on two threads:

    >>> from concurrent.futures import ThreadPoolExecutor
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import shaft
    >>> with ThreadPoolExecutor(2) as pool:
    ...     grid = pf.campbell_grid(shaft.family(), "Omega", (0.0, 3.0), over={"kappa": [0.2, 0.5]}, executor=pool,
    ...                             p_eval=np.linspace(0.0, 3.0, 31))
    >>> grid.inputs, [[round(ep.p, 6) for ep in cd.exceptional_points] for cd in grid]
    ([{'kappa': 0.2}, {'kappa': 0.5}], [[2.0, 2.04939], [2.0, 2.12132]])
    """
    if not isinstance(over, Mapping) or not over:
        raise InvalidInputError(
            f"over must be a mapping {{name: values}}, e.g. {{'kappa': [0.0, 0.1]}}, got {over!r:.80}"
        )
    fixed = dict(fixed or {})
    for name, values in over.items():
        if name not in family.params:
            raise InvalidInputError(f"over: unknown parameter {name!r}; this family has {list(family.params)}")
        if name == param or name in fixed:
            raise InvalidInputError(f"over: {name!r} is {'swept' if name == param else 'also in fixed'}; give it once")
        if isinstance(values, (str, Mapping)) or not hasattr(values, "__len__"):
            raise InvalidInputError(f"over[{name!r}] must be a sequence of values, got {values!r:.80}")
    lengths = {k: len(v) for k, v in over.items()}
    if len(set(lengths.values())) > 1 or not next(iter(lengths.values())):
        raise InvalidInputError(f"the sequences in over must have one length, and not be empty: {lengths}")
    n = next(iter(lengths.values()))
    try:
        tasks = [{"over": {k: float(v[i]) for k, v in over.items()}} for i in range(n)]
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"the values in over must be numbers: {exc}") from exc
    inputs = [t["over"] for t in tasks]
    args = (family, param, tuple(span), fixed)
    return _run(_campbell_task, args, campbell_options, tasks, inputs, executor, progress, "campbell diagrams")
