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
from exactquads.testing.strategies import lattice_circle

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
        order = ccw(points, quad)
        if order is not None:
            poly = [points[k] for k in order]
            if not any(
                all(cross(poly[k], poly[(k + 1) % 4], points[t]) >= 0 for k in range(4))
                for t in range(len(points))
                if t not in quad
            ):
                found.append(order)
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


# ------------------------------------------------------------- convex position


def rational_circle(n, spread=Fraction(3)):
    """n rational points on the unit circle, in counter-clockwise order."""
    ts = [spread * Fraction(k + 1, n + 1) - spread / 2 for k in range(n)]
    return [((1 - t * t) / (1 + t * t), 2 * t / (1 + t * t)) for t in ts]


def strict_vertices(points) -> bool:
    """Brute force: no point in a closed triangle or on a closed segment of others."""
    for p in points:
        others = [q for q in points if q != p]
        for a, b in combinations(others, 2):
            if cross(a, b, p) == 0 and min(a, b) <= p <= max(a, b):
                return False
        for a, b, c in combinations(others, 3):
            signs = {(cross(a, b, p) > 0) - (cross(a, b, p) < 0)}
            signs |= {(cross(b, c, p) > 0) - (cross(b, c, p) < 0)}
            signs |= {(cross(c, a, p) > 0) - (cross(c, a, p) < 0)}
            if not ({1, -1} <= signs):
                return False
    return True


def ccw(points, quad):
    """The quad's indices counter-clockwise (its points are in convex position)."""
    for order in permutations(quad):
        p = [points[k] for k in order]
        if all(cross(p[k], p[(k + 1) % 4], p[(k + 2) % 4]) > 0 for k in range(4)):
            return list(order)
    return None


convex_sets = st.one_of(
    st.lists(st.integers(-30, 30), min_size=4, max_size=9, unique=True).map(
        lambda ts: [(t, t * t) for t in ts]
    ),
    st.integers(4, 9).map(rational_circle),
    st.lists(st.integers(0, 11), min_size=4, max_size=9, unique=True).map(
        lambda ks: [lattice_circle(25)[k] for k in sorted(ks)]
    ),
)


@settings(max_examples=150, deadline=None)
@given(convex_sets, st.randoms(use_true_random=False))
def test_convex_position_answers_match_brute_force(points, random):
    """The convex-position path (no emptiness search, overlaps by interleaving
    along the hull) gives brute force's verdict and overlap count."""
    assert strict_vertices(points)
    quads = [list(q) for q in combinations(range(len(points)), 4)]
    chosen = random.sample(quads, min(len(quads), random.randint(1, 5)))
    ordered = [ccw(points, q) for q in chosen]
    overlapping = sum(
        1 for a, b in combinations(ordered, 2) if set(a) != set(b) and overlap(points, a, b)
    )
    report = certify(points, [random.sample(q, 4) for q in chosen])
    assert report.valid == (overlapping == 0 and len({frozenset(q) for q in chosen}) == len(chosen))
    assert report.counts.get("overlap", 0) == overlapping
    assert "point_inside" not in report.counts and "point_on_boundary" not in report.counts


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.tuples(st.integers(0, 5), st.integers(0, 5)), min_size=3, max_size=8, unique=True)
)
def test_the_convex_position_cycle_is_found_exactly_when_every_point_is_a_vertex(points):
    from exactquads.certificate import _convex_position_cycle, hull
    from exactquads.geometry.points import as_point_set

    ps = as_point_set(points)
    cycle = _convex_position_cycle(ps)
    assert (cycle is not None) == strict_vertices(points)
    if cycle is not None:
        assert np.array_equal(cycle, hull(ps)[0])  # the hull from the smallest point


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 9), st.integers(0, 9)), max_size=12))
def test_interleaving_chords_match_brute_force(pairs):
    from exactquads.certificate import _interleave

    chords = sorted({(min(a, b), max(a, b)) for a, b in pairs if a != b})
    expected = any(a < c < b < d or c < a < d < b for (a, b), (c, d) in combinations(chords, 2))
    assert _interleave(np.array(chords, dtype=np.int64).reshape(-1, 2)) == expected


def test_a_fan_on_2000_rational_cocircular_points_skips_the_searches(monkeypatch):
    """2,000 points on the unit circle (13,000-bit grid): the fan is certified
    without the emptiness search or the segment broad phase (93 s before)."""
    import exactquads.certificate as certificate

    def forbidden(*args):
        raise AssertionError("convex position must not search")

    monkeypatch.setattr(certificate, "_points_in_elements", forbidden)
    monkeypatch.setattr(certificate, "_crossing_segments", forbidden)
    points = rational_circle(2000)
    fan = [[0, i, i + 1, i + 2] for i in range(1, 1998, 2)]
    report = certify(points, fan)
    assert report.valid and report.quads == 999 and report.h == 2000 and report.q == 999
    monkeypatch.undo()
    wrong = fan + [[0, 1, 2, 4]]  # overlaps the first two fan quads
    report = certify(points, wrong)
    assert not report.valid and report.counts["overlap"] == 2
