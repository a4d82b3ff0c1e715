"""The commands: each reads its arguments, runs the library and writes the
outputs it was asked for (all or none, checked before any work), then prints
its summary.  :data:`COMMANDS` maps a command's name to its function."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

from exactquads.cli import executors
from exactquads.cli.stdout import say
from exactquads.errors import InputError
from exactquads.io.files import Outputs

__all__ = ["COMMANDS"]


def _outputs(args: argparse.Namespace, *extra: Path | None) -> Outputs:
    """The outputs of a result command (and `extra` files of its own), checked
    (formats, paths) before any work."""
    if args.plot is not None:
        from exactquads.io.plot import _picture_format

        _picture_format(args.plot)
    if args.mesh is not None:
        from exactquads.io.meshfile import mesh_format

        mesh_format(args.mesh)
    return Outputs([args.output, args.plot, args.mesh, *extra], inputs=[args.points])


def _run_quadrangulate(args: argparse.Namespace) -> int:
    from exactquads.pipeline import check_methods
    from exactquads.quads.capped_writes import allow_capped_writes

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
    if args.scheduler is not None:
        executors.scheduler_address(args.scheduler)  # a bad address is refused before any work
    duplicates = "error" if args.strict_duplicates else "merge"
    clock = time.perf_counter()
    points = as_point_set(args.points, duplicates=duplicates)
    seconds_read = time.perf_counter() - clock
    tiled = _tiled(points, args)
    show = not (args.quiet or args.json or not sys.stderr.isatty())
    progress = _progress_bar("tiles" if tiled else "liftings") if show else None
    workers = args.workers
    if workers is None:
        workers = (
            1
            if args.scheduler
            else executors.auto_workers(points.n, args.iterations, args.candidates)
        )
    pool = executors.cluster(args.scheduler) if args.scheduler else executors.worker_pool(workers)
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
    result = dataclasses.replace(result, stats=stats)
    return _finish(result, args, outputs)


def _run_optimum(args: argparse.Namespace) -> int:
    from exactquads.geometry.points import as_point_set
    from exactquads.optimum import maximum_quadrangulation

    outputs = _outputs(args, args.certificate)
    duplicates = "error" if args.strict_duplicates else "merge"
    points = as_point_set(args.points, duplicates=duplicates)
    wanted = args.certificate is not None
    result = maximum_quadrangulation(
        points, time_limit=args.time_limit, seed=args.seed, certificate=wanted
    )
    certificate = result.stats.certificate  # to its file, not into the summary
    result = result.with_stats(certificate=None)

    def write_certificate() -> None:
        from exactquads.io.files import write_text_atomic

        write_text_atomic(args.certificate, json.dumps(certificate) + "\n")

    return _finish(result, args, outputs, also=write_certificate if wanted else None)


def _run_pair(args: argparse.Namespace) -> int:
    from exactquads.pairing import pair_triangles

    outputs = _outputs(args)
    result = pair_triangles(
        args.points,
        mis=args.mis,
        seed=args.seed,
        duplicates="error" if args.strict_duplicates else "merge",
    )
    return _finish(result, args, outputs)


def _finish(result, args: argparse.Namespace, outputs: Outputs, also=None) -> int:
    """Write the outputs a result command asked for (all or none; `also`
    writes further ones), then print its summary."""
    from exactquads.io.quadfile import write_quads

    summary = result.to_json()
    mesh = None
    with outputs:
        if also is not None:
            also()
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
        say(json.dumps(summary, sort_keys=True))
    else:
        say(result.summary())
        if mesh is not None:
            say(f"{mesh.summary()} -> {args.mesh}")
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
    if args.bound_certificate is None:
        say(json.dumps(report.to_json(), sort_keys=True) if args.json else report.summary())
        return 0 if report.valid else 1
    from exactquads.bound_certificate import check_bound_certificate

    check = check_bound_certificate(points, args.bound_certificate)
    optimal = report.valid and check.valid and check.bound == report.quads
    if args.json:
        found = {**report.to_json(), "bound_certificate": {**vars(check), "optimal": optimal}}
        say(json.dumps(found, sort_keys=True))
    else:
        verdict = f"; optimal: {report.quads} quads" if optimal else ""
        say(f"{report.summary()}\nbound certificate: {check.message}{verdict}")
    return 0 if report.valid and check.valid else 1


def _run_intersections(args: argparse.Namespace) -> int:
    from exactquads.io.segmentfile import run_cli

    say(run_cli(args.segments, as_json=args.json), end="")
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
        optimum=args.optimum,
        optimum_time=args.optimum_time,
        families=args.families,
    )
    if args.json_out is not None:
        from exactquads.io.files import write_text_atomic

        with outputs:
            write_text_atomic(args.json_out, json.dumps(rows, indent=2, sort_keys=True) + "\n")
    say(format_table1(rows))
    return 0


def _run_figures(args: argparse.Namespace) -> int:
    from exactquads.paper.experiments import figures

    with Outputs():  # every figure file, or none
        paths = figures(args.out, seed=args.seed, quick=args.quick)
    for path in paths:
        say(str(path))
    return 0


def _run_demo(args: argparse.Namespace) -> int:
    from exactquads.io.plot import _picture_format
    from exactquads.paper.experiments import demo

    _picture_format(args.plot)
    with Outputs([args.plot]):
        text = demo(plot=args.plot, seed=args.seed)
    say(text)
    return 0


def _run_bench(args: argparse.Namespace) -> int:
    from exactquads.paper.experiments import bench

    say(bench(args.n, iterations=args.iterations, seed=args.seed))
    return 0


def _tiled(points, args: argparse.Namespace) -> bool:
    """Does quadrangulate run tile by tile for these options (the progress bar's word)?"""
    from exactquads.routes import route

    options = {"mis": args.mis, "candidates": args.candidates, "heights": args.heights}
    return route(points, tile_size=args.tile_size, **options) == "tiled"


def _progress_bar(word: str = "liftings"):
    """A minimal stderr progress bar of liftings or tiles, then of the improvement
    stage's windows with the quads gained (only used on a terminal)."""

    def show(done: int, total: int, gained: int | None = None) -> None:
        width = 30
        filled = width * done // max(total, 1)
        end = "\n" if done >= total else ""
        label, tail = (word, "") if gained is None else ("windows", f" +{gained} quads")
        bar = f"[{'#' * filled}{'.' * (width - filled)}]"
        sys.stderr.write(f"\r{label} {bar} {done}/{total}{tail}{end}")
        sys.stderr.flush()

    return show


COMMANDS = {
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
