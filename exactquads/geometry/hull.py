"""Exact convex hull of a point set: its vertices and every point on its boundary.

A quickhull run on all open hull edges at once, so each round is a few
vectorised passes over the points still outside: every directed edge (a, b)
of the current polygon (counter-clockwise) keeps the points strictly on its
outer side; the one farthest from its line (ties: the farthest along a -> b,
a strict vertex) splits it into (a, f) and (f, b), and the points in the
closed triangle a f b drop out, except those on a new edge, which stay
attached to it: they lie on the hull boundary iff that edge is final (no
point beyond it).  Distances and positions along an edge are exact integers
in the kernel's route for 2-term polynomials; signs come from
:func:`exactquads.geometry.predicates.orient2d`.

Examples
--------
>>> vertices, boundary = hull([(0, 0), (2, 0), (2, 2), (0, 2), (1, 0), (1, 1)])
>>> vertices.tolist(), boundary.tolist()
([0, 1, 2, 3], [0, 4, 1, 2, 3])
>>> hull([(0, 0), (3, 3), (1, 1)])[1].tolist()  # collinear: every point
[0, 2, 1]
"""

from __future__ import annotations

from typing import Any
from weakref import WeakKeyDictionary

import numpy as np

from exactquads.geometry.kernel import (
    Route,
    coordinate_bound,
    orient2d_filtered,
    orient2d_route,
    route_for,
)
from exactquads.geometry.points import PointSet, as_point_set
from exactquads.geometry.predicates import float_copy, orient2d

__all__ = ["hull", "hull_boundary_count"]


#: Each PointSet's hull, computed once: the pipeline, its tiles, pairing and the
#: proofs all ask for it (PointSets are immutable; the entry dies with its set).
_HULLS: WeakKeyDictionary[PointSet, tuple[np.ndarray, np.ndarray]] = WeakKeyDictionary()


def hull(points: Any) -> tuple[np.ndarray, np.ndarray]:
    """Exact convex hull: ``(vertices, boundary)`` as distinct-point indices.

    ``vertices``: the strict hull vertices counter-clockwise from the
    lexicographically smallest point; ``boundary``: every point on the hull
    boundary (vertices and points inside hull edges) in the same cyclic
    order.  For collinear sets the vertices are the two ends and the
    boundary is every point, sorted along the line.  Both arrays are
    read-only: a PointSet's hull is computed once and shared.
    """
    ps = as_point_set(points)
    known = _HULLS.get(ps)
    if known is None:
        known = _HULLS[ps] = tuple(_read_only(a) for a in _hull(ps))
    return known


def _read_only(values: np.ndarray) -> np.ndarray:
    values.setflags(write=False)
    return values


def _hull(ps: PointSet) -> tuple[np.ndarray, np.ndarray]:
    n = ps.n
    if n <= 2:
        everything = np.arange(n, dtype=np.int64)
        return everything, everything
    by_xy = np.lexsort((ps.ints[:, 1], ps.ints[:, 0]))
    low, high = int(by_xy[0]), int(by_xy[-1])
    everyone = np.arange(n, dtype=np.int64)
    side = orient2d(ps, np.full(n, low), np.full(n, high), everyone)
    below, above = np.flatnonzero(side < 0), np.flatnonzero(side > 0)
    on_line = everyone[(side == 0) & (everyone != low) & (everyone != high)]
    if len(below) == 0 and len(above) == 0:  # collinear
        return np.array([low, high], dtype=np.int64), by_xy.astype(np.int64)
    # edges low -> high (points below) and high -> low (points above), in CCW order
    a, b = np.array([low, high]), np.array([high, low])
    point = np.concatenate([below, above])
    edge = np.repeat([0, 1], [len(below), len(above)])
    line_edge = np.full(len(on_line), 0 if len(below) == 0 else 1)
    if len(below) and len(above):
        on_line, line_edge = on_line[:0], line_edge[:0]
    # distances and positions along edges: 2-term polynomials, int64 if the kernel allows
    int64 = route_for(coordinate_bound(ps.ints), terms=2) is not Route.PYTHON
    while len(point):
        a, b, point, edge, on_line, line_edge = _split(
            ps, int64, a, b, point, edge, on_line, line_edge
        )
    # points on each final edge, ordered from a to b
    along = _dot(ps.ints, a[line_edge], b[line_edge], on_line, int64)
    order = np.lexsort((along, line_edge))
    on_line, line_edge = on_line[order], line_edge[order]
    boundary = np.empty(len(a) + len(on_line), dtype=np.int64)
    at = np.arange(len(a)) + np.searchsorted(line_edge, np.arange(len(a)))  # slot of a
    boundary[at] = a
    rest = np.ones(len(boundary), dtype=bool)
    rest[at] = False
    boundary[rest] = on_line
    return a.astype(np.int64), boundary


def hull_boundary_count(points: Any) -> int:
    """Number h of points on the convex hull boundary (vertices and points on
    hull edges), exactly.  For collinear sets every point counts: h = n."""
    return len(hull(points)[1])


