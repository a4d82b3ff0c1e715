"""Greedy minimum-degree independent set (Halldórsson & Radhakrishnan).

Repeatedly take a remaining vertex of minimum *current* degree (ties: smallest index,
or a random but fixed vertex order when a seed is given), add it, delete it and its
neighbours, and update the degrees of the vertices next to the deleted ones.

Implementation: the exact sequential rule, with a binary heap of keys
``degree * n + rank`` as the bucket queue (stale keys are skipped when popped), and
numpy for all per-edge work of one step (gathering the neighbour lists of the deleted
vertices, counting degree decrements). Vertices that become isolated are taken at
once: the sequential rule would pick them next anyway, and taking an isolated vertex
changes no other degree, so the resulting set is the same.
"""

from __future__ import annotations

import heapq
import time
from typing import Any

import numpy as np

from exactquads.mis._graph import CSRGraph, gather_rows, to_csr_graph
from exactquads.mis.result import MISResult, make_result

__all__ = ["greedy", "greedy_vertices"]


def greedy_vertices(graph: CSRGraph, *, seed: int | None = None) -> np.ndarray:
    """The min-degree greedy independent set of a normalised graph (unsorted, unchecked)."""
    n = graph.n
    indptr, indices = graph.indptr, graph.indices
    degree = np.diff(indptr)
    if seed is None:
        rank = np.arange(n, dtype=np.int64)
        vertex_of_rank = rank
    else:
        rank = np.random.default_rng(seed).permutation(n).astype(np.int64)
        vertex_of_rank = np.empty(n, dtype=np.int64)
        vertex_of_rank[rank] = np.arange(n, dtype=np.int64)

    alive = np.ones(n, dtype=bool)
    isolated = np.flatnonzero(degree == 0)
    alive[isolated] = False
    chosen: list[np.ndarray] = [isolated]
    picked: list[int] = []
    remaining = n - isolated.size

    # The heap, initially sorted (a sorted list is a valid heap).
    heap = np.sort(degree[alive] * n + rank[alive]).tolist()
    push = heapq.heappush
    pop = heapq.heappop
    while heap:
        key = pop(heap)
        d, r = divmod(key, n)
        v = int(vertex_of_rank[r])
        if not alive[v] or degree[v] != d:
            continue  # stale key: v was deleted or its degree dropped since the push
        picked.append(v)
        neighbours = indices[indptr[v] : indptr[v + 1]]
        neighbours = neighbours[alive[neighbours]]
        alive[v] = False
        alive[neighbours] = False
        remaining -= 1 + neighbours.size
        if remaining == 0:
            break
        second = gather_rows(indptr, indices, neighbours)
        second = second[alive[second]]
        if second.size == 0:
            continue
        touched, counts = np.unique(second, return_counts=True)
        new_degree = degree[touched] - counts
        degree[touched] = new_degree
        zero = new_degree == 0
        if zero.any():
            now_isolated = touched[zero]
            alive[now_isolated] = False
            chosen.append(now_isolated)
            remaining -= now_isolated.size
            touched = touched[~zero]
            new_degree = new_degree[~zero]
        for k in (new_degree * n + rank[touched]).tolist():
            push(heap, k)
        if len(heap) > 4 * remaining + 1024:
            # Too many stale keys: rebuild from the live vertices only.
            live = np.flatnonzero(alive)
            heap = np.sort(degree[live] * n + rank[live]).tolist()
    chosen.append(np.asarray(picked, dtype=np.int64))
    return np.concatenate([c.astype(np.int64, copy=False) for c in chosen])


def greedy(graph: Any, *, seed: int | None = None) -> MISResult:
    """Min-degree greedy maximal independent set.

    Parameters
    ----------
    graph : CSR arrays ``(indptr, indices)``, scipy.sparse matrix or networkx graph
        Undirected graph on vertices ``0..n-1``.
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
    start = time.perf_counter()
    csr = to_csr_graph(graph)
    vertices = greedy_vertices(csr, seed=seed)
    seconds = time.perf_counter() - start
    optimal = csr.m == 0
    return make_result(
        csr,
        vertices,
        solver="greedy",
        status="optimal" if optimal else "feasible",
        bound=csr.n if optimal else None,
        seconds=seconds,
        progress=[(seconds, int(vertices.size))],
        stats={"n": csr.n, "m": csr.m, "seed": seed},
    )
