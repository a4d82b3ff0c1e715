"""exactquads.tiled_certificate: the certificate by tiles against brute force and
against the one-process certify, on valid and invalid answers, degenerate sets,
overlaps placed across cell seams, chunked row checks and executors."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from itertools import combinations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import convex_order, locate, orient_fraction

from exactquads import quadrangulate, tiled_certificate
from exactquads.certificate import certify
from exactquads.errors import InputError
from exactquads.geometry.points import as_point_set
from exactquads.testing.strategies import point_sets
from exactquads.tiled_certificate import certify_tiled


def brute_valid(points, quads) -> bool:
    """Fractions only: every row 4 distinct points in strictly convex position,
    no other point in the closed quad, no two rows on one point set, and no two
    with meeting interiors (no edge line of one separates them)."""
    polygons = []
    for row in quads:
        corners = [points[k] for k in row]
        if len(set(corners)) < 4:
            return False
        order = convex_order(corners)
        if order is None:
            return False
        polygon = [corners[k] for k in order]
        if any(locate(polygon, p) >= 0 for p in set(points) - set(corners)):
            return False
        polygons.append(polygon)
    for a, b in combinations(polygons, 2):
        if set(a) == set(b):
            return False
        separated = any(
            all(orient_fraction(first[k], first[(k + 1) % 4], v) <= 0 for v in second)
            for first, second in ((a, b), (b, a))
            for k in range(4)
        )
        if not separated:
            return False
    return True


def empty_convex_quads(points):
    """Every 4-subset of `points` that brute_valid accepts alone."""
    return [list(q) for q in combinations(range(len(points)), 4) if brute_valid(points, [q])]


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.integers(0, 5), st.integers(0, 5)), min_size=5, max_size=12, unique=True),
    st.randoms(use_true_random=False),
    st.integers(1, 6),
)
def test_against_brute_force(points, random, tile_size):
    quads = empty_convex_quads(points)
    chosen = random.sample(quads, min(len(quads), random.randint(0, 4)))
    if random.random() < 0.3:  # a row that is not empty, not convex or repeated
        chosen.append([random.randrange(len(points)) for _ in range(4)])
    report = certify_tiled(points, chosen, tile_size=tile_size)
    assert report.valid == brute_valid(points, chosen)
    assert report == certify(points, chosen, max_problems=20)


@settings(max_examples=25, deadline=None)
@given(point_sets(min_size=5, max_size=40, form="int"), st.randoms(use_true_random=False))
def test_degenerate_sets_agree_with_certify(points, random):
    """Grids, collinear, cocircular, duplicates, huge and tiny coordinates: the
    answer QUADs finds, and the same answer broken three ways."""
    found = quadrangulate(points, iterations=2, seed=0).quads.tolist()
    n = len(points)
    broken = found + [[random.randrange(n) for _ in range(4)] for _ in range(3)]
    if found:
        broken.append(found[0][1:] + found[0][:1])  # a duplicate
    for quads in (found, broken):
        for tile_size in (2, 7):
            report = certify_tiled(points, quads, tile_size=tile_size, max_problems=100)
            assert report == certify(points, quads, max_problems=100)
    assert certify_tiled(points, found, tile_size=3).valid


def grid_cells(side: int):
    points = [(x, y) for x in range(side) for y in range(side)]  # index side * x + y
    cells = [
        [side * x + y, side * (x + 1) + y, side * (x + 1) + y + 1, side * x + y + 1]
        for x in range(side - 1)
        for y in range(side - 1)
    ]
    return points, cells


def test_one_overlapping_quad_across_a_seam():
    """A parallelogram (x, y), (x+1, y), (x+2, y+1), (x+1, y+1) is empty and
    convex and overlaps two cells of the grid; placed with its vertices in two
    or more cells of the partition (and once inside one), it is found."""
    side, tile_size = 10, 10
    points, cells = grid_cells(side)
    ranks = tiled_certificate._ranks(as_point_set(points))
    order, start = tiled_certificate._cells(*ranks, tile_size)
    cell_of = np.repeat(np.arange(len(start) - 1), np.diff(start))[np.argsort(order)]
    placements = {True: [], False: []}
    for x in range(side - 2):
        for y in range(side - 1):
            extra = [
                side * x + y,
                side * (x + 1) + y,
                side * (x + 2) + y + 1,
                side * (x + 1) + y + 1,
            ]
            placements[len(set(cell_of[extra].tolist())) > 1].append(extra)
    assert placements[True] and placements[False]
    for extra in placements[True][::4] + placements[False][:1]:
        quads = cells + [extra]
        report = certify_tiled(points, quads, tile_size=tile_size)
        assert not report.valid
        assert report.counts == {"overlap": 2}
        assert report == certify(points, quads)
    assert certify_tiled(points, cells, tile_size=tile_size).valid


def test_chunked_row_checks_name_the_callers_rows(monkeypatch):
    monkeypatch.setattr(tiled_certificate, "ROW_CHUNK", 3)
    points, cells = grid_cells(5)
    quads = [cells[0], [0, 1, 2], cells[1], [0, 1, 99, 2], cells[2], [0, 0, 1, 5], [0, 2, 12, 10]]
    quads += cells[3:8]
    report = certify_tiled(points, quads, tile_size=4, max_problems=50)
    whole = certify(points, quads, max_problems=50)
    assert report.counts == whole.counts
    assert set(report.problems) == set(whole.problems)
    assert {p.rows for p in report.problems if p.kind != "point_on_boundary"} == {
        (1,),
        (3,),
        (5,),
        (6,),
    }


def test_executors_give_the_serial_report():
    xy = np.random.default_rng(3).integers(0, 10**6, size=(1500, 2))
    quads = quadrangulate(xy, iterations=3, seed=2).quads
    quads = np.concatenate([quads, quads[:5, [1, 2, 3, 0]], quads[7:9, [0, 2, 1, 3]]])  # any order
    serial = certify_tiled(xy, quads, tile_size=200)
    assert serial == certify(xy, quads)
    assert serial.counts == {"duplicate_quad": 7}
    with ThreadPoolExecutor(2) as pool:
        assert certify_tiled(xy, quads, tile_size=200, executor=pool) == serial
    with ProcessPoolExecutor(2) as pool:
        assert certify_tiled(xy, quads, tile_size=200, executor=pool) == serial


@pytest.mark.parametrize(
    ("kwargs", "quads", "words"),
    [
        ({"tile_size": 0}, [], "tile_size"),
        ({"tile_size": 2.5}, [], "tile_size"),
        ({"executor": "pool"}, [], "executor"),
        ({}, 7, "quads"),
        ({}, [[0, 1, "a", 2]], "quad"),
    ],
)
def test_bad_input_raises_input_error(kwargs, quads, words):
    with pytest.raises(InputError, match=words):
        certify_tiled([(0, 0), (1, 0), (1, 1), (0, 1)], quads, **kwargs)
