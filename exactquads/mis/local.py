"""Iterated local search for large independent sets, after Andrade, Resende & Werneck.

The moves are those of ARW ("Fast local search for the maximum independent set
problem", J. Heuristics 18, 2012; the approach behind KaMIS):

- insert any *free* vertex (outside the solution with no solution neighbour);
- a **(1,2)-swap**: remove a solution vertex ``x`` and insert two non-adjacent
  neighbours of ``x`` whose only solution neighbour is ``x`` (1-tight vertices).

Local search applies (1,2)-swaps until none exists. The iterated search then repeats:
*perturb* (force ``k`` non-solution vertices in, usually ``k = 1``, rarely more, the
extra ones within distance two of the first; their solution neighbours leave), run
the local search around the change, and accept the new solution if it is not smaller,
or else with probability ``1 / (1 + delta * delta_best)`` as in ARW (``delta``: loss
against the current solution, ``delta_best``: against the best); a rejected iteration
is undone move by move. Forced vertices cannot leave during their iteration's local
search, so it cannot simply undo the perturbation.

One change from ARW, measured: the first forced vertex is the least tight of up to 16
random non-solution vertices instead of a uniform one (on a 1,500-vertex random
geometric graph, 20,000 iterations: 274-277 uniform, 284 with the tournament; the
optimum is 285), so most perturbations are plateau (1,1)-swaps.

When it stops: at the time limit, after ``max_iterations``, or when nothing larger
can exist: the best set reaches a proven bound.  The bound is the caller's
``upper_bound``, capped (with a finite ``time_limit``) by what an exact solve of the
small connected components proves first: the components of at most
:data:`EXACT_COMPONENT` vertices go to :func:`exactquads.mis.milp.milp` together
(within half the time limit), which gives their optimum (or a bound) and their
best set; the large components add their vertex count.  So a small graph (7 points'
quads) is solved, proven and returned at once whatever the time limit, instead of
searching for a larger set that does not exist.  ``stats["stopped"]`` says why the
search ended: ``"bound"``, ``"time_limit"`` or ``"max_iterations"``.

Pure Python over flat lists, with per-move cost proportional to the degrees of the
vertices involved. Deterministic for a fixed seed and iteration budget (pass
``time_limit=None``, which also skips the exact stage); with a time limit, the number
of iterations depends on speed.
"""

from __future__ import annotations

import random
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.sparse.csgraph import connected_components

from exactquads import _validate as check
from exactquads.errors import InputError
from exactquads.mis.graph import Graph, as_graph, checked_start, gather_rows
from exactquads.mis.greedy import greedy_vertices
from exactquads.mis.milp import milp
from exactquads.mis.result import MISResult, make_result
from exactquads.seeds import Seed, integer_seed

__all__ = ["local_search"]

#: Connected components of at most this many vertices are solved exactly before the
#: search (HiGHS proves such quad graphs in milliseconds to a second).
EXACT_COMPONENT = 300
_EXACT_SHARE = 0.5  # of the time limit, at most, for that exact stage

_TOURNAMENT = 16  # random non-solution candidates drawn per perturbation; least tight wins


