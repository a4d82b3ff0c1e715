"""Tests of exactquads.quads.metrics against hand values, sympy, scipy's LP and Welzl."""

from __future__ import annotations

import math
import random
from fractions import Fraction

import numpy as np
import pytest
import sympy
from scipy.optimize import linprog

from exactquads.errors import InputError
from exactquads.quads.metrics import (
    enclosing_radius,
    full_quad_count,
    inscribed_radius,
    quad_count_bound,
    quad_metrics,
    rate,
)

SQUARE = [(0, 0), (1, 0), (1, 1), (0, 1)]


def random_convex_quads(count: int, seed: int, span: int = 1000) -> list[list[tuple[int, int]]]:
    """Random strictly convex CCW quads, ordered by angle about the centroid (oracle code)."""
    rng = random.Random(seed)
    quads = []
    while len(quads) < count:
        pts = [(rng.randrange(span), rng.randrange(span)) for _ in range(4)]
        cx = sum(p[0] for p in pts) / 4
        cy = sum(p[1] for p in pts) / 4
        pts.sort(key=lambda p: math.atan2(p[1] - cy, p[0] - cx))

        def turn(a, b, c):
            return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

        if all(turn(pts[i], pts[(i + 1) % 4], pts[(i + 2) % 4]) > 0 for i in range(4)):
            quads.append(pts)
    return quads


def flat(quads):
    """Distinct points in first-seen order (as as_point_set numbers them) and quad rows."""
    index: dict[tuple[int, int], int] = {}
    rows = [[index.setdefault(p, len(index)) for p in q] for q in quads]
    return list(index), np.array(rows)


# ------------------------------------------------------------------ hand values


def test_square():
    m = quad_metrics(SQUARE, [[0, 1, 2, 3]])
    assert m.f[0] == pytest.approx(1.0, abs=1e-12)
    assert m.max_angle[0] == pytest.approx(90.0) and m.min_angle[0] == pytest.approx(90.0)
    assert m.edge_ratio[0] == pytest.approx(1.0)
    assert m.inradius[0] == pytest.approx(0.5) and m.circumradius[0] == pytest.approx(
        math.sqrt(0.5)
    )
    assert m.summary() == "1 quads: alpha 90, beta 90, e 1, f 1"
    summary = m.to_json()
    assert summary == pytest.approx(
        {"count": 1, "alpha": 90.0, "beta": 90.0, "e": 1.0, "f": 1.0, "e_distances": math.sqrt(2)}
    )


@pytest.mark.parametrize("a,b", [(2, 1), (5, 3), (100, 1)])
def test_rectangle(a, b):
    m = quad_metrics([(0, 0), (a, 0), (a, b), (0, b)], [[0, 1, 2, 3]])
    assert m.inradius[0] == pytest.approx(b / 2)
    assert m.circumradius[0] == pytest.approx(math.hypot(a, b) / 2)
    assert m.f[0] == pytest.approx(math.sqrt(2) * b / math.hypot(a, b))
    assert m.f[0] < 1
    assert m.edge_ratio[0] == pytest.approx(a / b)
    assert m.distance_ratio[0] == pytest.approx(math.hypot(a, b) / b)
    assert m.max_angle[0] == pytest.approx(90.0) and m.min_angle[0] == pytest.approx(90.0)


@pytest.mark.parametrize("a,b", [(3, 1), (2, 5)])
def test_rhombus(a, b):
    # vertices (a,0), (0,b), (-a,0), (0,-b): inradius ab/side, circumradius max(a, b)
    m = quad_metrics([(a, 0), (0, b), (-a, 0), (0, -b)], [[0, 1, 2, 3]])
    side = math.hypot(a, b)
    assert m.inradius[0] == pytest.approx(a * b / side)
    assert m.circumradius[0] == pytest.approx(max(a, b))
    assert m.edge_ratio[0] == pytest.approx(1.0)
    assert m.max_angle[0] == pytest.approx(2 * math.degrees(math.atan(max(a, b) / min(a, b))))
    assert m.min_angle[0] == pytest.approx(2 * math.degrees(math.atan(min(a, b) / max(a, b))))


