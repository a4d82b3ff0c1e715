"""Large-neighbourhood search for a maximum independent set, closed by an exact LP bound.

Why: on quad graphs the LP relaxation of the clique program is nearly tight (700
random points, 100 liftings: LP 682.0-682.25, optimum 682), but a MILP solver on
the whole graph spends its minute at the root and rarely finds the optimum, so
it proves nothing. Finding the optimum *is* the proof there.

:func:`lns` works on the kernel of :func:`~exactquads.mis.reduce.kernelize`:

1. **Bound.** The LP relaxation of the clique rows (HiGHS, interior point); its
   duals give ``floor(L(y))`` by weak duality in exact integers
   (:func:`~exactquads.mis.bound.dual_bound`), sound whatever HiGHS's floats
   say.
2. **Complementary MILP.** When ``L(y)`` is within 0.05 of its floor, every set
   of that size nearly satisfies complementary slackness: the exact reduced
   costs (:func:`~exactquads.mis.bound.reduced_cost_fixing`) make most clique
   rows equalities and rule out vertices, and HiGHS decides the rest within a
   few seconds: a set of the bound's size (proven optimal), or none (then the
   bound is one less, resting on HiGHS's float verdict: ``proof="milp"``), or
   time out. The caller's ``refine`` then improves the start up to the bound.
3. **Search.** Repeatedly free a region: the vertices on near-shortest paths
   between two *spots*, or a breadth-first ball around one. Spots are drawn
   with probability proportional to the incumbent's share of the gap
   ``L(y) - |I|`` around them (a gain of one must lower those local terms by
   one; one below the bound, nearly all of the gap sits in a few clusters of
   about ten vertices), halved in every region that failed since the set last
   grew. The incumbent outside is fixed; the region's vertices with a fixed
   neighbour are dropped, and so are those that no set of the bound's size
   contains (exact reduced costs); HiGHS decides whether the rest holds one
   more vertex than the incumbent had in the region (its LP first, then a
   feasibility MILP). A failed region at a spot that had failed before gets a
   same-size move (HiGHS maximises random weights from the incumbent's set
   there), which moves the shortfalls. Regions grow after fast solves and
   shrink after time-outs.
4. **Race.** With ``workers`` of 2 or more (default: the CPUs the process may
   use), that many searches run at once in threads (HiGHS releases the GIL),
   each with its own random stream, from the same start; the first to reach
   the bound ends the race, and the largest set wins. Independent paths stall
   one short of the bound in different places.
5. **Stop** when the incumbent reaches the bound (``"optimal"``) or time is up
   (``"feasible"``, with that bound).

Measured (``benchmarks/bench_proofs.py --mis700 0-9 --time-limit 60``, 2 cores,
two paths): ``quadrangulate(mis="exact")`` on 700 random points, 100 liftings,
ends optimal on 9 of 10 sets (17-51 s per call; one by the ``"milp"``
verdict; the miss stopped at 689 of a bound 690 that a set reaches), and on
10 of 10 in a run of the same rules before a refactor. One path made 5-7 of
10, and 7 of 10 with the spots and the halving. Where a path falls short, it
is stuck one below the bound: from two such sets, spots drawn among all
vertices found the gain in 6 of 6 tries (1.1-7.4 s), spots drawn among the
*holes* (vertices outside the set with at most one neighbour in it) in 1 of
6 within 20 s; without the halving, a path retried the same few regions
hundreds of times. Two threads solving regions of one path (regions kept
apart) climbed twice as fast but stalled as often: 6 of 10.

The graph is never geometry: only CSR adjacency and clique rows.

Examples
--------
>>> import networkx as nx
>>> r = lns(nx.cycle_graph(9), time_limit=10, seed=0)
>>> r.size, r.status, r.bound, r.stats["proof"]
(4, 'optimal', 4, 'exact-dual-bound')
"""

from __future__ import annotations

import copy
import functools
import math
import os
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import scipy.sparse as sp

from exactquads import _validate as check
from exactquads.highs import Model
from exactquads.mis.bound import dual_bound, lp_relaxation, reduced_cost_fixing
from exactquads.mis.graph import Graph, as_graph, checked_start, gather_rows
from exactquads.mis.milp import _checked_cliques, _kernel_start, _program, kernel_cover
from exactquads.mis.reduce import Kernel, kernelize
from exactquads.mis.result import MISResult, proven_result

__all__ = ["lns"]

