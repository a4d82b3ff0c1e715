"""Greedy minimum-degree independent set (Halldórsson & Radhakrishnan).

Repeatedly take a remaining vertex of minimum *current* degree (ties: smallest index,
or a random but fixed vertex order when a seed is given), add it, delete it and its
neighbours, and update the degrees of the vertices next to the deleted ones.

Implementation: the exact sequential rule, with a binary heap of keys
``degree * n + rank`` as the bucket queue (stale keys are skipped when popped; only
vertices below a degree threshold are kept in it, see :func:`greedy_vertices`), and
numpy for all per-edge work of one step (the neighbour lists of the deleted vertices,
concatenated from row slices, and the degree decrements over them; deleted vertices
get a huge degree instead of being filtered out). Vertices that become isolated are
taken at once: the sequential rule would pick them next anyway, and taking an
isolated vertex changes no other degree, so the resulting set is the same.
"""

from __future__ import annotations

import heapq
import time
from typing import Any

import numpy as np

from exactquads.mis.graph import Graph, as_graph
from exactquads.mis.result import MISResult, make_result

__all__ = ["greedy"]


def greedy_vertices(
    graph: Graph, *, seed: int | None = None, excluded: np.ndarray | None = None
) -> np.ndarray:
    """The min-degree greedy independent set of a normalised graph (unsorted, unchecked).

    ``excluded`` (bool per vertex) leaves vertices out: the answer is the greedy
    set of the induced subgraph on the others, in this graph's numbering, without
    building that subgraph (a copy of nearly every edge when few are excluded).
    """
    n = graph.n
    indptr, indices = graph.indptr, graph.indices
    bounds = indptr.tolist()  # row slices without numpy scalar indexing
    degree = np.diff(indptr)  # current degrees of live vertices
    rank, vertex_of_rank = _ranks(n, seed)
    alive = np.ones(n, dtype=bool)
    gone = 0 if excluded is None else _exclude(graph, excluded, degree, alive)
    isolated = np.flatnonzero(degree == 0)
    alive[isolated] = False
    chosen: list[np.ndarray] = [isolated]
    picked: list[int] = []
    remaining = n - gone - isolated.size

    # The heap holds the current key of every live vertex of degree below
    # `threshold` (plus stale keys, skipped when popped); live vertices of
    # higher degree have larger keys than all of those, so while a valid key
    # is left it is the global minimum.  When none is left, the threshold is
    # raised and the heap rebuilt from the live vertices below it.  Pushing
    # only low-degree vertices spares most pushes (degrees drop by millions
    # in all, but only tens of thousands of keys are ever popped).
    heap: list[int] = []
    threshold = 0
    batch = _HEAP_BATCH
    push = heapq.heappush
    pop = heapq.heappop
    while remaining:
        if not heap:
            live = np.flatnonzero(alive)
            live_degree = degree[live]
            threshold = _threshold(live_degree, batch)
            low = live_degree < threshold
            # sorted, hence a valid heap
            heap = np.sort(live_degree[low] * n + rank[live[low]]).tolist()
            batch *= 2  # each rebuild is O(n): take more keys the next time
            continue
        key = pop(heap)
        d, r = divmod(key, n)
        v = r if vertex_of_rank is None else vertex_of_rank[r]
        if not alive[v] or degree[v] != d:
            continue  # stale key: v was deleted or its degree dropped since the push
        picked.append(v)
        # take and put: with the graph's int32 indices, numpy's fancy indexing
        # takes a path several times slower than with intp; these two do not
        row = indices[bounds[v] : bounds[v + 1]]
        neighbours = row[alive.take(row)]  # not empty: live vertices have degree >= 1
        alive[v] = False
        alive.put(neighbours, False)
        degree[v] = _DELETED
        degree.put(neighbours, _DELETED)
        remaining -= 1 + neighbours.size
        if remaining == 0:
            break
        # Degree decrements over the neighbour lists of the deleted vertices,
        # deleted entries included: their degrees start at _DELETED, so they
        # never fall below the threshold (and are never read as degrees).
        # Concatenating row slices costs less than an index array for them.
        second = np.concatenate([indices[bounds[x] : bounds[x + 1]] for x in neighbours.tolist()])
        second = second.astype(np.intp)  # for subtract.at and the gather below
        np.subtract.at(degree, second, 1)
        touched = second[degree[second] < threshold]  # live: deleted ones are far above
        if not touched.size:
            continue
        touched = _distinct(touched)
        new_degree = degree[touched]
        zero = new_degree == 0  # (the threshold is at least 1)
        if zero.any():
            now_isolated = touched[zero]
            alive[now_isolated] = False
            degree[now_isolated] = _DELETED
            chosen.append(now_isolated)
            remaining -= now_isolated.size
            touched, new_degree = touched[~zero], new_degree[~zero]
        # repeated vertices were counted once per deleted neighbour above
        for k in (new_degree * n + rank[touched]).tolist():
            push(heap, k)
        if len(heap) > 4 * remaining + 1024:
            heap = []  # too many stale keys: rebuilt from the live vertices
    chosen.append(np.asarray(picked, dtype=np.int64))
    return np.concatenate([c.astype(np.int64, copy=False) for c in chosen])


