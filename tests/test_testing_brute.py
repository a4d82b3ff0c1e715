"""exactquads.testing against an independent Fraction brute force: every
assertion's verdict, the hull, the areas it quotes in the caller's units and
the places it names as uncovered or covered twice.

The brute force here shares no code with the kit or the certificate: convex
orders by permutations (tests/oracles.py), emptiness by fan areas, overlaps
by separating edge lines, the hull by gift wrapping, all in Fractions."""

from __future__ import annotations

import itertools
import random
import re
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exactquads import quadrangulate
from exactquads.errors import InputError
from exactquads.mesh import complete_mesh
from exactquads.testing import (
    assert_valid_mesh,
    assert_valid_quadrangulation,
    assert_valid_triangulation,
    convex_hull,
)
from exactquads.testing import strategies as eqs
from tests import oracles

Pt = tuple[Fraction, Fraction]


def exact_rows(points) -> list[Pt]:
    rows = points.tolist() if isinstance(points, np.ndarray) else list(points)
    return [oracles.exact_point(p) for p in rows]


def area2(polygon: list[Pt]) -> Fraction:
    return sum(
        (
            a[0] * b[1] - b[0] * a[1]
            for a, b in zip(polygon, polygon[1:] + polygon[:1], strict=True)
        ),
        Fraction(0),
    )


def gift_wrap(values: list[Pt]) -> list[Pt]:
    """Strict hull vertices counter-clockwise from the lexicographically smallest
    (Jarvis march: the next vertex has every other point on its left or, if
    collinear, nearer)."""
    distinct = sorted(set(values))
    if len(distinct) <= 1:
        return distinct
    start = distinct[0]
    hull, current = [start], start
    while True:
        candidate = next(p for p in distinct if p != current)
        for p in distinct:
            if p == current:
                continue
            turn = oracles.orient_fraction(current, candidate, p)
            farther = (p[0] - current[0]) ** 2 + (p[1] - current[1]) ** 2 > (
                candidate[0] - current[0]
            ) ** 2 + (candidate[1] - current[1]) ** 2
            if turn < 0 or (turn == 0 and farther):
                candidate = p
        if candidate == start:
            return hull
        hull.append(candidate)
        current = candidate
        if len(hull) > len(distinct):  # collinear: the walk goes out and back
            return hull


def is_flat(values: list[Pt]) -> bool:
    distinct = list(dict.fromkeys(values))
    return all(oracles.orient_fraction(distinct[0], distinct[1], c) == 0 for c in distinct[2:])


def element(values: list[Pt], row, width: int) -> list[Pt] | None:
    """The row's corners counter-clockwise if it is a proper element, else None."""
    try:
        indices = list(row)
    except TypeError:
        return None
    if len(indices) != width or not all(
        isinstance(v, (int, np.integer)) and 0 <= v < len(values) for v in indices
    ):
        return None
    corners = [values[int(v)] for v in indices]
    if len(set(corners)) != width:
        return None
    order = oracles.convex_order(corners)
    return None if order is None else [corners[i] for i in order]


def disjoint_interiors(p: list[Pt], q: list[Pt]) -> bool:
    """Some edge line of one polygon has the other on its closed outer side."""
    for a, b in itertools.chain(
        zip(p, p[1:] + p[:1], strict=True), zip(q, q[1:] + q[:1], strict=True)
    ):
        inner = p if (a, b) in zip(p, p[1:] + p[:1], strict=True) else q
        other = q if inner is p else p
        if all(oracles.orient_fraction(a, b, v) <= 0 for v in other):
            return True
    return False


def brute_valid(points, quads, triangles=None) -> bool:
    """Whether the rows form a valid partial quadrangulation (triangles None) or
    a conforming mesh of the hull, decided by brute force."""
    values = exact_rows(points)
    polygons = []
    for rows, width in ((quads, 4), (triangles or [], 3)):
        for row in rows:
            polygon = element(values, row, width)
            if polygon is None:
                return False
            polygons.append(polygon)
    keys = [frozenset(p) for p in polygons]
    if len(set(keys)) != len(keys):
        return False
    for polygon in polygons:
        if any(oracles.locate(polygon, v) >= 0 for v in set(values) - set(polygon)):
            return False
    for p, q in itertools.combinations(polygons, 2):
        if not disjoint_interiors(p, q):
            return False
    if triangles is None:
        return True
    if is_flat(values):
        return not polygons  # the flat rule
    used = {v for polygon in polygons for v in polygon}
    hull_area = area2(gift_wrap(values))
    return used == set(values) and sum(area2(p) for p in polygons) == hull_area