_REDUCE_SHARE = 0.15  # of the time limit, at most, on the reductions
_LP_SHARE = 0.5  # of the time left, at most, on the LP relaxation
_REGION = 800  # vertices of the first region
_REGION_MIN, _REGION_MAX = 200, 2000
_SUB_SECONDS = 2.0  # time limit of one region's MILP
_FAST = 0.5  # a region solved faster than this lets the ball grow
_TUBE = 0.7  # chance of a region between two spots instead of a ball around one
_SPOT_APART, _SPOT_REACH = 3, 10  # graph distances of the second spot
_DECAY = 0.5  # factor on the spot weights of a region that failed since the set grew
_PLATEAU_SECONDS = 1.0  # time limit of a same-size move's MILP (it keeps the best set)
_SLACK = 0.05  # L(y) - floor(L(y)) at most this: try the complementary MILP first
_COMPLEMENTARY_SECONDS, _COMPLEMENTARY_SHARE = 12.0, 0.25  # its time: at most, of the rest
_WORKERS_MAX = 4  # search paths at most (threads; measured with 1 and 2)
_CUT_POOL = 100  # HiGHS's cut pool soft limit in region MILPs (default 10,000: 2x slower)


def lns(
    graph: Any,
    *,
    cliques: Any = None,
    start: Any = None,
    time_limit: float | None = 60.0,
    upper_bound: int | None = None,
    seed: int | None = None,
    refine: Callable[[np.ndarray, int, float], Any] | None = None,
    workers: int | None = None,
) -> MISResult:
    """A maximum independent set by region MILPs, proven by an exact LP dual bound.

    Parameters
    ----------
    graph
        Anything :func:`~exactquads.mis.graph.as_graph` accepts.
    cliques
        Known cliques (as :func:`~exactquads.mis.milp.milp` takes them, checked);
        uncovered edges get greedy cliques.
    start
        An independent set to start from (the result is never smaller); default
        none (the kernel's greedy set).
    time_limit
        Wall-clock seconds for the whole call (None: no limit).
    upper_bound
        A bound the caller proves (trusted): the search stops on reaching it and
        the reported bound is at most it.
    seed
        Seed of the region choices.
    refine
        Called once the bound is known as ``refine(start, bound, deadline)``
        (vertices of `graph`, the proven bound, a ``time.perf_counter()``
        deadline); returns an independent set to search from instead, if
        larger (checked), e.g. the result of other heuristics that stop at the
        bound.
    workers
        Independent search paths racing in threads (default: the CPUs this
        process may use, at most 4).

    Returns
    -------
    MISResult
        ``solver="lns"``; ``bound`` the least of the exact LP bound and
        ``upper_bound``, less one if HiGHS declared the complementary MILP
        infeasible; ``stats["proof"]`` says what an ``"optimal"`` rests on:
        ``"exact-dual-bound"`` (the LP bound, checked in integers),
        ``"milp"`` (that verdict) or ``"upper_bound"`` (the caller's);
        ``stats["lp"]`` (with the exact bound), ``stats["complementary"]``,
        ``stats["regions"]`` and ``stats["improvements"]`` tell how it went.
    """
    clock = time.perf_counter()
    time_limit = check.seconds(time_limit)
    workers = _workers() if workers is None else check.integer(workers, "workers", low=1)
    deadline = math.inf if time_limit is None else clock + time_limit
    original = as_graph(graph)
    incumbent = np.zeros(0, dtype=np.int64) if start is None else checked_start(original, start)
    given = None if cliques is None else _checked_cliques(original, cliques)
    stats: dict[str, Any] = {"n": original.n, "m": original.m}
    progress: list[tuple[float, int]] = []

    basis = "exact-dual-bound"  # what the bound rests on
    finish = functools.partial(_finished, original, upper_bound, stats, progress, clock)
    if upper_bound is not None and incumbent.size >= upper_bound:
        return finish(incumbent, int(upper_bound), basis)
    share = math.inf if time_limit is None else clock + _REDUCE_SHARE * time_limit
    kernel = kernelize(original, deadline=share)
    csr, taken = kernel.kernel, int(kernel.taken.size)
    matrix = _clique_program(kernel, given, deadline)
    stats.update(kernel_n=csr.n, kernel_m=csr.m, taken=taken, rows=matrix.shape[0])

    y, bound = _lp_bound(matrix, taken, deadline, stats)
    if upper_bound is not None:
        bound = min(bound, int(upper_bound))
    if incumbent.size < bound and upper_bound != bound:
        chosen, outcome = _complementary(matrix, y, bound - taken, deadline, stats)
        if chosen is not None:
            return finish(kernel.lift(chosen), bound, basis)
        if outcome == "infeasible":  # HiGHS's verdict: the exact bound stays in stats
            bound, basis = bound - 1, "milp"
    if refine is not None and incumbent.size < bound and time.perf_counter() < deadline:
        incumbent = _refined(refine, original, incumbent, bound, deadline, stats)
    if incumbent.size >= bound:
        return finish(incumbent, bound, basis)

    current = _kernel_start(kernel, incumbent, original.n)
    progress.append((time.perf_counter() - clock, taken + current.size))

    def grew(size: int) -> None:
        if size > progress[-1][1] - taken:
            progress.append((time.perf_counter() - clock, taken + size))

    stats["workers"] = workers
    best = _searched(matrix, y, kernel, current, bound - taken, seed, workers, deadline, grew)
    stats.update(best.stats)
    found = kernel.lift(best.chosen())
    return finish(found if found.size >= incumbent.size else incumbent, bound, basis)


