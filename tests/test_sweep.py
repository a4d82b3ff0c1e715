"""Tests of exactquads.geometry.sweep against an independent brute-force exact oracle."""

from __future__ import annotations

import json
import math
from collections import Counter
from decimal import Decimal
from fractions import Fraction
from itertools import combinations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads.errors import InputError
from exactquads.geometry.sweep import (
    Relation,
    format_pairs,
    intersections,
    pairs_array,
)
from exactquads.io.segmentfile import read_segments, run_cli

# ---------------------------------------------------------------------------
# the oracle: O(s^2) pairwise classification in Fraction arithmetic


def _cross(ux, uy, vx, vy):
    return ux * vy - uy * vx


def _on_segment(p, a, b):
    """Whether p lies on the closed segment ab (ab may be a point)."""
    if _cross(b[0] - a[0], b[1] - a[1], p[0] - a[0], p[1] - a[1]) != 0:
        return False
    return min(a[0], b[0]) <= p[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])


def oracle_pair(s, t):
    """(relation, start, end) of two segments, or None if disjoint."""
    a, b = (s[0], s[1]), (s[2], s[3])
    c, d = (t[0], t[1]), (t[2], t[3])
    if a == b and c == d:
        return ("touch", a, a) if a == c else None
    if a == b:
        return ("touch", a, a) if _on_segment(a, c, d) else None
    if c == d:
        return ("touch", c, c) if _on_segment(c, a, b) else None
    rx, ry = b[0] - a[0], b[1] - a[1]
    qx, qy = d[0] - c[0], d[1] - c[1]
    denominator = _cross(rx, ry, qx, qy)
    if denominator != 0:
        u = Fraction(_cross(c[0] - a[0], c[1] - a[1], qx, qy), denominator)
        v = Fraction(_cross(c[0] - a[0], c[1] - a[1], rx, ry), denominator)
        if not (0 <= u <= 1 and 0 <= v <= 1):
            return None
        point = (a[0] + u * rx, a[1] + u * ry)
        relation = "cross" if 0 < u < 1 and 0 < v < 1 else "touch"
        return relation, point, point
    if _cross(rx, ry, c[0] - a[0], c[1] - a[1]) != 0:
        return None  # parallel lines
    low = max(min(a, b), min(c, d))
    high = min(max(a, b), max(c, d))
    if low > high:
        return None
    return ("touch" if low == high else "overlap"), low, high


def _exact(value):
    if isinstance(value, np.integer):
        return Fraction(int(value))
    if isinstance(value, np.floating):
        return Fraction(float(value))
    return Fraction(value)


def oracle(segments):
    """Pairs and points (as plain tuples of Fractions and ints)."""
    rows = [tuple(_exact(v) for v in row) for row in segments]
    pairs = {}
    candidates = set()
    for row in rows:
        candidates.update({(row[0], row[1]), (row[2], row[3])})
    for i, j in combinations(range(len(rows)), 2):
        found = oracle_pair(rows[i], rows[j])
        if found is not None:
            pairs[i, j] = found
            if found[0] != "overlap":
                candidates.add(found[1])
    points = []
    for p in sorted(candidates):
        through = tuple(
            i for i, row in enumerate(rows) if _on_segment(p, (row[0], row[1]), (row[2], row[3]))
        )
        if len(through) > 1:
            points.append((p[0], p[1], through))
    return sorted((i, j, *found) for (i, j), found in pairs.items()), points


def as_plain(result):
    pairs = [
        (pair.first, pair.second, str(pair.relation), pair.start, pair.end) for pair in result.pairs
    ]
    points = [(point.x, point.y, point.segments) for point in result.points]
    return pairs, points


def check(segments):
    result = intersections(segments)
    expected_pairs, expected_points = oracle(segments)
    pairs, points = as_plain(result)
    assert pairs == expected_pairs
    assert points == expected_points
    return result


# ---------------------------------------------------------------------------
# hypothesis: small grids, so degeneracies are the rule


def _segments(size, count):
    coordinate = st.integers(0, size)
    segment = st.tuples(coordinate, coordinate, coordinate, coordinate)
    return st.lists(segment, max_size=count)


