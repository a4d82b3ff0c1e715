"""Every closed-empty triangle and valid quad of a point set: the exhaustive faces.

QUADs draws its candidates from projected Delaunay tetrahedra, a sample of the
valid quads.  This module lists them all, so an exact solve over them is the
largest partial convex quadrangulation of the set at all -- the yardstick
QUADs and pairing are measured against (:mod:`exactquads.optimum`).

How (Dobkin, Edelsbrunner and Overmars, "Searching for empty convex polygons",
Algorithmica 5, 1990): every empty triangle or convex quad has one lowest
vertex p (smallest (y, x)).  Seen from p, the points above it sorted by angle
(only the nearest of each ray from p: a farther one has it on the segment
to p) form a star-shaped polygon p, q_0, ..., q_{m-1}, and

- the triangle p q_i q_k (i < k) is closed-empty iff q_i sees q_k in that
  polygon: every q_l, i < l < k, lies strictly right of q_i -> q_k;
- the quad p q_i q_j q_k is valid (strictly convex, closed-empty) iff q_i
  sees q_j, q_j sees q_k and q_i, q_j, q_k turn left (the diagonal p q_j
  splits it into two closed-empty triangles, and the other three corners
  are convex by the angular order).

The visibility edges are found in time linear in their number: processing
the sources i from the top down, the edges out of q_i are q_{i+1} and then,
from each edge (i, j), the first edge (j, k) of q_j's finished out-list that
turns left at q_j.  For a fixed q_j the sources arrive in decreasing i and
the left-turning edges out of q_j form a suffix of its list that only grows,
so one pointer per q_j walks back over the list once.  Each arrival at q_j
also yields its quads at once: one per edge of that suffix.  All stars run
in lock-step (one numpy step per round for every star still working), so the
rounds are the largest star's work and memory is the output's size.

Every decision is an exact orientation sign (:func:`orient2d`, the kernel's
routes); the angular order is sorted by correctly rounded float keys (exact
coordinates below 2**53 keep their order under rounding) and checked pair by
pair exactly, with an exact sort where the check fails.

Examples
--------
>>> all_valid_quads([(0, 0), (4, 0), (4, 4), (0, 4), (1, 2)]).tolist()
[[0, 1, 2, 4], [1, 2, 3, 4]]
>>> all_valid_quads([(0, 0), (4, 0), (4, 0), (4, 4), (0, 4)]).tolist()  # row 2 repeats 1
[[0, 1, 3, 4]]
>>> [len(faces) for faces in empty_faces([(x, y) for x in range(3) for y in range(3)])]
[32, 12]
"""

from __future__ import annotations

import functools
import math
import time
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.points import PointSet
from exactquads.geometry.predicates import canonical_rotation, float_copy, orient2d
from exactquads.quads.validity import CallerRows, _ranks_within

__all__ = ["MAX_FACES", "MAX_POINTS", "all_valid_quads", "empty_faces", "empty_triangles"]

#: Default limit on the number of distinct points (the stars hold n^2 / 2 entries).
MAX_POINTS = 1000
#: Limit on the triangles plus quads listed (about 60 bytes each while listing).
MAX_FACES = 40_000_000


