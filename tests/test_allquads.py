"""exactquads.quads.allquads against an independent brute force over all 4-subsets (Fractions)."""

from __future__ import annotations

import itertools
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import convex_order, exact_point, locate, orient_fraction

from exactquads.errors import InputError
from exactquads.geometry.points import as_point_set
from exactquads.paper import pointsets
from exactquads.quads import allquads
from exactquads.quads.allquads import all_valid_quads, empty_faces, empty_triangles
from exactquads.testing.strategies import in_route, point_sets


def _brute_quads(ps) -> set[tuple[int, ...]]:
    P = [exact_point(ps.to_exact(k)) for k in range(ps.n)]
    found = set()
    for quad in itertools.combinations(range(ps.n), 4):
        order = convex_order([P[i] for i in quad])
        if order is None:
            continue
        polygon = [P[quad[i]] for i in order]
        if all(locate(polygon, P[k]) < 0 for k in range(ps.n) if k not in quad):
            found.add(quad)
    return found


def _brute_triangles(ps) -> set[tuple[int, ...]]:
    P = [exact_point(ps.to_exact(k)) for k in range(ps.n)]
    found = set()
    for a, b, c in itertools.combinations(range(ps.n), 3):
        turn = orient_fraction(P[a], P[b], P[c])
        if turn == 0:
            continue
        t = (a, b, c) if turn > 0 else (a, c, b)
        if not any(
            all(orient_fraction(P[t[i]], P[t[(i + 1) % 3]], P[k]) >= 0 for i in range(3))
            for k in range(ps.n)
            if k not in t
        ):
            found.add((a, b, c))
    return found


def _check(points) -> None:
    ps = as_point_set(points).distinct_view
    quads = all_valid_quads(ps)
    assert quads.shape[1] == 4 and len({tuple(r) for r in quads.tolist()}) == len(quads)
    assert {tuple(sorted(r)) for r in quads.tolist()} == _brute_quads(ps)
    for row in quads.tolist():  # counter-clockwise, smallest index first
        P = [exact_point(ps.to_exact(k)) for k in row]
        assert row[0] == min(row)
        assert all(orient_fraction(P[i], P[(i + 1) % 4], P[(i + 2) % 4]) > 0 for i in range(4))
    triangles = empty_triangles(ps)
    assert {tuple(sorted(r)) for r in triangles.tolist()} == _brute_triangles(ps)


@settings(max_examples=40, deadline=None)
@given(point_sets(form="mixed").filter(lambda p: 4 <= len({tuple(map(str, q)) for q in p}) <= 14))
def test_matches_brute_force_on_adversarial_sets(points):
    _check(points)


@settings(max_examples=12, deadline=None)
@given(st.integers(1, 3), point_sets(form="mixed").filter(lambda p: 4 <= len(p) <= 10))
def test_matches_brute_force_in_every_arithmetic_route(route, points):
    _check(in_route(points, route))


@pytest.mark.parametrize(
    "points",
    [
        pointsets.grid(25),
        pointsets.cocircular(12),
        pointsets.few_lines(15),
        pointsets.double_circle(12),
        pointsets.extreme(15),
        pointsets.random_uniform(16, seed=4),
    ],
    ids=["grid", "cocircular", "few_lines", "double_circle", "extreme", "random"],
)
def test_matches_brute_force_on_families(points):
    _check(points)


def test_size_limit_and_tiny_inputs():
    with pytest.raises(InputError, match="limited to 10 points"):
        all_valid_quads(pointsets.random_uniform(11, seed=0), max_points=10)
    assert all_valid_quads([(0, 0), (1, 0), (2, 0), (3, 0)]).shape == (0, 4)
    assert empty_triangles([(0, 0), (1, 0), (2, 0)]).shape == (0, 3)
    square = all_valid_quads([(0, 0), (1, 0), (1, 1), (0, 1)])
    assert square.tolist() == [[0, 1, 2, 3]] and square.dtype == np.int64


@settings(max_examples=25, deadline=None)
@given(point_sets(form="mixed").filter(lambda p: 4 <= len(p) <= 40))
def test_one_pass_equals_the_separate_calls(points):
    triangles, quads = empty_faces(points)
    assert triangles.tolist() == empty_triangles(points).tolist()
    assert quads.tolist() == all_valid_quads(points).tolist()


def test_too_many_faces_is_refused(monkeypatch):
    monkeypatch.setattr(allquads, "MAX_FACES", 100)
    with pytest.raises(InputError, match="limited to 100 faces"):
        all_valid_quads(pointsets.cocircular(20))


def test_float_keys_that_tie_are_sorted_exactly():
    # (2^50 + 1, 2^50) and (2^50 + 2, 2^50 + 1) seen from the origin: distinct
    # directions whose float slopes round to one value
    big = 2**50
    points = [(0, 0), (big + 1, big), (big + 2, big + 1), (2, 1), (1, 2), (big, big + 5), (3, 0)]
    _check(points)
    _check([(x, y) for y, x in points])


def test_a_passed_deadline_stops_the_listing():
    with pytest.raises(TimeoutError):
        empty_faces(pointsets.random_uniform(30, seed=0), deadline=time.perf_counter() - 1)
