"""Command-line interface: ``exactquads SUBCOMMAND ...``.

Only this module turns exceptions into exit codes, in :func:`main`: every
failure is one line ``exactquads: error: ...`` on stderr and one of the
statuses below (docs/cli.md lists them too).  The outputs of a run are checked
before any work and written together at its end, all or none
(:class:`exactquads.io.files.Outputs`).  Worker processes end with the run:
SIGTERM, SIGINT and SIGHUP stop them, and on Linux they die with their parent.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import importlib
import io
import json
import os
import select
import signal
import sys
import threading
import time
from collections.abc import Sequence
from concurrent.futures import InvalidStateError
from pathlib import Path
from typing import Any

from exactquads import __version__
from exactquads import _validate as check
from exactquads.errors import ExactQuadsError, InputError
from exactquads.io.files import Outputs

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_INVALID",
    "EXIT_OK",
    "EXIT_SIGNAL_BASE",
    "EXIT_STDOUT_CLOSED",
    "EXIT_SYSTEM",
    "main",
]

#: Exit statuses (docs/cli.md has the same table).
EXIT_OK = 0
#: ``certify`` only: the quads are not a valid partial convex quadrangulation.
EXIT_INVALID = 1
#: Bad input or usage: arguments, input files, output paths (before any work).
EXIT_BAD_INPUT = 2
#: The system refused a read or write (disk full, read-only, permission, I/O
#: error) or memory ran out.
EXIT_SYSTEM = 3
#: Ended by signal N: status 128 + N (SIGHUP 129, SIGINT 130, SIGTERM 143).
EXIT_SIGNAL_BASE = 128
#: Standard output was closed by its reader (``| head -1``): quiet, as Unix
#: tools killed by SIGPIPE (128 + 13).
EXIT_STDOUT_CLOSED = 141


class _Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors (exit status 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise InputError(f"{self.prog}: {message}")


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="exactquads",
        description="Exact convex quadrangulations of planar point sets (QUADs and pairing).",
    )
    parser.add_argument("--version", action="version", version=f"exactquads {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    commands.required = True

    def add(name: str, help_text: str) -> argparse.ArgumentParser:
        return commands.add_parser(name, help=help_text, description=help_text)

    quadrangulate = add("quadrangulate", "QUADs: projected Delaunay tetrahedra + independent set")
    _add_result_options(quadrangulate)
    quadrangulate.add_argument(
        "--iterations",
        "-k",
        type=_count("iterations", 0),
        default=100,
        metavar="K",
        help="liftings with independent random heights (default 100)",
    )
    quadrangulate.add_argument(
        "--mis",
        type=_plugin,
        default="greedy",
        metavar="SOLVER",
        help="independent-set solver: greedy (default), local, exact, or module:function "
        "(a solver of exactquads.mis.register_solver's form)",
    )
    quadrangulate.add_argument(
        "--candidates",
        type=_plugin,
        default="tetra",
        metavar="SOURCE",
        help="candidate quads: tetra (default), pairing, both, all (every valid quad, small "
        "sets only), or module:function (a source of candidates.register_source's form)",
    )
    quadrangulate.add_argument(
        "--heights",
        type=_plugin,
        default="uniform",
        metavar="LAW",
        help="height law of the liftings: uniform (default, the paper's) or module:function "
        "(a law of lifting.register_height_law's form)",
    )
    quadrangulate.add_argument(
        "--time-limit",
        type=_SECONDS,
        default=None,
        metavar="SECONDS",
        help="budget of the local or exact solver",
    )
    quadrangulate.add_argument(
        "--workers",
        type=_workers,
        default=None,
        metavar="N|auto",
        help="run the liftings in N processes (same result as 1); default auto: "
        f"one per usable CPU from {AUTO_WORKERS_FROM:,} point-liftings (n x K) on, else 1",
    )
    quadrangulate.add_argument(
        "--tile-size",
        type=_count("tile-size", 0, 10**12),
        default=None,
        metavar="N",
        help="tiled QUADs with N own points a tile (0: never tile); default: tiles of "
        "10,000 above 50,000 points with --mis greedy (docs/scaling.md)",
    )
    quadrangulate.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run the tiles (or liftings) on the dask cluster at ADDRESS (extra: dask)",
    )
    quadrangulate.add_argument("--quiet", "-q", action="store_true", help="no progress bar")

    optimum = add("optimum", "the largest partial convex quadrangulation there is, with its proof")
    _add_result_options(optimum)
    optimum.add_argument(
        "--time-limit",
        type=_SECONDS,
        default=60.0,
        metavar="SECONDS",
        help="wall-clock budget of the whole proof (default 60)",
    )

    pair = add("pair", "baseline: maximum matching of adjacent Delaunay triangles")
    _add_result_options(pair)
    pair.add_argument(
        "--method",
        choices=("matching", "exact"),
        default="matching",
        help="networkx maximum matching (default) or exact MIS",
    )

    certify = add("certify", "check any partial convex quadrangulation exactly")
    certify.add_argument("points", type=Path, metavar="POINTS")
    certify.add_argument(
        "quads", type=Path, metavar="QUADS", help="text file, 4 zero-based point indices a line"
    )
    certify.add_argument("--json", action="store_true", help="print the report as JSON")

    intersections = add("intersections", "exact Bentley-Ottmann: all intersecting segment pairs")
    intersections.add_argument(
        "segments", type=Path, metavar="SEGMENTS", help="text file, 'x1 y1 x2 y2' a line"
    )
    intersections.add_argument("--json", action="store_true", help="print JSON")

    table1 = add("table1", "reproduce the paper's Table 1 (and this library's improvements)")
    table1.add_argument(
        "--runs", type=_count("runs"), default=5, help="runs per family (median by rate)"
    )
    table1.add_argument(
        "--random-sets", type=_count("random_sets"), default=10, help="Random sets averaged"
    )
    table1.add_argument(
        "--iterations", type=_count("iterations"), default=100, help="liftings per run"
    )
    table1.add_argument("--seed", type=_SEED, default=0)
    table1.add_argument(
        "--improved", action="store_true", help="add the --mis local and --candidates both columns"
    )
    table1.add_argument(
        "--local-time", type=_SECONDS, default=30.0, metavar="SECONDS", help="budget of --improved"
    )
    table1.add_argument(
        "--exact", action="store_true", help="add a --mis exact --candidates both column"
    )
    table1.add_argument(
        "--exact-time", type=_SECONDS, default=60.0, metavar="SECONDS", help="budget of --exact"
    )
    table1.add_argument(
        "--families", nargs="+", default=None, metavar="NAME", help="only these families"
    )
    table1.add_argument(
        "--json-out",
        "-o",
        type=Path,
        default=None,
        metavar="FILE",
        help="also save the numbers as JSON",
    )

    figures = add("figures", "data and PNG plots of the paper's Figs. 5-9")
    figures.add_argument("--out", type=Path, default=Path("figures"), metavar="DIR")
    figures.add_argument("--seed", type=_SEED, default=0)
    figures.add_argument("--quick", action="store_true", help="fewer runs, smaller sets")

    demo = add("demo", "QUADs vs pairing on an embedded point set, certified, with a picture")
    demo.add_argument("--plot", type=Path, default=Path("exactquads-demo.png"), metavar="FILE")
    demo.add_argument("--seed", type=_SEED, default=1)

    bench = add("bench", "time every stage of QUADs on uniform random points")
    bench.add_argument(
        "--n", type=_count("n", 4, check.MAX_POINTS), nargs="+", default=[1000, 10000]
    )
    bench.add_argument("--iterations", type=_count("iterations"), default=10)
    bench.add_argument("--seed", type=_SEED, default=0)
    return parser


def _add_result_options(command: argparse.ArgumentParser) -> None:
    command.add_argument(
        "points", type=Path, metavar="POINTS", help="text ('x y' a line), .csv, .json or .npy"
    )
    command.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        metavar="QUADS",
        help="write the quads, 4 zero-based point indices a line",
    )
    command.add_argument("--seed", type=_SEED, default=None)
    command.add_argument("--json", action="store_true", help="print one JSON object")
    command.add_argument(
        "--plot",
        type=Path,
        default=None,
        metavar="FILE",
        help="picture of the result (.png or .svg)",
    )
    command.add_argument(
        "--mesh",
        type=Path,
        default=None,
        metavar="FILE",
        help="complete to a tri/quad mesh and export it (format from suffix)",
    )
    command.add_argument(
        "--strict-duplicates",
        action="store_true",
        help="treat equal points as an error instead of merging them",
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI and return its exit status (the ``EXIT_*`` constants).

    The one error boundary: bad input is :data:`EXIT_BAD_INPUT`, an OS error
    (disk full, read-only, permission, a closed pipe) :data:`EXIT_SYSTEM`, each
    as one line on stderr and never a traceback; a closed stdout ends quietly
    (:data:`EXIT_STDOUT_CLOSED`), a signal with 128 + its number.
    """
    try:
        with _signals_raise():
            args = _build_parser().parse_args(argv)
            status = _COMMANDS[args.command](args)
            _say("", end="")  # stdout's last buffered text fails here, not at exit
            return status
    except ExactQuadsError as error:
        return _fail(_one_line(error), EXIT_BAD_INPUT)
    except OSError as error:
        if error.filename == _STDOUT or (
            error.filename is None and isinstance(error, BrokenPipeError)
        ):
            _silence_stdout()
            if isinstance(error, BrokenPipeError):
                return EXIT_STDOUT_CLOSED
        return _fail(_os_message(error), EXIT_SYSTEM)
    except MemoryError:
        return _fail("out of memory", EXIT_SYSTEM)
    except _Signalled as signalled:
        status = _fail(f"interrupted by {signal.Signals(signalled.signum).name}", signalled.status)
        _reported.set()
        return status
    except KeyboardInterrupt:
        return _fail("interrupted by SIGINT", EXIT_SIGNAL_BASE + signal.SIGINT)


