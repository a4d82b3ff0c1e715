"""The first bytes of a file a C++ writer writes, through a named pipe that is
closed after them: the writer's stream then fails and skips the rest.

Why: CGAL's ``write_to_file`` ends a ``Triangulation_3`` file with one empty
line per cell, each flushed on its own (about 62,000 ``write`` calls at 10^4
points), after the part the library reads.  Capping the process's file size
(:func:`exactquads.quads.lifting.allow_capped_writes`) skips them, but that
limit is process-wide, so a library may not set it in its caller's process.
A pipe skips them too and changes nothing in the caller's process: the file
is a FIFO, and a reader process (``head -c needed``, started per write, its
output a file beside the FIFO) exits after the bytes that are needed, so the
writer's next ``write`` fails with EPIPE and its stream stops writing.

The reader is a process, not a thread: the bindings hold the GIL while CGAL
writes, so a Python thread could not read, the pipe would fill and the write
would never end.  The route is taken only where it is safe: a ``head`` on the
PATH, ``os.mkfifo``, and SIGPIPE ignored (CPython's default; with the default
action a write to the closed pipe would kill the process).  Anywhere else
:func:`read_prefix` returns None and the caller writes a plain file.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import tempfile
from collections.abc import Callable
from functools import cache

__all__ = ["available", "read_prefix"]


@cache
def _head() -> str | None:
    """The reader program, ``head`` (POSIX ``-c``), when it is on the PATH."""
    return shutil.which("head")


def available() -> bool:
    """Whether :func:`read_prefix` can run in this process now."""
    return (
        hasattr(os, "mkfifo")
        and hasattr(signal, "SIGPIPE")
        and signal.getsignal(signal.SIGPIPE) == signal.SIG_IGN
        and _head() is not None
    )


def read_prefix(write: Callable[[str], None], needed: int, directory: str | None) -> bytes | None:
    """The first `needed` bytes (all, if fewer) that ``write(path)`` writes to
    `path`, a FIFO in a new temporary directory under `directory`; None when
    the route is not available (:func:`available`) or the reader failed.

    Everything is removed again, also when `write` raises (the reader is then
    killed and the error passes on).
    """
    if needed < 0 or not available():
        return None
    folder = tempfile.mkdtemp(prefix="exactquads-", dir=directory)
    fifo, out = os.path.join(folder, "pipe"), os.path.join(folder, "prefix")
    reader = None
    try:
        os.mkfifo(fifo, 0o600)
        # Open both ends here first (non-blocking opens cannot hang): the reader
        # inherits the read end, and the write end held until `write` returns
        # keeps the reader from seeing an end of file before the writer opens.
        read_end = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
        write_end = os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)
        try:
            os.set_blocking(read_end, True)
            with open(out, "wb") as sink:
                reader = subprocess.Popen(
                    [_head(), "-c", str(needed)], stdin=read_end, stdout=sink, close_fds=True
                )
            os.close(read_end)
            read_end = -1
            if reader.poll() is not None:  # gone already: the writer's open would wait
                return None
            write(fifo)
        finally:
            if read_end >= 0:
                os.close(read_end)
            os.close(write_end)
        if reader.wait() != 0:
            return None
        with open(out, "rb") as fh:
            return fh.read()
    finally:
        if reader is not None and reader.poll() is None:
            reader.kill()
            reader.wait()
        shutil.rmtree(folder, ignore_errors=True)