def test_trapezoid_against_sympy():
    corners = [(0, 0), (4, 0), (3, 2), (1, 2)]
    P = [sympy.Point(*c) for c in corners]
    # Enclosing circle: the bottom diameter misses (3, 2), so it is the circle
    # through (0,0), (4,0), (1,2) -- which contains (3, 2) by symmetry.
    R = sympy.Triangle(P[0], P[1], P[3]).circumradius
    assert (
        sympy.Circle(P[0], P[1], P[3]).encloses_point(P[2])
        or sympy.Circle(P[0], P[1], P[3]).center.distance(P[2]) == R
    )
    # Inscribed circle: height 2 caps r at 1; centre (2, 1) is 3/sqrt(5) > 1 from the legs.
    leg = sympy.Line(P[1], P[2])
    assert leg.distance(sympy.Point(2, 1)) > 1
    r = 1
    angles = [sympy.pi - sympy.atan(2), sympy.atan(2)]  # 116.57 and 63.43 degrees
    m = quad_metrics(corners, [[0, 1, 2, 3]])
    assert m.circumradius[0] == pytest.approx(float(R))
    assert m.inradius[0] == pytest.approx(r)
    assert m.f[0] == pytest.approx(float(sympy.sqrt(2) * r / R))
    assert m.max_angle[0] == pytest.approx(float(sympy.deg(angles[0])))
    assert m.min_angle[0] == pytest.approx(float(sympy.deg(angles[1])))
    assert m.edge_ratio[0] == pytest.approx(2.0)  # edges 4, sqrt 5, 2, sqrt 5


def test_inscribed_circle_tangent_to_three_sides_only():
    # A kite-like quad whose largest circle touches 3 sides: compare with a sympy
    # incircle of the triangle formed by those 3 edge lines.
    corners = [(0, 0), (10, 0), (10, 1), (0, 3)]
    lines = [
        sympy.Line(sympy.Point(*corners[i]), sympy.Point(*corners[(i + 1) % 4])) for i in range(4)
    ]
    r_lp = _chebyshev(corners)
    candidates = []
    for omit in range(4):
        three = [lines[i] for i in range(4) if i != omit]
        vertices = [
            three[0].intersection(three[1]),
            three[1].intersection(three[2]),
            three[0].intersection(three[2]),
        ]
        if all(vertices):
            triangle = sympy.Triangle(vertices[0][0], vertices[1][0], vertices[2][0])
            if isinstance(triangle, sympy.Triangle):
                centre = triangle.incenter
                inside = all(
                    lines[i].distance(centre) >= triangle.inradius - 1e-12 for i in range(4)
                )
                if inside:
                    candidates.append(float(triangle.inradius))
    m = quad_metrics(corners, [[0, 1, 2, 3]])
    assert m.inradius[0] == pytest.approx(r_lp, rel=1e-7)
    assert max(candidates) == pytest.approx(m.inradius[0])


# ------------------------------------------------------------------ oracles


def _chebyshev(corners) -> float:
    """Largest inscribed circle radius by scipy's LP (HiGHS): the oracle."""
    A, b = [], []
    for i in range(4):
        (x0, y0), (x1, y1) = corners[i], corners[(i + 1) % 4]
        nx, ny = y1 - y0, -(x1 - x0)
        norm = math.hypot(nx, ny)
        A.append([nx / norm, ny / norm, 1.0])
        b.append((nx * x0 + ny * y0) / norm)
    result = linprog([0, 0, -1], A_ub=A, b_ub=b, bounds=[(None, None)] * 2 + [(0, None)])
    assert result.status == 0
    return -result.fun


