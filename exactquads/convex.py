"""Points in strictly convex position: the optimal quadrangulation in closed form.

When every point is a strict hull vertex, every 4-subset is a strictly convex
quad with no other point in it (a point inside the hull of others would not be
a hull vertex), so the candidate graph is complete on its overlaps: 60
cocircular points give 487,635 valid quads and a graph of about 158 M edges.
No search is needed. With the hull vertices v0..v(n-1) in counter-clockwise
order, the fan quads ``(v0, v(2i+1), v(2i+2), v(2i+3))`` for i < floor((n-2)/2)
have pairwise disjoint interiors (they are consecutive wedges at v0), and
floor((n-2)/2) is the counting bound floor(q(n, n)): the fan is optimal.

Examples
--------
>>> from exactquads.geometry.points import as_point_set
>>> octagon = as_point_set([(2, 0), (4, 0), (6, 2), (6, 4), (4, 6), (2, 6), (0, 4), (0, 2)])
>>> fan = convex_fan(octagon)
>>> fan.tolist()  # v0 = (0, 2), the lexicographically smallest point
[[7, 0, 1, 2], [7, 2, 3, 4], [7, 4, 5, 6]]
"""

from __future__ import annotations

from typing import Any

import numpy as np

from exactquads.geometry.hull import hull
from exactquads.geometry.points import as_point_set

__all__ = ["convex_fan"]


def convex_fan(points: Any, vertices: np.ndarray | None = None) -> np.ndarray | None:
    """The optimal fan of points in strictly convex position, else None.

    Returns (floor((n-2)/2), 4) rows of distinct-point indices, counter-clockwise,
    when all n >= 4 distinct points are strict hull vertices (`vertices`, if
    given, is ``hull(points)[0]``); None otherwise (an interior point, a point
    inside a hull edge, or fewer than 4 points).
    """
    ps = as_point_set(points)
    if vertices is None:
        vertices = hull(ps)[0]
    if ps.n < 4 or len(vertices) != ps.n:
        return None
    cycle = np.asarray(vertices, dtype=np.int64)
    k = (ps.n - 2) // 2
    step = 2 * np.arange(k, dtype=np.int64)
    return np.stack(
        [np.full(k, cycle[0]), cycle[step + 1], cycle[step + 2], cycle[step + 3]], axis=1
    )
