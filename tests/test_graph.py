"""exactquads.quads.graph against brute force: exact polygon clipping in Fractions."""

from __future__ import annotations

from fractions import Fraction
from itertools import combinations, permutations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads.errors import InputError
from exactquads.geometry.points import as_point_set
from exactquads.quads.graph import diagonal_cliques, intersection_graph, overlap_pairs

# ------------------------------------------------------------------ oracles


def cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def ccw_order(points, quad):
    """A CCW strictly convex order of the 4 indices, or None (brute force)."""
    for order in permutations(quad):
        if order[0] != min(quad):
            continue
        p = [points[k] for k in order]
        if all(cross(p[k], p[(k + 1) % 4], p[(k + 2) % 4]) > 0 for k in range(4)):
            return order
    return None


def inside_closed(polygon, point):
    return all(
        cross(polygon[k], polygon[(k + 1) % len(polygon)], point) >= 0 for k in range(len(polygon))
    )


def valid_quads(points):
    """Every valid quad of a small point set, by enumeration."""
    found = []
    for quad in combinations(range(len(points)), 4):
        order = ccw_order(points, quad)
        if order is None:
            continue
        polygon = [points[k] for k in order]
        if any(inside_closed(polygon, points[k]) for k in range(len(points)) if k not in quad):
            continue
        found.append(order)
    return sorted(found)


def clip_area(subject, clip):
    """Doubled area of subject ∩ clip (both CCW convex), Sutherland–Hodgman in Fractions."""
    output = [tuple(map(Fraction, p)) for p in subject]
    for k in range(len(clip)):
        a, b = clip[k], clip[(k + 1) % len(clip)]
        given_points, output = output, []
        for m in range(len(given_points)):
            p, q = given_points[m], given_points[(m + 1) % len(given_points)]
            sp, sq = cross(a, b, p), cross(a, b, q)
            if sp >= 0:
                output.append(p)
            if sp * sq < 0:
                t = sp / (sp - sq)
                output.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
        if not output:
            return 0
    return sum(cross((0, 0), output[k], output[(k + 1) % len(output)]) for k in range(len(output)))


def brute_pairs(points, quads):
    polygons = [[points[k] for k in quad] for quad in quads]
    return [
        [a, b]
        for a, b in combinations(range(len(quads)), 2)
        if clip_area(polygons[a], polygons[b]) > 0
    ]


# --------------------------------------------------------------- strategies

small_sets = st.lists(
    st.tuples(st.integers(0, 4), st.integers(0, 4)), min_size=4, max_size=9, unique=True
)


def scaled(points, how):
    """The same configuration in other coordinates.  Normalization divides out
    a common scale, so "huge" and "tiny" become small integers again; positive
    per-axis scalings keep every orientation sign and reach the other routes of
    the predicates: "wide" float64 (coordinates above 2**30) and "stretched"
    Python ints (above 2**62)."""
    if how == "wide":
        return [(x * (2**40 + 1), y * (2**40 - 1)) for x, y in points]
    if how == "stretched":
        return [(x * (10**30 + 1), y * (10**30 - 1)) for x, y in points]
    if how == "near30":  # just above 2**30: int64 for the crossings' 4 terms
        return [(x * (2**28 + 3), y * (2**28 + 1)) for x, y in points]
    if how == "near31":  # just below 2**31: int64 for 2 terms (sectors), not for 4
        return [(x * (2**29 - 1), y * (2**28 + 1)) for x, y in points]
    if how == "huge":
        return [(Fraction(x) * 10**30, Fraction(y) * 10**30 + 1) for x, y in points]
    if how == "tiny":
        return [(Fraction(x, 10**30), Fraction(y, 3 * 10**30)) for x, y in points]
    if how == "rational":
        return [(Fraction(x, 7), Fraction(y, 3)) for x, y in points]
    return points


def check(points, how="plain"):
    quads = valid_quads(points)
    ps = as_point_set(scaled(points, how))  # same order: PointSet indices = list indices
    assert ps.n == len(points)
    array = np.array(quads, dtype=np.int64).reshape(-1, 4)
    expected = brute_pairs(points, quads)
    for method in ("vectorized", "sweep"):
        assert overlap_pairs(ps, array, method=method).tolist() == expected, method
    return ps, array, expected


@settings(max_examples=120)
@given(
    small_sets,
    st.sampled_from(["plain", "plain", "huge", "tiny", "rational", "wide", "stretched"]),
)
def test_graph_equals_brute_force(points, how):
    check(points, how)


