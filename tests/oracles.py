"""Independent brute-force exact oracles for the geometric predicates.

Nothing here imports exactquads: every answer is recomputed from the caller's
exact values with :class:`fractions.Fraction` (or sympy determinants), by a
method chosen to differ from the package's (areas instead of orientation
signs, parametric intersection instead of sign tests, permutations instead
of diagonal tests).  Slow on purpose; use on small inputs.  Every function also takes plain
integer coordinates (much faster than Fractions, same answers).
"""

from __future__ import annotations

import itertools
from decimal import Decimal
from fractions import Fraction
from typing import Any

import sympy

__all__ = [
    "DISJOINT",
    "CROSS",
    "TOUCH",
    "OVERLAP",
    "exact",
    "exact_point",
    "orient_fraction",
    "orient_sympy",
    "convex_order",
    "locate",
    "segment_relation",
]

# relation codes as documented in the package (exactquads.geometry.predicates.Relation)
DISJOINT, CROSS, TOUCH, OVERLAP = 0, 1, 2, 3

Pt = tuple[Fraction, Fraction]


def exact(value: Any) -> Fraction:
    """The exact rational value of a caller's coordinate (int, float, str, ...)."""
    if isinstance(value, sympy.Basic):
        rational = sympy.Rational(value)
        return Fraction(int(rational.p), int(rational.q))
    if isinstance(value, bytes):
        value = value.decode()
    if isinstance(value, str):
        return Fraction(value.replace(" ", ""))
    if isinstance(value, Decimal):
        return Fraction(value)
    if hasattr(value, "as_integer_ratio") and not isinstance(value, int):
        return Fraction(*value.as_integer_ratio())  # floats, numpy floats
    return Fraction(int(value)) if not isinstance(value, Fraction) else value


def exact_point(point: Any) -> Pt:
    """Exact (x, y) of a caller's point."""
    x, y = point
    return exact(x), exact(y)


def _sign(value: Any) -> int:
    return (value > 0) - (value < 0)


def orient_fraction(a: Pt, b: Pt, c: Pt) -> int:
    """Sign of twice the signed area of triangle abc, by the shoelace formula."""
    area2 = a[0] * b[1] - b[0] * a[1] + b[0] * c[1] - c[0] * b[1] + c[0] * a[1] - a[0] * c[1]
    return _sign(area2)


def orient_sympy(a: Pt, b: Pt, c: Pt) -> int:
    """Sign of the 3x3 determinant [[ax, ay, 1], [bx, by, 1], [cx, cy, 1]] in sympy."""
    rows = [
        [
            sympy.Rational(p[0].numerator, p[0].denominator),
            sympy.Rational(p[1].numerator, p[1].denominator),
            1,
        ]
        for p in (a, b, c)
    ]
    return int(sympy.sign(sympy.Matrix(rows).det(method="bareiss")))


def _area2(polygon: list[Pt]) -> Fraction:
    total = Fraction(0)
    for (x0, y0), (x1, y1) in zip(polygon, polygon[1:] + polygon[:1], strict=True):
        total += x0 * y1 - x1 * y0
    return total


def convex_order(points: list[Pt]) -> tuple[int, ...] | None:
    """Counter-clockwise order of 4 points in strictly convex position, else None.

    Brute force over all cyclic orders starting at position 0: the order is
    strictly convex iff every triangle of three consecutive vertices has
    positive area.  The answer is rotated so position 0 comes first.
    """
    found = None
    for rest in itertools.permutations(range(1, len(points))):
        order = (0, *rest)
        polygon = [points[i] for i in order]
        k = len(polygon)
        if all(
            _area2([polygon[i], polygon[(i + 1) % k], polygon[(i + 2) % k]]) > 0 for i in range(k)
        ):
            assert found is None, "two strictly convex orders"
            found = order
    return found


def locate(polygon: list[Pt], point: Pt) -> int:
    """-1 outside, 0 on the boundary, +1 inside a convex CCW polygon, by areas.

    The point is in the closed polygon iff the fan of triangles from it to
    the edges has total absolute area equal to the polygon's; it is on the
    boundary iff, in addition, one of these triangles is flat.
    """
    k = len(polygon)
    parts = [_area2([point, polygon[i], polygon[(i + 1) % k]]) for i in range(k)]
    if sum(abs(p) for p in parts) != abs(_area2(polygon)):
        return -1
    return 0 if any(p == 0 for p in parts) else 1


def _dot(u: Pt, v: Pt) -> Fraction:
    return u[0] * v[0] + u[1] * v[1]


def _sub(p: Pt, q: Pt) -> Pt:
    return (p[0] - q[0], p[1] - q[1])


def _on_segment(p: Pt, a: Pt, b: Pt) -> bool:
    """p on closed segment ab (a != b): collinear and between, by dot products."""
    ab, ap = _sub(b, a), _sub(p, a)
    if ab[0] * ap[1] != ab[1] * ap[0]:
        return False
    return 0 <= _dot(ap, ab) <= _dot(ab, ab)


def segment_relation(a: Pt, b: Pt, c: Pt, d: Pt) -> int:
    """Relation code of closed segments ab, cd by parametric intersection."""
    if a == b and c == d:
        return TOUCH if a == c else DISJOINT
    if a == b:
        return TOUCH if _on_segment(a, c, d) else DISJOINT
    if c == d:
        return TOUCH if _on_segment(c, a, b) else DISJOINT
    r, s = _sub(b, a), _sub(d, c)
    denominator = r[0] * s[1] - r[1] * s[0]
    ca = _sub(c, a)
    if denominator != 0:  # a + t r = c + u s
        t = Fraction(ca[0] * s[1] - ca[1] * s[0]) / denominator
        u = Fraction(ca[0] * r[1] - ca[1] * r[0]) / denominator
        if not (0 <= t <= 1 and 0 <= u <= 1):
            return DISJOINT
        return CROSS if 0 < t < 1 and 0 < u < 1 else TOUCH
    if r[0] * ca[1] != r[1] * ca[0]:
        return DISJOINT  # parallel, different lines
    # collinear: parameters of c and d along ab, interval against [0, 1]
    length = _dot(r, r)
    t0, t1 = sorted((Fraction(_dot(ca, r)) / length, Fraction(_dot(_sub(d, a), r)) / length))
    low, high = max(t0, Fraction(0)), min(t1, Fraction(1))
    if low > high:
        return DISJOINT
    return TOUCH if low == high else OVERLAP
