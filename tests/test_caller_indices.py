"""Point indices at the public functions of exactquads.quads are the caller's rows.

Inputs hold duplicated points; every answer is checked against a brute force
in Fractions on the caller's own rows (tests/oracles.py, which imports nothing
of the package): a quad is valid iff its four rows are four different points
in strictly convex position and no other point of S lies in the closed quad.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import convex_order, locate, orient_fraction
from test_graph import brute_pairs

from exactquads.errors import InputError
from exactquads.geometry.points import as_point_set
from exactquads.quads.allquads import all_valid_quads, empty_triangles
from exactquads.quads.candidates import candidate_quads, checked_candidates
from exactquads.quads.classification import Projection
from exactquads.quads.graph import diagonal_cliques, intersection_graph, overlap_pairs
from exactquads.quads.pairs import pairing_candidates
from exactquads.quads.projection import project_tetrahedra
from exactquads.quads.tetra import tetra_candidates
from exactquads.quads.validity import classify_quads, is_valid_quad, valid_mask

# ------------------------------------------------------------------ inputs


@st.composite
def with_duplicates(draw, min_distinct=4, max_distinct=8):
    """Rows of points in which some points appear more than once, in any order."""
    distinct = draw(
        st.lists(
            st.tuples(st.integers(0, 4), st.integers(0, 4)),
            min_size=min_distinct,
            max_size=max_distinct,
            unique=True,
        )
    )
    copies = draw(st.lists(st.sampled_from(distinct), min_size=1, max_size=4))
    return draw(st.permutations(distinct + copies))


def first_rows(rows):
    """The first row of each point, by point."""
    first = {}
    for k, point in enumerate(rows):
        first.setdefault(point, k)
    return first


def brute_convex(rows, quad):
    """The CCW order (positions in `quad`) of a strictly convex quad of four
    different points, else None."""
    points = [rows[k] for k in quad]
    if len(set(points)) < len(points):
        return None
    return convex_order(points)


def brute_valid(rows, quad):
    order = brute_convex(rows, quad)
    if order is None:
        return False
    polygon = [rows[quad[i]] for i in order]
    return all(locate(polygon, p) == -1 for p in set(rows) - set(polygon))


def brute_empty_triangle(rows, triangle):
    a, b, c = (rows[k] for k in triangle)
    if orient_fraction(a, b, c) == 0:
        return False
    polygon = [a, b, c] if orient_fraction(a, b, c) > 0 else [a, c, b]
    return all(locate(polygon, p) == -1 for p in set(rows) - {a, b, c})


def rotated(row):
    """The cyclic row rotated to start at its smallest index."""
    k = row.index(min(row))
    return tuple(row[k:] + row[:k])


def brute_all_quads(rows):
    """Every valid quad, on the first row of each point, CCW from its smallest."""
    first = sorted(first_rows(rows).values())
    found = set()
    for quad in combinations(first, 4):
        if brute_valid(rows, quad):
            order = brute_convex(rows, quad)
            found.add(rotated([quad[i] for i in order]))
    return sorted(found)


def some_quads(draw, rows, size=12):
    index = st.integers(0, len(rows) - 1)
    return draw(st.lists(st.tuples(index, index, index, index), min_size=1, max_size=size))


# ------------------------------------------------------------------ validity


def test_the_unit_square_with_a_repeated_corner():
    square = [(0, 0), (0, 0), (1, 0), (1, 1), (0, 1)]
    assert is_valid_quad(square, [0, 2, 3, 4]) and is_valid_quad(square, [1, 2, 3, 4])
    assert not is_valid_quad(square, [0, 1, 2, 3])  # rows 0 and 1 are one point
    convex, ordered, valid = classify_quads(square, [[4, 3, 2, 1], [0, 1, 3, 4]])
    assert convex.tolist() == [True, False] and valid.tolist() == [True, False]
    assert ordered.tolist() == [[1, 2, 3, 4], [0, 1, 3, 4]]


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_classify_speaks_the_callers_rows(data):
    rows = data.draw(with_duplicates())
    quads = some_quads(data.draw, rows)
    convex, ordered, valid = classify_quads(rows, quads)
    for quad, is_convex, row, is_valid in zip(quads, convex, ordered.tolist(), valid, strict=True):
        order = brute_convex(rows, quad)
        assert is_convex == (order is not None), quad
        assert is_valid == brute_valid(rows, quad), quad
        assert is_valid_quad(rows, list(quad)) == is_valid
        if order is None:
            assert row == list(quad)  # as given
        else:
            assert row == list(rotated([quad[i] for i in order]))  # the caller's own indices


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_valid_mask_on_the_callers_ccw_rows(data):
    rows = data.draw(with_duplicates())
    ccw = [
        [quad[i] for i in brute_convex(rows, quad)]
        for quad in some_quads(data.draw, rows, size=30)
        if brute_convex(rows, quad) is not None
    ]
    assert valid_mask(rows, np.array(ccw).reshape(-1, 4)).tolist() == [
        brute_valid(rows, q) for q in ccw
    ]


def test_valid_mask_refuses_a_row_naming_one_point_twice():
    square = [(0, 0), (1, 0), (1, 1), (0, 1), (1, 0)]
    with pytest.raises(InputError, match=r"quad 0 \[0, 1, 4, 2\] is not strictly convex"):
        valid_mask(square, [[0, 1, 4, 2]])
    with pytest.raises(InputError, match="outside 0..4"):
        valid_mask(square, [[0, 1, 2, 5]])


# ------------------------------------------------------------------ allquads


@settings(max_examples=40, deadline=None)
@given(with_duplicates())
def test_all_valid_quads_and_empty_triangles_on_first_rows(rows):
    assert [tuple(q) for q in all_valid_quads(rows).tolist()] == brute_all_quads(rows)
    first = sorted(first_rows(rows).values())
    expected = []
    for t in combinations(first, 3):
        if brute_empty_triangle(rows, t):
            a, b, c = t
            ccw = [a, b, c] if orient_fraction(*(rows[k] for k in t)) > 0 else [a, c, b]
            expected.append(rotated(ccw))
    triangles = empty_triangles(rows)
    assert sorted(tuple(t) for t in triangles.tolist()) == sorted(expected)
    again = all_valid_quads(rows)
    assert [tuple(q) for q in again.tolist()] == brute_all_quads(rows)


# ------------------------------------------------------------------ candidates


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_project_tetrahedra_keeps_the_callers_rows(data):
    rows = data.draw(with_duplicates())
    tetrahedra = some_quads(data.draw, rows)
    kinds, quads = project_tetrahedra(rows, tetrahedra)
    expected_quads = []
    for tetra, kind in zip(tetrahedra, kinds, strict=True):
        points = [rows[k] for k in tetra]
        collinear = any(
            orient_fraction(*(points[i] for i in t)) == 0 for t in combinations(range(4), 3)
        )
        order = brute_convex(rows, tetra)
        if collinear:
            assert kind == Projection.DEGENERATE, tetra
        elif order is None:
            assert kind == Projection.TRIANGLE, tetra
        else:
            assert kind == Projection.QUAD, tetra
            expected_quads.append(list(rotated([tetra[i] for i in order])))
    assert quads.tolist() == expected_quads


@settings(max_examples=25, deadline=None)
@given(st.data())
def test_candidate_sources_return_first_rows(data):
    rows = data.draw(with_duplicates())
    brute = brute_all_quads(rows)
    everything = candidate_quads(rows, candidates="all")
    assert [tuple(q) for q in everything.quads.tolist()] == brute
    for found in (
        candidate_quads(rows, candidates="both", iterations=3, seed=1),
        tetra_candidates(rows, iterations=3, seed=1),
    ):
        assert {tuple(q) for q in found.quads.tolist()} <= set(brute)
    pairing = pairing_candidates(rows)
    assert {tuple(q) for q in pairing.quads.tolist()} <= set(brute)
    assert set(pairing.triangles.ravel().tolist()) <= set(first_rows(rows).values())
    proposed = some_quads(data.draw, rows)
    checked = checked_candidates(rows, proposed)
    expected = {
        rotated([first_rows(rows)[rows[q[i]]] for i in brute_convex(rows, q)])
        for q in proposed
        if brute_valid(rows, q)
    }
    assert [tuple(q) for q in checked.quads.tolist()] == sorted(expected)


def test_a_point_set_speaks_its_callers_rows_and_its_view_the_distinct_ones():
    rows = [(0, 0), (0, 0), (1, 0), (1, 1), (0, 1)]
    ps = as_point_set(rows)
    assert all_valid_quads(ps).tolist() == all_valid_quads(rows).tolist() == [[0, 2, 3, 4]]
    assert is_valid_quad(ps, [0, 2, 3, 4]) and not is_valid_quad(ps, [0, 1, 2, 3])
    view = ps.distinct_view
    assert all_valid_quads(view).tolist() == [[0, 1, 2, 3]] and is_valid_quad(view, [0, 1, 2, 3])
    # a result's points and quads are in one index space, whatever takes them
    from exactquads import certify, quadrangulate
    from exactquads.quads.graph import intersection_graph

    result = quadrangulate(rows + [(2, 0), (2, 1), (1, 2)], iterations=3, seed=0)
    assert len(result.quads) and certify(result.points, result.quads).valid
    assert all(is_valid_quad(result.points, quad) for quad in result.quads)
    graph = intersection_graph(result.points, result.quads)
    assert graph.n == len(result.quads) and graph.m == 0


# ------------------------------------------------------------------ graph


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_the_graph_takes_the_callers_rows(data):
    rows = data.draw(with_duplicates())
    # every valid quad, each corner on a random row of its point
    copies = {}
    for k, point in enumerate(rows):
        copies.setdefault(point, []).append(k)
    quads = [
        [data.draw(st.sampled_from(copies[rows[k]])) for k in quad]
        for quad in brute_all_quads(rows)
    ]
    graph = intersection_graph(rows, np.array(quads).reshape(-1, 4))
    expected = brute_pairs(rows, quads)
    assert graph.pairs().tolist() == expected
    assert overlap_pairs(rows, np.array(quads).reshape(-1, 4), method="sweep").tolist() == expected
    for clique in diagonal_cliques(rows, np.array(quads).reshape(-1, 4), graph):
        assert all([a, b] in expected for a, b in combinations(clique.tolist(), 2))


def test_the_graph_refuses_a_quad_naming_one_point_twice():
    rows = [(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)]
    with pytest.raises(InputError, match=r"quad 0 \[0, 1, 2, 4\] is not strictly convex"):
        intersection_graph(rows, [[0, 1, 2, 4]])
    assert intersection_graph(rows, [[4, 1, 2, 3], [0, 1, 2, 3]]).pairs().tolist() == [[0, 1]]
