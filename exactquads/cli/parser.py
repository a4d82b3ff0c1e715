"""The command line's arguments: the parser of every command, and the argparse
types that check a value with the library's own checks (one-line usage errors)."""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path
from typing import Any

from exactquads import __version__
from exactquads import _validate as check
from exactquads.cli.executors import AUTO_WORKERS_FROM
from exactquads.errors import InputError

__all__ = ["build_parser"]


class _Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors (exit status 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise InputError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``exactquads COMMAND ...``, every command's options checked."""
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
    _add_quadrangulate_options(quadrangulate)

    optimum = add("optimum", "the largest partial convex quadrangulation there is, with its proof")
    _add_result_options(optimum)
    optimum.add_argument(
        "--time-limit",
        type=_SECONDS,
        default=60.0,
        metavar="SECONDS",
        help="wall-clock budget of the whole proof (default 60)",
    )
    optimum.add_argument(
        "--certificate",
        type=Path,
        metavar="FILE",
        help="write the bound's certificate (JSON: rational duals per segment; docs/cli.md)",
    )

    pair = add("pair", "baseline: maximum matching of adjacent Delaunay triangles")
    _add_result_options(pair)
    pair.add_argument(
        "--mis",
        "--method",
        dest="mis",
        choices=("matching", "exact"),
        default="matching",
        help="networkx maximum matching (default) or exact MIS (--method: the old name)",
    )

    certify = add("certify", "check any partial convex quadrangulation exactly")
    certify.add_argument("points", type=Path, metavar="POINTS")
    certify.add_argument(
        "quads", type=Path, metavar="QUADS", help="text file, 4 zero-based point indices a line"
    )
    certify.add_argument("--json", action="store_true", help="print the report as JSON")
    certify.add_argument(
        "--bound-certificate",
        type=Path,
        metavar="FILE",
        help="also check that no partial convex quadrangulation has more quads than this "
        "certificate (of exactquads optimum --certificate) proves; no solver needed",
    )

    intersections = add("intersections", "exact Bentley-Ottmann: all intersecting segment pairs")
    intersections.add_argument(
        "segments", type=Path, metavar="SEGMENTS", help="text file, 'x1 y1 x2 y2' a line"
    )
    intersections.add_argument("--json", action="store_true", help="print JSON")

    table1 = add("table1", "reproduce the paper's Table 1 (and this library's improvements)")
    _add_table1_options(table1)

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


def _add_quadrangulate_options(command: argparse.ArgumentParser) -> None:
    """The options of ``quadrangulate`` beside the result options."""
    command.add_argument(
        "--iterations",
        "-k",
        type=_count("iterations", 0),
        default=100,
        metavar="K",
        help="liftings with independent random heights (default 100)",
    )
    command.add_argument(
        "--mis",
        type=_plugin,
        default="greedy",
        metavar="SOLVER",
        help="independent-set solver: greedy (default), local, exact, or module:function "
        "(a solver of exactquads.mis.register_solver's form)",
    )
    command.add_argument(
        "--candidates",
        type=_plugin,
        default="tetra",
        metavar="SOURCE",
        help="candidate quads: tetra (default), pairing, both, all (every valid quad, small "
        "sets only), or module:function (a source of candidates.register_source's form)",
    )
    command.add_argument(
        "--heights",
        type=_plugin,
        default="uniform",
        metavar="LAW",
        help="height law of the liftings: uniform (default, the paper's), multiscale, "
        "scarce, uncovered (docs/heights.md) or module:function (a law of "
        "lifting.register_height_law's form)",
    )
    command.add_argument(
        "--time-limit",
        type=_SECONDS,
        default=None,
        metavar="SECONDS",
        help="budget of the local or exact solver",
    )
    command.add_argument(
        "--workers",
        type=_workers,
        default=None,
        metavar="N|auto",
        help="run the liftings in N processes (same result as 1); default auto: "
        f"one per usable CPU from {AUTO_WORKERS_FROM:,} point-liftings (n x K) on, else 1",
    )
    command.add_argument(
        "--tile-size",
        type=_count("tile-size", 0, 10**12),
        default=None,
        metavar="N",
        help="tiled QUADs with N own points a tile (0: never tile); default: tiles of "
        "10,000 above 50,000 points with --mis greedy (docs/scaling.md)",
    )
    command.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run the tiles (or liftings) on the dask cluster at ADDRESS (extra: dask)",
    )
    command.add_argument("--quiet", "-q", action="store_true", help="no progress bar")


def _add_table1_options(command: argparse.ArgumentParser) -> None:
    """The options of ``table1``."""
    command.add_argument(
        "--runs", type=_count("runs"), default=5, help="runs per family (median by rate)"
    )
    command.add_argument(
        "--random-sets", type=_count("random_sets"), default=10, help="Random sets averaged"
    )
    command.add_argument(
        "--iterations", type=_count("iterations"), default=100, help="liftings per run"
    )
    command.add_argument("--seed", type=_SEED, default=0)
    command.add_argument(
        "--improved", action="store_true", help="add the --mis local and --candidates both columns"
    )
    command.add_argument(
        "--local-time", type=_SECONDS, default=30.0, metavar="SECONDS", help="budget of --improved"
    )
    command.add_argument(
        "--exact", action="store_true", help="add a --mis exact --candidates both column"
    )
    command.add_argument(
        "--exact-time", type=_SECONDS, default=60.0, metavar="SECONDS", help="budget of --exact"
    )
    command.add_argument(
        "--optimum",
        action="store_true",
        help="add the proven optimum over all valid quads (or best and bound) and each gap",
    )
    command.add_argument(
        "--optimum-time", type=_SECONDS, default=600.0, metavar="SECONDS",
        help="budget of --optimum per set",
    )  # fmt: skip
    command.add_argument(
        "--families", nargs="+", default=None, metavar="NAME", help="only these families"
    )
    command.add_argument(
        "--json-out",
        "-o",
        type=Path,
        default=None,
        metavar="FILE",
        help="also save the numbers as JSON",
    )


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
    except Exception as error:  # a module may raise anything while it is imported
        reason = " ".join(f"{type(error).__name__}: {error}".split())
        raise argparse.ArgumentTypeError(f"cannot load {text!r}: {reason}") from None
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
