"""Candidate quads of the triangle-pairing baseline: the unions of two
adjacent triangles of the 2D Delaunay triangulation that are strictly convex
and valid, both re-checked exactly.

Examples
--------
>>> from exactquads.geometry.points import as_point_set
>>> grid = as_point_set([(x, y) for x in range(4) for y in range(4)])
>>> pairs = pairing_candidates(grid)  # 18 triangles, 27 shared edges
>>> len(pairs.triangles), len(pairs.quads) >= 9
(18, True)
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from exactquads.geometry.image import float_image
from exactquads.geometry.predicates import convex_quads, orient2d
from exactquads.quads.cgal import delaunay_triangles_2d
from exactquads.quads.validity import CallerRows, empty_mask

__all__ = ["PairingCandidates", "pairing_candidates"]


@dataclass(frozen=True, eq=False)
class PairingCandidates:
    """Convex unions of adjacent triangles of the 2D Delaunay triangulation.

    Attributes
    ----------
    triangles
        (t, 3) the triangles CGAL returned for ``ps.floats`` (counter-clockwise).
    pairs
        (k, 2) rows of `triangles` (first < second) sharing an edge whose
        union is a valid quad; sorted.
    quads
        (k, 4) those unions, counter-clockwise, smallest index first; row i
        is the union of the triangles ``pairs[i]``.
    stats
        Counts: triangles, adjacent (pairs sharing an edge), convex, valid.
    """

    triangles: np.ndarray
    pairs: np.ndarray
    quads: np.ndarray
    stats: dict[str, Any] = field(default_factory=dict)


def pairing_candidates(points: Any) -> PairingCandidates:
    """Valid quads formed by two adjacent triangles of the 2D Delaunay triangulation.

    CGAL triangulates the float image of the points
    (:func:`~exactquads.geometry.image.float_image`: the points themselves below
    2**53, else a faithful stand-in, and then ``stats["image"]`` says which and
    the triangles are those of the stand-in); every union is then re-checked
    exactly: the two opposite vertices lie strictly on either side of the shared
    edge, the four points are in strictly convex position, and no other point
    lies in the closed quad.
    """
    door = CallerRows(points)
    ps = door.points
    clock = time.perf_counter()
    image = float_image(ps)
    if ps.n < 3:
        triangles = np.zeros((0, 3), dtype=np.int64)
    else:
        triangles = delaunay_triangles_2d(image.coordinates)
    cgal = time.perf_counter() - clock
    clock = time.perf_counter()
    t = len(triangles)
    # every edge (u < v) of every triangle, with its triangle and opposite vertex
    u = triangles[:, [0, 1, 2]].ravel()
    v = triangles[:, [1, 2, 0]].ravel()
    opposite = triangles[:, [2, 0, 1]].ravel()
    owner = np.repeat(np.arange(t), 3)
    low, high = np.minimum(u, v), np.maximum(u, v)
    order = np.lexsort((owner, high, low))
    low, high, opposite, owner = low[order], high[order], opposite[order], owner[order]
    shared = np.flatnonzero((low[1:] == low[:-1]) & (high[1:] == high[:-1]))
    a, b = low[shared], high[shared]
    c, d = opposite[shared], opposite[shared + 1]
    pairs = np.column_stack([owner[shared], owner[shared + 1]])
    separated = (orient2d(ps, a, b, c).astype(np.int16) * orient2d(ps, a, b, d)) < 0
    convex, ordered = convex_quads(ps, np.column_stack([a, c, b, d]))
    keep = np.flatnonzero(separated & convex)
    valid = empty_mask(ps, ordered[keep])
    keep = keep[valid]
    pairs, quads = pairs[keep], ordered[keep]
    order = np.lexsort((pairs[:, 1], pairs[:, 0]))
    stats = {
        "image": image.kind,
        "triangles": t,
        "adjacent": len(shared),
        "convex": int((separated & convex).sum()),
        "valid": len(keep),
        "seconds_cgal": cgal,
        "seconds_exact": time.perf_counter() - clock,
    }
    return PairingCandidates(
        triangles=door.caller(triangles),
        pairs=pairs[order],
        quads=door.caller(quads[order]),
        stats=stats,
    )
