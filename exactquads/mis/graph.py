"""The one graph type of the package: :class:`Graph`, a simple undirected graph in CSR form.

Every solver works on a :class:`Graph`; :func:`as_graph` turns any accepted input into
one (the graph is undirected; an edge listed in one direction only counts):

- a :class:`Graph` (kept as it is when ``canonical``, else checked and repaired);
- a pair ``(indptr, indices)`` of integer arrays in CSR layout (``n = len(indptr) - 1``);
- a ``scipy.sparse`` matrix or array (any format), square; stored nonzeros are edges;
- a networkx graph whose nodes are the integers ``0..n-1``.

Self loops are rejected (a vertex adjacent to itself is in no independent set, and
silently dropping the loop would change the problem). Everything wrong raises
:class:`exactquads.errors.InputError` with a message naming the problem.

Examples
--------
>>> g = Graph.from_pairs(4, [[0, 1], [2, 1], [1, 0]])
>>> g.n, g.m, g.canonical, g.neighbours(1).tolist(), g.pairs().tolist()
(4, 2, True, [0, 2], [[0, 1], [1, 2]])
>>> as_graph((g.indptr, g.indices)).degrees().tolist()
[1, 2, 1, 0]
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

from exactquads.errors import CertificationError, InputError

__all__ = ["Graph", "as_graph", "check_independent"]

#: Keys per chunk when :meth:`Graph.from_keys` fills the CSR arrays.
_CSR_CHUNK = 1 << 21


@dataclass(frozen=True, eq=False)
class Graph:
    """A simple undirected graph on vertices ``0..n-1`` as symmetric CSR arrays.

    Attributes
    ----------
    indptr : numpy.ndarray
        int64, length ``n + 1``: row ``v`` is ``indices[indptr[v]:indptr[v + 1]]``.
    indices : numpy.ndarray
        int32 (int64 for huge graphs) neighbour lists.
    canonical : bool
        True when the arrays are known to be canonical: every row sorted, no
        repeats, no self loops, and symmetric (``u`` in row ``v`` iff ``v`` in row
        ``u``). Trusted without re-checking, like scipy.sparse's
        ``has_canonical_format``; :func:`as_graph` checks (and repairs) a graph
        built with ``canonical=False``, the default.

    Unpacks as ``indptr, indices = graph``.
    """

    indptr: np.ndarray
    indices: np.ndarray
    canonical: bool = False

    def __iter__(self) -> Iterator[np.ndarray]:
        return iter((self.indptr, self.indices))

    @property
    def n(self) -> int:
        """Number of vertices."""
        return len(self.indptr) - 1

    @property
    def m(self) -> int:
        """Number of (undirected) edges."""
        return len(self.indices) // 2

    def degrees(self) -> np.ndarray:
        """Degree of every vertex (int64)."""
        return np.diff(self.indptr)

    def neighbours(self, v: int) -> np.ndarray:
        """The sorted neighbours of vertex ``v``."""
        return self.indices[self.indptr[v] : self.indptr[v + 1]]

    def pairs(self) -> np.ndarray:
        """The edges as an (m, 2) int64 array of rows ``i < j``, sorted."""
        rows = np.repeat(np.arange(self.n, dtype=np.int64), self.degrees())
        upper = rows < self.indices
        return np.stack([rows[upper], self.indices[upper].astype(np.int64)], axis=1)

    def to_scipy(self) -> sp.csr_array:
        """The adjacency matrix as a ``scipy.sparse.csr_array`` of int8 ones."""
        data = np.ones(len(self.indices), dtype=np.int8)
        return sp.csr_array((data, self.indices, self.indptr), shape=(self.n, self.n))

    def subgraph(self, vertices: np.ndarray) -> Graph:
        """The subgraph induced by the sorted vertex array ``vertices``, renumbered ``0..len-1``."""
        if vertices.size == self.n:
            return self
        matrix = sp.csr_array(self.to_scipy()[vertices][:, vertices])
        matrix.sort_indices()
        return Graph(
            indptr=matrix.indptr.astype(np.int64),
            indices=matrix.indices.astype(self.indices.dtype, copy=False),
            canonical=True,
        )

    @classmethod
    def from_pairs(cls, n: int, pairs: Any) -> Graph:
        """Build from undirected pairs ``(u, v)`` (any order, repeats allowed, no loops)."""
        pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        return _from_pairs(n, pairs[:, 0], pairs[:, 1])

    @classmethod
    def from_keys(cls, n: int, keys: np.ndarray | list) -> Graph:
        """Build from sorted distinct pair keys ``i * n + j`` with ``i < j``.

        ``keys`` may also be a one-element list ``[keys]``, which is emptied: with no
        other reference left, the int64 keys are freed as soon as the int32 upper
        triangle is built (half the peak memory of a large graph).

        Row r lists its smaller neighbours and then its larger ones, both
        ascending.  The keys of row r as the smaller end are contiguous (a
        binary search per row gives the upper triangle U in CSR form with no
        division); scipy's linear-time transpose and merge (``U + U.T``, both
        canonical) give the symmetric rows, already sorted.
        """
        keys = np.asarray(keys.pop() if isinstance(keys, list) else keys, dtype=np.int64)
        size = max(n, 1)
        wide = n >= 2**31 or 2 * len(keys) >= 2**31
        itype = np.int64 if wide else np.int32
        up_ptr = np.searchsorted(keys, np.arange(n + 1, dtype=np.int64) * size)
        up = np.diff(up_ptr)
        high = np.empty(len(keys), dtype=itype)
        row, offsets = 0, None
        while row < n:  # rows in blocks of about _CSR_CHUNK keys: bounded temporaries
            end = int(np.searchsorted(up_ptr, up_ptr[row] + _CSR_CHUNK, side="right")) - 1
            end = min(n, max(row + 1, end))
            begin, stop = up_ptr[row], up_ptr[end]
            offsets = np.repeat(np.arange(row, end, dtype=np.int64) * size, up[row:end])
            high[begin:stop] = keys[begin:stop] - offsets
            row = end
        del keys, up, offsets
        data = np.ones(len(high), dtype=np.int8)
        upper = sp.csr_array((data, high, up_ptr.astype(itype)), shape=(n, n))
        upper.has_canonical_format = True  # sorted distinct keys: sorted rows, no repeats
        del data, high, up_ptr
        lower = upper.tocsc()  # the transpose's CSR arrays (counting sort: rows ascending)
        lower = sp.csr_array((lower.data, lower.indices, lower.indptr), shape=(n, n))
        lower.has_canonical_format = True
        both = upper + lower  # disjoint canonical triangles: a linear merge
        del upper, lower
        indices = both.indices
        if indices.dtype != itype:
            indices = indices.astype(itype)
        return cls(both.indptr.astype(np.int64), indices, canonical=True)


def _from_matrix(matrix: Any) -> Graph:
    if matrix.ndim != 2 or matrix.shape[0] != matrix.shape[1]:
        raise InputError(f"adjacency matrix must be square, got shape {matrix.shape}")
    n = matrix.shape[0]
    coo = sp.coo_array(matrix)
    rows = np.asarray(coo.row, dtype=np.int64)
    cols = np.asarray(coo.col, dtype=np.int64)
    nonzero = np.asarray(coo.data) != 0
    return _from_pairs(n, rows[nonzero], cols[nonzero])


def _from_pairs(n: int, rows: np.ndarray, cols: np.ndarray) -> Graph:
    loops = rows == cols
    if loops.any():
        vertex = int(rows[np.argmax(loops)])
        raise InputError(
            f"vertex {vertex} has a self loop ({int(loops.sum())} loop(s) in all); "
            "remove loops before calling an independent-set solver"
        )
    # Symmetrise and deduplicate: encode each directed pair as one int64 key.
    key = np.concatenate([rows * n + cols, cols * n + rows])
    key.sort()  # np.sort then a mask: much faster than np.unique on large arrays
    if key.size:
        key = key[np.concatenate([[True], key[1:] != key[:-1]])]
    heads, tails = np.divmod(key, n) if n else (key, key)
    index_dtype = np.int32 if n < 2**31 else np.int64
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(heads, minlength=n), out=indptr[1:])
    return Graph(indptr=indptr, indices=tails.astype(index_dtype, copy=False), canonical=True)


def _from_csr_arrays(indptr: Any, indices: Any) -> Graph:
    indptr = np.asarray(indptr)
    indices = np.asarray(indices)
    for name, array in (("indptr", indptr), ("indices", indices)):
        if array.ndim != 1:
            raise InputError(f"CSR {name} must be one-dimensional, got shape {array.shape}")
        if array.size and not np.issubdtype(array.dtype, np.integer):
            raise InputError(f"CSR {name} must hold integers, got dtype {array.dtype}")
    if indptr.size == 0:
        raise InputError("CSR indptr must have length n + 1 >= 1, got an empty array")
    indptr = indptr.astype(np.int64, copy=False)
    indices = indices.astype(np.int64, copy=False)
    n = len(indptr) - 1
    if indptr[0] != 0:
        raise InputError(f"CSR indptr[0] must be 0, got {int(indptr[0])}")
    if indptr[-1] != len(indices):
        raise InputError(
            f"CSR indptr[-1] must equal len(indices) = {len(indices)}, got {int(indptr[-1])}"
        )
    steps = np.diff(indptr)
    if (steps < 0).any():
        row = int(np.argmax(steps < 0))
        raise InputError(f"CSR indptr must be non-decreasing; it decreases at row {row}")
    if indices.size and (indices.min() < 0 or indices.max() >= n):
        bad = int(np.argmax((indices < 0) | (indices >= n)))
        raise InputError(
            f"CSR indices[{bad}] = {int(indices[bad])} is not a vertex (expected 0..{n - 1})"
        )
    if _is_canonical(n, indptr, indices):
        index_dtype = np.int32 if n < 2**31 else np.int64
        return Graph(indptr, indices.astype(index_dtype, copy=False), canonical=True)
    rows = np.repeat(np.arange(n, dtype=np.int64), steps)
    return _from_pairs(n, rows, indices)


def _is_canonical(n: int, indptr: np.ndarray, indices: np.ndarray) -> bool:
    """Whether valid CSR arrays are canonical: rows sorted without repeats, no loops,
    and equal to their transpose (scipy's C routines, linear time)."""
    data = np.ones(len(indices), dtype=np.int8)
    matrix = sp.csr_array((data, indices, indptr), shape=(n, n))
    if not matrix.has_canonical_format or matrix.diagonal().any():
        return False
    transpose = matrix.T.tocsr()  # rows come out sorted
    return np.array_equal(transpose.indptr, indptr) and np.array_equal(transpose.indices, indices)


def _from_networkx(graph: Any) -> Graph:
    n = graph.number_of_nodes()
    nodes = list(graph.nodes)
    if not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in nodes):
        raise InputError(
            "networkx graph nodes must be the integers 0..n-1; relabel with "
            "networkx.convert_node_labels_to_integers"
        )
    if n and (min(nodes) != 0 or max(nodes) != n - 1):
        raise InputError(
            f"networkx graph nodes must be the integers 0..{n - 1}, got range "
            f"{min(nodes)}..{max(nodes)}; relabel with networkx.convert_node_labels_to_integers"
        )
    edges = np.array([(u, v) for u, v in graph.edges()], dtype=np.int64).reshape(-1, 2)
    return _from_pairs(n, edges[:, 0], edges[:, 1])