@settings(max_examples=40)
@given(small_sets)
def test_cliques_are_cliques_and_cover_every_quad(points):
    ps, quads, expected = check(points)
    graph = intersection_graph(ps, quads)
    edges = {tuple(e) for e in expected}
    cliques = diagonal_cliques(ps, quads, graph, min_size=1)
    covered = set()
    for clique in cliques:
        members = clique.tolist()
        assert members == sorted(set(members))
        covered.update(members)
        for a, b in combinations(members, 2):
            assert (a, b) in edges
    assert covered == set(range(len(quads)))


@pytest.mark.parametrize("how", ["plain", "wide", "stretched"])
def test_grid_and_collinear_and_cocircular_sets(how):
    grid = [(x, y) for x in range(4) for y in range(3)]
    _, quads, expected = check(grid, how)
    assert len(quads) > 10 and expected
    check([(k, 0) for k in range(6)] + [(0, 1), (5, 1), (2, 3)], how)
    circle = [(5, 0), (-5, 0), (0, 5), (0, -5), (3, 4), (-3, 4), (3, -4), (-3, -4), (4, 3)]
    check([(x + 5, y + 5) for x, y in circle], how)


def test_diagonal_case_and_identical_quads_overlap():
    # the unit square and (0,0), (1/2,-1), (1,0), (1,1): no proper edge crossing
    ps = as_point_set([(0, 0), (1, 0), (1, 1), (0, 1), ("1/2", -1)])
    square, kite = [0, 1, 2, 3], [0, 4, 1, 2]
    for method in ("vectorized", "sweep"):
        assert overlap_pairs(ps, [square, kite], method=method).tolist() == [[0, 1]]
        assert overlap_pairs(ps, [square, square], method=method).tolist() == [[0, 1]]
        assert overlap_pairs(ps, [square, [1, 2, 3, 0]], method=method).tolist() == [[0, 1]]
    # sharing an edge from opposite sides: no overlap
    ps = as_point_set([(0, 0), (1, 0), (1, 1), (0, 1), (2, 0), (2, 1)])
    for method in ("vectorized", "sweep"):
        assert overlap_pairs(ps, [[0, 1, 2, 3], [1, 4, 5, 2]], method=method).tolist() == []


def test_graph_shape_and_csr():
    points = [(x, y) for x in range(3) for y in range(3)]
    ps, quads, expected = check(points)
    graph = intersection_graph(ps, quads)
    assert graph.n == len(quads)
    assert graph.m == len(expected)
    assert graph.pairs().tolist() == expected
    dense = graph.to_scipy().toarray()
    assert (dense == dense.T).all() and not dense.diagonal().any()
    assert graph.degrees().sum() == 2 * len(expected)


def test_bad_input_names_the_row():
    ps = as_point_set([(0, 0), (1, 0), (1, 1), (0, 1)])
    with pytest.raises(InputError, match="quad 1"):
        intersection_graph(ps, [[0, 1, 2, 3], [0, 3, 2, 1]])  # clockwise
    with pytest.raises(InputError, match="outside"):
        intersection_graph(ps, [[0, 1, 2, 7]])
    with pytest.raises(InputError, match="shape"):
        intersection_graph(ps, [[0, 1, 2]])
    with pytest.raises(InputError, match="method"):
        intersection_graph(ps, [[0, 1, 2, 3]], method="magic")
    assert intersection_graph(ps, np.zeros((0, 4), dtype=int)).n == 0


def test_larger_random_set_both_paths_agree():
    rng = np.random.default_rng(5)
    points = [tuple(p) for p in np.unique(rng.integers(0, 12, size=(26, 2)), axis=0).tolist()]
    quads = np.array(valid_quads(points), dtype=np.int64)
    ps = as_point_set(points)
    vectorized = overlap_pairs(ps, quads)
    assert len(vectorized) > 100
    assert np.array_equal(vectorized, overlap_pairs(ps, quads, method="sweep"))
    sample = rng.choice(len(quads), size=40, replace=False)
    sub = quads[np.sort(sample)]
    assert overlap_pairs(ps, sub).tolist() == brute_pairs(points, sub.tolist())


# -------------------------------------------------- the shared-vertex rule

FAN = [(0, 7), (3, 8), (7, 1), (3, 3), (4, 8), (2, 5), (7, 8)]
SHARED = [(1, 2), (3, 4), (0, 0), (3, 3), (0, 5), (1, 0)]