class _State:
    """Solution, tightness and free set of an independent set, updated per move."""

    def __init__(self, graph: Graph, start: np.ndarray) -> None:
        self.n = graph.n
        self.indptr = graph.indptr.tolist()
        self.indices = memoryview(graph.indices)
        member = np.zeros(self.n, dtype=np.uint8)
        member[start] = 1
        tight = np.bincount(
            gather_rows(graph.indptr, graph.indices, start), minlength=self.n
        ).astype(np.int64)
        self.in_solution = bytearray(member.tobytes())
        self.tight: list[int] = tight.tolist()
        # Sum of the solution neighbours' indices: for a 1-tight vertex, its one
        # solution neighbour, found in O(1) instead of by a scan.
        owners = np.zeros(self.n, dtype=np.int64)
        lengths = graph.indptr[start + 1] - graph.indptr[start]
        np.add.at(
            owners, gather_rows(graph.indptr, graph.indices, start), np.repeat(start, lengths)
        )
        self.owner_sum: list[int] = owners.tolist()
        self.size = int(start.size)
        self.free: set[int] = set(np.flatnonzero((tight == 0) & (member == 0)).tolist())
        self.log: list[tuple[bool, int]] = []  # (inserted?, vertex), for undo
        self.queue: list[int] = []  # solution vertices to examine for (1,2)-swaps

    def neighbours(self, v: int) -> memoryview:
        return self.indices[self.indptr[v] : self.indptr[v + 1]]

    def insert(self, v: int) -> None:
        self.in_solution[v] = 1
        self.size += 1
        self.free.discard(v)
        tight, free, owner_sum = self.tight, self.free, self.owner_sum
        for w in self.neighbours(v):
            tight[w] += 1
            owner_sum[w] += v
            if tight[w] == 1:
                free.discard(w)
        self.log.append((True, v))

    def remove(self, v: int, *, track: bool = True) -> None:
        self.in_solution[v] = 0
        self.size -= 1
        tight, free, owner_sum, queue = self.tight, self.free, self.owner_sum, self.queue
        for w in self.neighbours(v):
            tight[w] -= 1
            owner_sum[w] -= v
            t = tight[w]
            if t == 0:
                free.add(w)
            elif t == 1 and track:
                # w became 1-tight: its one solution neighbour may now allow a swap.
                queue.append(owner_sum[w])
        if tight[v] == 0:
            free.add(v)
        self.log.append((False, v))

    def insert_free(self) -> None:
        free = self.free
        while free:
            v = free.pop()  # int hashing is not randomised: deterministic order
            self.insert(v)
            self.queue.append(v)

    def find_swap(self, x: int) -> tuple[int, int] | None:
        """Two non-adjacent 1-tight neighbours of solution vertex ``x``, if any."""
        tight = self.tight
        ones = [u for u in self.neighbours(x) if tight[u] == 1]
        if len(ones) < 2:
            return None
        candidates = set(ones)
        for u in ones:
            adjacent = candidates.intersection(self.neighbours(u))
            if len(adjacent) < len(ones) - 1:
                for w in ones:
                    if w != u and w not in adjacent:
                        return u, w
        return None

    def local_search(
        self, fixed: frozenset[int] = frozenset(), deadline: float | None = None
    ) -> None:
        """Apply free insertions and (1,2)-swaps until none applies (or the deadline)."""
        self.insert_free()
        queue, in_solution = self.queue, self.in_solution
        steps = swaps = 0
        failed: dict[int, int] = {}  # vertex -> swap count when it last had no swap
        while queue:
            steps += 1
            if deadline is not None and steps % 1024 == 0 and time.perf_counter() > deadline:
                queue.clear()
                break
            x = queue.pop()
            if not in_solution[x] or x in fixed or failed.get(x) == swaps:
                continue
            pair = self.find_swap(x)
            if pair is None:
                failed[x] = swaps  # nothing changed since: no need to look again
                continue
            swaps += 1
            u, w = pair
            self.remove(x)
            self.insert(u)
            self.insert(w)
            queue.append(u)
            queue.append(w)
            self.insert_free()

    def undo(self, mark: int) -> None:
        """Revert every move logged after position ``mark``."""
        log = self.log
        while len(log) > mark:
            inserted, v = log.pop()
            if inserted:
                self.remove(v, track=False)
            else:
                self.insert(v)
            log.pop()  # the inverse move just logged itself
        self.queue.clear()