def _refined(
    refine: Callable[[np.ndarray, int, float], Any],
    graph: Graph,
    incumbent: np.ndarray,
    bound: int,
    deadline: float,
    stats: dict[str, Any],
) -> np.ndarray:
    """The larger of `incumbent` and the caller's refinement of it (checked)."""
    better = refine(incumbent, bound, deadline)
    if better is None:
        return incumbent
    better = checked_start(graph, better)
    stats["refined"] = int(better.size)
    return better if better.size > incumbent.size else incumbent


def _lp_bound(
    matrix: sp.csr_array, taken: int, deadline: float, stats: dict[str, Any]
) -> tuple[np.ndarray, int]:
    """The LP duals of the clique rows (in :data:`_LP_SHARE` of the time left) and
    their exact dual bound plus the vertices the reductions took; logged in
    ``stats["lp"]``."""
    clock = time.perf_counter()
    x, y, solved = lp_relaxation(matrix, deadline=clock + _LP_SHARE * (deadline - clock))
    bound = taken + dual_bound(matrix, y)
    stats["lp"] = {
        "value": taken + float(x.sum()),
        "solved": solved,
        "bound": bound,
        "seconds": time.perf_counter() - clock,
    }  # the exact dual bound, also when a MILP verdict lowers the result's bound
    return y, bound


def _searched(
    matrix: sp.csr_array,
    duals: np.ndarray,
    kernel: Kernel,
    start: np.ndarray,
    goal: int,
    seed: Any,
    workers: int,
    deadline: float,
    grew: Callable[[int], None],
) -> _Search:
    """The best of `workers` region searches racing from `start` (kernel vertices)
    to `goal`, each with its own random stream."""
    # every set of the bound's size avoids these: regions choose among the others
    allowed = ~reduced_cost_fixing(matrix, duals, goal)[0]
    streams = np.random.SeedSequence(seed).spawn(workers)
    first = _Search(kernel.kernel, matrix, start, streams[0], duals, allowed)
    searches = [first, *(first.fork(start, stream) for stream in streams[1:])]
    return _race(searches, goal, deadline, grew)


def _finished(
    graph: Graph,
    upper_bound: int | None,
    stats: dict[str, Any],
    progress: list[tuple[float, int]],
    clock: float,
    vertices: np.ndarray,
    bound: int,
    basis: str,
) -> MISResult:
    """:func:`lns`'s result, with what an "optimal" rests on (`basis`, or the
    caller's bound when it is the smaller)."""
    proof = None
    if upper_bound is not None and upper_bound <= bound:
        bound, proof = int(upper_bound), "upper_bound"
    elif vertices.size >= bound:
        proof = basis
    if vertices.size < bound:
        proof = None
    return proven_result(
        graph,
        vertices,
        solver="lns",
        bound=bound,
        proof=proof,
        clock=clock,
        stats=stats,
        progress=progress,
    )


def _clique_program(kernel: Kernel, given: sp.csr_array | None, deadline: float) -> sp.csr_array:
    """The clique rows of the kernel (greedy, the caller's, uncovered edges, and
    ``x_v <= 1`` for isolated vertices) as one 0/1 matrix."""
    csr = kernel.kernel
    rows, given_rows, left = kernel_cover(kernel, given, deadline=deadline)
    rows.extend(given_rows)
    rows.extend(left)
    rows.extend(np.flatnonzero(csr.degrees() == 0)[:, None])  # isolated: x_v <= 1
    return sp.csr_array(_program(rows, csr.n)) if rows else sp.csr_array((0, csr.n))


