"""The front door: one :func:`quadrangulate` that picks the method for the options.

The methods live below this module and never call back up; this is the only
place that chooses among them, in this order:

1. ``"fan"``: every point a strict hull vertex. The fan of floor(q) quads is
   optimal (:mod:`exactquads.convex`), whatever the other options.
2. ``"optimum"``: ``candidates="all"`` with a solver whose registry record
   proves its answer (``mis="exact"``): the proof over every valid quad,
   :func:`exactquads.optimum.maximum_quadrangulation`, with the liftings,
   seed, heights, executor and progress passed on to its heuristic start.
3. ``"tiled"``: ``tile_size`` given (not 0), or more than
   :data:`~exactquads.tiling.AUTO_TILE_POINTS` points when the solver,
   the candidate source and the height law all run in tiles:
   :func:`exactquads.tiling.tiled_quadrangulate`.
4. ``"untiled"``: QUADs on the whole set, :func:`exactquads.pipeline.untiled_quadrangulate`.

Every option reaches the chosen method, or is refused with an
:class:`~exactquads.errors.InputError` that names it (``tile_size`` for the
optimum, which is not tiled).

Examples
--------
>>> from exactquads.geometry.points import as_point_set
>>> grid = as_point_set([(x, y) for x in range(4) for y in range(4)])
>>> route(grid, mis="greedy", candidates="tetra"), route(grid, tile_size=8)
('untiled', 'tiled')
>>> square = as_point_set([(0, 0), (2, 0), (3, 2), (1, 3)])
>>> route(square), route(grid, mis="exact", candidates="all")
('fan', 'optimum')
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Executor
from typing import Any, Literal

from exactquads import _validate as check
from exactquads import tiling
from exactquads.convex import convex_fan
from exactquads.errors import InputError
from exactquads.geometry.points import PointSet, as_point_set
from exactquads.geometry.predicates import caller_rows
from exactquads.mis import solver_record
from exactquads.optimum import maximum_quadrangulation
from exactquads.pipeline import check_methods, untiled_quadrangulate
from exactquads.plugins import as_executor
from exactquads.quads.candidates import SourceFunction, candidate_source
from exactquads.quads.lifting import HeightLaw
from exactquads.quads.metrics import hull_summary
from exactquads.records import Stats
from exactquads.result import Quadrangulation, certified
from exactquads.seeds import Seed, integer_seed

__all__ = ["Route", "quadrangulate", "route"]

#: The methods the front door chooses among.
Route = Literal["fan", "optimum", "tiled", "untiled"]


def route(
    points: PointSet,
    *,
    mis: Any = "greedy",
    candidates: Any = "tetra",
    heights: Any = "uniform",
    tile_size: int | None = None,
) -> Route:
    """The method :func:`quadrangulate` runs for these points and options."""
    if hull_summary(points).convex:
        return "fan"
    if candidate_source(candidates).name == "all" and solver_record(mis).proves:
        return "optimum"
    if tiling.auto_tile_size(points.n, tile_size, mis=mis, candidates=candidates, heights=heights):
        return "tiled"
    return "untiled"


def quadrangulate(
    points: Any,
    *,
    iterations: int = 100,
    seed: Seed = None,
    mis: str | Callable = "greedy",
    candidates: str | SourceFunction = "tetra",
    executor: Executor | None = None,
    height_scale: float = 1.0,
    heights: str | HeightLaw | Any = "uniform",
    time_limit: float | None = None,
    duplicates: str = "merge",
    progress: Callable[[int, int], None] | None = None,
    tile_size: int | None = None,
) -> Quadrangulation:
    """Compute a large certified partial convex quadrangulation with QUADs.

    Parameters
    ----------
    points
        Anything :func:`exactquads.geometry.points.as_point_set` accepts (sequences of
        exact numbers, arrays, a file path).
    iterations
        Number K of liftings, each with independent heights (sources that do
        not lift ignore it).
    seed
        Seed of every random choice: None (fresh entropy), an int, a numpy
        Generator or SeedSequence (:mod:`exactquads.seeds`); the int it
        stands for is reported in ``stats.seed`` and reproduces the run.
    mis
        A name of :data:`exactquads.mis.SOLVERS`: "greedy" (the paper's
        min-degree heuristic), "local" (iterated local search) or "exact"
        (HiGHS, optimal within `time_limit`); or a solver function. Where the
        whole graph does not fit ("local"/"exact" tiled, or on more than
        :data:`exactquads.improve.WHOLE_GRAPH_MAX` candidates) the greedy
        answer is improved window by window instead (:mod:`exactquads.improve`,
        ``stats.improve``).
    candidates
        A name of :data:`exactquads.quads.candidates.SOURCES`: "tetra"
        (projected tetrahedra), "pairing" (unions of adjacent Delaunay
        triangles), "both", "all" (every valid quad: with mis="exact" the
        largest partial quadrangulation there is, proven; small sets only), or
        one added with :func:`~exactquads.quads.candidates.register_source`;
        or a callable ``source(ps, lifting)``.
    executor
        Optional :class:`concurrent.futures.Executor` (a dask ``Client`` too)
        for the liftings, or the tiles when tiled; the result is identical
        to the serial run for the same seed.
    height_scale
        The height law's scale is height_scale times the closest-pair
        distance c (the paper's Fig. 9 compares 0.25 to 4).
    heights
        The height law: "uniform" (the paper's, in (0, height_scale c)), a
        name added with :func:`~exactquads.quads.lifting.register_height_law`
        or a callable ``law(xy, c, rng)``; or the heights themselves, one
        array per lifting (then `iterations` must match; not in tiles).
    time_limit
        Wall-clock seconds for the whole call; None: the method's default
        budget (its solver record's: none for "greedy", 10 s for "local",
        60 s for "exact" and the optimum; by windows: their passes, no wall
        limit). A tiled run stops improving its seams and windows at the
        limit (the tiles themselves always run).
    duplicates
        "merge" (equal points count once) or "error" (they raise InputError).
    progress
        Called as ``progress(done, K)`` after each lifting (each tile when tiled).
    tile_size
        None tiles above :data:`~exactquads.tiling.AUTO_TILE_POINTS` points
        when everything asked runs in tiles, 0 never tiles, else the own
        points per tile (:mod:`exactquads.tiling`).

    Returns
    -------
    Quadrangulation
        The certified quads (rows of input indices, counter-clockwise), the
        hull size ``h`` and :class:`~exactquads.records.Stats`.

    Raises
    ------
    InputError
        Fewer than 4 distinct points, an unknown or malformed option, or an
        option the chosen method cannot honour (named).
    """
    iterations = check.integer(iterations, "iterations", low=0, high=check.MAX_ITERATIONS)
    time_limit = check.seconds(time_limit)
    source = check_methods(mis=mis, candidates=candidates, heights=heights)
    seed = integer_seed(seed)
    ps = as_point_set(points, duplicates=duplicates).require(4)
    lifting = {
        "iterations": iterations,
        "seed": seed,
        "executor": as_executor(executor),  # a bad one is refused before any work
        "height_scale": height_scale,
        "heights": heights,
        "progress": progress,
    }
    method = route(ps, mis=mis, candidates=candidates, heights=heights, tile_size=tile_size)
    if method == "fan":
        return _fan(ps, mis=mis, candidates=source.name, iterations=iterations, seed=seed)
    if method == "optimum":
        if tile_size:
            raise InputError(
                f"tile_size={tile_size!r}: the optimum over every valid quad is not tiled"
            )
        return maximum_quadrangulation(ps, time_limit=time_limit, **lifting)
    solver = {"mis": mis, "candidates": candidates, "time_limit": time_limit}
    if method == "tiled":
        size = tiling.auto_tile_size(
            ps.n, tile_size, mis=mis, candidates=source.name, heights=heights
        )
        return tiling.tiled_quadrangulate(ps, tile_size=size, **lifting, **solver)
    return untiled_quadrangulate(ps, **lifting, **solver)


def _fan(ps: PointSet, *, mis: Any, candidates: str, iterations: int, seed: int) -> Quadrangulation:
    """The optimal fan of points in strictly convex position, certified."""
    summary = hull_summary(ps)
    quads = caller_rows(ps, convex_fan(ps, summary.vertices))
    result = Quadrangulation(
        points=ps,
        quads=quads,
        method="quads",
        h=summary.h,
        collinear=summary.collinear,
        status="optimal",
        bound=summary.ceiling,
        bound_scope="points",
        seed=seed,
        stats=Stats(
            mis=solver_record(mis).name,
            mis_status="optimal",
            mis_bound=summary.ceiling,
            proven_by="counting-bound",
            candidates=candidates,
            iterations=iterations,
            seed=seed,
            valid_quads=0,
            graph_edges=0,
            per_iteration=(),
            shortcut="convex position",
            timings={},
        ),
    )
    return certified(result)