def local_search(
    graph: Any,
    *,
    start: Any = None,
    time_limit: float | None = 10.0,
    max_iterations: int | None = None,
    seed: Seed = None,
    upper_bound: int | None = None,
) -> MISResult:
    """Improve an independent set by ARW-style iterated (1,2)-swap local search.

    Parameters
    ----------
    graph : CSR arrays ``(indptr, indices)``, scipy.sparse matrix or networkx graph
        Undirected graph on vertices ``0..n-1``.
    start : array of int, optional
        Vertices of an independent set to start from; default the greedy set.
    time_limit : float or None
        Seconds of search (``None``: no time limit).
    max_iterations : int or None
        Number of perturbation iterations (``None``: no limit). At least one budget
        must be finite.
    seed : None, int, numpy Generator or SeedSequence
        Seed of the perturbations (:mod:`exactquads.seeds`); ``None`` draws
        one.  ``stats["seed"]`` is the int that reproduces the run.
    upper_bound : int or None
        A proven bound on the independence number: the search stops when it
        reaches it (nothing larger exists).

    Returns
    -------
    MISResult
        ``solver="local"``, the best set found (never smaller than ``start``);
        ``progress`` lists ``(seconds, size)`` at every improvement; ``bound`` the
        proven bound the search knew (None if only the vertex count);
        ``stats["stopped"]`` why it ended, ``stats["exact_stage"]`` what the exact
        solve of the small components gave (module notes).

    Examples
    --------
    >>> import networkx as nx
    >>> star = nx.star_graph(4)  # start from the centre alone: a (1,2)-swap fixes it
    >>> local_search(star, start=[0], max_iterations=10, time_limit=None).size
    4
    """
    clock = time.perf_counter()
    if time_limit is None and max_iterations is None:
        raise InputError("local_search needs a finite time_limit or max_iterations")
    time_limit = check.seconds(time_limit)
    if max_iterations is not None:
        max_iterations = check.integer(max_iterations, "max_iterations", low=0)
    csr = as_graph(graph)
    initial = np.unique(greedy_vertices(csr)) if start is None else checked_start(csr, start)
    seed = integer_seed(seed)
    rng = random.Random(seed)
    n = csr.n
    ceiling = n if upper_bound is None else min(n, int(upper_bound))
    deadline = None if time_limit is None else clock + time_limit
    exact_stage: dict[str, Any] = {}
    if time_limit is not None and csr.m and initial.size < ceiling:
        initial, proven, exact_stage = _solve_small_components(
            csr, initial, _EXACT_SHARE * time_limit, seed
        )
        ceiling = min(ceiling, proven)
    state = _State(csr, initial)
    run = _iterate(state, initial, rng, ceiling, max_iterations, deadline, clock)
    best_size, stopped = run.size, run.stopped
    vertices = np.flatnonzero(np.frombuffer(run.best, dtype=np.uint8))
    seconds = time.perf_counter() - clock
    optimal = best_size >= ceiling or csr.m == 0  # nothing larger exists
    if optimal:
        stopped = "bound"
    return make_result(
        csr,
        vertices,
        solver="local",
        status="optimal" if optimal else "feasible",
        bound=best_size if optimal else (ceiling if ceiling < n else None),
        seconds=seconds,
        progress=run.progress,
        stats={
            "n": n,
            "m": csr.m,
            "start_size": int(initial.size),
            "iterations": run.iterations,
            "accepted": run.accepted,
            "seed": seed,
            "stopped": stopped,
            "exact_stage": exact_stage,
        },
    )


