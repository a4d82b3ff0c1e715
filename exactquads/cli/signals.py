"""Signals while the CLI runs: SIGTERM, SIGHUP and SIGINT raise
:class:`Signalled`, which unwinds the run like Ctrl-C (pools and temporary
files are cleaned up on the way out); the run's first signal sets its exit
status, a watchdog ends a run that cannot unwind, and a signal whose exception
Python dropped is delivered again."""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from typing import Any

from exactquads.cli.status import EXIT_SIGNAL_BASE

__all__ = ["Signalled", "reported", "signals_raise", "unwinding"]


class Signalled(BaseException):
    """SIGTERM, SIGHUP or SIGINT arrived: unwinds like Ctrl-C (pools and temporary
    files are cleaned up on the way out)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum
        self.status = EXIT_SIGNAL_BASE + signum


#: Seconds a signalled run has to unwind (cancel work, end workers, remove
#: temporary files) before it is ended at once: a thread still computing (the
#: graph's crossing rule), which the interpreter's exit joins, must not keep a
#: stopped command alive.
_SIGNAL_GRACE = 10.0
#: Seconds after which a signal whose exception has not reached the CLI's own
#: handlers is delivered again.  Python drops an exception raised where nothing
#: can take it (an at-fork hook of the pool's process start, a finaliser: "Exception
#: ignored in ..."), and the run would go on computing.
_REDELIVERY = 0.5
_SIGNALS = ("SIGTERM", "SIGHUP", "SIGINT")
_first: list[int] = []  # the run's first signal: its status is the exit status
unwinding = threading.Event()  # its exception reached the CLI: later signals wait
reported = threading.Event()  # the one error line of a signalled run was written


def _raise_signalled(signum: int, frame) -> None:
    """The handler: raise :class:`Signalled` for the run's first signal until
    the run is unwinding; then every signal is ignored, so that a second one
    cannot cut short the cleanup of the first."""
    if unwinding.is_set():
        return
    if not _first:
        _first.append(signum)
        _start_signal_threads(signum)
    raise Signalled(_first[0])


def _start_signal_threads(signum: int) -> None:
    """The watchdog (ends the process after :data:`_SIGNAL_GRACE`) and the
    redelivery of the signal to the main thread until its exception is taken."""
    status, main_thread = EXIT_SIGNAL_BASE + signum, threading.main_thread().ident

    def end_now() -> None:
        if not reported.is_set():
            with contextlib.suppress(OSError):
                name = signal.Signals(signum).name
                os.write(2, f"exactquads: error: interrupted by {name}\n".encode())
        os._exit(status)

    def redeliver() -> None:
        while not unwinding.wait(_REDELIVERY):
            if not _handling_signal(main_thread):
                with contextlib.suppress(OSError, ValueError):
                    signal.pthread_kill(main_thread, signum)

    for target, delay in ((end_now, _SIGNAL_GRACE), (redeliver, 0.0)):
        thread = threading.Timer(delay, target)
        thread.daemon = True
        thread.start()


def _handling_signal(thread: int | None) -> bool:
    """Whether `thread` is unwinding from a signal: in an ``except``, ``finally`` or
    ``__exit__`` that has the :class:`Signalled` at hand (a pool joining its
    threads, the writer removing its temporary file), which a second delivery
    would cut short."""
    current = sys._current_exceptions().get(thread)
    return isinstance(current[1] if isinstance(current, tuple) else current, Signalled)


@contextlib.contextmanager
def signals_raise():
    """SIGTERM, SIGHUP and SIGINT raise :class:`Signalled` while the CLI runs (only
    in the main thread, where Python runs handlers); the old handlers come back
    unless a signal arrived: then later ones are ignored (SIG_IGN, which, unlike a
    Python handler, the interpreter's finalisation keeps) so the exit status is
    the first handled signal's (Python handles signals that arrive together in
    the order of their numbers).  A :class:`Signalled` that Python drops is not
    reported (it is delivered again)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _first.clear()
    unwinding.clear()
    reported.clear()
    names = [name for name in _SIGNALS if hasattr(signal, name)]
    previous = {name: signal.signal(getattr(signal, name), _raise_signalled) for name in names}
    hook = sys.unraisablehook

    def quiet(unraisable: Any) -> None:  # a dropped signal is delivered again: no report
        if not isinstance(unraisable.exc_value, Signalled):
            hook(unraisable)

    sys.unraisablehook = quiet
    try:
        yield
    finally:
        unwinding.set()  # also ends the redelivery of a signal the run never saw
        sys.unraisablehook = hook
        for name, handler in previous.items():
            signal.signal(getattr(signal, name), signal.SIG_IGN if _first else handler)