def as_graph(graph: Any) -> Graph:
    """The canonical :class:`Graph` of any accepted graph form.

    Parameters
    ----------
    graph : Graph, tuple, scipy.sparse matrix or networkx.Graph
        A :class:`Graph`, ``(indptr, indices)``, a square sparse adjacency matrix,
        or a networkx graph with nodes ``0..n-1``.

    Returns
    -------
    Graph
        With ``canonical=True``: symmetric, deduplicated, rows sorted, no self
        loops. A canonical input is returned as it is (no check); CSR arrays that
        are already canonical are kept (a linear check), others are rebuilt.

    Raises
    ------
    InputError
        If the graph is malformed; the message says what is wrong.
    """
    if isinstance(graph, Graph):
        return graph if graph.canonical else _from_csr_arrays(graph.indptr, graph.indices)
    if sp.issparse(graph):
        return _from_matrix(graph)
    if hasattr(graph, "adj") and hasattr(graph, "number_of_nodes"):
        return _from_networkx(graph)
    if isinstance(graph, (tuple, list)) and len(graph) == 2:
        return _from_csr_arrays(*graph)
    raise InputError(
        "graph must be a Graph, (indptr, indices) CSR arrays, a scipy.sparse matrix or a "
        f"networkx graph, got {type(graph).__name__}"
    )


