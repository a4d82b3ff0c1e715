"""The improvement stage (exactquads.improve): never fewer quads than the default run,
the same quads on every executor for an iteration budget, every answer exact, the
time limit held, and what it reports."""

import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exactquads import InputError, certify, quadrangulate
from exactquads import improve as improvement
from exactquads.geometry.points import as_point_set
from exactquads.paper import pointsets
from exactquads.records import ImproveStats
from exactquads.tiling import tiled_quadrangulate
from tests.test_tiling import _check_a_sample

FAMILIES = {
    "grid": lambda n, seed: pointsets.grid(round(n**0.5) ** 2),
    "collinear": lambda n, seed: pointsets.few_lines(n, seed=seed, lines=3),
    "duplicates": lambda n, seed: pointsets.duplicated(n, seed=seed),
    "uniform": lambda n, seed: pointsets.random_uniform(n, seed=seed),
    "clustered": lambda n, seed: pointsets.blocks(n, seed=seed),
}


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    family=st.sampled_from(sorted(FAMILIES)),
    n=st.integers(60, 160),
    seed=st.integers(0, 2**16),
    mis=st.sampled_from(["local", "exact"]),
)
def test_never_fewer_than_the_default_run(family, n, seed, mis):
    points = FAMILIES[family](n, seed)
    options = {"tile_size": 40, "iterations": 2, "seed": seed}
    default = tiled_quadrangulate(points, **options)
    better = tiled_quadrangulate(points, mis=mis, **options)
    assert len(better.quads) >= len(default.quads)
    assert certify(points, better.quads).valid
    stage = better.stats.improve
    assert stage.mode == mis and stage.start == len(default.quads)  # the seams' answer
    assert stage.gained == len(better.quads) - stage.start
    assert stage.gained == sum(p.gained for p in stage.passes) >= 0
    assert [q for _, q in stage.trace] == sorted(q for _, q in stage.trace)


def stage_start(result) -> int:
    return result.stats.improve.start


def test_untiled_graphs_above_the_whole_graph_limit_improve_by_windows(monkeypatch):
    points = pointsets.random_uniform(300, seed=2)
    default = quadrangulate(points, iterations=4, seed=3)
    monkeypatch.setattr(improvement, "WHOLE_GRAPH_MAX", 0)
    better = quadrangulate(points, iterations=4, seed=3, mis="exact")
    assert better.stats.improve is not None and better.stats.mis == "exact"
    assert len(better.quads) >= len(default.quads) + 1  # 100-point windows end optimal
    assert better.stats.improve.start >= len(default.quads)  # the largest start
    assert better.stats.improve.gained == len(better.quads) - better.stats.improve.start
    assert better.certificate().valid
    assert "improve" in better.stats.to_json()  # --json says what ran: stage and starts
    assert better.stats.mis_detail["windows"] == "exact"
    assert max(v or 0 for v in better.stats.mis_detail["start"].values()) == stage_start(better)
    monkeypatch.setattr(improvement, "WHOLE_GRAPH_MAX", 10**9)
    whole = quadrangulate(points, iterations=4, seed=3, mis="exact", time_limit=5)
    assert whole.stats.improve is None  # the whole-graph solver fits


def test_every_improved_quad_is_valid_against_every_point():
    points = pointsets.random_uniform(500, seed=9)
    result = tiled_quadrangulate(points, tile_size=120, iterations=3, seed=4, mis="exact")
    assert result.stats.improve.gained > 0
    assert certify(points, result.quads).valid
    _check_a_sample(points, result.quads)


def test_a_window_returns_at_least_what_it_released():
    ps = as_point_set(pointsets.random_uniform(400, seed=1))
    default = quadrangulate(ps, iterations=3, seed=2, tile_size=0)
    chosen = ps.inverse[default.quads]
    from exactquads.quads.candidates import candidate_quads

    found = candidate_quads(ps.distinct_view, iterations=3, seed=2)
    store = improvement.CandidateStore(ps, [found.quads])
    held = improvement._Chosen(ps, chosen)
    for rect in improvement.plane_windows(ps, 60):
        task, released, _ = improvement._task(
            ps, store, chosen, held, rect, np.random.SeedSequence(0), improvement.Budget("local")
        )
        answer = improvement.improve_window(task)
        assert answer["chosen"].size >= task.released == released.size


