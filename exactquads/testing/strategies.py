"""Hypothesis strategies for point sets and segments that break float64 code.

Each family draws exact coordinates built to hit the hard cases on purpose:
full grids (:func:`grids`), points on few lines (:func:`collinear`), lattice
points on one circle (:func:`cocircular`), points in strictly convex position
(:func:`convex_position`), repeated points (:func:`with_duplicates`), the
near-collinear float grids of Kettner et al., "Classroom examples of
robustness problems in geometric computations" (CGTA 40, 2008) and points
one ulp off a line (:func:`near_degenerate`), coordinates near 1e30 or 1e-30
a few ulps apart (:func:`huge`, :func:`tiny`), the paper's extreme sets
(:func:`double_circle`, :func:`extreme`, built by
:mod:`exactquads.paper.pointsets`), rationals no float holds
(:func:`rationals`); :func:`point_sets` mixes them all.  :func:`segments`
draws segments with shared endpoints, collinear overlaps, zero-length and
vertical segments.

Every strategy takes ``min_size`` and ``max_size`` (number of points or
segments; a range no drawing can meet raises
:class:`~exactquads.errors.InputError` at once; the point families draw at
least 4 points by default, what a quadrangulation needs) and ``form``, the
type of the coordinates it returns:

``"float64"`` (default)
    an ``(n, 2)`` (segments: ``(s, 4)``) float64 array.  Families then draw
    only values a double holds exactly, so the array *is* the exact input.
``"int"``
    a list of tuples of Python ints: the points multiplied by the common
    denominator of their coordinates, a scaling that keeps every orientation
    and in-circle sign (and so every valid answer) unchanged.
``"fraction"``
    a list of tuples of :class:`~fractions.Fraction`.
``"str"``
    a list of tuples of decimal strings (``"0.5000000000000001110223..."``,
    exact), or ``"p/q"`` where no decimal holds the value.
``"mixed"``
    a list of tuples, each coordinate in a type chosen at random among those
    holding it exactly: int, float, Fraction, Decimal, decimal or ``"p/q"``
    string, ``sympy.Rational`` -- everything exactquads reads.

With a form other than ``"float64"`` some families add values no double
holds: decimals 1e-30 off a line, Python ints near 10**30, fractions of size
1e-30 (:func:`exactquads.paper.pointsets.huge` and ``tiny``).

Every point strategy also takes ``distinct`` (True: no point repeated, equal
exact values counting as one) and ``flat`` (``"allow"``, the default;
``"forbid"``: never all points on one line; ``"only"``: always all points on
one line, for :func:`collinear`, :func:`point_sets` and
:func:`with_duplicates`).  A combination no drawing can meet (``distinct``
duplicates, a flat grid) raises :class:`~exactquads.errors.InputError`.

Reproducible draws: inside a hypothesis test every strategy of this module
notes (:func:`hypothesis.note`) the exact Python source of what it drew, so a
failure report carries, next to hypothesis' 8-digit numpy repr, a line such as
``near_degenerate() drew: np.array([[0.5000000000000256, ...]],
dtype=np.float64)  # import numpy as np`` that rebuilds the input exactly
(:func:`exactquads.testing.literal`).

Hypothesis draws the structure (family, sizes, scales) and one seed; the many
coordinates come from ``random.Random(seed)``, so a draw costs microseconds
and shrinking goes towards small, simple sets.

Examples
--------
>>> from hypothesis import find
>>> points = find(collinear(min_size=5, form="fraction"), lambda p: p[0][0] != 0)
>>> a, b = points[0], points[1]
>>> all((b[0] - a[0]) * (c[1] - a[1]) == (b[1] - a[1]) * (c[0] - a[0]) for c in points)
True
>>> find(near_degenerate(), lambda p: len(p) > 3).shape
(4, 2)
"""

from __future__ import annotations

import functools
import math
import random
from collections.abc import Callable, Sequence
from decimal import Decimal
from fractions import Fraction
from typing import Any, Literal

import numpy as np
import sympy
from hypothesis import note
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from exactquads.errors import InputError
from exactquads.geometry.points import to_fraction
from exactquads.paper import pointsets
from exactquads.testing.caller import is_float
from exactquads.testing.reproduce import literal

__all__ = [
    "FLAT",
    "FORMS",
    "KETTNER_U",
    "cocircular",
    "collinear",
    "convex_position",
    "double_circle",
    "extreme",
    "grids",
    "huge",
    "in_route",
    "is_distinct",
    "is_flat",
    "kettner_points",
    "lattice_circle",
    "near_degenerate",
    "point_sets",
    "rationals",
    "segments",
    "tiny",
    "with_duplicates",
]

