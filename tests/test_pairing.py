"""Tests of exactquads.pairing against Fraction brute force and the exact MIS."""

from __future__ import annotations

import itertools
import json
from fractions import Fraction

import numpy as np
import pytest

from exactquads.errors import InputError
from exactquads.pairing import conflict_cliques, pair_triangles
from exactquads.paper import pointsets

SMALL = {
    "Random": lambda: pointsets.random_uniform(60, seed=4),
    "Blocks": lambda: pointsets.blocks(50, seed=1),
    "Graph": lambda: pointsets.graph(50, seed=2),
    "Extreme": lambda: pointsets.extreme(40),
    "DoubleCircle": lambda: pointsets.double_circle(24),
    "Cross": lambda: pointsets.cross(40, seed=3),
    "grid": lambda: pointsets.grid(36),
    "few_lines": lambda: pointsets.few_lines(30, seed=1),
    "cocircular": lambda: pointsets.cocircular(30, seed=2),
    "duplicated": lambda: pointsets.duplicated(50, seed=5),
    "huge": lambda: pointsets.huge(40, seed=6),
    "tiny": lambda: pointsets.tiny(40, seed=7),
    "thirds": lambda: pointsets.thirds(40, seed=8),
}


def _exact_points(points) -> list[tuple[Fraction, Fraction]]:
    rows = points.tolist() if isinstance(points, np.ndarray) else points
    return [(Fraction(x), Fraction(y)) for x, y in rows]


def _turn(a, b, c):
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def _check_partial_quadrangulation(points, quads) -> None:
    """Fraction brute force: strictly convex CCW, empty closed quads, disjoint interiors."""
    P = _exact_points(points)
    distinct = set(P)
    polygons = []
    for row in quads.tolist():
        v = [P[i] for i in row]
        assert row[0] == min(row)  # canonical rotation
        assert all(_turn(v[i], v[(i + 1) % 4], v[(i + 2) % 4]) > 0 for i in range(4))
        for c in distinct - set(v):
            assert min(_turn(v[i], v[(i + 1) % 4], c) for i in range(4)) < 0, "point in quad"
        polygons.append(v)
    for A, B in itertools.combinations(polygons, 2):
        assert any(
            all(_turn(X[k], X[(k + 1) % 4], c) <= 0 for c in Y)
            for X, Y in ((A, B), (B, A))
            for k in range(4)
        ), "overlapping quads"


def _hull_boundary_brute(points) -> int:
    P = sorted(set(_exact_points(points)))
    count = 0
    for c in P:
        # c is on the hull boundary iff some line through c has every point weakly on one side
        on = False
        for d in P:
            if d != c and (
                all(_turn(c, d, e) >= 0 for e in P) or all(_turn(c, d, e) <= 0 for e in P)
            ):
                on = True
                break
        count += on
    return count


@pytest.mark.parametrize("name", sorted(SMALL))
def test_matching_equals_exact_and_is_valid(name):
    points = SMALL[name]()
    matching = pair_triangles(points)
    optimum = pair_triangles(points, mis="exact")
    assert optimum.stats["mis_status"] == "optimal" and matching.stats["mis_status"] == "optimal"
    assert len(matching.quads) == len(optimum.quads)
    assert len(matching.quads) > 0 or name == "few_lines"
    _check_partial_quadrangulation(points, matching.quads)
    _check_partial_quadrangulation(points, optimum.quads)
    report = matching.certificate()
    assert report.valid and report.quads == len(matching.quads)
    assert matching.h == _hull_boundary_brute(points) == report.h
    for result in (matching, optimum):  # certified, with a proven bound it reaches
        assert result.certified and result.status == "optimal"
        assert result.bound == len(matching.quads) == result.stats["mis_bound"]
        floor_q = (2 * result.n - result.h - 2) // 2  # floor(n - h/2 - 1), by hand
        assert result.bound_scope == ("points" if result.bound == floor_q else "candidates")
    assert matching.q == matching.n - matching.h / 2 - 1
    assert matching.rate == pytest.approx(100 * len(matching.quads) / matching.q)


