"""Adaptive height laws (exactquads.quads.adaptive): each rule against a small
case computed by hand, heights strictly inside (0, c) at any magnitude, the
rounds deterministic for a seed (serially, with threads and with processes, and
for every prefix of the liftings), and the quads they give certified."""

import math
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads import InputError, certify, quadrangulate
from exactquads.geometry.points import as_point_set
from exactquads.paper.pointsets import random_uniform
from exactquads.quads import adaptive, candidates, lifting
from exactquads.quads.adaptive import AdaptiveLaw, Found

GRID = [(x, y) for y in range(3) for x in range(3)]  # row r = 3 y + x


def _grid_found(quads):
    ps = as_point_set(GRID)
    quads = np.array(quads, dtype=np.int64)
    return Found(ps, quads, np.zeros(len(quads), dtype=np.int64), 10)


def test_ends_move_heights_by_hand():
    """Below c/2 a height is scaled by 2 * END_SHARE, above it is reflected,
    scaled and reflected back; unchosen heights stay."""
    h = np.array([0.1, 0.4, 0.6, 0.9])
    moved = adaptive.extreme_heights(h, 1.0, np.array([True, True, True, False]))
    assert moved.tolist() == [0.1 * 0.4, 0.4 * 0.4, 1.0 - (1.0 - 0.6) * 0.4, 0.9]


def test_scarce_points_by_hand():
    """Counts of quads per point [3, 3, 3, 2, 1, 0]: a quarter of 6 points is rank
    1 of the sorted counts (1), so only point 5 is scarce; half: rank 3 (3),
    points 3, 4 and 5."""
    quads = np.array([[0, 1, 2, 3], [0, 1, 2, 4], [0, 1, 2, 3]])
    assert np.flatnonzero(adaptive.scarce_points(6, quads)).tolist() == [5]
    assert np.flatnonzero(adaptive.scarce_points(6, quads, 0.5)).tolist() == [3, 4, 5]
    assert not adaptive.scarce_points(6, np.zeros((0, 4), dtype=np.int64)).any()


def test_hole_points_by_hand():
    """The 3 x 3 grid with three of its four unit squares: the fourth square's
    corners 4, 5, 7, 8 miss angle (centre 3/4 of a turn of 1, edges 1/4 of 1/2,
    corner 0 of 1/4); every other point is covered."""
    squares = [[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6]]
    found = _grid_found(squares)
    holes = adaptive.hole_points(found.points, found.quads, np.arange(3))
    assert np.flatnonzero(holes).tolist() == [4, 5, 7, 8]
    every = _grid_found(squares + [[4, 5, 8, 7]])
    assert not adaptive.hole_points(every.points, every.quads, np.arange(4)).any()


def test_scarce_plan_by_hand():
    """Quads [0 1 4 3] and [1 2 5 4] on the grid: counts 1 2 1 1 2 1 0 0 0, rank 2
    of the sorted counts is 0, so no point is scarce (below 0); with points 6, 7
    and 8 on no quad and a quarter of 9 = rank 2 -> threshold 0: none moved, the
    heights are the uniform ones.  With [3 4 7 6] too, rank 2 is 1 and point 8
    alone (count 0) moves."""
    c, seed = 0.75, 11
    xy = as_point_set(GRID).floats
    uniform = lifting.uniform_heights(xy, c, np.random.default_rng(seed))
    law = adaptive.scarce_plan(_grid_found([[0, 1, 4, 3], [1, 2, 5, 4]]))
    assert law(xy, c, np.random.default_rng(seed)).tolist() == uniform.tolist()
    law = adaptive.scarce_plan(_grid_found([[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6]]))
    expected = adaptive.extreme_heights(uniform, c, np.arange(9) == 8)
    got = law(xy, c, np.random.default_rng(seed))
    assert got.tolist() == expected.tolist()
    assert np.flatnonzero(got != uniform).tolist() == [8]


def test_uncovered_plan_by_hand():
    """Three disjoint squares: the greedy independent set takes all three (no
    edges), the holes are the fourth square's corners 4, 5, 7, 8 and exactly
    their heights move to the ends of (0, c)."""
    c, seed = 2.0, 5
    xy = as_point_set(GRID).floats
    uniform = lifting.uniform_heights(xy, c, np.random.default_rng(seed))
    law = adaptive.uncovered_plan(_grid_found([[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6]]))
    got = law(xy, c, np.random.default_rng(seed))
    holes = np.isin(np.arange(9), [4, 5, 7, 8])
    assert got.tolist() == adaptive.extreme_heights(uniform, c, holes).tolist()
    ends = (got[holes] < adaptive.END_SHARE * c) | (got[holes] > (1 - adaptive.END_SHARE) * c)
    assert ends.all()


