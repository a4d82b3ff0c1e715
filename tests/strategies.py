"""Adversarial hypothesis strategies for planar point input.

Every strategy draws a list of (x, y) pairs in a form the caller may give
(ints, Fractions, floats, Decimals, numeric strings, sympy Rationals), built
to hit the hard cases on purpose: grids, points on few lines, cocircular
lattice points, convex position, near-degenerate decimals, duplicates, huge
and tiny floats, rationals that floats cannot hold, nearly collinear triples
at large coordinates, and the near-collinear float grids of Kettner et al.,
"Classroom examples of robustness problems in geometric computations"
(CGTA 40, 2008).

`point_lists` mixes all families; `in_route` adds two anchor points so the
normalised integer coordinates land in a chosen arithmetic route of
:mod:`exactquads.geometry.predicates` (1: < 2**30, 2: < 2**53, 3: beyond).
"""

from __future__ import annotations

import functools
import math
import random
from decimal import Decimal
from fractions import Fraction
from typing import Any

import sympy
from hypothesis import strategies as st

__all__ = [
    "KETTNER_U",
    "cocircular_points",
    "convex_position",
    "huge_and_tiny_floats",
    "in_route",
    "integer_grids",
    "kettner_grid",
    "kettner_points",
    "lattice_circle",
    "near_collinear_large",
    "near_degenerate_decimals",
    "point_lists",
    "points_on_few_lines",
    "rationals",
    "with_duplicates",
]

Points = list[tuple[Any, Any]]

#: Kettner et al.'s grid step: one ulp of 0.5.
KETTNER_U = 2.0**-53


@functools.cache
def lattice_circle(r2: int) -> tuple[tuple[int, int], ...]:
    """All integer points on the circle x**2 + y**2 == r2, counter-clockwise."""
    points = []
    for x in range(-math.isqrt(r2), math.isqrt(r2) + 1):
        y2 = r2 - x * x
        y = math.isqrt(y2)
        if y * y == y2:
            points.extend({(x, y), (x, -y)})
    return tuple(sorted(points, key=lambda p: math.atan2(p[1], p[0])))


# r**2 with many representations as a sum of two squares (5 * 13 * 17 = 1105: 32 points)
_CIRCLES = (25, 65, 325, 1105, 5525, 27625)

# Hypothesis draws structure (family, sizes, scales) and one seed; the many
# coordinates come from random.Random(seed): a draw costs tens of microseconds,
# and suites run thousands of examples.
_seeds = st.integers(0, 2**32 - 1)


@st.composite
def integer_grids(draw: st.DrawFn, *, max_side: int = 8) -> Points:
    """A full k x l integer grid, stretched and shifted (many collinear triples)."""
    k, l = draw(st.integers(2, max_side)), draw(st.integers(2, max_side))
    sx, sy = draw(st.sampled_from([(1, 1), (1, 2), (3, 5), (2**20, 1)]))
    rng = random.Random(draw(_seeds))
    ox, oy = rng.randint(-(10**6), 10**6), rng.randint(-(10**6), 10**6)
    return [(ox + sx * i, oy + sy * j) for i in range(k) for j in range(l)]


@st.composite
def points_on_few_lines(draw: st.DrawFn, *, max_lines: int = 3, max_per_line: int = 8) -> Points:
    """Points on 1 to `max_lines` lines through lattice points, at rational parameters."""
    lines = draw(st.integers(1, max_lines))
    per_line = draw(st.integers(2, max_per_line))
    rng = random.Random(draw(_seeds))
    points: Points = []
    for _ in range(lines):
        base = (rng.randint(-50, 50), rng.randint(-50, 50))
        direction = (0, 0)
        while direction == (0, 0):
            direction = (rng.randint(-7, 7), rng.randint(-7, 7))
        for _ in range(per_line):
            t = Fraction(rng.randint(-30, 30), rng.choice([1, 1, 2, 3, 7]))
            points.append((base[0] + t * direction[0], base[1] + t * direction[1]))
    return points


