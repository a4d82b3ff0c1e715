"""Intersection graph of valid quads: an edge joins two quads whose interiors meet.

All quads here are *valid* (strictly convex, counter-clockwise, no point of
S in the closed quad besides its 4 vertices).  Two ways to build the graph,
proved equal by the tests, sharing only the exact predicates:

``method="vectorized"`` (default)
    Two rules, which together decide every pair exactly:

    * **shared vertex** (any two convex quads with a common vertex p): near p
      each quad *is* the open sector of its interior angle at p, and lies in
      that sector's closure, so the interiors meet iff the two sectors do —
      three orientation signs of the edge directions at p (see
      ``_shared_vertex_keys``).  Corner pairs are enumerated per point.
    * **no shared vertex**: the interiors meet iff an edge of one properly
      crosses an edge of the other (argument below).  The distinct edges go
      through a bucket grid over their bounding boxes in *rank* space (each
      coordinate replaced by its exact rank, so bucketing never rounds), the
      crossing is decided by exact orientations (int64 when
      ``PointSet.int64_safe``, else :func:`exactquads.predicates.orient2d`),
      and each crossing edge pair is expanded to the quads through its edges.

    Each pair sharing a vertex is tested once, at its smallest common
    vertex; crossings are kept only for pairs with no common vertex, so the
    two lists are disjoint and only the (short) crossing list needs a dedup.
    The CSR arrays are filled from the sorted keys in chunks: the memory is
    about 16 bytes per edge (the int64 keys and the int32 CSR indices).

``method="sweep"``
    The exact Bentley–Ottmann sweep of :mod:`exactquads.sweep` over the
    distinct quad edges, plus two combinatorial rules: identical quads, and
    an edge of one quad equal to a diagonal of the other (the unit square and
    (0,0), (1/2,-1), (1,0), (1,1)).

Why crossings, diagonals and identity suffice for valid quads P and Q: when
interiors meet and the boundary of Q enters int P, follow an edge of Q out
of int P; it leaves through the inside of an edge of P (a proper crossing,
since Q's vertices are not on P's boundary) or through two vertices of P (a
diagonal of P, equal to the edge since P's vertices are not inside Q's
edges); otherwise int P lies in int Q and P's vertices are Q's.  Touching and
collinear overlapping edges therefore add nothing, and with no common vertex
only the proper crossing remains.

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
from exactquads.points import PointSet, as_point_set, index_rows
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
#: Keys per chunk when the CSR arrays are filled.
_CSR_CHUNK = 1 << 21
_LOW = (1 << 32) - 1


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
        return cls.from_keys(n, _unique(_pair_keys(n, pairs[:, 0], pairs[:, 1])))

    @classmethod
    def from_keys(cls, n: int, keys: np.ndarray) -> QuadGraph:
        """Build from sorted distinct pair keys ``i * n + j`` with i < j.

        Row r lists its smaller neighbours (the pairs (i, r), in key order:
        sorted by i) and then its larger ones (the pairs (r, j), already in
        key order).  Two passes over the keys in chunks (degrees, then a
        stable scatter), so the memory is the keys and the CSR arrays.
        """
        keys = np.asarray(keys, dtype=np.int64)
        size = max(n, 1)
        up = np.zeros(n, dtype=np.int64)
        down = np.zeros(n, dtype=np.int64)
        chunks = range(0, len(keys), _CSR_CHUNK)
        for begin in chunks:
            low, high = np.divmod(keys[begin : begin + _CSR_CHUNK], size)
            up += np.bincount(low, minlength=n)
            down += np.bincount(high, minlength=n)
        indptr = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(up + down, out=indptr[1:])
        indices = np.empty(2 * len(keys), dtype=np.int32 if n < 2**31 else np.int64)
        # key k = (r, j) is entry k - (keys before row r) of row r's larger neighbours
        up_start = indptr[:-1] + down - (np.cumsum(up) - up)
        del up, down
        fill = indptr[:-1].copy()  # next free slot among each row's smaller neighbours
        for begin in chunks:
            low, high = np.divmod(keys[begin : begin + _CSR_CHUNK], size)
            indices[up_start[low] + np.arange(begin, begin + len(low), dtype=np.int64)] = high
            # row `high` gets `low`; stable order keeps each row's `low` ascending
            order, rows = _sort_by(high, n)
            del high
            heads = np.flatnonzero(_starts(rows))
            sizes = np.diff(np.append(heads, len(rows)))
            rank = np.arange(len(rows), dtype=np.int64) - np.repeat(heads, sizes)
            indices[fill[rows] + rank] = low[order]
            fill[rows[heads]] += sizes
        return cls(indptr, indices)


# ------------------------------------------------------------------ input


def _prepare(points: Any, quads: Any) -> tuple[PointSet, np.ndarray]:
    ps = points if isinstance(points, PointSet) else as_point_set(points)
    array = index_rows(quads, 4, count=ps.n)
    if not len(array):
        return ps, array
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


# ---------------------------------------------------------------- helpers


def _block_ranks(counts: np.ndarray) -> np.ndarray:
    """For blocks of the given sizes laid end to end: each slot's rank in its block."""
    starts = np.cumsum(counts) - counts
    return np.arange(int(counts.sum()), dtype=np.int64) - np.repeat(starts, counts)


