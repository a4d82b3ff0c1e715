"""An exact constrained triangulation on the integer coordinates, for any magnitude.

CGAL triangulates the float64 image of the points; when that image is not the
points themselves (coordinates of 2**53 or more, see
:mod:`exactquads.geometry.image`) its triangles may be wrong for the true
points. This module is the exact fallback: every decision is an orientation
sign on Python ints.

1. **A triangulation of S** by Andrew's monotone chain: points in lexicographic
   order; each new point is a hull vertex of the points so far, and every hull
   edge it sees strictly (the edges popped from the lower and upper chains)
   becomes a triangle with it. Collinear runs stay on the chains, so the
   triangles cover conv(S) and use every point.
2. **The constraints** by Sloan's flips: the edges that properly cross a
   constraint segment ab are found by walking from a; an edge whose two
   triangles form a strictly convex quadrilateral is flipped, and a flipped
   edge that still crosses ab goes back to the queue. Sloan (1993) proves this
   ends with ab an edge when no point lies inside ab and the constraints do not
   cross, which holds for the sides of interior-disjoint valid quads.

Python loops run per point and per flip, so this is for the inputs CGAL cannot
see exactly, not the common path.

Examples
--------
>>> from exactquads.geometry.points import as_point_set
>>> ps = as_point_set([(0, 0), (2, 0), (2, 2), (0, 2), (1, 1)])
>>> constrained_triangulation(ps, []).tolist()
[[0, 1, 4], [0, 4, 3], [1, 2, 4], [2, 3, 4]]
"""

from __future__ import annotations

from collections import deque
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.points import PointSet
from exactquads.geometry.predicates import sorted_rows

__all__ = ["constrained_triangulation"]


class _Triangulation:
    """Counter-clockwise triangles and the triangle of each directed edge."""

    def __init__(self, xy: list[tuple[int, int]]) -> None:
        self.xy = xy
        self.triangles: list[tuple[int, int, int] | None] = []
        self.edge: dict[tuple[int, int], int] = {}  # directed edge u->v -> triangle with it
        self.around: list[set[int]] = [set() for _ in xy]  # triangles at each vertex

    def orient(self, a: int, b: int, c: int) -> int:
        (ax, ay), (bx, by), (cx, cy) = self.xy[a], self.xy[b], self.xy[c]
        d = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        return (d > 0) - (d < 0)

    def add(self, a: int, b: int, c: int) -> None:
        t = len(self.triangles)
        self.triangles.append((a, b, c))
        for u, v in ((a, b), (b, c), (c, a)):
            self.edge[u, v] = t
        for v in (a, b, c):
            self.around[v].add(t)

    def remove(self, t: int) -> None:
        corners = self.triangles[t]
        assert corners is not None
        a, b, c = corners
        for u, v in ((a, b), (b, c), (c, a)):
            del self.edge[u, v]
        for v in corners:
            self.around[v].discard(t)
        self.triangles[t] = None

    def apex(self, u: int, v: int) -> int:
        """The third corner of the triangle holding directed edge u->v."""
        a, b, c = self.triangles[self.edge[u, v]]  # type: ignore[misc]
        return {(a, b): c, (b, c): a, (c, a): b}[u, v]

    def crosses(self, a: int, b: int, u: int, v: int) -> bool:
        """Do segments ab and uv cross at a point interior to both?"""
        return (
            self.orient(a, b, u) * self.orient(a, b, v) < 0
            and self.orient(u, v, a) * self.orient(u, v, b) < 0
        )


def _monotone_chain(tri: _Triangulation) -> None:
    order = sorted(range(len(tri.xy)), key=tri.xy.__getitem__)
    lower: list[int] = []
    upper: list[int] = []
    for p in order:
        while len(lower) >= 2 and tri.orient(lower[-2], lower[-1], p) < 0:
            tri.add(lower[-2], p, lower[-1])
            lower.pop()
        lower.append(p)
        while len(upper) >= 2 and tri.orient(upper[-2], upper[-1], p) > 0:
            tri.add(upper[-2], upper[-1], p)
            upper.pop()
        upper.append(p)


def _crossing_edges(tri: _Triangulation, a: int, b: int) -> list[tuple[int, int]]:
    """The edges properly crossing segment ab, in order from a (ab not an edge)."""
    for t in tri.around[a]:
        corners = tri.triangles[t]
        assert corners is not None
        i = corners.index(a)
        v, w = corners[(i + 1) % 3], corners[(i + 2) % 3]
        if tri.orient(a, v, b) > 0 and tri.orient(a, w, b) < 0 and tri.crosses(a, b, v, w):
            break
    else:
        raise InputError(f"constraint {a}-{b} passes through a point or leaves the hull")
    crossing = [(v, w)]
    while True:
        u = tri.apex(w, v)  # across edge v-w, away from a
        if u == b:
            return crossing
        side = tri.orient(a, b, u)
        if side == 0:
            raise InputError(f"constraint {a}-{b} passes through point {u}")
        v, w = (v, u) if side > 0 else (u, w)  # v stays right of ab, w left
        crossing.append((v, w))


def _insert(tri: _Triangulation, a: int, b: int) -> None:
    """Make ab an edge by Sloan's flips."""
    if (a, b) in tri.edge or (b, a) in tri.edge:
        return
    queue = deque(_crossing_edges(tri, a, b))
    stalled = 0
    while queue:
        v, w = queue.popleft()
        x, y = tri.apex(v, w), tri.apex(w, v)  # x left of v->w, y right of it
        convex = tri.orient(x, y, v) * tri.orient(x, y, w) < 0
        if not convex:
            queue.append((v, w))
            stalled += 1
            if stalled > len(queue):
                raise InputError(f"constraint {a}-{b} cannot be inserted (crossing constraints?)")
            continue
        stalled = 0
        tri.remove(tri.edge[v, w])
        tri.remove(tri.edge[w, v])
        tri.add(x, v, y)  # the quadrilateral v, y, w, x is convex: both are ccw
        tri.add(y, w, x)
        if tri.crosses(a, b, x, y):
            queue.append((x, y))


def constrained_triangulation(ps: PointSet, edges: Any) -> np.ndarray:
    """(t, 3) counter-clockwise triangles of conv(S) using every point and every edge.

    Rows start at their smallest index and are sorted.

    `edges` are (k, 2) rows of distinct points that pairwise do not cross and
    contain no other point (the sides of interior-disjoint valid quads).
    All-collinear points give no triangle.
    """
    tri = _Triangulation(ps.exact_ints())
    _monotone_chain(tri)
    for a, b in np.asarray(edges, dtype=np.int64).reshape(-1, 2).tolist():
        _insert(tri, a, b)
    kept = np.array([t for t in tri.triangles if t is not None], dtype=np.int64).reshape(-1, 3)
    return sorted_rows(kept)
