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
from typing import Any

import numpy as np

from exactquads import mis as mis_solvers
from exactquads import tiling
from exactquads.certificate import hull
from exactquads.errors import CertificationError, InputError
from exactquads.geometry.points import as_point_set
from exactquads.mis._graph import CSRGraph
from exactquads.mis.greedy import greedy_result, greedy_vertices
from exactquads.mis.reduce import induced_subgraph
from exactquads.mis.result import make_result
from exactquads.pairing import _matching
from exactquads.quads.candidates import _row_keys, candidate_quads
from exactquads.quads.graph import diagonal_cliques, intersection_graph
from exactquads.quads.metrics import quad_count_bound
from exactquads.result import Quadrangulation

__all__ = ["MIS_SOLVERS", "quadrangulate"]

MIS_SOLVERS = ("greedy", "local", "exact")


_MATCHING_MAX_TRIANGLES = 6000  # networkx matching above this is slow (minutes at 2e4)
_LAYERS = (5, 20, 40)  # liftings per exact subproblem, before the full graph
_LAYER_SHARE = {"local": 0.5, "exact": 0.75}  # of the remaining time, per subproblem
_LOCAL_EXACT_SHARE = 0.5  # share of mis="local"'s time on exact subproblems
_LOCAL_EXACT_MAX = 60_000  # mis="local" solves subproblems only below this many quads


def _rows_in(quads: np.ndarray, targets: np.ndarray, n: int) -> np.ndarray:
    """Row of `quads` equal to each row of `targets` (canonical form), -1 if none."""
    if len(targets) == 0 or len(quads) == 0:
        return np.full(len(targets), -1, dtype=np.int64)
    qh, ql = _row_keys(quads.astype(np.int64), n)
    th, tl = _row_keys(targets.astype(np.int64), n)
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


def _pairing_start(found, n: int, graph, seed: int | None) -> np.ndarray | None:
    """The pairing baseline's quads as graph vertices: an independent set.

    A maximum matching of the Delaunay pairs (networkx) when the triangulation is
    small enough, else the min-degree greedy set of the pairs' subgraph (a greedy
    matching, FACTS: 97.2-97.4% at 1e4 points in well under a second).
    """
    pairing = getattr(found, "pairing", None)
    if pairing is None or len(pairing.pairs) == 0:
        return None
    rows = _rows_in(found.quads, pairing.quads, n)
    if len(pairing.triangles) <= _MATCHING_MAX_TRIANGLES:
        chosen = rows[_matching(pairing.pairs, len(pairing.triangles), seed)]
        return np.unique(chosen[chosen >= 0])
    members = np.unique(rows[rows >= 0])
    return members[greedy_vertices(induced_subgraph(graph, members))]


def _restrict_cliques(cliques: list, members: np.ndarray, m: int) -> tuple:
    """The cliques restricted to `members` (renumbered), as a CSR ``(indptr, members)``."""
    position = np.full(m, -1, dtype=np.int64)
    position[members] = np.arange(members.size)
    if not cliques:
        return np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64)
    lengths = np.array([len(c) for c in cliques], dtype=np.int64)
    owner = np.repeat(np.arange(len(cliques)), lengths)
    mapped = position[np.concatenate(cliques).astype(np.int64)]
    inside = mapped >= 0
    counts = np.bincount(owner[inside], minlength=len(cliques))
    keep_row = counts >= 2
    inside &= keep_row[owner]
    counts = counts[keep_row]
    indptr = np.zeros(counts.size + 1, dtype=np.int64)
    np.cumsum(counts, out=indptr[1:])
    return indptr, mapped[inside]


def _best(*sets):
    best = None
    for candidate in sets:
        if candidate is not None and (best is None or candidate.size > best.size):
            best = candidate
    return best