def _sort_by(values: np.ndarray, bound: int) -> tuple[np.ndarray, np.ndarray]:
    """(order, values[order]) for integers 0 <= values < bound; stable (ties in
    position order).

    Packs the position into the key when it fits in int64 and sorts the keys:
    numpy's default sort is several times faster than ``argsort`` (and than
    any stable sort) here.
    """
    count = len(values)
    if bound * max(count, 1) < 2**62:
        key = values.astype(np.int64) * count + np.arange(count, dtype=np.int64)
        key.sort()
        ordered, order = np.divmod(key, max(count, 1))
        return order, ordered
    order = np.argsort(values, kind="stable")
    return order, values[order]


def _starts(ordered: np.ndarray) -> np.ndarray:
    """Boolean mask of the first entry of every run of equal values."""
    start = np.empty(len(ordered), dtype=bool)
    if len(ordered):
        start[0] = True
        np.not_equal(ordered[1:], ordered[:-1], out=start[1:])
    return start


def _unique(keys: np.ndarray) -> np.ndarray:
    """Sorted distinct values (``np.unique`` without its overhead: numpy 2.4's
    ``np.unique`` took 8 s on 6.2M int64 keys that sort in 0.1 s)."""
    keys = np.sort(keys)
    return keys[_starts(keys)]


def _after(ordered: np.ndarray) -> np.ndarray:
    """For sorted values: how many later entries hold the same value."""
    first = np.flatnonzero(_starts(ordered))
    sizes = np.diff(np.append(first, len(ordered)))
    return np.repeat(first + sizes - 1, sizes) - np.arange(len(ordered), dtype=np.int64)


def _runs(after: np.ndarray):
    """Yield chunks (k, l) of all position pairs k < l of a run of equal values
    (entry k pairs with k + 1 .. k + after[k]), about _CHUNK pairs a chunk."""
    total = np.cumsum(after)
    begin = 0
    while begin < len(after):
        base = int(total[begin - 1]) if begin else 0
        end = max(begin + 1, int(np.searchsorted(total, base + _CHUNK, side="right")))
        counts = after[begin:end]
        which = np.repeat(np.arange(begin, end, dtype=np.int64), counts)
        yield which, which + 1 + _block_ranks(counts)
        begin = end


