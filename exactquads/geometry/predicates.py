"""Exact geometric predicates, vectorised over index arrays, with scalar twins.

Every sign is decided exactly by the route :func:`exactquads.geometry.kernel.orient2d_route`
picks for the point set (int64 determinants; float64 with a proven error
filter, undecided entries in Python ints); the kernel's docstring proves each.

Floating point never decides a sign it cannot prove.  The scalar functions
(``*_exact``) take coordinate pairs of ints or Fractions and are the readable
definitions the vectorised forms are tested against.

Examples
--------
>>> import numpy as np
>>> from exactquads.geometry.points import as_point_set
>>> ps = as_point_set([(0, 0), (2, 0), (1, 1), (3, 0)])
>>> orient2d(ps, np.array([0, 0]), np.array([1, 1]), np.array([2, 3])).tolist()
[1, 0]
>>> convex_quads(ps, np.array([[0, 2, 1, 3]]))[0].tolist()
[False]
"""

from __future__ import annotations

from enum import IntEnum
from fractions import Fraction
from weakref import WeakKeyDictionary

import numpy as np

from exactquads.geometry.kernel import (
    SCALED_LIMIT,
    Route,
    orient2d_filtered,
    orient2d_int64,
    orient2d_python,
    orient2d_route,
    scaled_floats,
    sign,
)
from exactquads.geometry.points import PointSet

__all__ = [
    "Location",
    "Relation",
    "canonical_rotation",
    "caller_rows",
    "convex_quads",
    "float_copy",
    "locate_in_convex",
    "locate_in_convex_exact",
    "orient2d",
    "orient2d_exact",
    "segment_relation",
    "segment_relation_exact",
    "sorted_rows",
    "strict_convex_order_exact",
]

Number = int | Fraction
Point = tuple[Number, Number]


class Relation(IntEnum):
    """How two closed segments meet: the one encoding of the package.

    The vectorised predicates store it as ``int8`` codes, the exact sweep
    reports it per pair, and text and JSON spell it in lower case
    (``str(Relation.CROSS) == "cross"``; ``Relation("cross")`` reads it back).
    """

    DISJOINT = 0
    CROSS = 1  # one common point, interior to both
    TOUCH = 2  # one common point, an endpoint of at least one
    OVERLAP = 3  # collinear with a common part of positive length

    def __str__(self) -> str:
        return self.name.lower()

    def __format__(self, spec: str) -> str:
        return format(str(self), spec)

    @classmethod
    def _missing_(cls, value: object) -> Relation | None:
        """Read the lower-case spelling: ``Relation("touch") is Relation.TOUCH``."""
        if isinstance(value, str) and value.islower() and value.upper() in cls.__members__:
            return cls[value.upper()]
        return None


class Location(IntEnum):
    """Where a point lies with respect to a convex polygon."""

    OUTSIDE = -1
    BOUNDARY = 0
    INSIDE = 1


# --------------------------------------------------------------------- scalar forms


def orient2d_exact(a: Point, b: Point, c: Point) -> int:
    """Sign of the cross product (b - a) x (c - a): +1 left turn, -1 right, 0 collinear."""
    det = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return (det > 0) - (det < 0)


def strict_convex_order_exact(quad: tuple[Point, Point, Point, Point]) -> tuple[int, ...] | None:
    """Counter-clockwise order (positions 0..3) of 4 points in strictly convex
    position, or None when they are not (a point in the triangle of the others,
    three collinear, or equal points)."""
    for order in ((0, 1, 2, 3), (0, 1, 3, 2), (0, 2, 1, 3)):
        for orientation in (order, order[::-1]):
            p = [quad[i] for i in orientation]
            if all(orient2d_exact(p[i], p[(i + 1) % 4], p[(i + 2) % 4]) > 0 for i in range(4)):
                return orientation
    return None


def locate_in_convex_exact(polygon: list[Point], point: Point) -> Location:
    """Location of `point` against a strictly convex counter-clockwise polygon."""
    signs = [
        orient2d_exact(polygon[i], polygon[(i + 1) % len(polygon)], point)
        for i in range(len(polygon))
    ]
    if min(signs) < 0:
        return Location.OUTSIDE
    return Location.INSIDE if min(signs) > 0 else Location.BOUNDARY


