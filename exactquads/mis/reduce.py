"""Kernelization for maximum independent set: reductions that keep the independence number.

Each reduction either *takes* vertices (they are in some maximum independent set,
and their neighbours are deleted) or *deletes* vertices (some maximum independent set
avoids them). What is left is the *kernel*; a maximum independent set of the kernel
plus the taken vertices is a maximum independent set of the input graph
(:meth:`Kernel.lift`). All reductions are vectorised with numpy / scipy.sparse; there
is no Python loop per vertex or per edge.

Reductions, applied in rounds until nothing changes (or the deadline passes):

- **degree 0**: an isolated vertex is taken.
- **degree 1**: a vertex with one neighbour is taken, its neighbour deleted (of an
  isolated edge, the smaller end is taken).
- **domination** (includes the *simplicial* rule): if ``u`` and ``v`` are adjacent and
  ``N[v]`` is a subset of ``N[u]`` (closed neighbourhoods), ``u`` is deleted. For an
  edge this is ``common(u, v) == deg(v) - 1``, with ``common`` the number of common
  neighbours, read off the sparse product ``(A @ A) * A`` (the triangle counts per
  edge). All dominated vertices of a round are deleted at once, which is sound with
  the tie rule "``(|N[v]|, v) < (|N[u]|, u)``": every deleted ``u`` has a chain of
  witnesses ending at a kept vertex ``w`` with ``N[w]`` inside ``N[u]``, and swapping
  each deleted member of a maximum independent set for its final witness keeps it
  independent (two members' witnesses adjacent would make the members adjacent). A
  simplicial vertex ``v`` (``N(v)`` a clique: ``deg(v)(deg(v)-1)`` ordered triangle
  counts in its row) dominates all its neighbours, so it becomes isolated and is taken
  in the next round; the log counts the simplicial vertices found.

Degree-2 folding is not implemented: on quad graphs it would hardly apply (of the
kernels of 700 uniform points, 1 of 11,005 vertices has degree 2 after 100 liftings,
10 of 4,910 after 20; median degrees 65 and 22).

Measured on the quad graph of 700 uniform points, 100 liftings (20,637 nodes, 1.63 M
edges): seven rounds leave 11,005 nodes and 378 k edges in 5 s (the first domination
round, a sparse product with 21.7 M nonzeros, deletes 8,917 nodes in about 2 s; the
previous Python-set pass took 13 s for the same kernel size). 3,000 points, 100
liftings (93,261 nodes, 7.5 M edges): 49,786 nodes and 1.75 M edges in 49 s.
``benchmarks/bench_mis.py --exact-report`` prints every step.

Examples
--------
>>> import networkx as nx
>>> from exactquads.mis.graph import as_graph
>>> k = kernelize(as_graph(nx.path_graph(5)))
>>> k.kernel.n, k.taken.tolist()
(0, [0, 2, 4])
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

from exactquads.mis.graph import Graph, gather_rows

__all__ = ["Kernel", "kernelize"]

_PRODUCT_CHUNK = 1 << 24  # at most about this many multiply-adds per chunk of A @ A


@dataclass(frozen=True)
class Kernel:
    """The result of :func:`kernelize`.

    Attributes
    ----------
    kernel : Graph
        The reduced graph, on vertices ``0..len(kept)-1``.
    kept : numpy.ndarray
        Sorted input vertex of each kernel vertex.
    taken : numpy.ndarray
        Input vertices in the solution by the reductions (independent, and with no
        neighbour among ``kept``).
    log : list of dict
        One entry per applied step: ``rule``, ``taken``, ``deleted``, the kernel size
        after it (``n``, ``m``) and ``seconds``.
    """

    kernel: Graph
    kept: np.ndarray
    taken: np.ndarray
    log: list[dict[str, Any]] = field(default_factory=list)

    def lift(self, kernel_vertices: Any) -> np.ndarray:
        """Input-graph vertices of ``taken`` plus the given kernel vertices."""
        chosen = np.asarray(kernel_vertices, dtype=np.int64).reshape(-1)
        return np.sort(np.concatenate([self.taken, self.kept[chosen]]))


def common_neighbours(graph: Graph) -> np.ndarray:
    """Number of common neighbours of the two ends of every stored (directed) edge.

    Aligned with ``graph.indices``: entry ``k`` belongs to the edge from the row of
    ``k`` to ``graph.indices[k]``. Computed as ``(A @ A) * A`` in row chunks, so
    memory stays bounded on dense graphs.
    """
    n = graph.n
    out = np.zeros(graph.indices.size, dtype=np.int64)
    if n == 0 or graph.indices.size == 0:
        return out
    indptr = graph.indptr
    adjacency = sp.csr_array(
        (np.ones(graph.indices.size, dtype=np.int32), graph.indices, indptr), shape=(n, n)
    )
    degree = np.diff(indptr)
    # Work of row r in A @ A is the sum of its neighbours' degrees.
    work = np.zeros(n, dtype=np.int64)
    np.add.at(work, np.repeat(np.arange(n), degree), degree[graph.indices])
    cumulative = np.cumsum(work)
    start = 0
    while start < n:
        stop = int(np.searchsorted(cumulative, cumulative[start] - work[start] + _PRODUCT_CHUNK))
        stop = min(max(stop, start + 1), n)
        block = adjacency[start:stop]
        product = sp.csr_array((block @ adjacency).multiply(block))
        product.sort_indices()
        # Rows of `product` are sub-patterns of `block`'s rows: align by edge keys.
        rows = np.repeat(np.arange(stop - start, dtype=np.int64), np.diff(product.indptr))
        keys = rows * n + product.indices
        block_rows = np.repeat(np.arange(stop - start, dtype=np.int64), degree[start:stop])
        block_keys = block_rows * n + graph.indices[indptr[start] : indptr[stop]]
        where = np.searchsorted(block_keys, keys)
        out[indptr[start] + where] = product.data
        start = stop
    return out


def _low_degree(graph: Graph) -> tuple[np.ndarray, np.ndarray]:
    """Vertices taken by the degree-0 and degree-1 rules, and vertices deleted."""
    degree = graph.degrees()
    isolated = np.flatnonzero(degree == 0)
    leaves = np.flatnonzero(degree == 1)
    neighbour = graph.indices[graph.indptr[leaves]].astype(np.int64)
    # Of an isolated edge (both ends leaves) only the smaller end is taken.
    pair = (degree[neighbour] == 1) & (neighbour < leaves)
    leaves, neighbour = leaves[~pair], neighbour[~pair]
    taken = np.concatenate([isolated, leaves])
    return taken, np.unique(neighbour)


def _dominated(graph: Graph) -> tuple[np.ndarray, int]:
    """Mask of vertices with a dominating neighbour (tie rule in the module doc)."""
    n = graph.n
    degree = graph.degrees()
    rows = np.repeat(np.arange(n, dtype=np.int64), degree)
    cols = graph.indices.astype(np.int64)
    common = common_neighbours(graph)
    triangles = np.bincount(rows, weights=common, minlength=n)
    simplicial = int(((degree > 0) & (triangles == degree * (degree - 1))).sum())
    # Edge (u=rows, v=cols): N[v] inside N[u] iff common == deg(v) - 1.
    inside = common == degree[cols] - 1
    smaller = (degree[cols] < degree[rows]) | ((degree[cols] == degree[rows]) & (cols < rows))
    mask = np.zeros(n, dtype=bool)
    mask[rows[inside & smaller]] = True
    return mask, simplicial


def kernelize(
    graph: Graph, *, deadline: float = math.inf, domination: bool = True, rounds: int = 50
) -> Kernel:
    """Apply the reductions of the module docstring until none applies.

    Parameters
    ----------
    graph : Graph
        Input graph.
    deadline : float
        ``time.perf_counter()`` value after which no new round starts (the result is
        still a correct, only less reduced, kernel).
    domination : bool
        Apply the domination rule (the others are always applied).
    rounds : int
        At most this many domination rounds.

    Returns
    -------
    Kernel
    """
    kept = np.arange(graph.n, dtype=np.int64)
    current = graph
    taken_parts: list[np.ndarray] = []
    log: list[dict[str, Any]] = []

    def step(rule: str, taken: np.ndarray, deleted: np.ndarray, clock: float, **extra):
        nonlocal current, kept
        if taken.size:
            taken_parts.append(kept[taken])
        drop = np.zeros(current.n, dtype=bool)
        drop[taken] = True
        drop[deleted] = True
        if taken.size:
            drop[gather_rows(current.indptr, current.indices, taken)] = True
        keep = np.flatnonzero(~drop)
        current = current.subgraph(keep)
        kept = kept[keep]
        log.append(
            {
                "rule": rule,
                "taken": int(taken.size),
                "deleted": int(drop.sum() - taken.size),
                "n": current.n,
                "m": current.m,
                "seconds": time.perf_counter() - clock,
                **extra,
            }
        )

    for round_ in range(rounds + 1):
        # Degree 0 and 1 until none is left (cheap, no product).
        while current.n:
            clock = time.perf_counter()
            taken, deleted = _low_degree(current)
            if taken.size == 0:
                break
            step("degree<=1", taken, deleted, clock)
        if not domination or round_ == rounds or current.n == 0:
            break
        if time.perf_counter() > deadline:
            break
        clock = time.perf_counter()
        mask, simplicial = _dominated(current)
        if not mask.any():
            break  # the low-degree rules were exhausted above: nothing applies
        step(
            "domination",
            np.zeros(0, dtype=np.int64),
            np.flatnonzero(mask),
            clock,
            simplicial=simplicial,
        )
    taken_all = np.sort(np.concatenate(taken_parts)) if taken_parts else np.zeros(0, dtype=np.int64)
    return Kernel(kernel=current, kept=kept, taken=taken_all, log=log)