def test_a_first_round_is_the_uniform_law():
    """Nothing found yet: every built-in adaptive law draws the paper's heights."""
    xy = random_uniform(50, seed=2).astype(np.float64)
    for law in adaptive.ADAPTIVE_LAWS.values():
        got = law(xy, 3.0, np.random.default_rng(9))
        assert got.tolist() == lifting.uniform_heights(xy, 3.0, np.random.default_rng(9)).tolist()


@settings(max_examples=60)
@given(
    exponent=st.integers(-1070, 1020),
    mantissa=st.floats(1.0, 2.0, exclude_max=True),
    seed=st.integers(0, 2**32),
    chosen=st.lists(st.booleans(), min_size=1, max_size=40),
)
def test_moved_heights_stay_inside_the_interval(exponent, mantissa, seed, chosen):
    """At any magnitude of c (subnormal to near the largest double) the moved
    and the multiscale heights are finite, positive and below c, moved ones in
    the ends (or kept when the ends round out of the interval)."""
    c = math.ldexp(mantissa, exponent)
    mask = np.array(chosen)
    xy = np.zeros((len(mask), 2))
    multi = lifting.multiscale_heights(xy, c, np.random.default_rng(seed))
    assert np.isfinite(multi).all() and (multi > 0).all() and (multi < c).all()
    h = lifting.random_heights(len(mask), c, np.random.default_rng(seed))
    moved = adaptive.extreme_heights(h, c, mask)
    assert np.isfinite(moved).all() and (moved > 0).all() and (moved < c).all()
    changed = moved != h
    assert not changed[~mask].any()
    at_ends = (moved <= adaptive.END_SHARE * c * (1 + 1e-12)) | (
        moved >= c - adaptive.END_SHARE * c * (1 + 1e-12)
    )
    assert at_ends[changed].all()


@pytest.mark.parametrize("scale", [1, 2**40, 2**-30, 2**-1000])
@pytest.mark.parametrize("name", ["scarce", "uncovered", "multiscale"])
def test_heights_inside_the_interval_in_a_run(scale, name):
    """Points scaled by 2**40, 2**-30 or 2**-1000 (exact Fractions): every height
    of every lifting of a run (recorded as drawn) is finite and inside (0, c)
    for the c the loop passes, and the quadrangulation is certified."""
    base = random_uniform(60, seed=4)
    points = [(Fraction(int(x)) * scale, Fraction(int(y)) * scale) for x, y in base]
    drawn = []

    def recorded(law):
        def draw(xy, c, rng):
            h = law(xy, c, rng)
            drawn.append((h, c))
            return h

        return draw

    law = lifting.HEIGHT_LAWS[name]
    if isinstance(law, AdaptiveLaw):
        tracked = AdaptiveLaw(name, lambda found: recorded(law.plan(found)), round=4)
    else:
        tracked = recorded(law)
    result = quadrangulate(points, iterations=12, seed=3, heights=tracked)
    assert len(drawn) == 12 and len(result.quads) > 0
    for h, c in drawn:
        assert 0 < c < math.inf
        assert np.isfinite(h).all() and (h > 0).all() and (h < c).all()
    assert certify(points, result.quads).valid


def _record_plan(found):
    """A plan recording what it was shown (module level: picklable)."""
    _CALLS.append((found.liftings, found.quads.copy(), found.first_iteration.copy()))
    return adaptive.scarce_plan(found)


_CALLS: list = []


def test_each_round_sees_the_quads_of_the_earlier_rounds():
    """Round size 4 over 10 liftings: plans before liftings 0, 4 and 8, each shown
    exactly the valid quads (and first liftings) of a run of that many liftings."""
    points = random_uniform(80, seed=6)
    _CALLS.clear()
    law = AdaptiveLaw("recorded", _record_plan, round=4)
    found = candidates.tetra_candidates(points, iterations=10, seed=7, heights=law)
    assert [liftings for liftings, _, _ in _CALLS] == [0, 4, 8]
    for liftings, quads, first in _CALLS[1:]:
        earlier = candidates.tetra_candidates(points, iterations=liftings, seed=7, heights=law)
        assert quads.tolist() == earlier.quads.tolist()
        assert first.tolist() == earlier.first_iteration.tolist()
    assert found.stats["heights"] == "recorded"