def _welzl_radius_squared(points) -> Fraction:
    """Exact smallest enclosing circle (Welzl, Fractions): returns R^2."""

    def circle(boundary):
        if not boundary:
            return (Fraction(0), Fraction(0)), Fraction(-1)
        if len(boundary) == 1:
            return boundary[0], Fraction(0)
        if len(boundary) == 2:
            (ax, ay), (bx, by) = boundary
            c = ((ax + bx) / 2, (ay + by) / 2)
            return c, (ax - c[0]) ** 2 + (ay - c[1]) ** 2
        (ax, ay), (bx, by), (cx, cy) = boundary
        d = 2 * ((bx - ax) * (cy - ay) - (by - ay) * (cx - ax))
        bb = (bx - ax) ** 2 + (by - ay) ** 2
        cc = (cx - ax) ** 2 + (cy - ay) ** 2
        ux = ((cy - ay) * bb - (by - ay) * cc) / d
        uy = ((bx - ax) * cc - (cx - ax) * bb) / d
        return (ax + ux, ay + uy), ux * ux + uy * uy

    def inside(c, r2, p):
        return r2 >= 0 and (p[0] - c[0]) ** 2 + (p[1] - c[1]) ** 2 <= r2

    def welzl(P, boundary):
        if not P or len(boundary) == 3:
            return circle(boundary)
        p, rest = P[0], P[1:]
        c, r2 = welzl(rest, boundary)
        if inside(c, r2, p):
            return c, r2
        return welzl(rest, boundary + [p])

    pts = [(Fraction(x), Fraction(y)) for x, y in points]
    return welzl(pts, [])[1]


def test_inscribed_matches_linprog():
    quads = random_convex_quads(150, seed=1)
    points, rows = flat(quads)
    ours = inscribed_radius(points, rows)
    expected = np.array([_chebyshev(q) for q in quads])
    np.testing.assert_allclose(ours, expected, rtol=1e-6, atol=1e-9)


def test_enclosing_matches_welzl():
    quads = random_convex_quads(200, seed=2, span=50)
    points, rows = flat(quads)
    ours = enclosing_radius(points, rows)
    rng = random.Random(3)
    expected = []
    for q in quads:
        q = list(q)
        rng.shuffle(q)
        expected.append(math.sqrt(_welzl_radius_squared(q)))
    np.testing.assert_allclose(ours, expected, rtol=1e-12)


def test_f_in_unit_interval_and_below_one_for_non_squares():
    quads = random_convex_quads(300, seed=4, span=30)
    points, rows = flat(quads)
    m = quad_metrics(points, rows)
    assert ((m.f > 0) & (m.f <= 1 + 1e-12)).all()
    assert (m.max_angle >= 90 - 1e-9).all() and (m.min_angle <= 90 + 1e-9).all()
    squares = np.array([_is_square(q) for q in quads])
    assert (m.f[~squares] < 1 - 1e-9).all()


def _is_square(q) -> bool:
    sides = {
        (q[i][0] - q[(i + 1) % 4][0]) ** 2 + (q[i][1] - q[(i + 1) % 4][1]) ** 2 for i in range(4)
    }
    diagonals = {
        (q[0][0] - q[2][0]) ** 2 + (q[0][1] - q[2][1]) ** 2,
        (q[1][0] - q[3][0]) ** 2 + (q[1][1] - q[3][1]) ** 2,
    }
    return len(sides) == 1 and len(diagonals) == 1


def test_tilted_square_has_f_one():
    m = quad_metrics([(0, 0), (3, 1), (2, 4), (-1, 3)], [[0, 1, 2, 3]])
    assert m.f[0] == pytest.approx(1.0, abs=1e-12)


# ------------------------------------------------------------------ invariance


def _fields(m):
    return np.stack([m.max_angle, m.min_angle, m.edge_ratio, m.f])


def test_invariance_exact_rotation_translation_scaling():
    quads = random_convex_quads(100, seed=5)
    points, rows = flat(quads)
    base = quad_metrics(points, rows)
    rotated = [(-y + 7, x - 11) for x, y in points]  # 90 degrees, translated
    scaled = [(Fraction(x, 3) + Fraction(10**6), Fraction(y, 3)) for x, y in points]
    huge = [(x * 10**30 + 10**40, y * 10**30) for x, y in points]
    for other in (rotated, scaled, huge):
        np.testing.assert_allclose(_fields(quad_metrics(other, rows)), _fields(base), rtol=1e-9)
    tiny = quad_metrics([(Fraction(x, 10**30), Fraction(y, 10**30)) for x, y in points], rows)
    np.testing.assert_allclose(tiny.inradius * 10**30, base.inradius, rtol=1e-9)
    np.testing.assert_allclose(_fields(tiny), _fields(base), rtol=1e-9)


