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
from concurrent.futures import Executor
from typing import Any

import numpy as np

from exactquads import mis as mis_solvers
from exactquads.candidates import candidate_quads
from exactquads.certify import hull
from exactquads.errors import CertificationError, InputError
from exactquads.graph import diagonal_cliques, intersection_graph
from exactquads.points import as_point_set
from exactquads.result import Quadrangulation

__all__ = ["MIS_SOLVERS", "quadrangulate", "solve_mis"]

MIS_SOLVERS = ("greedy", "local", "exact")


def solve_mis(graph, *, mis: str, seed: int | None, time_limit: float | None, cliques=None):
    """Run the named independent-set solver on a quad graph."""
    if mis == "greedy":
        return mis_solvers.greedy(graph)
    if mis == "local":
        return mis_solvers.local_search(
            graph, time_limit=10.0 if time_limit is None else time_limit, seed=seed
        )
    if mis == "exact":
        return mis_solvers.exact(
            graph, time_limit=60.0 if time_limit is None else time_limit, cliques=cliques
        )
    raise InputError(f"mis must be one of {', '.join(MIS_SOLVERS)}; got {mis!r}")


def quadrangulate(
    points: Any,
    *,
    iterations: int = 100,
    seed: int | None = None,
    mis: str = "greedy",
    candidates: str = "tetra",
    executor: Executor | None = None,
    height_scale: float = 1.0,
    time_limit: float | None = None,
    duplicates: str = "merge",
    progress: Callable[[int, int], None] | None = None,
) -> Quadrangulation:
    """Compute a large certified partial convex quadrangulation with QUADs.

    Parameters
    ----------
    points
        Anything :func:`exactquads.points.as_point_set` accepts (sequences of
        exact numbers, arrays, a file path).
    iterations
        Number K of liftings with independent random heights in (0, c).
    seed
        Seed of every random choice; None draws one (reported in ``stats``).
    mis
        "greedy" (the paper's min-degree heuristic), "local" (iterated local
        search) or "exact" (HiGHS MILP, optimal within `time_limit`).
    candidates
        "tetra" (projected tetrahedra), "pairing" (unions of adjacent
        Delaunay triangles) or "both".
    executor
        Optional :class:`concurrent.futures.Executor` for the liftings; the
        result is identical to the serial run for the same seed.
    """
    if mis not in MIS_SOLVERS:
        raise InputError(f"mis must be one of {', '.join(MIS_SOLVERS)}; got {mis!r}")
    if iterations < 1 and candidates != "pairing":
        raise InputError(f"iterations must be at least 1, got {iterations}")
    if seed is None:
        seed = int(np.random.SeedSequence().entropy % 2**63)
    timings: dict[str, float] = {}
    clock = time.perf_counter()
    points = as_point_set(points, duplicates=duplicates).require(4)
    vertices, boundary = hull(points)
    h, collinear = len(boundary), len(vertices) < 3
    timings["input"] = time.perf_counter() - clock

    found = candidate_quads(
        points,
        candidates=candidates,
        iterations=iterations,
        seed=seed,
        height_scale=height_scale,
        executor=executor,
        progress=progress,
    )
    timings.update(found.timings)

    clock = time.perf_counter()
    graph = intersection_graph(points, found.quads)
    timings["graph"] = time.perf_counter() - clock

    clock = time.perf_counter()
    cliques = diagonal_cliques(points, found.quads, graph) if mis == "exact" else None
    chosen = solve_mis(graph, mis=mis, seed=seed, time_limit=time_limit, cliques=cliques)
    timings["mis"] = time.perf_counter() - clock

    quads = points.original[found.quads[chosen.vertices]]
    quads = quads[np.lexsort(quads.T[::-1])] if len(quads) else quads.reshape(0, 4)
    result = Quadrangulation(
        points=points,
        quads=quads,
        method="quads",
        h=h,
        collinear=collinear,
        stats={
            "mis": chosen.solver,
            "mis_status": chosen.status,
            "mis_bound": chosen.bound,
            "candidates": candidates,
            "iterations": iterations,
            "seed": seed,
            "valid_quads": len(found.quads),
            "graph_edges": graph.m,
            "per_iteration": found.per_iteration,
            "timings": timings,
        },
    )
    clock = time.perf_counter()
    report = result.certificate()
    timings["certify"] = time.perf_counter() - clock
    if not report.valid:
        raise CertificationError(f"internal error, result failed certification: {report.summary()}")
    return result