def segment_relation_exact(a: Point, b: Point, c: Point, d: Point) -> Relation:
    """Relation of closed segments ab and cd (zero-length segments allowed)."""
    o1, o2 = orient2d_exact(a, b, c), orient2d_exact(a, b, d)
    o3, o4 = orient2d_exact(c, d, a), orient2d_exact(c, d, b)
    if o1 == o2 == o3 == o4 == 0:
        ab, cd = sorted((a, b)), sorted((c, d))
        low, high = max(ab[0], cd[0]), min(ab[1], cd[1])
        if low > high:
            return Relation.DISJOINT
        return Relation.TOUCH if low == high else Relation.OVERLAP
    if o1 * o2 <= 0 and o3 * o4 <= 0:
        return Relation.CROSS if o1 and o2 and o3 and o4 else Relation.TOUCH
    return Relation.DISJOINT


# ----------------------------------------------------------------- vectorised forms


def orient2d(points: PointSet, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Exact orientation signs (int8 array) of the index triples (a[k], b[k], c[k])."""
    a, b, c = np.broadcast_arrays(*(np.asarray(v, dtype=np.int64) for v in (a, b, c)))
    route = orient2d_route(points)
    if route is Route.INT64:
        return sign(orient2d_int64(*(_rows(points.ints, v) for v in (a, b, c))))
    result = np.zeros(a.shape, dtype=np.int8)
    det, bound = orient2d_filtered(*(_rows(float_copy(points), v) for v in (a, b, c)), route)
    certain = np.abs(det) > bound  # False for nan / inf: those go to exact arithmetic
    result[certain] = sign(det[certain])
    undecided = ~certain
    if undecided.any():
        # convert only the undecided rows: converting all of ints per call is O(n)
        A, B, C = (points.ints[v[undecided]].astype(object) for v in (a, b, c))
        result[undecided] = sign(orient2d_python(A, B, C))
    return result


#: Each PointSet's float copy for the ROUNDED route, computed once (see float_copy).
_FLOAT_COPIES: WeakKeyDictionary[PointSet, np.ndarray] = WeakKeyDictionary()


def float_copy(points: PointSet) -> np.ndarray:
    """The float64 coordinates orient2d filters on: ``points.floats``, or for
    coordinates of 2**500 and more their copies scaled by a power of two
    (:func:`~exactquads.geometry.kernel.scaled_floats`), so that neither they
    nor their products overflow.  Computed once per PointSet."""
    if points.float_exact:
        return points.floats
    copy = _FLOAT_COPIES.get(points)
    if copy is None:
        if points.floats.max(initial=0.0) < float(SCALED_LIMIT):
            copy = points.floats  # the nearest doubles: what scaled_floats would copy
        else:
            copy = scaled_floats(points.ints)
            copy.setflags(write=False)
        _FLOAT_COPIES[points] = copy
    return copy


def _rows(values: np.ndarray, index: np.ndarray) -> np.ndarray:
    # np.take along axis 0 gathers rows about 2.5x faster than values[index]
    return np.take(values, index, axis=0)


def canonical_rotation(quads: np.ndarray) -> np.ndarray:
    """Rotate each cyclic row so its smallest index comes first (order kept)."""
    quads = np.asarray(quads, dtype=np.int64)
    k = quads.shape[1]
    start = np.argmin(quads, axis=1)
    columns = (start[:, None] + np.arange(k)[None, :]) % k
    return np.take_along_axis(quads, columns, axis=1)


def sorted_rows(rows: np.ndarray) -> np.ndarray:
    """Cyclic rows rotated to start at their smallest index, then sorted (the
    library's canonical form of quads and triangles)."""
    rows = np.asarray(rows, dtype=np.int64)
    if not len(rows):
        return rows.reshape(0, rows.shape[1] if rows.ndim == 2 else 0)
    rows = canonical_rotation(rows)
    return rows[np.lexsort(rows.T[::-1])]


def caller_rows(points: PointSet, rows: np.ndarray) -> np.ndarray:
    """Cyclic rows of distinct points as the caller's indices, in canonical form.

    ``points.original`` is increasing (distinct points are numbered by first
    occurrence), so a row's rotation survives the mapping; the rows are sorted
    again in the caller's indices."""
    rows = np.asarray(rows, dtype=np.int64)
    return sorted_rows(points.original[rows].reshape(rows.shape))


def convex_quads(points: PointSet, quads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Which 4-tuples are in strictly convex position, and their CCW order.

    Returns ``(is_convex, ordered)``: a bool array, and the rows reordered
    counter-clockwise with the smallest index first (rows that are not
    strictly convex are returned as given).  Exactly one pair of the three
    ways to split 4 points into two segments crosses properly iff the points
    are in strictly convex position; that pair is the two diagonals.
    """
    quads = np.asarray(quads, dtype=np.int64).reshape(-1, 4)
    p0, p1, p2, p3 = quads.T
    s012 = orient2d(points, p0, p1, p2).astype(np.int16)
    s013 = orient2d(points, p0, p1, p3).astype(np.int16)
    s023 = orient2d(points, p0, p2, p3).astype(np.int16)
    s123 = orient2d(points, p1, p2, p3).astype(np.int16)
    general = (s012 != 0) & (s013 != 0) & (s023 != 0) & (s123 != 0)
    diagonals_02_13 = (s012 * s023 > 0) & (s013 * s123 > 0)  # order 0 1 2 3
    diagonals_01_23 = (s012 * s013 < 0) & (s023 * s123 < 0)  # order 0 2 1 3
    diagonals_03_12 = (s013 * s023 < 0) & (s012 * s123 < 0)  # order 0 1 3 2
    is_convex = general & (diagonals_02_13 | diagonals_01_23 | diagonals_03_12)
    ordered = quads.copy()
    ordered[diagonals_01_23] = quads[diagonals_01_23][:, [0, 2, 1, 3]]
    ordered[diagonals_03_12] = quads[diagonals_03_12][:, [0, 1, 3, 2]]
    if is_convex.any():
        o0, o1, o2 = ordered[is_convex, 0], ordered[is_convex, 1], ordered[is_convex, 2]
        clockwise = np.zeros(len(quads), dtype=bool)
        clockwise[is_convex] = orient2d(points, o0, o1, o2) < 0
        ordered[clockwise] = ordered[clockwise][:, ::-1]
        ordered[is_convex] = canonical_rotation(ordered[is_convex])
    return is_convex, ordered


def locate_in_convex(
    points: PointSet, polygons: np.ndarray, which: np.ndarray, query: np.ndarray
) -> np.ndarray:
    """Location (int8, see :class:`Location`) of point ``query[k]`` against the
    strictly convex CCW polygon ``polygons[which[k]]`` (rows of point indices)."""
    polygons = np.asarray(polygons, dtype=np.int64)
    which = np.asarray(which, dtype=np.int64)
    query = np.asarray(query, dtype=np.int64)
    k = polygons.shape[1]
    rows = polygons[which]
    lowest = np.full(len(query), 1, dtype=np.int8)
    for i in range(k):
        lowest = np.minimum(lowest, orient2d(points, rows[:, i], rows[:, (i + 1) % k], query))
    return lowest


def segment_relation(
    points: PointSet, a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray
) -> np.ndarray:
    """Relation codes (int8, see :class:`Relation`) of segments a[k]b[k] and c[k]d[k]."""
    a, b, c, d = (np.asarray(v, dtype=np.int64) for v in (a, b, c, d))
    o1 = orient2d(points, a, b, c).astype(np.int16)
    o2 = orient2d(points, a, b, d).astype(np.int16)
    o3 = orient2d(points, c, d, a).astype(np.int16)
    o4 = orient2d(points, c, d, b).astype(np.int16)
    result = np.full(a.shape, Relation.DISJOINT, dtype=np.int8)
    meet = (o1 * o2 <= 0) & (o3 * o4 <= 0)
    proper = (o1 != 0) & (o2 != 0) & (o3 != 0) & (o4 != 0)
    result[meet & proper] = Relation.CROSS
    result[meet & ~proper] = Relation.TOUCH
    collinear = (o1 == 0) & (o2 == 0) & (o3 == 0) & (o4 == 0)
    if collinear.any():
        result[collinear] = _collinear_relation(
            points.ints, a[collinear], b[collinear], c[collinear], d[collinear]
        )
    return result


def _collinear_relation(P: np.ndarray, a, b, c, d) -> np.ndarray:
    """Relation of collinear segments: compare their intervals along x, or along
    y when all four points share one x (coordinates compare exactly)."""
    x = np.stack([P[a, 0], P[b, 0], P[c, 0], P[d, 0]])
    y = np.stack([P[a, 1], P[b, 1], P[c, 1], P[d, 1]])
    vertical = (x == x[0]).all(axis=0)
    t = np.where(vertical, y, x)
    low = np.maximum(np.minimum(t[0], t[1]), np.minimum(t[2], t[3]))
    high = np.minimum(np.maximum(t[0], t[1]), np.maximum(t[2], t[3]))
    result = np.full(len(a), Relation.DISJOINT, dtype=np.int8)
    result[low == high] = Relation.TOUCH
    result[low < high] = Relation.OVERLAP
    return result