@pytest.mark.parametrize(
    ("points", "first", "second", "meet"),
    [
        # one common vertex (point 2 or 4), sectors there ...
        (FAN, (0, 5, 4, 1), (2, 6, 4, 3), False),  # ... disjoint
        (FAN, (0, 2, 4, 1), (3, 6, 4, 5), True),  # ... overlapping, edges cross
        (FAN, (0, 2, 4, 1), (2, 6, 5, 3), True),  # ... one inside the other
        # the directed edge 3 -> 1 in both: sectors start on the same ray at 3
        (SHARED, (0, 3, 1, 4), (1, 2, 5, 3), True),
        (SHARED, (0, 2, 3, 1), (0, 2, 5, 1), True),  # three common vertices
        # a common edge run in opposite directions: the sectors touch along it
        ([(0, 0), (1, 0), (1, 1), (0, 1), (2, 0), (2, 1)], (0, 1, 2, 3), (1, 4, 5, 2), False),
    ],
)
@pytest.mark.parametrize("how", ["plain", "wide", "stretched"])
def test_shared_vertex_rule(points, first, second, meet, how):
    valid = valid_quads(points)
    assert first in valid and second in valid
    assert bool(brute_pairs(points, [first, second])) == meet
    ps = as_point_set(scaled(points, how))
    assert ps.int64_safe == (how == "plain")
    for quads in ([first, second], [second, first]):
        for method in ("vectorized", "sweep"):
            assert overlap_pairs(ps, quads, method=method).tolist() == ([[0, 1]] if meet else [])


@settings(max_examples=80)
@given(small_sets, st.sampled_from(["plain", "near30", "near31", "wide", "stretched"]))
def test_each_rule_alone_is_exact(points, how):
    """Pairs with a common vertex: the sector rule alone is exact; pairs without:
    the crossing rule alone is, each pair once (the lowest-wedge crossing)."""
    from exactquads.quads.graph import _crossing_keys, _shared_vertex_keys

    quads = valid_quads(points)
    if len(quads) < 2:
        return
    ps = as_point_set(scaled(points, how))
    array = np.array(quads, dtype=np.int64)
    m = len(quads)
    overlap = {a * m + b for a, b in brute_pairs(points, quads)}
    sharing = {a * m + b for a, b in combinations(range(m), 2) if set(quads[a]) & set(quads[b])}
    shared = set(np.concatenate(_shared_vertex_keys(ps, array) or [[]]).tolist())
    crossing = np.concatenate(_crossing_keys(ps, array) or [[]]).tolist()
    assert shared == overlap & sharing
    assert len(set(crossing)) == len(crossing)  # no repeats
    assert set(crossing) == overlap - sharing


def test_the_intersection_graph_is_a_canonical_mis_graph():
    """The builder's graph is the solvers' type, flagged canonical, and it is: the
    general normalisation of its arrays gives the same arrays."""
    from exactquads.mis import Graph, as_graph

    rng = np.random.default_rng(3)
    points = [tuple(p) for p in np.unique(rng.integers(0, 14, size=(40, 2)), axis=0).tolist()]
    ps = as_point_set(points)
    graph = intersection_graph(ps, np.array(valid_quads(points), dtype=np.int64))
    assert isinstance(graph, Graph) and graph.canonical and graph.m > 0
    checked = as_graph(Graph(graph.indptr, graph.indices))
    assert np.array_equal(checked.indptr, graph.indptr)
    assert np.array_equal(checked.indices, graph.indices)


# ------------------------------------------------- angular shared-vertex rule


@settings(max_examples=60)
@given(
    st.lists(
        st.tuples(st.integers(-3, 3), st.integers(-3, 3), st.integers(0, 4)),
        min_size=1,
        max_size=40,
    ),
    st.integers(0, 2**30 - 8),
)
def test_angle_order_is_exact_on_float_ties(raw, big):
    """Directions whose float slopes tie (near-parallel vectors of size 2**30)
    or coincide exactly are ordered by exact angle, ties in entry order."""
    from functools import cmp_to_key

    from exactquads.quads.graph import _angle_order

    vectors, groups = [], []
    for a, b, g in raw:
        # (big + a, big + b) and its rotations: slopes 1 + tiny that floats merge
        x, y = big + a + 1, big + b + 1
        vectors.append([(x, y), (-y, x), (-x, -y), (y, -x), (a, b)][g % 5])
        groups.append(g % 2)
    vectors = [v if v != (0, 0) else (1, 0) for v in vectors]
    dx = np.array([v[0] for v in vectors], dtype=np.int64)
    dy = np.array([v[1] for v in vectors], dtype=np.int64)
    order = _angle_order(dx, dy, np.array(groups))

    def half(v):
        return 0 if v[1] > 0 or (v[1] == 0 and v[0] > 0) else 1

    def compare(e, f):
        u, v = vectors[e], vectors[f]
        if (groups[e], half(u)) != (groups[f], half(v)):
            return -1 if (groups[e], half(u)) < (groups[f], half(v)) else 1
        cross = u[0] * v[1] - u[1] * v[0]
        if cross:
            return -1 if cross > 0 else 1
        return (e > f) - (e < f)

    assert order.tolist() == sorted(range(len(vectors)), key=cmp_to_key(compare))