def _workers() -> int:
    """Search paths by default: the CPUs this process may run on (so one under
    ``taskset -c 0``), at most :data:`_WORKERS_MAX`."""
    return max(1, min(len(os.sched_getaffinity(0)), _WORKERS_MAX))


def _race(searches: list[_Search], goal: int, deadline: float, grew: Callable) -> _Search:
    """Run independent searches, one thread each, until one reaches `goal` or time
    is up; the largest wins. Their paths differ (own random streams), and so do
    the places where they stall one short of the bound."""
    lock = threading.Lock()
    done = threading.Event()

    def work(search: _Search) -> None:
        while not done.is_set() and search.size < goal and time.perf_counter() < deadline:
            if search.step(deadline):
                with lock:
                    grew(search.size)
        done.set()

    if len(searches) == 1:
        work(searches[0])
    else:
        with ThreadPoolExecutor(len(searches)) as pool:
            for future in [pool.submit(work, search) for search in searches]:
                future.result()
    return max(searches, key=lambda search: search.size)


def _complementary(
    matrix: sp.csr_array, duals: np.ndarray, target: int, deadline: float, stats: dict
) -> tuple[np.ndarray | None, str]:
    """A kernel set of `target` vertices among those the LP duals allow, by HiGHS.

    When ``L(y)`` is within :data:`_SLACK` of `target`, complementary slackness
    nearly holds for every set of that size: the rows with ``y_r`` above the
    slack hold exactly one, the vertices with reduced cost above it are out
    (:func:`~exactquads.mis.bound.reduced_cost_fixing`, exact). On 700 random
    points (100 liftings) about 9,900 of 17,000 rows become equalities and
    HiGHS finds a set of ``floor(L)`` in 8 s, or declares none in 0.1 s, where
    the region search stalls 1-3 below. Returns (kernel vertices or None,
    outcome as :func:`_region_milp`'s, or "skipped").
    """
    zero, one, tight, slack = reduced_cost_fixing(matrix, duals, target)
    if not 0 <= slack <= _SLACK:
        return None, "skipped"
    clock = time.perf_counter()
    seconds = min(_COMPLEMENTARY_SECONDS, _COMPLEMENTARY_SHARE * (deadline - clock))
    allowed = np.flatnonzero(~zero)
    columns = sp.csc_array(matrix)[:, allowed]
    found, outcome = _region_milp(
        columns, target, seconds, lp=False, tight=tight, ones=one[allowed]
    )
    stats["complementary"] = {
        "outcome": outcome,
        "slack": slack,
        "free": int(allowed.size),
        "tight_rows": int(tight.sum()),
        "seconds": time.perf_counter() - clock,
    }
    return (None if found is None else allowed[found]), outcome


