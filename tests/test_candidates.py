"""Candidate quads: exact projection, K liftings, dedup, statistics, DT pairing.

Every returned quad is checked by the Fraction/int brute force of
tests/test_validity.py (written independently of the library), and
completeness is checked against the tetrahedra CGAL gives for the same heights.
"""

from __future__ import annotations

import itertools
import json
import math
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads.errors import InputError
from exactquads.geometry.image import float_image
from exactquads.geometry.points import as_point_set
from exactquads.paper import pointsets
from exactquads.quads import candidates, cgal, closest_pair, distinct, lifting, quadkeys
from exactquads.quads.allquads import all_valid_quads
from exactquads.quads.candidates import candidate_quads
from exactquads.quads.classification import Projection
from exactquads.quads.pairs import pairing_candidates
from exactquads.quads.projection import project_tetrahedra
from exactquads.quads.tetra import STAT_NAMES, tetra_candidates
from exactquads.testing.strategies import (
    cocircular,
    collinear,
    grids,
    in_route,
    point_sets,
    with_duplicates,
)
from tests.test_validity import (
    all_quads,
    brute_convex_order,
    brute_valid,
    distinct_coordinates,
    turn,
)

small_sets = st.one_of(
    point_sets(form="mixed"),
    grids(max_side=4, form="int"),
    collinear(max_lines=3, max_per_line=4, form="fraction"),
    cocircular(form="int"),
    with_duplicates(grids(max_side=3, form="int")),
).map(lambda points: points[:9])


def brute_kind(P, quad) -> Projection:
    if any(turn(P[a], P[b], P[c]) == 0 for a, b, c in itertools.combinations(quad, 3)):
        return Projection.DEGENERATE
    return Projection.QUAD if brute_convex_order(P, quad) else Projection.TRIANGLE


def assert_canonical_ccw(P, quads):
    for q in quads.tolist():
        assert q[0] == min(q)
        assert all(turn(P[q[i]], P[q[(i + 1) % 4]], P[q[(i + 2) % 4]]) > 0 for i in range(4))


def lifted(ps, heights):
    """The float lift tetra_candidates builds from caller heights (documented units)."""
    factor = float(Fraction(1) / ps.unit)
    return np.column_stack([ps.floats, np.asarray(heights, float)[ps.original] * factor])


def counts(result):
    """Statistics without the timings (which differ run to run)."""
    rows = [
        {k: v for k, v in row.items() if not k.startswith("seconds")}
        for row in result.per_iteration
    ]
    return rows, result.stats["totals"]


# ---------------------------------------------------------------- projection


@settings(max_examples=100)
@given(small_sets, st.sampled_from([1, 1, 2, 3]), st.integers(0, 2**32))
def test_projection_matches_brute_force(points, route, shuffle):
    points = in_route(points, route)
    ps = as_point_set(points).distinct_view
    P = distinct_coordinates(points, ps)
    rows = all_quads(ps.n)
    if len(rows) == 0:
        return
    rows = np.random.default_rng(shuffle).permuted(rows, axis=1)  # any vertex order
    kinds, quads = project_tetrahedra(ps, rows)
    expected = [brute_kind(P, tuple(r)) for r in rows.tolist()]
    assert kinds.tolist() == [int(k) for k in expected]
    chosen = rows[kinds == Projection.QUAD]
    assert [sorted(q) for q in quads.tolist()] == [sorted(q) for q in chosen.tolist()]
    assert_canonical_ccw(P, quads)


