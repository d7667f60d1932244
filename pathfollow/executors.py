"""Running independent tasks on an executor: anything with ``submit(fn, *args)`` returning a future with
``.result()`` (a ``concurrent.futures`` executor, a dask ``distributed.Client``), or serially (None).

Results come back in input order. Tasks are pickled with :mod:`pickle` where it works, else with cloudpickle
(lambdas and closures, as in the families of ``problems/``); on a ``ThreadPoolExecutor`` each task gets deep
copies instead. A failed task is a :class:`SurveyError` naming it. See :mod:`pathfollow.surveys` for which
executors work with which families.
"""

from __future__ import annotations

import copy
import pickle
import traceback
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

from .errors import InvalidInputError, PathfollowError
from .progress import progress_bar

__all__ = ["SurveyError", "run_tasks", "check_executor"]


class SurveyError(PathfollowError):
    """A task of a survey failed.

    Attributes
    ----------
    index : int
        The task's position in the survey's input order.
    input : dict
        What the task was given that the others were not (``fixed``, ``window``, ``over`` values, ...).
    remote_traceback : str
        The traceback where the task ran (a worker's, or this process's when serial).

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import shaft
    >>> try:
    ...     pf.campbell_grid(shaft.family(), "Omega", (0.0, 3.0), over={"kappa": [0.2, np.nan]})
    ... except pf.SurveyError as error:
    ...     print(error.index, error.input)
    ...     print(error)
    1 {'kappa': nan}
    task 1 of 2 (kappa=nan) failed: InvalidInputError: the value of parameter 'kappa' is nan; it must be finite
    """

    def __init__(self, message: str, index: int, input: Mapping[str, Any], remote_traceback: str = "") -> None:
        super().__init__(message)
        self.index, self.input, self.remote_traceback = index, dict(input), remote_traceback


# ----------------------------------------------------------------------------------------------- pickling
def _dumps(obj, what: str) -> bytes:
    """``obj`` pickled: by :mod:`pickle` where it can, else by cloudpickle (lambdas, closures)."""
    try:
        return pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    except (pickle.PicklingError, AttributeError, TypeError) as exc:
        try:
            import cloudpickle
        except ImportError:
            raise InvalidInputError(
                f"{what} cannot be pickled ({exc}); the families of problems/ hold lambdas and closures, which only "
                "cloudpickle can carry to another process: install it (pip install 'pathfollow[cluster]' brings it "
                "with dask's distributed), or use executor=None"
            ) from exc
        try:
            return cloudpickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as exc2:
            raise InvalidInputError(
                f"{what} cannot be pickled, not even by cloudpickle ({exc2}): use executor=None"
            ) from exc2


def _run_copy(fn, args, kwargs, task) -> tuple[bool, Any]:
    """One task on a thread of this process, on its own copies of the inputs."""
    try:
        return True, fn(*args, **kwargs, **task)
    except BaseException as exc:
        return False, (type(exc).__qualname__, str(exc), traceback.format_exc(), None, exc)


def _run_task(common: bytes, own: bytes) -> tuple[bool, Any]:
    """One task where it runs: ``fn(*common_args, **own_kwargs)``. Returns ``(True, pickled result)`` or
    ``(False, (exception type name, message, traceback, pickled exception or None))``; never raises."""
    try:
        fn, args, kwargs = pickle.loads(common)
        kwargs = {**kwargs, **pickle.loads(own)}
        return True, _dumps(fn(*args, **kwargs), "the result")
    except BaseException as exc:  # reported with the task's input by the caller
        try:
            carried = _dumps(exc, "the exception")
            pickle.loads(carried)
        except BaseException:
            carried = None
        return False, (type(exc).__qualname__, str(exc), traceback.format_exc(), carried)


# ----------------------------------------------------------------------------------------------- executors
def check_executor(executor):
    if executor is None:
        return None
    submit = getattr(executor, "submit", None)
    if not callable(submit):
        raise InvalidInputError(
            f"executor must have submit(fn, *args) returning a future with .result() (a concurrent.futures "
            f"Executor or a dask distributed.Client), or be None for serial; got {executor!r:.100}"
        )
    return submit