class _Search:
    """One search path: the incumbent on the kernel and one region MILP per :meth:`step`."""

    def __init__(
        self,
        graph: Graph,
        matrix: sp.csr_array,
        start: np.ndarray,
        seed,
        duals: np.ndarray,
        allowed: np.ndarray,
    ) -> None:
        self.graph = graph
        self.rows = sp.csr_array(matrix)
        self.columns = sp.csc_array(matrix)
        self.duals = np.clip(np.nan_to_num(duals, nan=0.0, posinf=0.0), 0.0, 1.0)
        self.allowed = allowed
        self.cover = self.columns.T @ self.duals  # (A^T y)_v
        self.adjacency = sp.csr_array(
            (np.ones(graph.indices.size), graph.indices, graph.indptr), shape=(graph.n, graph.n)
        )
        self._begin(start, seed)

    def _begin(self, start: np.ndarray, seed) -> None:
        """This path's own state: its set, spot weights, random stream, region size."""
        self.member = np.zeros(self.graph.n, dtype=bool)
        self.member[start] = True
        self.fresh = np.ones(self.graph.n)  # spot weight factors, halved where regions failed
        self.rng = np.random.default_rng(seed)
        self.region = _REGION
        self.stats: dict[str, Any] = {"regions": 0, "improvements": 0}

    def fork(self, start: np.ndarray, seed) -> _Search:
        """Another path over the same read-only arrays (shared, not rebuilt)."""
        other = copy.copy(self)
        other._begin(start, seed)
        return other

    @property
    def size(self) -> int:
        return int(self.member.sum())

    def chosen(self) -> np.ndarray:
        return np.flatnonzero(self.member)

    def _penalty(self) -> np.ndarray:
        """Per vertex, the incumbent's share of the LP gap ``L(y) - |I|`` near it.

        ``L(y) - |I|`` is a sum of local terms: ``y_r`` times the slack of each row
        (spread over its members), ``1 - (A^T y)_v`` of a vertex left out and
        ``(A^T y)_v - 1`` of one taken (clipped at 0). A region whose rearrangement
        gains one vertex must lower these terms by one, so regions are drawn where
        they are large (each vertex's term plus its neighbours')."""
        member = self.member
        slack = np.clip(1.0 - self.rows @ member.astype(np.float64), 0.0, None)
        per_row = self.duals * slack / np.maximum(np.diff(self.rows.indptr), 1)
        own = np.clip(np.where(member, self.cover - 1.0, 1.0 - self.cover), 0.0, None)
        term = own + self.columns.T @ per_row
        return term + self.adjacency @ term

    def _distances(self, source: int) -> np.ndarray:
        """Breadth-first distances from `source` (-1: unreached)."""
        graph = self.graph
        distance = np.full(graph.n, -1, dtype=np.int64)
        distance[source] = 0
        frontier = np.array([source], dtype=np.int64)
        level = 0
        while frontier.size:
            level += 1
            reached = np.unique(gather_rows(graph.indptr, graph.indices, frontier))
            frontier = reached[distance[reached] < 0].astype(np.int64)
            distance[frontier] = level
        return distance

    def _region(self) -> tuple[np.ndarray, int]:
        """A region between two spots: the vertices on near-shortest paths between
        them (an improvement by one needs two shortfalls that meet), or a ball
        around one when no second is in reach; `self.region` vertices at most.
        Returns the region and its first spot.

        Spots are drawn with probability proportional to the incumbent's share of
        the LP gap near them (:meth:`_penalty`), times `self.fresh`."""
        weight = self._penalty() * self.fresh
        a = int(self.rng.choice(self.graph.n, p=_normalised(weight)))
        from_a = self._distances(a)
        score = from_a.astype(np.float64)
        others = np.flatnonzero((from_a >= _SPOT_APART) & (from_a <= _SPOT_REACH))
        if others.size and self.rng.random() < _TUBE:
            b = int(self.rng.choice(others, p=_normalised(weight[others])))
            from_b = self._distances(b)
            score = np.where(from_b >= 0, from_a + from_b - from_a[b], -1).astype(np.float64)
        score[score < 0] = np.inf
        score += self.rng.random(score.size)  # random order within a level
        order = np.argsort(score)[: self.region]
        return np.sort(order[np.isfinite(score[order])]), a

    def step(self, deadline: float) -> bool:
        """Solve one region; True if the incumbent grew.

        A region with no larger set halves the spot weights on and around it
        until the set grows again, so a search at a dead end spreads out instead
        of retrying one place. If its first spot had failed before, the region
        also gets a same-size move: HiGHS maximises random weights from the
        incumbent's set there, which moves the shortfalls that later regions
        try to join.
        """
        graph = self.graph
        ball, spot = self._region()
        inside = np.zeros(graph.n, dtype=bool)
        inside[ball] = True
        fixed = np.flatnonzero(self.member & ~inside)
        blocked = np.zeros(graph.n, dtype=bool)
        blocked[gather_rows(graph.indptr, graph.indices, fixed)] = True
        unblocked = ball[~blocked[ball]]
        have = int(self.member[unblocked].sum())
        free = unblocked[self.allowed[unblocked]]
        seconds = min(_SUB_SECONDS, deadline - time.perf_counter())
        if seconds <= 0:
            return False
        clock = time.perf_counter()
        columns = self.columns[:, free]
        found, outcome = _region_milp(columns, have + 1, seconds)
        took = time.perf_counter() - clock
        self.stats["regions"] += 1
        self.stats[outcome] = self.stats.get(outcome, 0) + 1
        self.stats[outcome + "_s"] = self.stats.get(outcome + "_s", 0) + took
        if outcome == "time":
            self.region = max(_REGION_MIN, int(self.region / 1.5))
        elif took < _FAST:
            self.region = min(_REGION_MAX, int(self.region * 1.25))
        if found is None:
            stale = self.fresh[spot] < 1
            near = np.concatenate([ball, gather_rows(graph.indptr, graph.indices, ball)])
            self.fresh[near] *= _DECAY
            if outcome == "time" or not stale:
                return False
            seconds = min(_PLATEAU_SECONDS, deadline - time.perf_counter())
            weights = self.rng.random(free.size)
            current = np.flatnonzero(self.member[free])
            found, _ = _region_milp(
                columns, have, seconds, lp=False, weights=weights, start=current
            )
            if found is None:
                return False
            self.stats["plateau"] = self.stats.get("plateau", 0) + 1
        self.member[unblocked] = False
        self.member[free[found]] = True
        if found.size <= have:
            return False
        self.fresh[:] = 1.0
        self.stats["improvements"] += 1
        return True