def _fail(message: str, status: int) -> int:
    with contextlib.suppress(OSError, ValueError):
        print(f"exactquads: error: {message}", file=sys.stderr)
    return status


def _one_line(error: Exception) -> str:
    return " ".join(str(error).split())


def _os_message(error: OSError) -> str:
    reason = error.strerror or _one_line(error) or type(error).__name__
    return reason if error.filename is None else f"{error.filename}: {reason}"


#: The file name of OS errors on standard output.
_STDOUT = "standard output"


def _say(text: str, end: str = "\n") -> None:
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
        error.filename = _STDOUT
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


def _silence_stdout() -> None:
    """Point a broken stdout at /dev/null, so the interpreter's last flush is quiet."""
    with contextlib.suppress(OSError, ValueError, AttributeError):
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())


class _Signalled(BaseException):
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
_unwinding = threading.Event()  # its exception reached the CLI: later signals wait
_reported = threading.Event()  # the one error line of a signalled run was written


def _raise_signalled(signum: int, frame) -> None:
    """The handler: raise :class:`_Signalled` for the run's first signal until
    the run is unwinding; then every signal is ignored, so that a second one
    cannot cut short the cleanup of the first."""
    if _unwinding.is_set():
        return
    if not _first:
        _first.append(signum)
        _start_signal_threads(signum)
    raise _Signalled(_first[0])


