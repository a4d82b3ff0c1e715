"""Independent exact checker of a claimed (partial) convex quadrangulation or mesh.

The checker trusts nothing it is given: it shares only :mod:`exactquads.geometry.points`
(exact input) and :mod:`exactquads.geometry.predicates` (exact orientation signs) with
the pipeline, so a bug in candidate generation, validity, the sweep or the
graph cannot hide itself here.  A wrong answer never raises: it is reported
as a list of problems; only malformed input (indices that are not integers,
points that cannot be read) raises :class:`~exactquads.errors.InputError`.

What a valid partial quadrangulation must satisfy, and how it is checked:

- every row names 4 existing, distinct points (``index_out_of_range``,
  ``bad_shape``, ``not_convex`` for a repeated or merged-duplicate point);
- the 4 points are in strictly convex position, in some order: no three
  collinear (``collinear_triple``), none inside the triangle of the others
  (``not_convex``);
- no other point of S in the closed quad (``point_inside``,
  ``point_on_boundary``), found with a rank grid and exact locate tests;
- no two rows name the same 4 points (``duplicate_quad``);
- interiors pairwise disjoint (``overlap``).

Why the overlap test below is complete.  Let P, Q be convex polygons with
vertices in S such that no point of S lies in the closed P except P's
vertices, and likewise for Q (the emptiness test above).  Suppose their
interiors meet.  If the boundary of Q misses int P, connectedness gives
int P inside int Q, so P's vertices lie in the closed Q, so they are Q's
vertices: the two rows name the same points (duplicate) or a triangle's
vertices are 3 of a quad's.  Otherwise a point z of an edge e of Q lies in
int P; walk along e from z towards each end: the walk leaves int P at a
point of the boundary of P.  If that point is inside an edge f of P it is
not an end of e (an end of e is a point of S on P's boundary that is not a
vertex of P), and e is not collinear with f (e meets int P), so e and f
cross properly.  If both exits are vertices u, v of P, the segment uv passes
through int P, so uv is a diagonal of P; and e = uv, since an end of e
beyond u would put the vertex u inside an edge of Q.  Hence: overlapping
interiors imply a proper edge crossing, equal vertex sets, a triangle whose
vertices are 3 of a quad's, or an edge of one element equal to a diagonal of
a quad; conversely each of these gives an interior overlap.  When emptiness
fails the answer is already invalid, and the overlap list may then be
incomplete.

Convex position (every point of S a strict hull vertex, found by the
vectorised test of :func:`_convex_position_cycle`) needs neither search.
Every element is empty: a strict hull vertex is not in the convex hull of
the other points, so it lies in no closed element it is not a vertex of.
And two edges cross properly iff their ends interleave along the hull, a
question of the hull positions alone (:func:`_interleave`, a sort).  So a
valid answer on convex points is certified in O(n log n) exact orientation
signs; only when some edges interleave does the general crossing search run,
to list the overlapping pairs.

Mesh mode (``triangles`` given) also checks every triangle (distinct points,
non-degenerate, empty), overlaps between all elements, that the union is
the convex hull (the exact doubled areas sum to the hull's doubled area;
with disjoint interiors and all vertices in S this means the union is the
hull), that every point of S is a vertex, and conformity (no point of S
inside an element edge: already part of closed emptiness).

Examples
--------
>>> grid = [(x, y) for y in range(3) for x in range(3)]
>>> report = certify(grid, [[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]])
>>> report.valid, report.h, report.q, report.rate
(True, 8, 4.0, 100.0)
>>> certify(grid, [[0, 2, 8, 6]]).problems[0].kind
'point_inside'
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.points import PointSet, as_point_set
from exactquads.geometry.predicates import Relation, orient2d, segment_relation

__all__ = [
    "CertificateReport",
    "Problem",
    "PROBLEM_KINDS",
    "certify",
    "hull",
    "hull_boundary_count",
]

PROBLEM_KINDS = (
    "bad_shape",
    "index_out_of_range",
    "not_convex",
    "collinear_triple",
    "duplicate_quad",
    "point_inside",
    "point_on_boundary",
    "overlap",
    # mesh mode only
    "degenerate_triangle",
    "duplicate_triangle",
    "area_mismatch",
    "unused_point",
)

#: Candidate (element, point) or (segment, segment) pairs handled per chunk.
_CHUNK = 2_000_000


@dataclass(frozen=True)
class Problem:
    """One thing wrong with the answer.

    ``rows`` are row numbers in the caller's ``quads`` (or, for elements
    marked ``"triangle"``, in ``triangles``); ``points`` caller point indices.
    """

    kind: str
    rows: tuple[int, ...]
    message: str
    element: str = "quad"
    points: tuple[int, ...] = ()


@dataclass
class CertificateReport:
    """Outcome of :func:`certify`.

    Attributes
    ----------
    n, n_input
        Distinct points, and points as given (duplicates included).
    h
        Points of S on the convex hull boundary (vertices and points on edges).
    q
        ``n - h/2 - 1`` (a half-integer when h is odd); None for collinear S.
    quads
        Number of quad rows given.
    rate
        ``100 * quads / q`` in percent; None when q is None or 0.
    valid
        True iff the quads form a partial convex quadrangulation of S.
    problems
        The first problems found (at most ``max_problems``).
    counts
        Number of problems of each kind found (all, not only those listed).
    mesh_valid
        Mesh mode only (else None): True iff quads and triangles form a
        conforming mesh of the convex hull using every point of S.
    """

    n: int
    n_input: int
    h: int
    q: float | None
    quads: int
    rate: float | None
    valid: bool
    problems: list[Problem] = field(default_factory=list)
    counts: dict[str, int] = field(default_factory=dict)
    triangles: int | None = None
    mesh_valid: bool | None = None

    def to_json(self) -> dict[str, Any]:
        """Plain-data form (``json.dumps`` works on it)."""
        data = asdict(self)
        data["problems"] = [
            {**asdict(p), "rows": list(p.rows), "points": list(p.points)} for p in self.problems
        ]
        return data

    def summary(self) -> str:
        """A few human-readable lines."""
        rate = "undefined (collinear points)" if self.rate is None else f"{self.rate:.2f}%"
        q = "undefined" if self.q is None else f"{self.q:g}"
        lines = [
            f"points: {self.n} distinct ({self.n_input} given), hull boundary h = {self.h}",
            f"quads: {self.quads}, q(n,h) = {q}, rate {rate}",
            f"valid partial convex quadrangulation: {'yes' if self.valid else 'NO'}",
        ]
        if self.mesh_valid is not None:
            lines.append(
                f"triangles: {self.triangles}, valid conforming mesh of the hull: "
                f"{'yes' if self.mesh_valid else 'NO'}"
            )
        if self.counts:
            lines.append("problems: " + ", ".join(f"{k} {v}" for k, v in self.counts.items()))
        for problem in self.problems:
            lines.append(f"  {problem.kind}: {problem.message}")
        return "\n".join(lines)


class _Problems:
    """Collects problems: counts every one, keeps the first `cap`."""

    def __init__(self, cap: int) -> None:
        self.cap = cap
        self.listed: list[Problem] = []
        self.counts: dict[str, int] = {}
        self.quads_invalid = False
        self.scope = "quad"

    def add(self, kind: str, count: int, make, *, about_quads: bool | None = None) -> None:
        """Count `count` problems of `kind`; `make(k)` builds the k-th for the list.

        `about_quads` says whether they make the quads (not only the mesh)
        invalid; by default ``self.scope == "quad"``.
        """
        if count <= 0:
            return
        self.quads_invalid |= (self.scope == "quad") if about_quads is None else about_quads
        self.counts[kind] = self.counts.get(kind, 0) + count
        for k in range(min(count, self.cap - len(self.listed))):
            self.listed.append(make(k))

    def any(self, kinds: Sequence[str] | None = None) -> bool:
        if kinds is None:
            return bool(self.counts)
        return any(self.counts.get(k, 0) for k in kinds)


# ------------------------------------------------------------------------- hull


def hull(points: Any) -> tuple[np.ndarray, np.ndarray]:
    """Exact convex hull of a point set.

    Returns ``(vertices, boundary)``: distinct-point indices of the strict hull
    vertices in counter-clockwise order starting at the lexicographically
    smallest point, and of every point on the hull boundary (vertices and
    points inside hull edges), in the same cyclic order.  For collinear sets
    (fewer than 3 vertices) the vertices are the two ends and the boundary is
    every point, sorted along the line.
    """
    ps = as_point_set(points)
    n = ps.n
    if n <= 2:
        everything = np.arange(n, dtype=np.int64)
        return everything, everything  # fewer than 3 vertices: collinear
    cycle = _convex_position_cycle(ps)
    if cycle is not None:
        return cycle, cycle
    candidates = _hull_candidates(ps)
    coordinates = ps.ints[candidates].tolist()
    order = sorted(
        range(len(candidates)), key=lambda k: (int(coordinates[k][0]), int(coordinates[k][1]))
    )
    xy = [(int(coordinates[k][0]), int(coordinates[k][1])) for k in order]
    ids = [int(candidates[k]) for k in order]

    def chain(sequence: list[int], keep_collinear: bool) -> list[int]:
        out: list[int] = []
        for k in sequence:
            while len(out) >= 2:
                a, b, c = xy[out[-2]], xy[out[-1]], xy[k]
                turn = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
                if turn < 0 or (turn == 0 and not keep_collinear):
                    out.pop()
                else:
                    break
            out.append(k)
        return out

    forward = list(range(len(xy)))
    strict = chain(forward, False)[:-1] + chain(forward[::-1], False)[:-1]
    if len(strict) < 3:  # collinear: the two ends, and every point along the line
        return np.array([ids[0], ids[-1]], dtype=np.int64), np.array(ids, dtype=np.int64)
    loose = chain(forward, True)[:-1] + chain(forward[::-1], True)[:-1]
    return (
        np.array([ids[k] for k in strict], dtype=np.int64),
        np.array([ids[k] for k in loose], dtype=np.int64),
    )


def _convex_position_cycle(ps: PointSet) -> np.ndarray | None:
    """Every point in counter-clockwise order from the lexicographically
    smallest, when all are strict hull vertices; else None.  Vectorised.

    Let L and R be the lexicographically smallest and largest points.  The
    cycle is L, the points strictly right of the line LR in increasing
    lexicographic order, R, the points strictly left of it in decreasing
    order (a third point on the line LR is no strict vertex: None).  The
    first chain lies strictly below the line but for its ends, the second
    strictly above, and each is monotone in the lexicographic order (an
    infinitesimal rotation makes it x-monotone), so the cycle is a simple
    polygon.  If every three consecutive points turn strictly left, that
    simple polygon is strictly convex with every point of S a vertex: it is
    the hull, and every point a strict vertex.
    """
    xy = ps.exact_ints()
    order = np.array(sorted(range(ps.n), key=xy.__getitem__), dtype=np.int64)
    low, high, middle = order[0], order[-1], order[1:-1]
    side = orient2d(ps, np.full(len(middle), low), np.full(len(middle), high), middle)
    if (side == 0).any():
        return None
    cycle = np.concatenate([[low], middle[side < 0], [high], middle[side > 0][::-1]])
    turns = orient2d(ps, cycle, np.roll(cycle, -1), np.roll(cycle, -2))
    return cycle if (turns > 0).all() else None


def _hull_candidates(ps: PointSet) -> np.ndarray:
    """Points not strictly inside the polygon of the 8 extreme points
    (Akl–Toussaint): every hull boundary point survives, exactly."""
    P = ps.ints
    n = ps.n
    x, y = P[:, 0], P[:, 1]
    if P.dtype == object:
        s, d = x + y, x - y
    else:
        s, d = x.astype(object) + y, x.astype(object) - y  # no int64 overflow
    extremes = [
        int(np.argmin(x)),
        int(np.argmax(x)),
        int(np.argmin(y)),
        int(np.argmax(y)),
        int(np.argmin(s)),
        int(np.argmax(s)),
        int(np.argmin(d)),
        int(np.argmax(d)),
    ]
    # the extremes, in angular order around the hull: min x, min(x+y)... as a CCW cycle
    cycle = [extremes[i] for i in (0, 4, 2, 7, 1, 5, 3, 6)]  # minx, min s, miny, max d, ...
    cycle = [v for k, v in enumerate(cycle) if v != cycle[k - 1]]
    cycle = list(dict.fromkeys(cycle))
    if len(cycle) < 3:
        return np.arange(n, dtype=np.int64)
    everyone = np.arange(n, dtype=np.int64)
    inside = np.ones(n, dtype=bool)
    for k in range(len(cycle)):
        a = np.full(n, cycle[k], dtype=np.int64)
        b = np.full(n, cycle[(k + 1) % len(cycle)], dtype=np.int64)
        inside &= orient2d(ps, a, b, everyone) > 0
    if not inside.any() or len(cycle) < 3:
        return everyone
    # The cycle may fail to be strictly convex (repeated directions); then the
    # test is still sound: strictly left of every edge of a CCW closed walk
    # through hull points implies strictly inside the hull.  Guard the walk's
    # orientation: if its signed area is not positive, keep everyone.
    area = 0
    for k in range(len(cycle)):
        (ax, ay), (bx, by) = ps.ints[cycle[k]].tolist(), ps.ints[cycle[k - 1]].tolist()
        area += int(bx) * int(ay) - int(ax) * int(by)
    if area <= 0:
        return everyone
    return everyone[~inside]


def hull_boundary_count(points: Any) -> int:
    """Number h of points of S on the convex hull boundary (vertices and points
    on hull edges), exactly.  For collinear S every point counts: h = n."""
    return len(hull(points)[1])


def _is_collinear(ps: PointSet) -> bool:
    return len(hull(ps)[0]) < 3


# ------------------------------------------------------------------ rank grid


@dataclass
class _RankGrid:
    """A bucket grid over the points in *rank* space: coordinates are replaced
    by their dense rank (exact, order-preserving), so bucketing never rounds
    and adapts to clustered inputs."""

    rx: np.ndarray
    ry: np.ndarray
    cx: np.ndarray
    cy: np.ndarray
    side: int
    start: np.ndarray  # CSR over cells: points of cell c are order[start[c]:start[c+1]]
    order: np.ndarray

    @classmethod
    def build(cls, ps: PointSet) -> _RankGrid:
        n = ps.n
        rx = np.unique(ps.ints[:, 0], return_inverse=True)[1].ravel().astype(np.int64)
        ry = np.unique(ps.ints[:, 1], return_inverse=True)[1].ravel().astype(np.int64)
        side = max(1, int(math.isqrt(max(n // 2, 1))))
        cx = rx * side // (int(rx.max()) + 1)
        cy = ry * side // (int(ry.max()) + 1)
        cell = cx * side + cy
        order = np.argsort(cell, kind="stable")
        start = np.zeros(side * side + 1, dtype=np.int64)
        np.cumsum(np.bincount(cell, minlength=side * side), out=start[1:])
        return cls(rx, ry, cx, cy, side, start, order)


def _expand(counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(owner, offset) for owner k repeated counts[k] times with offsets 0..counts[k]-1."""
    owner = np.repeat(np.arange(len(counts), dtype=np.int64), counts)
    first = np.cumsum(counts) - counts
    return owner, np.arange(len(owner), dtype=np.int64) - first[owner]


