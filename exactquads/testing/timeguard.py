"""A time limit on the code under test: a hang becomes a failing example.

Hypothesis' ``deadline`` only judges a call that returns; a mesher that loops
forever on one input stalls the whole suite.  :func:`time_limited` wraps the
function under test so that each call runs in a child process, which is
killed when the limit passes; the call then fails with
:class:`TimeLimitExceeded` (an :class:`AssertionError`, so hypothesis shrinks
it like any other failure) whose message rebuilds the arguments exactly and
repeats the call.

Why a process.  A thread cannot be stopped from outside, and a signal
(``signal.alarm``) is only handled between Python bytecodes: neither stops a
C extension that loops while holding the GIL (a stuck Qhull, a regular
expression backtracking).  Killing a process stops anything, and a crash of
the code under test (a segmentation fault) is reported the same way instead
of ending the test run.  The price: each call starts a process (with
``fork``, on Linux, milliseconds to tens of milliseconds; elsewhere ``spawn``, where the
function and its arguments must be picklable, i.e. defined at module level),
the result comes back pickled, and changes the function makes to its
arguments or to global state stay in the child.

Examples
--------
>>> def spin(n):
...     while n >= 0:
...         n += 1
>>> import sys
>>> quick = time_limited(sorted, seconds=10)
>>> quick([3, 1, 2])
[1, 2, 3]
>>> time_limited(spin, seconds=0.5)(1)  # doctest: +SKIP
Traceback (most recent call last):
...
exactquads.testing.timeguard.TimeLimitExceeded: spin(n) did not return within 0.5 s (stopped)
Reproduce with:
n = 1
spin(n)  # spin: defined in __main__
"""

from __future__ import annotations

import functools
import inspect
import multiprocessing
import sys
import traceback
from collections.abc import Callable
from typing import Any, TypeVar

from exactquads.errors import InputError
from exactquads.testing.reproduce import import_block, literal

__all__ = ["TimeLimitExceeded", "time_limited"]

R = TypeVar("R")


class TimeLimitExceeded(AssertionError):
    """The code under test did not return within its limit, or its process died."""


def time_limited(function: Callable[..., R], *, seconds: float = 5.0) -> Callable[..., R]:
    """`function`, run in a child process killed after `seconds` (see the module
    docstring for why a process).  The wrapped function returns what `function`
    returns and raises what it raises (its traceback text added as a note);
    a call that takes longer, or whose process dies, raises
    :class:`TimeLimitExceeded` with a snippet repeating the call."""
    if not callable(function):
        raise InputError(f"time_limited needs a function, not {function!r}")
    if not isinstance(seconds, (int, float)) or not seconds > 0:
        raise InputError(f"seconds must be a positive number, not {seconds!r}")

    @functools.wraps(function)
    def limited(*args: Any, **kwargs: Any) -> R:
        return _run(function, seconds, args, kwargs)

    return limited


def _context() -> Any:
    methods = multiprocessing.get_all_start_methods()
    if "fork" in methods and sys.platform != "darwin":  # macOS: fork is unsafe there
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("spawn")


def _child(connection: Any, function: Callable[..., Any], args: Any, kwargs: Any) -> None:
    try:
        outcome: tuple[Any, ...] = ("returned", function(*args, **kwargs))
    except BaseException as error:  # noqa: BLE001 - everything goes back to the parent
        outcome = ("raised", error, traceback.format_exc())
    try:
        connection.send(outcome)
    except Exception as error:  # the result or exception does not pickle
        connection.send(("unpicklable", repr(outcome[1]), f"{type(error).__name__}: {error}"))
    connection.close()


def _run(function: Callable[..., R], seconds: float, args: Any, kwargs: Any) -> R:
    context = _context()
    receiver, sender = context.Pipe(duplex=False)
    process = context.Process(target=_child, args=(sender, function, args, kwargs), daemon=True)
    process.start()
    sender.close()
    try:
        if not receiver.poll(seconds):
            process.kill()
            raise TimeLimitExceeded(
                _stopped(function, args, kwargs, f"did not return within {seconds:g} s (stopped)")
            )
        try:
            outcome = receiver.recv()
        except EOFError:
            process.join()
            died = f"died without returning (exit code {process.exitcode})"
            raise TimeLimitExceeded(_stopped(function, args, kwargs, died)) from None
    finally:
        receiver.close()
        process.join()
    if outcome[0] == "returned":
        return outcome[1]
    if outcome[0] == "raised":
        error = outcome[1]
        error.add_note(f"raised in the time-limited child process:\n{outcome[2]}")
        raise error
    what = f"{_name(function)} gave {outcome[1]}, which cannot be sent back"
    raise RuntimeError(f"{what}: {outcome[2]}")


def _name(function: Callable[..., Any]) -> str:
    return getattr(function, "__qualname__", None) or repr(function)


def _stopped(function: Callable[..., Any], args: Any, kwargs: Any, what: str) -> str:
    """The message: which call, what happened, and a snippet repeating the call."""
    imports: set[str] = set()
    assignments, parts = [], []
    for name, value, passed in _arguments(function, args, kwargs):
        source, needed = literal(value)
        imports |= needed
        assignments.append(f"{name} = {source}")
        parts.append(passed)
    module, name = getattr(function, "__module__", None), _name(function)
    call = f"{name}({', '.join(parts)})"
    last = call
    if module and module != "__main__" and "<" not in name and "." not in name:
        imports.add(f"from {module} import {name}")
    else:
        last += f"  # {name}: defined in {module or 'an unknown module'}"
    return "\n".join(
        [f"{call} {what}", "Reproduce with:", *import_block(imports), *assignments, last]
    )


def _arguments(function: Callable[..., Any], args: Any, kwargs: Any) -> list[tuple[str, Any, str]]:
    """(name, value, how the call passes it) of every argument, named by the
    signature where it can be read."""
    try:
        signature = inspect.signature(function)
        bound = signature.bind(*args, **kwargs)
    except (TypeError, ValueError):
        named = [(f"arg{k}", v, f"arg{k}") for k, v in enumerate(args)]
        return named + [(k, v, f"{k}={k}") for k, v in kwargs.items()]
    how = {
        inspect.Parameter.KEYWORD_ONLY: "{0}={0}",
        inspect.Parameter.VAR_POSITIONAL: "*{0}",
        inspect.Parameter.VAR_KEYWORD: "**{0}",
    }
    return [
        (name, value, how.get(signature.parameters[name].kind, "{0}").format(name))
        for name, value in bound.arguments.items()
    ]
