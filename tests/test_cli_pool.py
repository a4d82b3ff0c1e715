"""The CLI's pool shutdown: CPython's cancelled-future error in the manager thread."""

from __future__ import annotations

import threading
from concurrent.futures import InvalidStateError

from exactquads.cli import executors


def _raise(error: Exception) -> None:
    raise error


def test_only_the_managers_invalid_state_error_is_silenced():
    seen: list[type] = []
    previous = threading.excepthook
    threading.excepthook = lambda args: seen.append(args.exc_type)
    try:
        manager = threading.Thread(target=_raise, args=(InvalidStateError("CANCELLED"),))
        executors._silence_cancelled_futures(manager)
        for thread in (
            manager,
            threading.Thread(target=_raise, args=(ValueError("another error"),)),
            threading.Thread(target=_raise, args=(InvalidStateError("another thread"),)),
        ):
            thread.start()
            thread.join()
    finally:
        threading.excepthook = previous
    assert seen == [ValueError, InvalidStateError]
