"""Input normalisation for the MIS solvers: any accepted graph -> one symmetric CSR form.

Accepted inputs (the graph is undirected; an edge listed in one direction only counts):

- a pair ``(indptr, indices)`` of integer arrays in CSR layout (``n = len(indptr) - 1``);
- a ``scipy.sparse`` matrix or array (any format), square; stored nonzeros are edges;
- a networkx graph whose nodes are the integers ``0..n-1``.

Self loops are rejected (a vertex adjacent to itself is in no independent set, and
silently dropping the loop would change the problem). Everything wrong raises
:class:`exactquads.errors.InputError` with a message naming the problem.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

from exactquads.errors import CertificationError, InputError

__all__ = ["CSRGraph", "to_csr_graph", "gather_rows", "check_independent"]


@dataclass(frozen=True)
class CSRGraph:
    """A simple undirected graph: symmetric CSR, sorted rows, no duplicates, no loops.

    Attributes
    ----------
    indptr : numpy.ndarray
        int64, length ``n + 1``.
    indices : numpy.ndarray
        int32 (int64 if ``n >= 2**31``) neighbour lists, each row sorted.
    """

    indptr: np.ndarray
    indices: np.ndarray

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

    def to_scipy(self) -> sp.csr_array:
        """The adjacency matrix as a ``scipy.sparse.csr_array`` of int8 ones."""
        data = np.ones(len(self.indices), dtype=np.int8)
        return sp.csr_array((data, self.indices, self.indptr), shape=(self.n, self.n))


def _from_matrix(matrix: Any) -> CSRGraph:
    if matrix.ndim != 2 or matrix.shape[0] != matrix.shape[1]:
        raise InputError(f"adjacency matrix must be square, got shape {matrix.shape}")
    n = matrix.shape[0]
    coo = sp.coo_array(matrix)
    rows = np.asarray(coo.row, dtype=np.int64)
    cols = np.asarray(coo.col, dtype=np.int64)
    nonzero = np.asarray(coo.data) != 0
    return _from_pairs(n, rows[nonzero], cols[nonzero])


def _from_pairs(n: int, rows: np.ndarray, cols: np.ndarray) -> CSRGraph:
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
    return CSRGraph(indptr=indptr, indices=tails.astype(index_dtype, copy=False))


def _from_csr_arrays(indptr: Any, indices: Any) -> CSRGraph:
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
    rows = np.repeat(np.arange(n, dtype=np.int64), steps)
    return _from_pairs(n, rows, indices)


def _from_networkx(graph: Any) -> CSRGraph:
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


def to_csr_graph(graph: Any) -> CSRGraph:
    """Normalise any accepted graph form to a :class:`CSRGraph`.

    Parameters
    ----------
    graph : tuple, scipy.sparse matrix, networkx.Graph or CSRGraph
        ``(indptr, indices)``, a square sparse adjacency matrix, or a networkx graph
        with nodes ``0..n-1``.

    Returns
    -------
    CSRGraph
        Symmetric, deduplicated, rows sorted, no self loops.

    Raises
    ------
    InputError
        If the graph is malformed; the message says what is wrong.
    """
    if isinstance(graph, CSRGraph):
        return graph
    if sp.issparse(graph):
        return _from_matrix(graph)
    if hasattr(graph, "adj") and hasattr(graph, "number_of_nodes"):
        return _from_networkx(graph)
    if isinstance(graph, (tuple, list)) and len(graph) == 2:
        return _from_csr_arrays(*graph)
    raise InputError(
        "graph must be (indptr, indices) CSR arrays, a scipy.sparse matrix or a "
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


def check_independent(graph: CSRGraph, vertices: np.ndarray) -> None:
    """Raise :class:`CertificationError` unless ``vertices`` is an independent set.

    An explicit check (not ``assert``), so it also runs under ``python -O``.
    """
    n = graph.n
    if vertices.size:
        if vertices.min() < 0 or vertices.max() >= n:
            raise CertificationError("independent set holds a vertex outside 0..n-1")
        if np.unique(vertices).size != vertices.size:
            raise CertificationError("independent set lists a vertex twice")
    member = np.zeros(n, dtype=bool)
    member[vertices] = True
    neighbours = gather_rows(graph.indptr, graph.indices, vertices)
    if member[neighbours].any():
        raise CertificationError("solver returned a set that is not independent")
