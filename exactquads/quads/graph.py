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
      crossing is decided by exact orientations (int64 when the kernel's
      :func:`~exactquads.geometry.kernel.route_for` proves it exact, else
      :func:`exactquads.geometry.predicates.orient2d`),
      and each crossing edge pair is expanded to the quads through its edges
      on the one side of each that makes the crossing the lowest point of
      the two quads' intersection (see ``_crossing_keys``).

    Both rules run on the points renumbered along a Z-order curve and the
    quads relabelled to match (``_spatial_order``): nearby data gets nearby
    numbers, so the gathers hit the cache (1e5 points: about 0.75x).

    Each pair sharing a vertex is tested once, at its smallest common
    vertex; each pair with no common vertex once, at its lowest crossing;
    so the two lists are disjoint and free of repeats: no dedup at all.
    The CSR arrays are filled from the sorted keys in chunks: the memory is
    about 16 bytes per edge (the int64 keys and the int32 CSR indices).

``method="sweep"``
    The exact Bentley–Ottmann sweep of :mod:`exactquads.geometry.sweep` over the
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
>>> from exactquads.geometry.points import as_point_set
>>> ps = as_point_set([(0, 0), (2, 0), (2, 2), (0, 2), (1, -2), (3, 1)])
>>> g = intersection_graph(ps, [[0, 1, 2, 3], [0, 4, 1, 2], [1, 5, 2, 3]])
>>> g.pairs().tolist()
[[0, 1], [0, 2], [1, 2]]
"""

from __future__ import annotations

import time
from concurrent.futures import Executor
from dataclasses import replace
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.kernel import Route, coordinate_bound, route_for
from exactquads.geometry.points import PointSet
from exactquads.geometry.predicates import orient2d
from exactquads.mis.graph import Graph
from exactquads.quads.validity import CallerRows, _ranks_within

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
#: Points with at most this many distinct smaller neighbours get exact 64-bit
#: vertex masks in the sector rule (at most 64; lower only to test the fallback).
_EXACT_RANKS = 64


#: The intersection graph's type: the :class:`exactquads.mis.graph.Graph` every
#: independent-set solver takes, built canonical (no check when solved).
QuadGraph = Graph


def _csr_from_keys(n: int, holder: list) -> Graph:
    """:meth:`Graph.from_keys` on ``holder = [keys]``, which it empties: the
    int64 keys are freed as soon as the int32 upper triangle is built."""
    return Graph.from_keys(n, holder)


# ------------------------------------------------------------------ input


def _prepare(points: Any, quads: Any) -> tuple[PointSet, np.ndarray]:
    """The distinct points and the quads as their rows, from the caller's points
    and rows (:class:`~exactquads.quads.validity.CallerRows`): a row naming one
    point twice is not strictly convex."""
    door = CallerRows(points)
    array = door.rows(quads, 4)
    if not len(array):
        return door.points, array
    g = door.given()
    turns = np.min(
        [orient2d(g, array[:, i], array[:, (i + 1) % 4], array[:, (i + 2) % 4]) for i in range(4)],
        axis=0,
    )
    if (turns <= 0).any():
        row = int(np.flatnonzero(turns <= 0)[0])
        raise InputError(
            f"quad {row} {array[row].tolist()} is not strictly convex and counter-clockwise"
        )
    return door.points, door.distinct(array)


def _check_method(method: str) -> None:
    if method not in METHODS:
        raise InputError(f"method must be one of {', '.join(map(repr, METHODS))}, not {method!r}")


# ---------------------------------------------------------------- helpers


def _sort_by(values: np.ndarray, bound: int) -> tuple[np.ndarray, np.ndarray]:
    """(order, values[order]) for integers 0 <= values < bound; stable (ties in
    position order).

    Packs the position into the low bits of the key when it fits in int64 and
    sorts the keys: numpy's default sort is several times faster than
    ``argsort`` (and than any stable sort) here, and shifts and masks unpack
    it faster than a division.
    """
    count = len(values)
    bits = max(count - 1, 0).bit_length()
    if int(bound) << bits <= 2**63:
        key = values.astype(np.int64) << bits
        key |= np.arange(count, dtype=np.int64)
        key.sort()
        return key & ((1 << bits) - 1), key >> bits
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
    return _ranges(np.arange(1, len(after) + 1, dtype=np.int64), after)


def _ranges(start: np.ndarray, count: np.ndarray):
    """Yield chunks (k, l) of the pairs k, l with start[k] <= l < start[k] +
    count[k], about _CHUNK pairs a chunk."""
    for rows, counts, l in _range_blocks(start, count):
        yield np.repeat(np.arange(rows.start, rows.stop, dtype=np.int64), counts), l


def _range_blocks(start: np.ndarray, count: np.ndarray):
    """:func:`_ranges` as (slice of k, count[k] over it, l): k itself is
    ``np.repeat(arange(slice), counts)``, for callers that repeat per-k data."""
    total = np.cumsum(count)
    begin = 0
    while begin < len(count):
        base = int(total[begin - 1]) if begin else 0
        end = max(begin + 1, int(np.searchsorted(total, base + _CHUNK, side="right")))
        counts = count[begin:end]
        l = np.repeat(start[begin:end] - (total[begin:end] - counts - base), counts)
        l += np.arange(len(l), dtype=np.int64)
        yield slice(begin, end), counts, l
        begin = end


def _labels(quad: np.ndarray, label: np.ndarray | None, dtype: Any) -> np.ndarray:
    """``label[quad]`` (or `quad` itself without a relabelling) as `dtype`."""
    return (quad if label is None else label[quad]).astype(dtype, copy=False)


def _pair_keys(m: int, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Key ``min * m + max`` of every quad pair."""
    key = np.minimum(i, j).astype(np.int64, copy=False)
    key *= m
    key += np.maximum(i, j)
    return key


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


