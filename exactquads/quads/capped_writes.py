"""Capped writes: in a process that belongs to exactquads, the file CGAL writes
for a lifting may be cut (``RLIMIT_FSIZE``) just past the part that is read,
which saves CGAL's long tail of flushed empty lines.  Off unless the process's
owner turns it on (:func:`allow_capped_writes`): the limit is process-wide."""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

try:
    import resource
except ImportError:  # not on Windows: writes are never capped there
    resource = None

__all__ = ["allow_capped_writes", "can_cap", "file_size_cap"]

_capped_writes_allowed = False


def allow_capped_writes(allowed: bool = True) -> bool:
    """Declare that this process belongs to exactquads, so that liftings may cap
    the size of the files it writes while CGAL writes one; returns the old setting.

    Why: after the part that is read, CGAL's ``Triangulation_3`` output ends
    with one empty line per cell, each flushed with ``std::endl``: about
    62,000 ``write`` calls at 1e4 points.  Capping the file size
    (``RLIMIT_FSIZE``) just past the part that is read makes CGAL's stream
    fail there and skip the rest (1e4 points, min of 15 on an idle machine:
    57 ms plain, 36 ms capped a lifting, 2 s of a 100-lifting run).  The limit
    is process-wide, so a library must not set it in its caller's process:
    capping is off unless the process's owner turns it on, as the exactquads
    command does for itself and as the initializer of its worker pool
    (``ProcessPoolExecutor(initializer=allow_capped_writes)``); everywhere else
    the write goes through a named pipe closed after the part that is read
    (:mod:`~exactquads.quads.fifo`), nearly as fast.  Outputs are the same
    every way.
    """
    global _capped_writes_allowed
    previous, _capped_writes_allowed = _capped_writes_allowed, bool(allowed)
    return previous


def can_cap(size: int | None) -> bool:
    """Whether :func:`file_size_cap` would cap at `size` bytes here and now."""
    if (
        size is None
        or not _capped_writes_allowed
        or resource is None
        or threading.active_count() != 1
        or signal.getsignal(signal.SIGXFSZ) != signal.SIG_IGN
    ):
        return False
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    unlimited = resource.RLIM_INFINITY
    return (soft == unlimited or soft > size) and (hard == unlimited or hard >= size)


@contextmanager
def file_size_cap(size: int | None) -> Iterator[None]:
    """Cap the files this process writes at ``size`` bytes while the block runs.

    Only where :func:`allow_capped_writes` turned capping on, and then only
    when this is the process's only Python thread (the GIL, held by the
    bindings during the write, keeps anything else in the process from
    starting a write), the ``resource`` module exists, SIGXFSZ is ignored
    (CPython's default: past the cap a write fails with EFBIG instead of
    killing the process) and the current limit is larger; else the block runs
    uncapped.  The old limit is always restored.
    """
    if not can_cap(size):
        yield
        return
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (size, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