@settings(max_examples=60)
@given(small_sets, st.sampled_from(["plain", "sheared"]))
def test_angular_and_pairwise_sector_rules_agree(points, how):
    """The output-sensitive sector rule lists the pairwise rule's keys, once
    each; "sheared" (a positive-determinant linear map to about 2**28) makes
    nearly parallel directions."""
    from exactquads.quads.graph import _angular_shared_keys, _pairwise_shared_keys

    quads = valid_quads(points)
    if len(quads) < 2:
        return
    if how == "sheared":
        points = [(x * (2**25 + 1) + y * 2**25, (x + y) * 2**25) for x, y in points]  # det 2**25
    ps = as_point_set(points)
    assert ps.int64_safe
    array = np.array(quads, dtype=np.int64)
    angular = np.concatenate(_angular_shared_keys(ps, array) or [[]]).tolist()
    pairwise = np.concatenate(_pairwise_shared_keys(ps, array) or [[]]).tolist()
    assert len(angular) == len(set(angular))
    assert sorted(angular) == sorted(pairwise)


@pytest.mark.parametrize("limit", [0, 1, 5])
def test_sector_rule_mask_fallback_gives_the_same_keys(monkeypatch, limit):
    """Points with more distinct smaller neighbours than graph._EXACT_RANKS
    compare vertices after the mask filter; forcing that path everywhere (or
    at most points) lists the same keys."""
    from exactquads.quads import graph

    rng = np.random.default_rng(3)
    points = [tuple(p) for p in np.unique(rng.integers(0, 9, size=(22, 2)), axis=0).tolist()]
    ps = as_point_set(points)
    array = np.array(valid_quads(points), dtype=np.int64)
    exact = sorted(np.concatenate(graph._angular_shared_keys(ps, array)).tolist())
    monkeypatch.setattr(graph, "_EXACT_RANKS", limit)
    fallback = np.concatenate(graph._angular_shared_keys(ps, array)).tolist()
    assert len(fallback) == len(set(fallback))
    assert sorted(fallback) == exact
    assert exact == sorted(np.concatenate(graph._pairwise_shared_keys(ps, array)).tolist())


@pytest.mark.parametrize("kind", ["thread", "process"])
def test_executor_gives_the_serial_graph(kind):
    """intersection_graph(executor=...) runs the crossing rule in the executor:
    same CSR arrays as the serial run (int64, float64 and Python-int routes)."""
    from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

    rng = np.random.default_rng(11)
    points = [tuple(p) for p in np.unique(rng.integers(0, 10, size=(24, 2)), axis=0).tolist()]
    quads = np.array(valid_quads(points), dtype=np.int64)
    pool = ThreadPoolExecutor(1) if kind == "thread" else ProcessPoolExecutor(1)
    with pool:
        for how in ("plain", "wide", "stretched"):
            ps = as_point_set(scaled(points, how))
            serial = intersection_graph(ps, quads)
            parallel = intersection_graph(ps, quads, executor=pool)
            assert serial.m > 50
            assert np.array_equal(serial.indptr, parallel.indptr)
            assert np.array_equal(serial.indices, parallel.indices)
            assert serial.indices.dtype == parallel.indices.dtype


def test_cliques_cut_short_by_a_deadline_are_still_cliques(monkeypatch):
    # Chunks of 16 candidate pairs, and a deadline already past: only the first
    # chunk is tested, and what it gathers are cliques inside the full ones.
    from exactquads.quads import graph as graph_module

    grid = [(x, y) for x in range(4) for y in range(4)]
    ps, quads, expected = check(grid)
    edges = {tuple(e) for e in expected}
    graph = intersection_graph(ps, quads)
    full = diagonal_cliques(ps, quads, graph, min_size=1)
    monkeypatch.setattr(graph_module, "_CHUNK", 1)
    in_time = diagonal_cliques(ps, quads, graph, min_size=1)
    assert [c.tolist() for c in in_time] == [c.tolist() for c in full]
    cut = diagonal_cliques(ps, quads, graph, min_size=1, deadline=0.0)
    assert cut and sum(map(len, cut)) < sum(map(len, full))
    for clique in cut:
        members = set(clique.tolist())
        assert any(members <= set(f.tolist()) for f in full)
        assert all((a, b) in edges for a, b in combinations(sorted(members), 2))
