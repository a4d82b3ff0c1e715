"""Exact validity of quads: strictly convex, and no other point in the closed quad.

A quad is *valid* iff its four points are in strictly convex position and no
other point of S lies in the closed quad (interior or boundary).  Emptiness is
decided for all quads at once: the points are sorted into buckets of a grid in
*rank space* (bucket boundaries at quantiles of x and of y, so clusters and
lines do not overload a bucket), each quad visits the buckets its bounding box
meets, and every (quad, point) pair that survives a proven float filter is
decided exactly by :func:`exactquads.predicates.locate_in_convex`.

Why the float filter is proven: rounding to float64 is monotone, so a point
whose exact x lies in [min x, max x] of a quad has a rounded x in the rounded
interval; bucket indices are monotone functions of the rounded coordinates.
Dropping a pair on float evidence therefore never drops a point that could lie
in the quad; only the kept pairs are decided, exactly.

Examples
--------
>>> import numpy as np
>>> from exactquads.points import as_point_set
>>> ps = as_point_set([(0, 0), (2, 0), (2, 2), (0, 2), (1, 1), (4, 1)])
>>> valid_mask(ps, np.array([[0, 1, 2, 3], [1, 5, 2, 4]])).tolist()
[False, True]
>>> is_valid_quad(ps, [3, 1, 0, 2])  # any order of four indices
False
"""

from __future__ import annotations

from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.points import PointSet, as_point_set, index_rows
from exactquads.predicates import Location, convex_quads, locate_in_convex, orient2d

__all__ = ["PointIndex", "classify_quads", "empty_mask", "is_valid_quad", "valid_mask"]

#: (quad, point) pairs decided per chunk: bounds the memory of one pass.
PAIRS_PER_CHUNK = 1 << 21