def verdict(check, *args) -> bool:
    try:
        check(*args)
    except AssertionError:
        return False
    return True


def mutations(rows: list[list[int]], n: int, rng: random.Random) -> list[list[list[int]]]:
    """The answer and some near misses: a row dropped, repeated, one index changed."""
    out = [rows]
    if rows:
        k = rng.randrange(len(rows))
        out.append(rows[:k] + rows[k + 1 :])
        out.append([*rows, rows[k]])
        changed = list(rows[k])
        changed[rng.randrange(len(changed))] = rng.randrange(n)
        out.append(rows[:k] + [changed] + rows[k + 1 :])
    width = len(rows[0]) if rows else 4
    out.append([*rows, rng.sample(range(n), width)] if n >= width else rows)
    return out


small = eqs.point_sets(min_size=3, max_size=8, form="mixed")


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small, st.randoms(use_true_random=False))
def test_quadrangulation_verdict_matches_brute_force(points, rng):
    try:
        quads = quadrangulate(points, iterations=2, seed=0).quads.tolist()
    except InputError:  # fewer than 4 distinct points: the only valid answer is []
        quads = []
    for answer in mutations(quads, len(points), rng):
        assert verdict(assert_valid_quadrangulation, points, answer) == brute_valid(points, answer)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small, st.randoms(use_true_random=False))
def test_mesh_and_triangulation_verdicts_match_brute_force(points, rng):
    values = exact_rows(points)
    if is_flat(values):
        quads, triangles = [], []
    else:
        mesh = complete_mesh(points, pair=rng.random() < 0.5)
        quads, triangles = mesh.quads.tolist(), mesh.triangles.tolist()
    for t in mutations(triangles, len(points), rng):
        expected = brute_valid(points, quads, t)
        assert verdict(assert_valid_mesh, points, quads, t) == expected
        if not quads:
            assert verdict(assert_valid_triangulation, points, t) == expected
    for q in mutations(quads, len(points), rng):
        assert verdict(assert_valid_mesh, points, q, triangles) == brute_valid(points, q, triangles)


@pytest.mark.parametrize("flat", ["only", "forbid"])
@settings(max_examples=20, deadline=None)
@given(data=st.data())
def test_the_flat_rule(flat, data):
    points = data.draw(eqs.point_sets(min_size=1, max_size=8, form="mixed", flat=flat))
    values = exact_rows(points)
    assert is_flat(values) == (flat == "only")
    if flat == "only":  # the only valid answers: no quads, no elements
        assert_valid_quadrangulation(points, [])
        assert_valid_mesh(points, [], [])
        assert_valid_triangulation(points, [])
        some = [[0, 1, 2]] if len(values) >= 3 else [[0, 0, 0]]
        with pytest.raises(AssertionError, match="collinear: their hull has area 0"):
            assert_valid_triangulation(points, some)
    else:
        with pytest.raises(AssertionError, match="unused_point"):
            assert_valid_mesh(points, [], [])


@settings(max_examples=40, deadline=None)
@given(eqs.point_sets(min_size=1, max_size=12, form="mixed"))
def test_convex_hull_against_gift_wrapping(points):
    values = exact_rows(points)
    wrapped = gift_wrap(values)
    vertices = convex_hull(points)
    if is_flat(values) and len(set(values)) > 1:  # the two ends, smallest first
        assert [values[k] for k in vertices] == [min(values), max(values)]
    else:
        assert [values[k] for k in vertices] == wrapped
    assert all(values.index(values[k]) == k for k in vertices)  # first occurrences
    boundary = convex_hull(points, boundary=True)
    expected = {v for v in set(values) if len(wrapped) < 3 or on_polygon(wrapped, v)}
    assert {values[k] for k in boundary} == expected and len(boundary) == len(expected)


def on_polygon(polygon: list[Pt], v: Pt) -> bool:
    return oracles.locate(polygon, v) == 0


