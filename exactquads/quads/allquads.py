"""Every valid quad of a small point set: the exhaustive candidate set.

QUADs draws its candidates from projected Delaunay tetrahedra, a sample of the
valid quads.  For small sets this module lists them all, so an exact maximum
independent set over them is the largest partial convex quadrangulation of the
set at all -- the yardstick QUADs and pairing can be measured against (Table 1's
``optimum`` column) and a target no candidate heuristic can beat.

How: a valid quad (strictly convex, no other point in the closed quad) splits
along either diagonal into two closed-empty triangles, and conversely two
closed-empty triangles on opposite sides of a common edge whose union is
strictly convex form a valid quad (a point on the shared edge would lie in both
closed triangles).  So the closed-empty triangles are found first -- every
non-degenerate triple, its emptiness decided exactly by
:func:`exactquads.quads.validity.empty_mask` as the quad (a, b, c, a): the
repeated vertex adds the edge a -> a, whose test (a zero cross product >= 0)
every point passes, so the closed "quad" is the closed triangle -- and then
joined along their edges.  Work and memory grow like n^3, hence the size limit.

Examples
--------
>>> all_valid_quads([(0, 0), (4, 0), (4, 4), (0, 4), (1, 2)]).tolist()
[[0, 1, 2, 4], [1, 2, 3, 4]]
>>> all_valid_quads([(0, 0), (4, 0), (4, 0), (4, 4), (0, 4)]).tolist()  # row 2 repeats 1
[[0, 1, 3, 4]]
"""

from __future__ import annotations

from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.points import PointSet
from exactquads.geometry.predicates import canonical_rotation, orient2d
from exactquads.quads.validity import CallerRows, PointIndex, _ranks_within, empty_mask

__all__ = ["MAX_POINTS", "all_valid_quads", "empty_triangles"]

#: Default limit on the number of distinct points (n^3 / 6 triangles are tested).
MAX_POINTS = 200

#: Triples tested per chunk (bounds the memory of their orientation tests).
_TRIPLES_PER_CHUNK = 1 << 14


def _check_size(ps: PointSet, max_points: int) -> None:
    if ps.n > max_points:
        raise InputError(
            f"exhaustive quad enumeration is limited to {max_points} points "
            f"(its work grows like n^3); got {ps.n} distinct points"
        )


def _triples(n: int) -> np.ndarray:
    """All index triples i < j < k of range(n), lexicographic."""
    pairs = np.stack(np.triu_indices(n, 1), axis=1)
    counts = n - 1 - pairs[:, 1]
    i = np.repeat(pairs[:, 0], counts)
    j = np.repeat(pairs[:, 1], counts)
    k = _ranks_within(counts) + j + 1
    return np.stack([i, j, k], axis=1).astype(np.int64)


def empty_triangles(points: Any, *, max_points: int = MAX_POINTS) -> np.ndarray:
    """All closed-empty triangles of the distinct points, counter-clockwise.

    Returns a (t, 3) int64 array of point indices (rows start at their
    smallest index), in the lexicographic order of their sorted triples: the
    first row of each point of
    the caller's input, or a PointSet's rows (:mod:`exactquads.quads.validity`
    notes).  Collinear triples are not triangles.
    """
    door = CallerRows(points)
    return door.caller(_empty_triangles(door.points, max_points))


def _empty_triangles(ps: PointSet, max_points: int) -> np.ndarray:
    _check_size(ps, max_points)
    index = PointIndex(ps)
    found = []
    triples = _triples(ps.n)
    for begin in range(0, len(triples), _TRIPLES_PER_CHUNK):
        part = triples[begin : begin + _TRIPLES_PER_CHUNK]
        turn = orient2d(ps, part[:, 0], part[:, 1], part[:, 2])
        part, clockwise = part[turn != 0], turn[turn != 0] < 0
        part[clockwise] = part[clockwise][:, [0, 2, 1]]
        found.append(part[empty_mask(ps, part[:, [0, 1, 2, 0]], index=index)])
    if not found:
        return np.zeros((0, 3), dtype=np.int64)
    return np.concatenate(found)


def all_valid_quads(
    points: Any, *, max_points: int = MAX_POINTS, triangles: np.ndarray | None = None
) -> np.ndarray:
    """Every valid quad of the distinct points.

    Returns a (m, 4) int64 array, rows counter-clockwise with the smallest
    index first, sorted lexicographically (the row form of
    :func:`exactquads.quads.candidates.candidate_quads`); indices as
    :func:`empty_triangles`'.  `triangles`, if given, must be
    :func:`empty_triangles` of the same points (spares computing them again).

    Raises
    ------
    InputError
        With more than `max_points` distinct points.
    """
    door = CallerRows(points)
    ps = door.points
    _check_size(ps, max_points)
    if triangles is None:
        triangles = _empty_triangles(ps, max_points)
    else:
        triangles = door.distinct(door.rows(triangles, 3, what="triangle"))
    return door.caller(_joined(ps, triangles))


def _joined(ps: PointSet, triangles: np.ndarray) -> np.ndarray:
    """The valid quads: pairs of the closed-empty `triangles` across an edge."""
    n = ps.n
    # Each triangle (a, b, c) offers its directed edges (u, v) with apex w on the left.
    u = triangles.reshape(-1)
    v = np.roll(triangles, -1, axis=1).reshape(-1)
    w = np.roll(triangles, -2, axis=1).reshape(-1)
    up = u < v  # a quad with diagonal {u, v}: apex left of u->v and apex left of v->u
    key_up = u[up] * n + v[up]
    key_down = v[~up] * n + u[~up]
    order_up, order_down = np.argsort(key_up, kind="stable"), np.argsort(key_down, kind="stable")
    key_up, key_down = key_up[order_up], key_down[order_down]
    apex_up, apex_down = w[up][order_up], w[~up][order_down]
    keys = np.intersect1d(key_up, key_down)
    lo_up, hi_up = np.searchsorted(key_up, keys), np.searchsorted(key_up, keys, side="right")
    lo_dn, hi_dn = np.searchsorted(key_down, keys), np.searchsorted(key_down, keys, side="right")
    size_up, size_dn = hi_up - lo_up, hi_dn - lo_dn
    pairs = size_up * size_dn
    group = np.repeat(np.arange(len(keys)), pairs)
    rank = _ranks_within(pairs)
    left = apex_up[lo_up[group] + rank // size_dn[group]]
    right = apex_down[lo_dn[group] + rank % size_dn[group]]
    a, b = keys[group] // n, keys[group] % n
    # Counter-clockwise: a, apex right of a->b, b, apex left of a->b.
    quads = np.stack([a, right, b, left], axis=1)
    convex = (orient2d(ps, right, b, left) > 0) & (orient2d(ps, left, a, right) > 0)
    quads = canonical_rotation(quads[convex])
    if len(quads) == 0:
        return np.zeros((0, 4), dtype=np.int64)
    return np.unique(quads, axis=0)  # each quad came once per diagonal