def _start_signal_threads(signum: int) -> None:
    """The watchdog (ends the process after :data:`_SIGNAL_GRACE`) and the
    redelivery of the signal to the main thread until its exception is taken."""
    status, main_thread = EXIT_SIGNAL_BASE + signum, threading.main_thread().ident

    def end_now() -> None:
        if not _reported.is_set():
            with contextlib.suppress(OSError):
                name = signal.Signals(signum).name
                os.write(2, f"exactquads: error: interrupted by {name}\n".encode())
        os._exit(status)

    def redeliver() -> None:
        while not _unwinding.wait(_REDELIVERY):
            if not _handling_signal(main_thread):
                with contextlib.suppress(OSError, ValueError):
                    signal.pthread_kill(main_thread, signum)

    for target, delay in ((end_now, _SIGNAL_GRACE), (redeliver, 0.0)):
        thread = threading.Timer(delay, target)
        thread.daemon = True
        thread.start()


def _handling_signal(thread: int | None) -> bool:
    """Whether `thread` is unwinding from a signal: in an ``except``, ``finally`` or
    ``__exit__`` that has the :class:`_Signalled` at hand (a pool joining its
    threads, the writer removing its temporary file), which a second delivery
    would cut short."""
    current = sys._current_exceptions().get(thread)
    return isinstance(current[1] if isinstance(current, tuple) else current, _Signalled)