def _pair_keys(m: int, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Key ``min * m + max`` of every quad pair."""
    return np.minimum(i, j) * m + np.maximum(i, j)


def _ranks(ps: PointSet) -> tuple[np.ndarray, np.ndarray]:
    """Dense exact rank of every point's x and y (order-preserving)."""
    ranks = []
    for column in (0, 1):
        values = ps.ints[:, column]
        order = np.argsort(values)
        rank = np.empty(len(values), dtype=np.int64)
        rank[order] = np.cumsum(_starts(values[order])) - 1
        ranks.append(rank)
    return ranks[0], ranks[1]


# ------------------------------------------------- pairs sharing a vertex


def _shared_vertex_keys(ps: PointSet, quads: np.ndarray) -> list[np.ndarray]:
    """Keys of the overlapping quad pairs that share a vertex, each pair once.

    At a common vertex p each quad coincides, near p, with the open sector of
    its interior angle (from the direction u to its next vertex, CCW, to the
    direction v to its previous vertex; less than 180 degrees), and lies in
    that sector's closure.  So the interiors meet iff the two open sectors do,
    which for sectors below 180 degrees happens iff they start on the same ray
    or one starts strictly inside the other: ``u2`` is strictly inside sector
    1 iff ``u1 x u2 > 0`` and ``u2 x v1 > 0``.  Two valid quads start on the
    same ray iff they have the same next vertex (a nearer point on the ray
    would lie on the other quad's edge); opposite rays (``u1 x u2 = 0``
    otherwise) start neither inside the other.  The rule gives the same answer
    at every common vertex, so a pair is tested only at its smallest common
    vertex: every key appears once (no dedup needed).
    """
    m = len(quads)
    order, p = _sort_by(quads.ravel(), ps.n)
    q, slot = np.divmod(order, 4)
    del order
    a, b = quads[q, (slot + 1) % 4], quads[q, (slot + 3) % 4]
    # the other three vertices of each corner's quad when smaller than p, else
    # -1 (first corner of a pair) or -2 (second): equal entries = a smaller
    # common vertex.  Both corners of a pair are in the same run of p: the
    # gathers below read nearby memory.
    smaller = []
    for other in (a, b, quads[q, (slot + 2) % 4]):
        below = other < p
        first = np.where(below, other, -1).astype(np.int32)
        smaller.append((first, np.where(below, other, -2).astype(np.int32)))
    del slot, below, first
    keys = []
    if ps.int64_safe:  # |coordinate differences| < 2**30: products below 2**61
        here = ps.ints[p]
        ux, uy = (ps.ints[a] - here).T.copy()
        vx, vy = (ps.ints[b] - here).T.copy()
        del here
    for i, j in _runs(_after(p)):
        later = np.zeros(len(i), dtype=bool)  # the pair has a common vertex below p
        for first, _ in smaller:
            left = first[i]
            for _, second in smaller:
                later |= left == second[j]
        i, j = i[~later], j[~later]
        if ps.int64_safe:
            turn = ux[i] * uy[j] - uy[i] * ux[j]  # u_i x u_j
            j_in_i = (turn > 0) & (ux[j] * vy[i] - uy[j] * vx[i] > 0)  # u_j x v_i
            i_in_j = (turn < 0) & (ux[i] * vy[j] - uy[i] * vx[j] > 0)  # u_i x v_j
        else:
            turn = orient2d(ps, p[i], a[i], a[j])
            j_in_i = (turn > 0) & (orient2d(ps, p[i], a[j], b[i]) > 0)
            i_in_j = (turn < 0) & (orient2d(ps, p[i], a[i], b[j]) > 0)
        meet = (a[i] == a[j]) | j_in_i | i_in_j
        keys.append(_pair_keys(m, q[i[meet]], q[j[meet]]))
    return keys


# ---------------------------------------------- pairs sharing no vertex


def _edge_table(quads: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distinct undirected quad edges (sorted index pairs, in key order), the
    4m (quad, slot) entries sorted by edge (entry 4q + s is the edge from
    vertex s to s + 1 of quad q), and where each distinct edge's entries begin
    (E + 1 offsets)."""
    ends = np.stack([quads, np.roll(quads, -1, axis=1)], axis=2).reshape(-1, 2)
    ends.sort(axis=1)
    entries, keys = _sort_by(ends[:, 0] * n + ends[:, 1], n * n)
    first = np.flatnonzero(_starts(keys))
    distinct = np.stack(np.divmod(keys[first], n), axis=1)
    return distinct, entries, np.append(first, len(keys))


def _edge_candidates(ps: PointSet, s: np.ndarray, t: np.ndarray):
    """Yield chunks (e, f) of the pairs of edges (s, t) with no common endpoint
    whose closed bounding boxes intersect, each pair once.

    A bucket grid over the boxes in rank space, cells about as large as a
    typical box; a pair is tested only in the cell holding the low corner of
    the two boxes' intersection (where the lower-left box corners of both
    lie in the cell's row or column).  All per-entry data is laid out in cell
    order, so the pair tests read nearby memory.
    """
    rx, ry = _ranks(ps)
    x0, x1 = np.minimum(rx[s], rx[t]), np.maximum(rx[s], rx[t])
    y0, y1 = np.minimum(ry[s], ry[t]), np.maximum(ry[s], ry[t])
    del rx, ry
    size_x = max(1, int(np.median(x1 - x0)))
    size_y = max(1, int(np.median(y1 - y0)))
    cx0, cx1, cy0, cy1 = x0 // size_x, x1 // size_x, y0 // size_y, y1 // size_y
    span = int(cy1.max()) + 1
    width = cy1 - cy0 + 1
    count = (cx1 - cx0 + 1) * width
    owner = np.repeat(np.arange(len(x0), dtype=np.int64), count)
    offset = _block_ranks(count)
    step = width[owner]
    cell = (cx0[owner] + offset // step) * span + cy0[owner] + offset % step
    del offset, step
    order, cell = _sort_by(cell, (int(cx1.max()) + 1) * span)
    owner = owner[order]
    del order
    column, row = np.divmod(cell, span)
    first_column, first_row = cx0[owner] == column, cy0[owner] == row
    del column, row
    bx0, bx1, by0, by1 = x0[owner], x1[owner], y0[owner], y1[owner]
    es, et = s[owner], t[owner]
    for k, l in _runs(_after(cell)):
        keep = (first_column[k] | first_column[l]) & (first_row[k] | first_row[l])
        k, l = k[keep], l[keep]
        keep = (bx0[k] <= bx1[l]) & (bx0[l] <= bx1[k]) & (by0[k] <= by1[l]) & (by0[l] <= by1[k])
        keep &= (es[k] != es[l]) & (es[k] != et[l]) & (et[k] != es[l]) & (et[k] != et[l])
        yield owner[k[keep]], owner[l[keep]]


def _crossing_keys(ps: PointSet, quads: np.ndarray) -> list[np.ndarray]:
    """Keys of the quad pairs with no common vertex and an edge of one properly
    crossing an edge of the other (with repeats: a pair crossing at several
    edge pairs).  A proper crossing makes interiors meet; for valid quads with
    no common vertex it is also necessary (module notes).  Pairs with a common
    vertex are left to the sector rule."""
    m = len(quads)
    distinct, entries, first = _edge_table(quads, ps.n)
    owner, degree, first = entries // 4, np.diff(first), first[:-1]
    s, t = distinct[:, 0], distinct[:, 1]
    # per entry (in edge order) the quad's two vertices off the edge, packed
    slot = entries % 4
    rest = quads[owner, (slot + 2) % 4] << 32 | quads[owner, (slot + 3) % 4]
    del entries, slot
    if ps.int64_safe:  # orientation dx * (y - sy) - dy * (x - sx), terms < 2**60
        sx, sy = ps.ints[s].T.copy()
        dx, dy = (ps.ints[t] - ps.ints[s]).T.copy()

        def straddle(e: np.ndarray, f: np.ndarray) -> np.ndarray:
            """Endpoints of f strictly on both sides of the line of e."""
            ox, oy = sx[f] - sx[e], sy[f] - sy[e]
            left = dx[e] * oy - dy[e] * ox
            right = left + dx[e] * dy[f] - dy[e] * dx[f]
            return ((left > 0) & (right < 0)) | ((left < 0) & (right > 0))
    else:

        def straddle(e: np.ndarray, f: np.ndarray) -> np.ndarray:
            left = orient2d(ps, s[e], t[e], s[f])
            right = orient2d(ps, s[e], t[e], t[f])
            return left * right < 0

    keys = []
    for e, f in _edge_candidates(ps, s, t):  # a common endpoint rules out a proper crossing
        keep = straddle(e, f)
        e, f = e[keep], f[keep]
        keep = straddle(f, e)
        e, f = e[keep], f[keep]
        # every quad through e against every quad through f
        de, df = degree[e], degree[f]
        count = de * df
        which = np.repeat(np.arange(len(e), dtype=np.int64), count)
        rank = _block_ranks(count)
        step = df[which]
        pe = first[e[which]] + rank // step
        pf = first[f[which]] + rank % step
        del rank, step
        # pairs with a common vertex are left to the sector rule (e and f have
        # four distinct endpoints: compare the other vertices with everything)
        oe, of = rest[pe], rest[pf]
        xe, ye, xf, yf = oe >> 32, oe & _LOW, of >> 32, of & _LOW
        se, te, sf, tf = s[e][which], t[e][which], s[f][which], t[f][which]
        common = (xe == xf) | (xe == yf) | (ye == xf) | (ye == yf)
        common |= (xe == sf) | (xe == tf) | (ye == sf) | (ye == tf)
        common |= (se == xf) | (se == yf) | (te == xf) | (te == yf)
        apart = ~common
        keys.append(_pair_keys(m, owner[pe[apart]], owner[pf[apart]]))
    return keys


def _vectorized_keys(ps: PointSet, quads: np.ndarray) -> np.ndarray:
    """Sorted distinct keys: the sector rule's keys are distinct already and
    disjoint from the crossing keys (no common vertex), deduplicated apart."""
    crossing = _crossing_keys(ps, quads)
    keys = _shared_vertex_keys(ps, quads)
    if crossing:
        keys.append(_unique(np.concatenate(crossing)))
    del crossing
    if not keys:
        return np.zeros(0, dtype=np.int64)
    keys = np.concatenate(keys)
    keys.sort()  # in place: no second copy of the largest array
    return keys


# ------------------------------------------------------------------ sweep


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
    distinct, entries, first = _edge_table(quads, n)
    inverse = np.empty(4 * m, dtype=np.int64)  # distinct edge of every (quad, slot)
    inverse[entries] = np.repeat(np.arange(len(distinct), dtype=np.int64), np.diff(first))
    edge_keys = distinct[:, 0] * n + distinct[:, 1]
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


def _overlap_keys(points: Any, quads: Any, method: str) -> tuple[int, np.ndarray]:
    """(m, sorted distinct keys ``i * m + j``, i < j, of the overlapping pairs)."""
    _check_method(method)
    ps, quads = _prepare(points, quads)
    m = len(quads)
    if m < 2:
        return m, np.zeros(0, dtype=np.int64)
    if method == "vectorized":
        return m, _vectorized_keys(ps, quads)
    pairs = _sweep_pairs(ps, quads)
    return m, _unique(_pair_keys(m, pairs[:, 0], pairs[:, 1]))


def overlap_pairs(points: Any, quads: Any, *, method: str = "vectorized") -> np.ndarray:
    """Pairs ``(i, j)``, i < j, of quads whose interiors intersect, sorted.

    Parameters
    ----------
    points
        A PointSet (or anything ``as_point_set`` accepts); quads index its
        distinct points.
    quads
        (m, 4) rows, each a *valid* quad of the points (strictly convex,
        counter-clockwise, no other point in the closed quad): both methods
        rely on it (module notes).
    method
        ``"vectorized"`` or ``"sweep"``.
    """
    m, keys = _overlap_keys(points, quads, method)
    return np.stack(np.divmod(keys, max(m, 1)), axis=1)


def intersection_graph(points: Any, quads: Any, *, method: str = "vectorized") -> QuadGraph:
    """Intersection graph of valid quads: an edge iff their interiors intersect.

    Parameters
    ----------
    points
        A PointSet (or anything ``as_point_set`` accepts); quads index its
        distinct points.
    quads
        (m, 4) point indices, each row a *valid* quad: strictly convex,
        counter-clockwise, no other point of the set in the closed quad (the
        output of :mod:`exactquads.candidates`).  Convexity and orientation
        are checked; emptiness is assumed (checking it costs more than the
        graph).
    method
        ``"vectorized"`` (shared-vertex sector rule + grid broad phase over the
        distinct edges with exact crossing tests) or ``"sweep"`` (exact
        Bentley–Ottmann over the quad edges); see the module notes.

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
    The vectorized path costs ``O(sum_p d_p**2 + c + k log k)``: ``d_p`` quads
    at point ``p`` (3 exact signs per corner pair), ``c`` pairs of edge boxes
    sharing a grid cell (4 signs each), and ``k`` pair keys sorted once.
    """
    m, keys = _overlap_keys(points, quads, method)
    return QuadGraph.from_keys(m, keys)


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