@st.composite
def cocircular_points(draw: st.DrawFn) -> Points:
    """At least 4 of the lattice points on a circle, shifted and scaled (exactly cocircular)."""
    circle = lattice_circle(draw(st.sampled_from(_CIRCLES)))
    size = draw(st.integers(4, len(circle)))
    scale = draw(st.sampled_from([1, 3, 2**20]))
    rng = random.Random(draw(_seeds))
    ox, oy = rng.randint(-100, 100), rng.randint(-100, 100)
    chosen = sorted(rng.sample(range(len(circle)), size))
    return [(ox + scale * circle[i][0], oy + scale * circle[i][1]) for i in chosen]


@st.composite
def convex_position(draw: st.DrawFn, *, min_size: int = 4, max_size: int = 24) -> Points:
    """Points in strictly convex position: on a parabola, or on a lattice circle."""
    size = draw(st.integers(min_size, max_size))
    rng = random.Random(draw(_seeds))
    if draw(st.booleans()):
        a = rng.randint(1, 3)
        return [(t, a * t * t) for t in rng.sample(range(-1000, 1001), size)]
    circle = lattice_circle(draw(st.sampled_from(_CIRCLES[2:])))
    return [circle[i] for i in sorted(rng.sample(range(len(circle)), min(size, len(circle))))]


@st.composite
def near_degenerate_decimals(draw: st.DrawFn) -> Points:
    """Decimals on or within 10**-k of the line y = x (k up to 30), as str or Decimal."""
    digits = draw(st.integers(1, 30))
    size = draw(st.integers(3, 12))
    rng = random.Random(draw(_seeds))
    points: Points = []
    for _ in range(size):
        x = Decimal(rng.randint(-(10**6), 10**6)) / 1000
        y = x + Decimal(rng.choice([-1, 0, 0, 1])).scaleb(-digits)
        points.append((str(x), str(y)) if rng.random() < 0.5 else (x, y))
    return points


@st.composite
def huge_and_tiny_floats(draw: st.DrawFn) -> Points:
    """Floats near 1e30 or 1e-30 a few ulps apart, sometimes mixed with other scales."""
    scale = draw(st.sampled_from([1e30, 1e-30, 1.0]))
    size = draw(st.integers(4, 12))
    rng = random.Random(draw(_seeds))
    points: Points = []
    for _ in range(size):
        mantissa, exponent = math.frexp(rng.choice([1.0, 2.0, 3.0]) * scale)
        i, j = rng.randint(-4, 4), rng.randint(-4, 4)
        points.append(
            (
                math.ldexp(mantissa + i * 2.0**-53, exponent),
                math.ldexp(mantissa + j * 2.0**-53, exponent),
            )
        )
    if draw(st.booleans()):
        points.append((rng.choice([1e-30, 1e30, 0.0, -1e30]), 0.5))
    return points


@st.composite
def rationals(draw: st.DrawFn) -> Points:
    """Rationals with denominators like 3 and 7, as Fraction, sympy.Rational or "p/q"."""
    size = draw(st.integers(4, 12))
    form = draw(st.sampled_from(["fraction", "sympy", "str", "mixed"]))
    rng = random.Random(draw(_seeds))
    points: Points = []
    for _ in range(size):
        values = [
            Fraction(rng.randint(-(10**4), 10**4), rng.choice([1, 3, 7, 9, 10, 2**61 - 1]))
            for _ in range(2)
        ]
        kind = rng.choice(["fraction", "sympy", "str"]) if form == "mixed" else form
        if kind == "sympy":
            points.append(tuple(sympy.Rational(v.numerator, v.denominator) for v in values))
        elif kind == "str":
            points.append(tuple(f"{v.numerator}/{v.denominator}" for v in values))
        else:
            points.append(tuple(values))
    return points


