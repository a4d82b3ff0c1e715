"""The geometry layer's hull against an O(n**3) Fraction oracle and the
certificate's independent hull (monotone chain in Python ints)."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads import certificate
from exactquads.geometry.hull import hull, hull_boundary_count
from exactquads.geometry.points import as_point_set
from exactquads.testing.strategies import in_route, point_sets
from tests import oracles


def turn(p, q, r) -> int:
    det = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    return (det > 0) - (det < 0)


def brute_hull(points: list[tuple[Fraction, Fraction]]) -> tuple[set[int], set[int]]:
    """(vertices, boundary) by definition: p is on the boundary iff some line
    through p and another point has every point on one closed side; a
    boundary point is a vertex iff it is strictly inside no segment of two
    other points."""
    n = len(points)
    boundary = set()
    for i, p in enumerate(points):
        for j, q in enumerate(points):
            if i != j:
                turns = {turn(p, q, r) for r in points}
                if 1 not in turns or -1 not in turns:
                    boundary.add(i)
                    break
    if n <= 2:
        return set(range(n)), set(range(n))

    def between(p, q, r) -> bool:  # p strictly inside segment qr
        return turn(q, r, p) == 0 and min(q, r) < p < max(q, r)

    vertices = {
        i
        for i in boundary
        if not any(
            between(points[i], points[j], points[k])
            for j in range(n)
            for k in range(n)
            if len({i, j, k}) == 3
        )
    }
    return vertices, boundary


def check(points) -> None:
    ps = as_point_set(points)
    exact = [oracles.exact_point(points[int(i)]) for i in ps.original]
    vertices, boundary = hull(ps)
    assert (set(vertices.tolist()), set(boundary.tolist())) == brute_hull(exact)
    assert len(set(boundary.tolist())) == len(boundary)
    expected = certificate.hull(ps)
    assert vertices.tolist() == expected[0].tolist()
    assert boundary.tolist() == expected[1].tolist()
    assert hull_boundary_count(ps) == len(boundary)


@settings(max_examples=300, deadline=None)
@given(point_sets(min_size=1, max_size=24, form="mixed"), st.sampled_from([1, 2, 3]))
def test_hull_matches_brute_force(points, route):
    check(in_route(points[:24], route))


@pytest.mark.parametrize(
    "points",
    [
        [(0, 0)],
        [(0, 0), (5, 5)],
        [(0, 0), (0, 0), (1, 1)],  # duplicates merge
        [(k, 2 * k) for k in range(7)],  # collinear
        [(0, 0), (0, 3), (0, 1)],  # vertical
        [(x, y) for x in range(5) for y in range(4)],  # grid: many points on edges
        [(0, 0), (4, 0), (4, 4), (0, 4), (2, 4), (4, 2), (2, 2)],
        [(x, x * x) for x in range(-6, 7)],  # convex position
        [(2**70 + x, 3 * y) for x in range(3) for y in range(3)],  # Python ints
        # beyond the float64 range: the filter sees inf and leaves all to Python ints
        [(0, 0), (10**400, 0), (0, 10**400), (10**399, 10**399), (5 * 10**399, 5 * 10**399)],
        [(0, 0), (10**400, 1), (10**400 + 1, 10**400), (1, 10**400 - 1), (2, 3)],
    ],
)
def test_hull_special_sets(points):
    check(points)


def test_hull_large_sets_match_the_certificate():
    rng = np.random.default_rng(5)
    for points in (
        rng.integers(0, 50, (20_000, 2)),  # dense grid: long edges with many points
        rng.normal(size=(20_000, 2)),
        np.column_stack([np.cos(t := rng.random(3000) * 7), np.sin(t)]),  # near-circle
    ):
        ps = as_point_set(points)
        vertices, boundary = hull(ps)
        expected = certificate.hull(ps)
        assert vertices.tolist() == expected[0].tolist()
        assert boundary.tolist() == expected[1].tolist()


def test_a_point_sets_hull_is_computed_once_on_the_tiled_path(monkeypatch):
    from exactquads import quadrangulate
    from exactquads.geometry import hull as hull_module

    calls = []
    original = hull_module._hull
    monkeypatch.setattr(hull_module, "_hull", lambda ps: calls.append(ps) or original(ps))
    xy = np.random.default_rng(3).integers(0, 10**6, size=(400, 2))
    result = quadrangulate(xy, iterations=3, seed=1, tile_size=100)
    assert result.stats["tiles"] == 4 and len(calls) == 1
    vertices, boundary = hull_module.hull(result.points)
    assert len(calls) == 1 and result.h == len(boundary)
    with pytest.raises(ValueError):
        vertices[0] = 1  # shared, so read-only
