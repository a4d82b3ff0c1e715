"""Exact validity of quads against an independent brute force in Fraction arithmetic."""

from __future__ import annotations

import itertools
import math
from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads.errors import InputError
from exactquads.geometry.kernel import Route
from exactquads.geometry.points import as_point_set
from exactquads.quads import cgal, validity
from exactquads.quads.validity import (
    PointIndex,
    classify_quads,
    empty_mask,
    is_valid_quad,
    valid_mask,
)
from exactquads.testing.strategies import (
    cocircular,
    collinear,
    grids,
    in_route,
    lattice_circle,
    point_sets,
    with_duplicates,
)

# ---------------------------------------------------------------- brute force


def exact(value) -> Fraction:
    """The exact value of any coordinate the strategies produce."""
    if isinstance(value, sympy.Basic):
        return Fraction(int(value.p), int(value.q))
    if isinstance(value, (float, Decimal)):
        return Fraction(value)
    if isinstance(value, str):
        return Fraction(value.replace(" ", ""))
    return Fraction(value)


def distinct_coordinates(points, ps) -> list[tuple[int, int]]:
    """Exact coordinates of the distinct points, read from the caller's input and
    multiplied by the common denominator (orientation signs do not change)."""
    P = [(exact(points[i][0]), exact(points[i][1])) for i in ps.original.tolist()]
    scale = math.lcm(*(v.denominator for p in P for v in p))
    return [(int(x * scale), int(y * scale)) for x, y in P]


def turn(a, b, c) -> int:
    det = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return (det > 0) - (det < 0)


def brute_convex_order(P, quad) -> tuple[int, ...] | None:
    """A counter-clockwise order of 4 points in strictly convex position, or None."""
    for order in itertools.permutations(quad):
        if all(
            turn(P[order[i]], P[order[(i + 1) % 4]], P[order[(i + 2) % 4]]) > 0 for i in range(4)
        ):
            return order
    return None


def brute_valid(P, quad, order=False) -> bool:
    order = brute_convex_order(P, quad) if order is False else order
    if order is None:
        return False
    for k in range(len(P)):
        if k in quad:
            continue
        if all(turn(P[order[i]], P[order[(i + 1) % 4]], P[k]) >= 0 for i in range(4)):
            return False  # k in the closed quad
    return True


def all_quads(n: int) -> np.ndarray:
    return np.array(list(itertools.combinations(range(n), 4)), dtype=np.int64).reshape(-1, 4)


small_sets = st.one_of(
    point_sets(form="mixed"),
    grids(max_side=4, form="int"),
    collinear(max_lines=3, max_per_line=4, form="fraction"),
    cocircular(form="int"),
    with_duplicates(grids(max_side=3, form="int")),
).map(lambda points: points[:9])


# ---------------------------------------------------------------- tests


@settings(max_examples=150)
@given(small_sets, st.sampled_from([1, 1, 2, 3]))
def test_classify_all_4_subsets_matches_brute_force(points, route):
    points = in_route(points, route)
    ps = as_point_set(points).distinct_view
    P = distinct_coordinates(points, ps)
    quads = all_quads(ps.n)
    convex, ordered, valid = classify_quads(ps, quads)
    for row, is_convex, is_valid, order in zip(quads, convex, valid, ordered, strict=True):
        quad = tuple(int(v) for v in row)
        expected_order = brute_convex_order(P, quad)
        assert is_convex == (expected_order is not None), quad
        assert is_valid == brute_valid(P, quad, expected_order), quad
        if is_convex:
            assert sorted(order.tolist()) == sorted(quad)
            assert order[0] == min(quad)
            assert all(
                turn(P[order[i]], P[order[(i + 1) % 4]], P[order[(i + 2) % 4]]) > 0
                for i in range(4)
            )
    # valid_mask on the ordered convex rows agrees, in every rotation
    rows = ordered[convex]
    assert valid_mask(ps, rows).tolist() == valid[convex].tolist()
    assert valid_mask(ps, np.roll(rows, 1, axis=1)).tolist() == valid[convex].tolist()


