"""What a tetrahedron's four points project to in the plane, decided exactly.

The signs of the four orientations 012, 013, 023, 123 decide everything (as in
:func:`exactquads.geometry.predicates.convex_quads`): a zero is DEGENERATE;
otherwise 4 points are strictly convex iff exactly one of the three ways to
pair them into two segments crosses properly (that pair is the diagonals),
else one point lies strictly inside the triangle of the others.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np

from exactquads.geometry.kernel import Route, coordinate_bound, route_for
from exactquads.geometry.points import PointSet
from exactquads.geometry.predicates import orient2d

__all__ = ["CYCLES", "Projection", "classify"]


class Projection(IntEnum):
    """What a tetrahedron projects to in the plane (decided exactly)."""

    DEGENERATE = 0  # three of its four points are collinear
    TRIANGLE = 1  # one point strictly inside the triangle of the other three
    QUAD = 2  # four points in strictly convex position


def _sign_table() -> np.ndarray:
    """The 4-bit code of the signs of (012, 013, 023, 123) -> case of
    :data:`CYCLES` (-1: the projection is a triangle), computed from the
    sign rules."""
    case = np.full(16, -1, dtype=np.int8)
    for code in range(16):
        s012, s013, s023, s123 = (1 if code >> bit & 1 else -1 for bit in range(4))
        cycle_0123 = s012 * s023 > 0 and s013 * s123 > 0  # diagonals 02, 13
        cycle_0213 = s012 * s013 < 0 and s023 * s123 < 0  # diagonals 01, 23
        cycle_0132 = s013 * s023 < 0 and s012 * s123 < 0  # diagonals 03, 12
        if cycle_0123 or cycle_0213 or cycle_0132:  # as the vectorised rule had it
            clockwise = (
                (cycle_0123 and s012 < 0) or (cycle_0213 and s012 > 0) or (cycle_0132 and s013 < 0)
            )
            case[code] = (2 if cycle_0213 else 4 if cycle_0132 else 0) + clockwise
    return case


#: Columns of the tetrahedron row for each (cycle, clockwise) case.
CYCLES = np.array(
    [[0, 1, 2, 3], [3, 2, 1, 0], [0, 2, 1, 3], [3, 1, 2, 0], [0, 1, 3, 2], [2, 3, 1, 0]],
    dtype=np.int64,
)
_CODE_CASE = _sign_table()


def classify(ps: PointSet, columns: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The :class:`Projection` code (int8) of each tetrahedron of the (4, m)
    index columns, and its case: the row of :data:`CYCLES` that is its quad's
    cyclic order and turn (meaningful where the kind is QUAD).

    The four signs (all nonzero, else DEGENERATE) make a 4-bit code;
    :data:`_CODE_CASE` maps it to the case (or to TRIANGLE).
    """
    d012, d013, d023, d123 = _tetra_determinants(ps, columns)
    general = (d012 != 0) & (d013 != 0) & (d023 != 0) & (d123 != 0)
    code = (d012 > 0).view(np.uint8)
    code |= (d013 > 0).view(np.uint8) << 1
    code |= (d023 > 0).view(np.uint8) << 2
    code |= (d123 > 0).view(np.uint8) << 3
    del d012, d013, d023, d123
    case = _CODE_CASE[code]
    convex = general & (case >= 0)
    kinds = np.where(general, np.int8(Projection.TRIANGLE), np.int8(Projection.DEGENERATE))
    kinds[convex] = Projection.QUAD
    return kinds, case


def _tetra_determinants(ps: PointSet, columns: np.ndarray) -> tuple[np.ndarray, ...]:
    """Exact orientation determinants of the triples 012, 013, 023, 123 of the
    (4, m) index columns, or on the kernel's Python-int route their exact signs.

    With differences from vertex 0, d012, d013, d023 are 2x2 determinants and
    d123 = d023 - d013 + d012 (the signed area of 123 split at vertex 0): a
    polynomial of 6 terms, evaluated in float64 or int64 when
    :func:`exactquads.geometry.kernel.route_for` proves it exact there, else
    by :func:`exactquads.geometry.predicates.orient2d`.
    """
    route = route_for(coordinate_bound(ps.ints), terms=6)
    if route is Route.PYTHON:
        t0, t1, t2, t3 = columns
        triples = ((t0, t1, t2), (t0, t1, t3), (t0, t2, t3), (t1, t2, t3))
        return tuple(orient2d(ps, *triple) for triple in triples)
    if route is Route.FLOAT64:
        x = np.take(np.ascontiguousarray(ps.floats[:, 0]), columns)
        y = np.take(np.ascontiguousarray(ps.floats[:, 1]), columns)
    else:
        x = np.take(np.ascontiguousarray(ps.ints[:, 0], dtype=np.int64), columns)
        y = np.take(np.ascontiguousarray(ps.ints[:, 1], dtype=np.int64), columns)
    x[1:] -= x[0]  # from vertex 0 to 1, 2, 3 (in place: fewer temporaries)
    y[1:] -= y[0]
    d012 = x[1] * y[2]
    d012 -= y[1] * x[2]
    d013 = x[1] * y[3]
    d013 -= y[1] * x[3]
    d023 = x[2] * y[3]
    d023 -= y[2] * x[3]
    d123 = d023 - d013
    d123 += d012
    return d012, d013, d023, d123
