"""Exact validity of quads: strictly convex, and no other point in the closed quad.

A quad is *valid* iff its four points are in strictly convex position and no
other point of S lies in the closed quad (interior or boundary).  Emptiness is
decided for all quads at once: the points are sorted into a grid of cells in
*rank space* (cell boundaries at quantiles of x and of y, so clusters and
lines do not overload a cell), listed row by row and by x inside a row, so
the points of one row of a quad's cell rectangle are one slice of that list.
A first pass tries the points of one cell near each quad's centre (most quads
holding a point hold one there); the second tries every point of the cell
rectangle of the bounding box of each quad still empty.  Every (quad, point)
pair is decided exactly, edge by edge (:meth:`_Edges._inside_fast`).

Why the cells are a proven filter: rounding to float64 is monotone, so a
point whose exact x lies in [min x, max x] of a quad has a rounded x in the
rounded interval, hence an x rank in the rank range of that interval (ranks
are positions in the sorted rounded coordinates; equal values take all their
ranks) and a column between the quad's extreme columns; likewise for y and
rows.  Skipping the points outside a quad's cell rectangle (or, on the slower
exact routes, outside its rounded bounding box) therefore never skips a point
that could lie in the quad; only the pairs tried are decided, exactly.

Point indices at the public functions of :mod:`exactquads.quads` are rows of
the `points` as the caller passed them (:class:`CallerRows` is the door): for
a sequence, array or file, its rows, duplicates included, and the same for a
:class:`~exactquads.geometry.points.PointSet` made from them (so a result's
``points`` and ``quads`` go together); a PointSet's ``distinct_view`` reads
indices as its distinct rows 0 .. n-1, which is how the library calls these
functions.  A quad (or tetrahedron, triangle)
naming two rows that are one point is degenerate: not strictly convex, never
valid.  Indices a function finds itself (valid quads, triangles) name the
first row of each distinct point, as ``Quadrangulation.quads`` does; rows the
caller gave and a function only reorders keep the caller's own indices.

Examples
--------
>>> import numpy as np
>>> from exactquads.geometry.points import as_point_set
>>> ps = as_point_set([(0, 0), (2, 0), (2, 2), (0, 2), (1, 1), (4, 1)])
>>> valid_mask(ps, np.array([[0, 1, 2, 3], [1, 5, 2, 4]])).tolist()
[False, True]
>>> is_valid_quad(ps, [3, 1, 0, 2])  # any order of four indices
False
>>> square = [(0, 0), (0, 0), (1, 0), (1, 1), (0, 1)]  # row 1 repeats row 0
>>> is_valid_quad(square, [0, 2, 3, 4]), is_valid_quad(square, [0, 1, 2, 3])
(True, False)
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.kernel import Route, coordinate_bound, filtered_difference, route_for
from exactquads.geometry.points import PointSet, as_point_set, index_rows
from exactquads.geometry.predicates import convex_quads, orient2d

__all__ = [
    "CallerRows",
    "PointIndex",
    "classify_quads",
    "empty_mask",
    "is_valid_quad",
    "valid_mask",
]

#: (quad, point) pairs decided per chunk: bounds the memory of one pass.
PAIRS_PER_CHUNK = 1 << 21
#: Quads per chunk of :func:`empty_mask` (their per-quad arrays stay in cache).
QUADS_PER_CHUNK = 1 << 12
#: Points per cell of the probe grid (the first pass tries one cell per quad).
PROBE_CELL = 3.0


class CallerRows:
    """The door between the caller's point rows and the distinct points.

    ``points`` is the PointSet the work runs on (its distinct rows are its
    indices).  When the caller's points hold duplicates (``mapped``; raw points,
    or a PointSet that merged some), :meth:`rows` checks indices against the
    caller's N rows, :meth:`distinct` maps them in and :meth:`caller` maps
    indices found on the distinct points out, to the first row of each;
    otherwise all three leave indices as they are.  A PointSet's
    :attr:`~exactquads.geometry.points.PointSet.distinct_view` speaks distinct
    rows: the library's own calls pass it.
    """

    def __init__(self, points: Any) -> None:
        self.source = ps = as_point_set(points)
        self.mapped = bool(ps.merged)
        self.points = ps.distinct_view
        self.count = ps.n_input if self.mapped else ps.n
        self._given: PointSet | None = None

    def rows(self, rows: Any, width: int, *, what: str = "quad") -> np.ndarray:
        """The caller's index rows, checked (:func:`index_rows`)."""
        return index_rows(rows, width, count=self.count, what=what)

    def distinct(self, rows: np.ndarray) -> np.ndarray:
        """Caller rows -> rows of distinct points (equal points become equal indices)."""
        return self.source.inverse[rows] if self.mapped else rows

    def caller(self, rows: np.ndarray) -> np.ndarray:
        """Distinct-point indices -> the caller's first row of each point.  The
        map is increasing, so sorted rows and smallest-first rows stay so."""
        return self.source.original[rows] if self.mapped else rows

    def given(self) -> PointSet:
        """The caller's rows as a point set, equal points kept apart: for
        orientation decisions (ordering a caller's row keeps its indices; two
        rows that are one point have orientation 0, so degenerate).  Never for
        emptiness, where a copy of a corner is not another point."""
        if not self.mapped:
            return self.points
        if self._given is None:
            ps, every = self.source, np.arange(self.source.n_input, dtype=np.int64)
            self._given = replace(
                ps, ints=ps.ints[ps.inverse], floats=ps.floats[ps.inverse],
                original=every, inverse=every, merged=(),
            )  # fmt: skip
        return self._given