def test_rows_sorted_and_deterministic():
    points = pointsets.random_uniform(200, seed=9)
    first = pair_triangles(points)  # seed None: drawn, reported, and it reproduces the run
    again = pair_triangles(points, seed=first.seed)
    assert np.array_equal(first.quads, again.quads) and first.stats.seed == first.seed
    assert np.array_equal(first.quads, first.quads[np.lexsort(first.quads.T[::-1])])
    a, b = pair_triangles(points, seed=3), pair_triangles(points, seed=3)
    assert np.array_equal(a.quads, b.quads) and len(a.quads) == len(first.quads)
    e1, e2 = (
        pair_triangles(points, mis="exact", seed=4),
        pair_triangles(points, mis="exact", seed=4),
    )
    assert np.array_equal(e1.quads, e2.quads)


def test_caller_indices_with_duplicates_and_permutation():
    base = pointsets.random_uniform(60, seed=1)
    rng = np.random.default_rng(0)
    points = np.concatenate([base, base[:10]])[rng.permutation(70)]
    result = pair_triangles(points)
    assert result.n == 60 and len(result.points.merged) == 10
    plain = pair_triangles(base)
    as_coordinates = {frozenset(map(tuple, points[row].tolist())) for row in result.quads}
    expected = {frozenset(map(tuple, base[row].tolist())) for row in plain.quads}
    assert len(as_coordinates) == len(expected)
    _check_partial_quadrangulation(points, result.quads)


def test_small_set_against_exhaustive_pairing():
    # 4 points of a square with a centre: DT has 4 triangles; pairs around the
    # centre are triangles (centre on the diagonal), so no convex union exists.
    square = [(0, 0), (2, 0), (2, 2), (0, 2), (1, 1)]
    assert len(pair_triangles(square).quads) == 0
    # a convex pentagon: 3 triangles, 2 convex pairs that share the middle one: 1 quad
    pentagon = [(0, 0), (4, 0), (5, 3), (2, 5), (-1, 3)]
    r = pair_triangles(pentagon)
    assert len(r.quads) == 1 and r.h == 5 and r.q == 1.5
    # convex position: n - 2 triangles, and all n - 3 adjacent pairs are valid quads
    for n in (6, 7, 8, 9, 10):
        r = pair_triangles(pointsets.cocircular(n, seed=n))
        assert r.stats["triangles"] == n - 2 and r.stats["valid_quads"] == n - 3
        assert (n - 2) // 3 <= len(r.quads) <= (n - 2) // 2


def test_collinear_and_tiny_inputs():
    line = [(k, 2 * k) for k in range(6)]
    r = pair_triangles(line)
    assert len(r.quads) == 0 and r.q is None and r.rate is None and r.h == 6
    assert r.to_json()["rate"] is None
    with pytest.raises(InputError, match="at least 4 distinct points"):  # as quadrangulate
        pair_triangles([(0, 0), (1, 0), (0, 1)])


def test_conflict_cliques_cover_shared_triangles():
    pairs = np.array([[0, 1], [1, 2], [1, 3], [3, 4]])
    cliques = [sorted(c.tolist()) for c in conflict_cliques(pairs, 5)]
    assert sorted(cliques) == [[0, 1, 2], [2, 3]]


def test_to_json_and_bad_method():
    r = pair_triangles(pointsets.double_circle(20))
    data = json.loads(json.dumps(r.to_json()))
    assert data["quads"] == len(r.quads) and data["h"] == 10 and data["mis"] == "matching"
    assert data["method"] == "pairing"
    assert set(data["timings"]) >= {"candidates", "matching"}
    with pytest.raises(InputError, match="matching, exact"):
        pair_triangles([(0, 0), (1, 0), (0, 1), (1, 1)], mis="blossom")
