"""Intersection graph of convex quads: an edge joins two quads whose interiors meet.

Two ways to build it, proved equal by the tests:

``method="vectorized"`` (default)
    A bucket grid over the quads' bounding boxes in *rank* space (each
    coordinate replaced by its exact rank among the points, so bucketing
    never rounds), candidate pairs generated per cell with numpy (each pair
    in exactly one cell: the one holding the low corner of the two boxes'
    intersection), open-box overlap, then the exact separating-axis test.
    Two convex polygons have disjoint interiors iff the line of some edge of
    one of them weakly separates them (every vertex of the other on the
    closed outer side); all signs come from :func:`exactquads.predicates.orient2d`.
    Works for any strictly convex quads, valid or not.

``method="sweep"``
    The exact Bentley–Ottmann sweep of :mod:`exactquads.sweep` over the
    distinct quad edges.  Two *valid* quads (no point of S in the closed
    quad besides its vertices) have intersecting interiors iff an edge of
    one properly crosses an edge of the other, or they are the same quad,
    or an edge of one is a diagonal of the other (the unit square and
    (0,0), (1/2,-1), (1,0), (1,1)): when interiors meet and the boundary of
    Q enters int P, follow an edge of Q out of int P; it leaves through the
    inside of an edge of P (a proper crossing, since Q's vertices are not on
    P's boundary) or through two vertices of P (a diagonal of P, equal to
    the edge since P's vertices are not inside Q's edges); otherwise int P
    lies in int Q and P's vertices are Q's.  Touching and collinear
    overlapping edges therefore add nothing.  This path needs valid quads.

Examples
--------
>>> from exactquads.points import as_point_set
>>> ps = as_point_set([(0, 0), (2, 0), (2, 2), (0, 2), (1, -2), (3, 1)])
>>> g = intersection_graph(ps, [[0, 1, 2, 3], [0, 4, 1, 2], [1, 5, 2, 3]])
>>> g.pairs().tolist()
[[0, 1], [0, 2], [1, 2]]
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import scipy.sparse as sp

from exactquads.errors import InputError
from exactquads.points import PointSet, as_point_set
from exactquads.predicates import orient2d

__all__ = [
    "METHODS",
    "QuadGraph",
    "diagonal_cliques",
    "intersection_graph",
    "overlap_pairs",
]

METHODS = ("vectorized", "sweep")

#: Candidate pairs tested per chunk (bounds memory: about 1 kB per pair at peak).
_CHUNK = 65_536


class QuadGraph(NamedTuple):
    """Symmetric CSR adjacency of the quads (rows sorted, no loops).

    A plain ``(indptr, indices)`` pair, so it can be passed directly to the
    :mod:`exactquads.mis` solvers.
    """

    indptr: np.ndarray
    indices: np.ndarray

    @property
    def n(self) -> int:
        """Number of nodes (quads)."""
        return len(self.indptr) - 1

    @property
    def m(self) -> int:
        """Number of edges."""
        return len(self.indices) // 2

    def degrees(self) -> np.ndarray:
        """Degree of every node."""
        return np.diff(self.indptr)

    def pairs(self) -> np.ndarray:
        """The edges as an (m, 2) array of rows ``i < j``, sorted."""
        rows = np.repeat(np.arange(self.n, dtype=np.int64), self.degrees())
        upper = rows < self.indices
        return np.stack([rows[upper], self.indices[upper].astype(np.int64)], axis=1)

    def to_scipy(self) -> sp.csr_array:
        """The adjacency matrix as a ``scipy.sparse.csr_array`` of int8 ones."""
        data = np.ones(len(self.indices), dtype=np.int8)
        return sp.csr_array((data, self.indices, self.indptr), shape=(self.n, self.n))

    @classmethod
    def from_pairs(cls, n: int, pairs: np.ndarray) -> QuadGraph:
        """Build from undirected pairs (any order, duplicates allowed, no loops)."""
        pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        key = np.concatenate([pairs[:, 0] * n + pairs[:, 1], pairs[:, 1] * n + pairs[:, 0]])
        key = np.unique(key)
        heads, tails = np.divmod(key, max(n, 1))
        indptr = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(np.bincount(heads, minlength=n), out=indptr[1:])
        dtype = np.int32 if n < 2**31 else np.int64
        return cls(indptr, tails.astype(dtype))


# ------------------------------------------------------------------ input


def _prepare(points: Any, quads: Any) -> tuple[PointSet, np.ndarray]:
    ps = points if isinstance(points, PointSet) else as_point_set(points)
    array = np.asarray(quads)
    if array.size == 0:
        return ps, np.zeros((0, 4), dtype=np.int64)
    if array.ndim != 2 or array.shape[1] != 4:
        raise InputError(f"quads must be an (m, 4) array of point indices, got shape {array.shape}")
    if array.dtype.kind not in "iu":
        raise InputError(f"quads must hold integer point indices, got dtype {array.dtype}")
    array = array.astype(np.int64)
    bad = (array < 0) | (array >= ps.n)
    if bad.any():
        row = int(np.flatnonzero(bad.any(axis=1))[0])
        raise InputError(
            f"quad {row} {array[row].tolist()} has an index outside 0..{ps.n - 1} "
            "(quads index the distinct points of the PointSet)"
        )
    turns = np.min(
        [orient2d(ps, array[:, i], array[:, (i + 1) % 4], array[:, (i + 2) % 4]) for i in range(4)],
        axis=0,
    )
    if (turns <= 0).any():
        row = int(np.flatnonzero(turns <= 0)[0])
        raise InputError(
            f"quad {row} {array[row].tolist()} is not strictly convex and counter-clockwise"
        )
    return ps, array


def _check_method(method: str) -> None:
    if method not in METHODS:
        raise InputError(f"method must be one of {', '.join(map(repr, METHODS))}, not {method!r}")


# ------------------------------------------------------------ broad phase


def _ranks(ps: PointSet) -> tuple[np.ndarray, np.ndarray]:
    """Dense exact rank of every point's x and y (order-preserving)."""
    rx = np.unique(ps.ints[:, 0], return_inverse=True)[1].ravel().astype(np.int64)
    ry = np.unique(ps.ints[:, 1], return_inverse=True)[1].ravel().astype(np.int64)
    return rx, ry


