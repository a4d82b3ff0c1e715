"""Algorithm QUADs end to end: candidates, intersection graph, independent set.

Examples
--------
>>> from exactquads import quadrangulate
>>> grid = [(x, y) for x in range(4) for y in range(4)]
>>> result = quadrangulate(grid, iterations=5, seed=1, mis="exact")
>>> len(result.quads), result.h, float(result.q), result.rate
(9, 12, 9.0, 100.0)
"""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import Executor, ThreadPoolExecutor
from dataclasses import replace
from typing import Any

import numpy as np

from exactquads import _validate as check
from exactquads import mis as mis_solvers
from exactquads import tiling
from exactquads.errors import InputError
from exactquads.geometry.hull import hull
from exactquads.geometry.points import as_point_set
from exactquads.mis.portfolio import time_budget
from exactquads.optimum import maximum_quadrangulation
from exactquads.pairing import maximum_matching
from exactquads.quads.budget import within_edge_budget
from exactquads.quads.candidates import (
    CandidateSource,
    SourceFunction,
    candidate_quads,
    candidate_source,
)
from exactquads.quads.graph import diagonal_cliques, intersection_graph
from exactquads.quads.lifting import HeightLaw, height_law
from exactquads.quads.metrics import quad_count_bound
from exactquads.quads.quadkeys import row_keys
from exactquads.quads.tetra import Lifting
from exactquads.result import Quadrangulation, certified
from exactquads.seeds import Seed, integer_seed

__all__ = ["MIS_SOLVERS", "check_methods", "quadrangulate"]

#: The solvers ``mis=`` names: the live registry :data:`exactquads.mis.SOLVERS`.
MIS_SOLVERS = mis_solvers.SOLVERS


_MATCHING_MAX_TRIANGLES = 6000  # networkx matching above this is slow (minutes at 2e4)
_LAYERS = (5, 20, 40)  # liftings per exact subproblem, before the full graph
_CLIQUE_SHARE = 0.25  # of the exact solver's time, at most, on the diagonal cliques


def _rows_in(quads: np.ndarray, targets: np.ndarray, n: int) -> np.ndarray:
    """Row of `quads` equal to each row of `targets` (canonical form), -1 if none."""
    if len(targets) == 0 or len(quads) == 0:
        return np.full(len(targets), -1, dtype=np.int64)
    qh, ql = row_keys(quads.astype(np.int64), n)
    th, tl = row_keys(targets.astype(np.int64), n)
    hi, lo = np.concatenate([qh, th]), np.concatenate([ql, tl])
    tag = np.concatenate([np.zeros(len(quads), np.int8), np.ones(len(targets), np.int8)])
    index = np.concatenate([np.arange(len(quads)), np.arange(len(targets))])
    order = np.lexsort((tag, lo, hi))
    hi, lo, tag, index = hi[order], lo[order], tag[order], index[order]
    same = (hi[1:] == hi[:-1]) & (lo[1:] == lo[:-1]) & (tag[:-1] == 0) & (tag[1:] == 1)
    rows = np.full(len(targets), -1, dtype=np.int64)
    hits = np.flatnonzero(same)
    rows[index[hits + 1]] = index[hits]
    return rows


def _pairing_start(found, n: int, graph: mis_solvers.Graph, seed: int | None):
    """The pairing baseline's quads as graph vertices: an independent set (or None).

    A maximum matching of the Delaunay pairs (networkx) when the triangulation is
    small enough, else the min-degree greedy set of the pairs' subgraph (a greedy
    matching: 97.2-97.4% of the maximum at 1e4 points, in well under a second).
    """
    pairing = getattr(found, "pairing", None)
    if pairing is None or len(pairing.pairs) == 0:
        return None
    rows = _rows_in(found.quads, pairing.quads, n)
    if len(pairing.triangles) <= _MATCHING_MAX_TRIANGLES:
        chosen = rows[maximum_matching(pairing.pairs, len(pairing.triangles), seed)]
        return np.unique(chosen[chosen >= 0])
    members = np.unique(rows[rows >= 0])
    return members[mis_solvers.greedy(graph.subgraph(members)).vertices]


