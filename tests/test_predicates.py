"""Exact predicates against independent oracles (Fraction areas, sympy determinants).

Each hypothesis example builds one adversarial point set (see
exactquads.testing.strategies), puts it in one of the three arithmetic routes, and
checks many index tuples at once; the oracle works on the caller's original
values, so normalisation is checked too.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from exactquads.geometry.points import PointSet, as_point_set
from exactquads.geometry.predicates import (
    Relation,
    canonical_rotation,
    convex_quads,
    locate_in_convex,
    locate_in_convex_exact,
    orient2d,
    orient2d_exact,
    segment_relation,
    segment_relation_exact,
    strict_convex_order_exact,
)
from exactquads.testing.strategies import (
    in_route,
    kettner_points,
    lattice_circle,
    point_sets,
)
from tests import oracles

# 500 examples a property in the default run (under 10 minutes for the suite on 2
# cores); EQ_EXAMPLES=5000 for a deeper search
EXAMPLES = int(__import__("os").environ.get("EQ_EXAMPLES", 500))
routes = st.sampled_from([1, 2, 3])
seeds = st.integers(0, 2**32 - 1)


def route_of(ps: PointSet) -> int:
    """Arithmetic route orient2d takes for `ps`."""
    return 1 if ps.int64_safe else 2 if ps.float_exact else 3


def build(points: list) -> tuple[PointSet, list[tuple[Fraction, Fraction]]]:
    """PointSet of `points` and the exact caller coordinates of each distinct point."""
    ps = as_point_set(points)
    exact = [oracles.exact_point(points[int(i)]) for i in ps.original]
    return ps, exact


def scaled(exact: list[tuple[Fraction, Fraction]]) -> list[tuple[int, int]]:
    """The exact points times the lcm of their denominators: integers, same geometry.

    The oracles run on these for speed (Python ints, not Fractions) and on the
    Fractions themselves for the first few cases of every example.
    """
    scale = math.lcm(*(v.denominator for p in exact for v in p))
    return [(int(x * scale), int(y * scale)) for x, y in exact]


def random_indices(seed: int, n: int, count: int, width: int) -> np.ndarray:
    """(count, width) indices below n; a fifth of the rows repeat an index."""
    rng = np.random.default_rng(seed)
    rows = rng.integers(0, n, size=(count, width))
    repeat = rng.random(count) < 0.2
    rows[repeat, 1] = rows[repeat, 0]
    return rows


# ------------------------------------------------------------------- orient2d


FRACTION_ROWS = 4  # rows per example checked on Fractions too (the rest on scaled ints)


@settings(max_examples=EXAMPLES)
@given(point_sets(form="mixed"), routes, seeds)
def test_orient2d_matches_oracles(points, route, seed):
    ps, exact = build(in_route(points, route))
    event(f"route {route_of(ps)}")
    ints = scaled(exact)
    rows = random_indices(seed, ps.n, 64, 3)
    got = orient2d(ps, *rows.T)
    assert got.dtype == np.int8 and got.shape == (len(rows),)
    expected = [oracles.orient_fraction(ints[i], ints[j], ints[k]) for i, j, k in rows.tolist()]
    assert got.tolist() == expected
    for (i, j, k), sign in list(zip(rows.tolist(), expected, strict=True))[:FRACTION_ROWS]:
        assert oracles.orient_fraction(exact[i], exact[j], exact[k]) == sign
        assert orient2d_exact(exact[i], exact[j], exact[k]) == sign
    i, j, k = rows[0].tolist()
    assert oracles.orient_sympy(exact[i], exact[j], exact[k]) == expected[0]
    mine = ps.exact_ints()
    assert [orient2d_exact(mine[i], mine[j], mine[k]) for i, j, k in rows.tolist()] == expected


def test_orient2d_laws():
    """Antisymmetry and cyclic invariance over a collinear-rich grid, all routes."""
    grid = [(x, y) for x in range(6) for y in range(6)]
    for route in (1, 2, 3):
        ps, _ = build(in_route(grid, route))
        assert route_of(ps) == route
        a, b, c = random_indices(route, ps.n, 4000, 3).T
        s = orient2d(ps, a, b, c)
        assert (orient2d(ps, b, a, c) == -s).all()
        assert (orient2d(ps, b, c, a) == s).all()
        assert (orient2d(ps, a, a, c) == 0).all()


def test_orient2d_shapes_and_broadcasting():
    ps = as_point_set([(0, 0), (2**40, 1), (5, 2**40), (7, 7)])
    assert orient2d(ps, 0, np.array([1, 2]), 3).tolist() == [1, -1]
    assert orient2d(ps, np.array([[0, 0]]), 1, 2).shape == (1, 2)
    assert orient2d(ps, np.array([], dtype=np.int64), [], []).shape == (0,)


def _random_set(rng: np.random.Generator, bits: int, n: int = 400):
    """Random points below 2**bits plus p, p + d, p + 2d (+- a unit) triples.

    Returns the points and the caller indices of the built triples.
    """
    top = 2**bits
    draw = lambda size: [int(v) for v in rng.integers(0, 2**62, size=size, dtype=np.int64)]  # noqa: E731
    points = [(x % (top // 4), y % (top // 4)) for x, y in zip(draw(n), draw(n), strict=True)]
    points += [(0, 0), (top - 1, 1)]
    triples = []
    for x, y, dx, dy in zip(*(draw(n // 4) for _ in range(4)), strict=True):
        x, y, dx, dy = (v % (top // 8) for v in (x, y, dx, dy))
        wobble = int(rng.integers(-1, 2))
        triples.append(range(len(points), len(points) + 3))
        points += [(x, y), (x + dx, y + dy), (x + 2 * dx + wobble, y + 2 * dy)]
    return points, np.array([list(t) for t in triples])


@pytest.mark.parametrize("route, bits", [(1, 30), (2, 53), (3, 200)])
def test_each_route_agrees_with_oracle(route, bits):
    """Coordinates below 2**30, between 2**30 and 2**53, and beyond 2**53."""
    rng = np.random.default_rng(bits)
    points, triples = _random_set(rng, bits)
    ps, exact = build(points)
    assert route_of(ps) == route
    flags = {1: (True, True), 2: (False, True), 3: (False, False)}[route]
    assert (ps.int64_safe, ps.float_exact) == flags
    a, b, c = np.concatenate([random_indices(bits, ps.n, 6000, 3), ps.inverse[triples]]).T
    got = orient2d(ps, a, b, c)
    expected = [
        oracles.orient_fraction(exact[i], exact[j], exact[k])
        for i, j, k in zip(a, b, c, strict=True)
    ]
    assert got.tolist() == expected
    assert {-1, 0, 1} <= set(expected[6000:])


# --------------------------------------------------------- Kettner's examples


def _grid_against(grid: list, q: tuple, r: tuple):
    """orient2d(p, q, r) for every grid point p: ours, the oracle's, naive float64's."""
    points = [*grid, q, r]
    ps, exact = build(points)
    n = len(grid)
    got = orient2d(ps, ps.inverse[np.arange(n)], ps.inverse[n], ps.inverse[n + 1])
    ints = scaled(exact)
    qi, ri = ints[ps.inverse[n]], ints[ps.inverse[n + 1]]
    expected = np.array([oracles.orient_fraction(ints[ps.inverse[k]], qi, ri) for k in range(n)])
    P = np.array(grid, dtype=np.float64)
    qx, qy, rx, ry = (float(v) for v in (*q, *r))
    naive = np.sign((qx - P[:, 0]) * (ry - P[:, 1]) - (qy - P[:, 1]) * (rx - P[:, 0]))
    return ps, got, expected, naive


def test_naive_float_fails_on_kettner_grid_where_we_do_not():
    """Kettner et al.'s 256 x 256 grid at (0.5, 0.5) against (12, 12), (24, 24).

    The float formula gets thousands of signs wrong; orient2d gets none (the
    normalised coordinates exceed 2**53: route 3).  Fractions on a sample.
    """
    grid, q, r = kettner_points(range(256), range(256))
    ps, got, expected, naive = _grid_against(grid, q, r)
    assert route_of(ps) == 3
    assert (got == expected).all()
    assert int((naive != expected).sum()) > 100, "naive float should fail on this grid"
    assert {-1, 0, 1} <= set(expected.tolist())
    exact = [oracles.exact_point(p) for p in (*grid[::997], q, r)]
    sample = [oracles.orient_fraction(p, exact[-2], exact[-1]) for p in exact[:-2]]
    assert sample == expected[::997].tolist()


def test_naive_float_fails_on_integer_kettner_grid_in_the_float_route():
    """The same experiment in integers below 2**53, where the Shewchuk filter decides:
    p = 2**48 + (i, j), q = (3 2**51 + 7, ...), r = (2**53 - 3, ...)."""
    base = 2**48
    grid = [(base + i, base + j) for i in range(128) for j in range(128)]
    q, r = (3 * 2**51 + 7,) * 2, (2**53 - 3,) * 2
    ps, got, expected, naive = _grid_against(grid, q, r)
    assert route_of(ps) == 2
    assert (got == expected).all()
    assert int((naive != expected).sum()) > 0, "naive float should fail on this grid"
    assert {-1, 0, 1} <= set(expected.tolist())


def test_naive_float_fails_near_y_equals_x_times_1_plus_2_pow_minus_50():
    """Points k (2**50, 2**50 + 1) +- a unit: float64 sees a line, orient2d sees turns."""
    rng = np.random.default_rng(50)
    k = rng.integers(1, 2**10, size=(2000, 2))
    unit = rng.integers(-1, 2, size=2000)
    points = [(0, 0)]
    for (k1, k2), du in zip(k.tolist(), unit.tolist(), strict=True):
        points += [(k1 * 2**50, k1 * (2**50 + 1)), (k2 * 2**50 + du, k2 * (2**50 + 1))]
    ps, exact = build(points)
    b = np.arange(1, ps.n - 1, 2)
    a = np.zeros_like(b)
    got = orient2d(ps, a, b, b + 1)
    expected = [oracles.orient_fraction(exact[0], exact[i], exact[i + 1]) for i in b]
    assert got.tolist() == expected
    F = np.array([[float(x), float(y)] for x, y in exact])
    naive = np.sign(F[b, 0] * F[b + 1, 1] - F[b, 1] * F[b + 1, 0]).astype(int)
    assert (naive != np.array(expected)).any()


# --------------------------------------------------------------- convex_quads


@settings(max_examples=EXAMPLES)
@given(point_sets(form="mixed"), routes, seeds)
def test_convex_quads_matches_oracle(points, route, seed):
    ps, exact = build(in_route(points, route))
    event(f"route {route_of(ps)}")
    ints = scaled(exact)
    quads = random_indices(seed, ps.n, 24, 4)
    quads[0] = np.arange(4) % ps.n  # consecutive input points: often convex in these families
    is_convex, ordered = convex_quads(ps, quads)
    assert is_convex.dtype == bool and ordered.shape == quads.shape
    rows = zip(quads.tolist(), is_convex.tolist(), ordered.tolist(), strict=True)
    for number, (row, convex, got) in enumerate(rows):
        pts = [(exact if number < FRACTION_ROWS else ints)[i] for i in row]
        order = oracles.convex_order(pts) if len(set(row)) == 4 else None
        assert convex == (order is not None)
        scalar = strict_convex_order_exact(tuple(pts))
        assert (scalar is None) == (order is None)
        if order is None:
            assert got == row
            continue
        expected = [row[i] for i in order]
        start = expected.index(min(expected))
        assert got == expected[start:] + expected[:start]
        cyclic = [row[i] for i in scalar]
        start = cyclic.index(min(cyclic))
        assert cyclic[start:] + cyclic[:start] == got


def test_convex_quads_on_cocircular_and_collinear_sets():
    """Every 4-subset of 32 cocircular lattice points is convex; of collinear, none."""
    circle = lattice_circle(1105)
    rng = np.random.default_rng(1105)
    for route in (1, 2, 3):
        ps, _ = build(in_route(circle, route))
        quads = np.array([rng.choice(32, 4, replace=False) for _ in range(2000)])
        is_convex, ordered = convex_quads(ps, quads)
        assert is_convex.all()
        assert (np.sort(ordered, axis=1) == np.sort(quads, axis=1)).all()
        assert (ordered[:, 0] == quads.min(axis=1)).all()
        # CCW on the circle = increasing angle, so the canonical rows are sorted cyclically
        assert (np.sort(ordered[:, 1:], axis=1) == ordered[:, 1:]).all()
        line, _ = build(in_route([(i, 3 * i + 1) for i in range(10)], route))
        flat = np.array([rng.choice(10, 4, replace=False) for _ in range(500)])
        assert not convex_quads(line, flat)[0].any()


def test_canonical_rotation_keeps_the_cycle():
    rng = np.random.default_rng(7)
    rows = np.array([rng.permutation(50)[:4] for _ in range(1000)])
    rotated = canonical_rotation(rows)
    assert (rotated[:, 0] == rows.min(axis=1)).all()
    for row, got in zip(rows.tolist(), rotated.tolist(), strict=True):
        k = row.index(min(row))
        assert got == row[k:] + row[:k]
    assert canonical_rotation(np.empty((0, 4), dtype=np.int64)).shape == (0, 4)


# ----------------------------------------------------------- locate_in_convex


@st.composite
def polygons_and_queries(draw):
    """A strictly convex CCW polygon (as points), query points and a route."""
    if draw(st.booleans()):
        circle = lattice_circle(draw(st.sampled_from([65, 325, 1105])))
        chosen = sorted(
            draw(st.lists(st.sampled_from(range(len(circle))), min_size=3, max_size=8, unique=True))
        )
        polygon = [circle[i] for i in chosen]
    else:
        ts = sorted(draw(st.lists(st.integers(-1000, 1000), min_size=3, max_size=8, unique=True)))
        polygon = [(t, t * t) for t in ts]  # on a parabola, by increasing t: CCW
    queries = draw(point_sets(form="mixed"))[:16]
    # boundary and near-boundary queries: vertices and edge points at t = 1/2, 1/3
    for p, q in zip(polygon, polygon[1:] + polygon[:1], strict=True):
        t = Fraction(1, draw(st.sampled_from([2, 3, 7])))
        queries.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
    queries += polygon[: draw(st.integers(0, 2))]
    queries.append(
        (
            sum(x for x, _ in polygon) / Fraction(len(polygon)),
            sum(y for _, y in polygon) / Fraction(len(polygon)),
        )
    )
    return polygon, queries, draw(routes)


@settings(max_examples=EXAMPLES)
@given(polygons_and_queries())
def test_locate_in_convex_matches_oracle(case):
    polygon, queries, route = case
    points = in_route([*polygon, *queries], route)
    ps, exact = build(points)
    event(f"route {route_of(ps)}")
    ints = scaled(exact)
    k = len(polygon)
    rows = ps.inverse[np.arange(k)][None, :]
    query = ps.inverse[np.arange(k, k + len(queries))]
    got = locate_in_convex(ps, rows, np.zeros(len(query), dtype=np.int64), query)
    vertices = [ints[i] for i in rows[0]]
    expected = [oracles.locate(vertices, ints[i]) for i in query]
    assert got.tolist() == expected
    assert [int(locate_in_convex_exact(vertices, ints[i])) for i in query] == expected
    fractions = [exact[i] for i in rows[0]]
    for i, location in list(zip(query, expected, strict=True))[-FRACTION_ROWS:]:
        assert oracles.locate(fractions, exact[i]) == location
        assert locate_in_convex_exact(fractions, exact[i]) == location


def test_locate_in_convex_many_polygons_at_once():
    """A batch of quads of a cocircular set against every point, all routes."""
    circle = lattice_circle(5525)  # 48 points
    grid = [(x, y) for x in range(-80, 81, 8) for y in range(-80, 81, 8)]
    rng = np.random.default_rng(5525)
    quads = np.sort(np.array([rng.choice(len(circle), 4, replace=False) for _ in range(20)]))
    for route in (1, 2, 3):
        ps, exact = build(in_route([*circle, *grid], route))
        assert route_of(ps) == route
        exact = scaled(exact)
        which = np.repeat(np.arange(len(quads)), ps.n)
        query = np.tile(np.arange(ps.n), len(quads))
        got = locate_in_convex(ps, quads, which, query)
        expected = [
            oracles.locate([exact[i] for i in quads[w]], exact[q])
            for w, q in zip(which, query, strict=True)
        ]
        assert got.tolist() == expected
        assert {-1, 0, 1} <= set(expected)


# ----------------------------------------------------------- segment_relation


@settings(max_examples=EXAMPLES)
@given(point_sets(form="mixed"), routes, seeds)
def test_segment_relation_matches_oracle(points, route, seed):
    ps, exact = build(in_route(points, route))
    event(f"route {route_of(ps)}")
    ints = scaled(exact)
    rows = random_indices(seed, ps.n, 40, 4)
    rng = np.random.default_rng(seed)
    share = rng.random(len(rows)) < 0.2  # shared endpoints
    rows[share, 2] = rows[share, 1]
    got = segment_relation(ps, *rows.T)
    expected = [oracles.segment_relation(*(ints[i] for i in row)) for row in rows.tolist()]
    assert got.tolist() == expected
    scalar = [int(segment_relation_exact(*(ints[i] for i in row))) for row in rows.tolist()]
    assert scalar == expected
    for row, relation in list(zip(rows.tolist(), expected, strict=True))[:FRACTION_ROWS]:
        assert oracles.segment_relation(*(exact[i] for i in row)) == relation
        assert segment_relation_exact(*(exact[i] for i in row)) == relation


def test_segment_relation_on_collinear_runs():
    """All pairs of segments on one line (and on a vertical line), all routes."""
    rng = np.random.default_rng(3)
    for line in ([(i, 2 * i + 5) for i in range(12)], [(7, i) for i in range(12)]):
        for route in (1, 2, 3):
            ps, exact = build(in_route(line, route))
            rows = rng.integers(0, 12, size=(3000, 4))
            got = segment_relation(ps, *rows.T)
            expected = [oracles.segment_relation(*(exact[i] for i in row)) for row in rows]
            assert got.tolist() == expected
            assert {Relation.DISJOINT, Relation.TOUCH, Relation.OVERLAP} <= set(expected)
            assert Relation.CROSS not in expected


def test_near_collinear_large_family_exhaustively():
    """All triples of points on or a unit off y = x (1 + 2**-50), at about 2**62."""
    points = [(0, 0)]
    for k in (1, 2, 3, 4093, 4096):
        points += [(k * 2**50 + dx, k * (2**50 + 1) + dy) for dx, dy in ((0, 0), (1, 0), (0, -1))]
    ps, exact = build(points)
    n = ps.n
    a, b, c = np.array([(i, j, k) for i in range(n) for j in range(n) for k in range(n)]).T
    got = orient2d(ps, a, b, c)
    expected = [
        oracles.orient_fraction(exact[i], exact[j], exact[k])
        for i, j, k in zip(a, b, c, strict=True)
    ]
    assert got.tolist() == expected


def test_coordinates_beyond_float_range():
    """Normalised integers above 2**1024 (float copy inf): every triple still exact."""
    points = [(1e-300, 0.0), (1e300, 1.0), (2.0, 3.0), (5e299, 0.5), (1e300, 1e-300), (0.0, 1e300)]
    ps, exact = build(points)
    assert np.isinf(ps.floats).any() and route_of(ps) == 3
    n = ps.n
    rows = np.array([(i, j, k) for i in range(n) for j in range(n) for k in range(n)])
    got = orient2d(ps, *rows.T)
    assert got.tolist() == [oracles.orient_fraction(*(exact[i] for i in row)) for row in rows]
    quads = np.array([(0, 1, 2, 3), (0, 1, 4, 5), (1, 2, 4, 5), (0, 2, 3, 5)])
    is_convex, _ = convex_quads(ps, quads)
    expected = [oracles.convex_order([exact[i] for i in q]) is not None for q in quads]
    assert is_convex.tolist() == expected
