"""Command-line interface: ``exactquads SUBCOMMAND ...``.

Only :func:`main`, this package's one error boundary, turns exceptions into
exit codes: every failure is one line ``exactquads: error: ...`` on stderr and
one of the statuses of :mod:`~exactquads.cli.status` (docs/cli.md lists them
too).  The outputs of a run are checked before any work and written together at
its end, all or none (:class:`exactquads.io.files.Outputs`).  Worker processes
end with the run: SIGTERM, SIGINT and SIGHUP stop them, and on Linux they die
with their parent.

- :mod:`~exactquads.cli.parser`: the arguments of every command;
- :mod:`~exactquads.cli.commands`: the commands;
- :mod:`~exactquads.cli.executors`: the worker pool and the dask cluster;
- :mod:`~exactquads.cli.signals`: signals raise, unwind, end the run;
- :mod:`~exactquads.cli.stdout`: standard output whose errors are named;
- :mod:`~exactquads.cli.status`: the exit statuses.
"""

from __future__ import annotations

import contextlib
import re
import signal
import sys
from collections.abc import Sequence

from exactquads.cli import signals
from exactquads.cli.status import EXIT_BAD_INPUT, EXIT_SIGNAL_BASE, EXIT_STDOUT_CLOSED, EXIT_SYSTEM
from exactquads.cli.stdout import STDOUT, say, silence_stdout
from exactquads.errors import ExactQuadsError

__all__ = ["main"]


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI and return its exit status (the ``EXIT_*`` constants).

    The one error boundary: bad input is :data:`EXIT_BAD_INPUT`, an OS error
    (disk full, read-only, permission, a closed pipe) or a package this Python
    cannot import (an install without dependencies, another interpreter)
    :data:`EXIT_SYSTEM`, each as one line on stderr and never a traceback; a
    closed stdout ends quietly (:data:`EXIT_STDOUT_CLOSED`), a signal with 128 +
    its number.
    """
    try:
        with signals.signals_raise():
            # imported inside the boundary: a missing numpy is one line too
            from exactquads.cli.commands import COMMANDS
            from exactquads.cli.parser import build_parser

            args = build_parser().parse_args(argv)
            status = COMMANDS[args.command](args)
            say("", end="")  # stdout's last buffered text fails here, not at exit
            return status
    except ExactQuadsError as error:
        return _fail(_one_line(error) + _plugin_traceback(error), EXIT_BAD_INPUT)
    except ModuleNotFoundError as error:
        if (error.name or "exactquads").partition(".")[0] == "exactquads":
            raise  # a module of the package itself: a bug, with its traceback
        return _fail(_missing_package(error.name), EXIT_SYSTEM)
    except OSError as error:
        if error.filename == STDOUT or (
            error.filename is None and isinstance(error, BrokenPipeError)
        ):
            silence_stdout()
            if isinstance(error, BrokenPipeError):
                return EXIT_STDOUT_CLOSED
        return _fail(_os_message(error), EXIT_SYSTEM)
    except MemoryError:
        return _fail("out of memory", EXIT_SYSTEM)
    except signals.Signalled as signalled:
        status = _fail(f"interrupted by {signal.Signals(signalled.signum).name}", signalled.status)
        signals.reported.set()
        return status
    except KeyboardInterrupt:
        return _fail("interrupted by SIGINT", EXIT_SIGNAL_BASE + signal.SIGINT)


def _fail(message: str, status: int) -> int:
    with contextlib.suppress(OSError, ValueError):
        print(f"exactquads: error: {message}", file=sys.stderr)
    return status


def _plugin_traceback(error: Exception) -> str:
    """A plugin's traceback on stderr when EXACTQUADS_TRACEBACK asks for it;
    else the hint that it can, to add to the error's line."""
    from exactquads.plugins import TRACEBACK_VARIABLE, show_traceback

    text = getattr(error, "plugin_traceback", None)
    if not text:
        return ""
    if not show_traceback():
        return f" (set {TRACEBACK_VARIABLE}=1 for its traceback)"
    with contextlib.suppress(OSError, ValueError):
        print(text, end="", file=sys.stderr)
    return ""


def _missing_package(module: str) -> str:
    """The line for a module this Python cannot import, with the install that
    brings it: exactquads' own requirement (or extra) when the installed
    metadata names it, else exactquads with its dependencies."""
    from importlib import metadata

    top = module.partition(".")[0]
    try:
        requirements = metadata.requires("exactquads") or []
    except metadata.PackageNotFoundError:  # run from a source tree, not installed
        requirements = []
    fix = "install exactquads with its dependencies (from a clone: python3 -m pip install .)"
    for requirement in requirements:
        name = re.split(r"[\s<>=!~;\[(]", requirement, maxsplit=1)[0]
        if name.lower().replace("-", "_") == top.lower():
            extra = re.search(r"extra\s*==\s*['\"]([^'\"]+)['\"]", requirement)
            wanted = f"exactquads[{extra.group(1)}]" if extra else requirement.split(";")[0]
            fix = f"python3 -m pip install '{wanted.strip()}'"
            break
    return f"the Python package of module {top!r} is not installed for {sys.executable}: {fix}"


def _one_line(error: Exception) -> str:
    return " ".join(str(error).split())


def _os_message(error: OSError) -> str:
    reason = error.strerror or _one_line(error) or type(error).__name__
    return reason if error.filename is None else f"{error.filename}: {reason}"