def _tetra_start(found, graph: mis_solvers.Graph):
    """The default pipeline's answer on these candidates: greedy over the tetrahedra's
    quads alone (None when the candidates are only those or have none)."""
    tetra = np.flatnonzero(found.first_iteration >= 0)
    if tetra.size in (0, graph.n):
        return None
    return tetra[mis_solvers.greedy(graph.subgraph(tetra)).vertices]


def _layers(found, n: int) -> dict[int, np.ndarray]:
    """Exact subproblems for the solver: liftings k -> the quads of the first k
    liftings plus the pairing's quads, for each k of _LAYERS below the liftings made."""
    first = found.first_iteration
    in_pairing = np.zeros(len(first), dtype=bool)
    pairing = getattr(found, "pairing", None)
    if pairing is not None and len(pairing.quads):
        rows = _rows_in(found.quads, pairing.quads, n)
        in_pairing[rows[rows >= 0]] = True
    iterations = int(first.max()) + 1 if first.size else 0
    return {k: np.flatnonzero((first < k) | in_pairing) for k in _LAYERS if k < iterations}


def check_methods(*, mis: Any, candidates: Any, heights: Any = "uniform") -> CandidateSource:
    """Refuse an unknown solver, candidate source or height law before any work;
    returns the candidate source."""
    if not callable(mis) and mis not in MIS_SOLVERS:
        raise InputError(f"mis must be one of {', '.join(MIS_SOLVERS)}; got {mis!r}")
    if isinstance(heights, str) or callable(heights):
        height_law(heights)
    return candidate_source(candidates)