Form = Literal["float64", "int", "fraction", "str", "mixed"]
Flat = Literal["allow", "forbid", "only"]
#: The coordinate types a strategy can return (see the module docstring).
FORMS: tuple[str, ...] = ("float64", "int", "fraction", "str", "mixed")
#: The values of the ``flat`` option.
FLAT: tuple[str, ...] = ("allow", "forbid", "only")
#: Kettner et al.'s grid step: one ulp of 0.5.
KETTNER_U = 2.0**-53

Exact = list[tuple[Fraction, ...]]

# r**2 with many representations as a sum of two squares (5 * 13 * 17 = 1105: 32 points)
_CIRCLES = (25, 65, 325, 1105, 5525, 27625)
_seeds = st.integers(0, 2**32 - 1)


# ------------------------------------------------------------------ helpers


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


def kettner_points(
    i_range: range, j_range: range, *, p: float = 0.5, q: float = 12.0, r: float = 24.0
) -> tuple[list[tuple[float, float]], tuple[float, float], tuple[float, float]]:
    """Kettner et al.'s float grid p + (i u, j u), u = 2**-53, and the points q, r."""
    grid = [(p + i * KETTNER_U, p + j * KETTNER_U) for i in i_range for j in j_range]
    return grid, (q, q), (r, r)


def in_route(points: Sequence[Sequence[Any]], route: int) -> list[Any]:
    """Append two anchor points so exactquads' normalised coordinates fall in `route`.

    The predicates of :mod:`exactquads.geometry.predicates` take one of three
    arithmetic routes (1: coordinates < 2**30, 2: < 2**53, 3: beyond).  Route 1
    leaves `points` unchanged.  For routes 2 and 3 the anchors sit 2**40
    (resp. 2**70) grid units below the smallest x, one unit apart in x, which
    fixes the common grid unit at the finest denominator and makes the largest
    normalised coordinate about 2**40 (resp. 2**70), provided the points
    themselves span fewer than 2**50 grid units.
    """
    rows = [tuple(p) for p in points]
    if route == 1:
        return rows
    bits = {2: 40, 3: 70}[route]
    values = [(to_fraction(x), to_fraction(y)) for x, y in rows]
    step = Fraction(1, math.lcm(*(v.denominator for p in values for v in p)))
    x0 = min(x for x, _ in values) - 2**bits * step
    y0 = min(y for _, y in values)
    return [*rows, (x0, y0), (x0 + step, y0 - step)]


def _check_form(form: str) -> None:
    if form not in FORMS:
        raise InputError(f"form must be one of {', '.join(FORMS)}; got {form!r}")


def _rows(points: Any) -> list[tuple[Fraction, ...]]:
    rows = points.tolist() if isinstance(points, np.ndarray) else points
    return [tuple(to_fraction(v) for v in row) for row in rows]


def is_flat(points: Any) -> bool:
    """Whether all of `points` lie on one line (fewer than 3 distinct points
    included), decided exactly."""
    exact = _rows(points)
    a = exact[0] if exact else None
    b = next((p for p in exact if p != a), None)
    if b is None:
        return True
    return all((b[0] - a[0]) * (c[1] - a[1]) == (b[1] - a[1]) * (c[0] - a[0]) for c in exact)


def is_distinct(points: Any) -> bool:
    """Whether no point of `points` repeats another's exact value."""
    exact = _rows(points)
    return len(set(exact)) == len(exact)


class _Drawn:
    """A draw as its note's text: written out only when hypothesis reports it."""

    def __init__(self, name: str, value: Any) -> None:
        self.name, self.value = name, value

    def __repr__(self) -> str:
        source, imports = literal(self.value)
        needs = f"  # {'; '.join(sorted(imports))}" if imports else ""
        return f"{self.name}() drew: {source}{needs}"


def _noting(name: str) -> Callable[[Any], Any]:
    """A map that notes the exact source of a draw (for the failure report)."""

    def noted(value: Any) -> Any:
        try:
            note(_Drawn(name, value))
        except InvalidArgument:  # drawn outside a test (strategy.example())
            pass
        return value

    return noted


def _check_options(distinct: Any, flat: Any) -> None:
    """InputError unless ``distinct`` is a bool and ``flat`` one of :data:`FLAT`."""
    if not isinstance(distinct, bool):
        raise InputError(f"distinct must be True or False, not {distinct!r}")
    if flat not in FLAT:
        raise InputError(f"flat must be one of {', '.join(FLAT)}; got {flat!r}")