def _shared_vertex_keys(
    ps: PointSet, quads: np.ndarray, label: np.ndarray | None = None
) -> list[np.ndarray]:
    """Keys of the overlapping quad pairs that share a vertex, each pair once:
    :func:`_angular_shared_keys` when int64 arithmetic is exact, else
    :func:`_pairwise_shared_keys` (same rule, same keys)."""
    if _int64_exact(ps, terms=2):
        return _angular_shared_keys(ps, quads, label)
    return _pairwise_shared_keys(ps, quads, label)


def _int64_exact(ps: PointSet, terms: int) -> bool:
    """Whether int64 evaluates polynomials of `terms` products of two coordinate
    differences of `ps` exactly (the kernel's FLOAT64 and INT64 routes)."""
    return route_for(coordinate_bound(ps.ints), terms) is not Route.PYTHON


def _smaller_others(others: tuple[np.ndarray, ...], p: np.ndarray) -> list:
    """Per corner at vertex p, each other vertex of its quad when smaller than p,
    else -1 (as the first corner of a pair) or -2 (as the second): equal entries
    mean a common vertex below p (see :func:`_common_below`)."""
    smaller = []
    for other in others:
        below = other < p
        smaller.append(
            (
                np.where(below, other, -1).astype(np.int32),
                np.where(below, other, -2).astype(np.int32),
            )
        )
    return smaller