@pytest.mark.parametrize("shape", [(6, 6), (3, 11), (2, 9)])
def test_grid_quads_vs_brute_force(shape):
    """Grids: points on quad edges everywhere; sample many 4-subsets."""
    points = [(3 * i - 7, 2 * j + 5) for i in range(shape[0]) for j in range(shape[1])]
    ps = as_point_set(points).distinct_view
    P = distinct_coordinates(points, ps)
    rng = np.random.default_rng(sum(shape))
    near = rng.integers(0, ps.n, (3000, 1)) + rng.integers(-8, 9, (3000, 4))
    quads = np.unique(np.sort(np.clip(near, 0, ps.n - 1), axis=1), axis=0)
    quads = quads[(np.diff(quads, axis=1) > 0).all(axis=1)]
    convex, _, valid = classify_quads(ps, quads)
    assert convex.sum() > 50
    expected = [brute_valid(P, tuple(int(v) for v in q)) for q in quads[convex]]
    assert valid[convex].tolist() == expected
    assert 0 < sum(expected) < len(expected)  # both outcomes occur


def test_collinear_sets_have_no_valid_quads():
    line = [(k, 2 * k + 1) for k in range(8)]
    convex, _, valid = classify_quads(line, all_quads(8))
    assert not convex.any() and not valid.any()
    # one point off the line: every 4-subset has three collinear points
    convex, _, valid = classify_quads([*line, (0, 5)], all_quads(9))
    assert not convex.any()
    # two parallel lines: the valid quads are exactly the 'adjacent' trapezoids
    two = [(k, 0) for k in range(5)] + [(k, 1) for k in range(5)]
    ps = as_point_set(two)
    quads = all_quads(10)
    _, ordered, valid = classify_quads(ps, quads)
    P = distinct_coordinates(two, ps)
    assert valid.tolist() == [brute_valid(P, tuple(q)) for q in quads.tolist()]
    assert valid.sum() == 16  # one unit step on each line: 4 bottom x 4 top choices