@contextlib.contextmanager
def _signals_raise():
    """SIGTERM, SIGHUP and SIGINT raise :class:`_Signalled` while the CLI runs (only
    in the main thread, where Python runs handlers); the old handlers come back
    unless a signal arrived: then later ones are ignored (SIG_IGN, which, unlike a
    Python handler, the interpreter's finalisation keeps) so the exit status is
    the first handled signal's (Python handles signals that arrive together in
    the order of their numbers).  A :class:`_Signalled` that Python drops is not
    reported (it is delivered again)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _first.clear()
    _unwinding.clear()
    _reported.clear()
    names = [name for name in _SIGNALS if hasattr(signal, name)]
    previous = {name: signal.signal(getattr(signal, name), _raise_signalled) for name in names}
    hook = sys.unraisablehook

    def quiet(unraisable: Any) -> None:  # a dropped signal is delivered again: no report
        if not isinstance(unraisable.exc_value, _Signalled):
            hook(unraisable)

    sys.unraisablehook = quiet
    try:
        yield
    finally:
        _unwinding.set()  # also ends the redelivery of a signal the run never saw
        sys.unraisablehook = hook
        for name, handler in previous.items():
            signal.signal(getattr(signal, name), signal.SIG_IGN if _first else handler)


# ----------------------------------------------------------------------- commands


#: ``--workers auto`` uses one process per usable CPU from this many
#: point-liftings (n x K) on, one below: under it process start-up and
#: pickling eat the gain (measured in docs/cli.md).
AUTO_WORKERS_FROM = 30_000


def _typed(parse, validate):
    """An argparse type: parse the text, then apply the library's own check."""

    def convert(text: str):
        try:
            return validate(parse(text))
        except InputError as error:
            raise argparse.ArgumentTypeError(str(error)) from None

    return convert


def _count(name: str, low: int = 1, high: int = check.MAX_ITERATIONS):
    return _typed(check.parse_integer, lambda value: check.integer(value, name, low=low, high=high))


_SEED = _typed(check.parse_integer, check.seed)
_SECONDS = _typed(check.parse_real, check.seconds)


def _plugin(text: str) -> Any:
    """argparse type of ``--mis``, ``--candidates`` and ``--heights``: a name, checked by
    the library against its registry, or ``module:function``, imported here."""
    if ":" not in text:
        return text
    module_name, _, attribute = text.partition(":")
    try:
        function = getattr(importlib.import_module(module_name), attribute)
    except (ImportError, AttributeError, ValueError) as error:
        raise argparse.ArgumentTypeError(f"cannot load {text!r}: {error}") from None
    if not callable(function):
        raise argparse.ArgumentTypeError(f"{text!r} is not callable")
    return function


def _workers(text: str) -> int | None:
    """argparse type of ``--workers``: a count of 1..MAX_WORKERS, or None for auto."""
    if text == "auto":
        return None
    try:
        count = check.parse_integer(text)
    except InputError:
        raise argparse.ArgumentTypeError(f"expected a number or auto, got {text!r}") from None
    return _count("workers", 1, check.MAX_WORKERS)(str(count))


@contextlib.contextmanager
def _worker_pool(workers: int):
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
        _unwinding.set()  # a signal now must not cut the cleanup short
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
    from exactquads.quads.lifting import allow_capped_writes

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


def _auto_workers(n: int, iterations: int, candidates: Any) -> int:
    """How many processes ``--workers auto`` runs the liftings in."""
    from exactquads.quads.candidates import candidate_source

    if not candidate_source(candidates).lifts or n * iterations < AUTO_WORKERS_FROM:
        return 1
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cpus = os.cpu_count() or 1
    return max(1, min(cpus, iterations))