@st.composite
def degenerate_sets(draw, size=4, count=9):
    """Grid segments plus duplicates, reversed copies, sub-segments and points."""
    segments = draw(_segments(size, count))
    extra = []
    for x1, y1, x2, y2 in segments:
        choice = draw(st.integers(0, 5))
        if choice == 0:
            extra.append((x1, y1, x2, y2))  # duplicate
        elif choice == 1:
            extra.append((x2, y2, x1, y1))  # reversed duplicate
        elif choice == 2 and (x2 - x1) % 2 == 0 and (y2 - y1) % 2 == 0:
            mx, my = (x1 + x2) // 2, (y1 + y2) // 2
            extra.append((x1, y1, mx, my))  # collinear half
        elif choice == 3:
            extra.append((x1, y1, x1, y1))  # a point at an endpoint
    segments = segments + extra
    return draw(st.permutations(segments)) if segments else segments


@st.composite
def complete_nets(draw, size=4):
    """All segments between a few grid points (concurrency and overlap galore)."""
    coordinate = st.integers(0, size)
    vertices = draw(st.lists(st.tuples(coordinate, coordinate), min_size=2, max_size=5))
    return [(*p, *q) for p, q in combinations(vertices, 2)]


@settings(max_examples=2000)
@given(degenerate_sets())
def test_matches_oracle_on_degenerate_grid_sets(segments):
    check(segments)


@settings(max_examples=300)
@given(complete_nets())
def test_matches_oracle_on_complete_nets(segments):
    check(segments)


@settings(max_examples=200)
@given(_segments(12, 25))
def test_matches_oracle_on_larger_grids(segments):
    check(segments)


@settings(max_examples=200)
@given(degenerate_sets(), st.integers(1, 7), st.integers(-3, 3), st.integers(-3, 3))
def test_scaled_rational_input_gives_scaled_answer(segments, divisor, shift_x, shift_y):
    """Moving onto a finer rational grid moves every answer the same way."""

    def move(x, y):
        return Fraction(x, divisor) + shift_x, Fraction(y, divisor) + shift_y

    moved = [(*move(x1, y1), *move(x2, y2)) for x1, y1, x2, y2 in segments]
    base, result = intersections(segments), check(moved)
    assert [(p.first, p.second, p.relation) for p in base.pairs] == [
        (p.first, p.second, p.relation) for p in result.pairs
    ]
    assert [move(p.x, p.y) for p in base.points] == [(p.x, p.y) for p in result.points]


@settings(max_examples=200)
@given(degenerate_sets(), st.sampled_from(["swap", "mirror_x", "mirror_y", "transpose"]))
def test_invariant_under_symmetries(segments, symmetry):
    """Reflections and coordinate swaps keep every pair and relation."""
    maps = {
        "swap": lambda x1, y1, x2, y2: (x2, y2, x1, y1),
        "mirror_x": lambda x1, y1, x2, y2: (-x1, y1, -x2, y2),
        "mirror_y": lambda x1, y1, x2, y2: (x1, -y1, x2, -y2),
        "transpose": lambda x1, y1, x2, y2: (y1, x1, y2, x2),
    }
    moved = [maps[symmetry](*row) for row in segments]
    base, result = intersections(segments), intersections(moved)
    assert [(p.first, p.second, p.relation) for p in base.pairs] == [
        (p.first, p.second, p.relation) for p in result.pairs
    ]
    assert sorted(p.segments for p in base.points) == sorted(p.segments for p in result.points)


# ---------------------------------------------------------------------------
# hand-made degeneracies


def relations(result):
    return {(p.first, p.second): str(p.relation) for p in result.pairs}


def test_empty_and_single():
    assert intersections([]).pairs == ()
    assert intersections(np.empty((0, 4))).points == ()
    assert intersections([[0, 0, 1, 1]]).pairs == ()


def test_proper_crossing_at_rational_point():
    result = check([[0, 0, 3, 1], [0, 1, 3, 0]])
    assert result.points[0][:2] == (Fraction(3, 2), Fraction(1, 2))
    assert relations(result) == {(0, 1): "cross"}


def test_vertical_segments():
    result = check([[1, 0, 1, 4], [0, 1, 3, 2], [0, 3, 2, 3], [1, 4, 1, 6], [0, 0, 2, 0]])
    assert relations(result) == {
        (0, 1): "cross",
        (0, 2): "cross",
        (0, 3): "touch",
        (0, 4): "touch",
    }


def test_vertical_crossing_many_at_same_x():
    segments = [[5, -10, 5, 10]] + [[0, y, 10, y + 1] for y in range(-5, 5)]
    result = check(segments)
    assert relations(result) == {(0, i): "cross" for i in range(1, 11)}


def test_many_segments_through_one_point():
    segments = [[-x, -y, x, y] for x, y in [(1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 2)]]
    result = check(segments)
    assert result.points == ((0, 0, tuple(range(6))),)
    assert set(relations(result).values()) == {"cross"}
    assert len(result.pairs) == 15