def test_cocircular_lattice_points():
    """All lattice points on x^2 + y^2 = 25 * 13: convex position, each quad empty
    unless the centre is added, which then lies inside or on many quads."""
    circle = lattice_circle(325)
    ps = as_point_set(circle)
    quads = all_quads(ps.n)[:: max(1, len(all_quads(ps.n)) // 1500)]
    convex, _, valid = classify_quads(ps, quads)
    assert convex.all() and valid.all()
    with_centre = [*circle, (0, 0)]
    ps = as_point_set(with_centre)
    convex, _, valid = classify_quads(ps, quads)
    P = distinct_coordinates(with_centre, ps)
    assert valid.tolist() == [brute_valid(P, tuple(q)) for q in quads.tolist()]
    assert 0 < valid.sum() < len(quads)


def test_chunking_does_not_change_the_answer(monkeypatch):
    rng = np.random.default_rng(7)
    points = rng.integers(0, 60, (400, 2))
    ps = as_point_set(points).distinct_view
    lifted = np.column_stack([ps.floats, rng.random(ps.n)])
    quads = cgal.delaunay_tetrahedra(lifted)  # local 4-tuples, many valid
    convex, ordered, valid = classify_quads(ps, quads)
    monkeypatch.setattr(validity, "PAIRS_PER_CHUNK", 7)
    again = empty_mask(ps, ordered[convex])
    assert again.tolist() == valid[convex].tolist()
    assert 0 < valid.sum() < convex.sum()


def test_point_index_cells_cover_their_boxes():
    """Every point inside a quad's bounding box is among its candidate pairs."""
    rng = np.random.default_rng(3)
    points = np.concatenate([rng.integers(0, 5, (200, 2)), rng.integers(0, 10**6, (200, 2))])
    ps = as_point_set(points).distinct_view
    for per_row in (1.0, 7.0, None):
        index = PointIndex(ps, per_row=per_row)
        quads = rng.integers(0, ps.n, (300, 4))
        which, point = index.pairs(*index.quad_cells(np.ascontiguousarray(quads.T)))
        found = set(zip(which.tolist(), point.tolist(), strict=True))
        x, y = ps.ints[:, 0], ps.ints[:, 1]
        for q, row in enumerate(quads):
            inside = np.flatnonzero(
                (x >= x[row].min())
                & (x <= x[row].max())
                & (y >= y[row].min())
                & (y <= y[row].max())
            )
            assert {(q, int(k)) for k in inside} <= found


def _anchored(points, bits: int):
    """`points` plus two anchors 2**bits grid units to the left (as in_route)."""
    values = [(Fraction(x), Fraction(y)) for x, y in points]
    step = Fraction(1, math.lcm(*(v.denominator for p in values for v in p)))
    x0 = min(x for x, _ in values) - 2**bits * step
    y0 = min(y for _, y in values)
    return [*points, (x0, y0), (x0 + step, y0 - step)]


@settings(max_examples=60)
@given(small_sets, st.sampled_from([24, 28, 30]))
def test_small_and_int64_routes_match_brute_force(points, bits):
    # coordinates below 2**26 take the float64 edge tests (2 * 2**52 = 2**53),
    # below 2**31 the int64 ones (2 * 2**62 = 2**63)
    points = _anchored(points, bits)
    ps = as_point_set(points).distinct_view
    route = validity._Edges(ps, PointIndex(ps), np.zeros((4, 1), dtype=np.int64)).route
    top = int(ps.ints.max())
    if top < 2**31:  # (spans of more than 2**50 units leave both routes)
        assert route is (Route.FLOAT64 if top < 2**26 else Route.INT64)
    P = distinct_coordinates(points, ps)
    quads = all_quads(ps.n)
    convex, ordered, valid = classify_quads(ps, quads)
    for q, ok in zip(quads.tolist(), valid.tolist(), strict=True):
        assert ok == brute_valid(P, tuple(q))


@pytest.mark.parametrize("top", [2**26 - 1, 2**30 - 1, 2**40])
def test_near_degenerate_quads_at_the_route_limits(top):
    # nearly collinear points spanning [0, top]: products near the routes' bounds
    rng = np.random.default_rng(top % 1000)
    t = rng.integers(0, 2**20, 14)
    points = [(0, 0), (top, top), (0, top), (top, 0)]
    points += [
        (int(top * k // 2**20), int(top * k // 2**20) + int(d))
        for k, d in zip(t.tolist(), rng.integers(-2, 3, 14).tolist(), strict=True)
    ]
    points = [(x, min(max(y, 0), top)) for x, y in points]
    ps = as_point_set(points).distinct_view
    assert int(ps.ints.max()) == top
    P = distinct_coordinates(points, ps)
    quads = all_quads(ps.n)
    _, _, valid = classify_quads(ps, quads)
    for q, ok in zip(quads.tolist(), valid.tolist(), strict=True):
        assert ok == brute_valid(P, tuple(q))


def test_is_valid_quad_any_order():
    square = [(0, 0), (2, 0), (2, 2), (0, 2), (1, 1), (4, 1)]
    assert not is_valid_quad(square, [2, 0, 3, 1])  # (1, 1) inside
    assert is_valid_quad(square, [1, 5, 2, 4])
    assert not is_valid_quad(square, [0, 1, 2, 2])  # repeated index


def test_bad_input_names_the_row():
    ps = as_point_set([(0, 0), (2, 0), (2, 2), (0, 2), (1, 5)])
    with pytest.raises(InputError, match="quad 1 .* counter-clockwise"):
        valid_mask(ps, [[0, 1, 2, 3], [0, 3, 2, 1]])  # second row clockwise
    with pytest.raises(InputError, match="quad 0, position 2: index 9"):
        valid_mask(ps, [[0, 1, 9, 3]])
    with pytest.raises(InputError, match="shape"):
        valid_mask(ps, [[0, 1, 2]])
    with pytest.raises(InputError, match="integer"):
        valid_mask(ps, [[0.0, 1.0, 2.0, 3.0]])
    assert valid_mask(ps, np.zeros((0, 4), dtype=np.int64)).shape == (0,)
