"""exactquads.testing: the assertions pass on right answers and name the problem of
wrong ones; every strategy draws what it promises, checked with Fractions."""

from __future__ import annotations

import itertools
import math
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import find, given, settings
from hypothesis import strategies as hst

from exactquads import certify, quadrangulate
from exactquads.errors import InputError
from exactquads.geometry.predicates import Relation
from exactquads.mesh import complete_mesh
from exactquads.paper import pointsets
from exactquads.testing import (
    assert_segment_intersections,
    assert_valid_mesh,
    assert_valid_quadrangulation,
)
from exactquads.testing import strategies as st
from tests import oracles

GRID = [(x, y) for y in range(3) for x in range(3)]  # index 3 y + x
RELATION_NAMES = {oracles.CROSS: "cross", oracles.TOUCH: "touch", oracles.OVERLAP: "overlap"}


def failure(function, *args, **kwargs) -> str:
    """The message of the AssertionError `function` raises."""
    with pytest.raises(AssertionError) as error:
        function(*args, **kwargs)
    return str(error.value)


def exact_points(points) -> list[tuple[Fraction, Fraction]]:
    """The exact value of every point a strategy drew, read by the independent oracle."""
    rows = points.tolist() if isinstance(points, np.ndarray) else points
    return [oracles.exact_point(p) for p in rows]