def test_concurrent_at_rational_point():
    """bentley-ottmann with integer coordinates gets these relations wrong (measured on 9.0.1)."""
    result = check([[0, 0, 3, 1], [1, 0, 1, 1], [0, 1, 3, -1], [0, 0, 2, 1]])
    assert (1, Fraction(1, 3), (0, 1, 2)) in [tuple(point) for point in result.points]


def test_endpoint_in_interior():
    result = check([[0, 0, 4, 0], [2, 0, 2, 3], [1, -1, 2, 0]])
    assert relations(result) == {(0, 1): "touch", (0, 2): "touch", (1, 2): "touch"}


def test_collinear_overlaps_and_touch():
    result = check([[0, 0, 4, 4], [2, 2, 6, 6], [6, 6, 7, 7], [1, 1, 3, 3]])
    assert relations(result) == {
        (0, 1): "overlap",
        (0, 3): "overlap",
        (1, 2): "touch",
        (1, 3): "overlap",
    }
    overlap = result.pairs[0]
    assert (overlap.start, overlap.end) == ((2, 2), (4, 4))


def test_overlap_plus_crossing_segment():
    """bentley-ottmann misses the crossing of the shared part (measured on 9.0.1)."""
    result = check([[0, 0, 4, 0], [1, 0, 5, 0], [2, -1, 3, 1]])
    assert relations(result) == {(0, 1): "overlap", (0, 2): "cross", (1, 2): "cross"}


def test_duplicate_plus_crossing_segment():
    """bentley-ottmann misses 2 of the 3 crossings (measured on 9.0.1)."""
    result = check([[0, 0, 2, 2], [0, 0, 2, 2], [0, 2, 2, 0]])
    assert relations(result) == {(0, 1): "overlap", (0, 2): "cross", (1, 2): "cross"}


def test_duplicates_reversed_and_vertical_overlaps():
    result = check([[1, 0, 1, 3], [1, 3, 1, 0], [1, 2, 1, 5], [0, 1, 2, 1]])
    assert relations(result) == {
        (0, 1): "overlap",
        (0, 2): "overlap",
        (1, 2): "overlap",
        (0, 3): "cross",
        (1, 3): "cross",
    }


def test_zero_length_segments():
    result = check([[1, 1, 1, 1], [0, 0, 2, 2], [1, 1, 1, 1], [5, 5, 5, 5], [2, 2, 2, 2]])
    assert relations(result) == {(0, 1): "touch", (0, 2): "touch", (1, 2): "touch", (1, 4): "touch"}


def test_events_at_equal_x():
    segments = [[0, y, 2, 4 - y] for y in range(5)] + [[2, 0, 2, 4], [2, 1, 3, 1]]
    check(segments)


def test_random_7x7_grids_with_duplicates():
    """The family on which bentley-ottmann answered 125 of 300 sets wrongly."""
    rng = np.random.default_rng(7)
    for _ in range(150):
        segments = rng.integers(0, 7, size=(int(rng.integers(2, 14)), 4)).tolist()
        segments += [segments[i] for i in rng.integers(0, len(segments), size=3)]
        check(segments)


# ---------------------------------------------------------------------------
# input conversion, arrays, text


def test_exact_input_types():
    segments = [
        [Fraction(1, 3), 0, Fraction(1, 3), 1],
        [Decimal("0.0"), Decimal("0.5"), 1.0, np.float64(0.5)],
        [np.int64(0), 0, 1, 1],
    ]
    result = check(segments)
    assert (result.points[0].x, result.points[0].y) == (Fraction(1, 3), Fraction(1, 3))
    assert relations(result) == {(0, 1): "cross", (0, 2): "cross", (1, 2): "cross"}


def test_floats_are_exact():
    """0.1 is not 1/10: the crossing is computed on the true binary values."""
    result = check([[0.0, 0.1, 0.3, 0.1], [0.1, 0.0, 0.2, 0.3]])
    assert result.points[0].y == Fraction(0.1)


def test_numpy_arrays_and_shapes():
    ints = np.array([[0, 0, 2, 2], [0, 2, 2, 0]], dtype=np.int32)
    assert relations(intersections(ints)) == {(0, 1): "cross"}
    assert relations(intersections(ints.reshape(2, 2, 2))) == {(0, 1): "cross"}
    assert relations(intersections(ints.astype(np.float32) / 3)) == {(0, 1): "cross"}
    big = [[2**70, 0, 2**70 + 2, 2], [2**70, 2, 2**70 + 2, 0.5]]
    assert check(big).pairs[0].relation is Relation.CROSS


