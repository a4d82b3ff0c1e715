"""The proven optimum against brute force over every subset of valid quads.

The oracle here never calls exactquads: valid quads are the 4-subsets in
strictly convex position (oracles.convex_order) with no other point in the
closed quad (oracles.locate), two quads conflict unless an edge of one has
the other in its closed outer half-plane (convex polygons with disjoint
interiors are separated by an edge line), and the largest conflict-free
subset is found by exhaustive branching, all in Fractions.
"""

from __future__ import annotations

import itertools
import json
import math
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import convex_order, exact_point, locate, orient_fraction

from exactquads import InputError, certify, optimum
from exactquads.bound_certificate import FORMAT, check_bound_certificate
from exactquads.optimum import maximum_quadrangulation
from exactquads.paper import pointsets
from exactquads.quads.allquads import all_valid_quads
from exactquads.testing.bound import assert_bound_certificate
from exactquads.testing.strategies import grids, lattice_circle, point_sets

MAX_N = 10


def _distinct(points):
    """Exact distinct points, in first-occurrence order."""
    return list(dict.fromkeys(exact_point(p) for p in points))


def _valid_quads(pts):
    found = []
    for four in itertools.combinations(range(len(pts)), 4):
        order = convex_order([pts[i] for i in four])
        if order is None:
            continue
        polygon = [pts[four[i]] for i in order]
        others = (p for k, p in enumerate(pts) if k not in four)
        if all(locate(polygon, p) < 0 for p in others):
            found.append(polygon)
    return found


def _separated(a, b) -> bool:
    """Disjoint interiors: some edge of one polygon has the other on its closed right."""
    for p, q in ((a, b), (b, a)):
        for i in range(len(p)):
            u, v = p[i], p[(i + 1) % len(p)]
            if all(orient_fraction(u, v, w) <= 0 for w in q):
                return True
    return False


def _brute_force_maximum(pts) -> int:
    quads = _valid_quads(pts)
    conflicts = [
        sum(1 << j for j, other in enumerate(quads) if j != i and not _separated(quad, other))
        for i, quad in enumerate(quads)
    ]

    def best(candidates: int) -> int:
        if candidates == 0:
            return 0
        i = (candidates & -candidates).bit_length() - 1
        rest = candidates & ~(1 << i)
        take = 1 + best(rest & ~conflicts[i])
        if take > rest.bit_count():  # excluding i cannot do better
            return take
        return max(take, best(rest))

    return best((1 << len(quads)) - 1)


def _floor_q(pts) -> int:
    """floor(n - h/2 - 1) with h counted by brute force (0 when collinear)."""
    return _two_q(pts) // 2


def _two_q(pts) -> int:
    """2n - h - 2 with h counted by brute force (0 when collinear or n < 3)."""
    n = len(pts)
    on_hull = 0
    for p in pts:
        # p is on the hull boundary iff some line through p has every point on one side
        if any(
            all(orient_fraction(p, q, r) >= 0 for r in pts)
            or all(orient_fraction(p, q, r) <= 0 for r in pts)
            for q in pts
            if q != p
        ):
            on_hull += 1
    flat = all(orient_fraction(*three) == 0 for three in itertools.combinations(pts, 3))
    return 0 if flat or n < 3 else 2 * n - on_hull - 2


def _check_against_brute_force(points, **options) -> None:
    pts = _distinct(points)
    if len(pts) < 4:  # quadrangulate's rule
        with pytest.raises(InputError, match="at least 4 distinct points"):
            maximum_quadrangulation(points, time_limit=60, **options)
        return
    result = maximum_quadrangulation(points, time_limit=60, certificate=True, **options)
    check = check_bound_certificate(points, json.loads(json.dumps(result.stats["certificate"])))
    assert certify(points, result.quads).valid
    found = [[exact_point(points[i]) for i in row] for row in result.quads.tolist()]
    assert all(convex_order(quad) is not None for quad in found)
    assert all(_separated(a, b) for a, b in itertools.combinations(found, 2))
    maximum = _brute_force_maximum(pts)
    stats = result.stats
    assert stats["bound"] >= maximum  # the bound is a bound
    assert stats["bound"] <= _floor_q(pts)
    if stats["status"] == "optimal":  # re-checked: equal to the brute-force maximum
        assert len(result.quads) == stats["bound"] == maximum
        # and what it rests on holds independently
        if stats["proven_by"] == "counting-bound":
            assert maximum == _floor_q(pts)
        elif stats["proven_by"] == "exact-dual-bound":
            assert math.floor(stats["proof"]["lp"]["bound"]) == maximum
        else:
            assert stats["proven_by"] == "milp"
    else:
        assert stats["proven_by"] is None
    assert len(result.quads) == maximum  # small sets are always proven
    assert stats["gap"] == stats["bound"] - len(result.quads)
    # the certificate proves a bound, and the claimed one unless it rests on HiGHS
    assert check.bound >= maximum and check.claimed == stats["bound"]
    assert check.valid == (check.bound == maximum)
    assert check.valid or stats["proof"]["bound_by"] == "milp"
    two_q = _two_q(pts)
    full = "exists" if two_q and 2 * maximum == two_q else "impossible"
    assert stats["full"] == full