def _candidate_pairs(ps: PointSet, quads: np.ndarray):
    """Yield chunks (i, j) of quad pairs whose bounding boxes overlap with positive
    area (a necessary condition for intersecting interiors), each pair once."""
    rx, ry = _ranks(ps)
    qx, qy = rx[quads], ry[quads]
    x0, x1, y0, y1 = qx.min(axis=1), qx.max(axis=1), qy.min(axis=1), qy.max(axis=1)
    # cells about as large as a typical box, so a box meets about 4 cells
    size_x = max(1, int(np.median(x1 - x0)))
    size_y = max(1, int(np.median(y1 - y0)))
    cx0, cx1, cy0, cy1 = x0 // size_x, x1 // size_x, y0 // size_y, y1 // size_y
    span = int(cy1.max()) + 1
    width = cy1 - cy0 + 1
    count = (cx1 - cx0 + 1) * width
    owner = np.repeat(np.arange(len(quads), dtype=np.int64), count)
    offset = np.arange(len(owner), dtype=np.int64) - np.repeat(np.cumsum(count) - count, count)
    cell = (cx0[owner] + offset // width[owner]) * span + cy0[owner] + offset % width[owner]
    order = np.argsort(cell, kind="stable")
    owner, cell = owner[order], cell[order]
    del offset, order
    # entry k pairs with the entries after it in its cell
    first = np.flatnonzero(np.concatenate([[True], cell[1:] != cell[:-1]]))
    sizes = np.diff(np.concatenate([first, [len(cell)]]))
    after = np.repeat(first + sizes, sizes) - np.arange(len(cell)) - 1
    total = np.cumsum(after)
    begin = 0
    while begin < len(after):
        base = int(total[begin - 1]) if begin else 0
        end = max(begin + 1, int(np.searchsorted(total, base + _CHUNK, side="right")))
        counts = after[begin:end]
        which = np.repeat(np.arange(begin, end, dtype=np.int64), counts)
        partner = (
            which
            + 1
            + (
                np.arange(len(which), dtype=np.int64)
                - np.repeat(np.cumsum(counts) - counts, counts)
            )
        )
        i, j = owner[which], owner[partner]
        here = cell[which]
        keep = (np.maximum(cx0[i], cx0[j]) * span + np.maximum(cy0[i], cy0[j])) == here
        keep &= (x0[i] < x1[j]) & (x0[j] < x1[i]) & (y0[i] < y1[j]) & (y0[j] < y1[i])
        yield i[keep], j[keep]
        begin = end


# ----------------------------------------------------------- narrow phase


def _interiors_meet(ps: PointSet, quads: np.ndarray, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Exact separating-axis test: True where quads i and j have intersecting interiors."""
    alive = np.arange(len(i), dtype=np.int64)
    for first, second in ((i, j), (j, i)):
        for e in range(4):
            if not len(alive):
                break
            P, Q = quads[first[alive]], quads[second[alive]]
            a, b = P[:, e], P[:, (e + 1) % 4]
            # separated when every vertex of Q is on the closed right of edge ab
            high = orient2d(ps, a, b, Q[:, 0])
            for t in range(1, 4):
                high = np.maximum(high, orient2d(ps, a, b, Q[:, t]))
            alive = alive[high > 0]
    meets = np.zeros(len(i), dtype=bool)
    meets[alive] = True
    return meets


def _interiors_meet_int64(
    ps: PointSet, quads: np.ndarray, i: np.ndarray, j: np.ndarray
) -> np.ndarray:
    """The same test, dense over all 32 signs, with per-edge line coefficients
    precomputed in int64 (exact for coordinates below 2**30: every term of
    ``DX * y - DY * x - W`` is below 2**61 in size)."""
    table = _line_table(ps, quads)
    A, B = table[i], table[j]
    return _dense_meet(A, B) & _dense_meet(B, A)


def _line_table(ps: PointSet, quads: np.ndarray) -> np.ndarray:
    """(m, 20) int64 rows: x, y of the 4 vertices, then DX, DY, W of the 4 edges."""
    X, Y = ps.ints[quads, 0], ps.ints[quads, 1]
    DX = np.roll(X, -1, axis=1) - X
    DY = np.roll(Y, -1, axis=1) - Y
    W = DX * Y - DY * X  # edge line: DX * y - DY * x - W > 0 strictly on its left
    return np.ascontiguousarray(np.concatenate([X, Y, DX, DY, W], axis=1))


def _dense_meet(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """No edge line of the quads in A separates the quads in B (rows of _line_table)."""
    values = A[:, 8:12, None] * B[:, None, 4:8] - A[:, 12:16, None] * B[:, None, 0:4]
    values -= A[:, 16:20, None]
    return (values > 0).any(axis=2).all(axis=1)


def _shared_vertices(P: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Shared vertex counts, and whether some edge is shared with the same direction
    (rows of CCW quads)."""
    equal = P[:, :, None] == Q[:, None, :]
    shared = equal.sum(axis=(1, 2))
    # directed edge P[k] -> P[k+1] equals Q[l] -> Q[l+1]
    same = (equal & np.roll(np.roll(equal, -1, axis=1), -1, axis=2)).any(axis=(1, 2))
    return shared, same


def _settle_by_sharing(quads: np.ndarray, i: np.ndarray, j: np.ndarray):
    """Decide pairs sharing 2 or more vertices combinatorially (no arithmetic).

    Returns (decided, meets).  Sharing 3 or 4 vertices: both quads contain the
    triangle of three shared points, they overlap.  Sharing exactly u and v:
    if uv is a diagonal of either quad they overlap (a diagonal passes through
    the interior, and the other quad has interior on at least one side of it
    right next to uv); if uv is an edge of both, CCW quads lie left of their
    own edge direction, so they overlap iff both run u -> v the same way.
    """
    shared, same = _shared_vertices(quads[i], quads[j])
    decided = shared >= 2
    meets = shared >= 3
    two = shared == 2
    # uv is an edge of both with opposite directions: separated; every other
    # 2-sharing case (same direction, or a diagonal in either) overlaps
    P, Q = quads[i[two]], quads[j[two]]
    reversed_edge = (
        (P[:, :, None] == np.roll(Q, -1, axis=1)[:, None, :])
        & (np.roll(P, -1, axis=1)[:, :, None] == Q[:, None, :])
    ).any(axis=(1, 2))
    meets[two] = same[two] | ~reversed_edge
    return decided, meets


def _vectorized_pairs(ps: PointSet, quads: np.ndarray) -> np.ndarray:
    table = _line_table(ps, quads) if ps.int64_safe else None
    found = []
    for i, j in _candidate_pairs(ps, quads):
        decided, meets = _settle_by_sharing(quads, i, j)
        rest = np.flatnonzero(~decided)
        if table is not None:
            A, B = table[i[rest]], table[j[rest]]
            meets[rest] = _dense_meet(A, B) & _dense_meet(B, A)
        else:
            meets[rest] = _interiors_meet(ps, quads, i[rest], j[rest])
        found.append(np.stack([i[meets], j[meets]], axis=1))
    return np.concatenate(found) if found else np.zeros((0, 2), dtype=np.int64)


# ------------------------------------------------------------------ sweep


def _edge_table(quads: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distinct undirected quad edges (as sorted index pairs), and for each of the
    4m (quad, edge slot) entries its distinct edge number; plus the edge keys."""
    edges = np.stack([quads, np.roll(quads, -1, axis=1)], axis=2).reshape(-1, 2)
    edges = np.sort(edges, axis=1)
    keys = edges[:, 0] * n + edges[:, 1]
    unique_keys, inverse = np.unique(keys, return_inverse=True)
    distinct = np.stack(np.divmod(unique_keys, n), axis=1)
    return distinct, inverse.ravel(), unique_keys


def _join(left: np.ndarray, right: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All (a, b) with left[a] == right[b] (integer keys), vectorised."""
    order = np.argsort(right, kind="stable")
    sorted_right = right[order]
    lo = np.searchsorted(sorted_right, left, side="left")
    hi = np.searchsorted(sorted_right, left, side="right")
    counts = hi - lo
    a = np.repeat(np.arange(len(left), dtype=np.int64), counts)
    rank = np.arange(len(a), dtype=np.int64) - np.repeat(np.cumsum(counts) - counts, counts)
    return a, order[lo[a] + rank]


def _sweep_pairs(ps: PointSet, quads: np.ndarray) -> np.ndarray:
    from exactquads.sweep import intersections, pairs_array

    m, n = len(quads), ps.n
    distinct, inverse, edge_keys = _edge_table(quads, n)
    owner = np.repeat(np.arange(m, dtype=np.int64), 4)
    coordinates = ps.ints[distinct].reshape(-1, 4)
    segment_pairs, relations = pairs_array(intersections(coordinates.tolist()))
    crossing = segment_pairs[relations == "cross"]
    found = []
    if len(crossing):
        # element pairs through each crossing edge pair: join edge -> owning quads
        a, qa = _join(crossing[:, 0], inverse)
        b, qb = _join(crossing[a, 1], inverse)
        found.append(np.stack([owner[qa[b]], owner[qb]], axis=1))
    # an edge of one quad equal to a diagonal of another
    diagonals = np.sort(np.concatenate([quads[:, [0, 2]], quads[:, [1, 3]]]), axis=1)
    d, e = _join(diagonals[:, 0] * n + diagonals[:, 1], edge_keys[inverse])
    found.append(np.stack([np.tile(np.arange(m), 2)[d], owner[e]], axis=1))
    # identical quads (same points: a set of 4 points has one convex order)
    key = np.sort(quads, axis=1)
    _, group = np.unique(key, axis=0, return_inverse=True)
    u, v = _join(group.ravel(), group.ravel())
    found.append(np.stack([u, v], axis=1))
    pairs = np.concatenate(found)
    return pairs[pairs[:, 0] != pairs[:, 1]]


# ----------------------------------------------------------------- public


def overlap_pairs(points: Any, quads: Any, *, method: str = "vectorized") -> np.ndarray:
    """Pairs ``(i, j)``, i < j, of quads whose interiors intersect, sorted.

    Parameters
    ----------
    points
        A PointSet (or anything ``as_point_set`` accepts); quads index its
        distinct points.
    quads
        (m, 4) rows, each strictly convex and counter-clockwise.
    method
        ``"vectorized"`` (any convex quads) or ``"sweep"`` (valid quads only).
    """
    _check_method(method)
    ps, quads = _prepare(points, quads)
    if len(quads) < 2:
        return np.zeros((0, 2), dtype=np.int64)
    pairs = _vectorized_pairs(ps, quads) if method == "vectorized" else _sweep_pairs(ps, quads)
    pairs = np.sort(pairs, axis=1)
    m = len(quads)
    key = np.unique(pairs[:, 0] * m + pairs[:, 1])
    return np.stack(np.divmod(key, m), axis=1)


def intersection_graph(points: Any, quads: Any, *, method: str = "vectorized") -> QuadGraph:
    """Intersection graph of convex quads: an edge iff their interiors intersect.

    Parameters
    ----------
    points
        A PointSet (or anything ``as_point_set`` accepts); quads index its
        distinct points.
    quads
        (m, 4) point indices, each row strictly convex and counter-clockwise.
    method
        ``"vectorized"`` (grid broad phase + exact separating axes; any convex
        quads) or ``"sweep"`` (exact Bentley–Ottmann over the quad edges;
        valid quads only, see the module notes).

    Returns
    -------
    QuadGraph
        CSR ``(indptr, indices)``; nodes are the rows of `quads`.

    Raises
    ------
    InputError
        On a bad shape, an index out of range, a row that is not strictly
        convex counter-clockwise, or an unknown method.

    Notes
    -----
    The vectorized path costs ``O(m log m + c)`` for ``c`` candidate pairs
    (pairs of boxes sharing a grid cell), each settled by at most 32 exact
    orientation signs; separated pairs usually leave after the first edges.
    """
    pairs = overlap_pairs(points, quads, method=method)
    return QuadGraph.from_pairs(len(np.asarray(quads).reshape(-1, 4)), pairs)


def diagonal_cliques(points: Any, quads: Any, graph: QuadGraph, *, min_size: int = 3) -> list:
    """Cliques of the intersection graph for exact independent-set solvers.

    For every distinct quad diagonal, the quads whose interior contains the
    diagonal's midpoint.  Why these are cliques: all of them contain one
    common point in their interiors, so any two have intersecting interiors.
    The midpoint of a diagonal of q is inside q, so each member overlaps q;
    candidates are therefore q and its graph neighbours, and each is tested
    exactly (doubled coordinates keep the midpoint on the integer grid).
    Every quad lies in the cliques of its own two diagonals.

    Returns
    -------
    list of numpy.ndarray
        Sorted, distinct cliques (node arrays) of at least `min_size` nodes.
    """
    ps, quads = _prepare(points, quads)
    m = len(quads)
    if m == 0:
        return []
    degree = np.diff(graph.indptr)
    # candidates (diagonal d of quad q, quad p) for p in {q} + N(q), both diagonals
    rows = np.repeat(np.arange(m, dtype=np.int64), degree)
    q = np.concatenate([np.arange(m, dtype=np.int64), rows])
    p = np.concatenate([np.arange(m, dtype=np.int64), graph.indices.astype(np.int64)])
    q, p = np.concatenate([q, q]), np.concatenate([p, p])
    slot = np.repeat([0, 1], len(q) // 2)
    P = ps.ints if ps.int64_safe or ps.ints.dtype == object else ps.ints.astype(object)
    n = ps.n
    keys, members = [], []
    for begin in range(0, len(q), 16 * _CHUNK):  # bounded memory
        cq, cp, cs = (v[begin : begin + 16 * _CHUNK] for v in (q, p, slot))
        ends = quads[cq[:, None], np.stack([cs, cs + 2], axis=1)]  # the diagonal's ends
        doubled = P[ends[:, 0]] + P[ends[:, 1]]  # 2 * midpoint, exact
        inside = np.ones(len(cq), dtype=bool)
        for e in range(4):
            a, b = P[quads[cp, e]], P[quads[cp, (e + 1) % 4]]
            det = (b[:, 0] - a[:, 0]) * (doubled[:, 1] - 2 * a[:, 1]) - (b[:, 1] - a[:, 1]) * (
                doubled[:, 0] - 2 * a[:, 0]
            )
            inside &= det > 0
        ends = np.sort(ends, axis=1)
        keys.append((ends[:, 0] * n + ends[:, 1])[inside])
        members.append(cp[inside])
    diagonal_key, p = np.concatenate(keys), np.concatenate(members)
    order = np.lexsort((p, diagonal_key))
    diagonal_key, p = diagonal_key[order], p[order]
    keep = np.concatenate([[True], (diagonal_key[1:] != diagonal_key[:-1]) | (p[1:] != p[:-1])])
    diagonal_key, p = diagonal_key[keep], p[keep]
    cuts = np.flatnonzero(diagonal_key[1:] != diagonal_key[:-1]) + 1
    groups = [g for g in np.split(p, cuts) if len(g) >= min_size]
    unique = {tuple(g.tolist()): g for g in groups}
    return [unique[k] for k in sorted(unique)]