class PointIndex:
    """Points of a PointSet sorted into a rank-space bucket grid.

    Bucket column of a point = its rank among the rounded x coordinates times
    ``columns / n`` (likewise rows for y), so every column and every row holds
    about the same number of points whatever the distribution.  Points are
    stored sorted by bucket (row-major), with the start of every bucket.
    """

    def __init__(self, points: PointSet, *, per_bucket: float = 3.0) -> None:
        n = points.n
        side = max(1, int(np.ceil(np.sqrt(n / per_bucket))))
        self.columns = self.rows = side
        self.x = x = np.ascontiguousarray(points.floats[:, 0])
        self.y = y = np.ascontiguousarray(points.floats[:, 1])
        self.sorted_x = sorted_x = np.sort(x)
        self.sorted_y = sorted_y = np.sort(y)
        # bucket ranges of each point's coordinate value (ties span buckets)
        self.column_low = self._bucket(np.searchsorted(sorted_x, x, side="left"), n)
        self.column_high = self._bucket(np.searchsorted(sorted_x, x, side="right") - 1, n)
        self.row_low = self._bucket(np.searchsorted(sorted_y, y, side="left"), n)
        self.row_high = self._bucket(np.searchsorted(sorted_y, y, side="right") - 1, n)
        rank_x = np.empty(n, dtype=np.int64)
        rank_y = np.empty(n, dtype=np.int64)
        rank_x[np.argsort(x, kind="stable")] = np.arange(n)
        rank_y[np.argsort(y, kind="stable")] = np.arange(n)
        bucket = self._bucket(rank_y, n) * self.columns + self._bucket(rank_x, n)
        self.order = np.argsort(bucket, kind="stable")
        counts = np.bincount(bucket, minlength=self.columns * self.rows)
        self.start = np.concatenate(([0], np.cumsum(counts)))
        # summed-area table of bucket counts: points in any bucket rectangle in O(1)
        table = np.zeros((self.rows + 1, self.columns + 1), dtype=np.int64)
        table[1:, 1:] = counts.reshape(self.rows, self.columns).cumsum(0).cumsum(1)
        self.table = table

    def centroid_bucket(self, quads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Bucket column and row of the float centroid of each quad's vertices."""
        n = len(self.x)
        columns = []
        for values, ordered in ((self.x, self.sorted_x), (self.y, self.sorted_y)):
            centre = np.take(values, quads).mean(axis=1)
            rank = np.minimum(np.searchsorted(ordered, centre), n - 1)
            columns.append(self._bucket(rank, n))
        return columns[0], columns[1]

    def _bucket(self, rank: np.ndarray, n: int) -> np.ndarray:
        return rank * self.columns // max(n, 1)

    def quad_buckets(self, quads: np.ndarray) -> tuple[np.ndarray, ...]:
        """Bucket rectangles (c0, c1, r0, r1), inclusive, holding every point whose
        rounded coordinates lie in the rounded bounding box of each quad."""

        def low(values):
            return np.minimum(
                np.minimum(values[:, 0], values[:, 1]), np.minimum(values[:, 2], values[:, 3])
            )

        def high(values):
            return np.maximum(
                np.maximum(values[:, 0], values[:, 1]), np.maximum(values[:, 2], values[:, 3])
            )

        return (
            low(self.column_low[quads]),
            high(self.column_high[quads]),
            low(self.row_low[quads]),
            high(self.row_high[quads]),
        )

    def count(self, c0, c1, r0, r1) -> np.ndarray:
        """Number of points in each bucket rectangle (0 for empty rectangles)."""
        good = (c1 >= c0) & (r1 >= r0)
        c1, r1 = np.where(good, c1, c0 - 1), np.where(good, r1, r0 - 1)
        t = self.table
        total = t[r1 + 1, c1 + 1] - t[r0, c1 + 1] - t[r1 + 1, c0] + t[r0, c0]
        return np.where(good, total, 0)

    def pairs(self, c0, c1, r0, r1) -> tuple[np.ndarray, np.ndarray]:
        """All (box, point) pairs with the point in the box's bucket rectangle,
        as two index arrays (box row, distinct point index)."""
        rows = np.maximum(r1 - r0 + 1, 0) * (c1 >= c0)
        box = np.repeat(np.arange(len(c0)), rows)
        row = r0[box] + _ranks_within(rows)
        first = self.start[row * self.columns + c0[box]]
        last = self.start[row * self.columns + c1[box] + 1]
        sizes = last - first
        which = np.repeat(box, sizes)
        position = np.repeat(first, sizes) + _ranks_within(sizes)
        return which, self.order[position]


def _ranks_within(sizes: np.ndarray) -> np.ndarray:
    """0, 1, ..., s-1 for every s in `sizes`, concatenated."""
    total = int(sizes.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    starts = np.cumsum(sizes) - sizes
    return np.arange(total, dtype=np.int64) - np.repeat(starts, sizes)


def empty_mask(
    points: PointSet, quads: np.ndarray, *, index: PointIndex | None = None
) -> np.ndarray:
    """True for each strictly convex CCW quad row whose closed region holds no
    point of S besides its four vertices (no checks on the rows)."""
    quads = np.asarray(quads, dtype=np.int64).reshape(-1, 4)
    empty = np.ones(len(quads), dtype=bool)
    if len(quads) == 0:
        return empty
    index = index or PointIndex(points)
    box = _float_boxes(points.floats, quads)
    buckets = index.quad_buckets(quads)
    # Pass 1: the bucket of the vertices' centroid (inside the quad).  Quads
    # holding points usually hold one there, which spares scanning their
    # whole (often large) box; which bucket is tried only affects the speed.
    column, row = index.centroid_bucket(quads)
    empty = _empty_pass(points, index, quads, box, (column, column, row, row), empty)
    # Pass 2: every bucket the bounding box meets, for the quads still empty.
    todo = np.flatnonzero(empty)
    box = tuple(side[todo] for side in box)
    buckets = tuple(side[todo] for side in buckets)
    empty[todo] = _empty_pass(points, index, quads[todo], box, buckets, empty[todo])
    return empty


def _float_boxes(floats: np.ndarray, quads: np.ndarray) -> tuple[np.ndarray, ...]:
    """Rounded bounding boxes (x low, x high, y low, y high) of the quads."""
    x, y = floats[quads, 0], floats[quads, 1]
    return (
        np.minimum(np.minimum(x[:, 0], x[:, 1]), np.minimum(x[:, 2], x[:, 3])),
        np.maximum(np.maximum(x[:, 0], x[:, 1]), np.maximum(x[:, 2], x[:, 3])),
        np.minimum(np.minimum(y[:, 0], y[:, 1]), np.minimum(y[:, 2], y[:, 3])),
        np.maximum(np.maximum(y[:, 0], y[:, 1]), np.maximum(y[:, 2], y[:, 3])),
    )


def _empty_pass(points: PointSet, index: PointIndex, quads, box, buckets, empty) -> np.ndarray:
    """Copy of `empty`, cleared for the quads with a point in their bucket
    rectangles, in chunks of at most about PAIRS_PER_CHUNK candidate pairs."""
    empty = empty.copy()
    cumulative = np.cumsum(index.count(*buckets))
    begin = 0
    while begin < len(quads):
        done = int(cumulative[begin - 1]) if begin else 0
        end = int(np.searchsorted(cumulative, done + PAIRS_PER_CHUNK, side="right"))
        end = max(begin + 1, end)
        part = slice(begin, end)
        empty[part] &= _empty_chunk(
            points, index, quads[part], [b[part] for b in box], [b[part] for b in buckets]
        )
        begin = end
    return empty


def _empty_chunk(points: PointSet, index: PointIndex, quads, box, buckets) -> np.ndarray:
    which, point = index.pairs(*buckets)
    # proven float filter on the closed bounding box (rounding is monotone)
    x, y = index.x[point], index.y[point]
    keep = (x >= box[0][which]) & (x <= box[1][which])
    keep &= (y >= box[2][which]) & (y <= box[3][which])
    which, point = which[keep], point[keep]
    rows = quads[which]
    keep = (rows[:, 0] != point) & (rows[:, 1] != point)
    keep &= (rows[:, 2] != point) & (rows[:, 3] != point)
    which, point = which[keep], point[keep]
    location = locate_in_convex(points, quads, which, point)
    empty = np.ones(len(quads), dtype=bool)
    empty[which[location >= Location.BOUNDARY]] = False
    return empty


def valid_mask(points: Any, quads: Any) -> np.ndarray:
    """Exact validity of counter-clockwise strictly convex quads.

    Parameters
    ----------
    points
        A PointSet or anything :func:`exactquads.points.as_point_set` accepts;
        quads index its distinct points.
    quads
        (m, 4) point indices, each row strictly convex and counter-clockwise
        (any rotation), e.g. the ``ordered`` output of
        :func:`exactquads.predicates.convex_quads`.

    Returns
    -------
    numpy.ndarray
        (m,) bool: True iff no other point of S lies in the closed quad.

    Raises
    ------
    InputError
        If a row is not a strictly convex counter-clockwise quad (naming it), or
        an index is out of range.  Use :func:`classify_quads` for arbitrary rows.
    """
    ps = as_point_set(points)
    quads = index_rows(quads, 4, count=ps.n)
    if len(quads):
        turns = [
            orient2d(ps, quads[:, i], quads[:, (i + 1) % 4], quads[:, (i + 2) % 4])
            for i in range(4)
        ]
        bad = np.flatnonzero(np.min(turns, axis=0) <= 0)
        if len(bad):
            raise InputError(
                f"quad {int(bad[0])} {quads[bad[0]].tolist()} is not strictly convex and "
                "counter-clockwise (use classify_quads for arbitrary 4-tuples)"
            )
    return empty_mask(ps, quads)


def classify_quads(points: Any, quads: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact classification of arbitrary 4-tuples of point indices.

    Returns
    -------
    convex, ordered, valid
        ``convex`` (m,) bool: strictly convex position; ``ordered`` (m, 4):
        convex rows counter-clockwise with the smallest index first (others
        as given); ``valid`` (m,) bool: convex and no other point in the
        closed quad.  Rows with a repeated index are neither.
    """
    ps = as_point_set(points)
    quads = index_rows(quads, 4, count=ps.n)
    convex, ordered = convex_quads(ps, quads)
    valid = np.zeros(len(quads), dtype=bool)
    valid[convex] = empty_mask(ps, ordered[convex])
    return convex, ordered, valid


def is_valid_quad(points: Any, quad: Any) -> bool:
    """Whether four point indices (any order) form a valid quad of `points`."""
    return bool(classify_quads(points, np.asarray(quad).reshape(1, 4))[2][0])