@st.composite
def small_sets(draw: st.DrawFn):
    """At most MAX_N distinct points: lattice clouds, grids, lines, circles, duplicates."""
    family = draw(
        st.one_of(
            st.lists(st.tuples(st.integers(0, 4), st.integers(0, 4)), min_size=4, max_size=14),
            grids(min_size=4, max_size=MAX_N, max_side=5, form="int"),
            point_sets(min_size=4, max_size=MAX_N),
            st.lists(st.sampled_from(lattice_circle(1105)), min_size=4, max_size=MAX_N),
        )
    )
    points = list(family)
    kept, seen = [], set()
    for p in points:  # keep duplicates, but at most MAX_N distinct points
        key = exact_point(p)
        if key in seen or len(seen) < MAX_N:
            seen.add(key)
            kept.append(p)
    copies = draw(st.integers(0, 2))
    kept += [kept[draw(st.integers(0, len(kept) - 1))] for _ in range(copies)]
    return kept


@settings(max_examples=30)
@given(small_sets())
def test_proof_path_equals_brute_force(points):
    # an empty start forces the LP bound and the search (no shortcut by the start)
    _check_against_brute_force(points, start=np.zeros((0, 4), dtype=np.int64))


@settings(max_examples=15)
@given(small_sets())
def test_default_start_equals_brute_force(points):
    _check_against_brute_force(points)


@settings(max_examples=15)
@given(st.lists(st.sampled_from(lattice_circle(1105)), min_size=4, max_size=16, unique=True))
def test_convex_position_is_the_closed_form(points):
    pts = _distinct(points)
    result = maximum_quadrangulation(points, start=np.zeros((0, 4), dtype=np.int64))
    assert certify(points, result.quads).valid
    assert len(result.quads) == result.stats["bound"] == (len(pts) - 2) // 2 == _floor_q(pts)
    assert result.stats["status"] == "optimal"


def test_never_fewer_than_the_start():
    # a 3 x 3 grid: four unit squares; a start of two of them must come back as four
    grid = [(x, y) for x in range(3) for y in range(3)]
    start = [[0, 3, 4, 1], [4, 7, 8, 5]]
    result = maximum_quadrangulation(grid, start=start, time_limit=30)
    assert len(result.quads) == 4 and result.stats["start"] >= 2
    assert result.stats["status"] == "optimal"
    assert json.loads(json.dumps(result.to_json()))["bound"] == 4


def test_bad_start_is_refused():
    grid = [(x, y) for x in range(3) for y in range(3)]
    with pytest.raises(InputError, match="start"):
        maximum_quadrangulation(grid, start=[[0, 2, 8, 6]])  # holds points: not valid


@pytest.mark.parametrize("limit", [-1.0, -0.001, math.nan, math.inf, -math.inf, "soon"])
def test_bad_time_limit(limit):
    with pytest.raises(InputError, match="time_limit"):
        maximum_quadrangulation([(0, 0), (1, 0), (1, 1), (0, 1)], time_limit=limit)


def test_collinear_points_have_no_quads():
    result = maximum_quadrangulation([(0, 0), (1, 1), (2, 2), (3, 3), (5, 5)])
    assert len(result.quads) == 0 and result.stats["bound"] == 0
    assert result.stats["status"] == "optimal"


@pytest.mark.parametrize("points", [[(0, 0), (1, 0), (0, 1)], [(1, 1)] * 100])
def test_fewer_than_four_distinct_points_are_refused_as_by_quadrangulate(points):
    with pytest.raises(InputError, match="at least 4 distinct points"):
        maximum_quadrangulation(points)


@pytest.mark.parametrize(
    "knob",
    [
        # PDLP's duals (the path of large formulations) and a master of the faces it uses
        pytest.param("_IPM_FACES", id="the_first_order_lp"),
        # no target MILPs: the answer comes from retiling regions of the start's tiling alone
        pytest.param("_SEARCH_COLUMNS", id="region_searches_from_a_bare_triangulation"),
    ],
)
@settings(max_examples=15)
@given(points=small_sets())
def test_a_path_of_large_formulations_equals_brute_force(knob, points):
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(optimum, knob, 0)
        _check_against_brute_force(points, start=np.zeros((0, 4), dtype=np.int64))