def _layered_exact(
    graph, found, n, cliques, start, deadline, seed, *, final: bool, share: float, ceiling: int
):
    """Exact MIS on growing subgraphs: the pairs plus the quads of the first k liftings.

    Each subproblem's optimum is an independent set of the whole graph, and a small
    one is solved in seconds where the whole graph is not (Random 700, 100
    liftings: pairs + 20 liftings, 9,744 quads, proven 678 in 7 s; the whole graph,
    20,657 quads, unproven in 60 s). The best set so far is handed on as the next
    incumbent. Deepening stops at the first subproblem not proven in its share of
    the time, or when the best set reaches `ceiling` (the counting bound, also
    handed to every solve as its upper bound); with `final`, the whole graph is
    solved last with what time is left.
    Returns (set, result of the last solve or None, layers log).
    """
    m = graph.n
    first = found.first_iteration
    in_pairing = np.zeros(m, dtype=bool)
    pairing = getattr(found, "pairing", None)
    if pairing is not None and len(pairing.quads):
        rows = _rows_in(found.quads, pairing.quads, n)
        in_pairing[rows[rows >= 0]] = True
    best = start
    log = []
    done = 0
    iterations = int(first.max()) + 1 if first.size else 0
    for k in _LAYERS:
        if k >= iterations or (best is not None and best.size >= ceiling):
            break
        members = np.flatnonzero((first < k) | in_pairing)
        if members.size <= done or members.size == m:
            continue
        remaining = deadline - time.perf_counter()
        if remaining <= 0:
            break
        sub = induced_subgraph(graph, members)
        position = np.full(m, -1, dtype=np.int64)
        position[members] = np.arange(members.size)
        sub_start = None
        if best is not None:
            mapped = position[best]
            sub_start = mapped[mapped >= 0]
        result = mis_solvers.exact(
            sub,
            time_limit=remaining * share,
            cliques=_restrict_cliques(cliques, members, m),
            start=sub_start,
            seed=seed,
            upper_bound=ceiling,
        )
        found_set = members[result.vertices]
        best = _best(best, found_set)
        log.append(
            {
                "liftings": k,
                "quads": int(members.size),
                "size": result.size,
                "status": result.status,
                "bound": result.bound,
                "seconds": result.seconds,
            }
        )
        done = members.size
        if result.status != "optimal":
            break
    last = None
    if final:
        remaining = max(deadline - time.perf_counter(), 0.0)
        last = mis_solvers.exact(
            graph,
            time_limit=remaining,
            cliques=cliques,
            start=best,
            seed=seed,
            upper_bound=ceiling,
        )
        log.append(
            {
                "liftings": iterations,
                "quads": m,
                "size": last.size,
                "status": last.status,
                "bound": last.bound,
                "seconds": last.seconds,
            }
        )
        best = _best(best, last.vertices)
    return best, last, log


