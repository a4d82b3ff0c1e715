"""The front door (exactquads.routes): which method runs, and that every option
reaches it or is refused by name; the typed records are frozen all the way down."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import exactquads
from exactquads import cli
from exactquads.errors import InputError
from exactquads.geometry.points import as_point_set
from exactquads.optimum import maximum_quadrangulation
from exactquads.paper import pointsets
from exactquads.pipeline import untiled_quadrangulate
from exactquads.routes import route

CALLS: list[int] = []


def counted_uniform(xy, c, rng):
    """A height law that records each call (module level: picklable)."""
    CALLS.append(len(xy))
    return rng.uniform(0.0, c, size=len(xy))


@pytest.mark.parametrize(
    ("points", "options", "expected"),
    [
        (pointsets.cocircular(12, seed=0), {"mis": "exact", "candidates": "all"}, "fan"),
        ([(0, 0), (3, 0), (4, 2), (1, 5)], {"tile_size": 2}, "fan"),
        (pointsets.grid(16), {}, "untiled"),
        (pointsets.grid(16), {"mis": "exact", "candidates": "all"}, "optimum"),
        (pointsets.grid(16), {"mis": "local", "candidates": "all"}, "untiled"),
        (pointsets.grid(16), {"tile_size": 8}, "tiled"),
        (pointsets.few_lines(30, seed=1), {"tile_size": 0}, "untiled"),
        (pointsets.duplicated(40, seed=2), {"mis": "exact", "candidates": "all"}, "optimum"),
    ],
)
def test_route_follows_the_options(points, options, expected):
    assert route(as_point_set(points), **options) == expected


def test_the_untiled_route_is_the_pipeline():
    points = pointsets.random_uniform(120, seed=4)
    front = exactquads.quadrangulate(points, iterations=6, seed=2, candidates="both")
    direct = untiled_quadrangulate(points, iterations=6, seed=2, candidates="both")
    assert np.array_equal(front.quads, direct.quads)
    assert front.stats.valid_quads == direct.stats.valid_quads


def test_tiles_honour_the_height_law():
    points = pointsets.random_uniform(400, seed=5)
    CALLS.clear()
    result = exactquads.quadrangulate(
        points, iterations=3, seed=1, heights=counted_uniform, tile_size=200
    )
    assert result.stats.tiles >= 2 and result.certificate().valid
    # every tile lifts its own points with the law, 3 times each; the seam
    # windows reuse the tiles' candidates and lift nothing
    assert result.stats.seams.solved > 0
    assert len(CALLS) == 3 * result.stats.tiles
    assert max(CALLS) < len(points)  # called on a tile's points, not on all of them


def test_tiles_refuse_heights_that_are_not_a_law():
    points = pointsets.random_uniform(100, seed=5)
    heights = [np.ones(100)]
    with pytest.raises(InputError, match="heights"):
        exactquads.quadrangulate(points, iterations=1, heights=heights, tile_size=50)


def test_a_tiled_time_limit_bounds_the_seams():
    points = pointsets.random_uniform(400, seed=6)
    free = exactquads.quadrangulate(points, iterations=2, seed=3, tile_size=150)
    bounded = exactquads.quadrangulate(points, iterations=2, seed=3, tile_size=150, time_limit=0)
    assert free.stats.seams.solved > 0
    assert bounded.stats.seams.solved == 0 and bounded.stats.tiles == free.stats.tiles
    assert bounded.certificate().valid


def test_the_optimum_route_gets_the_liftings_and_progress():
    points = pointsets.random_uniform(14, seed=7)
    seen = []
    result = exactquads.quadrangulate(
        points,
        iterations=4,
        seed=5,
        mis="exact",
        candidates="all",
        time_limit=30,
        progress=lambda done, total: seen.append(total),
    )
    direct = maximum_quadrangulation(points, iterations=4, seed=5, time_limit=30)
    assert result.method == "optimum" and result.stats.mis == "optimum"
    assert set(seen) == {4}  # the start's liftings reported progress: 4 of them
    assert len(result.quads) == len(direct.quads) and result.bound == direct.bound
    with pytest.raises(InputError, match="tile_size"):
        exactquads.quadrangulate(points, mis="exact", candidates="all", tile_size=5)


def test_the_shell_path_of_all_exact_matches_optimum(tmp_path, capsys):
    path = tmp_path / "points.txt"
    points = pointsets.random_uniform(16, seed=8)
    path.write_text("".join(f"{x} {y}\n" for x, y in np.asarray(points).tolist()))
    common = ["--seed", "3", "--time-limit", "30", "--json"]
    argv = ["quadrangulate", str(path), "--candidates", "all", "--mis", "exact", *common]
    assert cli.main(argv) == 0
    through_quadrangulate = json.loads(capsys.readouterr().out)
    assert cli.main(["optimum", str(path), *common]) == 0
    through_optimum = json.loads(capsys.readouterr().out)
    for key in ("quads", "bound", "status", "proven_by", "method"):
        assert through_quadrangulate[key] == through_optimum[key], key
    assert "read" in through_quadrangulate["timings"]


def test_records_are_frozen_all_the_way_down():
    result = exactquads.quadrangulate(pointsets.random_uniform(60, seed=1), iterations=3, seed=1)
    with pytest.raises(TypeError):
        result.stats.timings["read"] = 1.0
    with pytest.raises(TypeError):
        result.stats.per_iteration[0]["tetrahedra"] = 0
    with pytest.raises(AttributeError):
        result.stats.seed = 2  # type: ignore[misc]
    timed = result.with_stats(workers=2)
    assert timed.stats.workers == 2 and result.stats.workers is None
    assert "workers" not in result.stats and "workers" in timed.stats
    assert result.stats["mis_status"] == result.stats.mis_status == result.status
    again = pickle.loads(pickle.dumps(result.stats))
    assert again.to_json() == result.stats.to_json()
    assert json.loads(json.dumps(result.to_json()))["seed"] == 1


def test_a_hand_built_result_takes_a_mapping_of_stats_fields():
    ps = as_point_set([(0, 0), (1, 0), (1, 1), (0, 1)])
    result = exactquads.Quadrangulation(
        points=ps, quads=np.array([[0, 1, 2, 3]]), method="quads", h=4, collinear=False,
        stats={"mis": "greedy", "seed": 4},
    )  # fmt: skip
    assert result.stats.seed == 4 and result.to_json()["mis"] == "greedy"
    with pytest.raises(TypeError):
        exactquads.Quadrangulation(
            points=ps, quads=np.zeros((0, 4)), method="quads", h=4, collinear=False,
            stats={"no such field": 1},
        )  # fmt: skip