def test_region_searches_from_a_bare_triangulation_of_60_points():
    # how many they find depends on the time they get: only what must hold is checked
    points = pointsets.random_uniform(60, seed=1)
    proven = maximum_quadrangulation(points, time_limit=60)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(optimum, "_SEARCH_COLUMNS", 0)
        found = maximum_quadrangulation(points, start=np.zeros((0, 4)), time_limit=10)
    assert proven.stats["status"] == "optimal" and certify(points, found.quads).valid
    stage = found.stats["proof"]["stages"][0]
    assert stage["over"] == "regions" and stage["regions"] > 0
    assert 0 < stage["gained"] == len(found.quads) <= len(proven.quads)


def _certificate(points):
    result = maximum_quadrangulation(points, start=[], time_limit=60, certificate=True)
    return json.loads(json.dumps(result.stats["certificate"]))


def test_a_tampered_certificate_is_rejected():
    points = pointsets.random_uniform(12, seed=7)
    data = _certificate(points)
    assert check_bound_certificate(points, data).valid
    assert data["claim"]["proven_by"] == "exact-dual-bound" and data["positive_faces"]
    left_out = {**data, "positive_faces": data["positive_faces"][1:]}
    assert "left out" in check_bound_certificate(points, left_out).message
    changed = json.loads(json.dumps(data))
    changed["side_duals"][0][2] += data["scale"]  # one dual changed by 1
    assert not check_bound_certificate(points, changed).valid
    lower = {**data, "claim": {**data["claim"], "bound": data["claim"]["bound"] - 1}}
    assert "not the claimed" in check_bound_certificate(points, lower).message
    assert not check_bound_certificate(points, {**data, "total": data["total"] - 1}).valid
    other = pointsets.random_uniform(12, seed=4)  # the same certificate, other points
    assert not check_bound_certificate(other, data).valid


@pytest.mark.parametrize("claim", [{"bound": "12"}, {"bound": 1.5}, {}, [3], None])
def test_a_malformed_claim_is_an_input_error(claim):
    points = pointsets.random_uniform(12, seed=7)
    data = {**_certificate(points), "claim": claim}
    with pytest.raises(InputError, match="claim must hold an integer bound"):
        check_bound_certificate(points, data)


def test_a_face_left_out_is_rejected():
    # y = 0, mu = 0: every valid quad has reduced cost 1, so all must be listed
    points = pointsets.random_uniform(10, seed=1)
    quads = all_valid_quads(points)
    data = {
        "format": FORMAT, "claim": {"bound": len(quads)}, "checkable": True,
        "two_q": _two_q(_distinct(points)), "scale": 1, "count_dual": 0, "side_duals": [],
        "positive_faces": [[*q, 1] for q in quads.tolist()], "total": len(quads),
    }  # fmt: skip
    assert check_bound_certificate(points, data).valid
    left_out = {**data, "positive_faces": data["positive_faces"][1:]}
    check = check_bound_certificate(points, left_out)
    assert not check.valid and "left out" in check.message
    with pytest.raises(InputError, match="bound certificate"):
        check_bound_certificate(points, {**data, "scale": 0})


def test_assert_bound_certificate():
    points = pointsets.random_uniform(12, seed=3)
    data = _certificate(points)
    assert_bound_certificate(points, data, at_most=data["claim"]["bound"])
    with pytest.raises(AssertionError, match="does not hold"):
        assert_bound_certificate(points, {**data, "total": 0})


def test_a_slow_start_is_stopped_at_its_share(monkeypatch):
    # the richer start runs in a child process stopped at its share of the limit
    import exactquads.optimum as optimum

    original = optimum.untiled_quadrangulate

    def slow(points, **options):
        if options.get("candidates") == "both":
            time.sleep(600)
        return original(points, **options)

    monkeypatch.setattr(optimum, "untiled_quadrangulate", slow)
    points = pointsets.random_uniform(24, seed=2)
    clock = time.perf_counter()
    result = maximum_quadrangulation(points, time_limit=10)
    assert time.perf_counter() - clock < 20  # not 600
    assert len(result.quads) >= len(original(points, iterations=100, seed=result.seed).quads)


def test_out_of_time_listing_faces_keeps_the_answer_and_the_counting_bound(monkeypatch):
    monkeypatch.setattr(optimum, "_ENUMERATE_SHARE", 0.0)
    points = pointsets.random_uniform(20, seed=5)
    result = maximum_quadrangulation(points, start=[], time_limit=30, certificate=True)
    proof = result.stats["proof"]
    assert proof["method"] == "out of time listing the faces"
    assert result.stats["bound"] == _floor_q(_distinct(points)) >= len(result.quads)
    assert check_bound_certificate(points, result.stats["certificate"]).bound == result.bound