def _region_milp(
    columns: sp.csc_array,
    goal: int,
    seconds: float,
    *,
    lp: bool = True,
    tight: np.ndarray | None = None,
    ones: np.ndarray | None = None,
    weights: np.ndarray | None = None,
    start: np.ndarray | None = None,
) -> tuple[np.ndarray | None, str]:
    """An independent set of at least `goal` vertices of one region, by HiGHS.

    ``columns`` are the clique rows restricted to the region's vertices (rows
    with fewer than two members are dropped). First (with `lp`) the LP
    relaxation: a region whose LP stays below `goal` has no such set; then a
    feasibility MILP (zero objective, the row ``sum x >= goal``: HiGHS stops at
    the first solution; 5-10x faster than maximising with a start and a cutoff,
    measured on regions of 1,500 vertices). Rows of the mask `tight` must
    hold exactly one vertex, columns of the mask `ones` are 1 (what
    :func:`~exactquads.mis.bound.reduced_cost_fixing` proves). With `weights`
    HiGHS maximises them instead, from the positions `start` (if they are a
    set of `goal`), and returns the best set it has at the time limit. Returns (chosen
    positions or None, outcome: "found", "lp_below" or "infeasible" (none
    exists), "time"). HiGHS's "infeasible" is a floating-point verdict.
    """
    n = columns.shape[1]
    columns = sp.csc_array(columns)
    counts = np.bincount(columns.indices, minlength=columns.shape[0])
    tight = np.zeros(columns.shape[0], dtype=bool) if tight is None else tight
    if (tight & (counts == 0)).any():
        return None, "infeasible"
    keep = np.flatnonzero((counts >= 2) | tight)
    if keep.size == 0:  # no edge inside
        return (np.arange(n), "found") if n >= goal else (None, "infeasible")
    renumber = np.full(columns.shape[0], -1, dtype=np.int64)
    renumber[keep] = np.arange(keep.size)
    rows = renumber[columns.indices]
    alive = rows >= 0
    owner = np.repeat(np.arange(n), np.diff(columns.indptr))[alive]
    pattern = sp.csc_array((np.ones(int(alive.sum())), (rows[alive], owner)), shape=(keep.size, n))
    clock = time.perf_counter()
    model = Model(maximize=True, time_limit=seconds)
    model.add_rows(np.where(tight[keep], 1.0, -np.inf), np.ones(keep.size))
    low = np.zeros(n) if ones is None else ones.astype(np.float64)
    model.add_columns(np.ones(n), low, np.ones(n), pattern)
    if lp:
        solution = model.solve()
        if solution.status != "optimal":
            return None, "time"
        if solution.objective < goal - 1e-6:
            return None, "lp_below"
    model.set_costs(np.zeros(n) if weights is None else weights)
    model.add_rows([goal], [np.inf], sp.csr_array(np.ones((1, n))))  # sum x >= goal
    model.make_integer()
    if start is not None:
        values = np.zeros(n)
        values[start] = 1.0
        model.set_start(values)
    model.set_options(mip_pool_soft_limit=_CUT_POOL)
    model.set_time_limit(seconds - (time.perf_counter() - clock))
    solution = model.solve()
    if solution.status == "infeasible":
        return None, "infeasible"
    if not solution.feasible:
        return None, "time"
    values = solution.values
    chosen = np.flatnonzero(values > 0.5)
    # independence is checked exactly on the integral pattern, not trusted from floats
    if chosen.size < goal or (pattern[:, chosen].sum(axis=1) > 1).any():
        return None, "time"
    return chosen, "found"


def _normalised(weight: np.ndarray) -> np.ndarray:
    """Probabilities proportional to `weight` (uniform where all vanish)."""
    weight = weight + 1e-9
    return weight / weight.sum()