@pytest.mark.parametrize(
    ("row", "column", "value"),
    [(0, 0, float("nan")), (1, 3, float("inf")), (1, 2, Decimal("NaN")), (0, 1, "abc")],
)
def test_bad_values_name_row_and_column(row, column, value):
    segments = [[0, 0, 1, 1], [1, 0, 0, 1]]
    segments[row][column] = value
    with pytest.raises(InputError, match=f"row {row}, column {column}"):
        intersections(segments)


def test_nan_in_float_array():
    array = np.zeros((3, 4))
    array[2, 1] = np.nan
    with pytest.raises(InputError, match="row 2, column 1"):
        intersections(array)


@pytest.mark.parametrize("bad", [[[0, 0, 1]], [[0, 0, 1, 1, 2]], np.zeros((2, 3))])
def test_bad_shapes(bad):
    with pytest.raises(InputError):
        intersections(bad)


def test_pairs_array_and_format():
    result = intersections([[0, 0, 2, 2], [0, 2, 2, 0], [2, 2, 3, 2]])
    pairs, kinds = pairs_array(result)
    assert pairs.dtype == np.int64 and pairs.tolist() == [[0, 1], [0, 2]]
    assert kinds.tolist() == ["cross", "touch"]
    assert format_pairs(result) == "0 1 cross\n0 2 touch\n"
    empty, no_kinds = pairs_array(intersections([]))
    assert empty.shape == (0, 2) and no_kinds.shape == (0,)


def test_read_segments_and_cli(tmp_path):
    path = tmp_path / "segments.txt"
    path.write_text("# two crossing segments\n0 0 1 1\n\n0,1, 1/2 , 0.5  # touch\n-1e0 0 0 0\n")
    assert read_segments(path)[1] == (0, 1, Fraction(1, 2), Fraction(1, 2))
    assert run_cli(path) == "0 1 touch\n0 2 touch\n"
    document = json.loads(run_cli(path, as_json=True))
    assert document["segments"] == 3
    assert document["pairs"][0] == {
        "first": 0,
        "second": 1,
        "relation": "touch",
        "start": ["1/2", "1/2"],
        "end": ["1/2", "1/2"],
    }


@pytest.mark.parametrize(
    ("text", "line"), [("0 0 1 1\n0 0 1\n", 2), ("0 0 1 1\n\n0 x 1 1\n", 3), ("1/0 0 1 1", 1)]
)
def test_read_segments_errors_name_the_line(tmp_path, text, line):
    path = tmp_path / "bad.txt"
    path.write_text(text)
    with pytest.raises(InputError, match=f":{line}[:,]"):
        read_segments(path)
    with pytest.raises(InputError):
        read_segments(tmp_path / "missing.txt")


def test_pairs_are_reported_once_on_long_collinear_bundles():
    """Output-sensitive on overlap bundles: n collinear copies, n crossings each."""
    n = 40
    segments = [[0, 0, 100, 0]] * n + [[x, -1, x + 1, 1] for x in range(n)]
    result = intersections(segments)
    assert result.stats["overlap"] == math.comb(n, 2)
    assert result.stats["cross"] == n * n
    assert len(set((p.first, p.second) for p in result.pairs)) == len(result.pairs)


def test_one_relation_encoding_shared_with_the_predicates():
    from exactquads.geometry import predicates

    assert Relation is predicates.Relation
    for relation in Relation:
        assert Relation(str(relation)) is relation
        assert f"{relation}" == str(relation) == relation.name.lower()
    for bad in ("CROSS", "crosses", ""):
        with pytest.raises(ValueError):
            Relation(bad)
    # the vectorised predicate's int8 codes are the same members the sweep reports
    from exactquads.geometry.points import as_point_set

    square = as_point_set([(0, 0), (2, 2), (0, 2), (2, 0)])
    codes = predicates.segment_relation(square, *(np.array([k]) for k in range(4)))
    (pair,) = intersections([[0, 0, 2, 2], [0, 2, 2, 0]]).pairs
    assert Relation(int(codes[0])) is pair.relation is Relation.CROSS


def test_summary_counts_each_relation():
    segments = [[0, 0, 2, 2], [0, 2, 2, 0], [2, 2, 3, 2], [1, 1, 3, 3]]
    pairs, points = oracle(segments)
    truth = Counter(pair[2] for pair in pairs)
    assert intersections(segments).summary() == (
        f"{len(pairs)} intersecting pairs ({truth['cross']} cross, {truth['touch']} touch, "
        f"{truth['overlap']} overlap) at {len(points)} points"
    )