def _solve(
    graph, points, found, *, mis: str, seed: int | None, time_limit: float | None, ceiling: int
):
    """The MIS stage of the pipeline: warm starts, subproblems, then the named solver.

    `ceiling` is :func:`~exactquads.quads.metrics.quad_count_bound`: a start that
    reaches it is optimal, and no search is run.
    """
    info: dict[str, Any] = {}
    clock = time.perf_counter()
    # The graph is ours (intersection_graph): no invariant checks, and its int32
    # indices are what the solvers use (no int64 copy of the edge list).
    csr = CSRGraph(indptr=np.asarray(graph.indptr, dtype=np.int64), indices=graph.indices)
    if mis == "greedy":
        return greedy_result(csr, started=clock), info
    plain = greedy_vertices(csr)
    paired = _pairing_start(found, points.n, csr, seed)
    start = _best(plain, paired)
    info["start"] = {
        "greedy": int(plain.size),
        "pairing": None if paired is None else int(paired.size),
    }
    if start.size >= ceiling:
        seconds = time.perf_counter() - clock
        info["stopped"] = "the start reached the counting bound floor(q(n, h))"
        chosen = make_result(
            csr, start, solver=mis, status="optimal", bound=ceiling, seconds=seconds
        )
        return chosen, info
    # The budgets count from here: the starts (like the greedy set) are not search.
    clock = time.perf_counter()
    if mis == "local":
        budget = 10.0 if time_limit is None else time_limit
        deadline = clock + budget
        if 0 < graph.n <= _LOCAL_EXACT_MAX and found.first_iteration.size:
            cliques = diagonal_cliques(points, found.quads, graph)
            # Clique building is setup, not search (seconds on dense graphs).
            deadline += time.perf_counter() - clock
            sub_deadline = time.perf_counter() + _LOCAL_EXACT_SHARE * budget
            start, _, info["layers"] = _layered_exact(
                csr,
                found,
                points.n,
                cliques,
                start,
                sub_deadline,
                seed,
                final=False,
                share=_LAYER_SHARE["local"],
                ceiling=ceiling,
            )
        remaining = max(deadline - time.perf_counter(), 0.0)
        return mis_solvers.local_search(csr, start=start, time_limit=remaining, seed=seed), info
    if mis == "exact":
        budget = 60.0 if time_limit is None else time_limit
        cliques = diagonal_cliques(points, found.quads, graph)
        _, last, info["layers"] = _layered_exact(
            csr,
            found,
            points.n,
            cliques,
            start,
            clock + budget,
            seed,
            final=True,
            share=_LAYER_SHARE["exact"],
            ceiling=ceiling,
        )
        return last, info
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
    tile_size: int | None = None,
) -> Quadrangulation:
    """Compute a large certified partial convex quadrangulation with QUADs.

    Parameters
    ----------
    points
        Anything :func:`exactquads.geometry.points.as_point_set` accepts (sequences of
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
        Delaunay triangles), "both", or "all" (every valid quad: with
        mis="exact" the largest partial quadrangulation there is; small sets
        only, see :func:`exactquads.quads.candidates.candidate_quads`).
    executor
        Optional :class:`concurrent.futures.Executor` for the liftings (and, when
        given, the graph's crossing rule runs in a thread of its own); the
        result is identical to the serial run for the same seed.
    tile_size
        Tiled QUADs (:mod:`exactquads.tiling`, greedy MIS; the executor, a dask
        ``Client`` too, then runs tiles): None tiles with greedy above
        :data:`~exactquads.tiling.AUTO_TILE_POINTS` points, 0 never tiles, else
        the own points per tile. Points in convex position get the optimal fan
        (:mod:`exactquads.convex`) whatever the options.
    """
    if mis not in MIS_SOLVERS:
        raise InputError(f"mis must be one of {', '.join(MIS_SOLVERS)}; got {mis!r}")
    if iterations < 1 and candidates not in ("pairing", "all"):
        raise InputError(f"iterations must be at least 1, got {iterations}")
    if seed is None:
        seed = int(np.random.SeedSequence().entropy % 2**63)
    timings: dict[str, float] = {}
    clock = time.perf_counter()
    points = as_point_set(points, duplicates=duplicates).require(4)
    vertices, boundary = hull(points)
    h, collinear = len(boundary), len(vertices) < 3
    timings["input"] = time.perf_counter() - clock
    tiles = tiling.auto_tile_size(points.n, tile_size if mis == "greedy" else tile_size or 0)
    if tiles is not None or len(vertices) == points.n:
        return tiling.tiled_quadrangulate(
            points, tile_size=tiles or points.n, iterations=iterations, seed=seed, mis=mis,
            candidates=candidates, executor=executor, height_scale=height_scale, progress=progress,
        )  # fmt: skip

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
    if executor is None:
        graph = intersection_graph(points, found.quads)
    else:
        # The crossing rule in a thread beside the shared-vertex rule (numpy releases
        # the GIL); through a process pool its keys would be pickled back (slower).
        with ThreadPoolExecutor(1) as threads:
            graph = intersection_graph(points, found.quads, executor=threads)
    timings["graph"] = time.perf_counter() - clock

    clock = time.perf_counter()
    ceiling = quad_count_bound(points.n, h, collinear=collinear)
    chosen, mis_info = _solve(
        graph, points, found, mis=mis, seed=seed, time_limit=time_limit, ceiling=ceiling
    )
    timings["mis"] = time.perf_counter() - clock
    if chosen.size > ceiling:
        raise CertificationError(
            f"internal error: {chosen.size} quads exceed the counting bound {ceiling}"
        )
    # The counting bound holds for every candidate set: a solution reaching it is optimal.
    bound = ceiling if chosen.bound is None else min(chosen.bound, ceiling)
    status = "optimal" if chosen.status == "optimal" or chosen.size == bound else chosen.status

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
            "mis_status": status,
            "mis_bound": bound,
            "candidates": candidates,
            "iterations": iterations,
            "seed": seed,
            "valid_quads": len(found.quads),
            "graph_edges": graph.m,
            "mis_detail": mis_info,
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