@pytest.mark.parametrize("top", [2**25 - 1, 2**25, 2**30 - 1])
def test_projection_near_degenerate_at_the_route_limits(top):
    # nearly collinear points spanning [0, top]: float64 determinants below
    # 2**25, int64 below 2**30 (the largest values the bounds allow)
    rng = np.random.default_rng(top % 997)
    k = rng.integers(0, 2**20, 12).tolist()
    d = rng.integers(-2, 3, 12).tolist()
    points = [(0, 0), (top, top), (0, top), (top, 0)]
    points += [
        (top * a // 2**20, min(max(top * a // 2**20 + b, 0), top))
        for a, b in zip(k, d, strict=True)
    ]
    ps = as_point_set(points).distinct_view
    assert int(ps.ints.max()) == top
    P = distinct_coordinates(points, ps)
    rows = np.random.default_rng(1).permuted(all_quads(ps.n), axis=1)
    kinds, quads = project_tetrahedra(ps, rows)
    assert kinds.tolist() == [int(brute_kind(P, tuple(r))) for r in rows.tolist()]
    assert_canonical_ccw(P, quads)


def test_projection_examples_and_errors():
    ps = as_point_set([(0, 0), (4, 0), (4, 4), (0, 4), (3, 1), (2, 0), (6, 0)])
    kinds, quads = project_tetrahedra(ps, [[3, 2, 1, 0], [0, 1, 2, 4], [0, 1, 2, 5], [0, 5, 1, 6]])
    assert kinds.tolist() == [
        Projection.QUAD,
        Projection.TRIANGLE,
        Projection.DEGENERATE,
        Projection.DEGENERATE,
    ]
    assert quads.tolist() == [[0, 1, 2, 3]]
    with pytest.raises(InputError, match="row 1, position 3: index 7"):
        project_tetrahedra(ps, [[0, 1, 2, 3], [0, 1, 2, 7]])
    with pytest.raises(InputError, match=r"\(m, 4\)"):
        project_tetrahedra(ps, [[0, 1, 2]])
    kinds, quads = project_tetrahedra(ps, np.zeros((0, 4), dtype=np.int64))
    assert kinds.shape == (0,) and quads.shape == (0, 4)


# ---------------------------------------------------------------- tetra candidates


@settings(max_examples=100)
@given(small_sets, st.sampled_from([1, 1, 2, 3]), st.integers(0, 2**32), st.integers(1, 3))
def test_tetra_candidates_are_exactly_the_valid_projected_tetrahedra(points, route, seed, k):
    points = in_route(points, route)
    ps = as_point_set(points).distinct_view
    P = distinct_coordinates(points, ps)
    span = float(max(max(abs(x), abs(y)) for x, y in P) or 1) * float(ps.unit)
    rng = np.random.default_rng(seed)
    heights = [rng.random(ps.n_input) * span for _ in range(k)]
    result = tetra_candidates(points, heights=heights)

    valid = {q for q in itertools.combinations(range(ps.n), 4) if brute_valid(P, q)}
    seen: set[tuple[int, ...]] = set()
    first: dict[tuple[int, ...], int] = {}
    for i, h in enumerate(heights):
        tetra = {tuple(sorted(t)) for t in cgal.delaunay_tetrahedra(lifted(ps, h)).tolist()}
        row = result.per_iteration[i]
        assert row["tetrahedra"] == len(tetra)
        kinds = [brute_kind(P, t) for t in tetra]
        assert row["quads"] == kinds.count(Projection.QUAD)
        assert row["triangles"] == kinds.count(Projection.TRIANGLE)
        assert row["degenerate"] == kinds.count(Projection.DEGENERATE)
        assert row["valid"] == len(tetra & valid)
        assert row["quads_with_points"] == row["quads"] - row["valid"]
        assert row["new_valid"] == len((tetra & valid) - seen)
        for t in tetra - seen:
            first[t] = i
        seen |= tetra
    # the caller's indices: the first row of each distinct point
    assert np.isin(result.quads, ps.original).all()
    quads = ps.inverse[result.quads]
    returned = [tuple(sorted(q)) for q in quads.tolist()]
    assert set(returned) == valid & seen
    assert len(returned) == len(set(returned))
    assert result.first_iteration.tolist() == [first[q] for q in returned]
    assert_canonical_ccw(P, quads)
    assert result.quads.tolist() == sorted(result.quads.tolist())


def test_seed_recipe_is_spawned_children():
    """Iteration i uses default_rng(SeedSequence(seed).spawn(K)[i]) for its heights."""
    rng = np.random.default_rng(5)
    cells = rng.choice(np.arange(2, 1600), 120, replace=False)
    points = np.concatenate([[[0, 0], [0, 1]], np.column_stack([cells // 40, cells % 40])])
    ps = as_point_set(points).distinct_view
    assert ps.unit == 1 and ps.n == ps.n_input
    c = math.sqrt(closest_pair.closest_pair_squared(ps.ints))
    children = np.random.SeedSequence(2024).spawn(4)
    heights = [
        lifting.random_heights(ps.n, c, np.random.default_rng(s), scale=2.5) for s in children
    ]
    by_seed = tetra_candidates(ps, iterations=4, seed=2024, height_scale=2.5)
    by_heights = tetra_candidates(ps, heights=heights)
    assert np.array_equal(by_seed.quads, by_heights.quads)
    assert np.array_equal(by_seed.first_iteration, by_heights.first_iteration)
    assert counts(by_seed)[0] == counts(by_heights)[0]
    assert by_seed.stats["seed"] == 2024
    other = tetra_candidates(ps, iterations=4, seed=2025, height_scale=2.5)
    assert not np.array_equal(other.quads, by_seed.quads)


def test_executors_give_the_serial_output(monkeypatch):
    rng = np.random.default_rng(8)
    points = rng.random((300, 2))
    monkeypatch.setattr(distinct, "_VALIDITY_CHUNK", 500)  # validity through the pool too
    serial = tetra_candidates(points, iterations=4, seed=11)
    assert serial.stats["totals"]["candidates"] > 1500
    with ThreadPoolExecutor(2) as threads:
        threaded = tetra_candidates(points, iterations=4, seed=11, executor=threads)
    with ProcessPoolExecutor(2) as processes:
        forked = tetra_candidates(points, iterations=4, seed=11, executor=processes)
    for other in (threaded, forked):
        assert np.array_equal(serial.quads, other.quads)
        assert np.array_equal(serial.first_iteration, other.first_iteration)
        assert counts(serial) == counts(other)


def test_batched_merging_does_not_change_the_output(monkeypatch):
    points = np.random.default_rng(4).random((200, 2))
    whole = tetra_candidates(points, iterations=6, seed=3)
    monkeypatch.setattr(distinct, "_MERGE_ROWS", 50)  # merge after (almost) every iteration
    batched = tetra_candidates(points, iterations=6, seed=3)
    assert np.array_equal(whole.quads, batched.quads)
    assert np.array_equal(whole.first_iteration, batched.first_iteration)
    assert counts(whole) == counts(batched)
    assert sum(r["new_valid"] for r in whole.per_iteration[1:]) > 0


@pytest.mark.parametrize("route", ["set key", "lexicographic", "row key, unpacked"])
@pytest.mark.parametrize("merge_rows", [50, 1 << 20])
def test_every_dedup_route_gives_the_same_output(monkeypatch, route, merge_rows):
    """The keyed set (row key up to 55,108 points, packed with the iteration
    while n**4 K < 2**63; 4-set rank up to 121,977) and the lexicographic
    re-sort (beyond) agree, merged once or per iteration."""
    points = np.random.default_rng(6).integers(0, 12, (150, 2))  # duplicates, collinear
    whole = tetra_candidates(points, iterations=5, seed=2)
    monkeypatch.setattr(distinct, "_MERGE_ROWS", merge_rows)
    if route == "set key":
        monkeypatch.setattr(quadkeys, "LEX_KEY_POINTS", 0)
    elif route == "row key, unpacked":  # the default packs key * K + iteration
        monkeypatch.setattr(distinct, "_PACKED_LIMIT", 0)
    else:
        monkeypatch.setattr(quadkeys, "SET_KEY_POINTS", 0)
    other = tetra_candidates(points, iterations=5, seed=2)
    assert np.array_equal(whole.quads, other.quads)
    assert np.array_equal(whole.first_iteration, other.first_iteration)
    assert counts(whole) == counts(other)
    assert whole.stats["totals"] == other.stats["totals"]


def test_quad_keys_are_injective_and_ordered():
    from itertools import combinations

    n = 9
    rows = np.array([[a, b, c, d] for a, b, c, d in combinations(range(n), 4)])
    rows = np.concatenate([rows, rows[:, [0, 3, 2, 1]], rows[:, [0, 2, 3, 1]]])
    keys = quadkeys.quad_keys(rows, n)
    order = np.lexsort(rows.T[::-1])
    assert len(set(keys.tolist())) == len(rows)
    assert (np.diff(keys[order]) > 0).all()  # row order
    ranks = quadkeys.quad_keys(rows, quadkeys.SET_KEY_POINTS)  # 4-set ranks
    assert len(set(ranks.tolist())) == len(rows) // 3
    biggest = np.array([[0, 1, 2, 3], [quadkeys.SET_KEY_POINTS - k for k in (4, 1, 3, 2)]])
    top = quadkeys.quad_keys(biggest, quadkeys.SET_KEY_POINTS)
    assert top.tolist() == [0, math.comb(quadkeys.SET_KEY_POINTS, 4) - 1]
    assert top[1] < 2**63 - 1


def test_statistics_add_up_and_quads_are_valid():
    rng = np.random.default_rng(3)
    points = rng.integers(0, 25, (400, 2))  # many collinear and cocircular points
    ps = as_point_set(points).distinct_view
    seen = []
    result = tetra_candidates(
        points, iterations=5, seed=1, progress=lambda done, total: seen.append((done, total))
    )
    assert seen == [(i, 5) for i in range(1, 6)]
    rows = result.per_iteration
    assert [sorted(r) for r in rows] == [sorted(STAT_NAMES)] * 5
    for r in rows:
        assert r["triangles"] + r["degenerate"] + r["quads"] == r["tetrahedra"] > 0
        assert r["valid"] + r["quads_with_points"] == r["quads"]
    assert rows[0]["new_valid"] == rows[0]["valid"]
    assert sum(r["new_valid"] for r in rows) == len(result.quads)
    assert np.bincount(result.first_iteration, minlength=5).tolist() == [
        r["new_valid"] for r in rows
    ]
    totals = result.stats["totals"]
    assert totals["valid"] == len(result.quads)
    assert totals["tetrahedra"] == sum(r["tetrahedra"] for r in rows)
    assert set(result.timings) >= {"cgal", "projection", "validity", "dedup"}
    P = distinct_coordinates(points.tolist(), ps)
    sample = rng.choice(len(result.quads), 60, replace=False)
    assert np.isin(result.quads, ps.original).all()  # the caller's rows (first of each point)
    assert all(brute_valid(P, tuple(q)) for q in ps.inverse[result.quads[sample]].tolist())
    assert_canonical_ccw(P, ps.inverse[result.quads[sample]])
    as_json = json.loads(json.dumps(result.to_json()))
    assert as_json["quads"] == result.quads.tolist()


def test_degenerate_inputs_give_no_quads_and_no_errors():
    line = [(k, 3 * k - 1) for k in range(10)]
    result = tetra_candidates(line, iterations=2, seed=0)
    assert result.quads.shape == (0, 4)
    assert [r["tetrahedra"] for r in result.per_iteration] == [0, 0]
    three = tetra_candidates([(0, 0), (1, 0), (0, 1)], iterations=3, seed=0)
    assert three.quads.shape == (0, 4) and len(three.per_iteration) == 3
    # duplicates: only the first copy's height counts
    square = [(0, 0), (1, 0), (1, 1), (0, 1), (1, 0)]
    low = tetra_candidates(square, heights=[0.1, 0.2, 0.3, 0.4, 0.5])
    high = tetra_candidates(square, heights=[0.1, 0.2, 0.3, 0.4, 9.0])
    assert low.quads.tolist() == high.quads.tolist() == [[0, 1, 2, 3]]


def test_bad_arguments_raise_input_error():
    square = [(0, 0), (1, 0), (1, 1), (0, 1), (3, 3)]
    for iterations in (0, -2, True, 2.5):
        with pytest.raises(InputError, match="iterations"):
            tetra_candidates(square, iterations=iterations)
    for scale in (0, -1.0, float("nan"), "big"):
        with pytest.raises(InputError, match="height_scale"):
            tetra_candidates(square, iterations=1, height_scale=scale)
    for seed in (-1, "abc", 1.5):
        with pytest.raises(InputError, match="seed"):
            tetra_candidates(square, iterations=1, seed=seed)
    with pytest.raises(InputError, match="one height per input point"):
        tetra_candidates(square, heights=[1.0, 2.0])
    with pytest.raises(InputError, match=r"heights\[0\]\[2\]"):
        tetra_candidates(square, heights=[1.0, 2.0, float("nan"), 1.0, 1.0])
    with pytest.raises(InputError, match="iterations=3 but heights"):
        tetra_candidates(square, heights=np.ones((2, 5)), iterations=3)


# ---------------------------------------------------------------- pairing


pairing_sets = st.one_of(
    point_sets(form="mixed"),
    grids(max_side=6, form="int"),
    cocircular(form="int"),
    with_duplicates(grids(max_side=4, form="int")),
)


@settings(max_examples=80)
@given(pairing_sets, st.sampled_from([1, 1, 2, 3]))
def test_pairing_candidates_are_exactly_the_valid_adjacent_pairs(points, route):
    points = in_route(points, route)
    ps = as_point_set(points).distinct_view
    P = distinct_coordinates(points, ps)
    found = pairing_candidates(ps)
    # CGAL triangulates the float image (the points' doubles, or a faithful stand-in)
    triangles = cgal.delaunay_triangles_2d(float_image(ps).coordinates)
    assert np.array_equal(found.triangles, triangles)
    expected = set()
    for i, j in itertools.combinations(range(len(triangles)), 2):
        shared = set(triangles[i]) & set(triangles[j])
        if len(shared) != 2:
            continue
        a, b = sorted(shared)
        (c,) = set(triangles[i]) - shared
        (d,) = set(triangles[j]) - shared
        quad = (int(a), int(b), int(c), int(d))
        if turn(P[a], P[b], P[c]) * turn(P[a], P[b], P[d]) < 0 and brute_valid(P, quad):
            expected.add((i, j))
    assert set(map(tuple, found.pairs.tolist())) == expected
    assert found.pairs.tolist() == sorted(found.pairs.tolist())
    for (i, j), quad in zip(found.pairs.tolist(), found.quads.tolist(), strict=True):
        assert set(quad) == set(triangles[i]) | set(triangles[j])
    assert_canonical_ccw(P, found.quads)


def test_pairing_on_a_grid_and_dispatch():
    grid = [(x, y) for x in range(5) for y in range(4)]
    found = pairing_candidates(grid)
    assert len(found.triangles) == 24  # 2 * (5 - 1) * (4 - 1)
    # each unit square is the union of its two triangles, whichever diagonal CGAL took
    squares = {
        (4 * x + y, 4 * x + y + 4, 4 * x + y + 5, 4 * x + y + 1) for x in range(4) for y in range(3)
    }
    assert squares <= set(map(tuple, found.quads.tolist()))
    with pytest.raises(InputError, match="'tetra', 'pairing', 'both'"):
        candidate_quads(grid, candidates="pairs")
    assert tuple(candidates.SOURCES)[:4] == ("tetra", "pairing", "both", "all")
    only = candidate_quads(grid, candidates="pairing")
    assert only.quads.tolist() == sorted(found.quads.tolist())
    assert (only.first_iteration == -1).all() and only.pairing is not None
    tetra = candidate_quads(grid, candidates="tetra", iterations=2, seed=4)
    both = candidate_quads(grid, candidates="both", iterations=2, seed=4)
    union = sorted(set(map(tuple, tetra.quads.tolist())) | set(map(tuple, found.quads.tolist())))
    assert both.quads.tolist() == [list(q) for q in union]
    first = dict(zip(map(tuple, tetra.quads.tolist()), tetra.first_iteration.tolist(), strict=True))
    assert both.first_iteration.tolist() == [first.get(q, -1) for q in union]
    assert both.stats["totals"]["pairing_only"] == len(union) - len(tetra.quads)


def test_all_source_is_every_valid_quad_and_a_superset_of_the_others():
    points = pointsets.random_uniform(14, seed=6)
    every = candidate_quads(points, candidates="all")
    assert every.quads.tolist() == all_valid_quads(points).tolist()
    assert (every.first_iteration == -1).all() and every.stats["iterations"] == []
    assert every.stats["totals"]["valid"] == len(every.quads) > 0
    both = candidate_quads(points, candidates="both", iterations=5, seed=1)
    assert set(map(tuple, both.quads.tolist())) <= set(map(tuple, every.quads.tolist()))


def test_all_source_refuses_sets_with_too_many_quads(monkeypatch):
    import exactquads.quads.candidates as module

    monkeypatch.setattr(module, "MAX_ALL_QUADS", 10)
    with pytest.raises(InputError, match='candidates="all": these 14 points have .* more than 10'):
        candidate_quads(pointsets.random_uniform(14, seed=6), candidates="all")
    with pytest.raises(InputError, match="limited to 200 points"):
        candidate_quads(pointsets.random_uniform(201, seed=6), candidates="all")


def test_only_sources_marked_tiled_run_in_tiles():
    from exactquads.quads.tetra import tetra_candidates as lifted
    from exactquads.tiling import tiled_quadrangulate

    assert [name for name, source in candidates.SOURCES.items() if source.tiled] == [
        "tetra",
        "pairing",
        "both",
    ]
    points = np.random.default_rng(5).random((240, 2))
    options = {"tile_size": 80, "iterations": 3, "seed": 7}
    try:
        candidates.register_source("untiled_copy", lifted, lifts=True)
        with pytest.raises(InputError, match="one of tetra, pairing, both; got 'untiled_copy'"):
            tiled_quadrangulate(points, candidates="untiled_copy", **options)
        candidates.register_source("tiled_copy", lifted, lifts=True, tiled=True)
        copy = tiled_quadrangulate(points, candidates="tiled_copy", **options)
    finally:
        candidates.SOURCES.pop("untiled_copy", None)
        candidates.SOURCES.pop("tiled_copy", None)
    tetra = tiled_quadrangulate(points, candidates="tetra", **options)
    assert copy.stats["tiles"] > 1 and np.array_equal(copy.quads, tetra.quads)
