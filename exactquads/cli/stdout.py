"""Standard output that fails loudly: every write is flushed at once, so that
its OS errors (a full disk, a closed pipe) surface where they happen, named
:data:`STDOUT`, and the CLI's error boundary can tell them from other files'."""

from __future__ import annotations

import contextlib
import io
import os
import select
import sys
from typing import Any

__all__ = ["STDOUT", "say", "silence_stdout"]

#: The file name of OS errors on standard output.
STDOUT = "standard output"


def say(text: str, end: str = "\n") -> None:
    """Print to stdout, flushed, so that its OS errors surface here, named."""
    stream = sys.stdout
    try:
        raw = getattr(stream, "buffer", None)
        if isinstance(raw, io.RawIOBase):
            _write_all(stream, raw, text + end)
        else:
            stream.write(text + end)
            stream.flush()
    except OSError as error:
        error.filename = STDOUT
        raise


def _write_all(stream: Any, raw: io.RawIOBase, text: str) -> None:
    """Write `text` to the unbuffered binary layer of `stream` until all of it is
    written.  Under PYTHONUNBUFFERED (or ``python -u``) stdout's text layer hands
    each write to the raw file once and drops what a short write left over: a
    reader closing the pipe mid-write makes ``write(2)`` return the bytes it took,
    not EPIPE, so the rest vanished and the run ended 0.  Writing the rest again
    meets the closed pipe and raises BrokenPipeError (exit 141)."""
    stream.flush()
    data = memoryview(text.encode(stream.encoding, stream.errors or "strict"))
    while data:
        written = raw.write(data)
        if written is None:  # non-blocking and full: wait until writable
            select.select([], [raw], [])
            continue
        data = data[written:]


def silence_stdout() -> None:
    """Point a broken stdout at /dev/null, so the interpreter's last flush is quiet."""
    with contextlib.suppress(OSError, ValueError, AttributeError):
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