def _iterate(
    state: _State,
    initial: np.ndarray,
    rng: random.Random,
    ceiling: int,
    max_iterations: int | None,
    deadline: float | None,
    clock: float,
) -> _Run:
    """Local search from the state's set, then perturb, search and accept (or undo)
    until the best set reaches `ceiling` or a budget ends (`initial`: the state's
    set, sorted)."""
    state.queue.extend(initial.tolist())
    state.local_search(deadline=deadline)
    state.log.clear()
    best_size = state.size
    best = bytes(state.in_solution)
    progress = [(0.0, int(initial.size))]
    if best_size > initial.size:
        progress.append((time.perf_counter() - clock, best_size))
    iterations = accepted = 0
    in_solution = state.in_solution
    stopped = "bound"
    while best_size < ceiling:
        if max_iterations is not None and iterations >= max_iterations:
            stopped = "max_iterations"
            break
        if deadline is not None and time.perf_counter() >= deadline:
            stopped = "time_limit"
            break
        iterations += 1
        current = state.size
        mark = len(state.log)
        forced = _perturb(state, rng)
        state.queue.extend(forced)
        state.local_search(frozenset(forced))
        new = state.size
        if new > best_size:
            best_size = new
            best = bytes(in_solution)
            progress.append((time.perf_counter() - clock, best_size))
        # accept a set not smaller, else with probability 1 / (1 + delta * delta_best)
        if new >= current or rng.random() < 1.0 / (1.0 + (current - new) * (best_size - new)):
            accepted += 1
            state.log.clear()
        else:
            state.undo(mark)
    return _Run(best, best_size, iterations, accepted, progress, stopped)


@dataclass(frozen=True)
class _Run:
    """What :func:`_iterate` did."""

    best: bytes  # membership of the best set
    size: int
    iterations: int
    accepted: int
    progress: list[tuple[float, int]]
    stopped: str


def _perturb(state: _State, rng: random.Random) -> list[int]:
    """Force k non-solution vertices into the solution (their solution neighbours
    leave) and return them: k = 1 usually; k = i + 1 with probability 1 / 2**i when
    a 1 / (2 |S|) coin says "go big" (ARW). The first is the least tight of up to
    :data:`_TOURNAMENT` random ones, the others lie within distance two of it."""
    in_solution, tight, n = state.in_solution, state.tight, state.n
    k = 1
    if rng.random() < 1.0 / (2 * max(state.size, 1)):
        k = 2
        while rng.random() < 0.5:
            k += 1
    first = -1
    for _ in range(_TOURNAMENT):
        v = rng.randrange(n)
        while in_solution[v]:
            v = rng.randrange(n)
        if first < 0 or tight[v] < tight[first]:
            first = v
            if tight[v] <= 1:
                break
    forced = [first]
    if k > 1:
        near = {w2 for w in state.neighbours(first) for w2 in state.neighbours(w)}
        near = sorted(v for v in near if not in_solution[v] and v != first)
        rng.shuffle(near)
        forced.extend(near[: k - 1])
    for v in forced:
        if in_solution[v]:
            continue
        for s in state.neighbours(v):
            if in_solution[s]:
                state.remove(s)
        state.insert(v)
    return forced


def _solve_small_components(
    graph: Graph, start: np.ndarray, time_limit: float, seed: int
) -> tuple[np.ndarray, int, dict[str, Any]]:
    """Solve the components of at most :data:`EXACT_COMPONENT` vertices exactly.

    Returns the start with its part in those components replaced by the exact
    solver's set (never smaller: the solver starts from it), a proven bound on the
    whole graph (theirs plus the large components' vertex count), and a summary.
    """
    _, label = connected_components(graph.to_scipy(), directed=False)
    sizes = np.bincount(label)
    small = sizes[label] <= EXACT_COMPONENT
    members = np.flatnonzero(small)
    if members.size == 0:
        return start, graph.n, {}
    position = np.full(graph.n, -1, dtype=np.int64)
    position[members] = np.arange(members.size)
    mapped = position[start]
    result = milp(
        graph.subgraph(members), start=mapped[mapped >= 0], time_limit=time_limit, seed=seed
    )
    chosen = np.union1d(start[~small[start]], members[result.vertices])
    summary = {
        "vertices": int(members.size),
        "size": result.size,
        "bound": result.bound,
        "status": result.status,
        "seconds": result.seconds,
    }
    return chosen, int(result.bound) + graph.n - int(members.size), summary