def gather_rows(indptr: np.ndarray, indices: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Concatenate the neighbour lists of ``rows`` without a Python loop."""
    starts = indptr[rows]
    lengths = indptr[rows + 1] - starts
    total = int(lengths.sum())
    if total == 0:
        return indices[:0]
    # Position k of the output reads indices[starts[row(k)] + (k - first(row(k)))].
    shift = starts - (np.cumsum(lengths) - lengths)
    return indices[np.repeat(shift, lengths) + np.arange(total)]


def check_independent(graph: Graph, vertices: np.ndarray) -> None:
    """Raise :class:`CertificationError` unless ``vertices`` is an independent set.

    An explicit check (not ``assert``), so it also runs under ``python -O``.
    """
    n = graph.n
    if vertices.size:
        if vertices.min() < 0 or vertices.max() >= n:
            raise CertificationError("independent set holds a vertex outside 0..n-1")
        if np.unique(vertices).size != vertices.size:
            raise CertificationError("independent set lists a vertex twice")
    if edge_inside(graph, vertices) is not None:
        raise CertificationError("solver returned a set that is not independent")


def edge_inside(graph: Graph, vertices: np.ndarray) -> tuple[int, int] | None:
    """The first edge ``(u, v)`` with both ends among the distinct in-range
    ``vertices`` (``u`` in their order), or None: they are independent."""
    member = np.zeros(graph.n, dtype=bool)
    member[vertices] = True
    neighbours = gather_rows(graph.indptr, graph.indices, vertices)
    inside = np.flatnonzero(member[neighbours])
    if not inside.size:
        return None
    owner = np.repeat(vertices, graph.indptr[vertices + 1] - graph.indptr[vertices])
    return int(owner[inside[0]]), int(neighbours[inside[0]])


def checked_start(graph: Graph, start: Any) -> np.ndarray:
    """A caller's independent set (a start, an incumbent) as sorted unique vertices,
    or :class:`InputError` naming what is wrong (a bad index, two adjacent vertices)."""
    vertices = np.asarray(start)
    if vertices.size and not np.issubdtype(vertices.dtype, np.integer):
        raise InputError(f"start must hold integer vertex indices, got dtype {vertices.dtype}")
    vertices = vertices.astype(np.int64).reshape(-1)
    if vertices.size and (vertices.min() < 0 or vertices.max() >= graph.n):
        bad = vertices[(vertices < 0) | (vertices >= graph.n)][0]
        raise InputError(f"start vertex {int(bad)} is not a vertex (expected 0..{graph.n - 1})")
    vertices = np.unique(vertices)
    member = np.zeros(graph.n, dtype=bool)
    member[vertices] = True
    lengths = graph.indptr[vertices + 1] - graph.indptr[vertices]
    owners = np.repeat(vertices, lengths)
    others = gather_rows(graph.indptr, graph.indices, vertices)
    clash = member[others]
    if clash.any():
        k = int(np.argmax(clash))
        raise InputError(
            f"start is not independent: vertices {int(owners[k])} and {int(others[k])} are adjacent"
        )
    return vertices