NUMBER = r"(\S+?)(?: \(≈ \S+\))?"
WITNESS = re.compile(
    rf"(uncovered|covered twice): \({NUMBER}, {NUMBER}\), just (?:inside hull |outside |left of )?"
    r"(?:edge )?(\d+)-(\d+)"
)
AREAS = re.compile(r"cover area (\S+)(?: \(≈ \S+\))?, the convex hull (\S+)(?: \(≈ \S+\))?:")


def caller_value(text: str) -> Fraction:
    """A value as the kit quotes it: a float's repr (exact) or p/q."""
    return Fraction(text) if "." not in text and "e" not in text else Fraction(float(text))


@settings(max_examples=30, deadline=None)
@given(
    eqs.point_sets(min_size=4, max_size=9, flat="forbid", distinct=True),
    st.randoms(use_true_random=False),
)
def test_area_mismatch_in_the_callers_units_and_where(points, rng):
    """A triangle dropped from a mesh: the areas quoted are the brute-force ones
    in the caller's units, and the edge named has an uncovered region beside it."""
    mesh = complete_mesh(points, pair=False)
    triangles = mesh.triangles.tolist()
    dropped = triangles.pop(rng.randrange(len(triangles)))
    with pytest.raises(AssertionError) as error:
        assert_valid_triangulation(points, triangles)
    message = str(error.value)
    values = exact_rows(points)
    covered = sum((area2(element(values, t, 3)) for t in triangles), Fraction(0)) / 2
    whole = area2(gift_wrap(values)) / 2
    found = AREAS.search(message)
    assert found, message
    assert (caller_value(found.group(1)), caller_value(found.group(2))) == (covered, whole)
    # the first place named: an edge of the dropped triangle, by its caller indices,
    # and a witness point in no element, strictly inside the hull
    place = WITNESS.search(message)
    assert place and place.group(1) == "uncovered", message
    assert {int(place.group(4)), int(place.group(5))} <= set(dropped)
    witness = (caller_value(place.group(2)), caller_value(place.group(3)))
    assert oracles.locate(gift_wrap(values), witness) == 1
    assert all(oracles.locate(element(values, t, 3), witness) == -1 for t in triangles)


@settings(max_examples=20, deadline=None)
@given(eqs.point_sets(min_size=4, max_size=9, flat="forbid"), st.randoms(use_true_random=False))
def test_a_region_covered_twice_is_named_with_a_witness(points, rng):
    mesh = complete_mesh(points)
    quads, triangles = mesh.quads.tolist(), mesh.triangles.tolist()
    if triangles:
        triangles.append(triangles[rng.randrange(len(triangles))])
    else:
        quads.append(quads[rng.randrange(len(quads))])
    with pytest.raises(AssertionError) as error:
        assert_valid_mesh(points, quads, triangles)
    place = WITNESS.search(str(error.value))
    assert place and place.group(1) == "covered twice", str(error.value)
    values = exact_rows(points)
    witness = (caller_value(place.group(2)), caller_value(place.group(3)))
    owners = re.search(
        r"inside both (quad|triangle) row (\d+) and (quad|triangle) row (\d+)", str(error.value)
    )
    for kind, row in ((owners.group(1), owners.group(2)), (owners.group(3), owners.group(4))):
        rows, width = (quads, 4) if kind == "quad" else (triangles, 3)
        assert oracles.locate(element(values, rows[int(row)], width), witness) == 1


def test_issue_example_areas_are_rationals_in_the_callers_units():
    # a float rectangle whose last corner is one ulp low, one of its two triangles missing
    points = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 12.0], [0.0, 12.0 - 2**-49]])
    with pytest.raises(AssertionError) as error:
        assert_valid_triangulation(points, [[0, 1, 2]])
    message = str(error.value)
    whole = area2(exact_rows(points)) / 2  # 48 - 2**-48: no float holds it
    assert whole == 48 - Fraction(2) ** -48
    assert f"cover area 24.0, the convex hull {whole} (≈ 48.0): " in message
    assert Fraction(23.999999999999996) == whole - 24  # a float holds the difference
    assert ": 23.999999999999996 less" in message
    assert "hull edge 2-3 (from (4.0, 12.0) to (0.0, 11.999999999999998)" in message
