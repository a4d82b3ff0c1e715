"""Command-line interface: ``exactquads SUBCOMMAND ...``.

Only this module turns exceptions into exit codes: an :class:`ExactQuadsError`
(bad input, failed certification) prints one line on stderr and exits with
status 2; so does a usage error.  Output files are written atomically.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from exactquads import __version__
from exactquads.errors import ExactQuadsError, InputError

__all__ = ["main"]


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
        type=int,
        default=100,
        metavar="K",
        help="liftings with independent random heights (default 100)",
    )
    quadrangulate.add_argument(
        "--mis",
        choices=("greedy", "local", "exact"),
        default="greedy",
        help="independent-set solver (default greedy)",
    )
    quadrangulate.add_argument(
        "--candidates",
        choices=("tetra", "pairing", "both", "all"),
        default="tetra",
        help="candidate quads (default tetra; all = every valid quad, small sets only)",
    )
    quadrangulate.add_argument(
        "--time-limit",
        type=float,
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
    quadrangulate.add_argument("--quiet", "-q", action="store_true", help="no progress bar")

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
    table1.add_argument("--runs", type=int, default=5, help="runs per family (median by rate)")
    table1.add_argument("--random-sets", type=int, default=10, help="Random sets averaged")
    table1.add_argument("--iterations", type=int, default=100, help="liftings per run")
    table1.add_argument("--seed", type=int, default=0)
    table1.add_argument(
        "--improved", action="store_true", help="add the --mis local and --candidates both columns"
    )
    table1.add_argument(
        "--local-time", type=float, default=30.0, metavar="SECONDS", help="budget of --improved"
    )
    table1.add_argument(
        "--exact", action="store_true", help="add a --mis exact --candidates both column"
    )
    table1.add_argument(
        "--exact-time", type=float, default=60.0, metavar="SECONDS", help="budget of --exact"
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
    figures.add_argument("--seed", type=int, default=0)
    figures.add_argument("--quick", action="store_true", help="fewer runs, smaller sets")

    demo = add("demo", "QUADs vs pairing on an embedded point set, certified, with a picture")
    demo.add_argument("--plot", type=Path, default=Path("exactquads-demo.png"), metavar="FILE")
    demo.add_argument("--seed", type=int, default=1)

    bench = add("bench", "time every stage of QUADs on uniform random points")
    bench.add_argument("--n", type=int, nargs="+", default=[1000, 10000])
    bench.add_argument("--iterations", type=int, default=10)
    bench.add_argument("--seed", type=int, default=0)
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
    command.add_argument("--seed", type=int, default=None)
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
    """Run the CLI; returns the exit status (0 ok, 1 certificate failed, 2 error)."""
    try:
        args = _build_parser().parse_args(argv)
        return _COMMANDS[args.command](args)
    except ExactQuadsError as error:
        print(f"exactquads: error: {_one_line(error)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("exactquads: interrupted", file=sys.stderr)
        return 130


def _one_line(error: Exception) -> str:
    return " ".join(str(error).split())


# ----------------------------------------------------------------------- commands


#: ``--workers auto`` uses one process per usable CPU from this many
#: point-liftings (n x K) on, one below: under it process start-up and
#: pickling eat the gain (measured in docs/cli.md).
AUTO_WORKERS_FROM = 30_000


def _workers(text: str) -> int | None:
    """argparse type of ``--workers``: a count of at least 1, or None for auto."""
    if text == "auto":
        return None
    try:
        count = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number or auto, got {text!r}") from None
    if count < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {count}")
    return count


def _auto_workers(n: int, iterations: int, candidates: str) -> int:
    """How many processes ``--workers auto`` runs the liftings in."""
    if candidates not in ("tetra", "both") or n * iterations < AUTO_WORKERS_FROM:
        return 1
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cpus = os.cpu_count() or 1
    return max(1, min(cpus, iterations))


def _check_output_suffixes(args: argparse.Namespace) -> None:
    """Refuse unknown picture or mesh formats before any work is done."""
    if args.plot is not None:
        from exactquads.io.plot import _picture_format

        _picture_format(args.plot)
    if args.mesh is not None:
        from exactquads.mesh import _format_of

        _format_of(args.mesh)


def _run_quadrangulate(args: argparse.Namespace) -> int:
    from exactquads.geometry.points import as_point_set
    from exactquads.pipeline import quadrangulate

    _check_output_suffixes(args)
    progress = None if args.quiet or args.json or not sys.stderr.isatty() else _progress_bar()
    duplicates = "error" if args.strict_duplicates else "merge"
    clock = time.perf_counter()
    points = as_point_set(args.points, duplicates=duplicates)
    seconds_read = time.perf_counter() - clock
    workers = args.workers
    if workers is None:
        workers = _auto_workers(points.n, args.iterations, args.candidates)
    if workers > 1:
        from concurrent.futures import ProcessPoolExecutor

        pool = ProcessPoolExecutor(workers)
    else:
        pool = contextlib.nullcontext()
    with pool as executor:
        result = quadrangulate(
            points,
            iterations=args.iterations,
            seed=args.seed,
            mis=args.mis,
            candidates=args.candidates,
            time_limit=args.time_limit,
            duplicates=duplicates,
            progress=progress,
            executor=executor,
        )
    result.stats["workers"] = workers
    result.stats["timings"]["read"] = seconds_read
    return _finish(result, args)


def _run_pair(args: argparse.Namespace) -> int:
    from exactquads.pairing import pair_triangles

    _check_output_suffixes(args)
    result = pair_triangles(
        args.points,
        method=args.method,
        seed=args.seed,
        duplicates="error" if args.strict_duplicates else "merge",
    )
    return _finish(result, args)


def _finish(result, args: argparse.Namespace) -> int:
    """Write the outputs a result command asked for, then print its summary."""
    from exactquads.io.quadfile import write_quads

    summary = result.to_json()
    mesh = None
    if args.mesh is not None:
        from exactquads.mesh import complete_mesh, write_mesh

        mesh = complete_mesh(result.points, result.quads)
        write_mesh(args.mesh, mesh)
        summary["mesh"] = {
            "file": str(args.mesh),
            "quads": len(mesh.quads),
            "added_quads": mesh.added_quads,
            "triangles": len(mesh.triangles),
        }
    if args.plot is not None:
        from exactquads.io.plot import plot_result

        plot_result(result if mesh is None else mesh, args.plot)
    if args.output is not None:
        write_quads(args.output, result.quads)
    if args.json:
        print(json.dumps(summary, sort_keys=True))
    else:
        print(result.summary())
        if mesh is not None:
            print(
                f"mesh: {len(mesh.quads)} quads ({mesh.added_quads} added by pairing "
                f"leftover triangles), {len(mesh.triangles)} triangles -> {args.mesh}"
            )
    return 0


def _run_certify(args: argparse.Namespace) -> int:
    from exactquads.certificate import certify
    from exactquads.geometry.points import as_point_set
    from exactquads.io.quadfile import read_quads

    points = as_point_set(args.points)
    report = certify(points, read_quads(args.quads))
    print(json.dumps(report.to_json(), sort_keys=True) if args.json else report.summary())
    return 0 if report.valid else 1


def _run_intersections(args: argparse.Namespace) -> int:
    from exactquads.io.segmentfile import run_cli

    sys.stdout.write(run_cli(args.segments, as_json=args.json))
    return 0


def _run_table1(args: argparse.Namespace) -> int:
    from exactquads.paper.experiments import format_table1, table1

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

        write_text_atomic(args.json_out, json.dumps(rows, indent=2, sort_keys=True) + "\n")
    print(format_table1(rows))
    return 0


def _run_figures(args: argparse.Namespace) -> int:
    from exactquads.paper.experiments import figures

    for path in figures(args.out, seed=args.seed, quick=args.quick):
        print(path)
    return 0


def _run_demo(args: argparse.Namespace) -> int:
    from exactquads.paper.experiments import demo

    print(demo(plot=args.plot, seed=args.seed))
    return 0


def _run_bench(args: argparse.Namespace) -> int:
    from exactquads.paper.experiments import bench

    print(bench(args.n, iterations=args.iterations, seed=args.seed))
    return 0


def _progress_bar():
    """A minimal stderr progress bar for iterations (only used on a terminal)."""

    def show(done: int, total: int) -> None:
        width = 30
        filled = width * done // max(total, 1)
        end = "\n" if done >= total else ""
        sys.stderr.write(f"\rliftings [{'#' * filled}{'.' * (width - filled)}] {done}/{total}{end}")
        sys.stderr.flush()

    return show


_COMMANDS = {
    "quadrangulate": _run_quadrangulate,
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
