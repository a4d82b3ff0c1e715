"""Where ``quadrangulate`` runs its liftings or tiles: a process pool whose
workers end with the run (a signal, an error, the parent's death), its size
for ``--workers auto``, or the executor of a dask cluster."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import sys
import threading
from concurrent.futures import InvalidStateError
from typing import Any

from exactquads.cli import signals
from exactquads.cli.status import EXIT_SIGNAL_BASE
from exactquads.errors import InputError

__all__ = ["AUTO_WORKERS_FROM", "auto_workers", "cluster", "worker_pool"]

#: ``--workers auto`` uses one process per usable CPU from this many
#: point-liftings (n x K) on, one below: under it process start-up and
#: pickling eat the gain (measured in docs/cli.md).
AUTO_WORKERS_FROM = 30_000


@contextlib.contextmanager
def worker_pool(workers: int):
    """A process pool of `workers` (None for 1) whose processes end with the run:
    on any exception, a signal included, queued work is cancelled and the
    workers are terminated instead of awaited."""
    if workers <= 1:
        yield None
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    pool = ProcessPoolExecutor(workers, initializer=_worker_setup, initargs=(os.getpid(),))
    try:
        yield pool
    except BaseException:
        signals.unwinding.set()  # a signal now must not cut the cleanup short
        _stop_pool(pool, multiprocessing.active_children)
        raise
    pool.shutdown()


def _stop_pool(pool: Any, children: Any) -> None:
    """End the pool's workers now and leave no thread the interpreter's exit waits for.

    Terminating a worker can cut a result it was writing: the pool's manager thread
    then waits for the rest forever, and the interpreter's exit joins that thread
    (``concurrent.futures.process._python_exit``); the call queue's feeder thread
    can also wait forever to write a call no worker will read.  So, once the
    workers are gone: the parent closes its end of the result pipe (the manager's
    read then ends with EOF, the pool breaks and cleans up) and the call queue's
    feeder is not joined (a daemon thread, it dies with the process).  These are
    CPython's ProcessPoolExecutor attributes (3.9 to 3.13); without them, the
    pool's processes are found as `children()`.  The broken pool's manager then
    sets an error on every pending future, and CPython 3.11 raises (and prints)
    InvalidStateError in that thread for the ones just cancelled: that one
    report is silenced, so the run still ends with its one error line.
    """
    processes = list((getattr(pool, "_processes", None) or {}).values()) or children()
    call_queue = getattr(pool, "_call_queue", None)
    result_queue = getattr(pool, "_result_queue", None)
    manager = getattr(pool, "_executor_manager_thread", None)
    report = threading.excepthook
    _silence_cancelled_futures(manager)
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()
    for process in processes:
        process.join(timeout=2)
        if process.is_alive():
            process.kill()
            process.join(timeout=2)
    with contextlib.suppress(AttributeError, OSError):
        call_queue.cancel_join_thread()
    with contextlib.suppress(AttributeError, OSError):
        result_queue._writer.close()
    if manager is not None:
        manager.join(timeout=5)
        if not manager.is_alive():
            threading.excepthook = report


def _silence_cancelled_futures(manager: threading.Thread | None) -> None:
    """Drop the InvalidStateError a broken pool's `manager` thread raises for
    cancelled futures (see :func:`_stop_pool`); every other thread error is reported."""
    if manager is None:
        return
    report = threading.excepthook

    def hook(args: Any) -> None:
        if args.thread is manager and issubclass(args.exc_type, InvalidStateError):
            return
        report(args)

    threading.excepthook = hook


def _worker_setup(parent: int) -> None:
    """Pool initializer: default signal handling (a SIGTERM ends the worker; Ctrl-C
    is the parent's to handle) and, on Linux, death with the parent process."""
    from exactquads.quads.capped_writes import allow_capped_writes

    allow_capped_writes()  # the worker is the command's own process
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "SIGHUP"):
        signal.signal(signal.SIGHUP, signal.SIG_DFL)
    if sys.platform.startswith("linux"):
        import ctypes

        pr_set_pdeathsig = 1
        ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, int(signal.SIGTERM))
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(EXIT_SIGNAL_BASE + signal.SIGTERM)


def auto_workers(n: int, iterations: int, candidates: Any) -> int:
    """How many processes ``--workers auto`` runs the liftings in."""
    from exactquads.quads.candidates import candidate_source

    if not candidate_source(candidates).lifts or n * iterations < AUTO_WORKERS_FROM:
        return 1
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cpus = os.cpu_count() or 1
    return max(1, min(cpus, iterations))


#: Seconds a dask scheduler has to answer --scheduler.
_CONNECT_SECONDS = 10
#: Address schemes of a dask scheduler reachable over the network.
_SCHEMES = ("tcp", "tls")


def scheduler_address(address: str) -> tuple[str, str, int]:
    """``(address, host, port)`` if `address` names a dask scheduler: ``HOST:PORT``,
    ``tcp://HOST:PORT`` or ``tls://HOST:PORT`` (HOST:PORT means tcp); else an
    InputError in one line."""
    scheme, _, location = address.rpartition("://") if "://" in address else ("tcp", "", address)
    host, _, port = location.rpartition(":")
    if scheme not in _SCHEMES or not host or not port.isascii() or not port.isdigit():
        raise InputError(
            f"--scheduler {address!r}: not a dask scheduler address "
            "(HOST:PORT, tcp://HOST:PORT or tls://HOST:PORT)"
        )
    if not 0 < int(port) < 65536 or any(c.isspace() for c in host):
        raise InputError(f"--scheduler {address!r}: not a host and port")
    return (address if "://" in address else f"tcp://{address}"), host.strip("[]"), int(port)


@contextlib.contextmanager
def _quiet(logger: str):
    """`logger` (and its children) silent inside: dask logs a failed connection
    with a traceback, and the CLI's answer is one line."""
    import logging

    log = logging.getLogger(logger)
    level, log.level = log.level, logging.CRITICAL + 1
    try:
        yield
    finally:
        log.setLevel(level)


@contextlib.contextmanager
def cluster(address: str):
    """The executor of the dask cluster at `address`, closed with the run."""
    try:
        from distributed import Client
    except ImportError:
        raise InputError("--scheduler needs dask: pip install 'exactquads[dask]'") from None
    address, host, port = scheduler_address(address)
    try:  # a refused or unreachable port fails here at once, not after dask's retries
        socket.create_connection((host, port), timeout=_CONNECT_SECONDS).close()
    except OSError as error:
        raise InputError(f"--scheduler {address}: cannot connect ({error})") from None
    try:
        with _quiet("distributed"):
            client = Client(address, timeout=_CONNECT_SECONDS)
    except (OSError, TimeoutError):
        raise InputError(
            f"--scheduler {address}: no dask scheduler answered within {_CONNECT_SECONDS} s"
        ) from None
    except Exception:  # a peer speaking another protocol fails in many ways
        raise InputError(
            f"--scheduler {address}: the peer is not a dask scheduler "
            "(it does not answer dask's handshake)"
        ) from None
    try:
        yield client.get_executor()
    finally:
        client.close()
