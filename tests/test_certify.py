"""exactquads.certify on hand-made right and wrong answers, and against brute force."""

from __future__ import annotations

import json
from fractions import Fraction
from itertools import combinations, permutations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads.certificate import certify, hull_boundary_count
from exactquads.errors import InputError
from exactquads.io.quadfile import read_quads

GRID = [(x, y) for y in range(3) for x in range(3)]  # index = 3 y + x
SQUARES = [[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]]


def cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def brute_h(points):
    """Points with a supporting line through them and another point."""
    count = 0
    for p in points:
        for s in points:
            if s == p:
                continue
            signs = {(cross(p, s, t) > 0) - (cross(p, s, t) < 0) for t in points}
            if not (1 in signs and -1 in signs):
                count += 1
                break
    return count


def kinds(report):
    return {p.kind for p in report.problems}


def test_full_quadrangulation_of_a_grid():
    report = certify(GRID, SQUARES)
    assert report.valid and report.problems == []
    assert (report.n, report.h, report.q, report.rate) == (9, 8, 4.0, 100.0)
    shuffled = [[4, 0, 3, 1], [5, 1, 4, 2], [6, 7, 3, 4], [8, 4, 7, 5]]  # any vertex order
    assert certify(GRID, shuffled).valid
    data = json.loads(json.dumps(report.to_json()))
    assert data["valid"] is True and data["h"] == 8 and data["mesh_valid"] is None


@pytest.mark.parametrize(
    ("quads", "kind", "rows"),
    [
        ([[0, 1, 2, 3, 4]], "bad_shape", (0,)),
        ([[0, 1, 4, 9]], "index_out_of_range", (0,)),
        ([[0, 1, 4, -1]], "index_out_of_range", (0,)),
        ([[0, 1, 4, 4]], "not_convex", (0,)),
        ([[0, 2, 6, 4]], "collinear_triple", (0,)),  # 0, 4 and... 2, 4, 6 collinear
        ([[0, 2, 7, 4]], "not_convex", (0,)),  # 4 inside triangle 0 2 7
        ([[0, 1, 4, 3], [3, 4, 1, 0]], "duplicate_quad", (0, 1)),
        ([[0, 2, 8, 6]], "point_inside", (0,)),
        ([[0, 2, 5, 3]], "point_on_boundary", (0,)),
        ([[0, 1, 4, 3], [0, 1, 5, 4]], "overlap", (0, 1)),
    ],
)
def test_every_kind_of_wrong_answer(quads, kind, rows):
    report = certify(GRID, quads)
    assert not report.valid
    assert kind in kinds(report)
    assert any(p.kind == kind and p.rows == rows for p in report.problems)
    assert report.counts[kind] >= 1


def test_overlap_without_crossing_diagonal_case():
    points = [(0, 0), (2, 0), (2, 2), (0, 2), (1, -2)]
    report = certify(points, [[0, 1, 2, 3], [0, 4, 1, 2]])
    assert [p.kind for p in report.problems] == ["overlap"]
    assert certify(points, [[0, 1, 2, 3], [0, 4, 1, 3]]).counts == {"overlap": 1}  # crossing
    assert certify(points, [[0, 4, 1, 3]]).valid


def test_merged_duplicates_and_collinear_sets():
    points = [(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)]
    report = certify(points, [[4, 1, 2, 3]])  # 4 is a copy of 0: fine
    assert report.valid and report.n == 4 and report.n_input == 5
    report = certify(points, [[0, 4, 2, 3]])
    assert not report.valid and "twice" in report.problems[0].message
    line = [(k, 2 * k) for k in range(5)]
    report = certify(line, [])
    assert report.valid and report.q is None and report.rate is None and report.h == 5


def test_problems_are_capped_but_counted():
    points = [(x, y) for x in range(6) for y in range(6)]
    bad = [[0, 1, 2, 3]] * 30
    report = certify(points, bad, max_problems=5)
    assert len(report.problems) == 5 and report.counts["collinear_triple"] == 30


def test_malformed_input_raises():
    with pytest.raises(InputError, match="row 1"):
        certify(GRID, [[0, 1, 4, 3], [0, 1, "a", 3]])
    with pytest.raises(InputError, match="row 0"):
        certify(GRID, [[0, 1.5, 4, 3]])
    with pytest.raises(InputError):
        certify([(0, "x")], [])


huge_or_plain = st.sampled_from([1, 10**30, Fraction(1, 10**30), Fraction(1, 7)])


@settings(max_examples=150)
@given(
    st.lists(st.tuples(st.integers(0, 5), st.integers(0, 5)), min_size=1, max_size=14, unique=True),
    huge_or_plain,
)
def test_hull_boundary_count_matches_brute_force(points, scale):
    scaled = [(x * scale, y * scale) for x, y in points]
    expected = brute_h(points) if len(points) > 2 else len(points)
    collinear = (
        all(cross(points[0], points[1], p) == 0 for p in points) if len(points) > 2 else True
    )
    if collinear:
        expected = len(points)
    assert hull_boundary_count(scaled) == expected