def empty_faces(
    points: Any, *, max_points: int = MAX_POINTS, deadline: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Every closed-empty triangle and every valid quad, in one pass.

    Returns ``(triangles, quads)`` as :func:`empty_triangles` and
    :func:`all_valid_quads` return them.

    Raises
    ------
    InputError
        With more than `max_points` distinct points, or more than
        :data:`MAX_FACES` faces (convex position: about n^4 / 24 quads).
    TimeoutError
        When ``time.perf_counter()`` passes `deadline` while listing.
    """
    door = CallerRows(points)
    triangles, quads = _faces(door.points, max_points, quads=True, deadline=deadline)
    return door.caller(triangles), door.caller(quads)


def empty_triangles(points: Any, *, max_points: int = MAX_POINTS) -> np.ndarray:
    """All closed-empty triangles of the distinct points, counter-clockwise.

    Returns a (t, 3) int64 array of point indices (rows start at their
    smallest index), in the lexicographic order of their sorted triples: the
    first row of each point of the caller's input, or a PointSet's rows
    (:mod:`exactquads.quads.validity` notes).  Collinear triples are not
    triangles.
    """
    door = CallerRows(points)
    return door.caller(_faces(door.points, max_points, quads=False)[0])


def all_valid_quads(points: Any, *, max_points: int = MAX_POINTS) -> np.ndarray:
    """Every valid quad of the distinct points.

    Returns a (m, 4) int64 array, rows counter-clockwise with the smallest
    index first, sorted lexicographically (the row form of
    :func:`exactquads.quads.candidates.candidate_quads`); indices as
    :func:`empty_triangles`'.

    Raises
    ------
    InputError
        With more than `max_points` distinct points (or :data:`MAX_FACES` faces).
    """
    door = CallerRows(points)
    return door.caller(_faces(door.points, max_points, quads=True)[1])


def _faces(
    ps: PointSet, max_points: int, *, quads: bool, deadline: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    if ps.n > max_points:
        raise InputError(
            f"exhaustive face enumeration is limited to {max_points} points "
            f"(its stars hold n^2 / 2 entries); got {ps.n} distinct points"
        )
    deadline = math.inf if deadline is None else deadline
    anchor, star, counts = _stars(ps)
    _in_time(deadline)
    edges, arrivals = _visibility(ps, star, counts, deadline)
    triangles = np.stack([anchor[edges.src], star[edges.src], star[edges.dst]], axis=1)
    triangles = canonical_rotation(triangles)
    triangles = triangles[_row_order(np.sort(triangles, axis=1), ps.n)]
    if not quads:
        return triangles, np.zeros((0, 4), dtype=np.int64)
    _in_time(deadline)
    found = canonical_rotation(_quads(anchor, star, edges, arrivals))
    _in_time(deadline)
    return triangles, found[_row_order(found, ps.n)]


def _in_time(deadline: float) -> None:
    if time.perf_counter() > deadline:
        raise TimeoutError("out of time listing the empty faces")


def _row_order(rows: np.ndarray, n: int) -> np.ndarray:
    """The lexicographic order of index rows below n (one int64 key per row when it fits)."""
    if n ** rows.shape[1] >= 2**62:
        return np.lexsort(rows.T[::-1])
    key = np.zeros(len(rows), dtype=np.int64)
    for column in rows.T:
        key = key * n + column
    return np.argsort(key, kind="stable")


def _bottom_up(ps: PointSet) -> np.ndarray:
    """The distinct points by (y, x), exactly."""
    ints = ps.ints
    if ints.dtype != object:
        return np.lexsort((ints[:, 0], ints[:, 1])).astype(np.int64)
    rows = ints.tolist()
    return np.array(sorted(range(len(rows)), key=lambda k: (rows[k][1], rows[k][0])), np.int64)


def _stars(ps: PointSet) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each point's star: the nearest point of every ray from it to the points
    above it, counter-clockwise.  Returns (anchor, point) per entry, grouped by
    anchor in bottom-up order, and the entries per anchor."""
    n = ps.n
    rank = _bottom_up(ps)
    low, high = np.triu_indices(n, 1)
    anchor, point = rank[low], rank[high]
    floats = float_copy(ps)  # finite at any magnitude: keys are checked exactly below
    d = floats[point] - floats[anchor]
    with np.errstate(divide="ignore", invalid="ignore"):
        key = np.where(d[:, 1] > 0, -d[:, 0] / d[:, 1], -np.inf)  # increases with the angle
    order = np.lexsort((high, key, low))
    low, high, anchor, point = low[order], high[order], anchor[order], point[order]
    turn = _turns(ps, low, anchor, point)
    wrong = (turn[1:] < 0) | ((turn[1:] == 0) & (high[1:] < high[:-1]))  # not nearest first
    bad = np.unique(low[1:][wrong & (low[1:] == low[:-1])])
    if len(bad):
        _exact_sort(ps, low, high, anchor, point, bad)
        turn = _turns(ps, low, anchor, point)
    keep = turn != 0  # the first point of each ray: the nearest
    return anchor[keep], point[keep], np.bincount(low[keep], minlength=n)


def _turns(ps: PointSet, low: np.ndarray, anchor: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Orientation of (anchor, previous point, point) along each star (1 at its start)."""
    turn = np.ones(len(low), dtype=np.int8)
    same = np.flatnonzero(low[1:] == low[:-1]) + 1
    turn[same] = orient2d(ps, anchor[same], point[same - 1], point[same])
    return turn


def _exact_sort(ps, low, high, anchor, point, bad) -> None:
    """Sort the stars of the anchor ranks `bad` in Python ints, in place (their
    float keys tied or were rounded: huge or nearly parallel coordinates)."""
    P, rank = ps.exact_ints(), np.argsort(_bottom_up(ps))
    ends = np.searchsorted(low, bad, "right").tolist()
    for begin, end in zip(np.searchsorted(low, bad).tolist(), ends, strict=True):
        compare = functools.partial(_by_angle, P, P[anchor[begin]])
        points = sorted(point[begin:end].tolist(), key=functools.cmp_to_key(compare))
        point[begin:end] = points
        high[begin:end] = rank[points]


def _by_angle(P: list[tuple[int, int]], a: tuple[int, int], u: int, v: int) -> int:
    """Exact comparison of points u, v above a by angle around a (on one ray: the nearest first)."""
    (ax, ay), (ux, uy), (vx, vy) = a, P[u], P[v]
    turn = (ux - ax) * (vy - ay) - (uy - ay) * (vx - ax)
    if turn:
        return -1 if turn > 0 else 1
    return -1 if (uy, ux) < (vy, vx) else 1


class _Buffer:
    """Growing int64 columns, appended row blocks at a time."""

    def __init__(self, columns: int, capacity: int) -> None:
        self.data = np.empty((columns, capacity), dtype=np.int64)
        self.size = 0

    def add(self, *columns: np.ndarray) -> np.ndarray:
        """Append one row per entry of the columns; returns the new rows' ids."""
        count = len(columns[0])
        if self.size + count > self.data.shape[1]:
            if self.size + count > 2 * MAX_FACES:
                raise InputError(
                    f"exhaustive face enumeration is limited to {MAX_FACES} faces; these "
                    "points have more (many points in convex position)"
                )
            grown = np.empty((len(self.data), 2 * (self.size + count)), dtype=np.int64)
            grown[:, : self.size] = self.data[:, : self.size]
            self.data = grown
        ids = np.arange(self.size, self.size + count)
        self.data[:, ids] = np.stack(columns)
        self.size += count
        return ids

    def __getitem__(self, column: int) -> np.ndarray:
        return self.data[column, : self.size]


class _Edges:
    """Visibility edges (src, dst star positions; prv: the previous edge of src's out-list)."""

    def __init__(self, capacity: int) -> None:
        self.buffer = _Buffer(3, capacity)

    def add(self, src: np.ndarray, dst: np.ndarray, prv: np.ndarray) -> np.ndarray:
        return self.buffer.add(src, dst, prv)

    src = property(lambda self: self.buffer[0])
    dst = property(lambda self: self.buffer[1])
    prv = property(lambda self: self.buffer[2])


def _visibility(
    ps: PointSet, star: np.ndarray, counts: np.ndarray, deadline: float
) -> tuple[_Edges, _Buffer]:
    """The visibility edges of every star, all stars in lock-step (module
    docstring), and the arrivals (i, j, first left-turning edge out of j);
    TimeoutError past `deadline`."""
    live = counts >= 2
    base = (np.cumsum(counts) - counts)[live]  # star position of each live anchor's q_0
    i = base + counts[live] - 2  # each star's current source
    edges, arrivals = _Edges(4 * len(star) + 16), _Buffer(3, len(star) + 16)
    back = np.full(len(star), -1, dtype=np.int64)  # next edge out of j to test, walking back
    first = np.full(len(star), -1, dtype=np.int64)  # first edge out of j known to turn left
    last = edges.add(i, i + 1, np.full(len(i), -1))  # each source's newest out-edge
    j = i + 1
    rounds = 0
    while len(i):
        rounds += 1
        if rounds % 256 == 0:
            _in_time(deadline)
        e = back[j]
        left = e >= 0
        left[left] = orient2d(ps, star[i[left]], star[j[left]], star[edges.dst[e[left]]]) > 0
        walk = np.flatnonzero(left)
        first[j[walk]], back[j[walk]] = e[walk], edges.prv[e[walk]]
        settled = np.flatnonzero(~left)
        f = first[j[settled]]
        step, done, f = settled[f >= 0], settled[f < 0], f[f >= 0]
        arrivals.add(i[step], j[step], f)
        j[step] = edges.dst[f]
        last[step] = edges.add(i[step], j[step], last[step])
        back[i[done]] = last[done]  # out(i) is finished: arrivals walk it from its end
        i[done] -= 1
        fresh = done[i[done] >= base[done]]
        last[fresh] = edges.add(i[fresh], i[fresh] + 1, np.full(len(fresh), -1))
        j[fresh] = i[fresh] + 1
        alive = np.ones(len(i), dtype=bool)
        alive[done[i[done] < base[done]]] = False
        if not alive.all():
            i, j, last, base = i[alive], j[alive], last[alive], base[alive]
    return edges, arrivals


def _quads(anchor: np.ndarray, star: np.ndarray, edges: _Edges, arrivals: _Buffer) -> np.ndarray:
    """The quads (p, q_i, q_j, q_k) of every arrival: k over the left-turning
    suffix of j's out-list, counter-clockwise."""
    order = np.argsort(edges.src, kind="stable")  # out-lists contiguous, by angle
    place = np.empty(len(order), dtype=np.int64)
    place[order] = np.arange(len(order))
    ends = np.cumsum(np.bincount(edges.src, minlength=len(star)))
    i, j, f = arrivals[0], arrivals[1], arrivals[2]
    sizes = ends[j] - place[f]
    if int(sizes.sum()) > MAX_FACES:
        raise InputError(
            f"exhaustive face enumeration is limited to {MAX_FACES} faces; these points "
            f"have {int(sizes.sum())} valid quads (many points in convex position)"
        )
    which = np.repeat(np.arange(len(i)), sizes)
    k = edges.dst[order[place[f][which] + _ranks_within(sizes)]]
    i, j = i[which], j[which]
    return np.stack([anchor[i], star[i], star[j], star[k]], axis=1)