def _finish(
    strategy: st.SearchStrategy[Any],
    name: str,
    *,
    distinct: bool = False,
    flat: str = "allow",
    flatness: str = "sometimes",
    repeats: bool = False,
) -> st.SearchStrategy[Any]:
    """`strategy` held to the ``distinct`` and ``flat`` options and noting its draws.

    `flatness` says what the family draws: "never", "always" or "sometimes"
    flat sets ("sometimes" is filtered for ``flat="forbid"``), or "unknown" (a
    caller's strategy: filtered either way); `repeats`: it always repeats points."""
    _check_options(distinct, flat)
    if distinct and repeats:
        raise InputError(f"{name}() always repeats points: distinct=True leaves nothing")
    if (flat, flatness) == ("forbid", "always"):
        raise InputError(f"{name}() draws only flat sets here: flat='forbid' leaves nothing")
    if flat == "only" and flatness not in ("always", "unknown"):
        raise InputError(
            f"{name}() rarely or never draws a flat set: for flat='only' use collinear(), "
            "point_sets() or with_duplicates()"
        )
    if distinct:
        strategy = strategy.filter(is_distinct)
    if flat == "forbid" and flatness in ("sometimes", "unknown"):
        strategy = strategy.filter(lambda points: not is_flat(points))
    if flat == "only" and flatness == "unknown":
        strategy = strategy.filter(is_flat)
    return strategy.map(_noting(name))


def _sizes(name: str, min_size: int, max_size: int, lowest: int, highest: int) -> tuple[int, int]:
    """The sizes in [min_size, max_size] the family `name` can draw (lowest..highest)."""
    lo, hi = max(min_size, lowest), min(max_size, highest)
    if lo > hi:
        raise InputError(
            f"{name}() draws {lowest} to {highest} points; "
            f"min_size={min_size}, max_size={max_size} leaves none"
        )
    return lo, hi


def _placed(points: Exact, rng: random.Random) -> Exact:
    """`points` shifted by integers and scaled by 3**a * 2**b: a similarity, so
    every orientation and in-circle sign stays; small integer points stay
    float64 numbers."""
    ox, oy = rng.randint(-(10**6), 10**6), rng.randint(-(10**6), 10**6)
    scale = Fraction(rng.choice([1, 1, 3])) * Fraction(2) ** rng.choice([0, 0, 0, -10, -30, 20])
    return [((x + ox) * scale, (y + oy) * scale) for x, y in points]


def _fractions(points: Any) -> Exact:
    return [tuple(Fraction(v) for v in point) for point in np.asarray(points).tolist()]


def _decimal(value: Fraction) -> str | None:
    """The exact decimal string of `value`, or None when it has none."""
    q, twos, fives = value.denominator, 0, 0
    while q % 2 == 0:
        q, twos = q // 2, twos + 1
    while q % 5 == 0:
        q, fives = q // 5, fives + 1
    if q != 1:
        return None
    digits = max(twos, fives)
    scaled = abs(value.numerator) * 10**digits // value.denominator
    sign = "-" if value < 0 else ""
    if not digits:
        return f"{sign}{scaled}"
    whole, part = divmod(scaled, 10**digits)
    return f"{sign}{whole}.{part:0{digits}d}"


def _string(value: Fraction) -> str:
    return _decimal(value) or f"{value.numerator}/{value.denominator}"


def _any_type(value: Fraction, kind: int) -> Any:
    """`value` as the `kind`-th (mod the number) of the types holding it exactly."""
    options: list[Any] = [value, sympy.Rational(value.numerator, value.denominator)]
    options.append(f"{value.numerator}/{value.denominator}")
    if value.denominator == 1:
        options.append(value.numerator)
    if is_float(value):
        options.append(float(value))
    text = _decimal(value)
    if text is not None:
        options.extend([text, Decimal(text)])
    return options[kind % len(options)]


def _in_form(points: Exact, form: str, rng: random.Random) -> Any:
    """Exact points (or segments) written in `form` (see the module docstring)."""
    width = len(points[0]) if points else 2
    if form == "float64":
        array = np.array([[float(v) for v in p] for p in points], dtype=np.float64)
        assert all(is_float(v) for p in points for v in p), "a family drew a non-float"
        return array.reshape(-1, width)
    if form == "int":
        scale = math.lcm(*(v.denominator for p in points for v in p))
        return [tuple(int(v * scale) for v in p) for p in points]
    if form == "fraction":
        return [tuple(p) for p in points]
    if form == "str":
        return [tuple(_string(v) for v in p) for p in points]
    if rng.random() < 0.5:  # one type for the whole set
        kind = rng.randrange(7)
        return [tuple(_any_type(v, kind) for v in p) for p in points]
    return [tuple(_any_type(v, rng.randrange(7)) for v in p) for p in points]


_RAW: dict[str, Callable[..., st.SearchStrategy[Any]]] = {}


