"""Tiled QUADs: certified on every kind of input, exact at tile borders, deterministic
serially, on a process pool and on a dask cluster; the convex-position shortcut."""

from concurrent.futures import ProcessPoolExecutor
from itertools import combinations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads import InputError, certify, quadrangulate
from exactquads.convex import convex_fan
from exactquads.geometry.points import as_point_set
from exactquads.paper import pointsets
from exactquads.tiling import colour_classes, make_tiles, seam_windows, tiled_quadrangulate
from tests.oracles import convex_order, locate

INPUTS = {
    "uniform": lambda: pointsets.random_uniform(900, seed=2),
    "clustered": lambda: pointsets.blocks(400, seed=1),
    "grid": lambda: pointsets.grid(400),
    "collinear": lambda: pointsets.few_lines(300, seed=3, lines=4),
    "duplicates": lambda: pointsets.duplicated(500, seed=4),
    "huge": lambda: pointsets.huge(300, seed=5),
}


def _brute_valid(xy, quad) -> bool:
    """Oracle: the four points are in convex position and no other point is in the closed quad."""
    corners = [xy[k] for k in quad]
    order = convex_order(corners)
    if order is None:
        return False
    polygon = [corners[k] for k in order]
    others = (p for k, p in enumerate(xy) if k not in set(quad))
    return all(locate(polygon, p) < 0 for p in others)


def _exact_xy(points):
    ps = as_point_set(points)
    return [ps.to_exact(k) for k in range(ps.n)], ps