def _common_below(smaller: list, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Whether corners i[k] and j[k] (at one vertex p) have a common vertex below p."""
    later = np.zeros(len(i), dtype=bool)
    for lower, _ in smaller:
        left = lower[i]
        for _, upper in smaller:
            later |= left == upper[j]
    return later


def _pairwise_shared_keys(
    ps: PointSet, quads: np.ndarray, label: np.ndarray | None = None
) -> list[np.ndarray]:
    """Keys of the overlapping quad pairs that share a vertex, each pair once,
    testing every pair of corners at every point.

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
    row = q if label is None else label[q]  # the caller's quad numbers, for the keys
    a, b = quads[q, (slot + 1) % 4], quads[q, (slot + 3) % 4]
    # the other three vertices of each corner's quad when smaller than p, else
    # -1 (first corner of a pair) or -2 (second): equal entries = a smaller
    # common vertex.  Both corners of a pair are in the same run of p: the
    # gathers below read nearby memory.
    smaller = _smaller_others((a, b, quads[q, (slot + 2) % 4]), p)
    del slot
    keys = []
    int64 = _int64_exact(ps, terms=2)  # the cross products below
    if int64:
        here = ps.ints[p]
        ux, uy = (ps.ints[a] - here).T.copy()
        vx, vy = (ps.ints[b] - here).T.copy()
        del here
    for i, j in _runs(_after(p)):
        later = _common_below(smaller, i, j)
        i, j = i[~later], j[~later]
        if int64:
            turn = ux[i] * uy[j] - uy[i] * ux[j]  # u_i x u_j
            j_in_i = (turn > 0) & (ux[j] * vy[i] - uy[j] * vx[i] > 0)  # u_j x v_i
            i_in_j = (turn < 0) & (ux[i] * vy[j] - uy[i] * vx[j] > 0)  # u_i x v_j
        else:
            turn = orient2d(ps, p[i], a[i], a[j])
            j_in_i = (turn > 0) & (orient2d(ps, p[i], a[j], b[i]) > 0)
            i_in_j = (turn < 0) & (orient2d(ps, p[i], a[i], b[j]) > 0)
        meet = (a[i] == a[j]) | j_in_i | i_in_j
        keys.append(_pair_keys(m, row[i[meet]], row[j[meet]]))
    return keys


def _angle_order(dx: np.ndarray, dy: np.ndarray, group: np.ndarray) -> np.ndarray:
    """Order of the entries by (group, exact angle of (dx, dy) in [0, 2 pi)), ties
    in entry order.  int64 vectors, none zero, whose cross products (2 terms)
    int64 computes exactly.

    The angle is ranked by the half-plane (angle below pi or not) and, inside
    it, by ``-dx / dy`` (``-inf`` when dy = 0), which increases with the angle.
    The float division is correctly rounded, hence monotone, so sorting by it
    can only fail to separate distinct angles, never swap them: entries with
    equal float keys are checked exactly (cross product 0 means the same
    direction), and a run holding two directions is re-sorted exactly.
    """
    upper = (dy > 0) | ((dy == 0) & (dx > 0))
    slope = np.full(len(dx), -np.inf)
    np.divide(-dx, dy, out=slope, where=dy != 0)  # int64 -> float64 exactly first
    major = group.astype(np.int64) * 2 + ~upper
    order = np.lexsort((slope, major))  # stable: ties keep entry order
    tied = (major[order[1:]] == major[order[:-1]]) & (slope[order[1:]] == slope[order[:-1]])
    left, right = order[:-1][tied], order[1:][tied]
    mixed = dx[left] * dy[right] - dy[left] * dx[right] != 0
    if mixed.any():
        _exact_runs(order, tied, np.flatnonzero(tied)[mixed], dx, dy)
    return order


def _exact_runs(order, tied, bad, dx, dy) -> None:
    """Re-sort, exactly and in place, the runs of `order` with equal float keys
    (``tied[k]``: entries k and k + 1 share them) that contain position ``bad``."""
    from functools import cmp_to_key

    def compare(e: int, f: int) -> int:
        cross = int(dx[e]) * int(dy[f]) - int(dy[e]) * int(dx[f])  # same half-plane
        if cross:
            return -1 if cross > 0 else 1
        return (e > f) - (e < f)

    starts = set()
    for k in bad.tolist():
        while k > 0 and tied[k - 1]:
            k -= 1
        starts.add(k)
    for k in sorted(starts):
        end = k + 1
        while end - 1 < len(tied) and tied[end - 1]:
            end += 1
        order[k:end] = sorted(order[k:end].tolist(), key=cmp_to_key(compare))


def _angular_shared_keys(
    ps: PointSet, quads: np.ndarray, label: np.ndarray | None = None
) -> list[np.ndarray]:
    """The sector rule of :func:`_pairwise_shared_keys`, output-sensitive.

    At each point p the corners' start directions u (to the next vertex) and
    end directions v (to the previous one) are sorted by exact angle; at equal
    angles ends come before starts, and starts keep corner order.  A corner j
    meets corner i in the rule's sense iff u_j lies strictly inside sector i
    (angularly after u_i and before v_i), or u_i inside sector j, or both
    start on one ray: so the corners that corner i lists are the starts after
    u_i and before v_i in that order (a contiguous, possibly wrapping, run),
    and each meeting pair at p is listed exactly once (a sector below 180
    degrees cannot hold the start of a sector that holds its own start; of
    two starts on one ray only the first lists the other).  Then, as there, a
    pair is kept only at its smallest common vertex.  The work is the number
    of meeting pairs, not of corner pairs.  Needs ``_int64_exact(ps, terms=2)``.
    """
    m = len(quads)
    corners = 4 * m
    vertex = quads.ravel()
    following = np.roll(quads, -1, axis=1).ravel()
    opposite = np.roll(quads, -2, axis=1).ravel()
    preceding = np.roll(quads, -3, axis=1).ravel()
    # entries 0..C-1: the end v of corner c; C..2C-1: the start u of corner c
    # distinct directions (p, tip) sorted by exact angle around p, then the
    # entries by (direction, end before start, entry)
    n = ps.n
    by_direction, direction = _sort_by(
        np.concatenate([vertex, vertex]) * n + np.concatenate([preceding, following]), n * n
    )
    head = _starts(direction)
    rank = np.empty(2 * corners, dtype=np.int64)
    rank[by_direction] = np.cumsum(head) - 1
    base, tip = np.divmod(direction[head], n)
    del by_direction, direction, head
    dx, dy = (ps.ints[tip] - ps.ints[base]).T
    angular = np.empty(len(base), dtype=np.int64)
    angular[_angle_order(dx, dy, base)] = np.arange(len(base), dtype=np.int64)
    kind = np.repeat(np.array([0, 1], dtype=np.int64), corners)
    order = _sort_by(angular[rank] * 2 + kind, 2 * len(base))[0]
    del base, tip, dx, dy, angular, rank, kind
    position = np.empty(2 * corners, dtype=np.int64)
    position[order] = np.arange(2 * corners, dtype=np.int64)
    is_start = order >= corners
    starts_before = np.zeros(2 * corners + 1, dtype=np.int64)
    np.cumsum(is_start, out=starts_before[1:])
    start_corner = order[is_start] - corners  # corners in start order
    del order, is_start
    count = 2 * np.bincount(vertex, minlength=ps.n)
    block_end = np.cumsum(count)
    block_begin = starts_before[(block_end - count)[vertex]]
    block_end = starts_before[block_end[vertex]]
    del count
    at_u, at_v = position[corners:], position[:corners]
    low = starts_before[at_u] + 1
    high = starts_before[at_v]
    wrap = at_v < at_u
    del position, at_u, at_v
    # ranges of start ranks: [low, high), or [low, block end) + [block begin, high)
    owner = np.concatenate([np.arange(corners, dtype=np.int64), np.flatnonzero(wrap)])
    first = np.concatenate([low, block_begin[wrap]])
    size = np.concatenate([np.where(wrap, block_end, high) - low, high[wrap] - block_begin[wrap]])
    del low, high, wrap, block_begin, block_end
    # A pair is kept iff its corners' quads have no common vertex below p: a
    # 64-bit mask per corner of its quad's other vertices below p, bit = that
    # vertex's rank among the distinct vertices below p of the quads at p
    # (exact: disjoint masks iff no common vertex below p), for every point p
    # with at most 64 of them; at the others (none at 1e4 x 100 uniform, max
    # 59) the masks only filter, and the vertices are compared.
    others = (following, opposite, preceding)
    mask, exact = _local_masks(vertex, others, n)
    exact_range = exact[vertex[owner]]
    smaller = None if exact_range.all() else _smaller_others(others, vertex)
    del following, opposite, preceding, others
    # All of it is laid out twice, by range (k) and by start rank (l), so the
    # loop reads runs of nearby memory, not one random gather per corner.
    mask_l = mask[start_corner]
    itype = np.int32 if m < 2**31 else np.int64
    quad_l = _labels(start_corner // 4, label, itype)
    keys = []
    corner, begin, count = owner[exact_range], first[exact_range], size[exact_range]
    mask_k, quad_k = mask[corner], _labels(corner // 4, label, itype)
    for rows, repeats, l in _range_blocks(begin, count):
        # the range side repeated from its (contiguous) rows: no gathers
        keep = np.flatnonzero((np.repeat(mask_k[rows], repeats) & mask_l[l]) == 0)
        keys.append(_pair_keys(m, np.repeat(quad_k[rows], repeats)[keep], quad_l[l[keep]]))
    if smaller is None:
        return keys
    # elsewhere masks may collide: the pairs they do not separate compare vertices
    rest = ~exact_range
    corner, begin, count = owner[rest], first[rest], size[rest]
    mask_k, quad_k = mask[corner], _labels(corner // 4, label, itype)
    for k, l in _ranges(begin, count):
        keep = (mask_k[k] & mask_l[l]) == 0
        suspect = np.flatnonzero(~keep)
        later = _common_below(smaller, corner[k[suspect]], start_corner[l[suspect]])
        keep[suspect[~later]] = True
        keys.append(_pair_keys(m, quad_k[k[keep]], quad_l[l[keep]]))
    return keys


def _local_masks(vertex: np.ndarray, others: tuple, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Per corner (at point ``vertex``), the uint64 mask of its quad's other
    vertices w < p, bit = rank of w among the distinct such vertices of all
    corners at p (mod 64); and per point whether all its ranks are below 64
    (then two corners at p have a common vertex below p iff their masks meet)."""
    corners = len(vertex)
    where = [np.flatnonzero(other < vertex) for other in others]
    base = np.concatenate([vertex[w] for w in where]).astype(np.int64)
    key = base * n + np.concatenate([other[w] for other, w in zip(others, where, strict=True)])
    order, key = _sort_by(key, n * n)
    distinct = np.cumsum(_starts(key)) - 1
    group = _starts(key // n)  # first entry of each point's run
    # rank of the vertex inside its point's run of distinct vertices
    rank = distinct - np.maximum.accumulate(np.where(group, distinct, 0))
    exact = np.ones(n, dtype=bool)
    exact[(key // n)[rank >= _EXACT_RANKS]] = False
    bits = np.empty(len(key), dtype=np.uint64)
    bits[order] = np.left_shift(np.uint64(1), (rank % 64).astype(np.uint64))
    mask = np.zeros(corners, dtype=np.uint64)
    at = 0
    for w in where:
        mask[w] |= bits[at : at + len(w)]  # one entry per corner per `others` column
        at += len(w)
    return mask, exact


# ---------------------------------------------- pairs sharing no vertex


def _side_table(quads: np.ndarray, n: int) -> tuple:
    """The distinct undirected quad edges and their quads, split by side.

    Returns ``(s, t, entries, cuts)``: the distinct edges ``s < t`` (in key
    order); the 4m (quad, slot) entries sorted by (edge, side), entry ``4q + k``
    being the edge from vertex k to k + 1 of quad q, side 0 when that edge runs
    from s to t (the quad lies left of s -> t) and 1 when it runs from t to s;
    and the 2E + 1 offsets of those runs (edge e's side-k entries are
    ``cuts[2e + k] : cuts[2e + k + 1]``).
    """
    a = quads.ravel()
    b = np.roll(quads, -1, axis=1).ravel()
    edge = np.minimum(a, b) * n + np.maximum(a, b)
    entries, keys = _sort_by(edge * 2 + (a > b), 2 * n * n)
    del a, b, edge
    begin = np.flatnonzero(_starts(keys >> 1))
    s, t = np.divmod(keys[begin] >> 1, n)
    cuts = np.empty(2 * len(begin) + 1, dtype=np.int64)
    cuts[0:-1:2] = begin
    cuts[1::2] = np.searchsorted(keys, (keys[begin] | 1), side="left")
    cuts[-1] = len(keys)
    return s, t, entries, cuts


def _edge_candidates(rx: np.ndarray, ry: np.ndarray, s: np.ndarray, t: np.ndarray):
    """Yield chunks (e, f) of the pairs of edges (s, t) whose closed bounding
    boxes intersect, each pair once (rx, ry: the exact coordinate ranks of the
    points, see :func:`_ranks`).  Pairs with a common endpoint are included
    (no proper crossing: the exact straddle tests reject them).

    A bucket grid over the boxes in rank space, cells about as large as a
    typical box; a pair is tested only in the cell holding the low corner of
    the two boxes' intersection (where the lower-left box corners of both
    lie in the cell's row or column).  Inside a cell the boxes are sorted by
    low x, so each box is paired only with the boxes after it that start in
    the cell's column before it ends: one contiguous run, or, for a box not
    starting in the cell's row, the boxes of that run that do (a contiguous
    run of a second list of just those entries).  All per-entry data is laid
    out in cell order, so the pair tests read nearby memory.
    """
    x0, x1 = np.minimum(rx[s], rx[t]), np.maximum(rx[s], rx[t])
    y0, y1 = np.minimum(ry[s], ry[t]), np.maximum(ry[s], ry[t])
    size_x = max(1, int(np.median(x1 - x0)))
    size_y = max(1, int(np.median(y1 - y0)))
    cx0, cx1, cy0, cy1 = x0 // size_x, x1 // size_x, y0 // size_y, y1 // size_y
    span = int(cy1.max()) + 1
    width = cy1 - cy0 + 1
    count = (cx1 - cx0 + 1) * width
    owner = np.repeat(np.arange(len(x0), dtype=np.int64), count)
    offset = _ranks_within(count)
    step = width[owner]
    cell = (cx0[owner] + offset // step) * span + cy0[owner] + offset % step
    del offset, step
    # entries by (cell, box low x).  A pair is kept only in the column of the
    # later low x (first_column of its second entry), so entry k is paired with
    # the entries after it in its cell whose box starts in the cell's column
    # and before k's box ends: positions [begin, end).
    scale = int(x1.max()) + 1
    order, key = _sort_by(cell * scale + x0[owner], (int(cx1.max()) + 1) * span * scale)
    owner, cell = owner[order], cell[order]
    del order
    column, row = np.divmod(cell, span)
    begin = np.searchsorted(key, cell * scale + column * size_x, side="left")
    np.maximum(begin, np.arange(1, len(key) + 1, dtype=np.int64), out=begin)
    end = np.searchsorted(key, cell * scale + x1[owner], side="right")
    del key, column
    # ... and only in the row of one of the two low y: an entry starting in its
    # cell's row takes all of [begin, end); any other one only the entries of
    # it that do, listed again after all entries (position len + their rank).
    in_row = cy0[owner] == row
    del row, cell
    before = np.zeros(len(owner) + 1, dtype=np.int64)  # entries in their first row before k
    np.cumsum(in_row, out=before[1:])
    first_row = np.flatnonzero(in_row)
    again = len(owner) + before[np.stack([begin, end])]
    again[:, first_row] = begin[first_row], end[first_row]
    del in_row, before
    owner = np.concatenate([owner, owner[first_row]])
    del begin, end, first_row
    by0, by1 = y0[owner], y1[owner]
    for rows, counts, l in _range_blocks(again[0], np.maximum(again[1] - again[0], 0)):
        k0, k1 = np.repeat(by0[rows], counts), np.repeat(by1[rows], counts)
        keep = np.flatnonzero((k0 <= by1[l]) & (by0[l] <= k1))
        yield np.repeat(owner[rows], counts)[keep], owner[l[keep]]


def _crossing_keys(
    ps: PointSet, quads: np.ndarray, label: np.ndarray | None = None
) -> list[np.ndarray]:
    """Keys of the overlapping quad pairs with no common vertex, each pair once
    (pairs with a common vertex are left to the sector rule).

    For valid quads P and Q with no common vertex and meeting interiors, the
    closed intersection is a convex polygon whose vertices are all proper
    crossings of an edge e of P with an edge f of Q (no vertex of one lies in
    the other, closed).  Its lowest vertex X (least (y, x), exactly) is one
    of them, on one edge of each; near X the intersection is the wedge of the
    two half-planes (left of e as P runs it, left of f as Q runs it), and X
    is the lowest point of that wedge iff both rays bounding it point up
    (dy > 0, or dy = 0 and dx > 0).  Conversely a proper crossing with that
    wedge means the interiors meet and X is their lowest common point.  Of the
    four wedges at a crossing exactly one points up, so each crossing edge
    pair (e, f) pairs the quads on one side of e (``side_e``) with those on
    one side of f (``side_f``), and each overlapping pair comes from exactly
    one crossing: no repeats, no dedup.  With d = t - s of each edge, "up"
    its direction's exact test by coordinate ranks, and c = [d_e x d_f > 0]:
    ``side_e = up_f != c`` and ``side_f = up_e == c`` (a quad on side 1 runs
    the edge as -d).
    """
    m = len(quads)
    s, t, entries, cuts = _side_table(quads, ps.n)
    # per entry (in table order) the quad's two vertices off the edge
    owner, slot = np.divmod(entries, 4)
    itype = np.int32 if ps.n < 2**31 else np.int64
    far = (quads[owner, (slot + 2) % 4].astype(itype), quads[owner, (slot + 3) % 4].astype(itype))
    del entries, slot
    owner = _labels(owner, label, np.int64)  # the caller's quad numbers, for the keys
    rx, ry = _ranks(ps)
    up = (ry[t] > ry[s]) | ((ry[t] == ry[s]) & (rx[t] > rx[s]))
    if _int64_exact(ps, terms=4):  # d x (point - s): 2 terms, plus c = d_e x d_f: 4
        sx, sy = ps.ints[s].T.copy()
        dx, dy = (ps.ints[t] - ps.ints[s]).T.copy()

        def crossing(e: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            """Whether e and f cross properly (each has its endpoints strictly
            on both sides of the other's line); and whether t_f is left of
            s_e -> t_e."""
            dxe, dye, dxf, dyf = dx[e], dy[e], dx[f], dy[f]
            ox, oy = sx[f] - sx[e], sy[f] - sy[e]
            left = dxe * oy - dye * ox  # s_f against e
            c = dxe * dyf - dye * dxf
            right = left + c  # t_f against e
            back = dyf * ox - dxf * oy  # s_e against f
            front = back - c  # t_e against f
            keep = ((left > 0) & (right < 0)) | ((left < 0) & (right > 0))
            keep &= ((back > 0) & (front < 0)) | ((back < 0) & (front > 0))
            return keep, right > 0
    else:

        def crossing(e: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            keep = (s[e] != s[f]) & (s[e] != t[f]) & (t[e] != s[f]) & (t[e] != t[f])
            right = np.zeros(len(e), dtype=np.int8)
            at = np.flatnonzero(keep)
            a, b = e[at], f[at]
            right[at] = orient2d(ps, s[a], t[a], t[b])
            keep[at] = orient2d(ps, s[a], t[a], s[b]) * right[at] < 0
            at = np.flatnonzero(keep)
            a, b = e[at], f[at]
            keep[at] = orient2d(ps, s[b], t[b], s[a]) * orient2d(ps, s[b], t[b], t[a]) < 0
            return keep, right > 0

    keys = []
    for e, f in _edge_candidates(rx, ry, s, t):
        keep, turn = crossing(e, f)
        keep = np.flatnonzero(keep)
        e, f, turn = e[keep], f[keep], turn[keep]
        # properly crossing: s_f -> t_f crosses the line of e from right to
        # left iff t_f is left of it, so c = [d_e x d_f > 0] = turn
        side_e, side_f = up[f] != turn, up[e] == turn
        # pairs with a common vertex are left to the sector rule.  e and f have
        # four distinct endpoints, so first drop the quads through e holding an
        # endpoint of f (and the other way round; only for the crossings that
        # keep a quad through e), then compare the vertices off the edges of
        # each remaining pair.  A quad through e has its vertices off e
        # strictly on its side of e, where f has only its upper endpoint (the
        # wedge points up): the one endpoint to compare.
        at_e, count_e = _quads_through(e, side_e, np.where(up[f], t[f], s[f]), cuts, far)
        keep = np.flatnonzero(count_e)
        if not len(keep):
            continue
        e, f, side_f, count_e = e[keep], f[keep], side_f[keep], count_e[keep]
        at_f, count_f = _quads_through(f, side_f, np.where(up[e], t[e], s[e]), cuts, far)
        # every remaining quad through e against every remaining one through f
        block = np.repeat(count_f, count_e)  # per kept quad through e: its partners
        shift = np.repeat(np.cumsum(count_f) - count_f, count_e) - (np.cumsum(block) - block)
        pf = at_f[np.arange(int(block.sum()), dtype=np.int64) + np.repeat(shift, block)]
        xe, ye = np.repeat(far[0][at_e], block), np.repeat(far[1][at_e], block)
        xf, yf = far[0][pf], far[1][pf]
        apart = np.flatnonzero((xe != xf) & (xe != yf) & (ye != xf) & (ye != yf))
        keys.append(_pair_keys(m, np.repeat(owner[at_e], block)[apart], owner[pf[apart]]))
    return keys


def _quads_through(edge, side, point, cuts, far):
    """For each listed edge, the entries (table positions) of its quads on the
    listed side whose two vertices off the edge are not the listed point, in
    list order, and how many each edge keeps."""
    run = 2 * edge + side
    first = cuts[run]
    counts = cuts[run + 1] - first
    total = np.cumsum(counts)
    entry = np.repeat(first - (total - counts), counts)
    entry += np.arange(len(entry), dtype=np.int64)
    point = np.repeat(point, counts)
    keep = (far[0][entry] != point) & (far[1][entry] != point)
    kept = np.zeros(len(keep) + 1, dtype=np.int64)
    np.cumsum(keep, out=kept[1:])
    return entry[np.flatnonzero(keep)], kept[total] - kept[total - counts]


def _crossing_array(ps: PointSet, quads: np.ndarray, label: np.ndarray) -> np.ndarray:
    """:func:`_crossing_keys` as one array (what an executor's worker returns;
    the quads and labels travel as int32 when the indices allow)."""
    return _concatenate(_crossing_keys(ps, quads.astype(np.int64, copy=False), label))


def _spread_bits(v: np.ndarray) -> np.ndarray:
    """The 32 low bits of v moved to the even bit positions of a uint64."""
    v = v.astype(np.uint64) & np.uint64(0xFFFFFFFF)
    for shift, magic in (
        (16, 0x0000FFFF0000FFFF),
        (8, 0x00FF00FF00FF00FF),
        (4, 0x0F0F0F0F0F0F0F0F),
        (2, 0x3333333333333333),
        (1, 0x5555555555555555),
    ):
        v = (v | (v << np.uint64(shift))) & np.uint64(magic)
    return v


def _spatial_order(ps: PointSet, quads: np.ndarray) -> tuple[PointSet, np.ndarray, np.ndarray]:
    """``(ps2, quads2, label)``: the points renumbered along a Z-order curve of
    their exact coordinate ranks, the quads relabelled (same rows, same vertex
    order) and sorted by their first vertex, and ``label[k]`` the caller's row
    of quad k.  Only memory order changes (nearby points, quads, edges and
    corners get nearby numbers, so the gathers of the rules hit the cache):
    the rules decide every pair as before, and their keys use `label`.  Only
    ``ints`` and ``floats`` of `ps2` are permuted: the predicates read nothing
    else but the permutation-invariant flags."""
    rx, ry = _ranks(ps)
    code = _spread_bits(rx) | (_spread_bits(ry) << np.uint64(1))
    perm = np.argsort(code, kind="stable")  # new point -> old point
    new = np.empty(ps.n, dtype=np.int64)
    new[perm] = np.arange(ps.n, dtype=np.int64)
    ps2 = replace(ps, ints=ps.ints[perm], floats=ps.floats[perm])
    relabelled = new[quads]
    label = _sort_by(relabelled[:, 0], ps.n)[0]
    itype = np.int32 if len(quads) < 2**31 else np.int64
    return ps2, relabelled[label], label.astype(itype)


def _vectorized_keys(ps: PointSet, quads: np.ndarray, executor: Any = None) -> np.ndarray:
    """Sorted distinct keys: the sector rule's keys and the crossing rule's
    keys are each distinct already, and disjoint (common vertex or not).  With
    an executor the crossing rule runs there while the sector rule runs here."""
    ps, quads, label = _spatial_order(ps, quads)
    if executor is not None:
        small = quads.astype(np.int32) if ps.n < 2**31 else quads
        future = executor.submit(_crossing_array, ps, small, label)
        del small
        keys = _shared_vertex_keys(ps, quads, label)
        keys.append(future.result())
    else:
        keys = _crossing_keys(ps, quads, label)
        keys += _shared_vertex_keys(ps, quads, label)
    keys = _concatenate(keys)
    keys.sort()  # in place: no second copy of the largest array
    return keys


def _concatenate(chunks: list) -> np.ndarray:
    """``np.concatenate`` of int64 chunks that empties the list as it copies, so
    the chunks and the result are not all resident at once."""
    out = np.empty(sum(len(c) for c in chunks), dtype=np.int64)
    at = 0
    chunks.reverse()
    while chunks:
        chunk = chunks.pop()
        out[at : at + len(chunk)] = chunk
        at += len(chunk)
    return out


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
    from exactquads.geometry.sweep import intersections, pairs_array

    m, n = len(quads), ps.n
    s, t, entries, cuts = _side_table(quads, n)
    inverse = np.empty(4 * m, dtype=np.int64)  # distinct edge of every (quad, slot)
    inverse[entries] = np.repeat(np.arange(len(s), dtype=np.int64), np.diff(cuts[::2]))
    edge_keys = s * n + t
    owner = np.repeat(np.arange(m, dtype=np.int64), 4)
    coordinates = ps.ints[np.stack([s, t], axis=1)].reshape(-1, 4)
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


def _overlap_keys(
    points: Any, quads: Any, method: str, executor: Any = None
) -> tuple[int, np.ndarray]:
    """(m, sorted distinct keys ``i * m + j``, i < j, of the overlapping pairs)."""
    _check_method(method)
    ps, quads = _prepare(points, quads)
    m = len(quads)
    if m < 2:
        return m, np.zeros(0, dtype=np.int64)
    if method == "vectorized":
        return m, _vectorized_keys(ps, quads, executor)
    pairs = _sweep_pairs(ps, quads)
    return m, _unique(_pair_keys(m, pairs[:, 0], pairs[:, 1]))


def overlap_pairs(points: Any, quads: Any, *, method: str = "vectorized") -> np.ndarray:
    """Pairs ``(i, j)``, i < j, of quads whose interiors intersect, sorted.

    Parameters
    ----------
    points
        A PointSet (or anything ``as_point_set`` accepts); quads index its
        rows as given (the caller's, duplicates included: see
        :mod:`exactquads.quads.validity`).
    quads
        (m, 4) rows, each a *valid* quad of the points (strictly convex,
        counter-clockwise, no other point in the closed quad): both methods
        rely on it (module notes).
    method
        ``"vectorized"`` or ``"sweep"``.
    """
    m, keys = _overlap_keys(points, quads, method)
    return np.stack(np.divmod(keys, max(m, 1)), axis=1)


def intersection_graph(
    points: Any, quads: Any, *, method: str = "vectorized", executor: Executor | None = None
) -> QuadGraph:
    """Intersection graph of valid quads: an edge iff their interiors intersect.

    Parameters
    ----------
    points
        A PointSet (or anything ``as_point_set`` accepts); quads index its
        rows as given (the caller's, duplicates included: see
        :mod:`exactquads.quads.validity`).
    quads
        (m, 4) point indices, each row a *valid* quad: strictly convex,
        counter-clockwise, no other point of the set in the closed quad (the
        output of :mod:`exactquads.quads.candidates`).  Convexity and orientation
        are checked; emptiness is assumed (checking it costs more than the
        graph).
    method
        ``"vectorized"`` (shared-vertex sector rule + grid broad phase over the
        distinct edges with exact crossing tests) or ``"sweep"`` (exact
        Bentley–Ottmann over the quad edges); see the module notes.
    executor
        Optional :class:`concurrent.futures.Executor` (vectorized path only):
        the crossing rule runs there (one task; the points, the quads as
        int32 and the result keys are pickled for a process pool) while the
        sector rule runs in the caller.  Same graph as without it.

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
    m, keys = _overlap_keys(points, quads, method, executor)
    holder = [keys]
    del keys  # freed inside once the upper triangle is built
    return _csr_from_keys(m, holder)


def diagonal_cliques(
    points: Any,
    quads: Any,
    graph: QuadGraph,
    *,
    min_size: int = 3,
    deadline: float | None = None,
) -> list:
    """Cliques of the intersection graph for exact independent-set solvers.

    For every distinct quad diagonal, the quads whose interior contains the
    diagonal's midpoint.  Why these are cliques: all of them contain one
    common point in their interiors, so any two have intersecting interiors.
    The midpoint of a diagonal of q is inside q, so each member overlaps q;
    candidates are therefore q and its graph neighbours, and each is tested
    exactly (doubled coordinates keep the midpoint on the integer grid).
    Every quad lies in the cliques of its own two diagonals.

    With a `deadline` (a ``time.perf_counter()`` value) the candidates are
    tested in chunks until it passes; the groups gathered by then are still
    cliques (subsets of the full ones), only fewer and smaller.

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
    # det below: 4 terms (the doubled midpoint counts twice)
    P = ps.ints if _int64_exact(ps, terms=4) or ps.ints.dtype == object else ps.ints.astype(object)
    X, Y = np.ascontiguousarray(P[:, 0]), np.ascontiguousarray(P[:, 1])
    n = ps.n
    keys, members = [], []
    for begin in range(0, len(q), 16 * _CHUNK):  # bounded memory
        if deadline is not None and keys and time.perf_counter() >= deadline:
            break
        cq, cp, cs = (v[begin : begin + 16 * _CHUNK] for v in (q, p, slot))
        first, second = quads[cq, cs], quads[cq, cs + 2]  # the diagonal's ends
        mx, my = X[first] + X[second], Y[first] + Y[second]  # 2 * midpoint, exact
        keep = np.arange(len(cq))
        for e in range(4):  # strictly left of every edge of p; drop failures as we go
            a, b = quads[cp[keep], e], quads[cp[keep], (e + 1) % 4]
            ax, ay = X[a], Y[a]
            det = (X[b] - ax) * (my[keep] - 2 * ay) - (Y[b] - ay) * (mx[keep] - 2 * ax)
            keep = keep[det > 0]
        low, high = np.minimum(first[keep], second[keep]), np.maximum(first[keep], second[keep])
        keys.append(low * n + high)
        members.append(cp[keep])
    diagonal_key, p = np.concatenate(keys), np.concatenate(members)
    order = np.lexsort((p, diagonal_key))
    diagonal_key, p = diagonal_key[order], p[order]
    keep = np.concatenate([[True], (diagonal_key[1:] != diagonal_key[:-1]) | (p[1:] != p[:-1])])
    diagonal_key, p = diagonal_key[keep], p[keep]
    cuts = np.flatnonzero(diagonal_key[1:] != diagonal_key[:-1]) + 1
    groups = [g for g in np.split(p, cuts) if len(g) >= min_size]
    unique = {tuple(g.tolist()): g for g in groups}
    return [unique[k] for k in sorted(unique)]
