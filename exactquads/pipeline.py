"""Algorithm QUADs end to end on the whole set: candidates, intersection graph,
independent set (the untiled method of :mod:`exactquads.routes`).

Examples
--------
>>> grid = [(x, y) for x in range(4) for y in range(4)]
>>> result = untiled_quadrangulate(grid, iterations=5, seed=1, mis="exact")
>>> len(result.quads), result.h, float(result.q), result.rate
(9, 12, 9.0, 100.0)
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from concurrent.futures import Executor, ThreadPoolExecutor
from dataclasses import replace
from typing import Any

import numpy as np

from exactquads import _validate as check
from exactquads import improve as improvement
from exactquads import mis as mis_solvers
from exactquads.geometry.points import as_point_set
from exactquads.geometry.predicates import caller_rows
from exactquads.mis import solver_record, time_budget
from exactquads.mis.result import make_result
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
from exactquads.quads.metrics import hull_summary
from exactquads.quads.quadkeys import row_keys
from exactquads.quads.tetra import Lifting
from exactquads.records import Stats
from exactquads.result import Quadrangulation, certified
from exactquads.seeds import Seed, integer_seed

__all__ = ["check_methods", "untiled_quadrangulate"]

_MATCHING_MAX_TRIANGLES = 6000  # networkx matching above this is slow (minutes at 2e4)
#: networkx's matching takes about this many seconds per squared triangle (4,000
#: triangles: 22 s on one shared core); under a deadline it runs only if it fits
#: a quarter of the time left, else the greedy matching stands in
_MATCHING_SECONDS = 1.5e-6
#: Seconds per graph vertex a whole-graph solver needs before it gains anything:
#: "local" its setup (starts, cliques: 28,680 vertices 6.5 s on one shared core),
#: "exact" also its LP bound (the same graph: not solved in 14 s). Under a
#: whole-call limit a graph that would need over half the time left improves by
#: windows instead
_SETUP_SECONDS_PER_VERTEX = {"local": 2e-4, "exact": 1e-3}
_LAYERS = (5, 20, 40)  # liftings per exact subproblem, before the full graph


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


def _pairing_start(
    found, n: int, graph: mis_solvers.Graph, seed: int | None, matching: bool = True
):
    """The pairing baseline's quads as graph vertices: an independent set (or None).

    A maximum matching of the Delaunay pairs (networkx) when asked (`matching`)
    and the triangulation is small enough, else the min-degree greedy set of the
    pairs' subgraph (a greedy matching: 97.2-97.4% of the maximum at 1e4 points,
    in well under a second).
    """
    pairing = getattr(found, "pairing", None)
    if pairing is None or len(pairing.pairs) == 0:
        return None
    rows = _rows_in(found.quads, pairing.quads, n)
    if matching and len(pairing.triangles) <= _MATCHING_MAX_TRIANGLES:
        chosen = rows[maximum_matching(pairing.pairs, len(pairing.triangles), seed)]
        return np.unique(chosen[chosen >= 0])
    members = np.unique(rows[rows >= 0])
    return members[mis_solvers.greedy(graph.subgraph(members)).vertices]


def _matching_fits(found, deadline: float | None) -> bool:
    """Does the maximum matching fit a quarter of the time left before a
    ``time.perf_counter()`` `deadline` (None: always)?"""
    pairing = getattr(found, "pairing", None)
    if deadline is None or pairing is None:
        return True
    seconds = _MATCHING_SECONDS * len(pairing.triangles) ** 2
    return seconds <= 0.25 * (deadline - time.perf_counter())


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


def _graph(work, quads: np.ndarray, *, threaded: bool) -> mis_solvers.Graph:
    """The exact intersection graph; `threaded`: the crossing rule in a thread beside
    the shared-vertex rule (numpy releases the GIL; through a process pool its keys
    would be pickled back, slower)."""
    if not threaded:
        return intersection_graph(work, quads)
    with ThreadPoolExecutor(1) as threads:
        return intersection_graph(work, quads, executor=threads)


def _independent_set(work, found, graph, solver, mis, ceiling, time_limit, seed, deadline):
    """mis.solve over the candidates' graph, with the pipeline's starts, cliques and layers.

    A solver whose limit is wall clock for the whole call gets its cliques within
    a share of it (its record's ``clique_share``); the others count building them
    as setup (:mod:`exactquads.mis.portfolio`), except before a whole-call
    `deadline` (``time.perf_counter()``), which everything meets.
    """
    clique_deadline = None
    if solver.clique_share is not None:
        clique_deadline = time.perf_counter() + solver.clique_share * time_budget(
            solver, time_limit
        )
    if deadline is not None:
        share = 0.25 if solver.clique_share is None else solver.clique_share
        now = time.perf_counter()
        clique_deadline = min(clique_deadline or math.inf, now + share * (deadline - now))
    n = work.n
    return mis_solvers.solve(
        graph,
        mis,
        starts=lambda: {
            "pairing": _pairing_start(found, n, graph, seed, _matching_fits(found, deadline)),
            "tetra": _tetra_start(found, graph),
        },
        cliques=lambda: diagonal_cliques(work, found.quads, graph, deadline=clique_deadline),
        layers=lambda: _layers(found, n),
        time_limit=time_limit,
        upper_bound=ceiling,
        seed=seed,
        deadline=deadline,
    )


def _by_windows(work, found, graph, solver, ceiling, seed, deadline, executor, progress):
    """The largest start (greedy, the pairing's, the default's) improved window by
    window (:mod:`exactquads.improve`), for a graph too large for the whole-graph
    solver: (MISResult, ImproveStats)."""
    clock = time.perf_counter()
    starts = {
        "greedy": mis_solvers.greedy(graph).vertices,
        "pairing": _pairing_start(found, work.n, graph, seed, matching=False),
        "tetra": _tetra_start(found, graph),
    }
    start = max((v for v in starts.values() if v is not None), key=len)
    layer = improvement.WINDOW_LIFTINGS
    first = found.first_iteration
    kept = found.quads if layer is None else found.quads[first < layer]
    store = improvement.CandidateStore(work, [kept])
    budget = improvement.Budget(solver.windows, deadline=deadline)
    mapper = map if executor is None else executor.map
    quads, stats, _ = improvement.improve(
        work, found.quads[start], store, budget=budget, seed=seed, mapper=mapper, progress=progress
    )
    vertices = _rows_in(found.quads, quads, work.n)
    status = "optimal" if vertices.size >= ceiling else "feasible"
    seconds = time.perf_counter() - clock
    chosen = make_result(
        graph, vertices, solver=solver.name, status=status, bound=ceiling, seconds=seconds
    )
    sizes = {k: None if v is None else int(v.size) for k, v in starts.items()}
    return replace(chosen, log={"start": sizes, "windows": solver.windows}), stats


def _choose(work, found, graph, solver, mis, summary, limits, seed, executor, progress):
    """The independent set, on the whole graph or by windows where that does not fit:
    (MISResult, ImproveStats or None); `limits` are the caller's time limit and the
    whole call's deadline on the perf_counter and time.time clocks."""
    time_limit, whole, wall = limits
    ceiling = summary.ceiling
    if solver.windows is not None and not _whole_graph_fits(graph, solver.windows, whole):
        return _by_windows(work, found, graph, solver, ceiling, seed, wall, executor, progress)
    chosen = _independent_set(work, found, graph, solver, mis, ceiling, time_limit, seed, whole)
    return chosen, None


def _whole_graph_fits(graph: mis_solvers.Graph, mode: str, deadline: float | None) -> bool:
    """Does the whole-graph solver of a window `mode` fit: at most
    :data:`exactquads.improve.WHOLE_GRAPH_MAX` vertices and, before a
    ``time.perf_counter()`` `deadline`, its setup estimated within half the time left?"""
    if graph.n > improvement.WHOLE_GRAPH_MAX:
        return False
    if deadline is None:
        return True
    needed = _SETUP_SECONDS_PER_VERTEX[mode] * graph.n
    return needed <= 0.5 * (deadline - time.perf_counter())


def check_methods(*, mis: Any, candidates: Any, heights: Any = "uniform") -> CandidateSource:
    """Refuse an unknown solver, candidate source or height law before any work;
    returns the candidate source."""
    solver_record(mis)
    if isinstance(heights, str) or callable(heights):
        height_law(heights)
    return candidate_source(candidates)


def untiled_quadrangulate(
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
) -> Quadrangulation:
    """QUADs on the whole point set: candidates, their exact graph, an independent set.

    The method behind :func:`exactquads.quadrangulate` when it neither tiles nor
    takes a shortcut (:mod:`exactquads.routes`, whose docstring describes the
    parameters); ``time_limit`` is the solver's (None: its record's default budget).
    A solver whose record names a window mode ("local", "exact") on a graph of
    more than :data:`exactquads.improve.WHOLE_GRAPH_MAX` vertices improves the
    greedy set window by window instead (``stats.improve``); its `time_limit`
    then holds for the whole call (None: the stage's passes, no wall limit).
    """
    iterations = check.integer(iterations, "iterations", low=0, high=check.MAX_ITERATIONS)
    time_limit = check.seconds(time_limit)  # seeds are checked by exactquads.seeds
    solver = solver_record(mis)
    source = check_methods(mis=mis, candidates=candidates, heights=heights)
    seed = integer_seed(seed)
    timings: dict[str, float] = {}
    clock, started = time.perf_counter(), time.time()
    points = as_point_set(points, duplicates=duplicates).require(4)
    # a caller's limit holds for the whole call of a solver that can improve by
    # windows (the certificate's time kept back): on both clocks
    whole = wall = None
    if time_limit is not None and solver.windows is not None:
        wall = started + time_limit - improvement.CERTIFY_SECONDS_PER_POINT * points.n
        whole = clock + (wall - started)
    summary = hull_summary(points)
    timings["input"] = time.perf_counter() - clock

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
    graph = _graph(work, found.quads, threaded=executor is not None)
    timings["graph"] = time.perf_counter() - clock

    clock = time.perf_counter()
    limits = (time_limit, whole, wall)
    chosen, improved = _choose(
        work, found, graph, solver, mis, summary, limits, seed, executor, progress
    )
    timings["mis"] = time.perf_counter() - clock

    quads = caller_rows(points, found.quads[chosen.vertices])
    # The counting bound holds for every partial quadrangulation of the points; a
    # solver's smaller bound only for the sets of these candidates.
    scope = "points" if chosen.bound == summary.ceiling else "candidates"
    proven_by = None
    claim = chosen.log.get("claim")  # a plugin's optimal or bound (exactquads.plugins)
    if solver.proves and chosen.status == "optimal":  # see exactquads.mis.lns
        basis = (chosen.log.get("lns") or {}).get("proof") or "exact-dual-bound"
        proven_by = "counting-bound" if scope == "points" else basis
    elif claim is not None:
        checked = chosen.status == "optimal"  # it reached floor(q)
        proven_by = "counting-bound" if checked else f"claim of solver {claim['solver']!r}"
    result = Quadrangulation(
        points=points,
        quads=quads,
        method="quads",
        h=summary.h,
        collinear=summary.collinear,
        status=chosen.status,
        bound=chosen.bound,
        bound_scope=scope,
        seed=seed,
        stats=Stats(
            mis=chosen.solver,
            mis_status=chosen.status,
            mis_bound=chosen.bound,
            proven_by=proven_by,
            candidates=source.name,
            iterations=iterations,
            seed=seed,
            valid_quads=len(found.quads),
            graph_edges=graph.m,
            edge_budget=capped or None,
            mis_detail=chosen.log,
            improve=improved,
            per_iteration=found.per_iteration,
            timings=timings,
        ),
    )
    return certified(result)