def _describe(own: Mapping[str, Any]) -> str:
    text = ", ".join(f"{k}={v!r}" for k, v in own.items())
    return text if len(text) <= 300 else text[:297] + "..."


def _calls(executor, fn: Callable, args, kwargs, tasks, inputs) -> list[tuple[Any, ...]]:
    """What to submit per task: on threads a copy of everything (same process, nothing pickled), elsewhere the
    pickled task and the common part (the family goes to each dask worker once, scattered, not per task)."""
    if isinstance(executor, ThreadPoolExecutor):
        return [
            (_run_copy, fn, copy.deepcopy(tuple(args)), copy.deepcopy(dict(kwargs)), copy.deepcopy(task))
            for task in tasks
        ]
    common = _dumps((fn, tuple(args), dict(kwargs)), "the family or the options")
    if type(executor).__module__.split(".")[0] == "distributed" and callable(getattr(executor, "scatter", None)):
        common = executor.scatter(common, broadcast=True)
    return [(_run_task, common, _dumps(task, f"task {i} ({_describe(inputs[i])})")) for i, task in enumerate(tasks)]


def _submitted(submit: Callable, call: tuple):
    """``submit(*call)``, a future; a clear error where the executor cannot take it."""
    try:
        future = submit(*call)
    except (RuntimeError, TypeError, AttributeError) as exc:  # shut down, or not an executor after all
        raise InvalidInputError(
            f"executor.submit failed ({type(exc).__name__}: {exc}): pass a running "
            "concurrent.futures Executor or dask distributed.Client, or None"
        ) from exc
    if not callable(getattr(future, "result", None)):
        raise InvalidInputError(f"executor.submit returned {future!r:.80}, not a future with .result()")
    return future


def run_tasks(
    fn: Callable,
    args: Sequence,
    kwargs: Mapping[str, Any],
    tasks: Sequence[Mapping[str, Any]],
    *,
    executor=None,
    progress: bool | None = None,
    desc: str = "survey",
    inputs: Sequence[Mapping[str, Any]] | None = None,
) -> list:
    """``[fn(*args, **kwargs, **task) for task in tasks]``, on ``executor`` (None: serial, in this process),
    in input order. ``fn`` must be a module-level function (pickled by reference); ``inputs[i]`` is what a
    :class:`SurveyError` reports of task ``i`` (default: the task). The building block of the surveys."""
    submit = check_executor(executor)
    tasks = [dict(t) for t in tasks]
    inputs = [dict(t) for t in (tasks if inputs is None else inputs)]
    clash = sorted({k for t in tasks for k in t} & set(kwargs))
    if clash:
        raise InvalidInputError(f"{clash} given both for every task and per task: give each once")
    bar = progress_bar(total=len(tasks), desc=desc, unit="task", progress=progress)

    def failure(i: int, name: str, message: str, tb: str, cause: BaseException | None):
        err = SurveyError(
            f"task {i} of {len(tasks)} ({_describe(inputs[i])}) failed: {name}: {message}", i, inputs[i], tb
        )
        raise err from cause

    try:
        if submit is None:
            out = []
            for i, task in enumerate(tasks):
                try:
                    out.append(fn(*args, **kwargs, **task))
                except Exception as exc:
                    failure(i, type(exc).__qualname__, str(exc), traceback.format_exc(), exc)
                bar.update()
            return out
        futures: list = []
        done = False
        try:
            for call in _calls(executor, fn, args, kwargs, tasks, inputs):
                futures.append(_submitted(submit, call))
            out = []
            for i, future in enumerate(futures):
                try:
                    ok, payload = future.result()
                except Exception as exc:  # the worker died, or the executor broke
                    failure(i, type(exc).__qualname__, str(exc), traceback.format_exc(), exc)
                if not ok:
                    name, message, tb, carried, *local = payload
                    failure(
                        i,
                        name,
                        message,
                        tb,
                        local[0] if local else pickle.loads(carried) if carried is not None else None,
                    )
                out.append(pickle.loads(payload) if isinstance(payload, bytes) else payload)
                bar.update()
            done = True
            return out
        finally:
            if not done:  # a failure: do not leave the rest running
                for future in futures:
                    cancel = getattr(future, "cancel", None)
                    if callable(cancel):
                        cancel()
    finally:
        bar.close()