def _counts(found):
    """The per-lifting counts of a CandidateResult or a Stats record (not seconds)."""
    rows = found.per_iteration if hasattr(found, "per_iteration") else found["per_iteration"]
    return [{k: v for k, v in row.items() if not k.startswith("seconds")} for row in rows]


@pytest.mark.parametrize("name", sorted(adaptive.ADAPTIVE_LAWS))
def test_adaptive_runs_are_deterministic(name):
    """Same seed, same quads: twice serially, with threads, with two processes;
    and the first 13 liftings of a 25-lifting run are the 13-lifting run."""
    points = random_uniform(150, seed=8)
    serial = candidates.tetra_candidates(points, iterations=25, seed=5, heights=name)
    again = candidates.tetra_candidates(points, iterations=25, seed=5, heights=name)
    with ThreadPoolExecutor(2) as threads:
        threaded = candidates.tetra_candidates(
            points, iterations=25, seed=5, heights=name, executor=threads
        )
    with ProcessPoolExecutor(2) as processes:
        pooled = candidates.tetra_candidates(
            points, iterations=25, seed=5, heights=name, executor=processes
        )
    for other in (again, threaded, pooled):
        assert other.quads.tolist() == serial.quads.tolist()
        assert other.first_iteration.tolist() == serial.first_iteration.tolist()
        assert _counts(other) == _counts(serial)
    short = candidates.tetra_candidates(points, iterations=13, seed=5, heights=name)
    early = serial.first_iteration < 13
    assert short.quads.tolist() == serial.quads[early].tolist()
    uniform = candidates.tetra_candidates(points, iterations=25, seed=5)
    first = uniform.first_iteration < adaptive.ROUND  # the first round is uniform's
    assert serial.quads[serial.first_iteration < adaptive.ROUND].tolist() == (
        uniform.quads[first].tolist()
    )
    assert serial.quads.tolist() != uniform.quads.tolist()  # later rounds differ


@pytest.mark.parametrize("name", sorted(adaptive.ADAPTIVE_LAWS))
def test_adaptive_quadrangulations_are_certified(name):
    """By name through the front door, serially and with a process pool: the
    same certified quads, the law named in the statistics."""
    points = random_uniform(120, seed=9)
    result = quadrangulate(points, iterations=20, seed=2, heights=name)
    assert certify(points, result.quads).valid
    with ProcessPoolExecutor(2) as processes:
        pooled = quadrangulate(points, iterations=20, seed=2, heights=name, executor=processes)
    assert pooled.quads.tolist() == result.quads.tolist()
    assert _counts(result.stats) == _counts(pooled.stats)


def test_a_bad_round_is_refused():
    with pytest.raises(InputError, match="round"):
        AdaptiveLaw("bad", adaptive.scarce_plan, round=0)
    with pytest.raises(InputError, match="plan"):
        AdaptiveLaw("bad", 3)


def test_tiles_draw_adaptive_heights():
    """Tiled (a lifting loop per tile and seam window): certified, and the same
    quads twice for a seed."""
    points = random_uniform(300, seed=12)
    tiled = quadrangulate(points, iterations=12, seed=4, heights="uncovered", tile_size=100)
    assert tiled.stats["tiles"] is not None and len(tiled.quads) > 0
    assert certify(points, tiled.quads).valid
    again = quadrangulate(points, iterations=12, seed=4, heights="uncovered", tile_size=100)
    assert again.quads.tolist() == tiled.quads.tolist()


def _failing_plan(found):
    """A caller's plan that fails once something was found."""
    if len(found.quads):
        raise RuntimeError("no plan for this")
    return lifting.uniform_heights


def _vandal_plan(found):
    """A caller's plan that tries to change the quads the loop keeps."""
    if len(found.quads):
        found.quads[:] = 0
    return lifting.uniform_heights


def test_a_callers_plan_is_a_plugin():
    """A plan that is not the library's own is called at the plugin boundary:
    what it raises, or writing into the arrays it is shown, is an InputError
    naming the law; the built-in laws are the library's own."""
    points = random_uniform(60, seed=3)
    for plan, message in ((_failing_plan, "no plan for this"), (_vandal_plan, "read-only")):
        law = AdaptiveLaw("caller", plan, round=3)
        with pytest.raises(InputError, match=f"height law .*caller.*{message}"):
            candidates.tetra_candidates(points, iterations=6, seed=1, heights=law)
    from exactquads.plugins import Plugin

    for name in (*adaptive.ADAPTIVE_LAWS, "multiscale"):
        assert Plugin.of("height law", lifting.HEIGHT_LAWS[name]).builtin
