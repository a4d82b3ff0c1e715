"""Extension points used from outside the package: a toy candidate source and a
toy height law, registered by name and passed as callables, end to end through
``quadrangulate``, the result checked by brute force in Fractions."""

from fractions import Fraction
from itertools import combinations

import numpy as np
import pytest
from oracles import convex_order, locate

from exactquads import InputError, certify, quadrangulate
from exactquads.geometry.points import as_point_set
from exactquads.quads import candidates, closest_pair, lifting, tetra
from exactquads.seeds import seed_sequence


def every_four(ps, options):
    """Toy source: every 4-subset of the points (the package keeps the valid ones)."""
    return np.array(list(combinations(range(ps.n), 4)), dtype=np.int64).reshape(-1, 4)


def squared_uniform(xy, c, rng):
    """Toy height law: c times the square of a uniform draw."""
    return c * rng.random(len(xy)) ** 2


@pytest.fixture
def registered():
    """The toy source and law under names, removed again afterwards."""
    candidates.register_source("every_four", every_four, lifts=False, description="toy")
    lifting.register_height_law("squared", squared_uniform)
    yield
    del candidates.SOURCES["every_four"]
    del lifting.HEIGHT_LAWS["squared"]


def _brute_valid_quads(points):
    """Every valid quad by brute force over Fractions (sorted rows of CCW order)."""
    exact = [(Fraction(x), Fraction(y)) for x, y in points]
    found = set()
    for four in combinations(range(len(exact)), 4):
        order = convex_order([exact[i] for i in four])
        if order is None:
            continue
        quad = [four[k] for k in order]
        polygon = [exact[i] for i in quad]
        if all(locate(polygon, exact[k]) < 0 for k in set(range(len(exact))) - set(quad)):
            smallest = quad.index(min(quad))
            found.add(tuple(quad[smallest:] + quad[:smallest]))
    return sorted(found)


POINTS = [(0, 0), (3, 0), (6, 1), (1, 2), (4, 3), (0, 5), (5, 5), (2, 4), (3, 3), (6, 6)]


@pytest.mark.parametrize("how", ["name", "callable"])
def test_a_toy_source_end_to_end(registered, how):
    """Through the registry or as a callable, the toy source gives exactly the
    valid quads (brute force), and the optimum over them is certified."""
    source = "every_four" if how == "name" else every_four
    found = candidates.candidate_quads(POINTS, candidates=source)
    assert [tuple(q) for q in found.quads.tolist()] == _brute_valid_quads(POINTS)
    assert found.stats["totals"]["candidates"] == 210  # C(10, 4) proposed
    assert (found.first_iteration == -1).all()
    result = quadrangulate(POINTS, candidates=source, mis="exact", seed=1)
    assert certify(POINTS, result.quads).valid
    assert result.stats["candidates"] == "every_four"
    assert result.stats["mis_status"] == "optimal"
    every = quadrangulate(POINTS, candidates="all", mis="exact", seed=1)
    assert len(result.quads) == len(every.quads)  # the same candidate set


def test_the_registry_names_every_source():
    assert {"tetra", "pairing", "both", "all"} <= set(candidates.SOURCES)
    assert candidates.SOURCES["tetra"].lifts and not candidates.SOURCES["pairing"].lifts
    with pytest.raises(InputError, match="'tetra'"):
        candidates.candidate_quads(POINTS, candidates="nothing")
    with pytest.raises(InputError, match="callable"):
        candidates.register_source("broken", 3, lifts=False)


@pytest.mark.parametrize("how", ["name", "callable"])
def test_a_toy_height_law_end_to_end(registered, how):
    """The law's heights are what is lifted: the candidates equal those of the
    same heights given as arrays (drawn here from the documented child seeds)."""
    law = "squared" if how == "name" else squared_uniform
    ps = as_point_set(POINTS)
    found = tetra.tetra_candidates(ps, iterations=6, seed=9, heights=law, height_scale=2.0)
    c = 2.0 * float(np.sqrt(closest_pair.closest_pair_squared(ps.ints)))
    children = seed_sequence(9).spawn(6)
    arrays = [squared_uniform(ps.floats, c, np.random.default_rng(s)) for s in children]
    given = tetra.tetra_candidates(ps, heights=np.array(arrays))  # units: ps.unit is 1
    assert np.array_equal(found.quads, given.quads)
    assert np.array_equal(found.first_iteration, given.first_iteration)
    assert found.stats["heights"] == ("squared_uniform" if how == "callable" else "squared")
    result = quadrangulate(POINTS, iterations=6, seed=9, heights=law, height_scale=2.0)
    assert certify(POINTS, result.quads).valid
    default = quadrangulate(POINTS, iterations=6, seed=9, height_scale=2.0)
    named = quadrangulate(POINTS, iterations=6, seed=9, heights="uniform", height_scale=2.0)
    assert named.quads.tolist() == default.quads.tolist()


def test_a_bad_law_is_named():
    with pytest.raises(InputError, match="short.*shape"):

        def short(xy, c, rng):
            return np.ones(len(xy) - 1)

        tetra.tetra_candidates(POINTS, iterations=1, seed=0, heights=short)
    with pytest.raises(InputError, match="'uniform'"):
        tetra.tetra_candidates(POINTS, iterations=1, seed=0, heights="steep")


def test_a_lifting_value_is_the_keywords():
    bundle = tetra.Lifting(iterations=4, seed=3, height_scale=0.5)
    by_value = candidates.candidate_quads(POINTS, candidates="both", lifting=bundle)
    by_keywords = candidates.candidate_quads(
        POINTS, candidates="both", iterations=4, seed=3, height_scale=0.5
    )
    assert np.array_equal(by_value.quads, by_keywords.quads)
    assert np.array_equal(by_value.first_iteration, by_keywords.first_iteration)
    overridden = candidates.candidate_quads(POINTS, lifting=bundle, iterations=2)
    assert len(overridden.per_iteration) == 2