def _family(
    name: str, lowest: int, highest: int, defaults: tuple[int, int]
) -> Callable[[Callable[[int, random.Random, bool], Exact]], Callable[..., st.SearchStrategy[Any]]]:
    """Turn `build(size, rng, floats_only) -> exact points`, which can draw
    `lowest` to `highest` points, into a strategy function taking ``min_size``,
    ``max_size`` (by default `defaults`), ``form``, ``distinct`` and ``flat``
    (``_RAW[name]``: the same without the two options and the notes)."""

    def decorate(
        build: Callable[[int, random.Random, bool], Exact],
    ) -> Callable[..., st.SearchStrategy[Any]]:
        def raw(
            *, min_size: int = defaults[0], max_size: int = defaults[1], form: Form = "float64"
        ) -> st.SearchStrategy[Any]:
            _check_form(form)
            lo, hi = _sizes(name, min_size, max_size, lowest, highest)

            @st.composite
            def draw_points(draw: st.DrawFn) -> Any:
                size = draw(st.integers(lo, hi))
                rng = random.Random(draw(_seeds))
                return _in_form(build(size, rng, form == "float64"), form, rng)

            return draw_points()

        def strategy(
            *,
            min_size: int = defaults[0],
            max_size: int = defaults[1],
            form: Form = "float64",
            distinct: bool = False,
            flat: Flat = "allow",
        ) -> st.SearchStrategy[Any]:
            drawn = raw(min_size=min_size, max_size=max_size, form=form)
            return _finish(drawn, name, distinct=distinct, flat=flat)

        _RAW[name] = raw
        strategy.__name__ = strategy.__qualname__ = build.__name__
        strategy.__doc__ = build.__doc__
        return strategy

    return decorate


# ----------------------------------------------------------------- families


def grids(
    *,
    min_size: int = 4,
    max_size: int = 64,
    max_side: int = 8,
    form: Form = "float64",
    distinct: bool = False,
    flat: Flat = "allow",
) -> st.SearchStrategy[Any]:
    """A full k x l grid (2 <= k, l <= `max_side`), stretched, shifted and scaled:
    many collinear triples and cocircular quadruples (never flat)."""
    drawn = _grids(min_size, max_size, max_side, form)
    return _finish(drawn, "grids", distinct=distinct, flat=flat, flatness="never")


def _grids(min_size: int, max_size: int, max_side: int, form: Form) -> st.SearchStrategy[Any]:
    _check_form(form)
    shapes = [
        (k, l)
        for k in range(2, max_side + 1)
        for l in range(2, max_side + 1)
        if min_size <= k * l <= max_size
    ]
    if not shapes:
        raise InputError(
            f"grids(): no k x l grid with 2 <= k, l <= {max_side} has "
            f"{min_size} to {max_size} points"
        )

    @st.composite
    def draw_grid(draw: st.DrawFn) -> Any:
        k, l = draw(st.sampled_from(shapes))
        sx, sy = draw(st.sampled_from([(1, 1), (1, 2), (3, 5), (2**20, 1)]))
        rng = random.Random(draw(_seeds))
        grid = [(Fraction(sx * i), Fraction(sy * j)) for i in range(k) for j in range(l)]
        return _in_form(_placed(grid, rng), form, rng)

    return draw_grid()


def collinear(
    *,
    min_size: int = 4,
    max_size: int = 24,
    max_lines: int = 1,
    max_per_line: int = 121,
    form: Form = "float64",
    distinct: bool = False,
    flat: Flat = "allow",
) -> st.SearchStrategy[Any]:
    """Points exactly on 1 to `max_lines` lines (by default one: all collinear),
    distinct on each line, at most `max_per_line` (<= 121) on one line.

    A line runs through a lattice point in a lattice direction (vertical and
    horizontal ones included); its points sit at parameters k/d, d in {1, 2, 4}
    (with forms other than float64 also 3 and 7).  ``flat="only"`` draws one
    line; ``flat="forbid"`` (which needs ``max_lines >= 2``) at least two,
    and never all points on one.
    """
    lines = (1, 1) if flat == "only" else (2 if flat == "forbid" else 1, max_lines)
    drawn = _collinear(min_size, max_size, lines, max_per_line, form, flat)
    flatness = "always" if lines[1] == 1 else "sometimes"
    return _finish(drawn, "collinear", distinct=distinct, flat=flat, flatness=flatness)