def valid_quads(points):
    found = []
    for quad in combinations(range(len(points)), 4):
        for order in permutations(quad):
            p = [points[k] for k in order]
            if all(cross(p[k], p[(k + 1) % 4], p[(k + 2) % 4]) > 0 for k in range(4)):
                poly = p
                if not any(
                    all(cross(poly[k], poly[(k + 1) % 4], points[t]) >= 0 for k in range(4))
                    for t in range(len(points))
                    if t not in quad
                ):
                    found.append(list(order))
                break
    return found


def overlap(points, a, b):
    """Brute force: an exact separating edge line exists iff interiors are disjoint."""
    pa, pb = [points[k] for k in a], [points[k] for k in b]
    for first, second in ((pa, pb), (pb, pa)):
        for k in range(4):
            if all(cross(first[k], first[(k + 1) % 4], v) <= 0 for v in second):
                return False
    return True


@settings(max_examples=80)
@given(
    st.lists(st.tuples(st.integers(0, 4), st.integers(0, 4)), min_size=5, max_size=9, unique=True),
    st.randoms(use_true_random=False),
)
def test_random_selections_of_valid_quads(points, random):
    quads = valid_quads(points)
    if not quads:
        return
    chosen = random.sample(quads, min(len(quads), random.randint(1, 4)))
    expected = not any(overlap(points, a, b) for a, b in combinations(chosen, 2))
    report = certify(points, [random.sample(q, 4) for q in chosen])  # any vertex order
    assert report.valid == expected
    if not expected:
        assert "overlap" in kinds(report) or "duplicate_quad" in kinds(report)


def test_mesh_mode():
    triangles = [[4, 5, 8], [4, 8, 7]]
    report = certify(GRID, SQUARES[:3], triangles=triangles)
    assert report.valid and report.mesh_valid and report.triangles == 2
    # missing a triangle: the union is not the hull
    report = certify(GRID, SQUARES[:3], triangles=triangles[:1])
    assert report.valid and not report.mesh_valid and "area_mismatch" in kinds(report)
    # an extra overlapping triangle
    report = certify(GRID, SQUARES[:3], triangles=[*triangles, [5, 7, 8]])
    assert not report.mesh_valid and "overlap" in kinds(report) and report.valid
    # big triangles: points on their edges and inside, and points never used
    report = certify(GRID, [], triangles=[[0, 2, 8], [0, 8, 6]])
    assert {"point_on_boundary", "unused_point"} <= set(report.counts)
    assert report.counts["unused_point"] == 5 and report.valid and not report.mesh_valid
    report = certify(GRID, [], triangles=[[0, 2, 7]])
    assert "point_inside" in report.counts
    # T-junction: point 1 in the relative interior of triangle edge 0-2
    report = certify(GRID, SQUARES[2:], triangles=[[0, 2, 4], [0, 4, 3], [2, 5, 4]])
    assert "point_on_boundary" in kinds(report) and not report.mesh_valid
    # degenerate and duplicated triangles
    report = certify(GRID, SQUARES[:3], triangles=[*triangles, [0, 1, 2], [5, 8, 4]])
    assert {"degenerate_triangle", "duplicate_triangle"} <= kinds(report)
    # a full triangulation of the grid alone
    tri = [[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4], [3, 4, 7], [3, 7, 6], [4, 5, 8], [4, 8, 7]]
    assert certify(GRID, [], triangles=tri).mesh_valid


def test_read_quads(tmp_path):
    quads = tmp_path / "quads.txt"
    quads.write_text("# four squares\n" + "".join(" ".join(map(str, q)) + "\n" for q in SQUARES))
    assert read_quads(quads).tolist() == SQUARES
    quads.write_text("0 1 4 3\n0 1 x 3\n")
    with pytest.raises(InputError, match=":2:"):
        read_quads(quads)
    quads.write_text("0 1 4\n")
    with pytest.raises(InputError, match=":1:"):
        read_quads(quads)


def test_large_input_is_fast_enough():
    rng = np.random.default_rng(3)
    side = 200
    points = [(x, y) for x in range(side) for y in range(side)]
    cells = rng.permutation((side - 1) ** 2)[: (side - 1) ** 2 // 2]
    x, y = np.divmod(cells, side - 1)
    corner = x * side + y
    quads = np.stack([corner, corner + side, corner + side + 1, corner + 1], axis=1)
    report = certify(points, quads)
    assert report.valid and report.quads == len(quads)
    bad = quads.copy()
    bad[0] = [0, 2 * side, 2 * side + 2, 2]  # a 2x2 block containing a point
    assert "point_inside" in kinds(certify(points, bad))