class PointIndex:
    """Points of a PointSet in a rank-space grid of cells, listed row by row and
    by x inside a row.

    Row (strip) of a point = its rank among the rounded y coordinates times
    ``rows / n``, column = its x rank times ``columns / n``, so every row and
    every column holds about the same number of points whatever the
    distribution.  ``order`` lists the points row by row, by increasing x rank
    inside a row (hence by column); ``start[row * columns + column]`` is where
    the points of a cell begin in that list, so the points of one row and a
    range of columns are one slice.  About sqrt(n) points per row and four
    columns per row's worth of points: a quad's boxes then add few points at
    their ends.  Per point, ``column_low``/``column_high`` and
    ``row_low``/``row_high`` are the cells holding its rounded coordinate
    values (equal values span several ranks).
    """

    def __init__(self, points: PointSet, *, per_row: float | None = None) -> None:
        n = points.n
        per_row = float(np.sqrt(max(n, 1))) if per_row is None else max(per_row, 1.0)
        self.n = n
        self.rows = max(1, int(np.ceil(n / per_row)))
        self.columns = max(1, 4 * self.rows if n >= 16 else self.rows)
        self.x = x = np.ascontiguousarray(points.floats[:, 0])
        self.y = y = np.ascontiguousarray(points.floats[:, 1])
        sorted_x, sorted_y = np.sort(x), np.sort(y)
        self.column_low = self._cell(np.searchsorted(sorted_x, x, side="left"), self.columns)
        self.column_high = self._cell(np.searchsorted(sorted_x, x, side="right") - 1, self.columns)
        self.row_low = self._cell(np.searchsorted(sorted_y, y, side="left"), self.rows)
        self.row_high = self._cell(np.searchsorted(sorted_y, y, side="right") - 1, self.rows)
        self.rank_x = np.empty(n, dtype=np.int64)
        self.rank_y = np.empty(n, dtype=np.int64)
        self.rank_x[np.argsort(x, kind="stable")] = np.arange(n)
        self.rank_y[np.argsort(y, kind="stable")] = np.arange(n)
        row = self._cell(self.rank_y, self.rows)
        cell = row * self.columns + self._cell(self.rank_x, self.columns)
        self.order = np.argsort(row * n + self.rank_x)  # by row, then x rank
        counts = np.bincount(cell, minlength=self.rows * self.columns)
        self.start = np.concatenate(([0], np.cumsum(counts)))
        # a square rank-space grid of about PROBE_CELL points per cell, for the probes
        self.probe_side = side = max(1, int(np.ceil(np.sqrt(n / PROBE_CELL))))
        probe_cell = self._cell(self.rank_y, side) * side + self._cell(self.rank_x, side)
        position = np.empty(n, dtype=np.int64)
        position[self.order] = np.arange(n)
        self.probe_listed = position[np.argsort(probe_cell, kind="stable")]
        probe_counts = np.bincount(probe_cell, minlength=side * side)
        self.probe_start = np.concatenate(([0], np.cumsum(probe_counts)))
        # coordinates in listed order, for the filters and the exact tests
        self.listed_floats = (x[self.order], y[self.order])
        self.route = _edge_route(points)
        if self.route is Route.INT64:
            ints = points.ints[self.order].astype(np.int64)
            self.listed_ints = (np.ascontiguousarray(ints[:, 0]), np.ascontiguousarray(ints[:, 1]))
        else:
            self.listed_ints = None

    def _cell(self, rank: np.ndarray, cells: int) -> np.ndarray:
        return rank * cells // max(self.n, 1)

    def quad_cells(self, quads: np.ndarray) -> tuple[np.ndarray, ...]:
        """Cell rectangles (c0, c1, r0, r1), inclusive, holding every point whose
        rounded coordinates lie in the rounded bounding box of each quad
        (`quads` given as (4, m) columns of point indices)."""
        return (
            _least(self.column_low, quads),
            _most(self.column_high, quads),
            _least(self.row_low, quads),
            _most(self.row_high, quads),
        )

    def segments(self, c0, c1, r0, r1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Slices of ``order``: (box, first, end) for every row of every cell
        rectangle, its points in columns c0 .. c1."""
        rows = r1 - r0 + 1
        box = np.repeat(np.arange(len(c0)), rows)
        base = (r0[box] + _ranks_within(rows)) * self.columns
        return box, self.start[base + c0[box]], self.start[base + c1[box] + 1]

    def pairs(self, c0, c1, r0, r1) -> tuple[np.ndarray, np.ndarray]:
        """All (box, point) pairs with the point in the box's cell rectangle,
        as two index arrays (box row, distinct point index)."""
        box, first, end = self.segments(c0, c1, r0, r1)
        sizes = end - first
        return np.repeat(box, sizes), self.order[np.repeat(first, sizes) + _ranks_within(sizes)]

    def probes(self, quads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(quad, listed position) pairs: the points of the probe cell of the mean
        ranks of each quad's vertices (a guess at a point inside, for speed
        only; `quads` as (4, m) columns)."""
        side = self.probe_side
        mean_x = np.take(self.rank_x, quads).sum(axis=0) // 4
        mean_y = np.take(self.rank_y, quads).sum(axis=0) // 4
        cell = self._cell(mean_y, side) * side + self._cell(mean_x, side)
        first = self.probe_start[cell]
        sizes = self.probe_start[cell + 1] - first
        which = np.repeat(np.arange(quads.shape[1]), sizes)
        return which, self.probe_listed[np.repeat(first, sizes) + _ranks_within(sizes)]


def _edge_route(points: PointSet) -> Route:
    """Route of the edge tests ``ex py - ey px >= ex vy - ey vx`` (two sides
    of 2 terms each, see :meth:`_Edges._inside_fast`): FLOAT64 or INT64 when
    the kernel proves them exact, else FILTERED orientations for exact float
    coordinates, else PYTHON (:func:`orient2d` itself)."""
    route = route_for(coordinate_bound(points.ints), terms=2)
    if route is Route.PYTHON and points.float_exact:
        return Route.FILTERED
    return route


def _least(values: np.ndarray, quads: np.ndarray) -> np.ndarray:
    v = np.take(values, quads)
    return np.minimum(np.minimum(v[0], v[1]), np.minimum(v[2], v[3]))


def _most(values: np.ndarray, quads: np.ndarray) -> np.ndarray:
    v = np.take(values, quads)
    return np.maximum(np.maximum(v[0], v[1]), np.maximum(v[2], v[3]))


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
    for begin in range(0, len(quads), QUADS_PER_CHUNK):
        part = slice(begin, begin + QUADS_PER_CHUNK)
        empty[part] = _empty_part(points, index, np.ascontiguousarray(quads[part].T))
    return empty


def _empty_part(points: PointSet, index: PointIndex, quads: np.ndarray) -> np.ndarray:
    """Emptiness of the quads given as (4, m) columns of point indices."""
    edges = _Edges(points, index, quads)
    empty = np.ones(quads.shape[1], dtype=bool)
    # Pass 1: the points of the probe cell of the vertices' mean ranks (often
    # inside the quad).  Quads holding points usually hold one there,
    # which spares scanning their whole box; which points are tried only
    # affects the speed.
    which, position = index.probes(quads)
    empty[which[edges.inside(which, position)]] = False
    # Pass 2: every point of the cell rectangle of the bounding box, for the
    # quads still empty, in chunks of about PAIRS_PER_CHUNK pairs.
    todo = np.flatnonzero(empty)
    if len(todo) == 0:
        return empty
    box, first, end = index.segments(*index.quad_cells(quads[:, todo]))
    box = todo[box]
    cumulative = np.cumsum(end - first)
    x, y = index.listed_floats
    begin = 0
    while begin < len(box):
        done = int(cumulative[begin - 1]) if begin else 0
        stop = int(np.searchsorted(cumulative, done + PAIRS_PER_CHUNK, side="right"))
        stop = max(begin + 1, stop)
        sizes = end[begin:stop] - first[begin:stop]
        which = np.repeat(box[begin:stop], sizes)
        position = np.repeat(first[begin:stop], sizes) + _ranks_within(sizes)
        if edges.route in (Route.FILTERED, Route.PYTHON):  # their exact tests cost more
            # proven float filter on the closed bounding box (rounding is monotone)
            px, py = x[position], y[position]
            keep = (px >= edges.xlow[which]) & (px <= edges.xhigh[which])
            keep &= (py >= edges.ylow[which]) & (py <= edges.yhigh[which])
            which, position = which[keep], position[keep]
        empty[which[edges.inside(which, position)]] = False
        begin = stop
    return empty


class _Edges:
    """The four directed edges of each quad of a chunk, for exact point tests."""

    def __init__(self, points: PointSet, index: PointIndex, quads: np.ndarray) -> None:
        self.points, self.index, self.quads = points, index, quads
        self.route = route = index.route
        if route in (Route.FILTERED, Route.PYTHON):  # bounding boxes, for the filter
            self.xlow, self.xhigh = _least(index.x, quads), _most(index.x, quads)
            self.ylow, self.yhigh = _least(index.y, quads), _most(index.y, quads)
        if route is Route.PYTHON:
            return
        if route is Route.INT64:
            ints = points.ints
            vx = np.take(np.ascontiguousarray(ints[:, 0], dtype=np.int64), quads)
            vy = np.take(np.ascontiguousarray(ints[:, 1], dtype=np.int64), quads)
        else:
            vx, vy = np.take(index.x, quads), np.take(index.y, quads)
        # vertex i and edge vector i -> i + 1 (rows of (4, m) arrays)
        self.vx, self.vy = vx, vy
        self.ex, self.ey = np.roll(vx, -1, axis=0) - vx, np.roll(vy, -1, axis=0) - vy
        if route is not Route.FILTERED:
            # edge i keeps p iff ex py - ey px >= ex vy - ey vx (= c), integers
            self.c = self.ex * vy - self.ey * vx

    def inside(self, which: np.ndarray, position: np.ndarray) -> np.ndarray:
        """Mask of the pairs (quad ``which[k]``, listed point ``position[k]``)
        whose point lies in the closed quad and is not one of its vertices."""
        quads = self.quads
        if self.route in (Route.FLOAT64, Route.INT64):
            # exact tests first (cheap), then drop the vertices among the few kept
            keep = self._inside_fast(which, position)
            point = self.index.order[position[keep]]
            w = which[keep]
            vertex = (quads[0][w] == point) | (quads[1][w] == point)
            vertex |= (quads[2][w] == point) | (quads[3][w] == point)
            mask = np.zeros(len(which), dtype=bool)
            mask[keep[~vertex]] = True
            return mask
        # vertices first: their zero determinants would go to exact arithmetic
        point = self.index.order[position]
        vertex = (quads[0][which] == point) | (quads[1][which] == point)
        vertex |= (quads[2][which] == point) | (quads[3][which] == point)
        keep = np.flatnonzero(~vertex)
        if self.route is Route.FILTERED:
            keep = keep[self._inside_filtered(which[keep], position[keep])]
        else:
            for i in range(4):
                a, b = quads[i][which[keep]], quads[(i + 1) % 4][which[keep]]
                keep = keep[orient2d(self.points, a, b, point[keep]) >= 0]
        mask = np.zeros(len(which), dtype=bool)
        mask[keep] = True
        return mask

    def _inside_fast(self, which: np.ndarray, position: np.ndarray) -> np.ndarray:
        """Positions k of the pairs with the point in the closed quad, exactly:
        edge i keeps the points with (v_i+1 - v_i) x (p - v_i) >= 0.

        The test is ``ex py - ey px >= c`` with ``c = ex vy - ey vx`` per edge:
        both sides are polynomials of 2 terms of coordinates and their
        differences, computed in float64 (route FLOAT64) or int64 (INT64),
        which :func:`exactquads.geometry.kernel.route_for` proves exact.
        Edges 0 and 2 are tested first, then the pairs left are compacted.
        """
        listed = self.index.listed_ints if self.route is Route.INT64 else self.index.listed_floats
        ex, ey, c = self.ex, self.ey, self.c
        px, py = listed[0][position], listed[1][position]
        good = ex[0][which] * py - ey[0][which] * px >= c[0][which]
        good &= ex[2][which] * py - ey[2][which] * px >= c[2][which]
        keep = np.flatnonzero(good)
        w, px, py = which[keep], px[keep], py[keep]
        good = ex[1][w] * py - ey[1][w] * px >= c[1][w]
        good &= ex[3][w] * py - ey[3][w] * px >= c[3][w]
        return keep[good]

    def _inside_filtered(self, which: np.ndarray, position: np.ndarray) -> np.ndarray:
        """:meth:`_inside_fast` on route FILTERED (coordinates exact in float64),
        one edge at a time: orient2d (v_i, v_i+1, p) in floats, certified by
        :func:`exactquads.geometry.kernel.filtered_difference`; undecided
        pairs go to :func:`orient2d`."""
        listed = self.index.listed_floats
        keep = np.arange(len(which))
        w = which
        px, py = listed[0][position], listed[1][position]
        for i in range(4):
            det, bound = filtered_difference(
                self.ex[i][w] * (py - self.vy[i][w]), self.ey[i][w] * (px - self.vx[i][w])
            )
            good = det > bound
            unsure = np.flatnonzero(~good & (det >= -bound))
            if len(unsure):
                a = self.quads[i][w[unsure]]
                b = self.quads[(i + 1) % 4][w[unsure]]
                p = self.index.order[position[keep[unsure]]]
                good[unsure] = orient2d(self.points, a, b, p) >= 0
            keep, w, px, py = keep[good], w[good], px[good], py[good]
        return keep


def valid_mask(points: Any, quads: Any) -> np.ndarray:
    """Exact validity of counter-clockwise strictly convex quads.

    Parameters
    ----------
    points
        A PointSet or anything :func:`exactquads.geometry.points.as_point_set` accepts;
        quads index its rows (module notes: the caller's, duplicates included).
    quads
        (m, 4) point indices, each row strictly convex and counter-clockwise
        (any rotation), e.g. the ``ordered`` output of
        :func:`exactquads.geometry.predicates.convex_quads`.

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
    door = CallerRows(points)
    quads = door.rows(quads, 4)
    if len(quads):
        given = door.given()
        turns = [
            orient2d(given, quads[:, i], quads[:, (i + 1) % 4], quads[:, (i + 2) % 4])
            for i in range(4)
        ]
        bad = np.flatnonzero(np.min(turns, axis=0) <= 0)
        if len(bad):
            raise InputError(
                f"quad {int(bad[0])} {quads[bad[0]].tolist()} is not strictly convex and "
                "counter-clockwise (use classify_quads for arbitrary 4-tuples)"
            )
    return empty_mask(door.points, door.distinct(quads))


def classify_quads(points: Any, quads: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact classification of arbitrary 4-tuples of point indices.

    Returns
    -------
    convex, ordered, valid
        ``convex`` (m,) bool: strictly convex position; ``ordered`` (m, 4):
        convex rows counter-clockwise with the smallest index first (others
        as given); ``valid`` (m,) bool: convex and no other point in the
        closed quad.  Rows naming one point twice (a repeated index, or two
        rows of a duplicated point) are neither; indices are the caller's.
    """
    door = CallerRows(points)
    quads = door.rows(quads, 4)
    convex, ordered = convex_quads(door.given(), quads)
    valid = np.zeros(len(quads), dtype=bool)
    valid[convex] = empty_mask(door.points, door.distinct(ordered[convex]))
    return convex, ordered, valid


def is_valid_quad(points: Any, quad: Any) -> bool:
    """Whether four point indices (any order) form a valid quad of `points`."""
    return bool(classify_quads(points, np.asarray(quad).reshape(1, 4))[2][0])