def _collinear(
    min_size: int,
    max_size: int,
    lines: tuple[int, int],
    max_per_line: int,
    form: Form,
    flat: str = "allow",
) -> st.SearchStrategy[Any]:
    _check_form(form)
    max_per_line = min(max_per_line, 121)
    fewest = 3 if flat == "forbid" else 1
    if lines[0] > lines[1]:
        return st.nothing()  # _finish names the impossible option
    lo, hi = _sizes("collinear", max(min_size, fewest), max_size, 1, lines[1] * max_per_line)

    @st.composite
    def draw_lines(draw: st.DrawFn) -> Any:
        size = draw(st.integers(lo, hi))
        count = draw(st.integers(max(lines[0], -(-size // max_per_line)), min(lines[1], size)))
        rng = random.Random(draw(_seeds))
        denominators = [1, 2, 4] if form == "float64" else [1, 2, 4, 3, 7]
        points: Exact = []
        for line in range(count):
            on_line = size // count + (line < size % count)
            base = (rng.randint(-50, 50), rng.randint(-50, 50))
            direction = (0, 0)
            while direction == (0, 0):
                direction = (rng.randint(-7, 7), rng.randint(-7, 7))
            d = rng.choice(denominators)
            for k in rng.sample(range(-60, 61), on_line):
                t = Fraction(k, d)
                points.append((base[0] + t * direction[0], base[1] + t * direction[1]))
        return _in_form(_placed(points, rng), form, rng)

    return draw_lines()


@_family("cocircular", 1, 324, (4, 24))
def cocircular(size: int, rng: random.Random, floats_only: bool) -> Exact:
    """Lattice points exactly on one circle (up to 64 on small circles, up to 324
    on :func:`exactquads.paper.pointsets.cocircular`'s), shifted and scaled."""
    circles = [c for c in _CIRCLES if len(lattice_circle(c)) >= size]
    if not circles or rng.random() < 0.2:
        chosen = pointsets.cocircular(size, seed=rng.randrange(2**32)).tolist()
    else:
        circle = lattice_circle(rng.choice(circles))
        chosen = [circle[i] for i in sorted(rng.sample(range(len(circle)), size))]
    return _placed(_fractions(chosen), rng)


@_family("convex_position", 1, 2001, (4, 24))
def convex_position(size: int, rng: random.Random, floats_only: bool) -> Exact:
    """Points in strictly convex position: on a parabola y = a x**2, or lattice
    points on a circle (then also cocircular)."""
    circle = lattice_circle(_CIRCLES[-1])
    if size <= len(circle) and rng.random() < 0.5:
        chosen = [circle[i] for i in sorted(rng.sample(range(len(circle)), size))]
    else:
        a = rng.randint(1, 3)
        chosen = [(t, a * t * t) for t in rng.sample(range(-1000, 1001), size)]
    return _placed(_fractions(chosen), rng)


@_family("double_circle", 6, 200, (6, 24))
def double_circle(size: int, rng: random.Random, floats_only: bool) -> Exact:
    """:func:`exactquads.paper.pointsets.double_circle` (an even number of points;
    an odd size drops the last inner point), shifted and scaled."""
    points = pointsets.double_circle(size + size % 2)[:size]
    return _placed(_fractions(points), rng)


@_family("extreme", 1, 200, (5, 25))
def extreme(size: int, rng: random.Random, floats_only: bool) -> Exact:
    """:func:`exactquads.paper.pointsets.extreme` (a strip where Delaunay pairing
    reaches about half the quads), shifted and scaled."""
    return _placed(_fractions(pointsets.extreme(size)), rng)


@_family("near_degenerate", 3, 258, (4, 24))
def near_degenerate(size: int, rng: random.Random, floats_only: bool) -> Exact:
    """Points a float64 orientation test gets wrong, one of:

    - Kettner et al.'s grid 0.5 + (i, j) * 2**-53 (a window of it), with
      q = (12, 12) and r = (24, 24): every point within 1e-14 of the line y = x;
    - points exactly on the line y = x (1 + 2**-50) through the origin, some
      moved one ulp up or down;
    - (forms other than float64 only) decimals on or 10**-k off y = x, k <= 30.

    The first two sometimes add one or two points far off the line, so that
    the set is not flat and a triangulation has slivers along the line.
    """
    kind = rng.randrange(2 if floats_only or size > 81 else 3)
    off = rng.randint(0, min(2, size - 3))  # points far off the line: a full-dimensional set
    if size > 81 or kind == 0:
        i0, j0 = rng.randint(0, 240), rng.randint(0, 240)
        grid, q, r = kettner_points(range(i0, i0 + 16), range(j0, j0 + 16))
        far = rng.sample([(0.0, 12.0), (10.0, 24.0), (24.0, 0.0), (12.0, 0.0)], off)
        return _fractions([*rng.sample(grid, size - 2 - off), q, r, *far])
    if kind == 1:
        points = [(0.0, 0.0), *rng.sample([(0.0, 1.0), (1.0, 0.0), (-1.0, 2.0)], off)]
        pairs = [(t, s) for t in (1, 3, 5, 7) for s in range(-60, -40)]
        for t, s in rng.sample(pairs, size - 1 - off):
            x = math.ldexp(t, 50 + s)
            y = math.ldexp(t * (2**50 + 1), s)  # exact: t (2**50 + 1) has at most 53 bits
            points.append((x, y + rng.choice([0, 0, 1, -1]) * math.ulp(y)))
        return _fractions(points)
    digits = rng.randint(1, 30)
    xs = rng.sample(range(-(10**6), 10**6), size)
    return [
        (Fraction(x, 1000), Fraction(x, 1000) + Fraction(rng.choice([-1, 0, 0, 1]), 10**digits))
        for x in xs
    ]


def _ulp_cluster(size: int, rng: random.Random, scale: float) -> Exact:
    """`size` distinct floats near (m, m) * `scale`, m in {1, 2, 3}, a few ulps
    apart, sometimes with one point at another scale."""
    far = size > 1 and rng.random() < 0.5
    m = rng.choice([1.0, 2.0, 3.0])
    mantissa, exponent = math.frexp(m * scale)
    points = []
    for k in rng.sample(range(81), size - far):
        i, j = divmod(k, 9)
        points.append(
            (
                math.ldexp(mantissa + (i - 4) * 2.0**-53, exponent),
                math.ldexp(mantissa + (j - 4) * 2.0**-53, exponent),
            )
        )
    if far:
        points.append((rng.choice([0.0, 1.0, -m * scale]), 0.5))
    return _fractions(points)


@_family("huge", 1, 81, (4, 16))
def huge(size: int, rng: random.Random, floats_only: bool) -> Exact:
    """Coordinates near 1e30 a few ulps apart (floats); with forms other than
    float64 also :func:`exactquads.paper.pointsets.huge` (ints near 10**30 with
    70-bit offsets, beyond any double)."""
    if not floats_only and rng.random() < 0.3:
        return _fractions(pointsets.huge(size, seed=rng.randrange(2**32)))
    return _ulp_cluster(size, rng, 1e30)


@_family("tiny", 1, 81, (4, 16))
def tiny(size: int, rng: random.Random, floats_only: bool) -> Exact:
    """Coordinates near 1e-30 a few ulps apart (floats); with forms other than
    float64 also :func:`exactquads.paper.pointsets.tiny` (decimals of size 1e-30)."""
    if not floats_only and rng.random() < 0.3:
        return _fractions(pointsets.tiny(size, seed=rng.randrange(2**32)))
    return _ulp_cluster(size, rng, 1e-30)


def rationals(
    *,
    min_size: int = 1,
    max_size: int = 12,
    form: Form = "fraction",
    distinct: bool = False,
    flat: Flat = "allow",
) -> st.SearchStrategy[Any]:
    """Rationals with denominators like 3, 7 and 2**61 - 1, which no float holds
    (so there is no float64 form)."""
    if form == "float64":
        raise InputError("rationals() draws values no float holds: choose another form")
    drawn = _RAW["rationals"](min_size=min_size, max_size=max_size, form=form)
    return _finish(drawn, "rationals", distinct=distinct, flat=flat)


@_family("rationals", 1, 1000, (4, 12))
def _rationals(size: int, rng: random.Random, floats_only: bool) -> Exact:
    def value() -> Fraction:
        return Fraction(rng.randint(-(10**4), 10**4), rng.choice([1, 3, 7, 9, 10, 2**61 - 1]))

    return [(value(), value()) for _ in range(size)]


_FAMILIES = (
    "cocircular",
    "convex_position",
    "double_circle",
    "extreme",
    "near_degenerate",
    "huge",
    "tiny",
)


def _families(min_size: int, max_size: int, form: Form, flat: str) -> st.SearchStrategy[Any]:
    """Every family that can draw a size in [min_size, max_size] (without notes):
    for ``flat="only"`` points on one line, for ``"forbid"`` on 2 or 3 lines."""
    makers: list[Callable[[], st.SearchStrategy[Any]]] = []
    lines = {"allow": (1, 1), "only": (1, 1), "forbid": (2, 3)}[flat]
    makers.append(lambda: _collinear(min_size, max_size, lines, 121, form, flat))
    if flat != "only":
        makers.append(lambda: _grids(min_size, max_size, 8, form))
        for name in _FAMILIES:
            makers.append(
                lambda name=name: _RAW[name](min_size=min_size, max_size=max_size, form=form)
            )
        if form != "float64":
            makers.append(
                lambda: _RAW["rationals"](min_size=min_size, max_size=max_size, form=form)
            )
    chosen = []
    for make in makers:
        try:
            chosen.append(make())
        except InputError:
            continue
    if not chosen:
        raise InputError(f"no family draws {min_size} to {max_size} points")
    return st.one_of(chosen)


@st.composite
def _duplicated(
    draw: st.DrawFn, points: st.SearchStrategy[Any], copies: tuple[int, int], form: str
) -> Any:
    """`points` with `copies` (a range) of its points repeated at random places."""
    base = draw(points)
    n = len(base)
    order = list(range(n))
    rng = random.Random(draw(_seeds))
    for _ in range(draw(st.integers(*copies))):
        order.insert(rng.randint(0, len(order)), rng.randrange(n))
    if isinstance(base, np.ndarray):
        return base[order]
    seen: set[int] = set()
    result = []
    for k in order:
        point = base[k]
        if k in seen and form == "mixed":  # an equal value, maybe written as another type
            point = tuple(_any_type(to_fraction(v), rng.randrange(7)) for v in point)
        seen.add(k)
        result.append(point)
    return result


def with_duplicates(
    points: st.SearchStrategy[Any] | None = None,
    *,
    min_size: int = 5,
    max_size: int = 24,
    max_copies: int = 4,
    form: Form = "float64",
    distinct: bool = False,
    flat: Flat = "allow",
) -> st.SearchStrategy[Any]:
    """Points with 1 to `max_copies` of them repeated, at random places.

    `points` is the strategy to draw from; by default any family of
    :func:`point_sets` in `form` (at least 4 distinct points when `max_size`
    allows), sized so the result has `min_size` to `max_size` points.  With a
    given `points` the sizes are its own plus the copies (and ``flat`` filters
    its draws).  In the "mixed" form a copy may be written as another type
    (``1`` and ``Fraction(1)``): equal values, so still a duplicate.
    """
    _check_form(form)
    if points is not None:
        drawn = _duplicated(points, (1, max_copies), form)
        flatness = "unknown"
    else:
        drawn = _with_duplicates(min_size, max_size, max_copies, form, flat)
        flatness = "always" if flat == "only" else "sometimes"
    return _finish(
        drawn, "with_duplicates", distinct=distinct, flat=flat, flatness=flatness, repeats=True
    )


def _with_duplicates(
    min_size: int, max_size: int, max_copies: int, form: Form, flat: str
) -> st.SearchStrategy[Any]:
    if not 2 <= min_size <= max_size:
        raise InputError(f"with_duplicates() needs 2 <= min_size <= max_size, got {min_size}")
    smallest = min(max(4, min_size - max_copies), max_size - 1)
    families = _families(smallest, max_size - 1, form, flat if flat in FLAT else "allow")

    @st.composite
    def draw_duplicated(draw: st.DrawFn) -> Any:
        n = len(base := draw(families))
        copies = (max(1, min_size - n), min(max_copies, max_size - n))
        return draw(_duplicated(st.just(base), copies, form))

    return draw_duplicated()


def point_sets(
    *,
    min_size: int = 4,
    max_size: int = 16,
    form: Form = "float64",
    distinct: bool = False,
    flat: Flat = "allow",
) -> st.SearchStrategy[Any]:
    """Any family of this module, half of the time with duplicates (never with
    ``distinct=True``); ``flat="only"``: points on one line (:func:`collinear`),
    ``"forbid"``: the other families and points on 2 or 3 lines."""
    _check_form(form)
    families = _families(min_size, max_size, form, flat if flat in FLAT else "allow")
    drawn = families
    if max_size >= 2 and not distinct:
        duplicated = _with_duplicates(max(2, min_size), max_size, 4, form, flat)
        drawn = st.one_of(families, duplicated)
    flatness = "always" if flat == "only" else "sometimes"
    return _finish(drawn, "point_sets", distinct=distinct, flat=flat, flatness=flatness)


# ------------------------------------------------------------------ segments


@_family("segments", 0, 200, (1, 12))
def _segments(size: int, rng: random.Random, floats_only: bool) -> Exact:
    near = rng.random() < 0.3  # endpoints near the line y = x, where float64 misjudges
    if near:
        i, j = rng.randint(0, 240), rng.randint(0, 240)
        grid, q, r = kettner_points(range(i, i + 16), range(j, j + 16))
        pool = _fractions([*rng.sample(grid, 4), q, r, (0.0, 12.0), (24.0, 0.0)])
    else:
        pool = [(Fraction(rng.randint(0, 8)), Fraction(rng.randint(0, 8))) for _ in range(6)]
    # pieces of an earlier segment's line at parameters k/4 (near: only its ends,
    # since other points of those lines are no floats)
    parameters = [0, 1] if near and floats_only else [Fraction(k, 4) for k in range(-4, 9)]
    rows: Exact = []
    for _ in range(size):
        kind = rng.choice(["pool", "pool", "overlap", "point", "vertical"])
        if kind == "overlap" and rows:
            x1, y1, x2, y2 = rows[rng.randrange(len(rows))]
            s, t = rng.choice(parameters), rng.choice(parameters)
            rows.append(
                (x1 + s * (x2 - x1), y1 + s * (y2 - y1), x1 + t * (x2 - x1), y1 + t * (y2 - y1))
            )
        elif kind == "point":
            rows.append(rng.choice(pool) * 2)
        elif kind == "vertical":
            (x, y), (_, y2) = rng.choice(pool), rng.choice(pool)
            rows.append((x, y, x, y2))
        else:
            rows.append(rng.choice(pool) + rng.choice(pool))
    if near:
        return rows
    ox, oy = rng.randint(-(10**6), 10**6), rng.randint(-(10**6), 10**6)
    scale = Fraction(2) ** rng.choice([0, 0, -20, 20])
    return [
        ((a + ox) * scale, (b + oy) * scale, (c + ox) * scale, (d + oy) * scale)
        for a, b, c, d in rows
    ]


@_family("segments_on_a_line", 0, 200, (1, 12))
def _segments_on_a_line(size: int, rng: random.Random, floats_only: bool) -> Exact:
    """Segments whose endpoints all lie on one line (``segments(flat="only")``):
    pieces at parameters k/4 of one lattice segment, so they overlap, touch,
    nest, repeat and shrink to points; the line is vertical a fifth of the time."""
    x, y = rng.randint(-(10**6), 10**6), rng.randint(-(10**6), 10**6)
    vertical = rng.random() < 0.2
    dx, dy = (0 if vertical else rng.randint(1, 8)), rng.randint(1 if vertical else -8, 8)
    scale = Fraction(2) ** rng.choice([0, 0, -20, 20])
    at = [Fraction(k, 4) for k in range(-4, 9)]
    rows: Exact = []
    for _ in range(size):
        s, t = rng.choice(at), rng.choice(at)
        rows.append(tuple(scale * v for v in (x + s * dx, y + s * dy, x + t * dx, y + t * dy)))
    return rows


def _segment_keys(segments: Any) -> list[tuple[tuple[Fraction, ...], ...]]:
    """Each segment as the sorted pair of its exact endpoints."""
    return [tuple(sorted((row[:2], row[2:]))) for row in _rows(segments)]


def _without_repeats(segments: Any) -> Any:
    """`segments` with every segment that repeats an earlier one (either way
    round, exactly) left out; the same type of container."""
    first: dict[tuple, int] = {}
    for i, key in enumerate(_segment_keys(segments)):
        first.setdefault(key, i)
    kept = list(first.values())
    return segments[kept] if isinstance(segments, np.ndarray) else [segments[i] for i in kept]


def _flat_segments(segments: Any) -> bool:
    """Whether every endpoint of `segments` lies on one line, decided exactly."""
    return is_flat([end for row in _rows(segments) for end in (row[:2], row[2:])])


def segments(
    *,
    min_size: int = 1,
    max_size: int = 12,
    form: Form = "float64",
    distinct: bool = False,
    flat: Flat = "allow",
) -> st.SearchStrategy[Any]:
    """Segments ``(x1, y1, x2, y2)`` between a few pool points (so endpoints are
    shared and segments cross, touch and repeat), plus collinear overlaps
    (pieces of an earlier segment's line), zero-length and vertical segments.

    The pool is lattice points (shifted, scaled by a power of two) or, a third
    of the time, Kettner et al.'s points near y = x with (12, 12), (24, 24)
    and two points off the line, where float64 orientation fails.  float64:
    an ``(s, 4)`` array.

    ``distinct=True``: no segment repeats another (either way round, exactly;
    repeats are left out of a draw, which keeps at least `min_size`).
    ``flat``: ``"only"`` puts every endpoint on one line (overlapping, nested,
    touching and zero-length pieces of it), ``"forbid"`` never."""
    _check_options(distinct, flat)
    family = _RAW["segments_on_a_line" if flat == "only" else "segments"]
    drawn = family(min_size=min_size, max_size=max_size, form=form)
    if distinct:
        drawn = drawn.map(_without_repeats).filter(lambda rows: len(rows) >= min_size)
    if flat == "forbid":
        drawn = drawn.filter(lambda rows: not _flat_segments(rows))
    return drawn.map(_noting("segments"))