def _outputs(args: argparse.Namespace) -> Outputs:
    """The outputs of a result command, checked (formats, paths) before any work."""
    if args.plot is not None:
        from exactquads.io.plot import _picture_format

        _picture_format(args.plot)
    if args.mesh is not None:
        from exactquads.io.meshfile import mesh_format

        mesh_format(args.mesh)
    return Outputs([args.output, args.plot, args.mesh], inputs=[args.points])


def _run_quadrangulate(args: argparse.Namespace) -> int:
    from exactquads.pipeline import check_methods
    from exactquads.quads.lifting import allow_capped_writes

    check_methods(mis=args.mis, candidates=args.candidates, heights=args.heights)
    # this run is the command's own: its liftings may cap writes (restored after,
    # for a caller that runs main() in its own process)
    previous = allow_capped_writes()
    try:
        return _quadrangulate(args)
    finally:
        allow_capped_writes(previous)


def _quadrangulate(args: argparse.Namespace) -> int:
    from exactquads.geometry.points import as_point_set
    from exactquads.routes import quadrangulate

    outputs = _outputs(args)
    if args.scheduler is not None and args.workers is not None:
        raise InputError("--scheduler and --workers exclude each other")
    duplicates = "error" if args.strict_duplicates else "merge"
    clock = time.perf_counter()
    points = as_point_set(args.points, duplicates=duplicates)
    seconds_read = time.perf_counter() - clock
    tiled = _tiled(points, args)
    show = not (args.quiet or args.json or not sys.stderr.isatty())
    progress = _progress_bar("tiles" if tiled else "liftings") if show else None
    workers = args.workers
    if workers is None:
        workers = 1 if args.scheduler else _auto_workers(points.n, args.iterations, args.candidates)
    pool = _cluster(args.scheduler) if args.scheduler else _worker_pool(workers)
    with pool as executor:
        result = quadrangulate(
            points,
            iterations=args.iterations,
            seed=args.seed,
            mis=args.mis,
            candidates=args.candidates,
            heights=args.heights,
            time_limit=args.time_limit,
            duplicates=duplicates,
            progress=progress,
            executor=executor,
            tile_size=args.tile_size,
        )
    # the result is frozen: the command's own figures go into a copy
    stats = result.stats.with_timings(read=seconds_read).replace(workers=args.scheduler or workers)
    return _finish(dataclasses.replace(result, stats=stats), args, outputs)


def _run_optimum(args: argparse.Namespace) -> int:
    from exactquads.geometry.points import as_point_set
    from exactquads.optimum import maximum_quadrangulation

    outputs = _outputs(args)
    duplicates = "error" if args.strict_duplicates else "merge"
    points = as_point_set(args.points, duplicates=duplicates)
    seed = 0 if args.seed is None else args.seed
    result = maximum_quadrangulation(points, time_limit=args.time_limit, seed=seed)
    return _finish(result, args, outputs)


def _run_pair(args: argparse.Namespace) -> int:
    from exactquads.pairing import pair_triangles

    outputs = _outputs(args)
    result = pair_triangles(
        args.points,
        mis=args.method,
        seed=args.seed,
        duplicates="error" if args.strict_duplicates else "merge",
    )
    return _finish(result, args, outputs)


def _finish(result, args: argparse.Namespace, outputs: Outputs) -> int:
    """Write the outputs a result command asked for (all or none), then print
    its summary."""
    from exactquads.io.quadfile import write_quads

    summary = result.to_json()
    mesh = None
    with outputs:
        if args.mesh is not None:
            from exactquads.io.meshfile import write_mesh
            from exactquads.mesh import complete_mesh

            mesh = complete_mesh(result.points, result.quads)
            write_mesh(args.mesh, mesh)
            summary["mesh"] = {"file": str(args.mesh), **_mesh_counts(mesh)}
        if args.plot is not None:
            from exactquads.io.plot import plot_result

            plot_result(result if mesh is None else mesh, args.plot)
        if args.output is not None:
            write_quads(args.output, result.quads)
    if args.json:
        _say(json.dumps(summary, sort_keys=True))
    else:
        _say(result.summary())
        if mesh is not None:
            _say(f"{mesh.summary()} -> {args.mesh}")
    return 0