def quadrangulate(
    points: Any,
    *,
    iterations: int = 100,
    seed: Seed = None,
    mis: str = "greedy",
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
        stands for is reported in ``stats["seed"]`` and reproduces the run.
    mis
        "greedy" (the paper's min-degree heuristic), "local" (iterated local
        search) or "exact" (HiGHS MILP, optimal within `time_limit`).
    candidates
        A name of :data:`exactquads.quads.candidates.SOURCES`: "tetra"
        (projected tetrahedra), "pairing" (unions of adjacent Delaunay
        triangles), "both", "all" (every valid quad: with mis="exact" the
        largest partial quadrangulation there is; small sets only), or one
        added with :func:`~exactquads.quads.candidates.register_source`; or
        a callable ``source(ps, lifting)``
        (:data:`~exactquads.quads.candidates.SourceFunction`).
    executor
        Optional :class:`concurrent.futures.Executor` for the liftings (and, when
        given, the graph's crossing rule runs in a thread of its own); the
        result is identical to the serial run for the same seed.
    height_scale
        The height law's scale is height_scale times the closest-pair
        distance c (the paper's Fig. 9 compares 0.25 to 4).
    heights
        The height law: "uniform" (the paper's, in (0, height_scale c)), a
        name added with :func:`~exactquads.quads.lifting.register_height_law`
        or a callable ``law(xy, c, rng)``
        (:data:`~exactquads.quads.lifting.HeightLaw`); or the heights
        themselves, one array per lifting (then `iterations` must match).
    time_limit
        Seconds of the "local" (default 10) or "exact" (default 60) solver.
    duplicates
        "merge" (equal points count once) or "error" (they raise InputError).
    progress
        Called as ``progress(done, K)`` after each lifting (each tile when tiled).
    tile_size
        Tiled QUADs (:mod:`exactquads.tiling`, greedy MIS; the executor, a dask
        ``Client`` too, then runs tiles): None tiles with greedy above
        :data:`~exactquads.tiling.AUTO_TILE_POINTS` points, 0 never tiles, else
        the own points per tile. Points in convex position get the optimal fan
        (:mod:`exactquads.convex`) whatever the options.

    Returns
    -------
    Quadrangulation
        The certified quads (rows of input indices, counter-clockwise), the
        hull size ``h`` and ``stats``: the solver, its status and bound, the
        candidate source's name, iterations, seed, per-lifting statistics and
        timings.

    Raises
    ------
    InputError
        Fewer than 4 distinct points, or an unknown or malformed option.
    """
    iterations = check.integer(iterations, "iterations", low=0, high=check.MAX_ITERATIONS)
    time_limit = check.seconds(time_limit)  # seeds are checked by exactquads.seeds
    source = check_methods(mis=mis, candidates=candidates, heights=heights)
    seed = integer_seed(seed)
    timings: dict[str, float] = {}
    clock = time.perf_counter()
    points = as_point_set(points, duplicates=duplicates).require(4)
    vertices, boundary = hull(points)
    h, collinear = len(boundary), len(vertices) < 3
    timings["input"] = time.perf_counter() - clock
    if mis == "exact" and source.name == "all":
        # over every valid quad: the proof of exactquads.optimum, started from the
        # default pipeline, so never fewer quads than it
        budget = 60.0 if time_limit is None else time_limit
        return maximum_quadrangulation(points, time_limit=budget, seed=seed)
    tiles = tiling.auto_tile_size(
        points.n, tile_size, mis=mis, candidates=candidates, heights=heights
    )
    if tiles is not None or len(vertices) == points.n:
        return tiling.tiled_quadrangulate(
            points, tile_size=tiles or points.n, iterations=iterations, seed=seed, mis=mis,
            candidates=candidates, executor=executor, height_scale=height_scale, progress=progress,
        )  # fmt: skip

    lifting = Lifting(
        iterations=iterations,
        seed=seed,
        height_scale=height_scale,
        heights=heights,
        executor=executor,
        progress=progress,
    )
    work = points.distinct_view  # the quads functions on distinct-point indices
    found = candidate_quads(work, candidates=source.function, lifting=lifting)
    timings.update(found.timings)
    rows, capped = within_edge_budget(work, found.quads, found.first_iteration, seed)
    if rows is not None:  # rows stay lexicographically sorted
        found = replace(found, quads=found.quads[rows], first_iteration=found.first_iteration[rows])

    clock = time.perf_counter()
    if executor is None:
        graph = intersection_graph(work, found.quads)
    else:
        # The crossing rule in a thread beside the shared-vertex rule (numpy releases
        # the GIL); through a process pool its keys would be pickled back (slower).
        with ThreadPoolExecutor(1) as threads:
            graph = intersection_graph(work, found.quads, executor=threads)
    timings["graph"] = time.perf_counter() - clock

    clock = time.perf_counter()
    ceiling = quad_count_bound(points.n, h, collinear=collinear)
    # "exact"'s limit is wall clock for the whole call, so its cliques get a share
    # of it; "local" counts building them as setup (mis.portfolio)
    clique_deadline = None
    if mis == "exact":
        clique_deadline = clock + _CLIQUE_SHARE * time_budget(mis, time_limit)
    chosen = mis_solvers.solve(
        graph,
        mis,
        starts=lambda: {
            "pairing": _pairing_start(found, points.n, graph, seed),
            "tetra": _tetra_start(found, graph),
        },
        cliques=lambda: diagonal_cliques(work, found.quads, graph, deadline=clique_deadline),
        layers=lambda: _layers(found, points.n),
        time_limit=time_limit,
        upper_bound=ceiling,
        seed=seed,
    )
    timings["mis"] = time.perf_counter() - clock

    quads = points.original[found.quads[chosen.vertices]]
    quads = quads[np.lexsort(quads.T[::-1])] if len(quads) else quads.reshape(0, 4)
    # The counting bound holds for every partial quadrangulation of the points; a
    # solver's smaller bound only for the sets of these candidates.
    scope = "points" if chosen.bound == ceiling else "candidates"
    proof = {}
    if mis == "exact":  # what an "optimal" rests on (see exactquads.mis.lns)
        proven = chosen.status == "optimal"
        basis = (chosen.log.get("lns") or {}).get("proof") or "exact-dual-bound"
        proof["proven_by"] = ("counting-bound" if scope == "points" else basis) if proven else None
    result = Quadrangulation(
        points=points,
        quads=quads,
        method="quads",
        h=h,
        collinear=collinear,
        status=chosen.status,
        bound=chosen.bound,
        bound_scope=scope,
        seed=seed,
        stats={
            "mis": chosen.solver,
            "mis_status": chosen.status,
            "mis_bound": chosen.bound,
            "candidates": source.name,
            "iterations": iterations,
            "seed": seed,
            "valid_quads": len(found.quads),
            "graph_edges": graph.m,
            **({"edge_budget": capped} if capped else {}),
            **proof,
            "mis_detail": chosen.log,
            "per_iteration": found.per_iteration,
            "timings": timings,
        },
    )
    return certified(result)
