"""The one boundary between the library and its plugins.

A plugin is code the library calls but did not write: a solver
(``mis=``), a candidate source (``candidates=``), a height law
(``heights=``), given by registered name, as a callable or on the command
line as ``module:function``; and the executor a caller hands in. Whatever a
plugin returns or raises is checked here, at the call:

- an exception inside a plugin becomes an :class:`~exactquads.errors.InputError`
  naming the plugin and the exception's one line (its traceback text is kept
  in the error's ``plugin_traceback``, which survives worker processes; the
  command line prints it when the environment variable
  ``EXACTQUADS_TRACEBACK`` is set to a non-empty value other than ``0``);
- a return value of the wrong kind, shape, type or range is an InputError
  naming the plugin, what it returned and what was expected;
- a solver's ``"optimal"`` or bound is the plugin's claim: the result keeps it
  under ``log["claim"]`` and is only called optimal when the library checks it;
- what a plugin is handed is read-only (:func:`read_only`): it cannot move a
  point or an edge the library goes on to trust.

Each call site asks this module: :mod:`exactquads.mis.portfolio` (solvers:
the vertices of an independent set, the claim apart),
:mod:`exactquads.quads.candidates` (sources: rows of point indices, or a
CandidateResult of valid quads only), :mod:`exactquads.quads.tetra` (laws:
:func:`law_heights`) and every function taking ``executor=``
(:func:`as_executor`).

The library's own solvers, sources and laws pass unwrapped: their failures are
the library's (``CertificationError`` or a traceback), not the caller's.

Examples
--------
>>> try:
...     law_heights(Plugin("law", "f"), [1j], 1)  # complex: refused, not cast
... except InputError as error:
...     print(error)
law 'f' returned list [1j]; expected 1 finite real heights, one per point (dtype complex128)
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import traceback
from collections.abc import Callable, Iterator
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

import numpy as np

from exactquads.errors import ExactQuadsError, InputError

__all__ = [
    "TRACEBACK_VARIABLE",
    "CheckedExecutor",
    "Plugin",
    "as_executor",
    "describe",
    "law_heights",
    "own",
    "read_only",
    "show_traceback",
]

#: The environment variable that makes the command line print a plugin's traceback.
TRACEBACK_VARIABLE = "EXACTQUADS_TRACEBACK"

#: Characters of a returned value's repr kept in a message.
_REPR = 60


#: The library's own solvers, sources and laws (:func:`own`): called unwrapped.
_OWN: set[Any] = set()


def own(function: Callable[..., Any]) -> Callable[..., Any]:
    """Mark `function` as the library's own (not a plugin); returns it."""
    _OWN.add(function)
    return function


def show_traceback() -> bool:
    """Whether :data:`TRACEBACK_VARIABLE` asks for a plugin's traceback."""
    return os.environ.get(TRACEBACK_VARIABLE, "") not in ("", "0")


def describe(value: Any) -> str:
    """A returned value in a few words: its type, and its shape or a short repr."""
    if value is None:
        return "None"
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape} and dtype {value.dtype}"
    if dataclasses.is_dataclass(value):  # the details say what is wrong inside
        name = type(value).__name__
        return f"{'an' if name[0] in 'AEIMOU' else 'a'} {name}"
    try:
        text = repr(value)
    except Exception:  # a plugin's object may fail even at that
        text = "(its repr raised)"
    text = text if len(text) <= _REPR else text[: _REPR - 3] + "..."
    return f"{type(value).__name__} {' '.join(text.split())}"


def read_only(value: Any) -> Any:
    """What a plugin is handed, so that it cannot change the library's data: an
    array as a read-only view, a dataclass (a PointSet, a Graph, a solver's
    Problem) as a copy whose arrays and dataclasses are read-only in turn;
    anything else as it is."""
    if isinstance(value, np.ndarray):
        view = value.view()
        view.flags.writeable = False
        return view
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        inner = {
            field.name: read_only(getattr(value, field.name))
            for field in dataclasses.fields(value)
            if field.init and _guarded(getattr(value, field.name))
        }
        return dataclasses.replace(value, **inner) if inner else value
    return value


def _guarded(value: Any) -> bool:
    return isinstance(value, np.ndarray) or (
        dataclasses.is_dataclass(value) and not isinstance(value, type)
    )


def _one_line(error: BaseException) -> str:
    text = " ".join(str(error).split())
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