def _chunks(costs: np.ndarray, limit: int = _CHUNK):
    """Consecutive index ranges of `costs` whose sums stay near `limit`."""
    total = np.cumsum(costs)
    begin = 0
    while begin < len(costs):
        base = total[begin - 1] if begin else 0
        end = int(np.searchsorted(total, base + limit, side="right"))
        end = max(end, begin + 1)
        yield begin, end
        begin = end


def _points_in_elements(
    ps: PointSet, grid: _RankGrid, elements: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All (element, point, location) with a point of S, not a vertex of the
    element, in the closed element (CCW strictly convex rows of width k)."""
    k = elements.shape[1]
    rx, ry = grid.rx[elements], grid.ry[elements]
    x0, x1 = rx.min(axis=1), rx.max(axis=1)
    y0, y1 = ry.min(axis=1), ry.max(axis=1)
    cx, cy = grid.cx[elements], grid.cy[elements]
    cx0, cx1, cy0, cy1 = cx.min(axis=1), cx.max(axis=1), cy.min(axis=1), cy.max(axis=1)
    width = cy1 - cy0 + 1
    cells_per = (cx1 - cx0 + 1) * width
    found_e, found_p, found_l = [], [], []
    # cost of an element ~ points in its cell block; estimate by cell count * density
    density = max(1, ps.n // max(1, grid.side * grid.side))
    for begin, end in _chunks(cells_per * density):
        owner, offset = _expand(cells_per[begin:end])
        owner += begin
        cell = (
            (cx0[owner] + offset // width[owner]) * grid.side + cy0[owner] + offset % width[owner]
        )
        counts = grid.start[cell + 1] - grid.start[cell]
        which, rank = _expand(counts)
        e = owner[which]
        p = grid.order[grid.start[cell[which]] + rank]
        keep = (
            (grid.rx[p] >= x0[e])
            & (grid.rx[p] <= x1[e])
            & (grid.ry[p] >= y0[e])
            & (grid.ry[p] <= y1[e])
        )
        e, p = e[keep], p[keep]
        keep = (elements[e] != p[:, None]).all(axis=1)
        e, p = e[keep], p[keep]
        if not len(e):
            continue
        rows = elements[e]
        low = np.ones(len(e), dtype=np.int8)
        for i in range(k):
            low = np.minimum(low, orient2d(ps, rows[:, i], rows[:, (i + 1) % k], p))
        hit = low >= 0
        found_e.append(e[hit])
        found_p.append(p[hit])
        found_l.append(low[hit])
    if not found_e:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, empty.astype(np.int8)
    return np.concatenate(found_e), np.concatenate(found_p), np.concatenate(found_l)


def _crossing_segments(ps: PointSet, grid: _RankGrid, segments: np.ndarray) -> np.ndarray:
    """Pairs (i, j), i < j, of segments (rows of 2 point indices) that cross
    properly; broad phase by rank-grid cells, each pair tested in the one cell
    holding the low corner of the two boxes' intersection."""
    cx, cy = grid.cx[segments], grid.cy[segments]
    cx0, cx1, cy0, cy1 = cx.min(axis=1), cx.max(axis=1), cy.min(axis=1), cy.max(axis=1)
    width = cy1 - cy0 + 1
    cells_per = (cx1 - cx0 + 1) * width
    owner, offset = _expand(cells_per)
    cell = (cx0[owner] + offset // width[owner]) * grid.side + cy0[owner] + offset % width[owner]
    order = np.argsort(cell, kind="stable")
    owner, cell = owner[order], cell[order]
    boundaries = np.flatnonzero(np.diff(cell)) + 1
    first = np.concatenate([[0], boundaries])
    size = np.diff(np.concatenate([first, [len(cell)]]))
    group_start = np.repeat(first, size)
    partners = (group_start + np.repeat(size, size)) - np.arange(len(cell)) - 1
    rx, ry = grid.rx[segments], grid.ry[segments]
    x0, x1, y0, y1 = rx.min(axis=1), rx.max(axis=1), ry.min(axis=1), ry.max(axis=1)
    found = []
    for begin, end in _chunks(partners):
        which, rank = _expand(partners[begin:end])
        which += begin
        i, j = owner[which], owner[which + 1 + rank]
        here = cell[which]
        keep = (np.maximum(cx0[i], cx0[j]) * grid.side + np.maximum(cy0[i], cy0[j])) == here
        keep &= (x0[i] <= x1[j]) & (x0[j] <= x1[i]) & (y0[i] <= y1[j]) & (y0[j] <= y1[i])
        i, j = i[keep], j[keep]
        shared = (segments[i][:, :, None] == segments[j][:, None, :]).any(axis=(1, 2))
        i, j = i[~shared], j[~shared]  # a shared endpoint rules out a proper crossing
        relation = segment_relation(
            ps, segments[i, 0], segments[i, 1], segments[j, 0], segments[j, 1]
        )
        cross = relation == Relation.CROSS
        found.append(np.stack([np.minimum(i, j)[cross], np.maximum(i, j)[cross]], axis=1))
    if not found:
        return np.zeros((0, 2), dtype=np.int64)
    return np.concatenate(found)


def _interleave(ends: np.ndarray) -> bool:
    """True iff two chords interleave: a < c < b < d for chords (a, b), (c, d),
    given as rows of two distinct places 0..n-1 along a convex polygon.

    For points in strictly convex position, in their order along the hull,
    two segments with 4 distinct ends cross properly iff their ends
    interleave, and segments sharing an end never do.  No two interleave iff
    the chords nest like parentheses: list each chord's opening (at its low
    end) and closing (at its high end) by place, closings before openings at
    one place, closings of longer chords later and openings of longer chords
    earlier; then the chords nest iff each chord's closing is the first event
    after its opening at which the depth (openings minus closings so far)
    drops below the depth just after the opening.  Sorting: O(k log k).
    """
    k = len(ends)
    if k < 2:
        return False
    low, high = ends.min(axis=1), ends.max(axis=1)
    place = np.concatenate([low, high])
    opening = np.concatenate([np.ones(k, dtype=np.int64), np.zeros(k, dtype=np.int64)])
    tie = np.concatenate([-high, -low])  # openings: longer first; closings: shorter first
    order = np.lexsort((tie, opening, place))
    depth = np.cumsum(np.where(opening[order] == 1, 1, -1))
    event = np.empty(2 * k, dtype=np.int64)
    event[order] = np.arange(2 * k)
    start, stop = event[:k], event[k:]
    # the first event after each opening whose depth is one below the opening's
    by_depth = np.lexsort((np.arange(2 * k), depth))
    width = 2 * k + 1
    keys = depth[by_depth] * width + by_depth
    wanted = (depth[start] - 1) * width + start + 1
    found = np.searchsorted(keys, wanted)
    first = np.where(found < 2 * k, by_depth[np.minimum(found, 2 * k - 1)], -1)
    hit = (found < 2 * k) & (depth[first] == depth[start] - 1)
    return not bool((hit & (first == stop)).all())


# --------------------------------------------------------------------- parsing


def _as_rows(rows: Any, width: int, what: str) -> tuple[np.ndarray, np.ndarray]:
    """(array of well-shaped rows, their row numbers) and the bad-shape row numbers
    are returned via the mask; raise InputError on non-integer entries."""
    if (
        isinstance(rows, np.ndarray)
        and rows.ndim == 2
        and rows.shape[1] == width
        and (rows.dtype.kind in "iu" or rows.size == 0)
    ):
        return rows.astype(np.int64), np.ones(len(rows), dtype=bool)
    if isinstance(rows, np.ndarray) and rows.ndim == 2:
        if rows.dtype.kind in "iu":
            return np.zeros((0, width), dtype=np.int64), np.zeros(len(rows), dtype=bool)
        rows = rows.tolist()
    if isinstance(rows, np.ndarray) and rows.ndim == 1 and rows.size == 0:
        rows = []
    try:
        rows = list(rows)
    except TypeError:
        raise InputError(
            f"{what} must be a sequence of index rows, not {type(rows).__name__}"
        ) from None
    good = np.zeros(len(rows), dtype=bool)
    table = []
    for r, row in enumerate(rows):
        if isinstance(row, (str, bytes)):
            raise InputError(f"{what} row {r}: {row!r} is not a row of point indices")
        try:
            values = list(row)
        except TypeError:
            raise InputError(f"{what} row {r}: {row!r} is not a row of point indices") from None
        for v in values:
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
                if isinstance(v, (float, np.floating)) and float(v).is_integer():
                    continue
                raise InputError(f"{what} row {r}: {v!r} is not an integer point index")
        if len(values) == width:
            good[r] = True
            table.append([int(v) for v in values])
    array = np.array(table, dtype=object).reshape(-1, width)
    return array, good


# --------------------------------------------------------------------- certify


def _rows(values: np.ndarray) -> tuple[int, ...]:
    return tuple(int(v) for v in np.atleast_1d(values))


def _add_rows(
    problems: _Problems,
    kind: str,
    where: np.ndarray,
    row_ids: np.ndarray,
    array: np.ndarray,
    element: str,
    says: str,
) -> None:
    """Count a problem of `kind` for each of the rows `where` (positions in
    `array`, caller rows `row_ids`); its message is the row, its indices and `says`."""

    def make(k: int) -> Problem:
        r = where[k]
        row = int(row_ids[r])
        text = f"{element} row {row} = {array[r].tolist()}{says}"
        return Problem(kind, (row,), text, element, _rows(array[r]))

    problems.add(kind, len(where), make)


def _check_elements(
    ps: PointSet, given: Any, width: int, element: str, problems: _Problems
) -> tuple[np.ndarray, np.ndarray, int]:
    """Shape, range, distinctness and strict convexity of the rows of one element
    type.  Returns (CCW distinct-point rows that passed, their caller rows, count)."""
    problems.scope = element
    array, row_ids, total = _indices_in_range(ps, given, width, element, problems)
    distinct = ps.inverse[array] if len(array) else array
    srt = np.sort(distinct, axis=1)
    repeated = (srt[:, 1:] == srt[:, :-1]).any(axis=1)
    _add_rows(
        problems,
        "not_convex",
        np.flatnonzero(repeated),
        row_ids,
        array,
        element,
        " uses one point twice (equal indices or merged duplicate points)",
    )
    distinct, array, row_ids = distinct[~repeated], array[~repeated], row_ids[~repeated]
    if width == 3:
        rows, passed = _ccw_triangles(ps, distinct, array, row_ids, problems)
    else:
        rows, passed = _ccw_convex_quads(ps, distinct, array, row_ids, element, problems)
    return rows, row_ids[passed], total


def _indices_in_range(
    ps: PointSet, given: Any, width: int, element: str, problems: _Problems
) -> tuple[np.ndarray, np.ndarray, int]:
    """The rows of `width` indices in 0..n_input-1 (int64), their caller rows and
    the count of rows given; the others counted as problems."""
    array, good = _as_rows(given, width, f"{element}s")
    total = len(good)
    bad = np.flatnonzero(~good)
    problems.add(
        "bad_shape",
        len(bad),
        lambda k: Problem(
            "bad_shape",
            (int(bad[k]),),
            f"{element} row {int(bad[k])} does not have {width} point indices",
            element,
        ),
    )
    row_ids = np.flatnonzero(good)
    n_input = ps.n_input
    if len(array):
        out = np.zeros(len(array), dtype=bool)
        for c in range(width):  # Python ints of any size: compared exactly
            out |= np.array([not (0 <= v < n_input) for v in array[:, c].tolist()], dtype=bool)
        where = np.flatnonzero(out)
        problems.add(
            "index_out_of_range",
            len(where),
            lambda k: Problem(
                "index_out_of_range",
                (int(row_ids[where[k]]),),
                f"{element} row {int(row_ids[where[k]])} = {list(array[where[k]])} has an index "
                f"outside 0..{n_input - 1}",
                element,
            ),
        )
        array, row_ids = array[~out].astype(np.int64), row_ids[~out]
    return array.astype(np.int64).reshape(-1, width), row_ids, total


def _ccw_triangles(
    ps: PointSet, distinct: np.ndarray, array: np.ndarray, row_ids: np.ndarray, problems: _Problems
) -> tuple[np.ndarray, np.ndarray]:
    """The non-degenerate triangles among `distinct` (rows of distinct points),
    counter-clockwise, and the mask of those kept; the collinear ones counted."""
    sign = orient2d(ps, distinct[:, 0], distinct[:, 1], distinct[:, 2])
    flat = np.flatnonzero(sign == 0)
    _add_rows(
        problems, "degenerate_triangle", flat, row_ids, array, "triangle", " has collinear points"
    )
    ccw = distinct.copy()
    ccw[sign < 0] = ccw[sign < 0][:, ::-1]
    keep = sign != 0
    return ccw[keep], keep


#: The 3 ways to read 4 points as a cyclic order; in the convex position exactly
#: one of them has diagonals (order[0], order[2]) and (order[1], order[3]) that cross.
_QUAD_ORDERS = ((0, 1, 2, 3), (0, 2, 1, 3), (0, 1, 3, 2))


def _ccw_convex_quads(
    ps: PointSet,
    distinct: np.ndarray,
    array: np.ndarray,
    row_ids: np.ndarray,
    element: str,
    problems: _Problems,
) -> tuple[np.ndarray, np.ndarray]:
    """The strictly convex quads among `distinct` (rows of distinct points) in
    counter-clockwise order, and the mask of those kept; the others counted."""
    triples = [(0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)]
    s = [orient2d(ps, *(distinct[:, t] for t in triple)).astype(np.int16) for triple in triples]
    collinear = (s[0] == 0) | (s[1] == 0) | (s[2] == 0) | (s[3] == 0)
    _add_rows(
        problems,
        "collinear_triple",
        np.flatnonzero(collinear),
        row_ids,
        array,
        element,
        " has three collinear points",
    )
    order = np.full((len(distinct), 4), -1, dtype=np.int64)
    for perm in _QUAD_ORDERS:
        a, b, c, d = (distinct[:, i] for i in perm)
        o1 = orient2d(ps, a, c, b).astype(np.int16)
        o2 = orient2d(ps, a, c, d).astype(np.int16)
        o3 = orient2d(ps, b, d, a).astype(np.int16)
        o4 = orient2d(ps, b, d, c).astype(np.int16)
        hit = (o1 * o2 < 0) & (o3 * o4 < 0) & ~collinear
        order[hit] = np.array(perm)
    convex = (order[:, 0] >= 0) & ~collinear
    _add_rows(
        problems,
        "not_convex",
        np.flatnonzero(~convex & ~collinear),
        row_ids,
        array,
        element,
        ": one point is inside the triangle of the other three",
    )
    rows = np.take_along_axis(distinct[convex], order[convex], axis=1)
    clockwise = orient2d(ps, rows[:, 0], rows[:, 1], rows[:, 2]) < 0
    rows[clockwise] = rows[clockwise][:, ::-1]
    return rows, convex


def certify(
    points: Any,
    quads: Any,
    *,
    triangles: Any = None,
    max_problems: int = 20,
) -> CertificateReport:
    """Check exactly that `quads` is a partial convex quadrangulation of `points`.

    Parameters
    ----------
    points
        Anything :func:`exactquads.geometry.points.as_point_set` accepts.
    quads
        (m, 4) caller point indices, each row in any order.
    triangles
        Optional (t, 3) caller point indices: mesh mode, checking that quads and
        triangles together form a conforming mesh of the convex hull.
    max_problems
        How many problems to list (all are counted in ``counts``).

    Returns
    -------
    CertificateReport
        Never raises on a wrong answer.

    Raises
    ------
    InputError
        If points cannot be read, or an index is not an integer.
    """
    ps = as_point_set(points)
    problems = _Problems(max_problems)
    qrows, qids, m = _check_elements(ps, quads, 4, "quad", problems)
    mesh = triangles is not None
    if mesh:
        trows, tids, t = _check_elements(ps, triangles, 3, "triangle", problems)
    else:
        trows, tids, t = np.zeros((0, 3), dtype=np.int64), np.zeros(0, dtype=np.int64), None

    # duplicates: equal vertex sets
    for rows, ids, element, kind in (
        (qrows, qids, "quad", "duplicate_quad"),
        (trows, tids, "triangle", "duplicate_triangle"),
    ):
        if len(rows) < 2:
            continue
        problems.scope = element
        key = np.sort(rows, axis=1)
        order = np.lexsort(key.T[::-1])
        key, sorted_ids = key[order], ids[order]
        same = np.flatnonzero((key[1:] == key[:-1]).all(axis=1))
        problems.add(
            kind,
            len(same),
            lambda k, s=same, i=sorted_ids, e=element, kd=kind: Problem(
                kd,
                (int(i[s[k]]), int(i[s[k] + 1])),
                f"{e} rows {int(i[s[k]])} and {int(i[s[k] + 1])} name the same points",
                e,
            ),
        )

    vertices, boundary = hull(ps)
    # in convex position every point is a strict hull vertex, so none lies in
    # the closed hull of others: every element is empty (see the module)
    convex_position = len(vertices) == ps.n >= 3
    grid = _RankGrid.build(ps)
    # emptiness of every element (closed): points inside or on the boundary
    for rows, ids, element in ((qrows, qids, "quad"), (trows, tids, "triangle")):
        if not len(rows) or convex_position:
            continue
        problems.scope = element
        e, p, loc = _points_in_elements(ps, grid, rows)
        order = np.lexsort((p, ids[e]))
        e, p, loc = e[order], p[order], loc[order]
        for kind, code in (("point_inside", 1), ("point_on_boundary", 0)):
            w = np.flatnonzero(loc == code)
            hit_rows, hit_points = ids[e[w]], ps.original[p[w]]
            where = "inside" if code == 1 else "on the boundary of"
            problems.add(
                kind,
                len(w),
                lambda k, r=hit_rows, pt=hit_points, el=element, where=where, kd=kind: Problem(
                    kd,
                    (int(r[k]),),
                    f"point {int(pt[k])} is {where} {el} row {int(r[k])}",
                    el,
                    (int(pt[k]),),
                ),
            )

    position = None
    if convex_position:
        position = np.empty(ps.n, dtype=np.int64)
        position[vertices] = np.arange(ps.n)
    _check_overlaps(ps, grid, qrows, qids, trows, tids, problems, position)

    mesh_valid = None
    if mesh:
        _check_mesh(ps, vertices, qrows, trows, problems, len(vertices) < 3)
        mesh_valid = not problems.any()
    return _report(ps, vertices, boundary, m, problems, triangles=t, mesh_valid=mesh_valid)


def _report(
    ps: PointSet,
    vertices: np.ndarray,
    boundary: np.ndarray,
    m: int,
    problems: _Problems,
    **mesh: Any,
) -> CertificateReport:
    """The report of `m` quad rows on S (its hull `vertices` and `boundary`) with
    the `problems` found; `mesh`: the mesh mode's fields."""
    h = len(boundary)
    q = None if len(vertices) < 3 else ps.n - h / 2 - 1
    return CertificateReport(
        n=ps.n,
        n_input=ps.n_input,
        h=h,
        q=q,
        quads=m,
        rate=None if (q is None or q <= 0) else 100.0 * m / q,
        valid=not problems.quads_invalid,
        problems=problems.listed,
        counts=dict(problems.counts),
        **mesh,
    )


def _check_overlaps(
    ps, grid, qrows, qids, trows, tids, problems: _Problems, position: np.ndarray | None
) -> None:
    """Interior overlaps between all elements (quads, then triangles): proper edge
    crossings, a triangle on 3 of a quad's points, an edge equal to a quad's
    diagonal (see the module docstring for why this is complete).  `position`:
    each point's place along the hull when all are strict hull vertices (then
    edges that do not interleave there cannot cross, see :func:`_interleave`)."""
    elements = [r for r in (qrows, trows) if len(r)]
    if not elements:
        return
    nq = len(qrows)
    kind_of = np.concatenate([np.zeros(nq, dtype=np.int8), np.ones(len(trows), dtype=np.int8)])
    ids = np.concatenate([qids, tids]).astype(np.int64)
    found: list[np.ndarray] = []
    # edges of every element: (segment, element)
    seg, owner = [], []
    for offset, rows in ((0, qrows), (nq, trows)):
        k = rows.shape[1]
        for i in range(k):
            seg.append(np.stack([rows[:, i], rows[:, (i + 1) % k]], axis=1))
            owner.append(np.arange(len(rows), dtype=np.int64) + offset)
    seg_all, owner_all = np.concatenate(seg), np.concatenate(owner)
    key = np.sort(seg_all, axis=1)
    unique, inverse = np.unique(key, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    if position is not None and not _interleave(position[unique]):
        crossing = np.zeros((0, 2), dtype=np.int64)
    else:
        crossing = _crossing_segments(ps, grid, unique)
    if len(crossing):
        # segment -> elements (CSR), then all element pairs of crossing segments
        order = np.argsort(inverse, kind="stable")
        start = np.zeros(len(unique) + 1, dtype=np.int64)
        np.cumsum(np.bincount(inverse, minlength=len(unique)), out=start[1:])
        a, b = crossing[:, 0], crossing[:, 1]
        ca, cb = start[a + 1] - start[a], start[b + 1] - start[b]
        which, ra = _expand(ca * cb)
        ea = owner_all[order[start[a[which]] + ra // cb[which]]]
        eb = owner_all[order[start[b[which]] + ra % cb[which]]]
        found.append(np.stack([ea, eb], axis=1))
    # an edge (of any element) equal to a diagonal of a quad; a triangle on 3 of a
    # quad's points always has such an edge
    if nq:
        diagonals = np.concatenate(
            [np.sort(qrows[:, [0, 2]], axis=1), np.sort(qrows[:, [1, 3]], axis=1)]
        )
        downer = np.concatenate([np.arange(nq), np.arange(nq)])
        n = ps.n
        ekey = key[:, 0] * n + key[:, 1]
        dkey = diagonals[:, 0] * n + diagonals[:, 1]
        eorder = np.argsort(ekey, kind="stable")
        sorted_keys = ekey[eorder]
        lo = np.searchsorted(sorted_keys, dkey, side="left")
        hi = np.searchsorted(sorted_keys, dkey, side="right")
        which, r = _expand(hi - lo)
        found.append(np.stack([downer[which], owner_all[eorder[lo[which] + r]]], axis=1))
    if not found:
        return
    pairs = np.concatenate(found)
    pairs = np.sort(pairs, axis=1)
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    if not len(pairs):
        return
    pairs = np.unique(pairs, axis=0)
    names = ("quad", "triangle")

    def make(k: int) -> Problem:
        a, b = int(pairs[k, 0]), int(pairs[k, 1])
        ea, eb = names[kind_of[a]], names[kind_of[b]]
        element = ea if ea == eb else "mixed"
        return Problem(
            "overlap",
            (int(ids[a]), int(ids[b])),
            f"{ea} row {int(ids[a])} and {eb} row {int(ids[b])} overlap "
            "(their interiors intersect)",
            element,
        )

    both_quads = (kind_of[pairs[:, 0]] == 0) & (kind_of[pairs[:, 1]] == 0)
    # list quad-quad overlaps first: they decide `valid`
    pairs = np.concatenate([pairs[both_quads], pairs[~both_quads]])
    skip = int(both_quads.sum())
    problems.add("overlap", skip, make)
    problems.add("overlap", len(pairs) - skip, lambda k: make(skip + k), about_quads=False)


def _check_mesh(ps, vertices, qrows, trows, problems: _Problems, collinear: bool) -> None:
    """Hull area identity and every point used (overlaps and emptiness done already)."""
    problems.scope = "mesh"
    used = np.zeros(ps.n, dtype=bool)
    used[qrows.ravel()] = True
    used[trows.ravel()] = True
    unused = np.flatnonzero(~used)
    problems.add(
        "unused_point",
        len(unused),
        lambda k: Problem(
            "unused_point",
            (),
            f"point {int(ps.original[unused[k]])} is not a vertex of any element",
            "mesh",
            (int(ps.original[unused[k]]),),
        ),
    )
    total = _doubled_area_sum(ps, qrows) + _doubled_area_sum(ps, trows)
    hull_area = 0 if collinear else _doubled_area_sum(ps, vertices[None, :])
    if total != hull_area:
        problems.add(
            "area_mismatch",
            1,
            lambda k: Problem(
                "area_mismatch",
                (),
                f"elements cover doubled area {total}, the convex hull "
                f"{hull_area}: the union of the elements is not the hull",
                "mesh",
            ),
        )


def _doubled_area_sum(ps: PointSet, rows: np.ndarray) -> int:
    """Exact sum of the doubled signed areas (shoelace) of polygon rows."""
    if not len(rows):
        return 0
    P = ps.ints if ps.ints.dtype == object else ps.ints.astype(object)
    x, y = P[rows, 0], P[rows, 1]
    terms = x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y
    return int(sum(terms.ravel().tolist()))
