"""Tests of exactquads.paper.pointsets: reproducibility, sizes, degeneracies, Extreme's pairing."""

from __future__ import annotations

import itertools
from fractions import Fraction

import networkx as nx
import numpy as np
import pytest

from exactquads.geometry.points import as_point_set
from exactquads.mis import milp
from exactquads.paper import pointsets
from exactquads.paper.pointsets import FAMILIES, PAPER_FAMILIES
from exactquads.quads.cgal import delaunay_triangles_2d


def _rows(points) -> list[tuple]:
    return [tuple(p) for p in (points.tolist() if isinstance(points, np.ndarray) else points)]


def _turn(a, b, c) -> int:
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_reproducible_and_sized(name):
    family = FAMILIES[name]
    first, again = family.generate(seed=3), family.generate(seed=3)
    assert _rows(first) == _rows(again)
    assert len(first) == family.n
    ps = as_point_set(first)
    expected_distinct = family.n - family.n // 5 if name == "duplicated" else family.n
    assert ps.n == expected_distinct


@pytest.mark.parametrize("name", ["Random", "Blocks", "BlocksFilled", "Graph", "Cross"])
def test_seed_changes_points_and_other_sizes(name):
    family = FAMILIES[name]
    assert _rows(family.generate(seed=1)) != _rows(family.generate(seed=2))
    assert as_point_set(family.generate(57, seed=1)).n == 57


def test_paper_table_copied():
    assert list(PAPER_FAMILIES) == [
        "Random", "Blocks", "BlocksFilled", "Graph", "Extreme", "DoubleCircle", "Cross",
    ]  # fmt: skip
    family, row = PAPER_FAMILIES["Random"]
    assert family.n == row.n == 700
    assert row.quads == (97.08, 0.31, 142, 44, 3.4) and row.pairing[0] == 95.91
    assert PAPER_FAMILIES["Cross"][1].to_json()["pairing"] == {
        "rate": 97.91, "f": 0.05, "alpha": 142, "beta": 40, "e": 20.0,
    }  # fmt: skip
    assert PAPER_FAMILIES["DoubleCircle"][1].quads[0] == 51.72
    assert row.summary() == "n 700: QUADs 97.08 %, pairing 95.91 %"
    assert all(PAPER_FAMILIES[k][0].n == PAPER_FAMILIES[k][1].n for k in PAPER_FAMILIES)