def cross(a, b, c) -> Fraction:
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def strict_hull_size(points) -> int:
    """Strict convex hull vertices of distinct exact points (monotone chain, Fractions)."""
    pts = sorted(set(points))
    if len(pts) <= 2:
        return len(pts)

    def chain(sequence):
        out = []
        for p in sequence:
            while len(out) >= 2 and cross(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out[:-1]

    return len(chain(pts) + chain(pts[::-1]))


# ------------------------------------------------------- quadrangulation asserts


@settings(max_examples=15)
@given(st.point_sets(min_size=4, max_size=12, form="mixed"))
def test_quadrangulation_passes_on_certified_answers(points):
    try:
        result = quadrangulate(points, iterations=3, seed=0)
    except InputError:  # fewer than 4 distinct points
        return
    assert certify(points, result.quads).valid  # the independent checker agrees
    assert_valid_quadrangulation(points, result.quads)
    assert_valid_quadrangulation(points, result.quads.tolist())
    assert_valid_quadrangulation(points, [])


def test_overlap_is_named_with_both_rows():
    points = [(0, 0), (4, 0), (4, 2), (0, 2), (1, -1), (3, -1), (3, 3), (1, 3)]
    message = failure(assert_valid_quadrangulation, points, [[0, 1, 2, 3], [4, 5, 6, 7]])
    assert "1 problem: overlap 1" in message
    assert "quad row 0 and quad row 1 overlap" in message
    assert "quad row 1 = [4, 5, 6, 7]: (1, -1) (3, -1) (3, 3) (1, 3)" in message


def test_non_convex_quad_is_named():
    points = [(0, 0), (4, 0), (1, 1), (0, 4)]
    message = failure(assert_valid_quadrangulation, points, [[0, 1, 2, 3]])
    assert "not_convex" in message and "quad row 0 = [0, 1, 2, 3]" in message
    assert "(1, 1)" in message


def test_point_inside_names_the_point_and_its_coordinates():
    points = [(0, 0), (2, 0), (2, 2), (0, 2), (Fraction(1, 3), 1.5)]
    message = failure(assert_valid_quadrangulation, points, [[0, 1, 2, 3]])
    assert "point_inside: point 4 is inside quad row 0" in message
    assert "point 4 = (1/3, 1.5)" in message


def test_wrong_index_and_non_integer_index():
    message = failure(assert_valid_quadrangulation, GRID, [[0, 1, 4, 3], [0, 1, 4, 30]])
    assert "index_out_of_range" in message and "quad row 1" in message
    assert "(no such point)" in message
    message = failure(assert_valid_quadrangulation, GRID, [[0, 1, 4, 3.5]])
    assert "not rows of point indices" in message
    with pytest.raises(InputError):  # the points, not the answer, are wrong
        assert_valid_quadrangulation([(0, 0), ("x", 1)], [])


def test_message_lists_the_first_problems_and_counts_all():
    # the big square holds the centre and has 4 points on its boundary
    message = failure(assert_valid_quadrangulation, GRID, [[0, 2, 8, 6]])
    described = message.split("\nReproduce with:\n")[0]
    first, counts, *rest = described.splitlines()
    assert first.startswith("Not a valid partial convex quadrangulation of 9 points (1 quad)")
    assert counts == "5 problems: point_inside 1, point_on_boundary 4"
    assert rest[-1] == " ... and 2 more"


def test_strict_duplicates():
    points = [(0, 0), (1, 0), (1, 1), (0, 1), (2, 0), (2, 1), (1, 0)]  # 6 repeats 1
    mixed = [[0, 1, 2, 3], [6, 4, 5, 2]]
    assert_valid_quadrangulation(points, mixed)  # merged: 6 is point 1
    message = failure(assert_valid_quadrangulation, points, mixed, strict_duplicates=True)
    assert "duplicate_point: points 1, 6 are equal" in message
    assert_valid_quadrangulation(points, [[0, 1, 2, 3], [1, 4, 5, 2]], strict_duplicates=True)
    assert_valid_quadrangulation(points, [[0, 6, 2, 3], [6, 4, 5, 2]], strict_duplicates=True)


# ------------------------------------------------------------------ mesh asserts


def test_mesh_passes_on_complete_mesh_and_names_what_is_missing():
    points = pointsets.random_uniform(40, seed=3)
    mesh = complete_mesh(quadrangulate(points, iterations=3, seed=0))
    assert_valid_mesh(points, mesh.quads, mesh.triangles)
    message = failure(assert_valid_mesh, points, mesh.quads, mesh.triangles[1:])
    assert "area_mismatch" in message
    message = failure(assert_valid_mesh, points, mesh.quads, [*mesh.triangles, mesh.triangles[0]])
    assert "duplicate_triangle" in message


def test_mesh_overlap_between_quad_and_triangle():
    square = [(0, 0), (2, 0), (2, 2), (0, 2)]
    message = failure(assert_valid_mesh, square, [[0, 1, 2, 3]], [[0, 1, 2]])
    assert "overlap" in message and "triangle row 0 = [0, 1, 2]" in message
    with pytest.raises(InputError):
        assert_valid_mesh(square, [[0, 1, 2, 3]], None)


# -------------------------------------------------------------- segment asserts


def brute_pairs(segments) -> list[tuple[int, int, str]]:
    """Every intersecting pair with its relation, by the independent oracle."""
    rows = segments.tolist() if isinstance(segments, np.ndarray) else segments
    exact = [[oracles.exact(v) for v in row] for row in rows]
    pairs = []
    for i, j in itertools.combinations(range(len(exact)), 2):
        a, b = exact[i][:2], exact[i][2:]
        c, d = exact[j][:2], exact[j][2:]
        relation = oracles.segment_relation(tuple(a), tuple(b), tuple(c), tuple(d))
        if relation != oracles.DISJOINT:
            pairs.append((i, j, RELATION_NAMES[relation]))
    return pairs


@settings(max_examples=60)
@given(hst.sampled_from(st.FORMS).flatmap(lambda form: st.segments(form=form)), hst.randoms())
def test_segment_claims_against_brute_force(segments, rng):
    truth = brute_pairs(segments)
    assert_segment_intersections(segments, truth)
    assert_segment_intersections(segments, [(j, i) for i, j, _ in reversed(truth)])
    if not truth:
        if len(segments) > 1:
            message = failure(assert_segment_intersections, segments, [(0, 1)])
            assert "not_intersecting: claim row 0: segments 0 and 1 do not meet" in message
        return
    k = rng.randrange(len(truth))
    i, j, relation = truth[k]
    message = failure(assert_segment_intersections, segments, truth[:k] + truth[k + 1 :])
    assert f"missing_pair: segments {i} and {j}" in message
    other = next(r for r in ("cross", "touch", "overlap") if r != relation)
    wrong = [*truth[:k], (i, j, other), *truth[k + 1 :]]
    message = failure(assert_segment_intersections, segments, wrong)
    assert f"wrong_relation: claim row {k} says segments {i} and {j} {other}" in message


def test_segment_claim_problems_are_named():
    segments = [[0, 0, 2, 2], [0, 2, 2, 0], [2, 2, 3, 2], [1, 1, 3, 3], [5, 5, 6, 5]]
    truth = [(0, 1, "cross"), (0, 2, "touch"), (0, 3, "overlap"), (1, 3, "touch"), (2, 3, "touch")]
    assert_segment_intersections(segments, truth)
    assert_segment_intersections(segments, [(i, j, Relation[r.upper()]) for i, j, r in truth])
    message = failure(assert_segment_intersections, segments, [*truth, (0, 4, "cross")])
    assert "not_intersecting: claim row 5: segments 0 and 4 do not meet" in message
    assert "segment 4 = (5, 5)-(6, 5)" in message
    message = failure(assert_segment_intersections, segments, [*truth, (1, 0, "cross")])
    assert "repeated_pair: claim rows 0 and 5 both name segments 0 and 1" in message
    for bad in [(0, 0, "cross"), (0, 9), (0, 1, "crosses"), "0 1", (0.0, 1), (0, 1, 2, 3)]:
        message = failure(assert_segment_intersections, segments, [*truth[1:], bad])
        assert "bad_claim: claim row 4" in message
    message = failure(assert_segment_intersections, segments, truth[:2] + truth[3:])
    assert "missing_pair: segments 0 and 3 overlap from (1, 1) to (2, 2): not claimed" in message


# -------------------------------------------------------------------- strategies


FAMILIES = {
    "grids": st.grids,
    "collinear": st.collinear,
    "cocircular": st.cocircular,
    "convex_position": st.convex_position,
    "with_duplicates": st.with_duplicates,
    "near_degenerate": st.near_degenerate,
    "huge": st.huge,
    "tiny": st.tiny,
    "double_circle": st.double_circle,
    "extreme": st.extreme,
    "point_sets": st.point_sets,
}
TYPES = {"int": int, "fraction": Fraction, "str": str}


def sized(name: str, form: str):
    """A family with bounds of its own (min 6, max 9: every family can draw 6 to 9)."""
    return FAMILIES[name](min_size=6, max_size=9, form=form)


@pytest.mark.parametrize("name", sorted(FAMILIES))
@pytest.mark.parametrize("form", st.FORMS)
def test_sizes_and_forms(name, form):
    @settings(max_examples=25)
    @given(sized(name, form))
    def check(points):
        assert 6 <= len(points) <= 9
        if form == "float64":
            assert isinstance(points, np.ndarray) and points.dtype == np.float64
            assert points.shape == (len(points), 2)
        else:
            assert all(len(p) == 2 for p in points)
            if form in TYPES:
                assert all(type(v) is TYPES[form] for p in points for v in p)
        exact = exact_points(points)
        if form == "int":  # the scaling keeps nothing fractional
            assert all(v.denominator == 1 for p in exact for v in p)

    check()


@pytest.mark.parametrize("form", st.FORMS)
@given(data=hst.data())
@settings(max_examples=20)
def test_collinear_is_collinear(form, data):
    points = exact_points(data.draw(st.collinear(form=form)))
    a = points[0]
    b = next((p for p in points if p != a), a)
    assert all(cross(a, b, c) == 0 for c in points)
    assert len(set(points)) == len(points)  # distinct on the line


def covered_by_lines(points, lines: int) -> bool:
    """Whether `lines` lines cover the points (brute force: the first point's line
    passes through one of the others, or through it alone)."""
    if not points:
        return True
    if lines == 0:
        return False
    p, rest = points[0], points[1:]
    if covered_by_lines(rest, lines - 1):
        return True
    return any(covered_by_lines([c for c in rest if cross(p, q, c) != 0], lines - 1) for q in rest)


@given(data=hst.data())
@settings(max_examples=20)
def test_few_lines_lie_on_at_most_max_lines_lines(data):
    strategy = st.collinear(max_lines=3, max_per_line=4, form="fraction")
    points = exact_points(data.draw(strategy))
    assert 3 <= len(points) <= 12
    assert covered_by_lines(points, 3)


@pytest.mark.parametrize("form", st.FORMS)
@given(data=hst.data())
@settings(max_examples=20)
def test_cocircular_is_cocircular(form, data):
    points = exact_points(data.draw(st.cocircular(form=form)))
    a, b, c = points[:3]
    assert cross(a, b, c) != 0

    def incircle(d):
        rows = [(p[0] - d[0], p[1] - d[1]) for p in (a, b, c)]
        m = [(x, y, x * x + y * y) for x, y in rows]
        return (
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        )

    assert all(incircle(d) == 0 for d in points[3:])
    assert len(set(points)) == len(points)


@pytest.mark.parametrize("form", st.FORMS)
@given(data=hst.data())
@settings(max_examples=20)
def test_convex_position_is_strictly_convex(form, data):
    points = exact_points(data.draw(st.convex_position(form=form)))
    assert len(set(points)) == len(points)
    assert strict_hull_size(points) == len(points)


@pytest.mark.parametrize("form", st.FORMS)
@given(data=hst.data())
@settings(max_examples=20)
def test_with_duplicates_repeats_points(form, data):
    points = exact_points(data.draw(st.with_duplicates(form=form)))
    assert len(set(points)) < len(points)


@given(st.with_duplicates(st.grids(form="int"), max_copies=2))
@settings(max_examples=20)
def test_with_duplicates_of_a_given_strategy(points):
    distinct = len(set(exact_points(points)))
    assert 1 <= len(points) - distinct <= 2


@pytest.mark.parametrize("form", st.FORMS)
@given(data=hst.data())
@settings(max_examples=20)
def test_grids_are_full_grids(form, data):
    points = exact_points(data.draw(st.grids(form=form)))
    xs, ys = {x for x, _ in points}, {y for _, y in points}
    assert set(points) == set(itertools.product(xs, ys))
    assert len(points) == len(xs) * len(ys) and min(len(xs), len(ys)) >= 2


@given(st.near_degenerate())
@settings(max_examples=40)
def test_near_degenerate_hugs_a_line(points):
    exact = exact_points(points)
    near = [abs(y - x) <= Fraction(2) ** -40 * max(1, abs(x)) for x, y in exact]
    assert sum(near) >= len(exact) - 2  # all but the (at most 2) points far off the line
    assert len(set(exact)) == len(exact)


def test_near_degenerate_breaks_float_orientation():
    def naive_wrong(points):
        P = points.tolist()
        for a, b, c in itertools.combinations(P, 3):
            det = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
            exact = cross(*(oracles.exact_point(p) for p in (a, b, c)))
            if (det > 0) - (det < 0) != (exact > 0) - (exact < 0):
                return True
        return False

    find(st.near_degenerate(), naive_wrong, settings=settings(max_examples=100, database=None))


@pytest.mark.parametrize("name, bound", [("huge", 1e29), ("tiny", 1e-29)])
@pytest.mark.parametrize("form", st.FORMS)
@given(data=hst.data())
@settings(max_examples=20)
def test_huge_and_tiny(name, bound, form, data):
    if form == "int":  # scaled to integers: magnitudes are not kept
        return
    points = exact_points(data.draw(FAMILIES[name](form=form)))
    if name == "huge":
        scaled = [min(abs(x), abs(y)) >= bound for x, y in points]
    else:
        scaled = [max(abs(x), abs(y)) <= bound for x, y in points]
    assert sum(scaled) >= len(points) - 1  # at most one point at another scale


@given(data=hst.data())
@settings(max_examples=20)
def test_double_circle_has_half_its_points_on_the_hull(data):
    points = exact_points(data.draw(st.double_circle(max_size=40, form="fraction")))
    assert strict_hull_size(points) == math.ceil(len(points) / 2)


@given(st.extreme(form="fraction"))
@settings(max_examples=20)
def test_extreme_is_a_similar_copy_of_the_paper_set(points):
    exact = exact_points(points)
    reference = [(Fraction(x), Fraction(y)) for x, y in pointsets.extreme(len(exact)).tolist()]
    # one scale and one shift map the paper's points onto the drawn ones
    (a, b), (c, d) = exact[0], exact[1]
    (p, q), (r, s) = reference[0], reference[1]
    scale = (c - a) / (r - p) if r != p else (d - b) / (s - q)
    assert all(
        (x - a, y - b) == (scale * (u - p), scale * (v - q))
        for (x, y), (u, v) in zip(exact, reference, strict=True)
    )


def test_rationals_have_no_float_form():
    with pytest.raises(InputError, match="no float"):
        st.rationals(form="float64")
    points = find(st.rationals(), lambda p: any(v.denominator % 2 for q in p for v in q))
    assert all(isinstance(v, Fraction) for p in points for v in p)


def test_bad_arguments_raise_input_error():
    with pytest.raises(InputError, match="form"):
        st.grids(form="float32")
    with pytest.raises(InputError, match="leaves none"):
        st.cocircular(min_size=400, max_size=500)
    with pytest.raises(InputError, match="grid"):
        st.grids(min_size=7, max_size=7)


@pytest.mark.parametrize("form", st.FORMS)
def test_segments_shapes_and_features(form):
    @settings(max_examples=25)
    @given(st.segments(min_size=2, max_size=5, form=form))
    def check(segments):
        assert 2 <= len(segments) <= 5
        if form == "float64":
            assert segments.shape == (len(segments), 4)
        else:
            assert all(len(row) == 4 for row in segments)

    check()

    def rows(segments):
        return [[oracles.exact(v) for v in row] for row in np.asarray(segments, dtype=object)]

    def shared_endpoint(s):
        ends = [tuple(r[:2]) for r in rows(s)] + [tuple(r[2:]) for r in rows(s)]
        return len(set(ends)) < len(ends) and all(r[:2] != r[2:] for r in rows(s))

    features = {
        "zero length": lambda s: any(r[:2] == r[2:] for r in rows(s)),
        "vertical": lambda s: any(r[0] == r[2] and r[1] != r[3] for r in rows(s)),
        "overlap": lambda s: any(rel == "overlap" for _, _, rel in brute_pairs(s)),
        "shared endpoint": shared_endpoint,
    }
    for feature in features.values():
        find(st.segments(form=form), feature, settings=settings(max_examples=200, database=None))


def test_importing_the_kit_does_not_import_hypothesis():
    code = (
        "import sys, exactquads.testing as t\n"
        "assert 'hypothesis' not in sys.modules\n"
        "t.strategies\n"
        "assert 'hypothesis' in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


# ---------------------------------------------------- distinct= and flat= options

OPTION_FAMILIES = [name for name in FAMILIES if name != "with_duplicates"] + ["rationals"]


def oracle_flat(points) -> bool:
    exact = list(dict.fromkeys(exact_points(points)))
    return all(cross(exact[0], exact[1], c) == 0 for c in exact[2:])


def family(name: str, **options):
    if name == "rationals":
        return st.rationals(form="fraction", **options)
    if name == "collinear" and options.get("flat") == "forbid":
        options["max_lines"] = 3
    return FAMILIES[name](**options)


@pytest.mark.parametrize("name", OPTION_FAMILIES)
def test_distinct_draws_no_repeated_point(name):
    @settings(max_examples=15)
    @given(family(name, distinct=True))
    def check(points):
        exact = exact_points(points)
        assert len(set(exact)) == len(exact)

    check()


@pytest.mark.parametrize("name", OPTION_FAMILIES)
def test_flat_forbid_draws_no_flat_set(name):
    @settings(max_examples=15)
    @given(family(name, flat="forbid"))
    def check(points):
        assert not oracle_flat(points)

    check()


@pytest.mark.parametrize(
    "strategy",
    [
        lambda: st.collinear(flat="only", max_lines=3),
        lambda: st.point_sets(flat="only", form="mixed"),
        lambda: st.point_sets(flat="only", distinct=True),
        lambda: st.with_duplicates(flat="only"),
        lambda: st.with_duplicates(st.collinear(form="int"), flat="only"),
    ],
)
def test_flat_only_draws_flat_sets(strategy):
    @settings(max_examples=15)
    @given(strategy())
    def check(points):
        assert oracle_flat(points)

    check()


def exact_segments(segments) -> list[tuple[tuple[Fraction, Fraction], ...]]:
    rows = segments.tolist() if isinstance(segments, np.ndarray) else segments
    return [(oracles.exact_point(row[:2]), oracles.exact_point(row[2:])) for row in map(list, rows)]


def oracle_segments_flat(segments) -> bool:
    ends = list(dict.fromkeys(e for seg in exact_segments(segments) for e in seg))
    return all(cross(ends[0], ends[1], c) == 0 for c in ends[2:])


@pytest.mark.parametrize("form", ["float64", "fraction", "mixed"])
def test_segments_options(form):
    @settings(max_examples=15)
    @given(st.segments(form=form, distinct=True), st.segments(form=form, flat="only"))
    def check(distinct, flat):
        keys = [frozenset(seg) for seg in exact_segments(distinct)]
        assert len(distinct) >= 1 and len(set(keys)) == len(keys)
        assert oracle_segments_flat(flat)

    @settings(max_examples=15)
    @given(st.segments(form=form, flat="forbid", distinct=True))
    def check_forbid(segments):
        assert not oracle_segments_flat(segments)

    check()
    check_forbid()


def test_segments_on_a_line_overlap_repeat_and_shrink():
    # the flat family is not a set of disjoint pieces: it draws what sweeps get wrong
    drawn = find(
        st.segments(flat="only", form="fraction", min_size=3),
        lambda s: (
            len({frozenset(g) for g in exact_segments(s)}) < len(s)
            and any(a == b for a, b in exact_segments(s))
        ),
    )
    assert oracle_segments_flat(drawn)


def test_with_duplicates_and_flat_forbid_of_a_given_strategy():
    @settings(max_examples=15)
    @given(st.with_duplicates(st.grids(form="fraction"), flat="forbid"))
    def check(points):
        exact = exact_points(points)
        assert len(set(exact)) < len(exact) and not oracle_flat(points)

    check()


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: st.grids(flat="only"), "rarely or never draws a flat set"),
        (lambda: st.cocircular(flat="only"), "rarely or never"),
        (lambda: st.collinear(flat="forbid"), "flat='forbid' leaves nothing"),
        (lambda: st.with_duplicates(distinct=True), "always repeats points"),
        (lambda: st.point_sets(flat="sometimes"), "flat must be one of allow, forbid, only"),
        (lambda: st.huge(distinct=1), "distinct must be True or False"),
        (lambda: st.segments(flat="never"), "flat must be one of allow, forbid, only"),
        (lambda: st.segments(distinct="yes"), "distinct must be True or False"),
    ],
)
def test_impossible_options_raise_input_error(make, match):
    with pytest.raises(InputError, match=match):
        make()