def _mesh_counts(mesh) -> dict:
    """The counts of --json's "mesh" entry (the keys docs/cli.md lists)."""
    return {k: v for k, v in mesh.to_json().items() if k in ("quads", "added_quads", "triangles")}


def _run_certify(args: argparse.Namespace) -> int:
    from exactquads.certificate import certify
    from exactquads.geometry.points import as_point_set
    from exactquads.io.quadfile import read_quads

    points = as_point_set(args.points)
    report = certify(points, read_quads(args.quads))
    _say(json.dumps(report.to_json(), sort_keys=True) if args.json else report.summary())
    return 0 if report.valid else 1


def _run_intersections(args: argparse.Namespace) -> int:
    from exactquads.io.segmentfile import run_cli

    _say(run_cli(args.segments, as_json=args.json), end="")
    return 0


def _run_table1(args: argparse.Namespace) -> int:
    from exactquads.paper.experiments import format_table1, table1

    outputs = Outputs([args.json_out])
    rows = table1(
        runs=args.runs,
        random_sets=args.random_sets,
        iterations=args.iterations,
        seed=args.seed,
        improved=args.improved,
        local_time=args.local_time,
        exact=args.exact,
        exact_time=args.exact_time,
        families=args.families,
    )
    if args.json_out is not None:
        from exactquads.io.files import write_text_atomic

        with outputs:
            write_text_atomic(args.json_out, json.dumps(rows, indent=2, sort_keys=True) + "\n")
    _say(format_table1(rows))
    return 0


def _run_figures(args: argparse.Namespace) -> int:
    from exactquads.paper.experiments import figures

    with Outputs():  # every figure file, or none
        paths = figures(args.out, seed=args.seed, quick=args.quick)
    for path in paths:
        _say(str(path))
    return 0


def _run_demo(args: argparse.Namespace) -> int:
    from exactquads.io.plot import _picture_format
    from exactquads.paper.experiments import demo

    _picture_format(args.plot)
    with Outputs([args.plot]):
        text = demo(plot=args.plot, seed=args.seed)
    _say(text)
    return 0


def _run_bench(args: argparse.Namespace) -> int:
    from exactquads.paper.experiments import bench

    _say(bench(args.n, iterations=args.iterations, seed=args.seed))
    return 0


def _tiled(points, args: argparse.Namespace) -> bool:
    """Does quadrangulate run tile by tile for these options (the progress bar's word)?"""
    from exactquads.routes import route

    options = {"mis": args.mis, "candidates": args.candidates, "heights": args.heights}
    return route(points, tile_size=args.tile_size, **options) == "tiled"


@contextlib.contextmanager
def _cluster(address: str):
    """The executor of the dask cluster at `address`, closed with the run."""
    try:
        from distributed import Client
    except ImportError:
        raise InputError("--scheduler needs dask: pip install 'exactquads[dask]'") from None
    try:
        client = Client(address, timeout=30)
    except (OSError, TimeoutError) as error:
        raise InputError(f"--scheduler {address}: cannot connect ({error})") from None
    try:
        yield client.get_executor()
    finally:
        client.close()


def _progress_bar(word: str = "liftings"):
    """A minimal stderr progress bar of liftings or tiles (only used on a terminal)."""

    def show(done: int, total: int) -> None:
        width = 30
        filled = width * done // max(total, 1)
        end = "\n" if done >= total else ""
        sys.stderr.write(f"\r{word} [{'#' * filled}{'.' * (width - filled)}] {done}/{total}{end}")
        sys.stderr.flush()

    return show


_COMMANDS = {
    "quadrangulate": _run_quadrangulate,
    "optimum": _run_optimum,
    "pair": _run_pair,
    "certify": _run_certify,
    "intersections": _run_intersections,
    "table1": _run_table1,
    "figures": _run_figures,
    "demo": _run_demo,
    "bench": _run_bench,
}

if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