def test_invariance_float_rotation():
    quads = random_convex_quads(100, seed=6)
    points, rows = flat(quads)
    base = quad_metrics(points, rows)
    t = 0.7
    c, s = math.cos(t), math.sin(t)
    rotated = np.array([(c * x - s * y, s * x + c * y) for x, y in points])
    m = quad_metrics(rotated, rows)
    np.testing.assert_allclose(_fields(m), _fields(base), rtol=1e-7)
    np.testing.assert_allclose(m.inradius, base.inradius, rtol=1e-7)


def test_summary_aggregates():
    quads = random_convex_quads(51, seed=7)
    points, rows = flat(quads)
    m = quad_metrics(points, rows)
    s = m.to_json()
    assert m.summary().startswith("51 quads: alpha ")
    assert s["count"] == 51
    assert s["alpha"] == pytest.approx(sum(m.max_angle) / 51)
    assert s["beta"] == pytest.approx(sum(m.min_angle) / 51)
    assert s["e"] == sorted(m.edge_ratio)[25]
    assert s["f"] == pytest.approx(sum(m.f) / 51)
    assert s["e_distances"] == sorted(m.distance_ratio)[25]
    assert (m.distance_ratio >= m.edge_ratio - 1e-12).all()
    empty = quad_metrics(points, np.zeros((0, 4), dtype=int))
    assert empty.summary() == "0 quads measured"
    assert empty.to_json()["count"] == 0 and empty.to_json()["f"] is None


def test_rate_and_q():
    assert full_quad_count(10, 4) == 7
    assert full_quad_count(10, 5) == 6.5
    assert full_quad_count(10, 10, collinear=True) is None
    assert rate(7, 10, 4) == 100.0
    assert rate(0, 10, 10, collinear=True) is None
    assert rate(1, 4, 4) == 100.0


def _max_disjoint_quads(points) -> tuple[int, int, bool]:
    """Brute force over every valid quad: the largest set with disjoint interiors, n, h."""
    import networkx as nx

    from exactquads.certificate import hull
    from exactquads.geometry.points import as_point_set
    from exactquads.quads.allquads import all_valid_quads
    from exactquads.quads.graph import intersection_graph

    ps = as_point_set(points)
    quads = all_valid_quads(ps)
    graph = intersection_graph(ps, quads)
    overlaps = nx.Graph(graph.pairs().tolist())
    overlaps.add_nodes_from(range(len(quads)))
    complement = nx.complement(overlaps)
    best = max((len(c) for c in nx.find_cliques(complement)), default=0)
    vertices, boundary = hull(ps)
    return best, len(boundary), len(vertices) < 3


@pytest.mark.parametrize("seed", range(12))
def test_counting_bound_holds_against_brute_force(seed):
    rng = random.Random(seed)
    side = rng.choice([3, 4, 6, 1000])
    points = [(rng.randrange(side), rng.randrange(side)) for _ in range(rng.randint(4, 9))]
    best, h, collinear = _max_disjoint_quads(points)
    n = len(set(points))
    assert best <= quad_count_bound(n, h, collinear=collinear)
    if not collinear:
        assert quad_count_bound(n, h) == math.floor(full_quad_count(n, h))


def test_counting_bound_is_reached_on_a_grid_and_zero_when_collinear():
    grid = [(x, y) for x in range(4) for y in range(4)]
    best, h, _ = _max_disjoint_quads(grid)
    assert best == quad_count_bound(16, h) == 9
    assert quad_count_bound(5, 5, collinear=True) == 0 and quad_count_bound(2, 2) == 0


def test_indices_are_the_callers_rows_with_duplicates():
    square = [(0, 0), (0, 0), (2, 0), (2, 2), (0, 2)]  # row 1 repeats row 0
    caller = quad_metrics(square, [[1, 2, 3, 4]])
    distinct = quad_metrics([(0, 0), (2, 0), (2, 2), (0, 2)], [[0, 1, 2, 3]])
    assert caller.to_json() == distinct.to_json()
    assert caller.max_angle[0] == pytest.approx(90.0) and caller.f[0] == pytest.approx(1.0)
    with pytest.raises(InputError, match="row 0 names one point twice"):
        quad_metrics(square, [[0, 1, 2, 3]])