def _ranks(n: int, seed: int | None) -> tuple[np.ndarray, list[int] | None]:
    """Tie-breaking rank of every vertex (the index, or a seeded permutation) and
    the vertex of every rank (None: the identity)."""
    if seed is None:
        return np.arange(n, dtype=np.int64), None
    rank = np.random.default_rng(seed).permutation(n).astype(np.int64)
    vertex_of_rank = np.empty(n, dtype=np.int64)
    vertex_of_rank[rank] = np.arange(n, dtype=np.int64)
    return rank, vertex_of_rank.tolist()


def _exclude(graph: Graph, excluded: np.ndarray, degree: np.ndarray, alive: np.ndarray) -> int:
    """Delete the `excluded` vertices in place (their neighbours' degrees drop);
    returns how many."""
    if not excluded.any():
        return 0
    indptr, indices = graph.indptr, graph.indices
    out = np.flatnonzero(excluded)
    # the excluded rows' entries, gathered at once: each row's slice of indices
    lengths = indptr[out + 1] - indptr[out]
    starts = np.repeat(indptr[out] - np.cumsum(lengths) + lengths, lengths)
    entries = indices[starts + np.arange(int(lengths.sum()), dtype=np.int64)]
    degree -= np.bincount(entries, minlength=graph.n).astype(degree.dtype, copy=False)
    alive[out] = False
    degree[out] = _DELETED
    return int(out.size)


#: Degree given to deleted vertices: decrements (at most 2m) never bring it
#: below any threshold, so deleted entries need no filtering.
_DELETED = 2**62

#: Live vertices taken into the first heap of :func:`greedy_vertices` (doubling).
#: Small: vertices whose degree drops below the threshold keep the heap filled
#: (6 rebuilds at 315k quads), and a lower threshold means fewer pushes and
#: stale pops (81k pushes instead of 185k with 4096).
_HEAP_BATCH = 64


def _distinct(values: np.ndarray) -> np.ndarray:
    """The sorted distinct values of a non-empty array, sorted in place (np.unique costs more)."""
    values.sort()
    keep = np.empty(values.size, dtype=bool)
    keep[0] = True
    np.not_equal(values[1:], values[:-1], out=keep[1:])
    return values[keep]


def _threshold(live_degree: np.ndarray, batch: int) -> int:
    """Smallest degree bound with at least `batch` live vertices below it (or all)."""
    counts = np.bincount(live_degree)
    below = np.cumsum(counts)  # below[d]: live vertices of degree <= d
    return int(np.searchsorted(below, min(batch, len(live_degree)))) + 1


def greedy(graph: Any, *, seed: int | None = None) -> MISResult:
    """Min-degree greedy maximal independent set.

    Parameters
    ----------
    graph : Graph, CSR arrays ``(indptr, indices)``, scipy.sparse matrix or networkx graph
        Undirected graph on vertices ``0..n-1`` (see :func:`~exactquads.mis.graph.as_graph`;
        a canonical :class:`~exactquads.mis.graph.Graph` is used without a check).
    seed : int, optional
        ``None`` breaks degree ties by smallest index; an int breaks them by a random
        vertex order drawn from this seed (deterministic for a fixed seed).

    Returns
    -------
    MISResult
        ``solver="greedy"``, ``status="feasible"`` (``"optimal"`` only if trivially so).

    Notes
    -----
    O((n + m) log n) with the heap; every per-edge operation is vectorised per step.

    Examples
    --------
    >>> import networkx as nx
    >>> greedy(nx.path_graph(5)).vertices.tolist()
    [0, 2, 4]
    """
    started = time.perf_counter()
    graph = as_graph(graph)
    vertices = greedy_vertices(graph, seed=seed)
    seconds = time.perf_counter() - started
    optimal = graph.m == 0
    return make_result(
        graph,
        vertices,
        solver="greedy",
        status="optimal" if optimal else "feasible",
        bound=graph.n if optimal else None,
        seconds=seconds,
        progress=[(seconds, int(vertices.size))],
        stats={"n": graph.n, "m": graph.m, "seed": seed},
    )