def _split(ps: PointSet, int64: bool, a, b, point, edge, on_line, line_edge):
    """One quickhull round on every edge that still has outer points."""
    e_a, e_b = a[edge], b[edge]
    far = _farthest(ps, int64, len(a), e_a, e_b, point, edge)
    # new edge list: each split edge (a, b) becomes (a, f), (f, b)
    split = far >= 0
    first = np.cumsum(1 + split) - 1 - split  # index of each old edge's first child
    new_a = np.empty(len(a) + int(split.sum()), dtype=np.int64)
    new_b = np.empty_like(new_a)
    new_a[first], new_b[first] = a, np.where(split, far, b)
    new_a[first[split] + 1], new_b[first[split] + 1] = far[split], b[split]
    # points on a split edge's line lie inside the hull: drop them
    keep = ~split[line_edge]
    on_line, line_edge = on_line[keep], first[line_edge[keep]]
    # each outer point: beyond (a, f), else beyond (f, b), else on one of their lines
    f = far[edge]
    stay = point != f
    point, edge, e_a, e_b, f = point[stay], edge[stay], e_a[stay], e_b[stay], f[stay]
    left_side = orient2d(ps, e_a, f, point)
    right_side = orient2d(ps, f, e_b, point)
    child = np.where(left_side < 0, 0, np.where(right_side < 0, 1, -1))
    lined = (child < 0) & ((left_side == 0) | (right_side == 0))
    on_line = np.concatenate([on_line, point[lined]])
    line_edge = np.concatenate([line_edge, first[edge[lined]] + (left_side[lined] != 0)])
    outside = child >= 0
    return new_a, new_b, point[outside], first[edge[outside]] + child[outside], on_line, line_edge


def _farthest(ps: PointSet, int64: bool, edges: int, a, b, point, edge) -> np.ndarray:
    """Per edge (a, b), its outer point farthest from its line, ties broken by
    the farthest along a -> b (a strict hull vertex); -1 for edges without.

    Exact: in int64 when it is exact, else a float filter proposes, for each
    edge, the points whose distance may reach the largest lower bound (the
    float determinant with twice the kernel's error bound, which also covers
    the rounding of these sums), and Python ints decide among them when
    there are several.
    """
    if not int64:
        route = orient2d_route(ps)
        det, error = orient2d_filtered(*(float_copy(ps)[v] for v in (a, b, point)), route)
        with np.errstate(invalid="ignore", over="ignore"):
            error *= 2.0
            high, low = error - det, -det - error  # bounds on the distance -det
        known = np.isfinite(low) & np.isfinite(high)
        best = np.full(edges, -np.inf)
        np.maximum.at(best, edge[known], low[known])
        proposed = np.flatnonzero(~known | (high >= best[edge]))
        a, b, point, edge = a[proposed], b[proposed], point[proposed], edge[proposed]
        # a lone proposal is the farthest point: every other is certainly nearer
        alone = np.bincount(edge, minlength=edges)[edge] == 1
        far = np.full(edges, -1, dtype=np.int64)
        far[edge[alone]] = point[alone]
        if alone.all():
            return far
        a, b, point, edge = a[~alone], b[~alone], point[~alone], edge[~alone]
    distance = -_cross(ps.ints, a, b, point, int64)  # > 0: outer side of a CCW edge
    if int64:  # only the farthest of each edge need the tie-break
        best = np.zeros(edges, dtype=np.int64)
        np.maximum.at(best, edge, distance)
        tied = np.flatnonzero(distance == best[edge])
        a, b, point, edge, distance = a[tied], b[tied], point[tied], edge[tied], distance[tied]
    order = np.lexsort((_dot(ps.ints, a, b, point, int64), distance, edge))
    last = np.flatnonzero(np.append(edge[order][1:] != edge[order][:-1], True))
    if int64:
        far = np.full(edges, -1, dtype=np.int64)
    far[edge[order][last]] = point[order][last]
    return far


def _differences(P: np.ndarray, a, b, p, int64: bool) -> tuple[np.ndarray, np.ndarray]:
    """b - a and p - a, in int64 when it is exact, else in Python ints."""
    A, B, C = P[a], P[b], P[p]
    if not int64 and P.dtype != object:
        A, B, C = A.astype(object), B.astype(object), C.astype(object)
    return B - A, C - A


def _cross(P: np.ndarray, a, b, p, int64: bool) -> np.ndarray:
    """(b - a) x (p - a), exact."""
    ab, ap = _differences(P, a, b, p, int64)
    return ab[:, 0] * ap[:, 1] - ab[:, 1] * ap[:, 0]


def _dot(P: np.ndarray, a, b, p, int64: bool) -> np.ndarray:
    """(b - a) . (p - a), exact."""
    ab, ap = _differences(P, a, b, p, int64)
    return ab[:, 0] * ap[:, 0] + ab[:, 1] * ap[:, 1]