@st.composite
def near_collinear_large(draw: st.DrawFn) -> Points:
    """Integer points on or one unit off y = x * (1 + 2**-b), scaled to integers.

    With b = 50 the points k * (2**50, 2**50 + 1) are exactly collinear with
    the origin at coordinates of about 2**(50 + log2 k); moving one of them by
    a unit gives an orientation that float64 cannot see.
    """
    b = draw(st.sampled_from([20, 40, 50]))
    size = draw(st.integers(3, 10))
    rng = random.Random(draw(_seeds))
    points: Points = [(0, 0)]
    for _ in range(size):
        k = rng.randint(1, 2**12)
        dx, dy = rng.choice([0, 0, 1, -1]), rng.choice([0, 0, 1, -1])
        points.append((k * 2**b + dx, k * (2**b + 1) + dy))
    return points


def kettner_points(
    i_range: range, j_range: range, *, p: float = 0.5, q: float = 12.0, r: float = 24.0
) -> tuple[list[tuple[float, float]], tuple[float, float], tuple[float, float]]:
    """Kettner et al.'s float grid p + (i u, j u), u = 2**-53, and the points q, r."""
    grid = [(p + i * KETTNER_U, p + j * KETTNER_U) for i in i_range for j in j_range]
    return grid, (q, q), (r, r)


@st.composite
def kettner_grid(draw: st.DrawFn, *, side: int = 16) -> Points:
    """Points of a window of Kettner's grid near (0.5, 0.5), then (12, 12) and (24, 24)."""
    size = draw(st.integers(2, 12))
    rng = random.Random(draw(_seeds))
    i0, j0 = rng.randint(0, 256 - side), rng.randint(0, 256 - side)
    grid, q, r = kettner_points(range(i0, i0 + side), range(j0, j0 + side))
    return [*rng.sample(grid, size), q, r]


@st.composite
def with_duplicates(draw: st.DrawFn, points: st.SearchStrategy[Points]) -> Points:
    """Points from `points` with some of them repeated (sometimes as another type)."""
    base = list(draw(points))
    copies = draw(st.integers(1, 4))
    rng = random.Random(draw(_seeds))
    for _ in range(copies):
        x, y = base[rng.randrange(len(base))]
        if isinstance(x, int) and rng.random() < 0.5:
            x = Fraction(x)  # equal value, other type
        base.insert(rng.randint(0, len(base)), (x, y))
    return base


def point_lists() -> st.SearchStrategy[Points]:
    """Any of the families above, sometimes with duplicates."""
    families = st.one_of(
        integer_grids(),
        points_on_few_lines(),
        cocircular_points(),
        convex_position(),
        near_degenerate_decimals(),
        huge_and_tiny_floats(),
        rationals(),
        near_collinear_large(),
        kettner_grid(),
    )
    return st.one_of(families, with_duplicates(families))


def in_route(points: Points, route: int) -> Points:
    """Append two anchor points so normalised coordinates fall in `route`.

    Route 1 leaves `points` unchanged.  For routes 2 and 3 the anchors sit
    2**40 (resp. 2**70) grid units below the smallest x, one unit apart in x,
    which fixes the common grid unit at the finest denominator and makes the
    largest normalised coordinate about 2**40 (resp. 2**70), provided the
    points themselves span fewer than 2**50 grid units.
    """
    if route == 1:
        return list(points)
    bits = {2: 40, 3: 70}[route]
    values = [(_exact(x), _exact(y)) for x, y in points]
    step = Fraction(1, math.lcm(*(v.denominator for p in values for v in p)))
    x0 = min(x for x, _ in values) - 2**bits * step
    y0 = min(y for _, y in values)
    return [*points, (x0, y0), (x0 + step, y0 - step)]


def _exact(value: Any) -> Fraction:
    if isinstance(value, sympy.Basic):
        return Fraction(int(value.p), int(value.q))
    if isinstance(value, float):
        return Fraction(*value.as_integer_ratio())
    return Fraction(str(value)) if isinstance(value, str) else Fraction(value)