def test_blocks_are_clustered_and_filled_dilutes():
    b = pointsets.blocks(255, seed=0)
    u = pointsets.random_uniform(255, seed=0)

    def occupied(p):  # occupied cells of a 20 x 20 grid over the square
        return len({(x * 20 // pointsets.SPAN, y * 20 // pointsets.SPAN) for x, y in p.tolist()})

    assert occupied(b) < occupied(u) / 3
    filled = pointsets.blocks_filled(280, seed=0)
    assert _rows(filled[:255]) == _rows(b)
    assert occupied(filled) > occupied(b)


def test_grid_is_exact_grid():
    g = pointsets.grid(49)
    assert sorted(_rows(g)) == [(x, y) for x in range(7) for y in range(7)]
    with pytest.raises(Exception, match="perfect square"):
        pointsets.grid(50)


def test_few_lines_exactly_collinear():
    p = _rows(pointsets.few_lines(60, seed=5, lines=3))
    lines = {}
    for a, b in itertools.combinations(p, 2):
        count = sum(1 for c in p if _turn(a, b, c) == 0)
        if count >= 10:
            lines[frozenset(c for c in p if _turn(a, b, c) == 0)] = count
    covered = set().union(*lines)
    assert len(lines) <= 3 and covered == set(p)


def test_cocircular_exact():
    p = _rows(pointsets.cocircular(60, seed=1))
    r2 = pointsets.COCIRCULAR_RADIUS**2
    assert all(x * x + y * y == r2 for x, y in p) and len(set(p)) == 60
    assert len(pointsets.cocircular(324)) == 324


def test_duplicates_present():
    p = _rows(pointsets.duplicated(100, seed=2))
    assert len(p) == 100 and len(set(p)) == 80
    assert len(as_point_set(p).merged) > 0


def test_huge_tiny_thirds_exactness():
    h = pointsets.huge(50, seed=1)
    assert all(isinstance(v, int) and 10**30 <= v < 2 * 10**30 for pt in h for v in pt)
    assert len({(float(x), float(y)) for x, y in h}) < 50 or not as_point_set(h).float_exact
    t = pointsets.tiny(50, seed=1)
    assert all(isinstance(v, Fraction) and 0 <= v < Fraction(1, 10**29) for pt in t for v in pt)
    assert len(set(t)) == 50
    third = pointsets.thirds(50, seed=1)
    assert len(set(third)) == 50
    assert any(Fraction(float(x)) != x for x, _ in third)  # not representable as floats
    assert {v.denominator for pt in third for v in pt} <= {1, 3, 7, 9, 21, 63}


def test_double_circle_structure():
    p = _rows(pointsets.double_circle(40))
    outer, inner = p[0::2], p[1::2]
    m = len(outer)
    for k in range(m):  # outer strictly convex, counter-clockwise
        assert _turn(outer[k - 1], outer[k], outer[(k + 1) % m]) > 0
    for k in range(m):  # inner point k: just inside edge k, outside every other edge's...
        a, b = outer[k], outer[(k + 1) % m]
        assert all(_turn(outer[j], outer[(j + 1) % m], inner[k]) > 0 for j in range(m))
        # near the midpoint, at distance 1/200 of the edge length
        mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
        edge = np.hypot(b[0] - a[0], b[1] - a[1])
        assert np.hypot(inner[k][0] - mid[0], inner[k][1] - mid[1]) == pytest.approx(
            edge / 200, rel=0.01
        )
        # and it sees the edge: the triangle (a, inner, b) contains no other point
        assert not any(
            _turn(a, b, c) < 0 and _turn(b, inner[k], c) < 0 and _turn(inner[k], a, c) < 0
            for c in p
        )


def _line_distances(p: np.ndarray) -> np.ndarray:
    """Distance of each Cross point (unit square, centred) to each of the two lines."""
    d = np.array(pointsets.CROSS_DIRECTIONS)
    d /= np.linalg.norm(d, axis=1)[:, None]
    return np.abs(p[:, None, 0] * d[None, :, 1] - p[:, None, 1] * d[None, :, 0])


def test_cross_near_two_lines_evenly_spaced():
    p = pointsets.cross(100, seed=0).astype(float) / (pointsets.SPAN - 1) - 0.5
    distance = _line_distances(p)
    bound = pointsets.CROSS_OFFSET + 1e-6  # plus rounding to the grid
    first, second = distance[:50, 0], distance[50:, 1]
    assert (first <= bound).all() and (second <= bound).all()
    assert (distance[:50, 1] > 10 * bound).sum() >= 45  # the other line is far (but centre)
    for part in (p[:50], p[50:]):  # even spacing along the line, up to the offset
        along = np.sort(np.linalg.norm(part, axis=1) * np.sign(part[:, 0]))
        gaps = np.diff(along)
        assert gaps.min() > 0.02 - 2 * bound and gaps.max() < 0.02 + 2 * bound


def _curve_distance(p: np.ndarray) -> np.ndarray:
    """Distance of each point (unit square) to the curves of the Graph set (dense sample)."""
    sample = pointsets._curve_points(200_000, np.random.default_rng(0))
    from scipy.spatial import cKDTree

    return cKDTree(sample).query(p)[0]


def test_graph_points_near_curves_curves_points_on_them():
    near = _curve_distance(pointsets.graph(380, seed=0) / (pointsets.SPAN - 1))
    on = _curve_distance(pointsets.curves(380, seed=0) / (pointsets.SPAN - 1))
    assert on.max() < 1e-3  # sample spacing, not the data
    spread = pointsets.GRAPH_SPREAD
    assert np.median(near) > 0.5 * spread and (near < 6 * spread).all()


# ------------------------------------------------------------------ Extreme


def _brute_delaunay(P: np.ndarray) -> set[frozenset]:
    """Triangles with a strictly empty circumcircle (exact int64 incircle)."""
    n = len(P)
    T = np.array(list(itertools.combinations(range(n), 3)))
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    orientation = np.sign(_turn(a.T, b.T, c.T))
    keep = orientation != 0
    T, a, b, c, orientation = T[keep], a[keep], b[keep], c[keep], orientation[keep]
    rows = []
    for d in P:
        m = [x - d for x in (a, b, c)]
        lifted = [(v**2).sum(axis=1) for v in m]
        det = (
            m[0][:, 0] * (m[1][:, 1] * lifted[2] - lifted[1] * m[2][:, 1])
            - m[0][:, 1] * (m[1][:, 0] * lifted[2] - lifted[1] * m[2][:, 0])
            + lifted[0] * (m[1][:, 0] * m[2][:, 1] - m[1][:, 1] * m[2][:, 0])
        )
        rows.append(det * orientation)
    inside = np.array(rows).T  # > 0: d strictly inside the circumcircle
    assert not ((inside == 0).sum(axis=1) > 3).any()  # no 4 cocircular among candidates
    return {frozenset(t) for t in T[(inside <= 0).all(axis=1)].tolist()}


def _max_convex_pairing(P: np.ndarray, triangles: set[frozenset]) -> int:
    edges: dict[frozenset, list[frozenset]] = {}
    for t in triangles:
        for e in itertools.combinations(sorted(t), 2):
            edges.setdefault(frozenset(e), []).append(t)
    G = nx.Graph()
    for e, ts in edges.items():
        if len(ts) == 2:
            a, b = (tuple(P[i]) for i in e)
            c, d = (tuple(P[next(iter(t - e))]) for t in ts)
            if _turn(a, b, c) * _turn(a, b, d) < 0 and _turn(c, d, a) * _turn(c, d, b) < 0:
                G.add_edge(*ts)
    return len(nx.max_weight_matching(G, maxcardinality=True))


def _max_valid_quads(P: np.ndarray) -> int:
    """Exact maximum number of interior-disjoint valid quads (all 4-subsets)."""
    pts = [tuple(p) for p in P.tolist()]
    quads = []
    for q in itertools.combinations(range(len(pts)), 4):
        for order in ((0, 1, 2, 3), (0, 1, 3, 2), (0, 2, 1, 3)):
            v = [pts[q[i]] for i in order]
            s = [_turn(v[i], v[(i + 1) % 4], v[(i + 2) % 4]) for i in range(4)]
            if all(x > 0 for x in s) or all(x < 0 for x in s):
                v = v if s[0] > 0 else v[::-1]
                others = (pts[k] for k in range(len(pts)) if k not in q)
                if not any(all(_turn(v[i], v[(i + 1) % 4], c) >= 0 for i in range(4))
                           for c in others):  # fmt: skip
                    quads.append(v)
                break
    # convex interiors are disjoint iff an edge line of one weakly separates
    G = nx.Graph()
    G.add_nodes_from(range(len(quads)))
    for i, j in itertools.combinations(range(len(quads)), 2):
        A, B = quads[i], quads[j]
        separated = any(
            all(_turn(X[k], X[(k + 1) % 4], c) <= 0 for c in Y)
            for X, Y in ((A, B), (B, A))
            for k in range(4)
        )
        if not separated:
            G.add_edge(i, j)
    result = milp(nx.convert_node_labels_to_integers(G))
    assert result.status == "optimal"
    return result.size


def test_extreme_group_is_unique_delaunay_general_position():
    P = _rows(pointsets.extreme(15))
    for a, b, c in itertools.combinations(P, 3):
        assert _turn(a, b, c) != 0 or a[1] == b[1] == c[1]  # only horizontal collinearity


@pytest.mark.parametrize("m", [2, 3, 4, 6])
def test_extreme_pairing_two_per_group(m):
    P = pointsets.extreme(5 * m)
    triangles = _brute_delaunay(P)
    assert len(triangles) == 8 * m - 4
    assert _max_convex_pairing(P, triangles) == 2 * m - 1


@pytest.mark.parametrize("m", [2, 3])
def test_extreme_admits_more_quads(m):
    assert _max_valid_quads(pointsets.extreme(5 * m)) == 4 * m - 3


def test_extreme_cgal_triangulation_matches_brute_force():
    P = pointsets.extreme(40)
    cgal = {frozenset(t) for t in delaunay_triangles_2d(P.astype(float)).tolist()}
    assert cgal == _brute_delaunay(P)
    big = pointsets.extreme(100)
    cgal = {frozenset(t) for t in delaunay_triangles_2d(big.astype(float)).tolist()}
    assert len(cgal) == 8 * 20 - 4
    assert _max_convex_pairing(big, cgal) == 2 * 20 - 1