def _check_a_sample(points, quads):
    """An independent check on a sample of the quads, against every point of S."""
    xy, ps = _exact_xy(points)
    rows = ps.inverse[quads]
    for quad in rows[:: max(1, len(rows) // 25)].tolist():
        assert _brute_valid(xy, quad)


@pytest.mark.parametrize("name", sorted(INPUTS))
@pytest.mark.parametrize("halo", [0.0, 4.0])
def test_tiled_results_are_certified(name, halo):
    points = INPUTS[name]()
    result = tiled_quadrangulate(points, tile_size=60, iterations=4, seed=7, halo=halo)
    assert result.stats["tiles"] >= 4
    assert certify(points, result.quads).valid
    _check_a_sample(points, result.quads)


def test_a_point_just_outside_the_tile_inside_a_would_be_quad_is_seen():
    # Two columns of points; the tile of the left column cannot see far right,
    # and the point (10, 5) lies inside the quad (0,0),(20,0),(20,10),(0,10)
    # that a lifting of the left tile alone could propose.
    left = [(0, y) for y in range(0, 11, 10)] + [(1, 3), (1, 7)]
    right = [(20, 0), (20, 10), (21, 3), (21, 7)]
    middle = [(10, 5)]
    points = left + right + middle
    xy, _ = _exact_xy(points)
    for tile_size in (4, 5):
        for halo in (0.0, 1.0, 4.0):
            result = tiled_quadrangulate(
                points, tile_size=tile_size, iterations=20, seed=1, halo=halo
            )
            assert certify(points, result.quads).valid
            assert all(_brute_valid(xy, q) for q in result.quads.tolist())


def test_every_point_in_a_quad_inside_the_rectangle_is_seen():
    # The tile invariant the emptiness decision rests on, checked on original
    # coordinates (not ranks): any point of S in the bounding box of a quad of
    # seen points lying in the tile's box is itself seen.
    points = pointsets.blocks(400, seed=3)
    ps = as_point_set(points)
    xy = ps.ints
    rng = np.random.default_rng(0)
    for tile in make_tiles(ps, 50, halo=1.0):
        box = xy[tile.seen]
        x0, x1 = box[:, 0].min(), box[:, 0].max()
        y0, y1 = box[:, 1].min(), box[:, 1].max()
        inside = (xy[:, 0] >= x0) & (xy[:, 0] <= x1) & (xy[:, 1] >= y0) & (xy[:, 1] <= y1)
        assert set(np.flatnonzero(inside).tolist()) == set(tile.seen.tolist())
        for _ in range(20):
            quad = rng.choice(tile.seen, size=min(4, len(tile.seen)), replace=False)
            q = xy[quad]
            hit = (
                (xy[:, 0] >= q[:, 0].min())
                & (xy[:, 0] <= q[:, 0].max())
                & (xy[:, 1] >= q[:, 1].min())
                & (xy[:, 1] <= q[:, 1].max())
            )
            assert set(np.flatnonzero(hit).tolist()) <= set(tile.seen.tolist())


def test_tiles_partition_the_points_and_classes_separate_neighbours():
    points = pointsets.blocks(500, seed=2)
    tiles = make_tiles(points, 40)
    own = np.concatenate([t.own for t in tiles])
    assert sorted(own.tolist()) == list(range(as_point_set(points).n))
    assert max(len(t.own) for t in tiles) <= 40
    for members in colour_classes(tiles):
        for a, b in combinations(members, 2):
            ra, rb = tiles[a].rect, tiles[b].rect
            apart = ra[1] < rb[0] or rb[1] < ra[0] or ra[3] < rb[2] or rb[3] < ra[2]
            assert apart, (a, b)


@settings(max_examples=15)
@given(
    st.lists(
        st.tuples(st.integers(0, 30), st.integers(0, 30)), min_size=4, max_size=80, unique=False
    ),
    st.integers(4, 20),
)
def test_any_small_set_tiled_is_certified(points, tile_size):
    if len(set(points)) < 4:
        with pytest.raises(InputError):
            tiled_quadrangulate(points, tile_size=tile_size, iterations=2, seed=0)
        return
    result = tiled_quadrangulate(points, tile_size=tile_size, iterations=2, seed=0, halo=1.0)
    assert certify(points, result.quads).valid


def test_one_tile_is_the_untiled_greedy():
    points = pointsets.random_uniform(300, seed=9)
    untiled = quadrangulate(points, iterations=6, seed=5, tile_size=0)
    tiled = tiled_quadrangulate(points, tile_size=10**6, iterations=6, seed=5)
    assert tiled.stats["tiles"] == 1
    # One tile's seed is a child of the master seed, so the liftings differ;
    # the counts are of the same greedy on the same kind of candidates.
    assert abs(len(tiled.quads) - len(untiled.quads)) <= 0.05 * len(untiled.quads)


def test_same_seed_same_quads_serial_and_process_pool():
    points = pointsets.random_uniform(2000, seed=1)
    serial = tiled_quadrangulate(points, tile_size=300, iterations=4, seed=11)
    with ProcessPoolExecutor(2) as pool:
        pooled = tiled_quadrangulate(points, tile_size=300, iterations=4, seed=11, executor=pool)
    assert np.array_equal(serial.quads, pooled.quads)
    other = tiled_quadrangulate(points, tile_size=300, iterations=4, seed=12)
    assert not np.array_equal(serial.quads, other.quads)


def test_same_quads_on_a_dask_cluster():
    distributed = pytest.importorskip("distributed")
    points = pointsets.random_uniform(3000, seed=3)
    serial = tiled_quadrangulate(points, tile_size=500, iterations=4, seed=5)
    with (
        distributed.LocalCluster(
            processes=True, n_workers=2, threads_per_worker=1, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        on_client = tiled_quadrangulate(
            points, tile_size=500, iterations=4, seed=5, executor=client
        )
        through_pipeline = quadrangulate(
            points, iterations=4, seed=5, tile_size=500, executor=client.get_executor()
        )
    assert np.array_equal(serial.quads, on_client.quads)
    assert np.array_equal(serial.quads, through_pipeline.quads)


def test_progress_counts_tiles_then_seam_windows():
    calls = []
    points = pointsets.random_uniform(600, seed=4)
    result = tiled_quadrangulate(
        points, tile_size=100, iterations=2, seed=1, progress=lambda d, t: calls.append((d, t))
    )
    tiles, windows = result.stats["tiles"], result.stats["seams"]["windows"]
    total = tiles + windows
    assert windows > 0
    done = [d for d, t in calls]
    assert all(t == total for d, t in calls)
    assert done[:tiles] == list(range(1, tiles + 1))  # one call per tile
    assert done == sorted(done) and done[-1] == total  # then per class of windows
    assert len(result.stats["per_tile"]) == tiles
    chosen = sum(t["chosen"] for t in result.stats["per_tile"])
    assert chosen + result.stats["seams"]["gained"] == len(result.quads)


@pytest.mark.parametrize("name", sorted(INPUTS))
def test_seam_windows_never_lose_quads(name):
    points = INPUTS[name]()
    plain = tiled_quadrangulate(points, tile_size=60, iterations=4, seed=3, seams=False)
    repaired = tiled_quadrangulate(points, tile_size=60, iterations=4, seed=3)
    assert certify(points, repaired.quads).valid
    assert len(repaired.quads) >= len(plain.quads)
    assert len(repaired.quads) - len(plain.quads) == repaired.stats["seams"]["gained"]
    assert plain.stats["seams"]["windows"] == 0


def test_seam_windows_straddle_every_seam():
    # Every point with a point of another tile within one mean spacing (in
    # ranks, both axes) lies in a seam window, and each window sees exactly the
    # points in its rectangle, as a tile does.
    ps = as_point_set(pointsets.blocks(1500, seed=5))
    tiles = make_tiles(ps, 200)
    windows = seam_windows(ps, 200)
    rx = np.unique(ps.ints[:, 0], return_inverse=True)[1].ravel()
    ry = np.unique(ps.ints[:, 1], return_inverse=True)[1].ravel()
    tile_of = np.empty(ps.n, dtype=np.int64)
    for k, tile in enumerate(tiles):
        tile_of[tile.own] = k
    for window in windows:
        x0, x1, y0, y1 = window.rect
        inside = (rx >= x0) & (rx <= x1) & (ry >= y0) & (ry <= y1)
        assert np.array_equal(np.flatnonzero(inside), window.seen)
    covered = np.zeros(ps.n, dtype=bool)
    for window in windows:
        covered[window.seen] = True
    spacing = int(np.sqrt((rx.max() + 1) * (ry.max() + 1) / ps.n))
    near = (np.abs(rx[:, None] - rx[None, :]) <= spacing) & (
        np.abs(ry[:, None] - ry[None, :]) <= spacing
    )
    at_seam = (near & (tile_of[:, None] != tile_of[None, :])).any(1)
    assert at_seam.sum() > 50
    assert covered[at_seam].all()


@pytest.mark.parametrize("n", [4, 5, 40, 60])
def test_convex_position_gets_the_optimal_fan(n):
    points = pointsets.cocircular(n, seed=0)
    result = quadrangulate(points, iterations=3, seed=0)
    assert len(result.quads) == (n - 2) // 2
    assert result.stats["mis_status"] == "optimal"
    assert certify(points, result.quads).valid
    xy, ps = _exact_xy(points)
    assert all(_brute_valid(xy, q) for q in ps.inverse[result.quads].tolist())


def test_no_fan_with_an_interior_point_or_a_point_on_an_edge():
    square = [(0, 0), (4, 0), (4, 4), (0, 4), (8, 2)]
    assert convex_fan(square) is not None
    assert convex_fan(square + [(2, 2)]) is None  # interior point
    assert convex_fan([(0, 0), (2, 0), (4, 0), (4, 4), (0, 4)]) is None  # on an edge


def test_bad_options():
    points = pointsets.random_uniform(100, seed=0)
    with pytest.raises(InputError, match="greedy"):
        tiled_quadrangulate(points, tile_size=50, mis=lambda problem: [])
    with pytest.raises(InputError, match="tile_size"):
        quadrangulate(points, tile_size=-1)
    with pytest.raises(InputError, match="candidates"):
        tiled_quadrangulate(points, tile_size=50, candidates="all")
    with pytest.raises(InputError, match="executor"):
        tiled_quadrangulate(points, tile_size=50, executor=object())