@dataclass(frozen=True)
class Plugin:
    """A plugin at its call: its kind ("solver", "candidate source", "height
    law", "executor"), the name messages give it (a registered name, else
    ``module:function``) and whether it is the library's own."""

    kind: str
    name: str
    builtin: bool = False

    @classmethod
    def of(cls, kind: str, function: Any, name: str | None = None) -> Plugin:
        """The plugin `function` of `kind`; `name` is its registered name, if any."""
        if name is None:
            module = getattr(function, "__module__", None) or ""
            label = getattr(function, "__qualname__", None) or type(function).__qualname__
            name = f"{module}:{label}" if module else label
        try:
            builtin = function in _OWN
        except TypeError:  # unhashable: not one of ours
            builtin = False
        return cls(kind, name, builtin)

    def call(self, function: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
        """``function(*args, **kwargs)``, arrays in `args` (and in dataclasses
        there) read-only; an exception of a plugin (but running out of memory)
        becomes :meth:`raised`."""
        if self.builtin:
            return function(*args, **kwargs)
        args = tuple(read_only(value) for value in args)  # it cannot change our data
        try:
            return function(*args, **kwargs)
        except MemoryError:
            raise
        except Exception as error:
            raise self.raised(error) from error

    def raised(self, error: Exception) -> Exception:
        """The InputError saying that the plugin raised `error` (one already
        naming a plugin passes as it is)."""
        if getattr(error, "plugin", None):
            return error
        failure = InputError(f"{self.kind} {self.name!r} raised {_one_line(error)}")
        failure.plugin = self.name
        failure.plugin_traceback = "".join(traceback.format_exception(error))
        return failure

    def returned(self, value: Any, expected: str, detail: str = "") -> InputError:
        """The InputError saying that the plugin returned `value`, not `expected`."""
        why = f" ({detail})" if detail else ""
        failure = InputError(
            f"{self.kind} {self.name!r} returned {describe(value)}; expected {expected}{why}"
        )
        failure.plugin = self.name
        return failure

    @contextlib.contextmanager
    def checking(self, value: Any, expected: str) -> Iterator[None]:
        """An InputError raised while checking `value` (the plugin's answer)
        becomes :meth:`returned`, with the check's message as the detail; so
        does any error its value raises while it is read (``__array__``,
        ``__iter__``)."""
        try:
            yield
        except MemoryError:
            raise
        except Exception as error:
            if self.builtin or getattr(error, "plugin", None):
                raise
            detail = (
                str(error)
                if isinstance(error, InputError)
                else f"reading it raised {_one_line(error)}"
            )
            raise self.returned(value, expected, detail) from None


# ---------------------------------------------------------------- height laws


def law_heights(plugin: Plugin, values: Any, n: int) -> np.ndarray:
    """The heights a law returned, checked: `n` finite real numbers (complex
    values are refused, not cast), as float64."""
    expected = f"{n} finite real heights, one per point"
    if values is None:
        raise plugin.returned(values, expected)
    with plugin.checking(values, expected):
        array = np.asarray(values)
        if array.dtype.kind not in "biuf":
            raise InputError(f"dtype {array.dtype}")
        heights = array.astype(np.float64)
        if heights.shape != (n,):
            raise InputError(f"shape {heights.shape}")
        bad = np.flatnonzero(~np.isfinite(heights))
        if bad.size:
            raise InputError(f"{float(heights[bad[0]])} at row {int(bad[0])}")
    return heights


# ---------------------------------------------------------------- executors


def as_executor(executor: Any) -> Executor | None:
    """The executor a caller gave, behind :class:`CheckedExecutor`: a
    ``concurrent.futures.Executor``, a dask ``Client`` (its executor) or None."""
    if executor is None or isinstance(executor, CheckedExecutor):
        return executor
    if not isinstance(executor, Executor) and callable(getattr(executor, "get_executor", None)):
        executor = executor.get_executor()
    if not isinstance(executor, Executor):
        raise InputError(
            f"executor must be a concurrent.futures.Executor (such as ProcessPoolExecutor) "
            f"or a dask Client, got {describe(executor)}"
        )
    return CheckedExecutor(executor)


class _Task:
    """A task's function, marking what it raises as the task's own (not the
    executor's); `star`: called with one tuple of the arguments. Picklable when
    the function is."""

    def __init__(self, function: Callable[..., Any], star: bool = False) -> None:
        self.function, self.star = function, star

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        try:
            if self.star:
                return self.function(*args[0])
            return self.function(*args, **kwargs)
        except Exception as error:
            with contextlib.suppress(AttributeError, TypeError):
                error.exactquads_task = True
            raise


class _Future:
    """A future of a :class:`CheckedExecutor`: its ``result()`` names the
    executor when the executor (not the task) failed."""

    def __init__(self, future: Any, plugin: Plugin) -> None:
        self._future, self._plugin = future, plugin

    def result(self, timeout: float | None = None) -> Any:
        try:
            return self._future.result(timeout)
        except Exception as error:
            raise _executor_failure(self._plugin, error) from error

    def __getattr__(self, name: str) -> Any:
        return getattr(self._future, name)


def _executor_failure(plugin: Plugin, error: Exception) -> Exception:
    if isinstance(error, (ExactQuadsError, MemoryError)) or getattr(
        error, "exactquads_task", False
    ):
        return error  # the task's own: a plugin's named error, or the library's
    return plugin.raised(error)


class CheckedExecutor(Executor):
    """A caller's executor behind the plugin boundary: a failure of the executor
    itself (not of a task) is an InputError naming it, ``map`` must give one
    result per task and ``submit`` a future. The caller owns and shuts it down."""

    def __init__(self, executor: Executor) -> None:
        self.executor = executor
        self.plugin = Plugin.of("executor", type(executor))

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Any:
        future = self.plugin.call(self.executor.submit, _Task(fn), *args, **kwargs)
        if not callable(getattr(future, "result", None)):
            raise self.plugin.returned(future, "a future from submit")
        return _Future(future, self.plugin)

    def map(self, fn: Callable[..., Any], *iterables: Any, **options: Any) -> Iterator[Any]:
        """The executor's map of `fn` over the tasks, listed first (as
        ``Executor.map`` submits them all, and dask maps lists only)."""
        tasks = list(zip(*iterables, strict=False))  # as Executor.map
        return self._checked_map(_Task(fn, star=True), tasks, options)

    def _checked_map(self, task: _Task, tasks: list, options: dict) -> Iterator[Any]:
        count = 0
        try:
            for result in self.executor.map(task, tasks, **options):
                count += 1
                yield result
        except Exception as error:
            raise _executor_failure(self.plugin, error) from error
        if count != len(tasks):
            failure = InputError(
                f"executor {self.plugin.name!r}: map returned {count} results for "
                f"{len(tasks)} tasks; expected one result per task"
            )
            failure.plugin = self.plugin.name
            raise failure

    def shutdown(self, wait: bool = True, **options: Any) -> None:
        """Nothing: the caller owns the executor."""