def test_same_quads_serial_process_pool_and_dask():
    distributed = pytest.importorskip("distributed")
    points = pointsets.random_uniform(1500, seed=3)
    options = {"tile_size": 400, "iterations": 3, "seed": 5, "mis": "local"}
    serial = tiled_quadrangulate(points, **options)
    assert serial.stats.improve.gained > 0
    with ProcessPoolExecutor(2) as pool:
        pooled = tiled_quadrangulate(points, executor=pool, **options)
    with (
        distributed.LocalCluster(
            processes=True,
            n_workers=2,
            threads_per_worker=1,
            dashboard_address=None,
            host="127.0.0.1",
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        on_dask = tiled_quadrangulate(points, executor=client, **options)
    assert np.array_equal(serial.quads, pooled.quads)
    assert np.array_equal(serial.quads, on_dask.quads)
    other = tiled_quadrangulate(points, **(options | {"seed": 6}))
    assert not np.array_equal(serial.quads, other.quads)


def test_untiled_windows_give_the_same_quads_serial_and_on_a_pool(monkeypatch):
    monkeypatch.setattr(improvement, "WHOLE_GRAPH_MAX", 0)  # read in this process only
    points = pointsets.random_uniform(700, seed=7)
    options = {"iterations": 6, "seed": 2, "mis": "local", "candidates": "both", "tile_size": 0}
    serial = quadrangulate(points, **options)
    assert serial.stats.improve is not None and serial.stats.improve.solved > 0
    with ProcessPoolExecutor(2) as pool:
        pooled = quadrangulate(points, executor=pool, **options)
    assert np.array_equal(serial.quads, pooled.quads)
    assert serial.certificate().valid


def _within(wall: float, limit: float) -> bool:
    """The call's wall against its limit: the stage aims at +-5 %; one more second
    absorbs a loaded machine's scheduling (the issue saw 168 s for 120)."""
    return 0.95 * limit - 1.0 <= wall <= 1.05 * limit + 1.0


def _default_seconds(points, **options) -> float:
    """Seconds of the default run here and now: the limits below leave the windows
    a few seconds beyond it, so a loaded machine cannot leave them none."""
    clock = time.perf_counter()
    quadrangulate(points, seed=1, **options)
    return time.perf_counter() - clock


@pytest.mark.parametrize("mis", ["local", "exact"])
def test_the_time_limit_holds_for_the_whole_tiled_call(mis):
    points = pointsets.random_uniform(2000, seed=4)
    limit = _default_seconds(points, iterations=3, tile_size=700) + 5.0
    clock = time.perf_counter()
    result = quadrangulate(
        points, iterations=3, seed=1, mis=mis, candidates="both", tile_size=700, time_limit=limit
    )
    wall = time.perf_counter() - clock
    stage = result.stats.improve
    assert stage.stopped in ("time_limit", "converged")
    if stage.stopped == "time_limit":
        assert _within(wall, limit), wall
    assert wall <= 1.05 * limit + 1.0
    assert stage.solved > 0  # the tiles did not eat the budget
    assert result.certificate().valid


@pytest.mark.parametrize("mis", ["local", "exact"])
def test_the_time_limit_holds_for_the_whole_untiled_call(mis):
    # 1,500 points, 12 liftings, both sources: ~16,000 candidates, whose
    # whole-graph setup (starts, cliques, the LP) would not fit the 4 s left
    # after the default run's work: by windows
    points = pointsets.random_uniform(1500, seed=5)
    clock = time.perf_counter()
    default = quadrangulate(points, iterations=12, seed=1, tile_size=0)
    limit = time.perf_counter() - clock + 4.0
    clock = time.perf_counter()
    result = quadrangulate(
        points, iterations=12, seed=1, mis=mis, candidates="both", time_limit=limit, tile_size=0
    )
    wall = time.perf_counter() - clock
    assert wall <= 1.05 * limit + 1.0, wall
    stage = result.stats.improve
    assert stage is not None and stage.solved > 0  # no iterations: 0
    assert len(result.quads) >= len(default.quads)
    assert result.certificate().valid


def test_an_interrupt_during_the_stage_returns_nothing():
    points = pointsets.random_uniform(400, seed=2)

    def progress(done, total, gained=None):
        if gained is not None:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        quadrangulate(points, iterations=2, seed=1, mis="local", tile_size=100, progress=progress)


def test_progress_reports_windows_done_and_quads_gained():
    calls = []

    def progress(done, total, gained=None):
        calls.append((done, total, gained))

    points = pointsets.random_uniform(500, seed=6)
    result = tiled_quadrangulate(
        points, tile_size=150, iterations=2, seed=1, mis="local", progress=progress
    )
    stage = result.stats.improve
    windows = [c for c in calls if c[2] is not None]
    done = [d for d, _, _ in calls]
    assert done == sorted(done) and calls[-1][0] == calls[-1][1]
    assert windows[-1][2] == stage.gained  # the stage's gains so far, last call
    assert stage.windows == sum(p.windows for p in stage.passes) > 0
    assert isinstance(stage, ImproveStats) and len(stage.passes) == improvement.PASSES
    plain = []
    tiled_quadrangulate(
        points,
        tile_size=150,
        iterations=2,
        seed=1,
        mis="local",
        progress=lambda d, t: plain.append(d),
    )
    assert plain == done  # a two-argument callback gets the same calls


def test_windows_cover_the_plane_and_passes_move_the_cuts():
    ps = as_point_set(pointsets.random_uniform(1000, seed=8))
    (_, rx), (_, ry) = ps.dense_ranks
    first = improvement.plane_windows(ps, 100)
    second = improvement.plane_windows(ps, 100, phase=0.25)
    for rects in (first, second):
        inside = (
            (rx[:, None] >= rects[:, 0])
            & (rx[:, None] <= rects[:, 1])
            & (ry[:, None] >= rects[:, 2])
            & (ry[:, None] <= rects[:, 3])
        )
        assert inside.any(1).all()  # every point lies in a window
    assert not np.array_equal(np.sort(first, axis=0), np.sort(second, axis=0))
    with pytest.raises(InputError, match="window size"):
        improvement.plane_windows(ps, 2)


def test_an_unknown_mode_is_refused():
    ps = as_point_set(pointsets.random_uniform(50, seed=1))
    store = improvement.CandidateStore(ps, [])
    with pytest.raises(InputError, match="mode"):
        improvement.improve(
            ps, np.zeros((0, 4), dtype=np.int64), store, budget=improvement.Budget("x"), seed=1
        )
